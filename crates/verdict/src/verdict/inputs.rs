use super::*;

/// What the verdict is computed from: trajectories of one scenario, every
/// one of which applied the pilot's decisions ([`quadcog_harness::pilot`]).
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// The equation model at its own settings: the pilot (its scales, its
    /// twin's amplification, its clamps).
    pub pilot: &'a Trajectory,
    /// The reference `y` the engines are judged against: the pilot, or the
    /// reference model flown finer under the pilot's decisions when the
    /// pilot's own error would take too much of the band
    /// ([`REFERENCE_SHARE`]).
    pub reference: &'a Trajectory,
    /// The reference model with twice the steps of `reference`: its error.
    pub reference_fine: &'a Trajectory,
    /// The equation model from a perturbed initial state.
    pub twin: &'a Trajectory,
    /// Simulated ticks of the scenario (a run that diverged has fewer
    /// samples than `ticks + 1`).
    pub ticks: u64,
    /// Controller period, s.
    pub ts: f64,
    /// The first tick at which anything excites the vehicle (a payload
    /// aboard from the start: 0; else the first reference change or payload
    /// event): a window that ends before it judged nothing but rest.
    pub excitation_tick: u64,
}

/// One engine model's sequence: its runs at successive refinements.
#[derive(Debug, Clone)]
pub struct Sequence<'a> {
    /// The engine model.
    pub model: ModelKind,
    /// Its order of accuracy in the step ([`quadcog_registry::Engine`]).
    pub order: f64,
    /// Engine step of each run, s (coarsest first).
    pub engine_dt: Vec<f64>,
    /// Engine steps per controller interval of the finest run.
    pub finest_steps_per_tick: f64,
    /// The runs, coarsest first (at least three).
    pub runs: Vec<&'a Trajectory>,
    /// The engine model at its own step from the twin's perturbed start,
    /// if it ran: its flow's amplification must match the equation
    /// model's.
    pub twin: Option<&'a Trajectory>,
}

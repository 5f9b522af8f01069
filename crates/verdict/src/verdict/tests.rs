use super::*;
use crate::convergence::ORDER_BAND;
use quadcog_harness::{Command, Sample};

const TS: f64 = 1e-3;
const TICKS: u64 = 2000;
/// A time read off the tick grid: within half a period of it.
const HALF_TICK: f64 = TS / 2.0;
/// The order observed from three levels of a sequence planted at an
/// exact order: its logarithm of ratios of rounded differences, well
/// within a thousandth of it.
const PLANTED_ORDER: f64 = 5e-4;

/// A trajectory whose every channel is `f(t)`.
fn traj(f: impl Fn(f64) -> f64) -> Trajectory {
    let samples: Vec<Sample> = (0..=TICKS)
        .map(|k| {
            let t = k as f64 * TS;
            let mut s = Sample::from_values(t, &[f(t); 16]);
            s.psi = quadcog_plant::wrap_angle(s.psi);
            s
        })
        .collect();
    let commands = vec![Command::default(); samples.len()];
    Trajectory { commands, ..Trajectory::new("synthetic", "synthetic", samples) }
}

/// The inputs of a synthetic verdict: `reference` is its own fine run.
fn synthetic_inputs<'a>(reference: &'a Trajectory, twin: &'a Trajectory, excitation_tick: u64) -> Inputs<'a> {
    Inputs {
        pilot: reference,
        reference,
        reference_fine: reference,
        twin,
        ticks: TICKS,
        ts: TS,
        excitation_tick,
    }
}

/// A first-order sequence of `runs` at `h`, `h/2`, `h/4`.
fn sequence<'a>(
    model: ModelKind,
    h: f64,
    runs: &'a [Trajectory],
    twin: Option<&'a Trajectory>,
) -> Sequence<'a> {
    Sequence {
        model,
        order: 1.0,
        engine_dt: vec![h, h / 2.0, h / 4.0],
        finest_steps_per_tick: 40.0,
        runs: runs.iter().collect(),
        twin,
    }
}

fn exact(t: f64) -> f64 {
    (2.0 * t).sin()
}

/// An engine at step `h`: the exact solution plus first- and
/// second-order errors and an h-independent `slip`, with the error
/// scaling as `h^order`.
fn engine(h: f64, order: f64, slip: f64) -> Trajectory {
    engine_with(h, order, &|t| slip * t)
}

/// [`engine`] with an h-independent `offset(t)` in place of the slip.
fn engine_with(h: f64, order: f64, offset: &dyn Fn(f64) -> f64) -> Trajectory {
    traj(|t| exact(t) + 3.0 * h.powf(order) * t + 40.0 * h * h * t * t + offset(t))
}

fn verdict_of(order: f64, slip: f64, twin_growth: f64) -> Verdict {
    verdict_excited_at(order, slip, twin_growth, 0)
}

fn verdict_excited_at(order: f64, slip: f64, twin_growth: f64, excitation_tick: u64) -> Verdict {
    let reference = traj(exact);
    let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * (twin_growth * t).exp());
    let h = 1e-4;
    let runs: Vec<Trajectory> = (0..3).map(|i| engine(h / f64::from(1u32 << i), order, slip)).collect();
    let inputs = synthetic_inputs(&reference, &twin, excitation_tick);
    let seq = sequence(quadcog_models::COMPOUND, h, &runs, None);
    judge(&inputs, &[seq])
}

/// Found by a campaign (seed 2026): a model refined to four levels whose
/// run at its own step `h` stopped before the three judged ones (the
/// reference diverges near there) is judged on those three, its `h` run
/// compared where it ran; before, indexing past its end panicked.
#[test]
fn a_coarse_run_that_stopped_early_is_not_read_past_its_end() {
    let reference = traj(exact);
    let twin = reference.clone();
    let h = 1e-4;
    let mut runs: Vec<Trajectory> = (0..4).map(|i| engine(h / f64::from(1u32 << i), 1.0, 0.0)).collect();
    let stop = TICKS as usize / 2;
    runs[0].samples.truncate(stop);
    runs[0].commands.truncate(stop);
    let inputs = synthetic_inputs(&reference, &twin, 0);
    let seq = Sequence {
        engine_dt: (0..4).map(|i| h / f64::from(1u32 << i)).collect(),
        ..sequence(quadcog_models::COMPOUND, h, &runs, None)
    };
    let v = judge(&inputs, &[seq]);
    assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models[0].finding);
    assert_eq!(v.judged_until_s, TICKS as f64 * TS, "the judged levels ran to the end");
}

#[test]
fn a_first_order_sequence_onto_the_reference_passes() {
    let v = verdict_of(1.0, 0.0, 0.0);
    assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models[0].finding);
    for c in &v.models[0].channels {
        let p = c.order.expect("above the floor");
        assert!((p - 1.0).abs() < 0.01, "{}: order {p}", c.channel);
        // Asymptotic: R's error is a third of |R - R'|.
        assert!(c.extrapolated < c.estimate / 2.0, "{}: {} vs {}", c.channel, c.extrapolated, c.estimate);
    }
    assert_eq!(v.horizon_s, None);
    assert_eq!(v.judged_until_s, TICKS as f64 * TS);
}

#[test]
fn an_h_independent_slip_fails_and_names_channel_time_and_size() {
    // The second-order remainder here is 40 h^2 t^2 ~ 1e-6 at the end:
    // a slip of 1e-6 t is of its size, 1e-5 t clearly beyond the band.
    // Judged by the band of its own time, the slip is outside it from
    // the first tick on (1e-8 against a band of rounding there), which
    // is where the report names it.
    let v = verdict_of(1.0, 1e-5, 0.0);
    assert_eq!(v.verdict, Outcome::Fail);
    let m = &v.models[0];
    assert!(
        matches!(m.finding, Finding::OutsideBand { t, .. } if (t - TS).abs() < TS / 2.0),
        "{:?}",
        m.finding
    );
    assert!(m.channels.iter().all(|c| c.outcome == Outcome::Fail));
}

#[test]
fn a_sequence_of_the_wrong_order_is_inconclusive() {
    let v = verdict_of(0.5, 0.0, 0.0);
    assert_eq!(v.verdict, Outcome::Inconclusive);
    assert_eq!(v.models[0].rule, Rule::Order);
    assert!(
        matches!(&v.models[0].finding, Finding::NotAsymptotic { off, .. }
            if off.iter().any(|(_, p)| (p - 0.5).abs() < PLANTED_ORDER)),
        "{:?}",
        v.models[0].finding
    );
}

/// A window that ends before the scenario's first excitation judged a
/// vehicle at rest: INCONCLUSIVE by the window rule, not PASS.
#[test]
fn a_window_that_ends_before_the_first_excitation_is_inconclusive() {
    // The horizon at about 0.92 s, the first excitation at 1.5 s.
    let v = verdict_excited_at(1.0, 0.0, 10.0, 1500);
    assert_eq!(v.verdict, Outcome::Inconclusive, "{:?}", v.models[0].finding);
    assert_eq!(v.models[0].rule, Rule::Window);
    assert!(matches!(v.models[0].finding, Finding::BeforeExcitation { .. }), "{:?}", v.models[0].finding);
    // Excited at 0.5 s, the same window is judged (and passes).
    let v = verdict_excited_at(1.0, 0.0, 10.0, 500);
    assert_eq!(v.verdict, Outcome::Pass, "{:?}", v.models[0].finding);
}

/// Regression: a column far outside its band whose order is
/// off was reported INCONCLUSIVE ("not asymptotic"). Beyond ten times
/// every level-to-level difference it FAILs by the band.
#[test]
fn a_column_clearly_outside_its_band_fails_even_when_its_order_is_off() {
    // Order 0.5: the level differences 3 sqrt(h) t ~ 0.06 at the end;
    // a slip of 1 t is 20 times the largest of them.
    let v = verdict_of(0.5, 1.0, 0.0);
    assert_eq!(v.verdict, Outcome::Fail, "{:?}", v.models[0].finding);
    assert_eq!(v.models[0].rule, Rule::Band);
    assert!(matches!(v.models[0].finding, Finding::OutsideBand { .. }), "{:?}", v.models[0].finding);
    // A slip of the differences' own size stays INCONCLUSIVE: the
    // evidence is not enough.
    let v = verdict_of(0.5, 1e-2, 0.0);
    assert_eq!(v.verdict, Outcome::Inconclusive, "{:?}", v.models[0].finding);
}

/// The flow rule with the engine's own twin: where the horizon cuts
/// the window, an engine whose twin diverges while the reference's
/// stays bounded FAILs by the flows, and one whose twin grows as the
/// reference's does passes.
#[test]
fn an_engine_whose_own_flow_explodes_fails_by_the_flows() {
    let reference = traj(exact);
    // The reference amplifies perturbations e-fold in 0.1 s: the
    // horizon is at about 0.92 s.
    let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * (10.0 * t).exp());
    let h = 1e-4;
    let runs: Vec<Trajectory> = (0..3).map(|i| engine(h / f64::from(1u32 << i), 1.0, 0.0)).collect();
    let inputs = synthetic_inputs(&reference, &twin, 0);
    let judged = |engine_twin: &Trajectory| {
        let seq = sequence(quadcog_models::COMPOUND, h, &runs, Some(engine_twin));
        judge(&inputs, &[seq])
    };
    let same = traj(move |t| {
        engine(h, 1.0, 0.0).samples[(t / TS).round() as usize].x + TWIN_PERTURBATION * (10.0 * t).exp()
    });
    let v = judged(&same);
    assert_eq!(v.models[0].outcome, Outcome::Pass, "{:?}", v.models[0].finding);
    let exploding = traj(move |t| {
        engine(h, 1.0, 0.0).samples[(t / TS).round() as usize].x + TWIN_PERTURBATION * (30.0 * t).exp()
    });
    let v = judged(&exploding);
    assert_eq!(v.models[0].outcome, Outcome::Fail, "{:?}", v.models[0].finding);
    assert_eq!(v.models[0].rule, Rule::Flows);
    assert!(matches!(v.models[0].finding, Finding::FlowsDiffer { .. }), "{:?}", v.models[0].finding);
}

#[test]
fn an_empty_window_is_inconclusive_not_a_pass() {
    // Perturbations amplified 1e4 times within the first tick.
    let v = verdict_of(1.0, 0.0, 1e5);
    assert_eq!(v.verdict, Outcome::Inconclusive, "{:?}", v.window);
    assert!(
        matches!(v.models[0].finding, Finding::NothingToJudge | Finding::BeforeExcitation { .. }),
        "{:?}",
        v.models[0].finding
    );
}

#[test]
fn perturbations_that_grow_past_the_limit_set_the_horizon() {
    // e-folding in 0.1 s: amplified 1e4 times after ln(1e4) / 10 = 0.92 s.
    let v = verdict_of(1.0, 0.0, 10.0);
    let h = v.horizon_s.expect("a horizon");
    assert!((h - MAX_AMPLIFICATION.ln() / 10.0).abs() < 2.0 * TS, "horizon {h}");
    assert!(v.judged_until_s < h && matches!(v.window, WindowCut::Horizon { .. }), "{:?}", v.window);
}

/// The verdict of two engine models, the second always correct, the
/// first's levels moved off the reference by an h-independent
/// `offset(t)` and stopping after `stop` samples (`None`: they run to
/// the end, the pilot's stop).
fn verdict_of_pair(offset: &dyn Fn(f64) -> f64, stop: Option<usize>) -> Verdict {
    let reference = traj(exact);
    let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * t);
    let h = 1e-4;
    let runs = |offset: &dyn Fn(f64) -> f64, stop: Option<usize>| -> Vec<Trajectory> {
        (0..3)
            .map(|i| {
                let mut r = engine_with(h / f64::from(1u32 << i), 1.0, offset);
                if let Some(n) = stop {
                    r.samples.truncate(n);
                    r.commands.truncate(n);
                }
                r
            })
            .collect()
    };
    let (first, second) = (runs(offset, stop), runs(&|_| 0.0, None));
    let inputs = synthetic_inputs(&reference, &twin, 0);
    judge(
        &inputs,
        &[
            sequence(quadcog_models::COMPOUND, h, &first, None),
            sequence(quadcog_models::WELDED, h, &second, None),
        ],
    )
}

/// A slip visible early and scatter after it: the band at each tick
/// uses the estimate up to that tick, so the early slip is judged by
/// the band of its own time and FAILs, reported there. Before, the
/// band was the whole window's largest estimate, which the later
/// scatter inflated (campaign case 298, seed 2026: the slipped welded
/// assembly's `|R - y|` before the first clamp was 7-395 times the band
/// of those ticks, and 0.03-0.22 of the band used: a PASS). The
/// correct model, with the same scatter, PASSes.
#[test]
fn a_slip_visible_early_is_judged_by_the_band_of_its_time() {
    // The levels carry 3 h t + 40 h^2 t^2 and, from 1.5 s on, a second-
    // order scatter 1e3 (t - 1.5) h^2: |R - R'| reaches 3/8 x 5e2 x
    // 1e-8 ~ 1.9e-6 at the end, while before 1.5 s it is 3/8 x 40 t^2
    // x 1e-8 (6e-9 at 0.4 s). The order stays first: the scatter is 1e-2
    // of the first-order term.
    let h = 1e-4;
    let scatter = |t: f64| 1e3 * (t - 1.5).max(0.0) * h * h;
    let levels = |offset: &dyn Fn(f64) -> f64| -> Vec<Trajectory> {
        (0..3)
            .map(|i| {
                let hi = h / f64::from(1u32 << i);
                traj(|t| {
                    exact(t)
                        + 3.0 * hi * t
                        + 40.0 * hi * hi * t * t
                        + scatter(t) * (hi / h).powi(2)
                        + offset(t)
                })
            })
            .collect()
    };
    let reference = traj(exact);
    let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * t);
    // The slip: 1e-6 between 0.3 and 0.4 s, gone after.
    let slipped = levels(&|t| if (0.3..0.4).contains(&t) { 1e-6 } else { 0.0 });
    let correct = levels(&|_| 0.0);
    let inputs = synthetic_inputs(&reference, &twin, 0);
    let v = judge(
        &inputs,
        &[
            sequence(quadcog_models::COMPOUND, h, &slipped, None),
            sequence(quadcog_models::WELDED, h, &correct, None),
        ],
    );
    let (first, second) = (&v.models[0], &v.models[1]);
    assert_eq!((first.outcome, first.rule), (Outcome::Fail, Rule::Band), "{:?}", first.finding);
    let Finding::OutsideBand { t, extrapolated, band, .. } = first.finding else {
        panic!("{:?}", first.finding)
    };
    assert!((0.3..0.4).contains(&t) && extrapolated > band, "{:?}", first.finding);
    assert_eq!(second.outcome, Outcome::Pass, "{:?}", second.finding);
    for c in &second.channels {
        let p = c.order.expect("above the floor");
        assert!(ORDER_BAND.contains(&p), "{}: order {p}", c.channel);
    }
}

/// One model's judged runs end before the pilot's stop (they went far
/// past the divergence limits): a FAIL of that model by the divergence
/// rule; the window is the whole run for the other.
#[test]
fn a_run_that_diverges_alone_fails_its_model() {
    let v = verdict_of_pair(&|_| 0.0, Some(1500));
    assert_eq!(v.window, WindowCut::Full);
    let (first, second) = (&v.models[0], &v.models[1]);
    assert_eq!((first.outcome, first.rule), (Outcome::Fail, Rule::Divergence), "{:?}", first.finding);
    assert!(
        matches!(first.finding, Finding::Diverged { t } if (t - 1.5).abs() < HALF_TICK),
        "{:?}",
        first.finding
    );
    assert_eq!(second.outcome, Outcome::Pass, "{:?}", second.finding);
    assert_eq!(v.judged_until_s, TICKS as f64 * TS);
}

/// The pilot's clamps are counted over the judged window.
#[test]
fn the_pilots_clamped_ticks_are_counted() {
    let mut reference = traj(exact);
    for c in &mut reference.commands[100..130] {
        c.clamps[2] = quadcog_controller::Clamp::High;
    }
    let twin = traj(exact);
    let h = 1e-4;
    let runs: Vec<Trajectory> = (0..3).map(|i| engine(h / f64::from(1u32 << i), 1.0, 0.0)).collect();
    let v =
        judge(&synthetic_inputs(&reference, &twin, 0), &[sequence(quadcog_models::COMPOUND, h, &runs, None)]);
    assert_eq!(v.clamped_ticks, 30);
}

/// A window of two samples (the reference stops after the first
/// interval) judged one step of motion: INCONCLUSIVE by the window
/// rule, not PASS.
#[test]
fn a_two_sample_window_is_inconclusive() {
    let mut reference = traj(exact);
    reference.samples.truncate(2);
    reference.commands.truncate(2);
    let twin = traj(exact);
    let h = 1e-4;
    let runs: Vec<Trajectory> = (0..3).map(|i| engine(h / f64::from(1u32 << i), 1.0, 0.0)).collect();
    let inputs = synthetic_inputs(&reference, &twin, 0);
    let seq = sequence(quadcog_models::COMPOUND, h, &runs, None);
    let v = judge(&inputs, &[seq]);
    assert_eq!(v.window.cause(), "reference-divergence");
    assert_eq!(
        (v.verdict, v.models[0].rule),
        (Outcome::Inconclusive, Rule::Window),
        "{:?}",
        v.models[0].finding
    );
    assert!(matches!(v.models[0].finding, Finding::TooShort { .. }), "{:?}", v.models[0].finding);
}

/// A trajectory turning about body `axis` at 4 rad/s, through +-pi
/// about x and through gimbal lock (pitch pi/2) about y, its attitude
/// `4 t + err(t)` recorded as the plant's quaternion and its Euler
/// angles those of it; every other channel `exact(t)`.
fn turning(axis: nalgebra::Unit<nalgebra::Vector3<f64>>, err: impl Fn(f64) -> f64) -> Trajectory {
    let mut tr = traj(exact);
    tr.attitudes = tr
        .samples
        .iter_mut()
        .map(|s| {
            let q = nalgebra::UnitQuaternion::from_axis_angle(&axis, 4.0 * s.t + err(s.t));
            let e = quadcog_plant::EulerAngles::from_rotation(q.to_rotation_matrix().matrix());
            (s.phi, s.theta, s.psi) = (e.phi, e.theta, e.psi);
            q
        })
        .collect();
    tr
}

/// A flip about x (the attitude through pi, roll wrapping) and one
/// about y (through gimbal lock, where roll and yaw jump by pi): the
/// attitude is judged as a rotation, so a first-order sequence onto
/// the reference PASSes with order 1 and an h-independent slip of
/// 1e-5 rad/s FAILs on the attitude. (Judged as Euler angles, the
/// correct flip about y was INCONCLUSIVE, roll and yaw of order 0 where
/// they jump by pi at the lock: tried.)
#[test]
fn a_flip_is_judged_on_the_attitude_as_a_rotation() {
    // A first-order error large enough (0.3 t rad at h) that the
    // levels cross the cut and the lock tens of ticks apart.
    const FAR: f64 = 3e3;
    let h = 1e-4;
    for axis in [nalgebra::Vector3::x_axis(), nalgebra::Vector3::y_axis()] {
        let reference = turning(axis, |_| 0.0);
        let twin = reference.clone();
        let levels = |slip: f64| -> Vec<Trajectory> {
            (0..3)
                .map(|i| {
                    let hi = h / f64::from(1u32 << i);
                    turning(axis, move |t| FAR * hi * t + 40.0 * hi * hi * t * t + slip * t)
                })
                .collect()
        };
        let inputs = synthetic_inputs(&reference, &twin, 0);
        let correct = levels(0.0);
        let v = judge(&inputs, &[sequence(quadcog_models::COMPOUND, h, &correct, None)]);
        let m = &v.models[0];
        assert_eq!(m.outcome, Outcome::Pass, "{axis:?}: {:?}", m.finding);
        let turned =
            m.channels.iter().find(|c| c.channel == Channel::Attitude(if axis.x == 1.0 { 0 } else { 1 }));
        let p = turned.and_then(|c| c.order).expect("the turned axis converges");
        assert!((p - 1.0).abs() < 0.01, "{axis:?}: order {p}");
        let slipped = levels(1e-5);
        let v = judge(&inputs, &[sequence(quadcog_models::COMPOUND, h, &slipped, None)]);
        let m = &v.models[0];
        assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{axis:?}: {:?}", m.finding);
        assert!(
            matches!(m.finding, Finding::OutsideBand { channel: Channel::Attitude(_), .. }),
            "{axis:?}: {:?}",
            m.finding
        );
    }
}
/// Four levels at `h .. h/8` of an engine whose error is
/// `3 h t + 40 h^2 t^2 + term(h, t)`, judged against the exact solution
/// with a twin that amplifies perturbations `e^(growth t)` times.
fn verdict_of_four(term: &dyn Fn(f64, f64) -> f64, growth: f64) -> Verdict {
    verdict_of_levels(term, growth, 0)
}

/// [`verdict_of_four`] on the levels from `first` on (1: the finest
/// three, `h/2 .. h/8`, without the fourth that tests the expansion).
fn verdict_of_levels(term: &dyn Fn(f64, f64) -> f64, growth: f64, first: u32) -> Verdict {
    let reference = traj(exact);
    let twin = traj(move |t| exact(t) + TWIN_PERTURBATION * (growth * t).exp());
    let h = 1e-4;
    let steps: Vec<f64> = (first..4).map(|i| h / f64::from(1u32 << i)).collect();
    let runs: Vec<Trajectory> =
        steps.iter().map(|&h| traj(|t| exact(t) + 3.0 * h * t + 40.0 * h * h * t * t + term(h, t))).collect();
    let inputs = synthetic_inputs(&reference, &twin, 0);
    let seq = Sequence { engine_dt: steps, ..sequence(quadcog_models::COMPOUND, h, &runs, None) };
    judge(&inputs, &[seq])
}

/// When the kink begins, s, and how large it is: a term `sqrt(h)`
/// times the time since, of order one half (its estimate shrinks by
/// `sqrt(2)` a halving, not by the second order's 4).
const KINK_AT: f64 = 1.0;
const KINK: f64 = 1e-3;

fn kink(h: f64, t: f64) -> f64 {
    KINK * h.sqrt() * (t - KINK_AT).max(0.0)
}

/// The amplification `e^(3 t)` passes `MIN_BREAK_AMPLIFICATION` (10)
/// at 0.77 s, before the kink; `e^(0.5 t)` stays under 3 to the end.
const GROWING: f64 = 3.0;
const CALM: f64 = 0.5;

/// An expansion that breaks where the flow amplifies ends the model's
/// window there, named; the same sequence judged on its finest three
/// levels alone FAILs (the band rests on an estimate the broken
/// expansion makes too small): the test is what keeps it from a false
/// alarm.
#[test]
fn where_the_expansion_breaks_the_window_ends_instead_of_failing() {
    let v = verdict_of_four(&kink, GROWING);
    let m = &v.models[0];
    assert_eq!(m.outcome, Outcome::Pass, "{:?}", m.finding);
    let b = m.breaks.expect("the kink breaks the expansion");
    assert!(b.t > KINK_AT && b.t < KINK_AT + 0.1, "the break at {} s, the kink at {KINK_AT} s", b.t);
    assert!(!(b.accepted.0..=b.accepted.1).contains(&b.shrink), "{b:?}");
    assert!(b.amplification >= MIN_BREAK_AMPLIFICATION, "{b:?}");
    assert!(m.judged_until_s < b.t, "judged until {} s", m.judged_until_s);
    // Judged on the same finest three levels without the fourth (the
    // break cannot be seen), the kink FAILs the band.
    let three = verdict_of_levels(&kink, GROWING, 1);
    assert_eq!(three.models[0].outcome, Outcome::Fail, "{:?}", three.models[0].finding);
    assert!(
        matches!(three.models[0].finding, Finding::OutsideBand { t, .. } if t > KINK_AT),
        "{:?}",
        three.models[0].finding
    );
}

/// A wrong model cannot buy a PASS with a break: a slip that shows
/// before the break still FAILs.
#[test]
fn a_slip_before_the_break_still_fails() {
    let slipped = |h: f64, t: f64| kink(h, t) + 1e-5 * t;
    let v = verdict_of_four(&slipped, GROWING);
    let m = &v.models[0];
    assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{:?}", m.finding);
    assert!(matches!(m.finding, Finding::OutsideBand { t, .. } if t < KINK_AT), "{:?}", m.finding);
}

/// Nor can a break hide a difference of the models: a slip that starts
/// after the break but leaves every level difference ten times behind
/// ([`CLEARLY_OUTSIDE`]) FAILs the model over the whole window.
#[test]
fn a_slip_clearly_outside_after_the_break_still_fails() {
    // The level differences are 3 h t, at most 6e-4 here; the slip
    // reaches 8e-3 by the end.
    let slipped = |h: f64, t: f64| kink(h, t) + 1e-2 * (t - KINK_AT - 0.2).max(0.0);
    let v = verdict_of_four(&slipped, GROWING);
    let m = &v.models[0];
    assert_eq!((m.outcome, m.rule), (Outcome::Fail, Rule::Band), "{:?}", m.finding);
    assert!(m.breaks.is_some_and(|b| b.t < KINK_AT + 0.2), "{:?}", m.breaks);
    assert!(matches!(m.finding, Finding::OutsideBand { t, .. } if t > KINK_AT + 0.2), "{:?}", m.finding);
}

/// A break where the flow has hardly amplified anything is the
/// engine's own (a kink in its step): INCONCLUSIVE by the expansion,
/// not a PASS up to it.
#[test]
fn a_break_where_the_flow_is_calm_cannot_pass() {
    let v = verdict_of_four(&kink, CALM);
    let m = &v.models[0];
    assert_eq!((m.outcome, m.rule), (Outcome::Inconclusive, Rule::Expansion), "{:?}", m.finding);
    assert!(matches!(m.finding, Finding::BreaksEarly(b) if b.amplification < MIN_BREAK_AMPLIFICATION));
}

/// An asymptotic sequence is not cut: four levels of the first-order
/// engine with its second-order remainder pass over the whole run.
#[test]
fn an_asymptotic_sequence_is_judged_to_the_end() {
    let v = verdict_of_four(&|_, _| 0.0, GROWING.min(CALM));
    let m = &v.models[0];
    assert_eq!(m.outcome, Outcome::Pass, "{:?}", m.finding);
    assert_eq!(m.breaks, None);
    assert_eq!(m.judged_until_s, TICKS as f64 * TS);
}

/// A third-order term `E h^3` with `E = x D / (3 h_f)`, `D = 40 t^2`
/// the second-order coefficient and `h_f` the finest step: in the
/// extrapolation from the finest pair (`h_f`, `2 h_f`) the error of `R`
/// is `D' s^2 + E' s^3` with `s = 2 h_f`, `D' = -D / 2` and
/// `E' = -3 E / 4`, so that `x = E' s / D'`, the ratio of the
/// derivation (docs/cross-validation.md).
fn third_order(x: f64) -> impl Fn(f64, f64) -> f64 {
    let h_finest = 1e-4 / 8.0;
    move |h: f64, t: f64| x * 40.0 / (3.0 * h_finest) * h * h * h * t * t
}

/// The third-order term the derivation says the band of three levels
/// misses (x = -0.42 inside (-0.487, -0.355)) FAILs a correct model on
/// those three; on four the expansion is cut and it does not. Without
/// this the property below could hold because no third-order term
/// ever mattered.
#[test]
fn the_third_order_term_the_band_misses_fails_three_levels_not_four() {
    let third = third_order(-0.42);
    let three = verdict_of_levels(&third, GROWING, 1);
    assert_eq!(three.models[0].outcome, Outcome::Fail, "{:?}", three.models[0].finding);
    let four = verdict_of_four(&third, GROWING);
    assert_ne!(four.models[0].outcome, Outcome::Fail, "{:?}", four.models[0].finding);
    assert!(four.models[0].breaks.is_some());
}

proptest::proptest! {
    /// A correct model with a third-order term of any size and sign
    /// against its second-order one (`x` at the finest step) never
    /// FAILs on four levels: where the band would miss `R`'s error
    /// (derived: `x` in (-0.487, -0.355), docs/cross-validation.md),
    /// the finer estimate has shrunk 15 times or more and the
    /// expansion is cut.
    #[test]
    fn a_third_order_term_never_fails_a_correct_model(x in -2.0f64..2.0) {
        let v = verdict_of_four(&third_order(x), GROWING);
        proptest::prop_assert_ne!(v.models[0].outcome, Outcome::Fail, "x = {}: {:?}", x, v.models[0].finding);
    }
}

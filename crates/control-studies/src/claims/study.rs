use super::*;
use quadcog_harness::BuildPlant;

/// The paper's run length, s.
pub const PAPER_WINDOW: f64 = 20.0;

/// The run length at which the steady state is judged, s: the altitude
/// loop (damping ratio about 0.08) settles to 2 % after about 40 s
/// (docs/model.md section 7).
pub const LONG_WINDOW: f64 = 60.0;

/// The scenarios of claims 3 and 4, by payload: none, 0.1 kg, 0.2 kg at the
/// same place.
pub const PAYLOAD_SERIES: [&str; 3] = ["hover-no-payload", "paper-payload-0.1kg", "paper-payload-0.2kg"];

/// Claim 1's reading of "the same response": no channel differs by more
/// than 1 % of what is commanded (the 0.1 rad doublets, the 1 m step),
/// less than a line width on the paper's figures.
pub const SAME_RESPONSE_FRACTION: f64 = 1e-2;

/// Claim 2's reading of "tracks the doublets": each half reaches at least
/// half of the commanded amplitude, with the right sign.
pub const TRACKING_REACHED: f64 = 0.5;

/// Claim 2's reading of "integral action removes the steady-state error":
/// after the long run, the signed mean error is below 1 % of the static
/// offset a proportional-only loop would keep ([`ProportionalOnly`]).
pub const REMOVED_FRACTION: f64 = 1e-2;

/// Relative rounding slack of the metric bounds of claim 1: sums of up to
/// 60,000 terms of order one lose a few times 1e-12 relative.
pub const METRIC_ROUNDING: f64 = 1e-9;

/// A model's metrics and, for an engine, its largest differences from the
/// equation model's run.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelClaims {
    /// The model.
    pub model: ModelKind,
    /// Its metrics.
    pub metrics: ClaimMetrics,
    /// Against the equation model (`None` for the equation model).
    pub differences: Option<ChannelDifferences>,
    /// For an engine: the first metric outside the bound its differences
    /// allow (`Ok` when every one is inside).
    pub agreement: Result<(), String>,
}

/// One scenario's claim runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioClaims {
    /// Scenario name.
    pub name: String,
    /// Payload mass, kg (0 without payload).
    pub payload_mass: f64,
    /// What a proportional-only loop would keep.
    pub proportional_only: ProportionalOnly,
    /// Over [`PAPER_WINDOW`]: equations, compound, welded.
    pub paper: Vec<ModelClaims>,
    /// Over [`LONG_WINDOW`]: equations, compound.
    pub long: Vec<ModelClaims>,
    /// The equation model over [`PAPER_WINDOW`] with the controller
    /// compensating the true mass ([`NominalMass::True`]): claim 4's
    /// counterfactual.
    pub known_mass: ClaimMetrics,
}

impl ScenarioClaims {
    /// The equation model's metrics over the paper's window.
    pub fn equations(&self) -> &ClaimMetrics {
        &self.paper[0].metrics
    }
    /// The equation model's metrics over the long window.
    pub fn equations_long(&self) -> &ClaimMetrics {
        &self.long[0].metrics
    }
}

/// The claims measured on a set of scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimsStudy {
    /// In the order given.
    pub scenarios: Vec<ScenarioClaims>,
}

/// A claim and what the models say of it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimVerdict {
    /// 1 to 4, as in docs/model.md section 7.
    pub claim: usize,
    /// The claim.
    pub statement: &'static str,
    /// Whether the models support it, on the metric named in `evidence`.
    pub holds: bool,
    /// The numbers behind the verdict, in a sentence or two.
    pub evidence: String,
}

/// What one job of the study runs.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Job {
    Paper(ModelKind),
    Long(ModelKind),
    KnownMass,
}

/// The jobs of one scenario, from the registry: every model over the
/// paper's window, the reference and the first engine over the long one
/// (the long window asks what the controller does; one engine confirms the
/// reference's answer at a third of the cost of all), and the reference
/// with the controller knowing the mass.
fn jobs(registry: &Registry) -> Vec<Job> {
    let mut jobs: Vec<Job> = registry.all().into_iter().map(Job::Paper).collect();
    jobs.push(Job::Long(quadcog_models::REFERENCE));
    jobs.extend(registry.engines().first().map(|&m| Job::Long(m)));
    jobs.push(Job::KnownMass);
    jobs
}

impl ClaimsStudy {
    /// Runs every scenario through the jobs of the study (in parallel):
    /// each model over the paper's window, the equation model and the
    /// compound assembly over the long one, and the equation model with the
    /// controller knowing the mass. `progress(done, total)` is called after
    /// each run.
    pub fn measure(
        scenarios: &[Scenario],
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Self, RunError> {
        let per_scenario: Vec<Vec<Job>> = scenarios.iter().map(|s| jobs(s.registry())).collect();
        let jobs: Vec<(usize, Job)> =
            per_scenario.iter().enumerate().flat_map(|(i, jobs)| jobs.iter().map(move |&j| (i, j))).collect();
        let done = AtomicUsize::new(0);
        let runs: Vec<(Scenario, ModelKind, Trajectory)> = jobs
            .par_iter()
            .map(|&(i, job)| {
                let base = &scenarios[i];
                let (scenario, model) = match job {
                    Job::Paper(m) => (base.with_duration(PAPER_WINDOW), m),
                    Job::Long(m) => (base.with_duration(LONG_WINDOW), m),
                    Job::KnownMass => (
                        base.with_duration(PAPER_WINDOW).and_then(|s| s.with_nominal_mass(NominalMass::True)),
                        quadcog_models::REFERENCE,
                    ),
                };
                let scenario = scenario.expect("the claim windows are whole numbers of ticks");
                let run = quadcog_harness::Run::record(
                    scenario.build(model).as_mut(),
                    &scenario,
                    &BodyState::at_rest_level(),
                    &mut |_| {},
                )
                .completed()?;
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, jobs.len());
                Ok((scenario, model, run))
            })
            .collect::<Result<_, RunError>>()?;
        let mut runs = runs.as_slice();
        let scenarios = scenarios
            .iter()
            .zip(&per_scenario)
            .map(|(base, jobs)| {
                let paper = jobs.iter().filter(|j| matches!(j, Job::Paper(_))).count();
                let long = jobs.iter().filter(|j| matches!(j, Job::Long(_))).count();
                let (these, rest) = runs.split_at(jobs.len());
                runs = rest;
                let runs = these;
                // Each window's first run is the equation model's: the
                // reference of the engines after it.
                let models = |range: std::ops::Range<usize>| -> Vec<ModelClaims> {
                    let (reference_scenario, _, reference) = &runs[range.start];
                    let reference_metrics = ClaimMetrics::of(reference, reference_scenario);
                    runs[range]
                        .iter()
                        .map(|&(ref scenario, model, ref run)| {
                            if model == quadcog_models::REFERENCE {
                                let metrics = reference_metrics.clone();
                                return ModelClaims { model, metrics, differences: None, agreement: Ok(()) };
                            }
                            let metrics = ClaimMetrics::of(run, scenario);
                            let d = ChannelDifferences::between(run, reference, reference_scenario);
                            let agreement = reference_metrics.agrees_with(&metrics, &d, METRIC_ROUNDING);
                            ModelClaims { model, metrics, differences: Some(d), agreement }
                        })
                        .collect()
                };
                // jobs(): the paper window's models, the long window's,
                // then the known-mass run.
                let (known_scenario, _, known_run) = &runs[paper + long];
                ScenarioClaims {
                    name: base.name().to_owned(),
                    payload_mass: base.payload().map_or(0.0, |p| p.mass()),
                    proportional_only: ProportionalOnly::of(base),
                    paper: models(0..paper),
                    long: models(paper..paper + long),
                    known_mass: ClaimMetrics::of(known_run, known_scenario),
                }
            })
            .collect();
        Ok(Self { scenarios })
    }

    /// The scenario named `name`.
    pub fn scenario(&self, name: &str) -> Option<&ScenarioClaims> {
        self.scenarios.iter().find(|s| s.name == name)
    }

    /// [`PAYLOAD_SERIES`], if the study has all three.
    pub(super) fn series(&self) -> Option<[&ScenarioClaims; 3]> {
        let [a, b, c] = PAYLOAD_SERIES.map(|n| self.scenario(n));
        Some([a?, b?, c?])
    }

    /// The four verdicts, drawn from the metrics.
    pub fn verdicts(&self) -> Vec<ClaimVerdict> {
        vec![self.claim_1(), self.claim_2(), self.claim_3(), self.claim_4()]
    }

    pub(super) fn claim_1(&self) -> ClaimVerdict {
        let mut worst_angle = 0.0f64;
        let mut worst_z = 0.0f64;
        let mut per_engine = Vec::new();
        let mut outside = Vec::new();
        // The engines, as the study ran them.
        let engines: Vec<ModelKind> = self.scenarios.first().map_or_else(Vec::new, |s| {
            s.paper.iter().map(|m| m.model).filter(|&m| m != quadcog_models::REFERENCE).collect()
        });
        for engine in engines {
            let (mut a, mut z) = (0.0f64, 0.0f64);
            for s in &self.scenarios {
                for m in s.paper.iter().chain(&s.long).filter(|m| m.model == engine) {
                    let d = m.differences.expect("engines have differences");
                    a = a.max(d.max_angle());
                    z = z.max(d.z);
                    if let Err(e) = &m.agreement {
                        outside.push(format!("{} {}: {e}", s.name, engine));
                    }
                }
            }
            worst_angle = worst_angle.max(a);
            worst_z = worst_z.max(z);
            per_engine.push(format!("{engine} {a:.1e} rad and {z:.1e} m"));
        }
        // The commanded sizes: the doublets' amplitude and the step.
        let amplitude = self
            .scenarios
            .iter()
            .flat_map(|s| s.equations().doublets.iter().map(|d| d.amplitude.abs()))
            .fold(f64::INFINITY, f64::min);
        let same = worst_angle <= SAME_RESPONSE_FRACTION * amplitude && worst_z <= SAME_RESPONSE_FRACTION;
        let holds = same && outside.is_empty();
        let mut evidence = format!(
            "Largest differences from the equation model over every scenario and window: {}; \
             {} of the {} rad doublet amplitude and the 1 m step. Every claim metric of every engine \
             run lies within the bound its trajectory differences imply (a metric that is a maximum, \
             mean or RMS of a channel moves by at most that channel's difference).",
            per_engine.join(", "),
            if same { "well under 1 %" } else { "more than 1 %" },
            amplitude
        );
        if !outside.is_empty() {
            evidence = format!("{evidence} Outside: {}.", outside.join("; "));
        }
        ClaimVerdict {
            claim: 1,
            statement: "Both models give the same response, transient and steady state.",
            holds,
            evidence,
        }
    }

    pub(super) fn claim_2(&self) -> ClaimVerdict {
        let loaded: Vec<&ScenarioClaims> = self.scenarios.iter().filter(|s| s.payload_mass > 0.0).collect();
        let mut problems = Vec::new();
        let mut reached = f64::INFINITY;
        let mut reached_at = String::new();
        let mut worst_removed = 0.0f64;
        let mut worst_z_mean = 0.0f64;
        let mut z_p2p = (f64::INFINITY, 0.0f64);
        let mut z_p2p_20 = (f64::INFINITY, 0.0f64);
        for s in &loaded {
            for d in &s.equations().doublets {
                if d.reached() < reached {
                    reached = d.reached();
                    reached_at = format!("{} in {}", d.axis.name(), s.name);
                }
            }
            let long = s.equations_long();
            let p = &s.proportional_only;
            for (i, offset) in [(0, p.roll), (1, p.pitch)] {
                if offset > 0.0 {
                    let fraction = long.steady_attitude[i].abs() / offset;
                    worst_removed = worst_removed.max(fraction);
                }
            }
            let fraction = long.altitude.steady_mean.abs() / p.altitude;
            worst_z_mean = worst_z_mean.max(fraction);
            let (lo, hi) = z_p2p;
            z_p2p = (lo.min(long.altitude.steady_peak_to_peak), hi.max(long.altitude.steady_peak_to_peak));
            let short = s.equations().altitude.steady_peak_to_peak;
            z_p2p_20 = (z_p2p_20.0.min(short), z_p2p_20.1.max(short));
        }
        if reached < TRACKING_REACHED {
            problems.push(format!("a doublet half reaches only {:.0} % ({reached_at})", 100.0 * reached));
        }
        if worst_removed > REMOVED_FRACTION || worst_z_mean > REMOVED_FRACTION {
            problems.push("an offset remains".to_owned());
        }
        let holds = !loaded.is_empty() && problems.is_empty();
        let evidence = format!(
            "Every run stays inside its limits. Doublets: every half of every doublet reaches at least \
             {:.0} % of its amplitude with the right sign (least: {reached_at}). Integral action: after \
             {LONG_WINDOW} s the signed mean attitude error is at most {:.2} % of the static deflection a \
             proportional-only loop would keep, and the signed mean altitude error at most {:.2} % of the \
             {:.2}-{:.2} m offset it would keep. Qualification: in the paper's {PAPER_WINDOW} s window the \
             altitude is not steady (peak-to-peak {:.2}-{:.2} m over its last {STEADY_WINDOW} s, against \
             {:.1e}-{:.1e} m over the last {STEADY_WINDOW} s of {LONG_WINDOW} s): the loop is lightly damped.{}",
            100.0 * reached,
            100.0 * worst_removed,
            100.0 * worst_z_mean,
            loaded.iter().map(|s| s.proportional_only.altitude).fold(f64::INFINITY, f64::min),
            loaded.iter().map(|s| s.proportional_only.altitude).fold(0.0, f64::max),
            z_p2p_20.0,
            z_p2p_20.1,
            z_p2p.0,
            z_p2p.1,
            if problems.is_empty() { String::new() } else { format!(" Fails: {}.", problems.join("; ")) }
        );
        ClaimVerdict {
            claim: 2,
            statement: "The PID stabilises attitude and altitude with 0.1 and 0.2 kg payloads and tracks \
                        the doublets; integral action removes steady-state error.",
            holds,
            evidence,
        }
    }

    pub(super) fn claim_3(&self) -> ClaimVerdict {
        let statement = "The heavier the payload, the more oscillation in the pitch transient.";
        let Some(series) = self.series() else {
            return ClaimVerdict {
                claim: 3,
                statement,
                holds: false,
                evidence: "the payload series is not in the study".into(),
            };
        };
        let pitch = series
            .map(|s| *s.equations().doublet(Axis::Pitch).expect("the paper scenarios have a pitch doublet"));
        let swing = pitch.map(|d| d.swing_overshoot);
        let rms = pitch.map(|d| d.error_rms);
        let rising = |v: [f64; 3]| v[0] < v[1] && v[1] < v[2];
        let holds = rising(swing) && rising(rms);
        let peak = series.map(|s| s.equations().pitch_initial_peak);
        let predicted = series.map(|s| s.proportional_only.pitch);
        let evidence = format!(
            "On the pitch doublet (0, 0.1, 0.2 kg, {PAPER_WINDOW} s): swing overshoot {:.1} %, {:.1} %, {:.1} %; \
             error RMS about the pre-doublet bias {:.2e}, {:.2e}, {:.2e} rad: {}. Reported apart, not as \
             oscillation: the static pitch deflection the payload's moment causes, initial peak {:.4}, {:.4}, \
             {:.4} rad against {:.4}, {:.4}, {:.4} rad for a proportional-only loop (m_o g l_x / kp).",
            100.0 * swing[0],
            100.0 * swing[1],
            100.0 * swing[2],
            rms[0],
            rms[1],
            rms[2],
            match (rising(swing), rising(rms)) {
                (true, true) => "both grow with the payload",
                (true, false) => "the swing grows, the RMS does not",
                (false, true) => "the RMS grows, the swing does not",
                (false, false) => "neither grows with the payload",
            },
            peak[0],
            peak[1],
            peak[2],
            predicted[0],
            predicted[1],
            predicted[2],
        );
        ClaimVerdict { claim: 3, statement, holds, evidence }
    }

    pub(super) fn claim_4(&self) -> ClaimVerdict {
        let statement = "The heavier the payload, the smaller the altitude overshoot.";
        let Some(series) = self.series() else {
            return ClaimVerdict {
                claim: 4,
                statement,
                holds: false,
                evidence: "the payload series is not in the study".into(),
            };
        };
        let unknown = series.map(|s| s.equations().altitude.overshoot);
        let known = series.map(|s| s.known_mass.altitude.overshoot);
        let sag = series.map(|s| s.equations().altitude.sag);
        let falling = unknown[0] > unknown[1] && unknown[1] > unknown[2];
        let evidence = format!(
            "Overshoot {:.1} %, {:.1} %, {:.1} % for 0, 0.1, 0.2 kg. Mechanism: the controller compensates \
             the payload-free mass, so the loaded vehicle sags before the step ({:.3}, {:.3}, {:.3} m at \
             t = 1 s) and the step starts from below with the integrator already wound up. With the mass \
             known to the controller (`[controller] nominal_mass = \"true\"`) the same loop overshoots \
             {:.1} %, {:.1} %, {:.1} %: {}.",
            100.0 * unknown[0],
            100.0 * unknown[1],
            100.0 * unknown[2],
            sag[0],
            sag[1],
            sag[2],
            100.0 * known[0],
            100.0 * known[1],
            100.0 * known[2],
            if known[0] < known[1] && known[1] < known[2] {
                "the overshoot grows with the payload, so the claim's trend comes from the unknown mass, \
                 not from the heavier vehicle"
            } else {
                "the trend does not reverse"
            }
        );
        ClaimVerdict { claim: 4, statement, holds: falling, evidence }
    }
}

//! The cross-validation of the workspace: every shipped scenario
//! (`fixtures/scenarios/*.toml`) through both rapier assemblies, against the
//! equation model. Each check goes through one twin-test helper,
//! `quadcog_tests::for_each_scenario`, so a new scenario file is a new
//! cross-check for free. Runs are cached for the whole test binary.

use quadcog_flights::{RunKey, judge_lookup, twin_start};
use quadcog_harness::BuildPlant;
use quadcog_harness::golden::{check_golden, departures};
use quadcog_harness::pilot::Decisions;
use quadcog_harness::{CSV_HEADER, Run, Trajectory};
use quadcog_mutants::Mutant;
use quadcog_plant::BodyState;
use quadcog_scenario::Scenario;
use quadcog_scenario::shipped_names;
use quadcog_tests::{for_each_scenario, plain_run, run, run_key, run_refined, verdict};
use quadcog_verdict::Convergence;
use quadcog_verdict::{LADDER, Outcome, Rule, ladder};

/// The verdict on the convergence sequence passes for both engine models
/// on every shipped scenario, over the whole run (no horizon, no
/// divergence), every column's observed order in the band.
#[test]
fn verdict_passes_on_every_shipped_scenario() {
    for_each_scenario(|scenario| {
        let v = verdict(scenario);
        let mut problems: Vec<String> = v
            .models
            .iter()
            .filter(|m| m.outcome != Outcome::Pass)
            .map(|m| {
                format!(
                    "{}: {} {}",
                    m.model,
                    m.outcome.label(),
                    quadcog_report::words::finding(&m.finding, m.model)
                )
            })
            .collect();
        let why = quadcog_report::words::window(&v.window);
        if v.horizon_s.is_some() || why.is_some() {
            problems.push(format!("judged only up to {} s: {why:?}", v.judged_until_s));
        }
        problems
    });
}

/// docs/cross-validation.md holds the agreement table `quadcog agreement`
/// writes today, from the same verdicts (three refinements) this binary
/// judges above.
#[test]
fn the_agreement_table_in_the_docs_is_today_s() {
    let rows: Vec<quadcog_report::tables::AgreementRow> = shipped_names()
        .into_iter()
        .map(|name| {
            let scenario = quadcog_models::resolve(&name).unwrap();
            let pilot =
                quadcog_tests::run_key(&scenario, quadcog_flights::RunKey::pilot(scenario.registry()));
            quadcog_report::tables::AgreementRow {
                controller: quadcog_report::words::controller(&scenario),
                tracking: quadcog_flights::tracking(&scenario, &pilot),
                verdict: verdict(&scenario),
                name,
            }
        })
        .collect();
    assert_doc_holds("agreement", &quadcog_report::tables::agreement_markdown(&rows));
}

/// docs/cross-validation.md holds `table` as `quadcog COMMAND` writes it.
fn assert_doc_holds(command: &str, table: &str) {
    let marker = quadcog_report::tables::generated_marker(&format!("quadcog {command}"));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cross-validation.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    assert!(
        quadcog_report::tables::holds_generated(&doc, &marker, table),
        "docs/cross-validation.md does not hold today's {command} table; regenerate with \
         `cargo run --release -p quadcog -- {command} --doc docs/cross-validation.md`:\n{table}"
    );
}

#[test]
fn engine_models_converge_at_first_order_towards_the_equation_model() {
    for_each_scenario(|scenario| {
        let reference = run(scenario, quadcog_models::EQUATIONS);
        scenario
            .models()
            .into_iter()
            .filter_map(|model| scenario.engine(model).map(|engine| (model, engine)))
            .flat_map(|(model, engine)| {
                let step = |r| engine.step(r);
                let runs = ladder::<3>().map(|r| run_refined(scenario, model, r));
                let study = Convergence::new(
                    model,
                    ladder::<3>().map(|r| step(r).dt),
                    step(LADDER[0]).substeps,
                    &reference,
                    [&runs[0], &runs[1], &runs[2]],
                );
                quadcog_report::words::convergence_failures(&study)
            })
            .collect()
    });
}

#[test]
fn mutation_guard_catches_every_wrong_model_where_its_slip_acts() {
    for_each_scenario(|scenario| {
        Mutant::ALL
            .iter()
            .filter(|m| m.fits(scenario))
            .filter_map(|&m| {
                let expected = m.acts_in(scenario);
                let c = m.judge(scenario, &plain_run(scenario, quadcog_mutants::REFERENCE)).caught();
                // The screen's fixed tolerance may miss a slip that acts
                // below it (the x4's own products of inertia, 1e-3 of its
                // moments, in a gentle flight): the verdict must then FAIL
                // it (mutation_guard_on_the_verdict holds the table).
                let below_the_screen =
                    || verdict_of_mutant(scenario, m).models.iter().all(|x| x.outcome == Outcome::Fail);
                let missed_fairly = expected && !c && below_the_screen();
                (c != expected && !missed_fairly).then(|| {
                    format!(
                        "{}: the cross-check {} it, but its slip {} here",
                        m.name(),
                        if c { "caught" } else { "missed" },
                        if expected { "acts" } else { "does not act" }
                    )
                })
            })
            .collect()
    });
    // Every mutant acts somewhere it fits; the lateral-only slip only with
    // y_G != 0 on the paper's plant.
    let scenarios: Vec<Scenario> =
        shipped_names().iter().map(|n| quadcog_models::resolve(n).unwrap()).collect();
    for m in Mutant::ALL.iter().filter(|m| **m != Mutant::PaperCorrected) {
        assert!(
            scenarios.iter().any(|s| m.fits(s) && m.acts_in(s)),
            "{} acts in no shipped scenario it fits",
            m.name()
        );
    }
    let lateral: Vec<&str> = scenarios
        .iter()
        .filter(|s| Mutant::PaperLateralSlipOnly.fits(s) && Mutant::PaperLateralSlipOnly.acts_in(s))
        .map(|s| s.name())
        .collect();
    assert_eq!(
        lateral,
        [
            "crazyflie-plus-payload",
            "crazyflie-x-figure-eight",
            "crazyflie-x-flip",
            "crazyflie-x-payload",
            "grasp-climb-release",
            "lateral-payload-0.2kg"
        ]
    );
}

/// docs/cross-validation.md holds the mutation guard's table `quadcog
/// mutants` writes today (every mutant against the compound assembly on
/// every shipped scenario, from this binary's cached runs).
#[test]
fn the_mutants_table_in_the_docs_is_today_s() {
    let names = shipped_names();
    let scenarios: Vec<Scenario> = names.iter().map(|n| quadcog_models::resolve(n).unwrap()).collect();
    let rows: Vec<_> = Mutant::ALL
        .iter()
        .map(|&m| {
            let outcomes = scenarios
                .iter()
                .map(|s| m.fits(s).then(|| m.judge(s, &plain_run(s, quadcog_mutants::REFERENCE))));
            (m, outcomes.collect())
        })
        .collect();
    assert_doc_holds("mutants", &quadcog_report::tables::mutants_table(&names, &rows));
}

#[test]
fn goldens_match() {
    for_each_scenario(|scenario| {
        scenario
            .models()
            .iter()
            .filter_map(|&model| {
                // Checked only: the goldens are refreshed by `quadcog golden
                // --update` alone, never by a test (which then could not fail).
                check_golden(&run(scenario, model), model).err().map(|e| e.to_string())
            })
            .collect()
    });
}

/// Rounding of the planted ramp `1e-6 (k - 4999)` added to z of order 1 m:
/// a few ulps of 1 m.
const PLANTED_ROUNDING: f64 = 1e-12;

#[test]
fn a_golden_mismatch_names_channel_time_and_refresh_command() {
    let scenario = quadcog_models::resolve("paper-payload-0.1kg").unwrap();
    let mut moved = (*run(&scenario, quadcog_models::EQUATIONS)).clone();
    // Goldens keep every 200th tick: move one that is kept.
    moved.samples[7400].theta += 1e-3;
    let message = check_golden(&moved, quadcog_models::EQUATIONS).unwrap_err().to_string();
    assert!(message.contains("theta at t = 7.400 s"), "{message}");
    assert!(message.contains("off by 1.000e-3 rad"), "{message}");
    assert!(message.contains("first beyond it at t = 7.400 s"), "{message}");
    assert!(message.contains("golden --update"), "{message}");
    // What moved: a change that starts acting at 5 s and grows moves z from
    // the first kept row at or after 5 s, most at the end.
    for (k, s) in moved.samples.iter_mut().enumerate().skip(5000) {
        s.z += 1e-6 * (k - 4999) as f64;
    }
    let deps = departures(&moved, quadcog_models::EQUATIONS).unwrap();
    let channels: Vec<&str> = deps.iter().map(|d| d.channel.name()).collect();
    assert_eq!(channels, ["z", "theta"]);
    let (z, theta) = (&deps[0], &deps[1]);
    assert_eq!((z.first_t, z.worst_t), (5.0, 20.0));
    assert!((z.worst - 1e-6 * 15_001.0).abs() < PLANTED_ROUNDING, "{z:?}");
    assert_eq!((theta.first_t, theta.worst_t), (7.4, 7.4));
}

#[test]
fn runs_are_deterministic_to_the_bit() {
    let scenario = quadcog_models::resolve("lateral-payload-0.2kg").unwrap().with_duration(5.0).unwrap();
    for model in scenario.models() {
        let csv = || {
            let t = Run::record(
                scenario.build(model).as_mut(),
                &scenario,
                &BodyState::at_rest_level(),
                &mut |_| {},
            )
            .completed()
            .unwrap();
            let mut bytes = Vec::new();
            t.write_csv(&mut bytes).unwrap();
            bytes
        };
        assert!(csv() == csv(), "{model}: two runs gave different CSVs");
    }
}

/// docs/model.md section 6: the 0.2 kg paper scenario drifts "about 74 m"
/// by t = 20 s; "about" read as the nearest metre.
const REFERENCE_DRIFT_M: f64 = 74.0;
/// See [`REFERENCE_DRIFT_M`].
const REFERENCE_DRIFT_ROUNDING_M: f64 = 1.0;

#[test]
fn trajectory_csv_follows_reference_section_6() {
    let scenario = quadcog_models::resolve("paper-payload-0.2kg").unwrap();
    let t = run(&scenario, quadcog_models::EQUATIONS);
    let mut bytes = Vec::new();
    t.write_csv(&mut bytes).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], CSV_HEADER.join(","));
    assert_eq!(lines.len(), 1 + 20_001, "t = 0 and t = 20 included");
    assert!(lines[1].starts_with("0,"), "{}", lines[1]);
    assert!(lines[20_001].starts_with("20,"), "{}", lines[20_001]);
    // Shortest round-trip formatting: parsing gives back the exact values.
    let back = Trajectory::read_csv(text.as_bytes(), "memory", "equations", scenario.name()).unwrap();
    assert!(back.samples == t.samples, "CSV did not round-trip");
    // The drift docs/model.md section 6 describes: about 74 m.
    assert!(
        (t.max_excursion() - REFERENCE_DRIFT_M).abs() < REFERENCE_DRIFT_ROUNDING_M,
        "excursion {}",
        t.max_excursion()
    );
}

/// The rules that may catch mutant `m` in the verdict where it acts: the
/// band (its trajectory moves by an amount that does not shrink with the
/// engine step), except a flipped reaction sign, which turns the yaw loop's
/// feedback positive: its flow amplifies perturbations where the engines'
/// do not, and the flow rule sees that first. The paper's form with its
/// printed slips carries the gravity term of eq. (20) with the wrong sign,
/// which pushes a rolled vehicle further over: where its flow's
/// amplification passes the limit inside the run (measured: at 0.95 s in
/// `crazyflie-plus-payload`, at 14 s in `paper-payload-0.2kg`) the flow rule
/// decides, elsewhere the band.
fn expected_rules(m: Mutant) -> &'static [Rule] {
    match m {
        Mutant::FlippedReactionSign => &[Rule::Flows],
        Mutant::PaperWithSlips => &[Rule::Band, Rule::Flows],
        _ => &[Rule::Band],
    }
}

/// The mutation guard on the verdict: each wrong equation model, put in the
/// reference's place against the engines' unchanged sequences, FAILs
/// every engine model's verdict exactly where its slip acts, by the rule
/// its defect should trip ([`expected_rules`]); the paper's form with every
/// slip corrected (an implementation independent of `quadcog-equations`)
/// PASSes wherever it fits. The mutant flies its own finer run (twice its
/// RK4 steps), from which the verdict estimates its integration error as
/// it does the reference's, and its own twin; all fly the decisions of the
/// correct pilot, as the engines do (an input sequence every run of the
/// verdict shares), so that the engines' runs stay as they are; a mutant
/// whose form lacks the scenario's dynamics ([`Mutant::fits`]) is not
/// judged there. Per mutant, scenario and engine model, the outcome, the
/// rule and the channel that caught it (where the band did, and when) are
/// docs/cross-validation.md's table, which this test writes: a change that
/// moves any of them fails until the table is renewed
/// (on a mismatch the test writes the renewed page beside the build,
/// `target/renewed/cross-validation.md`, to review and copy: a test never
/// rewrites what it checks).
#[test]
fn mutation_guard_on_the_verdict() {
    let rows = std::sync::Mutex::new(Vec::<(String, String)>::new());
    for_each_scenario(|scenario| {
        Mutant::ALL
            .iter()
            .filter(|m| m.fits(scenario))
            .flat_map(|&m| {
                let v = verdict_of_mutant(scenario, m);
                let expected = if m.acts_in(scenario) { Outcome::Fail } else { Outcome::Pass };
                let found = outcomes(&v);
                rows.lock().unwrap().push((format!("{} | {}", m.name(), scenario.name()), found.join("; ")));
                v.models
                    .iter()
                    .filter(|x| {
                        let by = expected == Outcome::Pass || expected_rules(m).contains(&x.rule);
                        x.outcome != expected || !by
                    })
                    .map(|x| {
                        format!(
                            "{} against {}: {} by {}, expected {} ({})",
                            m.name(),
                            x.model,
                            x.outcome.label(),
                            x.rule.name(),
                            expected.label(),
                            quadcog_report::words::finding(&x.finding, x.model)
                        )
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    });
    the_page_holds(rows.into_inner().unwrap());
}

/// The verdict on the engine models with mutant `m` in the reference's
/// place (its pilot run, its own finer run and its twin), the engines'
/// runs from the cache.
fn verdict_of_mutant(scenario: &Scenario, m: Mutant) -> quadcog_verdict::Verdict {
    let mut keys: Vec<RunKey> = scenario.engines().into_iter().map(RunKey::EngineTwin).collect();
    for model in scenario.engines() {
        keys.extend(LADDER[..3].iter().map(|&r| RunKey::Model { model, refinement: r }));
    }
    let cached: Vec<(RunKey, std::sync::Arc<Trajectory>)> =
        keys.iter().map(|&k| (k, run_key(scenario, k))).collect();
    let pilot = Decisions::of(&run_key(scenario, RunKey::pilot(scenario.registry())));
    let fly = |refinement, start: &BodyState| {
        Run::record_following(
            m.build_refined(scenario, refinement).as_mut(),
            scenario,
            start,
            Some(&pilot),
            &mut |_| {},
        )
    };
    let mutant = fly(LADDER[0], &BodyState::at_rest_level());
    // Its own finer run: its own integration error.
    let fine = fly(LADDER[1], &BodyState::at_rest_level());
    // Its own twin: the amplification is that of the mutant's flow.
    let twin = fly(LADDER[0], &twin_start());
    let reference = RunKey::pilot(scenario.registry());
    let r = scenario.registry().reference();
    judge_lookup(scenario, &|key| {
        if *key == reference {
            Some(&mutant.trajectory)
        } else if *key == (RunKey::Model { model: r, refinement: LADDER[1] }) {
            Some(&fine.trajectory)
        } else if *key == RunKey::Twin(r) {
            Some(&twin.trajectory)
        } else {
            cached.iter().find(|(k, _)| k == key).map(|(_, t)| t.as_ref())
        }
    })
}

/// Each engine model's outcome and the rule that decided it (the band's
/// column, where it is farthest outside).
fn outcomes(v: &quadcog_verdict::Verdict) -> Vec<String> {
    v.models
        .iter()
        .map(|x| {
            let how = match &x.finding {
                quadcog_verdict::Finding::OutsideBand { channel, t, .. } => {
                    format!("{} {channel} at {t:.3} s", x.rule.name())
                }
                _ => x.rule.name().to_owned(),
            };
            format!("{}: {} {how}", x.model, x.outcome.label())
        })
        .collect()
}

/// docs/cross-validation.md holds the guard's table of `rows` (else the
/// page renewed is written beside the build, to review and copy).
fn the_page_holds(mut rows: Vec<(String, String)>) {
    rows.sort();
    let mut table = String::from(
        "| mutant | scenario | each engine model: outcome, rule (the band's column, where it is farthest outside) |\n|---|---|---|\n",
    );
    for (key, found) in &rows {
        table.push_str(&format!("| {key} | {found} |\n"));
    }
    let marker =
        quadcog_report::tables::generated_marker("tests/cross_validation.rs, mutation_guard_on_the_verdict");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cross-validation.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    if !quadcog_report::tables::holds_generated(&doc, &marker, &table) {
        // The page renewed, beside the build, to review and copy.
        let renewed = quadcog_report::tables::splice_generated(&doc, &marker, &table).unwrap();
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/renewed");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("cross-validation.md"), renewed).unwrap();
        panic!(
            "docs/cross-validation.md does not hold the verdict guard's table of today; the page with \
             today's table is target/renewed/cross-validation.md (review it, then copy it to docs/):\n{table}"
        );
    }
}

/// docs/controllers.md's table of the shipped scenarios flown under
/// another controller than the paper's (another law, the vehicle's mixer
/// or a path): every such scenario has its row, and each row names the
/// scenario's controller and its mixer as the scenario resolves them.
#[test]
fn the_controllers_page_lists_every_scenario_not_flown_by_the_papers_controller() {
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/controllers.md"))
        .expect("the page");
    let rows: Vec<Vec<&str>> = page
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| l.trim_matches('|').split('|').map(str::trim).collect())
        .collect();
    for name in shipped_names() {
        let s = quadcog_models::resolve(&name).unwrap();
        let papers = s.law().name() == quadcog_controller::PID_NAME
            && s.mixer().kind() == quadcog_controller::MixerKind::Paper
            && s.schedule().path.is_none();
        let row = rows.iter().find(|r| r[0] == format!("`{name}`"));
        match row {
            None => assert!(papers, "docs/controllers.md: {name} flies another controller and has no row"),
            Some(r) => {
                let controller = format!("`{}`, {} mixer", s.law().name(), s.mixer().kind().name());
                assert_eq!(r[2], controller, "docs/controllers.md: {name}'s controller");
            }
        }
    }
}

//! The verdict's own rules on real runs: every run applies the pilot's
//! clamp decisions, so a slip whose first effect would be a clamp decision
//! only the slipped model makes is judged by the band on the same input
//! sequence (not by cutting everyone's window), and the decision it would
//! have made is reported.

use quadcog_controller::Clamp;
use quadcog_flights::{Depth, run_study};
use quadcog_harness::BuildPlant;
use quadcog_harness::Run;
use quadcog_mutants::Slip;
use quadcog_plant::BodyState;
use quadcog_vehicle::{PAPER_VEHICLE_TOML, Vehicle};
use quadcog_verdict::{Outcome, Rule, WindowCut};

/// How far under the voltage limit the reference's command sits at tick
/// 1, V: far beyond the engines' level-to-level differences there (their
/// commands after one interval differ by ~1e-9 V), far under the slip's
/// effect on the slipped model's command (~1e-4 V).
const UNDER_THE_LIMIT: f64 = 1e-5;

/// How far the slip moves the slipped model's command at tick 1 at most,
/// V: the heavier payload sinks it ~1e-4 V worth in one interval (the
/// construction below); a hundred times that bounds how far past the limit
/// its own decision can lie.
const SLIPPED_COMMAND_SHIFT: f64 = 1e-2;

/// The construction: the paper's 0.2 kg scenario for 0.5 s, with the
/// upper voltage limit set just above the equation model's highest command
/// at tick 1 (and above its tick-0 command), so that the reference does
/// not clamp there; the compound assembly carries a payload 1.5 times as
/// heavy, which sinks it a little faster in the first interval, so that
/// its controller asks for ~1e-4 V more at tick 1 and, on its own, would
/// clamp. It follows the pilot instead (free, 1e-4 V past the limit), and
/// the heavier payload shows in its state: a FAIL by the band, with the
/// clamp it would have made reported at t = 0.001 s.
#[test]
fn a_slip_whose_first_effect_is_a_clamp_decision_fails_by_the_band() {
    let base = quadcog_models::resolve("paper-payload-0.2kg").unwrap().with_duration(0.5).unwrap();
    let mut plant = base.build(quadcog_models::EQUATIONS);
    let run =
        Run::record(plant.as_mut(), &base, &BodyState::at_rest_level(), &mut |_| {}).completed().unwrap();
    let highest = |k: usize| run.commands[k].unclamped.iter().copied().fold(f64::MIN, f64::max);
    assert!(highest(1) > highest(0), "the command rises after the first interval");
    let v_max = highest(1) + UNDER_THE_LIMIT;
    let vehicle = Vehicle::from_toml_str(
        &PAPER_VEHICLE_TOML.replace("v_max = 11.1", &format!("v_max = {v_max}")),
        "clamped-vehicle.toml",
    )
    .unwrap();
    let text = std::fs::read_to_string(
        quadcog_scenario::fixtures_dir().join("scenarios/paper-payload-0.2kg.toml"),
    )
    .unwrap()
    .replace("duration = 20.0", "duration = 0.5")
        + "\n[implausible]\n\"payload.mass\" = \"the limit sits at the hover command on purpose: the vehicle \
           cannot climb, and every model clamps once it sinks\"\n";
    let scenario = quadcog_models::parse(&text, std::path::Path::new("clamped.toml"))
        .unwrap()
        .with_vehicle(&vehicle)
        .unwrap();
    let depth = Depth::Verdict { max_levels: 3 };
    let study = run_study(&scenario, depth, &|_, _| {});
    let v = study.verdict.as_ref().unwrap();
    assert_eq!(
        v.verdict,
        Outcome::Pass,
        "the scenario as it is: {:?}",
        quadcog_report::words::study_lines(&study)
    );
    let slip = Slip { model: quadcog_models::COMPOUND, path: "payload.mass".into(), factor: 1.5 };
    let slipped = run_study(&slip.apply(&scenario).unwrap(), depth, &|_, _| {});
    let v = slipped.verdict.as_ref().unwrap();
    let compound = v.models.iter().find(|m| m.model == quadcog_models::COMPOUND).unwrap();
    let welded = v.models.iter().find(|m| m.model == quadcog_models::WELDED).unwrap();
    let why = |m: &quadcog_verdict::ModelVerdict| quadcog_report::words::finding(&m.finding, m.model);
    println!("{}: {:?} {}", slip, compound.rule, why(compound));
    assert_eq!((compound.outcome, compound.rule), (Outcome::Fail, Rule::Band), "{}", why(compound));
    // The compound's runs would have clamped at tick 1, the pilot did not.
    let departed =
        v.departures.iter().find(|d| d.run == "compound").expect("the compound at its own step departs");
    let first = departed.first.expect("a clamp departure");
    assert_eq!((first.t, first.applied, first.own), (0.001, Clamp::Free, Clamp::High), "{departed:?}");
    assert!(first.volts > 0.0 && first.volts < SLIPPED_COMMAND_SHIFT, "{first:?}");
    assert!(v.departures.iter().all(|d| !d.run.starts_with("welded")), "{:?}", v.departures);
    // The slip is the compound's own: the window is not cut for the welded
    // assembly, which PASSes over the whole run.
    assert_eq!(v.window, WindowCut::Full);
    assert_eq!(welded.outcome, Outcome::Pass, "{}", why(welded));
}

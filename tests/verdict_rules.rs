//! The verdict's own rules on real runs: a slip whose first effect is a
//! clamp decision that only the slipped model makes FAILs that model by
//! the clamp rule (not by the band, not by cutting everyone's window).

use quadcog_harness::scenario::ParsedScenario;
use quadcog_harness::study::{Depth, run_study};
use quadcog_harness::verdict::{Outcome, Rule, WindowCut};
use quadcog_harness::{ModelKind, Run, Scenario, Slip};
use quadcog_plant::BodyState;
use quadcog_vehicle::{PAPER_VEHICLE_TOML, Vehicle};

/// How far under the voltage limit the reference's command sits at tick
/// 1, V: far beyond the engines' tie margin there (their levels' commands
/// after one interval differ by ~1e-9 V), far under the slip's effect on
/// the slipped model's command (~1e-4 V).
const UNDER_THE_LIMIT: f64 = 1e-5;

/// The construction: the paper's 0.2 kg scenario for 0.5 s, with the
/// upper voltage limit set just above the equation model's highest command
/// at tick 1 (and above its tick-0 command), so that the reference does
/// not clamp there; the compound assembly carries a payload 1.5 times as
/// heavy, which sinks it a little faster in the first interval, so that
/// its controller asks for ~1e-4 V more at tick 1 and clamps. Nothing
/// before tick 1 can show the slip (every model starts from the same
/// state), so the band has nothing to catch: the clamp rule must.
#[test]
fn a_slip_first_seen_through_a_clamp_decision_fails_by_the_clamp_rule() {
    let base = Scenario::resolve("paper-payload-0.2kg").unwrap().with_duration(0.5).unwrap();
    let mut plant = ModelKind::Equations.build(&base);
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
        quadcog_harness::scenario::fixtures_dir().join("scenarios/paper-payload-0.2kg.toml"),
    )
    .unwrap()
    .replace("duration = 20.0", "duration = 0.5")
        + "\n[implausible]\n\"payload.mass\" = \"the limit sits at the hover command on purpose: the vehicle \
           cannot climb, and every model clamps once it sinks\"\n";
    let scenario = ParsedScenario::parse(&text, std::path::Path::new("clamped.toml"))
        .unwrap()
        .with_vehicle(&vehicle)
        .unwrap();
    let depth = Depth::Verdict { max_levels: 3 };
    let study = run_study(&scenario, depth, &|_, _| {});
    let v = study.verdict.as_ref().unwrap();
    assert_eq!(v.verdict, Outcome::Pass, "the scenario as it is: {:?}", study.verdicts());
    let slip = Slip { model: ModelKind::Compound, path: "payload.mass".into(), factor: 1.5 };
    let slipped = run_study(&scenario.with_slip(&slip).unwrap(), depth, &|_, _| {});
    let v = slipped.verdict.as_ref().unwrap();
    let compound = v.models.iter().find(|m| m.model == ModelKind::Compound).unwrap();
    let welded = v.models.iter().find(|m| m.model == ModelKind::Welded).unwrap();
    println!("{}: {:?} {}", slip, compound.rule, compound.reason);
    assert_eq!((compound.outcome, compound.rule), (Outcome::Fail, Rule::Clamp), "{}", compound.reason);
    assert!(compound.reason.contains("t = 0.001 s"), "{}", compound.reason);
    // The slip is the compound's own: the window is not cut for the welded
    // assembly, which PASSes over the whole run.
    assert_eq!(v.window, WindowCut::Full);
    assert_eq!(welded.outcome, Outcome::Pass, "{}", welded.reason);
}

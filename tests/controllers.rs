//! The shipped scenarios of the geometric controller (docs/controllers.md):
//! a 1e-5 slip of one rotor's joint in one engine model FAILs under it, as
//! it does under the paper's PID, on every one of them.

use quadcog_flights::{Depth, run_study};
use quadcog_scenario::shipped_names;
use quadcog_verdict::Outcome;

/// The slip: rotor 1's joint 1e-5 of its x further out in the compound
/// assembly (2.9e-6 m on the paper vehicle, 2.8e-7 m on the Crazyflie,
/// 1.4e-6 m on the x4); docs/power.md: every 1e-6 slip of a listed number
/// FAILs on every shipped scenario of the PID.
const SLIP: &str = "compound:rotor.1.joint.0=1.00001";

#[test]
fn a_model_slip_fails_under_the_geometric_controller() {
    let geometric: Vec<_> = shipped_names()
        .into_iter()
        .map(|n| quadcog_models::resolve(&n).unwrap())
        .filter(|s| s.law().name() == quadcog_controller::GEOMETRIC_NAME)
        .collect();
    assert_eq!(geometric.len(), 3, "the three shipped scenarios of the geometric controller");
    for scenario in &geometric {
        let slip = quadcog_mutants::Slip::parse_in(SLIP, scenario.registry()).expect("a slip");
        let study =
            run_study(&slip.apply(scenario).expect("applies"), Depth::Verdict { max_levels: 3 }, &|_, _| {});
        let lines = quadcog_report::words::study_lines(&study);
        assert_eq!(study.outcome(), Outcome::Fail, "{}: {SLIP} passes: {lines:?}", scenario.name());
    }
}

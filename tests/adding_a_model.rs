//! The example of `docs/adding-a-model.md`, run in the suite: a third engine
//! registered at run time gets the verdict, the report and the golden diff
//! without any other crate changing, and its deliberately wrong variant
//! FAILs.

#[path = "../examples/adding_a_model.rs"]
mod adding_a_model;

use quadcog_registry::ModelKind;
use quadcog_verdict::Outcome;

/// Seconds of the paper's scenario the example judges: the step at 1 s and
/// the roll doublet from 3 s are inside (the doublet's first tick).
const SECONDS: f64 = 3.0;

#[test]
fn a_model_registered_at_run_time_is_judged_reported_and_diffed() {
    let out = std::env::temp_dir().join(format!("quadcog-adding-a-model-{}", std::process::id()));
    let found = adding_a_model::run(&out, SECONDS).expect("the example runs");
    let verdict = found.study.verdict.as_ref().expect("the verdict ran");
    for m in &verdict.models {
        println!(
            "{} {}: {}",
            m.outcome.label(),
            m.model,
            quadcog_report::words::finding(&m.finding, m.model)
        );
    }
    let outcome = |k: ModelKind| verdict.models.iter().find(|m| m.model == k).expect("judged");
    // Every engine is judged, the new ones included.
    assert_eq!(verdict.models.len(), found.registry.engines().len());
    assert_eq!(found.registry.engines().len(), 4, "compound, welded, euler, euler-thrust-slip");
    for m in [quadcog_models::COMPOUND, quadcog_models::WELDED, found.euler] {
        assert_eq!(outcome(m).outcome, Outcome::Pass, "{m}: {:?}", outcome(m).finding);
    }
    let wrong = outcome(found.wrong);
    let reason = quadcog_report::words::finding(&wrong.finding, wrong.model);
    assert_eq!(wrong.outcome, Outcome::Fail, "{reason}");
    assert!(reason.contains("exceeds its band"), "caught by the band: {reason}");
    // The report has the new models' sections and figures.
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    assert!(report.contains("euler-thrust-slip"), "the report names the wrong variant");
    assert!(found.files.iter().any(|f| f.ends_with("golden-diff.md")));
    // What moved: the thrust slip moves z (and more) away from the golden.
    assert!(
        found.moved.departures.iter().any(|d| d.channel == quadcog_harness::Channel::Z),
        "z departs from the golden: {:?}",
        found.moved.departures.iter().map(|d| d.channel.name()).collect::<Vec<_>>()
    );
    // The new model's settings section is read from scenario files.
    let dir = quadcog_scenario::fixtures_dir().join("scenarios");
    let text = std::fs::read_to_string(dir.join("paper-payload-0.2kg.toml")).expect("shipped scenario");
    let origin = dir.join("edited.toml");
    let with = |section: &str| {
        quadcog_scenario::ParsedScenario::parse_in(
            &format!("{text}\n[integration.euler]\n{section}\n"),
            &origin,
            &found.registry,
        )
    };
    assert!(with("engine_dt = 5e-5").is_ok());
    let err = with("engine_dt = -1.0").expect_err("a negative step");
    assert!(err.to_string().contains("integration.euler.engine_dt"), "{err}");
    // The built-in registry does not know it: there is no global.
    let err = quadcog_models::parse(&format!("{text}\n[integration.euler]\nengine_dt = 5e-5\n"), &origin)
        .expect_err("the built-in models have no euler");
    assert!(err.to_string().contains("integration.euler: names no model"), "{err}");
    let _ = quadcog_models::resolve("paper-payload-0.2kg").expect("still resolves");
    let _ = std::fs::remove_dir_all(&out);
}

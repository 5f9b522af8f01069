//! The detection power (`quadcog power`) measured by the band: on a short
//! scenario every model catches a small slip of the centre's mass, each
//! catch names the rule that made it, and a scenario whose unslipped
//! verdict does not PASS is refused rather than measured.

use quadcog_mutants::Slip;
use quadcog_mutants::power::{Found, PowerError, measure, standard_probes};
use quadcog_report::tables::{generated_marker, holds_generated, power_command, power_markdown};
use quadcog_verdict::Rule;

/// Long enough for the altitude step at 1 s to move the vehicle, where a
/// mass slip acts (the weight against the thrust), for a second: every
/// model catches 1e-9 there as over 3 s (measured; 2 s cost two thirds,
/// about 20 s of CI).
const SECONDS: f64 = 2.0;

/// The largest decade a 1e-x slip of the centre's mass may be caught at and
/// still show the band's power: the band is about 1e-9 of a channel's
/// scale, so 1e-6 is a hundred-fold margin.
const WEAKEST_DECADE: i32 = -6;

#[test]
fn every_model_catches_a_small_mass_slip_by_the_band() {
    let s = quadcog_models::resolve("hover-no-payload").unwrap().with_duration(SECONDS).unwrap();
    let probes: Vec<_> = standard_probes(&s).into_iter().filter(|p| p.path == "part.centre.mass").collect();
    assert_eq!(probes.len(), 1);
    let rows = measure(&s, &probes, &|_, _| {}).expect("the unslipped verdict passes");
    let found = &rows[0].found;
    assert_eq!(found.iter().map(|f| f.0).collect::<Vec<_>>(), s.models());
    for (model, f, rule) in found {
        println!("{model}: {} by {rule:?}", f.label());
        match f {
            Found::CaughtAt(d) => assert!(*d <= WEAKEST_DECADE, "{model}: caught only at 1e{d}"),
            other => panic!("{model}: {other:?}"),
        }
        assert_eq!(*rule, Some(Rule::Band), "{model}: caught by {rule:?}, not by the band");
    }
    // docs/cross-validation.md holds this very table, as the command that
    // writes it names it.
    let command = power_command("hover-no-payload", Some(SECONDS), Some("part.centre.mass"));
    let table = power_markdown(s.name(), &rows);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cross-validation.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    assert!(
        holds_generated(&doc, &generated_marker(&command), &table),
        "docs/cross-validation.md does not hold today's table; regenerate with \
         `cargo run --release -p quadcog -- {} --doc docs/cross-validation.md`:\n{table}",
        command.trim_start_matches("quadcog ")
    );
}

#[test]
fn a_scenario_whose_unslipped_verdict_fails_is_refused() {
    let s = quadcog_models::resolve("hover-no-payload").unwrap().with_duration(SECONDS).unwrap();
    let wrong = Slip::parse_in("compound:part.centre.mass=1.01", s.registry()).unwrap().apply(&s).unwrap();
    let probes = standard_probes(&wrong);
    match measure(&wrong, &probes[..1], &|_, _| {}) {
        Err(PowerError::Baseline { outcome, reason, .. }) => {
            assert_eq!(outcome, "FAIL");
            assert!(reason.contains("compound"), "{reason}");
        }
        Err(e @ PowerError::Engine(_)) => panic!("no outside engine flies here: {e}"),
        Ok(rows) => panic!("measured on a failing baseline: {rows:?}"),
    }
}

//! Numbers on the command line.

use super::*;

/// Cases a template of the arguments fuzz draws: each a process that
/// refuses in microseconds or flies at most `--max-steps 1e5` steps.
pub(crate) const ARGUMENT_CASES: u32 = 60;

/// A count on the command line: ordinary, edge or absurd.
pub(crate) fn count() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (0u32..6).prop_map(|n| n.to_string()),
        1 => proptest::sample::select(vec!["-1", "1e300", "18446744073709551615", "4294967296", "nan", "x", ""])
            .prop_map(str::to_owned),
    ]
}

/// The arguments of one command with its numbers drawn (`--flag=value`,
/// so that a negative number reaches the command, not clap's flag
/// parser), one per line; `OUT` stands for the case's output folder.
pub(crate) fn arguments() -> impl Strategy<Value = String> {
    // Mostly what a flight takes (a mass, a short time, a budget), else
    // any number: a case that flies reaches what follows the checks.
    let usual = |lo: f64, hi: f64| prop_oneof![3 => (lo..hi).prop_map(|x| format!("{x:?}")), 1 => number()];
    let grid =
        move || (usual(0.0, 0.5), usual(0.0, 0.5), count()).prop_map(|(a, b, n)| format!("{a}:{b}:{n}"));
    prop_oneof![
        (grid(), usual(-0.2, 0.2), usual(-0.2, 0.2), usual(-0.2, 0.2)).prop_map(|(mass, x, y, z)| {
            format!(
                "sweep\n--scenario=hover-no-payload\n--mass={mass}\n--x={x}\n--y={y}\n--z={z}\n--max-steps=1e5\n--out=OUT"
            )
        }),
        (grid(), usual(-0.2, 0.2), usual(-0.2, 0.2), usual(-0.2, 0.2)).prop_map(|(mass, x, y, z)| {
            format!("linearise\n--scenario=hover-no-payload\n--mass={mass}\n--position\n{x}\n{y}\n{z}\n--max-steps=1e5")
        }),
        (usual(0.001, 0.02), usual(0.5, 2.0)).prop_map(|(duration, factor)| {
            format!(
                "compare\nhover-no-payload\n--quick\n--duration={duration}\n--slip=compound:part.centre.mass={factor}\n--max-steps=1e5\n--out=OUT"
            )
        }),
        (count(), usual(10.0, 1000.0), usual(1e3, 1e6)).prop_map(|(every, max_duration, max_steps)| {
            format!(
                "run\nhover-no-payload\n--model=equations\n--every={every}\n--max-duration={max_duration}\n--max-steps={max_steps}\n--out=OUT"
            )
        }),
    ]
}

/// Issue 43, item 3: the next panic reachable from a number on the
/// command line (`linearise --position 1e300 0 0` and `--mass 0:1e300:3`
/// were two). Every drawn command line ends in a result (exit 0, or 1 for
/// a slipped screen's FAIL) or one short line, exit 2; nothing outside
/// `out/`, no temporary file, no lock.
#[test]
pub(crate) fn numbers_on_the_command_line_reach_a_result_or_one_line() {
    let root = std::env::temp_dir().join(format!("quadcog-fuzz-args-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let kind = Kind {
        name: "arguments",
        text: String::new(),
        nesting: ("", ""),
        file: "args.txt",
        beside: vec![],
        args: |file, _, out| {
            let text = std::fs::read_to_string(file).unwrap();
            text.lines().map(|l| l.replace("OUT", &s(out))).collect()
        },
        exit_one: true,
    };
    let mut runner = TestRunner::new(Config {
        cases: ARGUMENT_CASES * 4,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..Config::default()
    });
    let drawn: Vec<String> =
        (0..ARGUMENT_CASES * 4).map(|_| arguments().new_tree(&mut runner).unwrap().current()).collect();
    let (accepted, found) = (std::sync::atomic::AtomicUsize::new(0), std::sync::Mutex::new(Vec::new()));
    std::thread::scope(|t| {
        for lane in 0..2 {
            let (drawn, kind, root, accepted, found) = (&drawn, &kind, &root, &accepted, &found);
            t.spawn(move || {
                for (i, args) in drawn.iter().enumerate().filter(|(i, _)| i % 2 == lane) {
                    match one_case(kind, args.as_bytes(), &root.join(format!("args-{lane}"))) {
                        Ok(true) => {
                            accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        }
                        Ok(false) => {}
                        Err(e) => found.lock().unwrap().push(format!("case {i} {args:?}: {e}")),
                    }
                }
            });
        }
    });
    let _ = std::fs::remove_dir_all(&root);
    let found = found.into_inner().unwrap();
    assert!(found.is_empty(), "{} findings:\n{}", found.len(), found.join("\n"));
    let accepted = accepted.into_inner();
    eprintln!("arguments: {} cases, {accepted} accepted", drawn.len());
    assert!(accepted > 0, "not vacuous: some command lines fly");
    assert!(accepted < drawn.len(), "not vacuous: some command lines are refused");
    // docs/robustness.md says how many fly (the cases are the seed's).
    let page = std::fs::read_to_string(fixtures().join("../docs/robustness.md")).unwrap();
    let page = page.split_whitespace().collect::<Vec<_>>().join(" ");
    let said = format!("{accepted} of the {} fly", drawn.len());
    assert!(page.contains(&said), "docs/robustness.md does not say: {said}");
}

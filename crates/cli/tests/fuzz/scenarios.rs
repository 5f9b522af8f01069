//! Whole scenarios generated field by field.

use super::*;

/// A number a generated file may hold: ordinary, edge or absurd.
pub(crate) fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (-3.0f64..3.0).prop_map(|x| format!("{x:?}")),
        1 => (0.0f64..0.05).prop_map(|x| format!("{x:?}")),
        1 => proptest::sample::select(vec![
            "0.0", "-0.0", "1e-320", "1e300", "-1e300", "nan", "inf", "-inf", "1e12", "0.001", "20", "-1",
        ])
        .prop_map(str::to_owned),
    ]
}

/// A list of `n` numbers (or another length, or a non-number).
pub(crate) fn vector(n: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        6 => proptest::collection::vec(number(), n..=n).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => proptest::collection::vec(number(), 0..6).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => Just("\"x\"".to_owned()),
    ]
}

/// One reference segment: a step or a doublet with its fields, now and
/// then another kind or a field too many.
pub(crate) fn segment() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (number(), number())
            .prop_map(|(start, amplitude)| format!("{{ kind = \"step\", start = {start}, amplitude = {amplitude} }}")),
        4 => (number(), number(), number()).prop_map(|(start, width, amplitude)| {
            format!("{{ kind = \"doublet\", start = {start}, width = {width}, amplitude = {amplitude} }}")
        }),
        1 => (proptest::sample::select(vec!["ramp", "", "step"]), number(), number(), number()).prop_map(
            |(kind, start, width, amplitude)| {
                format!("{{ kind = \"{kind}\", start = {start}, width = {width}, amplitude = {amplitude} }}")
            }
        ),
    ]
}

/// Three numbers near the vehicle most of the time (a payload's place),
/// else any list.
pub(crate) fn small_vector() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => proptest::collection::vec((-0.2f64..0.2).prop_map(|x| format!("{x:?}")), 3..=3)
            .prop_map(|v| format!("[{}]", v.join(", "))),
        1 => vector(3),
    ]
}

/// A time within a 20-tick run most of the time, else any number.
pub(crate) fn within_run() -> impl Strategy<Value = String> {
    prop_oneof![3 => (0.0f64..0.02).prop_map(|x| format!("{x:?}")), 1 => number()]
}

/// `usual` most of the time, else one of `odd`.
pub(crate) fn mostly(usual: &'static str, odd: Vec<&'static str>) -> impl Strategy<Value = &'static str> {
    prop_oneof![6 => Just(usual), 1 => proptest::sample::select(odd)]
}

/// A scenario file drawn from the schema: each section present or not,
/// each value ordinary, at an edge or absurd, names and paths hostile.
pub(crate) fn scenario_text() -> impl Strategy<Value = String> {
    let name = mostly("g", vec!["x/../../escape", ".hidden", "", "a b", "\u{e9}t\u{e9}", "con", "--out"]);
    let vehicle = mostly("paper.toml", vec!["missing.toml", "/dev/zero", "", "."]);
    let duration = prop_oneof![3 => Just("0.02".to_owned()), 1 => number()];
    let ts = proptest::option::weighted(0.3, mostly("0.002", vec!["0.0", "1e-9", "-0.001", "1"]));
    let payload = proptest::option::of((number(), small_vector()));
    let reference = references();
    let events = proptest::collection::vec((mostly("release", vec!["grasp", "drop"]), within_run()), 0..2);
    let wind = proptest::option::of((
        vector(3),
        proptest::collection::vec((within_run(), within_run(), vector(3)), 0..3),
    ));
    let (integration, implausible) = (integration(), implausible());
    // An acknowledged step count past the budget (4.3e9 and 1e9 steps a
    // period, 20 periods: past --max-steps), or one that flies.
    let heavy =
        proptest::option::weighted(0.1, proptest::sample::select(vec!["4294967295", "1000000000", "7"]));
    (name, vehicle, duration, ts, payload, reference, events, wind, (integration, heavy), implausible)
        .prop_map(
            |(
                name,
                vehicle,
                duration,
                ts,
                payload,
                reference,
                events,
                wind,
                (integration, heavy),
                implausible,
            )| {
                let mut t = format!("name = \"{name}\"\nvehicle = \"{vehicle}\"\nduration = {duration}\n");
                if let Some(ts) = ts {
                    t += &format!("ts = {ts}\n");
                }
                if let Some((mass, position)) = payload {
                    t += &format!("\n[payload]\nmass = {mass}\nposition = {position}\n");
                }
                // An empty [reference] holds no references; a channel named
                // twice is a duplicate key.
                t += "\n[reference]\n";
                for (channel, segments) in reference {
                    t += &format!("{channel} = [{}]\n", segments.join(", "));
                }
                for (kind, at) in events {
                    t += &format!("\n[[event]]\nkind = \"{kind}\"\nat = {at}\n");
                }
                if let Some((velocity, gusts)) = wind {
                    let gusts: Vec<String> = gusts
                        .into_iter()
                        .map(|(start, width, v)| {
                            format!("{{ start = {start}, width = {width}, velocity = {v} }}")
                        })
                        .collect();
                    t += &format!("\n[wind]\nvelocity = {velocity}\ngusts = [{}]\n", gusts.join(", "));
                }
                if let Some((model, settings)) = integration {
                    t += &format!("\n[integration.{model}]\n{settings}\n");
                }
                if let Some(line) = implausible {
                    t += &format!("\n[implausible]\n{line}\n");
                } else if let (Some(steps), None) = (heavy, integration) {
                    t += &format!(
                        "\n[integration.equations]\nrk4_steps = {steps}\n\n[implausible]\n\
                     \"integration.equations.rk4_steps\" = \"heavy on purpose\"\n"
                    );
                }
                t
            },
        )
}

/// Scenario files generated from the schema (not mutations of a shipped
/// one) through `run`, with the same assertions as the mutated inputs.
#[test]
pub(crate) fn generated_scenarios_run_to_a_result_or_one_line() {
    let scale: u32 = std::env::var("QUADCOG_FUZZ_SCALE").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let kind = Kind {
        name: "generated",
        text: String::new(),
        nesting: ("", ""),
        file: "s.toml",
        beside: vec![(
            "paper.toml",
            std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap(),
        )],
        args: |file, _, out| {
            ["run", &s(file), "--model", "equations", "--out", &s(out)].map(str::to_owned).to_vec()
        },
        exit_one: false,
    };
    let cases = CASES * scale;
    let (accepted, found) = run_generated(&kind, scenario_text().boxed(), SEED ^ 0x5ce0, cases);
    eprintln!("generated scenarios: {cases} cases, {accepted} accepted");
    assert!(found.is_empty(), "{} findings:\n{}", found.len(), found.join("\n"));
    assert!(accepted > 0, "no generated scenario was accepted");
    assert!(accepted + found.len() < cases as usize, "no generated scenario was refused");
}

/// The references: each channel once (a channel twice is a duplicate key:
/// the mutations cover it), now and then one that does not exist, each
/// with its segments.
pub(crate) fn references() -> impl Strategy<Value = Vec<(&'static str, Vec<String>)>> {
    (
        proptest::sample::subsequence(vec!["z", "phi", "theta", "psi"], 0..=4),
        proptest::option::weighted(0.1, Just("x")),
    )
        .prop_flat_map(|(mut channels, odd)| {
            channels.extend(odd);
            let n = channels.len();
            (Just(channels), proptest::collection::vec(proptest::collection::vec(segment(), 0..3), n..=n))
        })
        .prop_map(|(channels, segments)| channels.into_iter().zip(segments).collect::<Vec<_>>())
}

/// Now and then a model's integration settings, sound or not.
pub(crate) fn integration() -> impl Strategy<Value = Option<(&'static str, &'static str)>> {
    proptest::option::weighted(
        0.2,
        (
            proptest::sample::select(vec!["equations", "compound", "welded", "euler"]),
            proptest::sample::select(vec![
                "rk4_steps = 2",
                "rk4_steps = 0",
                "engine_dt = 1e-4\nsubsteps = 1",
                "x = 1",
            ]),
        ),
    )
}

/// Now and then an `[implausible]` line, sound or not.
pub(crate) fn implausible() -> impl Strategy<Value = Option<&'static str>> {
    proptest::option::weighted(
        0.2,
        proptest::sample::select(vec![
            "\"payload.position\" = \"on purpose\"",
            "\"events\" = \"\"",
            "\"nothing\" = \"x\"",
        ]),
    )
}

//! Whole vehicles, URDFs, MJCF files and shard parts generated field by field.

use super::*;

/// `usual` nearly always (twenty to one), else one of `odd`: the
/// generators of whole vehicles draw dozens of fields, and a file is
/// accepted only when every one is sound.
pub(crate) fn usually(usual: &'static str, odd: Vec<&'static str>) -> impl Strategy<Value = &'static str> {
    prop_oneof![20 => Just(usual), 1 => proptest::sample::select(odd)]
}

/// Three small positive numbers (a size, a principal inertia) nearly
/// always, else any list.
pub(crate) fn positive3() -> impl Strategy<Value = String> {
    prop_oneof![
        20 => proptest::collection::vec((1e-3f64..0.2).prop_map(|x| format!("{x:?}")), 3..=3).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => vector(3),
    ]
}

/// `n` small positive numbers of an XML attribute nearly always, else any.
pub(crate) fn xml_positive(n: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        20 => proptest::collection::vec((1e-3f64..0.2).prop_map(|x| format!("{x:?}")), n..=n).prop_map(|v| v.join(" ")),
        1 => xml_numbers(n),
    ]
}

/// A mass or a length near a vehicle's nearly always, else any number.
pub(crate) fn plausible(lo: f64, hi: f64) -> impl Strategy<Value = String> {
    prop_oneof![20 => (lo..hi).prop_map(|x| format!("{x:?}")), 1 => number()]
}

/// One part of a vehicle file: a shape, a principal inertia, a full
/// tensor, or nothing, now and then turned or acknowledged non-physical.
pub(crate) fn part_text() -> impl Strategy<Value = String> {
    let name = usually("p", vec!["", "centre", "a/b", "q"]);
    let inertia = prop_oneof![
        2 => (plausible(0.01, 0.1), plausible(0.05, 0.3), usually("z", vec!["x", "w"]))
            .prop_map(|(r, h, axis)| format!("shape = {{ kind = \"cylinder\", radius = {r}, height = {h}, axis = \"{axis}\" }}\n")),
        1 => positive3().prop_map(|size| format!("shape = {{ kind = \"brick\", size = {size} }}\n")),
        1 => Just("shape = { kind = \"point\" }\n".to_owned()),
        1 => positive3().prop_map(|i| format!("inertia = {i}\n")),
        1 => (plausible(1e-4, 1e-3), plausible(1e-4, 1e-3), plausible(1e-4, 1e-3), number())
            .prop_map(|(x, y, z, p)| format!("inertia_tensor = {{ ixx = {x}, iyy = {y}, izz = {z}, ixy = {p} }}\n")),
        1 => Just(String::new()),
    ];
    let extra = proptest::option::weighted(
        0.2,
        prop_oneof![
            vector(3).prop_map(|o| format!("orientation = {o}\n")),
            Just("non_physical_inertia = \"on purpose\"\n".to_owned())
        ],
    );
    (name, plausible(0.01, 1.0), small_vector(), inertia, extra).prop_map(
        |(name, mass, position, inertia, extra)| {
            format!(
                "\n[[part]]\nname = \"{name}\"\nmass = {mass}\nposition = {position}\n{inertia}{}",
                extra.unwrap_or_default()
            )
        },
    )
}

/// One `[[rotor]]` of [`vehicle_text`]: its index (or an odd one), its
/// joint on its arm of a "+" (arm length, height; else any list), its sign
/// and a spin.
pub(crate) type RotorDraw = (&'static str, Result<(f64, f64), String>, &'static str, Option<&'static str>);

pub(crate) fn rotor() -> impl Strategy<Value = RotorDraw> {
    let joint = prop_oneof![20 => (0.1f64..0.4, -0.05f64..0.05).prop_map(|(l, h)| Ok((l, h))), 1 => vector(3).prop_map(Err)];
    (
        usually("i", vec!["1", "0", "9"]),
        joint,
        usually("s", vec!["0.0", "2.0", "nan"]),
        proptest::option::weighted(0.2, usually("ccw", vec!["cw", "up"])),
    )
}

/// The `[[rotor]]` tables of [`vehicle_text`].
pub(crate) fn rotors_text(rotors: Vec<RotorDraw>) -> String {
    // Rotor i of a "+": front, right, rear, left (docs/model.md).
    let arms = [(1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0)];
    let mut t = String::new();
    for (i, (index, joint, sign, spin)) in rotors.into_iter().enumerate() {
        let index = if index == "i" { (i + 1).to_string() } else { index.to_owned() };
        let sign = if sign == "s" { ["-1.0", "1.0"][i % 2] } else { sign };
        let joint = match joint {
            Ok((l, h)) => {
                let (cx, cy) = arms[i % 4];
                format!("[{:?}, {:?}, {h:?}]", cx * l, cy * l)
            }
            Err(raw) => raw,
        };
        t += &format!("\n[[rotor]]\nindex = {index}\njoint = {joint}\nreaction_sign = {sign}\n");
        if let Some(spin) = spin {
            t += &format!("spin = \"{spin}\"\n");
        }
    }
    t
}

/// A vehicle file drawn from the schema: parts, four rotors (now and then
/// three or five, an index out of range, a sign that is not one, a spin),
/// the actuator, `[motor]` and `[aero]`.
pub(crate) fn vehicle_text() -> impl Strategy<Value = String> {
    let actuator = (
        plausible(0.5, 1.0),
        plausible(-0.1, 0.1),
        plausible(0.01, 0.02),
        plausible(-0.01, 0.01),
        plausible(0.0, 1.0),
        plausible(10.0, 12.0),
    );
    let motor = proptest::option::weighted(0.2, plausible(0.01, 0.1));
    let aero = proptest::option::weighted(0.2, (plausible(0.0, 0.05), vector(3), vector(3)));
    let count = prop_oneof![12 => Just(4usize), 1 => 3usize..6];
    let rotors = count.prop_flat_map(|n| proptest::collection::vec(rotor(), n..=n)).prop_map(rotors_text);
    let parts = prop_oneof![12 => 1usize..4, 1 => 0usize..1]
        .prop_flat_map(|n| proptest::collection::vec(part_text(), n..=n));
    (parts, rotors, actuator, motor, aero).prop_map(
        |(parts, rotors, (a, b, c, d, lo, hi), motor, aero)| {
            let mut t = format!(
                "name = \"g\"\n{}{rotors}\n[actuator]\na = {a}\nb = {b}\nc = {c}\nd = {d}\nv_min = {lo}\nv_max = {hi}\n",
                parts.iter().enumerate().map(|(i, p)| p.replacen("name = \"p\"", &format!("name = \"p{i}\""), 1)).collect::<String>()
            );
            if let Some(tau) = motor {
                t += &format!("\n[motor]\ntime_constant = {tau}\n");
            }
            if let Some((kr, area, cop)) = aero {
                t += &format!("\n[aero]\nrotor_drag = {kr}\ndrag_area = {area}\ncentre_of_pressure = {cop}\n");
            }
            t
        },
    )
}

/// `n` numbers separated by spaces, as XML attributes hold them (now and
/// then another count, or a word).
pub(crate) fn xml_numbers(n: usize) -> impl Strategy<Value = String> {
    prop_oneof![
        20 => proptest::collection::vec(number(), n..=n).prop_map(|v| v.join(" ")),
        1 => proptest::collection::vec(number(), 0..8).prop_map(|v| v.join(" ")),
        1 => Just("x".to_owned()),
    ]
}

/// A rotor's place on a "+" (the numbers of an XML attribute) most of the
/// time, else any three numbers.
pub(crate) fn xml_arm(i: usize) -> impl Strategy<Value = String> {
    let (cx, cy) = [(1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0)][i % 4];
    prop_oneof![
        20 => (0.1f64..0.4).prop_map(move |l| format!("{:?} {:?} 0.02", cx * l, cy * l)),
        1 => xml_numbers(3),
    ]
}

/// A URDF drawn from its schema: a root `base`, a few links with or
/// without an `<inertial>`, four rotor links, joints mostly fixed and from
/// the root (now and then from another link, a cycle, or moving).
pub(crate) fn urdf_text() -> impl Strategy<Value = String> {
    let inertial = (plausible(0.01, 1.0), xml_numbers(3), xml_numbers(3), plausible(1e-4, 1e-3), number());
    let link = proptest::option::weighted(0.8, inertial);
    let parent = || usually("base", vec!["l0", "l1", "r1", "nowhere"]);
    let kind = usually("fixed", vec!["continuous", "revolute"]);
    let extra = proptest::collection::vec((link, parent(), kind, xml_numbers(3), xml_numbers(3)), 0..4);
    let rotors = (xml_arm(0), xml_arm(1), xml_arm(2), xml_arm(3), parent());
    (proptest::option::weighted(0.9, (plausible(0.5, 1.5), plausible(1e-3, 1e-2))), extra, rotors).prop_map(
        |(root, extra, (r1, r2, r3, r4, rotor_parent))| {
            let inertial = |mass: &String, xyz: &str, rpy: &str, i: &String, product: &str| {
                format!(
                    "<inertial><origin xyz=\"{xyz}\" rpy=\"{rpy}\"/><mass value=\"{mass}\"/><inertia ixx=\"{i}\" ixy=\"{product}\" ixz=\"0\" iyy=\"{i}\" iyz=\"0\" izz=\"{i}\"/></inertial>"
                )
            };
            let mut t = String::from("<?xml version=\"1.0\"?>\n<robot name=\"g\">\n");
            t += &match root {
                Some((m, i)) => format!("<link name=\"base\">{}</link>\n", inertial(&m, "0 0 0", "0 0 0", &i, "0")),
                None => "<link name=\"base\"/>\n".into(),
            };
            for (k, (link, parent, kind, xyz, rpy)) in extra.iter().enumerate() {
                let body = link.as_ref().map(|(m, x, r, i, p)| inertial(m, x, r, i, p)).unwrap_or_default();
                t += &format!("<link name=\"l{k}\">{body}</link>\n");
                t += &format!(
                    "<joint name=\"j{k}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"l{k}\"/><origin xyz=\"{xyz}\" rpy=\"{rpy}\"/></joint>\n"
                );
            }
            for (i, at) in [r1, r2, r3, r4].iter().enumerate() {
                let parent = if i == 0 { rotor_parent } else { "base" };
                t += &format!(
                    "<link name=\"r{}\"/>\n<joint name=\"rj{}\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"r{}\"/><origin xyz=\"{at}\"/></joint>\n",
                    i + 1,
                    i + 1,
                    i + 1
                );
            }
            t + "</robot>\n"
        },
    )
}

/// An MJCF file drawn from its schema: a compiler, defaults, one free body
/// (now and then none) with geoms of every type, an `<inertial>` or none,
/// four rotor sites and their actuators (gears mostly a thrust and a yaw
/// moment, now and then anything).
pub(crate) fn mjcf_text() -> impl Strategy<Value = String> {
    let kind = prop_oneof![
        4 => Just("box"),
        2 => Just("sphere"),
        2 => Just("capsule"),
        2 => Just("cylinder"),
        2 => Just("ellipsoid"),
        1 => proptest::sample::select(vec!["mesh", "plane", "sdf", "torus"]),
    ];
    let turn = prop_oneof![
        (Just("euler"), xml_numbers(3)),
        (Just("quat"), xml_numbers(4)),
        (Just("axisangle"), xml_numbers(4)),
        (Just("xyaxes"), xml_numbers(6)),
        (Just("zaxis"), xml_numbers(3)),
        (Just("fromto"), xml_numbers(6)),
    ];
    let geom = (
        kind,
        xml_positive(3),
        proptest::option::weighted(0.5, plausible(0.01, 1.0)),
        proptest::option::weighted(0.3, xml_numbers(3)),
        proptest::option::weighted(0.3, turn),
    );
    let gear = |i: usize| {
        let yaw = [-0.02, 0.02][i % 2];
        prop_oneof![6 => Just(format!("0 0 1 0 0 {yaw}")), 1 => xml_numbers(6)]
    };
    let rotor = |i: usize| (xml_arm(i), gear(i), usually("motor", vec!["general", "position"]));
    (
        usually("degree", vec!["radian", "grad"]),
        proptest::option::weighted(0.3, plausible(100.0, 2000.0)),
        usually("0 12", vec!["12 0", "", "nan 1"]),
        usually("<freejoint/>", vec!["", "<joint type=\"hinge\"/>"]),
        proptest::collection::vec(geom, 0..4),
        proptest::option::weighted(0.3, (plausible(0.1, 2.0), xml_positive(3))),
        (rotor(0), rotor(1), rotor(2), rotor(3)),
    )
        .prop_map(|(angle, density, range, joint, geoms, inertial, rotors)| {
            let mut t = format!("<mujoco model=\"g\">\n<compiler angle=\"{angle}\"/>\n<default>");
            if let Some(d) = density {
                t += &format!("<geom density=\"{d}\"/>");
            }
            t += &format!("<motor ctrlrange=\"{range}\"/><general ctrlrange=\"{range}\"/></default>\n");
            t += &format!("<worldbody><body name=\"v\" pos=\"0 0 1\">{joint}\n");
            if let Some((mass, diag)) = inertial {
                t += &format!("<inertial pos=\"0 0 0\" mass=\"{mass}\" diaginertia=\"{diag}\"/>\n");
            }
            for (kind, size, mass, pos, turn) in geoms {
                let mut g = format!("<geom type=\"{kind}\" size=\"{size}\"");
                if let Some(m) = mass {
                    g += &format!(" mass=\"{m}\"");
                }
                if let Some(p) = pos {
                    g += &format!(" pos=\"{p}\"");
                }
                if let Some((key, v)) = turn {
                    g += &format!(" {key}=\"{v}\"");
                }
                t += &(g + "/>\n");
            }
            let (a, b, c, d) = rotors;
            for (i, (at, _, _)) in [&a, &b, &c, &d].iter().enumerate() {
                t += &format!("<site name=\"s{}\" pos=\"{at}\"/>\n", i + 1);
            }
            t += "</body></worldbody>\n<actuator>\n";
            for (i, (_, gear, element)) in [a, b, c, d].iter().enumerate() {
                t += &format!("<{element} site=\"s{}\" gear=\"{gear}\"/>\n", i + 1);
            }
            t + "</actuator>\n</mujoco>\n"
        })
}

/// A JSON number, ordinary or at an edge (JSON has no NaN).
pub(crate) fn json_number() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (-3.0f64..3.0).prop_map(|x| format!("{x:?}")),
        1 => proptest::sample::select(vec!["0", "-0.0", "1e308", "-1e308", "18446744073709551615", "1e-320", "\"x\"", "null"])
            .prop_map(str::to_owned),
    ]
}

/// A sweep shard part as `quadcog sweep --shard 0/1` writes it (two
/// cells of the paper's scenario): what the generated parts change.
pub(crate) fn base_shard() -> serde_json::Value {
    let out = std::env::temp_dir().join(format!("quadcog-fuzz-base-shard-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_quadcog"))
        .args(["sweep", "--mass", "0:0.2:2", "--x", "0", "--z", "0", "--shard", "0/1", "--out", &s(&out)])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let part = std::fs::read_to_string(out.join("sweep-shard-0-of-1.json")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    serde_json::from_str(&part).unwrap()
}

/// The hex SHA-256 of `value`'s JSON: a shard's digest as quadcog computes
/// it, so that a generated part can carry digests that hold.
pub(crate) fn shard_digest(value: &serde_json::Value) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(serde_json::to_vec(value).unwrap()).iter().map(|b| format!("{b:02x}")).collect()
}

/// A sweep shard part: `base` changed in one place drawn from its schema
/// (the run's scenario, grid, shards, build or inputs; an item dropped,
/// repeated, moved or changed; the shard's index), or not at all, and
/// then its digests computed again (usually, so that most parts get past
/// the digests to the checks behind them), left as they were, or garbage.
pub(crate) fn shard_text(base: serde_json::Value) -> impl Strategy<Value = String> {
    let value = |text: String| serde_json::from_str::<serde_json::Value>(&text).unwrap();
    (
        0usize..12,
        json_number(),
        0usize..4,
        0usize..3,
        prop_oneof![6 => Just(0u8), 1 => Just(1u8), 1 => Just(2u8)],
    )
        .prop_map(move |(change, number, axis, item, digests)| {
            let mut part = base.clone();
            let items = part["items"].as_array().map_or(0, Vec::len);
            let k = item % items.max(1);
            match change {
                0..=3 => {}
                4 => part["run"]["grid"][axis][axis % 3] = value(number),
                5 => part["run"]["shards"] = value(["0", "2", "18446744073709551615"][axis % 3].into()),
                6 => part["run"]["scenario"] = ["missing", "../x", ""][axis % 3].into(),
                7 => part["run"]["build"] = "x".into(),
                8 => {
                    let items = part["items"].as_array_mut().unwrap();
                    if axis % 2 == 0 {
                        items.remove(k);
                    } else {
                        items.push(items[k].clone());
                    }
                }
                9 => part["items"][k]["index"] = value(["-1", "99", "1"][axis % 3].into()),
                10 => part["items"][k]["item"][["mass", "overshoot", "class"][axis % 3]] = value(number),
                _ => part["shard"] = 7.into(),
            }
            match digests {
                0 => {
                    part["run_digest"] = shard_digest(&part["run"]).into();
                    for item in part["items"].as_array_mut().unwrap() {
                        let pair = serde_json::json!([item["index"], item["item"]]);
                        item["digest"] = shard_digest(&pair).into();
                    }
                }
                1 => {}
                _ => part["run_digest"] = "zz".into(),
            }
            serde_json::to_string_pretty(&part).unwrap()
        })
}

/// Runs `cases` files drawn from `strategy` (seeded) through `kind`'s
/// command on two threads: the number accepted, and the findings.
pub(crate) fn run_generated(
    kind: &Kind,
    strategy: BoxedStrategy<String>,
    seed: u64,
    cases: u32,
) -> (usize, Vec<String>) {
    let root = std::env::temp_dir().join(format!("quadcog-fuzz-{}-{}", kind.name, std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    });
    let drawn: Vec<String> = (0..cases).map(|_| strategy.new_tree(&mut runner).unwrap().current()).collect();
    let accepted = std::sync::atomic::AtomicUsize::new(0);
    let found = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|t| {
        for lane in 0..2 {
            let (drawn, root, accepted, found) = (&drawn, &root, &accepted, &found);
            t.spawn(move || {
                for (i, text) in drawn.iter().enumerate().filter(|(i, _)| i % 2 == lane) {
                    match one_case(kind, text.as_bytes(), &root.join(format!("g-{lane}"))) {
                        Ok(true) => {
                            accepted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        }
                        Ok(false) => {}
                        Err(e) => {
                            found.lock().unwrap().push(format!("{} case {i}:\n{text}\n=> {e}", kind.name))
                        }
                    }
                }
            });
        }
    });
    let _ = std::fs::remove_dir_all(&root);
    (accepted.into_inner(), found.into_inner().unwrap())
}

/// Vehicles, URDFs, MJCF files and shard parts generated from their
/// schemas (not mutations of a shipped file), through `check`, `import`,
/// `check` and `merge`, with the same assertions as the mutated inputs
/// (exit 1 is a result of `check`: a convention fails).
#[test]
pub(crate) fn generated_vehicles_urdfs_mjcf_files_and_shards_reach_a_result_or_one_line() {
    let scale: u32 = std::env::var("QUADCOG_FUZZ_SCALE").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let paper = std::fs::read_to_string(fixtures().join("vehicles/paper.toml")).unwrap();
    // A kind whose files are drawn, not mutated: no text, no nesting.
    let drawn = |name, file, beside, args, exit_one| Kind {
        name,
        text: String::new(),
        nesting: ("", ""),
        file,
        beside,
        args,
        exit_one,
    };
    let check: fn(&Path, &Path, &Path) -> Vec<String> =
        |file, _, _| ["check", &s(file)].map(str::to_owned).to_vec();
    // Each kind with its strategy and whether some of its drawn files
    // are accepted (every kind now: a shard's digests are computed).
    let kinds: Vec<(Kind, BoxedStrategy<String>, bool)> = vec![
        (drawn("generated-vehicle", "v.toml", vec![], check, true), vehicle_text().boxed(), true),
        (
            drawn(
                "generated-urdf",
                "g.urdf",
                vec![("like.toml", paper)],
                |file, dir, out| {
                    let (like, v) = (dir.join("like.toml"), out.join("v.toml"));
                    ["import", &s(file), "--like", &s(&like), "--rotors", "r1,r2,r3,r4", "--out", &s(&v)]
                        .map(str::to_owned)
                        .to_vec()
                },
                false,
            ),
            urdf_text().boxed(),
            true,
        ),
        (drawn("generated-mjcf", "g.xml", vec![], check, true), mjcf_text().boxed(), true),
        (
            drawn(
                "generated-shard",
                "sweep-shard-0-of-1.json",
                vec![],
                |_, dir, out| ["merge", &s(dir), "--out", &s(out)].map(str::to_owned).to_vec(),
                false,
            ),
            shard_text(base_shard()).boxed(),
            true,
        ),
    ];
    let mut findings = Vec::new();
    let mut counts = Vec::new();
    let mut accepted_of = Vec::new();
    for (k, (kind, strategy, some_accepted)) in kinds.iter().enumerate() {
        let cases = CASES * scale;
        let (accepted, found) = run_generated(kind, strategy.clone(), SEED ^ (0x9e00 + k as u64), cases);
        let found_here = found.len();
        findings.extend(found);
        accepted_of.push(accepted);
        counts.push(format!("{}: {cases} cases, {accepted} accepted", kind.name));
        if *some_accepted {
            assert!(accepted > 0, "{}: nothing accepted", kind.name);
        }
        assert!(accepted + found_here < cases as usize, "{}: nothing refused", kind.name);
    }
    eprintln!("{}", counts.join("; "));
    assert!(findings.is_empty(), "{} findings:\n{}", findings.len(), findings.join("\n"));
    // docs/robustness.md says how many were accepted (the cases are the
    // seed's), at the suite's own scale.
    if scale == 1 {
        let page = std::fs::read_to_string(fixtures().join("../docs/robustness.md")).unwrap();
        let page = page.split_whitespace().collect::<Vec<_>>().join(" ");
        let [vehicles, urdfs, mjcf, shards] = accepted_of[..] else { panic!("four kinds") };
        let said =
            format!("{vehicles} vehicles, {urdfs} URDFs, {mjcf} MJCF files and {shards} shards accepted");
        assert!(page.contains(&said), "docs/robustness.md does not say: {said}");
    }
}

//! The docs' commands, linearise's refusals, and inspect, export and import end to end.

use super::*;

/// Every command line of the README and the docs (the usage block, and each `cargo run
/// ... -p quadcog -- ...` and `quadcog ...` line elsewhere) names a
/// subcommand that exists, with flags it accepts: `quadcog SUB --help`
/// succeeds and lists every `--flag` the line uses, and every model name the
/// line offers is one `--model` accepts.
#[test]
pub(crate) fn every_command_in_the_readme_and_the_docs_is_one_the_binary_accepts() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut texts = vec![std::fs::read_to_string(root.join("README.md")).unwrap()];
    for entry in std::fs::read_dir(root.join("docs")).unwrap().flatten() {
        if entry.path().extension().is_some_and(|e| e == "md") {
            texts.push(std::fs::read_to_string(entry.path()).unwrap());
        }
    }
    let readme = texts.join("\n");
    let mut checked = 0;
    for line in readme.lines() {
        let line = line.trim();
        let Some(args) =
            line.strip_prefix("quadcog ").or_else(|| line.split_once("-p quadcog -- ").map(|(_, rest)| rest))
        else {
            continue;
        };
        // The usage block's description column starts after two spaces; a
        // command quoted in prose ends at its backtick.
        let command = args.split("  ").next().unwrap_or(args).split('`').next().unwrap_or(args);
        let words: Vec<&str> = command.split_whitespace().collect();
        let sub = words[0];
        if sub.starts_with("...") {
            continue; // prose: "run any of them with `cargo run ... -- ...`"
        }
        let help = quadcog(&[sub, "--help"]);
        assert!(help.status.success(), "README: `quadcog {sub}` is no subcommand: {}", stderr(&help));
        let text = String::from_utf8_lossy(&help.stdout).into_owned();
        for flag in
            words.iter().map(|w| w.trim_matches(|c| c == '[' || c == ']')).filter(|w| w.starts_with("--"))
        {
            let flag = flag.split('=').next().unwrap();
            assert!(text.contains(flag), "README: `quadcog {sub}` has no {flag}:\n{text}");
        }
        if let Some(models) = words.iter().position(|w| *w == "--model").map(|i| words[i + 1]) {
            for model in models.split('|') {
                assert!(text.contains(model), "README: --model {model} is not offered:\n{text}");
            }
        }
        checked += 1;
    }
    // The usage block's ten commands, the main job's line and the docs'.
    assert!(checked >= 20, "only {checked} command lines found in the README and the docs");
}

/// `linearise` is about hover in still air without motor states: a lagged
/// vehicle and a windy scenario are each refused with one line naming the
/// field, and exit 2.
#[test]
pub(crate) fn linearise_refuses_what_it_cannot_linearise() {
    for (scenario, field) in
        [("motor-lag-doublets", "motor.time_constant"), ("wind-gust-payload-0.2kg", "wind")]
    {
        let out = quadcog(&["linearise", "--scenario", scenario, "--mass", "0.1:0.1:1"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{scenario}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{scenario}: {err}");
        assert!(err.contains(&format!(": {field}:")), "{scenario}: {err}");
    }
}

/// `inspect --json` prints one object with the keys docs/interop.md lists;
/// `export` writes both formats atomically; `import` reads a URDF back
/// (with `--like` the very file it writes) and refuses what it cannot
/// represent with one line, exit 2, and no file.
#[test]
pub(crate) fn inspect_export_and_import_end_to_end() {
    let dir = temp_dir("interop");
    let o = quadcog(&["inspect", "paper-payload-0.2kg", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json = String::from_utf8_lossy(&o.stdout);
    for key in [
        "\"mass\"",
        "\"p_OG_B\"",
        "\"I_O_B\"",
        "\"I_G_B\"",
        "\"physical\": false",
        "\"rotors\"",
        "\"p_OJ_B\"",
    ] {
        assert!(json.contains(key), "no {key} in {json}");
    }
    let o = quadcog(&["inspect", fixtures().join("vehicles/crazyflie2-plus.toml").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("every part is a physical rigid body"));
    let (mjcf, urdf) = (dir.join("v.xml"), dir.join("v.urdf"));
    for (format, path) in [("mjcf", &mjcf), ("urdf", &urdf)] {
        let o =
            quadcog(&["export", "paper-payload-0.2kg", "--format", format, "--out", path.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains("flagged in the file: centre"));
    }
    // Import the export, with the paper vehicle's actuator: the payload
    // comes back as a part of the vehicle.
    let like = dir.join("like.toml");
    std::fs::copy(fixtures().join("vehicles/paper.toml"), &like).unwrap();
    let rotors = "rotor_1,rotor_2,rotor_3,rotor_4";
    let args =
        ["import", urdf.to_str().unwrap(), "--like", like.to_str().unwrap(), "--rotors", rotors, "--out"];
    let o = quadcog(&[&args[..], &[like.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("12 parts, 1.810000 kg"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // Refusals: three rotor links, a tilted rotor; nothing written.
    let out = dir.join("never.toml");
    let import = |file: &Path, rotors: &str| {
        let (file, like, out) = (file.to_str().unwrap(), like.to_str().unwrap(), out.to_str().unwrap());
        quadcog(&["import", file, "--like", like, "--rotors", rotors, "--out", out])
    };
    let o = import(&urdf, "rotor_1,rotor_2,rotor_3");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--rotors: expected 4 link names"), "{}", stderr(&o));
    let tilted = dir.join("tilted.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    std::fs::write(
        &tilted,
        text.replace(
            "<origin xyz=\"0.285 0 0.02\" rpy=\"0 0 0\"/>",
            "<origin xyz=\"0.285 0 0.02\" rpy=\"0 0.3 0\"/>",
        ),
    )
    .unwrap();
    let o = import(&tilted, rotors);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("rotor link 'rotor_1': its z axis is"), "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

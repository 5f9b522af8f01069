//! Shard parts edited, covered or not.

use super::*;

/// The hex SHA-256 of a JSON value, as a shard's digests are made: what
/// someone who edits a shard and covers the edit would compute.
pub(crate) fn digest(value: &serde_json::Value) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(serde_json::to_vec(value).unwrap()).iter().map(|b| format!("{b:02x}")).collect()
}

/// `part` with `edit` applied and, when `cover`, its digests made again.
pub(crate) fn tampered(
    part: &serde_json::Value,
    cover: bool,
    edit: impl Fn(&mut serde_json::Value),
) -> String {
    let mut part = part.clone();
    edit(&mut part);
    if cover {
        part["run_digest"] = digest(&part["run"]).into();
        for item in part["items"].as_array_mut().unwrap() {
            let pair = serde_json::json!([item["index"], item["item"]]);
            item["digest"] = digest(&pair).into();
        }
    }
    serde_json::to_string_pretty(&part).unwrap()
}

/// A shard whose numbers or counts were edited is refused in one line,
/// naming the shard and the item, before the merge allocates for them:
/// before, `merge` accepted edited numbers and a cell off the grid (exit
/// 0), and a "shards" of 2^64 - 1 made it panic with a capacity overflow.
/// An edit whose digests were made again is caught by what the run's
/// inputs re-derive, or by the counts.
#[test]
pub(crate) fn a_shard_with_edited_numbers_or_counts_is_refused() {
    let dir = temp_dir("shards");
    let part = dir.join("s0");
    let o = sweep(&["--mass", "0.2", "--x", "0", "--z", "-0.15", "--shard", "0/1"], &part);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json = part.join("sweep-shard-0-of-1.json");
    let original: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let merged = dir.join("m");
    let name = json.file_name().unwrap().to_str().unwrap().to_owned();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(bool, Edit, &str)> = vec![
        (
            false,
            Box::new(|p| p["run"]["shards"] = 4.into()),
            "shard 0: the run's inputs do not match their digest",
        ),
        (
            false,
            Box::new(|p| p["items"][0]["item"]["overshoot"] = 0.5.into()),
            "shard 0: item 0 does not match its digest",
        ),
        (
            true,
            Box::new(|p| p["items"][0]["item"]["mass"] = 0.3.into()),
            "shard 0: item 0 is off the grid: 0.3 kg",
        ),
        (true, Box::new(|p| p["run"]["shards"] = u64::MAX.into()), "shard 1/18446744073709551615 is missing"),
        (true, Box::new(|p| p["run"]["shards"] = 4294967296u64.into()), "shard 1/4294967296 is missing"),
        // A grid edited to a trillion cells is counted, never listed.
        (true, Box::new(|p| p["run"]["grid"][0][2] = 1_000_000_000_000u64.into()), "is more than 1000000"),
    ];
    for (cover, edit, words) in cases {
        std::fs::write(&json, tampered(&original, cover, edit)).unwrap();
        let o = quadcog(&["merge", part.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
        refused(&o, &[&name, words]);
        assert!(!merged.exists(), "{words}: nothing written");
    }
    // The part as written merges.
    std::fs::write(&json, tampered(&original, false, |_| {})).unwrap();
    let o = quadcog(&["merge", part.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A sweep shard is of what its scenario computes from, not of its name:
/// before, shards of two files that share a name (one flown 20 s, the
/// other 15 s) merged, exit 0, into one table of two scenarios. Two copies
/// of one file in two folders are one run.
#[test]
pub(crate) fn shards_of_two_files_that_share_a_name_do_not_merge() {
    let dir = temp_dir("shard-identity");
    let long = scenario(&dir, "long.toml", |t| t);
    let short = scenario(&dir, "short.toml", |t| t.replacen("duration = 20.0", "duration = 15.0", 1));
    std::fs::create_dir_all(dir.join("copy")).unwrap();
    let copy = dir.join("copy/long.toml");
    std::fs::copy(&long, &copy).unwrap();
    let grid = ["--mass", "0.2", "--x", "0:0.01:2", "--z", "-0.15"];
    let part = |file: &Path, k: usize| {
        let out = dir.join(format!("{}-{k}", file.to_str().unwrap().replace('/', "_")));
        let shard = format!("{k}/2");
        let o =
            sweep(&[&grid[..], &["--scenario", file.to_str().unwrap(), "--shard", &shard]].concat(), &out);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (a, b, c) = (part(&long, 0), part(&short, 1), part(&copy, 1));
    let merged = dir.join("m");
    let o = quadcog(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    refused(&o, &["shard 1's scenario 'paper-payload-0.2kg' is not the one", "computes from other inputs"]);
    assert!(!merged.exists());
    let o = quadcog(&["merge", a.to_str().unwrap(), c.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A campaign shard whose drawn numbers were edited, digests and all, is
/// refused: the merge draws the case again from the seed and its id.
#[test]
pub(crate) fn a_campaign_shard_with_an_edited_case_is_refused() {
    let dir = temp_dir("campaign-shard");
    let part = dir.join("s0");
    let o = quadcog(&[
        "campaign",
        "--seed",
        "7",
        "--cases",
        "1",
        "--shard",
        "0/1",
        "--out",
        part.to_str().unwrap(),
    ]);
    assert!(o.status.code().is_some_and(|c| c != 2), "{}", String::from_utf8_lossy(&o.stderr));
    let json = part.join("campaign-shard-0-of-1.json");
    let original: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let case = &original["items"][0]["item"]["case"];
    assert!(case["duration"].is_f64(), "{case}");
    std::fs::write(
        &json,
        tampered(&original, true, |p| p["items"][0]["item"]["case"]["duration"] = 99.0.into()),
    )
    .unwrap();
    let merged = dir.join("m");
    let o = quadcog(&["merge", part.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    refused(&o, &["campaign-shard-0-of-1.json: shard 0: item 0 is not case 0 of seed 7"]);
    assert!(!merged.exists());
}

//! The cluster deployments of docs/scale-out.md, tested as far as this
//! machine can: the Kubernetes Indexed Job's manifest is consistent (its
//! completions, parallelism and `--shard auto/N` agree, the index variable
//! is wired, the merge reads what the shards write), and its pods' command
//! lines, run here with `JOB_COMPLETION_INDEX` as the Job controller sets
//! it, merge into the unsharded campaign. The Slurm scripts run for real
//! in `scripts/slurm-check` (`.ci/run`).

use std::path::{Path, PathBuf};
use std::process::Command;

use yaml_serde::Value;

fn deploy() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../deploy")
}

fn manifest(name: &str) -> Value {
    let path = deploy().join("k8s").join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    yaml_serde::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn strings(v: &Value) -> Vec<String> {
    v.as_sequence().expect("a list").iter().map(|s| s.as_str().expect("a string").to_owned()).collect()
}

/// What the kubelet does to `$(NAME)` in a container's args.
fn expand(arg: &str, name: &str, value: &str) -> String {
    arg.replace(&format!("$({name})"), value)
}

/// The cases the test's pods draw instead of the manifest's (300 cases are
/// tens of minutes).
const TEST_CASES: &str = "2";

/// The models the test's pods fly, added to the manifest's line: the
/// welded assembly was 85-90 % of the sharded runs' time in the CLI tests
/// (docs/performance.md), and what this test shows, that the pods merge
/// into the unsharded campaign, does not depend on which engines fly.
const TEST_MODELS: [&str; 2] = ["--models", "equations,compound"];

#[test]
fn the_indexed_job_is_consistent_and_its_pods_merge_into_the_unsharded_campaign() {
    let job = manifest("campaign-job.yaml");
    let merge = manifest("merge-job.yaml");
    let pvc = manifest("runs-pvc.yaml");
    assert_eq!(job["kind"].as_str(), Some("Job"));
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"));
    let n = spec["completions"].as_u64().expect("completions");
    assert_eq!(spec["parallelism"].as_u64(), Some(n), "every index at once");
    let pod = &spec["template"]["spec"];
    let container = &pod["containers"][0];
    let args = strings(&container["args"]);
    let after = |flag: &str| {
        args[args.iter().position(|a| a == flag).unwrap_or_else(|| panic!("{flag}")) + 1].clone()
    };
    assert_eq!(after("--shard"), format!("auto/{n}"), "the shards are the Job's completions");
    let env = container["env"].as_sequence().expect("env");
    let index =
        env.iter().find(|e| e["name"].as_str() == Some("JOB_COMPLETION_INDEX")).expect("the index variable");
    assert_eq!(
        index["valueFrom"]["fieldRef"]["fieldPath"].as_str(),
        Some("metadata.annotations['batch.kubernetes.io/job-completion-index']")
    );
    let out = after("--out");
    let shard_prefix = out.strip_suffix("$(JOB_COMPLETION_INDEX)").expect("--out ends in the index");
    let merged = the_merge_reads_the_shards_on_their_volume(&merge, &pvc, pod, container, shard_prefix, &out);
    let mount = container["volumeMounts"][0]["mountPath"].as_str().expect("a mount");

    // The pods, here: /runs is a temporary folder, the cases fewer.
    let root = std::env::temp_dir().join(format!("quadcog-k8s-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let local = |path: &str| root.join(path.strip_prefix(mount).unwrap().trim_start_matches('/'));
    let pod_args = |k: Option<u64>| -> Vec<String> {
        let mut a: Vec<String> = args.clone();
        let cases = a.iter().position(|x| x == "--cases").unwrap() + 1;
        a[cases] = TEST_CASES.into();
        let o = a.iter().position(|x| x == "--out").unwrap() + 1;
        a[o] = match k {
            Some(k) => local(&expand(&out, "JOB_COMPLETION_INDEX", &k.to_string())).display().to_string(),
            None => root.join("whole").display().to_string(),
        };
        if k.is_none() {
            let s = a.iter().position(|x| x == "--shard").unwrap();
            a.drain(s..s + 2);
        }
        a.extend(TEST_MODELS.map(str::to_owned));
        a
    };
    let quadcog = || {
        let mut c = Command::new(env!("CARGO_BIN_EXE_quadcog"));
        c.env_remove("SLURM_ARRAY_TASK_ID").env_remove("JOB_COMPLETION_INDEX");
        c
    };
    for k in 0..n {
        let o =
            quadcog().args(pod_args(Some(k))).env("JOB_COMPLETION_INDEX", k.to_string()).output().unwrap();
        assert!(o.status.success(), "pod {k}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let o = quadcog().args(pod_args(None)).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The merge's glob, as the shell expands it.
    let parent = local(shard_prefix).parent().unwrap().to_owned();
    let name = Path::new(shard_prefix).file_name().unwrap().to_str().unwrap().to_owned();
    let mut shards: Vec<PathBuf> = std::fs::read_dir(&parent)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_str().unwrap().starts_with(&name))
        .collect();
    shards.sort();
    assert_eq!(shards.len() as u64, n);
    let o = quadcog()
        .arg("merge")
        .args(&shards)
        .args(["--out", local(&merged).to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for file in ["campaign.csv", "campaign.md"] {
        let (a, b) = (
            std::fs::read(root.join("whole").join(file)).unwrap(),
            std::fs::read(local(&merged).join(file)).unwrap(),
        );
        assert!(a == b, "{file}: the merged pods differ from the unsharded campaign");
    }
    std::fs::remove_dir_all(&root).unwrap();
}

/// The merge Job reads every shard's folder, runs the same image and
/// mounts the same claim at the same path as the shards; the folder it
/// writes.
fn the_merge_reads_the_shards_on_their_volume(
    merge: &Value,
    pvc: &Value,
    pod: &Value,
    container: &Value,
    shard_prefix: &str,
    out: &str,
) -> String {
    // The merge reads every shard's folder and runs the same image.
    let merge_pod = &merge["spec"]["template"]["spec"];
    let merge_container = &merge_pod["containers"][0];
    assert_eq!(merge_container["image"], container["image"], "the merge must run the build that ran");
    let merge_line = strings(&merge_container["args"]).join(" ");
    let merged = merge_line
        .strip_prefix(&format!("exec quadcog merge {shard_prefix}* --out "))
        .unwrap_or_else(|| panic!("the merge reads {shard_prefix}*: {merge_line}"))
        .to_owned();
    // One volume, the claim the PVC manifest makes, at the same path.
    let claim = pvc["metadata"]["name"].as_str().expect("a claim name");
    for p in [pod, merge_pod] {
        assert_eq!(p["volumes"][0]["persistentVolumeClaim"]["claimName"].as_str(), Some(claim));
        assert_eq!(p["restartPolicy"].as_str(), Some("Never"));
    }
    let mount = container["volumeMounts"][0]["mountPath"].as_str().expect("a mount");
    assert_eq!(merge_container["volumeMounts"][0]["mountPath"].as_str(), Some(mount));
    assert!(out.starts_with(mount) && merged.starts_with(mount), "both write on the volume");
    merged
}

/// The Slurm job script refuses to run outside an array, or in an array
/// that does not start at 0 (where `auto/N` would leave shards out), in one
/// line, before quadcog starts.
#[test]
fn the_slurm_task_script_refuses_what_would_lose_shards() {
    let script = deploy().join("slurm/shard.sbatch");
    let run = |vars: &[(&str, &str)]| {
        let mut c = Command::new("bash");
        c.arg(&script).args(["campaign", "--cases", "1", "--seed", "1"]);
        for v in
            ["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX"]
        {
            c.env_remove(v);
        }
        c.env("QUADCOG", "/nonexistent/quadcog").envs(vars.iter().copied());
        c.output().unwrap()
    };
    let o = run(&[]);
    assert_ne!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stderr).contains("submit as an array"));
    let o = run(&[
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_MAX", "3"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("the array must be 0-2"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

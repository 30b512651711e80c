//! Sharded ensembles: three strided shards of an MR-SI ensemble merged give exactly the unsharded
//! run's `ensemble.json`, `convergence.csv` and figures (byte for byte); the merge refuses a
//! repeated, missing, unfinished or foreign shard and an unsharded folder, naming it, with exit 2
//! and nothing written; `--shard` is refused for SR-MI and outside 1 <= K <= N.
use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::BIN;

fn gc(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

const BASE: [&str; 8] = [
    "ensemble",
    "--quiet",
    "--system",
    "steel-ptfe",
    "--mode",
    "mr-si",
    "--count",
    "5",
];

fn shard(cwd: &Path, k: usize, out: &str, extra: &[&str]) {
    let s = format!("{k}/3");
    let mut a: Vec<&str> = BASE.to_vec();
    a.extend(["--shard", &s, "--out", out]);
    a.extend(extra);
    ok(&gc(cwd, &a));
}

fn refused(cwd: &Path, args: &[&str], names: &[&str]) {
    let o = gc(cwd, args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    for n in names {
        assert!(err.contains(n), "{args:?}: {err} does not name {n}");
    }
    assert!(!cwd.join("never").exists(), "{args:?} wrote its output");
}

#[test]
fn merged_shards_equal_the_unsharded_run() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for k in 1..=3 {
        shard(d, k, &format!("s{k}"), &[]);
    }
    // Shard 1 of 3 holds members 0 and 3 only.
    let held: Vec<bool> = (0..5)
        .map(|k| d.join(format!("s1/members/{k:03}/summary.json")).exists())
        .collect();
    assert_eq!(held, [true, false, false, true, false]);
    assert!(!d.join("s1/ensemble.json").exists());
    ok(&gc(
        d,
        &["ensemble", "merge", "s3", "s1", "s2", "--out", "merged"],
    ));
    let mut full: Vec<&str> = BASE.to_vec();
    full.extend(["--out", "full"]);
    ok(&gc(d, &full));
    let mut files = vec!["ensemble.json".to_string(), "convergence.csv".to_string()];
    for e in std::fs::read_dir(d.join("full/figures")).unwrap().flatten() {
        files.push(format!("figures/{}", e.file_name().to_string_lossy()));
    }
    assert!(files.len() > 10, "{files:?}");
    for f in &files {
        let a = std::fs::read(d.join("full").join(f)).unwrap();
        let b =
            std::fs::read(d.join("merged").join(f)).unwrap_or_else(|e| panic!("merged/{f}: {e}"));
        assert!(a == b, "merged {f} differs from the unsharded run's");
    }

    // Refusals, each naming the folder at fault; nothing written.
    let m = |dirs: &[&'static str]| -> Vec<&'static str> {
        let mut v = vec!["ensemble", "merge"];
        v.extend(dirs);
        v.extend(["--out", "never"]);
        v
    };
    refused(d, &m(&["s1", "s2", "s2", "s3"]), &["s2", "2/3", "repeated"]);
    refused(d, &m(&["s1", "s3"]), &["shard 2/3 missing"]);
    refused(d, &m(&["s2", "s3"]), &["shard 1/3 missing"]);
    refused(d, &m(&["s1", "s2"]), &["shard 3/3 missing"]);
    refused(d, &m(&["s1", "s2", "full"]), &["full", "not a shard"]);
    shard(d, 3, "s3seed", &["--seed", "4"]);
    refused(d, &m(&["s1", "s2", "s3seed"]), &["s3seed", "disorder.seed"]);
    std::fs::remove_file(d.join("s2/members/004/summary.json")).unwrap();
    refused(d, &m(&["s1", "s2", "s3"]), &["s2", "unfinished", "4"]);
    // --shard itself.
    for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
        let mut a: Vec<&str> = BASE.to_vec();
        a.extend(["--shard", bad, "--out", "never"]);
        refused(d, &a, &["--shard", bad, "K/N"]);
    }
    refused(
        d,
        &[
            "ensemble",
            "--system",
            "steel-ptfe",
            "--mode",
            "sr-mi",
            "--shard",
            "1/2",
            "--out",
            "never",
        ],
        &["--shard", "mr-si"],
    );
}

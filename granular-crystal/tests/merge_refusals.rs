//! The shard merge refuses every incomplete set (issue 30, item 4), on shard folders made here
//! (a manifest with its shard and parameters, a summary per finished member): each single
//! missing shard of three (first, middle, last) and of five, a repeated shard, shards of
//! different N, an unfinished shard; every refusal names what is wrong and writes nothing.
//! (That merged complete shards equal the unsharded ensemble byte for byte is
//! `ensemble_shards.rs`, on real runs.)
use granular_crystal::AppError;
use granular_crystal::study::ensemble_merge::merge;
use std::path::{Path, PathBuf};

/// Shard `k/n` of an ensemble of `count` members, all of its members finished.
fn shard(root: &Path, name: &str, k: usize, n: usize, count: usize) -> PathBuf {
    let d = root.join(name);
    std::fs::create_dir_all(&d).unwrap();
    let manifest = serde_json::json!({
        "shard": {"k": k, "n": n},
        "disorder": {"count": count, "seed": 1, "mode": "mr-si"},
        "scene": {"system": "steel-ptfe"},
    });
    std::fs::write(d.join("manifest.json"), manifest.to_string()).unwrap();
    for m in (0..count).filter(|m| m % n == k - 1) {
        let md = d.join("members").join(format!("{m:03}"));
        std::fs::create_dir_all(&md).unwrap();
        std::fs::write(md.join("summary.json"), "{}").unwrap();
    }
    d
}

fn refused(root: &Path, dirs: &[PathBuf], wants: &[&str]) {
    let out = root.join("never");
    let err = match merge(dirs, &out, false) {
        Err(e) => e,
        Ok(_) => panic!("{dirs:?} merged"),
    };
    assert!(matches!(err, AppError::Invalid { .. }), "{err:?}");
    let msg = err.to_string();
    for w in wants {
        assert!(msg.contains(w), "{dirs:?}: {msg} does not say {w}");
    }
    assert!(!out.exists(), "{dirs:?}: wrote {}", out.display());
}

#[test]
fn every_single_missing_shard_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    for n in [3usize, 5] {
        let all: Vec<PathBuf> = (1..=n)
            .map(|k| shard(root, &format!("n{n}s{k}"), k, n, 7))
            .collect();
        for missing in 1..=n {
            let dirs: Vec<PathBuf> = all
                .iter()
                .enumerate()
                .filter(|(i, _)| i + 1 != missing)
                .map(|(_, d)| d.clone())
                .collect();
            refused(root, &dirs, &[&format!("shard {missing}/{n} missing")]);
            // In any order.
            let rev: Vec<PathBuf> = dirs.iter().rev().cloned().collect();
            refused(root, &rev, &[&format!("shard {missing}/{n} missing")]);
        }
        // Only one shard of several.
        refused(root, &all[n - 1..], &["missing"]);
    }
}

#[test]
fn repeated_foreign_and_unfinished_shards_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    let s: Vec<PathBuf> = (1..=3)
        .map(|k| shard(root, &format!("s{k}"), k, 3, 7))
        .collect();
    // A shard twice, even with every shard there (first, last, the same folder twice).
    for dup in 0..3 {
        let mut dirs = s.clone();
        dirs.push(s[dup].clone());
        refused(root, &dirs, &["repeated", &format!("shard {}/3", dup + 1)]);
    }
    let copy = shard(root, "s2copy", 2, 3, 7);
    refused(
        root,
        &[s[0].clone(), s[1].clone(), copy, s[2].clone()],
        &["s2copy", "repeated", "2/3"],
    );
    // Shards of another split: 3/4 among thirds, and the same k of another N.
    let q = shard(root, "q3of4", 3, 4, 7);
    refused(
        root,
        &[s[0].clone(), s[1].clone(), q.clone()],
        &["q3of4", "3/4", "the same N"],
    );
    refused(
        root,
        &[q, s[0].clone(), s[1].clone(), s[2].clone()],
        &["3/4", "the same N"],
    );
    let halves: Vec<PathBuf> = (1..=2)
        .map(|k| shard(root, &format!("h{k}"), k, 2, 7))
        .collect();
    refused(
        root,
        &[halves[0].clone(), s[1].clone(), s[2].clone()],
        &["the same N"],
    );
    // Another count is another ensemble.
    let other = shard(root, "count9", 3, 3, 9);
    refused(
        root,
        &[s[0].clone(), s[1].clone(), other],
        &["count9", "other parameters"],
    );
    // An unfinished member of the last shard (member 5 = 3rd shard's second).
    std::fs::remove_file(s[2].join("members/005/summary.json")).unwrap();
    refused(root, &s, &["s3", "unfinished", "5"]);
}

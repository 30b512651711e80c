//! Interruptions and file permissions, on the built binary: an ensemble stopped by SIGINT or
//! SIGTERM exits 130 / 143 within the grace period with one line naming what was kept and how to
//! resume, keeps its finished members, leaves no staging folder, and resumes to exactly the
//! uninterrupted `ensemble.json`; after SIGKILL the next run removes the staging folders of dead
//! local owners only (not a live process's, not another machine's) and again resumes to the same
//! bits. Every output file and folder gets the permissions the umask gives (0022 and 0077).
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::BIN;

const COUNT: usize = 6;

fn args(out: &Path) -> Vec<String> {
    [
        "ensemble",
        "--quiet",
        "--system",
        "steel-ptfe",
        "--mode",
        "mr-si",
        "--count",
        &COUNT.to_string(),
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn spawn(out: &Path) -> Child {
    Command::new(BIN)
        .args(args(out))
        .env("RAYON_NUM_THREADS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn run_to_end(out: &Path) -> std::process::Output {
    let o = Command::new(BIN).args(args(out)).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn finished(out: &Path) -> usize {
    (0..COUNT)
        .filter(|k| out.join(format!("members/{k:03}/summary.json")).exists())
        .count()
}

/// Waits for the first finished member, so that the signal falls in the middle of the run.
fn wait_first_member(child: &mut Child, out: &Path) {
    let start = Instant::now();
    while finished(out) == 0 {
        assert!(start.elapsed() < Duration::from_secs(300), "no member");
        assert!(child.try_wait().unwrap().is_none(), "run ended early");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn staging(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".granular-crystal-staging-")
        })
        .collect()
}

fn signal(child: &Child, sig: &str) {
    let s = Command::new("kill")
        .args([format!("-{sig}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(s.success());
}

/// The uninterrupted ensemble, computed once per test.
fn reference(tmp: &Path) -> Vec<u8> {
    let fresh = tmp.join("fresh");
    run_to_end(&fresh);
    std::fs::read(fresh.join("ensemble.json")).unwrap()
}

fn stopped_by(sig: &str, code: i32) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ens");
    let mut child = spawn(&out);
    wait_first_member(&mut child, &out);
    signal(&child, sig);
    let t = Instant::now();
    let o = child.wait_with_output().unwrap();
    let took = t.elapsed();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{err}");
    // Stopped by the run itself, not by the watchdog's backstop.
    assert!(took < Duration::from_millis(2500), "{took:?}");
    assert!(!err.contains("did not stop"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let kept = finished(&out);
    assert!((1..COUNT).contains(&kept), "{kept} members");
    assert!(
        err.contains(&format!("interrupted by SIG{sig}"))
            && err.contains(&format!("{kept} of {COUNT} members"))
            && err.contains("resume"),
        "{err}"
    );
    assert!(staging(&out).is_empty(), "{:?}", staging(&out));
    assert!(!out.join("ensemble.json").exists());
    let first = std::fs::read(out.join("members/000/summary.json")).unwrap();
    run_to_end(&out);
    assert_eq!(
        std::fs::read(out.join("members/000/summary.json")).unwrap(),
        first,
        "a finished member was recomputed"
    );
    assert_eq!(
        std::fs::read(out.join("ensemble.json")).unwrap(),
        reference(tmp.path()),
        "resumed ensemble.json differs from the uninterrupted one"
    );
}

#[test]
fn sigint_stops_cleanly_and_resumes_to_the_same_bits() {
    stopped_by("INT", 130);
}

#[test]
fn sigterm_stops_cleanly_and_resumes_to_the_same_bits() {
    stopped_by("TERM", 143);
}

/// SIGKILL cannot be handled: the next run cleans up after it. Planted beside the run: a staging
/// folder of a dead local process (removed), one of a live process (this test: kept) and one of
/// another machine (kept).
#[test]
fn after_sigkill_only_dead_owners_staging_is_removed() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ens");
    let mut child = spawn(&out);
    wait_first_member(&mut child, &out);
    child.kill().unwrap();
    child.wait().unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .unwrap()
        .trim()
        .to_string();
    let mut gone = Command::new("true").spawn().unwrap();
    let dead_pid = gone.id();
    gone.wait().unwrap();
    let plant = |name: String| {
        let p = out.join(name);
        std::fs::create_dir_all(p.join("figures")).unwrap();
        std::fs::write(p.join("figures/x.svg"), b"x").unwrap();
        p
    };
    let dead = plant(format!(
        ".granular-crystal-staging-{dead_pid}@{host}-abc123"
    ));
    let live = plant(format!(
        ".granular-crystal-staging-{}@{host}-def456",
        std::process::id()
    ));
    let other = plant(format!(
        ".granular-crystal-staging-{dead_pid}@elsewhere-ghi789"
    ));
    run_to_end(&out);
    assert!(!dead.exists(), "a dead run's staging folder was left");
    assert!(live.exists(), "a live run's staging folder was removed");
    assert!(
        other.exists(),
        "another machine's staging folder was removed"
    );
    assert_eq!(staging(&out).len(), 2);
    assert_eq!(
        std::fs::read(out.join("ensemble.json")).unwrap(),
        reference(tmp.path())
    );
}

fn modes(dir: &Path, out: &mut Vec<(PathBuf, u32, bool)>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        let m = std::fs::metadata(&p).unwrap();
        out.push((p.clone(), m.permissions().mode() & 0o777, m.is_dir()));
        if m.is_dir() {
            modes(&p, out);
        }
    }
}

/// Under umask 0022 files are 0644 and folders 0755; under 0077, 0600 and 0700: every file and
/// folder of an ensemble with its figures (members written one by one, the report staged).
#[test]
fn files_get_the_umask_permissions() {
    for (umask, file, dir) in [("0022", 0o644, 0o755), ("0077", 0o600, 0o700)] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("ens");
        let cmd = format!(
            "umask {umask} && exec '{BIN}' ensemble --quiet --system steel-ptfe --mode mr-si \
             --count 1 --out '{}'",
            out.display()
        );
        let o = Command::new("sh").args(["-c", &cmd]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let mut all = vec![];
        modes(&out, &mut all);
        assert!(all.iter().any(|e| e.0.ends_with("ensemble.json")));
        assert!(
            all.iter()
                .any(|e| e.0.extension().is_some_and(|x| x == "png"))
        );
        for (p, m, is_dir) in all {
            let want = if is_dir { dir } else { file };
            assert_eq!(m, want, "umask {umask}: {} is {m:o}", p.display());
        }
    }
}

fn staging_anywhere(dir: &Path, found: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            if p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".granular-crystal-staging-")
            {
                found.push(p.clone());
            }
            staging_anywhere(&p, found);
        }
    }
}

/// The default study (`paper`) interrupted twice, as the user did (`timeout -s INT`):
/// each time exit 130 with one line counting the kept members, no staging folder anywhere; then
/// it resumes to the end.
#[test]
fn paper_interrupted_twice_leaves_no_staging() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("paper");
    let args = [
        "paper",
        "--quiet",
        "--count",
        "3",
        "--out",
        out.to_str().unwrap(),
    ];
    for _ in 0..2 {
        let child = Command::new(BIN)
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let first = out.join("steel-ptfe/mr-si/manifest.json");
        while !first.exists() && start.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(10));
        }
        std::thread::sleep(Duration::from_millis(700));
        signal(&child, "INT");
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(130), "{err}");
        // One line for the interruption; a resumed ensemble also says what it found ("N of M
        // members found, K to run", one line per ensemble it opens).
        let other: Vec<&str> = (err.trim().lines())
            .filter(|l| !l.contains(" members found, "))
            .collect();
        assert_eq!(other.len(), 1, "{err}");
        assert!(err.contains("ensemble members kept"), "{err}");
        let mut found = vec![];
        staging_anywhere(&out, &mut found);
        assert!(found.is_empty(), "{found:?}");
    }
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("delrin-steel/mr-si/ensemble.json").exists());
}

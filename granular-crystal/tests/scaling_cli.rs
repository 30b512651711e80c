//! The `scaling` subcommand's contract through the built binary, on small sizes only: the CSV's
//! columns and rows, the chart, and bad input (exit code 2, one line naming the flag, nothing
//! written).

mod common;
use common::gc;

/// `N × N` spheres and `(N − 1)²` intruders; contacts: `2N(N − 1)` sphere–sphere, four per
/// intruder.
fn expected_counts(n: usize) -> (usize, usize) {
    (
        n * n + (n - 1) * (n - 1),
        2 * n * (n - 1) + 4 * (n - 1) * (n - 1),
    )
}

#[test]
fn scaling_csv_and_chart() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s");
    let o = gc(
        &[
            "scaling",
            "--sizes",
            "4,10",
            "--threads",
            "1,2",
            "--steps",
            "20",
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("scaling.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "particles,contacts,threads,ns_per_step,ns_per_particle_step,ns_per_contact_step,\
             bytes_per_particle"
        )
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().expect(l)).collect())
        .collect();
    let expected = [(4, 1.0), (4, 2.0), (10, 1.0), (10, 2.0)];
    assert_eq!(rows.len(), expected.len(), "{csv}");
    for (r, &(n, threads)) in rows.iter().zip(&expected) {
        let (particles, contacts) = expected_counts(n);
        assert_eq!(r.len(), 7, "{csv}");
        assert_eq!(r[0], particles as f64, "{csv}");
        assert_eq!(r[1], contacts as f64, "{csv}");
        assert_eq!(r[2], threads, "{csv}");
        assert!(r[3] > 0.0 && r[3].is_finite(), "{csv}");
        // The derived columns are the step time over particles and contacts (to the 4 decimals
        // written, relative 1e-3 for the smallest values).
        for (k, count) in [(4, particles), (5, contacts)] {
            let want = r[3] / count as f64;
            assert!(
                (r[k] - want).abs() <= 1e-4 + 1e-3 * want,
                "col {k}: {} vs {want}",
                r[k]
            );
        }
        // State (pos, vel 16 B each, inverse mass and radius 8 B, species 4 B) and cached forces
        // (16 B): more than 68 B per particle; and well under a few kB. (The lattice's grid term
        // keeps no per-contact arrays when its bonds are identical, as here.)
        let floor = 68.0;
        assert!(
            r[6] > floor && r[6] < 4096.0,
            "bytes/particle {} ({csv})",
            r[6]
        );
    }
    // The same size measures the same memory at every thread count.
    assert_eq!(rows[0][6], rows[1][6]);
    for ext in ["svg", "png"] {
        let f = out.join(format!("figures/scaling.{ext}"));
        assert!(
            std::fs::metadata(&f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
}

#[test]
fn scaling_bad_inputs() {
    for (args, field) in [
        (&["--sizes", "5"][..], "--sizes"),
        (&["--sizes", "2"][..], "--sizes"),
        (&["--sizes", "4,x"][..], "--sizes"),
        (&["--sizes", "-4"][..], "--sizes"),
        (&["--threads", "0"][..], "--threads"),
        (&["--threads", "-1"][..], "--threads"),
        (&["--threads", "1,999"][..], "--threads"),
        (&["--steps", "0"][..], "--steps"),
        (&["--steps", "-3"][..], "--steps"),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let mut all = vec!["scaling", "--quiet", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let o = gc(&all, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(field),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{args:?}: created {}", out.display());
    }
}

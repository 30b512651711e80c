//! Every figure the tool writes, read as a journal's figure editor would (`dem_viz::audit`):
//! no title over 90 characters, wrapped, or carrying a long float or an internal key (the old
//! `m0.14142135623730953-k0.0357…` inset titles); every axis labelled with its unit (the old
//! convergence axis "ratio", the order charts' bare "error"); no legend box over a data point
//! (the old front_shapes and convergence legends). Small runs of each figure-writing
//! subcommand (crystal and ensemble through `paper`, disorder-sweep, regime-map, extended,
//! accuracy, scaling, dissipation, dispersion), in process, so that the
//! drawing is recorded; every SVG written must have been recorded (none escapes the check).
use dem_viz::audit::{self, Rules};
use std::path::{Path, PathBuf};

fn svgs(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            svgs(&p, out);
        } else if p.extension().is_some_and(|x| x == "svg") {
            out.push(p);
        }
    }
}

/// The path of one of the crate's scene files.
fn scene(name: &str) -> String {
    format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

/// Runs the tool in process on `args` with `--out DIR/name`; returns the folder.
fn run(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut a = vec!["granular-crystal", "--quiet"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let code = granular_crystal::cli::main_with(&a);
    assert_eq!(code, 0, "{a:?} failed");
    out
}

#[test]
fn every_figure_reads_as_a_journal_figure() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let (outs, drawn) = audit::record(|| {
        vec![
            // Every pair's crystal figures and the fronts compared (the old legend covered
            // delrin–steel's Y18 peak), then an ensemble's figures (profiles, traces with
            // members and mean, convergence), a sweep, a map with its insets, an extended run.
            run(d, "paper", &["paper", "--ideal-only"]),
            run(
                d,
                "ensemble",
                &[
                    "ensemble",
                    "--system",
                    "steel-steel",
                    "--mode",
                    "mr-si",
                    "--count",
                    "3",
                ],
            ),
            run(
                d,
                "sweep",
                &[
                    "disorder-sweep",
                    "--system",
                    "steel-steel",
                    "--tolerance-scales",
                    "0.5,1",
                    "--count",
                    "2",
                    "--mode",
                    "mr-si",
                ],
            ),
            run(
                d,
                "map",
                &[
                    "regime-map",
                    "--mass-ratios",
                    "0.05,1",
                    "--stiffness-ratios",
                    "0.01,1",
                    "--size",
                    "12",
                    "--mark",
                    "mine=0.3,0.5",
                ],
            ),
            run(
                d,
                "extended",
                &["extended", "--system", "steel-steel", "--size", "20"],
            ),
            // The accuracy study's charts (work–precision, stability with its threshold line,
            // the two order charts), scaling and speed-up (34: the smallest even size run on
            // more than one thread; three sizes, so that no two-point series on one thread
            // count can pass for a reference line), the damped crystals and chain, two band structures (the
            // diatomic chain has a gap: its edges are reference lines).
            run(
                d,
                "accuracy",
                &["accuracy", "--system", "chain", "--sweep", "1,2"],
            ),
            run(
                d,
                "scaling",
                &[
                    "scaling",
                    "--sizes",
                    "4,10,34",
                    "--threads",
                    "1,2",
                    "--steps",
                    "20",
                ],
            ),
            run(
                d,
                "dissipation",
                &["dissipation", "--scene", &scene("steel-steel")],
            ),
            run(
                d,
                "bands",
                &[
                    "dispersion",
                    "--system",
                    "steel-ptfe",
                    "--precompression",
                    "10",
                ],
            ),
            run(
                d,
                "bands-chain",
                &[
                    "dispersion",
                    "--chain",
                    "steel,delrin",
                    "--precompression",
                    "10",
                ],
            ),
        ]
    });
    let mut written = Vec::new();
    for o in &outs {
        svgs(o, &mut written);
    }
    // Every check adds to one list, so that each planted fault shows in one run.
    let mut problems = Vec::new();
    let recorded: Vec<&PathBuf> = drawn.iter().map(|d| &d.file).collect();
    for f in &written {
        // Figures are staged, then renamed: compare by file name.
        let name = f.file_name().unwrap();
        if !recorded.iter().any(|r| r.file_name() == Some(name)) {
            problems.push(format!(
                "{} was written but not recorded (drawn where the audit does not see?)",
                f.display()
            ));
        }
    }
    if written.len() < 30 {
        problems.push(format!("only {} figures written", written.len()));
    }
    // Named for what they show: delrin–steel's configuration 2 on delrin–steel only, and the
    // traces in the quantity the statistics use (|a|) beside a_x and a_y.
    for f in &written {
        let p = f.display().to_string();
        if p.contains("traces_config2_delrin_steel") && !p.contains("/delrin-steel/") {
            problems.push(format!("{p}: another pair's figure"));
        }
    }
    for name in [
        "accuracy/figures/chain_stability.svg",
        "accuracy/figures/orders_hertz.svg",
        "scaling/figures/scaling.svg",
        "scaling/figures/speedup.svg",
        "dissipation/figures/chain_peak_decay.svg",
        "dissipation/figures/steel-steel_x1_peaks.svg",
        "bands/figures/bands.svg",
        "bands-chain/figures/bands.svg",
        "paper/steel-ptfe/figures/traces_config1_abs.svg",
        "ensemble/figures/traces_config1_mr-si_abs.svg",
        "paper/delrin-steel/figures/traces_config2_delrin_steel_abs.svg",
    ] {
        if !d.join(name).is_file() {
            problems.push(format!("{name} missing"));
        }
    }
    for dr in &drawn {
        problems.extend(audit::faults(dr, &Rules::default()));
        // Typeset, not typed: no literal underscore in a title or label (E_c/E_s).
        for s in dr.titles.iter().chain(&dr.axis_labels) {
            if s.contains('_') {
                problems.push(format!("{}: '{s}' shows an underscore", dr.file.display()));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{} problems in {} figures:\n{}",
        problems.len(),
        drawn.len(),
        problems.join("\n")
    );
}

/// The checker itself: each old fault, planted in a record, is found.
#[test]
fn the_audit_finds_each_old_fault() {
    let good = audit::Drawn {
        file: "f.svg".into(),
        size: (1000, 700),
        titles: vec!["steel–steel: peak along X1".into()],
        axis_labels: vec![
            "row Y on the X1 line (column X8)".into(),
            "peak |a| (m/s²)".into(),
        ],
        legends: vec![(700, 50, 950, 150)],
        plot_areas: vec![(100, 40, 960, 600)],
        points: vec![(200, 300), (650, 120)],
        wrapped: vec![],
        lines: vec![vec![(200, 300), (650, 120)]],
    };
    let r = Rules::default();
    assert!(
        audit::faults(&good, &r).is_empty(),
        "{:?}",
        audit::faults(&good, &r)
    );
    let plant = |f: &dyn Fn(&mut audit::Drawn), expect: &str| {
        let mut d = good.clone();
        f(&mut d);
        let v = audit::faults(&d, &r);
        assert!(
            v.iter().any(|x| x.contains(expect)),
            "planted '{expect}' not found: {v:?}"
        );
    };
    plant(&|d| d.points.push((800, 100)), "covers the data point");
    plant(&|d| d.points.push((695, 100)), "covers the data point");
    plant(
        &|d| {
            d.titles.push(
                "m0.14142135623730953-k0.03567621345008161 (m 0.141, E 0.0357): directional, cross"
                    .into(),
            )
        },
        "long number",
    );
    plant(&|d| d.titles.push("m0.141-k0.0357".into()), "internal key");
    plant(&|d| d.titles.push("x".repeat(91)), "characters");
    plant(&|d| d.wrapped.push("a long panel title".into()), "wrapped");
    plant(&|d| d.axis_labels[1] = "ratio".into(), "no unit");
    plant(&|d| d.axis_labels[1] = "error".into(), "no unit");
    plant(&|d| d.axis_labels[1] = String::new(), "no label");
    plant(&|d| d.axis_labels.clear(), "no axis labels");
    // The old stability chart's "run stopped (1 %)" series and the bands' corner lines.
    plant(
        &|d| d.lines.push(vec![(100, 500), (960, 500)]),
        "horizontal line across the plot",
    );
    plant(
        &|d| d.lines.push(vec![(400, 40), (400, 600)]),
        "vertical line across the plot",
    );
}

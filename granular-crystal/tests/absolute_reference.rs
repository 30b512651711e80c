//! Absolute results against an independent computation: LAMMPS.
//!
//! `tests/data/lammps/` holds the leading pulses (peak, peak time, arrival time) of every sensor
//! and profile position of the four ideal 20 × 20 crystals, and the solitary-wave speed and peak
//! force of a steel and a delrin chain, computed by LAMMPS (`pair_style granular` hertz,
//! `fix nve`) at dt = 2.5e-8 s from the peer's own data files and analysed by a separate Python
//! implementation of the leading-pulse definitions. `make_reference.py` there makes them (and
//! says how); doubling its step moves no number by more than 1.1e-6.
//!
//! This code runs the same scenes at its automatic step and must agree to
//! * `PEAK_TOL` = 1e-3 relative on every peak (measured: at most 2.2e-4, the default step's own
//!   error, see `docs/accuracy.md`),
//! * `TIME_TOL` = 0.1 of this run's step on every peak and arrival time (measured: at most
//!   0.03 steps),
//! * `CHAIN_TOL` = 1e-3 relative on the chain's speed and force (measured: 1.4e-4).
//!
//! A 2 % error in any constant of the materials table or a 5 % error in a mass moves at least
//! one of these numbers by several times its tolerance: each was planted once (see the note
//! of issue 22) and failed here.
use granular_crystal::model::materials::MaterialTable;
use granular_crystal::model::scene::{IntegratorKind, Scene};
use granular_crystal::run::chain::{ChainSpec, run_chain};
use granular_crystal::run::crystal::{CrystalRun, run_crystal};
use std::collections::BTreeMap;

const PEAK_TOL: f64 = 1e-3;
/// In steps of the run (`run.dt`).
const TIME_TOL: f64 = 0.1;
const CHAIN_TOL: f64 = 1e-3;
/// The reference's records: 2 ms after the impact.
const T_END: f64 = 2e-3;

fn data(name: &str) -> Vec<Vec<String>> {
    let path = format!("{}/tests/data/lammps/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The leading pulse of this run at position `name` (`X<col>Y<row>`): a sensor, or a position
/// of the X8 column, the mid row or the 45° line.
fn pulse_at(run: &CrystalRun, name: &str) -> Option<dem_core::Pulse> {
    if let Some(k) = run.sensor(name) {
        return run.pulses[k];
    }
    let (x, y) = name[1..].split_once('Y')?;
    let (x, y): (usize, usize) = (x.parse().ok()?, y.parse().ok()?);
    if x == run.column_x {
        return run.column[y - 1];
    }
    if y == run.scene.ny / 2 {
        return run.row[x - 1];
    }
    run.diagonal.iter().find(|(p, _)| *p == (x, y))?.1
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn ideal_crystals_against_lammps() {
    let rows = data("crystal_reference.csv");
    let mut report = Vec::new();
    for system in ["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"] {
        let mut scene = Scene::for_system(system).unwrap().resolve().unwrap();
        scene.integrator = IntegratorKind::Verlet;
        scene.figures = false;
        scene.t_end = Some(T_END);
        let run = run_crystal(&scene, None, None).unwrap();
        let (mut worst_peak, mut worst_time) = (0.0f64, 0.0f64);
        let mine = rows.iter().filter(|r| r[0] == system);
        let mut n = 0;
        for r in mine {
            n += 1;
            let reference: Vec<f64> = r[2..5].iter().map(|v| v.parse().unwrap()).collect();
            let p = pulse_at(&run, &r[1]).unwrap_or_else(|| panic!("{system} {}: no pulse", r[1]));
            let e_peak = rel(p.peak, reference[0]);
            let e_time = (p.peak_time - reference[1])
                .abs()
                .max((p.arrival_time - reference[2]).abs())
                / run.dt;
            assert!(
                e_peak < PEAK_TOL && e_time < TIME_TOL,
                "{system} {}: peak {:.6e} vs LAMMPS {:.6e} ({e_peak:.1e}), peak time {:.6e} vs \
                 {:.6e}, arrival {:.6e} vs {:.6e} (worst time error {e_time:.3} steps)",
                r[1],
                p.peak,
                reference[0],
                p.peak_time,
                reference[1],
                p.arrival_time,
                reference[2]
            );
            worst_peak = worst_peak.max(e_peak);
            worst_time = worst_time.max(e_time);
        }
        assert!(n >= 40, "{system}: only {n} reference positions");
        report.push(format!(
            "{system}: {n} positions, worst peak {worst_peak:.1e}, worst time {worst_time:.3} steps"
        ));
    }
    println!("{}", report.join("\n"));
}

#[test]
fn chains_against_lammps() {
    let table = MaterialTable::new(&BTreeMap::new()).unwrap();
    for r in data("chain_reference.csv") {
        let v: Vec<f64> = r[1..].iter().map(|v| v.parse().unwrap()).collect();
        let spec = ChainSpec {
            n: v[0] as usize,
            material_name: r[0].clone(),
            material: table.get("--material", &r[0]).unwrap(),
            radius: 19.05e-3 / 2.0,
            velocity: v[1],
            integrator: IntegratorKind::Verlet,
            dt: None,
            accuracy: None,
            precision: Default::default(),
            damping: None,
            lead: Default::default(),
        };
        let run = run_chain(&spec, None).unwrap();
        let (e_speed, e_force) = (rel(run.wave_speed, v[2]), rel(run.peak_force, v[3]));
        println!("chain {}: speed {e_speed:.1e}, force {e_force:.1e}", r[0]);
        assert!(
            e_speed < CHAIN_TOL && e_force < CHAIN_TOL,
            "chain {}: speed {} vs LAMMPS {} ({e_speed:.1e}), peak force {} vs {} ({e_force:.1e})",
            r[0],
            run.wave_speed,
            v[2],
            run.peak_force,
            v[3]
        );
    }
}

/// The app's materials table against Table I of the paper as printed: `tests/data/paper_table1.txt`
/// holds the table's lines verbatim from the paper's text (`../shared/seed/`, lines 66–71; checked
/// against it when that folder is beside the checkout).
#[test]
fn materials_table_is_the_papers_table_one() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let table = std::fs::read_to_string(format!("{dir}/tests/data/paper_table1.txt")).unwrap();
    let seed =
        format!("{dir}/../../shared/seed/leonard-daraio-awasthi-geubelle-2012-weak-disorder.txt");
    if let Ok(paper) = std::fs::read_to_string(&seed) {
        assert!(
            paper.contains(&table),
            "the excerpt is not verbatim in {seed}"
        );
    }
    let names = [
        ("Stainless steel (type 316)", "steel"),
        ("Delrin", "delrin"),
        ("PTFE", "ptfe"),
    ];
    let mut seen = 0;
    for line in table.lines() {
        let cols: Vec<&str> = line.split('\t').collect();
        let Some(&(_, name)) = names.iter().find(|n| n.0 == cols[0]) else {
            continue;
        };
        let printed: Vec<f64> = cols[1..]
            .iter()
            .map(|c| c.trim().parse().unwrap())
            .collect();
        let m = granular_crystal::model::materials::BUILTIN
            .iter()
            .find(|b| b.0 == name)
            .unwrap();
        // Density kg/m³, Young's modulus GPa, Poisson's ratio, exactly as printed.
        assert_eq!(
            (m.1, m.2 / 1e9, m.3),
            (printed[0], printed[1], printed[2]),
            "{name}"
        );
        seen += 1;
    }
    assert_eq!(seen, 3, "Table I has three materials");
}

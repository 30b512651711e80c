//! Band structures of periodic lattices (`dem_core::bloch`) against closed forms: the
//! precompressed monatomic chain (to 1e-10), the diatomic chain's gap edges, the square lattice's
//! branches with the geometric term's negative transverse branch, the triangular lattice's
//! long-wave sound speeds, and the centered-square crystal's optical frequency at Γ.
use dem_contacts::{Hertz, TensionCutoff, k_sphere_sphere};
use dem_core::{
    BandPath, Body, Geometric, Lattice, Material, PeriodicModel, UnitCell, Vec2, bands,
};
use dem_lattices::{CenteredSquare, Chain, Hexagonal, PeriodicChain};

const R: f64 = 9.525e-3;

fn steel() -> Material {
    Material::new(8000.0, 193e9, 0.3).unwrap()
}
fn delrin() -> Material {
    Material::new(1400.0, 3.1e9, 0.35).unwrap()
}

/// The cell squeezed so that a contact of two spheres of radius `r` (stiffness `k`) carries `f`.
fn squeezed(cell: &UnitCell, r: f64, k: f64, f: f64) -> (UnitCell, f64) {
    let delta = (f / k).powf(2.0 / 3.0);
    (cell.scaled((2.0 * r - delta) / (2.0 * r)), delta)
}

fn model(cell: &UnitCell, bodies: &[Body], geometric: Geometric) -> PeriodicModel {
    PeriodicModel::new(cell.clone(), bodies, &TensionCutoff(Hertz), geometric).unwrap()
}

/// Monatomic chain under F0: δ0 = (F0/k)^{2/3}, K = (3/2) k δ0^{1/2},
/// ω(q) = 2 √(K/m) |sin(qa/2)|, to 1e-10 over the zone.
#[test]
fn monatomic_chain_matches_closed_form() {
    let s = Body::sphere(R, steel()).unwrap();
    let k = k_sphere_sphere(steel().effective_modulus(&steel()), R, R);
    let f0 = 10.0;
    let cell0 = Chain { n: 1, radius: R }.unit_cell().unwrap();
    let (cell, delta) = squeezed(&cell0, R, k, f0);
    let m = model(&cell, &[s], Geometric::Included);
    let d0 = (f0 / k).powf(2.0 / 3.0);
    assert!((m.bond_overlaps()[0] - d0).abs() <= 1e-10 * d0);
    assert!((m.bond_forces()[0] - f0).abs() <= 1e-10 * f0);
    let kk = 1.5 * k * d0.sqrt();
    let a = 2.0 * R - delta;
    for i in 0..=50 {
        let q = std::f64::consts::PI / a * i as f64 / 50.0;
        let w = m.frequencies(Vec2::new(q, 0.0)).unwrap();
        let expect = 2.0 * (kk / s.mass).sqrt() * (q * a / 2.0).sin().abs();
        assert_eq!(w.len(), 1);
        assert!(
            (w[0] - expect).abs() <= 1e-10 * (2.0 * (kk / s.mass).sqrt()),
            "q = {q}: {} vs {expect}",
            w[0]
        );
    }
}

/// Steel–delrin diatomic chain under F: the acoustic band tops at √(2K/m_heavy) and the optical
/// band starts at √(2K/m_light) (both at q = π/a), the optical band tops at √(2K(1/m₁+1/m₂))
/// (q = 0); the band computation's gap is exactly these edges.
#[test]
fn diatomic_chain_gap_edges() {
    let (s, d) = (
        Body::sphere(R, steel()).unwrap(),
        Body::sphere(R, delrin()).unwrap(),
    );
    let k = k_sphere_sphere(steel().effective_modulus(&delrin()), R, R);
    let f = 5.0;
    let cell0 = PeriodicChain {
        cells: 1,
        radii: vec![R, R],
    }
    .unit_cell()
    .unwrap();
    let (cell, delta) = squeezed(&cell0, R, k, f);
    let m = model(&cell, &[s, d], Geometric::Included);
    let kk = 1.5 * k * delta.sqrt();
    let b = bands(&m, &BandPath::standard(&cell).unwrap(), 200).unwrap();
    let gaps = b.gaps();
    assert_eq!(gaps.len(), 1);
    let lower = (2.0 * kk / s.mass).sqrt();
    let upper = (2.0 * kk / d.mass).sqrt();
    assert!((gaps[0].lower - lower).abs() <= 1e-10 * lower, "{gaps:?}");
    assert!((gaps[0].upper - upper).abs() <= 1e-10 * upper, "{gaps:?}");
    let top = b.omega.iter().map(|w| w[1]).fold(0.0, f64::max);
    let expect = (2.0 * kk * (1.0 / s.mass + 1.0 / d.mass)).sqrt();
    assert!((top - expect).abs() <= 1e-10 * expect);
}

/// The square packing (no intruders) along Γ–X: the longitudinal branch 2√(K/m) sin(qa/2), and
/// the transverse branch from the geometric term only, ω² = −4F/(d m) sin²(qa/2) < 0: nothing
/// resists shear in a compressed square packing of spheres. Without the geometric term the
/// transverse branch is flat at 0.
#[test]
fn square_packing_branches_and_negative_transverse() {
    let s = Body::sphere(R, steel()).unwrap();
    let k = k_sphere_sphere(steel().effective_modulus(&steel()), R, R);
    let f = 20.0;
    let lat = CenteredSquare {
        intruders: false,
        ..CenteredSquare::new(1, 1, R)
    };
    let (cell, delta) = squeezed(&lat.unit_cell().unwrap(), R, k, f);
    let a = 2.0 * R - delta;
    let kk = 1.5 * k * delta.sqrt();
    let with = model(&cell, &[s], Geometric::Included);
    let without = model(&cell, &[s], Geometric::Omitted);
    for i in 1..=10 {
        let q = std::f64::consts::PI / a * i as f64 / 10.0;
        let sn = (q * a / 2.0).sin();
        let w = with.frequencies(Vec2::new(q, 0.0)).unwrap();
        let long = 2.0 * (kk / s.mass).sqrt() * sn;
        let trans = -2.0 * (f / (a * s.mass)).sqrt() * sn;
        assert!(
            (w[0] - trans).abs() <= 1e-9 * trans.abs(),
            "{w:?} vs {trans}"
        );
        assert!((w[1] - long).abs() <= 1e-9 * long);
        let w0 = without.frequencies(Vec2::new(q, 0.0)).unwrap();
        assert!(w0[0].abs() <= 1e-6 * long && (w0[1] - long).abs() <= 1e-9 * long);
    }
}

/// The triangular packing with central springs (no geometric term): long-wave sound speeds
/// c_L = a √(9K/(8m)) and c_T = a √(3K/(8m)), in every direction.
#[test]
fn hexagonal_sound_speeds() {
    let s = Body::sphere(R, steel()).unwrap();
    let k = k_sphere_sphere(steel().effective_modulus(&steel()), R, R);
    let f = 20.0;
    let (cell, delta) = squeezed(&Hexagonal::new(1, 1, R).unit_cell().unwrap(), R, k, f);
    let a = 2.0 * R - delta;
    let kk = 1.5 * k * delta.sqrt();
    let m = model(&cell, &[s], Geometric::Omitted);
    let (cl, ct) = (
        a * (9.0 * kk / (8.0 * s.mass)).sqrt(),
        a * (3.0 * kk / (8.0 * s.mass)).sqrt(),
    );
    let qn = 1e-4 / a;
    for th in [0.0f64, 0.3, 1.1] {
        let q = Vec2::new(th.cos(), th.sin()) * qn;
        let w = m.frequencies(q).unwrap();
        assert!((w[0] / qn - ct).abs() <= 1e-6 * ct, "{} vs {ct}", w[0] / qn);
        assert!((w[1] / qn - cl).abs() <= 1e-6 * cl, "{} vs {cl}", w[1] / qn);
    }
    // The standard path is Γ–K–M–Γ with K at 4π/(3a) and M at 2π/(√3 a).
    let p = BandPath::standard(&cell).unwrap();
    let labels: Vec<&str> = p.points.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(labels, ["Γ", "K", "M", "Γ"]);
    let pi = std::f64::consts::PI;
    assert!((p.points[1].1.norm() - 4.0 * pi / (3.0 * a)).abs() <= 1e-12 / a);
    assert!((p.points[2].1.norm() - 2.0 * pi / (3f64.sqrt() * a)).abs() <= 1e-12 / a);
    assert!(cell.in_first_zone(p.points[1].1) && cell.in_first_zone(p.points[2].1));
    assert!(!cell.in_first_zone(p.points[1].1 * 1.001));
}

/// The paper's crystal (steel spheres, PTFE cylinders) under F: the cylinders' overlap is
/// δ_ss/√2 from the geometry, the cell is an equilibrium, and at Γ the optical pair (cylinder
/// against spheres) has ω² = (1/m_s + 1/m_c)(2K_c − 2F_c/d_c) from its four diagonal contacts.
#[test]
fn centered_square_optical_frequency_at_gamma() {
    let ptfe = Material::new(2200.0, 0.5e9, 0.46).unwrap();
    let lat = CenteredSquare::new(1, 1, R);
    let s = Body::sphere(R, steel()).unwrap();
    let c = Body::cylinder(lat.intruder_radius(), 2.0 * R, ptfe).unwrap();
    let k = k_sphere_sphere(steel().effective_modulus(&steel()), R, R);
    let (cell, delta) = squeezed(&lat.unit_cell().unwrap(), R, k, 30.0);
    let m = model(&cell, &[s, c], Geometric::Included);
    let dsc = delta / 2f64.sqrt();
    // Bonds 2..6 are the cylinder's.
    for b in 2..6 {
        assert!((m.bond_overlaps()[b] - dsc).abs() <= 1e-12 * R);
    }
    let fc = m.bond_forces()[2];
    let kc_law = dem_contacts::HertzSphereCylinder;
    let p = dem_core::Contact::pair_params(&kc_law, &s, &c).unwrap();
    let kc = dem_core::Contact::stiffness(&kc_law, &p, dsc);
    let dc = (R + lat.intruder_radius()) - dsc;
    let w = m.frequencies(Vec2::zeros()).unwrap();
    assert!(w[0].abs() < 1e-3 && w[1].abs() < 1e-3, "{w:?}");
    let expect = ((1.0 / s.mass + 1.0 / c.mass) * (2.0 * kc - 2.0 * fc / dc)).sqrt();
    for wi in &w[2..] {
        assert!((wi - expect).abs() <= 1e-9 * expect, "{wi} vs {expect}");
    }
}

/// A wave vector outside the first zone is refused, naming it.
#[test]
fn wave_vector_outside_the_zone_is_refused() {
    let s = Body::sphere(R, steel()).unwrap();
    let cell = Chain { n: 1, radius: R }.unit_cell().unwrap().scaled(0.999);
    let m = model(&cell, &[s], Geometric::Included);
    let a = 2.0 * R * 0.999;
    assert!(
        m.frequencies(Vec2::new(std::f64::consts::PI / a, 0.0))
            .is_ok()
    );
    let err = m
        .frequencies(Vec2::new(1.01 * std::f64::consts::PI / a, 0.0))
        .unwrap_err();
    assert!(err.to_string().contains("Brillouin zone"), "{err}");
    assert!(m.frequencies(Vec2::new(1.0, 1.0)).is_err());
}

/// A cell that is not an equilibrium (a diatomic chain whose two contacts would carry different
/// forces) is refused rather than linearised.
#[test]
fn cell_out_of_equilibrium_is_refused() {
    let s = Body::sphere(R, steel()).unwrap();
    let mut cell = PeriodicChain {
        cells: 1,
        radii: vec![R, R],
    }
    .unit_cell()
    .unwrap()
    .scaled(0.999);
    cell.sites[1].position.x -= 1e-6;
    let err =
        PeriodicModel::new(cell, &[s, s], &TensionCutoff(Hertz), Geometric::Included).unwrap_err();
    assert!(err.to_string().contains("net static force"), "{err}");
}

//! The library's helpers for a newcomer's study (issue 33) against the hand-written forms they
//! replace: the square packing and its rows, the striker, the "pulse has passed" stop, a stop
//! condition that reads the model, the recorder without its count, and the energy balance. Each
//! helper must give the hand-written numbers to the bit; the balance is also checked against
//! the restitution of a damped collision, and its documented order against runs at dt and dt/2.
use dem_contacts::{Damped, Hertz, TensionCutoff, Tsuji};
use dem_core::{
    Body, DemError, ForceModel, Material, ParticleRecorder, PulsePassed, Ramp, Simulation, State,
    StopReason, SystemBuilder, Vec2, ViscousDamping, leading_pulse,
};
use dem_integrators::{RungeKutta4, VelocityVerlet};
use dem_lattices::{CenteredSquare, Chain, SPHERE};

const R: f64 = 9.525e-3;

fn steel() -> Material {
    Material::new(8000.0, 193e9, 0.3).unwrap()
}

fn same_bits(a: &State, b: &State) {
    assert_eq!(a.len(), b.len());
    let key = |v: &Vec2| (v.x.to_bits(), v.y.to_bits());
    for i in 0..a.len() {
        assert_eq!(key(&a.pos()[i]), key(&b.pos()[i]), "position of {i}");
        assert_eq!(key(&a.vel()[i]), key(&b.vel()[i]), "velocity of {i}");
    }
    assert_eq!(a.species(), b.species());
    assert_eq!(a.time().to_bits(), b.time().to_bits());
}

/// An `nx × ny` square packing struck on row `row` along +x, built with the helpers.
fn square_with_helpers(
    nx: usize,
    ny: usize,
    row: usize,
    v: f64,
) -> (State, ForceModel, f64, Vec<usize>) {
    let lat = CenteredSquare::square(nx, ny, R);
    let mut b = SystemBuilder::new();
    let first = b
        .add_lattice(&lat, Vec2::zeros(), |_, s| Body::sphere(s.radius, steel()))
        .unwrap();
    b.add_lattice_contacts(TensionCutoff(Hertz), &lat, first)
        .unwrap();
    let row: Vec<usize> = lat.row(row).unwrap().iter().map(|s| first + s).collect();
    let striker = Body::sphere(R, steel()).unwrap();
    b.add_striker(
        striker,
        row[0],
        Vec2::new(1.0, 0.0),
        v,
        TensionCutoff(Hertz),
    )
    .unwrap();
    let dt = b.time_scales(v).unwrap().dt;
    let (s, m) = b.build();
    (s, m, dt, row)
}

/// The same by hand, as the newcomer wrote it: the struct literal without intruders, the row
/// from the 1-based labels, the striker placed and paired by hand.
fn square_by_hand(
    nx: usize,
    ny: usize,
    row: usize,
    v: f64,
) -> (State, ForceModel, f64, Vec<usize>) {
    let lat = CenteredSquare {
        nx,
        ny,
        sphere_radius: R,
        intruders: false,
        gap: 0.0,
    };
    let mut b = SystemBuilder::new();
    let first = b
        .add_lattice(&lat, Vec2::zeros(), |_, s| Body::sphere(s.radius, steel()))
        .unwrap();
    b.add_lattice_contacts(TensionCutoff(Hertz), &lat, first)
        .unwrap();
    let row: Vec<usize> = (1..=nx)
        .map(|x| first + lat.sphere_index(x, row + 1).unwrap())
        .collect();
    let target = row[0];
    let at = b.positions()[target] - Vec2::new(2.0 * R, 0.0);
    let s = b
        .add_particle(
            Body::sphere(R, steel()).unwrap(),
            at,
            Vec2::new(v, 0.0),
            SPHERE,
        )
        .unwrap();
    b.add_contacts(TensionCutoff(Hertz), &[[s, target]])
        .unwrap();
    let dt = b.time_scales(v).unwrap().dt;
    let (s, m) = b.build();
    (s, m, dt, row)
}

/// The square packing and its row helper, and the striker, give the hand-written system to the
/// bit, and 400 steps of it.
#[test]
fn square_row_and_striker_are_the_hand_written_system() {
    let (s1, m1, dt1, row1) = square_with_helpers(12, 9, 4, 0.7);
    let (s2, m2, dt2, row2) = square_by_hand(12, 9, 4, 0.7);
    assert_eq!(row1, row2);
    assert_eq!(dt1.to_bits(), dt2.to_bits());
    same_bits(&s1, &s2);
    let striker = s1.len() - 1;
    // Touching with zero overlap: the centres 2R apart to rounding.
    let d = (s1.pos()[striker] - s1.pos()[row1[0]]).norm();
    assert!((d - 2.0 * R).abs() <= 4.0 * f64::EPSILON * R, "{d}");
    let mut a = Simulation::new(s1, m1, VelocityVerlet::new(), dt1).unwrap();
    let mut b = Simulation::new(s2, m2, VelocityVerlet::new(), dt2).unwrap();
    a.run(400, &mut ()).unwrap();
    b.run(400, &mut ()).unwrap();
    same_bits(a.state(), b.state());
    let fastest = row1
        .iter()
        .map(|&i| a.state().vel()[i].x)
        .fold(0.0, f64::max);
    assert!(fastest > 0.5 * 0.7, "the pulse is on its way: {fastest}");
}

/// A striker along any direction and at a gap: the centre `d_c + gap` behind its target along
/// the direction, moving along it; it reaches the target at `gap / speed`. Bad input is refused
/// by name, and a striker that would sit inside another particle is refused.
#[test]
fn striker_direction_gap_and_refusals() {
    let hex = dem_lattices::Hexagonal::new(6, 5, R);
    let mut b = SystemBuilder::new();
    let first = b
        .add_lattice(&hex, Vec2::zeros(), |_, s| Body::sphere(s.radius, steel()))
        .unwrap();
    b.add_lattice_contacts(TensionCutoff(Hertz), &hex, first)
        .unwrap();
    let target = first + hex.site_index(0, 0).unwrap();
    let dir = Vec2::new(3.0, 4.0); // not a unit vector
    let small = Body::sphere(0.5 * R, steel()).unwrap();
    let gap = 1e-4;
    let s = b
        .add_striker_with_gap(small, target, dir, 0.5, gap, TensionCutoff(Hertz))
        .unwrap();
    let n = dir / 5.0;
    let expect = b.positions()[target] - n * (1.5 * R + gap);
    assert!((b.positions()[s] - expect).norm() < 1e-18);
    let dt = b.time_scales(0.5).unwrap().dt;
    let bad = |r: Result<usize, DemError>| r.unwrap_err().to_string();
    assert!(
        bad(b.add_striker(small, 999, n, 0.5, TensionCutoff(Hertz))).contains("striker target")
    );
    assert!(
        bad(b.add_striker(small, target, Vec2::zeros(), 0.5, TensionCutoff(Hertz)))
            .contains("striker direction")
    );
    assert!(
        bad(b.add_striker(small, target, n, -1.0, TensionCutoff(Hertz))).contains("striker speed")
    );
    assert!(
        bad(b.add_striker_with_gap(small, target, n, 1.0, -1e-3, TensionCutoff(Hertz)))
            .contains("striker gap")
    );
    // Into site (1, 0) along −x: the striker would sit inside site (0, 0).
    let inner = first + hex.site_index(1, 0).unwrap();
    let e = b
        .add_striker(small, inner, Vec2::new(1.0, 0.0), 0.5, TensionCutoff(Hertz))
        .unwrap_err();
    assert!(
        matches!(e, DemError::StrikerOverlap { particle, .. } if particle == target),
        "{e}"
    );
    assert_eq!(
        b.len(),
        s + 1,
        "refused strikers leave the builder as it was"
    );
    let (state, model) = b.build();
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt).unwrap();
    let arrive = gap / 0.5;
    sim.run_until(0.95 * arrive, &mut ()).unwrap();
    // Not yet touching: only the lattice's rounding-level forces.
    assert!(sim.state().vel()[target].norm() < 1e-12, "not yet touching");
    sim.run_until(1.2 * arrive, &mut ()).unwrap();
    assert!(sim.state().vel()[target].norm() > 1e-3, "touched");
}

/// `PulsePassed` is the example's hand-written rule (`hex_impact` before the helper): the same
/// stopping step and pass time, on a recorder read every step; and the recorder without a count
/// refuses a particle the system lacks when the run starts.
#[test]
fn pulse_passed_is_the_hand_written_rule() {
    let (s, m, dt, row) = square_with_helpers(20, 5, 2, 1.0);
    let far = 12;
    let mut rec = ParticleRecorder::new(vec![row[far]], 1).unwrap();
    let mut by_hand = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    let (mut peak, mut t_pass) = (0.0f64, f64::INFINITY);
    let end_hand = by_hand
        .run_until_condition(1_000_000, &mut rec, |state, rec| {
            let speed = rec.last_velocity(0).map_or(0.0, |v| v.norm());
            peak = peak.max(speed);
            if t_pass.is_infinite() && peak > 1e-4 && speed < 0.5 * peak {
                t_pass = state.time();
            }
            state.time() >= 1.5 * t_pass
        })
        .unwrap();
    let mut helper = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    let mut passed = PulsePassed::new(row[far], 1e-4).unwrap();
    let end = helper
        .run_until_stop(1_000_000, &mut (), &mut passed)
        .unwrap();
    assert_eq!(end.reason, StopReason::Condition);
    assert_eq!(end.stats.steps, end_hand.stats.steps);
    assert_eq!(passed.passed_at(), Some(t_pass));
    assert_eq!(passed.peak(), peak);
    same_bits(helper.state(), by_hand.state());
    // The whole pulse is in the record: its peak is inside, before the pass.
    let p = leading_pulse(rec.times(), &rec.speed_series(0)).unwrap();
    assert!(p.peak_time < t_pass && p.peak > 0.5);
    // Single components are the velocity's.
    let vx: Vec<f64> = rec.velocity_series(0).iter().map(|v| v.x).collect();
    assert_eq!(rec.vx_series(0), vx);
    // Refusals: a particle beyond the system, for the recorder and for the condition.
    let mut sim = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    let mut wrong = ParticleRecorder::new(vec![s.len()], 1).unwrap();
    let e = sim.run(5, &mut wrong).unwrap_err();
    assert!(
        matches!(
            e,
            DemError::IndexOutOfRange {
                field: "recorder",
                ..
            }
        ),
        "{e}"
    );
    let e = sim
        .run_until_stop(5, &mut (), PulsePassed::new(s.len(), 1e-4).unwrap())
        .unwrap_err();
    assert!(matches!(e, DemError::IndexOutOfRange { .. }), "{e}");
    assert_eq!(sim.steps(), 0, "refused before a step");
}

/// A stop condition that reads the force model stops where the same test on a copy of the
/// model, captured by a plain condition, does.
#[test]
fn stop_condition_sees_the_model() {
    let (s, m, dt, row) = square_with_helpers(10, 3, 1, 1.0);
    let watched = row[3];
    let copy = m.clone();
    let mut plain = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
    let e1 = plain
        .run_until_condition(100_000, &mut (), |state, _| {
            copy.compressive_force(state)[watched] > 10.0
        })
        .unwrap();
    let mut seeing = Simulation::new(s, m, VelocityVerlet::new(), dt).unwrap();
    let e2 = seeing
        .run_until_stop(
            100_000,
            &mut (),
            |state: &State, model: &ForceModel, _: &()| {
                model.compressive_force(state)[watched] > 10.0
            },
        )
        .unwrap();
    assert_eq!(e1.reason, StopReason::Condition);
    assert_eq!(e1.stats.steps, e2.stats.steps);
    assert!(e1.stats.steps > 10);
}

fn damped_pair(e: f64, v: f64) -> (State, ForceModel, f64) {
    let mut b = SystemBuilder::new();
    let p = b
        .add_particle(
            Body::sphere(R, steel()).unwrap(),
            Vec2::zeros(),
            Vec2::new(v, 0.0),
            0,
        )
        .unwrap();
    let q = b
        .add_particle(
            Body::sphere(R, steel()).unwrap(),
            Vec2::new(2.0 * R, 0.0),
            Vec2::zeros(),
            0,
        )
        .unwrap();
    b.add_contacts(
        Damped::new(TensionCutoff(Hertz), Tsuji::from_restitution(e).unwrap()),
        &[[p, q]],
    )
    .unwrap();
    let dt = b.time_scales(v).unwrap().dt;
    let (s, m) = b.build();
    (s, m, dt)
}

/// The energy balance is the hand-written sums to the bit, during a damped chain's run (with
/// the energy checks on and off); after a damped binary collision the dissipated energy is
/// `(1 − e²)` of the relative motion's; and a term that cannot account for its energy is
/// refused by name.
#[test]
fn energy_balance_is_the_hand_written_sums() {
    let chain = Chain { n: 8, radius: R };
    let mut b = SystemBuilder::new();
    let first = b
        .add_lattice(&chain, Vec2::zeros(), |_, s| {
            Body::sphere(s.radius, steel())
        })
        .unwrap();
    let tsuji = Damped::new(TensionCutoff(Hertz), Tsuji::from_restitution(0.9).unwrap());
    b.add_lattice_contacts(tsuji, &chain, first).unwrap();
    b.set_velocity(first, Vec2::new(0.8, 0.0)).unwrap();
    let dt = b.time_scales(0.8).unwrap().dt;
    let (s, m) = b.build();
    let e0 = s.kinetic_energy() + m.potential_energy(&s);
    for checks_on in [true, false] {
        let mut sim = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), dt).unwrap();
        if !checks_on {
            sim = sim
                .with_checks(dem_core::Checks {
                    energy_every: 0,
                    ..Default::default()
                })
                .unwrap();
        }
        sim.run(250, &mut ()).unwrap(); // mid-run: contacts closed, energy stored
        let bal = sim.energy_balance().unwrap();
        let (k, u, d) = (
            sim.state().kinetic_energy(),
            sim.model().potential_energy(sim.state()),
            sim.stats().dissipated_energy,
        );
        assert!(u > 0.0 && d > 0.0);
        assert_eq!(
            [bal.initial, bal.kinetic, bal.potential, bal.dissipated].map(f64::to_bits),
            [e0, k, u, d].map(f64::to_bits)
        );
        assert_eq!(bal.relative_error, Some((k + u + d - e0) / e0.abs()));
        assert!(bal.relative_error.unwrap().abs() < 1e-4);
    }

    let (s, m, dt) = damped_pair(0.9, 0.5);
    let mut sim = Simulation::new(s, m, VelocityVerlet::new(), dt / 4.0).unwrap();
    sim.run_until(4e-4, &mut ()).unwrap();
    let bal = sim.energy_balance().unwrap();
    assert_eq!(bal.potential, 0.0, "apart again");
    // Equal masses: half of the kinetic energy is the relative motion's. The damped collision
    // converges at about first order in dt (measured: 4.5e-4 relative at dt/4, half that at
    // dt/8), so 1e-3 leaves a factor of two.
    let lost = 0.5 * bal.initial * (1.0 - 0.81);
    assert!(
        (bal.dissipated - lost).abs() < 1e-3 * lost,
        "{} vs {lost}",
        bal.dissipated
    );
    // A new impact restarts the balance: its initial energy is the accounted energy after the
    // change (the dissipated energy so far included), and the error starts from 0.
    let d = bal.dissipated;
    sim.set_velocity(0, Vec2::new(-0.3, 0.0)).unwrap();
    let restart = sim.energy_balance().unwrap();
    let k = sim.state().kinetic_energy();
    assert_eq!(restart.initial.to_bits(), (k + 0.0 + d).to_bits());
    assert_eq!(restart.relative_error, Some(0.0));

    let mut b = SystemBuilder::new();
    let p = b
        .add_particle(
            Body::sphere(R, steel()).unwrap(),
            Vec2::zeros(),
            Vec2::new(1.0, 0.0),
            0,
        )
        .unwrap();
    let mass = b.masses();
    b.add_term(Box::new(ViscousDamping {
        rate: 10.0,
        mass,
        ramp: Ramp::NONE,
    }));
    let (s, m) = b.build();
    let sim = Simulation::new(s, m, VelocityVerlet::new(), 1e-6).unwrap();
    let e = sim.energy_balance().unwrap_err();
    assert!(e.to_string().contains("viscous damping"), "{e}");
    let _ = p;
}

/// The documented limit, measured on a damped binary collision (Tsuji, e = 0.9) from dt to
/// dt/2: the dissipated energy is summed by the trapezoidal rule on the step-end powers, whatever
/// the integrator. With velocity Verlet the balance error falls fourfold (second order); with RK4
/// only about 2.3-fold (the dashpot's power starts as `δ^{1/4}` at first touch, which the sum
/// resolves at order about 1.25), and RK4's balance error exceeds the error of its motion (the
/// struck sphere's final velocity against the exact `(1 + e) v / 2`). This pins what
/// `EnergyBalance` documents: a fourth-order sum would fail the RK4 bounds, and the doc with them.
#[test]
fn balance_order_is_the_documented_one() {
    let (s, m, dt) = damped_pair(0.9, 0.5);
    let exact = 0.5 * (1.0 + 0.9) * 0.5;
    let run = |h: f64, rk4: bool| {
        let (bal, v) = if rk4 {
            let mut sim = Simulation::new(s.clone(), m.clone(), RungeKutta4::new(), h).unwrap();
            sim.run_until(3e-4, &mut ()).unwrap();
            (sim.energy_balance().unwrap(), sim.state().vel()[1].x)
        } else {
            let mut sim = Simulation::new(s.clone(), m.clone(), VelocityVerlet::new(), h).unwrap();
            sim.run_until(3e-4, &mut ()).unwrap();
            (sim.energy_balance().unwrap(), sim.state().vel()[1].x)
        };
        assert_eq!(bal.potential, 0.0, "apart at the end");
        (
            bal.relative_error.unwrap().abs(),
            ((v - exact) / exact).abs(),
        )
    };
    let (verlet, rk4): (Vec<_>, Vec<_>) = [dt, dt / 2.0, dt / 4.0]
        .iter()
        .map(|&h| (run(h, false), run(h, true)))
        .unzip();
    for i in 0..2 {
        let v = verlet[i].0 / verlet[i + 1].0;
        let r = rk4[i].0 / rk4[i + 1].0;
        eprintln!(
            "dt/{}: balance error falls {v:.2}x (Verlet), {r:.2}x (RK4)",
            1 << i
        );
        assert!(
            (3.2..5.0).contains(&v),
            "Verlet's balance is second order: {v}"
        );
        assert!(
            (1.8..3.0).contains(&r),
            "RK4's balance converges at order ~1.25: {r}"
        );
        assert!(
            rk4[i].0 > 3.0 * rk4[i].1,
            "RK4's balance overstates its motion's error"
        );
    }
}

/// The leading pulses at places 5, 10, 15 and 20 of the struck row, and the final balance.
type StudyNumbers = (Vec<[u64; 3]>, [u64; 4], u64);

fn pulses(rec: &ParticleRecorder) -> Vec<[u64; 3]> {
    (0..rec.len())
        .map(|k| {
            let p = leading_pulse(rec.times(), &rec.speed_series(k)).expect("a pulse");
            [p.peak, p.peak_time, p.arrival_time].map(f64::to_bits)
        })
        .collect()
}

/// `examples/square_study.rs`'s elastic run, with the helpers (as the example has it).
fn study_with_helpers() -> StudyNumbers {
    let (state, model, dt, row) = square_with_helpers(30, 30, 15, 1.0);
    let watched: Vec<usize> = [5, 10, 15, 20].iter().map(|&p| row[p]).collect();
    let mut rec = ParticleRecorder::new(watched.clone(), 1).unwrap();
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt).unwrap();
    let passed = PulsePassed::new(watched[3], 1e-4).unwrap();
    let end = sim.run_until_stop(2_000_000, &mut rec, passed).unwrap();
    let e = sim.energy_balance().unwrap();
    let balance = [e.initial, e.kinetic, e.potential, e.relative_error.unwrap()].map(f64::to_bits);
    (pulses(&rec), balance, end.stats.steps)
}

/// The same study as the newcomer wrote it before the helpers: the struct literal, the 1-based
/// labels, the striker placed by hand, the example's stop rule copied, the balance summed.
fn study_by_hand() -> StudyNumbers {
    let (state, model, dt, row) = square_by_hand(30, 30, 15, 1.0);
    let watched: Vec<usize> = [5, 10, 15, 20].iter().map(|&p| row[p]).collect();
    let mut rec = ParticleRecorder::new(watched, 1).unwrap();
    let e0 = state.kinetic_energy() + model.potential_energy(&state);
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt).unwrap();
    let (mut peak, mut t_pass) = (0.0f64, f64::INFINITY);
    let end = sim
        .run_until_condition(2_000_000, &mut rec, |state, rec| {
            let speed = rec.last_velocity(3).map_or(0.0, |v| v.norm());
            peak = peak.max(speed);
            if t_pass.is_infinite() && peak > 1e-4 && speed < 0.5 * peak {
                t_pass = state.time();
            }
            state.time() >= 1.5 * t_pass
        })
        .unwrap();
    let k = sim.state().kinetic_energy();
    let u = sim.model().potential_energy(sim.state());
    let d = sim.stats().dissipated_energy;
    let err = (k + u + d - e0) / e0.abs();
    (
        pulses(&rec),
        [e0, k, u, err].map(f64::to_bits),
        end.stats.steps,
    )
}

/// The newcomer's 30 × 30 study (its elastic law): the helpers give the hand-written numbers to
/// the bit, pulses, balance and step count.
#[test]
fn the_study_with_helpers_is_the_study_by_hand() {
    let helpers = study_with_helpers();
    assert_eq!(helpers, study_by_hand());
    assert!(
        helpers.2 > 1000,
        "ran to the far sphere's pass: {} steps",
        helpers.2
    );
}

//! Interleaved A/B timing of force-loop variants on the benchmark scenes (a development tool
//! for choosing what `ContactList::accumulate` does; the criterion suite measures the library).
//!
//! `cargo run --release -p dem-tests --example force_loop_variants [rounds] [mode]`
//!
//! Modes: none (one force evaluation per call on the four benchmark states), `steps` (whole
//! Verlet runs from time 0 with each kernel), `checks` (the per-step finiteness tests and the
//! energy against one force evaluation), `order` (the big lattice with its contacts sorted by
//! lower particle index against the lattice's own order).
//!
//! Findings on the 2-core test machine (Sapphire Rapids, 2.1 GHz, shared): bounds-check removal
//! (`get_unchecked`) gave nothing measurable; an always-scatter branch-free loop and a nalgebra-free
//! scalar x/y loop were 20–50 % slower; blocked gather/compute/scatter was slower unless the cut-off
//! is written as `max(δ, 0)` (only then does LLVM vectorise it), and then costs the same at rest as
//! mid-wave (~9 ns/contact); compacting the touching contacts per block wins on a repeated mid-wave
//! evaluation but loses in whole runs; pairing contacts for packed `sqrtpd`/`divpd` was slower;
//! sorting contacts by lower index gained ≤ 10 % on one state, nothing clear in whole runs. The
//! squared-distance skip (`v4`) was the one consistent gain and is what `ContactList` now does.
//!
//! Every variant is written here against the public `ContactList` accessors and checked against
//! the library's own evaluation (max |difference| relative to the largest force). The variants run
//! round-robin, so that the machine's load drifts affect all alike; the median per variant is shown.

#[path = "../benches/common/mod.rs"]
mod common;

use common::{Law, Scene, advanced, crystal20, perf};
use dem_core::{Contact, ContactList, ForceEval, State, Vec2};
use std::hint::black_box;
use std::time::Instant;

type Kernel = fn(&ContactList<Law>, &[Vec2], &mut [Vec2]);

/// The loop as it was (bounds-checked indexing, branch on a non-zero force).
fn v0_baseline(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    for ((&[a, b], &dc), p) in l.pairs().iter().zip(l.contact_distances()).zip(l.params()) {
        let (a, b) = (a as usize, b as usize);
        let d = pos[b] - pos[a];
        let dist = d.norm_squared().sqrt();
        let f = l.law().force(p, dc - dist);
        if f != 0.0 {
            let fv = d * (f / dist);
            out[a] -= fv;
            out[b] += fv;
        }
    }
}

/// Unchecked indexing, same branches.
fn v1_unchecked(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    let n = pos.len().min(out.len());
    for ((&[a, b], &dc), p) in l.pairs().iter().zip(l.contact_distances()).zip(l.params()) {
        let (a, b) = (a as usize, b as usize);
        assert!(a < n && b < n);
        // SAFETY: checked on the line above (experiment only; the library validates at construction).
        unsafe {
            let d = *pos.get_unchecked(b) - *pos.get_unchecked(a);
            let dist = d.norm_squared().sqrt();
            let f = l.law().force(p, dc - dist);
            if f != 0.0 {
                let fv = d * (f / dist);
                *out.get_unchecked_mut(a) -= fv;
                *out.get_unchecked_mut(b) += fv;
            }
        }
    }
}

/// Branch-free: always scatter (a zero force adds zero).
fn v2_branchless(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    for ((&[a, b], &dc), p) in l.pairs().iter().zip(l.contact_distances()).zip(l.params()) {
        let (a, b) = (a as usize, b as usize);
        let d = pos[b] - pos[a];
        let dist = d.norm_squared().sqrt();
        let f = l.law().force(p, dc - dist);
        let fv = d * (f / dist);
        out[a] -= fv;
        out[b] += fv;
    }
}

/// Branch-free and unchecked, the cut-off written as a `max` (the force law inlined).
fn v3_branchless_unchecked(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    let n = pos.len().min(out.len());
    assert!(
        l.pairs()
            .iter()
            .all(|&[a, b]| (a as usize) < n && (b as usize) < n)
    );
    for ((&[a, b], &dc), p) in l.pairs().iter().zip(l.contact_distances()).zip(l.params()) {
        let (a, b) = (a as usize, b as usize);
        // SAFETY: all indices checked above.
        unsafe {
            let d = *pos.get_unchecked(b) - *pos.get_unchecked(a);
            let dist = d.norm_squared().sqrt();
            let f = l.law().force(p, dc - dist);
            let fv = d * (f / dist);
            *out.get_unchecked_mut(a) -= fv;
            *out.get_unchecked_mut(b) += fv;
        }
    }
}

/// Squared-distance early out before any sqrt (valid for laws that vanish at δ ≤ 0).
fn v4_sq_skip(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    for ((&[a, b], &dc), p) in l.pairs().iter().zip(l.contact_distances()).zip(l.params()) {
        let (a, b) = (a as usize, b as usize);
        let d = pos[b] - pos[a];
        let dsq = d.norm_squared();
        if dsq >= dc * dc {
            continue;
        }
        let dist = dsq.sqrt();
        let f = l.law().force(p, dc - dist);
        let fv = d * (f / dist);
        out[a] -= fv;
        out[b] += fv;
    }
}

/// Squared-distance early out, unchecked.
fn v5_sq_skip_unchecked(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    let n = pos.len().min(out.len());
    assert!(
        l.pairs()
            .iter()
            .all(|&[a, b]| (a as usize) < n && (b as usize) < n)
    );
    for ((&[a, b], &dc), p) in l.pairs().iter().zip(l.contact_distances()).zip(l.params()) {
        let (a, b) = (a as usize, b as usize);
        // SAFETY: all indices checked above.
        unsafe {
            let d = *pos.get_unchecked(b) - *pos.get_unchecked(a);
            let dsq = d.norm_squared();
            if dsq >= dc * dc {
                continue;
            }
            let dist = dsq.sqrt();
            let f = l.law().force(p, dc - dist);
            let fv = d * (f / dist);
            *out.get_unchecked_mut(a) -= fv;
            *out.get_unchecked_mut(b) += fv;
        }
    }
}

/// Plain x/y pairs instead of nalgebra arithmetic (same memory), branch-free, unchecked.
fn v6_scalar(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    let n = pos.len().min(out.len());
    assert!(
        l.pairs()
            .iter()
            .all(|&[a, b]| (a as usize) < n && (b as usize) < n)
    );
    for ((&[a, b], &dc), p) in l.pairs().iter().zip(l.contact_distances()).zip(l.params()) {
        let (a, b) = (a as usize, b as usize);
        // SAFETY: all indices checked above.
        unsafe {
            let pa = pos.get_unchecked(a);
            let pb = pos.get_unchecked(b);
            let (dx, dy) = (pb.x - pa.x, pb.y - pa.y);
            let dist = (dx * dx + dy * dy).sqrt();
            let f = l.law().force(p, dc - dist) / dist;
            let (fx, fy) = (dx * f, dy * f);
            let oa = out.get_unchecked_mut(a);
            oa.x -= fx;
            oa.y -= fy;
            let ob = out.get_unchecked_mut(b);
            ob.x += fx;
            ob.y += fy;
        }
    }
}

/// Two passes: all contact forces into a buffer, then the scatter.
fn v7_two_pass(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    thread_local! {
        static BUF: std::cell::RefCell<Vec<Vec2>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    BUF.with_borrow_mut(|buf| {
        buf.clear();
        buf.extend(
            l.pairs()
                .iter()
                .zip(l.contact_distances())
                .zip(l.params())
                .map(|((&[a, b], &dc), p)| {
                    let d = pos[b as usize] - pos[a as usize];
                    let dist = d.norm_squared().sqrt();
                    let f = l.law().force(p, dc - dist);
                    d * (f / dist)
                }),
        );
        for (&[a, b], fv) in l.pairs().iter().zip(buf.iter()) {
            out[a as usize] -= fv;
            out[b as usize] += fv;
        }
    });
}

/// Blocks of 64 contacts: gather, compute (vectorisable), scatter.
fn v9_blocked(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    const B: usize = 64;
    let mut dx = [0.0f64; B];
    let mut dy = [0.0f64; B];
    for ((pairs, dcs), prm) in l
        .pairs()
        .chunks(B)
        .zip(l.contact_distances().chunks(B))
        .zip(l.params().chunks(B))
    {
        let m = pairs.len();
        for i in 0..m {
            let [a, b] = pairs[i];
            let (pa, pb) = (pos[a as usize], pos[b as usize]);
            dx[i] = pb.x - pa.x;
            dy[i] = pb.y - pa.y;
        }
        for i in 0..m {
            let dist = (dx[i] * dx[i] + dy[i] * dy[i]).sqrt();
            let f = l.law().force(&prm[i], dcs[i] - dist) / dist;
            dx[i] *= f;
            dy[i] *= f;
        }
        for i in 0..m {
            let [a, b] = pairs[i];
            let fv = Vec2::new(dx[i], dy[i]);
            out[a as usize] -= fv;
            out[b as usize] += fv;
        }
    }
}

/// Blocks, the cut-off as max(δ, 0) (branch-free kernel, written out for the Hertz law).
fn v10_blocked_max(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    const B: usize = 64;
    let mut dx = [0.0f64; B];
    let mut dy = [0.0f64; B];
    for ((pairs, dcs), prm) in l
        .pairs()
        .chunks(B)
        .zip(l.contact_distances().chunks(B))
        .zip(l.params().chunks(B))
    {
        let m = pairs.len();
        for i in 0..m {
            let [a, b] = pairs[i];
            let (pa, pb) = (pos[a as usize], pos[b as usize]);
            dx[i] = pb.x - pa.x;
            dy[i] = pb.y - pa.y;
        }
        for i in 0..m {
            let dist = (dx[i] * dx[i] + dy[i] * dy[i]).sqrt();
            let o = (dcs[i] - dist).max(0.0);
            let f = prm[i].k * o * o.sqrt() / dist;
            dx[i] *= f;
            dy[i] *= f;
        }
        for i in 0..m {
            let [a, b] = pairs[i];
            let fv = Vec2::new(dx[i], dy[i]);
            out[a as usize] -= fv;
            out[b as usize] += fv;
        }
    }
}

/// Branch-free inline max kernel, no blocks.
fn v11_max_inline(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    for ((&[a, b], &dc), p) in l.pairs().iter().zip(l.contact_distances()).zip(l.params()) {
        let (a, b) = (a as usize, b as usize);
        let d = pos[b] - pos[a];
        let dist = d.norm_squared().sqrt();
        let o = (dc - dist).max(0.0);
        let fv = d * (p.k * o * o.sqrt() / dist);
        out[a] -= fv;
        out[b] += fv;
    }
}

/// Blocks: a branch-free pass keeps the touching contacts (squared distance below the contact
/// distance squared), then the law and the scatter run on those only.
fn v12_compact(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    const B: usize = 128;
    let mut idx = [0u32; B];
    let mut dv = [Vec2::zeros(); B];
    let pairs = l.pairs();
    let dcs = l.contact_distances();
    let prm = l.params();
    let mut start = 0;
    while start < pairs.len() {
        let end = (start + B).min(pairs.len());
        let mut m = 0;
        for c in start..end {
            let [a, b] = pairs[c];
            let d = pos[b as usize] - pos[a as usize];
            let dc = dcs[c];
            idx[m] = c as u32;
            dv[m] = d;
            m += (d.norm_squared() < dc * dc) as usize;
        }
        for j in 0..m {
            let c = idx[j] as usize;
            let d = dv[j];
            let dist = d.norm_squared().sqrt();
            let f = l.law().force(&prm[c], dcs[c] - dist);
            let fv = d * (f / dist);
            let [a, b] = pairs[c];
            out[a as usize] -= fv;
            out[b as usize] += fv;
        }
        start = end;
    }
}

/// v12 without bounds checks.
fn v13_compact_unchecked(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    const B: usize = 128;
    let n = pos.len().min(out.len());
    assert!(
        l.pairs()
            .iter()
            .all(|&[a, b]| (a as usize) < n && (b as usize) < n)
    );
    let mut idx = [0u32; B];
    let mut dv = [Vec2::zeros(); B];
    let pairs = l.pairs();
    let dcs = l.contact_distances();
    let prm = l.params();
    let mut start = 0;
    while start < pairs.len() {
        let end = (start + B).min(pairs.len());
        let mut m = 0;
        // SAFETY: particle indices checked above; c < pairs.len() = dcs.len() = prm.len(); m < B.
        unsafe {
            for c in start..end {
                let [a, b] = *pairs.get_unchecked(c);
                let d = *pos.get_unchecked(b as usize) - *pos.get_unchecked(a as usize);
                let dc = *dcs.get_unchecked(c);
                *idx.get_unchecked_mut(m) = c as u32;
                *dv.get_unchecked_mut(m) = d;
                m += (d.norm_squared() < dc * dc) as usize;
            }
            for j in 0..m {
                let c = *idx.get_unchecked(j) as usize;
                let d = *dv.get_unchecked(j);
                let dist = d.norm_squared().sqrt();
                let f = l
                    .law()
                    .force(prm.get_unchecked(c), *dcs.get_unchecked(c) - dist);
                let fv = d * (f / dist);
                let [a, b] = *pairs.get_unchecked(c);
                *out.get_unchecked_mut(a as usize) -= fv;
                *out.get_unchecked_mut(b as usize) += fv;
            }
        }
        start = end;
    }
}

struct KernelForces<'a> {
    list: &'a ContactList<Law>,
    kernel: Kernel,
}

impl ForceEval for KernelForces<'_> {
    fn eval_forces(&self, _t: f64, pos: &[Vec2], _vel: &[Vec2], out: &mut [Vec2]) {
        out.fill(Vec2::zeros());
        (self.kernel)(self.list, pos, out);
    }
}

/// Whole runs from time 0 with each kernel inside velocity Verlet, round-robin.
fn run_steps(name: &str, scene: &Scene, steps: u64, dt: f64, rounds: usize) {
    let list = scene.model.find::<ContactList<Law>>().expect("one list");
    let variants: &[(&str, Kernel)] = &[
        ("v0 baseline", v0_baseline),
        ("v1 unchecked", v1_unchecked),
        ("v4 sq-skip", v4_sq_skip),
        ("v5 sq-skip+unchecked", v5_sq_skip_unchecked),
        ("v11 max inline", v11_max_inline),
        ("v12 compact", v12_compact),
        ("v13 compact+unchecked", v13_compact_unchecked),
        ("v14 paired", v14_paired),
    ];
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); variants.len()];
    let mut ke = vec![0.0; variants.len()];
    for _ in 0..rounds {
        for (i, (_, k)) in variants.iter().enumerate() {
            let f = KernelForces { list, kernel: *k };
            let mut st = scene.state.clone();
            let mut integ = dem_integrators::VelocityVerlet::new();
            let t = Instant::now();
            for _ in 0..steps {
                dem_core::Integrator::step(&mut integ, &f, black_box(&mut st), dt);
            }
            times[i].push(t.elapsed().as_secs_f64());
            ke[i] = st.kinetic_energy();
        }
    }
    println!(
        "{name}: {steps} Verlet steps of {dt:e} s from t = 0, {} particles",
        scene.particles()
    );
    for (((vname, _), t), e) in variants.iter().zip(times.iter_mut()).zip(&ke) {
        t.sort_by(f64::total_cmp);
        let med = t[t.len() / 2];
        println!(
            "  {vname:<26} median {:>8.4} s  min {:>8.4} s  {:>7.2} ns/particle-step  KE {e:.12e}",
            med,
            t[0],
            med * 1e9 / (steps as f64 * scene.particles() as f64)
        );
    }
}

/// The finiteness test as a non-short-circuit fold (vectorisable), for comparison with
/// `State::first_non_finite` (an early-exit scan).
fn all_finite_fold(state: &State) -> bool {
    let f = |acc: bool, v: &Vec2| acc & v.x.is_finite() & v.y.is_finite();
    state.pos().iter().fold(true, f) & state.vel().iter().fold(true, f)
}

/// Per-step costs besides the force loop, on the mid-wave lattice.
/// `x·0` is 0 for finite x and NaN otherwise; four independent sums of those stay exactly 0
/// while everything is finite (no overflow possible), so the loop vectorises without reordering.
fn all_finite_zero_sum(state: &State) -> bool {
    let mut acc = [0.0f64; 4];
    for xs in [state.pos(), state.vel()] {
        let mut it = xs.chunks_exact(2);
        for c in &mut it {
            acc[0] += c[0].x * 0.0;
            acc[1] += c[0].y * 0.0;
            acc[2] += c[1].x * 0.0;
            acc[3] += c[1].y * 0.0;
        }
        for v in it.remainder() {
            acc[0] += v.x * 0.0;
            acc[1] += v.y * 0.0;
        }
    }
    (acc[0] + acc[1] + acc[2] + acc[3]) == 0.0
}

/// Exponent bits all ones ⇔ inf or NaN; an integer OR-reduction.
fn all_finite_bits(state: &State) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    let mut acc = 0u64;
    for xs in [state.pos(), state.vel()] {
        for v in xs {
            acc |=
                u64::from((v.x.to_bits() & EXP) == EXP) | u64::from((v.y.to_bits() & EXP) == EXP);
        }
    }
    acc == 0
}

fn run_checks(scene: &Scene, state: &State, rounds: usize) {
    let reps = 200;
    let mut t_scan = Vec::new();
    let mut t_fold = Vec::new();
    let mut t_energy = Vec::new();
    let mut t_eval = Vec::new();
    let mut t_zero = Vec::new();
    let mut t_bits = Vec::new();
    let mut out = vec![Vec2::zeros(); state.len()];
    for _ in 0..rounds {
        let t = Instant::now();
        for _ in 0..reps {
            black_box(black_box(state).first_non_finite());
        }
        t_scan.push(t.elapsed().as_nanos() as f64 / reps as f64);
        let t = Instant::now();
        for _ in 0..reps {
            black_box(all_finite_fold(black_box(state)));
        }
        t_fold.push(t.elapsed().as_nanos() as f64 / reps as f64);
        let t = Instant::now();
        for _ in 0..reps {
            black_box(all_finite_zero_sum(black_box(state)));
        }
        t_zero.push(t.elapsed().as_nanos() as f64 / reps as f64);
        let t = Instant::now();
        for _ in 0..reps {
            black_box(all_finite_bits(black_box(state)));
        }
        t_bits.push(t.elapsed().as_nanos() as f64 / reps as f64);
        let t = Instant::now();
        for _ in 0..reps / 10 {
            black_box(scene.model.total_energy(black_box(state)));
        }
        t_energy.push(t.elapsed().as_nanos() as f64 / (reps / 10) as f64);
        let t = Instant::now();
        for _ in 0..reps / 10 {
            scene
                .model
                .eval_forces(0.0, state.pos(), state.vel(), black_box(&mut out));
        }
        t_eval.push(t.elapsed().as_nanos() as f64 / (reps / 10) as f64);
    }
    println!("checks on a mid-wave state, {} particles:", state.len());
    for (name, t) in [
        ("State::first_non_finite (scan)", &mut t_scan),
        ("fold is_finite (vectorised)", &mut t_fold),
        ("zero-sum x*0 (4 lanes)", &mut t_zero),
        ("exponent bits OR", &mut t_bits),
        ("ForceModel::total_energy", &mut t_energy),
        ("ForceModel::eval_forces", &mut t_eval),
    ] {
        t.sort_by(f64::total_cmp);
        println!(
            "  {name:<32} median {:>9.2} µs  min {:>9.2} µs  {:>6.3} ns/particle",
            t[t.len() / 2] * 1e-3,
            t[0] * 1e-3,
            t[t.len() / 2] / state.len() as f64
        );
    }
}

/// Two contacts at a time: the two distances' square roots and the two divisions written side
/// by side so that they can pack into one `sqrtpd` / `divpd` each (one divider operation fewer
/// per touching contact); a pair is skipped when both are separated.
fn v14_paired(l: &ContactList<Law>, pos: &[Vec2], out: &mut [Vec2]) {
    let pairs = l.pairs();
    let dcs = l.contact_distances();
    let prm = l.params();
    let n2 = pairs.len() / 2 * 2;
    for c in (0..n2).step_by(2) {
        let ([a1, b1], [a2, b2]) = (pairs[c], pairs[c + 1]);
        let d1 = pos[b1 as usize] - pos[a1 as usize];
        let d2 = pos[b2 as usize] - pos[a2 as usize];
        let (s1, s2) = (d1.norm_squared(), d2.norm_squared());
        let (dc1, dc2) = (dcs[c], dcs[c + 1]);
        if s1 >= dc1 * dc1 && s2 >= dc2 * dc2 {
            continue;
        }
        let (r1, r2) = (s1.sqrt(), s2.sqrt());
        let f1 = l.law().force(&prm[c], dc1 - r1);
        let f2 = l.law().force(&prm[c + 1], dc2 - r2);
        let (q1, q2) = (f1 / r1, f2 / r2);
        if f1 != 0.0 {
            let fv = d1 * q1;
            out[a1 as usize] -= fv;
            out[b1 as usize] += fv;
        }
        if f2 != 0.0 {
            let fv = d2 * q2;
            out[a2 as usize] -= fv;
            out[b2 as usize] += fv;
        }
    }
    for c in n2..pairs.len() {
        let [a, b] = pairs[c];
        let d = pos[b as usize] - pos[a as usize];
        let dist = d.norm_squared().sqrt();
        let f = l.law().force(&prm[c], dcs[c] - dist);
        if f != 0.0 {
            let fv = d * (f / dist);
            out[a as usize] -= fv;
            out[b as usize] += fv;
        }
    }
}

fn library(scene: &Scene, pos: &[Vec2], out: &mut [Vec2]) {
    scene
        .model
        .eval_forces(0.0, pos, &vec![Vec2::zeros(); pos.len()], out);
}

fn max_rel_diff(a: &[Vec2], b: &[Vec2]) -> f64 {
    let scale = a.iter().map(|v| v.norm()).fold(0.0, f64::max).max(1e-300);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
        / scale
}

fn run(name: &str, scene: &Scene, state: &State, rounds: usize) {
    let list = scene.model.find::<ContactList<Law>>().expect("one list");
    let variants: &[(&str, Kernel)] = &[
        ("v0 baseline", v0_baseline),
        ("v1 unchecked", v1_unchecked),
        ("v2 branchless", v2_branchless),
        ("v3 branchless+unchecked", v3_branchless_unchecked),
        ("v4 sq-skip", v4_sq_skip),
        ("v5 sq-skip+unchecked", v5_sq_skip_unchecked),
        ("v6 scalar xy", v6_scalar),
        ("v7 two-pass", v7_two_pass),
        ("v9 blocked", v9_blocked),
        ("v10 blocked max", v10_blocked_max),
        ("v11 max inline", v11_max_inline),
        ("v12 compact", v12_compact),
        ("v13 compact+unchecked", v13_compact_unchecked),
        ("v14 paired", v14_paired),
    ];
    let pos = state.pos();
    let mut reference = vec![Vec2::zeros(); pos.len()];
    library(scene, pos, &mut reference);
    let mut out = vec![Vec2::zeros(); pos.len()];
    for (vname, k) in variants {
        out.fill(Vec2::zeros());
        k(list, pos, &mut out);
        let e = max_rel_diff(&reference, &out);
        assert!(e < 1e-12, "{vname} differs from the library by {e:e}");
    }
    // Calls per sample: about 2 ms of work.
    let reps = (2_000_000 / (scene.contacts * 8)).max(1);
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); variants.len() + 1];
    for _ in 0..rounds {
        for (i, (_, k)) in variants.iter().enumerate() {
            let t = Instant::now();
            for _ in 0..reps {
                out.fill(Vec2::zeros());
                k(black_box(list), black_box(pos), black_box(&mut out));
            }
            times[i].push(t.elapsed().as_nanos() as f64 / reps as f64);
        }
        let vel = vec![Vec2::zeros(); pos.len()];
        let t = Instant::now();
        for _ in 0..reps {
            scene
                .model
                .eval_forces(0.0, black_box(pos), &vel, black_box(&mut out));
        }
        times[variants.len()].push(t.elapsed().as_nanos() as f64 / reps as f64);
    }
    println!(
        "{name}: {} particles, {} contacts",
        scene.particles(),
        scene.contacts
    );
    let names = variants
        .iter()
        .map(|v| v.0)
        .chain(std::iter::once("library eval_forces"));
    for (vname, t) in names.zip(times.iter_mut()) {
        t.sort_by(f64::total_cmp);
        let med = t[t.len() / 2];
        println!(
            "  {vname:<26} median {:>9.2} µs  min {:>9.2} µs  {:>6.3} ns/contact",
            med * 1e-3,
            t[0] * 1e-3,
            med / scene.contacts as f64
        );
    }
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let crystal = crystal20();
    let cwave = advanced(&crystal, 1500, 1e-7);
    let lattice = perf(100);
    let lwave = advanced(&lattice, 2500, 1e-6);
    if std::env::args().nth(2).as_deref() == Some("checks") {
        run_checks(&lattice, &lwave, rounds);
        return;
    }
    if std::env::args().nth(2).as_deref() == Some("order") {
        let sorted = common::perf_sorted(100);
        let swave = advanced(&sorted, 2500, 1e-6);
        for _ in 0..2 {
            run("lattice100/wave (lattice order)", &lattice, &lwave, rounds);
            run(
                "lattice100/wave (sorted by lower index)",
                &sorted,
                &swave,
                rounds,
            );
        }
        run_steps("lattice100 (lattice order)", &lattice, 1000, 1e-6, 3);
        run_steps("lattice100 (sorted by lower index)", &sorted, 1000, 1e-6, 3);
        return;
    }
    if std::env::args().nth(2).as_deref() == Some("steps") {
        run_steps("crystal20", &crystal, 2000, 1e-6, rounds);
        run_steps("lattice100", &lattice, 2000, 1e-6, rounds);
        return;
    }
    run("crystal20/rest", &crystal, &crystal.state, rounds);
    run("crystal20/wave", &crystal, &cwave, rounds);
    run("lattice100/rest", &lattice, &lattice.state, rounds);
    run("lattice100/wave", &lattice, &lwave, rounds);
}

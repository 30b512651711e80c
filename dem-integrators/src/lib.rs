//! # dem-integrators
//!
//! [`dem_core::Integrator`] plug-ins:
//!
//! * [`VelocityVerlet`]: symplectic, second order, **one** force evaluation per step (the forces at
//!   the end of a step are those at the start of the next);
//! * [`RungeKutta4`]: classic fourth-order Runge–Kutta on `(x, v)`, **four** evaluations per step
//!   (the first stage reuses forces already evaluated at the current state, e.g. for an observer);
//! * [`Yoshida4`]: the fourth-order symplectic "triple jump" of Forest–Ruth and Yoshida (three
//!   velocity-Verlet substeps of `w₁ dt, w₀ dt, w₁ dt`), **three** evaluations per step.
//!
//! Neither allocates per step: buffers are sized on the first step and kept.
#![warn(missing_docs)]

use dem_core::{ForceEval, Integrator, Stages, State, Vec2};

/// Velocity Verlet (kick–drift–kick).
///
/// **Velocity-dependent forces.** The force at the end of a step needs the end-of-step velocity,
/// which the step computes from that force. Two schemes, one evaluation per step either way:
///
/// * a damped contact law ([`ForceEval::predict_velocity`]): the force sees the predicted
///   velocity `ṽ = v_{n+1/2} + (dt/2) a_n = v_n + dt a_n` (Heun's predictor), whose error
///   `O(dt²)` keeps the step second order (measured on a damped collision in
///   `tests/tests/dissipation.rs`); it costs one pass over the particles per step;
/// * anything else velocity-dependent (the settling's viscous damping): the half-step velocity
///   `v_{n+1/2}`, as LAMMPS's `fix nve` does, first order in the damping term; harmless for
///   settling, and kept so that settled states stay what they were.
#[derive(Debug, Clone, Default)]
pub struct VelocityVerlet {
    forces: Vec<Vec2>,
    valid: bool,
    /// The predicted end-of-step velocities for a damped contact law.
    predicted: Vec<Vec2>,
}

impl VelocityVerlet {
    /// A new integrator (buffers are sized on first use).
    pub fn new() -> Self {
        Self::default()
    }

    fn ensure<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) {
        if !self.valid || self.forces.len() != state.len() {
            self.forces.resize(state.len(), Vec2::zeros());
            f.eval_forces(state.time(), state.pos(), state.vel(), &mut self.forces);
            self.valid = true;
        }
    }
}

impl Integrator for VelocityVerlet {
    fn name(&self) -> &'static str {
        "verlet"
    }
    fn order(&self) -> u32 {
        2
    }
    fn evaluations_per_step(&self) -> u32 {
        1
    }

    /// The evaluator does the two updates inside its force pass when it can
    /// ([`ForceEval::eval_forces_staged`]): the same arithmetic per particle, so the same bits,
    /// with each particle's data read once per step instead of three times.
    fn step<F: ForceEval + ?Sized>(&mut self, f: &F, state: &mut State, dt: f64) {
        self.ensure(f, state);
        let half = 0.5 * dt;
        let (time, pos, vel, inv_mass) = state.kinematics_mut();
        *time += dt;
        if f.predict_velocity() {
            kick_drift(pos, vel, &self.forces, inv_mass, half, dt);
            self.predicted.resize(vel.len(), Vec2::zeros());
            predict(&mut self.predicted, vel, &self.forces, inv_mass, half);
            f.eval_forces(*time, pos, &self.predicted, &mut self.forces);
            kick(vel, &self.forces, inv_mass, half);
            return;
        }
        let stages = VerletStages { inv_mass, half, dt };
        if !f.eval_forces_staged(*time, pos, vel, &mut self.forces, &stages) {
            kick_drift(pos, vel, &self.forces, inv_mass, half, dt);
            f.eval_forces(*time, pos, vel, &mut self.forces);
            kick(vel, &self.forces, inv_mass, half);
        }
    }

    fn current_forces<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) -> &[Vec2] {
        self.ensure(f, state);
        &self.forces
    }

    fn invalidate(&mut self) {
        self.valid = false;
    }

    fn forces_at_end(&self) -> bool {
        true
    }
}

/// Particles per parallel chunk of the velocity Verlet updates. Below two chunks, or on one
/// thread, the updates run on the calling thread; each particle's update is the same arithmetic
/// either way, so the results are the same bits for any thread count.
const PARALLEL_CHUNK: usize = 1024;

fn parallel(n: usize) -> bool {
    n >= 2 * PARALLEL_CHUNK && rayon::current_num_threads() > 1
}

/// Velocity Verlet's two updates, for a staged force evaluation: the first kick and the drift
/// before a particle's new force, the second kick after it.
struct VerletStages<'m> {
    inv_mass: &'m [f64],
    half: f64,
    dt: f64,
}

impl Stages for VerletStages<'_> {
    fn before(&self, first: usize, pos: &mut [Vec2], vel: &mut [Vec2], forces: &[Vec2]) {
        let im = &self.inv_mass[first..first + pos.len()];
        kick_drift_serial(pos, vel, forces, im, self.half, self.dt);
    }
    fn after(&self, first: usize, vel: &mut [Vec2], forces: &[Vec2]) {
        let im = &self.inv_mass[first..first + vel.len()];
        kick_serial(vel, forces, im, self.half);
    }
}

/// `v += a·dt/(2m)`, then `x += v·dt`, on the calling thread: hand-written for AVX2 (see
/// [`avx2`]), elsewhere the plain loop. Both give the same bits.
fn kick_drift_serial(x: &mut [Vec2], v: &mut [Vec2], a: &[Vec2], im: &[f64], half: f64, dt: f64) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked just above).
            return unsafe { avx2::kick_drift(x, v, a, im, half, dt) };
        }
    }
    kick_drift_plain(x, v, a, im, half, dt)
}

/// [`kick_drift_serial`]'s plain loop (over the shortest of the four slices).
fn kick_drift_plain(x: &mut [Vec2], v: &mut [Vec2], a: &[Vec2], im: &[f64], half: f64, dt: f64) {
    for (((x, v), a), im) in x.iter_mut().zip(v.iter_mut()).zip(a).zip(im) {
        *v += a * (half * im);
        *x += *v * dt;
    }
}

/// `v += a·dt/(2m)`, on the calling thread (dispatched like [`kick_drift_serial`]).
fn kick_serial(v: &mut [Vec2], a: &[Vec2], im: &[f64], half: f64) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked just above).
            return unsafe { avx2::kick(v, a, im, half) };
        }
    }
    kick_plain(v, a, im, half)
}

/// [`kick_serial`]'s plain loop (over the shortest of the three slices).
fn kick_plain(v: &mut [Vec2], a: &[Vec2], im: &[f64], half: f64) {
    for ((v, a), im) in v.iter_mut().zip(a).zip(im) {
        *v += a * (half * im);
    }
}

/// The velocity Verlet updates for AVX2, four particles at a time.
///
/// The compiler's vectorisation of the plain loops split every four `(x, y)` pairs into an `x`
/// and a `y` vector and back (about 20 shuffles per four particles: 20 % of the `in.perf` run on
/// AMD Zen 3); these keep the pairs as stored and duplicate each particle's `dt/(2m)` in place
/// (two shuffles). The same IEEE operations in the same order as the plain loops, without fused
/// multiply-adds, so the same bits (tested).
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use dem_core::Vec2;
    use std::arch::x86_64::*;

    /// `[c0, c1, c2, c3]` as `([c0, c0, c1, c1], [c2, c2, c3, c3])`, one factor per coordinate.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn pairs(c: __m256d) -> (__m256d, __m256d) {
        (
            _mm256_permute4x64_pd::<0b01_01_00_00>(c),
            _mm256_permute4x64_pd::<0b11_11_10_10>(c),
        )
    }

    /// See [`super::kick_drift_serial`].
    #[target_feature(enable = "avx2")]
    pub(super) fn kick_drift(
        x: &mut [Vec2],
        v: &mut [Vec2],
        a: &[Vec2],
        im: &[f64],
        half: f64,
        dt: f64,
    ) {
        let n = x.len().min(v.len()).min(a.len()).min(im.len());
        let (px, pv) = (x.as_mut_ptr().cast::<f64>(), v.as_mut_ptr().cast::<f64>());
        let (pa, pm) = (a.as_ptr().cast::<f64>(), im.as_ptr());
        let (vhalf, vdt) = (_mm256_set1_pd(half), _mm256_set1_pd(dt));
        for i in (0..n & !3).step_by(4) {
            // SAFETY: i + 4 ≤ n, and every slice holds at least n particles (2 f64 each for
            // the vectors); `Vec2` is `x` then `y`.
            unsafe {
                let (c01, c23) = pairs(_mm256_mul_pd(vhalf, _mm256_loadu_pd(pm.add(i))));
                for (o, c) in [(2 * i, c01), (2 * i + 4, c23)] {
                    let acc = _mm256_mul_pd(_mm256_loadu_pd(pa.add(o)), c);
                    let vel = _mm256_add_pd(_mm256_loadu_pd(pv.add(o)), acc);
                    _mm256_storeu_pd(pv.add(o), vel);
                    let pos = _mm256_add_pd(_mm256_loadu_pd(px.add(o)), _mm256_mul_pd(vel, vdt));
                    _mm256_storeu_pd(px.add(o), pos);
                }
            }
        }
        let r = n & !3;
        super::kick_drift_plain(&mut x[r..n], &mut v[r..n], &a[r..n], &im[r..n], half, dt);
    }

    /// See [`super::kick_serial`].
    #[target_feature(enable = "avx2")]
    pub(super) fn kick(v: &mut [Vec2], a: &[Vec2], im: &[f64], half: f64) {
        let n = v.len().min(a.len()).min(im.len());
        let pv = v.as_mut_ptr().cast::<f64>();
        let (pa, pm) = (a.as_ptr().cast::<f64>(), im.as_ptr());
        let vhalf = _mm256_set1_pd(half);
        for i in (0..n & !3).step_by(4) {
            // SAFETY: as in `kick_drift`.
            unsafe {
                let (c01, c23) = pairs(_mm256_mul_pd(vhalf, _mm256_loadu_pd(pm.add(i))));
                for (o, c) in [(2 * i, c01), (2 * i + 4, c23)] {
                    let acc = _mm256_mul_pd(_mm256_loadu_pd(pa.add(o)), c);
                    _mm256_storeu_pd(pv.add(o), _mm256_add_pd(_mm256_loadu_pd(pv.add(o)), acc));
                }
            }
        }
        let r = n & !3;
        super::kick_plain(&mut v[r..n], &a[r..n], &im[r..n], half);
    }

    /// `Vec2` must be two `f64`, `x` first, for the casts above.
    const _: () = assert!(std::mem::size_of::<Vec2>() == 16);
}

/// `v += a·dt/(2m)`, then `x += v·dt`.
fn kick_drift(
    pos: &mut [Vec2],
    vel: &mut [Vec2],
    forces: &[Vec2],
    inv_mass: &[f64],
    half: f64,
    dt: f64,
) {
    let serial = |x: &mut [Vec2], v: &mut [Vec2], a: &[Vec2], im: &[f64]| {
        kick_drift_serial(x, v, a, im, half, dt)
    };
    if parallel(pos.len()) {
        use rayon::prelude::*;
        pos.par_chunks_mut(PARALLEL_CHUNK)
            .zip(vel.par_chunks_mut(PARALLEL_CHUNK))
            .zip(forces.par_chunks(PARALLEL_CHUNK))
            .zip(inv_mass.par_chunks(PARALLEL_CHUNK))
            .for_each(|(((x, v), a), im)| serial(x, v, a, im));
    } else {
        serial(pos, vel, forces, inv_mass);
    }
}

/// `v += a·dt/(2m)`.
fn kick(vel: &mut [Vec2], forces: &[Vec2], inv_mass: &[f64], half: f64) {
    let serial = |v: &mut [Vec2], a: &[Vec2], im: &[f64]| kick_serial(v, a, im, half);
    if parallel(vel.len()) {
        use rayon::prelude::*;
        vel.par_chunks_mut(PARALLEL_CHUNK)
            .zip(forces.par_chunks(PARALLEL_CHUNK))
            .zip(inv_mass.par_chunks(PARALLEL_CHUNK))
            .for_each(|((v, a), im)| serial(v, a, im));
    } else {
        serial(vel, forces, inv_mass);
    }
}

/// `out = v + a·dt/(2m)`: from the half-step velocity, Heun's prediction of the end-of-step
/// velocity (see [`VelocityVerlet`]).
fn predict(out: &mut [Vec2], vel: &[Vec2], forces: &[Vec2], inv_mass: &[f64], half: f64) {
    let serial = |o: &mut [Vec2], v: &[Vec2], a: &[Vec2], im: &[f64]| {
        for (((o, v), a), im) in o.iter_mut().zip(v).zip(a).zip(im) {
            *o = v + a * (half * im);
        }
    };
    // Each particle's own arithmetic whatever the split: the same bits for any thread count.
    if parallel(out.len()) {
        use rayon::prelude::*;
        out.par_chunks_mut(PARALLEL_CHUNK)
            .zip(vel.par_chunks(PARALLEL_CHUNK))
            .zip(forces.par_chunks(PARALLEL_CHUNK))
            .zip(inv_mass.par_chunks(PARALLEL_CHUNK))
            .for_each(|(((o, v), a), im)| serial(o, v, a, im));
    } else {
        serial(out, vel, forces, inv_mass);
    }
}

/// Classic fourth-order Runge–Kutta on positions and velocities.
///
/// Velocity-dependent forces enter every stage with the stage's velocity, as the method is
/// defined on the first-order system `(x, v)`: nothing to add for damped contact laws.
#[derive(Debug, Clone, Default)]
pub struct RungeKutta4 {
    /// Forces at the current state (first stage), cached between steps when valid.
    f0: Vec<Vec2>,
    f0_valid: bool,
    /// Stage state and stage forces.
    xs: Vec<Vec2>,
    vs: Vec<Vec2>,
    fs: Vec<Vec2>,
    /// Weighted sums of stage slopes.
    sum_x: Vec<Vec2>,
    sum_v: Vec<Vec2>,
}

impl RungeKutta4 {
    /// A new integrator (buffers are sized on first use).
    pub fn new() -> Self {
        Self::default()
    }

    fn resize(&mut self, n: usize) {
        if self.xs.len() != n {
            for b in [
                &mut self.f0,
                &mut self.xs,
                &mut self.vs,
                &mut self.fs,
                &mut self.sum_x,
                &mut self.sum_v,
            ] {
                b.resize(n, Vec2::zeros());
            }
            self.f0_valid = false;
        }
    }

    fn ensure_f0<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) {
        self.resize(state.len());
        if !self.f0_valid {
            f.eval_forces(state.time(), state.pos(), state.vel(), &mut self.f0);
            self.f0_valid = true;
        }
    }
}

impl Integrator for RungeKutta4 {
    fn name(&self) -> &'static str {
        "rk4"
    }
    fn order(&self) -> u32 {
        4
    }
    fn evaluations_per_step(&self) -> u32 {
        4
    }

    fn step<F: ForceEval + ?Sized>(&mut self, f: &F, state: &mut State, dt: f64) {
        self.ensure_f0(f, state);
        let h2 = 0.5 * dt;
        let (time, pos, vel, inv_mass) = state.kinematics_mut();
        let t0 = *time;
        // Every slice cut to the same length once, so that the indexed loops below carry no
        // bounds checks (and can vectorise).
        let n = pos.len();
        let (vel, inv_mass) = (&mut vel[..n], &inv_mass[..n]);
        let (f0, xs, vs) = (&self.f0[..n], &mut self.xs[..n], &mut self.vs[..n]);
        let (fs, sum_x, sum_v) = (
            &mut self.fs[..n],
            &mut self.sum_x[..n],
            &mut self.sum_v[..n],
        );
        // Stage 1: slopes (v, a(x, v)).
        for i in 0..n {
            let a1 = f0[i] * inv_mass[i];
            sum_x[i] = vel[i];
            sum_v[i] = a1;
            xs[i] = pos[i] + vel[i] * h2;
            vs[i] = vel[i] + a1 * h2;
        }
        // Stages 2 and 3 (weight 2 each); the next stage starts from x + c·h·slope.
        for c in [h2, dt] {
            f.eval_forces(t0 + h2, xs, vs, fs);
            for i in 0..n {
                let kx = vs[i];
                let kv = fs[i] * inv_mass[i];
                sum_x[i] += kx * 2.0;
                sum_v[i] += kv * 2.0;
                xs[i] = pos[i] + kx * c;
                vs[i] = vel[i] + kv * c;
            }
        }
        // Stage 4.
        f.eval_forces(t0 + dt, xs, vs, fs);
        let h6 = dt / 6.0;
        for i in 0..n {
            pos[i] += (sum_x[i] + vs[i]) * h6;
            vel[i] += (sum_v[i] + fs[i] * inv_mass[i]) * h6;
        }
        *time = t0 + dt;
        self.f0_valid = false;
    }

    fn current_forces<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) -> &[Vec2] {
        self.ensure_f0(f, state);
        &self.f0
    }

    fn invalidate(&mut self) {
        self.f0_valid = false;
    }
}

/// Fourth-order symplectic composition (Forest & Ruth 1990; Yoshida 1990): velocity Verlet over
/// `w₁ dt`, `w₀ dt`, `w₁ dt` with `w₁ = 1/(2 − 2^{1/3})`, `w₀ = 1 − 2 w₁` (negative: the middle
/// substep goes back in time). The forces at the end of a substep start the next (as in
/// [`VelocityVerlet`]), so a step costs three force evaluations.
///
/// With a damped contact law the substeps are [`VelocityVerlet`]'s with the predicted velocity,
/// which is not time-symmetric, so the composition is only guaranteed second order there (the
/// measured order is in `tests/tests/dissipation.rs`).
///
/// Symplectic like Verlet (bounded energy error, no drift) but fourth order on smooth problems. The
/// large substeps (`|w₀| ≈ 1.70`) shrink the linear stability limit to `ω dt < 1.573` (where the
/// trace of the step's amplification matrix reaches 2; Verlet: 2, RK4: 2√2). On Hertz contact the order drops like RK4's, because `δ^{3/2}` is not smooth at
/// contact onset.
#[derive(Debug, Clone, Default)]
pub struct Yoshida4 {
    inner: VelocityVerlet,
}

/// The outer substep weight of [`Yoshida4`], `1/(2 − 2^{1/3}) = 1.351 207 191 959 657 634 05…`,
/// correctly rounded (`tests/exact_constants.rs` checks it in exact arithmetic).
pub const YOSHIDA_W1: f64 = 1.351_207_191_959_657_5;
/// The middle substep weight of [`Yoshida4`], `1 − 2 w₁`.
pub const YOSHIDA_W0: f64 = 1.0 - 2.0 * YOSHIDA_W1;

impl Yoshida4 {
    /// A new integrator (buffers are sized on first use).
    pub fn new() -> Self {
        Self::default()
    }
}

impl Integrator for Yoshida4 {
    fn name(&self) -> &'static str {
        "yoshida4"
    }
    fn order(&self) -> u32 {
        4
    }
    fn evaluations_per_step(&self) -> u32 {
        3
    }

    fn step<F: ForceEval + ?Sized>(&mut self, f: &F, state: &mut State, dt: f64) {
        let t0 = state.time();
        for w in [YOSHIDA_W1, YOSHIDA_W0, YOSHIDA_W1] {
            self.inner.step(f, state, w * dt);
        }
        // The substeps' times sum to dt up to rounding; keep the step's own end time.
        *state.kinematics_mut().0 = t0 + dt;
    }

    fn current_forces<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) -> &[Vec2] {
        self.inner.current_forces(f, state)
    }

    fn invalidate(&mut self) {
        self.inner.invalidate();
    }

    fn forces_at_end(&self) -> bool {
        true
    }
}

/// A run-time choice between the integrators of this crate, for command lines and scene files.
/// Each variant keeps its own statically dispatched step.
#[derive(Debug, Clone)]
pub enum AnyIntegrator {
    /// Velocity Verlet.
    Verlet(VelocityVerlet),
    /// Classic RK4.
    Rk4(RungeKutta4),
    /// Fourth-order symplectic composition.
    Yoshida4(Yoshida4),
}

impl AnyIntegrator {
    /// By name: `"verlet"`, `"rk4"` or `"yoshida4"` (also `"forest-ruth"`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "verlet" | "velocity-verlet" => Some(AnyIntegrator::Verlet(VelocityVerlet::new())),
            "rk4" => Some(AnyIntegrator::Rk4(RungeKutta4::new())),
            "yoshida4" | "forest-ruth" => Some(AnyIntegrator::Yoshida4(Yoshida4::new())),
            _ => None,
        }
    }
    /// The names [`AnyIntegrator::from_name`] accepts.
    pub const NAMES: [&'static str; 3] = ["verlet", "rk4", "yoshida4"];
}

macro_rules! dispatch {
    ($self:ident, $i:ident => $e:expr) => {
        match $self {
            AnyIntegrator::Verlet($i) => $e,
            AnyIntegrator::Rk4($i) => $e,
            AnyIntegrator::Yoshida4($i) => $e,
        }
    };
}

impl Integrator for AnyIntegrator {
    fn name(&self) -> &'static str {
        dispatch!(self, i => i.name())
    }
    fn order(&self) -> u32 {
        dispatch!(self, i => i.order())
    }
    fn evaluations_per_step(&self) -> u32 {
        dispatch!(self, i => i.evaluations_per_step())
    }
    fn step<F: ForceEval + ?Sized>(&mut self, f: &F, state: &mut State, dt: f64) {
        dispatch!(self, i => i.step(f, state, dt))
    }
    fn current_forces<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) -> &[Vec2] {
        dispatch!(self, i => i.current_forces(f, state))
    }
    fn invalidate(&mut self) {
        dispatch!(self, i => i.invalidate())
    }
    fn forces_at_end(&self) -> bool {
        dispatch!(self, i => i.forces_at_end())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform in [-1, 1) from a 64-bit LCG.
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn bits(v: &[Vec2]) -> Vec<[u64; 2]> {
        v.iter().map(|p| [p.x.to_bits(), p.y.to_bits()]).collect()
    }

    /// Every name `from_name` accepts gives an integrator that reports that name (run records
    /// and summaries carry it), the aliases the canonical one; an unknown name gives none.
    #[test]
    fn names_round_trip() {
        for name in AnyIntegrator::NAMES {
            let i = AnyIntegrator::from_name(name).expect(name);
            assert_eq!(i.name(), name);
        }
        for (alias, name) in [("velocity-verlet", "verlet"), ("forest-ruth", "yoshida4")] {
            assert_eq!(AnyIntegrator::from_name(alias).expect(alias).name(), name);
        }
        assert_eq!(VelocityVerlet::new().name(), "verlet");
        assert_eq!(RungeKutta4::new().name(), "rk4");
        assert_eq!(Yoshida4::new().name(), "yoshida4");
        assert!(AnyIntegrator::from_name("xyzzy").is_none());
    }

    /// The dispatched updates (hand-written on AVX2 machines) give the plain loops' bits, for
    /// every length modulo four.
    #[test]
    fn serial_updates_match_plain_loops_bitwise() {
        let mut rng = 3;
        for n in (0..14).chain([1000, 1003]) {
            let mut vecs = |scale: f64| -> Vec<Vec2> {
                (0..n)
                    .map(|_| Vec2::new(uniform(&mut rng), uniform(&mut rng)) * scale)
                    .collect()
            };
            let (x, v, a) = (vecs(1.0), vecs(0.5), vecs(1e4));
            let im: Vec<f64> = (0..n).map(|_| 30.0 + uniform(&mut rng)).collect();
            let (half, dt) = (0.5e-6, 1e-6);
            let (mut x1, mut v1, mut x2, mut v2) = (x.clone(), v.clone(), x.clone(), v.clone());
            kick_drift_serial(&mut x1, &mut v1, &a, &im, half, dt);
            kick_drift_plain(&mut x2, &mut v2, &a, &im, half, dt);
            assert_eq!(bits(&x1), bits(&x2), "kick-drift positions, n = {n}");
            assert_eq!(bits(&v1), bits(&v2), "kick-drift velocities, n = {n}");
            kick_serial(&mut v1, &a, &im, half);
            kick_plain(&mut v2, &a, &im, half);
            assert_eq!(bits(&v1), bits(&v2), "kick velocities, n = {n}");
            assert!(
                n == 0 || bits(&v1) != bits(&v),
                "the updates changed nothing"
            );
        }
    }
}

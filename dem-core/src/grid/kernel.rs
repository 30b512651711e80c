//! The column kernel of [`GridContacts`](super::GridContacts): the forces of one column of a
//! bond family, from two runs of positions to two runs of forces.
//!
//! **Why hand-written vectors on x86-64.** Positions and forces are stored as `(x, y)` pairs. The
//! compiler's own vectorisation of the scalar loop split every four pairs into an `x` vector and
//! a `y` vector and back again — about 27 shuffles per four bonds on the loads, the force and the
//! two read-modify-writes — and on AMD Zen 3 those shuffles cost as much as the divider
//! (11.5 against 6.8 cycles per bond in a stand-alone test of the two loops). The AVX2 kernel
//! keeps the pairs as they are in memory: `b − a` for two bonds is one subtraction, the squared
//! distances one horizontal add and one permutation, and the force of each pair one
//! multiplication by its scale factor duplicated in place; five shuffles per four bonds.
//!
//! **Same bits.** The kernel performs the scalar loop's IEEE operations in the scalar loop's
//! order (`dx·dx + dy·dy` as one addition of two products, the correctly rounded square root,
//! the law's own force on each lane, one division, `dx·s` and `dy·s`), with no fused
//! multiply-add; so every path gives the forces of [`bond_force`] to the bit (tested).
use super::Column;
use crate::{Contact, Vec2};

/// Where a column's forces go: the force on the `to` end of bond `k` is `f[k]`, on its `from`
/// end `−f[k]`.
pub(super) enum Sink<'o> {
    /// `from[k] −= f[k]` and `to[k] += f[k]`, on two disjoint runs.
    Both(&'o mut [Vec2], &'o mut [Vec2]),
    /// `from[k] −= f[k]` only (the `to` ends belong to another band).
    From(&'o mut [Vec2]),
    /// `to[k] += f[k]` only (the `from` ends belong to another band).
    To(&'o mut [Vec2]),
    /// `out[k] = f[k]` (the two ends' runs overlap: the caller adds them in turn).
    Store(&'o mut [Vec2]),
}

impl Sink<'_> {
    /// Puts force `f` of bond `k`.
    #[inline(always)]
    fn put(&mut self, k: usize, f: Vec2) {
        match self {
            Sink::Both(from, to) => {
                from[k] -= f;
                to[k] += f;
            }
            Sink::From(from) => from[k] -= f,
            Sink::To(to) => to[k] += f,
            Sink::Store(out) => out[k] = f,
        }
    }

    /// The shortest of its runs.
    fn len(&self) -> usize {
        match self {
            Sink::Both(from, to) => from.len().min(to.len()),
            Sink::From(out) | Sink::To(out) | Sink::Store(out) => out.len(),
        }
    }
}

/// Puts the forces of each bond of column `col` into `sink`: `f = d·F(δ)/|d|` with `d = b − a`
/// and `δ = d_c − |d|`, where `d_c` and the law's parameters hold one value per bond or a single
/// value for all.
///
/// On x86-64 with AVX2 it runs the hand-written kernel (see the module's documentation),
/// elsewhere the scalar loop, which the compiler vectorises; both give the same bits.
///
/// # Panics
/// When `sink` is shorter than the column.
#[inline]
pub(super) fn column<C: Contact>(law: &C, col: &Column<C::Params>, sink: Sink) {
    assert!(
        sink.len() >= col.a.len(),
        "column sink shorter than the column"
    );
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked just above).
            return unsafe { avx2::column(law, col, sink) };
        }
    }
    scalar(law, col, sink)
}

/// [`column`]'s loop in plain Rust.
#[inline]
pub(super) fn scalar<C: Contact>(law: &C, col: &Column<C::Params>, mut sink: Sink) {
    for_each_bond(law, col, 0, |k, f| sink.put(k, f));
}

/// Calls `emit(k, f[k])` for the bonds `k ≥ from` of column `col`.
#[inline(always)]
fn for_each_bond<C: Contact>(
    law: &C,
    col: &Column<C::Params>,
    from: usize,
    mut emit: impl FnMut(usize, Vec2),
) {
    let (a, dc, params) = (col.a, col.dc, col.params);
    let n = a.len();
    let b = &col.b[..n];
    if damped::<C>(col) {
        let (va, vb) = (&col.va[..n], &col.vb[..n]);
        let uniform = dc.len() == 1;
        let mut power = col.power.map_or(0.0, |p| p.get());
        for k in from..n {
            let c = if uniform { 0 } else { k };
            let p = params[c];
            let (f, pw) = damped_bond_force(law, [a[k], b[k], va[k], vb[k]], dc[c], &p);
            power += pw;
            emit(k, f);
        }
        if let Some(p) = col.power {
            p.set(power);
        }
        return;
    }
    // The parameters are copied before the law sees them: read behind its `δ > 0` branch, they
    // were loaded with masked gathers.
    if dc.len() == 1 {
        let (d, p) = (dc[0], params[0]);
        for k in from..n {
            emit(k, bond_force(law, a[k], b[k], d, &p));
        }
    } else {
        let (dc, params) = (&dc[..n], &params[..n]);
        for k in from..n {
            let p = params[k];
            emit(k, bond_force(law, a[k], b[k], dc[k], &p));
        }
    }
}

/// The force on `b` of the bond `a`–`b` with contact distance `dc`: the contact list's
/// arithmetic, operation for operation (one correctly rounded square root for the distance, the
/// law's own for `δ^{3/2}`, one division), so that the two differ only in the order of each
/// particle's sum.
#[inline(always)]
pub(super) fn bond_force<C: Contact>(
    law: &C,
    a: Vec2,
    b: Vec2,
    dc: f64,
    params: &C::Params,
) -> Vec2 {
    let dx = b.x - a.x;
    let dy = b.y - a.y;
    let dist = (dx * dx + dy * dy).sqrt();
    let s = law.force(params, dc - dist) / dist;
    Vec2::new(dx * s, dy * s)
}

/// True when the column is evaluated with its velocities: the law uses them
/// ([`Contact::USES_VELOCITY`], a constant: false compiles the elastic loops alone) and they
/// were given (a pass without velocities, e.g. the compressive force field, gets the elastic
/// part).
#[inline(always)]
fn damped<C: Contact>(col: &Column<C::Params>) -> bool {
    C::USES_VELOCITY && !col.va.is_empty()
}

/// [`bond_force`] of a law that uses velocities: `[a, b, v_a, v_b]`, the force at the overlap
/// rate ([`crate::contact::overlap_rate`]), the contact list's arithmetic operation for
/// operation, and the bond's dissipated power ([`Contact::force_and_power`]).
#[inline(always)]
pub(super) fn damped_bond_force<C: Contact>(
    law: &C,
    [a, b, va, vb]: [Vec2; 4],
    dc: f64,
    params: &C::Params,
) -> (Vec2, f64) {
    let dx = b.x - a.x;
    let dy = b.y - a.y;
    let dist = (dx * dx + dy * dy).sqrt();
    let rate = crate::contact::overlap_rate(dx, dy, vb.x - va.x, vb.y - va.y, dist);
    let (f, power) = law.force_and_power(params, dc - dist, rate);
    let s = f / dist;
    (Vec2::new(dx * s, dy * s), power)
}

/// The power dissipated by the column's bonds, W ([`Contact::dissipation_power`]), summed in
/// bond order (four bonds at a time with AVX2, the same sum in the same order).
pub(super) fn column_power<C: Contact>(law: &C, col: &Column<C::Params>) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked just above).
            return unsafe { avx2::column_power(law, col) };
        }
    }
    column_power_from(law, col, 0, 0.0)
}

/// [`column_power`]'s scalar loop over the bonds `k ≥ from`, added to `total`.
fn column_power_from<C: Contact>(law: &C, col: &Column<C::Params>, from: usize, total: f64) -> f64 {
    let mut total = total;
    let n = col.a.len();
    let (b, va, vb) = (&col.b[..n], &col.va[..n], &col.vb[..n]);
    let uniform = col.dc.len() == 1;
    for k in from..n {
        let c = if uniform { 0 } else { k };
        let (dx, dy) = (b[k].x - col.a[k].x, b[k].y - col.a[k].y);
        let dist_sq = dx * dx + dy * dy;
        if col.skip_separated && dist_sq >= col.dc[c] * col.dc[c] {
            continue;
        }
        let dist = dist_sq.sqrt();
        let rate = crate::contact::overlap_rate(dx, dy, vb[k].x - va[k].x, vb[k].y - va[k].y, dist);
        total += law.dissipation_power(&col.params[c], col.dc[c] - dist, rate);
    }
    total
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Column, Sink, damped, for_each_bond};
    use crate::{Contact, Vec2};
    use std::arch::x86_64::*;

    /// The four cases of [`Sink`] as separate loops (matched once per column, not per bond).
    #[target_feature(enable = "avx2")]
    pub(super) fn column<C: Contact>(law: &C, col: &Column<C::Params>, sink: Sink) {
        match sink {
            Sink::Both(from, to) => {
                let (pf, pt) = (as_f64(from), as_f64(to));
                bonds::<_, false>(law, col, |k, f01, f23| unsafe {
                    // SAFETY: k + 4 ≤ n ≤ both runs' lengths (`super::column`'s assertion).
                    sub_from(pf.add(2 * k), f01, f23);
                    add_to(pt.add(2 * k), f01, f23);
                });
                let mut rest = Sink::Both(from, to);
                for_each_bond(law, col, col.a.len() & !3, |k, f| rest.put(k, f));
            }
            Sink::From(from) => {
                let pf = as_f64(from);
                bonds::<_, false>(law, col, |k, f01, f23| unsafe {
                    // SAFETY: as above.
                    sub_from(pf.add(2 * k), f01, f23);
                });
                for_each_bond(law, col, col.a.len() & !3, |k, f| from[k] -= f);
            }
            Sink::To(to) => {
                let pt = as_f64(to);
                bonds::<_, false>(law, col, |k, f01, f23| unsafe {
                    // SAFETY: as above.
                    add_to(pt.add(2 * k), f01, f23);
                });
                for_each_bond(law, col, col.a.len() & !3, |k, f| to[k] += f);
            }
            Sink::Store(out) => {
                let po = as_f64(out);
                bonds::<_, true>(law, col, |k, f01, f23| unsafe {
                    // SAFETY: as above.
                    _mm256_storeu_pd(po.add(2 * k), f01);
                    _mm256_storeu_pd(po.add(2 * k + 4), f23);
                });
                for_each_bond(law, col, col.a.len() & !3, |k, f| out[k] = f);
            }
        }
    }

    /// See [`super::column_power`].
    #[target_feature(enable = "avx2")]
    pub(super) fn column_power<C: Contact>(law: &C, col: &Column<C::Params>) -> f64 {
        let mut total = 0.0;
        let n = col.a.len();
        let uniform = col.dc.len() == 1;
        let (dc, params) = (col.dc, col.params);
        let dc2 = |k: usize| {
            let d: [f64; 4] = std::array::from_fn(|l| dc[if uniform { 0 } else { k + l }]);
            let d = load(d);
            _mm256_mul_pd(d, d)
        };
        bonds_with::<false, true>(
            col,
            |_, _, _| {},
            dc2,
            |k, dist, rate| {
                for l in 0..4 {
                    let c = if uniform { 0 } else { k + l };
                    total += law.dissipation_power(&params[c], dc[c] - dist[l], rate[l]);
                }
                [0.0; 4]
            },
        );
        super::column_power_from(law, col, n & !3, total)
    }

    /// `Vec2` is two contiguous `f64` (`x`, `y`): the run as a pointer to its first `x`.
    #[inline(always)]
    fn as_f64(run: &mut [Vec2]) -> *mut f64 {
        run.as_mut_ptr().cast::<f64>()
    }

    /// `out[0..4] −= f01`, `out[4..8] −= f23`.
    ///
    /// # Safety
    /// `out` is valid for reading and writing 8 `f64`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn sub_from(out: *mut f64, f01: __m256d, f23: __m256d) {
        unsafe {
            _mm256_storeu_pd(out, _mm256_sub_pd(_mm256_loadu_pd(out), f01));
            _mm256_storeu_pd(out.add(4), _mm256_sub_pd(_mm256_loadu_pd(out.add(4)), f23));
        }
    }

    /// `out[0..4] += f01`, `out[4..8] += f23`.
    ///
    /// # Safety
    /// `out` is valid for reading and writing 8 `f64`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn add_to(out: *mut f64, f01: __m256d, f23: __m256d) {
        unsafe {
            _mm256_storeu_pd(out, _mm256_add_pd(_mm256_loadu_pd(out), f01));
            _mm256_storeu_pd(out.add(4), _mm256_add_pd(_mm256_loadu_pd(out.add(4)), f23));
        }
    }

    /// Calls `put(k, f01, f23)` for bonds `k..k + 4` of the column, for every `k` that is a
    /// multiple of four with `k + 4 ≤ n`: `f01` holds the forces of bonds `k`, `k + 1` as
    /// `[x, y, x, y]`, `f23` those of `k + 2`, `k + 3`. Four bonds known to carry no force are
    /// skipped (see [`bonds_with`]) unless `STORE`, where their zeros are put as the full
    /// evaluation computes them.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn bonds<C: Contact, const STORE: bool>(
        law: &C,
        col: &Column<C::Params>,
        put: impl FnMut(usize, __m256d, __m256d),
    ) {
        if damped::<C>(col) {
            // The law's force at each bond's overlap rate, the rates computed four at a time
            // with the scalar loop's operations (see `bonds_with`).
            // The bonds' power, summed in bond order (the remainder's follows in
            // `for_each_bond`), when the caller asked for it.
            let mut power = col.power.map_or(0.0, |p| p.get());
            if col.dc.len() == 1 {
                let (dc, p) = (col.dc[0], col.params[0]);
                let dc2 = _mm256_set1_pd(dc * dc);
                bonds_with::<STORE, true>(
                    col,
                    put,
                    |_| dc2,
                    |_, dist, rate| {
                        let mut f = [0.0; 4];
                        for l in 0..4 {
                            let (fl, pw) = law.force_and_power(&p, dc - dist[l], rate[l]);
                            f[l] = fl;
                            power += pw;
                        }
                        f
                    },
                );
            } else {
                let n = col.a.len();
                let (dc, params) = (&col.dc[..n], &col.params[..n]);
                bonds_with::<STORE, true>(
                    col,
                    put,
                    // SAFETY: k + 4 ≤ n (see `bonds_with`).
                    |k| unsafe {
                        let d = _mm256_loadu_pd(dc.as_ptr().add(k));
                        _mm256_mul_pd(d, d)
                    },
                    |k, dist, rate| {
                        let mut f = [0.0; 4];
                        for l in 0..4 {
                            let p = params[k + l];
                            let (fl, pw) = law.force_and_power(&p, dc[k + l] - dist[l], rate[l]);
                            f[l] = fl;
                            power += pw;
                        }
                        f
                    },
                );
            }
            if let Some(p) = col.power {
                p.set(power);
            }
        } else if col.dc.len() == 1 {
            let (dc, p) = (col.dc[0], col.params[0]);
            let dc2 = _mm256_set1_pd(dc * dc);
            bonds_with::<STORE, false>(
                col,
                put,
                |_| dc2,
                |_, dist, _| dist.map(|d| law.force(&p, dc - d)),
            );
        } else {
            let n = col.a.len();
            let (dc, params) = (&col.dc[..n], &col.params[..n]);
            bonds_with::<STORE, false>(
                col,
                put,
                // SAFETY: k + 4 ≤ n (see `bonds_with`).
                |k| unsafe {
                    let d = _mm256_loadu_pd(dc.as_ptr().add(k));
                    _mm256_mul_pd(d, d)
                },
                |k, dist, _| {
                    std::array::from_fn(|l| {
                        let p = params[k + l];
                        law.force(&p, dc[k + l] - dist[l])
                    })
                },
            );
        }
    }

    /// [`bonds`] with `dc2(k)`, the squared contact distances of bonds `k..k + 4`, and
    /// `magnitudes(k, |d|)`, the law's force on them at their distances. With
    /// `col.skip_separated`, four bonds with `|d|² ≥ fl(d_c²)` are skipped: their forces are
    /// exactly zero (see [`ContactList::for_each_force`](crate::ContactList::for_each_force)),
    /// and adding a zero changes no sum (the sums of a force pass start at `+0`, and in
    /// round-to-nearest no sum of non-zero terms is `−0`).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn bonds_with<const STORE: bool, const RATE: bool>(
        col: &Column<impl Sized>,
        mut put: impl FnMut(usize, __m256d, __m256d),
        dc2: impl Fn(usize) -> __m256d,
        magnitudes: impl FnMut(usize, [f64; 4], [f64; 4]) -> [f64; 4],
    ) {
        let mut magnitudes = magnitudes;
        let n = col.a.len();
        assert!(col.b.len() >= n);
        if RATE {
            assert!(col.va.len() >= n && col.vb.len() >= n);
        }
        let (pva, pvb) = (col.va.as_ptr().cast::<f64>(), col.vb.as_ptr().cast::<f64>());
        let (pa, pb) = (col.a.as_ptr().cast::<f64>(), col.b.as_ptr().cast::<f64>());
        for k in (0..n & !3).step_by(4) {
            // SAFETY: k + 4 ≤ n ≤ both runs' lengths, 2 f64 per bond.
            let (d01, d23) = unsafe {
                (
                    _mm256_sub_pd(
                        _mm256_loadu_pd(pb.add(2 * k)),
                        _mm256_loadu_pd(pa.add(2 * k)),
                    ),
                    _mm256_sub_pd(
                        _mm256_loadu_pd(pb.add(2 * k + 4)),
                        _mm256_loadu_pd(pa.add(2 * k + 4)),
                    ),
                )
            };
            // [dx0²+dy0², dx2²+dy2², dx1²+dy1², dx3²+dy3²], put in bond order.
            let r2 = _mm256_hadd_pd(_mm256_mul_pd(d01, d01), _mm256_mul_pd(d23, d23));
            let r2 = _mm256_permute4x64_pd::<0b11_01_10_00>(r2);
            // An ordered comparison: a NaN distance gets the full evaluation.
            if col.skip_separated
                && _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(r2, dc2(k))) == 0b1111
            {
                if STORE {
                    // `d·(0/|d|)`: zeros with the signs of `d`.
                    let zero = _mm256_setzero_pd();
                    put(k, _mm256_mul_pd(d01, zero), _mm256_mul_pd(d23, zero));
                }
                continue;
            }
            let dist = _mm256_sqrt_pd(r2);
            let rate = if RATE {
                // −(dx·dvx + dy·dvy)/|d|, as `overlap_rate`: the same products, one addition
                // each (the horizontal add), the negation, one division.
                // SAFETY: k + 4 ≤ n ≤ both velocity runs' lengths (asserted above).
                let (v01, v23) = unsafe {
                    (
                        _mm256_sub_pd(
                            _mm256_loadu_pd(pvb.add(2 * k)),
                            _mm256_loadu_pd(pva.add(2 * k)),
                        ),
                        _mm256_sub_pd(
                            _mm256_loadu_pd(pvb.add(2 * k + 4)),
                            _mm256_loadu_pd(pva.add(2 * k + 4)),
                        ),
                    )
                };
                let dot = _mm256_hadd_pd(_mm256_mul_pd(d01, v01), _mm256_mul_pd(d23, v23));
                let dot = _mm256_permute4x64_pd::<0b11_01_10_00>(dot);
                let neg = _mm256_xor_pd(dot, _mm256_set1_pd(-0.0));
                store(_mm256_div_pd(neg, dist))
            } else {
                [0.0; 4]
            };
            let force = load(magnitudes(k, store(dist), rate));
            let s = _mm256_div_pd(force, dist);
            let f01 = _mm256_mul_pd(d01, _mm256_permute4x64_pd::<0b01_01_00_00>(s));
            let f23 = _mm256_mul_pd(d23, _mm256_permute4x64_pd::<0b11_11_10_10>(s));
            put(k, f01, f23);
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn store(v: __m256d) -> [f64; 4] {
        let mut out = [0.0; 4];
        // SAFETY: `out` holds 4 f64.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
        out
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn load(v: [f64; 4]) -> __m256d {
        // SAFETY: `v` holds 4 f64.
        unsafe { _mm256_loadu_pd(v.as_ptr()) }
    }

    /// `Vec2` must be two `f64` with `x` first for the casts above.
    const _: () = assert!(std::mem::size_of::<Vec2>() == 16);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Body, Result};

    /// Hertz behind a tension cut-off, as `dem-contacts` has it (`k δ √|δ|` in compression).
    #[derive(Debug, Clone, Copy)]
    struct CutHertz;
    impl Contact for CutHertz {
        type Params = f64;
        fn name(&self) -> &'static str {
            "test hertz"
        }
        fn pair_params(&self, _: &Body, _: &Body) -> Result<f64> {
            Ok(1e10)
        }
        fn force(&self, k: &f64, o: f64) -> f64 {
            if o > 0.0 { k * o * o.abs().sqrt() } else { 0.0 }
        }
        fn energy(&self, _: &f64, _: f64) -> f64 {
            0.0
        }
        fn stiffness(&self, _: &f64, _: f64) -> f64 {
            0.0
        }
    }

    /// [`CutHertz`] with a dashpot `c δ^{1/4} δ̇`, the total clamped at zero (as
    /// `dem_contacts::Damped` with Tsuji's dashpot).
    #[derive(Debug, Clone, Copy)]
    struct DampedCutHertz;
    impl Contact for DampedCutHertz {
        type Params = f64;
        const USES_VELOCITY: bool = true;
        fn name(&self) -> &'static str {
            "test damped hertz"
        }
        fn pair_params(&self, _: &Body, _: &Body) -> Result<f64> {
            Ok(1e10)
        }
        fn force(&self, k: &f64, o: f64) -> f64 {
            CutHertz.force(k, o)
        }
        fn force_at_rate(&self, k: &f64, o: f64, rate: f64) -> f64 {
            if o > 0.0 {
                let t = CutHertz.force(k, o) + 3e3 * o.sqrt().sqrt() * rate;
                if t < 0.0 { 0.0 } else { t }
            } else {
                0.0
            }
        }
        fn energy(&self, _: &f64, _: f64) -> f64 {
            0.0
        }
        fn stiffness(&self, _: &f64, _: f64) -> f64 {
            0.0
        }
    }

    /// Uniform in [0, 1) from a 64-bit LCG.
    fn uniform(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The dispatched kernel (hand-written on AVX2 machines) puts the scalar loop's forces to
    /// the bit, into every kind of sink, for columns of every length modulo four, uniform and
    /// per-bond constants, bonds in compression, in tension and exactly at contact.
    #[test]
    fn kernel_matches_scalar_loop_bitwise() {
        let mut rng = 7;
        let dc0 = 0.019;
        for n in (0..14).chain([63, 64, 100]) {
            let a: Vec<Vec2> = (0..n)
                .map(|j| Vec2::new(uniform(&mut rng) * 1e-6, j as f64 * dc0))
                .collect();
            // By fours: exactly at contact, open, within ±1e-4 of contact, deeply compressed.
            let b: Vec<Vec2> = (0..n)
                .map(|j| {
                    let stretch = match (j / 4 + j / 7) % 4 {
                        0 => 1.0,
                        1 => 1.0 + 0.1 * uniform(&mut rng),
                        2 => 1.0 + 2e-4 * (uniform(&mut rng) - 0.5),
                        _ => 0.9 + 0.1 * uniform(&mut rng),
                    };
                    let angle = if j % 3 == 0 {
                        0.0
                    } else {
                        uniform(&mut rng) * std::f64::consts::TAU
                    };
                    a[j] + Vec2::new(angle.cos(), angle.sin()) * (dc0 * stretch)
                })
                .collect();
            let per_bond_dc: Vec<f64> = (0..n)
                .map(|_| dc0 * (0.9 + 0.2 * uniform(&mut rng)))
                .collect();
            let per_bond_k: Vec<f64> = (0..n).map(|_| 1e10 * (1.0 + uniform(&mut rng))).collect();
            let constants = [(vec![dc0], vec![1e10]), (per_bond_dc, per_bond_k)];
            for ((dc, params), skip_separated) in
                constants.iter().flat_map(|c| [(c, false), (c, true)])
            {
                let col = Column {
                    a0: 0,
                    b0: 0,
                    a: &a,
                    b: &b,
                    dc,
                    params,
                    skip_separated,
                    va: &[],
                    vb: &[],
                    power: None,
                };
                let start: Vec<Vec2> = (0..n)
                    .map(|_| Vec2::new(uniform(&mut rng), -uniform(&mut rng)))
                    .collect();
                type MakeSink = for<'o> fn(&'o mut [Vec2], &'o mut [Vec2]) -> Sink<'o>;
                let sinks: [MakeSink; 4] = [
                    |f, t| Sink::Both(f, t),
                    |f, _| Sink::From(f),
                    |_, t| Sink::To(t),
                    |f, _| Sink::Store(f),
                ];
                let bits = |v: &[Vec2]| -> Vec<[u64; 2]> {
                    v.iter().map(|p| [p.x.to_bits(), p.y.to_bits()]).collect()
                };
                for make in sinks {
                    let (mut f1, mut t1) = (start.clone(), start.clone());
                    let (mut f2, mut t2) = (start.clone(), start.clone());
                    column(&CutHertz, &col, make(&mut f1, &mut t1));
                    scalar(&CutHertz, &col, make(&mut f2, &mut t2));
                    assert_eq!(bits(&f1), bits(&f2), "from ends, n = {n}");
                    assert_eq!(bits(&t1), bits(&t2), "to ends, n = {n}");
                }
                // The damped law, with velocities (approaching and separating pairs), through
                // the vectorised overlap rates: the scalar loop's forces and power to the bit.
                let va: Vec<Vec2> = (0..n)
                    .map(|_| Vec2::new(uniform(&mut rng) - 0.5, uniform(&mut rng) - 0.5))
                    .collect();
                let vb: Vec<Vec2> = (0..n)
                    .map(|_| Vec2::new(uniform(&mut rng) - 0.5, uniform(&mut rng) - 0.5))
                    .collect();
                let dcol = Column {
                    va: &va,
                    vb: &vb,
                    ..Column { ..col }
                };
                for make in sinks {
                    let (mut f1, mut t1) = (start.clone(), start.clone());
                    let (mut f2, mut t2) = (start.clone(), start.clone());
                    column(&DampedCutHertz, &dcol, make(&mut f1, &mut t1));
                    scalar(&DampedCutHertz, &dcol, make(&mut f2, &mut t2));
                    assert_eq!(bits(&f1), bits(&f2), "damped from ends, n = {n}");
                    assert_eq!(bits(&t1), bits(&t2), "damped to ends, n = {n}");
                }
                let (p1, p2) = (
                    column_power(&DampedCutHertz, &dcol),
                    column_power_from(&DampedCutHertz, &dcol, 0, 0.0),
                );
                assert_eq!(p1.to_bits(), p2.to_bits(), "power, n = {n}");
                // The damping is in these forces: they differ from the elastic ones.
                if n >= 16 {
                    let (mut f1, mut f2) = (start.clone(), start.clone());
                    column(&DampedCutHertz, &dcol, Sink::Store(&mut f1));
                    column(&CutHertz, &col, Sink::Store(&mut f2));
                    assert_ne!(bits(&f1), bits(&f2));
                    assert!(p1 > 0.0);
                }
            }
            // Both kinds of bond must be there for the test to mean anything.
            let compressed = (0..n).filter(|&j| (b[j] - a[j]).norm() < dc0).count();
            assert!(n < 16 || (compressed > 0 && compressed < n));
        }
    }
}

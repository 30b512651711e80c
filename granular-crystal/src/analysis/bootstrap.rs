//! Bootstrap intervals of an ensemble's statistics: the members are resampled with replacement
//! (the same resample for every statistic of a replicate, so that derived figures such as the
//! X1 line's mean over the ideal see consistent members), each statistic is recomputed per
//! replicate, and the 95 % interval is the 2.5 % and 97.5 % percentiles of the replicates
//! (linear interpolation between order statistics). A replicate's mean and std come from
//! one pass of weighted sums over the members (each member weighted by how often it was drawn). Replicate `b` draws from its own ChaCha8
//! stream of a fixed seed, so the intervals are the same bits on every run and for any thread
//! count.
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Replicates per interval.
pub const RESAMPLES: usize = 1000;
/// The intervals' coverage.
pub const LEVEL: f64 = 0.95;
/// Mixed into the ensemble's seed for the bootstrap's random stream (so that the resampling is
/// not the realizations' stream).
pub const SEED_MIX: u64 = 0xB007_57A9_95C1_0000;

/// A closed interval `[low, high]`.
pub type Interval = [f64; 2];

/// The members of replicate `stream`: `n` indices drawn uniformly from `0..n`.
pub fn resample(seed: u64, stream: u64, n: usize) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SEED_MIX);
    rng.set_stream(stream);
    (0..n).map(|_| rng.random_range(0..n)).collect()
}

/// Mean and sample standard deviation (n − 1; `None` below two values) of the values present
/// among `col[i]` for `i` in `idx`: the same arithmetic as [`crate::analysis::ensemble::Stats`].
pub fn moments(col: &[Option<f64>], idx: &[usize]) -> (Option<f64>, Option<f64>) {
    let mut n = 0usize;
    let mut sum = 0.0;
    for &i in idx {
        if let Some(x) = col[i] {
            n += 1;
            sum += x;
        }
    }
    if n == 0 {
        return (None, None);
    }
    let mean = sum / n as f64;
    let std = (n > 1).then(|| {
        let ss: f64 = idx
            .iter()
            .filter_map(|&i| col[i])
            .map(|x| (x - mean).powi(2))
            .sum();
        (ss / (n - 1) as f64).sqrt()
    });
    (Some(mean), std)
}

/// The central [`LEVEL`] interval of `values` (finite ones; `None` if there are none).
pub fn percentile_interval(mut values: Vec<f64>) -> Option<Interval> {
    values.retain(|v| v.is_finite());
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = p * (values.len() - 1) as f64;
        let (i, f) = (h.floor() as usize, h - h.floor());
        let j = (i + 1).min(values.len() - 1);
        values[i] + f * (values[j] - values[i])
    };
    let a = (1.0 - LEVEL) / 2.0;
    Some([q(a), q(1.0 - a)])
}

/// Intervals of every column's mean and standard deviation and of the derived figures.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Intervals {
    /// Per column: the mean's interval.
    pub mean: Vec<Option<Interval>>,
    /// Per column: the standard deviation's interval.
    pub std: Vec<Option<Interval>>,
    /// Per derived figure.
    pub derived: Vec<Option<Interval>>,
}

/// One replicate's per-column means and stds and its derived figures.
type Replicate = (Vec<Option<f64>>, Vec<Option<f64>>, Vec<Option<f64>>);

/// Figures computed from the per-column means and standard deviations of one replicate.
pub type Derived<'a> = dyn Fn(&[Option<f64>], &[Option<f64>]) -> Vec<Option<f64>> + Sync + 'a;

/// Bootstraps `cols` (`cols[c][member]`, members `0..n` used) with `resamples` replicates of
/// streams `stream0 + b`, and `derived` (the same function the point estimates use).
pub fn bootstrap(
    cols: &[Vec<Option<f64>>],
    n: usize,
    seed: u64,
    stream0: u64,
    resamples: usize,
    derived: &Derived,
) -> Intervals {
    if n == 0 {
        return Intervals::default();
    }
    // Row-major, shifted by each column's mean (so that the one-pass sums of the replicates do
    // not cancel), NaN where a member has no value: one sequential pass per replicate.
    let nc = cols.len();
    let all: Vec<usize> = (0..n).collect();
    let shift: Vec<f64> = cols
        .iter()
        .map(|c| moments(c, &all).0.unwrap_or(0.0))
        .collect();
    let mut rows = vec![f64::NAN; n * nc];
    for (c, col) in cols.iter().enumerate() {
        for (i, v) in col[..n].iter().enumerate() {
            if let Some(x) = v {
                rows[i * nc + c] = x - shift[c];
            }
        }
    }
    let reps: Vec<Replicate> = (0..resamples)
        .into_par_iter()
        .map(|b| {
            let mut w = vec![0u32; n];
            for i in resample(seed, stream0 + b as u64, n) {
                w[i] += 1;
            }
            let (mut k, mut s1, mut s2) = (vec![0u32; nc], vec![0.0; nc], vec![0.0; nc]);
            for (i, &wi) in w.iter().enumerate() {
                if wi == 0 {
                    continue;
                }
                let wf = f64::from(wi);
                for (c, &x) in rows[i * nc..(i + 1) * nc].iter().enumerate() {
                    if !x.is_nan() {
                        k[c] += wi;
                        s1[c] += wf * x;
                        s2[c] += wf * x * x;
                    }
                }
            }
            let (m, s): (Vec<_>, Vec<_>) = (0..nc)
                .map(|c| {
                    if k[c] == 0 {
                        return (None, None);
                    }
                    let kf = f64::from(k[c]);
                    let mean = s1[c] / kf;
                    let std =
                        (k[c] > 1).then(|| ((s2[c] - s1[c] * mean) / (kf - 1.0)).max(0.0).sqrt());
                    (Some(mean + shift[c]), std)
                })
                .unzip();
            let d = derived(&m, &s);
            (m, s, d)
        })
        .collect();
    let column = |pick: &dyn Fn(&Replicate) -> &Vec<Option<f64>>, len: usize| {
        (0..len)
            .map(|c| percentile_interval(reps.iter().filter_map(|r| pick(r)[c]).collect()))
            .collect::<Vec<_>>()
    };
    let nd = reps.first().map_or(0, |r| r.2.len());
    Intervals {
        mean: column(&|r| &r.0, cols.len()),
        std: column(&|r| &r.1, cols.len()),
        derived: column(&|r| &r.2, nd),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Percentiles by hand: 0..=100 gives [2.5, 97.5]; one value gives a point.
    #[test]
    fn percentiles_by_hand() {
        let v: Vec<f64> = (0..=100).map(f64::from).collect();
        let [lo, hi] = percentile_interval(v).unwrap();
        // (1 − 0.95) / 2 is not exactly 0.025 in binary: a few ulps.
        assert!(
            (lo - 2.5).abs() < 1e-12 && (hi - 97.5).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert_eq!(percentile_interval(vec![3.0]), Some([3.0, 3.0]));
        assert_eq!(percentile_interval(vec![f64::NAN]), None);
    }

    /// The bootstrap interval of a mean of normal draws covers about 2 × 1.96 σ/√n: for n = 400
    /// draws of N(10, 2²) the interval's width is 4 · 1.96 · 2 / 20 = 0.392 within 10 %, and
    /// holds the sample mean; the same seed gives the same bits, another seed other bits.
    #[test]
    fn mean_interval_matches_the_normal_theory() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 400;
        let col: Vec<Option<f64>> = (0..n)
            .map(|_| {
                let z: f64 =
                    rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut rng);
                Some(10.0 + 2.0 * z)
            })
            .collect();
        let none = |_: &[Option<f64>], _: &[Option<f64>]| vec![];
        let a = bootstrap(std::slice::from_ref(&col), n, 1, 0, RESAMPLES, &none);
        let [lo, hi] = a.mean[0].unwrap();
        let (m, s) = moments(&col, &(0..n).collect::<Vec<_>>());
        let want = 2.0 * 1.96 * s.unwrap() / (n as f64).sqrt();
        assert!(((hi - lo) / want - 1.0).abs() < 0.1, "{lo} {hi} {want}");
        assert!(lo < m.unwrap() && m.unwrap() < hi);
        let [sl, sh] = a.std[0].unwrap();
        assert!(sl < s.unwrap() && s.unwrap() < sh);
        let b = bootstrap(std::slice::from_ref(&col), n, 1, 0, RESAMPLES, &none);
        assert_eq!(a, b);
        let c = bootstrap(std::slice::from_ref(&col), n, 2, 0, RESAMPLES, &none);
        assert_ne!(a, c);
    }
}

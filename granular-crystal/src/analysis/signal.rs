//! The acquisition chain of a lab's measurement, applied to a trace on request: sampling at the
//! oscilloscope's rate, a Butterworth low-pass, and a time zero at a chosen sensor's arrival.
//!
//! * **Sampling** ([`resample`]): the record is read at `t0 + i / f_s` by linear interpolation
//!   between its own samples (a simulated record is sampled at the time step, far finer than any
//!   oscilloscope; no anti-aliasing filter is applied before: the chain models a lab that
//!   filters its digitised record).
//! * **Low-pass** ([`Butterworth`]): the digital Butterworth filter of order `N` and cut-off
//!   `f_c` designed by the bilinear transform with the cut-off pre-warped, as second-order
//!   sections (one first-order section for odd `N`), at the sampled record's rate `f_s`. Its
//!   gain is `|H(f)| = 1 / √(1 + (tan(π f / f_s) / tan(π f_c / f_s))^{2N})`
//!   ([`Butterworth::design_gain`]), −3 dB at `f_c`; it needs `0 < f_c < f_s / 2`.
//!   *Causal* ([`Butterworth::filter`]): one forward pass, as an analogue filter before the
//!   scope; it delays the pulse (group delay ≈ `N / (2π f_c)` near zero frequency for the
//!   first orders). *Zero-phase* ([`Butterworth::filtfilt`]): forward, then backward, the gain
//!   squared (`|H|²`, −6 dB at `f_c`) and no delay; both passes start from rest (a trace that
//!   starts and ends at rest, as a pulse record does, needs no padding).
//! * **Time zero**: a record's times are shifted so that `t = 0` is a chosen sensor's arrival
//!   (Fig. 7 uses sensor 1A), [`shift_times`].
use crate::model::error::{AppError, AppResult};
use std::f64::consts::PI;

/// One second-order section `y = (b0 x + b1 x₁ + b2 x₂ − a1 y₁ − a2 y₂)` (a0 = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

impl Section {
    /// Runs the section over `x` in place from rest (direct form II transposed).
    fn run(&self, x: &mut [f64]) {
        let (mut z1, mut z2) = (0.0, 0.0);
        for v in x.iter_mut() {
            let u = *v;
            let y = self.b[0] * u + z1;
            z1 = self.b[1] * u - self.a[0] * y + z2;
            z2 = self.b[2] * u - self.a[1] * y;
            *v = y;
        }
    }
}

/// A digital Butterworth low-pass (bilinear transform, pre-warped cut-off), see the module.
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    /// Order `N` (1 to 8).
    pub order: usize,
    /// Cut-off (−3 dB of one pass), Hz.
    pub cutoff_hz: f64,
    /// Sample rate the filter runs at, Hz.
    pub sample_rate_hz: f64,
    sections: Vec<Section>,
}

/// The largest order accepted (higher orders in second-order sections are stable, but nothing a
/// lab's scope offers; the bound keeps a typo like 40 from passing).
pub const MAX_ORDER: usize = 8;

impl Butterworth {
    /// Designs the filter; refuses (naming `field`, the value and what is allowed) an order
    /// outside 1..=[`MAX_ORDER`], a rate that is not finite and > 0, a cut-off not in
    /// `(0, f_s / 2)`.
    pub fn design(
        order: usize,
        cutoff_hz: f64,
        sample_rate_hz: f64,
        field: &str,
    ) -> AppResult<Butterworth> {
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(AppError::invalid(
                format!("{field} order"),
                order,
                format!("an integer from 1 to {MAX_ORDER}"),
            ));
        }
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(AppError::invalid(
                format!("{field} sample rate (Hz)"),
                sample_rate_hz,
                "a finite rate > 0",
            ));
        }
        let nyquist = 0.5 * sample_rate_hz;
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < nyquist) {
            return Err(AppError::invalid(
                format!("{field} (Hz)"),
                cutoff_hz,
                format!(
                    "a cut-off in (0, {nyquist:e}) Hz, below the Nyquist frequency of the \
                     {sample_rate_hz:e} Hz sampling"
                ),
            ));
        }
        let k = 2.0 * sample_rate_hz;
        // The analogue prototype's cut-off, pre-warped so the digital −3 dB point is f_c.
        let wa = k * (PI * cutoff_hz / sample_rate_hz).tan();
        let mut sections = Vec::with_capacity(order.div_ceil(2));
        for j in 0..order / 2 {
            // The pole pair at angle θ from the negative real axis: s = ωa (−sin φ ± i cos φ).
            let phi = PI * (2 * j + 1) as f64 / (2 * order) as f64;
            let re = -wa * phi.sin();
            let m2 = wa * wa;
            let a0 = k * k - 2.0 * re * k + m2;
            sections.push(Section {
                b: [m2 / a0, 2.0 * m2 / a0, m2 / a0],
                a: [
                    (2.0 * m2 - 2.0 * k * k) / a0,
                    (k * k + 2.0 * re * k + m2) / a0,
                ],
            });
        }
        if order % 2 == 1 {
            let a0 = k + wa;
            sections.push(Section {
                b: [wa / a0, wa / a0, 0.0],
                a: [(wa - k) / a0, 0.0],
            });
        }
        Ok(Butterworth {
            order,
            cutoff_hz,
            sample_rate_hz,
            sections,
        })
    }

    /// The design's gain of one pass at `f` Hz (the formula of the module doc).
    pub fn design_gain(&self, f: f64) -> f64 {
        let r = (PI * f / self.sample_rate_hz).tan()
            / (PI * self.cutoff_hz / self.sample_rate_hz).tan();
        1.0 / (1.0 + r.powi(2 * self.order as i32)).sqrt()
    }

    /// The design's phase of one causal pass at `f` Hz, rad: that of the analogue prototype
    /// `Π 1 / (s/ω_a − p_k)` at `s = i ω_a tan(π f / f_s) / tan(π f_c / f_s)` (the frequency the
    /// bilinear transform maps `f` to), with the prototype's poles `p_k` on the unit circle.
    pub fn design_phase(&self, f: f64) -> f64 {
        let w = (PI * f / self.sample_rate_hz).tan()
            / (PI * self.cutoff_hz / self.sample_rate_hz).tan();
        let n = self.order;
        -(0..n)
            .map(|k| {
                let th = PI / 2.0 + PI * (2 * k + 1) as f64 / (2 * n) as f64;
                let (pr, pi) = (th.cos(), th.sin());
                (w - pi).atan2(-pr)
            })
            .sum::<f64>()
    }

    /// One causal pass over `x` (from rest).
    pub fn filter(&self, x: &[f64]) -> Vec<f64> {
        let mut y = x.to_vec();
        for s in &self.sections {
            s.run(&mut y);
        }
        y
    }

    /// Zero-phase: forward, then backward over the result (both from rest).
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let mut y = self.filter(x);
        y.reverse();
        let mut y = self.filter(&y);
        y.reverse();
        y
    }
}

/// `x(t)` read at `t0 + i / rate` for every such time inside `[t[0], t[last]]`, by linear
/// interpolation (times strictly increasing). Returns the new times and values.
pub fn resample(t: &[f64], x: &[f64], rate: f64) -> (Vec<f64>, Vec<f64>) {
    let n = t.len().min(x.len());
    if n == 0 {
        return (Vec::new(), Vec::new());
    }
    let (t0, t1) = (t[0], t[n - 1]);
    let count = ((t1 - t0) * rate).floor() as usize + 1;
    let mut ts = Vec::with_capacity(count);
    let mut xs = Vec::with_capacity(count);
    let mut j = 0;
    for i in 0..count {
        let s = t0 + i as f64 / rate;
        while j + 2 < n && t[j + 1] <= s {
            j += 1;
        }
        ts.push(s);
        xs.push(interpolate_at(t, x, j, s));
    }
    (ts, xs)
}

/// Linear interpolation of `x(t)` at `s` between samples `j` and `j + 1` (clamped to the
/// record's ends).
fn interpolate_at(t: &[f64], x: &[f64], j: usize, s: f64) -> f64 {
    if t.len() < 2 {
        return x[0];
    }
    let (ta, tb) = (t[j], t[j + 1]);
    let w = ((s - ta) / (tb - ta)).clamp(0.0, 1.0);
    x[j] + w * (x[j + 1] - x[j])
}

/// `x(t)` at each of `at` (increasing) by linear interpolation; 0 outside the record (a trace
/// before its first sample is at rest, after its end it is not known: the caller keeps its
/// windows inside both records).
pub fn sample_at(t: &[f64], x: &[f64], at: &[f64]) -> Vec<f64> {
    let n = t.len().min(x.len());
    let mut j = 0;
    at.iter()
        .map(|&s| {
            if n == 0 || s < t[0] || s > t[n - 1] {
                return 0.0;
            }
            while j + 2 < n && t[j + 1] <= s {
                j += 1;
            }
            interpolate_at(&t[..n], &x[..n], j, s)
        })
        .collect()
}

/// The times shifted so that `zero` becomes 0.
pub fn shift_times(t: &[f64], zero: f64) -> Vec<f64> {
    t.iter().map(|s| s - zero).collect()
}

/// Causal (one pass) or zero-phase (forward-backward) filtering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// One forward pass: the pulse is delayed, as behind an analogue filter.
    Causal,
    /// Forward, then backward: gain squared, no delay.
    ZeroPhase,
}

/// A low-pass of the chain: Butterworth of `order` at `cutoff_hz`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LowPass {
    /// Cut-off (−3 dB of one pass), Hz.
    pub cutoff_hz: f64,
    /// Order.
    pub order: usize,
    /// Causal or zero-phase.
    pub phase: Phase,
}

/// The acquisition chain applied to a trace: sampling, then the low-pass (both optional; the
/// time zero is the caller's, since it needs every sensor).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Acquisition {
    /// The scope's sample rate, Hz (`None`: the record's own samples).
    pub sample_rate_hz: Option<f64>,
    /// The low-pass (`None`: unfiltered).
    pub lowpass: Option<LowPass>,
}

impl Acquisition {
    /// True when the chain changes nothing.
    pub fn is_identity(&self) -> bool {
        self.sample_rate_hz.is_none() && self.lowpass.is_none()
    }

    /// The chain in a few words, for an axis label.
    pub fn short(&self) -> String {
        let rate = self
            .sample_rate_hz
            .map_or("as recorded".to_string(), |r| format!("{} MHz", r / 1e6));
        match self.lowpass {
            None => rate,
            Some(l) => format!(
                "{rate}, Butterworth {} at {} kHz {}",
                l.order,
                l.cutoff_hz / 1e3,
                match l.phase {
                    Phase::Causal => "causal",
                    Phase::ZeroPhase => "zero-phase",
                }
            ),
        }
    }

    /// The chain in words, for captions and summaries.
    pub fn describe(&self) -> String {
        let rate = self
            .sample_rate_hz
            .map_or("the record's own samples".to_string(), |r| {
                format!("sampled at {r:e} Hz")
            });
        match self.lowpass {
            None => format!("{rate}, unfiltered"),
            Some(l) => format!(
                "{rate}, Butterworth low-pass order {} at {:e} Hz ({}, bilinear transform)",
                l.order,
                l.cutoff_hz,
                match l.phase {
                    Phase::Causal => "causal, one pass",
                    Phase::ZeroPhase => "zero-phase, forward-backward",
                }
            ),
        }
    }

    /// Checks the chain's numbers before anything is read (`--sample-rate` > 0; the cut-off
    /// below the sampling's Nyquist frequency when a rate is given).
    pub fn validate(&self) -> AppResult<()> {
        if let Some(r) = self.sample_rate_hz
            && !(r.is_finite() && r > 0.0)
        {
            return Err(AppError::invalid(
                "--sample-rate (Hz)",
                r,
                "a finite rate > 0",
            ));
        }
        if let (Some(l), Some(r)) = (self.lowpass, self.sample_rate_hz) {
            Butterworth::design(l.order, l.cutoff_hz, r, "--lowpass")?;
        }
        if let Some(l) = self.lowpass
            && !(l.cutoff_hz.is_finite() && l.cutoff_hz > 0.0)
        {
            return Err(AppError::invalid(
                "--lowpass (Hz)",
                l.cutoff_hz,
                "a finite cut-off > 0",
            ));
        }
        Ok(())
    }

    /// The trace `x(t)` as acquired. Without a sample rate the filter runs at the record's own
    /// rate, which must then be uniform (`what` names the record in the error).
    pub fn apply(&self, t: &[f64], x: &[f64], what: &str) -> AppResult<(Vec<f64>, Vec<f64>)> {
        let (ts, xs) = match self.sample_rate_hz {
            Some(r) => resample(t, x, r),
            None => (t.to_vec(), x.to_vec()),
        };
        let Some(l) = self.lowpass else {
            return Ok((ts, xs));
        };
        let rate = match self.sample_rate_hz {
            Some(r) => r,
            None => uniform_rate(&ts).ok_or_else(|| {
                AppError::invalid(
                    format!("{what} times"),
                    "not uniformly spaced",
                    "uniform samples for a low-pass at the record's own rate, or --sample-rate",
                )
            })?,
        };
        let bw = Butterworth::design(l.order, l.cutoff_hz, rate, "--lowpass")?;
        let ys = match l.phase {
            Phase::Causal => bw.filter(&xs),
            Phase::ZeroPhase => bw.filtfilt(&xs),
        };
        Ok((ts, ys))
    }
}

/// The rate of uniformly spaced times (every spacing within 1e-6 of the mean), else `None`.
pub fn uniform_rate(t: &[f64]) -> Option<f64> {
    if t.len() < 2 {
        return None;
    }
    let mean = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let ok = mean > 0.0
        && t.windows(2)
            .all(|w| ((w[1] - w[0]) - mean).abs() <= 1e-6 * mean);
    ok.then(|| 1.0 / mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The steady-state amplitude of a sine of `f` Hz after the filter, measured by projecting
    /// the second half of the output on sin and cos (integer number of periods).
    fn measured(y: &[f64], f: f64, fs: f64, start: usize) -> (f64, f64) {
        let (mut s, mut c) = (0.0, 0.0);
        let n = y.len() - start;
        for (i, v) in y[start..].iter().enumerate() {
            let w = 2.0 * PI * f * (start + i) as f64 / fs;
            s += v * w.sin();
            c += v * w.cos();
        }
        let (s, c) = (2.0 * s / n as f64, 2.0 * c / n as f64);
        (s.hypot(c), c.atan2(s))
    }

    #[test]
    fn gain_matches_the_design_at_several_frequencies() {
        let fs = 1.0e6;
        for order in [1usize, 2, 4, 5] {
            let bw = Butterworth::design(order, 50e3, fs, "--lowpass").unwrap();
            for f in [5e3, 25e3, 50e3, 100e3, 200e3] {
                // 400 periods; the transient has died out after the first half.
                let n = (400.0 * fs / f).round() as usize;
                let x: Vec<f64> = (0..n)
                    .map(|i| (2.0 * PI * f * i as f64 / fs).sin())
                    .collect();
                let (g, _) = measured(&bw.filter(&x), f, fs, n / 2);
                let want = bw.design_gain(f);
                assert!(
                    (g - want).abs() < 2e-3 * want.max(1e-2),
                    "order {order} at {f} Hz: gain {g}, design {want}"
                );
                // The causal pass's phase, against the analogue prototype's at the warped
                // frequency (what the bilinear transform maps it to).
                let (_, ph) = measured(&bw.filter(&x), f, fs, n / 2);
                let dphi = (ph - bw.design_phase(f) + PI).rem_euclid(2.0 * PI) - PI;
                assert!(
                    dphi.abs() < 2e-3,
                    "order {order} at {f} Hz: phase {ph}, design {}",
                    bw.design_phase(f)
                );
                // Zero phase: the gain squared and no phase, away from both ends.
                let y = bw.filtfilt(&x);
                let (gm, phm) = measured(&y[..3 * n / 4], f, fs, n / 4);
                assert!(
                    (gm - want * want).abs() < 3e-3,
                    "filtfilt {order} {f}: {gm} vs {}",
                    want * want
                );
                if want * want > 0.05 {
                    assert!(phm.abs() < 1e-3, "filtfilt phase {phm} at {f}");
                }
            }
        }
    }

    #[test]
    fn cutoff_is_minus_three_db() {
        let bw = Butterworth::design(3, 20e3, 500e3, "f").unwrap();
        assert!((bw.design_gain(20e3) - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn refuses_cutoff_at_nyquist_and_bad_rates() {
        assert!(Butterworth::design(2, 500e3, 1e6, "--lowpass").is_err());
        assert!(Butterworth::design(2, 600e3, 1e6, "--lowpass").is_err());
        assert!(Butterworth::design(2, 1e3, 0.0, "--lowpass").is_err());
        assert!(Butterworth::design(2, 1e3, -1.0, "--lowpass").is_err());
        assert!(Butterworth::design(0, 1e3, 1e6, "--lowpass").is_err());
        assert!(Butterworth::design(9, 1e3, 1e6, "--lowpass").is_err());
        let e = Butterworth::design(2, 5e5, 1e6, "--lowpass")
            .unwrap_err()
            .to_string();
        assert!(e.contains("--lowpass") && e.contains("Nyquist"), "{e}");
    }

    #[test]
    fn resample_reads_a_line_exactly() {
        let t: Vec<f64> = (0..1001).map(|i| i as f64 * 1e-8).collect();
        let x: Vec<f64> = t.iter().map(|s| 3.0 + 2e6 * s).collect();
        let (ts, xs) = resample(&t, &x, 1e6);
        assert_eq!(ts.len(), 11);
        for (s, v) in ts.iter().zip(&xs) {
            assert!((v - (3.0 + 2e6 * s)).abs() < 1e-9);
        }
    }

    #[test]
    fn a_sine_through_the_whole_chain_has_the_designed_amplitude_and_phase() {
        // A record at a 10 ns step (a simulation's), 20 kHz, sampled at 1 MHz, low-passed at
        // 50 kHz, order 4.
        let f = 20e3;
        let t: Vec<f64> = (0..400_000).map(|i| i as f64 * 1e-8).collect();
        let x: Vec<f64> = t.iter().map(|s| 2.5 * (2.0 * PI * f * s).sin()).collect();
        for phase in [Phase::Causal, Phase::ZeroPhase] {
            let chain = Acquisition {
                sample_rate_hz: Some(1e6),
                lowpass: Some(LowPass {
                    cutoff_hz: 50e3,
                    order: 4,
                    phase,
                }),
            };
            chain.validate().unwrap();
            let (ts, ys) = chain.apply(&t, &x, "test").unwrap();
            assert_eq!(ts.len(), 4000);
            assert!((ts[1] - ts[0] - 1e-6).abs() < 1e-15);
            let bw = Butterworth::design(4, 50e3, 1e6, "f").unwrap();
            let (want_g, want_ph) = match phase {
                Phase::Causal => (bw.design_gain(f), bw.design_phase(f)),
                Phase::ZeroPhase => (bw.design_gain(f).powi(2), 0.0),
            };
            // Whole periods (50 samples each) between samples 1000 and 3000.
            let (g, ph) = measured(&ys[..3000], f, 1e6, 1000);
            assert!(
                (g / 2.5 - want_g).abs() < 2e-3,
                "{phase:?}: gain {} vs {want_g}",
                g / 2.5
            );
            let d = (ph - want_ph + PI).rem_euclid(2.0 * PI) - PI;
            assert!(d.abs() < 2e-3, "{phase:?}: phase {ph} vs {want_ph}");
        }
    }

    #[test]
    fn a_lowpass_without_a_rate_needs_uniform_times() {
        let chain = Acquisition {
            sample_rate_hz: None,
            lowpass: Some(LowPass {
                cutoff_hz: 1e3,
                order: 2,
                phase: Phase::Causal,
            }),
        };
        let t = [0.0, 1e-6, 3e-6, 4e-6];
        let e = chain.apply(&t, &[0.0; 4], "RUN").unwrap_err().to_string();
        assert!(e.contains("RUN times") && e.contains("uniform"), "{e}");
        let bad = Acquisition {
            sample_rate_hz: Some(0.0),
            lowpass: None,
        };
        assert!(
            bad.validate()
                .unwrap_err()
                .to_string()
                .contains("--sample-rate")
        );
    }
}

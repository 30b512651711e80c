//! One row of the scaling study (time per step and memory at one size and thread count) and the
//! rates derived from it.

/// One measurement: one size at one thread count.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingRow {
    /// Spheres per side.
    pub size: usize,
    /// Particles, `N² + (N − 1)²`.
    pub particles: usize,
    /// Contacts.
    pub contacts: usize,
    /// rayon threads.
    pub threads: usize,
    /// Timed steps (all blocks).
    pub steps: u64,
    /// Median block's wall time per step, ns.
    pub ns_per_step: f64,
    /// Fraction of the contacts closed at the end of the last timed block.
    pub closed_fraction: f64,
    /// Resident memory per particle, bytes (`None` where `/proc/self/status` cannot be read).
    pub bytes_per_particle: Option<f64>,
}

impl ScalingRow {
    /// Wall time per particle-step, ns.
    pub fn ns_per_particle_step(&self) -> f64 {
        self.ns_per_step / self.particles as f64
    }
    /// Wall time per contact-step, ns.
    pub fn ns_per_contact_step(&self) -> f64 {
        self.ns_per_step / self.contacts as f64
    }
}

/// Thread counts at which [`AmdahlFit`] states the expected speed-up.
pub const PREDICT_AT: [usize; 3] = [8, 16, 64];

/// Amdahl's law fitted to one size's timings: a fraction `s` of the one-thread time that does
/// not shrink with threads, so that `T(n) = T(1) (s + (1 − s)/n)` and the speed-up is
/// `1 / (s + (1 − s)/n)`. `s` is the least-squares fit of the measured `T(n)/T(1)` over every
/// thread count above one, clamped to `[0, 1]`. It lumps together whatever does not scale on
/// the measuring machine (serial code, synchronisation, shared caches and memory bandwidth),
/// so the prediction holds for machines whose cores share memory as this one's do.
#[derive(Debug, Clone, PartialEq)]
pub struct AmdahlFit {
    /// Spheres per side.
    pub size: usize,
    /// Particles.
    pub particles: usize,
    /// The thread counts measured (above one).
    pub threads: Vec<usize>,
    /// The measured speed-ups `T(1)/T(n)` at those counts.
    pub speedups: Vec<f64>,
    /// The fitted serial fraction `s`.
    pub serial_fraction: f64,
}

impl AmdahlFit {
    /// The fits of every size of `rows` measured on one thread and on at least one more, from
    /// the thread counts up to `cores` (the machine's: on more threads than cores the time
    /// measures the oversubscription, not the code).
    pub fn fit_all(rows: &[ScalingRow], cores: usize) -> Vec<AmdahlFit> {
        let mut sizes: Vec<usize> = Vec::new();
        for r in rows {
            if !sizes.contains(&r.size) {
                sizes.push(r.size);
            }
        }
        sizes
            .into_iter()
            .filter_map(|n| Self::fit(rows.iter().filter(|r| r.size == n && r.threads <= cores)))
            .collect()
    }

    /// The fit of one size's rows.
    pub fn fit<'r>(rows: impl Iterator<Item = &'r ScalingRow> + Clone) -> Option<AmdahlFit> {
        let one = rows.clone().find(|r| r.threads == 1)?;
        let (threads, speedups): (Vec<usize>, Vec<f64>) = rows
            .filter(|r| r.threads > 1 && r.ns_per_step > 0.0)
            .map(|r| (r.threads, one.ns_per_step / r.ns_per_step))
            .unzip();
        if threads.is_empty() {
            return None;
        }
        // r_n − 1/n = s (1 − 1/n), with r_n = T(n)/T(1): least squares for s.
        let (mut num, mut den) = (0.0, 0.0);
        for (&n, &sp) in threads.iter().zip(&speedups) {
            let inv = 1.0 / n as f64;
            num += (1.0 / sp - inv) * (1.0 - inv);
            den += (1.0 - inv) * (1.0 - inv);
        }
        Some(AmdahlFit {
            size: one.size,
            particles: one.particles,
            threads,
            speedups,
            serial_fraction: (num / den).clamp(0.0, 1.0),
        })
    }

    /// The speed-up the fit expects on `n` threads.
    pub fn predicted(&self, n: usize) -> f64 {
        amdahl_speedup(self.serial_fraction, n)
    }
}

/// Amdahl's speed-up on `n` threads with serial fraction `s`.
pub fn amdahl_speedup(s: f64, n: usize) -> f64 {
    1.0 / (s + (1.0 - s) / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(threads: usize, ns_per_step: f64) -> ScalingRow {
        ScalingRow {
            size: 70,
            particles: 9661,
            contacts: 28566,
            threads,
            steps: 100,
            ns_per_step,
            closed_fraction: 0.5,
            bytes_per_particle: None,
        }
    }

    /// Times made by Amdahl's law with a known serial fraction give it back, and the prediction
    /// is the law's value; perfect scaling gives 0, no scaling 1.
    #[test]
    fn fit_recovers_the_serial_fraction_of_amdahl_timings() {
        for s in [0.0, 0.04, 0.3, 1.0] {
            let t1 = 1000.0;
            let rows: Vec<ScalingRow> = [1, 2, 3, 4, 8]
                .iter()
                .map(|&n| row(n, t1 * (s + (1.0 - s) / n as f64)))
                .collect();
            let fit = AmdahlFit::fit(rows.iter()).unwrap();
            assert!((fit.serial_fraction - s).abs() < 1e-12, "{s}: {fit:?}");
            assert!((fit.predicted(64) - 1.0 / (s + (1.0 - s) / 64.0)).abs() < 1e-9);
            assert!((fit.speedups[0] - 1.0 / (s + (1.0 - s) / 2.0)).abs() < 1e-12);
        }
        // Measured on two threads only: s = 2 T2/T1 − 1 exactly.
        let two = [row(1, 1000.0), row(2, 580.0)];
        let fit = AmdahlFit::fit(two.iter()).unwrap();
        assert!((fit.serial_fraction - 0.16).abs() < 1e-12);
        // Slower on more threads than on one: clamped to 1 (no speed-up expected).
        let worse = [row(1, 1000.0), row(2, 1200.0)];
        assert_eq!(AmdahlFit::fit(worse.iter()).unwrap().serial_fraction, 1.0);
        // Without a one-thread row there is nothing to fit.
        assert!(AmdahlFit::fit([row(2, 1.0)].iter()).is_none());
    }
}

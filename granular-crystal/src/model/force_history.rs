//! A measured force history instead of a striker (`[excitation] kind = "force-history"`).
//!
//! **The record** is a CSV of two columns, time and force, units in the header:
//! `t [us],F [N]` (time in `s`, `ms` or `us`, force in `N` or `kN`), one row per sample, times
//! strictly increasing, at least two rows, every value finite. `#` lines are comments.
//!
//! **The force** `F(t)` is the record linearly interpolated between its samples and zero outside
//! it (before the first and after the last time). It is the total force along the propagation
//! axis `x` (what a load cell in line with a striker reads: the rate of the striker's momentum
//! change), applied to the two spheres a striker would hit, `X1Y(ny/2)` and `X1Y(ny/2+1)`:
//! each gets the force along its striker-contact normal `n` (from where the paper's striker's
//! centre would be, `(−√3R, 0)`, to the sphere's), of magnitude `F / (2 n·x)`, so that each one's
//! `x` component is `F/2` and the `y` components cancel. The crystal's momentum thus gains
//! `(∫F dt, 0)`. There is no striker body.
//!
//! **Scales**: the step rule, the small-strain bound and the silence floor take an *equivalent
//! striker speed* `V_eq`: the speed at which the paper's striker's first contact (two spheres at
//! `cos θ = √3/2`, as in `tests/as_built.rs`) has the record's peak force along `x`,
//! `2 cos θ · k δ_max^{3/2} = F_peak` with `δ_max = (5 μ (V cos θ)² / (4k))^{2/5}`, `μ` the
//! reduced mass of a crystal sphere and the striker's mass seen along one normal, `M/(2 cos²θ)`.
//! The step rule and the silence floor are then exactly those of the paper's striker at `V_eq`.
//!
//! **Energy**: the record's work on the crystal is not accounted, so the energy check does not
//! apply; `summary.json` says so (`energy_error: null`, `energy_check`) rather than report 0.
use crate::model::error::{AppError, AppResult, num};
use dem_core::{ForceTerm, Vec2};
use serde_json::{Value, json};
use std::path::Path;

/// A force record as read (times in s, forces in N).
#[derive(Debug, Clone, PartialEq)]
pub struct ForceRecord {
    /// The file, as given (relative to the scene file) and as resolved.
    pub file: String,
    /// Sample times, s (strictly increasing).
    pub times: Vec<f64>,
    /// Forces, N.
    pub forces: Vec<f64>,
    /// FNV-1a 64-bit hash of the file's bytes.
    pub fnv1a64: u64,
}

/// FNV-1a, 64 bit: a simple, stated hash of the record's bytes (not a cryptographic one).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn unit(field: &str, head: &str, quantity: &str, units: &[(&str, f64)]) -> AppResult<f64> {
    let allowed = || {
        let names: Vec<String> = units
            .iter()
            .map(|(u, _)| format!("{quantity} [{u}]"))
            .collect();
        names.join(", ")
    };
    let h = head.trim();
    let inner = h
        .strip_prefix(quantity)
        .map(str::trim)
        .and_then(|r| r.strip_prefix('['))
        .and_then(|r| r.strip_suffix(']'))
        .map(str::trim);
    let Some(u) = inner else {
        return Err(AppError::invalid(field, h, allowed()));
    };
    units
        .iter()
        .find(|(n, _)| *n == u || (*n == "us" && u == "µs"))
        .map(|(_, f)| *f)
        .ok_or_else(|| AppError::invalid(field, h, allowed()))
}

impl ForceRecord {
    /// Reads and checks the record at `path`; errors name the file, the row and the column.
    pub fn read(path: &Path) -> AppResult<Self> {
        let bytes = std::fs::read(path).map_err(|e| {
            AppError::invalid(
                "excitation.file",
                path.display(),
                format!("a readable CSV of time and force ({e})"),
            )
        })?;
        let text = String::from_utf8(bytes.clone()).map_err(|_| {
            AppError::invalid("excitation.file", path.display(), "a UTF-8 text CSV")
        })?;
        let mut r = Self::parse(&text, &path.display().to_string())?;
        r.fnv1a64 = fnv1a64(&bytes);
        Ok(r)
    }

    /// Parses record text (`origin` names it in messages).
    pub fn parse(text: &str, origin: &str) -> AppResult<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let field = |what: &str| format!("{origin}: {what}");
        let (_, header) = lines
            .next()
            .ok_or_else(|| AppError::invalid(field("header"), "(empty file)", "t [us],F [N]"))?;
        let cols: Vec<&str> = header.split(',').collect();
        if cols.len() != 2 {
            return Err(AppError::invalid(
                field("header"),
                header.trim(),
                "two columns, time then force, e.g. t [us],F [N]",
            ));
        }
        let ts = unit(
            &field("time column"),
            cols[0],
            "t",
            &[("s", 1.0), ("ms", 1e-3), ("us", 1e-6)],
        )?;
        let fs = unit(
            &field("force column"),
            cols[1],
            "F",
            &[("N", 1.0), ("kN", 1e3)],
        )?;
        let (mut times, mut forces) = (Vec::new(), Vec::new());
        for (i, line) in lines {
            let row = i + 1;
            let v: Vec<&str> = line.split(',').map(str::trim).collect();
            if v.len() != 2 {
                return Err(AppError::invalid(
                    field(&format!("line {row}")),
                    line.trim(),
                    "two values, time and force",
                ));
            }
            let value = |k: usize, name: &str, scale: f64| -> AppResult<f64> {
                match v[k].parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x * scale),
                    _ => Err(AppError::invalid(
                        field(&format!("line {row}, {name}")),
                        v[k],
                        "a finite number",
                    )),
                }
            };
            let (t, f) = (value(0, "time", ts)?, value(1, "force", fs)?);
            if let Some(&prev) = times.last()
                && t <= prev
            {
                return Err(AppError::invalid(
                    field(&format!("line {row}, time")),
                    v[0],
                    format!(
                        "a time after the previous row's {} s (strictly increasing)",
                        num(prev)
                    ),
                ));
            }
            times.push(t);
            forces.push(f);
        }
        if times.len() < 2 {
            return Err(AppError::invalid(
                field("rows"),
                times.len(),
                "at least two rows of time and force",
            ));
        }
        if forces.iter().all(|&f| f == 0.0) {
            return Err(AppError::invalid(
                field("force"),
                "0 in every row",
                "a record with a nonzero force",
            ));
        }
        Ok(ForceRecord {
            file: origin.to_string(),
            times,
            forces,
            fnv1a64: fnv1a64(text.as_bytes()),
        })
    }

    /// The force at `t`, N: linear between samples, zero outside the record.
    pub fn at(&self, t: f64) -> f64 {
        let (ts, fs) = (&self.times, &self.forces);
        if !(t >= ts[0] && t <= ts[ts.len() - 1]) {
            return 0.0;
        }
        // First sample strictly after t (t at the last sample: the last interval).
        let j = ts.partition_point(|&x| x <= t).min(ts.len() - 1);
        let i = j - 1;
        let w = (t - ts[i]) / (ts[j] - ts[i]);
        fs[i] + w * (fs[j] - fs[i])
    }

    /// Largest |F|, N.
    pub fn peak(&self) -> f64 {
        self.forces.iter().fold(0.0, |m, f| m.max(f.abs()))
    }

    /// Last time minus first, s.
    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1] - self.times[0]
    }

    /// The trapezoid integral of the samples, N·s (the interpolated force's exact integral).
    pub fn impulse(&self) -> f64 {
        (self.times.windows(2).zip(self.forces.windows(2)))
            .map(|(t, f)| 0.5 * (t[1] - t[0]) * (f[0] + f[1]))
            .sum()
    }

    /// The equivalent striker speed of the module docs, m/s, for the paper's striker contact
    /// of Hertz constant `k` and reduced mass `mu`.
    pub fn equivalent_speed(&self, k: f64, mu: f64) -> f64 {
        let cos = 3f64.sqrt() / 2.0;
        let fc = self.peak() / (2.0 * cos);
        let d = (fc / k).powf(2.0 / 3.0);
        // δ = (5 μ u² / (4k))^{2/5}  ⇔  u = √(4k δ^{5/2} / (5μ)), u = V cos θ.
        (4.0 * k * d.powf(2.5) / (5.0 * mu)).sqrt() / cos
    }

    /// `summary.json`'s `excitation` for this record.
    pub fn json(&self, equivalent_speed: f64) -> Value {
        json!({
            "kind": "force-history",
            "file": self.file,
            "hash": {"fnv1a64": format!("{:016x}", self.fnv1a64), "of": "the file's bytes (FNV-1a, 64 bit)"},
            "rows": self.times.len(),
            "start_s": self.times[0],
            "peak_force_n": self.peak(),
            "duration_s": self.duration(),
            "impulse_n_s": self.impulse(),
            "impulse_rule": "trapezoid over the samples (the exact integral of the interpolated force)",
            "interpolation": "linear between samples, zero outside the record",
            "applied": "F is the total force along x; each of X1Y(ny/2), X1Y(ny/2+1) gets F/(2 cos 30 deg) along its striker-contact normal (x component F/2)",
            "equivalent_speed_m_s": equivalent_speed,
            "equivalent_speed_rule": "the paper's striker speed whose first contact peaks at the record's peak force along x (2 cos 30 deg k delta_max^1.5); sets the step rule, the small-strain bound and the silence floor",
            "struck": "the two middle spheres of the struck edge, X1Y(ny/2) and X1Y(ny/2+1)",
        })
    }
}

/// The force term: the record's force on its targets, each with its own weight vector
/// (direction × share), at the time the integrator asks for.
#[derive(Debug, Clone)]
pub struct ForceHistoryTerm {
    /// The record.
    pub record: ForceRecord,
    /// `(particle, weight)`: the particle gets `F(t) · weight`.
    pub targets: Vec<(usize, Vec2)>,
}

impl ForceTerm for ForceHistoryTerm {
    fn name(&self) -> &str {
        "force history"
    }
    fn accumulate(&self, t: f64, _pos: &[Vec2], _vel: &[Vec2], out: &mut [Vec2]) {
        let f = self.record.at(t);
        if f != 0.0 {
            for &(i, w) in &self.targets {
                out[i] += w * f;
            }
        }
    }
    /// Time-dependent: no potential; its work is not accounted, so the energy check is off.
    fn potential_energy(&self, _pos: &[Vec2]) -> f64 {
        0.0
    }
    fn external(&self) -> bool {
        true
    }
    fn conservative(&self) -> bool {
        false
    }
    fn clone_box(&self) -> Box<dyn ForceTerm> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_is_zero_outside() {
        let r = ForceRecord::parse("t [ms],F [kN]\n0,0\n1,2\n3,0\n", "x").unwrap();
        assert_eq!(r.times, vec![0.0, 1e-3, 3e-3]);
        assert_eq!(r.at(-1e-9), 0.0);
        assert_eq!(r.at(3.0001e-3), 0.0);
        assert!((r.at(0.5e-3) - 1000.0).abs() < 1e-9);
        assert!((r.at(2e-3) - 1000.0).abs() < 1e-9);
        assert!((r.impulse() - 3.0).abs() < 1e-12);
        assert_eq!(r.peak(), 2000.0);
    }
}

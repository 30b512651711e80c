//! Reading traces for `compare`: a run's own CSV (`sensors.csv`, `traces_config1.csv`) and the
//! measured-trace format of docs/experiments.md:
//!
//! ```text
//! # comment lines start with '#'
//! impact,t [us],X8Y10 ax [m/s^2],X8Y10 force [N],X12Y10 ax [g]
//! 1,0.0,0.0,0.0,0.0
//! ```
//!
//! A time column `t [UNIT]`, then one column per sensor and quantity, `SENSOR QUANTITY [UNIT]`
//! (`ax`, `ay`, `abs`, `force`); an optional `impact` column first holds several impacts of one
//! packing (long format: each impact's rows together, its times strictly increasing). Units:
//! time `s`, `ms`, `us` (or `µs`); acceleration `m/s^2` (or `m/s2`), `g` (9.80665 m/s²);
//! force `N`, `kN`, `mN`. Values are converted to SI on reading.
use crate::analysis::compare::{Quantity, Trace, TraceSet};
use crate::model::error::{AppError, AppResult};

/// Standard gravity, m/s², for traces in `g`.
pub const G0: f64 = 9.80665;

/// The columns of one impact: times (s) and `(sensor, quantity, values in SI)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// `FILE`, or `FILE#impact`.
    pub label: String,
    /// Times, s.
    pub t: Vec<f64>,
    /// Columns.
    pub columns: Vec<(String, Quantity, Vec<f64>)>,
}

impl Record {
    /// Sensors with a column, in column order.
    pub fn sensors(&self) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        for (s, _, _) in &self.columns {
            if !v.contains(s) {
                v.push(s.clone());
            }
        }
        v
    }

    fn column(&self, s: &str, q: Quantity) -> Option<&Vec<f64>> {
        self.columns
            .iter()
            .find(|c| c.0 == s && c.1 == q)
            .map(|c| &c.2)
    }

    /// The set of `q` traces (`abs` from `ax` and `ay` where no `abs` column is given); a sensor
    /// without it is refused, naming the column.
    pub fn set(&self, q: Quantity) -> AppResult<TraceSet> {
        let mut traces = Vec::new();
        for s in self.sensors() {
            let y = match (self.column(&s, q), q) {
                (Some(y), _) => y.clone(),
                (None, Quantity::Abs) => {
                    match (self.column(&s, Quantity::Ax), self.column(&s, Quantity::Ay)) {
                        (Some(x), Some(y)) => x.iter().zip(y).map(|(a, b)| a.hypot(*b)).collect(),
                        _ => return Err(missing(&self.label, &s, q, " (or both ax and ay)")),
                    }
                }
                _ => return Err(missing(&self.label, &s, q, "")),
            };
            traces.push(Trace {
                sensor: s,
                t: self.t.clone(),
                y,
            });
        }
        Ok(TraceSet {
            label: self.label.clone(),
            quantity: q,
            traces,
        })
    }
}

fn missing(label: &str, s: &str, q: Quantity, or: &str) -> AppError {
    AppError::invalid(
        format!("{label} columns"),
        format!("no '{s} {} [..]'", q.name()),
        format!(
            "a column '{s} {} [{}]'{or} for every sensor of the file, since --quantity is {}",
            q.name(),
            q.unit(),
            q.name()
        ),
    )
}

fn time_scale(u: &str) -> Option<f64> {
    match u {
        "s" => Some(1.0),
        "ms" => Some(1e-3),
        "us" | "µs" => Some(1e-6),
        _ => None,
    }
}

fn unit_scale(q: Quantity, u: &str) -> Option<f64> {
    match (q, u) {
        (Quantity::Force, "N") => Some(1.0),
        (Quantity::Force, "kN") => Some(1e3),
        (Quantity::Force, "mN") => Some(1e-3),
        (Quantity::Force, _) => None,
        (_, "m/s^2" | "m/s2") => Some(1.0),
        (_, "g") => Some(G0),
        _ => None,
    }
}

/// `NAME [UNIT]` → (`NAME`, `UNIT`).
fn split_unit(cell: &str) -> Option<(&str, &str)> {
    let cell = cell.trim();
    let open = cell.rfind('[')?;
    let unit = cell[open + 1..].strip_suffix(']')?;
    Some((cell[..open].trim(), unit.trim()))
}

enum Col {
    Impact,
    Time(f64),
    Value(String, Quantity, f64),
}

fn header_column(label: &str, cell: &str, i: usize) -> AppResult<Col> {
    let bad = |allowed: String| {
        AppError::invalid(
            format!("{label} column {}", i + 1),
            format!("'{cell}'"),
            allowed,
        )
    };
    if i == 0 && cell.trim() == "impact" {
        return Ok(Col::Impact);
    }
    let (name, unit) = split_unit(cell).ok_or_else(|| {
        bad("'t [UNIT]' or 'SENSOR QUANTITY [UNIT]' (units in brackets), or 'impact' first".into())
    })?;
    if name == "t" {
        return time_scale(unit).map(Col::Time).ok_or_else(|| {
            AppError::invalid(
                format!("{label} column '{cell}' unit"),
                format!("'{unit}'"),
                "s, ms, us or µs",
            )
        });
    }
    let mut parts = name.split_whitespace();
    let (Some(sensor), Some(qn), None) = (parts.next(), parts.next(), parts.next()) else {
        return Err(bad(
            "'SENSOR QUANTITY [UNIT]', e.g. 'X8Y10 ax [m/s^2]'".into()
        ));
    };
    let q = Quantity::parse(qn).ok_or_else(|| {
        AppError::invalid(
            format!("{label} column '{cell}' quantity"),
            format!("'{qn}'"),
            "ax, ay, abs or force",
        )
    })?;
    let scale = unit_scale(q, unit).ok_or_else(|| {
        AppError::invalid(
            format!("{label} column '{cell}' unit"),
            format!("'{unit}'"),
            if q == Quantity::Force {
                "N, kN or mN"
            } else {
                "m/s^2, m/s2 or g"
            },
        )
    })?;
    Ok(Col::Value(sensor.to_string(), q, scale))
}

/// Parses a measured-trace file (the format of the module doc); `label` names it in errors.
/// One [`Record`] per impact, in the order they appear.
pub fn parse_experiment(label: &str, text: &str) -> AppResult<Vec<Record>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, head) = lines.next().ok_or_else(|| {
        AppError::invalid(
            label.to_string(),
            "an empty file",
            "a header line, then rows of numbers",
        )
    })?;
    let cols: Vec<Col> = head
        .split(',')
        .enumerate()
        .map(|(i, c)| header_column(label, c, i))
        .collect::<AppResult<_>>()?;
    let has_impact = matches!(cols.first(), Some(Col::Impact));
    let t_col = cols
        .iter()
        .position(|c| matches!(c, Col::Time(_)))
        .ok_or_else(|| {
            AppError::invalid(
                format!("{label} header"),
                format!("'{head}'"),
                "a time column 't [s]' (or ms, us) (missing column)",
            )
        })?;
    let mut seen: Vec<(String, Quantity)> = Vec::new();
    for c in &cols {
        if let Col::Value(s, q, _) = c {
            if seen.contains(&(s.clone(), *q)) {
                return Err(AppError::invalid(
                    format!("{label} header"),
                    format!("'{s} {}' twice", q.name()),
                    "one column per sensor and quantity",
                ));
            }
            seen.push((s.clone(), *q));
        }
    }
    if seen.is_empty() {
        return Err(AppError::invalid(
            format!("{label} header"),
            format!("'{head}'"),
            "at least one column 'SENSOR QUANTITY [UNIT]' (missing column)",
        ));
    }
    let mut records: Vec<Record> = Vec::new();
    let mut keys: Vec<String> = Vec::new();
    for (ln, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != cols.len() {
            return Err(AppError::invalid(
                format!("{label} line {}", ln + 1),
                format!("{} cells", cells.len()),
                format!(
                    "as many cells as the header's {} (unequal lengths)",
                    cols.len()
                ),
            ));
        }
        let key = if has_impact {
            cells[0].to_string()
        } else {
            String::new()
        };
        let new = keys.last() != Some(&key);
        if new {
            if keys.contains(&key) {
                return Err(AppError::invalid(
                    format!("{label} line {} impact", ln + 1),
                    format!("'{key}'"),
                    "each impact's rows together (long format)",
                ));
            }
            keys.push(key.clone());
            records.push(Record {
                label: if has_impact {
                    format!("{label}#{key}")
                } else {
                    label.to_string()
                },
                t: Vec::new(),
                columns: seen
                    .iter()
                    .map(|(s, q)| (s.clone(), *q, Vec::new()))
                    .collect(),
            });
        }
        let rec = records.last_mut().expect("pushed");
        let mut k = 0;
        for (i, (c, cell)) in cols.iter().zip(&cells).enumerate() {
            let scale = match c {
                Col::Impact => continue,
                Col::Time(s) | Col::Value(_, _, s) => *s,
            };
            let v: f64 = cell
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    AppError::invalid(
                        format!("{label} line {} column {}", ln + 1, i + 1),
                        format!("'{cell}'"),
                        "a finite number",
                    )
                })?;
            let v = v * scale;
            if i == t_col {
                if let Some(&last) = rec.t.last()
                    && v <= last
                {
                    return Err(AppError::invalid(
                        format!("{label} line {} t", ln + 1),
                        format!("{v:e} s after {last:e} s"),
                        "times strictly increasing within an impact",
                    ));
                }
                rec.t.push(v);
            } else {
                rec.columns[k].2.push(v);
                k += 1;
            }
        }
    }
    if let Some(r) = records.iter().find(|r| r.t.len() < 3) {
        return Err(AppError::invalid(
            format!("{} rows", r.label),
            r.t.len(),
            "at least 3 rows of samples",
        ));
    }
    if records.is_empty() {
        return Err(AppError::invalid(
            label.to_string(),
            "no rows",
            "rows of samples under the header",
        ));
    }
    Ok(records)
}

/// Parses a run's own trace file (`t_s,<name>_ax,<name>_ay[,<name>_force]`, SI units).
pub fn parse_run_csv(label: &str, text: &str) -> AppResult<Record> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let head: Vec<&str> = lines
        .next()
        .ok_or_else(|| AppError::invalid(label, "an empty file", "a run's sensors.csv"))?
        .split(',')
        .collect();
    if head.first() != Some(&"t_s") {
        return Err(AppError::invalid(
            format!("{label} header"),
            head.join(","),
            "a run's 't_s,<sensor>_ax,…' header",
        ));
    }
    let mut columns = Vec::new();
    for h in &head[1..] {
        let (s, q) = h
            .rsplit_once('_')
            .and_then(|(s, q)| Quantity::parse(q).map(|q| (s, q)))
            .ok_or_else(|| {
                AppError::invalid(
                    format!("{label} header"),
                    *h,
                    "columns '<sensor>_ax', '_ay' or '_force'",
                )
            })?;
        columns.push((s.to_string(), q, Vec::new()));
    }
    let mut t = Vec::new();
    for (ln, l) in lines.enumerate() {
        let cells: Vec<&str> = l.split(',').collect();
        if cells.len() != head.len() {
            return Err(AppError::invalid(
                format!("{label} line {}", ln + 2),
                format!("{} cells", cells.len()),
                format!("{} (unequal lengths)", head.len()),
            ));
        }
        let num = |c: &str| -> AppResult<f64> {
            c.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    AppError::invalid(format!("{label} line {}", ln + 2), c, "a finite number")
                })
        };
        t.push(num(cells[0])?);
        for (col, c) in columns.iter_mut().zip(&cells[1..]) {
            col.2.push(num(c)?);
        }
    }
    if t.len() < 3 {
        return Err(AppError::invalid(
            format!("{label} rows"),
            t.len(),
            "at least 3 recorded steps",
        ));
    }
    Ok(Record {
        label: label.to_string(),
        t,
        columns,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_units_and_impacts() {
        let text = "# lab\nimpact,t [us],X8Y10 ax [g],X8Y10 force [kN]\n1,0,1,2\n1,1,2,3\n1,2,3,4\n2,0,0,0\n2,1,1,1\n2,2,0,0\n";
        let r = parse_experiment("f.csv", text).unwrap();
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].label, "f.csv#1");
        assert_eq!(r[0].t, vec![0.0, 1e-6, 2e-6]);
        assert_eq!(r[0].columns[0].2, vec![G0, 2.0 * G0, 3.0 * G0]);
        assert_eq!(r[0].columns[1].2, vec![2e3, 3e3, 4e3]);
    }

    #[test]
    fn refuses_bad_files_naming_the_field() {
        let cases = [
            ("X8Y10 ax [m/s^2]\n1\n2\n3\n", "missing column"),
            ("t [s],X8Y10 ax [furlong]\n0,1\n1,1\n2,1\n", "unit"),
            ("t [s],X8Y10 ax [m/s^2]\n0,1\n1\n2,1\n", "unequal lengths"),
            (
                "t [s],X8Y10 ax [m/s^2]\n0,1\n1,1\n1,1\n",
                "strictly increasing",
            ),
            ("t [s],X8Y10 ax [m/s^2]\n0,1\n1,nan\n2,1\n", "finite"),
            ("t [s],X8Y10 jerk [m/s^2]\n0,1\n1,1\n2,1\n", "quantity"),
            (
                "t [s],X8Y10 ax [m/s^2],X8Y10 ax [g]\n0,1,1\n1,1,1\n2,1,1\n",
                "twice",
            ),
        ];
        for (text, want) in cases {
            let e = parse_experiment("f.csv", text).unwrap_err().to_string();
            assert!(e.contains(want) && e.contains("f.csv"), "{text:?}: {e}");
        }
        let ok = parse_experiment("f.csv", "t [s],X8Y10 ax [m/s^2]\n0,1\n1,1\n2,1\n").unwrap();
        let e = ok[0].set(Quantity::Force).unwrap_err().to_string();
        assert!(e.contains("X8Y10 force"), "{e}");
    }
}

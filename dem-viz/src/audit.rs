//! What a figure shows, recorded while it is drawn, and the checks a journal's figure editor
//! would make of it.
//!
//! [`record`] runs a closure and returns, besides its result, one [`Drawn`] per figure written
//! meanwhile: its titles and axis labels as displayed, the pixel boxes of its
//! legends and plot areas, and the pixel positions of its data (line vertices, markers, the
//! ends of error bars). [`faults`] reads such a record against [`Rules`]: a title too long or
//! carrying a long float or an internal key, or too wide and wrapped, an axis label missing or without a unit, a legend
//! box over a data point. Recording costs nothing when no [`record`] is running.
//!
//! ```
//! use dem_viz::{Axes, Series, audit, line_plot};
//! let dir = std::env::temp_dir().join(format!("dem-viz-audit-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let axes = Axes::new("pulse at m0.14142135623730953", "time (µs)", "ratio");
//! let s = Series::new("a", vec![0.0, 1.0, 2.0], vec![0.0, 1.0, 0.0]);
//! let (files, drawn) = audit::record(|| line_plot(&dir.join("f"), &axes, &[s]));
//! files?;
//! let faults = audit::faults(&drawn[0], &audit::Rules::default());
//! assert!(faults.iter().any(|f| f.contains("long number")), "{faults:?}");
//! assert!(faults.iter().any(|f| f.contains("no unit")), "{faults:?}");
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::cell::RefCell;
use std::path::PathBuf;
use std::sync::Mutex;

/// A pixel box `(x0, y0, x1, y1)` in the SVG's pixels (x right, y down), `x0 ≤ x1`, `y0 ≤ y1`.
pub type PxBox = (i32, i32, i32, i32);

/// What one figure showed (SVG pixels; the PNG is the same picture).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Drawn {
    /// The SVG file written.
    pub file: PathBuf,
    /// Width and height of the figure (pixels).
    pub size: (u32, u32),
    /// The figure title and every panel title, as displayed (subscript markers removed).
    pub titles: Vec<String>,
    /// Titles too wide for their place, broken onto two lines where they were not meant to be.
    pub wrapped: Vec<String>,
    /// Every axis label drawn (x and y of every panel, the colour bar's), as displayed.
    pub axis_labels: Vec<String>,
    /// The boxes of the legends.
    pub legends: Vec<PxBox>,
    /// The plot areas (inside the axes) of every panel.
    pub plot_areas: Vec<PxBox>,
    /// Data drawn: line vertices, markers, ends of error bars (not grid lines, reference
    /// lines or annotations).
    pub points: Vec<(i32, i32)>,
    /// The vertices of each series drawn as a line, one list per series (not members, not
    /// marker-only series).
    pub lines: Vec<Vec<(i32, i32)>>,
}

/// The figures finished while a [`record`] runs, from every thread (`None`: not recording).
static DONE: Mutex<Option<Vec<Drawn>>> = Mutex::new(None);
/// Held by the [`record`] running, so that two never share [`DONE`].
static RECORDING: Mutex<()> = Mutex::new(());

thread_local! {
    /// The figure being drawn on this thread (only during its SVG pass, only while recording).
    static CURRENT: RefCell<Option<Drawn>> = const { RefCell::new(None) };
}

fn done() -> std::sync::MutexGuard<'static, Option<Vec<Drawn>>> {
    DONE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `f` and returns its result with a record of every figure written meanwhile, on any
/// thread (a tool may draw on a worker thread), in the order finished. Records run one at a
/// time: a second one on another thread waits for the first.
pub fn record<T>(f: impl FnOnce() -> T) -> (T, Vec<Drawn>) {
    let _one = RECORDING.lock().unwrap_or_else(|e| e.into_inner());
    *done() = Some(Vec::new());
    let out = f();
    let drawn = done().take().unwrap_or_default();
    (out, drawn)
}

/// Starts the record of one figure, if recording.
pub(crate) fn begin(size: (u32, u32)) {
    let on = done().is_some();
    if on {
        CURRENT.with(|c| {
            *c.borrow_mut() = Some(Drawn {
                size,
                ..Drawn::default()
            })
        });
    }
}

/// Ends the record of the figure begun last (it was written to `file`).
pub(crate) fn end(file: PathBuf) {
    if let Some(mut d) = CURRENT.with(|c| c.borrow_mut().take()) {
        d.file = file;
        if let Some(v) = done().as_mut() {
            v.push(d);
        }
    }
}

/// Drops a figure begun but not written.
pub(crate) fn abandon() {
    CURRENT.with(|c| c.borrow_mut().take());
}

fn with(f: impl FnOnce(&mut Drawn)) {
    CURRENT.with(|c| {
        if let Some(d) = c.borrow_mut().as_mut() {
            f(d)
        }
    });
}

/// Notes a title as displayed.
pub(crate) fn title(s: &str) {
    if !s.is_empty() {
        with(|d| d.titles.push(s.to_string()));
    }
}

/// Notes a title that had to be wrapped.
pub(crate) fn wrapped(s: &str) {
    with(|d| d.wrapped.push(s.to_string()));
}

/// Notes an axis label as displayed (an empty one too: that is a fault).
pub(crate) fn axis_label(s: &str) {
    with(|d| d.axis_labels.push(s.to_string()));
}

/// Notes a legend box, in absolute backend pixels.
pub(crate) fn legend(b: PxBox) {
    with(|d| d.legends.push(b));
}

/// Notes a plot area, in absolute backend pixels.
pub(crate) fn plot_area(b: PxBox) {
    with(|d| d.plot_areas.push(b));
}

/// Notes data points, in absolute backend pixels.
pub(crate) fn points(p: impl IntoIterator<Item = (i32, i32)>) {
    with(|d| d.points.extend(p));
}

/// Notes the vertices of one series drawn as a line, in absolute backend pixels.
pub(crate) fn line(p: impl IntoIterator<Item = (i32, i32)>) {
    with(|d| d.lines.push(p.into_iter().collect()));
}

/// Whether a figure is being recorded (to skip collecting points otherwise).
pub(crate) fn active() -> bool {
    CURRENT.with(|c| c.borrow().is_some())
}

/// What [`faults`] holds a figure to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rules {
    /// Longest title or panel title (characters) that stays on one line at a column's width.
    pub max_title_chars: usize,
    /// Most significant digits of a number in a title or label.
    pub max_digits: usize,
    /// Clearance (pixels) kept between a legend box and a data point: a marker's radius.
    pub legend_clearance: i32,
}

impl Default for Rules {
    /// 90 characters, 4 significant digits (3 for a measured value, one more for a time such
    /// as `t = 1135 µs`), 7 pixels (the markers' radius).
    fn default() -> Self {
        Self {
            max_title_chars: 90,
            max_digits: 4,
            legend_clearance: 7,
        }
    }
}

/// The numbers written in `s`, as their digit strings (`0.0357` → `"0.0357"`), each with the
/// character before it (to tell `m0.14` from `m 0.14`).
fn numbers(s: &str) -> Vec<(Option<char>, String)> {
    let chars: Vec<char> = s.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        if chars[i].is_ascii_digit() {
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_digit()
                    || (chars[i] == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit)))
            {
                i += 1;
            }
            let before = start.checked_sub(1).map(|j| chars[j]);
            out.push((before, chars[start..i].iter().collect()));
        } else {
            i += 1;
        }
    }
    out
}

/// Significant digits of a digit string (`0.0357` → 3, `1135` → 4, `2000` → 1).
fn significant(n: &str) -> usize {
    let digits: String = n.chars().filter(char::is_ascii_digit).collect();
    let t = digits.trim_start_matches('0');
    if n.contains('.') {
        t.len()
    } else {
        t.trim_end_matches('0').len().max(1)
    }
}

/// The faults of a text shown in a figure (`what` names it in the messages).
fn text_faults(what: &str, s: &str, rules: &Rules, out: &mut Vec<String>) {
    for (before, n) in numbers(s) {
        if significant(&n) > rules.max_digits {
            out.push(format!(
                "{what} '{s}': long number {n} (at most {} significant digits)",
                rules.max_digits
            ));
        }
        // An identifier glued to a decimal (`m0.141`, `k0.0357`) is a key, not a phrase.
        if n.contains('.') && before.is_some_and(char::is_alphabetic) {
            out.push(format!("{what} '{s}': internal key ({n} glued to a name)"));
        }
    }
}

/// Words that make a quantity dimensionless by what it is: a count, an index on the lattice,
/// a relative or normalised value.
const DIMENSIONLESS: [&str; 13] = [
    "relative",
    "error",
    "number",
    "count",
    "evaluations",
    "index",
    "fraction",
    "threads",
    "particles",
    "members",
    "column",
    "row",
    "speed-up",
];

/// Counts: a one-word label of these says what it counts (`threads`, `particles`).
const COUNTS: [&str; 5] = ["threads", "particles", "members", "evaluations", "count"];

/// Whether an axis label states its unit: a parenthesised unit at its end (`time (µs)`), a
/// quotient of like quantities (`peak |a| / peak at X8Y10`, `m_c/m_s`), or a quantity
/// dimensionless by what it is ([`DIMENSIONLESS`]: `force evaluations`, `relative energy
/// error`), named: a lone `error` or `fraction` (of what?) is not, a lone count ([`COUNTS`])
/// is. A bare `ratio` (of what?) is none of these.
fn has_unit(label: &str) -> bool {
    let t = label.trim();
    let parenthesised = t.ends_with(')')
        && t.rfind('(').is_some_and(|i| {
            let inner = t[i + 1..t.len() - 1].trim();
            !inner.is_empty()
        });
    let lower = t.to_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| !(c.is_alphanumeric() || c == '-'))
        .filter(|w| !w.is_empty())
        .collect();
    let named = words.len() > 1 || words.first().is_some_and(|w| COUNTS.contains(w));
    parenthesised || t.contains('/') || (named && words.iter().any(|w| DIMENSIONLESS.contains(w)))
}

/// The faults of one figure, each a sentence naming the figure and what is wrong; empty when
/// it passes.
pub fn faults(d: &Drawn, rules: &Rules) -> Vec<String> {
    let mut out = Vec::new();
    let name = d.file.display().to_string();
    for t in &d.titles {
        let n = t.chars().count();
        if n > rules.max_title_chars {
            out.push(format!(
                "{name}: title '{t}' has {n} characters (at most {})",
                rules.max_title_chars
            ));
        }
        text_faults(&format!("{name}: title"), t, rules, &mut out);
    }
    for t in &d.wrapped {
        out.push(format!(
            "{name}: title '{t}' is too wide for its place and was wrapped"
        ));
    }
    if d.axis_labels.is_empty() {
        out.push(format!("{name}: no axis labels"));
    }
    for l in &d.axis_labels {
        if l.trim().is_empty() {
            out.push(format!("{name}: an axis has no label"));
        } else if !has_unit(l) {
            out.push(format!(
                "{name}: axis label '{l}' has no unit (end it with one in parentheses, or write a quotient)"
            ));
        }
        text_faults(&format!("{name}: axis label"), l, rules, &mut out);
    }
    for l in &d.lines {
        if let Some(f) = reference_as_data(l, &d.plot_areas) {
            out.push(format!("{name}: {f}"));
        }
    }
    let c = rules.legend_clearance;
    for b in &d.legends {
        if let Some(p) = d
            .points
            .iter()
            .find(|p| p.0 >= b.0 - c && p.0 <= b.2 + c && p.1 >= b.1 - c && p.1 <= b.3 + c)
        {
            out.push(format!(
                "{name}: legend box {b:?} covers the data point at pixel {p:?}"
            ));
        }
    }
    out
}

/// A series of two vertices on one horizontal or vertical line across (90 % or more of) its
/// plot area: a threshold or a corner drawn as data, which belongs in a reference line
/// (`Axes::with_x_ref`, `Axes::with_y_ref`), out of the legend.
fn reference_as_data(l: &[(i32, i32)], areas: &[PxBox]) -> Option<String> {
    let [a, b] = l else { return None };
    let area = areas.iter().find(|r| {
        [a, b]
            .iter()
            .all(|p| p.0 >= r.0 - 2 && p.0 <= r.2 + 2 && p.1 >= r.1 - 2 && p.1 <= r.3 + 2)
    })?;
    let across = |d: i32, extent: i32| d as f64 >= 0.9 * extent as f64;
    let horizontal = a.1 == b.1 && across((a.0 - b.0).abs(), area.2 - area.0);
    let vertical = a.0 == b.0 && across((a.1 - b.1).abs(), area.3 - area.1);
    (horizontal || vertical).then(|| {
        format!(
            "a {} line across the plot from {a:?} to {b:?} drawn as data (a reference line?)",
            if horizontal { "horizontal" } else { "vertical" }
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_their_digits() {
        let n = numbers("m0.14142135623730953-k0.0357 (m 0.141) X8Y10 at 1135 µs");
        let s: Vec<&str> = n.iter().map(|x| x.1.as_str()).collect();
        assert_eq!(
            s,
            ["0.14142135623730953", "0.0357", "0.141", "8", "10", "1135"]
        );
        assert_eq!(n[0].0, Some('m'));
        assert_eq!(n[2].0, Some(' '));
        assert_eq!(
            s.iter().map(|x| significant(x)).collect::<Vec<_>>(),
            [17, 3, 3, 1, 1, 4]
        );
        assert_eq!(significant("2000"), 1);
        assert_eq!(significant("0.500"), 3);
    }

    #[test]
    fn units_are_parentheses_or_quotients() {
        assert!(has_unit("time (µs)"));
        assert!(has_unit("peak |a| / peak at X8Y10"));
        assert!(has_unit("force evaluations"));
        assert!(has_unit("column X along X2"));
        assert!(has_unit("threads"));
        assert!(!has_unit("ratio"));
        assert!(!has_unit("error"));
        assert!(!has_unit("fraction"));
        assert!(!has_unit("force ()"));
        assert!(!has_unit(""));
    }
}

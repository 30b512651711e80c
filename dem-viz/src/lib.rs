//! Figures (SVG and PNG) and trajectory files (extended XYZ, LAMMPS dump) for DEM runs.
//!
//! The crate is deliberately generic: it takes plain `f64` slices (x and y separately) and
//! knows nothing about any particular simulation, so it does not depend on `dem-core`.
//!
//! Every figure function takes a *stem* path and writes `<stem>.svg` and `<stem>.png`,
//! returning both paths. Every file is first written to a temporary file in the same
//! directory and then renamed over the target ([`atomic`], the workspace's one mechanism for
//! atomic writes), so a failed or interrupted run never leaves a half-written file in place of a
//! good one.
//!
//! PNG text is rasterised with an embedded copy of DejaVu Sans (see
//! `assets/LICENSE-DejaVu.txt`), so no system font libraries are needed.
//!
//! Input data are validated before anything is drawn: empty series, mismatched lengths and
//! non-finite values are reported as [`VizError`] naming the series/field and the index.
//!
//! PNGs are drawn at twice their size and box-filtered down (plotters' bitmap backend does not
//! anti-alias), dense series are min/max-decimated per pixel column (peaks survive), and tick
//! labels use one shared power of ten per axis when values are very large or small.
//!
//! Quantities spanning decades get logarithmic axes ([`Axes::log_x`], [`Axes::log_y`],
//! [`Scale`]): values are passed as they are (not as `log10`), ticks are labelled as powers of
//! ten, and a value ≤ 0 on such an axis is a [`VizError::NonPositiveOnLogAxis`]. In the line-type
//! charts every series after the first is dashed over a hairline and has hollow markers of its
//! own shape, so a series identical to an earlier one still shows, and the legend says so.
//!
//! ```
//! use dem_viz::{Axes, ParticleField, Series, line_plot, particle_field};
//! use dem_viz::trajectory::{ExtXyzWriter, Frame};
//!
//! let dir = std::env::temp_dir().join(format!("dem-viz-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//!
//! // Time in µs (scaled by the caller), acceleration in m/s².
//! let t: Vec<f64> = (0..100).map(|i| i as f64).collect();
//! let a: Vec<f64> = t.iter().map(|t| 2e3 * (-((t - 50.0) / 10.0).powi(2)).exp()).collect();
//! let axes = Axes::new("Sensor 1A", "time (µs)", "acceleration (m/s²)");
//! let files = line_plot(&dir.join("accel"), &axes, &[Series::new("1A", t, a)])?;
//! assert!(files[0].ends_with("accel.svg") && files[1].ends_with("accel.png"));
//!
//! // Three discs of radius 9.5 mm coloured by force (N).
//! let (x, y, r, f) = ([0.0, 0.019, 0.038], [0.0; 3], [0.0095; 3], [1.0, 5.0, 2.0]);
//! let field = ParticleField { x: &x, y: &y, radius: &r, value: &f };
//! particle_field(&dir.join("force"), "t = 100 µs", "force (N)", &field, Some((0.0, 10.0)))?;
//!
//! // A one-frame trajectory; the file appears only on finish().
//! let mut w = ExtXyzWriter::new(dir.join("run.extxyz"))?;
//! let zeros = [0.0; 3];
//! w.write_frame(&Frame {
//!     step: 0, time: 0.0, species: &[0, 0, 1], species_names: &["sphere", "cylinder"],
//!     x: &x, y: &y, vx: &zeros, vy: &zeros, radius: &r, force: &f, bounds: None,
//!     lattice: None, accel: None,
//! })?;
//! w.finish()?;
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::PathBuf;

pub mod atomic;
pub mod audit;
mod category;
mod field;
mod marks;
mod plots;
mod scale;
mod style;
pub mod trajectory;

pub use category::{Cell, Marker, category_map};
pub use field::{ParticleField, particle_field, particle_field_panels};
pub use plots::{
    ErrorBand, ErrorStyle, Panel, line_plot, offset_ensemble_traces, offset_traces, profile_panels,
    profile_plot, profile_plot_with_errors,
};
pub use scale::Scale;
pub use style::plain_text;
pub use style::{TickFormat, viridis};

/// One named curve: `y[i]` against `x[i]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry (or trace label for [`offset_traces`]); an empty label gets no legend entry.
    pub label: String,
    /// Abscissae, in the units named in [`Axes::x_label`].
    pub x: Vec<f64>,
    /// Ordinates, same length as `x`.
    pub y: Vec<f64>,
    /// Draw markers at the points and no line between them: for points that are not a
    /// profile (sensors on non-adjacent rows, a sweep's sampled values), where a line would
    /// suggest values never sampled. Such a series gets markers even in a chart without them.
    pub markers_only: bool,
}

impl Series {
    /// Convenience constructor (a line through the points).
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            markers_only: false,
        }
    }

    /// Points drawn as markers, without a line ([`markers_only`](Self::markers_only)).
    pub fn points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            markers_only: true,
            ..Self::new(label, x, y)
        }
    }
}

/// A reference line with a short label: a value of an axis worth marking (the paper's
/// tolerances, a threshold), drawn thin, grey and dotted, never as data and never in the
/// legend; vertical in [`Axes::x_refs`], horizontal in [`Axes::y_refs`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RefLine {
    /// Position on its axis (axis units; > 0 on a log axis).
    pub at: f64,
    /// Label written at the top of the line (may use `_` subscripts).
    pub label: String,
}

/// Title, axis labels and axis scales of a 2-D chart. Put the units in the labels, e.g.
/// `"time (µs)"`; `_` sets a subscript in titles, labels and legend entries (`m_c/m_s`,
/// `E_{max}`; `\_` for an underscore), and [`audit::faults`] flags a label without a unit.
///
/// Both axes are linear unless set otherwise; a quantity spanning decades gets a log axis
/// with [`log_x`](Self::log_x) / [`log_y`](Self::log_y) (or [`with_scales`](Self::with_scales)),
/// and is then passed in its own units (not as `log10` values): the axis is labelled in
/// powers of ten.
///
/// ```
/// use dem_viz::{Axes, Scale};
/// let axes = Axes::new("work–precision", "force evaluations", "max relative peak error")
///     .log_x()
///     .log_y();
/// assert_eq!((axes.x_scale, axes.y_scale), (Scale::Log, Scale::Log));
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Axes {
    /// Figure title (may be empty: no title line is drawn then).
    pub title: String,
    /// Horizontal axis label, with units.
    pub x_label: String,
    /// Vertical axis label, with units.
    pub y_label: String,
    /// Scale of the horizontal axis (default [`Scale::Linear`]).
    pub x_scale: Scale,
    /// Scale of the vertical axis (default [`Scale::Linear`]).
    pub y_scale: Scale,
    /// Vertical reference lines (annotations, not data), see [`RefLine`].
    pub x_refs: Vec<RefLine>,
    /// Horizontal reference lines (a threshold on the y axis), see [`RefLine`].
    pub y_refs: Vec<RefLine>,
}

impl Axes {
    /// Convenience constructor (both axes linear).
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// The same axes with the given scales of x and y.
    pub fn with_scales(mut self, x: Scale, y: Scale) -> Self {
        self.x_scale = x;
        self.y_scale = y;
        self
    }

    /// The same axes with a logarithmic x axis.
    pub fn log_x(mut self) -> Self {
        self.x_scale = Scale::Log;
        self
    }

    /// The same axes with a logarithmic y axis.
    pub fn log_y(mut self) -> Self {
        self.y_scale = Scale::Log;
        self
    }

    /// The same axes with a reference line at `x` labelled `label` ([`RefLine`]).
    pub fn with_x_ref(mut self, x: f64, label: impl Into<String>) -> Self {
        self.x_refs.push(RefLine {
            at: x,
            label: label.into(),
        });
        self
    }

    /// The same axes with a horizontal reference line at `y` labelled `label` ([`RefLine`]).
    pub fn with_y_ref(mut self, y: f64, label: impl Into<String>) -> Self {
        self.y_refs.push(RefLine {
            at: y,
            label: label.into(),
        });
        self
    }
}

/// Everything that can go wrong while making a figure or a trajectory file.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// A file-system operation failed on `path`.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The plotting backend failed (message from plotters).
    #[error("drawing {path} failed: {message}")]
    Drawing {
        /// The figure file being drawn.
        path: PathBuf,
        /// Backend error text.
        message: String,
    },
    /// The embedded font could not be registered (should never happen with the shipped TTF).
    #[error("embedded font could not be loaded")]
    Font,
    /// A series or field has no data points, or no series was given.
    #[error("{what} is empty: at least one data point is required")]
    EmptyData {
        /// Which input, e.g. `series 'sensor 1A'` or `field.x`.
        what: String,
    },
    /// A value is NaN or infinite; such values are never drawn or written.
    #[error("{what}[{index}] = {value} is not finite: only finite numbers are allowed")]
    NonFinite {
        /// Which input, e.g. `series 'sensor 1A' y`.
        what: String,
        /// Position of the offending value.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A value on a logarithmic axis is zero or negative; such a point cannot be drawn and is
    /// never dropped silently.
    #[error(
        "{what}[{index}] = {value} cannot be drawn on a logarithmic axis: only values > 0 are allowed"
    )]
    NonPositiveOnLogAxis {
        /// Which input, e.g. `series 'verlet' y`.
        what: String,
        /// Position of the offending value.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Two slices that must be parallel have different lengths.
    #[error("{what} has length {found}, expected {expected} (same length as {reference})")]
    LengthMismatch {
        /// The slice with the wrong length.
        what: String,
        /// Its length.
        found: usize,
        /// The required length.
        expected: usize,
        /// The slice it must match.
        reference: String,
    },
    /// An argument is outside its allowed domain.
    #[error("invalid {what} = {value}: {allowed}")]
    InvalidArgument {
        /// Argument name.
        what: String,
        /// The value given, formatted.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A trajectory file could not be parsed back.
    #[error("parse error in {path} line {line}: {message}")]
    Parse {
        /// The file being read.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        message: String,
    },
}

/// Checks that every value of `values` is finite; `what` names the slice in the error.
pub(crate) fn check_finite(what: &str, values: &[f64]) -> Result<(), VizError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(VizError::NonFinite {
            what: what.to_string(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Checks that `values` has `expected` entries.
pub(crate) fn check_len(
    what: &str,
    values: usize,
    expected: usize,
    reference: &str,
) -> Result<(), VizError> {
    if values != expected {
        return Err(VizError::LengthMismatch {
            what: what.to_string(),
            found: values,
            expected,
            reference: reference.to_string(),
        });
    }
    Ok(())
}

/// The name of series `k` in error messages.
pub(crate) fn series_name(k: usize, s: &Series) -> String {
    if s.label.is_empty() {
        format!("series #{k}")
    } else {
        format!("series '{}'", s.label)
    }
}

/// Validates a set of series: non-empty list, each series non-empty, parallel x/y, finite,
/// and > 0 on a logarithmic axis of `axes`.
pub(crate) fn check_series_on(series: &[Series], axes: &Axes) -> Result<(), VizError> {
    check_series(series)?;
    for (k, s) in series.iter().enumerate() {
        let name = series_name(k, s);
        axes.x_scale.check(&format!("{name} x"), &s.x)?;
        axes.y_scale.check(&format!("{name} y"), &s.y)?;
    }
    Ok(())
}

/// Validates a set of series: non-empty list, each series non-empty, parallel x/y, finite.
pub(crate) fn check_series(series: &[Series]) -> Result<(), VizError> {
    if series.is_empty() {
        return Err(VizError::EmptyData {
            what: "series list".into(),
        });
    }
    for (k, s) in series.iter().enumerate() {
        let name = series_name(k, s);
        if s.x.is_empty() {
            return Err(VizError::EmptyData { what: name });
        }
        check_len(
            &format!("{name} y"),
            s.y.len(),
            s.x.len(),
            &format!("{name} x"),
        )?;
        check_finite(&format!("{name} x"), &s.x)?;
        check_finite(&format!("{name} y"), &s.y)?;
    }
    Ok(())
}

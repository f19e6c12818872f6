//! Publication figures for ridechaos results, written as PNG or SVG.
//!
//! Every figure is a function of plain data (slices and the small structs of this crate)
//! plus a [`FigureSpec`]: output path (the extension `.png` or `.svg` selects the format),
//! size in pixels (default 1000 x 700), title and axis labels. **Labels are printed as
//! given, so the caller writes the units into them**, e.g. `"z_b (m)"`, `"f (Hz)"`,
//! `"λ (1/s)"`.
//!
//! ```no_run
//! use ridechaos_plot::{power_spectrum, Curve, FigureSpec, VLine};
//!
//! let f: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
//! let db: Vec<f64> = f.iter().map(|x| -20.0 * (1.0 + (x - 3.2).powi(2)).log10()).collect();
//! let spec = FigureSpec::new("spectrum.png", "Power spectrum of z_b", "f (Hz)", "PSD (dB)");
//! power_spectrum(&spec, &[Curve::new("z_b", &f, &db)], &[VLine::new(3.2, "f")])?;
//! # Ok::<(), ridechaos_plot::PlotError>(())
//! ```
//!
//! # Conventions
//! * **Non-finite values** (NaN, ±∞) are skipped, never drawn: a line is broken at them,
//!   a scatter or density point is left out. The number skipped is reported in
//!   [`FigureInfo::skipped_non_finite`]. A data set with no finite point at all is an error
//!   ([`PlotError::NonFiniteData`]), as is an empty one ([`PlotError::EmptyData`]).
//! * **Axis ranges** come from the finite data with a small margin; constant or
//!   vanishingly thin data are widened around their value; [`Axes::x_range`] /
//!   [`Axes::y_range`] fix them. Time-like axes (time series, spectra, bifurcation
//!   parameters) fit the data exactly.
//! * **Text** uses the embedded DejaVu Sans (no system font library); SVG files name the
//!   generic family `sans-serif`. Font sizes and line widths scale with the figure size.
//! * **Bifurcation diagrams** are density rasters: points are binned into one cell per
//!   pixel of the plotting area ([`DensityGrid`]) and coloured by `ln(count)`, so 10^6 or
//!   10^7 points draw quickly and the SVG holds one embedded PNG image, not the points.
//! * **Thinning**: lines with more points than pixel columns keep, per column, the first,
//!   lowest, highest and last point; scatters keep one marker per pixel. The picture is
//!   the same and files stay small.
//! * Output is deterministic: the same data give the same bytes.

mod data;
mod density;
mod error;
mod figures;
mod font;
mod panel;
mod range;
mod render;
mod spec;
mod style;
mod thin;

pub use data::{
    Category, Curve, DensityPanel, FourPanel, FrequencyResponse, Heatmap, HeatmapValues, Jump,
    Layout, VLine,
};
pub use density::DensityGrid;
pub use error::PlotError;
pub use figures::{
    autocorrelation, bifurcation, branches, four_panel, frequency_response, heatmap, lyapunov,
    modes, multi_panel, phase_portrait, poincare_map, power_spectrum, time_series,
};
pub use panel::Panel;
pub use spec::{Axes, FigureInfo, FigureSpec, Format};
pub use style::{series_colour, Colormap, Rgb, PALETTE};

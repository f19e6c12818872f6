//! One public function per figure kind; each builds panels and calls the driver.

use crate::data::{Curve, DensityPanel, FourPanel, FrequencyResponse, Heatmap, Layout, VLine};
use crate::error::PlotError;
use crate::panel::Panel;
use crate::render::{render, Arrangement};
use crate::spec::{Axes, FigureInfo, FigureSpec};
use crate::style::Colormap;

const SINGLE: Arrangement = Arrangement {
    columns: 1,
    shared_x: false,
};

/// The spec's axes without the title (which the driver prints above the figure).
fn panel_axes(spec: &FigureSpec) -> Axes {
    Axes {
        title: String::new(),
        ..spec.axes.clone()
    }
}

/// Time series: every curve is `(t, value)`.
///
/// [`Layout::Shared`]: one panel labelled by `spec.axes`, a legend when there are several
/// curves. [`Layout::Stacked`]: one panel per curve sharing the time range; the vertical
/// label of each panel is the curve's name (give units there), `spec.axes.y_label` is not
/// used, and `spec.axes.y_range` (if set) applies to every panel.
pub fn time_series(
    spec: &FigureSpec,
    curves: &[Curve<'_>],
    layout: Layout,
) -> Result<FigureInfo, PlotError> {
    match layout {
        Layout::Shared => render(
            spec,
            &[Panel::time_series(panel_axes(spec), curves)],
            SINGLE,
        ),
        Layout::Stacked => {
            let panels: Vec<Panel<'_>> = curves
                .iter()
                .map(|c| {
                    let axes = Axes {
                        y_label: c.name.to_string(),
                        ..panel_axes(spec)
                    };
                    Panel::time_series(axes, &[Curve::new("", c.x, c.y)])
                })
                .collect();
            render(
                spec,
                &panels,
                Arrangement {
                    columns: 1,
                    shared_x: true,
                },
            )
        }
    }
}

/// Heave, pitch and roll of the body: three stacked panels sharing the time axis.
/// Each entry is `(vertical label with units, values at t)`.
pub fn modes(
    spec: &FigureSpec,
    t: &[f64],
    modes: [(&str, &[f64]); 3],
) -> Result<FigureInfo, PlotError> {
    let curves = modes.map(|(name, v)| Curve::new(name, t, v));
    time_series(spec, &curves, Layout::Stacked)
}

/// Phase portrait: `x_dot` against `x`, drawn as a line.
pub fn phase_portrait(
    spec: &FigureSpec,
    x: &[f64],
    x_dot: &[f64],
) -> Result<FigureInfo, PlotError> {
    render(
        spec,
        &[Panel::phase_portrait(panel_axes(spec), x, x_dot)],
        SINGLE,
    )
}

/// Power spectra (curves of dB against Hz) with optional labelled vertical markers.
pub fn power_spectrum(
    spec: &FigureSpec,
    curves: &[Curve<'_>],
    markers: &[VLine<'_>],
) -> Result<FigureInfo, PlotError> {
    render(
        spec,
        &[Panel::spectrum(panel_axes(spec), curves, markers)],
        SINGLE,
    )
}

/// Poincare map: the points `(x[i], x_dot[i])`, marker size adapted to their number.
pub fn poincare_map(spec: &FigureSpec, x: &[f64], x_dot: &[f64]) -> Result<FigureInfo, PlotError> {
    render(spec, &[Panel::poincare(panel_axes(spec), x, x_dot)], SINGLE)
}

/// Bifurcation diagram as density rasters, one panel per coordinate, laid out in
/// `columns` columns and sharing the parameter axis (`spec.axes.x_label`, printed under
/// the bottom row); each panel's vertical label comes from its [`DensityPanel`].
pub fn bifurcation(
    spec: &FigureSpec,
    panels: &[DensityPanel<'_>],
    columns: usize,
    colormap: Colormap,
) -> Result<FigureInfo, PlotError> {
    let panels: Vec<Panel<'_>> = panels
        .iter()
        .map(|p| {
            let axes = Axes {
                y_label: p.y_label.to_string(),
                y_range: None,
                ..panel_axes(spec)
            };
            Panel::density(axes, p.x, p.y, colormap)
        })
        .collect();
    render(
        spec,
        &panels,
        Arrangement {
            columns,
            shared_x: true,
        },
    )
}

/// Frequency response: amplitude against frequency, up- and down-sweep told apart by
/// colour and legend, jumps marked.
pub fn frequency_response(
    spec: &FigureSpec,
    response: &FrequencyResponse<'_>,
) -> Result<FigureInfo, PlotError> {
    if response.up.is_none() && response.down.is_none() {
        return Err(PlotError::EmptyData {
            what: "frequency response (no sweep)".into(),
        });
    }
    render(
        spec,
        &[Panel::frequency_response(panel_axes(spec), response)],
        SINGLE,
    )
}

/// Branches of periodic orbits against a parameter: stable pieces solid, unstable pieces
/// dashed (`dashed[i]` for curve `i`), over an optional brute-force diagram drawn as grey
/// points, with bifurcations circled.
pub fn branches(
    spec: &FigureSpec,
    curves: &[Curve<'_>],
    dashed: &[bool],
    background: Option<(&[f64], &[f64])>,
    markers: &[(f64, f64)],
) -> Result<FigureInfo, PlotError> {
    render(
        spec,
        &[Panel::branches(
            panel_axes(spec),
            curves,
            dashed,
            background,
            markers,
        )],
        SINGLE,
    )
}

/// Running Lyapunov estimates (1/s) against time, with a zero line; several curves
/// (e.g. two methods) get a legend.
pub fn lyapunov(spec: &FigureSpec, curves: &[Curve<'_>]) -> Result<FigureInfo, PlotError> {
    render(spec, &[Panel::lyapunov(panel_axes(spec), curves)], SINGLE)
}

/// Autocorrelation functions against lag (s), with a zero line.
pub fn autocorrelation(spec: &FigureSpec, curves: &[Curve<'_>]) -> Result<FigureInfo, PlotError> {
    render(
        spec,
        &[Panel::autocorrelation(panel_axes(spec), curves)],
        SINGLE,
    )
}

/// A 2-D map: categorical cells with a legend, or continuous values with a colour bar.
pub fn heatmap(spec: &FigureSpec, map: &Heatmap<'_>) -> Result<FigureInfo, PlotError> {
    render(spec, &[Panel::heatmap(panel_axes(spec), *map)], SINGLE)
}

/// Any panels in a grid of `columns` columns (filled row by row), each with its own
/// caption and labels; `spec.axes.title` is the figure title and the spec's axis labels
/// and ranges are not used.
pub fn multi_panel(
    spec: &FigureSpec,
    columns: usize,
    panels: &[Panel<'_>],
) -> Result<FigureInfo, PlotError> {
    render(
        spec,
        panels,
        Arrangement {
            columns,
            shared_x: false,
        },
    )
}

/// The four-panel view of one coordinate (time series, phase portrait, power spectrum,
/// Poincare map) in a 2 x 2 grid, labelled from the coordinate's name and unit; the spec's
/// axis labels and ranges are not used.
pub fn four_panel(spec: &FigureSpec, data: &FourPanel<'_>) -> Result<FigureInfo, PlotError> {
    let value = format!("{} ({})", data.name, data.unit);
    let rate = format!("d{}/dt ({}/s)", data.name, data.unit);
    let panels = [
        Panel::time_series(
            Axes::new("time series", "t (s)", value.clone()),
            &[Curve::new("", data.t, data.x)],
        ),
        Panel::phase_portrait(
            Axes::new("phase portrait", value.clone(), rate.clone()),
            data.x,
            data.x_dot,
        ),
        Panel::spectrum(
            Axes::new(
                "power spectrum",
                "f (Hz)",
                format!("PSD of {} (dB re 1 {}²/Hz)", data.name, data.unit),
            ),
            &[Curve::new("", data.freq, data.power_db)],
            data.spectrum_markers,
        ),
        Panel::poincare(
            Axes::new("Poincaré map", value, rate),
            data.section_x,
            data.section_x_dot,
        ),
    ];
    multi_panel(spec, 2, &panels)
}

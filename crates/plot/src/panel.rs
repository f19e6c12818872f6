//! One set of axes and what is drawn in it; every figure is a grid of panels.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::data::{Curve, CurveStats, FrequencyResponse, Heatmap, HeatmapValues, VLine};
use crate::density::DensityGrid;
use crate::error::PlotError;
use crate::font::FAMILY;
use crate::range::{self, TickFormat};
use crate::spec::Axes;
use crate::style::{series_colour, Colormap, Rgb, Theme, PALETTE};
use crate::thin;

/// Up-sweep colour of frequency responses.
const UP: Rgb = PALETTE[0];
/// Down-sweep colour of frequency responses.
const DOWN: Rgb = PALETTE[1];
const GRID: RGBColor = RGBColor(225, 225, 225);
const GUIDE: RGBColor = RGBColor(90, 90, 90);
const NO_DATA: Rgb = Rgb(215, 215, 215);

/// One set of axes with its content; build with the constructors, draw with
/// [`crate::multi_panel`] (or any single-panel figure function, which wraps one).
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// Caption and labels of this panel (caption may be empty).
    pub axes: Axes,
    pub(crate) content: Content<'a>,
}

#[derive(Debug, Clone)]
pub(crate) enum Content<'a> {
    Lines(Lines<'a>),
    Scatter {
        x: &'a [f64],
        y: &'a [f64],
    },
    Density {
        x: &'a [f64],
        y: &'a [f64],
        colormap: Colormap,
    },
    Heatmap(Heatmap<'a>),
}

#[derive(Debug, Clone, Default)]
pub(crate) struct Lines<'a> {
    pub curves: Vec<Curve<'a>>,
    pub colours: Vec<Rgb>,
    pub vlines: Vec<VLine<'a>>,
    pub zero_line: bool,
    pub markers: Vec<(f64, f64, Rgb)>,
    pub x_pad: f64,
    pub legend: bool,
    /// Fraction of the horizontal range, from its start, left out of the automatic
    /// vertical range.
    pub y_skip_start: f64,
    /// Per curve: drawn dashed instead of solid.
    pub dashed: Vec<bool>,
    /// Points drawn in light grey under the curves (for example a brute-force diagram).
    pub background: Option<(&'a [f64], &'a [f64])>,
}

impl<'a> Panel<'a> {
    fn lines(axes: Axes, lines: Lines<'a>) -> Self {
        Panel {
            axes,
            content: Content::Lines(lines),
        }
    }

    /// Curves against time in one panel (legend when there are several).
    pub fn time_series(axes: Axes, curves: &[Curve<'a>]) -> Self {
        Self::lines(
            axes,
            Lines {
                curves: curves.to_vec(),
                legend: curves.len() > 1,
                ..Lines::default()
            },
        )
    }

    /// A coordinate `x` against its velocity `x_dot`, drawn as a line.
    pub fn phase_portrait(axes: Axes, x: &'a [f64], x_dot: &'a [f64]) -> Self {
        Self::lines(
            axes,
            Lines {
                curves: vec![Curve::new("", x, x_dot)],
                x_pad: 0.04,
                ..Lines::default()
            },
        )
    }

    /// Power spectra (dB against Hz) with optional labelled vertical markers; markers
    /// outside the frequency range are not drawn.
    pub fn spectrum(axes: Axes, curves: &[Curve<'a>], markers: &[VLine<'a>]) -> Self {
        Self::lines(
            axes,
            Lines {
                curves: curves.to_vec(),
                vlines: markers.to_vec(),
                legend: curves.len() > 1,
                ..Lines::default()
            },
        )
    }

    /// A Poincare section: a scatter of points whose marker size adapts to the count
    /// (large for a few points of a periodic orbit, one pixel for 10^5 points of chaos).
    pub fn poincare(axes: Axes, x: &'a [f64], y: &'a [f64]) -> Self {
        Panel {
            axes,
            content: Content::Scatter { x, y },
        }
    }

    /// A density raster of `(x[i], y[i])`: one bin per pixel, coloured by log count.
    pub fn density(axes: Axes, x: &'a [f64], y: &'a [f64], colormap: Colormap) -> Self {
        Panel {
            axes,
            content: Content::Density { x, y, colormap },
        }
    }

    /// Amplitude against frequency; up- and down-sweeps in two colours with a legend,
    /// jumps as dashed vertical lines with circles at both amplitudes.
    pub fn frequency_response(axes: Axes, response: &FrequencyResponse<'a>) -> Self {
        let mut lines = Lines {
            legend: true,
            ..Lines::default()
        };
        for (curve, colour, name, jumps) in [
            (response.up, UP, "up-sweep", response.up_jumps),
            (response.down, DOWN, "down-sweep", response.down_jumps),
        ] {
            if let Some(c) = curve {
                let name = if c.name.is_empty() { name } else { c.name };
                lines.curves.push(Curve::new(name, c.x, c.y));
                lines.colours.push(colour);
            }
            for j in jumps {
                lines.vlines.push(VLine::new(j.x, ""));
                lines.markers.push((j.x, j.from, colour));
                lines.markers.push((j.x, j.to, colour));
            }
        }
        Self::lines(axes, lines)
    }

    /// Branches of periodic orbits against a parameter: solid curves where `dashed` is
    /// false (stable), dashed where true (unstable), over optional grey background points,
    /// with circles at `markers` (bifurcations).
    pub fn branches(
        axes: Axes,
        curves: &[Curve<'a>],
        dashed: &[bool],
        background: Option<(&'a [f64], &'a [f64])>,
        markers: &[(f64, f64)],
    ) -> Self {
        Self::lines(
            axes,
            Lines {
                curves: curves.to_vec(),
                colours: dashed
                    .iter()
                    .map(|&d| if d { PALETTE[1] } else { PALETTE[0] })
                    .collect(),
                dashed: dashed.to_vec(),
                background,
                markers: markers.iter().map(|&(x, y)| (x, y, PALETTE[3])).collect(),
                ..Lines::default()
            },
        )
    }

    /// Running Lyapunov estimates against time with a zero line.
    pub fn lyapunov(axes: Axes, curves: &[Curve<'a>]) -> Self {
        Self::lines(
            axes,
            Lines {
                curves: curves.to_vec(),
                zero_line: true,
                y_skip_start: 0.05,
                legend: curves.len() > 1 || curves.iter().any(|c| !c.name.is_empty()),
                ..Lines::default()
            },
        )
    }

    /// Autocorrelation functions against lag with a zero line.
    pub fn autocorrelation(axes: Axes, curves: &[Curve<'a>]) -> Self {
        Self::lines(
            axes,
            Lines {
                curves: curves.to_vec(),
                zero_line: true,
                legend: curves.len() > 1,
                ..Lines::default()
            },
        )
    }

    /// A 2-D map with a category legend or a colour bar.
    pub fn heatmap(axes: Axes, heatmap: Heatmap<'a>) -> Self {
        Panel {
            axes,
            content: Content::Heatmap(heatmap),
        }
    }

    /// Validates the data (lengths, emptiness, at least one finite point).
    pub(crate) fn check(&self) -> Result<CurveStats, PlotError> {
        let mut stats = CurveStats::default();
        match &self.content {
            Content::Lines(l) => {
                if l.curves.is_empty() {
                    return Err(PlotError::EmptyData {
                        what: "curve list".into(),
                    });
                }
                for c in &l.curves {
                    stats += c.check("curve")?;
                }
            }
            Content::Scatter { x, y } => {
                stats += crate::data::check_pairs(x, y, || "section points".to_string())?;
            }
            Content::Density { x, y, .. } => {
                stats += crate::data::check_pairs(x, y, || "density points".to_string())?;
            }
            Content::Heatmap(h) => stats += h.check()?,
        }
        Ok(stats)
    }

    /// The extent of the data on the horizontal axis.
    pub(crate) fn x_extent(&self) -> Option<(f64, f64)> {
        match &self.content {
            Content::Lines(l) => l.curves.iter().fold(None, |acc, c| {
                range::union(acc, range::finite_extent(c.finite_points().map(|p| p.0)))
            }),
            Content::Scatter { x, y } | Content::Density { x, y, .. } => range::finite_extent(
                x.iter()
                    .zip(y.iter())
                    .filter(|(_, b)| b.is_finite())
                    .map(|(a, _)| *a),
            ),
            Content::Heatmap(h) => {
                let (lo, hi) = cell_edges(h.x);
                Some((lo[0], hi[hi.len() - 1]))
            }
        }
    }

    pub(crate) fn x_pad(&self) -> f64 {
        match &self.content {
            Content::Lines(l) => l.x_pad,
            Content::Scatter { .. } => 0.05,
            Content::Density { .. } | Content::Heatmap(_) => 0.0,
        }
    }

    /// The horizontal and vertical axis ranges: fixed ones from the axes, else from the
    /// finite data.
    pub(crate) fn ranges(&self) -> Result<Ranges, PlotError> {
        let fixed_x = self.axes.x_range;
        let xr = range::choose(fixed_x, self.x_extent(), self.x_pad(), "x range")?;
        let (y_ext, y_pad) = match &self.content {
            Content::Lines(l) => {
                // Ignore the start of running estimates, whose early values are huge.
                let x_from = xr.0 + l.y_skip_start * (xr.1 - xr.0);
                let mut e = l.curves.iter().fold(None, |acc, c| {
                    let ys = c.finite_points().filter(|p| p.0 >= x_from).map(|p| p.1);
                    range::union(acc, range::finite_extent(ys))
                });
                if e.is_none() {
                    e = l.curves.iter().fold(None, |acc, c| {
                        range::union(acc, range::finite_extent(c.finite_points().map(|p| p.1)))
                    });
                }
                e = range::union(e, range::finite_extent(l.markers.iter().map(|m| m.1)));
                if l.zero_line {
                    e = range::union(e, Some((0.0, 0.0)));
                }
                if let Some((bx, by)) = l.background {
                    let ys = bx
                        .iter()
                        .zip(by.iter())
                        .filter(|(a, _)| a.is_finite() && **a >= xr.0 && **a <= xr.1)
                        .map(|(_, b)| *b);
                    e = range::union(e, range::finite_extent(ys));
                }
                (e, 0.05)
            }
            Content::Scatter { x, y } | Content::Density { x, y, .. } => {
                let ys = x
                    .iter()
                    .zip(y.iter())
                    .filter(|(a, _)| a.is_finite())
                    .map(|(_, b)| *b);
                (
                    range::finite_extent(ys),
                    if matches!(self.content, Content::Scatter { .. }) {
                        0.05
                    } else {
                        0.04
                    },
                )
            }
            Content::Heatmap(h) => {
                let (lo, hi) = cell_edges(h.y);
                (Some((lo[0], hi[hi.len() - 1])), 0.0)
            }
        };
        let yr = range::choose(self.axes.y_range, y_ext, y_pad, "y range")?;
        Ok((xr, yr))
    }

    /// Width of the vertical label area this panel needs (ticks and label).
    pub(crate) fn y_area(&self, th: &Theme, height: u32) -> Result<u32, PlotError> {
        let (_, yr) = self.ranges()?;
        Ok(y_area_width(th, yr, height, !self.axes.y_label.is_empty()))
    }

    /// Draws the panel into `area`; `y_area` is the least width of the vertical label
    /// area (used to align panels stacked above each other).
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        th: &Theme,
        show_x_label: bool,
        y_area: u32,
    ) -> Result<(), DrawError> {
        let area = if self.axes.title.is_empty() {
            area.clone()
        } else {
            area.titled(&self.axes.title, (FAMILY, th.caption))?
        };
        match &self.content {
            Content::Lines(l) => self.draw_lines(&area, th, show_x_label, y_area, l),
            Content::Scatter { x, y } => self.draw_scatter(&area, th, show_x_label, y_area, x, y),
            Content::Density { x, y, colormap } => {
                self.draw_density(&area, th, show_x_label, y_area, x, y, *colormap)
            }
            Content::Heatmap(h) => self.draw_heatmap(&area, th, show_x_label, y_area, h),
        }
    }

    fn draw_lines<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        th: &Theme,
        show_x_label: bool,
        y_area: u32,
        l: &Lines<'_>,
    ) -> Result<(), DrawError> {
        let (xr, yr) = self.ranges()?;
        let mut chart = Frame::new(area, &self.axes, th, xr, yr, show_x_label, y_area).build()?;
        let (px, _) = chart.plotting_area().get_pixel_range();
        let columns = (px.end - px.start).max(1) as usize;

        if l.zero_line {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(xr.0, 0.0), (xr.1, 0.0)],
                GUIDE.stroke_width(1),
            )))?;
        }
        if let Some((bx, by)) = l.background {
            let shade = RGBColor(175, 175, 175);
            chart.draw_series(
                bx.iter()
                    .zip(by.iter())
                    .filter(|(a, b)| a.is_finite() && b.is_finite() && **a >= xr.0 && **a <= xr.1)
                    .map(|(a, b)| Circle::new((*a, *b), 1, shade.filled())),
            )?;
        }
        let label_style = TextStyle::from((FAMILY, th.legend)).color(&GUIDE);
        for v in l.vlines.iter().filter(|v| v.x >= xr.0 && v.x <= xr.1) {
            chart.draw_series(DashedLineSeries::new(
                vec![(v.x, yr.0), (v.x, yr.1)],
                (6.0 * th.line as f64) as i32,
                (4.0 * th.line as f64) as i32,
                GUIDE.stroke_width(1),
            ))?;
            if !v.label.is_empty() {
                chart.draw_series(std::iter::once(
                    EmptyElement::at((v.x, yr.1))
                        + Text::new(v.label.to_string(), (4, 4), label_style.clone()),
                ))?;
            }
        }
        for (i, c) in l.curves.iter().enumerate() {
            let colour = l
                .colours
                .get(i)
                .copied()
                .unwrap_or_else(|| series_colour(i))
                .to_plotters();
            let segments = thin::line_segments(c.x, c.y, xr, columns);
            let drawn: usize = segments.iter().map(Vec::len).sum();
            // Dense traces stay thin so their detail shows; sparse ones get more weight.
            let width = if drawn > 3 * columns {
                th.line.div_ceil(2)
            } else {
                th.line
            };
            let style = colour.stroke_width(width);
            if l.dashed.get(i).copied().unwrap_or(false) {
                for s in segments.iter().filter(|s| s.len() > 1) {
                    chart.draw_series(DashedLineSeries::new(
                        s.clone(),
                        (6.0 * th.line as f64) as i32,
                        (4.0 * th.line as f64) as i32,
                        style,
                    ))?;
                }
                continue;
            }
            let anno = chart.draw_series(
                segments
                    .into_iter()
                    .filter(|s| s.len() > 1)
                    .map(move |s| PathElement::new(s, style)),
            )?;
            if l.legend && !c.name.is_empty() {
                let legend_style = colour.stroke_width(th.line.max(2));
                let len = (2.0 * th.legend) as i32;
                anno.label(c.name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + len, y)], legend_style)
                });
            }
            // Single isolated points would be invisible as lines.
            let singles: Vec<(f64, f64)> = thin::line_segments(c.x, c.y, xr, columns)
                .into_iter()
                .filter(|s| s.len() == 1)
                .map(|s| s[0])
                .collect();
            chart.draw_series(
                singles
                    .into_iter()
                    .map(|p| Circle::new(p, th.line + 1, colour.filled())),
            )?;
        }
        let r = (0.4 * th.tick) as u32;
        chart.draw_series(l.markers.iter().map(|&(x, y, c)| {
            Circle::new((x, y), r, c.to_plotters().stroke_width(th.line.max(2)))
        }))?;
        frame_box(&chart, xr, yr)?;
        if l.legend && l.curves.iter().any(|c| !c.name.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .margin((0.6 * th.legend) as i32)
                .legend_area_size((2.6 * th.legend) as i32)
                .label_font((FAMILY, th.legend))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .draw()?;
        }
        Ok(())
    }

    fn draw_scatter<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        th: &Theme,
        show_x_label: bool,
        y_area: u32,
        x: &[f64],
        y: &[f64],
    ) -> Result<(), DrawError> {
        let pts: Vec<(f64, f64)> = x
            .iter()
            .zip(y)
            .map(|(&a, &b)| (a, b))
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect();
        let (xr, yr) = self.ranges()?;
        let chart = Frame::new(area, &self.axes, th, xr, yr, show_x_label, y_area).build()?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        let (w, h) = ((px.end - px.start) as usize, (py.end - py.start) as usize);
        let pixels = thin::unique_pixels(
            pts.iter().map(|p| chart.backend_coord(p)),
            (px.start, py.start),
            w,
            h,
        );
        let scale = th.tick / 16.0;
        let n = pts.len();
        let radius = scale
            * match n {
                0..=30 => 5.0,
                31..=300 => 3.5,
                301..=3_000 => 2.0,
                3_001..=30_000 => 1.2,
                _ => 0.0,
            };
        let colour = RGBColor(0, 80, 150);
        let plot = chart.plotting_area().strip_coord_spec();
        let local = pixels
            .into_iter()
            .map(|(a, b)| (a - px.start, b - py.start));
        if radius >= 1.0 {
            let r = radius.round() as u32;
            for p in local {
                plot.draw(&Circle::new(p, r, colour.filled()))?;
            }
        } else {
            for p in local {
                plot.draw(&Pixel::new(p, colour.filled()))?;
            }
        }
        frame_box(&chart, xr, yr)?;
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn draw_density<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        th: &Theme,
        show_x_label: bool,
        y_area: u32,
        x: &[f64],
        y: &[f64],
        colormap: Colormap,
    ) -> Result<(), DrawError> {
        let (xr, yr) = self.ranges()?;
        let mut frame = Frame::new(area, &self.axes, th, xr, yr, show_x_label, y_area);
        frame.grid = false;
        let mut chart = frame.build()?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        let (w, h) = ((px.end - px.start) as usize, (py.end - py.start) as usize);
        let grid = DensityGrid::bin(x, y, xr, yr, w, h)?;
        let rgb = grid.to_rgb(colormap);
        if let Some(image) =
            BitMapElement::with_owned_buffer((xr.0, yr.1), (w as u32, h as u32), rgb)
        {
            chart.draw_series(std::iter::once(image))?;
        }
        frame_box(&chart, xr, yr)?;
        Ok(())
    }

    fn draw_heatmap<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        th: &Theme,
        show_x_label: bool,
        y_area: u32,
        hm: &Heatmap<'_>,
    ) -> Result<(), DrawError> {
        let (x_lo, x_hi) = cell_edges(hm.x);
        let (y_lo, y_hi) = cell_edges(hm.y);
        let (xr, yr) = self.ranges()?;
        let (aw, _) = area.dim_in_pixel();

        // Side strip: category legend or colour bar.
        let side_w = match hm.values {
            HeatmapValues::Categorical { categories, .. } => {
                let chars = categories
                    .iter()
                    .map(|c| c.name.chars().count())
                    .max()
                    .unwrap_or(0)
                    .max(7);
                (chars as f64 * 0.62 * th.legend + 3.5 * th.legend) as u32
            }
            HeatmapValues::Continuous { .. } => (7.0 * th.tick + 2.2 * th.label) as u32,
        };
        let side_w = side_w.min(aw / 3);
        let (main, side) = area.split_horizontally(aw - side_w);
        let frame = Frame::new(&main, &self.axes, th, xr, yr, show_x_label, y_area);
        let (top, bottom) = (frame.top_margin(), frame.x_area());
        let mut frame = frame;
        frame.grid = false;
        let mut chart = frame.build()?;
        let nx = hm.x.len();
        let value_range = match hm.values {
            HeatmapValues::Continuous { cells, .. } => {
                range::padded(range::finite_extent(cells.iter().copied()), 0.0)
            }
            HeatmapValues::Categorical { .. } => (0.0, 1.0),
        };
        let colour_of = |k: usize| -> Rgb {
            match hm.values {
                HeatmapValues::Categorical { cells, categories } => categories
                    .get(cells[k])
                    .map(|c| c.colour)
                    .unwrap_or(NO_DATA),
                HeatmapValues::Continuous {
                    cells, colormap, ..
                } => {
                    let v = cells[k];
                    if v.is_finite() {
                        colormap.at((v - value_range.0) / (value_range.1 - value_range.0))
                    } else {
                        NO_DATA
                    }
                }
            }
        };
        chart.draw_series((0..hm.y.len()).flat_map(|iy| {
            let (y_lo, y_hi) = (&y_lo, &y_hi);
            let (x_lo, x_hi) = (&x_lo, &x_hi);
            (0..nx).map(move |ix| {
                let c = colour_of(iy * nx + ix).to_plotters();
                Rectangle::new([(x_lo[ix], y_lo[iy]), (x_hi[ix], y_hi[iy])], c.filled())
            })
        }))?;
        frame_box(&chart, xr, yr)?;

        match hm.values {
            HeatmapValues::Categorical { cells, categories } => {
                let mut entries: Vec<(String, Rgb)> = categories
                    .iter()
                    .map(|c| (c.name.to_string(), c.colour))
                    .collect();
                if cells.iter().any(|&k| k >= categories.len()) {
                    entries.push(("no data".to_string(), NO_DATA));
                }
                let box_side = th.legend as i32;
                let step = (1.7 * th.legend) as i32;
                let x0 = (0.8 * th.legend) as i32;
                for (k, (name, colour)) in entries.iter().enumerate() {
                    let y0 = top as i32 + k as i32 * step;
                    side.draw(&Rectangle::new(
                        [(x0, y0), (x0 + box_side, y0 + box_side)],
                        colour.to_plotters().filled(),
                    ))?;
                    side.draw(&Rectangle::new(
                        [(x0, y0), (x0 + box_side, y0 + box_side)],
                        BLACK.stroke_width(1),
                    ))?;
                    side.draw(&Text::new(
                        name.clone(),
                        (x0 + box_side + box_side / 2, y0 + box_side / 2),
                        TextStyle::from((FAMILY, th.legend))
                            .pos(Pos::new(HPos::Left, VPos::Center)),
                    ))?;
                }
            }
            HeatmapValues::Continuous {
                cells,
                label,
                colormap,
            } => {
                let _ = cells;
                let vr = value_range;
                let fmt = TickFormat::new(vr.0, vr.1, 8);
                let formatter = |v: &f64| fmt.label(*v);
                let label_w = (fmt.max_chars(vr.0, vr.1) as f64 * 0.62 * th.tick
                    + 1.0 * th.tick
                    + 1.6 * th.label) as u32;
                let bar_w = (1.4 * th.tick) as u32;
                let mut bar = ChartBuilder::on(&side)
                    .margin_top(top)
                    .margin_left((0.8 * th.tick) as u32)
                    .margin_right(side_w.saturating_sub(label_w + bar_w + (0.8 * th.tick) as u32))
                    .x_label_area_size(bottom)
                    .right_y_label_area_size(label_w)
                    .build_cartesian_2d(0.0..1.0, vr.0..vr.1)?;
                bar.configure_mesh()
                    .disable_mesh()
                    .disable_x_axis()
                    .y_labels(8)
                    .y_label_formatter(&formatter)
                    .y_desc(label)
                    .label_style((FAMILY, th.tick))
                    .axis_desc_style((FAMILY, th.label))
                    .draw()?;
                let steps = 256;
                bar.draw_series((0..steps).map(|k| {
                    let a = vr.0 + (vr.1 - vr.0) * k as f64 / steps as f64;
                    let b = vr.0 + (vr.1 - vr.0) * (k + 1) as f64 / steps as f64;
                    let c = colormap.at((k as f64 + 0.5) / steps as f64).to_plotters();
                    Rectangle::new([(0.0, a), (1.0, b)], c.filled())
                }))?;
                frame_box(&bar, (0.0, 1.0), vr)?;
            }
        }
        Ok(())
    }
}

/// Lower and upper cell edges from strictly increasing centres (midpoints between
/// neighbours, half a spacing beyond the ends; a single cell is one unit wide).
pub(crate) fn cell_edges(c: &[f64]) -> (Vec<f64>, Vec<f64>) {
    // Half-values throughout, and outer edges held to the finite floats: centres near
    // `f64::MAX` give finite edges.
    let finite = |v: f64| v.clamp(-f64::MAX, f64::MAX);
    let n = c.len();
    if n == 1 {
        let half = if c[0].abs() > 0.0 {
            0.05 * c[0].abs()
        } else {
            0.5
        };
        return (vec![finite(c[0] - half)], vec![finite(c[0] + half)]);
    }
    let mid: Vec<f64> = c.windows(2).map(|w| 0.5 * w[0] + 0.5 * w[1]).collect();
    let mut lo = Vec::with_capacity(n);
    let mut hi = Vec::with_capacity(n);
    for i in 0..n {
        lo.push(if i == 0 {
            finite(c[0] - (mid[0] - c[0]))
        } else {
            mid[i - 1]
        });
        hi.push(if i == n - 1 {
            finite(c[n - 1] + (c[n - 1] - mid[n - 2]))
        } else {
            mid[i]
        });
    }
    (lo, hi)
}

/// How many vertical ticks suit a panel of height `h`.
fn y_tick_count(th: &Theme, h: u32) -> usize {
    ((f64::from(h) - 4.0 * th.tick) / (3.2 * th.tick)).clamp(2.0, 10.0) as usize
}

/// Width of the vertical label area: widest tick label, gap, rotated axis label.
fn y_area_width(th: &Theme, yr: (f64, f64), h: u32, labelled: bool) -> u32 {
    let fy = TickFormat::new(yr.0, yr.1, y_tick_count(th, h));
    let desc = if labelled { 1.45 * th.label } else { 0.0 };
    (fy.max_chars(yr.0, yr.1) as f64 * 0.56 * th.tick + 1.0 * th.tick + desc) as u32
}

/// Horizontal and vertical axis ranges.
pub(crate) type Ranges = ((f64, f64), (f64, f64));

type Chart<'b, DB> = ChartContext<'b, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A thin black box around the plotting area.
fn frame_box<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<(), DrawError> {
    chart.plotting_area().draw(&PathElement::new(
        vec![
            (xr.0, yr.0),
            (xr.1, yr.0),
            (xr.1, yr.1),
            (xr.0, yr.1),
            (xr.0, yr.0),
        ],
        BLACK.stroke_width(1),
    ))?;
    Ok(())
}

/// Axes, ticks and labels sized for an area.
struct Frame<'b, 'c, DB: DrawingBackend> {
    area: &'b DrawingArea<DB, Shift>,
    axes: &'c Axes,
    th: &'c Theme,
    xr: (f64, f64),
    yr: (f64, f64),
    show_x_label: bool,
    min_y_area: u32,
    grid: bool,
}

impl<'b, 'c, DB: DrawingBackend> Frame<'b, 'c, DB> {
    fn new(
        area: &'b DrawingArea<DB, Shift>,
        axes: &'c Axes,
        th: &'c Theme,
        xr: (f64, f64),
        yr: (f64, f64),
        show_x_label: bool,
        min_y_area: u32,
    ) -> Self {
        Frame {
            area,
            axes,
            th,
            xr,
            yr,
            show_x_label,
            min_y_area,
            grid: true,
        }
    }

    fn top_margin(&self) -> u32 {
        (0.9 * self.th.tick) as u32
    }

    fn x_area(&self) -> u32 {
        let desc = if self.show_x_label && !self.axes.x_label.is_empty() {
            1.6 * self.th.label
        } else {
            0.0
        };
        (2.0 * self.th.tick + desc) as u32
    }

    fn build(self) -> Result<Chart<'b, DB>, DrawError> {
        let th = self.th;
        let (aw, ah) = self.area.dim_in_pixel();
        let y_ticks = y_tick_count(th, ah);
        let fy = TickFormat::new(self.yr.0, self.yr.1, y_ticks);
        let y_area =
            y_area_width(th, self.yr, ah, !self.axes.y_label.is_empty()).max(self.min_y_area);
        let right = (1.6 * th.tick) as u32;
        let plot_w = aw as f64 - y_area as f64 - right as f64;
        let mut x_ticks = 10usize;
        let mut fx = TickFormat::new(self.xr.0, self.xr.1, x_ticks);
        for _ in 0..2 {
            let w = fx.max_chars(self.xr.0, self.xr.1) as f64 * 0.62 * th.tick + 2.5 * th.tick;
            x_ticks = ((plot_w / w).floor() as usize).clamp(2, 10);
            fx = TickFormat::new(self.xr.0, self.xr.1, x_ticks);
        }
        let mut chart = ChartBuilder::on(self.area)
            .margin_top(self.top_margin())
            .margin_right(right)
            .margin_left((0.3 * th.tick) as u32)
            .x_label_area_size(self.x_area())
            .y_label_area_size(y_area)
            .build_cartesian_2d(self.xr.0..self.xr.1, self.yr.0..self.yr.1)?;
        let x_fmt = |v: &f64| fx.label(*v);
        let y_fmt = |v: &f64| fy.label(*v);
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(x_ticks)
            .y_labels(y_ticks)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style((FAMILY, th.tick))
            .axis_desc_style((FAMILY, th.label))
            .axis_style(BLACK.stroke_width(1))
            .light_line_style(TRANSPARENT)
            .bold_line_style(GRID.stroke_width(1));
        if self.show_x_label {
            mesh.x_desc(self.axes.x_label.as_str());
        }
        if !self.axes.y_label.is_empty() {
            mesh.y_desc(self.axes.y_label.as_str());
        }
        if !self.grid {
            mesh.disable_mesh();
        }
        mesh.draw()?;
        Ok(chart)
    }
}

/// A drawing failure without the output path (added by the caller).
#[derive(Debug)]
pub(crate) enum DrawError {
    Plot(PlotError),
    Backend(String),
}

impl From<PlotError> for DrawError {
    fn from(e: PlotError) -> Self {
        DrawError::Plot(e)
    }
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawError::Backend(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn edges_of_cells() {
        let (lo, hi) = cell_edges(&[0.0, 1.0, 3.0]);
        assert_relative_eq!(lo[0], -0.5);
        assert_relative_eq!(hi[0], 0.5);
        assert_relative_eq!(lo[2], 2.0);
        assert_relative_eq!(hi[2], 4.0);
        let (lo, hi) = cell_edges(&[0.0]);
        assert!(lo[0] < 0.0 && hi[0] > 0.0);
    }

    #[test]
    fn edges_of_cells_near_the_largest_float_are_finite() {
        let m = f64::MAX;
        for c in [
            vec![m],
            vec![-m],
            vec![-m, m],
            vec![1e308, m],
            vec![-m, 0.0, m],
        ] {
            let (lo, hi) = cell_edges(&c);
            for (i, v) in c.iter().enumerate() {
                assert!(
                    lo[i].is_finite() && hi[i].is_finite(),
                    "{c:?}: {lo:?} {hi:?}"
                );
                assert!(lo[i] <= *v && *v <= hi[i], "{c:?}: {lo:?} {hi:?}");
            }
        }
    }
}

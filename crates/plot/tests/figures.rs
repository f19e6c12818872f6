//! Every figure kind writes a valid PNG and SVG of the requested size; errors are typed.

use std::path::{Path, PathBuf};

use ridechaos_plot::*;

const W: u32 = 640;
const H: u32 = 480;

fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).expect("read png");
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "PNG signature of {path:?}"
    );
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk of {path:?}");
    let be = |o: usize| u32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    (be(16), be(20))
}

fn check_svg(path: &Path, size: (u32, u32), title: &str) {
    let text = std::fs::read_to_string(path).expect("read svg");
    assert!(text.starts_with("<svg"), "{path:?} starts with <svg");
    assert!(
        text.trim_end().ends_with("</svg>"),
        "{path:?} ends with </svg>"
    );
    assert!(text.contains(&format!("width=\"{}\"", size.0)));
    assert!(text.contains(&format!("height=\"{}\"", size.1)));
    assert!(text.contains(title), "title {title:?} in {path:?}");
    // XML-ish: tags balance for the elements plotters writes.
    assert_eq!(
        text.matches("<text").count(),
        text.matches("</text>").count()
    );
}

/// Draws `figure` to PNG and SVG and checks both files.
fn both(
    name: &str,
    title: &str,
    size: (u32, u32),
    figure: impl Fn(&FigureSpec) -> Result<FigureInfo, PlotError>,
) {
    let dir = tempfile::tempdir().expect("tempdir");
    for ext in ["png", "svg"] {
        let path: PathBuf = dir.path().join(format!("{name}.{ext}"));
        let spec = FigureSpec::new(&path, title, "t (s)", "z (m)").with_size(size.0, size.1);
        let info = figure(&spec).unwrap_or_else(|e| panic!("{name}.{ext}: {e}"));
        assert_eq!(info.path, path);
        assert_eq!(info.size, size);
        match ext {
            "png" => {
                assert_eq!(info.format, Format::Png);
                assert_eq!(png_size(&path), size, "{name}.png size");
            }
            _ => {
                assert_eq!(info.format, Format::Svg);
                check_svg(&path, size, title);
            }
        }
    }
}

fn sine(n: usize, dt: f64, f: f64) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let x = t
        .iter()
        .map(|t| 0.02 * (2.0 * std::f64::consts::PI * f * t).sin())
        .collect();
    (t, x)
}

#[test]
fn time_series_shared_and_stacked() {
    let (t, x) = sine(3000, 0.002, 3.2);
    let y: Vec<f64> = x.iter().map(|v| 0.5 * v).collect();
    let curves = [Curve::new("z_b (m)", &t, &x), Curve::new("z_s (m)", &t, &y)];
    both("ts", "Time series title", (W, H), |s| {
        time_series(s, &curves, Layout::Shared)
    });
    both("tss", "Stacked series title", (W, H), |s| {
        time_series(s, &curves, Layout::Stacked)
    });
}

#[test]
fn phase_portrait_and_poincare() {
    let (t, x) = sine(2000, 0.002, 3.2);
    let v: Vec<f64> = t
        .iter()
        .map(|t| (2.0 * std::f64::consts::PI * 3.2 * t).cos())
        .collect();
    both("pp", "Phase title", (W, H), |s| phase_portrait(s, &x, &v));
    both("pm1", "Section of one point", (W, H), |s| {
        poincare_map(s, &[0.01], &[0.2])
    });
    both("pm", "Section title", (W, H), |s| poincare_map(s, &x, &v));
}

#[test]
fn spectrum_with_markers() {
    let f: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
    let db: Vec<f64> = f.iter().map(|f| -40.0 - (f - 3.2f64).abs()).collect();
    let markers = [
        VLine::new(3.2, "f"),
        VLine::new(6.4, "2f"),
        VLine::new(99.0, "outside"),
    ];
    both("ps", "Spectrum title", (W, H), |s| {
        power_spectrum(s, &[Curve::new("z_b", &f, &db)], &markers)
    });
}

#[test]
fn bifurcation_density_panels() {
    let n = 50_000;
    let p: Vec<f64> = (0..n).map(|i| (i / 100) as f64).collect();
    let v: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1000) as f64 * 1e-3).collect();
    let panels = [
        DensityPanel {
            y_label: "z_b (m)",
            x: &p,
            y: &v,
        },
        DensityPanel {
            y_label: "z_s (m)",
            x: &p,
            y: &v,
        },
        DensityPanel {
            y_label: "z_c (m)",
            x: &p,
            y: &v,
        },
    ];
    both("bd", "Bifurcation title", (800, 600), |s| {
        bifurcation(s, &panels, 2, Colormap::Grey)
    });
    both("bd1", "One panel", (W, H), |s| {
        bifurcation(s, &panels[..1], 1, Colormap::ViridisReversed)
    });
}

#[test]
fn frequency_response_with_jumps() {
    let f: Vec<f64> = (0..500).map(|i| 0.01 + i as f64 * 0.02).collect();
    let up: Vec<f64> = f
        .iter()
        .map(|f| if *f < 4.0 { 0.02 + f * 0.01 } else { 0.01 })
        .collect();
    let fd: Vec<f64> = f.iter().rev().copied().collect();
    let down: Vec<f64> = fd
        .iter()
        .map(|f| if *f < 3.0 { 0.02 + f * 0.01 } else { 0.01 })
        .collect();
    let up_jumps = [Jump {
        x: 4.0,
        from: 0.06,
        to: 0.01,
    }];
    let down_jumps = [Jump {
        x: 3.0,
        from: 0.01,
        to: 0.05,
    }];
    let response = FrequencyResponse {
        up: Some(Curve::new("", &f, &up)),
        down: Some(Curve::new("", &fd, &down)),
        up_jumps: &up_jumps,
        down_jumps: &down_jumps,
    };
    both("fr", "Frequency response title", (W, H), |s| {
        frequency_response(s, &response)
    });
}

#[test]
fn lyapunov_and_autocorrelation() {
    let t: Vec<f64> = (1..1000).map(|i| i as f64 * 0.1).collect();
    let l1: Vec<f64> = t.iter().map(|t| 0.5 + 1.0 / t).collect();
    let l2: Vec<f64> = t.iter().map(|t| 0.45 + 2.0 / t).collect();
    both("ly", "Lyapunov title", (W, H), |s| {
        lyapunov(
            s,
            &[
                Curve::new("tangent", &t, &l1),
                Curve::new("two trajectories", &t, &l2),
            ],
        )
    });
    let r: Vec<f64> = t.iter().map(|t| (-t / 5.0).exp() * t.cos()).collect();
    both("ac", "Autocorrelation title", (W, H), |s| {
        autocorrelation(s, &[Curve::new("z_b", &t, &r)])
    });
}

#[test]
fn modes_three_panels() {
    let (t, x) = sine(1000, 0.005, 3.2);
    let p: Vec<f64> = x.iter().map(|v| v * 0.1).collect();
    let r: Vec<f64> = x.iter().map(|v| v * 0.01).collect();
    both("md", "Modes title", (W, 600), |s| {
        modes(
            s,
            &t,
            [("heave (m)", &x), ("pitch (rad)", &p), ("roll (rad)", &r)],
        )
    });
}

#[test]
fn heatmaps_categorical_and_continuous() {
    let x: Vec<f64> = (0..20).map(|i| i as f64 * 18.0).collect();
    let y: Vec<f64> = (0..10).map(|i| 0.01 * (i + 1) as f64).collect();
    let cells: Vec<usize> = (0..200).map(|k| k % 4).collect(); // 3 = no data
    let categories = [
        Category {
            name: "periodic",
            colour: PALETTE[0],
        },
        Category {
            name: "quasi-periodic",
            colour: PALETTE[2],
        },
        Category {
            name: "chaotic",
            colour: PALETTE[1],
        },
    ];
    let map = Heatmap {
        x: &x,
        y: &y,
        values: HeatmapValues::Categorical {
            cells: &cells,
            categories: &categories,
        },
    };
    both("hc", "Verdict map title", (W, H), |s| heatmap(s, &map));
    let values: Vec<f64> = (0..200)
        .map(|k| {
            if k == 7 {
                f64::NAN
            } else {
                k as f64 * 0.01 - 0.5
            }
        })
        .collect();
    let map = Heatmap {
        x: &x,
        y: &y,
        values: HeatmapValues::Continuous {
            cells: &values,
            label: "λ (1/s)",
            colormap: Colormap::Viridis,
        },
    };
    both("hv", "Value map title", (W, H), |s| heatmap(s, &map));
}

#[test]
fn four_panel_and_multi_panel() {
    let (t, x) = sine(2000, 0.002, 3.2);
    let v: Vec<f64> = x.iter().rev().copied().collect();
    let f: Vec<f64> = (0..500).map(|i| i as f64 * 0.02).collect();
    let db: Vec<f64> = f.iter().map(|f| -30.0 - f).collect();
    let markers = [VLine::new(3.2, "f")];
    let data = FourPanel {
        name: "z_b",
        unit: "m",
        t: &t,
        x: &x,
        x_dot: &v,
        freq: &f,
        power_db: &db,
        spectrum_markers: &markers,
        section_x: &x[..50],
        section_x_dot: &v[..50],
    };
    both("fp", "Four panel title", (900, 700), |s| {
        four_panel(s, &data)
    });
    let panels = [
        Panel::time_series(Axes::new("a", "t (s)", "z (m)"), &[Curve::new("", &t, &x)]),
        Panel::poincare(Axes::new("b", "z (m)", "v (m/s)"), &x, &v),
        Panel::density(Axes::new("c", "p (-)", "z (m)"), &t, &x, Colormap::Grey),
    ];
    both("mp", "Multi panel title", (900, 400), |s| {
        multi_panel(s, 3, &panels)
    });
}

#[test]
fn robust_ranges_constant_and_non_finite_data() {
    let t = [0.0, 1.0, 2.0, 3.0, 4.0];
    let constant = [0.5; 5];
    let zeros = [0.0; 5];
    let gaps = [1.0, f64::NAN, 2.0, f64::INFINITY, 3.0];
    both("c1", "Constant", (W, H), |s| {
        time_series(s, &[Curve::new("", &t, &constant)], Layout::Shared)
    });
    both("c0", "Zeros", (W, H), |s| poincare_map(s, &zeros, &zeros));
    let dir = tempfile::tempdir().unwrap();
    let spec = FigureSpec::new(dir.path().join("g.png"), "Gaps", "t (s)", "z (m)").with_size(W, H);
    let info = time_series(&spec, &[Curve::new("", &t, &gaps)], Layout::Shared).unwrap();
    assert_eq!(info.points, 3);
    assert_eq!(info.skipped_non_finite, 2);
    let tiny = [1.0, 1.0 + 1e-15, 1.0, 1.0 + 2e-15, 1.0];
    let info = time_series(&spec, &[Curve::new("", &t, &tiny)], Layout::Shared).unwrap();
    assert_eq!(info.skipped_non_finite, 0);
    let fixed = spec.clone().with_y_range(0.0, 2.5);
    assert!(time_series(&fixed, &[Curve::new("", &t, &gaps)], Layout::Shared).is_ok());
}

#[test]
fn data_near_the_largest_float_is_drawn() {
    // A sweep of a single parameter value near f64::MAX, and one across the whole range:
    // the axis ranges computed from them must stay finite (their sums overflowed once).
    let m = f64::MAX;
    for x in [vec![1.7e308; 3], vec![-m, 0.0, m], vec![m; 3]] {
        let y = [0.1, 0.2, 0.3];
        let panel = [DensityPanel {
            y_label: "z_s (m)",
            x: &x,
            y: &y,
        }];
        both("bx", "Extreme sweep", (W, H), |s| {
            bifurcation(s, &panel, 1, Colormap::Grey)
        });
        both("px", "Extreme section", (W, H), |s| poincare_map(s, &x, &x));
    }
    for x in [vec![1e308, 1.5e308, m], vec![-m, 0.0, m]] {
        let cells = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
        let map = Heatmap {
            x: &x,
            y: &x,
            values: HeatmapValues::Continuous {
                cells: &cells,
                label: "λ (1/s)",
                colormap: Colormap::Viridis,
            },
        };
        both("hx", "Extreme map", (W, H), |s| heatmap(s, &map));
    }
}

#[test]
fn errors() {
    let dir = tempfile::tempdir().unwrap();
    let t = [0.0, 1.0];
    let x = [0.0, 1.0];
    let spec = |name: &str| FigureSpec::new(dir.path().join(name), "E", "t (s)", "z (m)");

    let e = poincare_map(&spec("a.pdf"), &x, &x).unwrap_err();
    assert!(
        matches!(e, PlotError::UnsupportedExtension { ref extension, .. } if extension == "pdf"),
        "{e}"
    );
    let e = poincare_map(&spec("noext"), &x, &x).unwrap_err();
    assert!(matches!(e, PlotError::UnsupportedExtension { .. }));

    let e = poincare_map(&spec("a.png"), &[], &[]).unwrap_err();
    assert!(matches!(e, PlotError::EmptyData { .. }), "{e}");
    let e = time_series(&spec("a.png"), &[], Layout::Shared).unwrap_err();
    assert!(matches!(e, PlotError::EmptyData { .. }), "{e}");
    let e = bifurcation(&spec("a.svg"), &[], 1, Colormap::Grey).unwrap_err();
    assert!(matches!(e, PlotError::EmptyData { .. }), "{e}");
    let e = frequency_response(&spec("a.png"), &FrequencyResponse::default()).unwrap_err();
    assert!(matches!(e, PlotError::EmptyData { .. }), "{e}");
    assert!(
        !dir.path().join("a.png").exists(),
        "no file is left behind by invalid data"
    );

    let nan = [f64::NAN, f64::NAN];
    let e = lyapunov(&spec("a.png"), &[Curve::new("l", &t, &nan)]).unwrap_err();
    assert!(
        matches!(e, PlotError::NonFiniteData { count: 2, .. }),
        "{e}"
    );

    let e = phase_portrait(&spec("a.png"), &x, &[1.0]).unwrap_err();
    assert!(
        matches!(
            e,
            PlotError::LengthMismatch {
                x_len: 2,
                y_len: 1,
                ..
            }
        ),
        "{e}"
    );

    let e = poincare_map(&spec("a.png").with_size(50, 50), &x, &x).unwrap_err();
    assert!(matches!(e, PlotError::SizeTooSmall { .. }), "{e}");

    let e = poincare_map(&spec("a.png").with_x_range(1.0, 1.0), &x, &x).unwrap_err();
    assert!(matches!(e, PlotError::InvalidOption { .. }), "{e}");

    let missing = FigureSpec::new(dir.path().join("no/such/dir/a.png"), "E", "", "");
    let e = poincare_map(&missing, &x, &x).unwrap_err();
    assert!(
        matches!(e, PlotError::Io { ref path, .. } if path.ends_with("no/such/dir/a.png")),
        "{e}"
    );
    let missing = FigureSpec::new(dir.path().join("no/such/dir/a.svg"), "E", "", "");
    assert!(matches!(
        poincare_map(&missing, &x, &x),
        Err(PlotError::Io { .. })
    ));
}

#[test]
fn density_grid_bins_known_points() {
    // 4 x 2 grid over x in [0, 4], y in [0, 2]; rows counted from the top.
    let x = [0.5, 0.5, 3.9, 4.0, 1.5, 2.0, -1.0, 0.1, f64::NAN];
    let y = [0.5, 0.6, 1.9, 2.0, 1.5, 1.0, 0.5, 9.0, 0.5];
    let g = DensityGrid::bin(&x, &y, (0.0, 4.0), (0.0, 2.0), 4, 2).unwrap();
    assert_eq!(
        g.count(0, 1),
        2,
        "(0.5, 0.5) and (0.5, 0.6): left column, bottom row"
    );
    assert_eq!(
        g.count(3, 0),
        2,
        "(3.9, 1.9) and the upper corner (4, 2): last cell"
    );
    assert_eq!(g.count(1, 0), 1, "(1.5, 1.5)");
    assert_eq!(g.count(2, 0), 1, "(2, 1) lies on both lower cell edges");
    assert_eq!(g.binned(), 6);
    assert_eq!(g.outside, 2);
    assert_eq!(g.non_finite, 1);
    assert_eq!(g.max_count(), 2);
    assert_eq!(g.counts.len(), 8);
    assert_eq!(g.to_rgb(Colormap::Grey).len(), 8 * 3);
    assert!(DensityGrid::bin(&x, &y[..3], (0.0, 1.0), (0.0, 1.0), 2, 2).is_err());
    assert!(DensityGrid::bin(&x, &y, (1.0, 1.0), (0.0, 1.0), 2, 2).is_err());
}

#[test]
fn million_point_raster_is_fast() {
    let n = 1_000_000;
    let p: Vec<f64> = (0..n).map(|i| (i / 500) as f64 * 1e-3).collect();
    let v: Vec<f64> = (0..n)
        .map(|i| ((i as u64 * 2_654_435_761) % 10_007) as f64)
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let spec = FigureSpec::new(dir.path().join("b.png"), "Million", "p (-)", "");
    let start = std::time::Instant::now();
    let info = bifurcation(
        &spec,
        &[DensityPanel {
            y_label: "z (m)",
            x: &p,
            y: &v,
        }],
        1,
        Colormap::Grey,
    )
    .unwrap();
    let elapsed = start.elapsed();
    assert_eq!(info.points, n);
    assert_eq!(png_size(&info.path), FigureSpec::DEFAULT_SIZE);
    // Generous in debug builds; about 0.05 s in release.
    assert!(elapsed.as_secs_f64() < 5.0, "{elapsed:?}");
}

#[test]
fn output_is_deterministic() {
    let (t, x) = sine(500, 0.01, 1.0);
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = Vec::new();
    for name in ["a.svg", "b.svg"] {
        let spec = FigureSpec::new(dir.path().join(name), "Same", "t (s)", "z (m)");
        time_series(&spec, &[Curve::new("z", &t, &x)], Layout::Shared).unwrap();
        bytes.push(std::fs::read(dir.path().join(name)).unwrap());
    }
    assert_eq!(bytes[0], bytes[1]);
}

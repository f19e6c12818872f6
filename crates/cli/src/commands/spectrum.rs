//! `ridechaos spectrum`: power spectrum of one coordinate over the kept window.

use anyhow::Result;
use clap::{Args, ValueEnum};
use ridechaos_core::analysis::classify::SIGNIFICANT_LINE_POWER;
use ridechaos_core::analysis::lines::{find_lines, LineParams};
use ridechaos_core::analysis::spectrum::{periodogram, welch, PeriodogramParams, WelchParams};
use ridechaos_core::Linearized;
use ridechaos_plot::{power_spectrum, Curve, FigureSpec, VLine};
use serde_json::json;

use crate::args::SimArgs;
use crate::args::{FigureArgs, SystemArgs};
use crate::bad_input;
use ridechaos::limits::{check_kept, check_samples_per_period, check_series_work, Need};
use ridechaos::output::Output;
use ridechaos::system::{with_system, Analysis, Model};

/// Spectral estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// One Hann-windowed periodogram over the whole kept window.
    Periodogram,
    /// Welch's average of Hann-windowed segments with 50 % overlap (see --segment).
    Welch,
}

/// Options of `spectrum`.
///
/// `spectrum.csv` holds the one-sided power spectral density of --coord, mean removed,
/// normalised so that `df * sum PSD` is the window-weighted mean square (`unit^2`), in dB
/// relative to 1 unit^2/Hz: `power_db = 10 log10(PSD / (1 unit^2/Hz))`. The series is the
/// kept window sampled --samples-per-period times per period (a whole number of periods,
/// so the forcing frequency falls on a bin).
#[derive(Debug, Args)]
pub struct SpectrumArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub system: SystemArgs,
    /// Coordinate analysed [default: z_s for the vehicle, the first state otherwise].
    #[arg(long, value_name = "NAME")]
    pub coord: Option<String>,
    /// Spectral estimator.
    #[arg(long, value_enum, default_value_t = Method::Periodogram)]
    pub method: Method,
    /// Welch segment length in samples [default: 32 periods of samples].
    #[arg(long, value_name = "N")]
    pub segment: Option<usize>,
    /// Samples per period of the analysed series (Nyquist frequency N/2 per period).
    #[arg(long, value_name = "N", default_value_t = 64)]
    pub samples_per_period: u64,
    /// Upper end of the figure's frequency axis in Hz [default: 8.5 times the forcing
    /// frequency, the Nyquist frequency for an autonomous system]; the CSV holds every bin.
    #[arg(long, value_name = "HZ")]
    pub figure_max_hz: Option<f64>,
    #[command(flatten)]
    pub figure: FigureArgs,
}

pub fn run(args: &SpectrumArgs) -> Result<()> {
    with_system(&args.sim.options(), args.system.system, Spectrum(args))
}

struct Spectrum<'a>(&'a SpectrumArgs);

/// Marker labels for the forcing frequency and its multiples.
const MULTIPLES: [&str; 8] = ["f", "2f", "3f", "4f", "5f", "6f", "7f", "8f"];

impl Analysis for Spectrum<'_> {
    type Output = ();

    fn run<S: Linearized<N>, const N: usize, const M: usize>(
        self,
        model: Model<S, N>,
    ) -> Result<()> {
        let args = self.0;
        let coord = model.coord(args.coord.as_deref())?;
        let spp = args.samples_per_period;
        check_samples_per_period(spp, 2)?;
        check_kept(model.setup.periods, &[Need::one_period("a spectrum")])?;
        check_series_work(
            &model.setup,
            model.period(),
            spp,
            N,
            1.0,
            &format!("--samples-per-period {spp}"),
        )?;
        if let Some(hz) = args.figure_max_hz {
            if !(hz.is_finite() && hz > 0.0) {
                return Err(bad_input(format!("--figure-max-hz {hz}: must be positive")));
            }
        }
        let samples = (model.setup.periods * spp) as usize;
        let segment = match args.method {
            Method::Periodogram => samples,
            Method::Welch => args.segment.unwrap_or((32 * spp) as usize).min(samples),
        };
        if segment < 16 {
            return Err(bad_input(format!(
                "the spectrum needs at least 16 samples (have {segment}): raise --periods, --samples-per-period or --segment"
            )));
        }
        let output = Output::begin_for(&args.sim.options(), "spectrum")?;
        let (trajectory, contact) = model.simulate_with_contact(&model.window(spp));
        let trajectory = trajectory?;
        super::refuse_at_rest("spectrum", &model.names[coord], &trajectory, coord)?;
        // The last sample repeats the phase of the first: a whole number of periods.
        let series: Vec<f64> = trajectory.states[..samples]
            .iter()
            .map(|y| y[coord])
            .collect();
        let dt = trajectory.period / spp as f64;
        let spectrum = match args.method {
            Method::Periodogram => periodogram(&series, dt, &PeriodogramParams::default())?,
            Method::Welch => welch(&series, dt, &WelchParams::new(segment))?,
        };
        let power_db = spectrum.psd_db();
        let header = vec!["freq_hz".to_string(), "power_db".to_string()];
        let rows: Vec<Vec<f64>> = spectrum
            .freq_hz
            .iter()
            .zip(&power_db)
            .map(|(f, p)| vec![*f, *p])
            .collect();
        output.write_csv("spectrum.csv", &header, &rows)?;

        let forcing = model.forcing_hz();
        let nyquist = 0.5 / dt;
        if let Some(path) = args.figure.path(&output, "spectrum")? {
            let max_hz = args
                .figure_max_hz
                .unwrap_or_else(|| forcing.map_or(nyquist, |f| 8.5 * f))
                .min(nyquist);
            let shown = spectrum.freq_hz.partition_point(|&f| f <= max_hz).max(2);
            let markers: Vec<VLine<'_>> = match forcing {
                Some(f) => MULTIPLES
                    .iter()
                    .enumerate()
                    .map(|(k, label)| VLine::new((k + 1) as f64 * f, label))
                    .filter(|m| m.x < 0.98 * max_hz)
                    .collect(),
                None => Vec::new(),
            };
            let reference = match model.unit(coord) {
                Some(unit) => format!("1 {unit}²/Hz"),
                None => "1/Hz".to_string(),
            };
            let title = format!(
                "Power spectrum of {} ({}, {} samples)",
                model.names[coord],
                match args.method {
                    Method::Periodogram => "Hann periodogram".to_string(),
                    Method::Welch => format!("Welch, segments of {segment}"),
                },
                samples
            );
            let spec = FigureSpec::new(path, title, "f (Hz)", format!("PSD (dB re {reference})"));
            power_spectrum(
                &spec,
                &[Curve::new(
                    &model.names[coord],
                    &spectrum.freq_hz[..shown],
                    &power_db[..shown],
                )],
                &markers,
            )?;
        }

        let peak = spectrum.peak();
        let (lines, broadband, line_freqs) = match find_lines(&spectrum, &LineParams::default()) {
            Ok(found) => {
                let significant: Vec<f64> = found
                    .lines
                    .iter()
                    .filter(|l| l.power >= SIGNIFICANT_LINE_POWER * found.total_power)
                    .map(|l| l.freq_hz)
                    .collect();
                (
                    Some(significant.len()),
                    Some(found.broadband_fraction),
                    significant,
                )
            }
            Err(_) => (None, None, Vec::new()),
        };
        let elapsed = output.elapsed_s();
        let path = model.commit(
            output,
            json!({
                "command": "spectrum",
                "columns": header,
                "coord": model.names[coord],
                "method": match args.method { Method::Periodogram => "periodogram", Method::Welch => "welch" },
                "segment_len": segment,
                "samples_per_period": spp,
                "resolution_hz": spectrum.resolution_hz,
                "figure": args.figure.name("spectrum"),
            }),
        )?;
        if model.setup.json {
            super::print_json_with_contact(
                &model,
                json!({
                    "peak_hz": peak.map(|p| p.freq_hz),
                    "peak_power_db": peak.map(|p| 10.0 * p.psd.log10()),
                    "significant_lines": lines,
                    "line_frequencies_hz": line_freqs,
                    "broadband_fraction": broadband,
                    "forcing_hz": forcing,
                    "resolution_hz": spectrum.resolution_hz,
                    "out": path,
                    "elapsed_s": elapsed,
                }),
                contact.as_ref(),
            );
        } else {
            eprintln!(
                "peak at {} Hz, {} significant lines, broadband fraction {}; wrote {}",
                peak.map_or("?".into(), |p| format!("{:.4}", p.freq_hz)),
                lines.map_or("?".into(), |n| n.to_string()),
                broadband.map_or("?".into(), |b| format!("{b:.3}")),
                path.display()
            );
            super::print_contact(contact.as_ref());
        }
        Ok(())
    }
}

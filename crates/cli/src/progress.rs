//! Progress on stderr for long work: shown only when stderr is a terminal and `--json` is not
//! given, so that nothing but the JSON summary ever reaches stdout and logs stay clean; and
//! the message of a sweep that stopped early.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};
use ridechaos::sweep::staged::Watch;
use ridechaos_io::Staging;
use serde_json::json;

/// A progress bar (known total) or spinner (unknown total), or nothing when not shown.
pub struct Progress(Option<ProgressBar>);

/// Whether progress may be shown.
fn shown(json: bool) -> bool {
    !json && std::io::stderr().is_terminal()
}

impl Progress {
    /// A bar of `total` units (`unit`, e.g. "periods"), `done` of them already done.
    pub fn bar(total: u64, done: u64, unit: &str, json: bool) -> Progress {
        if !shown(json) || total == 0 {
            return Progress(None);
        }
        let bar = ProgressBar::new(total);
        let template =
            format!("{{bar:40}} {{pos}}/{{len}} {unit}  {{elapsed_precise}} elapsed, ETA {{eta}}");
        let style = ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_position(done);
        bar.reset_eta();
        Progress(Some(bar))
    }

    /// A spinner with `message` and the elapsed time, for work of unknown length.
    pub fn spinner(message: &str, json: bool) -> Progress {
        if !shown(json) {
            return Progress(None);
        }
        let bar = ProgressBar::new_spinner();
        let style = ProgressStyle::with_template("{spinner} {msg}  {elapsed_precise} elapsed")
            .unwrap_or_else(|_| ProgressStyle::default_spinner());
        bar.set_style(style);
        bar.set_message(message.to_string());
        bar.enable_steady_tick(Duration::from_millis(200));
        Progress(Some(bar))
    }

    /// Sets the units done.
    pub fn set(&self, done: u64) {
        if let Some(bar) = &self.0 {
            bar.set_position(done);
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

/// A progress bar with ETA on stderr, shown only on a terminal and without `--json`.
pub struct Bar(Option<indicatif::ProgressBar>);

impl Bar {
    /// A bar for `total` points of which `done` are already recorded.
    pub fn new(total: usize, done: usize, json: bool) -> Bar {
        if json || !std::io::stderr().is_terminal() || total == 0 {
            return Bar(None);
        }
        let bar = indicatif::ProgressBar::new(total as u64);
        let style = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} points  {elapsed_precise} elapsed, ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_position(done as u64);
        bar.reset_eta();
        Bar(Some(bar))
    }

    /// One more point recorded.
    pub fn inc(&self) {
        if let Some(bar) = &self.0 {
            bar.inc(1);
        }
    }

    /// Remove the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}

/// A [`Bar`] of a staged sweep, shown once the run starts.
pub struct BarWatch {
    json: bool,
    bar: Bar,
}

impl BarWatch {
    /// Nothing shown yet; with `json` nothing ever is.
    pub fn new(json: bool) -> BarWatch {
        BarWatch {
            json,
            bar: Bar(None),
        }
    }
}

impl Watch for BarWatch {
    fn start(&mut self, total: usize, done: usize) {
        self.bar = Bar::new(total, done, self.json);
    }
    fn point_done(&mut self) {
        self.bar.inc();
    }
    fn finish(&mut self) {
        self.bar.finish();
    }
}

/// A [`Progress`] bar of the forcing periods a simulation has integrated.
pub struct PeriodsWatch {
    json: bool,
    bar: Progress,
}

impl PeriodsWatch {
    /// Nothing shown yet; with `json` nothing ever is.
    pub fn new(json: bool) -> PeriodsWatch {
        PeriodsWatch {
            json,
            bar: Progress(None),
        }
    }
}

impl Watch for PeriodsWatch {
    fn start(&mut self, total: usize, done: usize) {
        self.bar = Progress::bar(total as u64, done as u64, "periods", self.json);
    }
    fn reached(&mut self, done: usize) {
        self.bar.set(done as u64);
    }
    fn finish(&mut self) {
        self.bar.finish();
    }
}

/// Tell the user (stderr, or JSON on stdout) that the run stopped before the end.
pub fn report_stopped(staging: &Staging, completed: usize, total: usize, json: bool) {
    let path = staging.path().display().to_string();
    if json {
        crate::commands::print_json(&json!({
            "finished": false,
            "completed": completed,
            "total": total,
            "staging": path,
            "elapsed_s": staging.elapsed_s(),
        }));
    } else {
        eprintln!(
            "stopped after {completed} of {total} points; the staging folder {path} holds \
             them: rerun with --resume to finish"
        );
    }
}

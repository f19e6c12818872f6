//! Progress of long sweeps on a terminal, and the message of a run that stopped early.

use std::io::IsTerminal;

use ridechaos_io::Staging;
use serde_json::json;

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

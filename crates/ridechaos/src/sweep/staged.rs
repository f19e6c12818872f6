//! A sweep run through its staging folder: open the folder (or find the sweep already
//! finished), stream every point's rows into it with progress told to a [`Watch`], then
//! assemble the files, summarise them and commit the folder with its manifest. The
//! bifurcation and map sweeps, verdicts and ride metrics alike, run this way.

use std::ffi::OsString;
use std::fmt::Display;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};
use ridechaos_core::sweep::{Cell, MapSweep, Point, PointTask, RunControl, Sweep, SweepReport};
use ridechaos_io::{FileSpec, ManifestInfo, PartSink, Replace, Rows, Staging};
use serde_json::Value;

/// Told how a run advances, so that a caller can show progress (the library draws nothing);
/// also told by [`crate::simulate::run`] the periods integrated.
pub trait Watch {
    /// The run starts: `total` points, of which `done` were recorded by an earlier run.
    fn start(&mut self, total: usize, done: usize) {
        let _ = (total, done);
    }
    /// One more point is recorded.
    fn point_done(&mut self) {}
    /// `done` units of the total are done (a run counted in other units than points, e.g.
    /// the forcing periods of a simulation).
    fn reached(&mut self, done: usize) {
        let _ = done;
    }
    /// The run ended (finished or stopped).
    fn finish(&mut self) {}
}

/// No progress shown.
impl Watch for () {}

/// Where a sweep's output folder stands before its run.
pub enum Opened {
    /// The staging folder to run in.
    Staging(Staging),
    /// `resume` was asked and `out` already holds this sweep, finished, with these settings.
    AlreadyFinished(PathBuf),
}

/// Opens the staging folder of a sweep writing `out` (default `out/<folder>`); `force`
/// replaces any folder there. With `resume` of a sweep that `out` already holds finished
/// with exactly the settings `identity`, nothing is opened: nothing is to be recomputed.
pub fn open(
    out: Option<&Path>,
    folder: &str,
    identity: &Value,
    resume: bool,
    force: bool,
) -> Result<Opened> {
    let path = crate::output::out_path(out, folder);
    let staging_exists = path
        .file_name()
        .zip(path.parent())
        .is_some_and(|(name, parent)| {
            let mut hidden = OsString::from(".");
            hidden.push(name);
            hidden.push(".partial");
            parent.join(hidden).is_dir()
        });
    if resume && !staging_exists && ridechaos_io::staging::is_finished(&path, identity) {
        return Ok(Opened::AlreadyFinished(path));
    }
    let replace = if force {
        Replace::Anything
    } else {
        Replace::OutputOnly
    };
    Ok(Opened::Staging(Staging::open(
        out, folder, identity, resume, replace,
    )?))
}

/// A sweep plan the staged runner can drive over points `P` (a line of points or a map of
/// cells) with task `T`, recording into a part with `N` state values.
pub trait Engine<T: PointTask<P, State = [f64; N]>, P, const N: usize> {
    /// Points of this run's shard.
    fn total(&self) -> usize;
    /// Runs `task` from the zero state, handing every point to `sink` in visiting order.
    fn run_task(
        &self,
        task: &T,
        control: &RunControl<'_, [f64; N]>,
        sink: &mut PartSink<'_, P, T::Output, N>,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<SweepReport<[f64; N]>>;
}

impl<T: PointTask<Point, State = [f64; N]>, const N: usize> Engine<T, Point, N> for Sweep
where
    T::Error: Display,
{
    fn total(&self) -> usize {
        Sweep::total(self)
    }
    fn run_task(
        &self,
        task: &T,
        control: &RunControl<'_, [f64; N]>,
        sink: &mut PartSink<'_, Point, T::Output, N>,
        mut progress: &mut dyn FnMut(usize, usize),
    ) -> Result<SweepReport<[f64; N]>> {
        self.run(task, &[0.0; N], control, sink, &mut progress)
            .map_err(|e| anyhow!("{e}"))
    }
}

impl<T: PointTask<Cell, State = [f64; N]>, const N: usize> Engine<T, Cell, N> for MapSweep
where
    T::Error: Display,
{
    fn total(&self) -> usize {
        MapSweep::total(self)
    }
    fn run_task(
        &self,
        task: &T,
        control: &RunControl<'_, [f64; N]>,
        sink: &mut PartSink<'_, Cell, T::Output, N>,
        mut progress: &mut dyn FnMut(usize, usize),
    ) -> Result<SweepReport<[f64; N]>> {
        self.run(task, &[0.0; N], control, sink, &mut progress)
            .map_err(|e| anyhow!("{e}"))
    }
}

/// The files of a staged run: streamed into the part `part`, assembled under their names.
pub struct Stage<'a> {
    /// The part's name inside the staging folder.
    pub part: &'a str,
    /// The CSV files, each with its header.
    pub files: &'a [FileSpec],
    /// Whether each point's end state is journalled (a continuation resumes from it).
    pub keep_state: bool,
    /// Compute at most this many points in this run.
    pub max_points: Option<usize>,
}

/// How a staged run ended.
pub enum Staged<S> {
    /// Nothing run: `resume` was asked and this folder holds the sweep, finished, with the
    /// same settings.
    AlreadyFinished(PathBuf),
    /// Stopped before the end (`max_points`): the staging folder keeps the recorded points.
    Stopped {
        staging: Staging,
        completed: usize,
        total: usize,
    },
    /// Finished and committed at `out`, after `elapsed_s` seconds, with the summary.
    Committed {
        out: PathBuf,
        elapsed_s: f64,
        total: usize,
        summary: S,
    },
}

/// Runs `task` over `engine` from the zero state into `staging`, writing each point's rows
/// as `format` gives them (one list per file of `stage`); when every point is recorded,
/// assembles the files, calls `summarise` on the folder (figures, the summary returned)
/// and commits it with `manifest`.
#[allow(clippy::too_many_arguments)]
pub fn run<E, T, P, S, const N: usize>(
    staging: Staging,
    engine: &E,
    task: &T,
    stage: &Stage<'_>,
    format: &dyn Fn(&P, &T::Output) -> Vec<Rows>,
    watch: &mut dyn Watch,
    summarise: impl FnOnce(&Path) -> Result<S>,
    manifest: ManifestInfo,
) -> Result<Staged<S>>
where
    E: Engine<T, P, N>,
    T: PointTask<P, State = [f64; N]>,
{
    let report = {
        let mut part = staging.part::<N>(stage.part, stage.files, stage.keep_state)?;
        watch.start(engine.total(), part.done());
        let control = part.control(stage.max_points);
        let mut sink = PartSink::new(&mut part, format);
        let report = engine.run_task(task, &control, &mut sink, &mut |_, _| watch.point_done());
        watch.finish();
        report?
    };
    if !report.is_finished() {
        return Ok(Staged::Stopped {
            staging,
            completed: report.completed,
            total: report.total,
        });
    }
    for file in stage.files {
        staging.assemble(file.name, &file.header, &[stage.part])?;
    }
    let summary = summarise(staging.path())?;
    let elapsed_s = staging.elapsed_s();
    let out = staging.commit(manifest)?;
    Ok(Staged::Committed {
        out,
        elapsed_s,
        total: report.total,
        summary,
    })
}

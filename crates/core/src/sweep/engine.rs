//! The sweep engine: runs a [`PointTask`] over a visiting order, in chains that carry the
//! state, and streams the results to a [`SweepSink`] in visiting order.

use std::collections::{BTreeMap, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Condvar, Mutex};

use thiserror::Error;

use super::Parallelism;

/// Something with a grid index: a point of a sweep, a cell of a map, a record.
pub trait Indexed {
    /// The (flat) grid index.
    fn index(&self) -> usize;
}

impl<T> Indexed for (usize, T) {
    #[inline]
    fn index(&self) -> usize {
        self.0
    }
}

/// The computation at one point of a sweep, supplied by the caller.
///
/// `P` is what the engine tells the task about the point: a [`Point`](super::Point) for a
/// 1-D sweep, a [`Cell`](super::Cell) for a map.
///
/// `run` receives the state to start from (the initial state, or in continuation mode the end
/// state of the point visited just before) and returns the point's output and its end state.
///
/// # Failures
/// Returning `Err` aborts the whole sweep (after the points before it in visiting order have
/// been recorded): use it for faults that make every further point meaningless (a sink-side
/// resource gone, a broken configuration). A point whose *simulation* fails, for instance
/// because it diverged, is a result: represent it as a variant of `Output` so the sweep goes
/// on and the point is recorded as such. The end state returned with such an output is the
/// task's choice; in continuation mode a diverged point would usually return the initial
/// state, so the next point restarts from it rather than from a non-finite state.
pub trait PointTask<P = super::Point>: Sync {
    /// The state carried from point to point.
    type State: Clone + Send;
    /// What a point produces.
    type Output: Send;
    /// A fault that aborts the sweep.
    type Error: Send;

    /// Compute the point `point` from the state `start`.
    fn run(
        &self,
        point: &P,
        start: &Self::State,
    ) -> Result<(Self::Output, Self::State), Self::Error>;

    /// Compute `point` from `start` as far as its end state, and return the rest of its
    /// output (its classification, say) as work that another thread may finish while the
    /// chain goes on to the next point. Running the returned [`Deferred`] must give what
    /// [`PointTask::run`] gives. The default does everything at once.
    #[allow(clippy::type_complexity)]
    fn advance<'a>(
        &'a self,
        point: &P,
        start: &Self::State,
    ) -> Result<(Deferred<'a, Self::Output>, Self::State), Self::Error>
    where
        Self::Output: 'a,
    {
        let (output, state) = self.run(point, start)?;
        Ok((Box::new(move || output), state))
    }

    /// Whether [`PointTask::advance`] leaves work behind, so that a sweep whose chains are
    /// fewer than its threads lends the spare threads to that work.
    fn defers(&self) -> bool {
        false
    }

    /// How many points' deferred work a chain on a single thread lets wait (advancing the
    /// next points meanwhile) before finishing the oldest, so that a task that finishes
    /// several of them together (in SIMD lanes) finds them waiting; 1 finishes each point
    /// before advancing the next. More threads wait on a backlog of their own size.
    fn deferred_batch(&self) -> usize {
        1
    }

    /// How many points [`PointTask::run_batch`] takes at once when the points do not carry
    /// the state (independent mode); 1 computes them one by one.
    fn batch_size(&self) -> usize {
        1
    }

    /// Compute consecutive independent points, each from `start`, in order. A task that
    /// computes them together (in SIMD lanes) must give every point exactly what
    /// [`PointTask::run`] gives it, so that the output never depends on the batching.
    #[allow(clippy::type_complexity)]
    fn run_batch(
        &self,
        points: &[P],
        start: &Self::State,
    ) -> Vec<Result<(Self::Output, Self::State), Self::Error>> {
        points.iter().map(|p| self.run(p, start)).collect()
    }
}

/// The rest of a point's output once its end state is known: see [`PointTask::advance`].
pub type Deferred<'a, O> = Box<dyn FnOnce() -> O + Send + 'a>;

/// Receives every finished point, strictly in visiting order, whatever the thread count.
///
/// A sink that writes rows and flushes after each call keeps every finished point when the
/// process is killed; the number of rows written is then the `done` of a [`Resume`].
pub trait SweepSink<P, O, S> {
    /// Why recording failed; aborts the sweep.
    type Error;

    /// Record one finished point with its output and end state.
    fn record(&mut self, point: &P, output: &O, end_state: &S) -> Result<(), Self::Error>;
}

impl<P, O, S, K: SweepSink<P, O, S> + ?Sized> SweepSink<P, O, S> for &mut K {
    type Error = K::Error;

    #[inline]
    fn record(&mut self, point: &P, output: &O, end_state: &S) -> Result<(), K::Error> {
        (**self).record(point, output, end_state)
    }
}

/// One recorded point, as kept by [`Collect`].
#[derive(Debug, Clone, PartialEq)]
pub struct Record<P, O, S> {
    /// The point.
    pub point: P,
    /// Its output.
    pub output: O,
    /// Its end state.
    pub end_state: S,
}

impl<P: Indexed, O, S> Indexed for Record<P, O, S> {
    #[inline]
    fn index(&self) -> usize {
        self.point.index()
    }
}

/// A sink that keeps every record in memory, in visiting order.
#[derive(Debug, Clone)]
pub struct Collect<P, O, S> {
    /// The records so far.
    pub records: Vec<Record<P, O, S>>,
}

impl<P, O, S> Collect<P, O, S> {
    /// An empty collection.
    pub fn new() -> Self {
        Collect {
            records: Vec::new(),
        }
    }
}

impl<P, O, S> Default for Collect<P, O, S> {
    fn default() -> Self {
        Collect::new()
    }
}

impl<P: Clone, O: Clone, S: Clone> SweepSink<P, O, S> for Collect<P, O, S> {
    type Error = std::convert::Infallible;

    fn record(&mut self, point: &P, output: &O, end_state: &S) -> Result<(), Self::Error> {
        self.records.push(Record {
            point: point.clone(),
            output: output.clone(),
            end_state: end_state.clone(),
        });
        Ok(())
    }
}

/// Told after each recorded point; drives a progress bar.
pub trait Progress {
    /// `done` of `total` points of this run's shard are recorded (resumed ones included).
    fn on_point_done(&mut self, done: usize, total: usize) {
        let _ = (done, total);
    }
}

/// No progress reporting.
impl Progress for () {}

/// Any `FnMut(done, total)` reports progress.
impl<F: FnMut(usize, usize)> Progress for F {
    #[inline]
    fn on_point_done(&mut self, done: usize, total: usize) {
        self(done, total)
    }
}

/// Where an interrupted sweep stands: the first `done` points of its visiting order (of the
/// same shard) are recorded, and `state` is the end state of the last of them.
#[derive(Debug, Clone, PartialEq)]
pub struct Resume<S> {
    /// Points already recorded, a prefix of the visiting order.
    pub done: usize,
    /// End state of point `done - 1`; required when point `done` continues its state (a
    /// continuation sweep, or inside a row of a continuation map), ignored otherwise.
    pub state: Option<S>,
}

impl<S> Resume<S> {
    /// Nothing done yet.
    pub fn start() -> Self {
        Resume {
            done: 0,
            state: None,
        }
    }
}

/// How a run is resumed, limited or cancelled.
#[derive(Debug, Clone)]
pub struct RunControl<'a, S> {
    /// Skip the points already done; `None` starts from the beginning.
    pub resume: Option<Resume<S>>,
    /// When set (by another thread, a signal handler, the sink), no new point is started;
    /// points in flight finish and the recorded prefix is reported.
    pub cancel: Option<&'a AtomicBool>,
    /// Compute at most this many points in this run (after the resumed ones).
    pub max_points: Option<usize>,
}

impl<S> RunControl<'_, S> {
    /// Run everything from the start.
    pub fn new() -> Self {
        RunControl {
            resume: None,
            cancel: None,
            max_points: None,
        }
    }
}

impl<S> Default for RunControl<'_, S> {
    fn default() -> Self {
        RunControl::new()
    }
}

/// Why a run ended without error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Every point of the shard is recorded.
    Finished,
    /// The cancellation flag was raised.
    Cancelled,
    /// `max_points` points were computed.
    LimitReached,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport<S> {
    /// Points in this run's shard.
    pub total: usize,
    /// Points recorded, resumed ones included: always a prefix of the visiting order.
    pub completed: usize,
    /// Points computed and recorded by this run.
    pub computed: usize,
    /// Why the run ended.
    pub stop: StopReason,
    /// What to pass to the next run to finish the sweep.
    pub resume: Resume<S>,
}

impl<S> SweepReport<S> {
    /// Whether every point of the shard is recorded.
    pub fn is_finished(&self) -> bool {
        self.completed == self.total
    }
}

/// Why a sweep was aborted or refused.
#[derive(Debug, Error)]
pub enum SweepError<E, K> {
    /// The task failed at a point; the points before it are recorded.
    #[error("the computation failed at grid index {index}: {error}")]
    Task { index: usize, error: E },
    /// The sink failed to record a point; the points before it are recorded.
    #[error("recording grid index {index} failed: {error}")]
    Sink { index: usize, error: K },
    /// The resume count exceeds the points of the shard.
    #[error("cannot resume after {done} points: this sweep (or shard) has only {total}")]
    ResumeBeyondEnd { done: usize, total: usize },
    /// A continuation was resumed without the state to continue from.
    #[error(
        "cannot resume after {done} points: point {done} continues the end state of the \
         previous point, which was not given"
    )]
    ResumeStateMissing { done: usize },
    /// The worker pool could not be built.
    #[error("could not start {threads} worker threads (--threads): {source}")]
    ThreadPool {
        threads: usize,
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
}

/// The points a run visits: positions `0..total` of its visiting order, grouped in chains of
/// `chain_len` consecutive positions that carry the state (the last chain may be shorter).
pub(crate) trait Layout: Sync {
    type Point: Indexed + Send + Sync;
    fn total(&self) -> usize;
    fn chain_len(&self) -> usize;
    fn point(&self, position: usize) -> Self::Point;
}

type Message<O, S, E> = (usize, Result<(O, S), E>);

/// Hands one finished position to the recorder; `false` once the sweep must stop.
type Emit<'e, O, S, E> = dyn FnMut(usize, Result<(O, S), E>) -> bool + 'e;

/// What a run returns: its report, or why it was aborted.
pub type SweepOutcome<S, E, K> = Result<SweepReport<S>, SweepError<E, K>>;

/// Takes completions in any order and records them in visiting order.
struct Recorder<'a, L: Layout, O, S, E, K: SweepSink<L::Point, O, S>, G> {
    layout: &'a L,
    sink: &'a mut K,
    progress: &'a mut G,
    next: usize,
    pending: BTreeMap<usize, Result<(O, S), E>>,
    last_state: Option<S>,
    failure: Option<SweepError<E, K::Error>>,
}

impl<L: Layout, O, S, E, K: SweepSink<L::Point, O, S>, G: Progress> Recorder<'_, L, O, S, E, K, G> {
    /// Accept the result of `position`; `false` once the sweep must stop.
    fn accept(&mut self, position: usize, result: Result<(O, S), E>) -> bool {
        if self.failure.is_some() {
            return false;
        }
        if position != self.next {
            self.pending.insert(position, result);
            return true;
        }
        let mut result = result;
        loop {
            let point = self.layout.point(self.next);
            match result {
                Ok((output, state)) => {
                    if let Err(error) = self.sink.record(&point, &output, &state) {
                        self.failure = Some(SweepError::Sink {
                            index: point.index(),
                            error,
                        });
                        return false;
                    }
                    self.next += 1;
                    self.last_state = Some(state);
                    self.progress.on_point_done(self.next, self.layout.total());
                }
                Err(error) => {
                    self.failure = Some(SweepError::Task {
                        index: point.index(),
                        error,
                    });
                    return false;
                }
            }
            match self.pending.remove(&self.next) {
                Some(r) => result = r,
                None => return true,
            }
        }
    }
}

/// Deferred work of chain points, taken oldest first by whichever worker is free: the
/// workers whose chains are done, and a chain's own worker when the backlog is full (so
/// the backlog stays short and points are recorded soon after they are advanced).
struct Backlog<'a, O, S> {
    state: Mutex<BacklogState<'a, O, S>>,
    changed: Condvar,
    /// Entries beyond which a chain's worker finishes the oldest itself.
    limit: usize,
}

struct BacklogState<'a, O, S> {
    queue: VecDeque<(usize, Deferred<'a, O>, S)>,
    /// Workers that may still add entries.
    producers: usize,
}

impl<'a, O, S> Backlog<'a, O, S> {
    fn new(producers: usize, limit: usize) -> Self {
        Backlog {
            state: Mutex::new(BacklogState {
                queue: VecDeque::new(),
                producers,
            }),
            changed: Condvar::new(),
            limit: limit.max(1),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, BacklogState<'a, O, S>> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Add an entry; returns the oldest one for the caller to finish when the backlog is
    /// full.
    fn push(&self, entry: (usize, Deferred<'a, O>, S)) -> Option<(usize, Deferred<'a, O>, S)> {
        let mut state = self.lock();
        state.queue.push_back(entry);
        let overflow = (state.queue.len() > self.limit)
            .then(|| state.queue.pop_front())
            .flatten();
        drop(state);
        self.changed.notify_one();
        overflow
    }

    /// A producer adds no more entries.
    fn producer_done(&self) {
        self.lock().producers -= 1;
        self.changed.notify_all();
    }

    /// The oldest entry, waiting while producers remain; `None` once everything is taken.
    fn take(&self) -> Option<(usize, Deferred<'a, O>, S)> {
        let mut state = self.lock();
        loop {
            if let Some(entry) = state.queue.pop_front() {
                return Some(entry);
            }
            if state.producers == 0 {
                return None;
            }
            state = self.changed.wait(state).unwrap_or_else(|e| e.into_inner());
        }
    }
}

/// Shared by the workers: which chain is next, when to stop.
struct Work<'a, L, S> {
    layout: &'a L,
    done: usize,
    limit: usize,
    next_chain: AtomicUsize,
    resume_state: Mutex<Option<S>>,
    /// The smallest position whose task failed: later positions are not started, earlier
    /// ones are finished so that the recorded prefix reaches the failure.
    failed_at: AtomicUsize,
    /// The sink failed: nothing more is started.
    abort: AtomicBool,
    cancel: Option<&'a AtomicBool>,
}

impl<L: Layout, S: Clone> Work<'_, L, S> {
    fn halted(&self) -> bool {
        self.abort.load(Ordering::Relaxed) || self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    }

    fn beyond_failure(&self, position: usize) -> bool {
        position > self.failed_at.load(Ordering::Relaxed)
    }

    /// Claim chains one after the other and run their points, handing each result to `emit`
    /// (which returns `false` when the sweep must stop).
    fn work<'t, T>(
        &self,
        task: &'t T,
        initial: &S,
        backlog: Option<&Backlog<'t, T::Output, S>>,
        emit: &mut Emit<'_, T::Output, S, T::Error>,
    ) where
        T: PointTask<L::Point, State = S>,
        T::Output: 't,
    {
        let len = self.layout.chain_len();
        let total = self.layout.total();
        // Independent points are claimed a batch at a time.
        let batch = if len == 1 {
            task.batch_size().max(1)
        } else {
            1
        };
        loop {
            if self.halted() {
                return;
            }
            let chain = self.next_chain.fetch_add(batch, Ordering::Relaxed);
            let chain_start = chain.saturating_mul(len);
            let start = chain_start.max(self.done);
            let end = chain_start
                .saturating_add(len.saturating_mul(batch))
                .min(total)
                .min(self.limit);
            if start >= end || self.beyond_failure(start) {
                return;
            }
            if batch > 1 {
                let points: Vec<L::Point> = (start..end).map(|p| self.layout.point(p)).collect();
                let results = task.run_batch(&points, initial);
                for (position, result) in (start..end).zip(results) {
                    if position > start && self.beyond_failure(position) {
                        return;
                    }
                    let failed = result.is_err();
                    if failed {
                        self.failed_at.fetch_min(position, Ordering::Relaxed);
                    }
                    if !emit(position, result) && !failed {
                        self.abort.store(true, Ordering::Relaxed);
                        return;
                    }
                    if failed {
                        return;
                    }
                }
                continue;
            }
            let mut state = if start > chain_start {
                self.resume_state
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .take()
                    .unwrap_or_else(|| initial.clone())
            } else {
                initial.clone()
            };
            for position in start..end {
                if position > start && (self.halted() || self.beyond_failure(position)) {
                    return;
                }
                let point = self.layout.point(position);
                let delivered = match backlog {
                    // The rest of the point waits in the backlog; a full backlog has its
                    // oldest entry finished here.
                    Some(backlog) => task.advance(&point, &state).map(|(rest, end_state)| {
                        state = end_state.clone();
                        backlog
                            .push((position, rest, end_state))
                            .is_none_or(|oldest| self.finish(oldest, emit))
                    }),
                    None => task.run(&point, &state).map(|(output, end_state)| {
                        state = end_state.clone();
                        let sent = emit(position, Ok((output, end_state)));
                        if !sent {
                            self.abort.store(true, Ordering::Relaxed);
                        }
                        sent
                    }),
                };
                match delivered {
                    Ok(true) => {}
                    Ok(false) => return,
                    Err(error) => {
                        self.failed_at.fetch_min(position, Ordering::Relaxed);
                        emit(position, Err(error));
                        return;
                    }
                }
            }
        }
    }
}

impl<L: Layout, S: Clone> Work<'_, L, S> {
    /// Finish one deferred point and hand it to `emit`; `false` once the sweep must stop
    /// (a halted sweep drops the work: points in flight need not be recorded).
    fn finish<O, E>(
        &self,
        (position, rest, end_state): (usize, Deferred<'_, O>, S),
        emit: &mut Emit<'_, O, S, E>,
    ) -> bool {
        if self.halted() {
            return false;
        }
        if !emit(position, Ok((rest(), end_state))) {
            self.abort.store(true, Ordering::Relaxed);
            return false;
        }
        true
    }
}

/// Run `task` over `layout`: the one execution loop of every sweep and map.
pub(crate) fn execute<L, T, K, G>(
    layout: &L,
    parallelism: Parallelism,
    task: &T,
    initial: &T::State,
    control: &RunControl<'_, T::State>,
    sink: &mut K,
    progress: &mut G,
) -> SweepOutcome<T::State, T::Error, K::Error>
where
    L: Layout,
    T: PointTask<L::Point>,
    K: SweepSink<L::Point, T::Output, T::State>,
    G: Progress,
{
    let total = layout.total();
    let len = layout.chain_len().max(1);
    let (done, resume_state) = match &control.resume {
        Some(r) => (r.done, r.state.clone()),
        None => (0, None),
    };
    if done > total {
        return Err(SweepError::ResumeBeyondEnd { done, total });
    }
    if done < total && done % len != 0 && resume_state.is_none() {
        return Err(SweepError::ResumeStateMissing { done });
    }
    let limit = match control.max_points {
        Some(m) => done.saturating_add(m).min(total),
        None => total,
    };
    let work = Work {
        layout,
        done,
        limit,
        next_chain: AtomicUsize::new(done / len),
        resume_state: Mutex::new(resume_state.clone()),
        failed_at: AtomicUsize::new(usize::MAX),
        abort: AtomicBool::new(false),
        cancel: control.cancel,
    };
    let mut recorder = Recorder {
        layout,
        sink,
        progress,
        next: done,
        pending: BTreeMap::new(),
        last_state: None,
        failure: None,
    };

    let chains = limit.div_ceil(len).saturating_sub(done / len);
    // Spare threads finish the deferred work of chains that carry the state.
    let defers = task.defers() && len > 1;
    let threads = if defers {
        parallelism.threads()
    } else {
        parallelism.threads().min(chains.max(1))
    };
    let waiting = task.deferred_batch();
    let backlog = if defers && threads > 1 {
        Some(Backlog::new(threads, 2 * threads))
    } else if defers && waiting > 1 {
        // One thread: the oldest point is finished once `waiting` points are advanced.
        Some(Backlog::new(1, waiting - 1))
    } else {
        None
    };
    if threads <= 1 {
        let mut emit = |position, result| recorder.accept(position, result);
        work.work(task, initial, backlog.as_ref(), &mut emit);
        if let Some(backlog) = &backlog {
            backlog.producer_done();
            while let Some(entry) = backlog.take() {
                if !work.finish(entry, &mut emit) {
                    break;
                }
            }
        }
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|source| SweepError::ThreadPool { threads, source })?;
        let (tx, rx) = mpsc::channel::<Message<T::Output, T::State, T::Error>>();
        pool.in_place_scope(|scope| {
            for _ in 0..threads {
                let tx = tx.clone();
                let work = &work;
                let initial = initial.clone();
                let backlog = backlog.as_ref();
                scope.spawn(move |_| {
                    let mut emit = |position, result| tx.send((position, result)).is_ok();
                    work.work(task, &initial, backlog, &mut emit);
                    if let Some(backlog) = backlog {
                        backlog.producer_done();
                        while let Some(entry) = backlog.take() {
                            if !work.finish(entry, &mut emit) {
                                break;
                            }
                        }
                    }
                });
            }
            drop(tx);
            for (position, result) in rx {
                if !recorder.accept(position, result) {
                    work.abort.store(true, Ordering::Relaxed);
                }
            }
        });
    }

    if let Some(failure) = recorder.failure {
        return Err(failure);
    }
    // A failure beyond a gap left by cancellation is still a failure.
    if let Some((&position, _)) = recorder.pending.iter().find(|(_, r)| r.is_err()) {
        if let Some(Err(error)) = recorder.pending.remove(&position) {
            return Err(SweepError::Task {
                index: layout.point(position).index(),
                error,
            });
        }
    }
    let completed = recorder.next;
    let stop = if completed == total {
        StopReason::Finished
    } else if completed == limit {
        StopReason::LimitReached
    } else {
        StopReason::Cancelled
    };
    Ok(SweepReport {
        total,
        completed,
        computed: completed - done,
        stop,
        resume: Resume {
            done: completed,
            state: recorder.last_state.or(resume_state),
        },
    })
}

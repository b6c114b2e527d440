//! The pipeline: parse → resolve → pick corners → assign intervals (with `auto`'s rounds of
//! choosing again) → the stage outputs, each run only when the one before it succeeded.
//!
//! In: a [`Source`], [`Options`] and how far to go ([`Stage`]). Out: [`Compiled`]: each stage's
//! output it got to, and every diagnostic, sorted. With a deadline, corner picking and the
//! interval stage (every round included) run on worker threads abandoned [`DEADLINE_GRACE`]
//! past it.

use crate::diagnostic::{self, Diagnostic};
use crate::source::Source;
use crate::{codes, corners, intervals, model, solution, syntax};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

#[cfg(test)]
mod tests;

/// Syntax trees of at least this many statements are freed on a thread of their own.
const BACKGROUND_DROP: usize = 20_000;

/// How far to run the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    Parse,
    Resolve,
    Corners,
    Intervals,
}

/// Everything that changes what the stages compute.
#[derive(Debug, Clone, Default)]
pub struct Options {
    pub corners: corners::CornerOptions,
    pub intervals: intervals::IntervalOptions,
    /// Told what the interval stage is doing (the CLI's progress bar); nobody by default.
    pub observer: intervals::Observer,
    /// The caller has no use for the model once a stage has run out of time (`check`, which
    /// only prints): a worker abandoned at the deadline still holds the model, and taking it
    /// back would copy all of it (about 260 MB at 1,000,000 curves, a quarter of the peak).
    /// Then [`Compiled::model`] is `None` after a stage stopped at the deadline.
    pub drop_model_past_deadline: bool,
}

/// What a run produced: each stage's output if it got that far, and all diagnostics, sorted.
#[derive(Debug, Default)]
pub struct Compiled {
    /// Kept only when the run stops after parsing.
    pub ast: Option<syntax::ast::Ast>,
    pub model: Option<model::Model>,
    pub corners: Option<corners::Corners>,
    pub assignment: Option<intervals::Assignment>,
    pub diagnostics: Vec<Diagnostic>,
}

impl Compiled {
    pub fn exit_code(&self) -> codes::ExitCode {
        diagnostic::exit_code(&self.diagnostics)
    }
}

/// Run the pipeline on one source, up to and including `until`.
///
/// A stage runs only if the one before it produced output without errors, so a later stage
/// never sees a half-resolved model.
pub fn compile(source: &Source, options: &Options, until: Stage) -> Compiled {
    compile_unless(source, options, until, &|| false).unwrap_or_default()
}

/// [`compile`], stopped between stages (after parsing, resolving and picking corners) as soon
/// as `cancelled` says so: `None` then. The language server cancels the run of a text the
/// editor has changed since.
pub fn compile_unless(
    source: &Source,
    options: &Options,
    until: Stage,
    cancelled: &dyn Fn() -> bool,
) -> Option<Compiled> {
    let mut out = Compiled::default();
    let finish = |mut out: Compiled| {
        diagnostic::sort(&mut out.diagnostics);
        Some(out)
    };
    let ast = match syntax::parse(source) {
        Ok(ast) => ast,
        Err(diags) => {
            out.diagnostics = diags;
            return finish(out);
        }
    };
    if until < Stage::Resolve {
        out.ast = Some(ast);
        return finish(out);
    }
    if cancelled() {
        return None;
    }
    if ast.statements.len() >= BACKGROUND_DROP {
        // The parser's workers freed their scratch memory (pest's token queues) in arenas
        // the resolver, on this thread, does not allocate from.
        give_back_freed_memory();
    }
    // The model carries every span later stages need; the syntax tree (a third of the memory
    // on large files) goes before intervals allocate theirs. Freeing 200,000 statements takes
    // a while, so a large tree is freed on another thread while corners are picked, and that
    // thread is waited for before the interval stage.
    let (model, diags) = model::resolve(&ast, source);
    let freeing = if ast.statements.len() >= BACKGROUND_DROP {
        Some(std::thread::spawn(move || drop(ast)))
    } else {
        drop(ast);
        None
    };
    let failed = diags.iter().any(Diagnostic::is_error);
    out.diagnostics.extend(diags);
    if failed || model.is_none() {
        return finish(out);
    }
    out.model = model;
    if until < Stage::Corners {
        return finish(out);
    }
    if cancelled() {
        return None;
    }
    // With a deadline, corner picking (the provable algorithm or an exhaustive search on a
    // large surface can take long) ends by it too.
    let model = out.model.take().expect("resolved above");
    let picked = match options.intervals.deadline {
        Some(deadline) => {
            let model = Arc::new(model);
            let (worker_model, corner_options) = (Arc::clone(&model), options.corners.clone());
            let picked = within(deadline, move || {
                corners::pick(&worker_model, &corner_options)
            });
            out.model = taken_back(model, picked.is_none(), options);
            picked
        }
        None => {
            let picked = corners::pick(&model, &options.corners);
            out.model = Some(model);
            Some(picked)
        }
    };
    match picked {
        Some((corners, diags)) => {
            out.diagnostics.extend(diags);
            out.corners = corners;
        }
        None => {
            let seconds = options
                .intervals
                .time_limit
                .map_or(0.0, |t| t.as_secs_f64());
            out.diagnostics.push(
                intervals::time_limit_ran_out(seconds)
                    .with_note("corner picking was still running: it was stopped at the deadline"),
            );
            return finish(out);
        }
    }
    if let Some(thread) = freeing {
        // Only freeing memory: a panic there would have nothing to report. Waited for here so
        // that the interval stage, run now or by [`assign_intervals`], starts with it freed.
        let _ = thread.join();
        give_back_freed_memory();
    }
    if until < Stage::Intervals {
        return finish(out);
    }
    if cancelled() {
        return None;
    }
    assign_intervals(&mut out, options, &mut |_| {});
    finish(out)
}

/// Hand the pages of freed memory back to the system, after a large syntax tree was dropped.
///
/// glibc keeps freed memory in the arena of the thread that allocated it: the tree (60 MB at
/// 100,000 curves) was built on the main thread and the parser's workers, while the interval
/// stage allocates on a thread of its own, so without this the tree's pages stayed resident
/// beside everything the interval stage allocates (measured: 30 MB of `meshc check`'s peak RSS
/// on the 100k-curve grid). `malloc_trim` has been in glibc since 2.8 (2008); elsewhere
/// nothing is done.
fn give_back_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn malloc_trim(pad: usize) -> std::os::raw::c_int;
        }
        // SAFETY: `malloc_trim` only returns free pages of glibc's own arenas to the kernel;
        // it takes no pointer and touches no memory in use.
        unsafe {
            malloc_trim(0);
        }
    }
}

/// The most malloc arenas the CLI lets glibc keep (see [`fix_allocator_thresholds`]).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const ARENAS: std::os::raw::c_int = 2;

/// Keep glibc's threshold for serving an allocation with its own `mmap` at its default
/// (128 KiB) for the whole run, called once at start-up by the CLI.
///
/// glibc raises the threshold each time a large mapped block is freed (up to 32 MiB): once the
/// syntax tree's 29 MB statement list has gone, every later buffer below that size comes from
/// the arenas, and when the interval stage frees and grows its large buffers the freed pages
/// stay resident in its thread's arena beside the new ones. A fixed threshold keeps large
/// buffers mapped, so freeing one hands its pages back at once (measured on the 100k-curve
/// grid: `meshc check` 187 MB peak RSS against 165 MB). `mallopt` has been in glibc since
/// its first releases; elsewhere nothing is done.
///
/// And at most two arenas ([`ARENAS`]): glibc gives a new thread an arena of its own (up to 8
/// per core), and the interval stage's threads (the stage's own, the direct methods' workers,
/// the search's worker) then allocate beside the freed but still resident pages of the
/// parser's and corner picking's arenas instead of reusing them (measured on the 100k-curve
/// grid: `meshc check` 150–151 MiB peak RSS against 136–137 with two arenas, the same with one;
/// 1M curves: the same either way; no slower on 2 cores, and each thread's cache serves most
/// small allocations without the arena's lock).
pub fn fix_allocator_thresholds() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn mallopt(
                param: std::os::raw::c_int,
                value: std::os::raw::c_int,
            ) -> std::os::raw::c_int;
        }
        const M_MMAP_THRESHOLD: std::os::raw::c_int = -3;
        const M_ARENA_MAX: std::os::raw::c_int = -8;
        // SAFETY: `mallopt` only sets a tunable of glibc's allocator; a refused value leaves
        // the default in place.
        unsafe {
            mallopt(M_MMAP_THRESHOLD, 128 * 1024);
            mallopt(M_ARENA_MAX, ARENAS);
        }
    }
}

/// The interval stage, on a run that [`compile`] stopped after corners (it is what `compile`
/// does last): assigns intervals if the model and its corners are there, appending the
/// stage's diagnostics. `early` sees each diagnostic the stage knows before its search starts
/// (W0502), as soon as it is known, so `meshc check` can print it before a long search; those
/// diagnostics are appended too. Returns how many of the appended ones `early` saw (they come
/// first).
///
/// With a deadline (`options.intervals.deadline`, else now plus the time limit) the whole
/// stage, every round of `auto` choosing again included, ends by it: the rounds share it, and
/// the stage runs on a worker thread that is abandoned [`DEADLINE_GRACE`] after it (the direct
/// methods, an explanation or the checker on a huge block are not interrupted). An abandoned
/// stage leaves the corners as they were picked and no assignment, with E0502.
pub fn assign_intervals(
    out: &mut Compiled,
    options: &Options,
    early: &mut dyn FnMut(&Diagnostic),
) -> usize {
    if out.model.is_none() || out.corners.is_none() {
        return 0;
    }
    let mut options = options.clone();
    let intervals = &mut options.intervals;
    intervals.deadline = intervals
        .deadline
        .or_else(|| intervals.time_limit.map(|t| Instant::now() + t));
    let Some(deadline) = options.intervals.deadline else {
        let (Some(model), Some(picked)) = (&out.model, out.corners.take()) else {
            return 0;
        };
        let mut corners = Arc::new(picked);
        let done = rounds(model, &mut corners, &options, early);
        out.corners = Some(sole(corners));
        return done.record(out);
    };
    let model = Arc::new(out.model.take().expect("checked above"));
    // The corners as picked, shared with the worker: they are what an abandoned stage leaves,
    // and the worker copies them only if a round changes them (a copy up front was 11 MB at
    // 100,000 curves, made on every run).
    let picked = Arc::new(out.corners.take().expect("checked above"));
    let mut corners = Arc::clone(&picked);
    enum Message {
        Early(Diagnostic),
        Done(Arc<corners::Corners>, Rounds),
    }
    let (tx, rx) = mpsc::channel();
    let worker_model = Arc::clone(&model);
    let worker_options = options.clone();
    let worker = std::thread::Builder::new()
        .name("meshc-interval-stage".into())
        .spawn(move || {
            let early_tx = tx.clone();
            let mut early = |d: &Diagnostic| {
                let _ = early_tx.send(Message::Early(d.clone()));
            };
            let done = rounds(&worker_model, &mut corners, &worker_options, &mut early);
            // Let go of the model before saying so: the receiver takes it back with
            // `Arc::try_unwrap`, and a handle still held here would make it clone the whole
            // model (100 MB at 100,000 curves) instead.
            drop(worker_model);
            let _ = tx.send(Message::Done(corners, done));
        });
    let Ok(worker) = worker else {
        // No thread (the worker's handle went with its closure): the stage runs here, its
        // deadlines still hold where they are checked.
        let mut corners = picked;
        let done = rounds(&model, &mut corners, &options, early);
        out.corners = Some(sole(corners));
        out.model = Some(sole(model));
        return done.record(out);
    };
    let mut picked = Some(picked);
    let give_up = deadline + DEADLINE_GRACE;
    let mut seen = Vec::new();
    let result = loop {
        match rx.recv_timeout(give_up.saturating_duration_since(Instant::now())) {
            Ok(Message::Early(d)) => {
                early(&d);
                seen.push(d);
            }
            Ok(Message::Done(c, done)) => {
                // This handle first, so that the worker's is the only one left.
                drop(picked.take());
                out.corners = Some(sole(c));
                break Some(done);
            }
            Err(mpsc::RecvTimeoutError::Timeout) => break None,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                // The worker panicked: the panic is meshc's bug, reported as the CLI reports any.
                if let Err(panic) = worker.join() {
                    std::panic::resume_unwind(panic);
                }
                break None;
            }
        }
    };
    // The worker dropped its handle on the model if it finished; else it is abandoned with it.
    out.model = taken_back(model, result.is_none(), &options);
    if let Some(picked) = picked {
        out.corners = Some(sole(picked));
    }
    match result {
        Some(done) => done.record(out),
        None => {
            let early = seen.len();
            out.diagnostics.extend(seen);
            let seconds = options
                .intervals
                .time_limit
                .map_or(0.0, |t| t.as_secs_f64());
            out.diagnostics.push(
                intervals::time_limit_ran_out(seconds).with_note(
                    "the interval stage was still running: it was stopped at the deadline",
                ),
            );
            out.assignment = None;
            early
        }
    }
}

/// The model back from a stage's worker: copied if the worker was abandoned at the deadline
/// still holding it, unless the caller has no use for it then
/// ([`Options::drop_model_past_deadline`]).
fn taken_back(model: Arc<model::Model>, ran_out: bool, options: &Options) -> Option<model::Model> {
    if ran_out && options.drop_model_past_deadline {
        Arc::try_unwrap(model).ok()
    } else {
        Some(sole(model))
    }
}

/// What `shared` holds: moved out when this is the last handle, else copied (a worker abandoned
/// at the deadline still holds one).
fn sole<T: Clone>(shared: Arc<T>) -> T {
    Arc::try_unwrap(shared).unwrap_or_else(|still_shared| (*still_shared).clone())
}

/// `work` on a thread of its own, abandoned if it has not finished [`DEADLINE_GRACE`] after
/// `deadline` (`None` then); a panic in it is raised here.
fn within<T: Send + 'static>(
    deadline: Instant,
    work: impl FnOnce() -> T + Send + 'static,
) -> Option<T> {
    let (tx, rx) = mpsc::channel();
    // Shared so that without a thread it still runs, here.
    let work = Arc::new(std::sync::Mutex::new(Some(work)));
    let worker_work = Arc::clone(&work);
    let worker = std::thread::Builder::new()
        .name("meshc-stage".into())
        .spawn(move || {
            let work = worker_work.lock().ok().and_then(|mut w| w.take());
            if let Some(work) = work {
                let _ = tx.send(work());
            }
        });
    let Ok(worker) = worker else {
        let work = work.lock().ok().and_then(|mut w| w.take());
        return work.map(|w| w());
    };
    match rx.recv_timeout((deadline + DEADLINE_GRACE).saturating_duration_since(Instant::now())) {
        Ok(result) => Some(result),
        Err(mpsc::RecvTimeoutError::Timeout) => None,
        Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
            Err(panic) => std::panic::resume_unwind(panic),
            Ok(()) => None,
        },
    }
}

/// How long past its deadline the interval stage may take to report what it found before it is
/// abandoned (`meshc solve`'s watchdog, at 0.7 s, comes after it).
pub const DEADLINE_GRACE: Duration = Duration::from_millis(300);

/// What the interval stage and its rounds found: the assignment, the diagnostics, and how many
/// of them (the first) `early` saw.
struct Rounds {
    assignment: Option<intervals::Assignment>,
    diagnostics: Vec<Diagnostic>,
    early: usize,
}

impl Rounds {
    fn record(self, out: &mut Compiled) -> usize {
        out.diagnostics.extend(self.diagnostics);
        out.assignment = self.assignment;
        self.early
    }
}

/// The interval stage with `auto`'s rounds of choosing again, each solving the model anew,
/// until `options.intervals.deadline` if there is one.
///
/// `corners` are copied only when a round changes them (`Arc::make_mut`): the caller may hold
/// the corners as picked, and most models never choose again.
fn rounds(
    model: &model::Model,
    corners: &mut Arc<corners::Corners>,
    options: &Options,
    early: &mut dyn FnMut(&Diagnostic),
) -> Rounds {
    let deadline = options.intervals.deadline;
    let mut seen = Vec::new();
    // Where `auto` may choose again, the direct methods' answers are kept, so that each new
    // round settles only the blocks its changed surfaces touch.
    let may_revisit = model
        .surfaces
        .iter()
        .any(|s| s.scheme == syntax::ast::Scheme::Auto);
    let cache = intervals::BlockCache::default();
    let cache = may_revisit.then_some(&cache);
    let observer = &options.observer;
    let intervals::Answer {
        mut assignment,
        diagnostics: mut diags,
        mut infeasible_surfaces,
    } = intervals::assign_answering(
        model,
        corners,
        &options.intervals,
        &mut |d| {
            seen.push(d.clone());
            early(d);
        },
        cache,
        observer,
    );
    // No assignment with `auto`'s choices: the `auto` surfaces whose rows are in the reason
    // (`infeasible_surfaces`, from the rows' causes) choose again (`corners::revisit`). Only the last attempt's diagnostics are kept; those `early` saw
    // already stay first.
    // With an assignment, an `auto` map whose grid (as gmsh builds it from the counts) would
    // fold gives up map the same way.
    // A model that solved with a folding map is never traded for one that does not solve.
    // Every round shares the deadline: one that ran out leaves no round to start.
    // Maps given up by `--avoid-map` count as tried: later rounds keep them given up.
    let mut revisits = corners::revisit::Revisits {
        tried: corners::avoid::avoided(model, &options.corners.avoid),
    };
    let mut solved: Option<(
        Arc<corners::Corners>,
        intervals::Assignment,
        Vec<Diagnostic>,
    )> = None;
    let mut out_of_time = false;
    for round in 1..=corners::MAX_ROUNDS {
        if deadline.is_some_and(|d| Instant::now() >= d) {
            out_of_time = true;
            break;
        }
        let changed = match &assignment {
            None => {
                let core = corners::revisit::core(corners, &infeasible_surfaces);
                corners::revisit::choose_again(
                    model,
                    &options.corners,
                    Arc::make_mut(corners),
                    &core,
                    &mut revisits,
                )
            }
            Some(a) => {
                let folds: Vec<(model::SurfaceId, f64)> =
                    corners::revisit::maps_at_risk(model, corners)
                        .into_iter()
                        .filter_map(|s| {
                            let surface = (model.surface(s), &corners.layouts[s.0]);
                            let sine = solution::folds::gmsh_worst_sine(model, surface, a)?;
                            (sine < corners::AUTO_MIN_SINE).then_some((s, sine))
                        })
                        .collect();
                if folds.is_empty() {
                    break;
                }
                solved = Some((Arc::clone(corners), a.clone(), diags.clone()));
                let corners = Arc::make_mut(corners);
                corners::revisit::unfold(model, &options.corners, corners, &folds, &mut revisits)
            }
        };
        if !changed {
            break;
        }
        observer.step(intervals::Step::Round { round });
        intervals::Answer {
            assignment,
            diagnostics: diags,
            infeasible_surfaces,
        } = intervals::assign_answering(
            model,
            corners,
            &options.intervals,
            &mut |_| {},
            cache,
            observer,
        );
    }
    if assignment.is_none() {
        if let Some((c, a, d)) = solved {
            *corners = c;
            (assignment, diags) = (Some(a), d);
        }
    }
    // Out of time with no assignment while `auto` would still choose again: what the last
    // choice's explanation says is not the model's answer, so the stage reports the deadline.
    let cut_short = assignment.is_none()
        && out_of_time
        && !corners::revisit::core(corners, &infeasible_surfaces).is_empty();
    if cut_short {
        let seconds = options
            .intervals
            .time_limit
            .map_or(0.0, |t| t.as_secs_f64());
        diags = vec![intervals::time_limit_ran_out(seconds).with_note(
            "`auto` would still choose other schemes for the surfaces of an infeasible choice, but the time limit ran out",
        )];
    }
    if !revisits.tried.is_empty() || cut_short {
        let same = |a: &Diagnostic, b: &Diagnostic| {
            a.code == b.code && a.message == b.message && a.primary.span == b.primary.span
        };
        diags.retain(|d| !seen.iter().any(|e| same(d, e)));
        if assignment.is_none() {
            let note = revisits.note(model, corners);
            for d in diags.iter_mut().filter(|d| d.is_error()) {
                d.notes.extend(note.clone());
            }
        }
        let mut kept = seen.clone();
        kept.extend(diags);
        diags = kept;
    }
    Rounds {
        assignment,
        diagnostics: diags,
        early: seen.len(),
    }
}

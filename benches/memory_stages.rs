//! Where `meshc check`'s memory goes, stage by stage (issue 27): a counting global allocator
//! around the pipeline's stages, run once on one file.
//!
//! In: `MESHC_STAGES_FILE` (default `target/memory-models/a-100000.mesh`, the 100k-curve
//! mapped grid that `benches/memory.sh` writes). Out, on stdout, one line per stage: the heap
//! live after it, the highest heap seen while it ran (both in MB and bytes per curve), the
//! process's resident set at its end, and how many allocations it made; then the sizes of the
//! syntax tree's and the model's largest types.
//!
//! `cargo bench --bench memory_stages`. The stages run as `meshc check` runs them: the file
//! read whole, parsed, resolved, the tree dropped, corners picked, then the interval stage with
//! `check`'s time budget (so on its worker thread). `benches/memory.sh` measures the whole
//! commands' peak RSS instead; the heap figures here leave out what the allocator keeps idle
//! (freed pages in other threads' arenas), which RSS counts.

use meshc::syntax::ast::{CurveDecl, Ident, Number, Statement, SurfaceItem};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Duration;

/// The system allocator, counting the bytes live, the most live since the last report, and
/// the calls.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static HIGHEST: AtomicUsize = AtomicUsize::new(0);
static CALLS: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let now = LIVE.fetch_add(by, Relaxed) + by;
    HIGHEST.fetch_max(now, Relaxed);
}

// SAFETY: every call is forwarded to `System` unchanged; only counters are updated beside it.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grew(layout.size());
        CALLS.fetch_add(1, Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            grew(new_size - layout.size());
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Relaxed);
        }
        CALLS.fetch_add(1, Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Resident set size from `/proc/self/statm` (0 where there is none).
fn resident_bytes() -> usize {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<usize>().ok())
        .map_or(0, |pages| pages * 4096)
}

/// One stage's line; starts the next stage's count.
fn report(stage: &str, curves: usize) {
    let live = LIVE.load(Relaxed);
    let highest = HIGHEST.swap(live, Relaxed);
    let per_curve = |bytes: usize| bytes as f64 / curves.max(1) as f64;
    println!(
        "| {stage} | {:.1} MB | {:.0} B | {:.1} MB | {:.0} B | {:.1} MB | {} |",
        live as f64 / 1e6,
        per_curve(live),
        highest as f64 / 1e6,
        per_curve(highest),
        resident_bytes() as f64 / 1e6,
        CALLS.swap(0, Relaxed),
    );
}

fn main() {
    let path = std::env::var("MESHC_STAGES_FILE")
        .unwrap_or_else(|_| "target/memory-models/a-100000.mesh".to_string());
    let Ok(text) = std::fs::read_to_string(&path) else {
        println!("no {path}: write it with `benches/memory.sh 100000`, or set MESHC_STAGES_FILE");
        return;
    };
    let curves = text.lines().filter(|l| l.starts_with("curve")).count();
    println!("{path}: {curves} curves\n");
    println!(
        "| stage | live after | per curve | highest during | per curve | RSS after | allocations |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    report("file read", curves);
    let source = meshc::source::Source::new(path, text);
    report("line index", curves);
    let Ok(ast) = meshc::syntax::parse(&source) else {
        println!("the file does not parse");
        return;
    };
    report("parse (syntax tree)", curves);
    let (model, mut diagnostics) = meshc::model::resolve(&ast, &source);
    report("resolve (tree and model)", curves);
    drop(ast);
    report("tree dropped", curves);
    let Some(model) = model else {
        println!("the file does not resolve");
        return;
    };
    let (corners, corner_diagnostics) =
        meshc::corners::pick(&model, &meshc::corners::CornerOptions::default());
    diagnostics.extend(corner_diagnostics);
    report("corners", curves);
    let mut compiled = meshc::Compiled {
        model: Some(model),
        corners,
        diagnostics,
        ..Default::default()
    };
    let mut options = meshc::Options::default();
    // `meshc check`'s budget, so that the stage runs on its worker thread as there.
    options.intervals.time_limit = Some(Duration::from_secs(10));
    meshc::assign_intervals(&mut compiled, &options, &mut |_| {});
    report("intervals", curves);
    println!(
        "\n{} diagnostics; sizes in bytes: Statement {}, CurveDecl {}, Ident {}, Number {}, \
         SurfaceItem {}; model Curve {}, Surface {}, CurveUse {}, Geometry {}",
        compiled.diagnostics.len(),
        size_of::<Statement>(),
        size_of::<CurveDecl>(),
        size_of::<Ident>(),
        size_of::<Number>(),
        size_of::<SurfaceItem>(),
        size_of::<meshc::model::Curve>(),
        size_of::<meshc::model::Surface>(),
        size_of::<meshc::model::CurveUse>(),
        size_of::<meshc::model::geometry::Geometry>(),
    );
}

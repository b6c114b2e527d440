//! The progress line of a long run on a terminal, fed by the interval stage's observer.
//!
//! In: [`intervals::Step`]s. Out: one line on stderr, only on a terminal and never for JSON.

use super::args::{CommonArgs, Format};
use crate::{emit, intervals, Options};
use std::io::IsTerminal;

/// The progress line of a long run on a terminal: what the interval stage is doing (stage,
/// block, worst deviation so far, `auto`'s round), on stderr, drawn only once the run has taken
/// [`ProgressLine::AFTER`] and only when stderr is a terminal and the format is not JSON (so
/// scripts, pipes and editors never see it). It is cleared before results are printed.
pub(super) struct ProgressLine {
    bar: indicatif::ProgressBar,
    /// Set once the run is over: the timer that would show the line must not draw it then.
    over: std::sync::Arc<std::sync::Mutex<bool>>,
}

/// What the intervals stage tells the progress line, in words.
struct Bar(indicatif::ProgressBar);

impl intervals::Observe for Bar {
    fn step(&self, step: intervals::Step) {
        use intervals::Step;
        self.0.set_message(match step {
            Step::Direct { block, blocks } => {
                format!("intervals: direct methods, block {block} of {blocks}")
            }
            Step::Search {
                block,
                blocks,
                curves,
                worst,
            } => {
                let worst = worst.map_or(String::new(), |w| {
                    format!(", worst deviation so far {}", emit::text::level(&w))
                });
                format!(
                    "intervals: searching block {block} of {blocks} ({curves} soft curves){worst}"
                )
            }
            Step::Explain { block, blocks } => {
                format!("intervals: explaining why block {block} of {blocks} has no assignment")
            }
            Step::Check => "intervals: checking every rule".to_string(),
            Step::Round { round } => format!("auto: choosing again (round {round}), solving again"),
        });
    }
}

impl ProgressLine {
    /// A run shorter than this shows no progress.
    const AFTER: std::time::Duration = std::time::Duration::from_secs(1);

    /// A progress line for this run if it may have one, observing `options`' interval stage.
    pub(super) fn start(common: &CommonArgs, options: &mut Options) -> Option<ProgressLine> {
        if common.format == Format::Json || !std::io::stderr().is_terminal() {
            return None;
        }
        let bar =
            indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::hidden());
        bar.set_style(
            indicatif::ProgressStyle::with_template("{spinner} {elapsed:>3} {wide_msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        bar.set_message("reading the model and picking corners");
        let over = std::sync::Arc::new(std::sync::Mutex::new(false));
        let (timer_bar, timer_over) = (bar.clone(), std::sync::Arc::clone(&over));
        // Without a thread the run simply has no progress line.
        let _ = std::thread::Builder::new()
            .name("meshc-progress".into())
            .spawn(move || {
                std::thread::sleep(Self::AFTER);
                let over = timer_over.lock().unwrap_or_else(|e| e.into_inner());
                if !*over {
                    timer_bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                    timer_bar.enable_steady_tick(std::time::Duration::from_millis(120));
                }
            });
        options.observer = intervals::Observer::new(std::sync::Arc::new(Bar(bar.clone())));
        Some(ProgressLine { bar, over })
    }

    /// Say what the command does now (the interval stage says the rest).
    pub(super) fn say(line: &Option<ProgressLine>, what: String) {
        if let Some(l) = line {
            l.bar.set_message(what);
        }
    }

    /// Run `print` with the line (if any) out of the way.
    pub(super) fn suspend<R>(line: &Option<ProgressLine>, print: impl FnOnce() -> R) -> R {
        match line {
            Some(l) => l.bar.suspend(print),
            None => print(),
        }
    }
}

impl Drop for ProgressLine {
    fn drop(&mut self) {
        let mut over = self.over.lock().unwrap_or_else(|e| e.into_inner());
        *over = true;
        self.bar.finish_and_clear();
    }
}

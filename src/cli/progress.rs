//! Progress bars (indicatif) and the one-line messages of long commands.
//!
//! Bars draw on stderr only when it is a terminal; `--quiet` hides them and
//! every message but errors and warnings.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use wavrad::hierarchy::Observer;

static QUIET: AtomicBool = AtomicBool::new(false);

/// Set once from `--quiet`.
pub fn set_quiet(q: bool) {
    QUIET.store(q, Ordering::Relaxed);
}

pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A one-line message (summary or progress note) on stderr, unless `--quiet`.
pub fn say(msg: impl AsRef<str>) {
    if !quiet() {
        eprintln!("{}", msg.as_ref());
    }
}

/// A warning: printed even with `--quiet`.
pub fn warn(msg: impl AsRef<str>) {
    eprintln!("warning: {}", msg.as_ref());
}

/// A bar of `len` steps, hidden when stderr is not a terminal or `--quiet`.
pub fn bar(len: u64, msg: impl Into<String>) -> ProgressBar {
    let target = if quiet() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let pb = ProgressBar::with_draw_target(Some(len), target);
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg:40} [{bar:30}] {pos}/{len} {elapsed}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    pb.set_message(msg.into());
    pb.enable_steady_tick(Duration::from_millis(200));
    pb
}

/// A spinner with the elapsed time and the step a long command is on,
/// hidden when stderr is not a terminal or `--quiet`.
pub fn step_bar() -> ProgressBar {
    let target = if quiet() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let pb = ProgressBar::with_draw_target(None, target);
    pb.set_style(
        ProgressStyle::with_template("{spinner} {elapsed:>4} {wide_msg}").expect("valid template"),
    );
    pb.enable_steady_tick(Duration::from_millis(200));
    pb
}

/// Refinement and solve progress of `project_kernel_observed` on a bar.
pub struct RefineBar {
    pub bar: ProgressBar,
}

impl RefineBar {
    pub fn new() -> RefineBar {
        RefineBar {
            bar: bar(0, "refine"),
        }
    }
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Observer for RefineBar {
    fn pass_started(&self, pass: usize, surfaces: usize) {
        self.bar.set_length(surfaces as u64);
        self.bar.set_position(0);
        self.bar
            .set_message(format!("refine pass {} (receivers)", pass + 1));
    }
    fn surface_refined(&self) {
        self.bar.inc(1);
    }
    fn clustering(&self, pass: usize, pairs: usize) {
        self.bar.set_message(format!(
            "cluster pass {}: {pairs} pairs with a cluster end",
            pass + 1
        ));
    }
    fn solving(&self, pass: usize, links: usize, channel: usize, channels: usize) {
        self.bar.set_message(format!(
            "solve pass {}: {links} links, channel {}/{channels}",
            pass + 1,
            channel + 1
        ));
    }
}

//! A progress display on stderr for long runs: a spinner naming the stage
//! that runs, shown only when stderr is a terminal and the grid is large
//! enough for the run to take a noticeable time; silent otherwise (pipes,
//! files, CI).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Duration;

/// Grids of at least this many points show the spinner: below it a solve
/// takes a few milliseconds and a spinner would only flicker.
pub const MIN_POINTS: usize = 20_000;

static BAR: Mutex<Option<ProgressBar>> = Mutex::new(None);

/// Start the display for a run on `points` grid points (no-op unless stderr
/// is a terminal and the grid is large).
pub fn start(points: usize) {
    if points < MIN_POINTS || !std::io::stderr().is_terminal() {
        return;
    }
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed} {msg}").unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(Duration::from_millis(100));
    if let Ok(mut b) = BAR.lock() {
        *b = Some(bar);
    }
}

/// A stage begins.
pub fn stage(name: &'static str) {
    if let Ok(b) = BAR.lock() {
        if let Some(bar) = b.as_ref() {
            bar.set_message(format!("stage: {name}"));
        }
    }
}

/// The run is over: clear the display.
pub fn finish() {
    if let Ok(mut b) = BAR.lock() {
        if let Some(bar) = b.take() {
            bar.finish_and_clear();
        }
    }
}

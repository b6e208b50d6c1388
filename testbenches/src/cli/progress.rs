//! The row-progress bar of a render.

use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::error::CliError;

/// A row-progress bar on stderr that appears only once rendering has taken longer than a moment
/// (and never when stderr is not a terminal).
pub struct RowProgress {
    bar: ProgressBar,
    started: Instant,
    shown: bool,
}

impl RowProgress {
    /// Time after which the bar appears.
    pub const DELAY: Duration = Duration::from_millis(300);

    /// A hidden bar over `rows` rows.
    pub fn new(rows: u32) -> Result<Self, CliError> {
        let bar =
            ProgressBar::with_draw_target(Some(u64::from(rows)), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] row {pos}/{len} ({eta})")
                .map_err(|e| CliError::Failure(e.to_string()))?
                .progress_chars("=> "),
        );
        Ok(RowProgress {
            bar,
            started: Instant::now(),
            shown: false,
        })
    }

    /// Starts a pass (`msg` names it).
    pub fn start(&mut self, msg: &'static str) {
        self.bar.set_message(msg);
        self.bar.set_position(0);
    }

    /// `done` rows of the current pass are finished.
    pub fn tick(&mut self, done: u32) {
        if !self.shown && self.started.elapsed() > Self::DELAY {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.set_position(u64::from(done));
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

//! The progress line a build shows on the terminal: the stage running, and while nesting the
//! pieces placed of both layers' total (the layers nest at once). It appears only once a build has run for a second (a
//! quick build prints nothing but its summary), draws only to a terminal (indicatif hides it
//! when standard error is redirected), and not at all with `--quiet`.

use std::sync::Mutex;
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::thread::JoinHandle;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::pipeline::Progress;
use crate::stage::nest::Placed;

/// How long a build runs before its progress line appears.
const DELAY: Duration = Duration::from_secs(1);

/// A build's progress line (see the module doc). [`Line::finish`] clears it.
pub(super) struct Line {
    bar: ProgressBar,
    /// Stops the thread that shows the line after [`DELAY`].
    stop: Option<Sender<()>>,
    shower: Option<JoinHandle<()>>,
    /// While nesting: per layer, its pieces placed and its pieces (the layers nest at once).
    nesting: Mutex<Option<[(usize, usize); 2]>>,
}

impl Line {
    /// A line that shows itself after [`DELAY`] when `shown`, else never.
    pub(super) fn start(shown: bool) -> Line {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        bar.set_style(spinner());
        let (stop, shower) = if shown {
            let (tx, rx) = mpsc::channel::<()>();
            let later = bar.clone();
            let shower = std::thread::spawn(move || {
                if rx.recv_timeout(DELAY) == Err(RecvTimeoutError::Timeout) {
                    later.set_draw_target(ProgressDrawTarget::stderr());
                    later.enable_steady_tick(Duration::from_millis(120));
                }
            });
            (Some(tx), Some(shower))
        } else {
            (None, None)
        };
        Line { bar, stop, shower, nesting: Mutex::new(None) }
    }

    /// Clears the line (and keeps it from appearing).
    pub(super) fn finish(mut self) {
        if let Some(stop) = self.stop.take() {
            // The thread may have ended already, after showing the line.
            let _ = stop.send(());
        }
        if let Some(shower) = self.shower.take() {
            let _ = shower.join();
        }
        self.bar.finish_and_clear();
    }
}

impl Progress for Line {
    fn stage(&self, name: &str) {
        let mut nesting = self.nesting.lock().unwrap_or_else(|e| e.into_inner());
        if nesting.take().is_some() {
            self.bar.set_style(spinner());
        }
        self.bar.set_message(name.to_string());
    }

    fn placed(&self, placed: Placed) {
        let mut nesting = self.nesting.lock().unwrap_or_else(|e| e.into_inner());
        let counts = nesting.get_or_insert_with(|| {
            self.bar.set_style(counter());
            self.bar.set_message("nesting");
            [(0, 0); 2]
        });
        counts[placed.layer.index()] = (placed.placed, placed.pieces);
        self.bar.set_length(counts.iter().map(|c| c.1 as u64).sum());
        self.bar.set_position(counts.iter().map(|c| c.0 as u64).sum());
    }
}

fn spinner() -> ProgressStyle {
    ProgressStyle::with_template("{spinner} {msg} {elapsed}")
        .unwrap_or_else(|_| ProgressStyle::default_spinner())
}

fn counter() -> ProgressStyle {
    ProgressStyle::with_template("{spinner} {msg} [{bar:30}] {pos}/{len} pieces placed {elapsed}")
        .map(|style| style.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar())
}

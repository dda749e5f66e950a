//! A progress line for runs that take more than a few seconds: after
//! [`DELAY`] without finishing, a command's work is announced on stderr and
//! the elapsed time (and the fraction done, when the command knows it) is
//! refreshed on one line until it ends. Only on a terminal: logs and pipes
//! stay clean.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How long a run goes quietly before the line appears.
pub const DELAY: Duration = Duration::from_secs(3);

/// The line's state, shared with its drawing thread.
struct Shared {
    done: AtomicBool,
    /// Fraction done × 1e6 (u64::MAX: unknown).
    fraction: AtomicU64,
}

/// A progress line; it disappears when dropped.
pub struct LongRun {
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl LongRun {
    /// Starts the clock for `what` ("simulating", "solving", ...).
    pub fn start(what: impl Into<String>) -> LongRun {
        let shared = Arc::new(Shared {
            done: AtomicBool::new(false),
            fraction: AtomicU64::new(u64::MAX),
        });
        let thread = std::io::stderr().is_terminal().then(|| {
            let shared = Arc::clone(&shared);
            let what = what.into();
            std::thread::spawn(move || draw(&what, &shared))
        });
        LongRun { shared, thread }
    }

    /// Reports the fraction done, 0..=1.
    pub fn set_fraction(&self, fraction: f64) {
        let f = (fraction.clamp(0.0, 1.0) * 1e6) as u64;
        self.shared.fraction.store(f, Ordering::Relaxed);
    }
}

fn draw(what: &str, shared: &Shared) {
    let start = Instant::now();
    let mut shown = false;
    while !shared.done.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(100));
        let elapsed = start.elapsed();
        if elapsed < DELAY || shared.done.load(Ordering::Relaxed) {
            continue;
        }
        let f = shared.fraction.load(Ordering::Relaxed);
        let done = if f == u64::MAX {
            String::new()
        } else {
            format!(", {:.0} % done", f as f64 / 1e4)
        };
        let mut err = std::io::stderr();
        let _ = write!(err, "\r{what}: {:.0} s{done}   ", elapsed.as_secs_f64());
        let _ = err.flush();
        shown = true;
    }
    if shown {
        let mut err = std::io::stderr();
        let _ = write!(err, "\r{:60}\r", "");
        let _ = err.flush();
    }
}

impl Drop for LongRun {
    fn drop(&mut self) {
        self.shared.done.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

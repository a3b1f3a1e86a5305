//! A progress line on stderr while a scene opens — its phase and how far — shown only when
//! stderr is a terminal and opening takes longer than a moment, so that fast opens, pipes
//! and logs get nothing.

use std::io::{IsTerminal, Write};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use crate::scene::Progress;

/// How long opening may take before the progress line appears.
const DELAY: Duration = Duration::from_millis(250);

/// A running progress line.
pub struct ProgressLine {
    done: Arc<(Mutex<bool>, Condvar)>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl ProgressLine {
    /// Starts reporting what `progress` says about opening `name`; nothing is printed unless
    /// it is still running after a quarter of a second, nor ever unless `show`.
    pub fn start(name: &str, progress: &Progress, show: bool) -> ProgressLine {
        let done = Arc::new((Mutex::new(false), Condvar::new()));
        let (d, p, name) = (Arc::clone(&done), progress.clone(), crate::safe::safe(name).to_string());
        let thread = if show && std::io::stderr().is_terminal() {
            std::thread::Builder::new().name("progress".into()).spawn(move || report(&name, &p, &d)).ok()
        } else {
            None
        };
        ProgressLine { done, thread }
    }

    /// Stops reporting and clears the line.
    pub fn finish(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        if let Ok(mut d) = self.done.0.lock() {
            *d = true;
        }
        self.done.1.notify_all();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for ProgressLine {
    fn drop(&mut self) {
        self.stop();
    }
}

fn report(name: &str, progress: &Progress, done: &(Mutex<bool>, Condvar)) {
    let start = Instant::now();
    let (lock, cv) = done;
    let Ok(mut finished) = lock.lock() else { return };
    let mut printed = false;
    loop {
        let wait = if start.elapsed() < DELAY { DELAY - start.elapsed() } else { Duration::from_millis(100) };
        let Ok((guard, _)) = cv.wait_timeout(finished, wait) else { return };
        finished = guard;
        if *finished {
            break;
        }
        if start.elapsed() < DELAY {
            continue;
        }
        let (phase, fraction) = progress.read();
        let mut err = std::io::stderr().lock();
        let pct = if fraction > 0.0 { format!(" {:.0} %", fraction * 100.0) } else { String::new() };
        let _ = write!(err, "\r\x1b[2Kopening {name}: {phase}{pct}… {:.1} s", start.elapsed().as_secs_f64());
        printed = true;
        let _ = err.flush();
    }
    if printed {
        let _ = write!(std::io::stderr(), "\r\x1b[2K");
    }
}

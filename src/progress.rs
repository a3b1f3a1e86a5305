//! A progress line on stderr while a scene opens, shown only when opening takes longer than
//! a moment, so that fast opens print nothing.

use std::io::{IsTerminal, Write};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// How long opening may take before the progress line appears.
const DELAY: Duration = Duration::from_millis(250);

struct State {
    stage: String,
    done: bool,
}

/// A running progress reporter.
pub struct Progress {
    shared: Arc<(Mutex<State>, Condvar)>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Progress {
    /// Starts reporting "opening NAME"; nothing is printed unless it is still running after
    /// a quarter of a second.
    pub fn start(name: &str) -> Progress {
        let shared = Arc::new((
            Mutex::new(State { stage: format!("opening {}", crate::safe::safe(name)), done: false }),
            Condvar::new(),
        ));
        let s = Arc::clone(&shared);
        let thread = std::thread::Builder::new().name("progress".into()).spawn(move || report(&s)).ok();
        Progress { shared, thread }
    }

    /// Names the current stage.
    pub fn stage(&self, what: &str) {
        if let Ok(mut st) = self.shared.0.lock() {
            st.stage = what.to_string();
        }
        self.shared.1.notify_all();
    }

    /// Stops reporting and clears the line.
    pub fn finish(mut self) {
        self.stop();
    }

    fn stop(&mut self) {
        if let Ok(mut st) = self.shared.0.lock() {
            st.done = true;
        }
        self.shared.1.notify_all();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.stop();
    }
}

fn report(shared: &(Mutex<State>, Condvar)) {
    let start = Instant::now();
    let tty = std::io::stderr().is_terminal();
    let (lock, cv) = shared;
    let Ok(mut st) = lock.lock() else { return };
    let mut shown = String::new();
    let mut printed = false;
    loop {
        let wait = if start.elapsed() < DELAY { DELAY - start.elapsed() } else { Duration::from_millis(100) };
        let Ok((guard, _)) = cv.wait_timeout(st, wait) else { return };
        st = guard;
        if st.done {
            break;
        }
        if start.elapsed() < DELAY {
            continue;
        }
        let mut err = std::io::stderr().lock();
        if tty {
            let _ = write!(err, "\r\x1b[2Ktrisect: {}… {:.1} s", st.stage, start.elapsed().as_secs_f64());
            printed = true;
        } else if shown != st.stage {
            let _ = writeln!(err, "trisect: {}…", st.stage);
            shown = st.stage.clone();
        }
        let _ = err.flush();
    }
    if printed {
        let _ = write!(std::io::stderr(), "\r\x1b[2K");
    }
}

//! How a long open reports where it is, and how it is stopped: a handle shared by the loader
//! (and the BVH build) and whoever shows progress — the viewer's status line, the command
//! line's progress on stderr. The loader says which phase it is in and how far, and asks
//! [`Progress::check`] often; once [`Progress::cancel`] is called, the next check returns
//! [`Cancelled`] and the open unwinds, dropping what it built.

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

/// The open was cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cancelled;

impl std::fmt::Display for Cancelled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("cancelled")
    }
}

/// A shared progress and cancellation handle (cheap to clone: all clones are one handle).
#[derive(Debug, Clone, Default)]
pub struct Progress {
    inner: Arc<Inner>,
}

#[derive(Debug, Default)]
struct Inner {
    phase: Mutex<String>,
    /// The phase's fraction done, in millionths.
    done: AtomicU32,
    cancelled: AtomicBool,
    /// How many times the work asked whether to go on (for the test that it asks often).
    checks: AtomicU32,
}

impl Progress {
    /// A fresh handle.
    pub fn new() -> Progress {
        Progress::default()
    }

    /// Starts a phase ("reading geometry", "building the BVH"), at 0 %.
    pub fn phase(&self, name: &str) {
        if let Ok(mut p) = self.inner.phase.lock() {
            name.clone_into(&mut p);
        }
        self.inner.done.store(0, Ordering::Relaxed);
    }

    /// How far the phase is, 0..=1.
    pub fn fraction(&self, f: f64) {
        let v = (f.clamp(0.0, 1.0) * 1e6) as u32;
        self.inner.done.store(v, Ordering::Relaxed);
    }

    /// The phase and its fraction done.
    pub fn read(&self) -> (String, f64) {
        let phase = self.inner.phase.lock().map(|p| p.clone()).unwrap_or_default();
        (phase, self.inner.done.load(Ordering::Relaxed) as f64 / 1e6)
    }

    /// Asks the work to stop at its next check.
    pub fn cancel(&self) {
        self.inner.cancelled.store(true, Ordering::SeqCst);
    }

    /// Whether [`Progress::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.inner.cancelled.load(Ordering::Relaxed)
    }

    /// `Err(Cancelled)` once the open is cancelled: the work calls it often (between
    /// phases, per primitive instance, per clustering pass).
    #[inline]
    pub fn check(&self) -> Result<(), Cancelled> {
        self.inner.checks.fetch_add(1, Ordering::Relaxed);
        if self.is_cancelled() { Err(Cancelled) } else { Ok(()) }
    }

    /// How many checks the work has made so far.
    pub fn checks(&self) -> u32 {
        self.inner.checks.load(Ordering::Relaxed)
    }
}

//! Stopping a run from Python while it holds no GIL: Ctrl-C (a pending signal, which only the main
//! thread sees) is looked for at most every `CHECK_EVERY`, each look a short hold of the GIL, and the
//! exception it raised is kept to be raised once the run has returned.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use pyo3::prelude::*;

/// Time between two looks for a pending signal.
const CHECK_EVERY: Duration = Duration::from_millis(50);

/// Whether a run should stop, and why.
pub(crate) struct StopCheck {
    /// Whether the run's thread is Python's main thread (only it receives signals).
    on_main_thread: bool,
    last_look: Mutex<Instant>,
    raised: Mutex<Option<PyErr>>,
}

impl StopCheck {
    /// A check for a run started from the current thread.
    pub(crate) fn new(py: Python<'_>) -> PyResult<StopCheck> {
        let threading = py.import("threading")?;
        let current = threading.call_method0("current_thread")?;
        let main = threading.call_method0("main_thread")?;
        Ok(StopCheck {
            on_main_thread: current.is(&main),
            last_look: Mutex::new(Instant::now()),
            raised: Mutex::new(None),
        })
    }

    /// Whether the run should stop: an exception was kept, or a pending signal raises one now.
    /// Called without the GIL; takes it only when a look is due.
    pub(crate) fn should_stop(&self) -> bool {
        if self.raised.lock().map(|r| r.is_some()).unwrap_or(true) {
            return true;
        }
        if !self.on_main_thread {
            return false;
        }
        let Ok(mut last) = self.last_look.lock() else {
            return true;
        };
        if last.elapsed() < CHECK_EVERY {
            return false;
        }
        *last = Instant::now();
        drop(last);
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(err) => {
                self.keep(err);
                true
            }
        }
    }

    /// Keeps `err` (a callback's exception) to raise when the run returns; the run then stops.
    pub(crate) fn keep(&self, err: PyErr) {
        if let Ok(mut raised) = self.raised.lock() {
            raised.get_or_insert(err);
        }
    }

    /// The exception that stopped the run, if one did.
    pub(crate) fn take(&self) -> Option<PyErr> {
        self.raised.lock().ok().and_then(|mut r| r.take())
    }
}

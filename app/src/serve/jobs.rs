//! Job slots shared by every tab: at most `capacity` jobs of a kind run at once (plans and
//! landscapes on as many cores as the server was given, one training), the others wait in order of
//! arrival. A waiting job is told its place in the queue whenever it changes, and leaves the queue
//! as soon as its `should_stop` answers true (a newer request, a cancel, its tab closing).
//!
//! Waiting happens on the job's own blocking thread, never on an async worker.

use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::Duration;

/// How often a waiting job looks at its `should_stop`.
const STOP_POLL: Duration = Duration::from_millis(10);

/// Slots for one kind of job.
#[derive(Debug)]
pub struct Slots {
    capacity: usize,
    state: Mutex<State>,
    changed: Condvar,
}

#[derive(Debug, Default)]
struct State {
    running: usize,
    /// Tickets of the waiting jobs, first come first.
    waiting: VecDeque<u64>,
    next_ticket: u64,
}

/// A running job's slot; dropping it frees the slot.
#[derive(Debug)]
pub struct Permit {
    slots: Arc<Slots>,
}

impl Drop for Permit {
    fn drop(&mut self) {
        let mut state = self.slots.lock();
        state.running -= 1;
        drop(state);
        self.slots.changed.notify_all();
    }
}

impl Slots {
    /// Slots for `capacity` jobs at once (at least one).
    pub fn new(capacity: usize) -> Arc<Slots> {
        Arc::new(Slots {
            capacity: capacity.max(1),
            state: Mutex::new(State::default()),
            changed: Condvar::new(),
        })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Jobs running now.
    pub fn running(&self) -> usize {
        self.lock().running
    }

    /// Jobs waiting now.
    pub fn queued(&self) -> usize {
        self.lock().waiting.len()
    }

    /// Waits for a slot (blocking this thread); `None` when `should_stop` answered true first.
    /// `on_queued(place)` is called when the job has to wait and whenever its place changes
    /// (1: next to run), outside the lock.
    pub fn acquire(
        self: &Arc<Self>,
        should_stop: &dyn Fn() -> bool,
        on_queued: &mut dyn FnMut(usize),
    ) -> Option<Permit> {
        let mut state = self.lock();
        let ticket = state.next_ticket;
        state.next_ticket += 1;
        state.waiting.push_back(ticket);
        let mut told = None;
        loop {
            let place = state.waiting.iter().position(|&t| t == ticket).map_or(1, |i| i + 1);
            if place == 1 && state.running < self.capacity {
                state.waiting.pop_front();
                state.running += 1;
                drop(state);
                // The next in line may fit too.
                self.changed.notify_all();
                return Some(Permit { slots: self.clone() });
            }
            if told != Some(place) {
                told = Some(place);
                drop(state);
                on_queued(place);
                state = self.lock();
                continue;
            }
            if should_stop() {
                state.waiting.retain(|&t| t != ticket);
                drop(state);
                self.changed.notify_all();
                return None;
            }
            state = self
                .changed
                .wait_timeout(state, STOP_POLL)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
    }
}

/// Runs `work` on a blocking thread (file reads and writes, parsing a large file) and waits for it
/// without holding an async worker.
pub async fn off_runtime<T: Send + 'static>(
    work: impl FnOnce() -> anyhow::Result<T> + Send + 'static,
) -> anyhow::Result<T> {
    tokio::task::spawn_blocking(work)
        .await
        .map_err(|err| anyhow::anyhow!("a background task failed: {err}"))?
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicBool, Ordering};

    use super::*;

    #[test]
    fn jobs_beyond_capacity_wait_in_order_and_a_stopped_one_leaves() {
        let slots = Slots::new(1);
        let first = slots.acquire(&|| false, &mut |_| panic!("a free slot is taken at once"));
        assert!(first.is_some());
        assert_eq!(slots.running(), 1);
        // A stopped waiter leaves the queue after being told its place.
        let mut places = Vec::new();
        let stopped = slots.acquire(&|| true, &mut |p| places.push(p));
        assert!(stopped.is_none());
        assert_eq!(places, [1]);
        assert_eq!(slots.queued(), 0);
        // A waiter runs once the slot is freed.
        let go = Arc::new(AtomicBool::new(false));
        let (s, g) = (slots.clone(), go.clone());
        let waiter = std::thread::spawn(move || {
            let mut places = Vec::new();
            let permit = s.acquire(&|| false, &mut |p| {
                places.push(p);
                g.store(true, Ordering::SeqCst);
            });
            (permit.is_some(), places)
        });
        let t0 = std::time::Instant::now();
        while !go.load(Ordering::SeqCst) && t0.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(1));
        }
        assert_eq!(slots.queued(), 1);
        drop(first);
        let (ran, places) = waiter.join().expect("waiter");
        assert!(ran);
        assert_eq!(places, [1]);
        assert_eq!(slots.running(), 0, "its permit was dropped with the thread's result");
    }
}

//! Job slots shared by every tab. Each kind of job has slots of its own, so a job a person waits
//! on never queues behind batch work: plans, landscapes and samples (`Interactive`) on as many
//! cores as the server was given; executions in the simulator (paced to the wall clock, asleep most
//! of the time) on `limits::MAX_EXECUTIONS`; recordings one at a time; trainings one at a time.
//! Within a kind, the jobs beyond its capacity wait in order of arrival. A waiting job is told its
//! place in the queue whenever it changes, and leaves the queue as soon as its `should_stop`
//! answers true (a newer request, a cancel, its tab closing).
//!
//! Interactive jobs run on the runtime's blocking threads at the server's own priority; batch jobs
//! (executions, recordings, trainings) each run on a thread of their own at a lower OS priority
//! (`BATCH_NICE`, Linux), so on a busy machine the cores go to what a person is waiting for.
//! Waiting happens on the job's own thread, never on an async worker.

use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::Duration;

/// How often a waiting job looks at its `should_stop`.
const STOP_POLL: Duration = Duration::from_millis(10);

/// The nice value of a batch job's thread (0 is a server's usual, 19 the lowest priority), or the
/// server's own when that is lower already: under load the kernel gives a nice-0 thread about nine
/// times the CPU of a nice-10 one.
pub const BATCH_NICE: i32 = 10;

/// What a job is: which slots it takes, and the priority its thread runs at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobKind {
    /// A plan, a landscape, a concept's samples: a person is waiting for the answer.
    Interactive,
    /// A plan carried out in the simulator, paced to the wall clock.
    Execution,
    /// A recording of a plan or an execution (`.rrd`).
    Recording,
    /// A concept trained into the library.
    Training,
}

impl JobKind {
    /// Whether the job is batch work: it runs on a thread of its own at `BATCH_NICE`.
    pub fn is_batch(self) -> bool {
        self != JobKind::Interactive
    }
}

/// The slots of every kind of job, shared by every tab.
#[derive(Debug)]
pub struct JobSlots {
    /// Plans, landscapes and samples: the cores given.
    pub interactive: Arc<Slots>,
    /// Executions in the simulator (`limits::MAX_EXECUTIONS`).
    pub executions: Arc<Slots>,
    /// Recordings (`limits::MAX_RECORDINGS`).
    pub recordings: Arc<Slots>,
    /// Trainings (`limits::MAX_TRAININGS`).
    pub trainings: Arc<Slots>,
}

impl JobSlots {
    /// Slots for `cores` interactive jobs at once and the caps of `limits` for the others.
    pub fn new(cores: usize) -> JobSlots {
        JobSlots {
            interactive: Slots::new(cores),
            executions: Slots::new(super::limits::MAX_EXECUTIONS),
            recordings: Slots::new(super::limits::MAX_RECORDINGS),
            trainings: Slots::new(super::limits::MAX_TRAININGS),
        }
    }

    /// The slots a job of `kind` takes.
    pub fn of(&self, kind: JobKind) -> &Arc<Slots> {
        match kind {
            JobKind::Interactive => &self.interactive,
            JobKind::Execution => &self.executions,
            JobKind::Recording => &self.recordings,
            JobKind::Training => &self.trainings,
        }
    }
}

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

/// Runs `job` (which waits for its slot, then works) on a thread fit for `kind`: a blocking thread
/// of the runtime for interactive work; for batch work a thread of its own, whose priority is
/// lowered to `BATCH_NICE` first (a lowered priority cannot be raised again without privileges, so
/// such a thread is never handed back to the runtime's pool). `Err` when no thread could be started.
pub fn spawn_for(kind: JobKind, job: impl FnOnce() + Send + 'static) -> std::io::Result<()> {
    if !kind.is_batch() {
        drop(tokio::task::spawn_blocking(job));
        return Ok(());
    }
    std::thread::Builder::new()
        .name("srem-batch".to_string())
        .spawn(move || {
            lower_this_threads_priority(this_threads_nice().max(BATCH_NICE));
            job();
        })
        .map(drop)
}

/// Sets the calling thread's nice value to `nice` (Linux: nice is per thread, and the threads it
/// starts inherit it). Elsewhere, and when the kernel refuses, the thread keeps its priority.
fn lower_this_threads_priority(nice: i32) {
    #[cfg(target_os = "linux")]
    // SAFETY: `gettid` and `setpriority` only read their integer arguments and change this
    // thread's scheduling weight; no memory is shared with the call. A refusal (a sandbox without
    // the permission) leaves the thread at the server's priority, where it would be without it.
    unsafe {
        libc::setpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t, nice);
    }
    #[cfg(not(target_os = "linux"))]
    let _ = nice;
}

/// This thread's nice value (Linux; 0 elsewhere).
pub fn this_threads_nice() -> i32 {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: as in `lower_this_threads_priority`; `getpriority` only reads this thread's
        // scheduling parameters.
        unsafe { libc::getpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t) }
    }
    #[cfg(not(target_os = "linux"))]
    0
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

    #[test]
    fn an_interactive_job_takes_its_slot_while_every_batch_slot_is_held() {
        let slots = JobSlots::new(1);
        let held: Vec<Permit> = [JobKind::Execution, JobKind::Recording, JobKind::Training]
            .into_iter()
            .flat_map(|kind| {
                let of_kind = slots.of(kind).clone();
                (0..of_kind.capacity)
                    .map(move |_| of_kind.acquire(&|| false, &mut |_| panic!("a free slot is taken at once")))
                    .collect::<Vec<_>>()
            })
            .flatten()
            .collect();
        assert_eq!(held.len(), super::super::limits::MAX_EXECUTIONS + 2);
        let plan = slots
            .of(JobKind::Interactive)
            .acquire(&|| true, &mut |_| panic!("a plan never queues behind batch work"));
        assert!(plan.is_some());
        // Each batch kind is full: one more would wait (and leaves, being told to stop).
        let mut told = Vec::new();
        assert!(
            slots
                .of(JobKind::Execution)
                .acquire(&|| true, &mut |p| told.push(p))
                .is_none()
        );
        assert_eq!(told, [1]);
    }

    #[tokio::test]
    async fn batch_jobs_run_at_a_lower_priority_and_interactive_ones_at_the_servers() {
        let own = this_threads_nice();
        let (tx, rx) = std::sync::mpsc::channel();
        for kind in [
            JobKind::Interactive,
            JobKind::Execution,
            JobKind::Recording,
            JobKind::Training,
        ] {
            let tx = tx.clone();
            spawn_for(kind, move || tx.send((kind, this_threads_nice())).expect("send")).expect("thread");
        }
        drop(tx);
        let mut seen: Vec<(JobKind, i32)> = rx.iter().collect();
        seen.sort_by_key(|(kind, _)| kind.is_batch());
        assert_eq!(seen.len(), 4);
        assert_eq!(
            seen[0],
            (JobKind::Interactive, own),
            "interactive work keeps the server's priority"
        );
        for (kind, nice) in &seen[1..] {
            #[cfg(target_os = "linux")]
            assert_eq!(*nice, own.max(BATCH_NICE), "{kind:?}");
            #[cfg(not(target_os = "linux"))]
            assert_eq!(*nice, own, "{kind:?}");
        }
    }
}

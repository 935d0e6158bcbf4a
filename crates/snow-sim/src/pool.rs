//! The worker threads a simulation runs on: how many, whether each is
//! bound to a core, and whether the idle ones wait for work by polling or
//! by sleeping.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use crate::SetupError;

/// A simulation's own pool of worker threads (see
/// [`SimulationBuilder::threads`](crate::SimulationBuilder::threads)).
#[derive(Debug, Clone)]
pub(crate) struct WorkerPool {
    pool: Arc<rayon::ThreadPool>,
    /// While a call runs, the workers not running it poll for work.
    spin: bool,
}

impl WorkerPool {
    /// A pool of `threads` workers (none: the simulation uses rayon's
    /// global pool), bound to cores if `pin`, polling for work if `spin`.
    pub(crate) fn new(threads: Option<usize>, pin: bool, spin: bool) -> Result<Option<Self>, SetupError> {
        let refuse = |threads: usize, reason: &str| SetupError::Threads {
            threads,
            reason: reason.into(),
        };
        let t = match threads {
            Some(0) => return Err(refuse(0, "at least one thread is needed")),
            Some(t) => t,
            None if pin || spin => {
                return Err(refuse(
                    0,
                    "placing threads or letting them poll needs a pool of the simulation's own: set threads(n) too",
                ))
            }
            None => return Ok(None),
        };
        let mut pool = rayon::ThreadPoolBuilder::new().num_threads(t);
        if pin {
            let cores = core_affinity::get_core_ids()
                .filter(|c| !c.is_empty())
                .ok_or_else(|| refuse(t, "the system does not list the cores this process may use"))?;
            pool = pool.start_handler(move |i| {
                // a thread the system will not move runs where it was put
                let _ = core_affinity::set_for_current(cores[i % cores.len()]);
            });
        }
        let pool = pool.build().map_err(|e| refuse(t, &e.to_string()))?;
        Ok(Some(Self {
            pool: Arc::new(pool),
            spin,
        }))
    }

    /// Runs `f` on one of the workers. With polling, each other worker
    /// meanwhile runs a loop that takes any work the pool has (the halves
    /// of the force pass) and otherwise spins, until `f` returns or
    /// unwinds; rayon would let it fall asleep between two parallel
    /// sections and wake it for the next.
    pub(crate) fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.install(|| {
            if !self.spin || self.pool.current_num_threads() < 2 {
                return f();
            }
            let polling = Arc::new(Polling::default());
            let _stop = StopOnDrop(polling.clone());
            let caller = rayon::current_thread_index();
            self.pool.spawn_broadcast(move |worker| {
                // the worker running `f` takes its copy only while it waits
                // in a parallel section: it must not stay
                if Some(worker.index()) == caller {
                    return;
                }
                // counted before the flag is read: a loop that has not seen
                // the end of its call is waited for (see `StopOnDrop`)
                polling.active.fetch_add(1, Ordering::SeqCst);
                while !polling.stop.load(Ordering::SeqCst) {
                    if rayon::yield_now() == Some(rayon::Yield::Idle) {
                        std::hint::spin_loop();
                    }
                }
                polling.active.fetch_sub(1, Ordering::SeqCst);
            });
            f()
        })
    }
}

/// The polling loops of one call: the flag that ends them and how many run.
#[derive(Default)]
struct Polling {
    stop: AtomicBool,
    active: AtomicUsize,
}

/// Ends the polling loops of a call when dropped, on return or unwind
/// alike, and waits until they have ended. A loop left running past its
/// call could take a piece of the next call's work, and wait inside it for
/// the rest; there it would find its copy of the next call's loop, which
/// polls until that call ends, on top of the piece the call waits for: the
/// two would wait for each other for ever.
struct StopOnDrop(Arc<Polling>);

impl Drop for StopOnDrop {
    fn drop(&mut self) {
        self.0.stop.store(true, Ordering::SeqCst);
        // a loop counted after this sees the flag before it takes any work
        while self.0.active.load(Ordering::SeqCst) > 0 {
            std::hint::spin_loop();
        }
    }
}

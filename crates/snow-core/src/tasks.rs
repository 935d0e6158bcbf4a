//! How a pass over the grains is cut into parallel tasks.
//!
//! Every pass that treats each grain alone (the integrator's half steps,
//! local damping, the stability monitor, the domain check) cuts the store
//! into the same contiguous ranges: a few per thread, so that the threads
//! share the grains about evenly, and none so short that handing it out
//! costs more than its work. The ranges are in store order, so a pass that
//! keeps the first answer of the first range that has one gives the answer
//! of a pass over the whole store, whatever the thread count.
//!
//! [`map_tasks`] and [`map_ranges`] run such a pass: on the current rayon
//! pool when it has more than one thread and the `parallel` feature is on,
//! else on the calling thread, as one task.

use std::ops::Range;

use crate::KinematicsMut;

/// Fewest grains in a task (below this a task costs more to hand out than
/// its work saves).
pub const MIN_GRAINS_PER_TASK: usize = 1024;

/// Tasks per thread: a few, so that a thread held up by the host leaves
/// little of the pass to the others.
pub const TASKS_PER_THREAD: usize = 4;

/// Grains per task of a pass over `n` grains on `threads` threads:
/// [`TASKS_PER_THREAD`] tasks per thread, at least [`MIN_GRAINS_PER_TASK`]
/// grains each (a single task when `n` is no more than that).
pub fn grains_per_task(n: usize, threads: usize) -> usize {
    n.div_ceil(TASKS_PER_THREAD * threads.max(1)).max(MIN_GRAINS_PER_TASK)
}

/// The ranges of `per_task` grains (the last one shorter if need be) that
/// cover `0..n`, in store order; one empty range for `n = 0`, and
/// `per_task = 0` counts as 1.
pub fn task_ranges(n: usize, per_task: usize) -> impl ExactSizeIterator<Item = Range<usize>> {
    let per_task = per_task.max(1);
    let tasks = n.div_ceil(per_task).max(1);
    (0..tasks).map(move |c| c * per_task..((c + 1) * per_task).min(n))
}

/// `f(first, task)` of each task of [`grains_per_task`] grains of
/// `grains`, `first` being the store index of the task's first grain; the
/// answers in store order. In parallel when the pool has more than one
/// thread (see the module documentation), else one call on all the grains.
pub fn map_tasks<T: Send>(grains: KinematicsMut<'_>, f: impl Fn(usize, KinematicsMut<'_>) -> T + Sync) -> Vec<T> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        let threads = rayon::current_num_threads();
        let per_task = grains_per_task(grains.len(), threads);
        if threads > 1 && grains.len() > per_task {
            return grains
                .into_tasks(per_task)
                .into_par_iter()
                .map(|(first, task)| f(first, task))
                .collect();
        }
    }
    vec![f(0, grains)]
}

/// `f(range)` of each task range of [`grains_per_task`] of the grains
/// `0..n`; the answers in store order. In parallel when the pool has more
/// than one thread, else one call on `0..n`.
pub fn map_ranges<T: Send>(n: usize, f: impl Fn(Range<usize>) -> T + Sync) -> Vec<T> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        let threads = rayon::current_num_threads();
        let per_task = grains_per_task(n, threads);
        if threads > 1 && n > per_task {
            return task_ranges(n, per_task)
                .collect::<Vec<_>>()
                .into_par_iter()
                .map(&f)
                .collect();
        }
    }
    vec![f(0..n)]
}

impl<'a> KinematicsMut<'a> {
    /// The grains cut into the ranges of [`task_ranges`], each with the
    /// store index of its first grain, in store order.
    pub fn into_tasks(self, per_task: usize) -> Vec<(usize, KinematicsMut<'a>)> {
        let ranges = task_ranges(self.len(), per_task);
        let mut tasks = Vec::with_capacity(ranges.len());
        let mut rest = self;
        for range in ranges {
            let (task, tail) = rest.split_at(range.len());
            tasks.push((range.start, task));
            rest = tail;
        }
        tasks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Material, MaterialTable, ParticleSpec, Particles};
    use glam::DVec3;

    #[test]
    fn the_ranges_cover_the_store_once_in_order() {
        for (n, per_task) in [(0, 5), (1, 5), (5, 5), (6, 5), (17, 4), (3, 0)] {
            let ranges: Vec<_> = task_ranges(n, per_task).collect();
            assert_eq!(ranges.first().map(|r| r.start), Some(0), "n {n}, per task {per_task}");
            assert_eq!(ranges.last().map(|r| r.end), Some(n), "n {n}, per task {per_task}");
            for pair in ranges.windows(2) {
                assert_eq!(pair[0].end, pair[1].start, "n {n}, per task {per_task}");
            }
            assert!(
                ranges.iter().all(|r| r.len() <= per_task.max(1)),
                "n {n}, per task {per_task}: {ranges:?}"
            );
        }
    }

    #[test]
    fn a_few_tasks_per_thread_of_at_least_the_smallest_size() {
        assert_eq!(grains_per_task(20_000, 2), 2500);
        assert_eq!(grains_per_task(20_000, 1), 5000);
        assert_eq!(grains_per_task(2_000, 2), MIN_GRAINS_PER_TASK);
        assert_eq!(grains_per_task(20_000, 0), 5000);
    }

    #[test]
    fn the_tasks_hold_the_grains_of_their_ranges() {
        let table = MaterialTable::single(Material::ICE).expect("valid material");
        let mut p = Particles::new();
        for k in 0..10 {
            p.add(ParticleSpec::new(DVec3::new(k as f64, 0.0, 0.0), 0.1), &table)
                .expect("valid grain");
        }
        let tasks = p.kinematics_mut().into_tasks(4);
        let firsts: Vec<_> = tasks.iter().map(|(first, _)| *first).collect();
        assert_eq!(firsts, [0, 4, 8]);
        for (first, task) in &tasks {
            for (k, x) in task.position.iter().enumerate() {
                assert_eq!(x.x, (first + k) as f64);
            }
        }
        assert_eq!(tasks.iter().map(|(_, t)| t.len()).sum::<usize>(), 10);
    }

    #[test]
    fn the_passes_answer_in_store_order_on_any_pool() {
        let n = 3 * MIN_GRAINS_PER_TASK + 17;
        let table = MaterialTable::single(Material::ICE).expect("valid material");
        let mut p = Particles::new();
        for k in 0..n {
            p.add(ParticleSpec::new(DVec3::new(k as f64, 0.0, 0.0), 0.1), &table)
                .expect("valid grain");
        }
        let serial_ranges: Vec<_> = std::iter::once(0..n).collect();
        let serial_firsts = vec![0];
        let run = |p: &mut Particles| {
            let ranges = map_ranges(n, |r| r);
            let firsts = map_tasks(p.kinematics_mut(), |first, task| {
                // every task sees its own grains, from its first on
                assert!(task.position.iter().enumerate().all(|(k, x)| x.x == (first + k) as f64));
                first
            });
            (ranges, firsts)
        };
        #[cfg(feature = "parallel")]
        {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(2)
                .build()
                .expect("a pool of two threads");
            let (ranges, firsts) = pool.install(|| run(&mut p));
            let per_task = grains_per_task(n, 2);
            assert_eq!(ranges, task_ranges(n, per_task).collect::<Vec<_>>());
            assert_eq!(firsts, ranges.iter().map(|r| r.start).collect::<Vec<_>>());
            assert!(firsts.len() > 1, "{firsts:?}");
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .expect("a pool of one thread");
            assert_eq!(one.install(|| run(&mut p)), (serial_ranges, serial_firsts));
        }
        #[cfg(not(feature = "parallel"))]
        assert_eq!(run(&mut p), (serial_ranges, serial_firsts));
    }
}

//! Independent per-item work (a plate's solid, a plate's fabrication plan,
//! a contact's joint as asked) spread over the machine's cores, with the
//! results in item order: the output is the same whatever the number of
//! threads, so a stage that maps with [`map`] stays a pure function of its
//! inputs.
//!
//! The thread count is the machine's available parallelism, or
//! `PLATESD_THREADS` when set (`PLATESD_THREADS=1` keeps every stage on the
//! calling thread). It is read once per process. A map over fewer than
//! [`MIN_ITEMS`] items runs on the calling thread: on a model of a few
//! hundred plates (the 143-plate hexshell) spawning costs more than it saves.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Below this many items a map runs on the calling thread.
pub const MIN_ITEMS: usize = 512;

/// Items a worker takes at a time: small enough to balance plates of
/// unequal cost, large enough that taking costs nothing beside them.
const BLOCK: usize = 64;

/// The stack of a worker: as the main thread's, for the deep recursion of
/// the mesh Booleans.
const STACK: usize = 8 << 20;

/// How many threads a map may use (at least 1).
pub fn threads() -> usize {
    static THREADS: OnceLock<usize> = OnceLock::new();
    *THREADS.get_or_init(|| {
        std::env::var("PLATESD_THREADS")
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .filter(|&n| n > 0)
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    })
}

/// `f` of every item, in item order, on up to `threads` threads (the
/// calling one among them). A panic in `f` is raised again on the caller.
pub fn map_with<T: Sync, R: Send>(
    threads: usize,
    items: &[T],
    f: impl Fn(usize, &T) -> R + Sync,
) -> Vec<R> {
    let workers = threads.min(items.len().div_ceil(BLOCK));
    if workers <= 1 || items.len() < MIN_ITEMS {
        return items.iter().enumerate().map(|(i, t)| f(i, t)).collect();
    }
    let next = AtomicUsize::new(0);
    let work = || {
        let mut done: Vec<(usize, Vec<R>)> = Vec::new();
        loop {
            let start = next.fetch_add(BLOCK, Ordering::Relaxed);
            if start >= items.len() {
                return done;
            }
            let end = (start + BLOCK).min(items.len());
            let block = items[start..end]
                .iter()
                .enumerate()
                .map(|(i, t)| f(start + i, t))
                .collect();
            done.push((start, block));
        }
    };
    let mut blocks = std::thread::scope(|s| {
        let spawned: Vec<_> = (1..workers)
            .filter_map(|_| {
                std::thread::Builder::new()
                    .stack_size(STACK)
                    .spawn_scoped(s, work)
                    .ok()
            })
            .collect();
        let mut blocks = work();
        for handle in spawned {
            match handle.join() {
                Ok(more) => blocks.extend(more),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        blocks
    });
    blocks.sort_unstable_by_key(|(start, _)| *start);
    let mut out = Vec::with_capacity(items.len());
    for (_, block) in blocks {
        out.extend(block);
    }
    out
}

/// [`map_with`] on [`threads`] threads.
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(usize, &T) -> R + Sync) -> Vec<R> {
    map_with(threads(), items, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_in_item_order_whatever_the_threads() {
        let items: Vec<u64> = (0..5_000).collect();
        let one = map_with(1, &items, |i, x| (i as u64) * 1_000 + x % 7);
        for threads in [2, 3, 8] {
            assert_eq!(
                map_with(threads, &items, |i, x| (i as u64) * 1_000 + x % 7),
                one
            );
        }
        assert_eq!(one[4_999], 4_999_000 + 4_999 % 7);
    }

    #[test]
    fn a_large_map_runs_on_several_threads_and_a_small_one_on_the_caller() {
        let caller = std::thread::current().id();
        let items = vec![(); 4 * MIN_ITEMS];
        let ids = map_with(2, &items, |_, _| {
            // Long enough that the second worker takes blocks too.
            std::thread::sleep(std::time::Duration::from_micros(200));
            std::thread::current().id()
        });
        assert!(ids.iter().any(|id| *id != caller));
        let small = map_with(2, &items[..MIN_ITEMS - 1], |_, _| {
            std::thread::current().id()
        });
        assert!(small.iter().all(|id| *id == caller));
    }

    #[test]
    fn a_panic_in_a_worker_reaches_the_caller() {
        let items = vec![0u8; 4 * MIN_ITEMS];
        let caught = std::panic::catch_unwind(|| {
            map_with(2, &items, |i, _| {
                assert!(i != 3 * MIN_ITEMS, "item {i}");
            })
        });
        assert!(caught.is_err());
    }
}

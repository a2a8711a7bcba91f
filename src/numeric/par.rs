//! Parallel maps whose closure is a trait object.
//!
//! rayon's machinery (its jobs, joins and producer bridges) is generic over
//! the closure it runs: every `par_iter().map(closure).collect()` compiles a
//! copy of it for its own closure type. These functions take the closure as
//! `&dyn Fn`, so the machinery is compiled once per result type, not once per
//! call site.
//!
//! Semantics: [`map`] returns `f(i)` for `i` in `0..n`, in index order; the
//! work is split among rayon's threads, which changes neither the values nor
//! their order (each `f(i)` is evaluated once, by itself). No reduction is
//! done here: a caller that folds the values folds them in index order,
//! serially. No units: indices in, the caller's values out.
//!
//! The module is crate-internal: its examples are the unit tests below.

use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `[f(0), f(1), ..., f(n - 1)]`, evaluated in parallel, in index order.
pub fn map<T: Send>(n: usize, f: &(dyn Fn(usize) -> T + Sync)) -> Vec<T> {
    map_min(n, 1, f)
}

/// [`map`] with each of rayon's tasks given at least `min_len` indices
/// (`with_min_len`: fewer, longer tasks for cheap items; the same values).
pub fn map_min<T: Send>(n: usize, min_len: usize, f: &(dyn Fn(usize) -> T + Sync)) -> Vec<T> {
    let mut out: Vec<T> = Vec::with_capacity(n);
    let slots = Slots(out.as_mut_ptr());
    for_each_index(n, min_len, &|i| {
        let v = f(i);
        // SAFETY: i < n, the capacity, and `for_each_index` calls this
        // once for each i, so each slot is written once, by one thread.
        unsafe { slots.at(i).write(v) }
    });
    // SAFETY: the n slots are written (`for_each_index` returned; a panic
    // in `f` unwinds past this, leaking the values written, never reading
    // an unwritten slot).
    unsafe { out.set_len(n) };
    out
}

/// `f(i)` for each `i` in `0..n`, once each, in parallel: the one copy of
/// rayon's iterator machinery behind [`map`], [`try_map`] and
/// [`for_each_chunk_mut`], whatever their types.
fn for_each_index(n: usize, min_len: usize, f: &(dyn Fn(usize) + Sync)) {
    (0..n)
        .into_par_iter()
        .with_min_len(min_len.max(1))
        .for_each(f);
}

/// The start of an output buffer, shared by the tasks that write its
/// disjoint elements.
struct Slots<T>(*mut T);

// SAFETY: the tasks write disjoint elements (each index once), so sharing
// the pointer is sending each element's value to one thread.
unsafe impl<T: Send> Sync for Slots<T> {}

impl<T> Slots<T> {
    /// The pointer to element `i` (a method, so that closures capture the
    /// whole `Slots`, which is `Sync`, not its raw pointer field).
    fn at(&self, i: usize) -> *mut T {
        // SAFETY (for callers): `i` within the buffer's capacity.
        self.0.wrapping_add(i)
    }
}

/// [`map`] with a scratch value per rayon task: `init()` makes one, and
/// `f(&mut scratch, i)` is `f(i)` using it (rayon's `map_init`). `f`'s
/// value must not depend on what the scratch holds on entry.
pub fn map_init<S, T: Send>(
    n: usize,
    init: &(dyn Fn() -> S + Sync),
    f: &(dyn Fn(&mut S, usize) -> T + Sync),
) -> Vec<T> {
    (0..n).into_par_iter().map_init(init, f).collect()
}

/// `[f(0)?, ..., f(n - 1)?]` evaluated in parallel: all the values in index
/// order, or the error of the **first** failing index (deterministic, where
/// rayon's `collect::<Result<_>>()` returns any one of the errors). Once an
/// index has failed, the indices above it are not evaluated (those below it
/// are, to find the first).
pub fn try_map<T: Send, E: Send>(
    n: usize,
    f: &(dyn Fn(usize) -> Result<T, E> + Sync),
) -> Result<Vec<T>, E> {
    // An upper bound of the first failing index: it only ever falls to an
    // index that failed, so every index at or below the first failure is
    // evaluated (`None` marks one skipped, always above it).
    let first = AtomicUsize::new(usize::MAX);
    let all: Vec<Option<Result<T, E>>> = map(n, &|i| {
        if i > first.load(Ordering::Relaxed) {
            return None;
        }
        let r = f(i);
        if r.is_err() {
            first.fetch_min(i, Ordering::Relaxed);
        }
        Some(r)
    });
    all.into_iter().flatten().collect()
}

/// `f(k, chunk)` for each chunk of `out` of `size` elements (the last may be
/// shorter), `k` its index (`out[k * size..]`), in parallel.
pub fn for_each_chunk_mut<T: Send>(
    out: &mut [T],
    size: usize,
    f: &(dyn Fn(usize, &mut [T]) + Sync),
) {
    let (n, size) = (out.len(), size.max(1));
    let slots = Slots(out.as_mut_ptr());
    for_each_index(n.div_ceil(size), 1, &|k| {
        let lo = k * size;
        let len = size.min(n - lo);
        // SAFETY: chunk k is out[lo..lo + len], inside `out` (lo < n), and
        // disjoint from every other chunk; each k is visited once, and
        // `out` is borrowed mutably for the whole call.
        let chunk = unsafe { std::slice::from_raw_parts_mut(slots.at(lo), len) };
        f(k, chunk)
    });
}

/// `(a(), b())`, the two run in parallel (rayon's `join`, through one
/// type-erased copy of it for every pair of closures).
pub fn join<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    let (mut a, mut b) = (Some(a), Some(b));
    let (mut ra, mut rb) = (None, None);
    join_dyn(&mut || ra = a.take().map(|a| a()), &mut || {
        rb = b.take().map(|b| b())
    });
    match (ra, rb) {
        (Some(ra), Some(rb)) => (ra, rb),
        _ => unreachable!("rayon::join runs both closures"),
    }
}

/// rayon's `join` of two closures, compiled once.
fn join_dyn(a: &mut (dyn FnMut() + Send), b: &mut (dyn FnMut() + Send)) {
    rayon::join(a, b);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A value that depends on the index in a way no reordering keeps.
    fn item(i: usize) -> f64 {
        (i as f64 * 0.37).sin() * (1.0 + i as f64).ln()
    }

    #[test]
    fn examples() {
        assert_eq!(map(5, &|i| (i * i) as f64), [0.0, 1.0, 4.0, 9.0, 16.0]);
        let f = |i: usize| if i % 4 == 3 { Err(i) } else { Ok(i as f64) };
        assert_eq!(try_map(3, &f), Ok(vec![0.0, 1.0, 2.0]));
        assert_eq!(try_map(100, &f), Err(3));
        assert_eq!(join(|| 1 + 1, || "two"), (2, "two"));
    }

    #[test]
    fn map_equals_the_serial_map_in_order() {
        for n in [0, 1, 2, 7, 1000, 10_007] {
            let serial: Vec<f64> = (0..n).map(item).collect();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&map(n, &item)), bits(&serial), "n = {n}");
            assert_eq!(bits(&map_min(n, 16, &item)), bits(&serial), "n = {n}");
            let init = || Vec::<f64>::with_capacity(4);
            let scratch = |s: &mut Vec<f64>, i: usize| {
                s.clear();
                s.push(item(i));
                s[0]
            };
            assert_eq!(bits(&map_init(n, &init, &scratch)), bits(&serial));
            // Owned values (moved into their slots, dropped once).
            let owned = map(n, &|i| vec![item(i); i % 3]);
            assert_eq!(
                owned,
                (0..n).map(|i| vec![item(i); i % 3]).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn try_map_gives_every_value_or_the_first_error() {
        let n = 5000;
        let ok: Result<Vec<f64>, usize> = try_map(n, &|i| Ok(item(i)));
        assert_eq!(ok, Ok((0..n).map(item).collect()));
        // Many failures, the first at 1234: always that one (rayon's own
        // collect would return any of them).
        for _ in 0..20 {
            let r: Result<Vec<f64>, usize> = try_map(n, &|i| {
                if i >= 1234 && i % 3 != 2 {
                    Err(i)
                } else {
                    Ok(item(i))
                }
            });
            assert_eq!(r, Err(1234));
        }
        let last: Result<Vec<()>, usize> =
            try_map(n, &|i| if i + 1 == n { Err(i) } else { Ok(()) });
        assert_eq!(last, Err(n - 1));
        let none: Result<Vec<()>, usize> = try_map(0, &|i| Err(i));
        assert_eq!(none, Ok(vec![]));
    }

    #[test]
    fn try_map_skips_indices_above_a_failure() {
        // Index 0 fails at once; the others wait a little, so most are
        // skipped: fewer than n evaluations (the serial `?` would do 1).
        let evaluated = AtomicUsize::new(0);
        let r: Result<Vec<()>, usize> = try_map(2000, &|i| {
            evaluated.fetch_add(1, Ordering::Relaxed);
            if i == 0 {
                return Err(0);
            }
            std::thread::sleep(std::time::Duration::from_micros(200));
            Ok(())
        });
        assert_eq!(r, Err(0));
        assert!(evaluated.load(Ordering::Relaxed) < 2000);
    }

    #[test]
    fn chunks_cover_the_slice_once_with_their_index() {
        for (len, size) in [(0, 3), (1, 3), (9, 3), (10, 3), (1000, 64), (5, 0)] {
            let mut out = vec![usize::MAX; len];
            for_each_chunk_mut(&mut out, size, &|k, c| {
                for (j, v) in c.iter_mut().enumerate() {
                    *v = k * size.max(1) + j;
                }
            });
            assert_eq!(out, (0..len).collect::<Vec<_>>(), "len {len}, size {size}");
        }
    }

    #[test]
    fn join_returns_both_results() {
        let v: Vec<u64> = (1..=100).collect();
        let (s, p) = join(
            || v.iter().sum::<u64>(),
            || v.iter().rev().take(3).product::<u64>(),
        );
        assert_eq!((s, p), (5050, 100 * 99 * 98));
        let ((a, b), c) = join(|| join(|| 1, || 2.5), || String::from("c"));
        assert_eq!((a, b, c.as_str()), (1, 2.5, "c"));
    }
}

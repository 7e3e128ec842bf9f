//! A small memo of values shared between computations (kernels, held plants).

use crate::error::Result;
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

/// Values already built, for the computations that share them (a design search simulates and
/// samples every box point's plant for every candidate controller, so the memo must hold a
/// whole box: 81 points for four uncertain parameters at three points each): at most
/// [`MEMO_ENTRIES`] values and [`MEMO_BUDGET`] samples in all, each of at most
/// [`MEMO_SAMPLES`], the least recently used dropped first. A value depends only on its key,
/// so a remembered one is the one that would be built (the same operations on the same
/// inputs).
pub(crate) struct Memo<K, V> {
    /// `(key, value, samples)`, least recently used first.
    entries: Mutex<VecDeque<(K, Arc<V>, usize)>>,
}

/// Values remembered per memo.
pub(crate) const MEMO_ENTRIES: usize = 256;
/// Largest value remembered (samples: 1 MB of `f64`).
pub(crate) const MEMO_SAMPLES: usize = 1 << 17;
/// Samples remembered per memo in all (64 MB of `f64`).
pub(crate) const MEMO_BUDGET: usize = 1 << 23;

impl<K: PartialEq, V> Memo<K, V> {
    pub(crate) const fn new() -> Self {
        Memo {
            entries: Mutex::new(VecDeque::new()),
        }
    }

    /// The value of `key`, built by `build` unless remembered (`n`: its size in samples).
    pub(crate) fn get_or_build(
        &self,
        key: K,
        n: usize,
        build: impl FnOnce() -> Result<V>,
    ) -> Result<Arc<V>> {
        if n > MEMO_SAMPLES {
            return build().map(Arc::new);
        }
        let lock = || self.entries.lock().unwrap_or_else(|e| e.into_inner());
        {
            let mut entries = lock();
            if let Some(i) = entries.iter().position(|(k, _, _)| *k == key) {
                // Most recently used now.
                let entry = entries.remove(i).expect("position found");
                let value = entry.1.clone();
                entries.push_back(entry);
                return Ok(value);
            }
        }
        let v = Arc::new(build()?);
        let mut entries = lock();
        if !entries.iter().any(|(k, _, _)| *k == key) {
            let mut held: usize = entries.iter().map(|e| e.2).sum();
            while entries.len() >= MEMO_ENTRIES || held + n > MEMO_BUDGET {
                match entries.pop_front() {
                    Some((_, _, size)) => held -= size,
                    None => break,
                }
            }
            entries.push_back((key, v.clone(), n));
        }
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_least_recently_used_goes_first() {
        let memo: Memo<usize, usize> = Memo::new();
        let builds = std::cell::Cell::new(0);
        let get = |k: usize, n: usize| {
            *memo
                .get_or_build(k, n, || {
                    builds.set(builds.get() + 1);
                    Ok(10 * k)
                })
                .unwrap()
        };
        for k in 0..MEMO_ENTRIES {
            assert_eq!(get(k, 1), 10 * k);
        }
        assert_eq!(builds.get(), MEMO_ENTRIES);
        // 0 used again: 1 is the oldest and goes when a new key comes.
        assert_eq!(get(0, 1), 0);
        assert_eq!(get(MEMO_ENTRIES, 1), 10 * MEMO_ENTRIES);
        assert_eq!(builds.get(), MEMO_ENTRIES + 1);
        assert_eq!(get(0, 1), 0);
        assert_eq!(builds.get(), MEMO_ENTRIES + 1);
        assert_eq!(get(1, 1), 10);
        assert_eq!(builds.get(), MEMO_ENTRIES + 2);
        // One too large for the memo is built every time.
        get(20_000, MEMO_SAMPLES + 1);
        get(20_000, MEMO_SAMPLES + 1);
        assert_eq!(builds.get(), MEMO_ENTRIES + 4);
    }

    #[test]
    fn the_budget_holds() {
        let memo: Memo<usize, usize> = Memo::new();
        let builds = std::cell::Cell::new(0);
        let get = |k: usize| {
            memo.get_or_build(k, MEMO_SAMPLES, || {
                builds.set(builds.get() + 1);
                Ok(k)
            })
            .unwrap();
        };
        let fit = MEMO_BUDGET / MEMO_SAMPLES;
        (0..fit).for_each(get);
        get(0);
        assert_eq!(builds.get(), fit);
        // One more pushes out the least recently used (1, since 0 was used again).
        get(fit);
        get(0);
        assert_eq!(builds.get(), fit + 1);
        get(1);
        assert_eq!(builds.get(), fit + 2);
    }
}

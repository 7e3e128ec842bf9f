//! A small memo of values shared between computations (kernels, held plants).

use crate::error::Result;

/// Values already built, for the computations that share them (a design search simulates and
/// samples the same box point's plant for every candidate controller): at most
/// [`MEMO_ENTRIES`] values of size at most [`MEMO_SAMPLES`] each, oldest dropped first. A value
/// depends only on its key, so a remembered one is the one that would be built (the same
/// operations on the same inputs).
pub(crate) struct Memo<K, V> {
    entries: std::sync::Mutex<std::collections::VecDeque<(K, std::sync::Arc<V>)>>,
}

/// Values remembered per memo.
pub(crate) const MEMO_ENTRIES: usize = 32;
/// Largest value remembered (samples: 1 MB of `f64`).
pub(crate) const MEMO_SAMPLES: usize = 1 << 17;

impl<K: PartialEq, V> Memo<K, V> {
    pub(crate) const fn new() -> Self {
        Memo {
            entries: std::sync::Mutex::new(std::collections::VecDeque::new()),
        }
    }

    /// The value of `key`, built by `build` unless remembered (`n`: its size in samples).
    pub(crate) fn get_or_build(
        &self,
        key: K,
        n: usize,
        build: impl FnOnce() -> Result<V>,
    ) -> Result<std::sync::Arc<V>> {
        if n > MEMO_SAMPLES {
            return build().map(std::sync::Arc::new);
        }
        let found = {
            let entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
            entries
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v.clone())
        };
        if let Some(v) = found {
            return Ok(v);
        }
        let v = std::sync::Arc::new(build()?);
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if !entries.iter().any(|(k, _)| *k == key) {
            if entries.len() >= MEMO_ENTRIES {
                entries.pop_front();
            }
            entries.push_back((key, v.clone()));
        }
        Ok(v)
    }
}

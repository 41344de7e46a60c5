//! Per-contact history kept in sorted, contiguous arrays.

/// Active contacts keyed by `(i << 32) | j`, sorted by key, with their forces.
///
/// The store is rebuilt each step from the sorted candidate list of the engine: the
/// previous store is read by a merge cursor ([`ContactStore::cursor_take`]), so shear
/// history survives neighbour-list rebuilds and contacts that opened are dropped.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct ContactStore {
    /// Sorted keys of the active contacts.
    pub keys: Vec<u64>,
    /// Normal force of each (N/m).
    pub fn_: Vec<f64>,
    /// Elastic shear force of each (N/m), the history of the incremental law.
    pub fs: Vec<f64>,
}

/// The key of a pair: `(a << 32) | b`.
#[inline]
pub fn pair_key(a: usize, b: usize) -> u64 {
    ((a as u64) << 32) | b as u64
}

/// The two indices of a key.
#[inline]
pub fn split_key(k: u64) -> (usize, usize) {
    ((k >> 32) as usize, (k & 0xFFFF_FFFF) as usize)
}

impl ContactStore {
    /// The number of active contacts.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// Empties the store, keeping its capacity.
    pub fn clear(&mut self) {
        self.keys.clear();
        self.fn_.clear();
        self.fs.clear();
    }

    /// Keeps the first `len` contacts.
    pub fn truncate(&mut self, len: usize) {
        self.keys.truncate(len);
        self.fn_.truncate(len);
        self.fs.truncate(len);
    }

    /// Appends a contact; keys must be pushed in increasing order.
    #[inline]
    pub fn push(&mut self, key: u64, fn_: f64, fs: f64) {
        debug_assert!(self.keys.last().is_none_or(|&k| k < key));
        self.keys.push(key);
        self.fn_.push(fn_);
        self.fs.push(fs);
    }

    /// The shear history of `key`, advancing `cursor` through the sorted keys; keys must be
    /// asked for in increasing order. Zero for a new contact.
    #[inline]
    pub fn cursor_take(&self, cursor: &mut usize, key: u64) -> f64 {
        while *cursor < self.keys.len() && self.keys[*cursor] < key {
            *cursor += 1;
        }
        if *cursor < self.keys.len() && self.keys[*cursor] == key {
            self.fs[*cursor]
        } else {
            0.0
        }
    }
}

//! One memo for the per-item stages that come after the solids
//! (fabrication per plate, robot per module): a result is kept under a key
//! made of exactly the inputs its computation reads, and taken again when a
//! later solve asks with an equal key.
//!
//! The key is the stage's own type with a derived `Hash` and `Eq`, so a
//! field added to it is part of the key without anyone listing it. Floats
//! go in as [`Bits`] (equal when their bits are: `-0.0` and `0.0` differ,
//! as they may give different output), shared results as [`Same`] (equal
//! when they are the same allocation: a result the engine reused is the
//! same `Arc`, so "unchanged" costs one pointer comparison and no hash of
//! its contents). A stage with many items and a costly key may instead
//! key each on a 128-bit fingerprint of its inputs built from data already
//! at hand (the fabrication stage's `PlateKey`: its contours as [`Same`],
//! the rest hashed once), so that looking up an unchanged item allocates
//! nothing.
//!
//! Bound: [`Memo::map`] returns a new memo holding only the entries that
//! solve used, so a memo never outlives the results of the last solve it
//! served, whatever the editing history.

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// A float compared and hashed by its bits.
#[derive(Clone, Copy, Debug)]
pub struct Bits(pub f64);

impl PartialEq for Bits {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_bits() == other.0.to_bits()
    }
}

impl Eq for Bits {}

impl Hash for Bits {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.0.to_bits().hash(state);
    }
}

/// A shared value compared and hashed by its address. Holding the `Arc`
/// keeps the allocation alive, so an address in a memo is never reused by
/// another value while the entry lives.
#[derive(Debug)]
pub struct Same<T>(pub Arc<T>);

impl<T> Clone for Same<T> {
    fn clone(&self) -> Self {
        Same(self.0.clone())
    }
}

impl<T> PartialEq for Same<T> {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl<T> Eq for Same<T> {}

impl<T> Hash for Same<T> {
    fn hash<H: Hasher>(&self, state: &mut H) {
        std::ptr::hash(Arc::as_ptr(&self.0), state);
    }
}

/// Results by key, from one solve.
#[derive(Debug)]
pub struct Memo<K, V> {
    entries: HashMap<K, V>,
}

impl<K, V> Default for Memo<K, V> {
    fn default() -> Self {
        Memo {
            entries: HashMap::new(),
        }
    }
}

/// How many results [`Memo::map`] computed and how many it took from the
/// earlier memo.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    /// Results computed.
    pub runs: u64,
    /// Results taken again.
    pub hits: u64,
}

impl<K: Hash + Eq, V: Clone> Memo<K, V> {
    /// The result of `compute` for every key, in order, taking from `self`
    /// those already computed for an equal key; with the memo of exactly
    /// the keys asked (the next solve's `self`) and the work done.
    /// Equal keys within one call are computed once.
    pub fn map(
        &self,
        keys: impl IntoIterator<Item = K>,
        mut compute: impl FnMut(&K) -> V,
    ) -> (Vec<V>, Memo<K, V>, Work) {
        let keys = keys.into_iter();
        let mut next = Memo {
            entries: HashMap::with_capacity(keys.size_hint().0),
        };
        let mut work = Work::default();
        let mut out = Vec::with_capacity(keys.size_hint().0);
        for key in keys {
            let value = match next.entries.get(&key).or_else(|| self.entries.get(&key)) {
                Some(v) => {
                    work.hits += 1;
                    v.clone()
                }
                None => {
                    work.runs += 1;
                    compute(&key)
                }
            };
            out.push(value.clone());
            next.entries.entry(key).or_insert(value);
        }
        (out, next, work)
    }

    /// How many results are kept.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no result is kept.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, PartialEq, Eq, Hash)]
    struct Key {
        plate: u32,
        tool: Bits,
        solid: Same<Vec<u8>>,
    }

    #[test]
    fn an_equal_key_is_taken_and_any_changed_field_recomputes() {
        let solid = Arc::new(vec![1u8, 2, 3]);
        let key = |plate, tool| Key {
            plate,
            tool: Bits(tool),
            solid: Same(solid.clone()),
        };
        let mut calls = 0;
        let (out, memo, work) = Memo::default().map([key(0, 6.0), key(1, 6.0)], |k| {
            calls += 1;
            k.plate * 10
        });
        assert_eq!(
            (out, work, calls),
            (vec![0, 10], Work { runs: 2, hits: 0 }, 2)
        );
        // Same keys: nothing computed.
        let (_, memo, work) = memo.map([key(0, 6.0), key(1, 6.0)], |_| unreachable!());
        assert_eq!(work, Work { runs: 0, hits: 2 });
        // A float's sign is part of it; an equal solid in a new allocation
        // is another input.
        let other = Key {
            solid: Same(Arc::new(vec![1u8, 2, 3])),
            ..key(1, 6.0)
        };
        let (out, memo, work) = memo.map([key(0, -0.0), other], |k| k.plate + 100);
        assert_eq!((out, work), (vec![100, 101], Work { runs: 2, hits: 0 }));
        // The memo keeps only what the last call asked.
        assert_eq!(memo.len(), 2);
        let (_, _, work) = memo.map([key(0, 6.0)], |_| 7);
        assert_eq!(work.runs, 1);
    }

    #[test]
    fn equal_keys_in_one_call_are_computed_once() {
        let (out, memo, work) = Memo::default().map([Bits(1.0), Bits(1.0), Bits(2.0)], |k| k.0);
        assert_eq!(out, vec![1.0, 1.0, 2.0]);
        assert_eq!((memo.len(), work), (2, Work { runs: 2, hits: 1 }));
    }
}

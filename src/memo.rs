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
//!
//! The joints and solids stages ask one query per item from inside their
//! own loop (a default joint tries smaller sizes, each a query), so they
//! use a [`Table`]: results under a [`Fingerprint`] of the item's inputs,
//! looked up one at a time. The fingerprint is the one hasher of every
//! stage key, with the same float semantics as [`Bits`] (`-0.0` and `0.0`
//! are different inputs).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};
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

impl<K: Hash + Eq + Clone + Sync, V: Clone + Send> Memo<K, V> {
    /// [`Memo::map`] with the results to compute built on every core
    /// ([`crate::par`]): the same results, memo and work.
    pub fn map_par(
        &self,
        keys: Vec<K>,
        compute: impl Fn(&K) -> V + Sync,
    ) -> (Vec<V>, Memo<K, V>, Work) {
        let mut fresh: std::collections::HashSet<&K> = std::collections::HashSet::new();
        let mut missing: Vec<&K> = Vec::new();
        for key in &keys {
            if !self.entries.contains_key(key) && fresh.insert(key) {
                missing.push(key);
            }
        }
        let built = crate::par::map(&missing, |_, k| compute(k));
        let mut by_key: HashMap<K, V> = missing.iter().map(|k| (*k).clone()).zip(built).collect();
        // `map` computes exactly the keys built above, each once: it moves
        // them out.
        self.map(keys, |k| by_key.remove(k).unwrap_or_else(|| compute(k)))
    }
}

/// A running 128-bit fingerprint: two independent multiply–rotate lanes
/// over 64-bit words (the inputs are coordinates and small integers, not
/// adversarial; 128 bits make an accidental collision negligible, where a
/// collision would reuse a wrong result). Much faster than SipHash over the
/// thousands of coordinates a large model's joints read. A float is its
/// bits, as in [`Bits`].
#[derive(Clone, Debug)]
pub struct Fingerprint {
    a: u64,
    b: u64,
}

const P1: u64 = 0x9E37_79B9_7F4A_7C15;
const P2: u64 = 0xC2B2_AE3D_27D4_EB4F;

fn avalanche(mut x: u64) -> u64 {
    x ^= x >> 33;
    x = x.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
    x ^= x >> 33;
    x = x.wrapping_mul(0xC4CE_B9FE_1A85_EC53);
    x ^ (x >> 33)
}

impl Fingerprint {
    /// An empty fingerprint of the query `tag` (two queries with equal
    /// inputs and different tags differ).
    pub fn new(tag: &str) -> Fingerprint {
        let mut k = Fingerprint {
            a: 0x243F_6A88_85A3_08D3,
            b: 0x1319_8A2E_0370_7344,
        };
        k.s(tag);
        k
    }

    fn word(&mut self, w: u64) -> &mut Fingerprint {
        self.a = (self.a ^ w).wrapping_mul(P1).rotate_left(29);
        self.b = (self.b ^ w.rotate_left(32))
            .wrapping_mul(P2)
            .rotate_left(31);
        self
    }

    /// A float, by its bits.
    pub fn f(&mut self, v: f64) -> &mut Fingerprint {
        self.word(v.to_bits())
    }

    /// An integer.
    pub fn u(&mut self, v: u64) -> &mut Fingerprint {
        self.word(v)
    }

    /// Another fingerprint.
    pub fn k(&mut self, v: u128) -> &mut Fingerprint {
        self.word(v as u64).word((v >> 64) as u64)
    }

    /// A string (its length first, so that two strings in a row are
    /// unambiguous).
    pub fn s(&mut self, v: &str) -> &mut Fingerprint {
        self.word(v.len() as u64);
        Hasher::write(self, v.as_bytes());
        self
    }

    /// Whether a value is there (the value itself follows when it is).
    pub fn some<T>(&mut self, v: Option<T>) -> Option<T> {
        self.u(u64::from(v.is_some()));
        v
    }

    /// The 128-bit result.
    pub fn finish(&self) -> u128 {
        let a = avalanche(self.a ^ self.b.rotate_left(17));
        let b = avalanche(self.b ^ a);
        (u128::from(a) << 64) | u128::from(b)
    }
}

/// Lets a fingerprint take anything `Hash` (enums of the model) as words.
impl Hasher for Fingerprint {
    fn finish(&self) -> u64 {
        Fingerprint::finish(self) as u64
    }

    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.word(u64::from_le_bytes(w));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.word(v);
    }

    fn write_usize(&mut self, v: usize) {
        self.word(v as u64);
    }
}

/// A map keyed by fingerprints: they are hashes already, so the map uses
/// their low bits as they are.
pub type KeyMap<V> = HashMap<u128, V, BuildHasherDefault<Identity>>;

/// The hasher of [`KeyMap`].
#[derive(Default)]
pub struct Identity(u64);

impl Hasher for Identity {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 << 8) | u64::from(*b);
        }
    }

    fn write_u128(&mut self, v: u128) {
        self.0 = v as u64;
    }
}

/// One query's results under the fingerprints of their inputs, from one
/// solve: [`Table::get`] asks one at a time, taking from the earlier
/// solve's table what it computed for an equal fingerprint. Bound like
/// [`Memo`]: a table holds only what its solve asked.
#[derive(Clone, Debug)]
pub struct Table<V> {
    entries: KeyMap<V>,
}

impl<V> Default for Table<V> {
    fn default() -> Self {
        Table {
            entries: KeyMap::default(),
        }
    }
}

impl<V: Clone> Table<V> {
    /// An empty table for about `n` results.
    pub fn with_capacity(n: usize) -> Table<V> {
        let mut entries = KeyMap::default();
        entries.reserve(n);
        Table { entries }
    }

    /// The result under `key`: this table's, else `earlier`'s (a hit),
    /// else `compute`'s (a run); kept in this table.
    pub fn get(
        &mut self,
        earlier: &Table<V>,
        key: u128,
        work: &mut Work,
        compute: impl FnOnce() -> V,
    ) -> V {
        let value = match self.entries.get(&key).or_else(|| earlier.entries.get(&key)) {
            Some(v) => {
                work.hits += 1;
                v.clone()
            }
            None => {
                work.runs += 1;
                compute()
            }
        };
        self.entries.entry(key).or_insert_with(|| value.clone());
        value
    }

    /// Whether this table or `earlier` holds `key`; when `earlier` does,
    /// it is kept in this one (a verdict taken again).
    pub fn contains(&mut self, earlier: &Table<V>, key: u128) -> bool {
        if self.entries.contains_key(&key) {
            return true;
        }
        match earlier.entries.get(&key) {
            Some(v) => {
                self.entries.insert(key, v.clone());
                true
            }
            None => false,
        }
    }

    /// Keeps `value` under `key`.
    pub fn insert(&mut self, key: u128, value: V) {
        self.entries.insert(key, value);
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
    fn map_par_gives_the_results_memo_and_work_of_map() {
        // Enough keys that the map runs on several threads, with repeats
        // and some taken from an earlier memo.
        let keys = |n: u64| (0..n).map(|i| Bits((i % 1_500) as f64)).collect::<Vec<_>>();
        let (_, earlier, _) = Memo::default().map(keys(700), |k| k.0 * 2.0);
        let (out, next, work) = earlier.map(keys(3_000), |k| k.0 * 2.0);
        let (par_out, par_next, par_work) = earlier.map_par(keys(3_000), |k| k.0 * 2.0);
        assert_eq!(out, par_out);
        assert_eq!(work, par_work);
        assert_eq!(
            work,
            Work {
                runs: 800,
                hits: 2_200
            }
        );
        assert_eq!(next.len(), par_next.len());
        let (_, _, again) = par_next.map(keys(1_500), |_| unreachable!());
        assert_eq!(again.hits, 1_500);
    }

    #[test]
    fn equal_keys_in_one_call_are_computed_once() {
        let (out, memo, work) = Memo::default().map([Bits(1.0), Bits(1.0), Bits(2.0)], |k| k.0);
        assert_eq!(out, vec![1.0, 1.0, 2.0]);
        assert_eq!((memo.len(), work), (2, Work { runs: 2, hits: 1 }));
    }
    #[test]
    fn a_table_takes_an_earlier_result_and_keeps_only_what_was_asked() {
        // (`Hasher`, in scope here, has a `finish` of its own.)
        let key = |x: f64| Fingerprint::finish(Fingerprint::new("q").f(x));
        let mut work = Work::default();
        let mut first = Table::default();
        let v = first.get(&Table::default(), key(1.0), &mut work, || 10);
        let w = first.get(&Table::default(), key(1.0), &mut work, || unreachable!());
        assert_eq!((v, w, work), (10, 10, Work { runs: 1, hits: 1 }));
        let mut second = Table::default();
        let mut work = Work::default();
        // The sign of zero is an input, as in `Bits`.
        assert_ne!(key(0.0), key(-0.0));
        assert_eq!(second.get(&first, key(1.0), &mut work, || 0), 10);
        assert_eq!(second.get(&first, key(-0.0), &mut work, || 7), 7);
        assert_eq!((work, second.len()), (Work { runs: 1, hits: 1 }, 2));
        assert!(second.contains(&first, key(1.0)) && !second.contains(&first, key(2.0)));
        assert_ne!(
            Fingerprint::finish(Fingerprint::new("a").s("bc")),
            Fingerprint::finish(Fingerprint::new("ab").s("c"))
        );
    }
}

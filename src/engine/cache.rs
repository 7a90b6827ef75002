//! Content-addressed caches shared by every source of an engine, and the
//! [`GeometryStage`] that answers the lowering's imports and plate
//! validations from them.
//!
//! Bound: an entry lives while the latest solve of some source used it.
//! Each source keeps the set of keys its latest solve used; after a solve,
//! the engine moves that source's claim from the old set to the new one
//! ([`Shared::claim`]), and an entry nobody claims any more is dropped. So
//! the caches never hold more than the results the current solutions are
//! made of, whatever the editing history; the price is that undoing an edit
//! after the next solve recomputes what it had dropped.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use super::Counters;
use super::fingerprint::{self, Fingerprint};
use crate::import::{self, Format, ImportError, RawPlate};
use crate::model::plate::{GeometryTolerance, Loops, PlateError, PlateGeometry};
use crate::model::{GeometryStage, Imported};

/// Keys a solve used, per cache.
pub(super) type Keys = HashSet<Fingerprint>;

/// One cache: results by key, each with the number of sources claiming it.
pub(super) struct Shared<V> {
    entries: HashMap<Fingerprint, (V, usize)>,
}

impl<V> Default for Shared<V> {
    fn default() -> Self {
        Shared {
            entries: HashMap::new(),
        }
    }
}

impl<V> Shared<V> {
    pub fn get(&self, key: &Fingerprint) -> Option<&V> {
        self.entries.get(key).map(|(v, _)| v)
    }

    /// Adds a result, unclaimed until the solve that made it claims it.
    pub fn insert(&mut self, key: Fingerprint, value: V) {
        self.entries.entry(key).or_insert((value, 0));
    }

    /// Moves a source's claim from the keys `old` to the keys `new`.
    pub fn claim(&mut self, old: &Keys, new: &Keys) {
        for k in new.difference(old) {
            if let Some(e) = self.entries.get_mut(k) {
                e.1 += 1;
            }
        }
        for k in old.difference(new) {
            if let Some(e) = self.entries.get_mut(k) {
                e.1 = e.1.saturating_sub(1);
                if e.1 == 0 {
                    self.entries.remove(k);
                }
            }
        }
        // A result made but claimed by nobody (cannot happen: every key a
        // solve inserts is in its new set) must not stay either.
        self.entries.retain(|_, e| e.1 > 0);
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }
}

/// A file's plates, or why its reader rejected it.
pub(super) type ImportResult = Result<Arc<Vec<RawPlate>>, ImportError>;

/// A validation, with the name its error (if any) was worded with.
pub(super) struct Validation {
    pub name: String,
    pub result: Result<PlateGeometry, PlateError>,
}

/// The caches of the lowering's expensive steps.
#[derive(Default)]
pub(super) struct GeometryCaches {
    pub imports: Shared<ImportResult>,
    pub plates: Shared<Arc<Validation>>,
}

/// The lowering's [`GeometryStage`] for one solve: the bytes read for it,
/// and the caches. Records the keys it used and counts runs and hits.
pub(super) struct Cached<'a> {
    /// What reading each file gave, by the path as written, with its fingerprint.
    pub files: &'a HashMap<String, (Result<Vec<u8>, String>, Fingerprint)>,
    pub caches: &'a mut GeometryCaches,
    pub counters: &'a mut Counters,
    pub used_imports: Keys,
    pub used_plates: Keys,
}

impl GeometryStage for Cached<'_> {
    fn import(
        &mut self,
        path: &str,
        format: Format,
        scale: f64,
        tol: &GeometryTolerance,
    ) -> Imported {
        let (bytes, bytes_fp) = match self.files.get(path) {
            None => return Imported::NotLoaded,
            Some((Err(reason), _)) => return Imported::Unreadable(reason.clone()),
            Some((Ok(bytes), fp)) => (bytes, *fp),
        };
        let key = fingerprint::import(bytes_fp, format, scale, tol);
        self.used_imports.insert(key);
        let result = match self.caches.imports.get(&key) {
            Some(r) => {
                self.counters.import_hits += 1;
                r.clone()
            }
            None => {
                self.counters.import_runs += 1;
                let r = import::import_with_tolerance(format, bytes, scale, tol).map(Arc::new);
                self.caches.imports.insert(key, r.clone());
                r
            }
        };
        match result {
            Ok(plates) => Imported::Plates(plates),
            Err(e) => Imported::Failed(e),
        }
    }

    fn validate(
        &mut self,
        name: &str,
        loops: &Loops,
        tol: &GeometryTolerance,
    ) -> Result<PlateGeometry, PlateError> {
        let key = fingerprint::validation(loops, tol);
        self.used_plates.insert(key);
        if let Some(v) = self.caches.plates.get(&key) {
            // An error names the plate: reusable only under the same name.
            if v.result.is_ok() || v.name == name {
                self.counters.plate_hits += 1;
                return v.result.clone();
            }
        }
        self.counters.plate_runs += 1;
        let result = PlateGeometry::new(name, loops.clone(), tol);
        let entry = Arc::new(Validation {
            name: name.to_string(),
            result: result.clone(),
        });
        match self.caches.plates.get(&key) {
            // Keep the entry other sources claim; this error is only ours.
            Some(_) => {}
            None => self.caches.plates.insert(key, entry),
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(ks: &[u128]) -> Keys {
        ks.iter().map(|&k| Fingerprint(k)).collect()
    }

    #[test]
    fn entries_live_while_some_source_claims_them() {
        let mut c: Shared<&str> = Shared::default();
        c.insert(Fingerprint(1), "one");
        c.insert(Fingerprint(2), "two");
        c.claim(&keys(&[]), &keys(&[1, 2])); // source A
        c.insert(Fingerprint(3), "three");
        c.claim(&keys(&[]), &keys(&[2, 3])); // source B
        assert_eq!(c.len(), 3);
        c.claim(&keys(&[1, 2]), &keys(&[2])); // A's next solve drops 1
        assert_eq!((c.get(&Fingerprint(1)), c.len()), (None, 2));
        c.claim(&keys(&[2, 3]), &keys(&[])); // B forgotten
        assert_eq!(c.get(&Fingerprint(2)), Some(&"two"), "A still uses it");
        c.claim(&keys(&[2]), &keys(&[]));
        assert_eq!(c.len(), 0);
    }
}

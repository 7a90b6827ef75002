//! Proptest settings shared by the crate's property tests: recorded
//! failures in `proptest-regressions/` are replayed, but a new failure is
//! printed, never written, so that a failing run leaves the tree as it was.

use std::any::Any;

use proptest::test_runner::{
    Config as ProptestConfig, FailurePersistence, FileFailurePersistence, PersistedSeed,
};

/// Replays the seeds recorded beside the sources, writes none.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ReplayOnly;

impl FailurePersistence for ReplayOnly {
    fn load_persisted_failures2(&self, source_file: Option<&'static str>) -> Vec<PersistedSeed> {
        FileFailurePersistence::default().load_persisted_failures2(source_file)
    }

    fn save_persisted_failure2(
        &mut self,
        source_file: Option<&'static str>,
        seed: PersistedSeed,
        shrunken_value: &dyn std::fmt::Debug,
    ) {
        eprintln!(
            "proptest: a failing case of {}, not recorded: to replay it, add the line\n\
             cc {seed} # shrinks to {shrunken_value:?}\n\
             to its file under proptest-regressions/",
            source_file.unwrap_or("a test")
        );
    }

    fn box_clone(&self) -> Box<dyn FailurePersistence> {
        Box::new(ReplayOnly)
    }

    fn eq(&self, other: &dyn FailurePersistence) -> bool {
        other.as_any().is::<ReplayOnly>()
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// `cases` cases, recorded failures replayed, new ones only printed.
pub(crate) fn config(cases: u32) -> ProptestConfig {
    ProptestConfig { cases, ..default() }
}

/// The default configuration (`PROPTEST_CASES` and the other variables
/// honoured), with [`ReplayOnly`] persistence and, unless
/// `PROPTEST_RNG_SEED` says otherwise, a fixed seed: a test run is the same
/// run on every machine, so CI never fails on a case nobody can replay
/// (`PROPTEST_RNG_SEED=N` explores other cases).
pub(crate) fn default() -> ProptestConfig {
    let mut config = ProptestConfig {
        failure_persistence: Some(Box::new(ReplayOnly)),
        ..ProptestConfig::default()
    };
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = proptest::test_runner::RngSeed::Fixed(0x706c_6174_6573);
    }
    config
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failure_is_not_written_into_the_tree() {
        let mut p = ReplayOnly;
        let source = Some("src/proptest_support_probe.rs");
        let seed = FileFailurePersistence::default()
            .load_persisted_failures2(Some("src/syntax/proptests.rs"))
            .into_iter()
            .next()
            .expect("the syntax proptests have a recorded seed");
        p.save_persisted_failure2(source, seed, &"probe");
        let written = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("proptest-regressions/proptest_support_probe.txt");
        assert!(!written.exists(), "{} was written", written.display());
        // The recorded seeds are still replayed.
        assert!(
            !ReplayOnly
                .load_persisted_failures2(Some("src/syntax/proptests.rs"))
                .is_empty()
        );
    }
}

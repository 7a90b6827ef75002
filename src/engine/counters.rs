//! What the engine computed and what it reused, per stage.

use std::fmt;

/// Per stage, how often a result was computed (`*_runs`) and how often it
/// was reused (`*_hits`). Cumulative over an engine's life; the difference
/// of two readings ([`Counters::since`]) is one solve's.
///
/// The lowering, the broad phase and the assembly have one result per
/// solve; imports, plates and pairs one per file, plate or candidate pair.
/// When the lowering is reused whole, its imports and plates are not looked
/// up at all; when the broad phase is reused, every pair's contact is too
/// (one hit per pair).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Sources parsed.
    pub parse_runs: u64,
    /// Sources whose previous tree was reused: the same text, or an edit
    /// confined to comments and whitespace between statements.
    pub parse_hits: u64,
    /// Models lowered.
    pub lower_runs: u64,
    /// Models reused (the tree reused, the same geometry bytes).
    pub lower_hits: u64,
    /// Of the models lowered, those lowered by one `contact` statement
    /// alone, put in the last model (`relower.rs`).
    pub statement_lowerings: u64,
    /// Geometry files read by their format's reader.
    pub import_runs: u64,
    /// Geometry files whose plates were reused (same bytes, scale, tolerances).
    pub import_hits: u64,
    /// Plates validated.
    pub plate_runs: u64,
    /// Plate validations reused (same loops and tolerances).
    pub plate_hits: u64,
    /// Broad phases run (some plate or a tolerance changed).
    pub broad_runs: u64,
    /// Broad phases reused, with all their contacts.
    pub broad_hits: u64,
    /// Candidate pairs whose contact was computed.
    pub pair_runs: u64,
    /// Candidate pairs whose contact was reused (same two plates, same tolerances).
    pub pair_hits: u64,
    /// Assembly stages run.
    pub assembly_runs: u64,
    /// Assembly results reused (same contacts, sequence, `contact`
    /// statements, plates and tolerances).
    pub assembly_hits: u64,
    /// Joints built.
    pub joint_runs: u64,
    /// Joints reused (same contact, plates, joint arguments, insertion).
    pub joint_hits: u64,
    /// Joints placed by the joints stage (built or taken again, each fit
    /// checked beside those before it): every joint after an edit the
    /// engine could not narrow down, else only those the edit reached
    /// (`joints::rebuild`).
    pub joint_places: u64,
    /// Plate solids built.
    pub solid_runs: u64,
    /// Plate solids reused (same plate and joints).
    pub solid_hits: u64,
    /// Plates planned by the fabrication stage.
    pub fabrication_runs: u64,
    /// Plates whose plan was taken from the last solve.
    pub fabrication_hits: u64,
    /// Robot programs computed (one per module).
    pub robot_runs: u64,
    /// Robot programs reused (same plates, steps, joints and robot).
    pub robot_hits: u64,
}

impl Counters {
    /// What happened between the reading `earlier` and this one.
    pub fn since(&self, earlier: &Counters) -> Counters {
        let d = |a: u64, b: u64| a.saturating_sub(b);
        Counters {
            parse_runs: d(self.parse_runs, earlier.parse_runs),
            parse_hits: d(self.parse_hits, earlier.parse_hits),
            lower_runs: d(self.lower_runs, earlier.lower_runs),
            lower_hits: d(self.lower_hits, earlier.lower_hits),
            statement_lowerings: d(self.statement_lowerings, earlier.statement_lowerings),
            import_runs: d(self.import_runs, earlier.import_runs),
            import_hits: d(self.import_hits, earlier.import_hits),
            plate_runs: d(self.plate_runs, earlier.plate_runs),
            plate_hits: d(self.plate_hits, earlier.plate_hits),
            broad_runs: d(self.broad_runs, earlier.broad_runs),
            broad_hits: d(self.broad_hits, earlier.broad_hits),
            pair_runs: d(self.pair_runs, earlier.pair_runs),
            pair_hits: d(self.pair_hits, earlier.pair_hits),
            assembly_runs: d(self.assembly_runs, earlier.assembly_runs),
            assembly_hits: d(self.assembly_hits, earlier.assembly_hits),
            joint_runs: d(self.joint_runs, earlier.joint_runs),
            joint_hits: d(self.joint_hits, earlier.joint_hits),
            joint_places: d(self.joint_places, earlier.joint_places),
            solid_runs: d(self.solid_runs, earlier.solid_runs),
            solid_hits: d(self.solid_hits, earlier.solid_hits),
            fabrication_runs: d(self.fabrication_runs, earlier.fabrication_runs),
            fabrication_hits: d(self.fabrication_hits, earlier.fabrication_hits),
            robot_runs: d(self.robot_runs, earlier.robot_runs),
            robot_hits: d(self.robot_hits, earlier.robot_hits),
        }
    }
}

/// One solve's counters as printed by `--timings` and `PLATESD_LOG=debug`:
/// `parse=run lower=hit import=0/1 plates=0/6 broad=hit pairs=0/9
/// assembly=hit joints=0/12 solids=0/6 robot=0/1`. One-result stages say `run`, `hit` or `skip` (not
/// reached: topology without every plate valid, assembly after an error);
/// the others say runs/hits.
impl fmt::Display for Counters {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let one = |runs: u64, hits: u64| match (runs, hits) {
            (0, 0) => "skip",
            (0, _) => "hit",
            _ => "run",
        };
        write!(
            f,
            "parse={} lower={} import={}/{} plates={}/{} broad={} pairs={}/{} assembly={} joints={}/{} solids={}/{} fabrication={}/{} robot={}/{}",
            one(self.parse_runs, self.parse_hits),
            one(self.lower_runs, self.lower_hits),
            self.import_runs,
            self.import_hits,
            self.plate_runs,
            self.plate_hits,
            one(self.broad_runs, self.broad_hits),
            self.pair_runs,
            self.pair_hits,
            one(self.assembly_runs, self.assembly_hits),
            self.joint_runs,
            self.joint_hits,
            self.solid_runs,
            self.solid_hits,
            self.fabrication_runs,
            self.fabrication_hits,
            self.robot_runs,
            self.robot_hits,
        )
    }
}

/// Whether `PLATESD_LOG=debug` asks the long-running drivers (watch, the
/// language server) to print each solve's counters to stderr.
pub fn debug_log() -> bool {
    std::env::var("PLATESD_LOG").is_ok_and(|v| v.eq_ignore_ascii_case("debug"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_solve_reads_as_one_line() {
        let c = Counters {
            parse_runs: 1,
            lower_hits: 1,
            import_hits: 1,
            plate_runs: 2,
            plate_hits: 4,
            pair_hits: 9,
            broad_hits: 1,
            ..Counters::default()
        };
        assert_eq!(
            c.to_string(),
            "parse=run lower=hit import=0/1 plates=2/4 broad=hit pairs=0/9 assembly=skip joints=0/0 solids=0/0 fabrication=0/0 robot=0/0"
        );
        assert_eq!(c.since(&c), Counters::default());
    }
}

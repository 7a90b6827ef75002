//! Insertion paths: blocked and free.

use super::{cuboid, slab};
use crate::geometry::Vector3;
use crate::model::Tolerance;
use crate::topology::sweep::first_obstruction;

#[test]
fn a_plate_lowered_onto_a_table_under_a_cover_is_blocked_by_the_cover() {
    let table = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    let cover = slab([0.0, 100.0], [0.0, 100.0], [50.0, 60.0]);
    let plate = slab([20.0, 80.0], [20.0, 80.0], [10.0, 20.0]);
    let t = Tolerance::default();
    // Travelling down (v = -z) it comes from above, through the cover.
    assert_eq!(
        first_obstruction(&[&plate], &[&table, &cover], -Vector3::z(), &t),
        Some(1)
    );
    // From below, through the table.
    assert_eq!(
        first_obstruction(&[&plate], &[&table, &cover], Vector3::z(), &t),
        Some(0)
    );
    // Slid in sideways, resting on the table all the way: free.
    assert_eq!(
        first_obstruction(&[&plate], &[&table, &cover], Vector3::x(), &t),
        None
    );
    // Under two covers, the higher one is met first on the way down.
    let high = slab([0.0, 100.0], [0.0, 100.0], [100.0, 110.0]);
    let fixed = [&table, &cover, &high];
    assert_eq!(
        first_obstruction(&[&plate], &fixed, -Vector3::z(), &t),
        Some(2)
    );
    // Without the cover, lowering is free.
    assert_eq!(
        first_obstruction(&[&plate], &[&table], -Vector3::z(), &t),
        None
    );
}

#[test]
fn a_plate_between_two_walls_enters_from_above_or_along_them_only() {
    // Fig. 6: a joint direction that the neighbours block.
    let floor = slab([0.0, 100.0], [0.0, 100.0], [0.0, 10.0]);
    let left = cuboid([0.0, 0.0, 10.0], [10.0, 100.0, 60.0], 0);
    let right = cuboid([90.0, 0.0, 10.0], [100.0, 100.0, 60.0], 0);
    let shelf = slab([10.0, 90.0], [0.0, 100.0], [10.0, 20.0]);
    let t = Tolerance::default();
    let fixed = [&floor, &left, &right];
    assert_eq!(
        first_obstruction(&[&shelf], &fixed, Vector3::x(), &t),
        Some(1)
    );
    assert_eq!(
        first_obstruction(&[&shelf], &fixed, -Vector3::x(), &t),
        Some(2)
    );
    assert_eq!(
        first_obstruction(&[&shelf], &fixed, -Vector3::z(), &t),
        None
    );
    assert_eq!(first_obstruction(&[&shelf], &fixed, Vector3::y(), &t), None);
    // Coming down at 45° from the left, its lower left corner runs into the
    // left wall below the wall's top.
    let diag = Vector3::new(1.0, 0.0, -1.0);
    assert_eq!(first_obstruction(&[&shelf], &fixed, diag, &t), Some(1));
    // A module of two plates moves as one: the second one is blocked.
    let block = cuboid([40.0, 40.0, 20.0], [50.0, 60.0, 80.0], 0);
    let lid = slab([0.0, 100.0], [0.0, 100.0], [70.0, 80.0]);
    assert_eq!(
        first_obstruction(&[&shelf], &[&floor, &lid], -Vector3::z(), &t),
        Some(1)
    );
    assert_eq!(
        first_obstruction(&[&shelf, &block], &[&floor], -Vector3::z(), &t),
        None
    );
}

#[test]
fn crossing_plates_and_degenerate_directions_are_not_obstacles() {
    let shelf = slab([0.0, 200.0], [0.0, 200.0], [0.0, 20.0]);
    let key = cuboid([45.0, 20.0, -50.0], [55.0, 100.0, 70.0], 0);
    let t = Tolerance::default();
    assert_eq!(
        first_obstruction(&[&key], &[&shelf], Vector3::y(), &t),
        None
    );
    assert_eq!(
        first_obstruction(&[&key], &[&shelf], Vector3::zeros(), &t),
        None
    );
    assert_eq!(first_obstruction(&[], &[&shelf], Vector3::z(), &t), None);
    assert_eq!(first_obstruction(&[&key], &[], Vector3::z(), &t), None);
    // Degenerate plates are skipped, not crashed on.
    let mut broken = key.clone();
    broken.bottom.truncate(2);
    assert_eq!(
        first_obstruction(&[&broken], &[&shelf], Vector3::z(), &t),
        None
    );
    assert_eq!(
        first_obstruction(&[&shelf], &[&broken], Vector3::x(), &t),
        None
    );
    assert!(crate::topology::plate_distance(&broken, &shelf).is_infinite());
}

/// The index of a solve's plates answers as `first_obstruction` does on
/// the same fixed group: for every step of a stack of boxes placed one by
/// one, along every axis direction and two slanted ones, including the
/// plates without geometry that a fixed group may hold.
#[test]
fn the_obstacle_index_answers_as_the_plain_query_on_every_prefix() {
    use crate::topology::sweep::Obstacles;
    let t = Tolerance::default();
    // A 3 × 3 floor, a wall, a lid and blocks: every kind of meeting.
    let mut plates = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            let (x, y) = (i as f64 * 100.0, j as f64 * 100.0);
            plates.push(slab([x, x + 100.0], [y, y + 100.0], [0.0, 10.0]));
        }
    }
    plates.push(cuboid([0.0, 0.0, 10.0], [10.0, 300.0, 60.0], 0));
    plates.push(slab([20.0, 280.0], [20.0, 280.0], [10.0, 20.0]));
    plates.push(cuboid([140.0, 140.0, 20.0], [160.0, 160.0, 80.0], 0));
    plates.push(slab([0.0, 300.0], [0.0, 300.0], [80.0, 90.0]));
    plates.push(slab([120.0, 180.0], [120.0, 180.0], [20.0, 30.0]));
    // Position 3 has no geometry, as a plate whose outline failed.
    let entries: Vec<Option<(usize, &crate::model::PlateGeometry)>> = plates
        .iter()
        .enumerate()
        .map(|(i, g)| (i != 3).then_some((i, g)))
        .collect();
    let directions = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
        Vector3::new(1.0, 0.5, -1.0),
        Vector3::new(-0.3, 1.0, 0.2),
    ];
    let mut index = Obstacles::new(entries.clone());
    let mut met = 0;
    for step in 1..plates.len() {
        let moving = [(step, &plates[step])];
        for v in directions {
            let fixed: Vec<usize> = (0..step).filter(|&k| entries[k].is_some()).collect();
            let geoms: Vec<&crate::model::PlateGeometry> =
                fixed.iter().map(|&k| &plates[k]).collect();
            let plain = first_obstruction(&[&plates[step]], &geoms, v, &t).map(|h| fixed[h]);
            let indexed = index.first_obstruction(&moving, 0..step, v, &t);
            assert_eq!(indexed, plain, "step {step}, v {v:?}");
            met += usize::from(plain.is_some());
        }
    }
    // Not a vacuous agreement on `None`.
    assert!(met >= 10, "{met} obstructions");
}

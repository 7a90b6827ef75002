//! Inverse kinematics of the frames (ROBOT.md, "Reachability"): the OPW
//! solver's solutions for a TCP pose, the one nearest the previous joints
//! chosen, joint limits and the wrist singularity checked, and the reason
//! in measured figures when no solution is left.

use nalgebra::{UnitQuaternion, Vector3};
use rs_opw_kinematics::glam::{DQuat, DVec3};
use rs_opw_kinematics::kinematic_traits::{Joints, Kinematics, Pose};
use rs_opw_kinematics::kinematics_impl::OPWKinematics;

use super::models::Arm;
use crate::geometry::Point3;

/// `|J5|` below this, degrees, is a wrist singularity: J4 and J6 turn
/// about one axis and a linear move through it spins them (ROBOT.md).
pub const WRIST_SINGULARITY: f64 = 1.0;

/// Why a frame has no joint solution.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// The wrist centre is farther from the shoulder than the arm
    /// stretches, or nearer than it folds; with the TCP's distance from
    /// the base and the arm's reach, mm.
    OutOfReach {
        /// TCP to the base origin, mm.
        distance: f64,
        /// The arm's reach (data-sheet figure), mm.
        reach: f64,
        /// Shoulder to wrist centre, mm.
        wrist: f64,
        /// Shortest and longest shoulder to wrist centre, mm.
        span: (f64, f64),
    },
    /// Every solution breaks a limit; the nearest one's worst joint.
    JointLimit {
        /// 1-based joint.
        joint: usize,
        /// Its angle, degrees.
        angle: f64,
        /// Its limits, degrees.
        limits: (f64, f64),
    },
    /// J5 at this angle, degrees.
    Singular {
        /// J5, degrees.
        angle: f64,
    },
    /// The nearest solution of a linear move's end has another
    /// configuration than its start (ABB `cfx`).
    Flip {
        /// Configuration at the start.
        from: u8,
        /// At the end.
        to: u8,
    },
}

/// Squared distance of two joint vectors, radians².
fn distance(a: &Joints, b: &Joints) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// An arm ready to solve: its solver and its tool.
pub struct Solver<'a> {
    /// The arm.
    pub arm: &'a Arm,
    kinematics: OPWKinematics,
    /// Robot base in model coordinates, mm (axes parallel to the model's).
    pub base: Point3,
    /// TCP offset in the flange's axes, mm.
    pub tool: Vector3<f64>,
}

impl<'a> Solver<'a> {
    /// The solver of `arm` with its base at `base` and the TCP offset `tool`.
    pub fn new(arm: &'a Arm, base: Point3, tool: Vector3<f64>) -> Solver<'a> {
        Solver {
            arm,
            kinematics: OPWKinematics::new(arm.parameters()),
            base,
            tool,
        }
    }

    /// The flange pose, in metres in the base frame, of a TCP at
    /// `position` (model, mm) turned by `rotation`.
    fn flange(&self, position: &Point3, rotation: &UnitQuaternion<f64>) -> Pose {
        let p = (position - self.base) - rotation * self.tool;
        let q = rotation.quaternion();
        Pose::from_parts(
            DVec3::new(p.x, p.y, p.z) / 1000.0,
            DQuat::from_xyzw(q.i, q.j, q.k, q.w),
        )
    }

    /// The TCP of `joints` (radians): position in model coordinates, mm,
    /// and rotation, by the solver's forward kinematics.
    pub fn forward(&self, joints: &Joints) -> (Point3, UnitQuaternion<f64>) {
        let pose = self.kinematics.forward(joints);
        let q = pose.rotation;
        let r = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
        let t = pose.translation * 1000.0;
        (self.base + Vector3::new(t.x, t.y, t.z) + r * self.tool, r)
    }

    /// The flange position (model, mm) at all joints zero: the default
    /// `safe` point.
    pub fn zero_flange(&self) -> Point3 {
        let t = self.kinematics.forward(&[0.0; 6]).translation * 1000.0;
        self.base + Vector3::new(t.x, t.y, t.z)
    }

    /// The joints (radians) that put the TCP at `position` turned by
    /// `rotation`, within the limits, nearest `previous`; for a linear
    /// move (`linear`), in the same configuration as `previous`.
    pub fn solve(
        &self,
        position: &Point3,
        rotation: &UnitQuaternion<f64>,
        previous: &Joints,
        linear: bool,
    ) -> Result<Joints, Failure> {
        let pose = self.flange(position, rotation);
        let solutions = self.kinematics.inverse_continuing(&pose, previous);
        if solutions.is_empty() {
            return Err(self.out_of_reach(position, rotation));
        }
        // Each joint turned by whole turns into its limits, nearest the
        // previous angle; then the solution nearest the previous joints.
        let mut within: Vec<Joints> = solutions
            .iter()
            .filter_map(|j| self.within_limits(j, previous))
            .collect();
        within.sort_by(|a, b| distance(a, previous).total_cmp(&distance(b, previous)));
        let Some(joints) = within.first() else {
            // The solution that misses its limits by the least, each joint
            // turned as near its limits as whole turns bring it.
            let (joint, angle) = solutions
                .iter()
                .map(|j| self.nearest_turns(j))
                .filter_map(|j| self.limit_excess(&j).map(|(i, e)| (i, e, j[i])))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or((0, 0.0), |(i, _, a)| (i, a.to_degrees()));
            return Err(Failure::JointLimit {
                joint: joint + 1,
                angle,
                limits: self.arm.limits[joint],
            });
        };
        let j5 = joints[4].to_degrees();
        if j5.abs() < WRIST_SINGULARITY {
            return Err(Failure::Singular { angle: j5 });
        }
        if linear {
            let (from, to) = (self.configuration(previous), self.configuration(joints));
            if from != to {
                return Err(Failure::Flip { from, to });
            }
        }
        Ok(*joints)
    }

    /// `joints` with each angle moved by whole turns to the value within
    /// its limits nearest `previous`, if every joint has one.
    fn within_limits(&self, joints: &Joints, previous: &Joints) -> Option<Joints> {
        let turn = std::f64::consts::TAU;
        let mut out = *joints;
        for (i, (lo, hi)) in self.arm.limits.iter().enumerate() {
            let (lo, hi) = (lo.to_radians() - 1e-9, hi.to_radians() + 1e-9);
            out[i] = (-2..=2)
                .map(|k| joints[i] + f64::from(k) * turn)
                .filter(|a| (lo..=hi).contains(a))
                .min_by(|a, b| (a - previous[i]).abs().total_cmp(&(b - previous[i]).abs()))?;
        }
        Some(out)
    }

    /// `joints` with each angle moved by whole turns nearest the middle of
    /// its limits.
    fn nearest_turns(&self, joints: &Joints) -> Joints {
        let mut out = *joints;
        for (i, (lo, hi)) in self.arm.limits.iter().enumerate() {
            let mid = ((lo + hi) / 2.0).to_radians();
            let turns = ((joints[i] - mid) / std::f64::consts::TAU).round();
            out[i] = joints[i] - turns * std::f64::consts::TAU;
        }
        out
    }

    /// The joint (0-based) farthest beyond its limit, and by how much
    /// (degrees), if any is.
    fn limit_excess(&self, joints: &Joints) -> Option<(usize, f64)> {
        joints
            .iter()
            .zip(&self.arm.limits)
            .enumerate()
            .map(|(i, (j, (lo, hi)))| {
                let d = j.to_degrees();
                (i, (lo - d).max(d - hi))
            })
            .filter(|(_, excess)| *excess > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The smallest margin to a limit (0-based joint, degrees).
    pub fn margin(&self, joints: &Joints) -> (usize, f64) {
        joints
            .iter()
            .zip(&self.arm.limits)
            .enumerate()
            .map(|(i, (j, (lo, hi)))| {
                let d = j.to_degrees();
                (i, (d - lo).min(hi - d))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::INFINITY))
    }

    /// The wrist centre (base frame, mm) of `joints`.
    fn wrist_centre(&self, joints: &Joints) -> Vector3<f64> {
        let pose = self.kinematics.forward(joints);
        let z = pose.rotation * DVec3::Z;
        let c = (pose.translation - z * (self.arm.c4 / 1000.0)) * 1000.0;
        Vector3::new(c.x, c.y, c.z)
    }

    /// ABB's configuration number `cfx` (0…7): the wrist centre behind
    /// axis 1 (4), behind the lower arm (2), J5 negative (1).
    pub fn configuration(&self, joints: &Joints) -> u8 {
        let arm = self.arm;
        let opw = |i: usize| joints[i] * f64::from(arm.signs[i]) - arm.offsets[i];
        let c = self.wrist_centre(joints);
        let (q1, q2) = (opw(0), opw(1));
        let along = c.x * q1.cos() + c.y * q1.sin();
        let (r, h) = (along - arm.a1, c.z - arm.c1);
        let behind_axis1 = along < 0.0;
        let behind_lower_arm = r * q2.cos() - h * q2.sin() < 0.0;
        u8::from(behind_axis1) * 4 + u8::from(behind_lower_arm) * 2 + u8::from(joints[4] < 0.0)
    }

    /// The figures of a pose without solutions.
    fn out_of_reach(&self, position: &Point3, rotation: &UnitQuaternion<f64>) -> Failure {
        let arm = self.arm;
        let local = (position - self.base) - rotation * self.tool;
        let wrist = local - rotation * Vector3::z() * arm.c4;
        let radial = wrist.x.hypot(wrist.y);
        let shoulder = (radial - arm.a1).hypot(wrist.z - arm.c1);
        Failure::OutOfReach {
            distance: (position - self.base).norm(),
            reach: arm.reach(),
            wrist: shoulder,
            span: arm.wrist_span(),
        }
    }
}

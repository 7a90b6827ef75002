//! The arms the robot stage knows: their kinematics in the parameters of
//! the OPW solver (Brandstötter, Angerer, Hofbaur 2014: an orthogonal
//! parallel base and a spherical wrist), their joint limits and their
//! controller's language (ROBOT.md, "Models").

use rs_opw_kinematics::parameters::opw_kinematics::Parameters;
use std::f64::consts::FRAC_PI_2;

/// The program a controller loads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Vendor {
    /// RAPID module, `robot/<module>.mod`.
    Abb,
    /// KRL program, `robot/<module>.src`.
    Kuka,
}

/// One arm: OPW parameters in mm, joint zero offsets and directions, and
/// limits in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arm {
    /// The `model` value of the `robot` statement.
    pub name: &'static str,
    /// Whose controller runs it.
    pub vendor: Vendor,
    /// OPW lengths, mm: a1, a2, b, c1, c2, c3, c4.
    pub a1: f64,
    /// Offset of the forearm axis from the elbow (negative: above it).
    pub a2: f64,
    /// Lateral offset of the shoulder.
    pub b: f64,
    /// Height of the shoulder above the base.
    pub c1: f64,
    /// Length of the lower arm (shoulder to elbow).
    pub c2: f64,
    /// Length of the forearm (elbow to wrist centre).
    pub c3: f64,
    /// Wrist centre to flange.
    pub c4: f64,
    /// Joint zero offsets, radians (the controller's zero in OPW angles).
    pub offsets: [f64; 6],
    /// Joint directions (the controller's against OPW's).
    pub signs: [i8; 6],
    /// Joint limits, degrees: (lowest, highest) per joint.
    pub limits: [(f64, f64); 6],
}

/// `abb_irb6400`: the IBOIS cell of the paper's case studies (Manis, MIT
/// licence): DH a1 = 240, d1 = 800, a2 = 1050, a3 = 225, d4 = 1520,
/// d6 = 200 mm, in OPW terms as ROBOT.md writes them.
pub const ABB_IRB6400: Arm = Arm {
    name: "abb_irb6400",
    vendor: Vendor::Abb,
    a1: 240.0,
    a2: -225.0,
    b: 0.0,
    c1: 800.0,
    c2: 1050.0,
    c3: 1520.0,
    c4: 200.0,
    offsets: [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0],
    signs: [1; 6],
    limits: [
        (-180.0, 180.0),
        (-70.0, 85.0),
        (-28.0, 110.0),
        (-300.0, 300.0),
        (-120.0, 120.0),
        (-300.0, 300.0),
    ],
};

/// `abb_irb2400`: IRB 2400/10, parameters as published with the OPW
/// solver (`Parameters::irb2400_10`); limits of ABB's product
/// specification.
pub const ABB_IRB2400: Arm = Arm {
    name: "abb_irb2400",
    vendor: Vendor::Abb,
    a1: 100.0,
    a2: -135.0,
    b: 0.0,
    c1: 615.0,
    c2: 705.0,
    c3: 755.0,
    c4: 85.0,
    offsets: [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0],
    signs: [1; 6],
    limits: [
        (-180.0, 180.0),
        (-100.0, 110.0),
        (-60.0, 65.0),
        (-200.0, 200.0),
        (-120.0, 120.0),
        (-400.0, 400.0),
    ],
};

/// `kuka_kr150_r3100`: KR 150 R3100-2, a timber-cell size arm, parameters
/// as published with the OPW solver (`Parameters::kuka_kr150_r3100_2`);
/// limits of KUKA's data sheet. Joint values are the controller's A1…A6.
pub const KUKA_KR150_R3100: Arm = Arm {
    name: "kuka_kr150_r3100",
    vendor: Vendor::Kuka,
    a1: 330.0,
    a2: -115.0,
    b: 0.0,
    c1: 645.0,
    c2: 1350.0,
    c3: 1420.0,
    c4: 215.0,
    offsets: [0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
    signs: [-1, 1, 1, -1, 1, -1],
    limits: [
        (-185.0, 185.0),
        (-140.0, -5.0),
        (-120.0, 168.0),
        (-350.0, 350.0),
        (-125.0, 125.0),
        (-350.0, 350.0),
    ],
};

/// Every arm, in the order `model` lists them.
pub const ARMS: &[Arm] = &[ABB_IRB6400, ABB_IRB2400, KUKA_KR150_R3100];

/// The arm named `name`, if the stage knows it.
pub fn arm(name: &str) -> Option<&'static Arm> {
    ARMS.iter().find(|a| a.name == name)
}

impl Arm {
    /// The solver's parameters (metres).
    pub fn parameters(&self) -> Parameters {
        Parameters {
            a1: self.a1 / 1000.0,
            a2: self.a2 / 1000.0,
            b: self.b / 1000.0,
            c1: self.c1 / 1000.0,
            c2: self.c2 / 1000.0,
            c3: self.c3 / 1000.0,
            c4: self.c4 / 1000.0,
            offsets: self.offsets,
            sign_corrections: self.signs,
            dof: 6,
        }
    }

    /// The longest and shortest distance from the shoulder (the J2 axis) to
    /// the wrist centre, mm: the lower arm and the forearm stretched and
    /// folded.
    pub fn wrist_span(&self) -> (f64, f64) {
        let forearm = self.c3.hypot(self.a2);
        ((self.c2 - forearm).abs(), self.c2 + forearm)
    }

    /// How far from the base axis the flange reaches, horizontally at the
    /// shoulder's height, mm (the figure of the data sheets).
    pub fn reach(&self) -> f64 {
        self.a1 + self.wrist_span().1 + self.c4
    }
}

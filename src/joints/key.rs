//! Fingerprints of everything a joint and a plate's contours are built
//! from, so that a solve after an edit rebuilds only the joints whose
//! inputs changed (the engine keeps the last solve's joints). Spans are
//! never part of a key: moving a statement changes no joint.

use std::hash::{BuildHasherDefault, Hash, Hasher};

use crate::geometry::{Point3, Vector3};
use crate::model::params::ParamValue;
use crate::model::settings::Tolerance;
use crate::model::{Joint, PlateGeometry, PlateId};
use crate::topology::Contact;

/// A running 128-bit fingerprint: two independent multiply–rotate lanes
/// over 64-bit words (the inputs are coordinates and small integers, not
/// adversarial; 128 bits make an accidental collision negligible, where a
/// collision would reuse a wrong joint). Much faster than SipHash over the
/// thousands of coordinates a large model's joints read.
pub(crate) struct Key {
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

impl Key {
    pub(crate) fn new(tag: &str) -> Key {
        let mut k = Key {
            a: 0x243F_6A88_85A3_08D3,
            b: 0x1319_8A2E_0370_7344,
        };
        k.s(tag);
        k
    }

    fn word(&mut self, w: u64) -> &mut Key {
        self.a = (self.a ^ w).wrapping_mul(P1).rotate_left(29);
        self.b = (self.b ^ w.rotate_left(32))
            .wrapping_mul(P2)
            .rotate_left(31);
        self
    }

    pub(crate) fn f(&mut self, v: f64) -> &mut Key {
        // -0.0 and 0.0 build the same joint.
        self.word((if v == 0.0 { 0.0f64 } else { v }).to_bits())
    }

    pub(crate) fn u(&mut self, v: u64) -> &mut Key {
        self.word(v)
    }

    pub(crate) fn s(&mut self, v: &str) -> &mut Key {
        self.word(v.len() as u64);
        Hasher::write(self, v.as_bytes());
        self
    }

    pub(crate) fn p(&mut self, p: &Point3) -> &mut Key {
        self.f(p.x).f(p.y).f(p.z)
    }

    pub(crate) fn v(&mut self, v: &Vector3) -> &mut Key {
        self.f(v.x).f(v.y).f(v.z)
    }

    pub(crate) fn points(&mut self, ps: &[Point3]) -> &mut Key {
        self.u(ps.len() as u64);
        for p in ps {
            self.p(p);
        }
        self
    }

    pub(crate) fn finish(&self) -> u128 {
        let a = avalanche(self.a ^ self.b.rotate_left(17));
        let b = avalanche(self.b ^ a);
        (u128::from(a) << 64) | u128::from(b)
    }
}

/// Lets `Key` take anything `Hash` (enums of the model) as words.
impl Hasher for Key {
    fn finish(&self) -> u64 {
        self.finish() as u64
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
pub(crate) type KeyMap<V> = std::collections::HashMap<u128, V, BuildHasherDefault<Identity>>;

/// The hasher of [`KeyMap`].
#[derive(Default)]
pub(crate) struct Identity(u64);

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

/// A plate's geometry.
pub(crate) fn plate(g: &PlateGeometry) -> u128 {
    let mut k = Key::new("plate");
    k.points(&g.top).points(&g.bottom).u(g.holes.len() as u64);
    for h in &g.holes {
        k.points(&h.top).points(&h.bottom);
    }
    k.v(&g.normal).f(g.thickness);
    k.finish()
}

/// Everything one contact's joint is built from.
pub(crate) fn joint(
    contact: &Contact,
    joint: &Joint,
    plates: (u128, u128),
    moving: PlateId,
    insertion: &Vector3,
    first: PlateId,
    tolerance: &Tolerance,
) -> u128 {
    let mut k = Key::new("joint");
    let c = contact;
    k.u(c.a as u64).u(c.b as u64).s(c.kind.as_str());
    k.u(c.male.map_or(u64::MAX, |m| m as u64));
    c.faces.hash(&mut k);
    k.points(&c.zone).f(c.area).p(&c.center).v(&c.normal);
    k.p(&c.frame.origin)
        .v(&c.frame.x)
        .v(&c.frame.y)
        .v(&c.frame.z);
    for v in [c.edge, c.inward, c.line] {
        match v {
            Some(v) => k.u(1).v(&v),
            None => k.u(0),
        };
    }
    k.u(match c.in_plane {
        None => 0,
        Some(false) => 1,
        Some(true) => 2,
    });
    k.s(joint.kind.as_str());
    for (name, (value, _span)) in &joint.args.values {
        k.s(name);
        match value {
            ParamValue::Number(v) => k.u(0).f(*v),
            other => k.u(1).s(&format!("{other:?}")),
        };
    }
    k.u(plates.0 as u64)
        .u((plates.0 >> 64) as u64)
        .u(plates.1 as u64)
        .u((plates.1 >> 64) as u64)
        .u(moving as u64)
        .v(insertion)
        .u(first as u64);
    k.f(tolerance.distance)
        .f(tolerance.angle)
        .f(tolerance.area)
        .f(tolerance.planarity);
    k.finish()
}

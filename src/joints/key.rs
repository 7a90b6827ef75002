//! Fingerprints of everything a joint and a plate's contours are built
//! from, so that a solve after an edit rebuilds only the joints whose
//! inputs changed (the engine keeps the last solve's joints). Spans are
//! never part of a key: moving a statement changes no joint.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use crate::geometry::{Point3, Vector3};
use crate::model::params::ParamValue;
use crate::model::settings::Tolerance;
use crate::model::{Joint, PlateGeometry, PlateId};
use crate::topology::Contact;

/// A running fingerprint.
pub(crate) struct Key(DefaultHasher);

impl Key {
    pub(crate) fn new(tag: &str) -> Key {
        let mut h = DefaultHasher::new();
        tag.hash(&mut h);
        Key(h)
    }

    pub(crate) fn f(&mut self, v: f64) -> &mut Key {
        // -0.0 and 0.0 build the same joint.
        (if v == 0.0 { 0.0f64 } else { v })
            .to_bits()
            .hash(&mut self.0);
        self
    }

    pub(crate) fn u(&mut self, v: u64) -> &mut Key {
        v.hash(&mut self.0);
        self
    }

    pub(crate) fn s(&mut self, v: &str) -> &mut Key {
        v.hash(&mut self.0);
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

    pub(crate) fn finish(&self) -> u64 {
        self.0.finish()
    }
}

/// A plate's geometry.
pub(crate) fn plate(g: &PlateGeometry) -> u64 {
    let mut k = Key::new("plate");
    k.points(&g.top).points(&g.bottom).u(g.holes.len() as u64);
    for h in &g.holes {
        k.points(&h.top).points(&h.bottom);
    }
    k.v(&g.normal).f(g.thickness);
    k.finish()
}

/// Everything one contact's joint is built from.
#[allow(clippy::too_many_arguments)]
pub(crate) fn joint(
    contact: &Contact,
    joint: &Joint,
    plates: (u64, u64),
    moving: PlateId,
    insertion: &Vector3,
    first: PlateId,
    tolerance: &Tolerance,
) -> u64 {
    let mut k = Key::new("joint");
    let c = contact;
    k.u(c.a as u64).u(c.b as u64).s(c.kind.as_str());
    k.u(c.male.map_or(u64::MAX, |m| m as u64));
    c.faces.hash(&mut k.0);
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
    k.u(plates.0)
        .u(plates.1)
        .u(moving as u64)
        .v(insertion)
        .u(first as u64);
    k.f(tolerance.distance)
        .f(tolerance.angle)
        .f(tolerance.area)
        .f(tolerance.planarity);
    k.finish()
}

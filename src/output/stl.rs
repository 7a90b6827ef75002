//! A plate's mesh as binary STL: an 80-byte header naming the plate and the
//! unit (millimetres: STL has no unit field), the triangle count, then per
//! triangle its unit normal and three vertices as little-endian `f32`, and
//! a zero attribute word. 84 + 50·n bytes; the same mesh gives the same
//! bytes.

use crate::mesh::Mesh;

/// Bytes in the header.
const HEADER: usize = 80;
/// Bytes per triangle: normal, three vertices (12 `f32`), attribute (`u16`).
const RECORD: usize = 50;

/// The header: `platesd plate NAME, units mm`, cut to 80 bytes on a
/// character boundary and padded with zeros. It never starts with `solid`,
/// which some readers take for ASCII STL.
fn header(name: &str) -> [u8; HEADER] {
    let mut text = format!("platesd plate {name}, units mm");
    if text.len() > HEADER {
        let mut end = HEADER;
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        text.truncate(end);
    }
    let mut h = [0u8; HEADER];
    h[..text.len()].copy_from_slice(text.as_bytes());
    h
}

/// The binary STL of `mesh` (coordinates in mm, as in the model), with
/// `name` (the plate's) in the header. Normals are computed from the
/// vertices (zero for a degenerate triangle).
pub fn stl(mesh: &Mesh, name: &str) -> Vec<u8> {
    let n = mesh.triangles.len();
    let mut out = Vec::with_capacity(HEADER + 4 + RECORD * n);
    out.extend_from_slice(&header(name));
    out.extend_from_slice(&(n as u32).to_le_bytes());
    let put = |v: [f64; 3], out: &mut Vec<u8>| {
        for c in v {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    };
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let normal = (b - a)
            .cross(&(c - a))
            .try_normalize(0.0)
            .filter(|v| v.iter().all(|c| c.is_finite()))
            .unwrap_or_default();
        put([normal.x, normal.y, normal.z], &mut out);
        for p in [a, b, c] {
            put([p.x, p.y, p.z], &mut out);
        }
        out.extend_from_slice(&0u16.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point3;

    fn f32_at(b: &[u8], at: usize) -> f32 {
        f32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }

    /// A unit tetrahedron, outward.
    fn tetra() -> Mesh {
        Mesh {
            vertices: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(10.0, 0.0, 0.0),
                Point3::new(0.0, 10.0, 0.0),
                Point3::new(0.0, 0.0, 10.5),
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        }
    }

    #[test]
    fn parses_back() {
        let m = tetra();
        let b = stl(&m, "wall.3");
        assert_eq!(b.len(), 84 + 50 * m.triangles.len());
        assert!(b.starts_with(b"platesd plate wall.3, units mm\0"));
        assert_eq!(u32::from_le_bytes(b[80..84].try_into().unwrap()), 4);
        // First triangle [0, 2, 1]: normal -z, then its vertices.
        let rec = 84;
        assert_eq!(
            [f32_at(&b, rec), f32_at(&b, rec + 4), f32_at(&b, rec + 8)],
            [0.0, 0.0, -1.0]
        );
        let v1 = rec + 12 + 12;
        assert_eq!(
            [f32_at(&b, v1), f32_at(&b, v1 + 4), f32_at(&b, v1 + 8)],
            [0.0, 10.0, 0.0]
        );
        // The last triangle's third vertex is the apex; attribute zero.
        let last = 84 + 50 * 3;
        let v3 = last + 12 + 24;
        assert_eq!(f32_at(&b, v3 + 8), 10.5);
        assert_eq!(&b[last + 48..last + 50], &[0, 0]);
        // Deterministic.
        assert_eq!(stl(&m, "wall.3"), b);
    }

    #[test]
    fn long_names_are_cut_on_a_character_boundary() {
        let name = "é".repeat(60);
        let b = stl(&Mesh::default(), &name);
        assert_eq!(b.len(), 84);
        let text: Vec<u8> = b[..80].iter().copied().take_while(|&c| c != 0).collect();
        assert!(std::str::from_utf8(&text).is_ok());
        assert_eq!(u32::from_le_bytes(b[80..84].try_into().unwrap()), 0);
    }
}

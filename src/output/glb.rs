//! The model's plates as one glTF 2.0 binary (GLB), for viewers.
//!
//! Units: the vertex data stays in the model's millimetres; the plates'
//! nodes are children of one root node `model` scaled by 0.001, so that
//! viewers, which read glTF in metres, show the structure at its true
//! size. `asset.extras.units` says `"mm"` for a reader of the raw data.
//!
//! Layout: one mesh and one node per plate, named by the plate; per mesh a
//! `POSITION` accessor (`FLOAT` `VEC3`, with the exact `min` and `max` of
//! its `f32` values) and an index accessor (`UNSIGNED_INT` `SCALAR`), each
//! on its own buffer view (targets 34962 and 34963), all in the one binary
//! buffer. No normals: viewers shade the flat faces without them. The JSON
//! has a fixed key order and the same meshes give the same bytes.

use serde::Serialize;

use crate::mesh::Mesh;

/// `glTF` (little-endian).
const MAGIC: u32 = 0x4654_6C67;
/// `JSON`.
const CHUNK_JSON: u32 = 0x4E4F_534A;
/// `BIN\0`.
const CHUNK_BIN: u32 = 0x004E_4942;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const TRIANGLES: u32 = 4;
/// Model millimetres to glTF metres.
const MM_TO_M: f64 = 0.001;

// The document, fields in the order they are written.

#[derive(Serialize)]
struct Document {
    asset: Asset,
    scene: usize,
    scenes: Vec<Scene>,
    nodes: Vec<Node>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    meshes: Vec<MeshJson>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    accessors: Vec<Accessor>,
    #[serde(rename = "bufferViews", skip_serializing_if = "Vec::is_empty")]
    buffer_views: Vec<BufferView>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    buffers: Vec<Buffer>,
}

#[derive(Serialize)]
struct Asset {
    version: &'static str,
    generator: String,
    extras: Units,
}

#[derive(Serialize)]
struct Units {
    units: &'static str,
}

#[derive(Serialize)]
struct Scene {
    name: &'static str,
    nodes: Vec<usize>,
}

#[derive(Serialize)]
struct Node {
    name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    mesh: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scale: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    children: Vec<usize>,
}

#[derive(Serialize)]
struct MeshJson {
    name: String,
    primitives: Vec<Primitive>,
}

#[derive(Serialize)]
struct Primitive {
    attributes: Attributes,
    indices: usize,
    mode: u32,
}

#[derive(Serialize)]
struct Attributes {
    #[serde(rename = "POSITION")]
    position: usize,
}

#[derive(Serialize)]
struct Accessor {
    #[serde(rename = "bufferView")]
    buffer_view: usize,
    #[serde(rename = "componentType")]
    component_type: u32,
    count: usize,
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    min: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max: Option<[f64; 3]>,
}

#[derive(Serialize)]
struct BufferView {
    buffer: usize,
    #[serde(rename = "byteOffset")]
    byte_offset: usize,
    #[serde(rename = "byteLength")]
    byte_length: usize,
    target: u32,
}

#[derive(Serialize)]
struct Buffer {
    #[serde(rename = "byteLength")]
    byte_length: usize,
}

/// Pads `bytes` with `fill` to a multiple of 4.
fn pad4(bytes: &mut Vec<u8>, fill: u8) {
    while !bytes.len().is_multiple_of(4) {
        bytes.push(fill);
    }
}

/// `len` rounded up to a multiple of 4.
fn aligned4(len: usize) -> usize {
    len.next_multiple_of(4)
}

/// Appends a buffer view of `length` bytes (4-aligned) to a binary chunk
/// `bin_len` bytes long so far, and returns its index.
fn view(bin_len: &mut usize, views: &mut Vec<BufferView>, length: usize, target: u32) -> usize {
    *bin_len = aligned4(*bin_len);
    views.push(BufferView {
        buffer: 0,
        byte_offset: *bin_len,
        byte_length: length,
        target,
    });
    *bin_len += length;
    views.len() - 1
}

/// Whether a mesh gets a glTF mesh (glTF forbids empty accessors).
fn drawn(mesh: &Mesh) -> bool {
    !mesh.triangles.is_empty() && !mesh.vertices.is_empty()
}

/// The GLB of `meshes`, each (plate name, mesh in model mm); see the
/// module documentation for the units (a root node `model` scaled by 0.001
/// to metres, `asset.extras.units` = `"mm"`) and the layout. A plate whose
/// mesh has no triangle gets a node without a mesh (glTF forbids empty
/// accessors). Vertices are written as `f32`; they must be finite.
///
/// The JSON chunk is made first from the meshes' sizes and bounds, then
/// the file is written once into a buffer of its exact size: no copy of
/// the binary chunk is held beside it.
pub fn glb(meshes: &[(&str, &Mesh)]) -> Vec<u8> {
    let mut bin_len = 0;
    let mut nodes = vec![Node {
        name: "model".into(),
        mesh: None,
        scale: Some([MM_TO_M; 3]),
        children: (1..=meshes.len()).collect(),
    }];
    let mut mesh_json = Vec::new();
    let mut accessors = Vec::new();
    let mut views = Vec::new();
    for (name, mesh) in meshes {
        let mut node = Node {
            name: name.to_string(),
            mesh: None,
            scale: None,
            children: Vec::new(),
        };
        if drawn(mesh) {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in &mesh.vertices {
                for (k, c) in [p.x, p.y, p.z].into_iter().enumerate() {
                    let c = c as f32;
                    lo[k] = lo[k].min(c);
                    hi[k] = hi[k].max(c);
                }
            }
            let pv = view(
                &mut bin_len,
                &mut views,
                12 * mesh.vertices.len(),
                ARRAY_BUFFER,
            );
            let iv = view(
                &mut bin_len,
                &mut views,
                12 * mesh.triangles.len(),
                ELEMENT_ARRAY_BUFFER,
            );
            // The bounds as the exact doubles of the f32 values, so that they
            // match the data whether a reader compares in f32 or f64.
            accessors.push(Accessor {
                buffer_view: pv,
                component_type: FLOAT,
                count: mesh.vertices.len(),
                kind: "VEC3",
                min: Some(lo.map(f64::from)),
                max: Some(hi.map(f64::from)),
            });
            accessors.push(Accessor {
                buffer_view: iv,
                component_type: UNSIGNED_INT,
                count: 3 * mesh.triangles.len(),
                kind: "SCALAR",
                min: None,
                max: None,
            });
            mesh_json.push(MeshJson {
                name: name.to_string(),
                primitives: vec![Primitive {
                    attributes: Attributes {
                        position: accessors.len() - 2,
                    },
                    indices: accessors.len() - 1,
                    mode: TRIANGLES,
                }],
            });
            node.mesh = Some(mesh_json.len() - 1);
        }
        nodes.push(node);
    }
    let bin_len = aligned4(bin_len);
    // The document is dropped once serialised, before the file is made.
    let doc = Document {
        asset: Asset {
            version: "2.0",
            generator: format!("platesd {}", env!("CARGO_PKG_VERSION")),
            extras: Units { units: "mm" },
        },
        scene: 0,
        scenes: vec![Scene {
            name: "model",
            nodes: vec![0],
        }],
        nodes,
        meshes: mesh_json,
        accessors,
        buffer_views: views,
        buffers: if bin_len == 0 {
            Vec::new()
        } else {
            vec![Buffer {
                byte_length: bin_len,
            }]
        },
    };
    // Plain structs with string keys: serialisation cannot fail.
    let mut json = serde_json::to_vec(&doc).unwrap_or_default();
    drop(doc);
    pad4(&mut json, b' ');
    let chunks = 8 + json.len() + if bin_len == 0 { 0 } else { 8 + bin_len };
    let total = 12 + chunks;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&MAGIC.to_le_bytes());
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&json);
    drop(json);
    if bin_len != 0 {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        // Offsets in the binary chunk are from its start, which is
        // 4-aligned in the file (the JSON chunk is padded).
        let start = out.len();
        let pad = |out: &mut Vec<u8>| out.resize(start + aligned4(out.len() - start), 0);
        for (_, mesh) in meshes.iter().filter(|(_, m)| drawn(m)) {
            pad(&mut out);
            for p in &mesh.vertices {
                for c in [p.x, p.y, p.z] {
                    out.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            pad(&mut out);
            for i in mesh.triangles.iter().flatten() {
                out.extend_from_slice(&i.to_le_bytes());
            }
        }
        pad(&mut out);
    }
    debug_assert_eq!(out.len(), total);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point3;
    use serde_json::Value;
    use serde_json::value::RawValue;

    fn u32_at(b: &[u8], at: usize) -> u32 {
        u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }

    fn tetra(dx: f64) -> Mesh {
        Mesh {
            vertices: vec![
                Point3::new(dx, 0.0, 0.0),
                Point3::new(dx + 10.0, 0.0, 0.0),
                Point3::new(dx, 10.1, 0.0),
                Point3::new(dx, 0.0, -2.5),
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        }
    }

    /// (JSON, BIN) of a GLB, checking the header and the chunk framing.
    fn parse(b: &[u8]) -> (Value, &[u8]) {
        assert_eq!(&b[0..4], b"glTF");
        assert_eq!(u32_at(b, 4), 2);
        assert_eq!(u32_at(b, 8) as usize, b.len());
        let jl = u32_at(b, 12) as usize;
        assert_eq!(&b[16..20], b"JSON");
        assert_eq!(jl % 4, 0);
        let json: Value = serde_json::from_slice(&b[20..20 + jl]).unwrap();
        let rest = &b[20 + jl..];
        if rest.is_empty() {
            return (json, rest);
        }
        let bl = u32_at(rest, 0) as usize;
        assert_eq!(&rest[4..8], b"BIN\0");
        assert_eq!(bl % 4, 0);
        assert_eq!(rest.len(), 8 + bl);
        (json, &rest[8..])
    }

    /// Each accessor's (min, max) as written in the JSON text, parsed by
    /// `str::parse` (empty when absent).
    fn raw_bounds(b: &[u8]) -> Vec<(Vec<f64>, Vec<f64>)> {
        #[derive(serde::Deserialize)]
        struct Acc<'a> {
            #[serde(borrow, default)]
            min: Vec<&'a RawValue>,
            #[serde(borrow, default)]
            max: Vec<&'a RawValue>,
        }
        #[derive(serde::Deserialize)]
        struct Doc<'a> {
            #[serde(borrow)]
            accessors: Vec<Acc<'a>>,
        }
        let jl = u32_at(b, 12) as usize;
        let doc: Doc = serde_json::from_slice(&b[20..20 + jl]).unwrap();
        let num = |v: &Vec<&RawValue>| v.iter().map(|r| r.get().parse().unwrap()).collect();
        doc.accessors
            .iter()
            .map(|a| (num(&a.min), num(&a.max)))
            .collect()
    }

    #[test]
    fn parses_back_with_matching_accessors() {
        let (a, b) = (tetra(0.0), tetra(100.3));
        let bytes = glb(&[("wall.1", &a), ("wall.2", &b)]);
        let (json, bin) = parse(&bytes);
        assert_eq!(json["asset"]["version"], "2.0");
        assert_eq!(
            json["asset"]["generator"],
            format!("platesd {}", env!("CARGO_PKG_VERSION"))
        );
        assert_eq!(json["asset"]["extras"]["units"], "mm");
        let root = &json["nodes"][0];
        assert_eq!(root["name"], "model");
        assert_eq!(root["scale"], serde_json::json!([0.001, 0.001, 0.001]));
        assert_eq!(root["children"], serde_json::json!([1, 2]));
        assert_eq!(json["scenes"][0]["nodes"], serde_json::json!([0]));
        // BIN length = the sum of the views, each 4-aligned.
        let views = json["bufferViews"].as_array().unwrap();
        let sum: u64 = views
            .iter()
            .map(|v| v["byteLength"].as_u64().unwrap())
            .sum();
        assert_eq!(bin.len() as u64, sum);
        assert_eq!(json["buffers"][0]["byteLength"], sum);
        for v in views {
            assert_eq!(v["byteOffset"].as_u64().unwrap() % 4, 0);
        }
        let bounds = raw_bounds(&bytes);
        for (k, (name, m)) in [("wall.1", &a), ("wall.2", &b)].into_iter().enumerate() {
            assert_eq!(json["nodes"][k + 1]["name"], name);
            let mesh = &json["meshes"][json["nodes"][k + 1]["mesh"].as_u64().unwrap() as usize];
            assert_eq!(mesh["name"], name);
            let prim = &mesh["primitives"][0];
            let pos = &json["accessors"][prim["attributes"]["POSITION"].as_u64().unwrap() as usize];
            let idx = &json["accessors"][prim["indices"].as_u64().unwrap() as usize];
            assert_eq!(pos["count"], m.vertices.len());
            assert_eq!(pos["componentType"], FLOAT);
            assert_eq!(pos["type"], "VEC3");
            assert_eq!(idx["count"], 3 * m.triangles.len());
            assert_eq!(idx["componentType"], UNSIGNED_INT);
            assert_eq!(idx["type"], "SCALAR");
            let pv = &views[pos["bufferView"].as_u64().unwrap() as usize];
            assert_eq!(pv["target"], ARRAY_BUFFER);
            assert_eq!(
                views[idx["bufferView"].as_u64().unwrap() as usize]["target"],
                ELEMENT_ARRAY_BUFFER
            );
            // min/max equal the f32 data read back from BIN.
            let off = pv["byteOffset"].as_u64().unwrap() as usize;
            let data: Vec<f32> = bin[off..off + 12 * m.vertices.len()]
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                .collect();
            for axis in 0..3 {
                let vals = data.iter().skip(axis).step_by(3).copied();
                let lo = vals.clone().fold(f32::INFINITY, f32::min);
                let hi = vals.fold(f32::NEG_INFINITY, f32::max);
                // Exact: read with the standard library's correctly
                // rounded parser (serde_json's default one may be 1 ulp off).
                let a = prim["attributes"]["POSITION"].as_u64().unwrap() as usize;
                let (min, max) = &bounds[a];
                assert_eq!(min[axis], f64::from(lo));
                assert_eq!(max[axis], f64::from(hi));
            }
            assert_eq!(data[3 * 2 + 1], 10.1f32);
        }
        // Deterministic.
        assert_eq!(glb(&[("wall.1", &a), ("wall.2", &b)]), bytes);
    }

    #[test]
    fn empty_meshes_and_no_meshes_stay_valid() {
        let bytes = glb(&[]);
        let (json, bin) = parse(&bytes);
        assert!(bin.is_empty());
        assert!(json.get("buffers").is_none() && json.get("meshes").is_none());
        assert!(json["nodes"][0].get("children").is_none());
        let empty = Mesh::default();
        let bytes = glb(&[("ghost", &empty)]);
        let (json, bin) = parse(&bytes);
        assert!(bin.is_empty());
        assert_eq!(json["nodes"][1]["name"], "ghost");
        assert!(json["nodes"][1].get("mesh").is_none());
    }
}

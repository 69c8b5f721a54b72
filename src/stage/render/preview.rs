//! `preview.glb`: the two offset layers of every model as a binary glTF 2.0 file, one node per
//! strip named by its tag text, so any glTF viewer (Blender, a browser) shows where each strip
//! goes on the model.
//!
//! Each strip's node has one mesh of two primitives (and `extras` naming its model, layer and
//! strip id, for viewers that show the assembly order): its faces as triangles (fans of each
//! face, from the layer's offset positions) in its layer card's colour, shaded per strip so
//! neighbours differ, and its folds as lines. Units are metres, as glTF asks (the mesh's
//! millimetres over 1000), axes as in the mesh file. The JSON is written with sorted keys and
//! the numbers as f32, so the same build gives the same bytes.

use serde_json::{Value, json};

use crate::manifest::Material;
use crate::mesh::Mesh;
use crate::stage::Layer;
use crate::stage::dual::DualGraph;
use crate::stage::offset::OffsetMeshes;
use crate::stage::strips::StripSets;

use super::parse_color;

/// One model's shell to show: its mesh, final strips with their tag texts, and offset layers.
#[derive(Clone, Copy, Debug)]
pub struct PreviewModel<'a> {
    /// The model's name (each node's `extras.model`).
    pub name: &'a str,
    /// The mesh the strips' faces and the offsets' vertices refer to.
    pub mesh: &'a Mesh,
    /// Its dual graph (the folds' edges).
    pub dual: &'a DualGraph,
    /// The final strips.
    pub strips: &'a StripSets,
    /// Tag text per layer and strip: the node names.
    pub labels: [&'a [String]; 2],
    /// The two layers' vertex positions.
    pub offsets: &'a OffsetMeshes,
}

/// Brightness of a strip's colour against its card's, cycled so that neighbouring strips of a
/// layer differ.
const SHADES: [f32; 3] = [1.0, 0.82, 0.66];

/// The material of the fold lines: after each layer's shades.
const FOLD_MATERIAL: usize = 2 * SHADES.len();

/// glTF's primitive modes and component types.
const LINES: u32 = 1;
const TRIANGLES: u32 = 4;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// The binary glTF of every model's two layers; `materials` are the layers' cards.
pub fn preview(models: &[PreviewModel<'_>], materials: &[Material; 2]) -> Vec<u8> {
    let mut file = File::default();
    for model in models {
        for layer in Layer::BOTH {
            let points = &model.offsets.layers[layer.index()];
            for (k, strip) in model.strips.layer(layer).iter().enumerate() {
                let mut triangles = Vec::new();
                for &f in &strip.faces {
                    let corners = model.mesh.face(f);
                    for i in 1..corners.len().saturating_sub(1) {
                        triangles.extend([corners[0], corners[i], corners[i + 1]]);
                    }
                }
                let folds: Vec<_> =
                    strip.folds.iter().flat_map(|&c| model.dual.connection(c).edge).collect();
                let shade = layer.index() * SHADES.len() + k % SHADES.len();
                let surface = file.primitive(points, &triangles, TRIANGLES, shade);
                let mut primitives = vec![surface];
                if !folds.is_empty() {
                    primitives.push(file.primitive(points, &folds, LINES, FOLD_MATERIAL));
                }
                file.meshes.push(json!({ "primitives": primitives }));
                let mesh = file.meshes.len() - 1;
                file.nodes.push(json!({
                    "name": model.labels[layer.index()][k],
                    "mesh": mesh,
                    "extras": {
                        "model": model.name,
                        "layer": layer.letter(),
                        "strip": layer.strip_id(k),
                    },
                }));
            }
        }
    }
    file.finish(materials)
}

/// The file as it is put together: the JSON's arrays and the binary buffer.
#[derive(Default)]
struct File {
    nodes: Vec<Value>,
    meshes: Vec<Value>,
    accessors: Vec<Value>,
    views: Vec<Value>,
    buffer: Vec<u8>,
}

impl File {
    /// A primitive of `mode` over the vertices `corners` (indices into `points`, mm), drawn
    /// with material `material`: its own positions (each vertex once) and indices.
    fn primitive(
        &mut self,
        points: &[glam::DVec3],
        corners: &[crate::mesh::VertexId],
        mode: u32,
        material: usize,
    ) -> Value {
        let mut local: Vec<u32> = Vec::with_capacity(corners.len());
        let mut order: Vec<crate::mesh::VertexId> = Vec::new();
        let mut seen = std::collections::BTreeMap::new();
        for &v in corners {
            let next = order.len() as u32;
            let index = *seen.entry(v).or_insert_with(|| {
                order.push(v);
                next
            });
            local.push(index);
        }
        let positions: Vec<[f32; 3]> =
            order.iter().map(|&v| (points[v.index()] / 1000.0).as_vec3().to_array()).collect();
        let (mut min, mut max) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for p in &positions {
            for i in 0..3 {
                min[i] = min[i].min(p[i]);
                max[i] = max[i].max(p[i]);
            }
        }
        let bytes: Vec<u8> = positions.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, ARRAY_BUFFER);
        self.accessors.push(json!({
            "bufferView": view, "componentType": FLOAT, "count": positions.len(),
            "type": "VEC3", "min": min, "max": max,
        }));
        let position = self.accessors.len() - 1;
        let bytes: Vec<u8> = local.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes, ELEMENT_ARRAY_BUFFER);
        self.accessors.push(json!({
            "bufferView": view, "componentType": UNSIGNED_INT, "count": local.len(),
            "type": "SCALAR",
        }));
        let indices = self.accessors.len() - 1;
        json!({
            "attributes": { "POSITION": position }, "indices": indices, "mode": mode,
            "material": material,
        })
    }

    /// A buffer view of `bytes`, appended to the buffer (4-byte aligned).
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        let offset = self.buffer.len();
        self.buffer.extend_from_slice(bytes);
        while !self.buffer.len().is_multiple_of(4) {
            self.buffer.push(0);
        }
        self.views.push(json!({
            "buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target,
        }));
        self.views.len() - 1
    }

    /// The GLB bytes: header, JSON chunk, binary chunk.
    fn finish(self, materials: &[Material; 2]) -> Vec<u8> {
        let mut palette: Vec<Value> = Vec::new();
        for (layer, card) in Layer::BOTH.into_iter().zip(materials) {
            let rgb = parse_color(&card.color);
            for (s, shade) in SHADES.iter().enumerate() {
                let channel = |c: u8| f32::from(c) / 255.0 * shade;
                palette.push(json!({
                    "name": format!("{} {}", layer.letter(), s + 1),
                    "pbrMetallicRoughness": {
                        "baseColorFactor": [channel(rgb[0]), channel(rgb[1]), channel(rgb[2]), 1.0],
                        "metallicFactor": 0.0, "roughnessFactor": 0.9,
                    },
                    "doubleSided": true,
                }));
            }
        }
        palette.push(json!({
            "name": "folds",
            "pbrMetallicRoughness": { "baseColorFactor": [0.1, 0.1, 0.1, 1.0], "metallicFactor": 0.0 },
        }));
        let nodes: Vec<usize> = (0..self.nodes.len()).collect();
        let mut root = json!({
            "asset": { "version": "2.0", "generator": "twofold" },
            "scene": 0,
            "scenes": [{ "nodes": nodes }],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "materials": palette,
            "accessors": self.accessors,
            "bufferViews": self.views,
        });
        if !self.buffer.is_empty() {
            root["buffers"] = json!([{ "byteLength": self.buffer.len() }]);
        }
        let mut text = serde_json::to_vec(&root).expect("JSON values serialise");
        while !text.len().is_multiple_of(4) {
            text.push(b' ');
        }
        let chunks =
            12 + 8 + text.len() + if self.buffer.is_empty() { 0 } else { 8 + self.buffer.len() };
        let mut out = Vec::with_capacity(chunks);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(chunks as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        if !self.buffer.is_empty() {
            out.extend_from_slice(&(self.buffer.len() as u32).to_le_bytes());
            out.extend_from_slice(b"BIN\0");
            out.extend_from_slice(&self.buffer);
        }
        out
    }
}

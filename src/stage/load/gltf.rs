//! glTF 2.0 reader (`.gltf` JSON or `.glb` binary) to a [`RawMesh`] of triangles in scene
//! coordinates.
//!
//! The `gltf` crate parses and validates the JSON; buffers are resolved here (the GLB blob,
//! `data:` URIs, or the [`Resources`] callback for external files) and accessors are read here
//! with checked arithmetic, because the crate's accessor reader asserts on inconsistent
//! strides and can overflow on hostile counts. The default scene (else scene 0, else every
//! mesh untransformed) is walked depth first, applying node transforms in f64.
//!
//! Triangle lists, strips and fans are read (strips and fans unrolled into triangles, the
//! degenerate triangles that stitch strips together skipped); primitives drawn as points or
//! lines are skipped with a warning when the file has triangles too. A required extension that
//! only concerns materials, textures or techniques is ignored (with a warning); mesh
//! compression (Draco, meshopt) is refused by name, and so is any other required extension.

use ::gltf::Gltf;
use ::gltf::accessor::{Accessor, DataType, Dimensions};
use ::gltf::buffer::Source;
use ::gltf::mesh::Mode;
use ::gltf::scene::{Node, Transform};
use base64::Engine as _;
use glam::DVec3;

use super::Resources;
use super::validate::{RawMesh, VertexNaming};
use crate::diagnostic::Diagnostic;

const NUMBERING: &str = "faces are numbered from 0 in file order: the scene's nodes depth \
                         first, then each mesh's primitives, then their triangles";

/// An affine transform as four f64 columns (glTF stores matrices column-major).
type Matrix = [[f64; 4]; 4];

const IDENTITY: Matrix =
    [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];

/// Parses glTF or GLB bytes, reading external buffers through `resources`.
pub(super) fn parse(bytes: &[u8], resources: Resources<'_>) -> Result<RawMesh, Diagnostic> {
    check_glb_header(bytes)?;
    let invalid =
        |error: ::gltf::Error| Diagnostic::error(format!("not a valid glTF file: {error}"));
    let unvalidated = Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    check_attribute_indices(unvalidated.document.as_json())?;
    let mut json = unvalidated.document.into_json();
    let mut warnings = Vec::new();
    check_extensions(&mut json, &mut warnings)?;
    let gltf = Gltf {
        document: ::gltf::Document::from_json(json).map_err(invalid)?,
        blob: unvalidated.blob,
    };
    let buffers = resolve_buffers(&gltf, resources)?;
    let mut reader = Reader {
        buffers,
        mesh: RawMesh {
            vertex_naming: VertexNaming::FromZero,
            face_numbering: NUMBERING,
            warnings,
            ..RawMesh::default()
        },
        skipped: Vec::new(),
    };
    let scene = gltf.default_scene().or_else(|| gltf.scenes().next());
    match scene {
        Some(scene) => {
            let mut visited = vec![false; gltf.nodes().len()];
            let mut stack: Vec<(Node<'_>, Matrix)> =
                scene.nodes().map(|node| (node, IDENTITY)).collect();
            // Depth first in file order: push children reversed so the first is read first.
            stack.reverse();
            while let Some((node, parent)) = stack.pop() {
                match visited.get_mut(node.index()) {
                    Some(seen) if !*seen => *seen = true,
                    _ => {
                        return Err(Diagnostic::error(format!(
                            "node {} is reached twice in the scene (a node may have only one \
                             parent)",
                            node.index()
                        )));
                    }
                }
                let world = multiply(&parent, &local_matrix(node.transform()));
                if let Some(mesh) = node.mesh() {
                    reader.mesh(&mesh, &world)?;
                }
                let children: Vec<Node<'_>> = node.children().collect();
                stack.extend(children.into_iter().rev().map(|child| (child, world)));
            }
        }
        None => {
            for mesh in gltf.meshes() {
                reader.mesh(&mesh, &IDENTITY)?;
            }
        }
    }
    if let Some(first) = reader.skipped.first() {
        let count = reader.skipped.len();
        if reader.mesh.faces.is_empty() {
            return Err(Diagnostic::error(format!(
                "the glTF file draws only points and lines ({count} primitives, the first is \
                 {first}), no triangles"
            ))
            .with_help("a paper model needs faces: export the mesh's faces"));
        }
        reader.mesh.warnings.push(Diagnostic::warning(format!(
            "ignored {count} primitives drawn as points or lines (the first is {first}); only \
             triangles become paper"
        )));
    }
    Ok(reader.mesh)
}

/// Required extensions twofold can ignore: they only change how the surface looks.
const LOOKS_ONLY: [&str; 5] =
    ["KHR_materials_", "KHR_techniques_", "KHR_texture_", "EXT_texture_", "EXT_materials_"];

/// Mesh compression extensions, by name and what to call them.
const COMPRESSION: [(&str, &str); 3] = [
    ("KHR_draco_mesh_compression", "Draco"),
    ("EXT_meshopt_compression", "meshopt"),
    ("KHR_meshopt_compression", "meshopt"),
];

/// Refuses compressed meshes and other required extensions that change the geometry, drops the
/// ones that only concern materials (the crate's validation would refuse them) with a warning.
fn check_extensions(
    root: &mut ::gltf::json::Root,
    warnings: &mut Vec<Diagnostic>,
) -> Result<(), Diagnostic> {
    let mut ignored = Vec::new();
    for name in &root.extensions_required {
        if let Some((_, what)) = COMPRESSION.iter().find(|(n, _)| n == name) {
            return Err(Diagnostic::error(format!(
                "the glTF file's meshes are compressed with {what} (`{name}`), which twofold \
                 cannot decode"
            ))
            .with_help("export the glTF without mesh compression"));
        }
        if LOOKS_ONLY.iter().any(|prefix| name.starts_with(prefix)) {
            ignored.push(name.clone());
        } else if !::gltf::json::extensions::ENABLED_EXTENSIONS.contains(&name.as_str()) {
            return Err(Diagnostic::error(format!(
                "the glTF file requires the extension `{name}`, which twofold does not read"
            ))
            .with_help("export the glTF without it"));
        }
    }
    if !ignored.is_empty() {
        root.extensions_required.retain(|name| !ignored.contains(name));
        warnings.push(Diagnostic::warning(format!(
            "ignored the required extension(s) {}: they only concern materials and textures",
            ignored.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        )));
    }
    Ok(())
}

/// The `gltf` crate subtracts the header size from the declared length unchecked, which
/// overflows on a hostile length below 12, so check it first.
fn check_glb_header(bytes: &[u8]) -> Result<(), Diagnostic> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let length = bytes.get(8..12).and_then(|b| <[u8; 4]>::try_from(b).ok()).map(u32::from_le_bytes);
    match length {
        Some(length) if length >= 12 => Ok(()),
        _ => Err(Diagnostic::error("not a valid GLB file: its header is broken")),
    }
}

/// `gltf-json`'s validation looks up each primitive's POSITION accessor by unchecked
/// indexing, so a dangling index would panic; check them before validating.
fn check_attribute_indices(root: &::gltf::json::Root) -> Result<(), Diagnostic> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if primitive.attributes.values().any(|index| index.value() >= root.accessors.len()) {
                return Err(Diagnostic::error(format!(
                    "not a valid glTF file: primitive {p} of mesh {m} refers to an accessor \
                     that does not exist"
                )));
            }
        }
    }
    Ok(())
}

/// The bytes of every buffer, by buffer index.
fn resolve_buffers(gltf: &Gltf, resources: Resources<'_>) -> Result<Vec<Vec<u8>>, Diagnostic> {
    let mut buffers = Vec::new();
    for buffer in gltf.buffers() {
        let index = buffer.index();
        let data = match buffer.source() {
            Source::Bin => gltf.blob.clone().ok_or_else(|| {
                Diagnostic::error(format!(
                    "buffer {index} refers to the GLB binary chunk, but the file has none"
                ))
            })?,
            Source::Uri(uri) => match uri.strip_prefix("data:") {
                Some(data) => decode_data_uri(data).ok_or_else(|| {
                    Diagnostic::error(format!(
                        "buffer {index} has a `data:` URI that is not valid base64 data"
                    ))
                })?,
                None => {
                    if has_scheme(uri) {
                        return Err(Diagnostic::error(format!(
                            "buffer {index} refers to `{uri}`; only files next to the glTF and \
                             `data:` URIs are supported"
                        )));
                    }
                    let path = percent_decode(uri);
                    resources(&path).map_err(|error| {
                        Diagnostic::error(format!(
                            "cannot read buffer {index} from `{path}`: {error}"
                        ))
                    })?
                }
            },
        };
        if data.len() < buffer.length() {
            return Err(Diagnostic::error(format!(
                "buffer {index} should hold {} bytes but has only {}",
                buffer.length(),
                data.len()
            )));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// `data:[<mediatype>];base64,<data>` (the part after `data:`).
fn decode_data_uri(data: &str) -> Option<Vec<u8>> {
    let (header, payload) = data.split_once(',')?;
    if !header.ends_with(";base64") {
        return None;
    }
    base64::engine::general_purpose::STANDARD.decode(payload).ok()
}

/// Whether a URI names a scheme (`http:`, `file:`, ...) rather than a relative path.
fn has_scheme(uri: &str) -> bool {
    match uri.find(':') {
        Some(colon) => !uri[..colon].contains('/') && colon > 1,
        None => false,
    }
}

/// URIs in glTF are percent-encoded (`my%20model.bin`); file names are not.
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
        match (b, hex.and_then(|h| u8::from_str_radix(h, 16).ok())) {
            (b'%', Some(decoded)) => {
                out.push(decoded);
                i += 3;
            }
            _ => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).unwrap_or_else(|_| uri.to_owned())
}

/// The node's local transform. TRS is composed as T · R · S with the rotation quaternion
/// turned into a matrix by multiplications only (no trigonometry, so bit-identical everywhere).
fn local_matrix(transform: Transform) -> Matrix {
    match transform {
        Transform::Matrix { matrix } => matrix.map(|column| column.map(f64::from)),
        Transform::Decomposed { translation, rotation, scale } => {
            let [x, y, z, w] = rotation.map(f64::from);
            let norm = x * x + y * y + z * z + w * w;
            // s = 2 / |q|² normalises a slightly non-unit quaternion for free.
            let s = if norm > 0.0 { 2.0 / norm } else { 0.0 };
            let rotation = [
                [1.0 - s * (y * y + z * z), s * (x * y + z * w), s * (x * z - y * w)],
                [s * (x * y - z * w), 1.0 - s * (x * x + z * z), s * (y * z + x * w)],
                [s * (x * z + y * w), s * (y * z - x * w), 1.0 - s * (x * x + y * y)],
            ];
            let [sx, sy, sz] = scale.map(f64::from);
            let [tx, ty, tz] = translation.map(f64::from);
            let [c0, c1, c2] = rotation;
            [
                [c0[0] * sx, c0[1] * sx, c0[2] * sx, 0.0],
                [c1[0] * sy, c1[1] * sy, c1[2] * sy, 0.0],
                [c2[0] * sz, c2[1] * sz, c2[2] * sz, 0.0],
                [tx, ty, tz, 1.0],
            ]
        }
    }
}

/// `a · b` for column-major matrices.
fn multiply(a: &Matrix, b: &Matrix) -> Matrix {
    let mut product = [[0.0; 4]; 4];
    for (column, b_column) in product.iter_mut().zip(b) {
        for (row, entry) in column.iter_mut().enumerate() {
            *entry = (0..4).map(|k| a[k][row] * b_column[k]).sum();
        }
    }
    product
}

/// The triangles of a strip or fan, as the glTF specification numbers them: strip triangle `i`
/// is `(i, i + 1 + i % 2, i + 2 - i % 2)`, fan triangle `i` is `(i + 1, i + 2, 0)`. The
/// degenerate triangles that stitch strips together (a repeated index) are left out.
fn unroll(mode: Mode, indices: &[usize]) -> Vec<[usize; 3]> {
    let n = indices.len();
    let mut triangles = Vec::with_capacity(n.saturating_sub(2));
    for i in 0..n.saturating_sub(2) {
        let t = match mode {
            Mode::TriangleFan => [indices[i + 1], indices[i + 2], indices[0]],
            _ if i % 2 == 0 => [indices[i], indices[i + 1], indices[i + 2]],
            _ => [indices[i], indices[i + 2], indices[i + 1]],
        };
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            triangles.push(t);
        }
    }
    triangles
}

fn apply(m: &Matrix, p: [f32; 3]) -> DVec3 {
    let [x, y, z] = p.map(f64::from);
    let coordinate = |row: usize| m[0][row] * x + m[1][row] * y + m[2][row] * z + m[3][row];
    DVec3::new(coordinate(0), coordinate(1), coordinate(2))
}

/// The determinant of the linear part: negative for a mirroring transform, which the glTF
/// specification says reverses the triangles' winding.
fn determinant(m: &Matrix) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2])
        - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2])
}

struct Reader {
    buffers: Vec<Vec<u8>>,
    mesh: RawMesh,
    /// Primitives drawn as points or lines, named, in file order.
    skipped: Vec<String>,
}

impl Reader {
    /// Appends every primitive of `mesh`, transformed by `world`.
    fn mesh(&mut self, mesh: &::gltf::Mesh<'_>, world: &Matrix) -> Result<(), Diagnostic> {
        // Names would need the `gltf` crate's `names` feature; indices are enough to find it.
        let mesh_name = format!("mesh {}", mesh.index());
        let mirrored = determinant(world) < 0.0;
        for primitive in mesh.primitives() {
            let what = format!("primitive {} of {mesh_name}", primitive.index());
            let mode = primitive.mode();
            if matches!(mode, Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) {
                self.skipped.push(format!("{what}, drawn as {mode:?}"));
                continue;
            }
            let Some(positions) = primitive.get(&::gltf::Semantic::Positions) else {
                return Err(Diagnostic::error(format!("{what} has no POSITION attribute")));
            };
            if positions.data_type() != DataType::F32 || positions.dimensions() != Dimensions::Vec3
            {
                return Err(Diagnostic::error(format!(
                    "{what} has positions of type {:?} {:?}; only float VEC3 is supported",
                    positions.data_type(),
                    positions.dimensions()
                ))
                .with_help("export without mesh quantization or compression"));
            }
            let points = self.read_accessor(&positions, &what)?;
            let first = self.mesh.positions.len();
            for record in points.chunks_exact(12) {
                let float = |o: usize| {
                    f32::from_le_bytes([record[o], record[o + 1], record[o + 2], record[o + 3]])
                };
                self.mesh.positions.push(apply(world, [float(0), float(4), float(8)]));
            }
            let count = self.mesh.positions.len() - first;
            let indices: Vec<usize> = match primitive.indices() {
                Some(accessor) => self.read_indices(&accessor, &what)?,
                None => (0..count).collect(),
            };
            let triangles = match mode {
                Mode::TriangleStrip | Mode::TriangleFan => unroll(mode, &indices),
                _ => {
                    if !indices.len().is_multiple_of(3) {
                        return Err(Diagnostic::error(format!(
                            "{what} has {} vertex indices, not a multiple of 3 (one triangle is \
                             3)",
                            indices.len()
                        )));
                    }
                    indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
                }
            };
            for (triangle, corners) in triangles.iter().enumerate() {
                let mut face = Vec::with_capacity(3);
                for &corner in corners {
                    if corner >= count {
                        return Err(Diagnostic::error(format!(
                            "triangle {triangle} of {what} refers to vertex {corner} but the \
                             primitive has only {count} vertices"
                        )));
                    }
                    face.push(first + corner);
                }
                if mirrored {
                    face.swap(1, 2);
                }
                self.mesh.faces.push(face);
                self.mesh.face_lines.push(None);
            }
        }
        Ok(())
    }

    fn read_indices(&self, accessor: &Accessor<'_>, what: &str) -> Result<Vec<usize>, Diagnostic> {
        let size = match (accessor.data_type(), accessor.dimensions()) {
            (DataType::U8, Dimensions::Scalar) => 1,
            (DataType::U16, Dimensions::Scalar) => 2,
            (DataType::U32, Dimensions::Scalar) => 4,
            (data_type, dimensions) => {
                return Err(Diagnostic::error(format!(
                    "{what} has indices of type {data_type:?} {dimensions:?}; glTF allows only \
                     unsigned scalar indices"
                )));
            }
        };
        let bytes = self.read_accessor(accessor, what)?;
        let index = |record: &[u8]| -> usize {
            let value = match *record {
                [a] => u32::from(a),
                [a, b] => u32::from(u16::from_le_bytes([a, b])),
                [a, b, c, d] => u32::from_le_bytes([a, b, c, d]),
                _ => u32::MAX,
            };
            usize::try_from(value).unwrap_or(usize::MAX)
        };
        Ok(bytes.chunks_exact(size).map(index).collect())
    }

    /// The accessor's elements packed tightly (stride removed), bounds-checked.
    fn read_accessor(&self, accessor: &Accessor<'_>, what: &str) -> Result<Vec<u8>, Diagnostic> {
        let error = |problem: &str| {
            Diagnostic::error(format!("accessor {} of {what} {problem}", accessor.index()))
        };
        if accessor.sparse().is_some() {
            return Err(error("is sparse, which is not supported")
                .with_help("export without sparse accessors (morph targets applied)"));
        }
        let Some(view) = accessor.view() else {
            return Err(error("has no buffer view"));
        };
        let element = accessor.size();
        let stride = view.stride().unwrap_or(element);
        if stride < element {
            return Err(error(&format!(
                "has elements of {element} bytes but a stride of only {stride}"
            )));
        }
        let count = accessor.count();
        let Some(buffer) = self.buffers.get(view.buffer().index()) else {
            return Err(error("refers to a missing buffer"));
        };
        let view_bytes = view
            .offset()
            .checked_add(view.length())
            .and_then(|end| buffer.get(view.offset()..end))
            .ok_or_else(|| error("has a buffer view beyond the end of its buffer"))?;
        let mut packed = Vec::with_capacity(count.min(view_bytes.len()).saturating_mul(element));
        for i in 0..count {
            let record = stride
                .checked_mul(i)
                .and_then(|start| start.checked_add(accessor.offset()))
                .and_then(|start| Some(start..start.checked_add(element)?))
                .and_then(|range| view_bytes.get(range))
                .ok_or_else(|| error("reaches beyond the end of its buffer view"))?;
            packed.extend_from_slice(record);
        }
        Ok(packed)
    }
}

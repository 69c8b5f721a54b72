//! The `load` stage: mesh file bytes (OBJ, STL, glTF/GLB, PLY, OFF) to a validated, welded
//! [`Mesh`].
//!
//! Each format has its own small reader (`obj`, `stl`, `gltf`, `ply`, `off`) that turns bytes
//! into a `validate::RawMesh`: positions in file units, faces as index lists and, where the
//! format has lines, the line of each face and vertex. `validate::validate` then does
//! everything that does not depend on the format (scaling, welding, face and manifold checks,
//! orientation), so every format gets the same guarantees and the same messages. Under
//! `repair = "auto"` (the default) the repair step (`repair.rs`, with `triangulate.rs`) mends
//! what a paper model can still be made of and counts it in [`Repairs`]; under `"strict"` the
//! same problems are errors.
//!
//! The stage does no IO: the bytes come in, and the only other input, a glTF's external
//! buffers, comes through the [`Resources`] callback, which the driver implements through its
//! recording file seam.

// The stage contract returns a whole `Diagnostic` (144 bytes) as its error. Errors end the
// build, so the size only costs on a cold path; boxing inside would still leave `load` itself.
#![allow(clippy::result_large_err, reason = "the contract's error type is `Diagnostic`")]

mod gltf;
mod obj;
mod off;
mod ply;
mod repair;
#[cfg(test)]
mod repair_tests;
mod stl;
mod triangulate;
mod validate;

pub use repair::Repairs;
pub use validate::{MAX_FACES, MAX_FILE_BYTES};

use crate::diagnostic::Diagnostic;
use crate::manifest::{MeshFormat, RepairOptions};
use crate::mesh::Mesh;

/// Bump when the loaded mesh or its warnings change for the same bytes and options.
pub const VERSION: u32 = 3;

/// What the load stage needs besides the bytes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LoadOptions {
    /// File format.
    pub format: MeshFormat,
    /// Mesh units to millimetres.
    pub scale: f64,
    /// `repair` and `min_part_faces`.
    pub repair: RepairOptions,
    /// `[paper] compensation`, mm: faces must stay flat in both layers' offset meshes.
    pub compensation: f64,
    /// Split every face of four or more corners into triangles (under `repair = "auto"`):
    /// the driver asks for it when the strips of the faces as they are leave edges unfolded.
    pub split_polygons: bool,
}

/// A loaded mesh and the non-fatal findings about it (faces re-oriented, ...).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Loaded {
    /// The validated mesh, in millimetres.
    pub mesh: Mesh,
    /// Warnings, without a file name (the driver adds it).
    pub warnings: Vec<Diagnostic>,
    /// What the repair step changed.
    pub repairs: Repairs,
    /// Per face of the mesh, the face of the file it came from (numbered from 0 in file
    /// order): a face split into triangles gives several, dropped faces none.
    pub source_faces: Vec<u32>,
    /// How many faces the file has (as the reader numbers them).
    pub file_faces: u32,
}

/// Reads a resource a mesh file refers to (a glTF's external `.bin` buffer), by the relative
/// URI written in the file. The driver implements it through its recording file seam.
pub type Resources<'a> = &'a dyn Fn(&str) -> std::io::Result<Vec<u8>>;

/// Parses and validates a mesh. Errors are diagnostics without a file name (the driver adds
/// it); they name the line (OBJ, ASCII STL), face or vertex.
pub fn load(
    bytes: &[u8],
    resources: Resources<'_>,
    options: &LoadOptions,
) -> Result<Loaded, Diagnostic> {
    let raw = match options.format {
        MeshFormat::Obj => obj::parse(bytes)?,
        MeshFormat::Stl => stl::parse(bytes)?,
        MeshFormat::Gltf => gltf::parse(bytes, resources)?,
        MeshFormat::Ply => ply::parse(bytes)?,
        MeshFormat::Off => off::parse(bytes)?,
    };
    let validated = validate::validate(
        raw,
        options.scale,
        options.compensation,
        &options.repair,
        options.split_polygons,
    )?;
    Ok(Loaded {
        mesh: validated.mesh,
        warnings: validated.warnings,
        repairs: validated.repairs,
        source_faces: validated.source_faces,
        file_faces: validated.file_faces,
    })
}

#[cfg(test)]
mod tests {
    use base64::Engine as _;
    use glam::DVec3;

    use super::validate::interior_edges_run_both_ways;
    use super::*;
    use crate::diagnostic::Severity;
    use crate::manifest::RepairMode;
    use crate::mesh::FaceId;

    fn no_resources(uri: &str) -> std::io::Result<Vec<u8>> {
        Err(std::io::Error::new(std::io::ErrorKind::NotFound, uri.to_owned()))
    }

    fn load_as(format: MeshFormat, bytes: &[u8]) -> Result<Loaded, Diagnostic> {
        load(bytes, &no_resources, &options(format, 1.0))
    }

    fn options(format: MeshFormat, scale: f64) -> LoadOptions {
        LoadOptions {
            format,
            scale,
            repair: RepairOptions { mode: RepairMode::Strict, min_part_faces: 1 },
            compensation: 0.0,
            split_polygons: false,
        }
    }

    /// Loads `input`, expects an error whose message contains `message`, at `line` if given.
    fn check_error(format: MeshFormat, input: &[u8], message: &str, line: Option<usize>) {
        let error = match load_as(format, input) {
            Ok(loaded) => panic!("expected an error containing {message:?}, got {loaded:?}"),
            Err(error) => error,
        };
        assert_eq!(error.severity, Severity::Error);
        assert!(error.message.contains(message), "{error}\nexpected {message:?}");
        assert_eq!(error.location.map(|l| l.line), line, "{error}");
    }

    fn signed_volume(mesh: &Mesh) -> f64 {
        let mut volume = 0.0;
        for f in mesh.face_ids() {
            let face = mesh.face(f);
            let p0 = mesh.position(face[0]);
            for pair in face[1..].windows(2) {
                volume += p0.dot(mesh.position(pair[0]).cross(mesh.position(pair[1]))) / 6.0;
            }
        }
        volume
    }

    fn assert_consistent(mesh: &Mesh) {
        assert!(interior_edges_run_both_ways(&mesh.face_lists()));
    }

    #[test]
    fn obj_quad_and_triangle_with_texture_normals_and_negative_indices() {
        let obj = b"# a quad and a triangle\n\
            o thing\nmtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\nv 2 0 0\n\
            vt 0 0\nvn 0 0 1\ns off\nusemtl paper\n\
            f 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -1//1 -3//1\nl 1 2\n";
        let loaded = load_as(MeshFormat::Obj, obj).unwrap();
        assert_eq!(loaded.mesh.vertex_count(), 5);
        assert_eq!(loaded.mesh.face_lists(), vec![vec![0, 1, 2, 3], vec![1, 4, 2]]);
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        assert_consistent(&loaded.mesh);
    }

    #[test]
    fn obj_points_and_lines_written_as_faces_are_read_past_with_a_warning() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\nf 3\nf 1 2 3\nf 9 2\n";
        let loaded = load_as(MeshFormat::Obj, obj).unwrap();
        assert_eq!(loaded.mesh.face_count(), 1);
        assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
        assert!(loaded.warnings[0].message.contains("ignored 3 `f` statements"));
        assert_eq!(loaded.warnings[0].location.map(|l| l.line), Some(4));
    }

    #[test]
    fn obj_line_continuation_and_scale() {
        let obj = b"v 0 0 0\nv 1 0 \\\n 0\nv 0 1 0\nf 1 \\\n2 3\n";
        let options = options(MeshFormat::Obj, 10.0);
        let loaded = load(obj, &no_resources, &options).unwrap();
        assert_eq!(loaded.mesh.face_count(), 1);
        assert_eq!(loaded.mesh.position(crate::mesh::VertexId(1)), DVec3::new(10.0, 0.0, 0.0));
    }

    #[test]
    fn a_mesh_scaled_to_nothing_names_the_scale() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let mut options = options(MeshFormat::Obj, 1e-300);
        options.repair.mode = RepairMode::Auto;
        let error = load(obj, &no_resources, &options).expect_err("no face survives");
        assert_eq!(error.message, "the mesh has no faces left after repair");
        let help = error.help.as_deref().unwrap_or_default();
        assert!(help.contains("less than 0.001 mm across") && help.contains("`scale`"), "{help}");
        // At a sensible scale, a mesh of only degenerate faces gets the other hint.
        let flat = b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
        options.scale = 10.0;
        let error = load(flat, &no_resources, &options).expect_err("the face is degenerate");
        assert!(error.help.as_deref().unwrap_or_default().contains("right file"), "{error}");
    }

    #[test]
    fn obj_byte_order_mark_is_not_part_of_the_first_vertex() {
        let loaded =
            load_as(MeshFormat::Obj, b"\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(loaded.mesh.vertex_count(), 3);
    }

    #[test]
    fn obj_errors_name_their_line() {
        let obj = MeshFormat::Obj;
        check_error(obj, b"v 0 0 0\nv 1 x 0\n", "malformed number `x`", Some(2));
        check_error(obj, b"v 0 0\n", "three coordinates", Some(1));
        check_error(
            obj,
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 12\n",
            "face refers to vertex 12 but only 3 vertices are defined",
            Some(5),
        );
        check_error(obj, b"v 0 0 0\nv 1 0 0\nf 1 2 -3\n", "vertex -3", Some(3));
        check_error(obj, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "index 0", Some(4));
        check_error(obj, b"v 0 0 0\nv 1 0 0\nf 1 2\n", "the mesh has no faces", None);
        check_error(obj, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2 3\n", "malformed index", Some(4));
        check_error(obj, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", "malformed face", Some(4));
    }

    #[test]
    fn nan_and_huge_coordinates_are_errors() {
        check_error(
            MeshFormat::Obj,
            b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            "vertex 2",
            Some(2),
        );
        let huge = b"v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n";
        check_error(MeshFormat::Obj, huge, "too large", Some(2));
        let options = options(MeshFormat::Obj, 1e7);
        let scaled = load(b"v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n", &no_resources, &options);
        assert!(scaled.unwrap_err().message.contains("too large"));
    }

    #[test]
    fn no_faces_is_an_error() {
        check_error(MeshFormat::Obj, b"v 0 0 0\nv 1 0 0\n", "the mesh has no faces", None);
    }

    #[test]
    fn non_manifold_edge_is_an_error() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
        check_error(MeshFormat::Obj, obj, "is shared by 3 faces (non-manifold)", Some(6));
        let error = load_as(MeshFormat::Obj, obj).unwrap_err();
        assert!(error.message.contains("face 2 (line 8)"), "{error}");
    }

    #[test]
    fn faces_sharing_two_edges_are_an_error() {
        // Two triangles on the same three vertices... would share three edges; a quad and a
        // triangle folded onto two of its edges share two.
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 3 2 1\n";
        check_error(MeshFormat::Obj, obj, "share more than one edge", Some(5));
    }

    /// A band of six quads (as triangle pairs) around a hexagon with a half twist.
    pub(super) fn mobius_obj() -> Vec<u8> {
        // cos and sin of 60° · i (centre line) and of 30° · i (twist), written out because
        // trigonometry is banned for bit-identical results.
        const H: f64 = 0.866_025_403_784_438_6;
        let centre = [(1.0, 0.0), (0.5, H), (-0.5, H), (-1.0, 0.0), (-0.5, -H), (0.5, -H)];
        let twist = [(1.0, 0.0), (H, 0.5), (0.5, H), (0.0, 1.0), (-0.5, H), (-H, 0.5)];
        let mut obj = String::new();
        for i in 0..6 {
            let (c, s) = centre[i];
            let (tc, ts) = twist[i];
            for side in [1.0, -1.0] {
                // radial · cos(twist) + up · sin(twist), scaled by the half-width.
                let r = 3.0 + side * tc;
                obj.push_str(&format!("v {} {} {}\n", r * c, r * s, side * ts));
            }
        }
        // Vertex 2i + 1 is the top of column i, 2i + 2 its bottom; after a half turn the
        // band comes back upside down, so column 6 is column 0 with top and bottom swapped.
        let top = |i: usize| if i < 6 { 2 * i + 1 } else { 2 };
        let bottom = |i: usize| if i < 6 { 2 * i + 2 } else { 1 };
        for i in 0..6 {
            obj.push_str(&format!("f {} {} {}\n", top(i), bottom(i), bottom(i + 1)));
            obj.push_str(&format!("f {} {} {}\n", top(i), bottom(i + 1), top(i + 1)));
        }
        obj.into_bytes()
    }

    #[test]
    fn mobius_strip_is_not_orientable() {
        let error = load_as(MeshFormat::Obj, &mobius_obj()).unwrap_err();
        assert!(error.message.contains("not orientable (like a Möbius strip)"), "{error}");
        assert!(error.location.is_some());
    }

    #[test]
    fn inconsistent_pair_is_reoriented_with_a_warning() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n";
        let loaded = load_as(MeshFormat::Obj, obj).unwrap();
        assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
        assert_eq!(loaded.warnings[0].severity, Severity::Warning);
        assert!(loaded.warnings[0].message.contains("re-oriented 1 faces"));
        assert_eq!(loaded.warnings[0].location.map(|l| l.line), Some(6));
        assert_consistent(&loaded.mesh);
        // The first face keeps the file's orientation.
        assert_eq!(loaded.mesh.face(FaceId(0)), loaded.mesh.face(FaceId(0)));
        assert_eq!(loaded.mesh.face_lists()[0], vec![0, 1, 2]);
    }

    #[test]
    fn duplicated_vertices_are_welded() {
        // The shared edge's vertices are written twice, once slightly off (within tolerance).
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\nv 0 1.0000000000001 0\n\
            v 5 5 5\nf 1 2 3\nf 4 5 6\n";
        let loaded = load_as(MeshFormat::Obj, obj).unwrap();
        assert_eq!(loaded.mesh.vertex_count(), 4);
        assert_eq!(loaded.mesh.face_lists(), vec![vec![0, 1, 2], vec![1, 3, 2]]);
        assert!(loaded.warnings.is_empty());
    }

    #[test]
    fn face_shape_errors() {
        let obj = MeshFormat::Obj;
        let non_planar = b"v 0 0 0\nv 1 0 0\nv 1 1 0.2\nv 0 1 0\nf 1 2 3 4\n";
        check_error(obj, non_planar, "face 0 is not planar (0.050 mm out of its plane)", Some(5));
        let non_convex = b"v 0 0 0\nv 2 0 0\nv 1 0.5 0\nv 1 2 0\nf 1 2 3 4\n";
        check_error(obj, non_convex, "face 0 is not convex", Some(5));
        let pentagram = b"v 0 10 0\nv 6 -8 0\nv -9.5 3 0\nv 9.5 3 0\nv -6 -8 0\nf 1 2 3 4 5\n";
        check_error(obj, pentagram, "face 0 is not convex", Some(6));
        let collapsed = b"v 0 0 0\nv 1 0 0\nv 0 0 0\nf 1 2 3\n";
        check_error(obj, collapsed, "face 0 is degenerate (its vertices coincide)", Some(4));
        let collinear = b"v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n";
        check_error(obj, collinear, "face 0 is degenerate", Some(5));
        let twice = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 -1 0\nf 1 2 3 1 4 5\n";
        check_error(obj, twice, "twice", Some(6));
    }

    /// The unit tetrahedron's faces, outward.
    const TETRAHEDRON: [[[f32; 3]; 3]; 4] = [
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ];

    #[test]
    fn ascii_stl_tetrahedron_written_inwards_is_turned_outwards() {
        let mut stl = String::from("solid\n");
        for facet in TETRAHEDRON {
            stl.push_str("  facet normal 0 0 0\n    outer loop\n");
            for v in facet.iter().rev() {
                stl.push_str(&format!("      vertex {} {} {}\n", v[0], v[1], v[2]));
            }
            stl.push_str("    endloop\n  endfacet\n");
        }
        stl.push_str("endsolid\n");
        let loaded = load_as(MeshFormat::Stl, stl.as_bytes()).unwrap();
        assert_eq!((loaded.mesh.vertex_count(), loaded.mesh.face_count()), (4, 4));
        assert!(signed_volume(&loaded.mesh) > 0.0);
        assert_consistent(&loaded.mesh);
        assert_eq!(loaded.warnings.len(), 1, "{:?}", loaded.warnings);
        assert!(loaded.warnings[0].message.contains("point outwards"));
    }

    #[test]
    fn ascii_stl_errors_name_facet_and_line() {
        let stl = b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n";
        check_error(MeshFormat::Stl, stl, "cannot read facet 0", Some(2));
    }

    fn binary_stl(facets: &[[[f32; 3]; 3]], header: &[u8]) -> Vec<u8> {
        let mut bytes = header.to_vec();
        bytes.resize(80, b' ');
        bytes.extend_from_slice(&(facets.len() as u32).to_le_bytes());
        for facet in facets {
            bytes.extend_from_slice(&[0; 12]);
            for v in facet {
                for c in v {
                    bytes.extend_from_slice(&c.to_le_bytes());
                }
            }
            bytes.extend_from_slice(&[0, 0]);
        }
        bytes
    }

    #[test]
    fn binary_stl_tetrahedron() {
        // A header starting with "solid" must not make it look ASCII.
        for header in [&b"binary"[..], b"solid but binary"] {
            let loaded = load_as(MeshFormat::Stl, &binary_stl(&TETRAHEDRON, header)).unwrap();
            assert_eq!((loaded.mesh.vertex_count(), loaded.mesh.face_count()), (4, 4));
            assert!(signed_volume(&loaded.mesh) > 0.0);
            assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        }
        let mut truncated = binary_stl(&TETRAHEDRON, b"binary");
        truncated.truncate(84 + 50 * 2 + 10);
        check_error(MeshFormat::Stl, &truncated, "ends inside facet 2", None);
        let mut flat = TETRAHEDRON;
        flat[3] = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let error = load_as(MeshFormat::Stl, &binary_stl(&flat, b"b")).unwrap_err();
        assert!(error.message.contains("face 3 is degenerate"), "{error}");
        assert!(error.help.unwrap().contains("numbered from 0"));
    }

    /// One triangle (0,0,0) (1,0,0) (0,1,0) with u16 indices, its node moved by (10, 0, 0).
    fn triangle_gltf(uri: &str, buffer: &[u8]) -> String {
        let uri = if uri.is_empty() {
            format!(
                "data:application/octet-stream;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(buffer)
            )
        } else {
            uri.to_owned()
        };
        format!(
            r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"children": [1], "translation": [10, 0, 0]}}, {{"mesh": 0}}],
            "meshes": [{{"name": "tri", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
            "buffers": [{{"byteLength": {}, "uri": "{uri}"}}],
            "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}},
                            {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}],
            "accessors": [
              {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                "min": [0, 0, 0], "max": [1, 1, 0]}},
              {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}}]}}"#,
            buffer.len()
        )
    }

    fn triangle_buffer() -> Vec<u8> {
        let mut bytes = Vec::new();
        for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
        for i in [0u16, 1, 2] {
            bytes.extend_from_slice(&i.to_le_bytes());
        }
        bytes
    }

    #[test]
    fn gltf_triangle_with_translation_from_data_uri() {
        let gltf = triangle_gltf("", &triangle_buffer());
        let options = options(MeshFormat::Gltf, 1000.0);
        let loaded = load(gltf.as_bytes(), &no_resources, &options).unwrap();
        assert_eq!(
            loaded.mesh.vertices(),
            &[
                DVec3::new(10_000.0, 0.0, 0.0),
                DVec3::new(11_000.0, 0.0, 0.0),
                DVec3::new(10_000.0, 1000.0, 0.0)
            ]
        );
        assert_eq!(loaded.mesh.face_lists(), vec![vec![0, 1, 2]]);
    }

    #[test]
    fn gltf_external_buffer_through_resources() {
        let gltf = triangle_gltf("tri%20angle.bin", &triangle_buffer());
        let resources = |uri: &str| {
            assert_eq!(uri, "tri angle.bin");
            Ok(triangle_buffer())
        };
        let options = options(MeshFormat::Gltf, 1.0);
        let loaded = load(gltf.as_bytes(), &resources, &options).unwrap();
        assert_eq!(loaded.mesh.face_count(), 1);
        let missing = load_as(MeshFormat::Gltf, gltf.as_bytes()).unwrap_err();
        assert!(missing.message.contains("cannot read buffer 0"), "{missing}");
    }

    /// A GLB container around `json` and the binary chunk `bin`.
    fn glb(mut json: Vec<u8>, mut bin: Vec<u8>) -> Vec<u8> {
        json.resize(json.len().div_ceil(4) * 4, b' ');
        bin.resize(bin.len().div_ceil(4) * 4, 0);
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut glb = b"glTF".to_vec();
        glb.extend_from_slice(&2u32.to_le_bytes());
        glb.extend_from_slice(&(total as u32).to_le_bytes());
        glb.extend_from_slice(&(json.len() as u32).to_le_bytes());
        glb.extend_from_slice(b"JSON");
        glb.extend_from_slice(&json);
        glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        glb.extend_from_slice(b"BIN\0");
        glb.extend_from_slice(&bin);
        glb
    }

    fn glb_triangle() -> Vec<u8> {
        let json = triangle_gltf("", &triangle_buffer()).replace(r#", "uri": "#, r#", "unused": "#);
        glb(json.into_bytes(), triangle_buffer())
    }

    #[test]
    fn gltf_glb_with_rotation() {
        // Quarter turn about z: (x, y) -> (-y, x).
        const H: f32 = std::f32::consts::FRAC_1_SQRT_2;
        let json = triangle_gltf("", &triangle_buffer())
            .replace(r#""translation": [10, 0, 0]"#, &format!(r#""rotation": [0, 0, {H}, {H}]"#))
            .replace(r#", "uri": "#, r#", "unused": "#);
        let glb = glb(json.into_bytes(), triangle_buffer());
        let loaded = load_as(MeshFormat::Gltf, &glb).unwrap();
        let p = loaded.mesh.vertices();
        assert!(p[1].distance(DVec3::new(0.0, 1.0, 0.0)) < 1e-6, "{p:?}");
        assert!(p[2].distance(DVec3::new(-1.0, 0.0, 0.0)) < 1e-6, "{p:?}");
    }

    #[test]
    fn gltf_mirroring_node_reverses_winding() {
        let json = triangle_gltf("", &triangle_buffer())
            .replace(r#""translation": [10, 0, 0]"#, r#""scale": [-1, 1, 1]"#);
        let loaded = load_as(MeshFormat::Gltf, json.as_bytes()).unwrap();
        let mesh = &loaded.mesh;
        let normal = mesh.face_area_normal_in(FaceId(0), mesh.vertices());
        // (0,0,0) (1,0,0) (0,1,0) faces +z; mirrored in x it would face -z without the fix.
        assert!(normal.z > 0.0, "{normal:?}");
    }

    #[test]
    fn gltf_errors() {
        let buffer = triangle_buffer();
        let too_many = triangle_gltf("", &buffer)
            .replace(r#""count": 3, "type": "SCALAR""#, r#""count": 3000, "type": "SCALAR""#);
        check_error(MeshFormat::Gltf, too_many.as_bytes(), "beyond the end", None);
        let lines =
            triangle_gltf("", &buffer).replace(r#""indices": 1"#, r#""indices": 1, "mode": 1"#);
        check_error(
            MeshFormat::Gltf,
            lines.as_bytes(),
            "primitive 0 of mesh 0, drawn as Lines",
            None,
        );
        let mut bad_index = buffer.clone();
        bad_index[36..38].copy_from_slice(&7u16.to_le_bytes());
        let bad_index = triangle_gltf("", &bad_index);
        check_error(MeshFormat::Gltf, bad_index.as_bytes(), "triangle 0 of primitive 0", None);
        // Regression: `gltf-json` validation indexes the POSITION accessor unchecked.
        let dangling = triangle_gltf("", &buffer).replace(r#""POSITION": 0"#, r#""POSITION": 9"#);
        check_error(MeshFormat::Gltf, dangling.as_bytes(), "accessor that does not exist", None);
    }

    /// Deterministic pseudo-random bytes.
    fn noise(len: usize, mut seed: u64) -> Vec<u8> {
        (0..len)
            .map(|_| {
                seed = seed
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (seed >> 56) as u8
            })
            .collect()
    }

    /// Valid files of every format, to mutate.
    fn valid_inputs() -> Vec<(MeshFormat, Vec<u8>)> {
        let mut ascii = String::from("solid t\n");
        for facet in TETRAHEDRON {
            ascii.push_str("facet normal 0 0 0\nouter loop\n");
            for v in facet {
                ascii.push_str(&format!("vertex {} {} {}\n", v[0], v[1], v[2]));
            }
            ascii.push_str("endloop\nendfacet\n");
        }
        ascii.push_str("endsolid t\n");
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1/1/1 2/1/1 3 4\nf -4//1 -1//1 -3//1\n";
        vec![
            (MeshFormat::Obj, obj.to_vec()),
            (MeshFormat::Stl, ascii.into_bytes()),
            (MeshFormat::Stl, binary_stl(&TETRAHEDRON, b"x")),
            (MeshFormat::Gltf, triangle_gltf("", &triangle_buffer()).into_bytes()),
            (MeshFormat::Gltf, glb_triangle()),
        ]
    }

    #[test]
    fn mutated_inputs_never_panic() {
        for (format, valid) in valid_inputs() {
            assert!(load_as(format, &valid).is_ok(), "{format:?}");
            for seed in 0..2000u64 {
                let mut bytes = valid.clone();
                let random = noise(8, seed);
                let at = usize::from(random[0]) * usize::from(random[1]) % bytes.len();
                match random[2] % 4 {
                    0 => bytes[at] = random[3],
                    1 => bytes.truncate(at),
                    2 => bytes.insert(at, random[3]),
                    _ => bytes[at..].iter_mut().take(4).for_each(|b| *b = 0xff),
                }
                let _ = load_as(format, &bytes);
            }
        }
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        let mut inputs: Vec<Vec<u8>> = vec![
            Vec::new(),
            b"\x00\xffgarbage".to_vec(),
            b"solid x\nfacet normal 1 2\n".to_vec(),
            b"glTF\x02\x00\x00\x00\x05\x00\x00\x00".to_vec(),
            b"glTF\x02\x00\x00\x00\xff\xff\xff\xff\x10\x00\x00\x00JSON{}".to_vec(),
            b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"children\": [0]}]}".to_vec(),
            b"f 1 2 3\nv 1 2 3 4 5 6 7 8 9\nf -1 -1 -1\n".to_vec(),
            "v ∞ 0 0\n".as_bytes().to_vec(),
        ];
        for seed in 0..20 {
            inputs.push(noise(50 + 37 * seed as usize, seed));
        }
        for input in &inputs {
            for format in [MeshFormat::Obj, MeshFormat::Stl, MeshFormat::Gltf] {
                assert!(load_as(format, input).is_err(), "{format:?} accepted {input:?}");
            }
        }
    }
}

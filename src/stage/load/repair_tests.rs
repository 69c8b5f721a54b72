//! Tests of the repair step (`repair = "auto"` against `"strict"`) and of the PLY and OFF
//! readers. The older readers' tests are in `mod.rs`.

use glam::DVec3;

use super::*;
use crate::diagnostic::Severity;
use crate::manifest::RepairMode;

fn no_resources(uri: &str) -> std::io::Result<Vec<u8>> {
    Err(std::io::Error::new(std::io::ErrorKind::NotFound, uri.to_owned()))
}

fn load_with(
    format: MeshFormat,
    bytes: &[u8],
    mode: RepairMode,
    min_part_faces: u32,
) -> Result<Loaded, Diagnostic> {
    let repair = RepairOptions { mode, min_part_faces };
    load(
        bytes,
        &no_resources,
        &LoadOptions { format, scale: 1.0, repair, compensation: 0.0, split_polygons: false },
    )
}

/// Loads with `repair = "auto"`, keeping every part.
fn auto(bytes: &[u8]) -> Loaded {
    load_with(MeshFormat::Obj, bytes, RepairMode::Auto, 1).unwrap_or_else(|e| panic!("{e}"))
}

fn strict(bytes: &[u8]) -> Diagnostic {
    match load_with(MeshFormat::Obj, bytes, RepairMode::Strict, 1) {
        Ok(loaded) => panic!("strict loading accepted it: {loaded:?}"),
        Err(e) => e,
    }
}

/// Every edge is used by at most two faces, in opposite directions.
fn assert_manifold(mesh: &Mesh) {
    assert!(validate::interior_edges_run_both_ways(&mesh.face_lists()), "{mesh:?}");
}

/// The one warning whose message contains `what`.
fn warning<'a>(loaded: &'a Loaded, what: &str) -> &'a Diagnostic {
    let found: Vec<&Diagnostic> =
        loaded.warnings.iter().filter(|w| w.message.contains(what)).collect();
    assert_eq!(found.len(), 1, "{what}: {:#?}", loaded.warnings);
    assert_eq!(found[0].severity, Severity::Warning);
    found[0]
}

#[test]
fn a_face_out_of_plane_is_split_and_strict_refuses_it() {
    let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0.2\nv 0 1 0\nf 1 2 3 4\n";
    let loaded = auto(obj);
    assert_eq!(loaded.mesh.face_count(), 2);
    assert_eq!(loaded.source_faces, vec![0, 0]);
    assert_eq!(
        loaded.repairs,
        Repairs { non_planar_faces_split: 1, triangles_from_splits: 2, ..Repairs::default() }
    );
    let w = warning(&loaded, "split 1 faces that were not planar into 2 triangles");
    assert!(w.message.ends_with(": face 0 (line 5)"), "{}", w.message);
    assert_eq!(w.location.map(|l| l.line), Some(5));
    assert_manifold(&loaded.mesh);
    let e = strict(obj);
    assert!(e.message.contains("face 0 is not planar (0.050 mm out of its plane)"), "{e}");
}

#[test]
fn polygons_are_split_for_strips_only_when_asked_and_only_under_auto() {
    // A flat square, a flat pentagon beside it and a triangle above: 1 + 1.25 + 0.5 mm².
    let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2.5 0.5 0\nv 2 1 0\nv 0 2 0\n\
        f 1 2 3 4\nf 2 5 6 7 3\nf 4 3 8\n";
    let options = |mode, split_polygons| LoadOptions {
        format: MeshFormat::Obj,
        scale: 1.0,
        repair: RepairOptions { mode, min_part_faces: 1 },
        compensation: 0.0,
        split_polygons,
    };
    let kept = load(obj, &no_resources, &options(RepairMode::Auto, false)).unwrap();
    assert_eq!(kept.mesh.face_count(), 3);
    assert_eq!(kept.repairs, Repairs::default());
    let split = load(obj, &no_resources, &options(RepairMode::Auto, true)).unwrap();
    assert_eq!(split.mesh.face_count(), 2 + 3 + 1);
    assert_eq!(split.source_faces, vec![0, 0, 1, 1, 1, 2]);
    assert_eq!(
        split.repairs,
        Repairs { polygons_split_for_strips: 2, triangles_from_splits: 5, ..Repairs::default() }
    );
    // The triangles wind as their polygon did: the mesh stays consistently oriented.
    assert_manifold(&split.mesh);
    for f in split.mesh.face_ids() {
        let corners = split.mesh.face(f).iter().map(|&v| split.mesh.position(v));
        assert!(crate::mesh::newell_normal(corners).z > 0.0, "face {f:?} turned over");
    }
    let area = |mesh: &Mesh| -> f64 {
        let z = |f| crate::mesh::newell_normal(mesh.face(f).iter().map(|&v| mesh.position(v))).z;
        mesh.face_ids().map(z).sum::<f64>() / 2.0
    };
    assert!((area(&split.mesh) - area(&kept.mesh)).abs() < 1e-12);
    assert!((area(&kept.mesh) - 2.75).abs() < 1e-12);
    let w = warning(&split, "split 2 faces of four or more corners into 5 triangles");
    assert_eq!(w.location.map(|l| l.line), Some(9));
    // Strict loading never splits.
    let strict = load(obj, &no_resources, &options(RepairMode::Strict, true)).unwrap();
    assert_eq!(strict.mesh.face_count(), 3);
}

#[test]
fn a_concave_face_is_split_keeping_every_corner() {
    // A dart, and a pentagon with a corner on a straight edge.
    let obj = b"v 0 0 0\nv 2 0 0\nv 1 0.5 0\nv 1 2 0\nf 1 2 3 4\n";
    let loaded = auto(obj);
    assert_eq!(loaded.mesh.face_count(), 2);
    assert_eq!(loaded.repairs.concave_faces_split, 1);
    assert_eq!(loaded.mesh.vertex_count(), 4);
    assert!(strict(obj).message.contains("face 0 is not convex"));
}

#[test]
fn a_face_with_a_bridge_to_a_hole_is_split_around_it() {
    // A 4 × 4 square around a 2 × 2 hole, the outline running in along the bridge from
    // (0, 0) to (1, 1), round the hole clockwise, and back.
    let obj = b"v 0 0 0\nv 4 0 0\nv 4 4 0\nv 0 4 0\nv 1 1 0\nv 1 3 0\nv 3 3 0\nv 3 1 0\n\
        f 1 2 3 4 1 5 6 7 8 5\n";
    let loaded = auto(obj);
    assert_eq!(loaded.repairs.bridged_faces_split, 1);
    assert_eq!(loaded.mesh.face_count(), 8);
    let area: f64 = loaded
        .mesh
        .face_ids()
        .map(|f| loaded.mesh.face_area_normal_in(f, loaded.mesh.vertices()).z / 2.0)
        .sum();
    assert_eq!(area, 12.0);
    assert_manifold(&loaded.mesh);
    assert!(strict(obj).message.contains("twice"));
}

#[test]
fn a_face_that_winds_round_itself_is_an_error_in_both_modes() {
    let pentagram = b"v 0 10 0\nv 6 -8 0\nv -9.5 3 0\nv 9.5 3 0\nv -6 -8 0\nf 1 2 3 4 5\n";
    let e = load_with(MeshFormat::Obj, pentagram, RepairMode::Auto, 1).unwrap_err();
    assert!(e.message.contains("face 0 overlaps itself"), "{e}");
    assert_eq!(e.location.map(|l| l.line), Some(6));
    assert!(strict(pentagram).message.contains("face 0 is not convex"));
    // A figure eight: its signed area is zero, but its corners are not on a line.
    let eight = b"v 0 0 0\nv 1 1 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 4\n";
    let e = load_with(MeshFormat::Obj, eight, RepairMode::Auto, 1).unwrap_err();
    assert!(e.message.contains("overlaps itself"), "{e}");
}

#[test]
fn degenerate_and_duplicate_faces_are_dropped() {
    // A tetrahedron, a collapsed face, a face on a line, and the first face again, reversed.
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 2 0 0\n\
        f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n\
        f 1 1 2\nf 1 2 5\nf 1 2 3\n";
    let loaded = auto(obj);
    assert_eq!(loaded.mesh.face_count(), 4);
    assert_eq!(loaded.mesh.vertex_count(), 4, "the vertex of the dropped faces goes");
    assert_eq!(loaded.source_faces, vec![0, 1, 2, 3]);
    let r = &loaded.repairs;
    assert_eq!(
        (r.collapsed_faces_dropped, r.zero_area_faces_dropped, r.duplicate_faces_dropped),
        (1, 1, 1)
    );
    assert!(
        warning(&loaded, "dropped 1 duplicate faces")
            .message
            .contains("face 6 (line 12) repeats face 0 (line 6)")
    );
    assert!(
        warning(&loaded, "fewer than three distinct corners").message.contains("face 4 (line 10)")
    );
    assert!(warning(&loaded, "zero area").message.contains("face 5 (line 11)"));
    assert!(strict(obj).message.contains("face 4 is degenerate"));
}

#[test]
fn an_edge_of_three_faces_keeps_the_flattest_pair_and_cuts_the_third_loose() {
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
    let loaded = auto(obj);
    assert_manifold(&loaded.mesh);
    let r = &loaded.repairs;
    assert_eq!((r.non_manifold_edges_cut, r.faces_cut_loose, r.vertices_added), (1, 1, 2));
    assert_eq!(r.bow_tie_vertices_split, 0);
    // The two flat faces stay joined (they share two vertices); the third has its own copies.
    let faces = loaded.mesh.face_lists();
    let shared = |a: &[u32], b: &[u32]| a.iter().filter(|v| b.contains(v)).count();
    assert_eq!(shared(&faces[0], &faces[1]), 2);
    assert_eq!(shared(&faces[0], &faces[2]), 0);
    assert_eq!(loaded.mesh.vertex_count(), 7);
    let w = warning(&loaded, "cut 1 edges shared by three or more faces");
    assert!(w.message.contains("kept: face 0 (line 6) and face 1 (line 7)"), "{}", w.message);
    assert!(strict(obj).message.contains("is shared by 3 faces (non-manifold)"));
}

#[test]
fn an_edge_of_four_faces_of_two_crossing_sheets_keeps_each_sheet_whole() {
    // Two strips of two triangles each, crossing along the edge x = 0..1 at y = z = 0: one in
    // the plane z = 0, one in y = 0. Written interleaved so file order alone would pair wrongly.
    let obj = b"v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\nv 0.5 0 -1\n\
        f 1 2 3\nf 1 2 5\nf 2 1 4\nf 2 1 6\n";
    let loaded = auto(obj);
    assert_manifold(&loaded.mesh);
    assert_eq!(loaded.repairs.faces_cut_loose, 2);
    let faces = loaded.mesh.face_lists();
    let shared = |a: &[u32], b: &[u32]| a.iter().filter(|v| b.contains(v)).count();
    // Face 0 (z = 0) is kept with face 2 (z = 0, the other way round); 1 and 3 share copies.
    assert_eq!(shared(&faces[0], &faces[2]), 2);
    assert_eq!(shared(&faces[1], &faces[3]), 0, "cut loose separately: {faces:?}");
}

#[test]
fn a_bow_tie_vertex_is_split_per_fan() {
    let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n";
    let loaded = auto(obj);
    assert_eq!(loaded.repairs.bow_tie_vertices_split, 1);
    assert_eq!(loaded.repairs.vertices_added, 1);
    assert_eq!(loaded.mesh.vertex_count(), 6);
    // The copy is where the vertex was.
    assert_eq!(loaded.mesh.vertices()[3], DVec3::ZERO);
    assert!(warning(&loaded, "split 1 bow-tie vertices").message.contains("(0.000, 0.000, 0.000)"));
    // Strict loading accepts a bow-tie as it always did.
    let kept = load_with(MeshFormat::Obj, obj, RepairMode::Strict, 1).unwrap();
    assert_eq!(kept.mesh.vertex_count(), 5);
}

#[test]
fn parts_smaller_than_min_part_faces_are_dropped() {
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 5 5 5\nv 6 5 5\nv 5 6 5\n\
        f 5 6 7\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    let loaded = load_with(MeshFormat::Obj, obj, RepairMode::Auto, 3).unwrap();
    assert_eq!(loaded.mesh.face_count(), 4);
    assert_eq!(loaded.source_faces, vec![1, 2, 3, 4]);
    assert_eq!(
        (loaded.repairs.small_parts_dropped, loaded.repairs.small_part_faces_dropped),
        (1, 1)
    );
    let w = warning(&loaded, "dropped 1 loose parts with fewer than `min_part_faces` = 3");
    assert!(w.message.contains("the part of face 0 (line 8) (1 faces)"), "{}", w.message);
    // Strict keeps it, and so does auto with 1.
    assert_eq!(
        load_with(MeshFormat::Obj, obj, RepairMode::Strict, 3).unwrap().mesh.face_count(),
        5
    );
    assert_eq!(auto(obj).mesh.face_count(), 5);
    let lone = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let e = load_with(MeshFormat::Obj, lone, RepairMode::Auto, 3).unwrap_err();
    assert!(e.message.contains("none is left"), "{e}");
}

#[test]
fn a_mobius_strip_is_not_repaired() {
    let e =
        load_with(MeshFormat::Obj, &super::tests::mobius_obj(), RepairMode::Auto, 1).unwrap_err();
    assert!(e.message.contains("not orientable"), "{e}");
    assert!(e.location.is_some());
}

const TETRAHEDRON_OFF: &str = "OFF\n# a tetrahedron\n4 4 6\n\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n\
    3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3 255 0 0\n";

#[test]
fn off_reads_with_comments_colours_and_counts_on_the_header_line() {
    let loaded =
        load_with(MeshFormat::Off, TETRAHEDRON_OFF.as_bytes(), RepairMode::Strict, 1).unwrap();
    assert_eq!((loaded.mesh.vertex_count(), loaded.mesh.face_count()), (4, 4));
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let same_line = "COFF 3 1 0\n0 0 0 1 1 1 1\n2 0 0 1 1 1 1\n0 2 0 1 1 1 1\n3 0 1 2\n";
    let loaded = load_with(MeshFormat::Off, same_line.as_bytes(), RepairMode::Strict, 1).unwrap();
    assert_eq!(loaded.mesh.vertices()[1], DVec3::new(2.0, 0.0, 0.0));
    let four = "4OFF\n3 1 0\n0 0 0 1\n4 0 0 2\n0 2 0 1\n3 0 1 2\n";
    let loaded = load_with(MeshFormat::Off, four.as_bytes(), RepairMode::Strict, 1).unwrap();
    assert_eq!(loaded.mesh.vertices()[1], DVec3::new(2.0, 0.0, 0.0));
}

fn off_error(text: &str, message: &str, line: Option<usize>) {
    let e = load_with(MeshFormat::Off, text.as_bytes(), RepairMode::Auto, 1).unwrap_err();
    assert!(e.message.contains(message), "{e}\nexpected {message:?}");
    assert_eq!(e.location.map(|l| l.line), line, "{e}");
}

#[test]
fn off_errors_name_their_line() {
    off_error("", "empty", None);
    off_error("PLY\n", "not an OFF file", Some(1));
    off_error("OFF BINARY\n", "binary OFF", Some(1));
    off_error("nOFF\n4\n", "any dimension", Some(1));
    off_error("OFF\n3 x 0\n", "number of faces", Some(2));
    off_error("OFF\n3 1 0\n0 0 0\n1 0 0\n", "ends after 2 of its 3 vertices", None);
    off_error(
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 y 0\n3 0 1 2\n",
        "malformed number `y` in vertex 2",
        Some(5),
    );
    off_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n", "no z coordinate", Some(5));
    off_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "refers to vertex 3", Some(6));
    off_error(
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
        "announces 3 corners but lists 2",
        Some(6),
    );
    off_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "a face needs at least 3", Some(6));
    off_error(
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n",
        "vertex 2 has a coordinate that is not a finite",
        Some(5),
    );
    off_error("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "no faces", None);
    off_error("OFF\n3 99999999999 0\n", "more than twofold reads", Some(2));
}

/// A PLY tetrahedron in `encoding` (`ascii`, `binary_little_endian`, `binary_big_endian`),
/// with a normal per vertex and a colour per face to be read past.
fn tetrahedron_ply(encoding: &str) -> Vec<u8> {
    let vertices = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let faces = [[0u32, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut out = format!(
        "ply\nformat {encoding} 1.0\ncomment by twofold's tests\nelement vertex 4\n\
         property float x\nproperty float y\nproperty float z\nproperty float nx\n\
         element face 4\nproperty list uchar int vertex_indices\nproperty uchar red\n\
         end_header\n"
    )
    .into_bytes();
    let big = encoding == "binary_big_endian";
    let f32_bytes = |x: f32| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    let u32_bytes = |x: u32| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    for v in vertices {
        if encoding == "ascii" {
            out.extend(format!("{} {} {} 0.5\n", v[0], v[1], v[2]).bytes());
        } else {
            for c in v.into_iter().chain([0.5]) {
                out.extend(f32_bytes(c));
            }
        }
    }
    for f in faces {
        if encoding == "ascii" {
            out.extend(format!("3 {} {} {} 7\n", f[0], f[1], f[2]).bytes());
        } else {
            out.push(3);
            for i in f {
                out.extend(u32_bytes(i));
            }
            out.push(7);
        }
    }
    out
}

fn ply(bytes: &[u8]) -> Result<Loaded, Diagnostic> {
    load_with(MeshFormat::Ply, bytes, RepairMode::Strict, 1)
}

#[test]
fn ply_reads_ascii_and_both_byte_orders_alike() {
    let ascii = ply(&tetrahedron_ply("ascii")).unwrap();
    assert_eq!((ascii.mesh.vertex_count(), ascii.mesh.face_count()), (4, 4));
    assert!(ascii.warnings.is_empty(), "{:?}", ascii.warnings);
    for encoding in ["binary_little_endian", "binary_big_endian"] {
        let binary = ply(&tetrahedron_ply(encoding)).unwrap();
        assert_eq!(binary.mesh, ascii.mesh, "{encoding}");
    }
}

#[test]
fn ply_errors_name_line_or_face_and_never_trust_the_counts() {
    let ascii = String::from_utf8(tetrahedron_ply("ascii")).unwrap();
    let check = |bytes: &[u8], message: &str, line: Option<usize>| {
        let e = ply(bytes).unwrap_err();
        assert!(e.message.contains(message), "{e}\nexpected {message:?}");
        assert_eq!(e.location.map(|l| l.line), line, "{e}");
    };
    check(
        ascii.replace("3 1 2 3 7", "3 1 2 9 7").as_bytes(),
        "face 3 refers to vertex 9",
        Some(20),
    );
    check(
        ascii.replace("0 0 1 0.5", "0 0 x 0.5").as_bytes(),
        "cannot read the PLY `vertex` element",
        Some(16),
    );
    check(ascii.replace("3 0 1 3 7", "2 0 1 7").as_bytes(), "face 1 has 2 corners", Some(18));
    check(ascii.replace("ply\n", "plx\n").as_bytes(), "cannot read the PLY header", Some(1));
    check(ascii.replace("property float y\n", "").as_bytes(), "no `y` property", None);
    check(b"", "cannot read the PLY header", None);
    let mut binary = tetrahedron_ply("binary_little_endian");
    binary.truncate(binary.len() - 5);
    check(&binary, "cannot read the PLY `face` element: Unexpected end of file", None);
    let body = binary.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    binary.truncate(body + 20);
    check(&binary, "announces 4 `vertex` records, more than the 20 bytes", None);
    let huge = String::from_utf8_lossy(&tetrahedron_ply("binary_little_endian"))
        .replace("element face 4", "element face 4000000000")
        .into_bytes();
    check(&huge, "announces 4000000000 `face` records", None);
    let empty_element =
        b"ply\nformat binary_little_endian 1.0\nelement junk 99999999999\nend_header\n";
    check(empty_element, "announces 99999999999 `junk` records", None);
    // Out of range in a binary file: named by its index, with the numbering explained.
    let mut bad = tetrahedron_ply("binary_big_endian");
    let last = bad.len() - 5;
    bad[last..last + 4].copy_from_slice(&9u32.to_be_bytes());
    let e = ply(&bad).unwrap_err();
    assert!(e.message.contains("face 3 refers to vertex 9"), "{e}");
    assert!(e.help.unwrap().contains("numbered from 0"));
}

/// A glTF of one mesh whose primitives (`(mode, indices)`) share four positions: the corners
/// of the unit square, counter-clockwise, and one more corner at (2, 0.5, 0).
fn square_gltf(primitives: &[(u32, &[u16])], extensions_required: &[&str]) -> Vec<u8> {
    use base64::Engine as _;
    let mut buffer = Vec::new();
    for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 2.0, 0.5, 0.0] {
        buffer.extend_from_slice(&c.to_le_bytes());
    }
    let mut views = vec![r#"{"buffer": 0, "byteOffset": 0, "byteLength": 60}"#.to_owned()];
    let mut accessors = vec![
        r#"{"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3", "min": [0, 0, 0], "max": [2, 1, 0]}"#
            .to_owned(),
    ];
    let mut prims = Vec::new();
    for (k, (mode, indices)) in primitives.iter().enumerate() {
        let offset = buffer.len();
        for i in indices.iter() {
            buffer.extend_from_slice(&i.to_le_bytes());
        }
        while buffer.len() % 4 != 0 {
            buffer.push(0);
        }
        views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {offset}, "byteLength": {}}}"#,
            indices.len() * 2
        ));
        accessors.push(format!(
            r#"{{"bufferView": {}, "componentType": 5123, "count": {}, "type": "SCALAR"}}"#,
            k + 1,
            indices.len()
        ));
        prims.push(format!(
            r#"{{"attributes": {{"POSITION": 0}}, "indices": {}, "mode": {mode}}}"#,
            k + 1
        ));
    }
    let required: Vec<String> = extensions_required.iter().map(|e| format!("\"{e}\"")).collect();
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": [{r}], "extensionsRequired": [{r}],
        "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
        "meshes": [{{"primitives": [{prims}]}}],
        "buffers": [{{"byteLength": {len}, "uri": "data:application/octet-stream;base64,{data}"}}],
        "bufferViews": [{views}], "accessors": [{accessors}]}}"#,
        r = required.join(", "),
        prims = prims.join(", "),
        len = buffer.len(),
        data = base64::engine::general_purpose::STANDARD.encode(&buffer),
        views = views.join(", "),
        accessors = accessors.join(", "),
    )
    .into_bytes()
}

fn gltf(bytes: &[u8]) -> Result<Loaded, Diagnostic> {
    load_with(MeshFormat::Gltf, bytes, RepairMode::Strict, 1)
}

#[test]
fn gltf_strips_and_fans_unroll_into_triangles() {
    let list = gltf(&square_gltf(&[(4, &[0, 1, 2, 0, 2, 3])], &[])).unwrap();
    // A strip 0 1 3 2 (the second triangle turned back), and a fan 0 1 2 3.
    let strip = gltf(&square_gltf(&[(5, &[0, 1, 3, 2])], &[])).unwrap();
    let fan = gltf(&square_gltf(&[(6, &[0, 1, 2, 3])], &[])).unwrap();
    for loaded in [&strip, &fan] {
        assert_eq!(loaded.mesh.face_count(), 2);
        assert!(validate::interior_edges_run_both_ways(&loaded.mesh.face_lists()));
        let normal =
            loaded.mesh.face_area_normal_in(crate::mesh::FaceId(1), loaded.mesh.vertices());
        assert!(normal.z > 0.0, "wound like the list: {:?}", loaded.mesh.face_lists());
    }
    assert_eq!(list.mesh.face_count(), 2);
    // Strips stitched by repeating an index: the degenerate triangles are not faces.
    let stitched = gltf(&square_gltf(&[(5, &[0, 1, 3, 3, 3, 2])], &[])).unwrap();
    assert_eq!(stitched.mesh.face_count(), 1);
}

#[test]
fn gltf_points_and_lines_are_skipped_beside_triangles() {
    let mixed = gltf(&square_gltf(&[(0, &[4]), (6, &[0, 1, 2, 3]), (1, &[0, 4])], &[])).unwrap();
    assert_eq!(mixed.mesh.face_count(), 2);
    assert_eq!(mixed.warnings.len(), 1, "{:?}", mixed.warnings);
    assert!(mixed.warnings[0].message.contains("ignored 2 primitives drawn as points or lines"));
    assert!(mixed.warnings[0].message.contains("primitive 0 of mesh 0, drawn as Points"));
    let e = gltf(&square_gltf(&[(3, &[0, 1, 2])], &[])).unwrap_err();
    assert!(e.message.contains("draws only points and lines"), "{e}");
}

#[test]
fn gltf_required_extensions_material_ones_ignored_compression_refused() {
    let looks = gltf(&square_gltf(
        &[(6, &[0, 1, 2, 3])],
        &["KHR_materials_volume", "KHR_texture_transform"],
    ))
    .unwrap();
    assert_eq!(looks.mesh.face_count(), 2);
    assert!(looks.warnings[0].message.contains("`KHR_materials_volume`, `KHR_texture_transform`"));
    let draco =
        gltf(&square_gltf(&[(4, &[0, 1, 2])], &["KHR_draco_mesh_compression"])).unwrap_err();
    assert!(
        draco.message.contains("compressed with Draco (`KHR_draco_mesh_compression`)"),
        "{draco}"
    );
    let meshopt = gltf(&square_gltf(&[(4, &[0, 1, 2])], &["EXT_meshopt_compression"])).unwrap_err();
    assert!(meshopt.message.contains("compressed with meshopt"), "{meshopt}");
    let other = gltf(&square_gltf(&[(4, &[0, 1, 2])], &["EXT_mesh_gpu_instancing"])).unwrap_err();
    assert!(other.message.contains("requires the extension `EXT_mesh_gpu_instancing`"), "{other}");
}

#[test]
fn utf16_obj_with_a_byte_order_mark_reads_like_utf8() {
    let text = "# é\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let utf8 = load_with(MeshFormat::Obj, text.as_bytes(), RepairMode::Strict, 1).unwrap();
    for big_endian in [false, true] {
        let mut bytes = if big_endian { vec![0xfe, 0xff] } else { vec![0xff, 0xfe] };
        for unit in text.encode_utf16() {
            bytes.extend(if big_endian { unit.to_be_bytes() } else { unit.to_le_bytes() });
        }
        let utf16 = load_with(MeshFormat::Obj, &bytes, RepairMode::Strict, 1).unwrap();
        assert_eq!(utf16.mesh, utf8.mesh, "big endian: {big_endian}");
    }
    // Errors keep their lines.
    let mut bad = vec![0xff, 0xfe];
    for unit in "v 0 0 0\nv 1 x 0\n".encode_utf16() {
        bad.extend(unit.to_le_bytes());
    }
    let e = load_with(MeshFormat::Obj, &bad, RepairMode::Strict, 1).unwrap_err();
    assert_eq!(e.location.map(|l| l.line), Some(2), "{e}");
}

//! Issue 12, real meshes in: a corpus of mesh files with the faults modellers export (written
//! here) and Blender 3.4's own exports (`tests/fixtures/blender/`), each built by the binary.
//! A repaired mesh builds, passes `verify` and `verify_layout.py`, reports exactly the repairs
//! made, and fails with the old error under `repair = "strict"`; the mesh in `layout.json` is
//! the repaired mesh. Broken files end with exit 1 and a message naming the file, under a
//! memory limit, never a panic.

use std::path::{Path, PathBuf};

use twofold::manifest::{MeshFormat, RepairMode, RepairOptions};
use twofold::output::{Layout, RepairReport};
use twofold::stage::load::{self, LoadOptions};

use crate::common::twofold;

/// One mesh file and what building it must give.
struct Case {
    name: &'static str,
    /// File name (its extension picks the format).
    file: &'static str,
    bytes: Vec<u8>,
    /// Mesh units to mm.
    scale: f64,
    /// The repairs `report.json` must show.
    repairs: RepairReport,
    /// Under `repair = "strict"`: `Some(message)` for the old error, `None` when it builds.
    strict: Option<&'static str>,
}

/// A mesh as vertices and faces (from 1, as OBJ writes them).
struct Polys {
    vertices: Vec<[f64; 3]>,
    faces: Vec<Vec<usize>>,
}

impl Polys {
    fn obj(&self) -> String {
        let mut text = String::from("# written by twofold's tests\no mesh\n");
        for [x, y, z] in &self.vertices {
            text.push_str(&format!("v {x} {y} {z}\n"));
        }
        for face in &self.faces {
            let corners: Vec<String> = face.iter().map(|v| v.to_string()).collect();
            text.push_str(&format!("f {}\n", corners.join(" ")));
        }
        text
    }

    fn off(&self) -> String {
        let mut text = format!("OFF\n{} {} 0\n", self.vertices.len(), self.faces.len());
        for [x, y, z] in &self.vertices {
            text.push_str(&format!("{x} {y} {z}\n"));
        }
        for face in &self.faces {
            let corners: Vec<String> = face.iter().map(|v| (v - 1).to_string()).collect();
            text.push_str(&format!("{} {}\n", face.len(), corners.join(" ")));
        }
        text
    }

    /// PLY in `encoding` (`ascii`, `binary_little_endian` or `binary_big_endian`).
    fn ply(&self, encoding: &str) -> Vec<u8> {
        let mut out = format!(
            "ply\nformat {encoding} 1.0\nelement vertex {}\nproperty double x\n\
             property double y\nproperty double z\nelement face {}\n\
             property list uchar uint vertex_indices\nend_header\n",
            self.vertices.len(),
            self.faces.len()
        )
        .into_bytes();
        let big = encoding == "binary_big_endian";
        for v in &self.vertices {
            match encoding {
                "ascii" => out.extend(format!("{} {} {}\n", v[0], v[1], v[2]).bytes()),
                _ => v
                    .iter()
                    .for_each(|c| out.extend(if big { c.to_be_bytes() } else { c.to_le_bytes() })),
            }
        }
        for face in &self.faces {
            let corners = face.iter().map(|&v| (v - 1) as u32);
            match encoding {
                "ascii" => {
                    let text: Vec<String> = corners.map(|c| c.to_string()).collect();
                    out.extend(format!("{} {}\n", face.len(), text.join(" ")).bytes());
                }
                _ => {
                    out.push(face.len() as u8);
                    corners.for_each(|c| {
                        out.extend(if big { c.to_be_bytes() } else { c.to_le_bytes() })
                    });
                }
            }
        }
        out
    }
}

/// A 3 × 3 grid of quads on the saddle z = 0.3 x y: every quad is twisted out of its plane.
fn saddle() -> Polys {
    let mut vertices = Vec::new();
    for j in 0..4 {
        for i in 0..4 {
            let (x, y) = (f64::from(i) - 1.5, f64::from(j) - 1.5);
            vertices.push([x, y, 0.3 * x * y]);
        }
    }
    let mut faces = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            let v = |di: usize, dj: usize| (j + dj) * 4 + i + di + 1;
            faces.push(vec![v(0, 0), v(1, 0), v(1, 1), v(0, 1)]);
        }
    }
    Polys { vertices, faces }
}

/// Walls between two rings (bottom `b`, top `t`, both counter-clockwise seen from above), as
/// outward triangles.
fn walls(b: &[usize], t: &[usize]) -> Vec<Vec<usize>> {
    let n = b.len();
    (0..n)
        .flat_map(|k| {
            let (b0, b1, t0, t1) = (b[k], b[(k + 1) % n], t[k], t[(k + 1) % n]);
            [vec![b0, b1, t1], vec![b0, t1, t0]]
        })
        .collect()
}

/// An L-shaped prism: its top and bottom are concave hexagons, its walls triangles.
fn l_prism() -> Polys {
    let outline = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)];
    let mut vertices: Vec<[f64; 3]> = outline.iter().map(|&(x, y)| [x, y, 0.0]).collect();
    vertices.extend(outline.iter().map(|&(x, y)| [x, y, 1.0]));
    let bottom: Vec<usize> = (1..=6).collect();
    let top: Vec<usize> = (7..=12).collect();
    let mut faces = vec![bottom.iter().rev().copied().collect(), top.clone()];
    faces.extend(walls(&bottom, &top));
    Polys { vertices, faces }
}

/// A square frame (4 × 4 around a 2 × 2 hole, 1 high) whose top and bottom are each one
/// polygon running round the hole along a bridge edge.
fn frame() -> Polys {
    let outer = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)];
    let inner = [(1.0, 1.0), (3.0, 1.0), (3.0, 3.0), (1.0, 3.0)];
    let mut vertices = Vec::new();
    for z in [0.0, 1.0] {
        vertices.extend(outer.iter().chain(&inner).map(|&(x, y)| [x, y, z]));
    }
    // Bottom ring 1-4 outer, 5-8 inner; top 9-12 outer, 13-16 inner.
    let top = vec![9, 10, 11, 12, 9, 13, 16, 15, 14, 13];
    let bottom: Vec<usize> = top.iter().rev().map(|v| v - 8).collect();
    let mut faces = vec![top, bottom];
    faces.extend(walls(&[1, 2, 3, 4], &[9, 10, 11, 12]));
    // The hole's walls face inwards: walk its rings clockwise.
    faces.extend(walls(&[5, 8, 7, 6], &[13, 16, 15, 14]));
    Polys { vertices, faces }
}

/// The 12 outward triangles of the box from `min` to `max`, its vertices numbered from
/// `first` (1 for the first box of a file).
fn cube(min: [f64; 3], max: [f64; 3], first: usize) -> Polys {
    let mut vertices = Vec::new();
    for k in 0..8 {
        let pick = |axis: usize| if k >> axis & 1 == 1 { max[axis] } else { min[axis] };
        vertices.push([pick(0), pick(1), pick(2)]);
    }
    // Corner k has x = bit 0, y = bit 1, z = bit 2; each side counter-clockwise from outside.
    let quads =
        [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let faces = quads
        .iter()
        .flat_map(|q| [vec![q[0], q[1], q[2]], vec![q[0], q[2], q[3]]])
        .map(|f| f.into_iter().map(|v| v + first).collect())
        .collect();
    Polys { vertices, faces }
}

fn joined(parts: &[Polys]) -> Polys {
    let mut all = Polys { vertices: Vec::new(), faces: Vec::new() };
    for part in parts {
        all.vertices.extend(&part.vertices);
        all.faces.extend(part.faces.iter().cloned());
    }
    all
}

/// Two boxes touching along one edge (x = y = 1): four faces share it.
fn boxes_on_an_edge() -> Polys {
    joined(&[cube([0.0; 3], [1.0; 3], 1), cube([1.0, 1.0, 0.0], [2.0, 2.0, 1.0], 9)])
}

/// Two square pyramids touching at their apexes (a bow-tie vertex).
fn hourglass() -> Polys {
    let mut vertices = vec![[0.0, 0.0, 0.0]];
    for z in [-1.0, 1.0] {
        vertices.extend([[-1.0, -1.0, z], [1.0, -1.0, z], [1.0, 1.0, z], [-1.0, 1.0, z]]);
    }
    // Base rings 2-5 (below) and 6-9 (above); sides from the shared apex 1.
    let mut faces = vec![vec![2, 5, 4, 3], vec![6, 7, 8, 9]];
    for k in 0..4 {
        let (a, b) = (2 + k, 2 + (k + 1) % 4);
        faces.push(vec![1, a, b]);
        faces.push(vec![1, b + 4, a + 4]);
    }
    Polys { vertices, faces }
}

/// An octahedron with the faults of a careless export: a face repeated, one repeated the other
/// way round, a face with a vertex twice, and a sliver of zero area along an edge.
fn octahedron_with_junk() -> Polys {
    let mut vertices = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let mut faces = vec![
        vec![1, 3, 5],
        vec![3, 2, 5],
        vec![2, 4, 5],
        vec![4, 1, 5],
        vec![3, 1, 6],
        vec![2, 3, 6],
        vec![4, 2, 6],
        vec![1, 4, 6],
    ];
    vertices.push([0.5, 0.5, 0.0]); // 7: on the edge 1-3
    faces.push(vec![1, 7, 3]); // zero area
    faces.push(vec![1, 3, 5]); // again
    faces.push(vec![2, 1, 1]); // collapsed
    faces.push(vec![6, 3, 2]); // face 5 reversed
    Polys { vertices, faces }
}

/// An octagonal prism as a glTF: its side one triangle strip, each cap a fan, plus the
/// prism's edges as a line primitive (ignored).
fn prism_gltf() -> Vec<u8> {
    use base64::Engine as _;
    const H: f32 = std::f32::consts::FRAC_1_SQRT_2;
    let ring =
        [(1.0, 0.0), (H, H), (0.0, 1.0), (-H, H), (-1.0, 0.0), (-H, -H), (0.0, -1.0), (H, -H)];
    let mut positions: Vec<[f32; 3]> = Vec::new();
    for z in [0.0, 1.0] {
        positions.extend(ring.iter().map(|&(x, y)| [x, y, z]));
    }
    positions.push([0.0, 0.0, 0.0]); // 16, bottom centre
    positions.push([0.0, 0.0, 1.0]); // 17, top centre
    let strip: Vec<u16> = (0..=8).flat_map(|k| [k % 8 + 8, k % 8]).collect();
    let top: Vec<u16> = [17].into_iter().chain((0..=8).map(|k| k % 8 + 8)).collect();
    let bottom: Vec<u16> = [16].into_iter().chain((0..=8).rev().map(|k| k % 8)).collect();
    let lines: Vec<u16> = (0..8).flat_map(|k| [k, k + 8]).collect();
    let mut buffer: Vec<u8> = positions.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
    let mut views =
        vec![format!(r#"{{"buffer": 0, "byteOffset": 0, "byteLength": {}}}"#, buffer.len())];
    let mut accessors = vec![format!(
        r#"{{"bufferView": 0, "componentType": 5126, "count": {}, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 1]}}"#,
        positions.len()
    )];
    let mut primitives = Vec::new();
    for (mode, indices) in [(5, &strip), (6, &top), (6, &bottom), (1, &lines)] {
        let offset = buffer.len();
        buffer.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
        buffer.resize(buffer.len().div_ceil(4) * 4, 0);
        views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {offset}, "byteLength": {}}}"#,
            indices.len() * 2
        ));
        accessors.push(format!(
            r#"{{"bufferView": {}, "componentType": 5123, "count": {}, "type": "SCALAR"}}"#,
            views.len() - 1,
            indices.len()
        ));
        primitives.push(format!(
            r#"{{"attributes": {{"POSITION": 0}}, "indices": {}, "mode": {mode}}}"#,
            accessors.len() - 1
        ));
    }
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"mesh": 0}}], "meshes": [{{"primitives": [{}]}}],
        "extensionsUsed": ["KHR_materials_emissive_strength"],
        "extensionsRequired": ["KHR_materials_emissive_strength"],
        "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}],
        "bufferViews": [{}], "accessors": [{}]}}"#,
        primitives.join(", "),
        buffer.len(),
        base64::engine::general_purpose::STANDARD.encode(&buffer),
        views.join(", "),
        accessors.join(", ")
    )
    .into_bytes()
}

/// A band of six quads (as triangle pairs) round a hexagon with a half twist.
fn mobius() -> Vec<u8> {
    // cos and sin of 60° · i (the centre line) and of 30° · i (the twist), written out.
    const H: f64 = 0.866_025_403_784_438_6;
    let centre = [(1.0, 0.0), (0.5, H), (-0.5, H), (-1.0, 0.0), (-0.5, -H), (0.5, -H)];
    let twist = [(1.0, 0.0), (H, 0.5), (0.5, H), (0.0, 1.0), (-0.5, H), (-H, 0.5)];
    let mut obj = String::new();
    for i in 0..6 {
        let ((c, s), (tc, ts)) = (centre[i], twist[i]);
        for side in [1.0, -1.0] {
            let r = 30.0 + 10.0 * side * tc;
            obj.push_str(&format!("v {} {} {}\n", r * c, r * s, 10.0 * side * ts));
        }
    }
    // Column 6 is column 0 upside down.
    let top = |i: usize| if i < 6 { 2 * i + 1 } else { 2 };
    let bottom = |i: usize| if i < 6 { 2 * i + 2 } else { 1 };
    for i in 0..6 {
        obj.push_str(&format!("f {} {} {}\n", top(i), bottom(i), bottom(i + 1)));
        obj.push_str(&format!("f {} {} {}\n", top(i), bottom(i + 1), top(i + 1)));
    }
    obj.into_bytes()
}

fn utf16(text: &str) -> Vec<u8> {
    let mut bytes = vec![0xff, 0xfe];
    bytes.extend(text.encode_utf16().flat_map(u16::to_le_bytes));
    bytes
}

fn corpus() -> Vec<Case> {
    let none = RepairReport::default;
    let saddle_repairs =
        RepairReport { non_planar_faces_split: 9, triangles_from_splits: 18, ..none() };
    let concave = RepairReport { concave_faces_split: 2, triangles_from_splits: 8, ..none() };
    vec![
        Case {
            name: "near-planar quads",
            file: "saddle.obj",
            bytes: saddle().obj().into_bytes(),
            scale: 20.0,
            repairs: saddle_repairs.clone(),
            strict: Some("face 0 is not planar"),
        },
        Case {
            name: "concave n-gons",
            file: "l.obj",
            bytes: l_prism().obj().into_bytes(),
            scale: 30.0,
            repairs: concave.clone(),
            strict: Some("face 0 is not convex"),
        },
        Case {
            name: "a polygon with a bridge to a hole",
            file: "frame.obj",
            bytes: frame().obj().into_bytes(),
            scale: 25.0,
            repairs: RepairReport { bridged_faces_split: 2, triangles_from_splits: 16, ..none() },
            strict: Some("face 0 passes through the vertex at (0.000, 0.000, 25.000) twice"),
        },
        Case {
            name: "an edge shared by four faces",
            file: "boxes.obj",
            bytes: boxes_on_an_edge().obj().into_bytes(),
            scale: 30.0,
            repairs: RepairReport { non_manifold_edges_cut: 1, vertices_added: 2, ..none() },
            strict: Some("is shared by 4 faces (non-manifold)"),
        },
        Case {
            name: "a bow-tie vertex",
            file: "hourglass.obj",
            bytes: hourglass().obj().into_bytes(),
            scale: 30.0,
            repairs: RepairReport { bow_tie_vertices_split: 1, vertices_added: 1, ..none() },
            strict: None,
        },
        Case {
            name: "duplicate and zero-area faces",
            file: "octahedron.obj",
            bytes: octahedron_with_junk().obj().into_bytes(),
            scale: 40.0,
            repairs: RepairReport {
                duplicate_faces_dropped: 2,
                zero_area_faces_dropped: 1,
                collapsed_faces_dropped: 1,
                ..none()
            },
            strict: Some("face 8 is degenerate"),
        },
        Case {
            name: "PLY, ASCII",
            file: "l.ply",
            bytes: l_prism().ply("ascii"),
            scale: 30.0,
            repairs: concave.clone(),
            strict: Some("face 0 is not convex"),
        },
        Case {
            name: "PLY, binary little endian",
            file: "l-le.ply",
            bytes: l_prism().ply("binary_little_endian"),
            scale: 30.0,
            repairs: concave.clone(),
            strict: Some("face 0 is not convex"),
        },
        Case {
            name: "PLY, binary big endian",
            file: "l-be.ply",
            bytes: l_prism().ply("binary_big_endian"),
            scale: 30.0,
            repairs: concave,
            strict: Some("face 0 is not convex"),
        },
        Case {
            name: "OFF",
            file: "frame.off",
            bytes: frame().off().into_bytes(),
            scale: 25.0,
            repairs: RepairReport { bridged_faces_split: 2, triangles_from_splits: 16, ..none() },
            strict: Some("passes through the vertex"),
        },
        Case {
            name: "glTF strips and fans",
            file: "prism.gltf",
            bytes: prism_gltf(),
            scale: 40.0,
            repairs: none(),
            strict: None,
        },
        Case {
            name: "UTF-16 OBJ",
            file: "saddle-utf16.obj",
            bytes: utf16(&saddle().obj()),
            scale: 20.0,
            repairs: saddle_repairs,
            strict: Some("face 0 is not planar"),
        },
    ]
}

/// The manifest of a one-model project for `file`.
fn manifest(file: &str, scale: f64, extra: &str) -> String {
    format!(
        "[project]\nname = \"corpus\"\n[paper]\nthickness = 0.3\nsheet = \"A3\"\n\
         [[model]]\nname = \"m\"\nmesh = \"{file}\"\nscale = {scale}\n{extra}\n"
    )
}

/// `verify_layout.py` on an output folder, when python3 and the checker are there (CI has
/// both). Returns its last line.
fn python_verify(out: &Path) -> Option<String> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/tools/verify_layout.py");
    if !script.is_file() {
        eprintln!("verify_layout.py not found; skipping the independent check");
        return None;
    }
    let run = std::process::Command::new("python3")
        .arg(&script)
        .arg(out)
        .args(["--spacing", "2"])
        .output()
        .ok()?;
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(run.status.success(), "verify_layout.py failed on {}:\n{stdout}", out.display());
    stdout.lines().last().map(str::to_owned)
}

/// What one build gave.
struct Built {
    report: serde_json::Value,
    layout: Layout,
    stderr: String,
}

/// Builds `file` (written into a fresh project) with the binary; panics unless it succeeds.
fn build(file: &str, bytes: &[u8], scale: f64, extra: &str) -> Built {
    build_with(file, bytes, &manifest(file, scale, extra))
}

/// [`build`] with a manifest of its own.
fn build_with(file: &str, bytes: &[u8], manifest: &str) -> Built {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(file), bytes).unwrap();
    std::fs::write(dir.path().join("twofold.toml"), manifest).unwrap();
    let run = twofold(dir.path(), &["build", "twofold.toml"]);
    assert_eq!(run.code, Some(0), "{file}: {}", run.stderr);
    let out = dir.path().join("out");
    let layout: Layout =
        serde_json::from_slice(&std::fs::read(out.join("layout.json")).unwrap()).unwrap();
    let report = serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let problems = twofold::verify::check_layout(&layout, 2.0);
    assert!(problems.is_empty(), "{file}: {problems:#?}");
    if let Some(summary) = python_verify(&out) {
        assert!(summary.starts_with("verify: OK"), "{file}: {summary}");
    }
    Built { report, layout, stderr: run.stderr }
}

/// The mesh the load stage makes of `bytes`, as `layout.json` writes a model's mesh.
fn loaded(file: &str, bytes: &[u8], scale: f64) -> (Vec<[f64; 3]>, Vec<Vec<u32>>) {
    let extension = Path::new(file).extension().unwrap().to_string_lossy().to_ascii_lowercase();
    let format = MeshFormat::of_extension(&extension).unwrap();
    let options = LoadOptions {
        format,
        scale,
        repair: RepairOptions { mode: RepairMode::Auto, min_part_faces: 3 },
        compensation: 0.3,
        split_polygons: false,
    };
    let no_resources = |uri: &str| -> std::io::Result<Vec<u8>> {
        Err(std::io::Error::new(std::io::ErrorKind::NotFound, uri.to_owned()))
    };
    let mesh = load::load(bytes, &no_resources, &options).unwrap().mesh;
    (mesh.vertices().iter().map(|p| p.to_array()).collect(), mesh.face_lists())
}

fn repairs_of(report: &serde_json::Value) -> RepairReport {
    serde_json::from_value(report["models"][0]["repairs"].clone()).unwrap()
}

#[test]
fn every_fault_of_the_corpus_is_repaired_reported_and_refused_when_strict() {
    for case in corpus() {
        let name = case.name;
        let built = build(case.file, &case.bytes, case.scale, "");
        assert_eq!(repairs_of(&built.report), case.repairs, "{name}");
        // Every connection left is folded in one layer or the other.
        let model = &built.report["models"][0];
        assert_eq!(model["unconnected"], 0, "{name}: {}", built.stderr);
        assert_eq!(model["coverage"], 1.0, "{name}");
        // The verifier's view of the mesh is the repaired mesh.
        let (vertices, faces) = loaded(case.file, &case.bytes, case.scale);
        let written = &built.layout.models[0];
        assert_eq!(written.faces, faces, "{name}");
        let positions: Vec<[f64; 3]> =
            written.vertices.iter().map(|p| [p[0].0, p[1].0, p[2].0]).collect();
        assert_eq!(positions.len(), vertices.len(), "{name}");
        for (p, q) in positions.iter().zip(&vertices) {
            let d = (0..3).map(|k| (p[k] - q[k]).abs()).fold(0.0, f64::max);
            assert!(d < 1e-6, "{name}: {p:?} written for {q:?}");
        }
        // One warning per kind of repair, each naming where.
        let kinds = [
            case.repairs.non_planar_faces_split,
            case.repairs.concave_faces_split,
            case.repairs.bridged_faces_split,
            case.repairs.duplicate_faces_dropped,
            case.repairs.zero_area_faces_dropped,
            case.repairs.collapsed_faces_dropped,
            case.repairs.non_manifold_edges_cut,
            case.repairs.bow_tie_vertices_split,
        ];
        let warnings = built.report["warnings"].as_array().unwrap();
        let repair_warnings = warnings
            .iter()
            .filter(|w| {
                let w = w.as_str().unwrap();
                ["split ", "dropped ", "cut "].iter().any(|k| w.contains(&format!("warning: {k}")))
            })
            .count();
        assert_eq!(
            repair_warnings,
            kinds.iter().filter(|&&k| k > 0).count(),
            "{name}: {warnings:#?}"
        );

        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(case.file), &case.bytes).unwrap();
        let text = manifest(case.file, case.scale, "repair = \"strict\"");
        std::fs::write(dir.path().join("twofold.toml"), text).unwrap();
        let run = twofold(dir.path(), &["build", "twofold.toml"]);
        match case.strict {
            Some(message) => {
                assert_eq!(run.code, Some(1), "{name}: strict loading accepted it");
                assert!(run.stderr.contains(message), "{name}: {}", run.stderr);
                assert!(run.stderr.contains(case.file), "{name}: {}", run.stderr);
                assert!(!dir.path().join("out").exists(), "{name}: a failed build wrote");
            }
            None => assert_eq!(run.code, Some(0), "{name}: {}", run.stderr),
        }
    }
}

#[test]
fn an_edge_of_four_faces_leaves_both_boxes_whole() {
    let bytes = boxes_on_an_edge().obj().into_bytes();
    let built = build("boxes.obj", &bytes, 30.0, "");
    let model = &built.layout.models[0];
    // 14 vertices welded, the two on the shared edge doubled; each box closed on its own.
    assert_eq!(model.vertices.len(), 16);
    assert_eq!(built.report["models"][0]["connections"], 36);
}

#[test]
fn small_parts_are_dropped_and_min_part_faces_keeps_them() {
    let mut polys = l_prism();
    let first = polys.vertices.len() + 1;
    polys.vertices.extend([[5.0, 5.0, 5.0], [6.0, 5.0, 5.0], [5.0, 6.0, 5.0]]);
    polys.faces.push(vec![first, first + 1, first + 2]);
    let bytes = polys.obj().into_bytes();
    let built = build("stray.obj", &bytes, 30.0, "");
    let repairs = repairs_of(&built.report);
    assert_eq!((repairs.small_parts_dropped, repairs.small_part_faces_dropped), (1, 1));
    assert!(built.stderr.contains("dropped 1 loose parts"), "{}", built.stderr);
    let kept = build("stray.obj", &bytes, 30.0, "min_part_faces = 1");
    assert_eq!(repairs_of(&kept.report).small_parts_dropped, 0);
    assert_eq!(
        kept.layout.models[0].faces.len(),
        built.layout.models[0].faces.len() + 1,
        "the stray triangle is a part of the model"
    );
}

/// The Blender 3.4 exports committed as fixtures (`tests/fixtures/blender/README.md`).
fn blender(name: &str) -> (PathBuf, Vec<u8>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/blender").join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (path, bytes)
}

#[test]
fn blender_exports_build_and_report_their_repairs() {
    let none = RepairReport::default;
    // Suzanne: quads twisted out of plane, her chin's fin (two quads folded onto each other,
    // which split into a duplicate and an edge of three faces), the eyes touching the head
    // at two points, and quads flat on the mesh but not after thickness compensation.
    let monkey = RepairReport {
        non_planar_faces_split: 434,
        offset_faces_split: 30,
        triangles_from_splits: 928,
        duplicate_faces_dropped: 1,
        non_manifold_edges_cut: 1,
        faces_cut_loose: 1,
        bow_tie_vertices_split: 2,
        vertices_added: 4,
        small_parts_dropped: 1,
        small_part_faces_dropped: 1,
        ..none()
    };
    let cases = [
        ("monkey.obj", 50.0, monkey),
        ("cylinder.glb", 40.0, none()),
        ("ico-sphere.ply", 50.0, none()),
        (
            "bevelled-cube.ply",
            40.0,
            // Its quads left edges unfolded: split into triangles, which fold every edge.
            RepairReport {
                non_planar_faces_split: 24,
                polygons_split_for_strips: 66,
                triangles_from_splits: 180,
                ..none()
            },
        ),
        ("cone.stl", 40.0, none()),
    ];
    for (file, scale, repairs) in cases {
        let (_, bytes) = blender(file);
        let built = build(file, &bytes, scale, "");
        assert_eq!(repairs_of(&built.report), repairs, "{file}: {}", built.stderr);
        // Triangle meshes fold every connection; a mesh whose quads leave some unfolded is
        // split into triangles, which fold them all.
        assert_eq!(built.report["models"][0]["coverage"], 1.0, "{file}: {}", built.stderr);
    }
}

/// A file that must be refused: exit 1, the message, the file named.
fn refused(file: &str, bytes: &[u8], message: &str) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(file), bytes).unwrap();
    std::fs::write(dir.path().join("twofold.toml"), manifest(file, 1.0, "")).unwrap();
    // Under a memory limit: a hostile count must not make any reader allocate it.
    let binary = env!("CARGO_BIN_EXE_twofold");
    let output = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v 2000000 && exec '{binary}' build twofold.toml"))
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{file}: {stderr}");
    assert!(stderr.contains(message), "{file}: expected {message:?} in\n{stderr}");
    assert!(stderr.contains(file), "{file}: {stderr}");
    assert!(!stderr.contains("panicked"), "{file}: {stderr}");
}

#[test]
fn broken_files_are_refused_with_a_message() {
    let (_, stl) = blender("cone.stl");
    refused("cut.stl", &stl[..stl.len() / 2], "ends inside facet");
    let mut huge_stl = stl[..84].to_vec();
    huge_stl[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    refused("huge.stl", &huge_stl, "announces 4294967295 facets");
    let ply = l_prism().ply("binary_little_endian");
    refused("cut.ply", &ply[..ply.len() - 7], "cannot read the PLY `face` element");
    let faces = format!("element face {}", l_prism().faces.len());
    let hostile = String::from_utf8_lossy(&ply).replace(&faces, "element face 4000000000");
    refused("count.ply", hostile.as_bytes(), "announces 4000000000 `face` records");
    let (_, glb) = blender("cylinder.glb");
    refused("cut.glb", &glb[..glb.len() / 2], "");
    refused("range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "refers to vertex 4");
    refused("range.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "refers to vertex 3");
    refused("huge.obj", b"v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n", "too large");
    refused("nan.off", b"OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "not a finite number");
    for empty in ["empty.obj", "empty.stl", "empty.ply", "empty.off", "empty.glb"] {
        refused(empty, b"", "");
    }
    refused("points.obj", b"v 0 0 0\nv 1 0 0\n", "the mesh has no faces");
    refused("mobius.obj", &mobius(), "not orientable (like a Möbius strip)");
    let star = b"v 0 10 0\nv 6 -8 0\nv -9.5 3 0\nv 9.5 3 0\nv -6 -8 0\nf 1 2 3 4 5\n";
    refused("star.obj", star, "face 0 overlaps itself");
    let draco = String::from_utf8(prism_gltf())
        .unwrap()
        .replace("KHR_materials_emissive_strength", "KHR_draco_mesh_compression");
    refused("draco.gltf", draco.as_bytes(), "compressed with Draco");
}

#[test]
fn seed_face_counts_the_files_faces_through_the_repairs() {
    let bytes = octahedron_with_junk().obj().into_bytes();
    // Face 3 of the file is face 3 of the mesh too; face 11 (the reversed repeat, dropped)
    // and face 8 (zero area) are gone; face 12 is past the file's faces.
    build("octahedron.obj", &bytes, 40.0, "seed_face = 3");
    for (seed, message) in
        [(8, "was dropped when its mesh was repaired"), (11, "was dropped"), (12, "does not exist")]
    {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("octahedron.obj"), &bytes).unwrap();
        let text = manifest("octahedron.obj", 40.0, &format!("seed_face = {seed}"));
        std::fs::write(dir.path().join("twofold.toml"), text).unwrap();
        let run = twofold(dir.path(), &["build", "twofold.toml"]);
        assert_eq!(run.code, Some(1), "seed {seed}: {}", run.stderr);
        assert!(run.stderr.contains(message), "seed {seed}: {}", run.stderr);
        assert!(run.stderr.contains("twofold.toml"), "{}", run.stderr);
    }
    // A split face stands for its first triangle.
    build("saddle.obj", saddle().obj().as_bytes(), 20.0, "seed_face = 8");
}

#[test]
fn a_closed_mesh_of_quads_is_split_into_triangles_where_its_strips_leave_edges_unfolded() {
    // A face folds to at most two neighbours in each layer of chains, so a closed mesh whose
    // every face has four neighbours cannot be folded whole; its triangles can.
    let n = 6;
    let obj = twofold::shapes::quad_sphere(n, 120.0).to_obj("");
    let quads = 6 * (n * n) as usize;

    let built = build("box.obj", obj.as_bytes(), 1.0, "");
    assert_eq!(built.report["models"][0]["coverage"], 1.0, "{}", built.stderr);
    let repairs = repairs_of(&built.report);
    assert!(repairs.polygons_split_for_strips > 0, "{repairs:?}");
    // Every quad split once: some for the offsets (at the corners), the rest for the strips.
    assert_eq!(repairs.polygons_split_for_strips + repairs.offset_faces_split, quads);
    assert_eq!(repairs.triangles_from_splits, 2 * quads);
    assert_eq!(built.layout.models[0].faces.len(), 2 * quads);
    let said = format!("split {} faces of four or more corners", repairs.polygons_split_for_strips);
    assert!(built.stderr.contains(&said), "{}", built.stderr);

    // Strict loading keeps the quads, and the edges left unfolded are reported to glue by hand.
    // (Without compensation: its corner quads do not stay planar in the offset layers.)
    let no_offset = manifest("box.obj", 1.0, "repair = \"strict\"")
        .replace("thickness = 0.3", "thickness = 0.3\ncompensation = 0.0");
    let strict = build_with("box.obj", obj.as_bytes(), &no_offset);
    let model = &strict.report["models"][0];
    assert!(model["coverage"].as_f64().unwrap() < 1.0, "{}", strict.stderr);
    assert_eq!(repairs_of(&strict.report), RepairReport::default());
    assert_eq!(strict.layout.models[0].faces.len(), quads);
    assert!(strict.stderr.contains("folded in neither layer"), "{}", strict.stderr);

    // An open grid of quads folds whole as it is: nothing is split.
    let grid = twofold::shapes::quad_grid(12, 8, 10.0).to_obj("");
    let flat = build("grid.obj", grid.as_bytes(), 1.0, "");
    assert_eq!(flat.report["models"][0]["coverage"], 1.0, "{}", flat.stderr);
    assert_eq!(repairs_of(&flat.report), RepairReport::default());
    assert_eq!(flat.layout.models[0].faces.len(), 12 * 8);
}

#[test]
fn a_mesh_file_beyond_the_size_limit_is_refused_before_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    // A sparse file: as large as the limit and a byte, written in no time.
    let file = std::fs::File::create(dir.path().join("scan.stl")).unwrap();
    file.set_len(load::MAX_FILE_BYTES + 1).unwrap();
    drop(file);
    std::fs::write(dir.path().join("twofold.toml"), manifest("scan.stl", 1.0, "")).unwrap();
    let run = twofold(dir.path(), &["build", "twofold.toml"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    let limit = load::MAX_FILE_BYTES >> 20;
    let said = format!("it is {} MB, more than twofold reads ({limit} MB)", limit + 1);
    assert!(run.stderr.contains(&said), "{}", run.stderr);
    assert!(run.stderr.contains("scan.stl"), "{}", run.stderr);
    assert!(run.stderr.contains("decimate the mesh"), "{}", run.stderr);
}

//! The command line as a user meets it: exit codes, messages that name the file and line,
//! outputs left alone by failed builds, and the schema (reproducible bytes: `incremental`).

use std::path::Path;

use crate::common::{copy_example, snapshot, twofold};

/// Builds `dir/twofold.toml` into `dir/out` and returns the run.
fn build_in(dir: &Path) -> crate::common::Run {
    twofold(dir, &["build", "twofold.toml", "--quiet"])
}

/// Replaces the first occurrence of `from` in a project file.
fn edit(dir: &Path, file: &str, from: &str, to: &str) {
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "{file} contains {from:?}");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn an_unknown_manifest_key_names_file_line_and_hint_and_leaves_outputs_alone() {
    let project = copy_example("hypar-110");
    assert_eq!(build_in(project.path()).code, Some(0));
    let before = snapshot(&project.path().join("out"));

    edit(project.path(), "twofold.toml", "thickness = 0.38", "thikness = 0.38");
    let line = std::fs::read_to_string(project.path().join("twofold.toml"))
        .unwrap()
        .lines()
        .position(|l| l.starts_with("thikness"))
        .unwrap()
        + 1;
    let run = build_in(project.path());
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains(&format!("twofold.toml:{line}:1")), "{}", run.stderr);
    assert!(run.stderr.contains("thikness") && run.stderr.contains("thickness"), "{}", run.stderr);
    assert_eq!(snapshot(&project.path().join("out")), before, "a failed build changed the outputs");
}

#[test]
fn a_malformed_obj_names_its_line_and_leaves_outputs_alone() {
    let project = copy_example("hypar-110");
    assert_eq!(build_in(project.path()).code, Some(0));
    let before = snapshot(&project.path().join("out"));

    let obj = std::fs::read_to_string(project.path().join("hypar.obj")).unwrap();
    let line = obj.lines().position(|l| l.starts_with("v ")).unwrap() + 1;
    let broken: Vec<String> = obj
        .lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == line { "v 1.0 oops 2.0".to_string() } else { l.to_string() })
        .collect();
    std::fs::write(project.path().join("hypar.obj"), broken.join("\n")).unwrap();
    let run = build_in(project.path());
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains(&format!("hypar.obj:{line}")), "{}", run.stderr);
    assert_eq!(snapshot(&project.path().join("out")), before, "a failed build changed the outputs");
}

#[test]
fn impossible_values_are_all_reported_with_their_lines() {
    let project = copy_example("hypar-110");
    edit(project.path(), "twofold.toml", "thickness = 0.38", "thickness = -0.38");
    edit(project.path(), "twofold.toml", "margin = 5.0", "margin = 500.0");
    let run = twofold(project.path(), &["check", "twofold.toml"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains("thickness"), "{}", run.stderr);
    assert!(run.stderr.contains("margin"), "{}", run.stderr);
    assert!(!project.path().join("out").exists(), "check writes nothing");
}

#[test]
fn a_non_manifold_mesh_names_the_edge_and_its_faces() {
    let project = copy_example("hypar-110");
    // A third triangle on the first face's first edge.
    let obj = std::fs::read_to_string(project.path().join("hypar.obj")).unwrap();
    let face = obj.lines().find(|l| l.starts_with("f ")).unwrap().to_string();
    let v: Vec<&str> = face.split_whitespace().skip(1).collect();
    let extra = format!(
        "v 0 0 500\nf {} {} {}\n",
        v[0],
        v[1],
        obj.lines().filter(|l| l.starts_with("v ")).count() + 1
    );
    std::fs::write(project.path().join("hypar.obj"), obj + &extra).unwrap();
    // Repaired by default (issue 12): the fin is cut off, then dropped as a stray triangle.
    let run = twofold(project.path(), &["build", "twofold.toml"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stderr.contains("cut 1 edges shared by three or more faces"), "{}", run.stderr);
    assert!(run.stderr.contains("dropped 1 loose parts"), "{}", run.stderr);
    let manifest = project.path().join("twofold.toml");
    let text = std::fs::read_to_string(&manifest).unwrap() + "repair = \"strict\"\n";
    std::fs::write(&manifest, text).unwrap();
    let run = build_in(project.path());
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains("hypar.obj"), "{}", run.stderr);
    assert!(run.stderr.contains("non-manifold"), "{}", run.stderr);
}

#[test]
fn usage_and_io_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(twofold(dir.path(), &["build", "missing.toml"]).code, Some(2));
    assert_eq!(twofold(dir.path(), &["build"]).code, Some(2), "no ./twofold.toml");
    assert_eq!(twofold(dir.path(), &["frobnicate"]).code, Some(2));
}

#[test]
fn a_missing_mesh_is_an_input_error_naming_it() {
    let project = copy_example("hypar-110");
    std::fs::remove_file(project.path().join("hypar.obj")).unwrap();
    let run = build_in(project.path());
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains("hypar.obj"), "{}", run.stderr);
}

#[test]
fn schema_prints_the_checked_in_schema() {
    let run = twofold(Path::new(env!("CARGO_MANIFEST_DIR")), &["schema"]);
    assert_eq!(run.code, Some(0));
    let stored = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas/twofold.schema.json"),
    )
    .unwrap();
    assert_eq!(run.stdout, stored);
}

#[test]
fn out_defaults_beside_the_manifest_and_check_writes_nothing() {
    let project = copy_example("hypar-110");
    let parent = project.path().parent().unwrap();
    let manifest = project.path().join("twofold.toml");
    let run = twofold(parent, &["check", manifest.to_str().unwrap()]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(!project.path().join("out").exists());
    let folder = project.path().to_str().unwrap();
    let run = twofold(parent, &["build", folder, "--quiet"]);
    assert_eq!(run.code, Some(0), "a folder stands for its twofold.toml: {}", run.stderr);
    assert!(project.path().join("out/layout.json").is_file());
    assert!(project.path().join("out/sheets/S1-A.svg").is_file());
}

#[test]
fn stale_sheets_of_a_larger_build_are_removed() {
    let project = copy_example("hypar-110");
    edit(project.path(), "twofold.toml", "sheet = \"A3\"", "sheet = \"A4\"");
    assert_eq!(build_in(project.path()).code, Some(0));
    let many = snapshot(&project.path().join("out/sheets")).len();
    edit(project.path(), "twofold.toml", "sheet = \"A4\"", "sheet = \"A1\"");
    assert_eq!(build_in(project.path()).code, Some(0));
    let few = snapshot(&project.path().join("out/sheets")).len();
    assert!(few < many, "A1 needs fewer sheets than A4 ({few} vs {many})");
    assert_eq!(few, 4, "one sheet per layer on A1, as svg and pdf");
}

#[test]
fn stl_and_gltf_meshes_build_end_to_end() {
    let shape = twofold::shapes::icosphere(2, 40.0);
    let dir = tempfile::tempdir().unwrap();
    // ASCII STL: one facet per triangle, vertices repeated (twofold welds them).
    let mut stl = String::from("solid sphere\n");
    for f in &shape.faces {
        stl.push_str("facet normal 0 0 0\nouter loop\n");
        for &v in f {
            let p = shape.vertices[v as usize];
            stl.push_str(&format!("vertex {} {} {}\n", p.x, p.y, p.z));
        }
        stl.push_str("endloop\nendfacet\n");
    }
    stl.push_str("endsolid sphere\n");
    std::fs::write(dir.path().join("sphere.stl"), stl).unwrap();

    // glTF with the buffer in a separate .bin file, positions in metres.
    let mut bin = Vec::new();
    for p in &shape.vertices {
        for c in [p.x, p.y, p.z] {
            bin.extend_from_slice(&((c / 1000.0) as f32).to_le_bytes());
        }
    }
    let positions = bin.len();
    for f in &shape.faces {
        for &v in f {
            bin.extend_from_slice(&(v as u16).to_le_bytes());
        }
    }
    std::fs::write(dir.path().join("sphere.bin"), &bin).unwrap();
    let (lo, hi) = shape.vertices.iter().fold(([f64::MAX; 3], [f64::MIN; 3]), |(lo, hi), p| {
        (
            [lo[0].min(p.x), lo[1].min(p.y), lo[2].min(p.z)],
            [hi[0].max(p.x), hi[1].max(p.y), hi[2].max(p.z)],
        )
    });
    let gltf = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
        "buffers":[{{"uri":"sphere.bin","byteLength":{len}}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{positions}}},
                       {{"buffer":0,"byteOffset":{positions},"byteLength":{index_bytes}}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":{nv},"type":"VEC3",
                       "min":[{l0},{l1},{l2}],"max":[{h0},{h1},{h2}]}},
                     {{"bufferView":1,"componentType":5123,"count":{ni},"type":"SCALAR"}}]}}"#,
        len = bin.len(),
        index_bytes = bin.len() - positions,
        nv = shape.vertices.len(),
        ni = shape.faces.len() * 3,
        l0 = lo[0] / 1000.0,
        l1 = lo[1] / 1000.0,
        l2 = lo[2] / 1000.0,
        h0 = hi[0] / 1000.0,
        h1 = hi[1] / 1000.0,
        h2 = hi[2] / 1000.0,
    );
    std::fs::write(dir.path().join("sphere.gltf"), gltf).unwrap();

    let manifest = r#"[project]
name = "formats"
[paper]
thickness = 0.3
sheet = "A4"
[[model]]
name = "from-stl"
mesh = "sphere.stl"
[[model]]
name = "from-gltf"
mesh = "sphere.gltf"
scale = 1000.0
"#;
    std::fs::write(dir.path().join("twofold.toml"), manifest).unwrap();
    let run = build_in(dir.path());
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let layout: twofold::output::Layout =
        serde_json::from_slice(&std::fs::read(dir.path().join("out/layout.json")).unwrap())
            .unwrap();
    assert_eq!(layout.models.len(), 2);
    for model in &layout.models {
        assert_eq!(model.faces.len(), 320, "{}", model.name);
        assert_eq!(model.vertices.len(), 162, "{} is welded", model.name);
    }
    assert!(twofold::verify::check_layout(&layout, 2.0).is_empty());
}

#[test]
fn a_seed_face_past_the_mesh_names_its_manifest_line() {
    let project = copy_example("icosphere");
    let path = project.path().join("twofold.toml");
    let text = std::fs::read_to_string(&path).unwrap() + "seed_face = 99999\n";
    let line = text.lines().count();
    std::fs::write(&path, text).unwrap();
    let run = build_in(project.path());
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains(&format!("twofold.toml:{line}")), "{}", run.stderr);
    assert!(run.stderr.contains("seed_face 99999"), "{}", run.stderr);
}

#[test]
fn compare_algorithms_prints_both_and_marks_the_one_used() {
    let project = copy_example("hypar-110");
    let path = project.path().join("twofold.toml");
    let text = std::fs::read_to_string(&path).unwrap() + "\n[strips]\nalgorithm = \"paper\"\n";
    std::fs::write(&path, text).unwrap();
    let run =
        twofold(project.path(), &["build", "twofold.toml", "--quiet", "--compare-algorithms"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let (strips, sheets) = run.stdout.split_once("\n\n").expect("two tables");
    let rows: Vec<&str> = strips.lines().filter(|l| l.starts_with("hypar")).collect();
    assert_eq!(rows.len(), 4, "{}", run.stdout);
    assert!(rows[0].contains("paper*"), "{}", run.stdout);
    assert!(rows[1].contains("regular ") && rows[1].contains("100 %"), "{}", run.stdout);
    for (row, algorithm) in rows[2..].iter().zip(["cover ", "straight "]) {
        assert!(
            row.contains(algorithm) && row.contains("100 %"),
            "{algorithm}makes chains only: {}",
            run.stdout
        );
    }
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(project.path().join("out/report.json")).unwrap())
            .unwrap();
    let chains = report["models"][0]["chains"].as_f64().unwrap();
    assert!(chains > 0.0 && chains < 1.0, "the paper's strips include trees: {chains}");
    // Issue 11: each algorithm's strips nested; the build's own algorithm on its own sheets
    // (one model: the same nest as the build's), with its area bounds, density and fill.
    let rows: Vec<&str> = sheets.lines().filter(|l| l.starts_with("hypar")).collect();
    assert_eq!(rows.len(), 4, "{}", run.stdout);
    let m = &report["build"]["material_use"];
    let layer = |l: &str| {
        let f = &m[l];
        format!("{} ({}, {})", f["sheets"], f["area_bound"], f["area_bound_60"])
    };
    let percent = |l: &str| (m[l]["printable_density"].as_f64().unwrap() * 100.0).round();
    let used = format!(
        "paper*     {:<11} {:<11} {:<12} {:>11.2}",
        layer("A"),
        layer("B"),
        format!("{} / {} %", percent("A"), percent("B")),
        m["total"]["fill_median"].as_f64().unwrap()
    );
    assert!(rows[0].ends_with(&used), "{:?} against {used:?}", rows[0]);
    for row in &rows[1..] {
        assert!(row.contains(" (1, 1) ") && row.contains(" %"), "{}", run.stdout);
    }
}

/// Copies the hypar-110 example's mesh to `to`.
fn copy_hypar_mesh(to: &Path) {
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("projects/hypar-110/hypar.obj");
    std::fs::copy(mesh, to).unwrap();
}

#[test]
fn init_writes_a_manifest_that_checks_and_builds() {
    let root = tempfile::tempdir().unwrap();
    let project = root.path().join("proj");
    std::fs::create_dir(&project).unwrap();
    copy_hypar_mesh(&project.join("hypar.obj"));

    let run = twofold(root.path(), &["init", "proj", "--mesh", "proj/hypar.obj"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stderr.contains("twofold build proj"), "{}", run.stderr);
    let text = std::fs::read_to_string(project.join("twofold.toml")).unwrap();
    assert_eq!(text.lines().next(), Some("#:schema ./twofold.schema.json"), "{text}");
    for key in twofold::manifest::raw::TOP_LEVEL_KEYS {
        assert!(text.contains(&format!("[{key}]")), "the starter lacks [{key}]:\n{text}");
    }
    assert!(text.contains("name = \"proj\""), "named after its folder:\n{text}");
    assert!(text.contains("name = \"hypar\""), "the model is named after the mesh:\n{text}");
    assert!(text.contains("mesh = \"hypar.obj\""), "relative to the folder:\n{text}");
    assert!(text.contains("thickness = 0.38") && text.contains("sheet = \"A3\""), "{text}");
    let schema = std::fs::read_to_string(project.join("twofold.schema.json")).unwrap();
    assert_eq!(schema, twofold::manifest::raw::schema_text());

    let run = twofold(root.path(), &["check", "proj"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let run = twofold(root.path(), &["build", "proj", "--quiet"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(project.join("out/layout.json").is_file());
}

#[test]
fn init_creates_the_folder_and_writes_an_outside_mesh_as_absolute() {
    let root = tempfile::tempdir().unwrap();
    copy_hypar_mesh(&root.path().join("hypar.obj"));
    let run = twofold(root.path(), &["init", "new/deeper", "--mesh", "hypar.obj"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let text = std::fs::read_to_string(root.path().join("new/deeper/twofold.toml")).unwrap();
    let absolute = root.path().canonicalize().unwrap().join("hypar.obj");
    assert!(text.contains(&format!("mesh = \"{}\"", absolute.display())), "{text}");
    assert!(text.contains("name = \"deeper\""), "{text}");
    let run = twofold(root.path(), &["check", "new/deeper"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
}

#[test]
fn init_never_overwrites_a_manifest_or_a_different_schema() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("twofold.toml"), "# mine\n").unwrap();
    let run = twofold(dir.path(), &["init"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains("twofold.toml"), "{}", run.stderr);
    assert_eq!(std::fs::read_to_string(dir.path().join("twofold.toml")).unwrap(), "# mine\n");
    assert!(!dir.path().join("twofold.schema.json").exists(), "nothing written");

    std::fs::remove_file(dir.path().join("twofold.toml")).unwrap();
    std::fs::write(dir.path().join("twofold.schema.json"), "{}\n").unwrap();
    let run = twofold(dir.path(), &["init"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains("twofold.schema.json"), "{}", run.stderr);
    assert_eq!(std::fs::read_to_string(dir.path().join("twofold.schema.json")).unwrap(), "{}\n");
    assert!(!dir.path().join("twofold.toml").exists(), "nothing written");

    // The same schema is kept, and the manifest written.
    let schema = twofold::manifest::raw::schema_text();
    std::fs::write(dir.path().join("twofold.schema.json"), &schema).unwrap();
    let run = twofold(dir.path(), &["init"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(dir.path().join("twofold.toml").is_file());
}

#[test]
fn init_with_a_missing_or_unreadable_mesh_names_it_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let run = twofold(dir.path(), &["init", "proj", "--mesh", "nope.obj"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains("nope.obj"), "{}", run.stderr);
    assert!(!dir.path().join("proj").exists(), "nothing created");

    std::fs::write(dir.path().join("model.3ds"), "3ds\n").unwrap();
    let run = twofold(dir.path(), &["init", "proj", "--mesh", "model.3ds"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains("model.3ds") && run.stderr.contains("format"), "{}", run.stderr);
    assert!(!dir.path().join("proj").exists(), "nothing created");
}

#[test]
fn init_without_a_mesh_is_rejected_by_check_only_for_the_missing_model_obj() {
    let dir = tempfile::tempdir().unwrap();
    let run = twofold(dir.path(), &["init"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let text = std::fs::read_to_string(dir.path().join("twofold.toml")).unwrap();
    assert!(text.contains("mesh = \"model.obj\""), "{text}");
    let folder = dir.path().canonicalize().unwrap();
    let name = folder.file_name().unwrap().to_str().unwrap();
    assert!(text.contains(&format!("name = \"{name}\"")), "named after the folder:\n{text}");

    let run = twofold(dir.path(), &["check"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    let errors: Vec<&str> = run.stderr.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(errors.len(), 1, "{}", run.stderr);
    assert!(errors[0].contains("model.obj"), "{}", run.stderr);
}

#[test]
fn a_build_whose_messages_go_to_a_file_shows_no_progress_line() {
    // The icosphere builds for longer than the second after which the progress line appears
    // on a terminal; here standard error is a pipe, so only the summary is written.
    let project = copy_example("icosphere");
    let run = twofold(project.path(), &["build", "twofold.toml"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stderr.contains("sheet(s)"), "the summary: {}", run.stderr);
    for sign in ["pieces placed", "nesting", "\u{1b}", "\r"] {
        assert!(!run.stderr.contains(sign), "{sign:?} in {:?}", run.stderr);
    }
}

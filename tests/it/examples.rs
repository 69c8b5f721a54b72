//! Every example project is an end-to-end test: built by the binary, its outputs read back and
//! checked (layout by `verify`, sheets as XML in millimetres, PDFs loaded, report figures).

use std::path::Path;

use twofold::manifest::NestPacker;
use twofold::output::Layout;

use crate::common::{example_manifests, twofold};

/// Builds one example into a temporary directory and checks everything it wrote.
fn check_example(manifest: &Path) {
    let name = manifest.parent().and_then(|p| p.file_name()).unwrap().to_string_lossy();
    let text = std::fs::read_to_string(manifest).unwrap();
    let project =
        twofold::manifest::load_manifest(manifest, &text).expect("example manifests are valid");
    let out = tempfile::tempdir().unwrap();
    let run = twofold(
        Path::new(env!("CARGO_MANIFEST_DIR")),
        &["build", manifest.to_str().unwrap(), "--out", out.path().to_str().unwrap(), "--quiet"],
    );
    assert_eq!(run.code, Some(0), "{name}: {}", run.stderr);

    let layout: Layout =
        serde_json::from_slice(&std::fs::read(out.path().join("layout.json")).unwrap()).unwrap();
    let problems = twofold::verify::check_layout(&layout, project.paper.spacing);
    assert!(problems.is_empty(), "{name}: {problems:#?}");
    assert_eq!(layout.models.len(), project.models.len());

    for sheet in &layout.sheets {
        let svg = std::fs::read_to_string(out.path().join(&sheet.svg)).unwrap();
        let doc = roxmltree::Document::parse(&svg)
            .unwrap_or_else(|e| panic!("{name} {}: {e}", sheet.svg));
        let root = doc.root_element();
        assert_eq!(root.attribute("width"), Some(format!("{}mm", sheet.width.0).as_str()));
        assert_eq!(root.attribute("height"), Some(format!("{}mm", sheet.height.0).as_str()));
        assert_eq!(
            root.attribute("viewBox"),
            Some(format!("0 0 {} {}", sheet.width.0, sheet.height.0).as_str())
        );
        let cut =
            doc.descendants().find(|n| n.attribute("id") == Some("cut")).expect("a cut layer");
        assert!(cut.descendants().filter(|n| n.has_tag_name("path")).count() >= sheet.pieces.len());

        let pdf = lopdf::Document::load_mem(&std::fs::read(out.path().join(&sheet.pdf)).unwrap())
            .unwrap_or_else(|e| panic!("{name} {}: {e}", sheet.pdf));
        assert_eq!(pdf.get_pages().len(), 1);
    }
    for file in ["assembly.svg", "assembly.pdf", "report.json"] {
        assert!(out.path().join(file).is_file(), "{name}: {file} missing");
    }
    roxmltree::Document::parse(&std::fs::read_to_string(out.path().join("assembly.svg")).unwrap())
        .unwrap();

    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join("report.json")).unwrap()).unwrap();
    for (m, model) in layout.models.iter().enumerate() {
        let figures = &report["models"][m];
        assert_eq!(figures["faces"], model.faces.len());
        let strips_a = model.layers.a.strips.len();
        assert_eq!(figures["strips"]["A"], strips_a);
        assert_eq!(figures["unconnected"], model.unconnected.len());
        let connections = figures["connections"].as_u64().unwrap() as f64;
        let coverage = (connections - model.unconnected.len() as f64) / connections;
        assert!((figures["coverage"].as_f64().unwrap() - coverage).abs() < 1e-6);
    }
    assert_eq!(report["build"]["sheets"], layout.sheets.len());
    let nesting = &report["build"]["nesting"];
    let sheets = nesting["sheets"].as_array().unwrap();
    assert_eq!(sheets.len(), layout.sheets.len());
    for (figures, sheet) in sheets.iter().zip(&layout.sheets) {
        assert_eq!(figures["id"], sheet.id);
        assert_eq!(figures["pieces"], sheet.pieces.len());
        let utilisation = figures["utilisation"].as_f64().unwrap();
        assert!(utilisation > 0.0 && utilisation <= figures["density"].as_f64().unwrap());
    }
    for layer in ["A", "B"] {
        let sheets = layout.sheets.iter().filter(|s| s.layer == layer).count();
        assert!(sheets as u64 <= nesting["shelf_sheets"][layer].as_u64().unwrap(), "{name}");
    }
    // Issue 11: the material figures agree with sheet_bound.py and with the layout.
    crate::material::check_sheet_bound(&name, out.path());
}

#[test]
fn every_example_project_builds_and_verifies() {
    let manifests = example_manifests();
    assert!(manifests.len() >= 6, "the examples are there: {manifests:?}");
    for manifest in manifests {
        check_example(&manifest);
    }
}

/// Issue 5: on every example the true-shape nester needs no more sheets per layer than the shelf
/// packer, and packs tighter: fewer sheets (so a higher utilisation), or the same sheets with a
/// higher density (face area over the pieces' bounding boxes). The shelves run on the same nets.
#[test]
fn true_shape_nesting_beats_the_shelves_on_every_example() {
    let quiet = |_: &str| {};
    for manifest in example_manifests() {
        let name = manifest.parent().and_then(|p| p.file_name()).unwrap().to_string_lossy();
        let text = std::fs::read_to_string(&manifest).unwrap();
        let project = twofold::manifest::load_manifest(&manifest, &text).unwrap();
        assert_eq!(project.nesting.packer, NestPacker::TrueShape, "{name}: the default");
        let files = twofold::pipeline::Files::new();
        let nested =
            twofold::pipeline::build(&project, &files, &twofold::cache::Cache::disabled(), &quiet)
                .unwrap();
        let mut shelf_project = project.clone();
        shelf_project.nesting.packer = NestPacker::Shelf;
        let shelves = twofold::pipeline::finish(
            &shelf_project,
            nested.models.clone(),
            Vec::new(),
            &twofold::cache::Cache::disabled(),
            &quiet,
        )
        .unwrap();
        let (t, s) = (&nested.report.build, &shelves.report.build);
        let per_layer =
            |b: &twofold::output::BuildReport| [b.sheets_per_layer.a, b.sheets_per_layer.b];
        for layer in 0..2 {
            assert!(per_layer(t)[layer] <= per_layer(s)[layer], "{name}: {t:?} vs {s:?}");
        }
        assert_eq!([t.nesting.shelf_sheets.a, t.nesting.shelf_sheets.b], per_layer(s), "{name}");
        if t.sheets < s.sheets {
            assert!(t.utilisation.0 > s.utilisation.0, "{name}");
        } else {
            // The same face area (up to rounding: the faces are moved differently).
            assert!((t.utilisation.0 - s.utilisation.0).abs() < 1e-9, "{name}");
            assert!(t.nesting.density.0 > s.nesting.density.0, "{name}: {t:?} vs {s:?}");
        }
    }
}

#[test]
fn table_1_hypars_have_the_papers_face_counts() {
    for (dir, faces) in [("hypar-110", 110), ("hypar-342", 342), ("hypar-930", 930)] {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("projects").join(dir).join("hypar.obj");
        let text = std::fs::read_to_string(path).unwrap();
        assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), faces, "{dir}");
    }
}

/// Builds a copy of an example with `extra` appended to its manifest; checks the layout, that
/// every connection is folded and every strip is a chain; returns the report.
fn build_in_chains(name: &str, extra: &str) -> serde_json::Value {
    let project = crate::common::copy_example(name);
    let path = project.path().join("twofold.toml");
    let text = std::fs::read_to_string(&path).unwrap() + extra;
    std::fs::write(&path, text).unwrap();
    let run = twofold(project.path(), &["build", "twofold.toml", "--quiet"]);
    assert_eq!(run.code, Some(0), "{name}: {}", run.stderr);
    let layout: Layout =
        serde_json::from_slice(&std::fs::read(project.path().join("out/layout.json")).unwrap())
            .unwrap();
    assert!(twofold::verify::check_layout(&layout, 2.0).is_empty(), "{name}");
    for model in &layout.models {
        assert!(model.unconnected.is_empty(), "{name}/{}: {:?}", model.name, model.unconnected);
        for layer in [&model.layers.a, &model.layers.b] {
            for strip in &layer.strips {
                let mut degree = std::collections::BTreeMap::<u32, u32>::new();
                for &[f, g] in &strip.folds {
                    *degree.entry(f).or_default() += 1;
                    *degree.entry(g).or_default() += 1;
                }
                assert!(
                    degree.values().all(|&d| d <= 2),
                    "{name}/{}: {} branches",
                    model.name,
                    strip.id
                );
            }
        }
    }
    serde_json::from_slice(&std::fs::read(project.path().join("out/report.json")).unwrap()).unwrap()
}

#[test]
fn every_example_builds_in_chains_with_the_cover_algorithm() {
    for manifest in example_manifests() {
        let name =
            manifest.parent().and_then(|p| p.file_name()).unwrap().to_string_lossy().into_owned();
        let report = build_in_chains(&name, "\n[strips]\nalgorithm = \"cover\"\n");
        assert_eq!(report["models"][0]["algorithm"], "cover", "{name}");
    }
}

#[test]
fn by_default_grids_get_regular_rows_and_every_example_nests_near_its_area_bound() {
    // (example, algorithms allowed per model, most strips per layer, most sheets in all): the
    // Table 1 hypars on A3 in at most n rows per layer and one sheet each; issue 11: the sine
    // wave on its 812 x 508 bed and the icosphere on A3 in at most 4 sheets (8 + 2 and 4 + 4
    // before), every layer within one sheet of its area bound at 60 % density; the icosphere's
    // curled `cover` strips chosen for nesting into each other, 25 + 26 of them where `straight`
    // gave 36 + 36 on the same sheets.
    let curved: &[&str] = &["regular", "cover", "straight"];
    let expected: [(&str, &[&[&str]], usize, usize); 6] = [
        ("hypar-110", &[&["regular"]], 10, 2),
        ("hypar-342", &[&["regular"]], 18, 2),
        ("hypar-930", &[&["regular"]], 30, 2),
        ("sine-wave", &[curved], 64, 4),
        ("icosphere", &[curved], 26, 4),
        ("two-models", &[&["regular"], curved], usize::MAX, 4),
    ];
    for (name, algorithms, most, sheets) in expected {
        let report = build_in_chains(name, "");
        for (m, allowed) in algorithms.iter().enumerate() {
            let model = &report["models"][m];
            let algorithm = model["algorithm"].as_str().unwrap();
            assert!(allowed.contains(&algorithm), "{name}: {algorithm}");
            for layer in ["A", "B"] {
                let strips = model["strips"][layer].as_u64().unwrap() as usize;
                assert!(strips <= most, "{name} layer {layer}: {strips} strips");
            }
            let tried = model["algorithms_tried"].as_array().unwrap();
            assert!(tried.iter().any(|t| t["algorithm"] == *algorithm), "{name}: {tried:?}");
            assert_eq!(model["unconnected_optimum"], 0, "{name}");
            assert_eq!(model["unconnected_optimum_proven"], true, "{name}");
        }
        let material = &report["build"]["material_use"];
        assert!(material["total"]["sheets"].as_u64().unwrap() as usize <= sheets, "{name}");
        for layer in ["A", "B"] {
            let used = material[layer]["sheets"].as_u64().unwrap();
            let bound = material[layer]["area_bound_60"].as_u64().unwrap();
            assert!(used <= bound + 1, "{name} layer {layer}: {used} sheets, bound60 {bound}");
        }
    }
}

#[test]
fn the_readme_manifest_is_valid() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let start = readme.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let text = &readme[start..start + readme[start..].find("```").unwrap()];
    let project = twofold::manifest::load_manifest(Path::new("twofold.toml"), text)
        .unwrap_or_else(|e| panic!("{e:#?}"));
    assert_eq!(project.models.len(), 1);
}

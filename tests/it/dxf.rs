//! DXF sheets (`[output] formats = [..., "dxf"]`, issue 5): built by the binary from a copied
//! example, read back with the `dxf` crate and compared with the SVG of the same sheet; and no
//! DXF, with every other output unchanged, when `[output]` does not ask for it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use twofold::output::Layout;

use crate::common::{copy_example, snapshot, twofold};

/// The operation layers of a sheet's SVG (its Inkscape layers), in document order: the DXF
/// must have the same ones, whatever the render stage calls its operations.
fn svg_layers(svg: &str) -> Vec<String> {
    let document = roxmltree::Document::parse(svg).unwrap();
    let inkscape = "http://www.inkscape.org/namespaces/inkscape";
    document
        .descendants()
        .filter(|n| n.attribute((inkscape, "groupmode")) == Some("layer"))
        .map(|n| n.attribute("id").expect("a layer has an id").to_owned())
        .collect()
}

/// Builds the copied project in `dir` into `dir/out`, with `output` appended to its manifest.
fn build(dir: &Path, output: &str) -> Layout {
    let manifest = dir.join("twofold.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let base = text.split("\n[output]").next().unwrap().to_owned();
    std::fs::write(&manifest, format!("{base}{output}")).unwrap();
    let run = twofold(dir, &["build", "twofold.toml", "--quiet"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    serde_json::from_slice(&std::fs::read(dir.join("out/layout.json")).unwrap()).unwrap()
}

/// The files of `out/sheets` with this extension.
fn sheet_files(dir: &Path, extension: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("out/sheets"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == extension))
        .collect();
    files.sort();
    files
}

/// The cut files and layout of `dir/out` by relative path: not `report.json` (it times each
/// step) nor the dot files of the up-to-date check.
fn outputs(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = snapshot(&dir.join("out"));
    files.retain(|path, _| {
        let name = path.to_string_lossy();
        name != "report.json" && !name.starts_with('.')
    });
    files
}

/// The names of the files that differ between two snapshots (readable where bytes are not).
fn differing(a: &BTreeMap<PathBuf, Vec<u8>>, b: &BTreeMap<PathBuf, Vec<u8>>) -> Vec<PathBuf> {
    let names: std::collections::BTreeSet<&PathBuf> = a.keys().chain(b.keys()).collect();
    names.into_iter().filter(|n| a.get(*n) != b.get(*n)).cloned().collect()
}

/// The total length of the lines in the SVG layer `id` (`M`, `L` and `Z` paths as written).
fn svg_length(svg: &str, id: &str) -> f64 {
    let document = roxmltree::Document::parse(svg).unwrap();
    let layer = document.descendants().find(|n| n.attribute("id") == Some(id)).unwrap();
    let mut total = 0.0;
    for path in layer.descendants().filter(|n| n.has_tag_name("path")) {
        let (mut start, mut last) = ([0.0, 0.0], [0.0, 0.0]);
        let mut tokens = path.attribute("d").unwrap().split_whitespace();
        while let Some(token) = tokens.next() {
            let (command, x) = token.split_at(1);
            if command == "Z" {
                total += distance(last, start);
                last = start;
                continue;
            }
            let point = [x.parse().unwrap(), tokens.next().unwrap().parse().unwrap()];
            match command {
                "M" => start = point,
                "L" => total += distance(last, point),
                other => panic!("unexpected path command {other}"),
            }
            last = point;
        }
    }
    total
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

#[test]
fn dxf_sheets_are_millimetres_with_one_layer_per_operation() {
    let dir = copy_example("hypar-110");
    let layout = build(dir.path(), "\n[output]\nformats = [\"svg\", \"pdf\", \"dxf\"]\n");
    let written = sheet_files(dir.path(), "dxf");
    assert_eq!(written.len(), layout.sheets.len());
    assert!(!layout.sheets.is_empty());
    for sheet in &layout.sheets {
        let path = sheet.dxf.as_ref().expect("layout.json names the DXF");
        assert_eq!(path, &format!("sheets/{}-{}.dxf", sheet.id, sheet.layer));
        let drawing = dxf::Drawing::load_file(dir.path().join("out").join(path))
            .unwrap_or_else(|e| panic!("{path}: {e}"));
        assert_eq!(drawing.header.default_drawing_units, dxf::enums::Units::Millimeters, "{path}");

        let svg = std::fs::read_to_string(dir.path().join("out").join(&sheet.svg)).unwrap();
        let operations = svg_layers(&svg);
        assert!(operations.len() >= 2, "{path}: SVG layers {operations:?}");
        // One DXF layer per SVG layer, by name and in order, after AutoCAD's layer 0.
        let names: Vec<&str> = drawing.layers().map(|l| l.name.as_str()).collect();
        assert_eq!(names[0], "0", "{path}");
        assert_eq!(names[1..], operations, "{path}");
        let layers: BTreeMap<&str, &dxf::tables::Layer> =
            drawing.layers().map(|l| (l.name.as_str(), l)).collect();
        // The laser profile's red cuts; every layer in one of AutoCAD's first seven colours.
        assert_eq!(layers["cut"].color.index(), Some(1), "{path}");
        for operation in &operations {
            let color = layers[operation.as_str()].color.index();
            assert!(color.is_some_and(|c| (1..=7).contains(&c)), "{path} {operation}: {color:?}");
        }

        let (width, height) = (sheet.width.0, sheet.height.0);
        let mut lengths: BTreeMap<&str, f64> = BTreeMap::new();
        for entity in drawing.entities() {
            let layer = entity.common.layer.as_str();
            assert!(operations.iter().any(|o| o == layer), "{path}: an entity on layer {layer}");
            let dxf::entities::EntityType::Polyline(polyline) = &entity.specific else {
                panic!("{path}: unexpected entity {:?}", entity.specific);
            };
            let points: Vec<[f64; 2]> =
                polyline.vertices().map(|v| [v.location.x, v.location.y]).collect();
            assert!(points.len() >= 2, "{path}");
            for &[x, y] in &points {
                assert!((-1e-3..=width + 1e-3).contains(&x), "{path}: x {x} off the sheet");
                assert!((-1e-3..=height + 1e-3).contains(&y), "{path}: y {y} off the sheet");
            }
            let mut length: f64 = points.windows(2).map(|w| distance(w[0], w[1])).sum();
            if polyline.is_closed() {
                length += distance(points[points.len() - 1], points[0]);
            }
            *lengths.entry(layer).or_default() += length;
        }

        // Every layer carries the SVG layer's lines: the same total length.
        assert!(svg_length(&svg, "cut") > 0.0, "{path}: no cut lines");
        for operation in &operations {
            let dxf_length = lengths.get(operation.as_str()).copied().unwrap_or(0.0);
            let svg_length = svg_length(&svg, operation);
            assert!(
                (dxf_length - svg_length).abs() <= 1e-3 * svg_length,
                "{path} {operation}: DXF {dxf_length} mm, SVG {svg_length} mm"
            );
        }
    }
}

#[test]
fn without_dxf_no_dxf_is_written_and_the_other_outputs_are_unchanged() {
    let dir = copy_example("hypar-110");
    let layout = build(dir.path(), "");
    assert!(sheet_files(dir.path(), "dxf").is_empty());
    assert!(layout.sheets.iter().all(|s| s.dxf.is_none()));
    let layout_text = std::fs::read_to_string(dir.path().join("out/layout.json")).unwrap();
    assert!(!layout_text.contains("dxf"), "layout.json leaves the key out");
    let without = outputs(dir.path());

    // The default, written out, changes nothing.
    build(dir.path(), "\n[output]\nformats = [\"svg\", \"pdf\"]\n");
    assert_eq!(differing(&outputs(dir.path()), &without), Vec::<PathBuf>::new());

    // DXF on adds the DXF files and their names in layout.json; the sheets are as before.
    build(dir.path(), "\n[output]\nformats = [\"dxf\", \"svg\", \"pdf\"]\n");
    let with = outputs(dir.path());
    let changed = differing(&with, &without);
    assert!(changed.contains(&PathBuf::from("layout.json")));
    for file in &changed {
        let name = file.to_string_lossy();
        assert!(name == "layout.json" || name.ends_with(".dxf"), "{name} changed");
    }
    assert_eq!(sheet_files(dir.path(), "dxf").len(), layout.sheets.len());

    // Turned off again, the DXF files of the earlier build go.
    build(dir.path(), "");
    assert!(sheet_files(dir.path(), "dxf").is_empty());
    assert_eq!(differing(&outputs(dir.path()), &without), Vec::<PathBuf>::new());
}

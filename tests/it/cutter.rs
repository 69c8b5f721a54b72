//! Cutter profiles end to end (issue 5): an example built by the binary with each profile, its
//! sheets read back: every operation's paths in the profile's layer and colour, drag-knife
//! perforations as dashes of the configured lengths in the cut layer, overrides and custom
//! profile files, errors naming the profile file and line, estimates equal to the lines drawn.

use std::collections::BTreeMap;
use std::path::Path;

use crate::common::{copy_example, twofold};

const INKSCAPE: &str = "http://www.inkscape.org/namespaces/inkscape";

/// The example `hypar-110` with its `[cutter]` table replaced by `cutter` (and `[paper] sheet`
/// dropped when `sheet` is false), built; returns the folder.
fn build(cutter: &str, sheet: bool, files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = copy_example("hypar-110");
    let manifest = std::fs::read_to_string(dir.path().join("twofold.toml")).unwrap();
    let mut text = String::new();
    let mut skip = false;
    for line in manifest.lines() {
        if line.starts_with('[') {
            skip = line == "[cutter]";
            if skip {
                text.push_str(cutter);
                text.push('\n');
            }
        }
        if skip || (!sheet && line.starts_with("sheet")) {
            continue;
        }
        text.push_str(line);
        text.push('\n');
    }
    std::fs::write(dir.path().join("twofold.toml"), text).unwrap();
    for (name, content) in files {
        std::fs::write(dir.path().join(name), content).unwrap();
    }
    dir
}

/// Runs the build; panics with its messages when it fails.
fn run(dir: &Path) {
    let run = twofold(dir, &["build", "twofold.toml", "--quiet"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
}

/// One `<path>` of a sheet: its layer label, stroke, dash pattern and polylines.
#[derive(Debug)]
struct Stroke {
    layer: String,
    color: String,
    dash: Option<String>,
    lines: Vec<Vec<[f64; 2]>>,
}

/// Every path of every sheet SVG in `out/sheets`, by sheet file name.
fn sheets(out: &Path) -> BTreeMap<String, Vec<Stroke>> {
    let mut sheets = BTreeMap::new();
    for entry in std::fs::read_dir(out.join("sheets")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if !name.starts_with('S') || !name.ends_with(".svg") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let document = roxmltree::Document::parse(&text).unwrap();
        let mut strokes = Vec::new();
        for group in document.descendants().filter(|n| {
            n.has_tag_name("g") && n.attribute((INKSCAPE, "groupmode")) == Some("layer")
        }) {
            let layer = group.attribute((INKSCAPE, "label")).unwrap().to_owned();
            for path in group.children().filter(|n| n.has_tag_name("path")) {
                strokes.push(Stroke {
                    layer: layer.clone(),
                    color: path.attribute("stroke").unwrap().to_owned(),
                    dash: path.attribute("stroke-dasharray").map(str::to_owned),
                    lines: polylines(path.attribute("d").unwrap()),
                });
            }
        }
        sheets.insert(name, strokes);
    }
    sheets
}

/// The polylines of a path's `d` (closed ones with their first point repeated at the end).
fn polylines(d: &str) -> Vec<Vec<[f64; 2]>> {
    let tokens: Vec<&str> = d.split(' ').collect();
    let mut lines: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        if tokens[i] == "Z" {
            let line = lines.last_mut().unwrap();
            line.push(line[0]);
            i += 1;
            continue;
        }
        let x: f64 = tokens[i][1..].parse().unwrap();
        let y: f64 = tokens[i + 1].parse().unwrap();
        if tokens[i].starts_with('M') {
            lines.push(Vec::new());
        }
        lines.last_mut().unwrap().push([x, y]);
        i += 2;
    }
    lines
}

fn length(line: &[[f64; 2]]) -> f64 {
    line.windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .sum()
}

fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("out/report.json")).unwrap()).unwrap()
}

#[test]
fn laser_operations_carry_the_profiles_colours_and_layers() {
    let dir = build("[cutter]\nprofile = \"laser\"", true, &[]);
    run(dir.path());
    let sheets = sheets(&dir.path().join("out"));
    assert!(!sheets.is_empty());
    let colours: BTreeMap<&str, &str> = [
        ("cut", "#ff0000"),
        ("score-valley", "#0000ff"),
        ("score-mountain", "#00e000"),
        ("engrave", "#000000"),
    ]
    .into();
    let mut seen = BTreeMap::new();
    for strokes in sheets.values() {
        for s in strokes {
            assert_eq!(Some(&s.color.as_str()), colours.get(s.layer.as_str()), "{s:?}");
            assert_eq!(s.dash, None, "a laser gets no dash patterns");
            *seen.entry(s.layer.clone()).or_insert(0) += 1;
        }
    }
    // A hypar is saddle-shaped: both kinds of fold occur.
    assert_eq!(
        seen.keys().map(String::as_str).collect::<Vec<_>>(),
        colours.keys().copied().collect::<Vec<_>>()
    );
    // The PDF has the same layers as optional content groups.
    let pdf = std::fs::read(dir.path().join("out/sheets/S1-A.pdf")).unwrap();
    let document = lopdf::Document::load_mem(&pdf).unwrap();
    let properties = document.catalog().unwrap().get(b"OCProperties").unwrap().as_dict().unwrap();
    let mut names: Vec<String> = properties
        .get(b"OCGs")
        .unwrap()
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let group = document.get_dictionary(r.as_reference().unwrap()).unwrap();
            String::from_utf8_lossy(group.get(b"Name").unwrap().as_str().unwrap()).into_owned()
        })
        .collect();
    names.sort();
    assert_eq!(names, ["cut", "engrave", "score-mountain", "score-valley"]);
}

#[test]
fn drag_knife_perforations_are_dashes_of_the_configured_lengths_in_the_cut_layer() {
    let cutter = "[cutter]\nprofile = \"drag-knife\"\n[cutter.perforate]\ncut = 2.0\ngap = 1.0";
    // No `[paper] sheet`: the mat is the sheet.
    let dir = build(cutter, false, &[]);
    run(dir.path());
    let report = report(dir.path());
    assert_eq!(report["build"]["sheet_size"], serde_json::json!([304.8, 304.8]));
    let sheets = sheets(&dir.path().join("out"));
    let mut dashes = 0;
    for strokes in sheets.values() {
        for s in strokes {
            assert_eq!(s.layer, "cut", "everything is cut: {s:?}");
            assert_eq!(s.dash, None);
            for line in &s.lines {
                if line.len() == 2 {
                    // An open two-point path is a perforation cut: 2 mm unless the fold was
                    // too short for one (then shorter).
                    assert!(length(line) <= 2.0 + 2e-3, "{line:?}");
                    if (length(line) - 2.0).abs() < 2e-3 {
                        dashes += 1;
                    }
                }
            }
        }
    }
    assert!(dashes > 100, "{dashes}");
}

#[test]
fn estimates_equal_the_lines_drawn() {
    let dir = build(
        "[cutter]\nprofile = \"laser\"\noverhead = 0.5\n[cutter.cut]\nspeed = 10.0",
        true,
        &[],
    );
    run(dir.path());
    let report = report(dir.path());
    let cutting = &report["build"]["cutting"];
    assert_eq!(cutting["profile"], "laser");
    let sheets = sheets(&dir.path().join("out"));
    let mut total = 0.0;
    for entry in cutting["sheets"].as_array().unwrap() {
        let id = entry["id"].as_str().unwrap();
        let strokes =
            sheets.iter().find(|(name, _)| name.starts_with(&format!("{id}-"))).unwrap().1;
        let sum = |layers: &[&str]| -> (f64, usize) {
            let lines = strokes
                .iter()
                .filter(|s| layers.contains(&s.layer.as_str()))
                .flat_map(|s| &s.lines);
            lines.fold((0.0, 0), |(l, n), line| (l + length(line), n + 1))
        };
        let (cut, cut_paths) = sum(&["cut"]);
        let (score, score_paths) = sum(&["score-valley", "score-mountain"]);
        let (engrave, engrave_paths) = sum(&["engrave"]);
        // The SVG rounds coordinates to 0.001 mm.
        let close =
            |a: f64, b: &serde_json::Value| (a - b.as_f64().unwrap()).abs() < 1e-3 * (1.0 + a);
        assert!(close(cut, &entry["cut"]), "{id} cut {cut} {}", entry["cut"]);
        assert!(close(score, &entry["score"]), "{id} score {score} {}", entry["score"]);
        assert!(close(engrave, &entry["engrave"]), "{id} engrave {engrave} {}", entry["engrave"]);
        assert_eq!(entry["perforate"], 0.0);
        let paths = cut_paths + score_paths + engrave_paths;
        assert_eq!(entry["paths"], paths);
        let seconds = cut / 10.0 + score / 80.0 + engrave / 100.0 + paths as f64 * 0.5;
        assert!(close(seconds, &entry["seconds"]), "{id} {seconds} {}", entry["seconds"]);
        total += seconds;
    }
    assert!((total - cutting["total"]["seconds"].as_f64().unwrap()).abs() < 1e-2);
}

#[test]
fn overrides_and_a_custom_profile_file_work() {
    let custom = "name = \"my-laser\"\nmachine = \"laser\"\nfolds = \"perforate\"\nkerf = 0.05\n\
        overhead = 0.1\n\
        [cut]\ncolor = \"#112233\"\nlayer = \"Schnitt\"\nwidth = 0.01\nspeed = 20\n\
        [score]\ncolor = \"#000001\"\nlayer = \"s\"\nwidth = 0.01\nspeed = 20\n\
        mountain = { color = \"#000002\", layer = \"sm\" }\n\
        [perforate]\ncolor = \"#445566\"\nlayer = \"Tal\"\nwidth = 0.01\nspeed = 20\ncut = 1\n\
        gap = 1\nmountain = { color = \"#778899\", layer = \"Berg\" }\n";
    let cutter = "[cutter]\nfile = \"my-cutter.toml\"\n[cutter.perforate]\ncolor = \"#aabbcc\"";
    let dir = build(cutter, true, &[("my-cutter.toml", custom)]);
    run(dir.path());
    let sheets = sheets(&dir.path().join("out"));
    let mut layers = BTreeMap::new();
    for s in sheets.values().flatten() {
        layers.insert(s.layer.clone(), s.color.clone());
    }
    let want: BTreeMap<String, String> =
        [("Schnitt", "#112233"), ("Tal", "#aabbcc"), ("Berg", "#778899")]
            .map(|(a, b)| (a.to_owned(), b.to_owned()))
            .into();
    assert_eq!(layers, want, "no engrave operation in the file: no tags");
    let cutting = &report(dir.path())["build"]["cutting"];
    assert_eq!(cutting["profile"], "my-laser");
    assert!(cutting["total"]["perforate"].as_f64().unwrap() > 0.0);
    assert_eq!(cutting["total"]["score"], 0.0);
}

#[test]
fn bad_profile_files_name_the_file_and_line() {
    for (content, line, words) in [
        ("name = \"x\"\nmachine = \"laser\"\n\n[cut]\ncolour = \"#ff0000\"\n", 5, "colour"),
        ("name = \"x\"\n[cut]\ncolor = \"red\"\n", 3, "not a colour"),
        ("folds = \"fold\"\n", 1, "unknown fold method"),
        ("name = \"x\"\n", 1, "missing"),
    ] {
        let dir = build("[cutter]\nfile = \"bad.toml\"", true, &[("bad.toml", content)]);
        let run = twofold(dir.path(), &["build", "twofold.toml", "--quiet"]);
        assert_eq!(run.code, Some(1), "{content}: {}", run.stderr);
        assert!(run.stderr.contains(&format!("bad.toml:{line}")), "{content}: {}", run.stderr);
        assert!(run.stderr.contains(words), "{content}: {}", run.stderr);
    }
    // A missing file names the manifest's line.
    let dir = build("[cutter]\nfile = \"gone.toml\"", true, &[]);
    let run = twofold(dir.path(), &["build", "twofold.toml", "--quiet"]);
    assert_eq!(run.code, Some(1), "{}", run.stderr);
    assert!(run.stderr.contains("gone.toml"), "{}", run.stderr);
    assert!(run.stderr.contains("twofold.toml:"), "{}", run.stderr);
}

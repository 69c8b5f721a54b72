//! `twofold init`: writes a commented starter manifest (`twofold.toml`, every table and key
//! with its default) and the JSON schema it names (`twofold.schema.json`) into a project
//! folder. It never overwrites a file.

use std::fs;
use std::io::Write;
use std::path::{Component, Path, PathBuf};

use crate::manifest;

/// The schema's file name beside the manifest, which the manifest's `#:schema` line names.
const SCHEMA_FILE: &str = "twofold.schema.json";

/// The mesh extensions twofold reads (any case).
const MESH_EXTENSIONS: [&str; 6] = ["obj", "stl", "gltf", "glb", "ply", "off"];

/// The project name used when the folder has none (the file system root).
const FALLBACK_NAME: &str = "my-model";

/// Runs `twofold init DIR [--mesh FILE]`.
pub(super) fn run(dir: &Path, mesh: Option<&Path>) -> u8 {
    if let Some(mesh) = mesh
        && let Err(message) = check_mesh(mesh)
    {
        eprintln!("{}: error: {message}", mesh.display());
        return super::EXIT_INPUT;
    }
    if dir.exists() && !dir.is_dir() {
        eprintln!("{}: error: not a folder; give the project's folder", dir.display());
        return super::EXIT_USAGE_OR_IO;
    }
    let manifest_path = dir.join(manifest::FILE_NAME);
    if manifest_path.exists() {
        eprintln!(
            "{}: error: already exists; twofold init never overwrites a manifest",
            manifest_path.display()
        );
        eprintln!("  help: give another folder, e.g. `twofold init new-project`");
        return super::EXIT_INPUT;
    }
    let schema_path = dir.join(SCHEMA_FILE);
    let schema = manifest::raw::schema_text();
    let schema_present = match fs::read(&schema_path) {
        Ok(bytes) if bytes == schema.as_bytes() => true,
        Ok(_) => {
            eprintln!(
                "{}: error: already exists and differs from this twofold's schema; \
                 twofold init never overwrites it",
                schema_path.display()
            );
            eprintln!("  help: remove it or give another folder");
            return super::EXIT_INPUT;
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
        Err(e) => {
            eprintln!("{}: error: cannot read: {e}", schema_path.display());
            return super::EXIT_USAGE_OR_IO;
        }
    };

    if let Err(e) = fs::create_dir_all(dir) {
        eprintln!("{}: error: cannot create the folder: {e}", dir.display());
        return super::EXIT_USAGE_OR_IO;
    }
    let (name, model) = match names(dir, mesh) {
        Ok(names) => names,
        Err(e) => {
            eprintln!("{}: error: {e}", dir.display());
            return super::EXIT_USAGE_OR_IO;
        }
    };
    let text = starter(&name, model.as_ref());
    if !schema_present && let Err(e) = write_new(&schema_path, schema.as_bytes()) {
        eprintln!("{}: error: cannot write: {e}", schema_path.display());
        return super::EXIT_USAGE_OR_IO;
    }
    if let Err(e) = write_new(&manifest_path, text.as_bytes()) {
        eprintln!("{}: error: cannot write: {e}", manifest_path.display());
        return super::EXIT_USAGE_OR_IO;
    }

    eprintln!("wrote {}", manifest_path.display());
    if schema_present {
        eprintln!("kept {} (already this twofold's schema)", schema_path.display());
    } else {
        eprintln!("wrote {} (lets editors complete the manifest's keys)", schema_path.display());
    }
    if model.is_none() {
        eprintln!("next: set `mesh` in {} to your mesh file", manifest_path.display());
    }
    let shown = dir.display().to_string();
    let target = if shown.contains(char::is_whitespace) { format!("\"{shown}\"") } else { shown };
    eprintln!("next: twofold check {target}, then twofold build {target}");
    super::EXIT_OK
}

/// The starter manifest's model: its name and its `mesh` as written.
#[derive(Clone, Debug, PartialEq)]
struct StarterModel {
    name: String,
    mesh: String,
}

/// An error message when `mesh` is not a readable mesh file.
fn check_mesh(mesh: &Path) -> Result<(), String> {
    if !mesh.is_file() {
        return Err("no such mesh file".to_owned());
    }
    let extension = mesh.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension {
        Some(e) if MESH_EXTENSIONS.contains(&e.as_str()) => Ok(()),
        _ => Err("twofold reads .obj, .stl, .gltf, .glb, .ply and .off meshes; for another \
                  extension, give the file one of these or set `format` in the written [[model]]"
            .to_owned()),
    }
}

/// The project's name (the folder's) and the model written for `mesh`, with its path relative
/// to `dir` when it lies inside it, else absolute. `dir` must exist.
fn names(dir: &Path, mesh: Option<&Path>) -> std::io::Result<(String, Option<StarterModel>)> {
    let dir = dir.canonicalize()?;
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| FALLBACK_NAME.to_owned());
    let Some(mesh) = mesh else { return Ok((name, None)) };
    let mesh = mesh.canonicalize()?;
    let written = match mesh.strip_prefix(&dir) {
        Ok(relative) => slash_path(relative),
        Err(_) => mesh.to_string_lossy().into_owned(),
    };
    let stem = mesh.file_stem().map(|s| s.to_string_lossy().into_owned());
    let model_name = stem.filter(|s| !s.is_empty()).unwrap_or_else(|| "model".to_owned());
    Ok((name, Some(StarterModel { name: model_name, mesh: written })))
}

/// A relative path with `/` between its parts, the same on every system.
fn slash_path(relative: &Path) -> String {
    let parts: Vec<String> = relative
        .components()
        .filter_map(|c| match c {
            Component::Normal(part) => Some(part.to_string_lossy().into_owned()),
            _ => None,
        })
        .collect();
    parts.join("/")
}

/// Writes a file that must not exist yet.
fn write_new(path: &PathBuf, bytes: &[u8]) -> std::io::Result<()> {
    fs::OpenOptions::new().write(true).create_new(true).open(path)?.write_all(bytes)
}

/// A TOML basic string: `value` in double quotes, escaped.
fn quoted(value: &str) -> String {
    let mut text = String::from("\"");
    for c in value.chars() {
        match c {
            '"' => text.push_str("\\\""),
            '\\' => text.push_str("\\\\"),
            '\n' => text.push_str("\\n"),
            '\t' => text.push_str("\\t"),
            '\r' => text.push_str("\\r"),
            c if c.is_control() => text.push_str(&format!("\\u{:04X}", u32::from(c))),
            c => text.push(c),
        }
    }
    text.push('"');
    text
}

/// One manifest line, its comment aligned.
fn line(text: &mut String, code: &str, comment: &str) {
    text.push_str(&format!("{code:<24} # {comment}\n"));
}

/// The tables between `[project]` and `[[model]]`, which do not depend on the project: each
/// table's header line (`# [openings]` is optional, shown commented out) and its keys as
/// `(code, comment)` lines.
const SETTINGS: &[(&str, &[(&str, &str)])] = &[
    (
        "[paper]",
        &[
            ("thickness = 0.38", "required: mm; printer paper about 0.1, card 0.2 to 0.4"),
            ("# compensation = 0.38", "mm between the two layers; default: thickness; 0 = off"),
            ("sheet = \"A3\"", "required: A4, A3, A2, A1, letter, tabloid, or [width, height]"),
            ("margin = 5.0", "mm kept free along every sheet edge"),
            ("spacing = 2.0", "smallest gap in mm between two pieces"),
            ("# side_up = \"gluing\"", "side facing the cutter: \"gluing\", \"exposed\", \"same\""),
        ],
    ),
    (
        "[paper.a]",
        &[
            ("name = \"white card\"", "the card layer A is cut from, e.g. \"white 300 g card\""),
            (
                "color = \"#ffffff\"",
                "what it looks like, \"#rrggbb\" (the assembly sheet shows it)",
            ),
        ],
    ),
    (
        "[paper.b]",
        &[
            ("name = \"white card\"", "the card layer B is cut from, e.g. \"black 300 g card\""),
            ("color = \"#ffffff\"", "what it looks like, \"#rrggbb\""),
        ],
    ),
    (
        "[cutter]",
        &[
            (
                "profile = \"laser\"",
                "\"laser\", \"epilog\", \"drag-knife\", \"print\"; or file = \"my.toml\"",
            ),
            ("# flat_fold = 2.0", "degrees: flatter folds are not scored"),
            ("# kerf = 0.1", "any profile key can be changed here (docs/cutters.md)"),
        ],
    ),
    (
        "[tags]",
        &[
            ("style = \"engrave\"", "\"engrave\" (each strip marked with its tag) or \"none\""),
            ("size = 4.0", "mm, the tallest letters"),
            ("# marks = true", "mating marks: beside each edge, the id of the strip across"),
            ("# mark_size = 2.0", "mm, the tallest letters of mating marks"),
        ],
    ),
    (
        "[bridges]",
        &[
            (
                "width = 0.0",
                "mm of each uncut gap holding a strip in the sheet; 0 = none, 1 is typical",
            ),
            ("spacing = 60.0", "mm between gaps along an outline (at least one per strip)"),
        ],
    ),
    (
        "# [openings]",
        &[
            ("# inset = 4.0", "windows in large faces: mm of paper frame left around each"),
            ("# min_size = 10.0", "mm, the narrowest window worth cutting; smaller faces get none"),
        ],
    ),
    (
        "[strips]",
        &[
            (
                "algorithm = \"auto\"",
                "\"auto\", \"regular\" (grids), \"cover\", \"straight\" or \"paper\"",
            ),
            ("shape = \"chain\"", "\"chain\" (no branches) or \"tree\" (fewer strips)"),
            ("direction = \"u\"", "grids: \"u\" gives layer A fewer strips, \"v\" swaps"),
            (
                "economy = \"balanced\"",
                "\"balanced\" cuts where it saves a sheet; \"sheets\" or \"strips\" favour one",
            ),
        ],
    ),
    (
        "[nesting]",
        &[
            ("packer = \"true-shape\"", "\"true-shape\" (outlines nested) or \"shelf\" (boxes)"),
            ("rotations = 4", "turns allowed: multiples of 360° / rotations"),
            ("seed = 0", "another seed gives another, equally valid nest"),
            ("effort = 4", "whole nests tried, the best kept; same on every machine"),
        ],
    ),
    (
        "[assembly]",
        &[("order = \"zigzag\"", "\"zigzag\" (strip by strip) or \"pairs\" (A+B pairs first)")],
    ),
    ("[output]", &[("formats = [\"svg\", \"pdf\"]", "add \"dxf\" for a DXF of each sheet too")]),
];

/// The `[[model]]` keys after `name` and `mesh`, which the starter writes the same for every
/// model.
const MODEL_KEYS: &[(&str, &str)] = &[
    ("scale = 1.0", "mm per mesh unit: 10 for cm, 1000 for m, 25.4 for inches"),
    (
        "# format = \"obj\"",
        "\"obj\", \"stl\", \"gltf\", \"ply\", \"off\"; default: from the extension",
    ),
    ("repair = \"auto\"", "mend what modellers export (reported) or \"strict\": refuse it"),
    ("min_part_faces = 3", "loose parts with fewer faces are dropped (auto)"),
    ("# seed_face = 0", "closed meshes: where unfolding starts; default: chosen by position"),
    ("# algorithm = \"auto\"", "this model's own [strips] keys; default: [strips]"),
    ("# shape = \"chain\"", "see [strips]"),
    ("# direction = \"u\"", "see [strips]"),
];

/// The starter manifest for a project called `name` (deterministic: no dates, no machine
/// details beyond the paths given).
fn starter(name: &str, model: Option<&StarterModel>) -> String {
    let mut t = String::new();
    t.push_str(&format!("#:schema ./{SCHEMA_FILE}\n"));
    t.push_str(
        "# A twofold project: `twofold check` validates it, `twofold build` writes the cut files.\n\
         # Lengths are in mm. Keys not marked required show their default; lines starting with\n\
         # `# key =` are optional keys, shown commented out. Every key: twofold's docs/manifest.md.\n",
    );
    t.push_str("\n[project]\n");
    line(
        &mut t,
        &format!("name = {}", quoted(name)),
        "required: on the assembly sheet, in reports",
    );
    line(&mut t, "out = \"out\"", "where the cut files go, relative to this file");
    for (header, keys) in SETTINGS {
        t.push_str(&format!("\n{header}\n"));
        lines(&mut t, keys);
    }
    t.push_str("\n[[model]]\n");
    model_lines(&mut t, model);
    lines(&mut t, MODEL_KEYS);
    t.push_str("# Add one more [[model]] table for each further mesh; they share the sheets.\n");
    t
}

/// The `[[model]]` table's `name` and `mesh`: the model's own, or placeholders to replace.
fn model_lines(t: &mut String, model: Option<&StarterModel>) {
    match model {
        Some(model) => {
            line(t, &format!("name = {}", quoted(&model.name)), "unique in the project");
            line(
                t,
                &format!("mesh = {}", quoted(&model.mesh)),
                if Path::new(&model.mesh).is_absolute() {
                    "required: OBJ, STL, glTF/GLB, PLY or OFF (outside this folder)"
                } else {
                    "required: OBJ, STL, glTF/GLB, PLY or OFF, relative to this file"
                },
            );
        }
        None => {
            line(t, "name = \"model\"", "unique; default: the mesh file's name");
            line(
                t,
                "mesh = \"model.obj\"",
                "required: replace with your OBJ, STL, glTF/GLB, PLY or OFF",
            );
        }
    }
}

/// Manifest lines, their comments aligned.
fn lines(text: &mut String, rows: &[(&str, &str)]) {
    for &(code, comment) in rows {
        line(text, code, comment);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> manifest::Project {
        manifest::load_manifest(Path::new("twofold.toml"), text)
            .unwrap_or_else(|e| panic!("{e:?}\n{text}"))
    }

    const MINIMAL: &str = "[project]\nname = \"p\"\n[paper]\nthickness = 0.38\nsheet = \"A3\"\n\
                           [[model]]\nname = \"model\"\nmesh = \"model.obj\"\n";

    /// The starter's values are twofold's defaults: it resolves to the minimal manifest.
    #[test]
    fn starter_values_are_the_defaults() {
        assert_eq!(load(&starter("p", None)), load(MINIMAL));
    }

    /// The commented-out keys are real keys with valid values.
    #[test]
    fn commented_keys_resolve_when_uncommented() {
        let text: String = starter("p", None)
            .lines()
            .map(|l| match l.strip_prefix("# ") {
                Some(rest) if rest.split_whitespace().nth(1) == Some("=") => format!("{rest}\n"),
                Some(rest) if rest.starts_with('[') => format!("{rest}\n"),
                _ => format!("{l}\n"),
            })
            .collect();
        assert!(text.contains("\ncompensation = 0.38") && text.contains("\nseed_face = 0"));
        let project = load(&text);
        assert_eq!(project.paper.compensation, 0.38);
        let openings = project.openings.expect("[openings] uncommented");
        assert_eq!((openings.inset, openings.min_size), (4.0, 10.0));
    }

    #[test]
    fn names_and_paths_are_quoted() {
        let model = StarterModel { name: "a \"b\"".into(), mesh: "C:\\m\\x.obj".into() };
        let project = load(&starter("q\"r\\", Some(&model)));
        assert_eq!(project.name, "q\"r\\");
        assert_eq!(project.models[0].name, "a \"b\"");
        assert!(project.models[0].mesh.ends_with("C:\\m\\x.obj"));
    }

    #[test]
    fn starter_is_deterministic_and_opens_with_the_schema_line() {
        let text = starter("p", None);
        assert_eq!(text, starter("p", None));
        assert_eq!(text.lines().next(), Some("#:schema ./twofold.schema.json"));
        for key in manifest::raw::TOP_LEVEL_KEYS {
            assert!(text.contains(&format!("[{key}]")), "{key}");
        }
    }

    #[test]
    fn mesh_paths_inside_the_folder_are_relative_with_slashes() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("meshes");
        fs::create_dir(&sub).unwrap();
        fs::write(sub.join("w.obj"), "").unwrap();
        let (_, model) = names(dir.path(), Some(&sub.join("w.obj"))).unwrap();
        assert_eq!(model, Some(StarterModel { name: "w".into(), mesh: "meshes/w.obj".into() }));
        let (_, model) = names(&sub, Some(&sub.join("w.obj"))).unwrap();
        assert_eq!(model.map(|m| m.mesh), Some("w.obj".to_owned()));
        let other = tempfile::tempdir().unwrap();
        let (_, model) = names(other.path(), Some(&sub.join("w.obj"))).unwrap();
        let mesh = model.map(|m| m.mesh).unwrap_or_default();
        assert!(Path::new(&mesh).is_absolute() && mesh.ends_with("w.obj"), "{mesh}");
    }
}

//! Manifest resolution: TOML text → [`raw::Manifest`] → validated [`Project`].
//!
//! [`load_manifest`] parses and resolves; [`resolve`] validates raw types that are already read.
//! Both report every problem they find at once, each with the file, the line and column of the
//! offending value (from [`raw::Located`] spans and the TOML reader's error spans) and a hint.
//! No IO happens here: the caller reads the file and hands over its text. Each value goes
//! through the shared checks of `super::check`, so it is worded as a profile file's would be.
//!
//! Built-in sheet sizes and cutter profiles live here too, as plain tables ([`SHEET_SIZES`],
//! [`cutter_profile`]).

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::check::{Checks, closest, list};
use super::keys;
use super::raw::{self, Located};
use super::{
    AssemblyOrder, Bridges, CutterProfile, Direction, Economy, FaceChoice, Material, MeshFormat,
    ModelSpec, NestPacker, NestStrategy, Openings, Output, OutputFormat, Paper, Project,
    RepairMode, RepairOptions, SheetSize, SideUp, StripAlgorithm, StripChoice, StripShape,
    TagStyle, Tags,
};
use crate::diagnostic::Shown;
use crate::diagnostic::{Diagnostic, location_of};

/// Named sheet sizes, landscape (width ≥ height), in mm.
pub const SHEET_SIZES: [(&str, f64, f64); 6] = [
    ("A4", 297.0, 210.0),
    ("A3", 420.0, 297.0),
    ("A2", 594.0, 420.0),
    ("A1", 841.0, 594.0),
    ("letter", 279.4, 215.9),
    ("tabloid", 431.8, 279.4),
];

/// Largest custom sheet side, mm (10 m: beyond any cutter bed, so surely a unit mistake).
pub const MAX_SHEET_SIDE: f64 = 10_000.0;

/// Largest paper thickness, mm (thicker than this is board, not paper).
pub const MAX_THICKNESS: f64 = 5.0;

/// Smallest paper thickness, mm (tissue paper is about 0.02 mm: thinner is surely a unit
/// mistake).
pub const MIN_THICKNESS: f64 = 0.01;

/// Names of the built-in cutter profiles (`profiles/*.toml`), in [`cutter_profile`] order.
pub const CUTTER_PROFILES: [&str; 4] = super::cutter::NAMES;

/// Default `[paper] margin`, mm.
pub const DEFAULT_MARGIN: f64 = 5.0;
/// Default `[paper] spacing`, mm.
pub const DEFAULT_SPACING: f64 = 2.0;
/// Default `[tags] size`, mm.
pub const DEFAULT_TAG_SIZE: f64 = 4.0;
/// Default `[tags] mark_size`, mm.
pub const DEFAULT_MARK_SIZE: f64 = 2.0;
/// Default `[project] out`, relative to the manifest's directory.
pub const DEFAULT_OUT: &str = "out";

/// The built-in cutter profile called `name` (exact spelling), if there is one.
pub fn cutter_profile(name: &str) -> Option<CutterProfile> {
    CUTTER_PROFILES.contains(&name).then_some(())?;
    let raw =
        raw::Cutter { profile: Some(Located::new(0..0, name.to_owned())), ..Default::default() };
    super::cutter::resolve(Some(&raw), Path::new(super::FILE_NAME), &Arc::from(""), &no_files).ok()
}

/// The reader of a resolution that may read no files: a `[cutter] file` is then an error.
fn no_files(path: &Path) -> std::io::Result<Vec<u8>> {
    Err(std::io::Error::other(format!("{} is read only by a build", path.display())))
}

/// Parses a manifest's text and resolves it into a [`Project`].
///
/// `path` is the manifest as the user named it: it appears in messages, and mesh paths and the
/// output directory are resolved against its directory.
pub fn load_manifest(path: &Path, text: &str) -> Result<Project, Vec<Diagnostic>> {
    load_manifest_with(path, text, &no_files)
}

/// [`load_manifest`], reading the files the manifest names (a `[cutter] file`) with `read`:
/// a build passes its recording `Files` seam, so they are hashed and watched.
pub fn load_manifest_with(
    path: &Path,
    text: &str,
    read: super::cutter::ReadFile<'_>,
) -> Result<Project, Vec<Diagnostic>> {
    let source: Arc<str> = Arc::from(text);
    let (raw, mut problems) = parse(path, &source);
    let Some(raw) = raw else { return Err(problems) };
    // Unknown keys alone do not stop the check: the rest is resolved without them, so one run
    // reports every problem.
    match resolve_with(raw, path, source, read) {
        Ok(project) if problems.is_empty() => Ok(project),
        Ok(_) => Err(problems),
        Err(more) => {
            problems.extend(more);
            Err(problems)
        }
    }
}

/// Validates a raw manifest read from `source` (the text its spans point into) and applies
/// defaults.
pub fn resolve(
    raw: raw::Manifest,
    path: &Path,
    source: Arc<str>,
) -> Result<Project, Vec<Diagnostic>> {
    resolve_with(raw, path, source, &no_files)
}

/// [`resolve`], reading a `[cutter] file` with `read`.
pub fn resolve_with(
    raw: raw::Manifest,
    path: &Path,
    source: Arc<str>,
    read: super::cutter::ReadFile<'_>,
) -> Result<Project, Vec<Diagnostic>> {
    let mut checks = Checks::new(path, source);
    let dir = manifest_dir(path);

    let name = checks.text(&raw.project.name, "[project] name");
    let out = match &raw.project.out {
        Some(out) => checks.text(out, "[project] out").map(|out| dir.join(out)),
        None => Some(dir.join(DEFAULT_OUT)),
    };
    let cutter = cutter(&mut checks, raw.cutter.as_ref(), read);
    let bed = cutter.as_ref().and_then(|c| c.bed.map(|b| (c.name.clone(), b)));
    let paper = paper(&mut checks, &raw.paper, bed, cutter.is_some());
    let tags = tags(&mut checks, raw.tags.as_ref());
    let bridges = bridges(&mut checks, raw.bridges.as_ref());
    let openings = raw.openings.as_ref().map(|o| openings(&mut checks, o, &tags));
    let materials = [("[paper.a]", raw.paper.a.as_ref()), ("[paper.b]", raw.paper.b.as_ref())]
        .map(|(table, m)| material(&mut checks, table, m));
    let strips = raw.strips.as_ref().map_or(Some(StripChoice::default()), |s| {
        let economy = match &s.economy {
            Some(name) => checks.choice(name, "strip economy", &Economy::ALL, Economy::name)?,
            None => Economy::Balanced,
        };
        let inherited = StripChoice { economy, ..StripChoice::default() };
        strip_choice(&mut checks, inherited, &s.algorithm, &s.shape, &s.direction)
    });
    let nesting = nesting(&mut checks, raw.nesting.as_ref());
    let assembly = match raw.assembly.as_ref().and_then(|a| a.order.as_ref()) {
        Some(order) => {
            checks.choice(order, "assembly order", &AssemblyOrder::ALL, AssemblyOrder::name)
        }
        None => Some(AssemblyOrder::Zigzag),
    };
    let models = strips.and_then(|strips| models(&mut checks, &raw.models, &dir, strips));
    let output = output(&mut checks, raw.output.as_ref());

    match (name, out, paper, cutter, tags, nesting, assembly, models, output) {
        (
            Some(name),
            Some(out_dir),
            Some(paper),
            Some(cutter),
            Some(tags),
            Some(nesting),
            Some(assembly),
            Some(models),
            Some(output),
        ) if checks.is_empty() => Ok(Project {
            manifest_path: path.to_owned(),
            name: name.to_owned(),
            out_dir,
            paper,
            cutter,
            tags,
            bridges: bridges.unwrap_or(Bridges::NONE),
            openings: openings.flatten(),
            materials: materials.map(|m| m.unwrap_or_else(Material::default_card)),
            nesting,
            assembly,
            models,
            output,
        }),
        _ => Err(checks.finish()),
    }
}

/// The directory relative paths in the manifest are resolved against.
fn manifest_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
        _ => PathBuf::from("."),
    }
}

// ---------------------------------------------------------------------------------------------
// Parsing: TOML syntax and serde errors, as many as can be found.

/// Reads the raw manifest. On failure, reports every syntax error, or else the type errors of
/// each table separately (serde stops at the first error of the document, which would hide the
/// rest). Where the only problems are unknown keys, it also returns the manifest read without
/// them, so that resolution can report the other problems in the same run.
fn parse(path: &Path, source: &Arc<str>) -> (Option<raw::Manifest>, Vec<Diagnostic>) {
    let mut checks = Checks::new(path, source.clone());
    let (root, syntax_errors) = DeTable::parse_recoverable(source);
    if !syntax_errors.is_empty() {
        // Recovery often reports a second error further along the same line; keep the first.
        let mut last_line = None;
        for error in &syntax_errors {
            let line = error.span().map(|span| location_of(source, span.start).line);
            if line.is_none() || line != last_line {
                toml_error(&mut checks, error, None);
            }
            last_line = line;
        }
        return (None, checks.finish());
    }
    let whole = raw::Manifest::deserialize(toml::Deserializer::from(root.clone()));
    match whole {
        Ok(manifest) => (Some(manifest), Vec::new()),
        Err(error) => {
            let mut cleaned = root.clone();
            let only_unknown_keys = check_tables(&mut checks, cleaned.get_mut());
            if checks.is_empty() {
                toml_error(&mut checks, &error, None);
                return (None, checks.finish());
            }
            let manifest = only_unknown_keys
                .then(|| raw::Manifest::deserialize(toml::Deserializer::from(cleaned)).ok())
                .flatten();
            (manifest, checks.finish())
        }
    }
}

/// A snippet to paste for each required table, shown when it is missing.
fn table_snippet(key: &str) -> &'static str {
    match key {
        "project" => "[project]\nname = \"my-model\"",
        "paper" => "[paper]\nthickness = 0.38\nsheet = \"A3\"",
        _ => "[[model]]\nmesh = \"model.obj\"",
    }
}

/// An example line for a required key, shown when it is missing.
fn key_example(key: &str) -> Option<&'static str> {
    Some(match key {
        "name" => "name = \"my-model\"",
        "thickness" => "thickness = 0.38",
        "sheet" => "sheet = \"A3\"",
        "mesh" => "mesh = \"model.obj\"",
        _ => return None,
    })
}

/// Records a TOML reader error, rewording serde's messages into the manifest's terms.
/// `table` names where it happened (`[paper]`), when known.
fn toml_error(checks: &mut Checks<'_>, error: &toml::de::Error, table: Option<&str>) {
    let message = error.message().trim();
    let (message, help) = if message == "duplicate key"
        && let Some(key) = error.span().and_then(|span| checks.source().get(span))
    {
        (format!("`{key}` is set twice"), Some("keep one of them".to_owned()))
    } else {
        explain_toml_message(message, table)
    };
    let mut diagnostic = Diagnostic::error(message).in_file(checks.path());
    if let Some(span) = error.span() {
        diagnostic = diagnostic.at_span(checks.source().clone(), span);
    }
    diagnostic.help = help;
    checks.push(diagnostic);
}

/// Checks the top-level tables one by one: missing or misspelt tables, and each table's own
/// type errors.
///
/// Unknown keys are removed from `root` as they are reported; returns whether they were the
/// only problems.
fn check_tables(checks: &mut Checks<'_>, root: &mut DeTable<'_>) -> bool {
    let mut clean = true;
    for (key, value) in root.iter_mut() {
        let name = key.get_ref().as_ref();
        clean &= match name {
            "project" => check_table::<raw::Project>(checks, value, "[project]"),
            "paper" => check_table::<raw::Paper>(checks, value, "[paper]"),
            "cutter" => check_table::<raw::Cutter>(checks, value, "[cutter]"),
            "tags" => check_table::<raw::Tags>(checks, value, "[tags]"),
            "bridges" => check_table::<raw::Bridges>(checks, value, "[bridges]"),
            "openings" => check_table::<raw::Openings>(checks, value, "[openings]"),
            "strips" => check_table::<raw::Strips>(checks, value, "[strips]"),
            "nesting" => check_table::<raw::Nesting>(checks, value, "[nesting]"),
            "assembly" => check_table::<raw::Assembly>(checks, value, "[assembly]"),
            "output" => check_table::<raw::Output>(checks, value, "[output]"),
            "model" => match value.get_mut() {
                DeValue::Array(models) => {
                    let mut all = true;
                    for model in models.iter_mut() {
                        all &= check_table::<raw::Model>(checks, model, "[[model]]");
                    }
                    all
                }
                _ => {
                    checks.error(
                        key.span(),
                        "`model` must be a list of tables",
                        Some(
                            "write each model as its own `[[model]]` table (double brackets)"
                                .into(),
                        ),
                    );
                    false
                }
            },
            _ => {
                let help = match closest(name, &raw::TOP_LEVEL_KEYS) {
                    Some(known) => format!("did you mean `{known}`?"),
                    None => format!("the tables are {}", list(&raw::TOP_LEVEL_KEYS, "and")),
                };
                checks.error(key.span(), format!("unknown table `{name}`"), Some(help));
                false
            }
        }
    }
    for key in ["project", "paper", "model"] {
        if root.get(key).is_none() {
            let what = if key == "model" {
                "no `[[model]]`".to_owned()
            } else {
                format!("no `[{key}]` table")
            };
            let help = format!("add\n\n{}\n", table_snippet(key));
            checks.error(0..0, format!("the manifest has {what}"), Some(help));
            clean = false;
        }
    }
    clean
}

/// Records the type errors of one table (serde stops at the first, so each unknown key is
/// removed from the table as it is reported, and the table read again). Returns whether
/// unknown keys were its only problems.
fn check_table<T: for<'de> Deserialize<'de>>(
    checks: &mut Checks<'_>,
    value: &mut Spanned<DeValue<'_>>,
    name: &str,
) -> bool {
    let span = value.span();
    let DeValue::Table(table) = value.get_mut() else {
        checks.error(
            span,
            format!("`{}` must be a table", name.trim_matches(['[', ']'])),
            Some(format!("write `{name}` on a line of its own, followed by its keys")),
        );
        return false;
    };
    // At most one round per key, and one more for another kind of error.
    let mut removed_one = false;
    for _ in 0..=table.len() {
        let Err(error) =
            T::deserialize(toml::Deserializer::from(Spanned::new(span.clone(), table.clone())))
        else {
            return true;
        };
        // A key missing once a misspelt one is removed is most likely that one: its
        // "did you mean" already says so.
        if removed_one && error.message().starts_with("missing field ") {
            return false;
        }
        toml_error(checks, &error, Some(name));
        let unknown = error
            .message()
            .strip_prefix("unknown field `")
            .and_then(|rest| rest.split_once('`'))
            .map(|(key, _)| key.to_owned());
        match unknown {
            Some(key) if table.remove(key.as_str()).is_some() => removed_one = true,
            _ => return false,
        }
    }
    false
}

// ---------------------------------------------------------------------------------------------
// Validation, table by table.

/// `[paper]`.
fn paper(
    checks: &mut Checks<'_>,
    raw: &raw::Paper,
    bed: Option<(String, [f64; 2])>,
    cutter_known: bool,
) -> Option<Paper> {
    let thickness = checks.number(&raw.thickness, &keys::THICKNESS);
    let compensation = match &raw.compensation {
        Some(value) => checks.number(value, &keys::COMPENSATION),
        None => thickness,
    };
    let sheet = match (&raw.sheet, bed) {
        (Some(sheet), _) => sheet_size(checks, sheet),
        (None, Some((profile, [width, height]))) => {
            Some(SheetSize { width, height, name: Some(format!("{profile} bed")) })
        }
        (None, None) => {
            // An unknown profile is reported already; its bed cannot be known.
            if cutter_known {
                checks.push(
                    Diagnostic::error("`[paper] sheet` is missing")
                        .in_file(checks.path())
                        .with_help(
                            "add e.g. `sheet = \"A3\"` to [paper]; it may be left out only \
                             when the cutter profile gives a bed size",
                        ),
                );
            }
            None
        }
    };
    let sheet_span = raw.sheet.as_ref().map_or(0..0, Located::span);
    let margin = checks.number_or(raw.margin.as_ref(), DEFAULT_MARGIN, &keys::MARGIN);
    let spacing = checks.number_or(raw.spacing.as_ref(), DEFAULT_SPACING, &keys::SPACING);

    let (sheet, margin) = (sheet?, margin?);
    let printable = [sheet.width - 2.0 * margin, sheet.height - 2.0 * margin];
    if printable[0] <= 0.0 || printable[1] <= 0.0 {
        let span = raw.margin.as_ref().map_or(sheet_span.clone(), Located::span);
        checks.error(
            span,
            format!(
                "the sheet ({} × {} mm) is smaller than its margins (2 × {} mm)",
                Shown(sheet.width),
                Shown(sheet.height),
                Shown(margin)
            ),
            Some("make `margin` smaller or `sheet` larger".into()),
        );
        return None;
    }
    let spacing = spacing?;
    if spacing >= printable[0] {
        let span = raw.spacing.as_ref().map_or(sheet_span.clone(), Located::span);
        checks.error(
            span,
            format!(
                "spacing ({} mm) leaves no room for pieces: the printable width is {} mm",
                Shown(spacing),
                Shown(printable[0])
            ),
            Some("spacing is the gap between pieces; a few millimetres is plenty".into()),
        );
        return None;
    }
    let side_up = match &raw.side_up {
        Some(name) => checks.choice(name, "side_up", &SideUp::ALL, SideUp::name)?,
        None => SideUp::Gluing,
    };
    Some(Paper {
        thickness: thickness?,
        compensation: compensation?,
        sheet,
        margin,
        spacing,
        side_up,
    })
}

/// `[paper] sheet`.
fn sheet_size(checks: &mut Checks<'_>, raw: &Located<raw::Sheet>) -> Option<SheetSize> {
    match raw.get() {
        raw::Sheet::Named(name) => {
            let found = SHEET_SIZES.iter().find(|(known, ..)| known.eq_ignore_ascii_case(name));
            match found {
                Some(&(known, width, height)) => {
                    Some(SheetSize { width, height, name: Some(known.to_owned()) })
                }
                None => {
                    let names: Vec<&str> = SHEET_SIZES.iter().map(|(n, ..)| *n).collect();
                    checks.error(
                        raw.span(),
                        format!("unknown sheet size `{name}`"),
                        Some(format!(
                            "use {}, or a size in mm such as `sheet = [420, 297]`",
                            list(&names, "or")
                        )),
                    );
                    None
                }
            }
        }
        &raw::Sheet::Custom([width, height]) => checks
            .size(raw.span(), [width, height], "sheet size")
            .then_some(SheetSize { width, height, name: None }),
    }
}

/// `[cutter]`: a built-in or custom profile with the manifest's keys over it.
fn cutter(
    checks: &mut Checks<'_>,
    raw: Option<&raw::Cutter>,
    read: super::cutter::ReadFile<'_>,
) -> Option<CutterProfile> {
    match super::cutter::resolve(raw, checks.path(), checks.source(), read) {
        Ok(profile) => Some(profile),
        Err(problems) => {
            problems.into_iter().for_each(|problem| checks.push(problem));
            None
        }
    }
}

/// `[tags]`.
fn tags(checks: &mut Checks<'_>, raw: Option<&raw::Tags>) -> Option<Tags> {
    let style = match raw.and_then(|t| t.style.as_ref()) {
        Some(style) => checks.choice(style, "tag style", &TagStyle::ALL, TagStyle::name),
        None => Some(TagStyle::Engrave),
    };
    let size = raw.and_then(|t| t.size.as_ref());
    let size = checks.number_or(size, DEFAULT_TAG_SIZE, &keys::TAG_SIZE);
    let marks = raw.and_then(|t| t.marks.as_ref()).is_none_or(|m| *m.get());
    let mark_size = raw.and_then(|t| t.mark_size.as_ref());
    let mark_size = checks.number_or(mark_size, DEFAULT_MARK_SIZE, &keys::MARK_SIZE);
    Some(Tags { style: style?, size: size?, marks, mark_size: mark_size? })
}

/// `[bridges]`; `None` only after an error (reported).
fn bridges(checks: &mut Checks<'_>, raw: Option<&raw::Bridges>) -> Option<Bridges> {
    let Some(raw) = raw else { return Some(Bridges::NONE) };
    let width = checks.number_or(raw.width.as_ref(), Bridges::DEFAULT_WIDTH, &keys::BRIDGE_WIDTH);
    let spacing =
        checks.number_or(raw.spacing.as_ref(), Bridges::DEFAULT_SPACING, &keys::BRIDGE_SPACING);
    Some(Bridges { width: width?, spacing: spacing? })
}

/// `[openings]`; `None` only after an error (reported). Faces carrying a tag get none when
/// tags are drawn.
fn openings(checks: &mut Checks<'_>, raw: &raw::Openings, tags: &Option<Tags>) -> Option<Openings> {
    let inset = checks.number_or(raw.inset.as_ref(), Openings::DEFAULT_INSET, &keys::OPENING_INSET);
    let min_size = checks.number_or(
        raw.min_size.as_ref(),
        Openings::DEFAULT_MIN_SIZE,
        &keys::OPENING_MIN_SIZE,
    );
    let clear_of_tags = tags.as_ref().is_none_or(|t| t.style == TagStyle::Engrave);
    Some(Openings { inset: inset?, min_size: min_size?, clear_of_tags })
}

/// `[paper.a]` or `[paper.b]` (`table`), defaults applied; `None` only after an error
/// (reported).
fn material(checks: &mut Checks<'_>, table: &str, raw: Option<&raw::Material>) -> Option<Material> {
    let default = Material::default_card();
    let Some(raw) = raw else { return Some(default) };
    let name = match &raw.name {
        Some(name) => checks.text(name, &format!("{table} name")).map(|n| n.trim().to_owned()),
        None => Some(default.name),
    };
    let color = match &raw.color {
        Some(color) => checks.color(color, &format!("{table} color")),
        None => Some(default.color),
    };
    Some(Material { name: name?, color: color? })
}

/// `[nesting]`.
fn nesting(checks: &mut Checks<'_>, raw: Option<&raw::Nesting>) -> Option<NestStrategy> {
    let defaults = NestStrategy::default();
    let Some(raw) = raw else { return Some(defaults) };
    let packer = match &raw.packer {
        Some(name) => checks.choice(name, "packer", &NestPacker::ALL, NestPacker::name),
        None => Some(defaults.packer),
    };
    let rotations = checks.count_or(raw.rotations.as_ref(), defaults.rotations, &keys::ROTATIONS);
    let effort = checks.count_or(raw.effort.as_ref(), defaults.effort, &keys::EFFORT);
    let seed = raw.seed.as_ref().map_or(defaults.seed, |s| *s.get());
    Some(NestStrategy { packer: packer?, rotations: rotations?, seed, effort: effort? })
}

/// `[[model]]` entries.
fn models(
    checks: &mut Checks<'_>,
    raw: &[raw::Model],
    dir: &Path,
    strips: StripChoice,
) -> Option<Vec<ModelSpec>> {
    if raw.is_empty() {
        checks.error(
            0..0,
            "the manifest has no `[[model]]`",
            Some(format!("add\n\n{}\n", table_snippet("model"))),
        );
        return None;
    }
    let mut first_by_name: BTreeMap<String, Range<usize>> = BTreeMap::new();
    let mut models = Vec::with_capacity(raw.len());
    let mut all_valid = true;
    for model in raw {
        let spec = model_spec(checks, model, dir, strips);
        if let Some(spec) = &spec {
            let span = model.name.as_ref().map_or(model.mesh.span(), Located::span);
            if let Some(first) = first_by_name.get(&spec.name) {
                let first_line = checks.line_of(first);
                checks.error(
                    span,
                    format!("two models are named `{}`", spec.name),
                    Some(format!(
                        "the other one is on line {first_line}; give each [[model]] its own `name`"
                    )),
                );
                all_valid = false;
                continue;
            }
            first_by_name.insert(spec.name.clone(), span);
        }
        match spec {
            Some(spec) => models.push(spec),
            None => all_valid = false,
        }
    }
    all_valid.then_some(models)
}

/// One `[[model]]`.
fn model_spec(
    checks: &mut Checks<'_>,
    raw: &raw::Model,
    dir: &Path,
    strips: StripChoice,
) -> Option<ModelSpec> {
    let mesh = checks.text(&raw.mesh, "[[model]] mesh").map(|mesh| dir.join(mesh));
    let name = match &raw.name {
        Some(name) => checks.text(name, "[[model]] name").map(str::to_owned),
        None => mesh.as_ref().and_then(|mesh| {
            let stem = mesh.file_stem().map(|s| s.to_string_lossy().into_owned());
            if stem.is_none() {
                checks.error(
                    raw.mesh.span(),
                    "cannot name this model after its mesh file",
                    Some("give the [[model]] a `name`".into()),
                );
            }
            stem
        }),
    };
    let scale = checks.number_or(raw.scale.as_ref(), 1.0, &keys::SCALE);
    let format = match &raw.format {
        Some(format) => checks.choice(format, "mesh format", &MeshFormat::ALL, MeshFormat::name),
        None => mesh.as_ref().and_then(|mesh| format_of(checks, mesh, raw.mesh.span())),
    };
    let strips = strip_choice(checks, strips, &raw.algorithm, &raw.shape, &raw.direction);
    let repair = repair(checks, raw);
    let mesh = mesh?;
    Some(ModelSpec {
        name: name?,
        mesh_display: mesh.clone(),
        mesh,
        format: format?,
        scale: scale?,
        seed_face: raw.seed_face.as_ref().map(|f| FaceChoice {
            face: *f.get(),
            location: location_of(checks.source(), f.span().start),
        }),
        strips: strips?,
        repair: repair?,
    })
}

/// `repair` and `min_part_faces` of one `[[model]]`.
fn repair(checks: &mut Checks<'_>, raw: &raw::Model) -> Option<RepairOptions> {
    let defaults = RepairOptions::default();
    let mode = match &raw.repair {
        Some(name) => checks.choice(name, "repair mode", &RepairMode::ALL, RepairMode::name),
        None => Some(defaults.mode),
    };
    let min_part_faces = checks.count_or(
        raw.min_part_faces.as_ref(),
        defaults.min_part_faces,
        &keys::MIN_PART_FACES,
    );
    Some(RepairOptions { mode: mode?, min_part_faces: min_part_faces? })
}

/// `algorithm`, `shape` and `direction`, in `[strips]` or a `[[model]]`, over `inherited`.
fn strip_choice(
    checks: &mut Checks<'_>,
    inherited: StripChoice,
    algorithm: &Option<Located<String>>,
    shape: &Option<Located<String>>,
    direction: &Option<Located<String>>,
) -> Option<StripChoice> {
    let algorithm = match algorithm {
        Some(name) => {
            checks.choice(name, "strip algorithm", &StripAlgorithm::ALL, StripAlgorithm::name)
        }
        None => Some(inherited.algorithm),
    };
    let shape = match shape {
        Some(name) => checks.choice(name, "strip shape", &StripShape::ALL, StripShape::name),
        None => Some(inherited.shape),
    };
    let direction = match direction {
        Some(name) => checks.choice(name, "grid direction", &Direction::ALL, Direction::name),
        None => Some(inherited.direction),
    };
    Some(StripChoice {
        algorithm: algorithm?,
        shape: shape?,
        direction: direction?,
        economy: inherited.economy,
    })
}

/// `[output]`: formats checked by name, each once, kept in [`OutputFormat::ALL`] order.
fn output(checks: &mut Checks<'_>, raw: Option<&raw::Output>) -> Option<Output> {
    let Some(names) = raw.and_then(|o| o.formats.as_ref()) else {
        return Some(Output::svg_and_pdf());
    };
    let mut formats = Vec::new();
    let mut valid = true;
    for (index, name) in names.iter().enumerate() {
        let Some(format) =
            checks.choice(name, "output format", &OutputFormat::ALL, OutputFormat::name)
        else {
            valid = false;
            continue;
        };
        if let Some(first) = names[..index].iter().find(|n| n.get() == name.get()) {
            let first_line = checks.line_of(&first.span());
            checks.error(
                name.span(),
                format!("`{}` is listed twice in `formats`", name.get()),
                Some(format!("the first one is on line {first_line}; keep one of them")),
            );
            valid = false;
            continue;
        }
        formats.push(format);
    }
    formats.sort_unstable();
    valid.then_some(Output { formats })
}

/// The format a mesh file's extension names.
fn format_of(checks: &mut Checks<'_>, mesh: &Path, span: Range<usize>) -> Option<MeshFormat> {
    let extension = mesh.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    let found = extension.as_deref().and_then(MeshFormat::of_extension);
    if found.is_none() {
        let message = match &extension {
            Some(extension) => {
                format!("cannot tell the mesh format from the extension `.{extension}`")
            }
            None => "cannot tell the mesh format: the file has no extension".to_owned(),
        };
        let help = "set `format = \"obj\"`, `\"stl\"`, `\"gltf\"`, `\"ply\"` or `\"off\"` \
                    in this [[model]] (the readable extensions are .obj, .stl, .gltf, .glb, \
                    .ply and .off)";
        checks.error(span, message, Some(help.to_owned()));
    }
    found
}

/// Rewords a serde message from the TOML reader; returns the message and a hint.
fn explain_toml_message(message: &str, table: Option<&str>) -> (String, Option<String>) {
    let place = table.map(|t| format!(" in {t}")).unwrap_or_default();
    let quoted = backquoted(message);
    if let Some(rest) = message.strip_prefix("unknown field ") {
        let (unknown, known) = match quoted.split_first() {
            Some((unknown, known)) => (*unknown, known.to_vec()),
            None => (rest, Vec::new()),
        };
        let help = match closest(unknown, &known) {
            Some(close) => Some(format!("did you mean `{close}`?")),
            None if known.is_empty() => None,
            None => Some(format!("the keys here are {}", list(&known, "and"))),
        };
        return (format!("unknown key `{unknown}`{place}"), help);
    }
    if message.starts_with("missing field ")
        && let Some(key) = quoted.first()
    {
        let help = key_example(key).map(|example| format!("add `{example}`"));
        return (format!("missing `{key}`{place}"), help);
    }
    let kinds = [("invalid type: ", "wrong type"), ("invalid value: ", "wrong value")];
    for (prefix, kind) in kinds {
        let Some(rest) = message.strip_prefix(prefix) else { continue };
        let rest = rest
            .replace("expected f64", "expected a number")
            .replace("expected u32", "expected a whole number, 0 or more")
            .replace("expected u64", "expected a whole number, 0 or more");
        let help = rest
            .contains("expected a number")
            .then(|| "numbers are written without quotes, for example `0.38`".to_owned());
        return (format!("{kind}{place}: found {rest}"), help);
    }
    (format!("{message}{}", place), None)
}

/// The `backquoted` words of a serde message, in order.
fn backquoted(message: &str) -> Vec<&str> {
    message.split('`').skip(1).step_by(2).collect()
}

#[cfg(test)]
mod tests;

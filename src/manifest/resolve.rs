//! Manifest resolution: TOML text → [`raw::Manifest`] → validated [`Project`].
//!
//! [`load_manifest`] parses and resolves; [`resolve`] validates raw types that are already read.
//! Both report every problem they find at once, each with the file, the line and column of the
//! offending value (from [`raw::Located`] spans and the TOML reader's error spans) and a hint.
//! No IO happens here: the caller reads the file and hands over its text.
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

use super::raw::{self, Located};
use super::{
    AssemblyOrder, Bridges, CutterProfile, Direction, Economy, FaceChoice, Material, MeshFormat,
    ModelSpec, NestPacker, NestStrategy, Openings, Output, OutputFormat, Paper, Project,
    RepairMode, RepairOptions, SheetSize, SideUp, StripAlgorithm, StripChoice, StripShape,
    TagStyle, Tags,
};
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
    let mut report = Report { path, source, diagnostics: Vec::new() };
    let dir = manifest_dir(path);

    let name = report.non_empty(&raw.project.name, "[project] name");
    let out = match &raw.project.out {
        Some(out) => report.non_empty(out, "[project] out").map(|out| dir.join(out)),
        None => Some(dir.join(DEFAULT_OUT)),
    };
    let cutter = report.cutter(raw.cutter.as_ref(), read);
    let bed = cutter.as_ref().and_then(|c| c.bed.map(|b| (c.name.clone(), b)));
    let paper = report.paper(&raw.paper, bed, cutter.is_some());
    let tags = report.tags(raw.tags.as_ref());
    let bridges = report.bridges(raw.bridges.as_ref());
    let openings = raw.openings.as_ref().map(|o| report.openings(o, &tags));
    let materials = [raw.paper.a.as_ref(), raw.paper.b.as_ref()].map(|m| report.material(m));
    let strips = raw.strips.as_ref().map_or(Some(StripChoice::default()), |s| {
        let economy = match &s.economy {
            Some(name) => report.choice(name, "strip economy", &Economy::ALL, Economy::name)?,
            None => Economy::Balanced,
        };
        let inherited = StripChoice { economy, ..StripChoice::default() };
        report.strip_choice(inherited, &s.algorithm, &s.shape, &s.direction)
    });
    let nesting = report.nesting(raw.nesting.as_ref());
    let assembly = match raw.assembly.as_ref().and_then(|a| a.order.as_ref()) {
        Some(order) => {
            report.choice(order, "assembly order", &AssemblyOrder::ALL, AssemblyOrder::name)
        }
        None => Some(AssemblyOrder::Zigzag),
    };
    let models = strips.and_then(|strips| report.models(&raw.models, &dir, strips));
    let output = report.output(raw.output.as_ref());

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
        ) if report.diagnostics.is_empty() => Ok(Project {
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
        _ => Err(report.finish()),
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
    let mut report = Report { path, source: source.clone(), diagnostics: Vec::new() };
    let (root, syntax_errors) = DeTable::parse_recoverable(source);
    if !syntax_errors.is_empty() {
        // Recovery often reports a second error further along the same line; keep the first.
        let mut last_line = None;
        for error in &syntax_errors {
            let line = error.span().map(|span| location_of(source, span.start).line);
            if line.is_none() || line != last_line {
                report.toml_error(error, None);
            }
            last_line = line;
        }
        return (None, report.finish());
    }
    let whole = raw::Manifest::deserialize(toml::Deserializer::from(root.clone()));
    match whole {
        Ok(manifest) => (Some(manifest), Vec::new()),
        Err(error) => {
            let mut cleaned = root.clone();
            let only_unknown_keys = report.check_tables(cleaned.get_mut());
            if report.diagnostics.is_empty() {
                report.toml_error(&error, None);
                return (None, report.finish());
            }
            let manifest = only_unknown_keys
                .then(|| raw::Manifest::deserialize(toml::Deserializer::from(cleaned)).ok())
                .flatten();
            (manifest, report.finish())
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

// ---------------------------------------------------------------------------------------------
// Validation helpers.

/// Collects diagnostics for one manifest.
struct Report<'a> {
    path: &'a Path,
    source: Arc<str>,
    diagnostics: Vec<Diagnostic>,
}

/// What range a number must lie in.
#[derive(Clone, Copy)]
enum Bound {
    /// More than 0.
    Positive,
    /// 0 or more.
    NonNegative,
}

impl Report<'_> {
    /// Records an error at `span`.
    fn error(&mut self, span: Range<usize>, message: impl Into<String>, help: Option<String>) {
        let mut diagnostic =
            Diagnostic::error(message).in_file(self.path).at_span(self.source.clone(), span);
        diagnostic.help = help;
        self.diagnostics.push(diagnostic);
    }

    /// The diagnostics in the order they appear in the file.
    fn finish(mut self) -> Vec<Diagnostic> {
        self.diagnostics.sort_by_key(|d| d.span.as_ref().map_or(0, |s| s.start));
        self.diagnostics
    }

    /// The line `span` starts on (for "the first one is on line 3").
    fn line_of(&self, span: &Range<usize>) -> usize {
        location_of(&self.source, span.start).line
    }

    /// Records a TOML reader error, rewording serde's messages into the manifest's terms.
    /// `table` names where it happened (`[paper]`), when known.
    fn toml_error(&mut self, error: &toml::de::Error, table: Option<&str>) {
        let message = error.message().trim();
        let (message, help) = if message == "duplicate key"
            && let Some(key) = error.span().and_then(|span| self.source.get(span))
        {
            (format!("`{key}` is set twice"), Some("keep one of them".to_owned()))
        } else {
            explain_toml_message(message, table)
        };
        let mut diagnostic = Diagnostic::error(message).in_file(self.path);
        if let Some(span) = error.span() {
            diagnostic = diagnostic.at_span(self.source.clone(), span);
        }
        diagnostic.help = help;
        self.diagnostics.push(diagnostic);
    }

    /// Checks the top-level tables one by one: missing or misspelt tables, and each table's own
    /// type errors.
    ///
    /// Unknown keys are removed from `root` as they are reported; returns whether they were the
    /// only problems.
    fn check_tables(&mut self, root: &mut DeTable<'_>) -> bool {
        let mut clean = true;
        for (key, value) in root.iter_mut() {
            let name = key.get_ref().as_ref();
            clean &= match name {
                "project" => self.check_table::<raw::Project>(value, "[project]"),
                "paper" => self.check_table::<raw::Paper>(value, "[paper]"),
                "cutter" => self.check_table::<raw::Cutter>(value, "[cutter]"),
                "tags" => self.check_table::<raw::Tags>(value, "[tags]"),
                "bridges" => self.check_table::<raw::Bridges>(value, "[bridges]"),
                "openings" => self.check_table::<raw::Openings>(value, "[openings]"),
                "strips" => self.check_table::<raw::Strips>(value, "[strips]"),
                "nesting" => self.check_table::<raw::Nesting>(value, "[nesting]"),
                "assembly" => self.check_table::<raw::Assembly>(value, "[assembly]"),
                "output" => self.check_table::<raw::Output>(value, "[output]"),
                "model" => match value.get_mut() {
                    DeValue::Array(models) => {
                        let mut all = true;
                        for model in models.iter_mut() {
                            all &= self.check_table::<raw::Model>(model, "[[model]]");
                        }
                        all
                    }
                    _ => {
                        self.error(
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
                    self.error(key.span(), format!("unknown table `{name}`"), Some(help));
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
                self.error(0..0, format!("the manifest has {what}"), Some(help));
                clean = false;
            }
        }
        clean
    }

    /// Records the type errors of one table (serde stops at the first, so each unknown key is
    /// removed from the table as it is reported, and the table read again). Returns whether
    /// unknown keys were its only problems.
    fn check_table<T: for<'de> Deserialize<'de>>(
        &mut self,
        value: &mut Spanned<DeValue<'_>>,
        name: &str,
    ) -> bool {
        let span = value.span();
        let DeValue::Table(table) = value.get_mut() else {
            self.error(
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
            self.toml_error(&error, Some(name));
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

    /// A string that must not be empty (or only spaces).
    fn non_empty<'v>(&mut self, value: &'v Located<String>, what: &str) -> Option<&'v str> {
        if value.get().trim().is_empty() {
            self.error(value.span(), format!("{what} is empty"), None);
            return None;
        }
        Some(value.get())
    }

    /// A finite number within `bound` and at most `max` (mm).
    fn number(
        &mut self,
        value: &Located<f64>,
        what: &str,
        bound: Bound,
        max: Option<f64>,
    ) -> Option<f64> {
        let number = *value.get();
        let problem = if !number.is_finite() {
            Some(format!("{what} must be a finite number, not {number}"))
        } else {
            match bound {
                Bound::Positive if number <= 0.0 => {
                    Some(format!("{what} must be more than 0 (it is {number})"))
                }
                Bound::NonNegative if number < 0.0 => {
                    Some(format!("{what} must be 0 or more (it is {number})"))
                }
                _ => match max {
                    Some(max) if number > max => {
                        Some(format!("{what} must be at most {max} mm (it is {number} mm)"))
                    }
                    _ => None,
                },
            }
        };
        match problem {
            Some(message) => {
                self.error(value.span(), message, number_help(what));
                None
            }
            None => Some(number),
        }
    }

    /// An optional number with a default.
    fn number_or(
        &mut self,
        value: Option<&Located<f64>>,
        default: f64,
        what: &str,
        bound: Bound,
    ) -> Option<f64> {
        match value {
            Some(value) => self.number(value, what, bound, None),
            None => Some(default),
        }
    }

    /// `[paper]`.
    fn paper(
        &mut self,
        raw: &raw::Paper,
        bed: Option<(String, [f64; 2])>,
        cutter_known: bool,
    ) -> Option<Paper> {
        let thickness =
            self.number(&raw.thickness, "thickness", Bound::Positive, Some(MAX_THICKNESS));
        let compensation = match &raw.compensation {
            Some(value) => {
                self.number(value, "compensation", Bound::NonNegative, Some(MAX_THICKNESS))
            }
            None => thickness,
        };
        let sheet = match (&raw.sheet, bed) {
            (Some(sheet), _) => self.sheet(sheet),
            (None, Some((profile, [width, height]))) => {
                Some(SheetSize { width, height, name: Some(format!("{profile} bed")) })
            }
            (None, None) => {
                // An unknown profile is reported already; its bed cannot be known.
                if cutter_known {
                    self.diagnostics.push(
                        Diagnostic::error("`[paper] sheet` is missing")
                            .in_file(self.path)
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
        let margin =
            self.number_or(raw.margin.as_ref(), DEFAULT_MARGIN, "margin", Bound::NonNegative);
        let spacing =
            self.number_or(raw.spacing.as_ref(), DEFAULT_SPACING, "spacing", Bound::NonNegative);

        let (sheet, margin) = (sheet?, margin?);
        let printable = [sheet.width - 2.0 * margin, sheet.height - 2.0 * margin];
        if printable[0] <= 0.0 || printable[1] <= 0.0 {
            let span = raw.margin.as_ref().map_or(sheet_span.clone(), Located::span);
            self.error(
                span,
                format!(
                    "the sheet ({} × {} mm) is smaller than its margins (2 × {margin} mm)",
                    sheet.width, sheet.height
                ),
                Some("make `margin` smaller or `sheet` larger".into()),
            );
            return None;
        }
        let spacing = spacing?;
        if spacing >= printable[0] {
            let span = raw.spacing.as_ref().map_or(sheet_span.clone(), Located::span);
            self.error(
                span,
                format!(
                    "spacing ({spacing} mm) leaves no room for pieces: the printable width is {} mm",
                    printable[0]
                ),
                Some("spacing is the gap between pieces; a few millimetres is plenty".into()),
            );
            return None;
        }
        let side_up = match &raw.side_up {
            Some(name) => self.choice(name, "side_up", &SideUp::ALL, SideUp::name)?,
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
    fn sheet(&mut self, raw: &Located<raw::Sheet>) -> Option<SheetSize> {
        match raw.get() {
            raw::Sheet::Named(name) => {
                let found = SHEET_SIZES.iter().find(|(known, ..)| known.eq_ignore_ascii_case(name));
                match found {
                    Some(&(known, width, height)) => {
                        Some(SheetSize { width, height, name: Some(known.to_owned()) })
                    }
                    None => {
                        let names: Vec<&str> = SHEET_SIZES.iter().map(|(n, ..)| *n).collect();
                        self.error(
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
            &raw::Sheet::Custom([width, height]) => {
                let valid = |side: f64| side.is_finite() && side > 0.0 && side <= MAX_SHEET_SIDE;
                if valid(width) && valid(height) {
                    Some(SheetSize { width, height, name: None })
                } else {
                    self.error(
                        raw.span(),
                        format!("the sheet size [{width}, {height}] is not usable"),
                        Some(format!(
                            "width and height are millimetres, each more than 0 and at most {MAX_SHEET_SIDE}"
                        )),
                    );
                    None
                }
            }
        }
    }

    /// `[cutter]`: a built-in or custom profile with the manifest's keys over it.
    fn cutter(
        &mut self,
        raw: Option<&raw::Cutter>,
        read: super::cutter::ReadFile<'_>,
    ) -> Option<CutterProfile> {
        match super::cutter::resolve(raw, self.path, &self.source, read) {
            Ok(profile) => Some(profile),
            Err(mut problems) => {
                self.diagnostics.append(&mut problems);
                None
            }
        }
    }

    /// `[tags]`.
    fn tags(&mut self, raw: Option<&raw::Tags>) -> Option<Tags> {
        let style = match raw.and_then(|t| t.style.as_ref()) {
            None => Some(TagStyle::Engrave),
            Some(style) => match style.get().as_str() {
                "engrave" => Some(TagStyle::Engrave),
                "none" => Some(TagStyle::None),
                other => {
                    self.error(
                        style.span(),
                        format!("unknown tag style `{other}`"),
                        Some("use `\"engrave\"` or `\"none\"`".into()),
                    );
                    None
                }
            },
        };
        let size = raw.and_then(|t| t.size.as_ref());
        let size = self.number_or(size, DEFAULT_TAG_SIZE, "tag size", Bound::Positive);
        let marks = raw.and_then(|t| t.marks.as_ref()).is_none_or(|m| *m.get());
        let mark_size = raw.and_then(|t| t.mark_size.as_ref());
        let mark_size = self.number_or(mark_size, DEFAULT_MARK_SIZE, "mark size", Bound::Positive);
        Some(Tags { style: style?, size: size?, marks, mark_size: mark_size? })
    }

    /// `[bridges]`; `None` only after an error (reported).
    fn bridges(&mut self, raw: Option<&raw::Bridges>) -> Option<Bridges> {
        let Some(raw) = raw else { return Some(Bridges::NONE) };
        let width = match &raw.width {
            Some(value) => {
                self.number(value, "bridge width", Bound::NonNegative, Some(Bridges::MAX_WIDTH))
            }
            None => Some(Bridges::DEFAULT_WIDTH),
        };
        let spacing = self.number_or(
            raw.spacing.as_ref(),
            Bridges::DEFAULT_SPACING,
            "bridge spacing",
            Bound::Positive,
        );
        Some(Bridges { width: width?, spacing: spacing? })
    }

    /// `[openings]`; `None` only after an error (reported). Faces carrying a tag get none when
    /// tags are drawn.
    fn openings(&mut self, raw: &raw::Openings, tags: &Option<Tags>) -> Option<Openings> {
        let inset = match &raw.inset {
            Some(value) => {
                self.number(value, "opening inset", Bound::Positive, None).and_then(|inset| {
                    if inset >= Openings::MIN_INSET {
                        return Some(inset);
                    }
                    self.error(
                        value.span(),
                        format!(
                            "opening inset must be at least {} mm (it is {inset} mm)",
                            Openings::MIN_INSET
                        ),
                        number_help("opening inset"),
                    );
                    None
                })
            }
            None => Some(Openings::DEFAULT_INSET),
        };
        let min_size = self.number_or(
            raw.min_size.as_ref(),
            Openings::DEFAULT_MIN_SIZE,
            "opening min_size",
            Bound::Positive,
        );
        let clear_of_tags = tags.as_ref().is_none_or(|t| t.style == TagStyle::Engrave);
        Some(Openings { inset: inset?, min_size: min_size?, clear_of_tags })
    }

    /// `[paper.a]` or `[paper.b]`, defaults applied; `None` only after an error (reported).
    fn material(&mut self, raw: Option<&raw::Material>) -> Option<Material> {
        let default = Material::default_card();
        let Some(raw) = raw else { return Some(default) };
        let name = match &raw.name {
            Some(name) => self.non_empty(name, "the card's `name`").map(|n| n.trim().to_owned()),
            None => Some(default.name),
        };
        let color = match &raw.color {
            Some(color) => {
                let text = color.get().trim();
                let hex = text.strip_prefix('#').unwrap_or("");
                if hex.len() == 6 && hex.chars().all(|c| c.is_ascii_hexdigit()) {
                    Some(text.to_ascii_lowercase())
                } else {
                    self.error(
                        color.span(),
                        format!("`{text}` is not a colour of the form \"#rrggbb\""),
                        Some("write the colour as # and six hex digits: \"#ffffff\" is white, \"#000000\" black".into()),
                    );
                    None
                }
            }
            None => Some(default.color),
        };
        Some(Material { name: name?, color: color? })
    }

    /// `[nesting]`.
    fn nesting(&mut self, raw: Option<&raw::Nesting>) -> Option<NestStrategy> {
        let defaults = NestStrategy::default();
        let Some(raw) = raw else { return Some(defaults) };
        let packer = match &raw.packer {
            Some(name) => self.choice(name, "packer", &NestPacker::ALL, NestPacker::name),
            None => Some(defaults.packer),
        };
        let rotations = match &raw.rotations {
            Some(value) => self.count(value, "rotations", NestStrategy::MAX_ROTATIONS),
            None => Some(defaults.rotations),
        };
        let effort = match &raw.effort {
            Some(value) => self.count(value, "effort", NestStrategy::MAX_EFFORT),
            None => Some(defaults.effort),
        };
        let seed = raw.seed.as_ref().map_or(defaults.seed, |s| *s.get());
        Some(NestStrategy { packer: packer?, rotations: rotations?, seed, effort: effort? })
    }

    /// A whole number from 1 to `max`.
    fn count(&mut self, value: &Located<u32>, what: &str, max: u32) -> Option<u32> {
        let n = *value.get();
        if (1..=max).contains(&n) {
            return Some(n);
        }
        self.error(
            value.span(),
            format!("{what} must be from 1 to {max} (it is {n})"),
            number_help(what),
        );
        None
    }

    /// `[[model]]` entries.
    fn models(
        &mut self,
        raw: &[raw::Model],
        dir: &Path,
        strips: StripChoice,
    ) -> Option<Vec<ModelSpec>> {
        if raw.is_empty() {
            self.error(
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
            let spec = self.model(model, dir, strips);
            if let Some(spec) = &spec {
                let span = model.name.as_ref().map_or(model.mesh.span(), Located::span);
                if let Some(first) = first_by_name.get(&spec.name) {
                    let first_line = self.line_of(first);
                    self.error(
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
    fn model(&mut self, raw: &raw::Model, dir: &Path, strips: StripChoice) -> Option<ModelSpec> {
        let mesh = self.non_empty(&raw.mesh, "[[model]] mesh").map(|mesh| dir.join(mesh));
        let name = match &raw.name {
            Some(name) => self.non_empty(name, "[[model]] name").map(str::to_owned),
            None => mesh.as_ref().and_then(|mesh| {
                let stem = mesh.file_stem().map(|s| s.to_string_lossy().into_owned());
                if stem.is_none() {
                    self.error(
                        raw.mesh.span(),
                        "cannot name this model after its mesh file",
                        Some("give the [[model]] a `name`".into()),
                    );
                }
                stem
            }),
        };
        let scale = self.number_or(raw.scale.as_ref(), 1.0, "scale", Bound::Positive);
        let format = match &raw.format {
            Some(format) => self.format_named(format),
            None => mesh.as_ref().and_then(|mesh| self.format_of(mesh, raw.mesh.span())),
        };
        let strips = self.strip_choice(strips, &raw.algorithm, &raw.shape, &raw.direction);
        let repair = self.repair(raw);
        let mesh = mesh?;
        Some(ModelSpec {
            name: name?,
            mesh_display: mesh.clone(),
            mesh,
            format: format?,
            scale: scale?,
            seed_face: raw.seed_face.as_ref().map(|f| FaceChoice {
                face: *f.get(),
                location: location_of(&self.source, f.span().start),
            }),
            strips: strips?,
            repair: repair?,
        })
    }

    /// `repair` and `min_part_faces` of one `[[model]]`.
    fn repair(&mut self, raw: &raw::Model) -> Option<RepairOptions> {
        let defaults = RepairOptions::default();
        let mode = match &raw.repair {
            Some(name) => self.choice(name, "repair mode", &RepairMode::ALL, RepairMode::name),
            None => Some(defaults.mode),
        };
        let min_part_faces = match &raw.min_part_faces {
            Some(value) => self.count(value, "min_part_faces", RepairOptions::MAX_MIN_PART_FACES),
            None => Some(defaults.min_part_faces),
        };
        Some(RepairOptions { mode: mode?, min_part_faces: min_part_faces? })
    }

    /// `algorithm`, `shape` and `direction`, in `[strips]` or a `[[model]]`, over `inherited`.
    fn strip_choice(
        &mut self,
        inherited: StripChoice,
        algorithm: &Option<Located<String>>,
        shape: &Option<Located<String>>,
        direction: &Option<Located<String>>,
    ) -> Option<StripChoice> {
        let algorithm = match algorithm {
            Some(name) => {
                self.choice(name, "strip algorithm", &StripAlgorithm::ALL, StripAlgorithm::name)
            }
            None => Some(inherited.algorithm),
        };
        let shape = match shape {
            Some(name) => self.choice(name, "strip shape", &StripShape::ALL, StripShape::name),
            None => Some(inherited.shape),
        };
        let direction = match direction {
            Some(name) => self.choice(name, "grid direction", &Direction::ALL, Direction::name),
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
    fn output(&mut self, raw: Option<&raw::Output>) -> Option<Output> {
        let Some(names) = raw.and_then(|o| o.formats.as_ref()) else {
            return Some(Output::svg_and_pdf());
        };
        let mut formats = Vec::new();
        let mut valid = true;
        for (index, name) in names.iter().enumerate() {
            let Some(format) =
                self.choice(name, "output format", &OutputFormat::ALL, OutputFormat::name)
            else {
                valid = false;
                continue;
            };
            if let Some(first) = names[..index].iter().find(|n| n.get() == name.get()) {
                let first_line = self.line_of(&first.span());
                self.error(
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

    /// One of a fixed set of names (`what` for the message), or the error listing them.
    fn choice<T: Copy>(
        &mut self,
        value: &Located<String>,
        what: &str,
        all: &[T],
        name: fn(T) -> &'static str,
    ) -> Option<T> {
        let found = all.iter().copied().find(|&t| name(t) == value.get().as_str());
        if found.is_none() {
            let known: Vec<&str> = all.iter().map(|&t| name(t)).collect();
            let mut help = format!("the choices are {}", list(&known, "and"));
            if let Some(close) = closest(value.get(), &known) {
                help = format!("did you mean `{close}`? {help}");
            }
            self.error(value.span(), format!("unknown {what} `{}`", value.get()), Some(help));
        }
        found
    }

    /// `format = "..."`.
    fn format_named(&mut self, format: &Located<String>) -> Option<MeshFormat> {
        let name = format.get();
        let found = MeshFormat::ALL.into_iter().find(|f| f.name() == name.as_str());
        if found.is_none() {
            let formats = MeshFormat::ALL.map(MeshFormat::name);
            let help = match closest(&name.to_ascii_lowercase(), &formats) {
                Some(known) => format!("did you mean `{known}`?"),
                None => {
                    format!("the formats are {} (`gltf` also reads `.glb`)", list(&formats, "and"))
                }
            };
            self.error(format.span(), format!("unknown mesh format `{name}`"), Some(help));
        }
        found
    }

    /// The format a mesh file's extension names.
    fn format_of(&mut self, mesh: &Path, span: Range<usize>) -> Option<MeshFormat> {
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
            self.error(span, message, Some(help.to_owned()));
        }
        found
    }
}

/// A hint for a number that is out of range.
fn number_help(what: &str) -> Option<String> {
    Some(
        match what {
            "thickness" => "the paper thickness in mm: printer paper is about 0.1, card 0.2 to 0.4",
            "compensation" => "the distance in mm between the two layers; 0 turns it off",
            "margin" => "the free band in mm along each sheet edge",
            "spacing" => "the gap in mm between pieces",
            "tag size" => "the tags' largest letter height in mm",
            "mark size" => "the mating marks' largest letter height in mm",
            "bridge width" => "the length in mm of each uncut gap, 0 for none; 1 is typical",
            "bridge spacing" => "about how far apart in mm the gaps are along an outline",
            "opening inset" => "the width in mm of the paper frame left around each opening",
            "opening min_size" => "the narrowest opening in mm worth cutting",
            "rotations" => "how many ways a strip may be turned: 4 for quarter turns, 1 for none",
            "effort" => "how many whole nests the nester tries, keeping the best; 4 is the default",
            "scale" => "millimetres per mesh unit: 1 for a mesh in mm, 10 for cm, 1000 for m",
            _ => return None,
        }
        .to_owned(),
    )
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

/// `` `a`, `b` and `c` ``.
pub(super) fn list(items: &[&str], conjunction: &str) -> String {
    let quoted: Vec<String> = items.iter().map(|item| format!("`{item}`")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} {conjunction} {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The candidate closest to `word`, if it is close enough to be a likely typo.
pub(super) fn closest<'c>(word: &str, candidates: &[&'c str]) -> Option<&'c str> {
    let limit = (word.chars().count() / 3).max(2);
    candidates
        .iter()
        .map(|candidate| (levenshtein(word, candidate), *candidate))
        .filter(|&(distance, candidate)| distance <= limit && distance < candidate.chars().count())
        .min_by_key(|&(distance, _)| distance)
        .map(|(_, candidate)| candidate)
}

/// Edit distance (insertions, deletions, substitutions) between two strings, by characters.
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = Vec::with_capacity(b.len() + 1);
        current.push(i + 1);
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != *cb);
            current.push(substitution.min(previous[j + 1] + 1).min(current[j] + 1));
        }
        previous = current;
    }
    previous[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    const MANIFEST: &str = "projects/sine/twofold.toml";

    const EXAMPLE: &str = r#"#:schema ../../schemas/twofold.schema.json
[project]
name = "sine-wave"
out = "out"
[paper]
thickness = 0.38
compensation = 0.38
sheet = "A3"
margin = 5.0
spacing = 2.0
[cutter]
profile = "laser"
[tags]
style = "engrave"
size = 4.0
[[model]]
name = "wave"
mesh = "wave.obj"
scale = 1.0
format = "obj"
seed_face = 0
"#;

    /// The smallest valid manifest, for tests to extend.
    const MINIMAL: &str = r#"[project]
name = "p"
[paper]
thickness = 0.3
sheet = "A4"
[[model]]
mesh = "m.obj"
"#;

    fn check(text: &str) -> Result<Project, Vec<Diagnostic>> {
        load_manifest(Path::new(MANIFEST), text)
    }

    /// The diagnostics of a manifest that must fail.
    fn errors(text: &str) -> Vec<Diagnostic> {
        match check(text) {
            Ok(project) => panic!("expected errors, got {project:#?}"),
            Err(diagnostics) => {
                assert!(!diagnostics.is_empty(), "an error must come with diagnostics");
                for d in &diagnostics {
                    assert_eq!(d.file.as_deref(), Some(Path::new(MANIFEST)));
                }
                diagnostics
            }
        }
    }

    /// The single diagnostic of a manifest that must fail.
    fn error(text: &str) -> Diagnostic {
        let mut diagnostics = errors(text);
        assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
        diagnostics.remove(0)
    }

    fn line(d: &Diagnostic) -> usize {
        d.location.expect("location").line
    }

    fn help(d: &Diagnostic) -> &str {
        d.help.as_deref().unwrap_or("")
    }

    fn ok(text: &str) -> Project {
        match check(text) {
            Ok(project) => project,
            Err(diagnostics) => panic!("{diagnostics:#?}"),
        }
    }

    #[test]
    fn full_example_resolves() {
        let project = ok(EXAMPLE);
        assert_eq!(project.manifest_path, Path::new(MANIFEST));
        assert_eq!(project.name, "sine-wave");
        assert_eq!(project.out_dir, Path::new("projects/sine/out"));
        assert_eq!(
            project.paper,
            Paper {
                thickness: 0.38,
                compensation: 0.38,
                sheet: SheetSize { width: 420.0, height: 297.0, name: Some("A3".into()) },
                margin: 5.0,
                spacing: 2.0,
                side_up: SideUp::Gluing,
            }
        );
        assert_eq!(project.cutter, cutter_profile("laser").expect("laser"));
        assert_eq!(project.cutter.cut.color, "#ff0000");
        assert_eq!(
            project.tags,
            Tags { style: TagStyle::Engrave, size: 4.0, marks: true, mark_size: 2.0 }
        );
        assert_eq!(
            project.models,
            vec![ModelSpec {
                name: "wave".into(),
                mesh: PathBuf::from("projects/sine/wave.obj"),
                mesh_display: PathBuf::from("projects/sine/wave.obj"),
                format: MeshFormat::Obj,
                scale: 1.0,
                seed_face: Some(FaceChoice {
                    face: 0,
                    location: crate::diagnostic::Location {
                        line: EXAMPLE.lines().position(|l| l.starts_with("seed_face")).unwrap() + 1,
                        column: 13,
                    },
                }),
                strips: StripChoice::default(),
                repair: RepairOptions::default(),
            }]
        );
    }

    #[test]
    fn strip_algorithm_defaults_and_per_model_choice() {
        let project = ok(MINIMAL);
        assert_eq!(project.models[0].strips, StripChoice::default());
        assert_eq!(project.models[0].strips.algorithm, StripAlgorithm::Auto);
        assert_eq!(project.assembly, AssemblyOrder::Zigzag);
        let text = MINIMAL.replace(
            "[[model]]",
            "[strips]\nalgorithm = \"cover\"\nshape = \"tree\"\ndirection = \"v\"\n\
             [assembly]\norder = \"pairs\"\n[[model]]",
        );
        let project = ok(&text);
        assert_eq!(
            project.models[0].strips,
            StripChoice {
                algorithm: StripAlgorithm::Cover,
                shape: StripShape::Tree,
                direction: Direction::V,
                economy: Economy::Balanced,
            }
        );
        assert_eq!(project.assembly, AssemblyOrder::Pairs);
        let text = format!("{MINIMAL}algorithm = \"paper\"\nshape = \"chain\"\n");
        let text = text.replace(
            "[[model]]",
            "[strips]\nalgorithm = \"cover\"\nshape = \"tree\"\ndirection = \"v\"\n[[model]]",
        );
        assert_eq!(
            ok(&text).models[0].strips,
            StripChoice {
                algorithm: StripAlgorithm::Paper,
                shape: StripShape::Chain,
                direction: Direction::V,
                economy: Economy::Balanced,
            },
            "the model's own keys win, the rest is inherited"
        );
    }

    #[test]
    fn bridges_openings_and_cards_default_and_resolve() {
        let project = ok(MINIMAL);
        assert_eq!(project.bridges, Bridges::NONE);
        assert_eq!(project.openings, None);
        assert_eq!(project.materials, [Material::default_card(), Material::default_card()]);
        let text = MINIMAL.replace(
            "[[model]]",
            "[paper.b]\nname = \"black 300 g card\"\ncolor = \"#1A1A1A\"\n[bridges]\n\
             [openings]\nmin_size = 6\n[tags]\nstyle = \"none\"\n[[model]]",
        );
        let project = ok(&text);
        assert_eq!(project.bridges, Bridges { width: 1.0, spacing: 60.0 });
        assert_eq!(
            project.openings,
            Some(Openings { inset: 4.0, min_size: 6.0, clear_of_tags: false })
        );
        assert_eq!(project.materials[0], Material::default_card());
        assert_eq!(
            project.materials[1],
            Material { name: "black 300 g card".into(), color: "#1a1a1a".into() }
        );
    }

    #[test]
    fn bridge_opening_and_card_mistakes_are_all_reported() {
        // An unknown key inside `[paper.a]` is an error on its line.
        let text = MINIMAL.replace("[[model]]", "[paper.a]\ncolour = \"#ffffff\"\n[[model]]");
        let problems = check(&text).expect_err("unknown key");
        assert_eq!(problems.len(), 1, "{problems:#?}");
        assert!(problems[0].message.contains("unknown key `colour`"), "{problems:?}");
        assert_eq!(line(&problems[0]), 7);
        // Wrong values are all reported in one run.
        let text = MINIMAL.replace(
            "[[model]]",
            "[paper.b]\ncolor = \"black\"\n[bridges]\nwidth = -1\n[openings]\ninset = 0.1\n\
             [[model]]",
        );
        let problems = check(&text).expect_err("three mistakes");
        let messages: Vec<&str> = problems.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(problems.len(), 3, "{messages:#?}");
        assert!(messages[0].contains("`black` is not a colour"), "{messages:?}");
        assert_eq!(line(&problems[0]), 7);
        assert!(messages[1].contains("bridge width must be 0 or more"), "{messages:?}");
        assert_eq!(line(&problems[1]), 9);
        assert!(messages[2].contains("opening inset must be at least 0.5 mm"), "{messages:?}");
        assert_eq!(line(&problems[2]), 11);
    }

    #[test]
    fn unknown_strip_algorithm_lists_the_known_ones() {
        let text = MINIMAL.replace("[[model]]", "[strips]\nalgorithm = \"cuver\"\n[[model]]");
        let problems = check(&text).expect_err("unknown algorithm");
        assert_eq!(problems.len(), 1);
        assert!(problems[0].message.contains("cuver"), "{}", problems[0].message);
        assert!(problems[0].help.as_deref().unwrap_or("").contains("`cover`"));
    }

    #[test]
    fn unknown_shape_direction_and_order_are_all_reported() {
        let text = MINIMAL.replace(
            "[[model]]",
            "[strips]\nshape = \"tee\"\ndirection = \"w\"\n[assembly]\norder = \"pair\"\n[[model]]",
        );
        let problems = check(&text).expect_err("three unknown names");
        assert_eq!(problems.len(), 3, "{problems:#?}");
        assert!(problems.iter().any(|p| p.message.contains("strip shape `tee`")));
        assert!(problems.iter().any(|p| p.message.contains("grid direction `w`")));
        let order = problems.iter().find(|p| p.message.contains("assembly order `pair`"));
        assert!(order.and_then(|p| p.help.as_deref()).unwrap_or("").contains("`pairs`"));
    }

    #[test]
    fn nesting_defaults_and_choices() {
        assert_eq!(ok(MINIMAL).nesting, NestStrategy::default());
        assert_eq!(NestStrategy::default().packer, NestPacker::TrueShape);
        let text = MINIMAL.replace(
            "[[model]]",
            "[nesting]\npacker = \"shelf\"\nrotations = 8\nseed = 42\neffort = 2\n[[model]]",
        );
        assert_eq!(
            ok(&text).nesting,
            NestStrategy { packer: NestPacker::Shelf, rotations: 8, seed: 42, effort: 2 }
        );
    }

    #[test]
    fn nesting_mistakes_are_all_reported() {
        let text = MINIMAL.replace(
            "[[model]]",
            "[nesting]\npacker = \"true_shape\"\nrotations = 0\neffort = 1000\n[[model]]",
        );
        let problems = errors(&text);
        assert_eq!(problems.iter().map(line).collect::<Vec<_>>(), vec![7, 8, 9], "{problems:#?}");
        assert!(help(&problems[0]).contains("did you mean `true-shape`?"), "{problems:#?}");
        assert!(problems[1].message.contains("rotations must be from 1 to 64"));
        assert!(problems[2].message.contains("effort must be from 1 to 100"));
        let d = error(&MINIMAL.replace("[[model]]", "[nesting]\nrotation = 4\n[[model]]"));
        assert!(d.message.contains("unknown key `rotation` in [nesting]"), "{d:#?}");
        assert!(help(&d).contains("`rotations`"), "{d:#?}");
        let d = error(&MINIMAL.replace("[[model]]", "[nesting]\nseed = -1\n[[model]]"));
        assert!(d.message.contains("whole number"), "{d:#?}");
        let d = error(&format!("{MINIMAL}[nestng]\n"));
        assert!(help(&d).contains("`nesting`"), "{d:#?}");
    }

    #[test]
    fn defaults_apply() {
        let project = ok(MINIMAL);
        assert_eq!(project.out_dir, Path::new("projects/sine/out"));
        assert_eq!(project.paper.compensation, 0.3);
        assert_eq!(project.paper.margin, DEFAULT_MARGIN);
        assert_eq!(project.paper.spacing, DEFAULT_SPACING);
        assert_eq!(project.cutter.name, "laser");
        assert_eq!(
            project.tags,
            Tags {
                style: TagStyle::Engrave,
                size: DEFAULT_TAG_SIZE,
                marks: true,
                mark_size: DEFAULT_MARK_SIZE
            }
        );
        assert_eq!(project.paper.side_up, SideUp::Gluing);
        let model = &project.models[0];
        assert_eq!((model.name.as_str(), model.format, model.scale), ("m", MeshFormat::Obj, 1.0));
        assert_eq!(model.seed_face, None);
    }

    #[test]
    fn bare_manifest_name_resolves_against_dot() {
        let project = load_manifest(Path::new("twofold.toml"), MINIMAL).expect("valid");
        assert_eq!(project.out_dir, Path::new("./out"));
        assert_eq!(project.models[0].mesh, Path::new("./m.obj"));
    }

    #[test]
    fn drag_knife_profile_and_no_tags() {
        let text =
            format!("{MINIMAL}[cutter]\nprofile = \"drag-knife\"\n[tags]\nstyle = \"none\"\n");
        let project = ok(&text);
        assert_eq!(project.cutter.perforation, crate::manifest::Perforation { cut: 3.0, gap: 1.5 });
        assert_eq!(project.cutter.engrave, None);
        assert_eq!(project.tags.style, TagStyle::None);
    }

    #[test]
    fn side_up_and_marks() {
        let text = MINIMAL.replace("thickness = 0.3", "thickness = 0.3\nside_up = \"exposed\"");
        let text = format!("{text}[tags]\nmarks = false\nmark_size = 1.5\n");
        let project = ok(&text);
        assert_eq!(project.paper.side_up, SideUp::Exposed);
        assert!(!project.tags.marks);
        assert_eq!(project.tags.mark_size, 1.5);
        let text = MINIMAL.replace("thickness = 0.3", "thickness = 0.3\nside_up = \"glueing\"");
        let text = format!("{text}[tags]\nmark_size = 0\n");
        let problems = errors(&text);
        assert_eq!(problems.len(), 2, "{problems:#?}");
        assert!(problems[0].message.contains("unknown side_up `glueing`"), "{problems:#?}");
        assert!(help(&problems[0]).contains("did you mean `gluing`?"), "{problems:#?}");
        assert_eq!(line(&problems[0]), 5);
        assert!(problems[1].message.contains("mark size must be more than 0"), "{problems:#?}");
    }

    #[test]
    fn compensation_zero_turns_it_off() {
        let text = MINIMAL.replace("thickness = 0.3", "thickness = 0.3\ncompensation = 0");
        assert_eq!(ok(&text).paper.compensation, 0.0);
    }

    #[test]
    fn unknown_key_suggests_the_known_one() {
        let text = "[paper]\nsheet = \"A4\"\nthikness = 0.3\n[project]\nname = \"p\"\n[[model]]\nmesh = \"m.obj\"\n";
        let d = error(text);
        assert_eq!(d.location.expect("location").line, 3);
        assert_eq!(d.location.expect("location").column, 1);
        assert!(d.message.contains("thikness"), "{d:#?}");
        assert!(help(&d).contains("`thickness`"), "{d:#?}");
    }

    #[test]
    fn unknown_keys_and_wrong_values_are_reported_in_one_run() {
        let text = "[project]\nname = \"p\"\ncolour = 1\n[paper]\nthickness = -1\nsheet = \"A9\"\n\
                    spacin = 2\n[[model]]\nmesh = \"m.obj\"\nscal = 2\n";
        let diagnostics = errors(text);
        let lines: Vec<usize> = diagnostics.iter().map(line).collect();
        assert_eq!(lines, [3, 7, 10, 5, 6], "{diagnostics:#?}");
        assert!(diagnostics[1].message.contains("spacin"));
        assert!(diagnostics[3].message.contains("thickness must be more than 0"));
        assert!(diagnostics[4].message.contains("A9"));
    }

    #[test]
    fn unknown_table_suggests_the_known_one() {
        let d = error(&format!("{MINIMAL}[tag]\nsize = 3\n"));
        assert_eq!(line(&d), 8);
        assert!(help(&d).contains("`tags`"), "{d:#?}");
    }

    #[test]
    fn wrong_type_names_its_line() {
        let d = error(&MINIMAL.replace("thickness = 0.3", "thickness = \"thin\""));
        assert_eq!(line(&d), 4);
        assert!(d.message.contains("expected a number"), "{d:#?}");
    }

    #[test]
    fn negative_thickness() {
        let d = error(&MINIMAL.replace("0.3", "-0.3"));
        assert_eq!(line(&d), 4);
        assert!(d.message.contains("more than 0"), "{d:#?}");
    }

    #[test]
    fn nan_thickness() {
        let d = error(&MINIMAL.replace("0.3", "nan"));
        assert_eq!(line(&d), 4);
        assert!(d.message.contains("finite"), "{d:#?}");
    }

    #[test]
    fn too_thick() {
        let d = error(&MINIMAL.replace("0.3", "6"));
        assert!(d.message.contains("at most 5 mm"), "{d:#?}");
    }

    #[test]
    fn sheet_smaller_than_margins() {
        let text = MINIMAL.replace("sheet = \"A4\"", "sheet = \"A3\"\nmargin = 200");
        let d = error(&text);
        assert_eq!(line(&d), 6);
        assert_eq!(d.message, "the sheet (420 × 297 mm) is smaller than its margins (2 × 200 mm)");
    }

    #[test]
    fn spacing_wider_than_printable_area() {
        let text =
            MINIMAL.replace("sheet = \"A4\"", "sheet = [100, 100]\nmargin = 10\nspacing = 80");
        let d = error(&text);
        assert_eq!(line(&d), 7);
        assert!(d.message.contains("printable width is 80 mm"), "{d:#?}");
    }

    #[test]
    fn unknown_sheet_name_lists_names() {
        let d = error(&MINIMAL.replace("\"A4\"", "\"A5\""));
        assert_eq!(line(&d), 5);
        for name in ["A4", "A3", "A2", "A1", "letter", "tabloid"] {
            assert!(help(&d).contains(name), "{d:#?}");
        }
    }

    #[test]
    fn sheet_names_ignore_case() {
        let sheet = ok(&MINIMAL.replace("\"A4\"", "\"Tabloid\"")).paper.sheet;
        assert_eq!(sheet, SheetSize { width: 431.8, height: 279.4, name: Some("tabloid".into()) });
    }

    #[test]
    fn custom_sheet() {
        let sheet = ok(&MINIMAL.replace("\"A4\"", "[812, 508]")).paper.sheet;
        assert_eq!(sheet, SheetSize { width: 812.0, height: 508.0, name: None });
    }

    #[test]
    fn custom_sheet_out_of_range() {
        let d = error(&MINIMAL.replace("\"A4\"", "[20000, 0]"));
        assert_eq!(line(&d), 5);
    }

    #[test]
    fn custom_sheet_needs_two_sides() {
        let d = error(&MINIMAL.replace("\"A4\"", "[812]"));
        assert_eq!(line(&d), 5);
    }

    #[test]
    fn duplicate_model_names() {
        let text = format!("{MINIMAL}[[model]]\nname = \"m\"\nmesh = \"other.stl\"\n");
        let d = error(&text);
        assert_eq!(line(&d), 9);
        assert!(d.message.contains("`m`"), "{d:#?}");
        assert!(help(&d).contains("line 7"), "{d:#?}");
    }

    #[test]
    fn unknown_mesh_extension() {
        let d = error(&MINIMAL.replace("m.obj", "m.3ds"));
        assert_eq!(line(&d), 7);
        assert!(help(&d).contains("format"), "{d:#?}");
        assert!(help(&d).contains(".ply and .off"), "{d:#?}");
    }

    #[test]
    fn ply_and_off_by_extension_or_name() {
        assert_eq!(ok(&MINIMAL.replace("m.obj", "m.PLY")).models[0].format, MeshFormat::Ply);
        assert_eq!(ok(&MINIMAL.replace("m.obj", "m.off")).models[0].format, MeshFormat::Off);
        let named = MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.txt\"\nformat = \"off\"");
        assert_eq!(ok(&named).models[0].format, MeshFormat::Off);
        let d = error(&MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.obj\"\nformat = \"plyy\""));
        assert!(help(&d).contains("did you mean `ply`?"), "{d:#?}");
    }

    #[test]
    fn repair_defaults_and_choices() {
        assert_eq!(ok(MINIMAL).models[0].repair, RepairOptions::default());
        assert_eq!(RepairOptions::default().min_part_faces, 3);
        let text = MINIMAL.replace(
            "mesh = \"m.obj\"",
            "mesh = \"m.obj\"\nrepair = \"strict\"\nmin_part_faces = 1",
        );
        let repair = ok(&text).models[0].repair;
        assert_eq!((repair.mode, repair.min_part_faces), (RepairMode::Strict, 1));
        let d =
            error(&MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.obj\"\nrepair = \"strikt\""));
        assert!(d.message.contains("unknown repair mode `strikt`"), "{d:#?}");
        assert!(help(&d).contains("did you mean `strict`?"), "{d:#?}");
        let d = error(&MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.obj\"\nmin_part_faces = 0"));
        assert!(d.message.contains("min_part_faces must be from 1 to 1000000"), "{d:#?}");
    }

    #[test]
    fn format_overrides_extension() {
        let text = MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.mesh\"\nformat = \"stl\"");
        assert_eq!(ok(&text).models[0].format, MeshFormat::Stl);
        let text = MINIMAL.replace("m.obj", "M.GLB");
        assert_eq!(ok(&text).models[0].format, MeshFormat::Gltf);
    }

    #[test]
    fn unknown_profile_lists_builtins() {
        let d = error(&format!("{MINIMAL}[cutter]\nprofile = \"plotter\"\n"));
        assert!(help(&d).contains("`laser`") && help(&d).contains("`drag-knife`"), "{d:#?}");
    }

    #[test]
    fn several_errors_at_once() {
        let text = MINIMAL.replace("0.3", "-1").replace("\"A4\"", "\"A4\"\nmargin = -2");
        let diagnostics = errors(&text);
        assert_eq!(diagnostics.len(), 2, "{diagnostics:#?}");
        assert_eq!(diagnostics.iter().map(line).collect::<Vec<_>>(), vec![4, 6]);
    }

    #[test]
    fn type_errors_in_several_tables_at_once() {
        let text =
            MINIMAL.replace("0.3", "\"thin\"").replace("\"m.obj\"", "\"m.obj\"\nscale = \"big\"");
        let diagnostics = errors(&text);
        assert_eq!(
            diagnostics.iter().map(line).collect::<Vec<_>>(),
            vec![4, 8],
            "{diagnostics:#?}"
        );
    }

    #[test]
    fn missing_model() {
        let d = error("[project]\nname = \"p\"\n[paper]\nthickness = 0.3\nsheet = \"A4\"\n");
        assert!(d.message.contains("[[model]]"), "{d:#?}");
        assert!(help(&d).contains("[[model]]\nmesh = "), "{d:#?}");
    }

    #[test]
    fn empty_model_list() {
        let d = error(
            "model = []\n[project]\nname = \"p\"\n[paper]\nthickness = 0.3\nsheet = \"A4\"\n",
        );
        assert!(help(&d).contains("[[model]]"), "{d:#?}");
    }

    #[test]
    fn missing_required_key() {
        let d = error(&MINIMAL.replace("thickness = 0.3\n", ""));
        assert!(d.message.contains("`thickness`"), "{d:#?}");
        assert!(help(&d).contains("thickness = "), "{d:#?}");
    }

    #[test]
    fn syntax_error_points_at_it() {
        let d = error(&MINIMAL.replace("thickness = 0.3", "thickness = = 0.3"));
        assert_eq!(line(&d), 4);
    }

    #[test]
    fn empty_names_are_errors() {
        let text =
            MINIMAL.replace("name = \"p\"", "name = \"\"").replace("mesh", "name = \" \"\nmesh");
        assert_eq!(errors(&text).iter().map(line).collect::<Vec<_>>(), vec![2, 7]);
    }

    #[test]
    fn key_set_twice() {
        let d = error(&MINIMAL.replace("sheet = \"A4\"", "sheet = \"A4\"\nsheet = \"A3\""));
        assert_eq!((line(&d), d.message.as_str()), (6, "`sheet` is set twice"));
    }

    #[test]
    fn negative_seed_face() {
        let d = error(&MINIMAL.replace("\"m.obj\"", "\"m.obj\"\nseed_face = -1"));
        assert_eq!(line(&d), 8);
    }

    /// The messages shown in `docs/manifest.md`.
    #[test]
    fn documented_messages() {
        let text = EXAMPLE
            .replace("thickness = 0.38", "thickness = -0.38")
            .replace("margin = 5.0", "margin = 200");
        let shown: Vec<String> = errors(&text).iter().map(ToString::to_string).collect();
        assert_eq!(
            shown,
            [
                "projects/sine/twofold.toml:6:13: error: thickness must be more than 0 (it is -0.38)\n  \
                 help: the paper thickness in mm: printer paper is about 0.1, card 0.2 to 0.4",
                "projects/sine/twofold.toml:9:10: error: the sheet (420 × 297 mm) is smaller than its \
                 margins (2 × 200 mm)\n  help: make `margin` smaller or `sheet` larger",
            ]
        );
    }

    // `[output]`.

    #[test]
    fn output_formats_default_to_svg_and_pdf() {
        assert_eq!(ok(MINIMAL).output, Output::svg_and_pdf());
        let text = format!("{MINIMAL}[output]\nformats = [\"dxf\", \"svg\"]\n");
        assert_eq!(ok(&text).output.formats, [OutputFormat::Svg, OutputFormat::Dxf]);
        assert!(ok(&text).output.has(OutputFormat::Dxf));
        assert!(!ok(MINIMAL).output.has(OutputFormat::Dxf));
    }

    #[test]
    fn unknown_and_repeated_output_formats_are_reported() {
        let text = format!("{MINIMAL}[output]\nformats = [\"svg\", \"dfx\", \"svg\"]\n");
        let problems = errors(&text);
        assert_eq!(problems.len(), 2, "{problems:#?}");
        assert!(problems[0].message.contains("output format `dfx`"), "{problems:#?}");
        assert!(help(&problems[0]).contains("`dxf`"), "{problems:#?}");
        assert!(problems[1].message.contains("`svg` is listed twice"), "{problems:#?}");
        let d = error(&format!("{MINIMAL}[output]\nformat = [\"dxf\"]\n"));
        assert!(help(&d).contains("`formats`"), "{d:#?}");
    }

    #[test]
    fn levenshtein_counts_edits() {
        assert_eq!(levenshtein("thikness", "thickness"), 1);
        assert_eq!(levenshtein("", "abc"), 3);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(closest("shet", &["sheet", "spacing"]), Some("sheet"));
        assert_eq!(closest("zzz", &["sheet", "spacing"]), None);
    }
}

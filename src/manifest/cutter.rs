//! Cutter profiles as data: the raw `[cutter]` table (also the format of a profile file), the
//! built-in profiles (`profiles/*.toml`, embedded), and their resolution into a
//! [`CutterProfile`]: a built-in or custom profile file, then the manifest's own keys over it.
//!
//! A built-in and a custom profile are read by the same code. Every value is checked in the
//! file it was written in, so an error names that file, line and column; only then are the
//! layers merged (later ones win, key by key) and the result checked for completeness.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use schemars::JsonSchema;

use super::check::{self, Checks, NumberKey, list};
use super::keys;
use super::raw::Located;
use super::{CutterProfile, FoldMethod, FoldOperation, FoldStyle, Machine, Operation, Perforation};
use crate::diagnostic::Diagnostic;

/// The built-in profiles, by name, as the TOML text they are read from.
pub const BUILT_IN: [(&str, &str); 4] = [
    ("laser", include_str!("../../profiles/laser.toml")),
    ("epilog", include_str!("../../profiles/epilog.toml")),
    ("drag-knife", include_str!("../../profiles/drag-knife.toml")),
    ("print", include_str!("../../profiles/print.toml")),
];

/// Names of the built-in cutter profiles.
pub const NAMES: [&str; 4] = ["laser", "epilog", "drag-knife", "print"];

/// The profile used when the manifest names none.
pub const DEFAULT: &str = "laser";

/// Default `flat_fold`, degrees, when a profile gives none.
pub const DEFAULT_FLAT_FOLD: f64 = 2.0;

/// Reads a file for the resolver (the build's recording `Files` seam).
pub type ReadFile<'r> = &'r dyn Fn(&Path) -> std::io::Result<Vec<u8>>;

/// `[cutter]`: which machine the cut files are for, and any of its profile's settings changed.
/// A profile file (`[cutter] file`) has the same keys, except `profile` and `file`.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Cutter {
    /// Built-in profile: `"laser"` (generic laser, LightBurn colours: red cuts, blue valley and
    /// green mountain scores, black engraving, hairlines), `"epilog"` (Epilog driver colours,
    /// 0.001 in hairlines, 24 × 12 in bed), `"drag-knife"` (Cricut/Silhouette: folds perforated
    /// as dashes in the cut layer, no engraving, 12 × 12 in mat) or `"print"` (printed sheets:
    /// valley folds dashed, mountain folds dash-dot). Default: `"laser"`. See docs/cutters.md.
    #[schemars(extend("enum" = ["laser", "epilog", "drag-knife", "print"], "default" = "laser"))]
    pub profile: Option<Located<String>>,
    /// A custom profile file (TOML with the keys of this table), relative to this manifest.
    /// Instead of `profile`.
    pub file: Option<Located<String>>,
    /// The profile's name (shown in the sheets' descriptions). Default: the built-in's name, or
    /// the profile file's name without `.toml`.
    pub name: Option<Located<String>>,
    /// One line saying what the profile is for.
    pub description: Option<Located<String>>,
    /// What kind of machine: `"laser"` (perforations drawn solid, its software perforates),
    /// `"knife"` (a drag knife or plotter: perforations drawn as separate dashes) or
    /// `"printer"` (sheets printed and cut by hand).
    #[schemars(extend("enum" = ["laser", "knife", "printer"]))]
    pub machine: Option<Located<String>>,
    /// Bed or mat size `[width, height]` in mm: the sheet size when `[paper] sheet` is not
    /// given.
    pub bed: Option<Located<[f64; 2]>>,
    /// How folds are made: `"score"` (a shallow line) or `"perforate"` (a line of short cuts).
    #[schemars(extend("enum" = ["score", "perforate"]))]
    pub folds: Option<Located<String>>,
    /// Folds flatter than this many degrees (0 to 180) are not drawn: the strip still bends
    /// there, unscored. Default: 2.
    #[schemars(extend("minimum" = 0, "exclusiveMaximum" = 180))]
    pub flat_fold: Option<Located<f64>>,
    /// Width in mm the beam or blade removes. At least 0. Recorded only: outlines are not
    /// offset (for paper it is below the accuracy of folding and gluing).
    #[schemars(extend("minimum" = 0))]
    pub kerf: Option<Located<f64>>,
    /// Seconds added per separate path (moving there, starting, stopping) to the estimated
    /// cutting time. At least 0.
    #[schemars(extend("minimum" = 0))]
    pub overhead: Option<Located<f64>>,
    /// The through-cut of the strip outlines.
    pub cut: Option<RawOperation>,
    /// Scored folds (`folds = "score"`): valley folds in these keys, mountain folds in
    /// `mountain`.
    pub score: Option<RawScore>,
    /// Perforated folds (`folds = "perforate"`): as `score`, plus the dash lengths.
    pub perforate: Option<RawPerforate>,
    /// Engraved (or pen-drawn) tags. A profile without it puts no tags on the strips.
    pub engrave: Option<RawOperation>,
}

/// One operation: `[cutter.cut]`, `[cutter.engrave]`.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawOperation {
    /// Stroke colour, `"#rrggbb"` (laser software picks the operation by colour).
    #[schemars(extend("pattern" = "^#[0-9a-fA-F]{6}$"))]
    pub color: Option<Located<String>>,
    /// Name of the layer (an Inkscape layer in SVG, a PDF layer, a DXF layer) the lines go in.
    pub layer: Option<Located<String>>,
    /// Stroke width in mm, more than 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub width: Option<Located<f64>>,
    /// Speed in mm/s, more than 0 (for the time estimate).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub speed: Option<Located<f64>>,
}

/// How one kind of fold is drawn: `mountain = { color, layer, dash }`.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawStyle {
    /// Stroke colour, `"#rrggbb"`.
    #[schemars(extend("pattern" = "^#[0-9a-fA-F]{6}$"))]
    pub color: Option<Located<String>>,
    /// Layer name.
    pub layer: Option<Located<String>>,
    /// A dash pattern for printed sheets (on, off, … in mm; an even count, or empty for solid).
    /// A pattern is not a cut instruction: leave it empty for cutters.
    pub dash: Option<Located<Vec<f64>>>,
}

/// `[cutter.score]`: valley folds in its own keys, mountain folds in `mountain`.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawScore {
    /// Valley folds' colour, `"#rrggbb"`.
    #[schemars(extend("pattern" = "^#[0-9a-fA-F]{6}$"))]
    pub color: Option<Located<String>>,
    /// Valley folds' layer name.
    pub layer: Option<Located<String>>,
    /// Valley folds' dash pattern for printed sheets (mm; empty for solid).
    pub dash: Option<Located<Vec<f64>>>,
    /// Stroke width in mm, more than 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub width: Option<Located<f64>>,
    /// Speed in mm/s, more than 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub speed: Option<Located<f64>>,
    /// Mountain folds' colour, layer and dash.
    pub mountain: Option<RawStyle>,
}

/// `[cutter.perforate]`: as `[cutter.score]`, plus the lengths of the cuts and gaps.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPerforate {
    /// Valley folds' colour, `"#rrggbb"`.
    #[schemars(extend("pattern" = "^#[0-9a-fA-F]{6}$"))]
    pub color: Option<Located<String>>,
    /// Valley folds' layer name.
    pub layer: Option<Located<String>>,
    /// Valley folds' dash pattern for printed sheets (mm; empty for solid).
    pub dash: Option<Located<Vec<f64>>>,
    /// Stroke width in mm, more than 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub width: Option<Located<f64>>,
    /// Speed in mm/s, more than 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub speed: Option<Located<f64>>,
    /// Length of each cut in mm, more than 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub cut: Option<Located<f64>>,
    /// Length of each uncut gap in mm, more than 0 (a fold also starts and ends with a gap).
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub gap: Option<Located<f64>>,
    /// Mountain folds' colour, layer and dash.
    pub mountain: Option<RawStyle>,
}

/// A profile's values once checked, each still optional (one layer: built-in, file, manifest).
#[derive(Clone, Debug, Default)]
struct Partial {
    name: Option<String>,
    description: Option<String>,
    machine: Option<Machine>,
    bed: Option<[f64; 2]>,
    folds: Option<FoldMethod>,
    flat_fold: Option<f64>,
    kerf: Option<f64>,
    overhead: Option<f64>,
    cut: PartialOperation,
    score: PartialFold,
    perforate: PartialFold,
    perforation: [Option<f64>; 2],
    engrave: Option<PartialOperation>,
}

/// One operation's checked values.
#[derive(Clone, Debug, Default)]
struct PartialOperation {
    color: Option<String>,
    layer: Option<String>,
    width: Option<f64>,
    speed: Option<f64>,
}

/// One fold style's checked values.
#[derive(Clone, Debug, Default)]
struct PartialStyle {
    color: Option<String>,
    layer: Option<String>,
    dash: Option<Vec<f64>>,
}

/// A fold operation's checked values.
#[derive(Clone, Debug, Default)]
struct PartialFold {
    valley: PartialStyle,
    mountain: PartialStyle,
    width: Option<f64>,
    speed: Option<f64>,
}

/// The checks of one profile's values (a built-in's, a file's or the manifest's `[cutter]`),
/// where every key may be left out.
struct ProfileChecks<'c, 'a> {
    checks: &'c mut Checks<'a>,
}

impl ProfileChecks<'_, '_> {
    /// A non-empty text, if given.
    fn text(&mut self, value: &Option<Located<String>>, label: &str) -> Option<String> {
        self.checks.text(value.as_ref()?, label).map(str::to_owned)
    }

    /// A colour, if given.
    fn color(&mut self, value: &Option<Located<String>>, label: &str) -> Option<String> {
        self.checks.color(value.as_ref()?, label)
    }

    /// A number within `key`'s bounds, if given, named as `key` in `table` (if any).
    fn number_in(
        &mut self,
        value: &Option<Located<f64>>,
        table: &str,
        key: &NumberKey,
    ) -> Option<f64> {
        self.checks.number_in(value.as_ref()?, table, key)
    }

    /// A dash pattern: an even count of lengths more than 0, or empty.
    fn dash(&mut self, value: &Option<Located<Vec<f64>>>, what: &str) -> Option<Vec<f64>> {
        let value = value.as_ref()?;
        let dash = value.get();
        if dash.len() % 2 == 1 || dash.iter().any(|d| !d.is_finite() || *d <= 0.0) {
            self.checks.error(
                value.span(),
                format!("{what} must be pairs of lengths more than 0 (on, off, …), or empty"),
                Some("e.g. `[3.0, 1.5]` for dashes, `[3.0, 1.0, 0.5, 1.0]` for dash-dot".into()),
            );
            return None;
        }
        Some(dash.clone())
    }

    /// One of the names of `all`, if given.
    fn choice<T: Copy>(
        &mut self,
        value: &Option<Located<String>>,
        label: &str,
        all: &[T],
        name: fn(T) -> &'static str,
    ) -> Option<T> {
        self.checks.choice(value.as_ref()?, label, all, name)
    }

    /// An operation table's values.
    fn operation(&mut self, raw: &RawOperation, table: &str) -> PartialOperation {
        PartialOperation {
            color: self.color(&raw.color, &format!("{table} color")),
            layer: self.text(&raw.layer, &format!("{table} layer")),
            width: self.number_in(&raw.width, table, &keys::STROKE_WIDTH),
            speed: self.number_in(&raw.speed, table, &keys::SPEED),
        }
    }

    /// A fold style's values.
    fn style(
        &mut self,
        color: &Option<Located<String>>,
        layer: &Option<Located<String>>,
        dash: &Option<Located<Vec<f64>>>,
        table: &str,
    ) -> PartialStyle {
        PartialStyle {
            color: self.color(color, &format!("{table} color")),
            layer: self.text(layer, &format!("{table} layer")),
            dash: self.dash(dash, &format!("{table} dash")),
        }
    }

    /// All of one layer's values; `prefix` is where its tables are (`cutter.` in the
    /// manifest, nothing in a profile file).
    fn partial(&mut self, raw: &Cutter, prefix: &str) -> Partial {
        let t = |name: &str| format!("[{prefix}{name}]");
        // The manifest's own keys are named with their table, a profile file's stand alone.
        let top = prefix.strip_suffix('.').map_or_else(String::new, |table| format!("[{table}]"));
        let mut partial = Partial {
            name: self.text(&raw.name, &check::label(&top, "name")),
            description: raw.description.as_ref().map(|d| d.get().clone()),
            machine: self.choice(&raw.machine, "machine", &Machine::ALL, Machine::name),
            bed: raw.bed.as_ref().and_then(|bed| {
                self.checks.size(bed.span(), *bed.get(), "bed size").then_some(*bed.get())
            }),
            folds: self.choice(&raw.folds, "fold method", &FoldMethod::ALL, FoldMethod::name),
            flat_fold: self.number_in(&raw.flat_fold, &top, &keys::FLAT_FOLD),
            kerf: self.number_in(&raw.kerf, &top, &keys::KERF),
            overhead: self.number_in(&raw.overhead, &top, &keys::OVERHEAD),
            ..Partial::default()
        };
        if let Some(cut) = &raw.cut {
            partial.cut = self.operation(cut, &t("cut"));
        }
        if let Some(engrave) = &raw.engrave {
            partial.engrave = Some(self.operation(engrave, &t("engrave")));
        }
        if let Some(score) = &raw.score {
            let table = t("score");
            partial.score = PartialFold {
                valley: self.style(&score.color, &score.layer, &score.dash, &table),
                mountain: score.mountain.as_ref().map_or_else(PartialStyle::default, |m| {
                    self.style(&m.color, &m.layer, &m.dash, &format!("{table} mountain"))
                }),
                width: self.number_in(&score.width, &table, &keys::STROKE_WIDTH),
                speed: self.number_in(&score.speed, &table, &keys::SPEED),
            };
        }
        if let Some(perforate) = &raw.perforate {
            let table = t("perforate");
            partial.perforate = PartialFold {
                valley: self.style(&perforate.color, &perforate.layer, &perforate.dash, &table),
                mountain: perforate.mountain.as_ref().map_or_else(PartialStyle::default, |m| {
                    self.style(&m.color, &m.layer, &m.dash, &format!("{table} mountain"))
                }),
                width: self.number_in(&perforate.width, &table, &keys::STROKE_WIDTH),
                speed: self.number_in(&perforate.speed, &table, &keys::SPEED),
            };
            partial.perforation = [
                self.number_in(&perforate.cut, &table, &keys::PERFORATION_CUT),
                self.number_in(&perforate.gap, &table, &keys::PERFORATION_GAP),
            ];
        }
        partial
    }
}

impl PartialOperation {
    /// `over`'s values where it has them, else these.
    fn merge(self, over: PartialOperation) -> PartialOperation {
        PartialOperation {
            color: over.color.or(self.color),
            layer: over.layer.or(self.layer),
            width: over.width.or(self.width),
            speed: over.speed.or(self.speed),
        }
    }
}

impl PartialStyle {
    /// `over`'s values where it has them, else these.
    fn merge(self, over: PartialStyle) -> PartialStyle {
        PartialStyle {
            color: over.color.or(self.color),
            layer: over.layer.or(self.layer),
            dash: over.dash.or(self.dash),
        }
    }
}

impl PartialFold {
    /// `over`'s values where it has them, else these.
    fn merge(self, over: PartialFold) -> PartialFold {
        PartialFold {
            valley: self.valley.merge(over.valley),
            mountain: self.mountain.merge(over.mountain),
            width: over.width.or(self.width),
            speed: over.speed.or(self.speed),
        }
    }
}

impl Partial {
    /// `over`'s values where it has them, else these.
    fn merge(self, over: Partial) -> Partial {
        Partial {
            name: over.name.or(self.name),
            description: over.description.or(self.description),
            machine: over.machine.or(self.machine),
            bed: over.bed.or(self.bed),
            folds: over.folds.or(self.folds),
            flat_fold: over.flat_fold.or(self.flat_fold),
            kerf: over.kerf.or(self.kerf),
            overhead: over.overhead.or(self.overhead),
            cut: self.cut.merge(over.cut),
            score: self.score.merge(over.score),
            perforate: self.perforate.merge(over.perforate),
            perforation: [
                over.perforation[0].or(self.perforation[0]),
                over.perforation[1].or(self.perforation[1]),
            ],
            engrave: match (self.engrave, over.engrave) {
                (Some(base), Some(over)) => Some(base.merge(over)),
                (base, over) => over.or(base),
            },
        }
    }

    /// The finished profile, or the keys still missing (as `table key` names).
    fn finish(self) -> Result<CutterProfile, Vec<String>> {
        let mut missing = Vec::new();
        for (present, name) in [
            (self.machine.is_some(), "machine"),
            (self.folds.is_some(), "folds"),
            (self.kerf.is_some(), "kerf"),
            (self.overhead.is_some(), "overhead"),
        ] {
            if !present {
                missing.push(name.to_owned());
            }
        }
        let operation = |op: &PartialOperation, table: &str, missing: &mut Vec<String>| {
            for (value, key) in [(op.color.is_some(), "color"), (op.layer.is_some(), "layer")]
                .into_iter()
                .chain([(op.width.is_some(), "width"), (op.speed.is_some(), "speed")])
            {
                if !value {
                    missing.push(format!("[{table}] {key}"));
                }
            }
        };
        operation(&self.cut, "cut", &mut missing);
        if let Some(engrave) = &self.engrave {
            operation(engrave, "engrave", &mut missing);
        }
        for (fold, table) in [(&self.score, "score"), (&self.perforate, "perforate")] {
            for (present, key) in [
                (fold.valley.color.is_some(), "color"),
                (fold.valley.layer.is_some(), "layer"),
                (fold.width.is_some(), "width"),
                (fold.speed.is_some(), "speed"),
                (fold.mountain.color.is_some(), "mountain color"),
                (fold.mountain.layer.is_some(), "mountain layer"),
            ] {
                if !present {
                    missing.push(format!("[{table}] {key}"));
                }
            }
        }
        for (value, key) in self.perforation.iter().zip(["cut", "gap"]) {
            if value.is_none() {
                missing.push(format!("[perforate] {key}"));
            }
        }
        if !missing.is_empty() {
            return Err(missing);
        }
        let op = |op: PartialOperation| Operation {
            color: op.color.unwrap_or_default(),
            layer: op.layer.unwrap_or_default(),
            width: op.width.unwrap_or_default(),
            speed: op.speed.unwrap_or_default(),
        };
        let style = |s: PartialStyle| FoldStyle {
            color: s.color.unwrap_or_default(),
            layer: s.layer.unwrap_or_default(),
            dash: s.dash.unwrap_or_default(),
        };
        let fold = |f: PartialFold| FoldOperation {
            valley: style(f.valley),
            mountain: style(f.mountain),
            width: f.width.unwrap_or_default(),
            speed: f.speed.unwrap_or_default(),
        };
        Ok(CutterProfile {
            name: self.name.unwrap_or_default(),
            description: self.description.unwrap_or_default(),
            machine: self.machine.unwrap_or(Machine::Laser),
            bed: self.bed,
            folds: self.folds.unwrap_or(FoldMethod::Score),
            flat_fold: self.flat_fold.unwrap_or(DEFAULT_FLAT_FOLD),
            kerf: self.kerf.unwrap_or_default(),
            overhead: self.overhead.unwrap_or_default(),
            cut: op(self.cut),
            score: fold(self.score),
            perforate: fold(self.perforate),
            perforation: Perforation {
                cut: self.perforation[0].unwrap_or_default(),
                gap: self.perforation[1].unwrap_or_default(),
            },
            engrave: self.engrave.map(op),
        })
    }
}

/// Reads a profile file's text (a built-in's or a custom one's) into its raw table; errors name
/// `path` and the line.
fn parse(path: &Path, source: &Arc<str>) -> Result<Cutter, Vec<Diagnostic>> {
    toml::from_str::<Cutter>(source).map_err(|error| {
        let mut diagnostic = Diagnostic::error(format!(
            "bad cutter profile: {}",
            error.message().trim().trim_end_matches('.')
        ))
        .in_file(path);
        if let Some(span) = error.span() {
            diagnostic = diagnostic.at_span(source.clone(), span);
        }
        vec![diagnostic]
    })
}

/// Resolves `[cutter]` of the manifest at `path` (whose text is `source`): the named built-in
/// (or [`DEFAULT`]) or the profile `file` (read with `read`, relative to the manifest), with the
/// table's other keys over it.
pub fn resolve(
    raw: Option<&Cutter>,
    path: &Path,
    source: &Arc<str>,
    read: ReadFile<'_>,
) -> Result<CutterProfile, Vec<Diagnostic>> {
    let empty = Cutter::default();
    let raw = raw.unwrap_or(&empty);
    let mut manifest = Checks::new(path, source.clone());
    let (base, base_path, default_name) = match (&raw.profile, &raw.file) {
        (Some(profile), Some(file)) => {
            manifest.error(
                file.span(),
                "`[cutter]` names both a built-in `profile` and a profile `file`",
                Some(format!("keep one: `profile = \"{}\"` or `file`", profile.get())),
            );
            return Err(manifest.finish());
        }
        (_, Some(file)) => {
            let dir = match path.parent() {
                Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
                _ => PathBuf::from("."),
            };
            let file_path = dir.join(file.get());
            let text = match read(&file_path) {
                Ok(bytes) => match String::from_utf8(bytes) {
                    Ok(text) => text,
                    Err(_) => {
                        manifest.error(file.span(), "the cutter profile is not UTF-8 text", None);
                        return Err(manifest.finish());
                    }
                },
                Err(e) => {
                    manifest.error(
                        file.span(),
                        format!("cannot read the cutter profile {}: {e}", file_path.display()),
                        Some("the path is relative to this manifest's folder".into()),
                    );
                    return Err(manifest.finish());
                }
            };
            let stem = Path::new(file.get())
                .file_stem()
                .map_or_else(|| file.get().clone(), |s| s.to_string_lossy().into_owned());
            (text, file_path, stem)
        }
        (profile, None) => {
            let built_in = match profile {
                Some(profile) => {
                    manifest.choice(profile, "cutter profile", &BUILT_IN, |(name, _)| name)
                }
                None => BUILT_IN.into_iter().find(|&(name, _)| name == DEFAULT),
            };
            let Some((name, text)) = built_in else { return Err(manifest.finish()) };
            (text.to_owned(), PathBuf::from(format!("profiles/{name}.toml")), name.to_owned())
        }
    };
    let base_source: Arc<str> = Arc::from(base.as_str());
    let base_raw = parse(&base_path, &base_source)?;
    let mut file = Checks::new(&base_path, base_source.clone());
    for (key, value) in [("profile", &base_raw.profile), ("file", &base_raw.file)] {
        if let Some(value) = value {
            file.error(
                value.span(),
                format!("a profile file cannot name another profile (`{key}`)"),
                Some("copy the other profile's keys into this file".into()),
            );
        }
    }
    let base = ProfileChecks { checks: &mut file }.partial(&base_raw, "");
    let over = ProfileChecks { checks: &mut manifest }.partial(raw, "cutter.");
    if !(file.is_empty() && manifest.is_empty()) {
        let mut diagnostics = file.finish();
        diagnostics.append(&mut manifest.finish());
        return Err(diagnostics);
    }
    let mut merged = base.merge(over);
    if merged.name.is_none() {
        merged.name = Some(default_name);
    }
    merged.finish().map_err(|missing| {
        let diagnostic = Diagnostic::error(format!(
            "the cutter profile {} is missing {}",
            base_path.display(),
            list(&missing.iter().map(String::as_str).collect::<Vec<_>>(), "and")
        ))
        .in_file(&base_path)
        .at_span(base_source.clone(), 0..0)
        .with_help("every key is described in docs/cutters.md");
        vec![diagnostic]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_files(_: &Path) -> std::io::Result<Vec<u8>> {
        Err(std::io::Error::new(std::io::ErrorKind::NotFound, "no files in this test"))
    }

    fn built_in(name: &str) -> CutterProfile {
        let source: Arc<str> = Arc::from("");
        let raw =
            Cutter { profile: Some(Located::new(0..0, name.to_owned())), ..Cutter::default() };
        resolve(Some(&raw), Path::new("twofold.toml"), &source, &no_files).expect("built-in")
    }

    #[test]
    fn every_built_in_is_complete() {
        for name in NAMES {
            let profile = built_in(name);
            assert_eq!(profile.name, name);
            assert!(!profile.description.is_empty());
        }
        assert_eq!(BUILT_IN.map(|(n, _)| n), NAMES);
        assert!(NAMES.contains(&DEFAULT));
    }

    #[test]
    fn built_ins_have_their_documented_values() {
        let laser = built_in("laser");
        assert_eq!(laser.cut.color, "#ff0000");
        assert_eq!(laser.cut.width, 0.025);
        assert_eq!(laser.score.valley.color, "#0000ff");
        assert_eq!(laser.score.mountain.color, "#00e000");
        assert_eq!(laser.bed, None);
        let epilog = built_in("epilog");
        assert_eq!(epilog.cut.width, 0.0254);
        assert_eq!(epilog.engrave.as_ref().unwrap().color, "#000000");
        let knife = built_in("drag-knife");
        assert_eq!(knife.machine, Machine::Knife);
        assert_eq!(knife.folds, FoldMethod::Perforate);
        assert_eq!(knife.engrave, None);
        assert_eq!(knife.perforate.valley.layer, knife.cut.layer);
        assert_eq!(knife.bed, Some([304.8, 304.8]));
        let print = built_in("print");
        assert_eq!(print.score.mountain.dash, vec![3.0, 1.0, 0.5, 1.0]);
    }

    /// A manifest ending inside `[paper]`, without a sheet.
    const MANIFEST: &str =
        "[project]\nname = \"p\"\n[[model]]\nmesh = \"m.obj\"\n[paper]\nthickness = 0.3\n";

    fn load(text: &str, read: ReadFile<'_>) -> Result<crate::manifest::Project, Vec<Diagnostic>> {
        crate::manifest::load_manifest_with(Path::new("dir/twofold.toml"), text, read)
    }

    #[test]
    fn the_sheet_defaults_to_the_bed_and_is_required_without_one() {
        let knife = format!("{MANIFEST}[cutter]\nprofile = \"drag-knife\"\n");
        let project = load(&knife, &no_files).unwrap();
        assert_eq!([project.paper.sheet.width, project.paper.sheet.height], [304.8, 304.8]);
        let mat = format!("{knife}bed = [609.6, 304.8]\n");
        assert_eq!(load(&mat, &no_files).unwrap().paper.sheet.width, 609.6);
        let errors = load(MANIFEST, &no_files).unwrap_err();
        assert_eq!(errors.len(), 1, "{errors:#?}");
        assert!(errors[0].message.contains("sheet"), "{errors:#?}");
    }

    #[test]
    fn manifest_keys_override_the_profile() {
        let text = format!(
            "{MANIFEST}sheet = \"A3\"\n[cutter]\nprofile = \"laser\"\nflat_fold = 5.0\nfolds = \"perforate\"\n\
             [cutter.cut]\ncolor = \"#ABCDEF\"\n[cutter.perforate]\ncut = 2.5\ngap = 0.5\n\
             [cutter.score.mountain]\nlayer = \"ridges\"\n"
        );
        let cutter = load(&text, &no_files).unwrap_or_else(|e| panic!("{e:#?}")).cutter;
        assert_eq!(cutter.cut.color, "#abcdef");
        assert_eq!(cutter.cut.width, 0.025, "the rest stays the profile's");
        assert_eq!(cutter.flat_fold, 5.0);
        assert_eq!(cutter.folds, FoldMethod::Perforate);
        assert_eq!(cutter.perforation, Perforation { cut: 2.5, gap: 0.5 });
        assert_eq!(cutter.score.mountain.layer, "ridges");
        assert_eq!(cutter.score.mountain.color, "#00e000");
    }

    #[test]
    fn mistakes_in_the_manifest_s_cutter_keys_name_their_table_and_line() {
        let text = format!(
            "{MANIFEST}sheet = \"A3\"\n[cutter]\nkerf = -0.1\nflat_fold = 190\nmachine = \"lazer\"\n\
             [cutter.cut]\ncolor = \"red\"\nwidth = nan\n"
        );
        let errors = load(&text, &no_files).unwrap_err();
        let found: Vec<(usize, &str)> =
            errors.iter().map(|e| (e.location.map_or(0, |l| l.line), e.message.as_str())).collect();
        assert_eq!(
            found,
            [
                (9, "[cutter] kerf must be at least 0 (it is -0.1)"),
                (10, "[cutter] flat_fold must be less than 180° (it is 190°)"),
                (11, "unknown machine `lazer`"),
                (13, "[cutter.cut] color `red` is not a colour"),
                (14, "[cutter.cut] width must be a finite number, not NaN"),
            ]
        );
        assert!(errors.iter().all(|e| e.file.as_deref() == Some(Path::new("dir/twofold.toml"))));
        let machine = errors[2].help.as_deref().unwrap_or("");
        assert!(machine.contains("did you mean `laser`?"), "{errors:#?}");
        assert!(machine.contains("`laser`, `knife` and `printer`"), "{errors:#?}");
    }

    #[test]
    fn a_custom_file_is_read_relative_to_the_manifest_and_its_errors_name_it() {
        let custom = BUILT_IN[0].1.replace("name = \"laser\"", "name = \"mine\"");
        let text = format!("{MANIFEST}sheet = \"A3\"\n[cutter]\nfile = \"my.toml\"\n");
        let asked = std::cell::RefCell::new(Vec::new());
        let read = |path: &Path| {
            asked.borrow_mut().push(path.to_path_buf());
            Ok(custom.clone().into_bytes())
        };
        let project = load(&text, &read).unwrap_or_else(|e| panic!("{e:#?}"));
        assert_eq!(project.cutter.name, "mine");
        assert_eq!(asked.borrow().as_slice(), [PathBuf::from("dir/my.toml")]);

        // The first `speed = 40.0` is the cut's.
        let broken = custom.replacen("speed = 40.0", "speed = -4.0", 1);
        let read = |_: &Path| Ok(broken.clone().into_bytes());
        let errors = load(&text, &read).unwrap_err();
        assert_eq!(errors.len(), 1, "{errors:#?}");
        assert_eq!(errors[0].file.as_deref(), Some(Path::new("dir/my.toml")));
        let line = broken.lines().position(|l| l.contains("-4.0")).unwrap() + 1;
        assert_eq!(errors[0].location.map(|l| l.line), Some(line));
        assert!(errors[0].message.contains("[cut] speed"), "{errors:#?}");
    }
}

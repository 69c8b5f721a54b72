//! The checks every manifest value goes through, shared by [`resolve`](mod@super::resolve) and
//! [`super::cutter`]: [`Checks`] records each problem as a [`Diagnostic`] at the value's span,
//! and has one check per kind of value (text, number, whole number, choice, colour, size), each
//! with one wording, so the manifest and a profile file say the same thing about the same
//! mistake.
//!
//! What a number must be is data: a [`NumberKey`] or [`CountKey`] of [`super::keys`] gives its
//! name, bounds, unit and hint.

use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

use super::raw::Located;
use super::resolve::MAX_SHEET_SIDE;
use crate::diagnostic::{Diagnostic, Shown, location_of};

/// Collects the problems found in one file (the manifest or a cutter profile file), each
/// pointing into its text.
pub(super) struct Checks<'a> {
    path: &'a Path,
    source: Arc<str>,
    diagnostics: Vec<Diagnostic>,
}

impl<'a> Checks<'a> {
    /// No problems yet in the file at `path`, whose text is `source`.
    pub fn new(path: &'a Path, source: Arc<str>) -> Self {
        Checks { path, source, diagnostics: Vec::new() }
    }

    /// The file as the user named it.
    pub fn path(&self) -> &'a Path {
        self.path
    }

    /// The file's text.
    pub fn source(&self) -> &Arc<str> {
        &self.source
    }

    /// Whether nothing is wrong so far.
    pub fn is_empty(&self) -> bool {
        self.diagnostics.is_empty()
    }

    /// Records an error at `span`.
    pub fn error(&mut self, span: Range<usize>, message: impl Into<String>, help: Option<String>) {
        let mut diagnostic =
            Diagnostic::error(message).in_file(self.path).at_span(self.source.clone(), span);
        diagnostic.help = help;
        self.diagnostics.push(diagnostic);
    }

    /// Records a finished diagnostic (one without a span, or another file's).
    pub fn push(&mut self, diagnostic: Diagnostic) {
        self.diagnostics.push(diagnostic);
    }

    /// The diagnostics in the order they appear in the file.
    pub fn finish(mut self) -> Vec<Diagnostic> {
        self.diagnostics.sort_by_key(|d| d.span.as_ref().map_or(0, |s| s.start));
        self.diagnostics
    }

    /// The line `span` starts on (for "the first one is on line 3").
    pub fn line_of(&self, span: &Range<usize>) -> usize {
        location_of(&self.source, span.start).line
    }

    /// A text that is not empty (nor only spaces), as written.
    pub fn text<'v>(&mut self, value: &'v Located<String>, label: &str) -> Option<&'v str> {
        if value.get().trim().is_empty() {
            self.error(value.span(), format!("{label} is empty"), None);
            return None;
        }
        Some(value.get())
    }

    /// A colour, `#rrggbb` (spaces around it allowed), returned in lower case.
    pub fn color(&mut self, value: &Located<String>, label: &str) -> Option<String> {
        let text = value.get().trim();
        let hex = text.strip_prefix('#').unwrap_or("");
        if hex.len() == 6 && hex.chars().all(|c| c.is_ascii_hexdigit()) {
            return Some(format!("#{}", hex.to_ascii_lowercase()));
        }
        self.error(
            value.span(),
            format!("{label} `{text}` is not a colour"),
            Some("write it as `\"#rrggbb\"`: `\"#ff0000\"` is red, `\"#ffffff\"` white".into()),
        );
        None
    }

    /// A finite number within `key`'s bounds, named as `key` alone.
    pub fn number(&mut self, value: &Located<f64>, key: &NumberKey) -> Option<f64> {
        self.number_labelled(value, key.name, key)
    }

    /// A finite number within `key`'s bounds, named as `key` in `table` (`[cutter.cut] width`),
    /// or alone when `table` is empty.
    pub fn number_in(&mut self, value: &Located<f64>, table: &str, key: &NumberKey) -> Option<f64> {
        self.number_labelled(value, &label(table, key.name), key)
    }

    /// An optional number, or `default` when it is not given.
    pub fn number_or(
        &mut self,
        value: Option<&Located<f64>>,
        default: f64,
        key: &NumberKey,
    ) -> Option<f64> {
        value.map_or(Some(default), |value| self.number(value, key))
    }

    fn number_labelled(
        &mut self,
        value: &Located<f64>,
        label: &str,
        key: &NumberKey,
    ) -> Option<f64> {
        let number = *value.get();
        let message = if !number.is_finite() {
            format!("{label} must be a finite number, not {number}")
        } else if let Some(broken) = key.bounds.iter().find(|bound| !bound.holds(number)) {
            broken.message(label, number, key.unit)
        } else {
            return Some(number);
        };
        self.error(value.span(), message, key.hint.map(str::to_owned));
        None
    }

    /// [`Checks::count`] of a value that may be left out, `default` when it is.
    pub fn count_or(
        &mut self,
        value: Option<&Located<u32>>,
        default: u32,
        key: &CountKey,
    ) -> Option<u32> {
        value.map_or(Some(default), |value| self.count(value, key))
    }

    /// A whole number from 1 to `key`'s largest.
    pub fn count(&mut self, value: &Located<u32>, key: &CountKey) -> Option<u32> {
        let n = *value.get();
        if (1..=key.max).contains(&n) {
            return Some(n);
        }
        self.error(
            value.span(),
            format!("{} must be from 1 to {} (it is {n})", key.name, key.max),
            key.hint.map(str::to_owned),
        );
        None
    }

    /// One of the names of `all` (the list and the likeliest one in the hint).
    pub fn choice<T: Copy>(
        &mut self,
        value: &Located<String>,
        label: &str,
        all: &[T],
        name: fn(T) -> &'static str,
    ) -> Option<T> {
        let found = all.iter().copied().find(|&t| name(t) == value.get().as_str());
        if found.is_none() {
            let known: Vec<&str> = all.iter().map(|&t| name(t)).collect();
            let mut help = String::new();
            if let Some(close) = closest(&value.get().to_lowercase(), &known) {
                let _ = write!(help, "did you mean `{close}`? ");
            }
            let _ = write!(help, "the choices are {}", list(&known, "and"));
            self.error(value.span(), format!("unknown {label} `{}`", value.get()), Some(help));
        }
        found
    }

    /// A sheet or bed size in mm, `[width, height]`, each side more than 0 and at most
    /// [`MAX_SHEET_SIDE`].
    pub fn size(&mut self, span: Range<usize>, [width, height]: [f64; 2], label: &str) -> bool {
        let valid = |side: f64| side.is_finite() && side > 0.0 && side <= MAX_SHEET_SIDE;
        if valid(width) && valid(height) {
            return true;
        }
        self.error(
            span,
            format!("the {label} [{}, {}] is not usable", Shown(width), Shown(height)),
            Some(format!(
                "width and height are millimetres, each more than 0 and at most {MAX_SHEET_SIDE}"
            )),
        );
        false
    }
}

// ---------------------------------------------------------------------------------------------
// Number keys.

/// A limit a number must keep.
#[derive(Clone, Copy, Debug)]
pub(super) enum Bound {
    /// More than this.
    MoreThan(f64),
    /// This or more.
    AtLeast(f64),
    /// This or less.
    AtMost(f64),
    /// Less than this.
    LessThan(f64),
}

impl Bound {
    /// Whether `number` keeps it.
    fn holds(self, number: f64) -> bool {
        match self {
            Bound::MoreThan(limit) => number > limit,
            Bound::AtLeast(limit) => number >= limit,
            Bound::AtMost(limit) => number <= limit,
            Bound::LessThan(limit) => number < limit,
        }
    }

    /// `thickness must be at most 5 mm (it is 6 mm)`. A limit of 0 goes without the unit,
    /// and so does the number then: "more than 0" reads the same in any unit.
    fn message(self, label: &str, number: f64, unit: Unit) -> String {
        let (relation, limit) = match self {
            Bound::MoreThan(limit) => ("more than", limit),
            Bound::AtLeast(limit) => ("at least", limit),
            Bound::AtMost(limit) => ("at most", limit),
            Bound::LessThan(limit) => ("less than", limit),
        };
        let unit = if limit == 0.0 { "" } else { unit.suffix() };
        format!("{label} must be {relation} {}{unit} (it is {}{unit})", Shown(limit), Shown(number))
    }
}

/// What a number key measures, for its messages.
#[derive(Clone, Copy, Debug)]
pub(super) enum Unit {
    /// Millimetres.
    Mm,
    /// Degrees.
    Degrees,
    /// A plain number (a ratio, seconds per path).
    None,
}

impl Unit {
    /// What follows a number in this unit.
    fn suffix(self) -> &'static str {
        match self {
            Unit::Mm => " mm",
            Unit::Degrees => "°",
            Unit::None => "",
        }
    }
}

/// A number key of the manifest (or of a cutter profile): how messages name it, the bounds its
/// value must keep (checked in order; the first one broken is reported), its unit, and the
/// hint shown when it is out of bounds.
#[derive(Debug)]
pub(super) struct NumberKey {
    /// Its name in messages.
    pub name: &'static str,
    /// What its value must keep.
    pub bounds: &'static [Bound],
    /// What it measures.
    pub unit: Unit,
    /// What to say when it is out of bounds.
    pub hint: Option<&'static str>,
}

/// A whole-number key, from 1 to `max`.
#[derive(Debug)]
pub(super) struct CountKey {
    /// Its name in messages.
    pub name: &'static str,
    /// Its largest value.
    pub max: u32,
    /// What to say when it is out of bounds.
    pub hint: Option<&'static str>,
}

// ---------------------------------------------------------------------------------------------
// Words for messages and hints.

/// How a message names `key` in `table`: `[cutter.cut] width`, or `key` alone when `table` is
/// empty.
pub(super) fn label(table: &str, key: &str) -> String {
    if table.is_empty() { key.to_owned() } else { format!("{table} {key}") }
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

    #[test]
    fn levenshtein_counts_edits() {
        assert_eq!(levenshtein("thikness", "thickness"), 1);
        assert_eq!(levenshtein("", "abc"), 3);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(closest("shet", &["sheet", "spacing"]), Some("sheet"));
        assert_eq!(closest("zzz", &["sheet", "spacing"]), None);
    }

    /// Each kind of bound says what it wants and what it got, with the unit unless the limit
    /// is 0.
    #[test]
    fn bound_messages() {
        for (bound, unit, number, message) in [
            (Bound::MoreThan(0.0), Unit::Mm, -1.0, "x must be more than 0 (it is -1)"),
            (Bound::AtLeast(0.0), Unit::Mm, -1.0, "x must be at least 0 (it is -1)"),
            (Bound::AtLeast(0.5), Unit::Mm, 0.1, "x must be at least 0.5 mm (it is 0.1 mm)"),
            (Bound::AtMost(5.0), Unit::Mm, 6.0, "x must be at most 5 mm (it is 6 mm)"),
            (Bound::LessThan(180.0), Unit::Degrees, 190.0, "x must be less than 180° (it is 190°)"),
            (Bound::AtMost(10.0), Unit::None, 11.0, "x must be at most 10 (it is 11)"),
        ] {
            assert!(!bound.holds(number), "{bound:?} {number}");
            assert_eq!(bound.message("x", number, unit), message);
        }
        assert!(Bound::AtMost(5.0).holds(5.0) && !Bound::LessThan(5.0).holds(5.0));
        assert!(Bound::AtLeast(0.0).holds(0.0) && !Bound::MoreThan(0.0).holds(0.0));
    }
}

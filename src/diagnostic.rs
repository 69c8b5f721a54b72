//! User-facing problems as data: a message, the file and place it concerns, and a hint.
//!
//! Stages and the manifest layer return these (errors) or attach them to their output
//! (warnings); only the CLI renders them (see `cli::report`).

use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;

/// How bad a finding is.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The build goes on; the finding reaches `report.json`.
    Warning,
    /// The build stops.
    Error,
}

/// A 1-based line and column in a text file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
}

/// One problem found in the user's input. Serializable for the stage cache, without the
/// source text (stage findings never carry it; the manifest's do, and are never cached).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong, in one sentence.
    pub message: String,
    /// The file it concerns, as the user named it.
    pub file: Option<PathBuf>,
    /// Where in that file.
    pub location: Option<Location>,
    /// Byte range in `source` to underline.
    pub span: Option<Range<usize>>,
    /// The file's text, for showing the offending line.
    #[serde(skip)]
    pub source: Option<Arc<str>>,
    /// What to do about it.
    pub help: Option<String>,
}

impl Diagnostic {
    /// An error with only a message.
    pub fn error(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            file: None,
            location: None,
            span: None,
            source: None,
            help: None,
        }
    }

    /// A warning with only a message.
    pub fn warning(message: impl Into<String>) -> Self {
        Diagnostic { severity: Severity::Warning, ..Diagnostic::error(message) }
    }

    /// Names the file.
    pub fn in_file(mut self, file: impl Into<PathBuf>) -> Self {
        self.file = Some(file.into());
        self
    }

    /// Points at a line (column 1).
    pub fn at_line(mut self, line: usize) -> Self {
        self.location = Some(Location { line, column: 1 });
        self
    }

    /// Points at a byte span of `source`, deriving line and column.
    pub fn at_span(mut self, source: Arc<str>, span: Range<usize>) -> Self {
        self.location = Some(location_of(&source, span.start));
        self.span = Some(span);
        self.source = Some(source);
        self
    }

    /// Adds a hint.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// `file:line:column` as far as known.
    pub fn place(&self) -> Option<String> {
        let file = self.file.as_ref()?.display().to_string();
        Some(match self.location {
            Some(l) => format!("{file}:{}:{}", l.line, l.column),
            None => file,
        })
    }
}

impl std::fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match self.severity {
            Severity::Warning => "warning",
            Severity::Error => "error",
        };
        match self.place() {
            Some(place) => write!(f, "{place}: {kind}: {}", self.message)?,
            None => write!(f, "{kind}: {}", self.message)?,
        }
        if let Some(help) = &self.help {
            write!(f, "\n  help: {help}")?;
        }
        Ok(())
    }
}

/// The 1-based line and column of byte `offset` in `text`.
pub fn location_of(text: &str, offset: usize) -> Location {
    let offset = offset.min(text.len());
    let before = &text[..text.floor_char_boundary(offset)];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    Location { line, column: before[line_start..].chars().count() + 1 }
}

/// A number (a manifest's, say) as messages show it: in its shortest decimal form for
/// everyday sizes (`0.38`, `420`), in exponent form (`1e300`) when very large or very small,
/// not as hundreds of digits.
#[derive(Clone, Copy, Debug)]
pub struct Shown(pub f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let size = self.0.abs();
        if size != 0.0 && size.is_finite() && !(1e-6..1e9).contains(&size) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_show_short() {
        let shown = |x: f64| Shown(x).to_string();
        assert_eq!(shown(420.0), "420");
        assert_eq!(shown(0.38), "0.38");
        assert_eq!(shown(-1.0), "-1");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(123456789.0), "123456789");
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(-2.5e20), "-2.5e20");
        assert_eq!(shown(1e-300), "1e-300");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(f64::INFINITY), "inf");
    }
}

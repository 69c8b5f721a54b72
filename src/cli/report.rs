//! Rendering diagnostics for people: the offending line with the span underlined where the
//! source is known (miette), else `file:line: error: message` and the hint.

use crate::diagnostic::{Diagnostic, Severity};

/// Prints one diagnostic to standard error.
pub fn eprint(diagnostic: &Diagnostic) {
    eprintln!("{}", render(diagnostic));
}

/// The text printed for a diagnostic: coloured on a terminal.
pub fn render(d: &Diagnostic) -> String {
    render_with(d, theme())
}

/// The text of a diagnostic without colours (the live page shows it).
pub fn render_plain(d: &Diagnostic) -> String {
    render_with(d, miette::GraphicalTheme::unicode_nocolor())
}

fn render_with(d: &Diagnostic, theme: miette::GraphicalTheme) -> String {
    // The plain first line always names file:line:column, so it can be grepped and clicked.
    let mut text = d.to_string();
    if let (Some(source), Some(span), Some(file)) = (&d.source, &d.span, &d.file) {
        let label = miette::LabeledSpan::at(span.clone(), "here");
        let mut snippet = miette::MietteDiagnostic::new(d.message.clone()).with_labels([label]);
        snippet.severity = Some(match d.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        });
        let report = miette::Report::new(snippet).with_source_code(miette::NamedSource::new(
            file.display().to_string(),
            source.to_string(),
        ));
        let handler = miette::GraphicalReportHandler::new_themed(theme);
        let mut out = String::new();
        if handler.render_report(&mut out, report.as_ref()).is_ok() {
            // The snippet repeats the message; keep only the source excerpt below our line.
            let excerpt: Vec<&str> = out.lines().skip(1).collect();
            text = format!("{}\n{}", first_line(d), excerpt.join("\n"));
            if let Some(help) = &d.help {
                text.push_str(&format!("\n  help: {help}"));
            }
        }
    }
    text
}

fn first_line(d: &Diagnostic) -> String {
    d.to_string().lines().next().unwrap_or_default().to_string()
}

fn theme() -> miette::GraphicalTheme {
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    }
}

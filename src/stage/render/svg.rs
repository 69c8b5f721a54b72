//! The SVG writer of the render stage: a [`Page`] as an SVG document, 1 user unit = 1 mm,
//! operation layers as Inkscape layers, numbers with at most three decimals.

use super::{Group, GroupKind, Node, Page, Path, Pen};
use std::fmt::Write;

/// The Inkscape namespace, for `inkscape:groupmode="layer"`.
const INKSCAPE: &str = "http://www.inkscape.org/namespaces/inkscape";

/// The SVG text of a page.
pub(super) fn write(page: &Page) -> String {
    let mut out = String::new();
    let (width, height) = (number(page.width), number(page.height));
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:inkscape=\"{INKSCAPE}\" \
         width=\"{width}mm\" height=\"{height}mm\" viewBox=\"0 0 {width} {height}\">"
    );
    let _ = writeln!(out, "<title>{}</title>", escape(&page.title));
    let _ = writeln!(out, "<desc>{}</desc>", escape(&page.description));
    for node in &page.nodes {
        write_node(&mut out, node, 0);
    }
    out.push_str("</svg>\n");
    out
}

/// One node, indented by `depth`.
fn write_node(out: &mut String, node: &Node, depth: usize) {
    match node {
        Node::Group(group) => write_group(out, group, depth),
        Node::Path(path) => write_path(out, path, depth),
    }
}

/// A `<g>` and its content.
fn write_group(out: &mut String, group: &Group, depth: usize) {
    indent(out, depth);
    match &group.kind {
        GroupKind::Layer(name) => {
            // Layer names come from the cutter profile: the id keeps only XML name characters.
            let id: String = name
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '-' })
                .collect();
            let _ = writeln!(
                out,
                "<g id=\"{id}\" inkscape:groupmode=\"layer\" inkscape:label=\"{}\">",
                escape(name)
            );
        }
        GroupKind::Class(class) => {
            let _ = writeln!(out, "<g class=\"{class}\">");
        }
    }
    for node in &group.nodes {
        write_node(out, node, depth + 1);
    }
    indent(out, depth);
    out.push_str("</g>\n");
}

/// A `<path>`: each polyline `M x y L x y …`, closed ones ending in `Z`.
fn write_path(out: &mut String, path: &Path, depth: usize) {
    let mut data = String::new();
    for line in &path.lines {
        for (i, p) in line.points.iter().enumerate() {
            if !data.is_empty() {
                data.push(' ');
            }
            data.push(if i == 0 { 'M' } else { 'L' });
            push_number(&mut data, p.x);
            data.push(' ');
            push_number(&mut data, p.y);
        }
        if line.closed {
            data.push_str(" Z");
        }
    }
    if data.is_empty() {
        return;
    }
    indent(out, depth);
    let _ = writeln!(out, "<path d=\"{data}\" {}/>", pen_attributes(&path.pen));
}

/// The stroke attributes of a pen.
fn pen_attributes(pen: &Pen) -> String {
    let [r, g, b] = pen.color;
    let mut attributes = format!(
        "fill=\"none\" stroke=\"#{r:02x}{g:02x}{b:02x}\" stroke-width=\"{}\"",
        number(pen.width)
    );
    if !pen.dash.is_empty() {
        let dash: Vec<String> = pen.dash.iter().map(|&d| number(d)).collect();
        let _ = write!(attributes, " stroke-dasharray=\"{}\"", dash.join(" "));
    }
    if pen.round {
        attributes.push_str(" stroke-linecap=\"round\" stroke-linejoin=\"round\"");
    }
    attributes
}

/// Two spaces per level.
fn indent(out: &mut String, depth: usize) {
    for _ in 0..depth + 1 {
        out.push_str("  ");
    }
}

/// A number with at most three decimals, trailing zeros and a negative zero removed.
pub(super) fn number(value: f64) -> String {
    let mut text = String::with_capacity(12);
    push_number(&mut text, value);
    text
}

/// [`number`] appended to `out`.
fn push_number(out: &mut String, value: f64) {
    // Integer arithmetic instead of `format!("{:.3}")`: the same digits for every value the
    // sheets hold, several times faster (sheets are mostly numbers).
    let thousandths = (value * 1000.0).round();
    if !thousandths.is_finite() {
        out.push('0');
    } else if thousandths.abs() >= 1e15 {
        let _ = write!(out, "{}", thousandths / 1000.0);
    } else {
        push_scaled(out, thousandths as i64, 3);
    }
}

/// Appends `scaled / 10^decimals` in fixed decimals, trailing zeros (and a point with none
/// after it) dropped, without the formatting machinery: sheets are mostly numbers.
pub(super) fn push_scaled(out: &mut String, scaled: i64, decimals: u32) {
    if scaled < 0 {
        out.push('-');
    }
    let scale = 10u64.pow(decimals);
    let magnitude = scaled.unsigned_abs();
    push_digits(out, magnitude / scale, 1);
    let mut fraction = magnitude % scale;
    if fraction > 0 {
        let mut digits = decimals as usize;
        while fraction.is_multiple_of(10) {
            fraction /= 10;
            digits -= 1;
        }
        out.push('.');
        push_digits(out, fraction, digits);
    }
}

/// Appends `value`'s decimal digits, zero-padded to at least `width`.
fn push_digits(out: &mut String, mut value: u64, width: usize) {
    let mut buffer = [b'0'; 20];
    let mut start = buffer.len();
    while value > 0 || buffer.len() - start < width {
        start -= 1;
        buffer[start] = b'0' + (value % 10) as u8;
        value /= 10;
    }
    out.push_str(std::str::from_utf8(&buffer[start..]).expect("ASCII digits"));
}

/// Text escaped for XML content and attributes.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_at_most_three_decimals() {
        for (value, text) in [
            (0.0, "0"),
            (-0.0, "0"),
            (-0.0001, "0"),
            (420.0, "420"),
            (0.025, "0.025"),
            (1.5, "1.5"),
            (-2.25, "-2.25"),
            (1.23456, "1.235"),
            (1.0004, "1"),
            (f64::NAN, "0"),
            (0.0005, "0.001"),
            (-1.02, "-1.02"),
            (812.0, "812"),
            (3.100, "3.1"),
        ] {
            assert_eq!(number(value), text, "{value}");
        }
    }

    #[test]
    fn fixed_decimals_equal_rounding_and_trimming_a_formatted_number() {
        // The digit writer against the formatting machinery, on values of every size and sign.
        let mut unit = crate::geom::units(3u64);
        for _ in 0..20_000 {
            let value = (unit() - 0.5) * 10f64.powi((unit() * 9.0) as i32);
            for decimals in [3, 4] {
                let scale = 10f64.powi(decimals as i32);
                let scaled = (value * scale).round() as i64;
                let mut text = String::new();
                push_scaled(&mut text, scaled, decimals);
                let formatted = format!("{:.*}", decimals as usize, scaled as f64 / scale);
                let trimmed = formatted.trim_end_matches('0').trim_end_matches('.');
                let expected = if trimmed == "-0" { "0" } else { trimmed };
                assert_eq!(text, expected, "{scaled} at {decimals} decimals");
            }
        }
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}

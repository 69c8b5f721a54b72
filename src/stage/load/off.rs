//! Object File Format (OFF) reader, ASCII, to a [`RawMesh`] with the line of every vertex and
//! face.
//!
//! The format: an optional header keyword (`OFF`, with the prefixes `ST`, `C`, `N`, `4` of
//! the variants carrying texture coordinates, colours, normals or a fourth coordinate), the
//! counts `vertices faces edges` (on the header line or the next), then one vertex per line
//! (`x y z`, then whatever the variant adds) and one face per line (`n i1 … in`, indices from 0,
//! then an optional colour). `#` starts a comment; blank lines are skipped. Small enough to
//! read here, which gives every error its line. `OFF BINARY` and the `n`-dimensional `nOFF`
//! are refused by name.

use std::str::SplitWhitespace;

use glam::DVec3;

use super::validate::{RawMesh, VertexNaming, too_few_corners, vertex_out_of_range};
use crate::diagnostic::Diagnostic;

/// Parses OFF bytes. Invalid UTF-8 is tolerated in comments.
pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh, Diagnostic> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let text = String::from_utf8_lossy(bytes);
    let mut lines = content_lines(&text);
    let announced = read_header(&mut lines)?;
    let mut mesh = RawMesh {
        vertex_naming: VertexNaming::FromZeroWithLines,
        face_numbering: "faces are numbered from 0 in file order",
        ..RawMesh::default()
    };
    // Counts come from the file: reserve no more than the text could hold.
    let room = text.len() / 4;
    mesh.positions.reserve(announced.vertices.min(room));
    mesh.vertex_lines.reserve(announced.vertices.min(room));
    for k in 0..announced.vertices {
        let Some((line, content)) = lines.next() else {
            return Err(truncated(k, announced.vertices, "vertices"));
        };
        mesh.positions.push(read_vertex(k, line, content, announced.four)?);
        mesh.vertex_lines.push(Some(line));
    }
    for k in 0..announced.faces {
        let Some((line, content)) = lines.next() else {
            return Err(truncated(k, announced.faces, "faces"));
        };
        mesh.faces.push(read_face(k, line, content, announced.vertices)?);
        mesh.face_lines.push(Some(line));
    }
    Ok(mesh)
}

/// Every line that holds something, with its number (from 1), comments removed.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n').enumerate().filter_map(|(i, line)| {
        let content = line.split('#').next().unwrap_or("").trim();
        (!content.is_empty()).then_some((i + 1, content))
    })
}

/// What the header announces: how many vertices and faces follow, and whether each vertex
/// carries a fourth coordinate.
struct Announced {
    vertices: usize,
    faces: usize,
    four: bool,
}

/// Reads the header from `lines`: the keyword (if any) and the counts, which follow it on its
/// line or stand on the next.
fn read_header<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
) -> Result<Announced, Diagnostic> {
    let Some((first_line, first)) = lines.next() else {
        return Err(Diagnostic::error("the OFF file is empty").with_help(
            "an OFF file starts with `OFF` and the counts of vertices, faces and edges",
        ));
    };
    let mut tokens = first.split_whitespace();
    let four = read_keyword(&mut tokens, first_line)?;
    let (counts_line, mut counts): (usize, Vec<&str>) = match tokens.clone().next() {
        Some(_) => (first_line, tokens.collect()),
        None => match lines.next() {
            Some((line, content)) => (line, content.split_whitespace().collect()),
            None => {
                return Err(Diagnostic::error("the OFF file ends before the counts")
                    .at_line(first_line)
                    .with_help("after `OFF` come the counts of vertices, faces and edges"));
            }
        },
    };
    counts.truncate(3);
    let count = |k: usize, what: &str| -> Result<usize, Diagnostic> {
        counts.get(k).and_then(|c| c.parse::<usize>().ok()).ok_or_else(|| {
            Diagnostic::error(format!("the OFF counts line needs the number of {what}"))
                .at_line(counts_line)
                .with_help("the line after `OFF` is `vertices faces edges`, e.g. `8 6 0`")
        })
    };
    let (vertices, faces) = (count(0, "vertices")?, count(1, "faces")?);
    if faces > super::validate::MAX_FACES {
        return Err(Diagnostic::error(format!(
            "the OFF file announces {faces} faces, more than twofold reads ({})",
            super::validate::MAX_FACES
        ))
        .at_line(counts_line));
    }
    Ok(Announced { vertices, faces, four })
}

/// Reads the header keyword off the first line's `tokens`, if it has one (a file may start
/// with the counts), and tells whether vertices carry a fourth coordinate. Leaves `tokens` at
/// the first count.
fn read_keyword(tokens: &mut SplitWhitespace<'_>, line: usize) -> Result<bool, Diagnostic> {
    let keyword = tokens.clone().next().unwrap_or("");
    match header(keyword) {
        Some(Header::Ascii { four }) => {
            tokens.next();
            if tokens.clone().next() == Some("BINARY") {
                return Err(Diagnostic::error("binary OFF files are not supported")
                    .at_line(line)
                    .with_help("export the OFF file as text, or use PLY or STL"));
            }
            Ok(four)
        }
        Some(Header::Dimensional) => Err(Diagnostic::error(format!(
            "`{keyword}` (an OFF file of any dimension) is not supported, only 3D `OFF`"
        ))
        .at_line(line)),
        None if keyword.parse::<u64>().is_ok() => Ok(false),
        None => Err(Diagnostic::error(format!(
            "not an OFF file: it starts with `{keyword}`, not `OFF` or the counts"
        ))
        .at_line(line)),
    }
}

/// Reads vertex `k` from its line's `content`: `x y z`, and `w` when `four`.
fn read_vertex(k: usize, line: usize, content: &str, four: bool) -> Result<DVec3, Diagnostic> {
    let mut numbers = content.split_whitespace().map(|t| (t, t.parse::<f64>()));
    let mut coordinate = |axis: &str| -> Result<f64, Diagnostic> {
        match numbers.next() {
            Some((_, Ok(value))) => Ok(value),
            Some((token, Err(_))) => {
                Err(Diagnostic::error(format!("malformed number `{token}` in vertex {k}"))
                    .at_line(line))
            }
            None => Err(Diagnostic::error(format!(
                "vertex {k} has no {axis} coordinate (a vertex line is `x y z`)"
            ))
            .at_line(line)),
        }
    };
    let (x, y, z) = (coordinate("x")?, coordinate("y")?, coordinate("z")?);
    let w = if four { coordinate("w")? } else { 1.0 };
    // A fourth (homogeneous) coordinate divides the others; 0 is a point at infinity, which
    // validation then reports as not finite.
    Ok(DVec3::new(x, y, z) / w)
}

/// Reads face `k` from its line's `content`: `n i1 … in`, each index below `vertices`.
fn read_face(
    k: usize,
    line: usize,
    content: &str,
    vertices: usize,
) -> Result<Vec<usize>, Diagnostic> {
    let mut tokens = content.split_whitespace();
    let corners = tokens.next().and_then(|t| t.parse::<usize>().ok()).ok_or_else(|| {
        Diagnostic::error(format!(
            "face {k} must start with its number of corners (a face line is `n i1 … in`)"
        ))
        .at_line(line)
    })?;
    let mut face = Vec::with_capacity(corners.min(content.len()));
    for _ in 0..corners {
        let index = match tokens.next() {
            Some(token) => token.parse::<usize>().map_err(|_| {
                Diagnostic::error(format!("malformed vertex index `{token}` in face {k}"))
                    .at_line(line)
            })?,
            None => {
                return Err(Diagnostic::error(format!(
                    "face {k} announces {corners} corners but lists {}",
                    face.len()
                ))
                .at_line(line));
            }
        };
        if index >= vertices {
            return Err(Diagnostic::error(vertex_out_of_range(k, index, vertices)).at_line(line));
        }
        face.push(index);
    }
    if corners < 3 {
        return Err(Diagnostic::error(too_few_corners(k, corners)).at_line(line));
    }
    Ok(face)
}

/// The error for a file that ends before the `count` vertices or faces its header announced.
fn truncated(k: usize, count: usize, what: &str) -> Diagnostic {
    Diagnostic::error(format!(
        "the OFF file ends after {k} of its {count} {what}: it is truncated, or its counts are \
         wrong"
    ))
}

/// What the first keyword says.
enum Header {
    /// `OFF` and its 3D variants; `four` when vertices carry a fourth coordinate.
    Ascii { four: bool },
    /// `nOFF`: the dimension follows.
    Dimensional,
}

/// What kind of header `keyword` is, or `None` when it is no OFF keyword.
fn header(keyword: &str) -> Option<Header> {
    let mut rest = keyword.strip_suffix("OFF")?;
    if rest.ends_with('n') {
        return Some(Header::Dimensional);
    }
    let four = rest.ends_with('4');
    if four {
        rest = &rest[..rest.len() - 1];
    }
    // Any of ST, C, N in this order, each at most once.
    for prefix in ["N", "C", "ST"] {
        rest = rest.strip_suffix(prefix).unwrap_or(rest);
    }
    rest.is_empty().then_some(Header::Ascii { four })
}

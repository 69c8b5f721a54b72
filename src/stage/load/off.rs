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

use glam::DVec3;

use super::validate::{RawMesh, VertexNaming};
use crate::diagnostic::Diagnostic;

/// Parses OFF bytes. Invalid UTF-8 is tolerated in comments.
pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh, Diagnostic> {
    let bytes = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    let text = String::from_utf8_lossy(bytes);
    // Every line that holds something, with its number, comments removed.
    let mut lines = text.split('\n').enumerate().filter_map(|(i, line)| {
        let content = line.split('#').next().unwrap_or("").trim();
        (!content.is_empty()).then_some((i + 1, content))
    });
    let Some((first_line, first)) = lines.next() else {
        return Err(Diagnostic::error("the OFF file is empty").with_help(
            "an OFF file starts with `OFF` and the counts of vertices, faces and edges",
        ));
    };
    let mut tokens = first.split_whitespace();
    let keyword = tokens.clone().next().unwrap_or("");
    let four = match header(keyword) {
        Some(Header::Ascii { four }) => {
            tokens.next();
            if tokens.clone().next() == Some("BINARY") {
                return Err(Diagnostic::error("binary OFF files are not supported")
                    .at_line(first_line)
                    .with_help("export the OFF file as text, or use PLY or STL"));
            }
            four
        }
        Some(Header::Dimensional) => {
            return Err(Diagnostic::error(format!(
                "`{keyword}` (an OFF file of any dimension) is not supported, only 3D `OFF`"
            ))
            .at_line(first_line));
        }
        None if keyword.parse::<u64>().is_ok() => false,
        None => {
            return Err(Diagnostic::error(format!(
                "not an OFF file: it starts with `{keyword}`, not `OFF` or the counts"
            ))
            .at_line(first_line));
        }
    };
    // The counts follow the keyword on its line, or stand on the next one.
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
    let (vertex_count, face_count) = (count(0, "vertices")?, count(1, "faces")?);
    if face_count > super::validate::MAX_FACES {
        return Err(Diagnostic::error(format!(
            "the OFF file announces {face_count} faces, more than twofold reads ({})",
            super::validate::MAX_FACES
        ))
        .at_line(counts_line));
    }
    let mut mesh = RawMesh {
        vertex_naming: VertexNaming::FromZeroWithLines,
        face_numbering: "faces are numbered from 0 in file order",
        ..RawMesh::default()
    };
    // Counts come from the file: reserve no more than the text could hold.
    let room = text.len() / 4;
    mesh.positions.reserve(vertex_count.min(room));
    mesh.vertex_lines.reserve(vertex_count.min(room));
    for k in 0..vertex_count {
        let Some((line, content)) = lines.next() else {
            return Err(truncated(k, vertex_count, "vertices"));
        };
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
        // A fourth (homogeneous) coordinate divides the others; 0 is a point at infinity,
        // which validation then reports as not finite.
        mesh.positions.push(DVec3::new(x, y, z) / w);
        mesh.vertex_lines.push(Some(line));
    }
    for k in 0..face_count {
        let Some((line, content)) = lines.next() else {
            return Err(truncated(k, face_count, "faces"));
        };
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
            if index >= vertex_count {
                return Err(Diagnostic::error(format!(
                    "face {k} refers to vertex {index} but only {vertex_count} vertices are \
                     defined (numbered from 0)"
                ))
                .at_line(line));
            }
            face.push(index);
        }
        // Points and edges (one or two corners) are not faces of a surface.
        if corners < 3 {
            return Err(Diagnostic::error(format!(
                "face {k} has {corners} corners; a face needs at least 3"
            ))
            .at_line(line));
        }
        mesh.faces.push(face);
        mesh.face_lines.push(Some(line));
    }
    Ok(mesh)
}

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

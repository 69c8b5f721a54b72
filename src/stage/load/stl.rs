//! STL reader, ASCII and binary, to a [`RawMesh`] of one triangle per facet.
//!
//! ASCII goes through `stl_io`, facet by facet, so an error names the facet and its line.
//! Binary is read here: it is a fixed 50-byte record per facet, and reading it ourselves lets
//! us accept binary files whose 80-byte header starts with `solid` (several exporters write
//! that), which `stl_io` would take for ASCII. Vertices are not merged here; validation welds.

use std::io::Cursor;

use glam::DVec3;

use super::validate::{RawMesh, VertexNaming};
use crate::diagnostic::Diagnostic;

const HEADER_BYTES: usize = 84;
const FACET_BYTES: usize = 50;
const NUMBERING: &str = "faces are numbered from 0 in file order, one per facet";

/// Parses STL bytes, deciding between ASCII and binary by content, not by extension.
pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh, Diagnostic> {
    if looks_binary(bytes) { binary(bytes) } else { ascii(bytes) }
}

/// A binary file whose facet count matches its size exactly is binary even if its header
/// starts with `solid`; otherwise `solid` means ASCII.
fn looks_binary(bytes: &[u8]) -> bool {
    if let Some(count) = facet_count(bytes)
        && expected_binary_len(count) == Some(bytes.len())
    {
        return true;
    }
    !skip_bom_and_space(bytes).starts_with(b"solid")
}

fn skip_bom_and_space(bytes: &[u8]) -> &[u8] {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    bytes.get(start..).unwrap_or(&[])
}

fn facet_count(bytes: &[u8]) -> Option<u32> {
    let count: [u8; 4] = bytes.get(80..HEADER_BYTES)?.try_into().ok()?;
    Some(u32::from_le_bytes(count))
}

fn expected_binary_len(count: u32) -> Option<usize> {
    usize::try_from(count).ok()?.checked_mul(FACET_BYTES)?.checked_add(HEADER_BYTES)
}

fn new_mesh() -> RawMesh {
    RawMesh {
        vertex_naming: VertexNaming::PerFacet,
        face_numbering: NUMBERING,
        ..RawMesh::default()
    }
}

fn binary(bytes: &[u8]) -> Result<RawMesh, Diagnostic> {
    let Some(count) = facet_count(bytes) else {
        return Err(Diagnostic::error(format!(
            "not an STL file: a binary STL starts with an 84-byte header, this file has {} bytes",
            bytes.len()
        ))
        .with_help("an ASCII STL must start with `solid`"));
    };
    let needed = expected_binary_len(count);
    let Some(body) = needed.and_then(|end| bytes.get(HEADER_BYTES..end)) else {
        let complete = (bytes.len() - HEADER_BYTES) / FACET_BYTES;
        return Err(Diagnostic::error(format!(
            "the binary STL header announces {count} facets but the file ends inside facet \
             {complete}"
        ))
        .with_help("the file is truncated or not an STL file; facets are numbered from 0"));
    };
    // Trailing bytes after the announced facets are ignored: some exporters pad the file.
    let mut mesh = new_mesh();
    for (facet, record) in body.chunks_exact(FACET_BYTES).enumerate() {
        // Record: normal (3 × f32), three vertices (3 × f32 each), 2 attribute bytes. The
        // normal is ignored: validation derives orientation from the winding and neighbours.
        let float = |offset: usize| -> f64 {
            let raw = [record[offset], record[offset + 1], record[offset + 2], record[offset + 3]];
            f64::from(f32::from_le_bytes(raw))
        };
        let first = mesh.positions.len();
        for corner in 0..3 {
            let offset = 12 + 12 * corner;
            mesh.positions.push(DVec3::new(float(offset), float(offset + 4), float(offset + 8)));
        }
        mesh.faces.push(vec![first, first + 1, first + 2]);
        mesh.face_lines.push(None);
        debug_assert_eq!(mesh.faces.len(), facet + 1);
    }
    Ok(mesh)
}

fn ascii(bytes: &[u8]) -> Result<RawMesh, Diagnostic> {
    let text = String::from_utf8_lossy(skip_bom_and_space(bytes));
    // `stl_io` insists on "solid " with a space; a bare `solid` line (no name) is valid STL, so
    // give it a name. The line count stays the same, so line numbers still match.
    let rest = text.find('\n').map_or("", |i| &text[i..]);
    let normalized = format!("solid twofold{rest}");
    // Where `stl_io` filters blank lines, we keep them so facets map to real line numbers.
    // Offset by the whitespace skipped before `solid`.
    let skipped_lines = bytes.len().saturating_sub(skip_bom_and_space(bytes).len());
    let skipped_lines =
        bytes.get(..skipped_lines).map_or(0, |head| head.iter().filter(|&&b| b == b'\n').count());
    let facet_lines: Vec<usize> = normalized
        .lines()
        .enumerate()
        .filter(|(_, line)| line.split_whitespace().next() == Some("facet"))
        .map(|(i, _)| i + 1 + skipped_lines)
        .collect();
    let mut cursor = Cursor::new(normalized.as_bytes());
    let triangles = stl_io::create_stl_reader(&mut cursor).map_err(|error| {
        Diagnostic::error(format!("cannot read the ASCII STL: {error}")).at_line(1 + skipped_lines)
    })?;
    let mut mesh = new_mesh();
    for (facet, triangle) in triangles.enumerate() {
        let line = facet_lines.get(facet).copied();
        let triangle = triangle.map_err(|error| {
            let diagnostic = Diagnostic::error(format!("cannot read facet {facet}: {error}"));
            match line {
                Some(line) => diagnostic.at_line(line),
                None => diagnostic.with_help(
                    "the file may be truncated, or have text after the last facet other than \
                     `endsolid`",
                ),
            }
        })?;
        let first = mesh.positions.len();
        for vertex in triangle.vertices {
            let [x, y, z] = vertex.0.map(f64::from);
            mesh.positions.push(DVec3::new(x, y, z));
        }
        mesh.faces.push(vec![first, first + 1, first + 2]);
        mesh.face_lines.push(line);
    }
    Ok(mesh)
}

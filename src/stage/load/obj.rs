//! Wavefront OBJ reader: `v` and `f` statements to a [`RawMesh`], with the line of every
//! vertex and face.
//!
//! Our own parser rather than `tobj`, because every error must name its line (tobj's errors
//! carry none) and because tobj triangulates n-gons only as fans, which is wrong for concave
//! ones (the repair step splits them by ear clipping instead). It accepts what tobj accepts:
//! `v x y z [w]` (extra numbers such as vertex colours are checked and ignored), `f` with
//! `v`, `v/vt`, `v//vn` and `v/vt/vn` forms, negative (relative) indices, `#` comments, line
//! continuation with a trailing `\`, `o`, `g`, `s`, `mtllib`, `usemtl`, `vt`, `vn`, `vp`, `l`
//! and `p` (read past), in UTF-8 or, with a byte-order mark, UTF-16. Faces stay n-gons
//! (validation checks they are flat and convex, or the repair step splits them). Texture
//! coordinates, normals, groups, materials, lines, points and unknown statements are ignored:
//! a paper model needs only the shape.

use glam::DVec3;

use super::validate::{RawMesh, VertexNaming};
use crate::diagnostic::Diagnostic;

/// The text of an OBJ file: UTF-16 when it starts with a UTF-16 byte-order mark (some Windows
/// tools write that), else UTF-8, a UTF-8 byte-order mark dropped. Invalid sequences become
/// U+FFFD, which only matters inside numbers (reported there) or names (ignored).
fn decode(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    let utf16 = |rest: &[u8], from: fn([u8; 2]) -> u16| {
        let units: Vec<u16> =
            rest.chunks(2).map(|c| from([c[0], c.get(1).copied().unwrap_or(0)])).collect();
        std::borrow::Cow::Owned(String::from_utf16_lossy(&units))
    };
    if let Some(rest) = bytes.strip_prefix(b"\xff\xfe") {
        return utf16(rest, u16::from_le_bytes);
    }
    if let Some(rest) = bytes.strip_prefix(b"\xfe\xff") {
        return utf16(rest, u16::from_be_bytes);
    }
    // Editors on Windows may start the file with a byte-order mark; it is not part of the
    // first statement.
    String::from_utf8_lossy(bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes))
}

/// Parses OBJ bytes. Invalid UTF-8 is tolerated outside numbers (comments, names).
pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh, Diagnostic> {
    let text = decode(bytes);
    let mut reader = Reader {
        mesh: RawMesh {
            vertex_naming: VertexNaming::FromOne,
            face_numbering: "faces are numbered from 0 in file order",
            ..RawMesh::default()
        },
    };
    let mut logical = String::new();
    let mut first_line = 1;
    let mut continued = false;
    for (i, physical) in text.split('\n').enumerate() {
        let line_number = i + 1;
        if !continued {
            first_line = line_number;
            logical.clear();
        }
        let physical = physical.trim_end();
        match physical.strip_suffix('\\') {
            Some(head) => {
                logical.push_str(head);
                logical.push(' ');
                continued = true;
            }
            None => {
                logical.push_str(physical);
                continued = false;
                reader.statement(&logical, first_line)?;
            }
        }
    }
    if continued {
        reader.statement(&logical, first_line)?;
    }
    reader.check_forward_references()?;
    Ok(reader.mesh)
}

struct Reader {
    mesh: RawMesh,
}

impl Reader {
    /// Handles one logical line (continuations joined), numbered by its first physical line.
    fn statement(&mut self, logical: &str, line: usize) -> Result<(), Diagnostic> {
        let content = logical.split('#').next().unwrap_or("");
        let mut tokens = content.split_whitespace();
        match tokens.next() {
            Some("v") => self.vertex(tokens, line),
            Some("f") => self.face(tokens, line),
            _ => Ok(()),
        }
    }

    fn vertex<'a>(
        &mut self,
        tokens: impl Iterator<Item = &'a str>,
        line: usize,
    ) -> Result<(), Diagnostic> {
        let mut coordinates = Vec::with_capacity(4);
        for token in tokens {
            // `f64::from_str` also accepts `inf` and `NaN`; validation reports those by vertex.
            let value = token.parse::<f64>().map_err(|_| {
                Diagnostic::error(format!("malformed number `{token}` in a vertex")).at_line(line)
            })?;
            coordinates.push(value);
        }
        let [x, y, z, ..] = coordinates[..] else {
            return Err(Diagnostic::error(format!(
                "a vertex needs three coordinates (`v x y z`), this one has {}",
                coordinates.len()
            ))
            .at_line(line));
        };
        self.mesh.positions.push(DVec3::new(x, y, z));
        self.mesh.vertex_lines.push(Some(line));
        Ok(())
    }

    fn face<'a>(
        &mut self,
        tokens: impl Iterator<Item = &'a str>,
        line: usize,
    ) -> Result<(), Diagnostic> {
        let defined = self.mesh.positions.len();
        let mut face = Vec::new();
        for token in tokens {
            let mut parts = token.split('/');
            let vertex = parts.next().unwrap_or("");
            let index = parse_index(vertex, token, line)?;
            // Texture and normal indices are not used, but a malformed one means a broken file.
            for (k, part) in parts.enumerate() {
                if k >= 2 {
                    return Err(Diagnostic::error(format!(
                        "malformed face vertex `{token}`: expected `v`, `v/vt`, `v//vn` or \
                         `v/vt/vn`"
                    ))
                    .at_line(line));
                }
                if !part.is_empty() {
                    parse_index(part, token, line)?;
                }
            }
            let resolved = if index > 0 {
                // Checked against the final vertex count after the whole file is read, since
                // some exporters write faces before the vertices they use.
                usize::try_from(index - 1).ok()
            } else {
                // Relative: -1 is the last vertex defined so far.
                usize::try_from(index.unsigned_abs())
                    .ok()
                    .and_then(|back| defined.checked_sub(back))
            };
            let Some(resolved) = resolved else {
                return Err(Diagnostic::error(format!(
                    "face refers to vertex {index} (counting back from the last one) but only \
                     {defined} vertices are defined before this line"
                ))
                .at_line(line));
            };
            face.push(resolved);
        }
        if face.len() < 3 {
            return Err(Diagnostic::error(format!(
                "a face needs at least 3 vertices, this one has {}",
                face.len()
            ))
            .at_line(line));
        }
        self.mesh.faces.push(face);
        self.mesh.face_lines.push(Some(line));
        Ok(())
    }

    /// Positive indices may point forward; once every vertex is known they must exist.
    fn check_forward_references(&self) -> Result<(), Diagnostic> {
        let defined = self.mesh.positions.len();
        for (face, line) in self.mesh.faces.iter().zip(&self.mesh.face_lines) {
            // Relative indices were resolved within range, so an offender was written as
            // `v + 1`.
            if let Some(v) = face.iter().find(|&&v| v >= defined) {
                let diagnostic = Diagnostic::error(format!(
                    "face refers to vertex {} but only {defined} vertices are defined",
                    v + 1
                ));
                return Err(match line {
                    Some(line) => diagnostic.at_line(*line),
                    None => diagnostic,
                });
            }
        }
        Ok(())
    }
}

/// A vertex, texture or normal index of a face: a non-zero integer.
fn parse_index(text: &str, token: &str, line: usize) -> Result<i64, Diagnostic> {
    let index = text.parse::<i64>().map_err(|_| {
        Diagnostic::error(format!("malformed index `{text}` in face vertex `{token}`"))
            .at_line(line)
    })?;
    if index == 0 {
        return Err(Diagnostic::error(format!(
            "index 0 in face vertex `{token}` is invalid: OBJ counts from 1 (or from -1 \
             backwards)"
        ))
        .at_line(line));
    }
    Ok(index)
}

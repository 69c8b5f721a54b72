//! Wavefront OBJ reader: `v` and `f` statements to a [`RawMesh`], with the line of every
//! vertex and face.
//!
//! Our own parser rather than `tobj`, because every error must name its line (tobj's errors
//! carry none) and because tobj triangulates n-gons only as fans, which is wrong for concave
//! ones (the repair step splits them by ear clipping instead). It accepts what tobj accepts:
//! `v x y z [w]` (a weight divides the coordinates; what follows a position otherwise, such
//! as a colour, is ignored), `f` with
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
        short_faces: Vec::new(),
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
    if let Some(&first) = reader.short_faces.first() {
        reader.mesh.warnings.push(
            Diagnostic::warning(format!(
                "ignored {} `f` statements with fewer than three corners (points and lines are \
                 not faces; the first is on line {first})",
                reader.short_faces.len()
            ))
            .at_line(first),
        );
    }
    Ok(reader.mesh)
}

struct Reader {
    mesh: RawMesh,
    /// Lines of `f` statements with fewer than three corners.
    short_faces: Vec<usize>,
}

impl Reader {
    /// Handles one logical line (continuations joined), numbered by its first physical line.
    fn statement(&mut self, logical: &str, line: usize) -> Result<(), Diagnostic> {
        // A comment starts with a word that starts with `#` (so `v#` is an unknown statement,
        // read past, as tobj reads it).
        let mut tokens = logical.split_whitespace().take_while(|t| !t.starts_with('#'));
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
        let tokens: Vec<&str> = tokens.collect();
        // The position, and a weight when there are exactly four numbers, must be numbers;
        // what follows a position otherwise (a colour) is not read, as tobj does not.
        let needed = if tokens.len() == 4 { 4 } else { 3 };
        let mut coordinates = Vec::with_capacity(4);
        for token in tokens.iter().take(needed) {
            // `f64::from_str` also accepts `inf` and `NaN`; validation reports those by vertex.
            let value = token.parse::<f64>().map_err(|_| {
                Diagnostic::error(format!("malformed number `{token}` in a vertex")).at_line(line)
            })?;
            coordinates.push(value);
        }
        let (x, y, z) = match coordinates[..] {
            // A fourth number is a weight that divides the others (as tobj reads it); six
            // or more are a colour after the position, ignored.
            [_, _, _, 0.0] => {
                return Err(Diagnostic::error(
                    "a vertex with a weight of 0 (`v x y z 0`) is a point at infinity",
                )
                .at_line(line));
            }
            [x, y, z, w] => (x / w, y / w, z / w),
            [x, y, z, ..] => (x, y, z),
            _ => {
                return Err(Diagnostic::error(format!(
                    "a vertex needs three coordinates (`v x y z`), this one has {}",
                    coordinates.len()
                ))
                .at_line(line));
            }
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
        let tokens: Vec<&str> = tokens.collect();
        if tokens.len() < 3 {
            // A point or a line written as `f` (tobj reads them as points and lines): not a
            // face; read past unparsed, and counted for one warning.
            self.short_faces.push(line);
            return Ok(());
        }
        let defined = self.mesh.positions.len();
        let mut face = Vec::new();
        for token in tokens {
            let mut parts = token.split('/');
            let vertex = parts.next().unwrap_or("");
            let index = parse_index(vertex, token, line)?;
            // Texture and normal indices are not used, but a malformed one means a broken file.
            for (k, part) in parts.enumerate() {
                // Empty parts are skipped, trailing slashes too, as tobj skips them.
                if k >= 2 && !part.is_empty() {
                    return Err(Diagnostic::error(format!(
                        "malformed face vertex `{token}`: expected `v`, `v/vt`, `v//vn` or \
                         `v/vt/vn`"
                    ))
                    .at_line(line));
                }
                // Unused, so any whole number will do (tobj takes a 0 for "none").
                if !part.is_empty() && part.parse::<i64>().is_err() {
                    return Err(Diagnostic::error(format!(
                        "malformed index `{part}` in face vertex `{token}`"
                    ))
                    .at_line(line));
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

#[cfg(test)]
mod tests {
    //! Parity with tobj (a dev-dependency, used only here): whatever tobj reads, this reader
    //! reads too, to the same faces and positions.

    use std::io::Cursor;

    use proptest::prelude::*;

    use super::*;

    /// tobj's faces (corner positions, in order), or `None` when tobj refuses the file.
    fn tobj_faces(text: &[u8]) -> Option<Vec<Vec<[f64; 3]>>> {
        let options = tobj::LoadOptions {
            single_index: false,
            triangulate: false,
            ignore_points: true,
            ignore_lines: true,
        };
        // tobj overflows on some indices (a panic in a debug build): that counts as refusing.
        let read = std::panic::catch_unwind(|| {
            tobj::load_obj_buf(&mut Cursor::new(text), &options, |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
        });
        let (models, _) = read.ok()?.ok()?;
        let mut faces = Vec::new();
        for model in models {
            let mesh = model.mesh;
            let arities: Vec<usize> = if mesh.face_arities.is_empty() {
                vec![3; mesh.indices.len() / 3]
            } else {
                mesh.face_arities.iter().map(|&a| a as usize).collect()
            };
            let mut next = 0;
            for arity in arities {
                let corners = mesh.indices.get(next..next + arity)?;
                next += arity;
                let point = |i: u32| {
                    let i = i as usize * 3;
                    Some([
                        *mesh.positions.get(i)?,
                        *mesh.positions.get(i + 1)?,
                        *mesh.positions.get(i + 2)?,
                    ])
                };
                if arity >= 3 {
                    faces.push(corners.iter().map(|&i| point(i)).collect::<Option<Vec<_>>>()?);
                }
            }
        }
        Some(faces)
    }

    /// This reader's faces of three or more corners, as corner positions.
    fn our_faces(text: &[u8]) -> Result<Vec<Vec<[f64; 3]>>, Diagnostic> {
        let mesh = parse(text)?;
        Ok(mesh
            .faces
            .iter()
            .filter(|f| f.len() >= 3)
            .map(|f| f.iter().map(|&v| mesh.positions[v].to_array()).collect())
            .collect())
    }

    fn same_as_tobj(text: &[u8]) -> Result<(), String> {
        let Some(theirs) = tobj_faces(text) else { return Ok(()) };
        let ours = our_faces(text).map_err(|e| format!("tobj reads it, twofold says {e}"))?;
        // tobj drops faces whose corners name no vertex only by failing; compare what both keep.
        if ours.len() != theirs.len() {
            return Err(format!("{} faces here, {} in tobj", ours.len(), theirs.len()));
        }
        for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            let same = a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(p, q)| (0..3).all(|i| p[i] == q[i] || (p[i].is_nan() && q[i].is_nan())));
            if !same {
                return Err(format!("face {k}: {a:?} here, {b:?} in tobj"));
            }
        }
        Ok(())
    }

    /// Every feature tobj reads, in one file: objects, groups, materials, smoothing, texture
    /// coordinates, normals, the four corner forms, negative indices, weights, colours, n-gons,
    /// points and lines.
    const FEATURES: &str = "# features\nmtllib a.mtl\no first\nv 0 0 0\nv 1 0 0\nv 1 1 0 0.5\n\
        v 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\ns 1\nusemtl paper\nf 1/1/1 2/2/1 3//1 4\n\
        g second\nv 2 0 0\nv 2 1 0\nv 3 0.5 0\nf -3 -2 -1\nf 2 5 7 6 3\nl 1 2\np 1\n";

    /// Colours after the positions (tobj wants them on every vertex or none).
    const COLOURS: &str = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n";

    #[test]
    fn tobj_reads_what_this_reader_reads() {
        same_as_tobj(COLOURS.as_bytes()).unwrap();
        assert!(tobj_faces(COLOURS.as_bytes()).is_some());
        // Beyond tobj: a colour that is not a number is not read either.
        assert_eq!(
            our_faces(b"v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 x\nf 1 2 3\n").unwrap().len(),
            1
        );
        // Beyond tobj: a polyline of three points is a line, not a face (tobj reads a face).
        let polyline = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\nl 1 2 3\n";
        assert_eq!(our_faces(polyline).unwrap().len(), 1);
        assert_eq!(tobj_faces(polyline).map(|faces| faces.len()), Some(2));
        same_as_tobj(FEATURES.as_bytes()).unwrap();
        assert_eq!(our_faces(FEATURES.as_bytes()).unwrap().len(), 3);
        assert!(tobj_faces(FEATURES.as_bytes()).is_some(), "the fixture must be valid for tobj");
        // Weights divide, as in tobj.
        assert_eq!(our_faces(FEATURES.as_bytes()).unwrap()[0][2], [2.0, 2.0, 0.0]);
    }

    fn mutation() -> impl Strategy<Value = (usize, u8, u8)> {
        (
            any::<usize>(),
            0u8..4,
            prop_oneof![
                Just(b' '),
                Just(b'/'),
                Just(b'-'),
                Just(b'\n'),
                Just(b'#'),
                Just(b'f'),
                Just(b'v'),
                b'0'..=b'9',
                any::<u8>()
            ],
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 2000,
            rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x0b1e_c7ed),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]
        /// Mutated copies of the feature file: wherever tobj still reads one, so does this
        /// reader, to the same faces.
        #[test]
        fn mutated_files_tobj_reads_read_the_same(mutations in proptest::collection::vec(mutation(), 1..4)) {
            let mut bytes = FEATURES.as_bytes().to_vec();
            for (at, kind, byte) in mutations {
                if bytes.is_empty() {
                    bytes.push(byte);
                }
                let at = at % bytes.len();
                match kind {
                    0 => bytes[at] = byte,
                    1 => bytes.insert(at, byte),
                    2 => { bytes.remove(at); }
                    _ => bytes.truncate(at.max(1)),
                }
            }
            // A line ending in `\` continues on the next, as the OBJ format has it; tobj reads
            // it as a line of its own, so there the two readers differ by design.
            let continued = |line: &[u8]| String::from_utf8_lossy(line).trim_end().ends_with('\\');
            prop_assume!(!bytes.split(|&b| b == b'\n').any(continued));
            // tobj reads a polyline of three or more points (`l 1 2 3`) as a face, even told
            // to ignore lines; a line is no face, here.
            let polyline = |line: &[u8]| {
                let line = String::from_utf8_lossy(line);
                let mut words = line.split_whitespace();
                words.next() == Some("l") && words.count() >= 3
            };
            prop_assume!(!bytes.split(|&b| b == b'\n').any(polyline));
            prop_assert!(same_as_tobj(&bytes).is_ok(), "{:?}: {}", String::from_utf8_lossy(&bytes), same_as_tobj(&bytes).unwrap_err());
        }
    }
}

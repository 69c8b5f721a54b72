//! Stanford PLY reader (ASCII, binary little and big endian) to a [`RawMesh`], through
//! `ply-rs-bw` (the maintained fork of `ply-rs`); the only file that knows that crate.
//!
//! The `vertex` element's `x`, `y`, `z` (any numeric type) are the positions, the `face`
//! element's `vertex_indices` (or `vertex_index`) list the faces, indices from 0; every other
//! element and property (normals, colours, texture coordinates, edges, materials) is read past
//! and ignored. In an ASCII file every element is one line, so vertices and faces carry their
//! lines; in a binary one they are named by their index.
//!
//! Before the payload is read, the header's counts are checked against the bytes that follow
//! (every binary record has a least size), so a hostile count cannot make the reader loop or
//! allocate beyond the file's size.

use std::io::Cursor;

use glam::DVec3;
use ply_rs_bw::parser::{ParseError, Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Header, Property, PropertyAccess, PropertyType, ScalarType,
};

use super::validate::{RawMesh, VertexNaming, too_few_corners, vertex_out_of_range};
use crate::diagnostic::Diagnostic;

/// One record of any element: what twofold reads of it.
#[derive(Debug, Default)]
struct Record {
    coordinates: [Option<f64>; 3],
    indices: Option<Vec<i64>>,
}

impl PropertyAccess for Record {
    fn new() -> Self {
        Record::default()
    }

    fn set_property(
        &mut self,
        name: &str,
        property: Property,
    ) -> ply_rs_bw::ply::PropertyAccessResult {
        use ply_rs_bw::ply::PropertyAccessResult::{Ignored, Set};
        let axis = match name {
            "x" => Some(0),
            "y" => Some(1),
            "z" => Some(2),
            _ => None,
        };
        if let Some(axis) = axis {
            let value = match property {
                Property::Char(v) => f64::from(v),
                Property::UChar(v) => f64::from(v),
                Property::Short(v) => f64::from(v),
                Property::UShort(v) => f64::from(v),
                Property::Int(v) => f64::from(v),
                Property::UInt(v) => f64::from(v),
                Property::Float(v) => f64::from(v),
                Property::Double(v) => v,
                _ => return Ignored,
            };
            self.coordinates[axis] = Some(value);
            return Set;
        }
        if name != "vertex_indices" && name != "vertex_index" {
            return Ignored;
        }
        let indices: Vec<i64> = match property {
            Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
            // Float indices are not PLY, but some writers use them; whole numbers only.
            Property::ListFloat(v) => v.into_iter().map(|x| whole(f64::from(x))).collect(),
            Property::ListDouble(v) => v.into_iter().map(whole).collect(),
            _ => return Ignored,
        };
        self.indices = Some(indices);
        Set
    }
}

/// A float index as a whole number; anything else is out of range (-1).
fn whole(x: f64) -> i64 {
    if x.fract() == 0.0 && x.abs() < 1e15 { x as i64 } else { -1 }
}

/// Size in bytes of one binary scalar.
fn scalar_bytes(scalar: &ScalarType) -> usize {
    match scalar {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// The fewest bytes one binary record of `element` takes (lists empty).
fn least_record_bytes(element: &ElementDef) -> usize {
    element
        .properties
        .values()
        .map(|p| match &p.data_type {
            PropertyType::Scalar(s) => scalar_bytes(s),
            PropertyType::List(count, _) => scalar_bytes(count),
        })
        .sum()
}

/// Parses PLY bytes.
pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh, Diagnostic> {
    let parser = Parser::<Record>::new();
    let mut reader = Reader::new(Cursor::new(bytes));
    let header = parser.read_header(&mut reader).map_err(|e| header_error(&e))?;
    let body_start = usize::try_from(reader.get_ref().position()).unwrap_or(bytes.len());
    let header_text = String::from_utf8_lossy(bytes.get(..body_start).unwrap_or(&[]));
    check_elements_declared_once(&header_text, &header)?;
    let binary = header.encoding != Encoding::Ascii;
    if binary {
        check_binary_counts(&header, bytes.len().saturating_sub(body_start))?;
    }
    let vertices = vertex_count(&header)?;
    let mut mesh = RawMesh {
        vertex_naming: if binary {
            VertexNaming::FromZero
        } else {
            VertexNaming::FromZeroWithLines
        },
        face_numbering: if binary {
            "faces are numbered from 0 in file order (the PLY `face` element)"
        } else {
            "faces are numbered from 0 in file order"
        },
        ..RawMesh::default()
    };
    // The first payload line (ASCII): one past the header's lines.
    let mut line = header_text.matches('\n').count() + 1;
    for element in header.elements.values() {
        let records = parser
            .read_payload_for_element(&mut reader, element, &header)
            .map_err(|e| payload_error(&e, element, binary))?;
        // In an ASCII file every record is one line; a binary one has no lines to name.
        let line_of = |k: usize| (!binary).then_some(line + k);
        match element.name.as_str() {
            "vertex" => add_vertices(records, line_of, &mut mesh)?,
            "face" => add_faces(records, vertices, line_of, &mut mesh)?,
            _ => {}
        }
        line += element.count;
    }
    Ok(mesh)
}

/// The error for a header the crate cannot read, at its line when the crate knows it.
fn header_error(e: &ParseError) -> Diagnostic {
    let diagnostic =
        Diagnostic::error(format!("cannot read the PLY header: {}", first_line(&e.to_string())));
    match e.line() {
        Some(line) => diagnostic.at_line(line),
        None => diagnostic,
    }
}

/// The error for an element's records the crate cannot read; only an ASCII file's line names
/// a place in the file.
fn payload_error(e: &ParseError, element: &ElementDef, binary: bool) -> Diagnostic {
    let message = first_line(&e.to_string()).to_owned();
    let diagnostic =
        Diagnostic::error(format!("cannot read the PLY `{}` element: {message}", element.name));
    match (binary, e.line()) {
        (false, Some(line)) => diagnostic.at_line(line),
        _ => diagnostic,
    }
}

/// Refuses a header that declares an element twice: the crate keeps only one of them, so the
/// records of the other would be read as the wrong element.
fn check_elements_declared_once(header_text: &str, header: &Header) -> Result<(), Diagnostic> {
    let element_lines =
        header_text.lines().filter(|l| l.split_whitespace().next() == Some("element")).count();
    if element_lines != header.elements.len() {
        return Err(Diagnostic::error("the PLY header names an element twice")
            .with_help("each element (vertex, face, ...) may be declared once"));
    }
    Ok(())
}

/// Refuses a binary file whose header announces more records than the `remaining` bytes after
/// it can hold, before the crate loops or allocates for them.
fn check_binary_counts(header: &Header, mut remaining: usize) -> Result<(), Diagnostic> {
    for element in header.elements.values() {
        if element.count == 0 {
            continue;
        }
        let least = least_record_bytes(element);
        let needed = element.count.checked_mul(least.max(1));
        if least == 0 || needed.is_none_or(|n| n > remaining) {
            return Err(Diagnostic::error(format!(
                "the PLY header announces {} `{}` records, more than the {remaining} bytes after \
                 it can hold: the file is truncated or its header is wrong",
                element.count, element.name
            )));
        }
        remaining -= needed.unwrap_or(0);
    }
    Ok(())
}

/// The number of vertices the header declares, once it is sure they have positions.
fn vertex_count(header: &Header) -> Result<usize, Diagnostic> {
    let Some(vertex) = header.elements.get("vertex") else {
        return Err(Diagnostic::error("the PLY file has no `vertex` element")
            .with_help("a mesh in PLY declares `element vertex N` with properties x, y and z"));
    };
    for axis in ["x", "y", "z"] {
        if !vertex.properties.contains_key(axis) {
            return Err(Diagnostic::error(format!(
                "the PLY `vertex` element has no `{axis}` property"
            )));
        }
    }
    Ok(vertex.count)
}

/// Adds the `vertex` element's records to `mesh`, record `k` at `line_of(k)`.
fn add_vertices(
    records: Vec<Record>,
    line_of: impl Fn(usize) -> Option<usize>,
    mesh: &mut RawMesh,
) -> Result<(), Diagnostic> {
    for (k, record) in records.into_iter().enumerate() {
        let [Some(x), Some(y), Some(z)] = record.coordinates else {
            return Err(Diagnostic::error(format!("vertex {k} has no coordinates")));
        };
        mesh.positions.push(DVec3::new(x, y, z));
        mesh.vertex_lines.push(line_of(k));
    }
    Ok(())
}

/// Adds the `face` element's records to `mesh`, record `k` at `line_of(k)`: each a list of at
/// least three indices below `vertices`.
fn add_faces(
    records: Vec<Record>,
    vertices: usize,
    line_of: impl Fn(usize) -> Option<usize>,
    mesh: &mut RawMesh,
) -> Result<(), Diagnostic> {
    let face_numbering = mesh.face_numbering;
    for (k, record) in records.into_iter().enumerate() {
        let error = |message: String| {
            let diagnostic = Diagnostic::error(message);
            match line_of(k) {
                Some(line) => diagnostic.at_line(line),
                None => diagnostic.with_help(face_numbering),
            }
        };
        let Some(indices) = record.indices else {
            return Err(error(format!(
                "face {k} has no `vertex_indices` list (the PLY `face` element needs one)"
            )));
        };
        if indices.len() < 3 {
            return Err(error(too_few_corners(k, indices.len())));
        }
        let mut face = Vec::with_capacity(indices.len());
        for index in indices {
            match usize::try_from(index).ok().filter(|&i| i < vertices) {
                Some(i) => face.push(i),
                None => return Err(error(vertex_out_of_range(k, index, vertices))),
            }
        }
        mesh.faces.push(face);
        mesh.face_lines.push(line_of(k));
    }
    Ok(())
}

/// The first line of a crate's error message (they go on with the offending text), without
/// the crate's `Line N: ` (ASCII errors get their line as a location; in a binary file the
/// crate counts records as lines, which names no place in the file).
fn first_line(message: &str) -> &str {
    let line = message.lines().next().unwrap_or(message);
    match line.strip_prefix("Line ").and_then(|rest| rest.split_once(": ")) {
        Some((number, rest)) if number.bytes().all(|b| b.is_ascii_digit()) => rest,
        _ => line,
    }
}

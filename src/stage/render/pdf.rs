//! The PDF writer of the render stage: a [`Page`] as a one-page PDF through `printpdf`, made
//! byte-deterministic afterwards (fixed document ID, no XMP metadata, constant dates).
//!
//! printpdf draws its document IDs from a process-global counter, so the same page would
//! otherwise come out different on every call; the ID written here is a hash of the page
//! content instead.

use super::{GroupKind, Node, Page, Pen};
use crate::geom::DVec2;
use printpdf::{
    Color, Layer, LayerIntent, LayerInternalId, LayerSubtype, Line, LineCapStyle, LineDashPattern,
    LineJoinStyle, LinePoint, Mm, Op, PdfDocument, PdfPage, PdfSaveOptions, Point, Pt, Rgb,
};

/// Points per millimetre.
const PT_PER_MM: f64 = 72.0 / 25.4;
/// Thinnest line drawn (mm): hairlines of a laser profile still show in a viewer.
const MIN_LINE_WIDTH: f64 = 0.01;

/// The PDF bytes of a page.
pub(super) fn write(page: &Page) -> Vec<u8> {
    let mut document = PdfDocument::new(&page.title);
    let mut ops = Vec::new();
    let mut pen = None;
    for node in &page.nodes {
        write_node(&mut ops, &mut document, &mut pen, node, page.height);
    }
    document.pages = vec![PdfPage::new(Mm(page.width as f32), Mm(page.height as f32), ops)];
    let options = PdfSaveOptions {
        optimize: false,
        subset_fonts: false,
        secure: true,
        image_optimization: None,
    };
    let mut warnings = Vec::new();
    let mut pdf = document.to_lopdf_document(&options, &mut warnings);

    // Determinism: replace printpdf's counter-based trailer ID by a hash of the content, drop
    // XMP metadata (it carries instance ids too). Info dates are printpdf's constant epoch.
    let mut hash = Fnv::new();
    hash.add(format!("{} {}", page.width, page.height).as_bytes());
    for object in pdf.objects.values() {
        if let lopdf::Object::Stream(stream) = object {
            hash.add(&stream.content);
        }
    }
    let id = format!("{:016x}", hash.0).into_bytes();
    pdf.trailer.set(
        "ID",
        lopdf::Object::Array(vec![
            lopdf::Object::String(id.clone(), lopdf::StringFormat::Literal),
            lopdf::Object::String(id, lopdf::StringFormat::Literal),
        ]),
    );
    if let Ok(catalog) = pdf.catalog_mut() {
        catalog.remove(b"Metadata");
    }
    compress(&mut pdf);
    let mut bytes = Vec::new();
    let saved = pdf.save_to(&mut bytes);
    // Writing into memory has no IO to fail.
    debug_assert!(saved.is_ok(), "{saved:?}");
    bytes
}

/// The operations of one node; layer groups become optional content groups.
fn write_node(
    ops: &mut Vec<Op>,
    document: &mut PdfDocument,
    pen: &mut Option<Pen>,
    node: &Node,
    height: f64,
) {
    match node {
        Node::Group(group) => {
            let layer = match &group.kind {
                GroupKind::Layer(name) => {
                    // A fixed id (not printpdf's counter) keeps the output reproducible.
                    let id = LayerInternalId(name.to_owned());
                    document.resources.layers.map.entry(id.clone()).or_insert_with(|| Layer {
                        name: name.to_owned(),
                        creator: "twofold".to_owned(),
                        intent: LayerIntent::Design,
                        usage: LayerSubtype::Artwork,
                    });
                    ops.push(Op::BeginLayer { layer_id: id });
                    true
                }
                GroupKind::Class(_) => false,
            };
            for child in &group.nodes {
                write_node(ops, document, pen, child, height);
            }
            if layer {
                ops.push(Op::EndLayer);
            }
        }
        Node::Path(path) => {
            if pen.as_ref() != Some(&path.pen) {
                set_pen(ops, &path.pen);
                *pen = Some(path.pen.clone());
            }
            for line in &path.lines {
                let points = line
                    .points
                    .iter()
                    .map(|&p| LinePoint { p: point(p, height), bezier: false })
                    .collect();
                ops.push(Op::DrawLine { line: Line { points, is_closed: line.closed } });
            }
        }
    }
}

/// The state operations of a pen.
fn set_pen(ops: &mut Vec<Op>, pen: &Pen) {
    let [r, g, b] = pen.color;
    let channel = |c: u8| f32::from(c) / 255.0;
    ops.push(Op::SetOutlineColor {
        col: Color::Rgb(Rgb { r: channel(r), g: channel(g), b: channel(b), icc_profile: None }),
    });
    ops.push(Op::SetOutlineThickness { pt: points(pen.width.max(MIN_LINE_WIDTH)) });
    let dash = if pen.dash.is_empty() {
        LineDashPattern::solid()
    } else {
        let pattern: Vec<f32> = pen.dash.iter().map(|&d| points(d).0).collect();
        LineDashPattern::new(0.0, &pattern)
    };
    ops.push(Op::SetLineDashPattern { dash });
    let (cap, join) = if pen.round {
        (LineCapStyle::Round, LineJoinStyle::Round)
    } else {
        (LineCapStyle::Butt, LineJoinStyle::Miter)
    };
    ops.push(Op::SetLineCapStyle { cap });
    ops.push(Op::SetLineJoinStyle { join });
}

/// Millimetres to points.
fn points(mm: f64) -> Pt {
    Pt((mm * PT_PER_MM) as f32)
}

/// A page point (mm, y down) in PDF space (pt, y up from the bottom edge).
fn point(p: DVec2, height: f64) -> Point {
    Point { x: points(p.x), y: points(height - p.y) }
}

/// FNV-1a, 64 bit: a tiny stable hash for the document ID (not for security).
struct Fnv(u64);

impl Fnv {
    /// The offset basis.
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    /// Mixes in bytes.
    fn add(&mut self, bytes: &[u8]) {
        for &byte in bytes {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// Deflates every stream not yet filtered. lopdf's own `compress` uses the slowest level; line
/// drawings compress almost as well at the fast one, several times sooner (this was a third of
/// a whole build's time).
fn compress(pdf: &mut lopdf::Document) {
    use std::io::Write;
    for object in pdf.objects.values_mut() {
        if let lopdf::Object::Stream(stream) = object
            && stream.dict.get(b"Filter").is_err()
        {
            let mut encoder =
                flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
            // Writing into memory has no IO to fail; on the impossible error, leave it plain.
            if encoder.write_all(&stream.content).is_err() {
                continue;
            }
            if let Ok(compressed) = encoder.finish()
                && compressed.len() + 19 < stream.content.len()
            {
                stream.dict.set("Filter", "FlateDecode");
                stream.set_content(compressed);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_the_reference_values() {
        let mut empty = Fnv::new();
        empty.add(b"");
        assert_eq!(empty.0, 0xcbf2_9ce4_8422_2325);
        let mut a = Fnv::new();
        a.add(b"a");
        assert_eq!(a.0, 0xaf63_dc4c_8601_ec8c);
    }
}

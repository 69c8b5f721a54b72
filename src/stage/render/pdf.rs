//! The PDF writer of the render stage: a [`Page`] as a one-page PDF 1.5, written here directly.
//!
//! A page is stroked polylines in a few pens, grouped in operation layers, so the file is small:
//! a catalog, a page tree of one page, one optional content group per layer (PDF layers, named as
//! the SVG's), an info dictionary, and one content stream of path operators. The stream is
//! written straight into the deflate encoder as the page is walked: no operator tree, no
//! object graph, so a drawing of a million lines costs its compressed bytes and little more.
//!
//! Deterministic: numbers in fixed decimals (integer arithmetic), no time stamps, objects in
//! a fixed order, and a document ID that is a hash of the content.

use std::fmt::Write as _;
use std::io::Write as _;

use super::{GroupKind, Node, Page, Pen};

/// Points per millimetre.
const PT_PER_MM: f64 = 72.0 / 25.4;
/// Thinnest line drawn (mm): hairlines of a laser profile still show in a viewer.
const MIN_LINE_WIDTH: f64 = 0.01;
/// Decimals of a coordinate or width, in points (0.001 pt is 0.35 µm).
const DECIMALS: u32 = 3;
/// Decimals of a colour channel (steps of 1/255 need four).
const COLOR_DECIMALS: u32 = 4;

/// The PDF bytes of a page.
pub(super) fn write(page: &Page) -> Vec<u8> {
    let mut content = Content::new(page.height);
    for node in &page.nodes {
        content.node(node);
    }
    let (stream, layers) = content.finish();

    // Objects: 1 catalog, 2 page tree, 3 page, 4 content, 5 info, 6… one per layer.
    let layer_ref = |k: usize| format!("{} 0 R", 6 + k);
    let all_layers = (0..layers.len()).map(layer_ref).collect::<Vec<_>>().join(" ");
    let mut objects: Vec<Vec<u8>> = Vec::with_capacity(5 + layers.len());
    let mut catalog = String::from("<< /Type /Catalog /Pages 2 0 R");
    if !layers.is_empty() {
        let _ = write!(
            catalog,
            " /OCProperties << /OCGs [{all_layers}] /D << /Order [{all_layers}] /ON \
             [{all_layers}] /BaseState /ON >> >>"
        );
    }
    catalog.push_str(" >>");
    objects.push(catalog.into_bytes());
    objects.push(b"<< /Type /Pages /Kids [3 0 R] /Count 1 >>".to_vec());
    let mut resources = String::from("<< ");
    if !layers.is_empty() {
        resources.push_str("/Properties << ");
        for k in 0..layers.len() {
            let _ = write!(resources, "/L{k} {} ", layer_ref(k));
        }
        resources.push_str(">> ");
    }
    resources.push_str(">>");
    let mut media = String::new();
    number(&mut media, page.width * PT_PER_MM, DECIMALS);
    media.push(' ');
    number(&mut media, page.height * PT_PER_MM, DECIMALS);
    objects.push(
        format!(
            "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {media}] /Resources {resources} \
             /Contents 4 0 R >>"
        )
        .into_bytes(),
    );
    let mut content_object =
        format!("<< /Length {} /Filter /FlateDecode >>\nstream\n", stream.len()).into_bytes();
    content_object.extend_from_slice(&stream);
    content_object.extend_from_slice(b"\nendstream");
    objects.push(content_object);
    objects.push(
        format!("<< /Title {} /Producer (twofold) >>", text_string(&page.title)).into_bytes(),
    );
    for name in &layers {
        objects.push(
            format!(
                "<< /Type /OCG /Name {} /Intent /Design /Usage << /CreatorInfo << /Creator \
                 (twofold) /Subtype /Artwork >> >> >>",
                text_string(name)
            )
            .into_bytes(),
        );
    }

    // The ID: a hash of what the page shows.
    let mut hash = Fnv::new();
    hash.add(format!("{} {} ", page.width, page.height).as_bytes());
    hash.add(&stream);
    for name in &layers {
        hash.add(name.as_bytes());
        hash.add(&[0]);
    }
    let id = format!("<{:016x}>", hash.0);

    let mut bytes = Vec::with_capacity(stream.len() + 2048);
    // The second line's bytes above 127 mark the file as binary to transfer programs.
    bytes.extend_from_slice(b"%PDF-1.5\n%\xe2\xe3\xcf\xd3\n");
    let mut offsets = Vec::with_capacity(objects.len());
    for (k, object) in objects.iter().enumerate() {
        offsets.push(bytes.len());
        bytes.extend_from_slice(format!("{} 0 obj\n", k + 1).as_bytes());
        bytes.extend_from_slice(object);
        bytes.extend_from_slice(b"\nendobj\n");
    }
    let xref = bytes.len();
    let mut table = format!("xref\n0 {}\n0000000000 65535 f \n", objects.len() + 1);
    for offset in offsets {
        let _ = writeln!(table, "{offset:010} 00000 n ");
    }
    let _ = write!(
        table,
        "trailer\n<< /Size {} /Root 1 0 R /Info 5 0 R /ID [{id} {id}] >>\nstartxref\n{xref}\n%%EOF\n",
        objects.len() + 1
    );
    bytes.extend_from_slice(table.as_bytes());
    bytes
}

/// The page's content stream as it is written: deflated on the fly, with the pen last set and
/// the layers met so far.
struct Content {
    stream: flate2::write::ZlibEncoder<Vec<u8>>,
    /// Operators waiting to go into the stream (written in chunks: the encoder is faster on
    /// long writes).
    text: String,
    pen: Option<Pen>,
    /// Layer names in the order first met; layer `k` is `/L{k}` in the page's resources.
    layers: Vec<String>,
    /// Page height, mm (PDF's y points up from the bottom edge).
    height: f64,
}

impl Content {
    fn new(height: f64) -> Content {
        Content {
            // Line drawings compress almost as well at the fast level, several times sooner.
            stream: flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast()),
            text: String::with_capacity(1 << 16),
            pen: None,
            layers: Vec::new(),
            height,
        }
    }

    /// One node's operators; layer groups become marked optional content.
    fn node(&mut self, node: &Node) {
        match node {
            Node::Group(group) => {
                let layer = match &group.kind {
                    GroupKind::Layer(name) => {
                        let k = match self.layers.iter().position(|l| l == name) {
                            Some(k) => k,
                            None => {
                                self.layers.push(name.clone());
                                self.layers.len() - 1
                            }
                        };
                        let _ = writeln!(self.text, "/OC /L{k} BDC");
                        true
                    }
                    GroupKind::Class(_) => false,
                };
                for child in &group.nodes {
                    self.node(child);
                }
                if layer {
                    self.text.push_str("EMC\n");
                }
            }
            Node::Path(path) => {
                if self.pen.as_ref() != Some(&path.pen) {
                    self.set_pen(&path.pen);
                    self.pen = Some(path.pen.clone());
                }
                for line in &path.lines {
                    for (k, &p) in line.points.iter().enumerate() {
                        number(&mut self.text, p.x * PT_PER_MM, DECIMALS);
                        self.text.push(' ');
                        number(&mut self.text, (self.height - p.y) * PT_PER_MM, DECIMALS);
                        self.text.push_str(if k == 0 { " m\n" } else { " l\n" });
                    }
                    self.text.push_str(if line.closed { "h S\n" } else { "S\n" });
                    if self.text.len() >= 1 << 16 {
                        self.flush();
                    }
                }
            }
        }
    }

    /// The state operators of a pen: colour, width, dashes, caps and joins.
    fn set_pen(&mut self, pen: &Pen) {
        let text = &mut self.text;
        for c in pen.color {
            number(text, f64::from(c) / 255.0, COLOR_DECIMALS);
            text.push(' ');
        }
        text.push_str("RG\n");
        number(text, pen.width.max(MIN_LINE_WIDTH) * PT_PER_MM, DECIMALS);
        text.push_str(" w\n[");
        for (k, &d) in pen.dash.iter().enumerate() {
            if k > 0 {
                text.push(' ');
            }
            number(text, d * PT_PER_MM, DECIMALS);
        }
        text.push_str("] 0 d\n");
        // Round caps and joins (1), or butt caps (0) and miter joins (0).
        text.push_str(if pen.round { "1 J 1 j\n" } else { "0 J 0 j\n" });
    }

    /// Moves the waiting operators into the encoder. Writing into memory has no IO to fail.
    fn flush(&mut self) {
        let _ = self.stream.write_all(self.text.as_bytes());
        self.text.clear();
    }

    /// The deflated stream, the waiting operators included.
    fn finish(mut self) -> (Vec<u8>, Vec<String>) {
        self.flush();
        (self.stream.finish().unwrap_or_default(), self.layers)
    }
}

/// Appends `value` with at most `decimals` decimals, trailing zeros dropped, in integer
/// arithmetic (the same text on every machine); never `-0`, never an exponent.
fn number(out: &mut String, value: f64, decimals: u32) {
    let scale = 10i64.pow(decimals);
    // Beyond what a page needs (or NaN, which casts to 0): clamped, the file stays valid.
    let scaled = (value * scale as f64).round().clamp(-1e15, 1e15) as i64;
    super::svg::push_scaled(out, scaled, decimals);
}

/// A PDF text string: a literal for printable ASCII (with `\`, `(` and `)` escaped), otherwise
/// UTF-16BE with its byte order mark, in hex.
fn text_string(text: &str) -> String {
    if text.bytes().all(|b| (0x20..0x7f).contains(&b)) {
        let mut out = String::with_capacity(text.len() + 2);
        out.push('(');
        for c in text.chars() {
            if matches!(c, '\\' | '(' | ')') {
                out.push('\\');
            }
            out.push(c);
        }
        out.push(')');
        out
    } else {
        let mut out = String::from("<FEFF");
        for unit in text.encode_utf16() {
            let _ = write!(out, "{unit:04X}");
        }
        out.push('>');
        out
    }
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

    #[test]
    fn numbers_are_fixed_decimals_without_trailing_zeros_or_minus_zero() {
        let text = |v: f64, d: u32| {
            let mut s = String::new();
            number(&mut s, v, d);
            s
        };
        assert_eq!(text(0.0, 3), "0");
        assert_eq!(text(-0.0, 3), "0");
        assert_eq!(text(-0.0004, 3), "0");
        assert_eq!(text(12.5, 3), "12.5");
        assert_eq!(text(-12.5, 3), "-12.5");
        assert_eq!(text(0.05, 3), "0.05");
        assert_eq!(text(1.0 / 3.0, 3), "0.333");
        assert_eq!(text(2.9996, 3), "3");
        assert_eq!(text(1190.551, 3), "1190.551");
        assert_eq!(text(1.0 / 255.0, 4), "0.0039");
        assert_eq!(text(f64::NAN, 3), "0");
        assert_eq!(text(1e300, 3), "1000000000000");
    }

    /// A page of two layers (one met twice), dashed and solid pens, open and closed lines.
    fn page() -> Page {
        use super::super::{Group, Path, Polyline};
        use crate::geom::DVec2;
        let pen = |color, dash: Vec<f64>| Pen { color, width: 0.1, dash, round: false };
        let path = |pen, closed| {
            let points =
                vec![DVec2::new(10.0, 10.0), DVec2::new(50.0, 10.0), DVec2::new(30.0, 40.0)];
            Node::Path(Path { pen, lines: vec![Polyline { points, closed }] })
        };
        let layer =
            |name: &str, nodes| Node::Group(Group { kind: GroupKind::Layer(name.into()), nodes });
        Page {
            width: 100.0,
            height: 60.0,
            title: "S1 (A) – white".into(),
            description: String::new(),
            nodes: vec![
                layer("cut", vec![path(pen([255, 0, 0], vec![]), true)]),
                layer("score", vec![path(pen([0, 0, 255], vec![2.0, 1.0]), false)]),
                layer("cut", vec![path(pen([255, 0, 0], vec![]), false)]),
            ],
        }
    }

    #[test]
    fn the_cross_reference_table_points_at_every_object() {
        let bytes = write(&page());
        // The table and trailer are text; what they point into is bytes.
        let tail = bytes.windows(10).rposition(|w| w == b"startxref\n").unwrap();
        let tail = std::str::from_utf8(&bytes[tail + 10..]).unwrap();
        let start: usize = tail.lines().next().unwrap().parse().unwrap();
        let table = std::str::from_utf8(&bytes[start..]).unwrap();
        assert!(table.starts_with("xref\n0 8\n0000000000 65535 f \n"), "{table}");
        let entries: Vec<&str> = table.lines().skip(3).take(7).collect();
        for (k, entry) in entries.iter().enumerate() {
            // Twenty bytes each, the line end included.
            assert_eq!(entry.len(), 19, "{entry:?}");
            let offset: usize = entry[..10].parse().unwrap();
            let object = format!("{} 0 obj\n", k + 1);
            assert!(bytes[offset..].starts_with(object.as_bytes()), "object {}", k + 1);
        }
    }

    #[test]
    fn layers_pens_and_lines_are_in_the_content() {
        let bytes = write(&page());
        let document = lopdf::Document::load_mem(&bytes).unwrap();
        let pages = document.get_pages();
        assert_eq!(pages.len(), 1);
        let catalog = document.catalog().unwrap();
        let properties = catalog.get(b"OCProperties").unwrap().as_dict().unwrap();
        let names: Vec<Vec<u8>> = properties
            .get(b"OCGs")
            .unwrap()
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let group = document.get_dictionary(r.as_reference().unwrap()).unwrap();
                group.get(b"Name").unwrap().as_str().unwrap().to_vec()
            })
            .collect();
        assert_eq!(names, [b"cut".to_vec(), b"score".to_vec()]);
        let content = document.get_page_content(pages[&1]);
        let content = String::from_utf8(content).unwrap();
        let expected = "/OC /L0 BDC\n1 0 0 RG\n0.283 w\n[] 0 d\n0 J 0 j\n28.346 141.732 m\n\
                        141.732 141.732 l\n85.039 56.693 l\nh S\nEMC\n/OC /L1 BDC\n0 0 1 RG\n\
                        0.283 w\n[5.669 2.835] 0 d\n0 J 0 j\n28.346 141.732 m\n141.732 141.732 \
                        l\n85.039 56.693 l\nS\nEMC\n/OC /L0 BDC\n1 0 0 RG\n0.283 w\n[] 0 d\n0 J 0 \
                        j\n28.346 141.732 m\n141.732 141.732 l\n85.039 56.693 l\nS\nEMC\n";
        // lopdf ends each stream it reads with a line break.
        assert_eq!(content.trim_end(), expected.trim_end());
        let info = document.trailer.get(b"Info").unwrap().as_reference().unwrap();
        let title = document.get_dictionary(info).unwrap().get(b"Title").unwrap();
        let title: Vec<u16> = title.as_str().unwrap()[2..]
            .chunks(2)
            .map(|c| u16::from_be_bytes([c[0], c[1]]))
            .collect();
        assert_eq!(String::from_utf16(&title).unwrap(), "S1 (A) – white");
    }

    #[test]
    fn the_same_page_gives_the_same_bytes_and_another_other_bytes() {
        let first = write(&page());
        assert_eq!(write(&page()), first);
        let mut other = page();
        other.nodes.pop();
        assert_ne!(write(&other), first);
    }

    #[test]
    fn text_strings_escape_or_go_to_utf16() {
        assert_eq!(text_string("S1 (A)"), "(S1 \\(A\\))");
        assert_eq!(text_string("a\\b"), "(a\\\\b)");
        assert_eq!(text_string("café"), "<FEFF00630061006600E9>");
    }
}

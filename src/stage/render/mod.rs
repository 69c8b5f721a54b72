//! The `render` stage: sheets and the assembly plan to SVG and PDF bytes (and sheets to DXF
//! text when `[output] formats` asks for it), and the models' two layers to a binary glTF
//! preview (`preview.rs`) when it asks for `"glb"`.
//!
//! Each output is first built as one `Page` of stroked polylines (millimetres, origin top-left,
//! y down) in named groups: a sheet here (`sheet_page`), the assembly sheet in the private
//! `assembly` module. The writers in `svg`, `pdf` and `dxf` only serialise a page, so the SVG,
//! the PDF and the DXF of a sheet always carry the same lines. All text, tags included, is
//! stroked with the vector font in `text`: a cutter engraves it as lines and no font is embedded
//! anywhere.
//!
//! Everything is pure and deterministic: no clock, no randomness, pieces and segments in input
//! order, fixed number formatting.

mod assembly;
mod bridges;
pub mod cutting;
mod dxf;
mod lettering;
mod pdf;
mod preview;
mod svg;
mod text;

pub use bridges::Bridges;
pub use preview::{PreviewModel, preview};

use crate::geom::DVec2;
use crate::manifest::{CutterProfile, Material, Output, OutputFormat, Tags};
use crate::stage::assembly::AssemblyPlan;
use crate::stage::nest::{Piece, Sheet};
use crate::stage::unfold::TagAnchor;
use std::collections::BTreeMap;

pub use lettering::{EDGE_CLEARANCE, Lettering, TEXT_CLEARANCE, Text, lettering};

/// Bump when the drawings change for the same inputs (cache keys).
pub const VERSION: u32 = 6;

/// One drawing in every format asked for, from the same page.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Drawing {
    /// SVG text.
    pub svg: String,
    /// PDF bytes (stored as one byte string, so the cache reads them back in one copy).
    #[serde(with = "serde_bytes")]
    pub pdf: Vec<u8>,
    /// DXF text, when `[output] formats` has `"dxf"` (sheets only).
    pub dxf: Option<String>,
    /// The cutting estimate of a sheet, measured from its lines (zero for the assembly sheet).
    pub estimate: cutting::Estimate,
}

impl Drawing {
    fn of(page: &Page) -> Drawing {
        Drawing {
            svg: svg::write(page),
            pdf: pdf::write(page),
            dxf: None,
            estimate: cutting::Estimate::default(),
        }
    }
}

/// Everything a sheet's drawing reads besides the sheet: the argument of [`sheet`] and, with
/// the sheet, the key its drawing is cached under.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct SheetOptions<'a> {
    /// The cutter profile: operations, pens, fold method.
    pub cutter: &'a CutterProfile,
    /// `[tags]`: whether tags are engraved or drawn.
    pub tags: &'a Tags,
    /// `[bridges]` of the outlines.
    pub bridges: &'a Bridges,
    /// The sheet's layer's card (named in the title).
    pub material: &'a Material,
    /// `[output]`: whether a DXF is made.
    pub output: &'a Output,
}

/// A sheet as SVG and PDF, and as DXF when `options.output` asks for it (the page is laid out
/// once for all of them), with its outlines' bridges, the name of its layer's card and its
/// cutting estimate; `letters` is each piece's [`lettering`], in order.
pub fn sheet(sheet: &Sheet, letters: &[Lettering], options: &SheetOptions<'_>) -> Drawing {
    let SheetOptions { cutter, tags, bridges, material, output } = *options;
    let (page, estimate) =
        sheet_page_and_estimate(sheet, letters, cutter, tags, bridges, Some(material));
    let dxf = output.has(OutputFormat::Dxf).then(|| dxf::write(&page));
    Drawing { dxf, estimate, ..Drawing::of(&page) }
}

/// What the assembly sheet says about the cut sheets: each one's estimate and printable
/// density, the utilisation of all of them, and each layer's material figures.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct SheetsSummary {
    /// Per sheet, in order.
    pub sheets: Vec<SheetLine>,
    /// Placed face area over sheet area.
    pub utilisation: f64,
    /// Per layer: sheets against the area bounds, printable density, median fill.
    pub layers: [crate::stage::material::LayerUse; 2],
}

/// One sheet's line of the assembly sheet's cutting table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SheetLine {
    /// `S3`.
    pub id: String,
    /// Its layer.
    pub layer: crate::stage::Layer,
    /// Its cutting estimate.
    pub estimate: cutting::Estimate,
    /// Its face area over its printable area.
    pub printable_density: f64,
}

/// The assembly sheet as SVG and PDF, with the table of the sheets' estimates, naming each
/// layer's card.
pub fn assembly(plan: &AssemblyPlan, sheets: &SheetsSummary, materials: &[Material; 2]) -> Drawing {
    Drawing::of(&assembly::page(plan, sheets, Some(materials)))
}

/// The SVG of one sheet: one Inkscape layer per operation, labelled with the profile's layer
/// names, 1 user unit = 1 mm.
pub fn sheet_svg(sheet: &Sheet, cutter: &CutterProfile, tags: &Tags) -> String {
    svg::write(&sheet_page(sheet, cutter, tags))
}

/// The PDF of one sheet: one page of the sheet's size, the same lines as [`sheet_svg`], one
/// optional content group (PDF layer) per operation.
pub fn sheet_pdf(sheet: &Sheet, cutter: &CutterProfile, tags: &Tags) -> Vec<u8> {
    pdf::write(&sheet_page(sheet, cutter, tags))
}

/// The DXF of one sheet: R12 in millimetres, the same lines as [`sheet_svg`] with y pointing
/// up, one layer per operation group of the page (by its name, as the SVG's layers), in the
/// nearest AutoCAD colour of its pen.
pub fn sheet_dxf(sheet: &Sheet, cutter: &CutterProfile, tags: &Tags) -> String {
    dxf::write(&sheet_page(sheet, cutter, tags))
}

/// The SVG of the assembly sheet: per model the numbered steps and drawings of both layers.
pub fn assembly_svg(plan: &AssemblyPlan) -> String {
    svg::write(&assembly::page(plan, &SheetsSummary::default(), None))
}

/// The PDF of the assembly sheet, the same drawing as [`assembly_svg`].
pub fn assembly_pdf(plan: &AssemblyPlan) -> Vec<u8> {
    pdf::write(&assembly::page(plan, &SheetsSummary::default(), None))
}

/// Fold lines stop this far short of each end (mm), so a knife does not cut through corners.
const FOLD_INSET: f64 = 0.3;
/// … but never more than this fraction of the fold's length.
const FOLD_INSET_FRACTION: f64 = 0.1;
/// Tags smaller than this (mm letter height) are left off: they could not be read or engraved.
const MIN_TAG_HEIGHT: f64 = 0.8;

/// One page to draw: the common input of the SVG and PDF writers.
#[derive(Clone, Debug, PartialEq)]
struct Page {
    /// Width, mm.
    width: f64,
    /// Height, mm.
    height: f64,
    /// Document title (`<title>`, PDF title).
    title: String,
    /// One-line description (`<desc>`).
    description: String,
    /// Content, drawn in order.
    nodes: Vec<Node>,
}

/// A group or a path.
#[derive(Clone, Debug, PartialEq)]
enum Node {
    /// Nested content.
    Group(Group),
    /// Stroked lines.
    Path(Path),
}

/// A group of nodes.
#[derive(Clone, Debug, PartialEq)]
struct Group {
    /// What it is.
    kind: GroupKind,
    /// Content, drawn in order.
    nodes: Vec<Node>,
}

/// How a group shows in the output.
#[derive(Clone, Debug, PartialEq)]
enum GroupKind {
    /// An operation layer (named by the cutter profile): an Inkscape layer in SVG, an optional
    /// content group in PDF.
    Layer(String),
    /// A plain group with a class (SVG only; flattened in PDF).
    Class(&'static str),
}

/// Polylines stroked with one pen.
#[derive(Clone, Debug, PartialEq)]
struct Path {
    /// The pen.
    pen: Pen,
    /// The lines.
    lines: Vec<Polyline>,
}

/// A stroke style.
#[derive(Clone, Debug, PartialEq)]
struct Pen {
    /// Colour, RGB.
    color: [u8; 3],
    /// Line width, mm.
    width: f64,
    /// Dash pattern (on, off, … mm); solid when empty.
    dash: Vec<f64>,
    /// Round caps and joins (text); butt caps and miter joins otherwise.
    round: bool,
}

/// Points joined by straight lines.
#[derive(Clone, Debug, PartialEq)]
struct Polyline {
    /// At least two points.
    points: Vec<DVec2>,
    /// Whether the last point joins back to the first.
    closed: bool,
}

impl Polyline {
    /// An open polyline.
    fn open(points: Vec<DVec2>) -> Polyline {
        Polyline { points, closed: false }
    }
}

/// `#rrggbb` to RGB. The manifest resolves colours to this form; anything else draws black
/// rather than failing a finished build.
fn parse_color(text: &str) -> [u8; 3] {
    let hex = text.strip_prefix('#').unwrap_or(text);
    let channel = |i: usize| hex.get(i..i + 2).and_then(|h| u8::from_str_radix(h, 16).ok());
    match (hex.len(), channel(0), channel(2), channel(4)) {
        (6, Some(r), Some(g), Some(b)) => [r, g, b],
        _ => [0, 0, 0],
    }
}

/// The drawing of one sheet, without bridges or a card name.
fn sheet_page(sheet: &Sheet, cutter: &CutterProfile, tags: &Tags) -> Page {
    let letters: Vec<Lettering> = sheet.pieces.iter().map(|p| lettering(p, tags)).collect();
    sheet_page_and_estimate(sheet, &letters, cutter, tags, &Bridges::NONE, None).0
}

/// The drawing of one sheet and its cutting estimate, measured from the page's own lines.
fn sheet_page_and_estimate(
    sheet: &Sheet,
    letters: &[Lettering],
    cutter: &CutterProfile,
    tags: &Tags,
    bridges: &Bridges,
    material: Option<&Material>,
) -> (Page, cutting::Estimate) {
    let (nodes, estimate) = cutting::layers(sheet, letters, cutter, tags, bridges);
    let labels: Vec<&str> = sheet.pieces.iter().map(|p: &Piece| p.label.as_str()).collect();
    let page = Page {
        width: sheet.width,
        height: sheet.height,
        title: match material {
            Some(card) => {
                format!("{} - layer {} - {}", sheet.id(), sheet.layer.letter(), card.name)
            }
            None => format!("{} - layer {}", sheet.id(), sheet.layer.letter()),
        },
        description: format!(
            "twofold sheet {}, layer {}{}, cutter profile {}: {} piece(s) {}",
            sheet.id(),
            sheet.layer.letter(),
            material.map(|m| format!(" on {} ({})", m.name, m.color)).unwrap_or_default(),
            cutter.name,
            sheet.pieces.len(),
            labels.join(", ")
        ),
        nodes,
    };
    (page, estimate)
}

/// A point as an exact map key (`-0.0` and `0.0` are the same point).
fn point_key(p: DVec2) -> (u64, u64) {
    ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits())
}

/// Cut segments joined into polylines wherever endpoints coincide exactly: a piece's outline
/// becomes one closed loop. Deterministic: chains start at the first unused segment and always
/// continue with the lowest-numbered unused segment at the current end. Zero-length segments
/// are dropped.
fn cut_loops(segments: &[[DVec2; 2]]) -> Vec<Polyline> {
    let segments: Vec<[DVec2; 2]> =
        segments.iter().copied().filter(|[a, b]| point_key(*a) != point_key(*b)).collect();
    let mut at: BTreeMap<(u64, u64), Vec<usize>> = BTreeMap::new();
    for (index, [a, b]) in segments.iter().enumerate() {
        at.entry(point_key(*a)).or_default().push(index);
        at.entry(point_key(*b)).or_default().push(index);
    }
    let mut used = vec![false; segments.len()];
    // The far end of the lowest unused segment touching `end`, marking it used.
    let step = |end: DVec2, used: &mut Vec<bool>| -> Option<DVec2> {
        let key = point_key(end);
        let next = at.get(&key)?.iter().copied().find(|&i| !used[i])?;
        used[next] = true;
        let [a, b] = segments[next];
        Some(if point_key(a) == key { b } else { a })
    };

    let mut lines = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let [first, second] = segments[start];
        let mut forward = vec![first, second];
        let mut closed = false;
        while let Some(next) = step(forward[forward.len() - 1], &mut used) {
            if point_key(next) == point_key(first) {
                closed = true;
                break;
            }
            forward.push(next);
        }
        if !closed {
            // An open chain: grow it backwards from its first point too.
            let mut backward = Vec::new();
            let mut end = first;
            while let Some(next) = step(end, &mut used) {
                backward.push(next);
                end = next;
            }
            backward.reverse();
            backward.extend(forward);
            forward = backward;
        }
        lines.push(Polyline { points: forward, closed });
    }
    lines
}

/// A fold segment shortened at both ends by `min(FOLD_INSET, FOLD_INSET_FRACTION × length)`;
/// `None` for a zero-length segment.
fn shrink_fold([a, b]: [DVec2; 2]) -> Option<[DVec2; 2]> {
    let length = a.distance(b);
    if length.is_nan() || length <= 0.0 {
        return None;
    }
    let inset = FOLD_INSET.min(FOLD_INSET_FRACTION * length);
    let along = (b - a) / length;
    Some([a + along * inset, b - along * inset])
}

/// The letter height of a tag: at most `size` and the anchor's height, shrunk further until the
/// text fits the anchor's width; `None` when that is below [`MIN_TAG_HEIGHT`].
fn tag_height(label: &str, anchor: &TagAnchor, size: f64) -> Option<f64> {
    let mut height = size.min(anchor.max_height);
    let width = text::width(label, height);
    if width > anchor.max_width {
        height *= anchor.max_width / width;
    }
    (height >= MIN_TAG_HEIGHT).then_some(height)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifest::TagStyle;
    use crate::mesh::FaceId;
    use crate::stage::Layer;
    use crate::stage::folds::FoldKind;
    use crate::stage::unfold::{Fold, NetFace};

    /// A sheet's page and estimate, its pieces lettered as a build letters them.
    fn drawn(
        sheet: &Sheet,
        cutter: &CutterProfile,
        tags: &Tags,
        bridges: &Bridges,
        material: Option<&Material>,
    ) -> (Page, cutting::Estimate) {
        let letters: Vec<Lettering> = sheet.pieces.iter().map(|p| lettering(p, tags)).collect();
        sheet_page_and_estimate(sheet, &letters, cutter, tags, bridges, material)
    }

    const INKSCAPE: &str = "http://www.inkscape.org/namespaces/inkscape";

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn profile(name: &str) -> CutterProfile {
        crate::manifest::resolve::cutter_profile(name).expect("built-in")
    }

    fn laser() -> CutterProfile {
        profile("laser")
    }

    fn drag_knife() -> CutterProfile {
        profile("drag-knife")
    }

    fn fold(a: DVec2, b: DVec2, kind: FoldKind, angle: f64) -> Fold {
        Fold { segment: [a, b], kind, angle }
    }

    fn engrave(size: f64) -> Tags {
        Tags { style: TagStyle::Engrave, size, marks: true, mark_size: 2.0 }
    }

    fn face(id: u32, points: &[DVec2]) -> NetFace {
        NetFace { face: FaceId(id), points: points.to_vec(), opening: None }
    }

    /// A strip of two triangles (one fold) and a single triangle, as nest would place them.
    fn sheet() -> Sheet {
        let (a, b, c, d) = (v(20.0, 20.0), v(70.0, 20.0), v(70.0, 70.0), v(20.0, 70.0));
        let strip = Piece {
            model: 0,
            strip: 0,
            label: "A1".to_owned(),
            faces: vec![face(0, &[a, b, d]), face(1, &[b, c, d])],
            // Out of order and partly reversed: the loop must still close.
            cuts: vec![[a, b], [d, c], [b, c], [a, d]],
            folds: vec![fold(b, d, FoldKind::Valley, 30.0)],
            tag: TagAnchor {
                position: v(34.64, 34.64),
                direction: DVec2::X,
                max_height: 8.0,
                max_width: 12.0,
            },
            marks: vec![],
        };
        let (e, f, g) = (v(100.0, 20.0), v(160.0, 20.0), v(130.0, 70.0));
        let single = Piece {
            model: 0,
            strip: 1,
            label: "A2".to_owned(),
            faces: vec![face(2, &[e, f, g])],
            cuts: vec![[e, f], [f, g], [g, e]],
            folds: vec![],
            tag: TagAnchor {
                position: v(130.0, 35.0),
                direction: DVec2::Y,
                max_height: 6.0,
                max_width: 10.0,
            },
            marks: vec![],
        };
        Sheet {
            number: 1,
            layer: Layer::A,
            width: 420.0,
            height: 297.0,
            margin: 10.0,
            pieces: vec![strip, single],
        }
    }

    /// The `<path>`s of an SVG layer.
    fn layer_paths<'a>(
        document: &'a roxmltree::Document<'a>,
        layer: &str,
    ) -> Vec<roxmltree::Node<'a, 'a>> {
        let group = document
            .descendants()
            .find(|n| {
                n.has_tag_name("g")
                    && n.attribute("id") == Some(layer)
                    && n.attribute((INKSCAPE, "groupmode")) == Some("layer")
                    && n.attribute((INKSCAPE, "label")) == Some(layer)
            })
            .unwrap_or_else(|| panic!("no layer {layer}"));
        group.children().filter(|n| n.has_tag_name("path")).collect()
    }

    /// The polylines of a path's `d` (as written by the SVG writer).
    fn polylines(d: &str) -> Vec<(Vec<DVec2>, bool)> {
        let mut lines: Vec<(Vec<DVec2>, bool)> = Vec::new();
        let tokens: Vec<&str> = d.split(' ').collect();
        let mut i = 0;
        while i < tokens.len() {
            let token = tokens[i];
            if token == "Z" {
                lines.last_mut().unwrap().1 = true;
                i += 1;
                continue;
            }
            let x: f64 = token[1..].parse().unwrap();
            let y: f64 = tokens[i + 1].parse().unwrap();
            if token.starts_with('M') {
                lines.push((vec![], false));
            }
            lines.last_mut().unwrap().0.push(v(x, y));
            i += 2;
        }
        lines
    }

    fn inside_triangle(p: DVec2, t: &[DVec2]) -> bool {
        let cross = |a: DVec2, b: DVec2| (b - a).perp_dot(p - a);
        let s = [cross(t[0], t[1]), cross(t[1], t[2]), cross(t[2], t[0])];
        s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0)
    }

    #[test]
    fn svg_root_is_sized_in_mm_like_its_view_box() {
        let svg = sheet_svg(&sheet(), &laser(), &engrave(5.0));
        let document = roxmltree::Document::parse(&svg).unwrap();
        let root = document.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        assert_eq!(root.attribute("width"), Some("420mm"));
        assert_eq!(root.attribute("height"), Some("297mm"));
        assert_eq!(root.attribute("viewBox"), Some("0 0 420 297"));
        let title = root.children().find(|n| n.has_tag_name("title")).unwrap();
        assert_eq!(title.text(), Some("S1 - layer A"));
        assert!(root.children().any(|n| n.has_tag_name("desc")));
    }

    #[test]
    fn cut_layer_has_one_closed_path_per_piece() {
        let svg = sheet_svg(&sheet(), &laser(), &engrave(5.0));
        let document = roxmltree::Document::parse(&svg).unwrap();
        let cuts = layer_paths(&document, "cut");
        assert_eq!(cuts.len(), 2);
        for (path, corners) in cuts.iter().zip([4, 3]) {
            assert_eq!(path.attribute("stroke"), Some("#ff0000"));
            assert_eq!(path.attribute("stroke-width"), Some("0.025"));
            assert_eq!(path.attribute("fill"), Some("none"));
            let lines = polylines(path.attribute("d").unwrap());
            assert_eq!(lines.len(), 1);
            assert!(lines[0].1, "closed");
            assert_eq!(lines[0].0.len(), corners);
        }
    }

    #[test]
    fn laser_folds_are_solid_in_their_kinds_layer() {
        let mut sheet = sheet();
        let [b, d] = sheet.pieces[0].folds[0].segment;
        sheet.pieces[0].folds.push(fold(d, b, FoldKind::Mountain, 20.0));
        // Flatter than `flat_fold`: not drawn.
        sheet.pieces[0].folds.push(fold(b, d, FoldKind::Mountain, 1.0));
        let cutter = laser();
        let svg = sheet_svg(&sheet, &cutter, &engrave(5.0));
        let document = roxmltree::Document::parse(&svg).unwrap();
        for (layer, color) in [("score-valley", "#0000ff"), ("score-mountain", "#00e000")] {
            let folds = layer_paths(&document, layer);
            assert_eq!(folds.len(), 1, "{layer}");
            assert_eq!(folds[0].attribute("stroke-dasharray"), None);
            assert_eq!(folds[0].attribute("stroke"), Some(color));
        }
        // Perforated by a laser: solid, in the perforation colours.
        let cutter = CutterProfile { folds: crate::manifest::FoldMethod::Perforate, ..laser() };
        let svg = sheet_svg(&sheet, &cutter, &engrave(5.0));
        let document = roxmltree::Document::parse(&svg).unwrap();
        let folds = layer_paths(&document, "perforate-valley");
        assert_eq!(folds.len(), 1);
        assert_eq!(folds[0].attribute("stroke"), Some("#ff8000"));
        assert_eq!(polylines(folds[0].attribute("d").unwrap()).len(), 1);
    }

    #[test]
    fn drag_knife_folds_are_dashes_in_the_cut_layer() {
        let sheet = sheet();
        let cutter = drag_knife();
        let svg = sheet_svg(&sheet, &cutter, &engrave(5.0));
        let document = roxmltree::Document::parse(&svg).unwrap();
        let paths = layer_paths(&document, "cut");
        // Two outlines, then the dashes, each its own path, with no dash pattern.
        assert!(paths.len() > 3, "{}", paths.len());
        let (gap, cut) = (cutter.perforation.gap, cutter.perforation.cut);
        let [b, d] = sheet.pieces[0].folds[0].segment;
        let [start, end] = shrink_fold([b, d]).unwrap();
        let dashes: Vec<Vec<DVec2>> =
            paths[2..].iter().map(|p| polylines(p.attribute("d").unwrap())[0].0.clone()).collect();
        for dash in &dashes {
            assert_eq!(dash.len(), 2);
            assert!((dash[0].distance(dash[1]) - cut).abs() < 2e-3);
        }
        assert!(paths.iter().all(|p| p.attribute("stroke-dasharray").is_none()));
        assert!(dashes[0][0].distance(start) >= gap - 2e-3, "starts with a gap");
        assert!(dashes[dashes.len() - 1][1].distance(end) >= gap - 2e-3, "ends with a gap");
        assert!(
            document.descendants().all(|n| n.attribute((INKSCAPE, "label")) != Some("engrave"))
        );
    }

    #[test]
    fn folds_stop_short_of_the_outline() {
        let svg = sheet_svg(&sheet(), &laser(), &engrave(5.0));
        let document = roxmltree::Document::parse(&svg).unwrap();
        let folds = layer_paths(&document, "score-valley");
        let lines = polylines(folds[0].attribute("d").unwrap());
        assert_eq!(lines.len(), 1);
        let [a, b] = [lines[0].0[0], lines[0].0[1]];
        assert!((a.distance(v(70.0, 20.0)) - 0.3).abs() < 1e-3);
        assert!((b.distance(v(20.0, 70.0)) - 0.3).abs() < 1e-3);
        // Short folds lose 10% at each end instead.
        let [p, q] = shrink_fold([v(0.0, 0.0), v(1.0, 0.0)]).unwrap();
        assert!((p.x - 0.1).abs() < 1e-12 && (q.x - 0.9).abs() < 1e-12);
        assert_eq!(shrink_fold([v(1.0, 1.0), v(1.0, 1.0)]), None);
    }

    #[test]
    fn tags_lie_inside_their_faces() {
        let sheet = sheet();
        let svg = sheet_svg(&sheet, &laser(), &engrave(5.0));
        let document = roxmltree::Document::parse(&svg).unwrap();
        let tags = layer_paths(&document, "engrave");
        assert_eq!(tags.len(), 2);
        for (path, piece) in tags.iter().zip(&sheet.pieces) {
            assert_eq!(path.attribute("stroke"), Some("#000000"));
            assert_eq!(path.attribute("stroke-width"), Some("0.025"));
            let face = &piece.faces[0].points;
            let lines = polylines(path.attribute("d").unwrap());
            assert!(!lines.is_empty());
            for p in lines.iter().flat_map(|(points, _)| points) {
                assert!(inside_triangle(*p, face), "{} {p}", piece.label);
            }
        }
    }

    #[test]
    fn tags_shrink_to_fit_and_small_ones_are_left_off() {
        let anchor = |max_height, max_width| TagAnchor {
            position: v(0.0, 0.0),
            direction: DVec2::X,
            max_height,
            max_width,
        };
        assert_eq!(tag_height("A1", &anchor(8.0, 100.0), 5.0), Some(5.0));
        assert_eq!(tag_height("A1", &anchor(4.0, 100.0), 5.0), Some(4.0));
        let narrow = tag_height("A1", &anchor(8.0, 3.0), 5.0).unwrap();
        assert!((text::width("A1", narrow) - 3.0).abs() < 1e-9);
        assert_eq!(tag_height("A1", &anchor(0.5, 100.0), 5.0), None);
        assert_eq!(tag_height("A12345", &anchor(8.0, 1.0), 5.0), None);

        let mut tiny = sheet();
        tiny.pieces[1].tag.max_height = 0.5;
        let svg = sheet_svg(&tiny, &laser(), &engrave(5.0));
        let document = roxmltree::Document::parse(&svg).unwrap();
        assert_eq!(layer_paths(&document, "engrave").len(), 1);
    }

    #[test]
    fn no_tags_without_engraving() {
        let tags = Tags { style: TagStyle::None, ..engrave(5.0) };
        let svg = sheet_svg(&sheet(), &laser(), &tags);
        let document = roxmltree::Document::parse(&svg).unwrap();
        assert!(
            document.descendants().all(|n| n.attribute((INKSCAPE, "label")) != Some("engrave"))
        );
    }

    #[test]
    fn cut_segments_join_into_loops_and_chains() {
        let (a, b, c, d) = (v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0));
        let loops = cut_loops(&[[c, d], [a, b], [d, a], [c, b]]);
        assert_eq!(loops.len(), 1);
        assert!(loops[0].closed);
        assert_eq!(loops[0].points, vec![c, d, a, b]);
        // An open chain starting in its middle grows both ways.
        let chain = cut_loops(&[[b, c], [a, b], [c, d], [v(-0.0, 5.0), v(0.0, 6.0)]]);
        assert_eq!(chain.len(), 2);
        assert!(!chain[0].closed);
        assert_eq!(chain[0].points, vec![a, b, c, d]);
        assert_eq!(chain[1].points.len(), 2);
    }

    /// The sheet's cut polylines, read back from its SVG: per `<path>`, its lines.
    fn cut_lines(svg: &str) -> Vec<Vec<(Vec<DVec2>, bool)>> {
        let document = roxmltree::Document::parse(svg).unwrap();
        layer_paths(&document, "cut").iter().map(|p| polylines(p.attribute("d").unwrap())).collect()
    }

    fn polyline_length(points: &[DVec2]) -> f64 {
        points.windows(2).map(|w| w[0].distance(w[1])).sum()
    }

    #[test]
    fn bridges_leave_gaps_of_their_width_along_each_outline() {
        let sheet = sheet();
        let card = Material::default_card();
        let plain = Bridges::NONE;
        let bridges = Bridges { width: 1.0, spacing: 60.0 };
        let without = drawn(&sheet, &laser(), &engrave(5.0), &plain, Some(&card)).0;
        let with = drawn(&sheet, &laser(), &engrave(5.0), &bridges, Some(&card)).0;
        let (without, with) = (cut_lines(&svg::write(&without)), cut_lines(&svg::write(&with)));
        assert_eq!(without.len(), 2);
        assert_eq!(with.len(), 2, "one path per piece outline");
        // Outlines of 200 mm and of 60 + 58.31 × 2 mm: 3 gaps each.
        for (before, after) in without.iter().zip(&with) {
            assert_eq!(before.len(), 1);
            assert!(before[0].1, "closed without bridges");
            let gaps = after.len();
            assert_eq!(gaps, 3);
            assert!(after.iter().all(|(_, closed)| !closed));
            // Each gap, from the end of one stretch to the start of the next, is 1 mm long; the
            // SVG keeps three decimals, so each end is off by up to 0.0005 mm per coordinate.
            for k in 0..gaps {
                let end = *after[k].0.last().unwrap();
                let start = after[(k + 1) % gaps].0[0];
                let gap = end.distance(start);
                assert!((gap - 1.0).abs() < 1.5e-3, "gap {gap}");
            }
            // The cut is shorter by width × gaps.
            let full = polyline_length(&before[0].0)
                + before[0].0[0].distance(*before[0].0.last().unwrap());
            let cut: f64 = after.iter().map(|(p, _)| polyline_length(p)).sum();
            assert!((full - cut - 3.0).abs() < 5e-3, "{full} - {cut}");
            // No gap touches a corner: every corner of the outline is still cut.
            for corner in &before[0].0 {
                let kept = after.iter().any(|(p, _)| p.iter().any(|q| q.distance(*corner) < 1e-9));
                assert!(kept, "corner {corner} lost");
            }
        }
        // Exact on the page itself (before the SVG's rounding).
        for piece in &sheet.pieces {
            for line in cut_loops(&piece.cuts) {
                let parts = bridges::split(&line, &bridges);
                for k in 0..parts.len() {
                    let end = *parts[k].points.last().unwrap();
                    let gap = end.distance(parts[(k + 1) % parts.len()].points[0]);
                    assert!((gap - 1.0).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn openings_are_cut_as_closed_holes_before_their_outline() {
        let mut sheet = sheet();
        let hole = vec![v(30.0, 25.0), v(45.0, 25.0), v(30.0, 40.0)];
        sheet.pieces[0].faces[0].opening = Some(hole.clone());
        let bridges = Bridges { width: 1.0, spacing: 60.0 };
        let page = drawn(&sheet, &laser(), &engrave(5.0), &bridges, None).0;
        let paths = cut_lines(&svg::write(&page));
        // The hole, then the first piece's outline (in gaps), then the second piece's.
        assert_eq!(paths.len(), 3);
        assert_eq!(paths[0].len(), 1);
        let (points, closed) = &paths[0][0];
        assert!(closed, "a hole is one closed path, without bridges");
        assert_eq!(points, &hole);
        assert!(paths[1].len() > 1 && paths[1].iter().all(|(_, closed)| !closed));
    }

    #[test]
    fn the_sheet_names_its_card() {
        let card = Material { name: "black 300 g card".to_owned(), color: "#000000".to_owned() };
        let page = drawn(&sheet(), &laser(), &engrave(5.0), &Bridges::NONE, Some(&card)).0;
        let svg = svg::write(&page);
        let document = roxmltree::Document::parse(&svg).unwrap();
        let root = document.root_element();
        let text = |tag: &str| root.children().find(|n| n.has_tag_name(tag)).unwrap().text();
        assert_eq!(text("title"), Some("S1 - layer A - black 300 g card"));
        assert!(text("desc").unwrap().contains("on black 300 g card (#000000)"));
    }

    #[test]
    fn svg_is_deterministic() {
        let sheet = sheet();
        assert_eq!(
            sheet_svg(&sheet, &drag_knife(), &engrave(5.0)),
            sheet_svg(&sheet, &drag_knife(), &engrave(5.0))
        );
    }

    #[test]
    fn pdf_is_deterministic() {
        let sheet = sheet();
        let first = sheet_pdf(&sheet, &laser(), &engrave(5.0));
        let second = sheet_pdf(&sheet, &laser(), &engrave(5.0));
        assert_eq!(first, second);
        // printpdf's id counter is process-global: another document in between must not matter.
        let mut other = sheet.clone();
        other.number = 2;
        other.pieces.pop();
        let _ = sheet_pdf(&other, &drag_knife(), &engrave(3.0));
        assert_eq!(sheet_pdf(&sheet, &laser(), &engrave(5.0)), first);
        assert_ne!(sheet_pdf(&other, &laser(), &engrave(5.0)), first);
    }

    #[test]
    fn pdf_round_trips_with_one_page_of_the_sheet_size() {
        let sheet = sheet();
        let bytes = sheet_pdf(&sheet, &profile("print"), &engrave(5.0));
        let document = lopdf::Document::load_mem(&bytes).unwrap();
        let pages = document.get_pages();
        assert_eq!(pages.len(), 1);
        let page = document.get_dictionary(pages[&1]).unwrap();
        let media_box: Vec<f64> = page
            .get(b"MediaBox")
            .unwrap()
            .as_array()
            .unwrap()
            .iter()
            .map(|o| o.as_float().map(f64::from).or_else(|_| o.as_i64().map(|i| i as f64)).unwrap())
            .collect();
        let expected = [0.0, 0.0, 420.0 * 72.0 / 25.4, 297.0 * 72.0 / 25.4];
        assert_eq!(media_box.len(), 4);
        for (got, want) in media_box.iter().zip(expected) {
            assert!((got - want).abs() < 0.01, "{media_box:?}");
        }
        // One optional content group per operation.
        let catalog = document.catalog().unwrap();
        let properties = catalog.get(b"OCProperties").unwrap().as_dict().unwrap();
        // cut, valley, mountain, tags
        assert_eq!(properties.get(b"OCGs").unwrap().as_array().unwrap().len(), 4);
        assert!(catalog.get(b"Metadata").is_err());
        // The content draws the lines: strokes and dashes are there.
        let content = document.get_page_content(pages[&1]);
        let content = String::from_utf8_lossy(&content);
        assert!(content.contains(" d"), "dash pattern set");
        assert!(content.contains("BDC"), "layers marked");
    }
}

//! The DXF writer of the render stage: a [`Page`] as an ASCII DXF R12 (AC1009) drawing in
//! millimetres, one layer per operation group, written by hand.
//!
//! R12 because every laser and plotter program reads it (LightBurn, RDWorks, Inkscape, QCAD,
//! AutoCAD) and it needs no handles, classes or object dictionaries, so the text is a plain
//! function of the page. `$INSUNITS` (4, millimetres) and `$MEASUREMENT` (1, metric) are in the
//! header for readers that look; the coordinates are millimetres either way. DXF's y axis points
//! up, so every point is flipped to `height − y` and the drawing stands upright in CAD, inside
//! `(0, 0)`–`(width, height)`.
//!
//! Each polyline is a `POLYLINE` with its `VERTEX`es (closed ones flagged closed), on the layer of
//! the operation group it is in (`0` outside any); colour and linetype come from the layer, so
//! a group's first pen gives its layer the nearest AutoCAD colour index (1–7) and, when dashed,
//! a linetype of the pen's dash pattern. Numbers have at most three decimals, as in the SVG.

use super::svg::number;
use super::{GroupKind, Node, Page, Pen};
use crate::geom::DVec2;
use std::fmt::Write;

/// AutoCAD colour index of black-or-white (drawn black on paper, white on a dark screen).
const ACI_FOREGROUND: u8 = 7;

/// The first seven AutoCAD colour indices and their colours; 7 stands for black and white.
const ACI_COLORS: [(u8, [u8; 3]); 8] = [
    (1, [255, 0, 0]),
    (2, [255, 255, 0]),
    (3, [0, 255, 0]),
    (4, [0, 255, 255]),
    (5, [0, 0, 255]),
    (6, [255, 0, 255]),
    (ACI_FOREGROUND, [0, 0, 0]),
    (ACI_FOREGROUND, [255, 255, 255]),
];

/// The DXF text of a page.
pub(super) fn write(page: &Page) -> String {
    let mut layers = Vec::new();
    collect_layers(&page.nodes, &mut layers);
    let dashes: Vec<Vec<f64>> = dash_patterns(&layers);

    let mut out = Dxf(String::new());
    write_header(&mut out, page);
    write_tables(&mut out, &layers, &dashes);
    out.section("ENTITIES");
    write_entities(&mut out, &page.nodes, "0", page.height);
    out.pair(0, "ENDSEC");
    out.pair(0, "EOF");
    out.0
}

/// DXF text being written: one group code and one value per line each.
struct Dxf(String);

impl Dxf {
    /// A group code and its value.
    fn pair(&mut self, code: u16, value: impl std::fmt::Display) {
        let _ = write!(self.0, "{code:>3}\n{value}\n");
    }

    /// A coordinate pair `x` (code `base`) and `y` (code `base + 10`), z left at 0.
    fn point(&mut self, base: u16, p: DVec2) {
        self.pair(base, number(p.x));
        self.pair(base + 10, number(p.y));
        self.pair(base + 20, "0");
    }

    /// The start of a section.
    fn section(&mut self, name: &str) {
        self.pair(0, "SECTION");
        self.pair(2, name);
    }
}

/// An operation layer: its name and the pen it is drawn with (its first path's), if any.
struct DxfLayer<'a> {
    /// The operation group's name as the page gives it (`cut`, `fold`, `engrave`, … whatever
    /// the render stage names its groups; nothing here lists them).
    name: &'a str,
    /// The first pen in the group; `None` for an empty group.
    pen: Option<Pen>,
}

/// The operation groups of `nodes`, depth first, each name once.
fn collect_layers<'a>(nodes: &'a [Node], layers: &mut Vec<DxfLayer<'a>>) {
    for node in nodes {
        let Node::Group(group) = node else { continue };
        if let GroupKind::Layer(name) = &group.kind
            && !layers.iter().any(|l| l.name == *name)
        {
            layers.push(DxfLayer { name, pen: first_pen(&group.nodes).cloned() });
        }
        collect_layers(&group.nodes, layers);
    }
}

/// The first pen with lines in `nodes`, depth first.
fn first_pen(nodes: &[Node]) -> Option<&Pen> {
    nodes.iter().find_map(|node| match node {
        Node::Path(path) if !path.lines.is_empty() => Some(&path.pen),
        Node::Path(_) => None,
        Node::Group(group) => first_pen(&group.nodes),
    })
}

/// The distinct dash patterns of the layers' pens, in layer order.
fn dash_patterns(layers: &[DxfLayer<'_>]) -> Vec<Vec<f64>> {
    let mut dashes: Vec<Vec<f64>> = Vec::new();
    for dash in layers.iter().filter_map(|l| l.pen.as_ref()).map(|p| &p.dash) {
        if !dash.is_empty() && !dashes.contains(dash) {
            dashes.push(dash.clone());
        }
    }
    dashes
}

/// The linetype name of the `index`th dash pattern.
fn dash_name(index: usize) -> String {
    format!("DASHED{}", index + 1)
}

/// `HEADER`: version, units, extents and limits (the sheet).
fn write_header(out: &mut Dxf, page: &Page) {
    let corner = DVec2::new(page.width, page.height);
    out.section("HEADER");
    out.pair(9, "$ACADVER");
    out.pair(1, "AC1009");
    out.pair(9, "$INSUNITS");
    out.pair(70, 4);
    out.pair(9, "$MEASUREMENT");
    out.pair(70, 1);
    out.pair(9, "$EXTMIN");
    out.point(10, DVec2::ZERO);
    out.pair(9, "$EXTMAX");
    out.point(10, corner);
    out.pair(9, "$LIMMIN");
    out.pair(10, "0");
    out.pair(20, "0");
    out.pair(9, "$LIMMAX");
    out.pair(10, number(corner.x));
    out.pair(20, number(corner.y));
    out.pair(0, "ENDSEC");
}

/// `TABLES`: the linetypes (`CONTINUOUS` and each dash pattern) and the layers (`0` and one
/// per operation).
fn write_tables(out: &mut Dxf, layers: &[DxfLayer<'_>], dashes: &[Vec<f64>]) {
    out.section("TABLES");

    out.pair(0, "TABLE");
    out.pair(2, "LTYPE");
    out.pair(70, 1 + dashes.len());
    write_linetype(out, "CONTINUOUS", "Solid line", &[]);
    for (index, pattern) in dashes.iter().enumerate() {
        // On and off lengths alternate, dashes first; a pattern of odd length repeats twice
        // (as SVG's `stroke-dasharray` does) so that every dash has its gap.
        let mut elements: Vec<f64> = pattern.clone();
        if elements.len() % 2 == 1 {
            elements.extend_from_slice(pattern);
        }
        let signed: Vec<f64> =
            elements.iter().enumerate().map(|(i, &e)| if i % 2 == 0 { e } else { -e }).collect();
        let words: Vec<String> = elements.iter().map(|&e| number(e)).collect();
        let description = format!("Dashes and gaps {} mm", words.join(" "));
        write_linetype(out, &dash_name(index), &description, &signed);
    }
    out.pair(0, "ENDTAB");

    out.pair(0, "TABLE");
    out.pair(2, "LAYER");
    out.pair(70, 1 + layers.len());
    write_layer(out, "0", ACI_FOREGROUND, "CONTINUOUS");
    for layer in layers {
        let color = layer.pen.as_ref().map_or(ACI_FOREGROUND, |pen| nearest_aci(pen.color));
        let dash = layer.pen.as_ref().map(|pen| &pen.dash);
        let linetype = match dash.and_then(|d| dashes.iter().position(|e| e == d)) {
            Some(index) => dash_name(index),
            None => "CONTINUOUS".to_owned(),
        };
        write_layer(out, layer.name, color, &linetype);
    }
    out.pair(0, "ENDTAB");

    out.pair(0, "ENDSEC");
}

/// One `LTYPE` entry; `elements` are dash lengths, negative for gaps.
fn write_linetype(out: &mut Dxf, name: &str, description: &str, elements: &[f64]) {
    out.pair(0, "LTYPE");
    out.pair(2, name);
    out.pair(70, 0);
    out.pair(3, description);
    out.pair(72, 65);
    out.pair(73, elements.len());
    out.pair(40, number(elements.iter().map(|e| e.abs()).sum()));
    for &element in elements {
        out.pair(49, number(element));
    }
}

/// One `LAYER` entry, on and unlocked.
fn write_layer(out: &mut Dxf, name: &str, color: u8, linetype: &str) {
    out.pair(0, "LAYER");
    out.pair(2, name);
    out.pair(70, 0);
    out.pair(62, color);
    out.pair(6, linetype);
}

/// The polylines of `nodes` on `layer` (or the layer of the group they are in), y flipped.
fn write_entities(out: &mut Dxf, nodes: &[Node], layer: &str, height: f64) {
    for node in nodes {
        match node {
            Node::Group(group) => {
                let inner: &str = match &group.kind {
                    GroupKind::Layer(name) => name,
                    GroupKind::Class(_) => layer,
                };
                write_entities(out, &group.nodes, inner, height);
            }
            Node::Path(path) => {
                for line in path.lines.iter().filter(|l| l.points.len() >= 2) {
                    out.pair(0, "POLYLINE");
                    out.pair(8, layer);
                    out.pair(66, 1);
                    out.point(10, DVec2::ZERO);
                    out.pair(70, u8::from(line.closed));
                    for &p in &line.points {
                        out.pair(0, "VERTEX");
                        out.pair(8, layer);
                        out.point(10, DVec2::new(p.x, height - p.y));
                    }
                    out.pair(0, "SEQEND");
                    out.pair(8, layer);
                }
            }
        }
    }
}

/// The AutoCAD colour index (1–7) nearest to `color` in RGB; 7 for black and white.
fn nearest_aci(color: [u8; 3]) -> u8 {
    let distance = |other: [u8; 3]| -> i32 {
        color.iter().zip(other).map(|(&a, b)| (i32::from(a) - i32::from(b)).pow(2)).sum()
    };
    // The first of equally near ones: the table's order decides ties.
    let mut best = ACI_COLORS[0];
    for candidate in ACI_COLORS {
        if distance(candidate.1) < distance(best.1) {
            best = candidate;
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::super::{Group, Path, Polyline};
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn pen(color: [u8; 3], dash: Option<[f64; 2]>) -> Pen {
        Pen { color, width: 0.025, dash: dash.map(Vec::from).unwrap_or_default(), round: false }
    }

    fn layer(name: &'static str, pen: Pen, lines: Vec<Polyline>) -> Node {
        Node::Group(Group {
            kind: GroupKind::Layer(name.to_owned()),
            nodes: vec![Node::Path(Path { pen, lines })],
        })
    }

    /// A 100 × 50 page: a closed triangle to cut, a dashed fold, an empty engrave layer.
    fn page() -> Page {
        let triangle =
            Polyline { points: vec![v(10.0, 10.0), v(40.0, 10.0), v(10.0, 30.0)], closed: true };
        let fold = Polyline::open(vec![v(12.5, 11.0), v(12.5, 28.25)]);
        Page {
            width: 100.0,
            height: 50.0,
            title: "S1 - layer A".to_owned(),
            description: "test".to_owned(),
            nodes: vec![
                layer("cut", pen([255, 0, 0], None), vec![triangle]),
                layer("fold", pen([0, 0, 255], Some([3.0, 1.5])), vec![fold]),
                Node::Group(Group {
                    kind: GroupKind::Layer("engrave".to_owned()),
                    nodes: Vec::new(),
                }),
            ],
        }
    }

    /// The group code pairs of a DXF text.
    fn pairs(text: &str) -> Vec<(u16, &str)> {
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len() % 2, 0, "codes and values pair up");
        lines.chunks(2).map(|c| (c[0].trim().parse().expect("a group code"), c[1])).collect()
    }

    /// The pairs of the section called `name`, without its `SECTION` and `ENDSEC`.
    fn section<'a>(pairs: &[(u16, &'a str)], name: &str) -> Vec<(u16, &'a str)> {
        let start = pairs
            .windows(2)
            .position(|w| w[0] == (0, "SECTION") && w[1] == (2, name))
            .unwrap_or_else(|| panic!("no {name} section"));
        let rest = &pairs[start + 2..];
        let end = rest.iter().position(|&p| p == (0, "ENDSEC")).expect("ENDSEC");
        rest[..end].to_vec()
    }

    /// The value after `(9, variable)` in the header.
    fn header_value<'a>(header: &[(u16, &'a str)], variable: &str) -> (u16, &'a str) {
        let at = header.iter().position(|&p| p == (9, variable)).expect(variable);
        header[at + 1]
    }

    #[test]
    fn sections_header_tables_entities_and_eof() {
        let text = write(&page());
        let pairs = pairs(&text);
        let sections: Vec<&str> =
            pairs.windows(2).filter(|w| w[0] == (0, "SECTION")).map(|w| w[1].1).collect();
        assert_eq!(sections, ["HEADER", "TABLES", "ENTITIES"]);
        assert_eq!(pairs.last(), Some(&(0, "EOF")));
        let header = section(&pairs, "HEADER");
        assert_eq!(header_value(&header, "$ACADVER"), (1, "AC1009"));
        assert_eq!(header_value(&header, "$INSUNITS"), (70, "4"));
        assert_eq!(header_value(&header, "$MEASUREMENT"), (70, "1"));
        assert_eq!(header_value(&header, "$EXTMAX"), (10, "100"));
    }

    #[test]
    fn one_layer_per_operation_in_the_pen_colour() {
        let text = write(&page());
        let pairs = pairs(&text);
        let tables = section(&pairs, "TABLES");
        // (name, colour, linetype) of every LAYER entry.
        let mut layers = Vec::new();
        for (at, _) in tables.iter().enumerate().filter(|(_, p)| **p == (0, "LAYER")) {
            let value = |code| tables[at + 1..].iter().find(|p| p.0 == code).expect("code").1;
            layers.push((value(2), value(62), value(6)));
        }
        assert_eq!(
            layers,
            [
                ("0", "7", "CONTINUOUS"),
                ("cut", "1", "CONTINUOUS"),
                ("fold", "5", "DASHED1"),
                ("engrave", "7", "CONTINUOUS")
            ]
        );
        let dashed = tables.iter().position(|&p| p == (2, "DASHED1")).expect("the fold linetype");
        let elements: Vec<&str> =
            tables[dashed..].iter().filter(|p| p.0 == 49).map(|p| p.1).take(2).collect();
        assert_eq!(elements, ["3", "-1.5"]);
        // Entities are on their group's layer.
        let entities = section(&pairs, "ENTITIES");
        let on: Vec<&str> = entities.iter().filter(|p| p.0 == 8).map(|p| p.1).collect();
        assert_eq!(on.iter().filter(|&&l| l == "cut").count(), 1 + 3 + 1);
        assert_eq!(on.iter().filter(|&&l| l == "fold").count(), 1 + 2 + 1);
        assert_eq!(on.len(), 9);
    }

    #[test]
    fn y_is_flipped_and_closed_polylines_are_flagged() {
        let text = write(&page());
        let pairs = pairs(&text);
        let entities = section(&pairs, "ENTITIES");
        let mut vertices = Vec::new();
        for (at, _) in entities.iter().enumerate().filter(|(_, p)| **p == (0, "VERTEX")) {
            let value = |code| entities[at + 1..].iter().find(|p| p.0 == code).expect("code").1;
            vertices.push((value(10), value(20)));
        }
        assert_eq!(
            vertices,
            [("10", "40"), ("40", "40"), ("10", "20"), ("12.5", "39"), ("12.5", "21.75")]
        );
        let flags: Vec<&str> = entities
            .iter()
            .enumerate()
            .filter(|(_, p)| **p == (0, "POLYLINE"))
            .map(|(at, _)| entities[at + 1..].iter().find(|p| p.0 == 70).expect("flags").1)
            .collect();
        assert_eq!(flags, ["1", "0"]);
    }

    #[test]
    fn layers_follow_the_page_groups_by_name() {
        // Whatever the operations are called and however many there are: one layer each, in
        // page order, a repeated name once, nested groups too.
        let line = || Polyline::open(vec![v(1.0, 1.0), v(2.0, 2.0)]);
        let names = ["score", "perforate", "mountain", "valley"];
        let mut nodes: Vec<Node> =
            names.iter().map(|&n| layer(n, pen([0, 160, 0], None), vec![line()])).collect();
        nodes.push(layer("score", pen([255, 0, 0], None), vec![line()]));
        nodes.push(Node::Group(Group {
            kind: GroupKind::Class("piece"),
            nodes: vec![layer("engrave", pen([0, 0, 0], None), vec![line()])],
        }));
        let page = Page { nodes, ..page() };
        let text = write(&page);
        let pairs = pairs(&text);
        let tables = section(&pairs, "TABLES");
        let layers: Vec<&str> =
            tables.windows(2).filter(|w| w[0] == (0, "LAYER")).map(|w| w[1].1).collect();
        assert_eq!(layers, ["0", "score", "perforate", "mountain", "valley", "engrave"]);
        let entities = section(&pairs, "ENTITIES");
        let on: Vec<&str> =
            entities.windows(2).filter(|w| w[0] == (0, "POLYLINE")).map(|w| w[1].1).collect();
        assert_eq!(on, ["score", "perforate", "mountain", "valley", "score", "engrave"]);
    }

    #[test]
    fn dxf_is_deterministic() {
        assert_eq!(write(&page()), write(&page()));
    }

    #[test]
    fn colours_map_to_the_nearest_index() {
        for (color, index) in [
            ([255, 0, 0], 1),
            ([0, 0, 255], 5),
            ([0, 0, 0], 7),
            ([255, 255, 255], 7),
            ([0, 160, 0], 3),
            ([250, 240, 10], 2),
            ([200, 0, 200], 6),
            ([40, 40, 40], 7),
        ] {
            assert_eq!(nearest_aci(color), index, "{color:?}");
        }
    }
}

//! Material figures of a build: how much card it takes against what its area needs, and how
//! well each strip's shape packs. A pure function of the nesting and the strips
//! ([`measure`]), computed once per build for `report.json` (`build.material_use`, each sheet's
//! `printable_density`, `models[].pieces`), the assembly sheet's cutting table and
//! `twofold build --compare-algorithms`. `../shared/tools/sheet_bound.py` recomputes the layer
//! figures and the fill from `layout.json` alone; they agree (a test runs it).
//!
//! Per layer (over all models, since sheets hold the strips of several models but of one layer):
//!
//! - **face area**: the area of the pieces' faces as placed (openings not taken off: the card
//!   around them is used all the same), mm²;
//! - **area bound**: `ceil(face area / printable area)`, the printable area being one sheet's
//!   area inside the margins: no layout can use fewer sheets; **area bound at 60 %**:
//!   `ceil(face area / (0.6 × printable area))`, what a nest at 60 % printable density needs;
//! - **printable density**: face area over the printable area of the sheets used (per sheet:
//!   its own pieces over its printable area).
//!
//! Per piece (one per strip):
//!
//! - **fill**: its face area over the area of its smallest bounding rectangle (at any angle;
//!   the smallest has a side on the convex hull, so every hull edge's direction is tried, as
//!   rotating calipers do): 1 for a rectangle, about 0.85 for a straight zigzag band of
//!   triangles, low for a curled strip; **length** and **width**: that rectangle's long and
//!   short side;
//! - **turning**: the total turning of the strip's unfolded **centreline**, in degrees. The
//!   centreline of a chain is the polyline through the midpoints of its fold edges in path
//!   order, from one end to the other; of a branching strip, the same along its longest path
//!   of faces (most faces; among those, the one found from the smallest face ids). Its turning
//!   is the sum of the absolute angles between consecutive segments: a straight zigzag row of a
//!   regular triangle grid turns 0, a band bent along an arc turns as far as the arc between its
//!   first and last fold. Mirroring a sheet (`side_up`) changes neither figure.
//!
//! Angles are measured with `+ - * / sqrt` only ([`crate::stage::folds::degrees`]), so the
//! figures are the same on every machine.

use crate::geom::{DVec2, convex_hull, signed_area};
use crate::mesh::{FaceId, Mesh};
use crate::stage::Layer;
use crate::stage::dual::DualGraph;
use crate::stage::nest::{Nesting, Piece, Sheet};
use crate::stage::strips::{Strip, StripSets};
use crate::stage::unfold::NetFace;

/// The printable density `area_bound_60` assumes: a good nest of strips reaches it.
pub const DENSITY_60: f64 = 0.6;

/// One model's strips, as the pieces were made from them (the final strips, after unfold's
/// cuts), with the mesh and dual graph their faces and folds refer to.
#[derive(Clone, Copy, Debug)]
pub struct ModelStrips<'a> {
    /// The mesh.
    pub mesh: &'a Mesh,
    /// Its dual graph.
    pub dual: &'a DualGraph,
    /// Its final strips.
    pub strips: &'a StripSets,
}

/// The material figures of one nesting.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct MaterialUse {
    /// Layer A, layer B.
    pub layers: [LayerUse; 2],
    /// Per model, per layer, one per strip in the order of their ids.
    pub pieces: Vec<[Vec<PieceShape>; 2]>,
    /// Median fill over every piece of both layers.
    pub fill_median: f64,
}

impl MaterialUse {
    /// Sheets of both layers.
    pub fn sheets(&self) -> usize {
        self.layers.iter().map(|l| l.sheets).sum()
    }

    /// Area bounds of both layers, added.
    pub fn area_bound(&self) -> usize {
        self.layers.iter().map(|l| l.area_bound).sum()
    }

    /// Area bounds at 60 % of both layers, added.
    pub fn area_bound_60(&self) -> usize {
        self.layers.iter().map(|l| l.area_bound_60).sum()
    }

    /// Pieces of both layers.
    pub fn pieces(&self) -> usize {
        self.layers.iter().map(|l| l.pieces).sum()
    }
}

/// The material figures of one layer.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LayerUse {
    /// Sheets used.
    pub sheets: usize,
    /// Pieces placed.
    pub pieces: usize,
    /// Face area of the pieces, mm².
    pub face_area: f64,
    /// One sheet's area inside the margins, mm².
    pub printable_area: f64,
    /// `ceil(face_area / printable_area)`: the fewest sheets any layout could use.
    pub area_bound: usize,
    /// `ceil(face_area / (0.6 × printable_area))`: the sheets a nest at 60 % printable density
    /// uses.
    pub area_bound_60: usize,
    /// Median fill of the pieces (0 without pieces).
    pub fill_median: f64,
}

impl LayerUse {
    /// The face area in sheets: face area over one sheet's printable area (`area_bound` is its
    /// ceiling).
    pub fn area_in_sheets(&self) -> f64 {
        ratio(self.face_area, self.printable_area)
    }

    /// Face area over the printable area of all the sheets used.
    pub fn printable_density(&self) -> f64 {
        ratio(self.face_area, self.printable_area * self.sheets as f64)
    }
}

/// The shape figures of one piece.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PieceShape {
    /// Index of the strip in its model's layer.
    pub strip: usize,
    /// Number of the sheet it is on (`S3`: 3).
    pub sheet: usize,
    /// Faces.
    pub faces: usize,
    /// Face area, mm².
    pub area: f64,
    /// Its smallest bounding rectangle: long side, mm.
    pub length: f64,
    /// … and short side, mm.
    pub width: f64,
    /// Face area over the smallest bounding rectangle's area.
    pub fill: f64,
    /// Total turning of the centreline, degrees.
    pub turning: f64,
}

/// The material figures of a nesting: every sheet's pieces measured, per layer and per piece.
/// `printable_area` is one sheet's area inside the margins (given, since a layer may have no
/// sheet to read it from). `models` are the models the pieces' `model` indices refer to.
pub fn measure(models: &[ModelStrips<'_>], nesting: &Nesting, printable_area: f64) -> MaterialUse {
    let mut pieces: Vec<[Vec<PieceShape>; 2]> = vec![[Vec::new(), Vec::new()]; models.len()];
    let mut layers = [LayerUse::default(); 2];
    for layer in Layer::BOTH {
        layers[layer.index()].printable_area = printable_area;
    }
    for sheet in &nesting.sheets {
        let figures = &mut layers[sheet.layer.index()];
        figures.sheets += 1;
        for piece in &sheet.pieces {
            let model = &models[piece.model];
            let strip = &model.strips.layer(sheet.layer)[piece.strip];
            let shape = piece_shape(model, strip, piece, sheet.number);
            figures.pieces += 1;
            figures.face_area += shape.area;
            pieces[piece.model][sheet.layer.index()].push(shape);
        }
    }
    for per_layer in &mut pieces {
        for list in per_layer.iter_mut() {
            list.sort_by_key(|p| p.strip);
        }
    }
    let fills = |layer: Option<Layer>| -> Vec<f64> {
        pieces
            .iter()
            .flat_map(|m| {
                Layer::BOTH
                    .into_iter()
                    .filter(move |&l| layer.is_none_or(|want| want == l))
                    .flat_map(move |l| &m[l.index()])
            })
            .filter(|p| p.fill > 0.0)
            .map(|p| p.fill)
            .collect()
    };
    for layer in Layer::BOTH {
        let figures = &mut layers[layer.index()];
        figures.area_bound = sheets_needed(figures.face_area, printable_area, 1.0);
        figures.area_bound_60 = sheets_needed(figures.face_area, printable_area, DENSITY_60);
        figures.fill_median = median(fills(Some(layer)));
    }
    MaterialUse { layers, fill_median: median(fills(None)), pieces }
}

/// A sheet's area inside its margins, mm².
pub fn printable_area(sheet: &Sheet) -> f64 {
    (sheet.width - 2.0 * sheet.margin) * (sheet.height - 2.0 * sheet.margin)
}

/// A sheet's face area over its printable area.
pub fn printable_density(sheet: &Sheet) -> f64 {
    ratio(sheet.face_area(), printable_area(sheet))
}

/// The sheets `area` needs at `density` of `printable` each: `ceil(area / (density ×
/// printable))`, at least 1 for any area (and 0 for none). A quotient within 1e-9 above a whole
/// number counts as that number, as in `sheet_bound.py`, so rounding never adds a sheet.
pub fn sheets_needed(area: f64, printable: f64, density: f64) -> usize {
    if area <= 0.0 || printable <= 0.0 {
        return 0;
    }
    let sheets = (area / (density * printable) - 1e-9).ceil();
    (sheets as usize).max(1)
}

/// The median of `values` (the mean of the two middle ones for an even count; 0 for none).
pub fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => 0.0,
        _ if n % 2 == 1 => values[n / 2],
        _ => (values[n / 2 - 1] + values[n / 2]) / 2.0,
    }
}

/// A smallest bounding rectangle (at any angle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rectangle {
    /// Its area, mm².
    pub area: f64,
    /// Its long side, mm.
    pub length: f64,
    /// Its short side, mm.
    pub width: f64,
}

/// The smallest-area rectangle around `points`, any way turned: one of its sides lies along an
/// edge of their convex hull (Freeman and Shapira), so each hull edge's direction is tried.
/// Among rectangles of the same area (within 1e-9 of it: the three of an acute triangle), the
/// longest, so rounding cannot pick another. Zero for points on a line.
pub fn smallest_rectangle(points: &[DVec2]) -> Rectangle {
    let hull = convex_hull(points);
    let none = Rectangle { area: 0.0, length: 0.0, width: 0.0 };
    if hull.len() < 3 {
        return none;
    }
    let candidates: Vec<Rectangle> = (0..hull.len())
        .filter_map(|i| {
            let edge = hull[(i + 1) % hull.len()] - hull[i];
            let length = edge.length();
            if length == 0.0 {
                return None;
            }
            let u = edge / length;
            let (mut s0, mut s1, mut t0, mut t1) =
                (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
            for p in &hull {
                let s = p.dot(u);
                let t = u.perp_dot(*p);
                (s0, s1, t0, t1) = (s0.min(s), s1.max(s), t0.min(t), t1.max(t));
            }
            let (a, b) = (s1 - s0, t1 - t0);
            Some(Rectangle { area: a * b, length: a.max(b), width: a.min(b) })
        })
        .collect();
    let smallest = candidates.iter().map(|r| r.area).fold(f64::INFINITY, f64::min);
    candidates
        .into_iter()
        .filter(|r| r.area <= smallest * (1.0 + 1e-9))
        .reduce(|best, r| if r.length > best.length { r } else { best })
        .unwrap_or(none)
}

/// The centreline of a strip laid out as `faces` (its net or its piece): the midpoints of its
/// fold edges along its longest path of faces, in order from one end (see the module doc). A
/// strip of one face has none, of two faces one point.
pub fn centreline(mesh: &Mesh, dual: &DualGraph, strip: &Strip, faces: &[NetFace]) -> Vec<DVec2> {
    let slot = |f: FaceId| strip.faces.binary_search(&f).ok();
    // Per face of the strip (by its place in `strip.faces`): the faces it is folded to, with the
    // midpoint of the fold edge between them, in connection order.
    let mut neighbours: Vec<Vec<(usize, DVec2)>> = vec![Vec::new(); strip.faces.len()];
    let placed: Vec<Option<&NetFace>> = {
        let mut placed = vec![None; strip.faces.len()];
        for face in faces {
            if let Some(k) = slot(face.face) {
                placed[k] = Some(face);
            }
        }
        placed
    };
    for &c in &strip.folds {
        let connection = dual.connection(c);
        let [f, g] = connection.faces;
        let (Some(i), Some(j)) = (slot(f), slot(g)) else { continue };
        let Some(face) = placed[i] else { continue };
        let [a, b] = connection.edge;
        let point = |v| crate::flat::point_of(mesh, f, &face.points, v);
        let (Some(pa), Some(pb)) = (point(a), point(b)) else { continue };
        let middle = (pa + pb) / 2.0;
        neighbours[i].push((j, middle));
        neighbours[j].push((i, middle));
    }
    if strip.faces.is_empty() {
        return Vec::new();
    }
    // A longest path of a tree: the farthest face from any face is one end of it, and the
    // farthest face from that end is the other (ties to the smallest face id).
    let (start, _) = farthest(&neighbours, 0);
    let (end, parent) = farthest(&neighbours, start);
    let mut points = Vec::new();
    let mut at = end;
    while let Some((previous, middle)) = parent[at] {
        points.push(middle);
        at = previous;
    }
    points
}

/// The face farthest (in folds) from `from` over `neighbours`, the smallest index among equals,
/// with each reached face's predecessor and the fold point between them.
fn farthest(
    neighbours: &[Vec<(usize, DVec2)>],
    from: usize,
) -> (usize, Vec<Option<(usize, DVec2)>>) {
    let mut depth = vec![usize::MAX; neighbours.len()];
    let mut parent = vec![None; neighbours.len()];
    depth[from] = 0;
    let mut queue = std::collections::VecDeque::from([from]);
    let mut best = from;
    while let Some(f) = queue.pop_front() {
        if depth[f] > depth[best] || (depth[f] == depth[best] && f < best) {
            best = f;
        }
        for &(g, middle) in &neighbours[f] {
            if depth[g] == usize::MAX {
                depth[g] = depth[f] + 1;
                parent[g] = Some((f, middle));
                queue.push_back(g);
            }
        }
    }
    (best, parent)
}

/// The total turning of a polyline, in degrees: the sum of the absolute angles between
/// consecutive segments (segments of zero length are skipped).
pub fn turning(polyline: &[DVec2]) -> f64 {
    let segments: Vec<DVec2> =
        polyline.windows(2).map(|w| w[1] - w[0]).filter(|d| *d != DVec2::ZERO).collect();
    segments
        .windows(2)
        .map(|w| crate::stage::folds::degrees(w[0].perp_dot(w[1]).abs(), w[0].dot(w[1])))
        .sum()
}

/// One piece's figures.
fn piece_shape(model: &ModelStrips<'_>, strip: &Strip, piece: &Piece, sheet: usize) -> PieceShape {
    let area: f64 = piece.faces.iter().map(|f| signed_area(&f.points).abs()).sum();
    let points: Vec<DVec2> = piece.faces.iter().flat_map(|f| f.points.iter().copied()).collect();
    let rectangle = smallest_rectangle(&points);
    let line = centreline(model.mesh, model.dual, strip, &piece.faces);
    PieceShape {
        strip: piece.strip,
        sheet,
        faces: piece.faces.len(),
        area,
        length: rectangle.length,
        width: rectangle.width,
        fill: ratio(area, rectangle.area),
        turning: turning(&line),
    }
}

/// `a / b`, 0 when `b` is not positive.
fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{DVec3, Rotation};
    use crate::stage::dual::dual_graph;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn a_turned_rectangle_fills_its_smallest_rectangle() {
        let turn = Rotation::aligning(v(3.0, 4.0));
        let corners = [v(0.0, 0.0), v(30.0, 0.0), v(30.0, 10.0), v(0.0, 10.0), v(15.0, 5.0)];
        let points: Vec<DVec2> = corners.iter().map(|&p| turn.apply(p) + v(7.0, -2.0)).collect();
        let r = smallest_rectangle(&points);
        assert!((r.area - 300.0).abs() < 1e-9, "{r:?}");
        assert!((r.length - 30.0).abs() < 1e-9 && (r.width - 10.0).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn a_triangle_fills_half_its_smallest_rectangle() {
        for triangle in
            [[v(0.0, 0.0), v(4.0, 0.0), v(0.0, 3.0)], [v(0.0, 0.0), v(10.0, 0.0), v(8.0, 1.0)]]
        {
            let r = smallest_rectangle(&triangle);
            let area = signed_area(&triangle).abs();
            assert!((area / r.area - 0.5).abs() < 1e-12, "{triangle:?}: {r:?}");
        }
    }

    #[test]
    fn points_on_a_line_have_no_rectangle() {
        let r = smallest_rectangle(&[v(0.0, 0.0), v(1.0, 1.0), v(2.0, 2.0)]);
        assert_eq!(r, Rectangle { area: 0.0, length: 0.0, width: 0.0 });
    }

    #[test]
    fn turning_adds_the_absolute_angles() {
        assert_eq!(turning(&[v(0.0, 0.0), v(1.0, 0.0), v(2.0, 0.0), v(5.0, 0.0)]), 0.0);
        assert_eq!(turning(&[v(0.0, 0.0)]), 0.0);
        assert_eq!(turning(&[]), 0.0);
        // Left 90, then right 90: 180 in all, though the ends point the same way.
        let zigzag = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(2.0, 1.0)];
        assert!((turning(&zigzag) - 180.0).abs() < 1e-12);
        // A repeated point is skipped, a reversal turns 180.
        let back = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 0.0), v(0.0, 0.0)];
        assert!((turning(&back) - 180.0).abs() < 1e-12);
        let square = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0), v(0.0, 0.0)];
        assert!((turning(&square) - 270.0).abs() < 1e-12);
    }

    #[test]
    fn sheets_needed_rounds_up_but_never_for_rounding_noise() {
        assert_eq!(sheets_needed(0.0, 100.0, 1.0), 0);
        assert_eq!(sheets_needed(1e-3, 100.0, 1.0), 1);
        assert_eq!(sheets_needed(200.0, 100.0, 1.0), 2);
        assert_eq!(sheets_needed(200.0 * (1.0 + 1e-14), 100.0, 1.0), 2);
        assert_eq!(sheets_needed(200.1, 100.0, 1.0), 3);
        assert_eq!(sheets_needed(120.0, 100.0, DENSITY_60), 2);
        assert_eq!(sheets_needed(121.0, 100.0, DENSITY_60), 3);
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(vec![]), 0.0);
        assert_eq!(median(vec![0.3]), 0.3);
        assert_eq!(median(vec![0.9, 0.1, 0.5]), 0.5);
        assert_eq!(median(vec![0.9, 0.1, 0.5, 0.7]), 0.6);
    }

    /// A flat strip of faces (z = 0, counter-clockwise), all its connections folded, laid out
    /// as the mesh lies.
    fn flat_strip(points: &[DVec2], faces: &[Vec<u32>]) -> (Mesh, DualGraph, Strip, Vec<NetFace>) {
        let vertices = points.iter().map(|p| DVec3::new(p.x, p.y, 0.0)).collect();
        let mesh = Mesh::new_validated(vertices, faces);
        let dual = dual_graph(&mesh);
        let strip = Strip {
            faces: mesh.face_ids().collect(),
            folds: (0..dual.connections.len() as u32)
                .map(crate::stage::dual::ConnectionId)
                .collect(),
        };
        let net = mesh
            .face_ids()
            .map(|f| NetFace {
                face: f,
                points: mesh.face(f).iter().map(|&v| points[v.index()]).collect(),
                opening: None,
            })
            .collect();
        (mesh, dual, strip, net)
    }

    #[test]
    fn a_straight_zigzag_row_has_a_straight_centreline() {
        // Equilateral triangles along x, pointing up and down in turn.
        let h = 3.0_f64.sqrt() / 2.0 * 10.0;
        let mut points = Vec::new();
        for i in 0..6 {
            points.push(v(10.0 * i as f64, 0.0));
            points.push(v(10.0 * i as f64 + 5.0, h));
        }
        let faces: Vec<Vec<u32>> = (0..10u32)
            .map(|k| if k % 2 == 0 { vec![k, k + 2, k + 1] } else { vec![k, k + 1, k + 2] })
            .collect();
        let (mesh, dual, strip, net) = flat_strip(&points, &faces);
        let line = centreline(&mesh, &dual, &strip, &net);
        assert_eq!(line.len(), 9);
        assert!(line.iter().all(|p| (p.y - h / 2.0).abs() < 1e-12), "{line:?}");
        assert!(turning(&line) < 1e-9, "{}", turning(&line));
        // From one end to the other.
        assert!(
            line.windows(2).all(|w| w[1].x > w[0].x) || line.windows(2).all(|w| w[1].x < w[0].x)
        );
    }

    #[test]
    fn a_branching_strip_follows_its_longest_path() {
        // A row of three squares with a fourth on top of the first: the path of three squares
        // is the longest, and its two folds lie on one line.
        let points = [
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(2.0, 0.0),
            v(3.0, 0.0),
            v(0.0, 1.0),
            v(1.0, 1.0),
            v(2.0, 1.0),
            v(3.0, 1.0),
            v(0.0, 2.0),
            v(1.0, 2.0),
        ];
        let faces = vec![vec![0, 1, 5, 4], vec![1, 2, 6, 5], vec![2, 3, 7, 6], vec![4, 5, 9, 8]];
        let (mesh, dual, strip, net) = flat_strip(&points, &faces);
        let line = centreline(&mesh, &dual, &strip, &net);
        assert_eq!(line.len(), 3, "{line:?}");
        // The longest path runs from the top square down and along the row: from the fold at
        // (0.5, 1) to (1, 0.5), then along the row, a turn of 45°.
        assert!((turning(&line) - 45.0).abs() < 1e-9, "{line:?}");
    }
}

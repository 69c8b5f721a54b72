//! Outlines for the true-shape nester: a net's faces grown by a clearance and merged into one
//! simple polygon that contains every point within the clearance of the net, so that two
//! outlines that do not overlap keep their nets at least twice the clearance apart.
//!
//! Each face (convex) is grown by the Minkowski sum with an octagon circumscribing the disk of
//! the clearance (the hull of its corners moved by the octagon's corners); each run of
//! neighbouring grown faces whose union is convex is replaced by its hull (a straight band
//! becomes a few polygons, not hundreds); the grown faces are merged by i_overlay, which
//! computes on an integer grid, so the result is the same on every machine. Holes of the merged
//! outline are dropped (filled), which only makes it larger. The outline is then simplified by
//! moves that only grow it (dropping a dent, or replacing an edge between two corners by the
//! meeting point of its neighbours), cheapest first, within an area budget: fewer edges make
//! every collision query faster. Whether a move keeps the outline simple is checked against the
//! vertices and edges a uniform grid finds near it, so simplifying is linear in the vertices
//! (as their count per cell), not quadratic.

use std::collections::BTreeSet;

use crate::geom::orient;

use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::overlay::FloatOverlay;

use crate::geom::{DVec2, Rotation, clip_convex, convex_hull, signed_area};

/// Area the simplification may add, as a share of the outline's.
const SIMPLIFY_BUDGET: f64 = 0.01;

/// Corners of the regular octagon whose edges touch the circle of radius `r` about the origin.
fn octagon(r: f64) -> Vec<DVec2> {
    let direction = |k: u32| {
        let t = Rotation::turn(k, 8);
        DVec2::new(t.cos, t.sin)
    };
    // Two neighbouring tangent lines x·u = r and x·v = r meet at r (u + v) / (1 + u·v).
    (0..8)
        .map(|k| {
            let (u, v) = (direction(k), direction(k + 1));
            (u + v) * (r / (1.0 + u.dot(v)))
        })
        .collect()
}

/// The outline of `faces` (each convex, either orientation) grown by `clearance`:
/// counter-clockwise, simple, containing every point within `clearance` of a face. Falls back to
/// the convex hull of the grown faces when the merge does not give one connected outline.
pub(super) fn grown_outline(faces: &[Vec<DVec2>], clearance: f64) -> Vec<DVec2> {
    let octagon = octagon(clearance);
    let grown: Vec<Vec<DVec2>> = faces
        .iter()
        .map(|face| {
            let points: Vec<DVec2> =
                face.iter().flat_map(|&p| octagon.iter().map(move |&o| p + o)).collect();
            convex_hull(&points)
        })
        .collect();
    let contours: Vec<Vec<[f64; 2]>> =
        convex_runs(&grown).iter().map(|g| g.iter().map(|p| [p.x, p.y]).collect()).collect();
    let shapes =
        FloatOverlay::with_subj(&contours).overlay(OverlayRule::Subject, FillRule::NonZero);
    let hull = || convex_hull(&grown.concat());
    let [shape] = shapes.as_slice() else { return hull() };
    let Some(outer) = shape.first() else { return hull() };
    let mut outline: Vec<DVec2> = outer.iter().map(|p| DVec2::new(p[0], p[1])).collect();
    if outline.len() < 3 {
        return hull();
    }
    if signed_area(&outline) < 0.0 {
        outline.reverse();
    }
    simplify(outline, SIMPLIFY_BUDGET)
}

/// Area a run of grown faces may gain by being replaced with its hull, mm²: rounding, far
/// below anything a sheet shows.
const RUN_SLACK: f64 = 1e-6;

/// The grown faces (convex, counter-clockwise) with each run of neighbours in the list whose
/// union is convex (its hull adds at most [`RUN_SLACK`]) replaced by that hull: the faces of a
/// straight band merge into a few polygons, and the merge that follows has that many fewer
/// edges to cross. Only ever grows the union.
fn convex_runs(grown: &[Vec<DVec2>]) -> Vec<Vec<DVec2>> {
    let mut runs: Vec<Vec<DVec2>> = Vec::new();
    // The run so far and the area of the union of its faces (its hull's, up to the slack).
    let mut current: Option<(Vec<DVec2>, f64)> = None;
    for g in grown {
        let area_g = signed_area(g).abs();
        let Some((run, area)) = current.take() else {
            current = Some((g.clone(), area_g));
            continue;
        };
        let overlap = convex_overlap_area(&run, g);
        let union = area + area_g - overlap;
        let hull = convex_hull(&[run.as_slice(), g.as_slice()].concat());
        let hull_area = signed_area(&hull).abs();
        if overlap > 0.0 && hull_area - union <= RUN_SLACK {
            current = Some((hull, hull_area));
        } else {
            runs.push(run);
            current = Some((g.clone(), area_g));
        }
    }
    runs.extend(current.map(|(run, _)| run));
    runs
}

/// The area two convex counter-clockwise polygons share: `q` clipped by each edge of `p`.
fn convex_overlap_area(p: &[DVec2], q: &[DVec2]) -> f64 {
    let mut clipped = q.to_vec();
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        clipped = clip_convex(&clipped, |x| (b - a).perp_dot(x - a));
        if clipped.len() < 3 {
            return 0.0;
        }
    }
    signed_area(&clipped).abs()
}

/// Grows a simple counter-clockwise polygon into one with fewer vertices, adding at most
/// `budget` times its area; every move keeps it simple and contains the old polygon.
///
/// Each round makes the valid move that adds least (ties to the earlier vertex, a dent before
/// a corner). The moves are kept in order and only those around the last change are measured
/// again, so a round costs the validity checks it makes, not a pass over every move.
fn simplify(polygon: Vec<DVec2>, budget: f64) -> Vec<DVec2> {
    let mut allowance = signed_area(&polygon) * budget;
    if polygon.len() <= 4 {
        return polygon;
    }
    let mut ring = Ring::new(polygon);
    let mut moves = Moves::default();
    for v in 0..ring.points.len() {
        moves.measure(&ring, v);
    }
    while ring.live > 4 {
        let chosen = moves.in_order().take_while(|m| m.added <= allowance).find(|m| ring.valid(m));
        let Some(chosen) = chosen else { break };
        allowance -= chosen.added;
        for v in ring.removed(&chosen).into_iter().flatten() {
            moves.forget(&ring, v);
        }
        let changed = ring.apply(&chosen);
        // Dents look one vertex either way, corners one back and two ahead.
        let before = changed[0].expect("a move has a vertex before it");
        moves.measure_corner(&ring, ring.prev[before]);
        for v in changed.into_iter().flatten() {
            moves.measure(&ring, v);
        }
    }
    ring.polygon()
}

/// The moves of a [`Ring`], per vertex and in the order they are tried.
#[derive(Default)]
struct Moves {
    dents: Vec<Option<Move>>,
    corners: Vec<Option<Move>>,
    /// (added area as ordered bits, rank, kind, vertex) of every move.
    order: BTreeSet<(i64, usize, Kind, usize)>,
}

impl Moves {
    /// Measures both moves of vertex `v` again.
    fn measure(&mut self, ring: &Ring, v: usize) {
        self.measure_dent(ring, v);
        self.measure_corner(ring, v);
    }

    fn measure_dent(&mut self, ring: &Ring, v: usize) {
        let m = ring.dent(v);
        self.replace(ring, v, Kind::Dent, m);
    }

    fn measure_corner(&mut self, ring: &Ring, v: usize) {
        let m = ring.corner(v);
        self.replace(ring, v, Kind::Corner, m);
    }

    /// Drops the moves of a vertex about to be removed.
    fn forget(&mut self, ring: &Ring, v: usize) {
        self.replace(ring, v, Kind::Dent, None);
        self.replace(ring, v, Kind::Corner, None);
    }

    fn replace(&mut self, ring: &Ring, v: usize, kind: Kind, m: Option<Move>) {
        let slots = match kind {
            Kind::Dent => &mut self.dents,
            Kind::Corner => &mut self.corners,
        };
        if slots.len() <= v {
            slots.resize(v + 1, None);
        }
        let key = |m: &Move| (ordered(m.added), ring.rank[v], kind, v);
        if let Some(old) = slots[v].take() {
            self.order.remove(&key(&old));
        }
        if let Some(m) = m {
            self.order.insert(key(&m));
            slots[v] = Some(m);
        }
    }

    /// Every move, least added area first.
    fn in_order(&self) -> impl Iterator<Item = Move> + '_ {
        self.order.iter().map(|&(_, _, kind, v)| match kind {
            Kind::Dent => self.dents[v].expect("ordered moves are measured"),
            Kind::Corner => self.corners[v].expect("ordered moves are measured"),
        })
    }
}

/// `x` as an integer with the order of [`f64::total_cmp`].
fn ordered(x: f64) -> i64 {
    let bits = x.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

/// A move that grows a counter-clockwise polygon: the vertex `first` (a dent) or the vertices
/// `first` and the one after it (a corner) replaced by `point` (or by nothing), adding the
/// triangle between them.
#[derive(Clone, Copy, Debug)]
struct Move {
    first: usize,
    kind: Kind,
    point: Option<DVec2>,
    added: f64,
}

/// The two kinds of move; at equal added area and position a dent is tried first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Dent,
    Corner,
}

/// A polygon being simplified: its vertices as a doubly linked ring, so a move changes only its
/// neighbourhood. `rank` orders the vertices as the polygon lists them (a corner's new point
/// takes the place, and the rank, of the first vertex it replaces), which is how moves of
/// equal area are ordered.
struct Ring {
    points: Vec<DVec2>,
    next: Vec<usize>,
    prev: Vec<usize>,
    rank: Vec<usize>,
    alive: Vec<bool>,
    live: usize,
    index: Index,
}

impl Ring {
    fn new(polygon: Vec<DVec2>) -> Ring {
        let n = polygon.len();
        let mut ring = Ring {
            index: Index::over(&polygon),
            points: polygon,
            next: (0..n).map(|i| (i + 1) % n).collect(),
            prev: (0..n).map(|i| (i + n - 1) % n).collect(),
            rank: (0..n).collect(),
            alive: vec![true; n],
            live: n,
        };
        for v in 0..n {
            ring.index.add_vertex(v, ring.points[v]);
            ring.index.add_edge(v, ring.points[v], ring.points[ring.next[v]]);
        }
        ring
    }

    /// The live vertices, in no particular order.
    fn vertices(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.points.len()).filter(|&v| self.alive[v])
    }

    /// Dropping vertex `v` where the outline turns right or goes straight (a dent): the polygon
    /// gains the triangle of `v` and its neighbours.
    fn dent(&self, v: usize) -> Option<Move> {
        let (a, p, b) = (self.points[self.prev[v]], self.points[v], self.points[self.next[v]]);
        let turn = orient(a, p, b);
        (turn <= 0.0).then_some(Move {
            first: v,
            kind: Kind::Dent,
            point: None,
            added: -turn / 2.0,
        })
    }

    /// Replacing the edge from vertex `v` to the next, both corners (left turns), by the point
    /// where the edges before and after it meet when extended: the polygon gains the triangle
    /// of the edge and that point.
    fn corner(&self, v: usize) -> Option<Move> {
        let w = self.next[v];
        let (a, p, q, b) =
            (self.points[self.prev[v]], self.points[v], self.points[w], self.points[self.next[w]]);
        if orient(a, p, q) <= 0.0 || orient(p, q, b) <= 0.0 {
            return None;
        }
        // p + s (p − a) = q + t (q − b) with s, t > 0: the extensions meet beyond both corners.
        let d1 = p - a;
        let d2 = q - b;
        let denominator = d1.perp_dot(d2);
        if denominator == 0.0 {
            return None;
        }
        let s = (q - p).perp_dot(d2) / denominator;
        let t = (q - p).perp_dot(d1) / denominator;
        if !(s > 0.0 && t > 0.0) {
            return None;
        }
        let point = p + d1 * s;
        let added = orient(p, point, q).abs() / 2.0;
        Some(Move { first: v, kind: Kind::Corner, point: Some(point), added })
    }

    /// The vertices a move removes.
    fn removed(&self, m: &Move) -> [Option<usize>; 2] {
        match m.kind {
            Kind::Dent => [Some(m.first), None],
            Kind::Corner => [Some(m.first), Some(self.next[m.first])],
        }
    }

    /// Whether the move keeps the polygon simple: the triangle it adds holds no other vertex,
    /// and its new edges cross no other edge. Only the vertices and edges the index finds near
    /// the move are read (a pass over all of them makes simplifying quadratic in the vertices).
    fn valid(&self, m: &Move) -> bool {
        let (region, path) = self.shape_of(m);
        let ((lo, hi), (path_lo, path_hi)) = (bounds(&region), bounds(&path));
        let vertices = self.index.near(lo, hi, Slot::Vertex);
        let edges = self.index.near(path_lo, path_hi, Slot::Edge);
        self.valid_among(m, (region, path), vertices, edges)
    }

    /// The region a move adds (counter-clockwise) and the path that replaces the removed
    /// vertices.
    fn shape_of(&self, m: &Move) -> ([DVec2; 3], Vec<DVec2>) {
        let before = self.prev[m.first];
        let last = self.removed(m)[1].unwrap_or(m.first);
        let after = self.next[last];
        let (a, b) = (self.points[before], self.points[after]);
        let mut new_path = vec![a];
        new_path.extend(m.point);
        new_path.push(b);
        // The region added: the dent's triangle, or the corner's.
        let region = match m.point {
            None => [a, self.points[m.first], b],
            Some(x) => [self.points[m.first], x, self.points[last]],
        };
        let region_ccw =
            if signed_area(&region) < 0.0 { [region[2], region[1], region[0]] } else { region };
        (region_ccw, new_path)
    }

    /// [`Ring::valid`] of the move's region and path ([`Ring::shape_of`]), reading the vertices
    /// `vertices` (a superset of the live ones in the region's bounds) and the edges starting at
    /// `edges` (a superset of the live ones whose bounds meet the new path's); either may repeat
    /// or name dead vertices.
    fn valid_among(
        &self,
        m: &Move,
        (region_ccw, new_path): ([DVec2; 3], Vec<DVec2>),
        vertices: impl Iterator<Item = usize>,
        edges: impl Iterator<Item = usize>,
    ) -> bool {
        let before = self.prev[m.first];
        let last = self.removed(m)[1].unwrap_or(m.first);
        let after = self.next[last];
        let touched = [before, m.first, last, after];
        // Bounding boxes first: a point outside the region's cannot be in it or on it, an edge
        // whose box misses the new path's cannot meet it (exactly so, in floating point too).
        let (lo, hi) = bounds(&region_ccw);
        let outside =
            |p: DVec2, lo: DVec2, hi: DVec2| p.x < lo.x || p.x > hi.x || p.y < lo.y || p.y > hi.y;
        for j in vertices.filter(|&j| self.alive[j]) {
            let p = self.points[j];
            if !outside(p, lo, hi) && !touched.contains(&j) && inside_or_on(&region_ccw, p) {
                return false;
            }
        }
        let (path_lo, path_hi) = bounds(&new_path);
        for j in edges.filter(|&j| self.alive[j]) {
            let k = self.next[j];
            let (p, q) = (self.points[j], self.points[k]);
            let apart = p.x.max(q.x) < path_lo.x
                || p.x.min(q.x) > path_hi.x
                || p.y.max(q.y) < path_lo.y
                || p.y.min(q.y) > path_hi.y;
            if apart || (touched.contains(&j) && touched.contains(&k)) {
                continue;
            }
            for pair in new_path.windows(2) {
                if segments_cross(pair[0], pair[1], self.points[j], self.points[k]) {
                    return false;
                }
            }
        }
        true
    }

    /// Makes the move; returns the vertices whose neighbours changed: the one before, the new
    /// point (a corner's), the one after.
    fn apply(&mut self, m: &Move) -> [Option<usize>; 3] {
        let [first, second] = self.removed(m);
        let first = first.expect("a move removes a vertex");
        let last = second.unwrap_or(first);
        let (before, after) = (self.prev[first], self.next[last]);
        for v in [Some(first), second].into_iter().flatten() {
            self.alive[v] = false;
            self.live -= 1;
        }
        let middle = m.point.map(|point| {
            let x = self.points.len();
            self.points.push(point);
            self.rank.push(self.rank[first]);
            self.alive.push(true);
            self.live += 1;
            self.next.push(after);
            self.prev.push(before);
            x
        });
        let (left, right) = middle.map_or((after, before), |x| (x, x));
        self.next[before] = left;
        self.prev[after] = right;
        // The index learns the new point and the edges that start at `before` and at it.
        if let Some(x) = middle {
            self.index.add_vertex(x, self.points[x]);
            self.index.add_edge(x, self.points[x], self.points[after]);
        }
        self.index.add_edge(before, self.points[before], self.points[left]);
        [Some(before), middle, Some(after)]
    }

    /// The polygon, from its vertex of least rank.
    fn polygon(&self) -> Vec<DVec2> {
        let Some(start) = self.vertices().min_by_key(|&v| self.rank[v]) else { return Vec::new() };
        let mut polygon = Vec::with_capacity(self.live);
        let mut v = start;
        loop {
            polygon.push(self.points[v]);
            v = self.next[v];
            if v == start {
                return polygon;
            }
        }
    }
}

/// The least and greatest coordinates of some points.
fn bounds(points: &[DVec2]) -> (DVec2, DVec2) {
    points
        .iter()
        .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)))
}

/// A uniform grid over a ring's first bounds, about a few vertices a cell, for the vertices
/// and edges near a move: each vertex is listed in its cell, each edge (by the vertex it
/// starts at) in every cell its bounds meet, when it is made. Points beyond the grid count in
/// its border cells, so a box always finds what lies in it. Lists are only ever added to:
/// entries for dead vertices or for an edge since replaced are read and passed over.
struct Index {
    origin: DVec2,
    cell: f64,
    columns: usize,
    rows: usize,
    vertices: Vec<Vec<u32>>,
    edges: Vec<Vec<u32>>,
}

/// Which lists of an [`Index`] a query reads.
#[derive(Clone, Copy)]
enum Slot {
    Vertex,
    Edge,
}

/// Cells an [`Index`] has at most per vertex of its ring.
const CELLS_PER_VERTEX: f64 = 4.0;

impl Index {
    fn over(polygon: &[DVec2]) -> Index {
        let (lo, hi) = bounds(polygon);
        let n = polygon.len().max(1) as f64;
        let size = (hi - lo).max(DVec2::ZERO);
        let perimeter: f64 =
            (0..polygon.len()).map(|i| polygon[i].distance(polygon[(i + 1) % polygon.len()])).sum();
        // Cells about two edges long, fewer if the bounds are large for the ring (a thin band
        // lying diagonally).
        let mut cell = 2.0 * perimeter / n;
        let most = CELLS_PER_VERTEX * n + 16.0;
        if (size.x / cell + 1.0) * (size.y / cell + 1.0) > most {
            cell = (size.x * size.y / most).sqrt().max(size.x.max(size.y) / most);
        }
        if !(cell.is_finite() && cell > 0.0) {
            cell = 1.0;
        }
        let columns = ((size.x / cell) as usize + 1).min(most as usize);
        let rows = ((size.y / cell) as usize + 1).min(most as usize);
        Index {
            origin: lo,
            cell,
            columns,
            rows,
            vertices: vec![Vec::new(); columns * rows],
            edges: vec![Vec::new(); columns * rows],
        }
    }

    /// The cell of a point, clamped to the grid.
    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let at = |x: f64, n: usize| {
            let k = (x / self.cell).floor();
            if k.is_nan() || k < 0.0 { 0 } else { (k as usize).min(n - 1) }
        };
        let d = p - self.origin;
        (at(d.x, self.columns), at(d.y, self.rows))
    }

    /// The cells the box from `lo` to `hi` meets (the iterator holds no borrow of the index).
    fn cells(&self, lo: DVec2, hi: DVec2) -> impl Iterator<Item = usize> + use<> {
        let ((x0, y0), (x1, y1)) = (self.cell_of(lo), self.cell_of(hi));
        let columns = self.columns;
        (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| y * columns + x))
    }

    fn add_vertex(&mut self, v: usize, p: DVec2) {
        let (x, y) = self.cell_of(p);
        self.vertices[y * self.columns + x].push(v as u32);
    }

    fn add_edge(&mut self, v: usize, p: DVec2, q: DVec2) {
        for c in self.cells(p.min(q), p.max(q)) {
            self.edges[c].push(v as u32);
        }
    }

    /// The vertices (or edges) listed in the cells the box from `lo` to `hi` meets.
    fn near(&self, lo: DVec2, hi: DVec2, slot: Slot) -> impl Iterator<Item = usize> + '_ {
        let lists = match slot {
            Slot::Vertex => &self.vertices,
            Slot::Edge => &self.edges,
        };
        self.cells(lo, hi).flat_map(move |c| lists[c].iter().map(|&v| v as usize))
    }
}

/// Whether `p` is inside or on the boundary of a counter-clockwise triangle.
fn inside_or_on(polygon: &[DVec2], p: DVec2) -> bool {
    let n = polygon.len();
    (0..n).all(|i| orient(polygon[i], polygon[(i + 1) % n], p) >= 0.0)
}

/// Whether two segments share a point other than a common endpoint.
fn segments_cross(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let shared = [a, b].iter().filter(|p| **p == c || **p == d).count();
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    if shared > 0 {
        // Neighbours in the path: only overlapping along a line counts.
        return o1 == 0.0 && o2 == 0.0 && shared == 1 && {
            let (p, q) = if a == c || a == d { (a, b) } else { (b, a) };
            let other = if c == p { d } else { c };
            (q - p).dot(other - p) > 0.0
        };
    }
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (o1 == 0.0 && on(a, b, c))
        || (o2 == 0.0 && on(a, b, d))
        || (o3 == 0.0 && on(c, d, a))
        || (o4 == 0.0 && on(c, d, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::boundary_distance;

    #[test]
    fn the_octagon_contains_its_circle() {
        let r = 1.5;
        let octagon = octagon(r);
        assert!(signed_area(&octagon) > 0.0);
        for i in 0..8 {
            let (a, b) = (octagon[i], octagon[(i + 1) % 8]);
            // Each edge touches the circle: its distance from the centre is r.
            let d = boundary_distance(&[DVec2::ZERO], &[a, b]);
            assert!((d - r).abs() < 1e-12, "{d}");
        }
    }

    #[test]
    fn a_straight_band_merges_into_one_run_and_a_bend_does_not() {
        let square = |x: f64, y: f64| {
            vec![
                DVec2::new(x, y),
                DVec2::new(x + 1.0, y),
                DVec2::new(x + 1.0, y + 1.0),
                DVec2::new(x, y + 1.0),
            ]
        };
        // Ten squares overlapping by a tenth in a row: one convex run, of their union's area.
        let band: Vec<Vec<DVec2>> = (0..10).map(|k| square(0.9 * k as f64, 0.0)).collect();
        let runs = convex_runs(&band);
        assert_eq!(runs.len(), 1);
        let union = 0.9 * 9.0 + 1.0;
        assert!((signed_area(&runs[0]) - union).abs() < 1e-9, "{}", signed_area(&runs[0]));
        // On round a corner: the squares after it start another run, and every square lies in
        // the run that took it.
        let mut bent = band.clone();
        bent.extend((1..6).map(|k| square(8.1, 0.9 * k as f64)));
        let runs = convex_runs(&bent);
        assert_eq!(runs.len(), 2, "{runs:?}");
        assert!(bent[..10].iter().all(|q| q.iter().all(|&p| inside_or_on(&runs[0], p))));
        assert!(bent[10..].iter().all(|q| q.iter().all(|&p| inside_or_on(&runs[1], p))));
        // Faces that do not touch stay apart, even in a line.
        let apart = vec![square(0.0, 0.0), square(2.0, 0.0)];
        assert_eq!(convex_runs(&apart), apart);
    }

    #[test]
    fn overlap_of_convex_polygons_is_their_common_area() {
        let rect = |x0: f64, y0: f64, x1: f64, y1: f64| {
            vec![DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)]
        };
        let a = rect(0.0, 0.0, 2.0, 2.0);
        assert!((convex_overlap_area(&a, &rect(1.0, 1.0, 3.0, 4.0)) - 1.0).abs() < 1e-12);
        assert!((convex_overlap_area(&a, &rect(0.5, -1.0, 1.5, 5.0)) - 2.0).abs() < 1e-12);
        assert_eq!(convex_overlap_area(&a, &rect(3.0, 0.0, 4.0, 1.0)), 0.0);
        let diamond = vec![
            DVec2::new(1.0, -1.0),
            DVec2::new(3.0, 1.0),
            DVec2::new(1.0, 3.0),
            DVec2::new(-1.0, 1.0),
        ];
        assert!((convex_overlap_area(&a, &diamond) - 4.0).abs() < 1e-12);
    }

    /// Whether `inner` lies inside `outer` (both counter-clockwise, simple): every vertex of
    /// one inside or on the other or its edges never cross, tested by sampling the inner
    /// boundary.
    fn contains(outer: &[DVec2], inner: &[DVec2]) -> bool {
        let winding = |p: DVec2| {
            let n = outer.len();
            let mut w = 0;
            for i in 0..n {
                let (a, b) = (outer[i], outer[(i + 1) % n]);
                if a.y <= p.y && b.y > p.y && orient(a, b, p) > 0.0 {
                    w += 1;
                } else if a.y > p.y && b.y <= p.y && orient(a, b, p) < 0.0 {
                    w -= 1;
                }
            }
            w
        };
        let n = inner.len();
        (0..n).all(|i| {
            (0..=10).all(|k| {
                let p = inner[i].lerp(inner[(i + 1) % n], k as f64 / 10.0);
                winding(p) != 0 || boundary_distance(&[p], outer) < 1e-9
            })
        })
    }

    #[test]
    fn simplification_only_grows_and_keeps_the_budget() {
        // A wavy band: many dents and corners.
        let wiggle = |k: usize, m: usize| ((k * m) % 5) as f64 * 0.1;
        let mut band: Vec<DVec2> =
            (0..=40).map(|k| DVec2::new(k as f64 * 5.0, wiggle(k, 3))).collect();
        band.extend((0..=40).rev().map(|k| DVec2::new(k as f64 * 5.0, 10.0 + wiggle(k, 7))));
        assert!(signed_area(&band) > 0.0);
        for (budget, most) in [(0.01, band.len() - 10), (0.2, band.len() / 4)] {
            let simple = simplify(band.clone(), budget);
            assert!(simple.len() <= most, "{} of {}", simple.len(), band.len());
            assert!(signed_area(&simple) <= signed_area(&band) * (1.0 + budget) + 1e-9);
            assert!(contains(&simple, &band));
        }
        // No budget: only collinear points may go.
        let square = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(5.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 10.0),
            DVec2::new(0.0, 10.0),
        ];
        assert_eq!(simplify(square, 0.0).len(), 4);
    }

    /// [`simplify`] as it reads, without its bookkeeping: every round measures every move of
    /// the polygon afresh and makes the first valid one in order.
    fn simplify_by_full_scan(polygon: Vec<DVec2>, budget: f64) -> Vec<DVec2> {
        simplify_by_full_scan_seeing(polygon, budget, |_, _| {})
    }

    /// [`simplify_by_full_scan`], showing `round` the ring and its moves at every round.
    fn simplify_by_full_scan_seeing(
        polygon: Vec<DVec2>,
        budget: f64,
        mut round: impl FnMut(&Ring, &[Move]),
    ) -> Vec<DVec2> {
        let mut allowance = signed_area(&polygon) * budget;
        if polygon.len() <= 4 {
            return polygon;
        }
        let mut ring = Ring::new(polygon);
        while ring.live > 4 {
            let moves = every_move(&ring);
            round(&ring, &moves);
            let chosen = moves
                .into_iter()
                .take_while(|m| m.added <= allowance)
                .find(|m| valid_by_scan(&ring, m));
            let Some(chosen) = chosen else { break };
            allowance -= chosen.added;
            ring.apply(&chosen);
        }
        ring.polygon()
    }

    /// Every move of the ring, measured afresh, in the order they are tried.
    fn every_move(ring: &Ring) -> Vec<Move> {
        let mut moves: Vec<Move> = ring.vertices().filter_map(|v| ring.dent(v)).collect();
        moves.extend(ring.vertices().filter_map(|v| ring.corner(v)));
        moves.sort_by_key(|m| (ordered(m.added), ring.rank[m.first], m.kind));
        moves
    }

    /// A star-shaped polygon (simple, counter-clockwise) with these radii at equal angles,
    /// snapped to `1 / snap` (snapped radii make collinear runs and equal areas: the ties of
    /// the order) and stretched along x.
    fn star(radii: &[f64], snap: u32, stretch: f64) -> Vec<DVec2> {
        let n = radii.len() as u32;
        (0..n)
            .zip(radii)
            .map(|(k, &r)| {
                let r = if snap > 0 { (r * f64::from(snap)).round() / f64::from(snap) } else { r };
                let t = Rotation::turn(k, n);
                DVec2::new(r * t.cos * stretch, r * t.sin)
            })
            .collect()
    }

    /// [`Ring::valid`] reading every live vertex and edge, as it did before the index.
    fn valid_by_scan(ring: &Ring, m: &Move) -> bool {
        ring.valid_among(m, ring.shape_of(m), ring.vertices(), ring.vertices())
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 128,
            rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x0c7a_9012),
            failure_persistence: None,
            ..proptest::test_runner::Config::default()
        })]

        /// On random star-shaped polygons (simple, counter-clockwise), the simplification that
        /// measures only the moves a change touches makes the same moves as measuring all of
        /// them every round, only grows the polygon and keeps to its budget.
        #[test]
        fn simplifying_by_local_updates_equals_the_full_scan(
            radii in proptest::collection::vec(5.0f64..10.0, 5..80),
            snap in 0u32..3,
            budget in 0.0f64..0.3,
        ) {
            let polygon = star(&radii, snap, 1.0);
            let simple = simplify(polygon.clone(), budget);
            proptest::prop_assert_eq!(&simple, &simplify_by_full_scan(polygon.clone(), budget));
            proptest::prop_assert!(
                signed_area(&simple) <= signed_area(&polygon) * (1.0 + budget) + 1e-9
            );
            proptest::prop_assert!(contains(&simple, &polygon));
        }

        /// Through a whole simplification of random star-shaped polygons (some long and thin,
        /// so the grid is coarse for them), the index's check of every move tried, valid or
        /// not, answers as the check that reads every vertex and edge.
        #[test]
        fn the_index_finds_what_a_full_scan_finds(
            radii in proptest::collection::vec(0.5f64..10.0, 5..120),
            snap in 0u32..3,
            stretch in 1.0f64..40.0,
            budget in 0.0f64..0.3,
        ) {
            let polygon = star(&radii, snap, stretch);
            simplify_by_full_scan_seeing(polygon, budget, |ring, moves| {
                for m in moves {
                    assert_eq!(ring.valid(m), valid_by_scan(ring, m), "{m:?}");
                }
                // Every live vertex is listed in its cell, every live edge in all its cells.
                let index = &ring.index;
                for v in ring.vertices() {
                    let (p, q) = (ring.points[v], ring.points[ring.next[v]]);
                    let (x, y) = index.cell_of(p);
                    assert!(index.vertices[y * index.columns + x].contains(&(v as u32)));
                    for c in index.cells(p.min(q), p.max(q)) {
                        assert!(index.edges[c].contains(&(v as u32)), "edge {v} in cell {c}");
                    }
                }
            });
        }
    }

    #[test]
    fn two_squares_merge_into_one_outline_around_both() {
        let square = |x: f64| {
            vec![
                DVec2::new(x, 0.0),
                DVec2::new(x + 10.0, 0.0),
                DVec2::new(x + 10.0, 10.0),
                DVec2::new(x, 10.0),
            ]
        };
        let faces = vec![square(0.0), square(10.0)];
        let outline = grown_outline(&faces, 1.0);
        assert!(signed_area(&outline) > 0.0);
        // The 22 × 12 rectangle, its corners cut by the octagon or (simplified) not, and every
        // face corner at least the clearance inside it.
        let area = signed_area(&outline);
        assert!(area > 22.0 * 12.0 - 4.0 && area <= 22.0 * 12.0 + 1e-9, "{area}");
        for p in faces.concat() {
            assert!(boundary_distance(&[p], &outline) >= 1.0 - 1e-6);
        }
    }
}

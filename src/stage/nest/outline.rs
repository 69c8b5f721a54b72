//! Outlines for the true-shape nester: a net's faces grown by a clearance and merged into one
//! simple polygon that contains every point within the clearance of the net, so that two
//! outlines that do not overlap keep their nets at least twice the clearance apart.
//!
//! Each face (convex) is grown by the Minkowski sum with an octagon circumscribing the disk of
//! the clearance (the hull of its corners moved by the octagon's corners); the grown faces are
//! merged by i_overlay, which computes on an integer grid, so the result is the same on every
//! machine. Holes of the merged outline are dropped (filled), which only makes it larger. The
//! outline is then simplified by moves that only grow it (dropping a dent, or replacing an edge
//! between two corners by the meeting point of its neighbours), cheapest first, within an area
//! budget: fewer edges make every collision query faster.

use crate::geom::orient;

use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::overlay::FloatOverlay;

use crate::geom::{DVec2, Rotation, convex_hull, signed_area};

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
        grown.iter().map(|g| g.iter().map(|p| [p.x, p.y]).collect()).collect();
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

/// A move that grows a counter-clockwise polygon: the vertices `first..=last` (cyclic indices,
/// one or two of them) replaced by `point` (or by nothing), adding the triangle between them.
#[derive(Clone, Copy, Debug)]
struct Move {
    first: usize,
    count: usize,
    point: Option<DVec2>,
    added: f64,
}

/// Grows a simple counter-clockwise polygon into one with fewer vertices, adding at most
/// `budget` times its area; every move keeps it simple and contains the old polygon.
fn simplify(mut polygon: Vec<DVec2>, budget: f64) -> Vec<DVec2> {
    let mut allowance = signed_area(&polygon) * budget;
    loop {
        let n = polygon.len();
        if n <= 4 {
            return polygon;
        }
        let mut moves: Vec<Move> = (0..n).filter_map(|i| dent(&polygon, i)).collect();
        moves.extend((0..n).filter_map(|i| corner(&polygon, i)));
        moves.sort_by(|a, b| a.added.total_cmp(&b.added).then(a.first.cmp(&b.first)));
        let Some(chosen) =
            moves.into_iter().take_while(|m| m.added <= allowance).find(|m| valid(&polygon, m))
        else {
            return polygon;
        };
        allowance -= chosen.added;
        polygon = apply(&polygon, &chosen);
    }
}

/// Dropping vertex `i` where the outline turns right or goes straight (a dent): the polygon
/// gains the triangle of `i` and its neighbours.
fn dent(polygon: &[DVec2], i: usize) -> Option<Move> {
    let n = polygon.len();
    let (a, v, b) = (polygon[(i + n - 1) % n], polygon[i], polygon[(i + 1) % n]);
    let turn = orient(a, v, b);
    (turn <= 0.0).then_some(Move { first: i, count: 1, point: None, added: -turn / 2.0 })
}

/// Replacing the edge from vertex `i` to `i + 1`, both corners (left turns), by the point where
/// the edges before and after it meet when extended: the polygon gains the triangle of the
/// edge and that point.
fn corner(polygon: &[DVec2], i: usize) -> Option<Move> {
    let n = polygon.len();
    let (a, v, w, b) =
        (polygon[(i + n - 1) % n], polygon[i], polygon[(i + 1) % n], polygon[(i + 2) % n]);
    if orient(a, v, w) <= 0.0 || orient(v, w, b) <= 0.0 {
        return None;
    }
    // v + s (v − a) = w + t (w − b) with s, t > 0: the extensions meet beyond both corners.
    let d1 = v - a;
    let d2 = w - b;
    let denominator = d1.perp_dot(d2);
    if denominator == 0.0 {
        return None;
    }
    let s = (w - v).perp_dot(d2) / denominator;
    let t = (w - v).perp_dot(d1) / denominator;
    if !(s > 0.0 && t > 0.0) {
        return None;
    }
    let point = v + d1 * s;
    let added = orient(v, point, w).abs() / 2.0;
    Some(Move { first: i, count: 2, point: Some(point), added })
}

/// Whether the move keeps the polygon simple: the triangle it adds holds no other vertex, and
/// its new edges cross no other edge.
fn valid(polygon: &[DVec2], m: &Move) -> bool {
    let n = polygon.len();
    let before = (m.first + n - 1) % n;
    let after = (m.first + m.count) % n;
    let (a, b) = (polygon[before], polygon[after]);
    let mut new_path = vec![a];
    new_path.extend(m.point);
    new_path.push(b);
    // The region added: the dent's triangle, or the corner's.
    let region = match m.point {
        None => [a, polygon[m.first], b],
        Some(x) => [polygon[m.first], x, polygon[(m.first + 1) % n]],
    };
    let region_ccw =
        if signed_area(&region) < 0.0 { [region[2], region[1], region[0]] } else { region };
    let touched: Vec<usize> = (0..=m.count + 1).map(|k| (before + k) % n).collect();
    for (j, &p) in polygon.iter().enumerate() {
        if !touched.contains(&j) && inside_or_on(&region_ccw, p) {
            return false;
        }
    }
    for j in 0..n {
        let k = (j + 1) % n;
        if touched.contains(&j) && touched.contains(&k) {
            continue;
        }
        for pair in new_path.windows(2) {
            if segments_cross(pair[0], pair[1], polygon[j], polygon[k]) {
                return false;
            }
        }
    }
    true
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

/// The polygon after the move.
fn apply(polygon: &[DVec2], m: &Move) -> Vec<DVec2> {
    let n = polygon.len();
    let removed: Vec<usize> = (0..m.count).map(|k| (m.first + k) % n).collect();
    let mut result = Vec::with_capacity(n);
    for (j, &p) in polygon.iter().enumerate() {
        if j == m.first {
            result.extend(m.point);
        }
        if !removed.contains(&j) {
            result.push(p);
        }
    }
    result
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

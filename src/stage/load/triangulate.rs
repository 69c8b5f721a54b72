//! Ear clipping of one polygon face into triangles, for the repair step of `load`
//! (`repair.rs`): faces that are not planar, concave n-gons, and n-gons whose outline runs out
//! to a hole and back along a *bridge* edge (a weakly simple polygon: it passes through the two
//! ends of the bridge twice, but never crosses itself).
//!
//! Our own rather than the `earcut` crate, for three reasons: every corner must survive (earcut
//! drops corners on a straight edge, which would leave the neighbouring face's edge without its
//! partner); the choice of ear must not depend on a float hash (earcut's z-order cells), so the
//! same face splits the same way everywhere; and the sign of every test is exact (Shewchuk's
//! predicates, `geom::orient`), which the bridge's coincident corners need.
//!
//! The polygon is projected along its dominant normal axis (no rounding: two coordinates are
//! kept as they are). It must be weakly simple there: no two edges cross or touch except at
//! corners they share by position; otherwise it overlaps itself and no split is offered. Each
//! step clips the ear with the shortest diagonal in 3D (fat triangles, and of a warped quad the
//! diagonal across its fold), ties to the lowest corner, so the result depends only on the
//! polygon. The triangles' projected areas must add up to the polygon's; they do whenever every
//! ear is strictly convex, which the ear test demands, and the sum is checked all the same.

use glam::{DVec2, DVec3};

use crate::geom::orient;

/// A polygon larger than this is not split (the clipping is quadratic in the corners).
pub(super) const MAX_CORNERS: usize = 10_000;

/// Splits the polygon with corners `points` (welded vertex ids `ids`, equal ids meaning the
/// same point) seen along `normal` (Newell's, so the polygon runs counter-clockwise around it)
/// into triangles, as corner indices counter-clockwise around `normal`. `None` when it
/// overlaps itself, is too large, or cannot be split into triangles of positive area.
pub(super) fn triangulate(points: &[DVec3], ids: &[u32], normal: DVec3) -> Option<Vec<[usize; 3]>> {
    let n = points.len();
    if !(3..=MAX_CORNERS).contains(&n) || ids.len() != n {
        return None;
    }
    let flat = project(points, normal);
    if !weakly_simple(&flat, ids) {
        return None;
    }
    let mut clipper = Clipper {
        flat: &flat,
        ids,
        next: (1..=n).map(|i| i % n).collect(),
        prev: (0..n).map(|i| (i + n - 1) % n).collect(),
        ear: vec![false; n],
    };
    for i in 0..n {
        clipper.ear[i] = clipper.is_ear(i);
    }
    let mut triangles = Vec::with_capacity(n - 2);
    let mut remaining = n;
    let mut alive: Vec<bool> = vec![true; n];
    while remaining > 3 {
        // The ear with the shortest diagonal, the lowest corner on ties.
        let mut best: Option<(f64, usize)> = None;
        for i in (0..n).filter(|&i| alive[i] && clipper.ear[i]) {
            let length = points[clipper.prev[i]].distance_squared(points[clipper.next[i]]);
            if best.is_none_or(|(l, _)| length < l) {
                best = Some((length, i));
            }
        }
        let (_, tip) = best?;
        let (a, c) = (clipper.prev[tip], clipper.next[tip]);
        triangles.push([a, tip, c]);
        alive[tip] = false;
        clipper.next[a] = c;
        clipper.prev[c] = a;
        remaining -= 1;
        clipper.ear[a] = clipper.is_ear(a);
        clipper.ear[c] = clipper.is_ear(c);
    }
    let tip = (0..n).find(|&i| alive[i])?;
    let last = [clipper.prev[tip], tip, clipper.next[tip]];
    if orient(flat[last[0]], flat[last[1]], flat[last[2]]) <= 0.0 {
        return None;
    }
    triangles.push(last);
    let area: f64 = triangles.iter().map(|t| triangle_area(&flat, *t)).sum();
    let polygon = crate::geom::signed_area(&flat);
    ((area - polygon).abs() <= 1e-9 * polygon.abs()).then_some(triangles)
}

/// The polygon's corners with the coordinate along the normal's largest component dropped,
/// the other two ordered so that the polygon runs counter-clockwise.
fn project(points: &[DVec3], normal: DVec3) -> Vec<DVec2> {
    let a = normal.abs();
    let pick: fn(DVec3) -> DVec2 = if a.z >= a.x && a.z >= a.y {
        if normal.z > 0.0 { |p| DVec2::new(p.x, p.y) } else { |p| DVec2::new(p.y, p.x) }
    } else if a.x >= a.y {
        if normal.x > 0.0 { |p| DVec2::new(p.y, p.z) } else { |p| DVec2::new(p.z, p.y) }
    } else if normal.y > 0.0 {
        |p| DVec2::new(p.z, p.x)
    } else {
        |p| DVec2::new(p.x, p.z)
    };
    points.iter().map(|&p| pick(p)).collect()
}

fn triangle_area(flat: &[DVec2], [a, b, c]: [usize; 3]) -> f64 {
    orient(flat[a], flat[b], flat[c]) / 2.0
}

/// Whether `p` lies on the closed segment `a b`, given that the three are collinear.
fn within(a: DVec2, b: DVec2, p: DVec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// No two edges cross, and where an edge touches another edge or corner, it is at a corner the
/// two share by position (a bridge's ends); edges that run along each other must be the same
/// two points (the bridge itself, walked both ways).
fn weakly_simple(flat: &[DVec2], ids: &[u32]) -> bool {
    let n = flat.len();
    for i in 0..n {
        let (i1, i2) = (i, (i + 1) % n);
        for j in i + 1..n {
            let (j1, j2) = (j, (j + 1) % n);
            let adjacent = i2 == j1 || j2 == i1;
            let (p1, p2, q1, q2) = (flat[i1], flat[i2], flat[j1], flat[j2]);
            let d1 = orient(q1, q2, p1);
            let d2 = orient(q1, q2, p2);
            let d3 = orient(p1, p2, q1);
            let d4 = orient(p1, p2, q2);
            let opposite = |x: f64, y: f64| (x > 0.0 && y < 0.0) || (x < 0.0 && y > 0.0);
            if opposite(d1, d2) && opposite(d3, d4) {
                return false;
            }
            // A corner on the other edge is fine only where it is one of that edge's ends.
            let shares = |k: usize, e1: usize, e2: usize| ids[k] == ids[e1] || ids[k] == ids[e2];
            let touches = [
                (d1 == 0.0 && within(q1, q2, p1), i1, j1, j2),
                (d2 == 0.0 && within(q1, q2, p2), i2, j1, j2),
                (d3 == 0.0 && within(p1, p2, q1), j1, i1, i2),
                (d4 == 0.0 && within(p1, p2, q2), j2, i1, i2),
            ];
            for (touch, k, e1, e2) in touches {
                if touch && !shares(k, e1, e2) {
                    return false;
                }
            }
            if adjacent {
                // Consecutive edges folding back onto each other make a zero-width spike.
                let (far_i, far_j) = if i2 == j1 { (i1, j2) } else { (i2, j1) };
                let corner = if i2 == j1 { flat[i2] } else { flat[i1] };
                let (u, v) = (flat[far_i] - corner, flat[far_j] - corner);
                if orient(corner, flat[far_i], flat[far_j]) == 0.0 && u.dot(v) > 0.0 {
                    return false;
                }
            }
        }
    }
    true
}

/// The clipping state: a doubly linked ring of the corners left, and which of them are ears.
struct Clipper<'a> {
    flat: &'a [DVec2],
    ids: &'a [u32],
    next: Vec<usize>,
    prev: Vec<usize>,
    ear: Vec<bool>,
}

impl Clipper<'_> {
    /// Corner `b` is an ear when its corner turns strictly left, no other corner left lies in
    /// or on the triangle, and no edge from another copy of one of its corners (a bridge end)
    /// runs into the triangle.
    fn is_ear(&self, b: usize) -> bool {
        let (a, c) = (self.prev[b], self.next[b]);
        let (pa, pb, pc) = (self.flat[a], self.flat[b], self.flat[c]);
        if a == c || orient(pa, pb, pc) <= 0.0 {
            return false;
        }
        let mut k = self.next[c];
        while k != a {
            let pk = self.flat[k];
            let id = self.ids[k];
            let copies =
                [(self.ids[a], pa, pb, pc), (self.ids[b], pb, pc, pa), (self.ids[c], pc, pa, pb)];
            if let Some(&(_, corner, first, second)) = copies.iter().find(|(i, ..)| *i == id) {
                // A copy of a corner: its edges leave from that corner, and must not enter the
                // triangle's angle there (from `first` counter-clockwise to `second`).
                for q in [self.flat[self.prev[k]], self.flat[self.next[k]]] {
                    if orient(corner, first, q) > 0.0 && orient(corner, second, q) < 0.0 {
                        return false;
                    }
                }
            } else if orient(pa, pb, pk) >= 0.0
                && orient(pb, pc, pk) >= 0.0
                && orient(pc, pa, pk) >= 0.0
            {
                return false;
            }
            k = self.next[k];
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn polygon(points: &[(f64, f64)]) -> (Vec<DVec3>, Vec<u32>) {
        // Equal points get equal ids, as after welding.
        let mut ids = Vec::new();
        for (i, p) in points.iter().enumerate() {
            let first = points.iter().position(|q| q == p).unwrap_or(i);
            ids.push(if first < i { ids[first] } else { i as u32 });
        }
        (points.iter().map(|&(x, y)| DVec3::new(x, y, 0.0)).collect(), ids)
    }

    fn split(points: &[(f64, f64)]) -> Option<Vec<[usize; 3]>> {
        let (points, ids) = polygon(points);
        triangulate(&points, &ids, DVec3::Z)
    }

    fn area(points: &[(f64, f64)], triangles: &[[usize; 3]]) -> f64 {
        let flat: Vec<DVec2> = points.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
        triangles.iter().map(|t| triangle_area(&flat, *t)).sum()
    }

    #[test]
    fn a_concave_polygon_splits_into_counter_clockwise_triangles_of_its_area() {
        // An L of 3 unit squares, with a corner on a straight edge.
        let l =
            [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)];
        let triangles = split(&l).unwrap();
        assert_eq!(triangles.len(), l.len() - 2);
        let flat: Vec<DVec2> = l.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
        for t in &triangles {
            assert!(triangle_area(&flat, *t) > 0.0, "{t:?}");
        }
        assert_eq!(area(&l, &triangles), 3.0);
        // Every corner is used, the straight one too.
        let mut used: Vec<usize> = triangles.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        assert_eq!(used.len(), l.len());
    }

    #[test]
    fn a_bridge_to_a_hole_splits_around_the_hole() {
        // A 4 × 4 square with a 2 × 2 hole, joined by a bridge from (0, 0) to (1, 1); the hole
        // is walked clockwise.
        let bridged = [
            (0.0, 0.0),
            (1.0, 1.0),
            (1.0, 3.0),
            (3.0, 3.0),
            (3.0, 1.0),
            (1.0, 1.0),
            (0.0, 0.0),
            (4.0, 0.0),
            (4.0, 4.0),
            (0.0, 4.0),
        ];
        // Written starting from the outline as exporters do.
        let mut rotated = bridged.to_vec();
        rotated.rotate_left(6);
        for shape in [&bridged[..], &rotated[..]] {
            let triangles = split(shape).unwrap();
            assert_eq!(area(shape, &triangles), 12.0);
            assert_eq!(triangles.len(), shape.len() - 2);
        }
    }

    #[test]
    fn self_overlapping_polygons_are_not_split() {
        let pentagram = [(0.0, 10.0), (6.0, -8.0), (-9.5, 3.0), (9.5, 3.0), (-6.0, -8.0)];
        assert_eq!(split(&pentagram), None);
        let bow_tie = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)];
        assert_eq!(split(&bow_tie), None);
        // Winds round twice without crossing: touches itself at a corner that is not shared.
        let pinched = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 0.0), (0.0, 4.0)];
        assert_eq!(split(&pinched), None);
        let spike = [(0.0, 0.0), (4.0, 0.0), (2.0, 0.0), (2.0, 3.0)];
        assert_eq!(split(&spike), None);
    }

    #[test]
    fn a_warped_quad_splits_along_its_shorter_diagonal() {
        let points = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(3.0, 0.0, 0.1),
            DVec3::new(3.0, 2.0, 0.0),
            DVec3::new(0.0, 2.5, 0.1),
        ];
        let normal = crate::mesh::newell_normal(points.iter().copied());
        let triangles = triangulate(&points, &[0, 1, 2, 3], normal).unwrap();
        // Diagonal 0-2 (length² 13) is shorter than 1-3 (15.25); both ears on it tie, the
        // lower corner is clipped first.
        assert_eq!(triangles, vec![[0, 1, 2], [3, 0, 2]]);
    }
}

//! Plane geometry shared by the stages: robust orientation tests, convex overlap, hulls,
//! distances, and the rotations used to fit a piece on a sheet.
//!
//! Everything here uses only `+ - * / sqrt`, which IEEE 754 rounds the same on every machine, and
//! Shewchuk's adaptive predicates (the `robust` crate) where a sign decides topology. That is
//! what makes layouts bit-identical across platforms.

pub use glam::{DVec2, DVec3};

/// Twice the signed area of the triangle `a b c`, exact in sign (positive: counter-clockwise in
/// a y-up frame).
pub fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    )
}

/// Signed area of a simple polygon (positive: counter-clockwise in a y-up frame).
pub fn signed_area(polygon: &[DVec2]) -> f64 {
    let n = polygon.len();
    let mut s = 0.0;
    for i in 0..n {
        let p = polygon[i];
        let q = polygon[(i + 1) % n];
        s += p.x * q.y - q.x * p.y;
    }
    s / 2.0
}

/// True when the interiors of two convex, counter-clockwise polygons share positive area.
///
/// Exact: two convex polygons are interior-disjoint iff one of their edges has the whole other
/// polygon on its closed outer side, and each of those sign tests is a robust orientation.
/// Polygons that only touch along an edge or at a point do not overlap.
pub fn convex_interiors_overlap(p: &[DVec2], q: &[DVec2]) -> bool {
    !(has_separating_edge(p, q) || has_separating_edge(q, p))
}

fn has_separating_edge(p: &[DVec2], q: &[DVec2]) -> bool {
    let n = p.len();
    (0..n).any(|i| {
        let a = p[i];
        let b = p[(i + 1) % n];
        q.iter().all(|&c| orient(a, b, c) <= 0.0)
    })
}

/// How far, in mm, two faces of one net that share a mesh vertex may reach into each other before
/// they count as overlapping. Such faces can be placed along different fold paths of their
/// strip, so their common points agree only up to rounding (a few 1e-13 mm).
pub const NET_TOLERANCE: f64 = 1e-6;

/// Whether two faces of one net overlap. Faces sharing no mesh vertex are tested exactly;
/// faces sharing one only when one reaches more than [`NET_TOLERANCE`] into the other.
pub fn net_faces_overlap(p: &[DVec2], q: &[DVec2], share_vertex: bool) -> bool {
    if share_vertex {
        !convex_separated_by(p, q, -NET_TOLERANCE)
    } else {
        convex_interiors_overlap(p, q)
    }
}

/// True when two convex, counter-clockwise polygons are at least `gap` apart along one of their
/// edge normals (a sufficient test for a clearance of `gap`; conservative near corners).
pub fn convex_separated_by(p: &[DVec2], q: &[DVec2], gap: f64) -> bool {
    separated_along_edges(p, q, gap) || separated_along_edges(q, p, gap)
}

fn separated_along_edges(p: &[DVec2], q: &[DVec2], gap: f64) -> bool {
    let n = p.len();
    (0..n).any(|i| {
        let a = p[i];
        let b = p[(i + 1) % n];
        let d = b - a;
        let len = d.length();
        if len == 0.0 {
            return false;
        }
        // Outward normal of a counter-clockwise polygon's edge.
        let normal = DVec2::new(d.y, -d.x) / len;
        q.iter().all(|&c| (c - a).dot(normal) >= gap)
    })
}

/// Convex hull, counter-clockwise, without collinear points (Andrew's monotone chain).
pub fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut pts: Vec<DVec2> = points.to_vec();
    let mut hull = Vec::with_capacity(pts.len() + 1);
    convex_hull_into(&mut pts, &mut hull);
    hull
}

/// [`convex_hull`] of `points` into `hull` (cleared first), for loops that reuse their
/// buffers; `points` is left sorted and without duplicates.
pub fn convex_hull_into(points: &mut Vec<DVec2>, hull: &mut Vec<DVec2>) {
    points.sort_by(lowest_first);
    convex_hull_of_sorted(points, hull);
}

/// The order [`convex_hull`] sorts points in before its chains: by `x`, then `y`.
pub fn lowest_first(a: &DVec2, b: &DVec2) -> std::cmp::Ordering {
    a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y))
}

/// [`convex_hull_into`] of points already in [`lowest_first`] order (the same hull: points
/// that order equal are the same point).
pub fn convex_hull_of_sorted(points: &mut Vec<DVec2>, hull: &mut Vec<DVec2>) {
    debug_assert!(points.is_sorted_by(|a, b| lowest_first(a, b).is_le()));
    points.dedup();
    hull.clear();
    let n = points.len();
    if n < 3 {
        hull.extend_from_slice(points);
        return;
    }
    hull.reserve(n + 1);
    for pass in 0..2 {
        let start = hull.len();
        for k in 0..n {
            let p = points[if pass == 0 { k } else { n - 1 - k }];
            while hull.len() >= start + 2
                && orient(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
}

/// Adds point `p` to `hull`, a convex hull as [`convex_hull`] gives it (counter-clockwise,
/// without collinear points) but starting at any corner, so that it holds the corners of the
/// hull of its points and `p`, in the same order round: the edges `p` sees are found by
/// bisection and walked, the corners inside them replaced by `p` in place. The join of a face to
/// a long patch grows the patch's hull by a few points at a time, in time logarithmic in its
/// corners but for the shift of the ones after `p`.
pub fn hull_insert(hull: &mut Vec<DVec2>, p: DVec2) {
    let n = hull.len();
    if n < 3 {
        hull.push(p);
        let mut points = std::mem::take(hull);
        convex_hull_into(&mut points, hull);
        return;
    }
    let Some(seen) = seen_edge(hull, p) else { return };
    // Edge `i` runs from corner `i` to corner `i + 1`. The edges `p` sees are one run round the
    // hull, and so are the edges `p` lies on the line of or right of, which may add one edge at
    // either end of the run: the corners inside that run go, `p` takes their place.
    let right_of = |i: usize| orient(hull[i], hull[(i + 1) % n], p);
    let mut first = seen;
    for _ in 0..n {
        let before = (first + n - 1) % n;
        if before == seen || right_of(before) > 0.0 {
            break;
        }
        first = before;
    }
    let mut last = seen;
    for _ in 0..n {
        let after = (last + 1) % n;
        if after == first || right_of(after) > 0.0 {
            break;
        }
        last = after;
    }
    // Corners `first + 1 ..= last` (round the hull) go; none when the run is one edge.
    let start = (first + 1) % n;
    if first == last {
        hull.insert(first + 1, p);
    } else if start <= last {
        hull.splice(start..=last, [p]);
    } else {
        hull.truncate(start);
        hull.push(p);
        hull.drain(..=last);
    }
}

/// An edge of `hull` (convex, counter-clockwise, at least three corners) that `p` lies strictly
/// right of, `None` if `p` lies in the hull or on its boundary: the fan of corners from the
/// first is searched by bisection for the wedge that holds `p`, so this takes a logarithm of
/// the corners.
fn seen_edge(hull: &[DVec2], p: DVec2) -> Option<usize> {
    let n = hull.len();
    let o = hull[0];
    if orient(o, hull[1], p) < 0.0 {
        return Some(0);
    }
    if orient(hull[n - 1], o, p) < 0.0 {
        return Some(n - 1);
    }
    // `p` lies in the angle at corner 0: the last ray `o → hull[k]` it is on or left of.
    let (mut lo, mut hi) = (1, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if orient(o, hull[mid], p) >= 0.0 { lo = mid } else { hi = mid }
    }
    (orient(hull[lo], hull[lo + 1], p) < 0.0).then_some(lo)
}

/// The part of a convex polygon where `depth ≥ 0` (Sutherland–Hodgman against one line).
pub fn clip_convex(polygon: &[DVec2], depth: impl Fn(DVec2) -> f64) -> Vec<DVec2> {
    let n = polygon.len();
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..n {
        let (p, q) = (polygon[i], polygon[(i + 1) % n]);
        let (dp, dq) = (depth(p), depth(q));
        if dp >= 0.0 {
            out.push(p);
        }
        if (dp >= 0.0) != (dq >= 0.0) {
            out.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    out
}

/// An exact rotation by a unit direction: `(cos, sin)` of the angle, never computed by trig.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation {
    /// Cosine of the angle.
    pub cos: f64,
    /// Sine of the angle.
    pub sin: f64,
}

impl Rotation {
    /// No rotation.
    pub const IDENTITY: Rotation = Rotation { cos: 1.0, sin: 0.0 };

    /// The rotation that turns `direction` onto the +x axis.
    pub fn aligning(direction: DVec2) -> Rotation {
        let len = direction.length();
        Rotation { cos: direction.x / len, sin: -direction.y / len }
    }

    /// This rotation followed by a quarter turn counter-clockwise.
    pub fn quarter_turn(self) -> Rotation {
        Rotation { cos: -self.sin, sin: self.cos }
    }

    /// Rotates a point about the origin.
    pub fn apply(self, p: DVec2) -> DVec2 {
        DVec2::new(self.cos * p.x - self.sin * p.y, self.sin * p.x + self.cos * p.y)
    }

    /// This rotation followed by `other`.
    pub fn then(self, other: Rotation) -> Rotation {
        Rotation {
            cos: other.cos * self.cos - other.sin * self.sin,
            sin: other.sin * self.cos + other.cos * self.sin,
        }
    }

    /// The rotation by `k / n` of a full turn, counter-clockwise (`n` > 0).
    ///
    /// Computed from Taylor series with `+ - * /` only, so it is the same on every machine
    /// (the platform's `sin` and `cos` need not be); exact at multiples of a quarter turn.
    pub fn turn(k: u32, n: u32) -> Rotation {
        assert!(n > 0, "a turn in zero parts");
        // Reduce to a quadrant exactly, in integers: k / n = (quadrant + r / (4n)) / 4.
        let k = u64::from(k % n);
        let n = u64::from(n);
        let quadrant = 4 * k / n;
        let rest = 4 * k - quadrant * n;
        let angle = std::f64::consts::FRAC_PI_2 * (rest as f64 / n as f64);
        let (sin, cos) = sin_cos_quadrant(angle);
        match quadrant {
            0 => Rotation { cos, sin },
            1 => Rotation { cos: -sin, sin: cos },
            2 => Rotation { cos: -cos, sin: -sin },
            _ => Rotation { cos: sin, sin: -cos },
        }
    }
}

/// Sine and cosine of an angle in [0, π/2], from their Taylor series to the 25th power (the
/// first term left out is below 1e-18 there), evaluated by Horner's rule.
fn sin_cos_quadrant(x: f64) -> (f64, f64) {
    let x2 = x * x;
    let mut sin = 0.0;
    let mut cos = 0.0;
    // Terms from the highest down: sin = x Σ (−x²)^j / (2j+1)!, cos = Σ (−x²)^j / (2j)!.
    for j in (0..13).rev() {
        let j = j as f64;
        sin = 1.0 - x2 * sin / ((2.0 * j + 2.0) * (2.0 * j + 3.0));
        cos = 1.0 - x2 * cos / ((2.0 * j + 1.0) * (2.0 * j + 2.0));
    }
    (x * sin, cos)
}

/// Smallest distance between the boundaries of two polygons (each a closed ring of points).
/// For polygons that do not overlap this is the distance between them.
pub fn boundary_distance(p: &[DVec2], q: &[DVec2]) -> f64 {
    let segment_distance = |x: DVec2, a: DVec2, b: DVec2| {
        let d = b - a;
        let t = if d.length_squared() == 0.0 {
            0.0
        } else {
            ((x - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
        };
        x.distance(a + d * t)
    };
    let mut best = f64::INFINITY;
    for (s, t) in [(p, q), (q, p)] {
        for &x in s {
            for i in 0..t.len() {
                best = best.min(segment_distance(x, t[i], t[(i + 1) % t.len()]));
            }
        }
    }
    best
}

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Smallest corner.
    pub min: DVec2,
    /// Largest corner.
    pub max: DVec2,
}

impl Bounds {
    /// Bounds of a non-empty point set.
    pub fn of(points: impl IntoIterator<Item = DVec2>) -> Bounds {
        let mut b =
            Bounds { min: DVec2::splat(f64::INFINITY), max: DVec2::splat(f64::NEG_INFINITY) };
        for p in points {
            b.min = b.min.min(p);
            b.max = b.max.max(p);
        }
        b
    }

    /// Width and height.
    pub fn size(&self) -> DVec2 {
        self.max - self.min
    }
}

/// The rotation that lays a convex hull's smallest bounding rectangle along the axes, its long
/// side along x (the rectangle is aligned with a hull edge; ties to the first edge).
pub fn smallest_rectangle(hull: &[DVec2]) -> Rotation {
    let size = |r: Rotation| Bounds::of(hull.iter().map(|&p| r.apply(p))).size();
    let mut base = Rotation::IDENTITY;
    let mut best = f64::INFINITY;
    for i in 0..hull.len() {
        let d = hull[(i + 1) % hull.len()] - hull[i];
        if d.length_squared() == 0.0 {
            continue;
        }
        let r = Rotation::aligning(d);
        let s = size(r);
        if s.x * s.y < best * (1.0 - 1e-12) {
            best = s.x * s.y;
            base = r;
        }
    }
    if size(base).y > size(base).x { base.quarter_turn() } else { base }
}

/// Half the number of extra directions [`fit_rotation_any_angle`] tries (they span a half turn).
const FAN: i32 = 24;

/// Picks the rotation of a piece (given by its convex hull) that fits a `width` × `height` box
/// with the smallest bounding rectangle, trying the piece's own frame and every hull edge
/// direction (the minimum-area rectangle is always aligned with a hull edge), each also turned
/// a quarter. Returns the rotation and the rotated bounding box, or `None` when none fits.
pub fn fit_rotation(hull: &[DVec2], width: f64, height: f64) -> Option<(Rotation, Bounds)> {
    let mut candidates = vec![Rotation::IDENTITY];
    for i in 0..hull.len() {
        let d = hull[(i + 1) % hull.len()] - hull[i];
        if d.length_squared() > 0.0 {
            candidates.push(Rotation::aligning(d));
        }
    }
    smallest_fit(hull, width, height, candidates)
}

/// Whether [`fit_rotation`] finds a rotation, in time linear in the hull (it measures every
/// candidate against every corner): for each hull edge direction in turn, the corners farthest
/// along it and across it move forward round the hull only (rotating calipers), each measured
/// with the rotation itself, so the sizes compared are the ones `fit_rotation` compares.
pub fn fits(hull: &[DVec2], width: f64, height: f64) -> bool {
    let fit = |s: DVec2| (s.x <= width && s.y <= height) || (s.y <= width && s.x <= height);
    if fit(Bounds::of(hull.iter().copied()).size()) {
        return true;
    }
    let n = hull.len();
    if n < 3 {
        return fit_rotation(hull, width, height).is_some();
    }
    let x = |r: Rotation, k: usize| r.apply(hull[k % n]).x;
    let y = |r: Rotation, k: usize| r.apply(hull[k % n]).y;
    // The corner where `value` is largest, climbing forward from `at` (at most a turn).
    let climb = |at: &mut usize, value: &dyn Fn(usize) -> f64| {
        for _ in 0..n {
            if value(*at + 1) >= value(*at) {
                *at += 1;
            } else {
                break;
            }
        }
    };
    let argmax = |value: &dyn Fn(usize) -> f64| {
        (0..n).fold(0, |best, k| if value(k) > value(best) { k } else { best })
    };
    // Right (largest x), far (largest y), left (smallest x), low (smallest y).
    let mut pointers: Option<[usize; 4]> = None;
    for i in 0..n {
        let d = hull[(i + 1) % n] - hull[i];
        if d.length_squared() == 0.0 {
            continue;
        }
        let r = Rotation::aligning(d);
        let values: [&dyn Fn(usize) -> f64; 4] =
            [&|k| x(r, k), &|k| y(r, k), &|k| -x(r, k), &|k| -y(r, k)];
        let at = pointers.get_or_insert_with(|| values.map(argmax));
        for (p, value) in at.iter_mut().zip(values) {
            climb(p, value);
        }
        let [right, far, left, low] = *at;
        let size = DVec2::new(x(r, right) - x(r, left), y(r, far) - y(r, low));
        if fit(size) {
            return true;
        }
    }
    false
}

/// Like [`fit_rotation`], and when no hull edge direction fits, a fan of 49 directions over
/// the half turn: a piece that only fits across the box's diagonal. Strip selection keeps to
/// [`fit_rotation`] for joined strips, since a strip that only fits diagonally fills a whole
/// sheet's bounding box; single faces and nesting may use any angle.
pub fn fit_rotation_any_angle(
    hull: &[DVec2],
    width: f64,
    height: f64,
) -> Option<(Rotation, Bounds)> {
    fit_rotation(hull, width, height).or_else(|| {
        // Exact rational points of the unit circle ((1 - t², 2t) / (1 + t²)): no trig.
        let fan = (-FAN..=FAN).map(|k| {
            let t = k as f64 / FAN as f64;
            Rotation { cos: (1.0 - t * t) / (1.0 + t * t), sin: 2.0 * t / (1.0 + t * t) }
        });
        smallest_fit(hull, width, height, fan.collect())
    })
}

/// The candidate rotation (or its quarter turn) with the smallest fitting bounding box.
fn smallest_fit(
    hull: &[DVec2],
    width: f64,
    height: f64,
    candidates: Vec<Rotation>,
) -> Option<(Rotation, Bounds)> {
    let mut best: Option<(Rotation, Bounds, f64)> = None;
    for rotation in candidates.into_iter().flat_map(|r| [r, r.quarter_turn()]) {
        let bounds = Bounds::of(hull.iter().map(|&p| rotation.apply(p)));
        let size = bounds.size();
        if size.x <= width && size.y <= height {
            let area = size.x * size.y;
            // Prefer smaller area; on ties keep the earlier candidate (deterministic).
            if best.as_ref().is_none_or(|(_, _, a)| area < *a * (1.0 - 1e-12)) {
                best = Some((rotation, bounds, area));
            }
        }
    }
    best.map(|(r, b, _)| (r, b))
}

/// Uniform numbers in [0, 1) from a linear congruential generator seeded with `state`: the
/// unit tests' fixed-seed random numbers.
#[cfg(test)]
pub(crate) fn units(mut state: u64) -> impl FnMut() -> f64 {
    move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, s: f64) -> Vec<DVec2> {
        vec![DVec2::new(x, y), DVec2::new(x + s, y), DVec2::new(x + s, y + s), DVec2::new(x, y + s)]
    }

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn convex_hull_keeps_corners_counter_clockwise_and_reused_buffers_change_nothing() {
        // Corners, edge midpoints (collinear), an interior point and a duplicate.
        let mut points = square(0.0, 0.0, 2.0);
        points.extend([v(1.0, 0.0), v(2.0, 1.0), v(1.0, 1.0), v(0.0, 0.0)]);
        points.reverse();
        assert_eq!(convex_hull(&points), square(0.0, 0.0, 2.0));
        assert_eq!(convex_hull(&[v(1.0, 1.0), v(1.0, 1.0)]), vec![v(1.0, 1.0)]);
        // Random clouds through one pair of dirty buffers equal fresh hulls.
        let mut unit = units(11);
        let (mut cloud, mut hull) = (vec![v(9.0, 9.0)], vec![v(-9.0, 3.0)]);
        for n in 0..40 {
            let points: Vec<DVec2> = (0..n).map(|_| v(unit().round(), unit() * 3.0)).collect();
            cloud.clear();
            cloud.extend_from_slice(&points);
            convex_hull_into(&mut cloud, &mut hull);
            let fresh = convex_hull(&points);
            assert_eq!(hull, fresh, "{points:?}");
            if fresh.len() >= 3 {
                assert!(signed_area(&fresh) > 0.0);
            }
        }
    }

    #[test]
    fn touching_squares_do_not_overlap() {
        assert!(!convex_interiors_overlap(&square(0.0, 0.0, 1.0), &square(1.0, 0.0, 1.0)));
        assert!(!convex_interiors_overlap(&square(0.0, 0.0, 1.0), &square(1.0, 1.0, 1.0)));
        assert!(convex_interiors_overlap(&square(0.0, 0.0, 1.0), &square(0.999, 0.5, 1.0)));
        assert!(convex_interiors_overlap(&square(0.0, 0.0, 3.0), &square(1.0, 1.0, 1.0)));
    }

    #[test]
    fn separation_respects_the_gap() {
        assert!(convex_separated_by(&square(0.0, 0.0, 1.0), &square(1.5, 0.0, 1.0), 0.5));
        assert!(!convex_separated_by(&square(0.0, 0.0, 1.0), &square(1.4, 0.0, 1.0), 0.5));
    }

    /// A hull's corners from its lowest `x` then `y`, as `convex_hull` starts.
    fn from_lowest(hull: &[DVec2]) -> Vec<DVec2> {
        let key = |a: &DVec2, b: &DVec2| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y));
        let start = (0..hull.len()).min_by(|&i, &j| key(&hull[i], &hull[j])).unwrap_or(0);
        let mut hull = hull.to_vec();
        hull.rotate_left(start);
        hull
    }

    #[test]
    fn inserting_points_one_by_one_gives_the_hull_of_all_of_them() {
        let mut unit = units(5);
        for case in 0..2000 {
            // Coarse coordinates make duplicates and collinear runs; fine ones general clouds.
            let coarse = case % 2 == 0;
            let mut point = || {
                let (x, y) = (unit() * 10.0, unit() * 4.0);
                if coarse { v(x.round(), y.round()) } else { v(x, y) }
            };
            let seed: Vec<DVec2> = (0..3 + case % 5).map(|_| point()).collect();
            let mut points = seed.clone();
            let mut hull = convex_hull(&seed);
            for _ in 0..(1 + case % 12) {
                let p = point();
                points.push(p);
                hull_insert(&mut hull, p);
                assert_eq!(from_lowest(&hull), convex_hull(&points), "case {case}: {points:?}");
            }
        }
        // A point on an edge's line beyond its corner takes that corner's place.
        let mut hull = square(0.0, 0.0, 2.0);
        hull_insert(&mut hull, v(3.0, 0.0));
        assert_eq!(hull, vec![v(0.0, 0.0), v(3.0, 0.0), v(2.0, 2.0), v(0.0, 2.0)]);
        // From any start: the corner seen from both of its edges goes, the rest keep their order.
        let mut hull = vec![v(2.0, 0.0), v(2.0, 2.0), v(0.0, 2.0), v(0.0, 0.0)];
        hull_insert(&mut hull, v(3.0, -1.0));
        assert_eq!(hull, vec![v(3.0, -1.0), v(2.0, 2.0), v(0.0, 2.0), v(0.0, 0.0)]);
        let mut hull = vec![v(2.0, 2.0), v(0.0, 2.0), v(0.0, 0.0), v(2.0, 0.0)];
        hull_insert(&mut hull, v(-1.0, 3.0));
        assert_eq!(hull, vec![v(2.0, 2.0), v(-1.0, 3.0), v(0.0, 0.0), v(2.0, 0.0)]);
        let mut hull = vec![v(0.0, 2.0), v(0.0, 0.0), v(2.0, 0.0), v(2.0, 2.0)];
        hull_insert(&mut hull, v(1.0, 3.0));
        assert_eq!(hull, vec![v(0.0, 2.0), v(0.0, 0.0), v(2.0, 0.0), v(2.0, 2.0), v(1.0, 3.0)]);
        let mut hull = vec![v(2.0, 2.0), v(0.0, 2.0), v(0.0, 0.0), v(2.0, 0.0)];
        hull_insert(&mut hull, v(3.0, 3.0));
        assert_eq!(hull, vec![v(3.0, 3.0), v(0.0, 2.0), v(0.0, 0.0), v(2.0, 0.0)]);
    }

    #[test]
    fn fits_answers_as_fit_rotation_does() {
        let mut unit = units(3);
        let mut both = [0, 0];
        for case in 0..3000 {
            let k = 3 + case % 60;
            // Long thin clouds at every angle, some near the box's limits.
            let d = v(unit() - 0.5, unit() - 0.5).normalize();
            let (c, s) = (d.x, d.y);
            let length = 80.0 + 160.0 * unit();
            let points: Vec<DVec2> = (0..k)
                .map(|_| {
                    let (a, b) = (unit() * length, unit() * (5.0 + 60.0 * unit()));
                    v(c * a - s * b, s * a + c * b)
                })
                .collect();
            let hull = convex_hull(&points);
            let (w, h) = (100.0 + 100.0 * unit(), 40.0 + 60.0 * unit());
            let expected = fit_rotation(&hull, w, h).is_some();
            assert_eq!(fits(&hull, w, h), expected, "case {case}: {hull:?} in {w} x {h}");
            both[usize::from(expected)] += 1;
        }
        assert!(both[0] > 300 && both[1] > 300, "both answers tried: {both:?}");
    }

    #[test]
    fn hull_drops_interior_and_collinear_points() {
        let pts = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 2.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 2.0),
        ];
        let hull = convex_hull(&pts);
        assert_eq!(hull.len(), 4);
        assert!(signed_area(&hull) > 0.0);
    }

    #[test]
    fn a_diagonal_bar_is_turned_to_fit() {
        // A 100 x 4 bar at 45 degrees has a 73.5 mm square bounding box; it fits a 110 x 10 box
        // only when turned.
        let d = DVec2::new(1.0, 1.0).normalize();
        let n = DVec2::new(-d.y, d.x);
        let bar = [DVec2::ZERO, d * 100.0, d * 100.0 + n * 4.0, n * 4.0];
        let (rotation, bounds) = fit_rotation(&convex_hull(&bar), 110.0, 10.0).unwrap();
        let size = bounds.size();
        assert!((size.x - 100.0).abs() < 1e-9 && (size.y - 4.0).abs() < 1e-9, "{size:?}");
        assert!((rotation.cos * rotation.cos + rotation.sin * rotation.sin - 1.0).abs() < 1e-12);
        assert!(fit_rotation(&convex_hull(&bar), 90.0, 90.0).is_some());
        assert!(fit_rotation(&convex_hull(&bar), 60.0, 60.0).is_none());
    }

    #[test]
    fn a_bar_longer_than_the_box_fits_across_its_diagonal() {
        // 100 x 4 along x: no hull edge direction fits an 80 x 80 box, 45 degrees does.
        let bar =
            [DVec2::ZERO, DVec2::new(100.0, 0.0), DVec2::new(100.0, 4.0), DVec2::new(0.0, 4.0)];
        assert!(fit_rotation(&convex_hull(&bar), 80.0, 80.0).is_none());
        let (_, bounds) = fit_rotation_any_angle(&convex_hull(&bar), 80.0, 80.0).unwrap();
        assert!(bounds.size().x <= 80.0 && bounds.size().y <= 80.0);
    }

    #[test]
    fn turns_are_exact_at_quarters_and_accurate_between() {
        assert_eq!(Rotation::turn(0, 4), Rotation::IDENTITY);
        assert_eq!(Rotation::turn(1, 4), Rotation { cos: 0.0, sin: 1.0 });
        assert_eq!(Rotation::turn(2, 4), Rotation { cos: -1.0, sin: 0.0 });
        assert_eq!(Rotation::turn(3, 4), Rotation { cos: 0.0, sin: -1.0 });
        assert_eq!(Rotation::turn(6, 8), Rotation::turn(3, 4));
        assert_eq!(Rotation::turn(5, 4), Rotation::turn(1, 4));
        // Against exactly known values: cos 60° = 1/2, sin 45° = √½, sin 30° = 1/2.
        let close = |a: f64, b: f64| (a - b).abs() < 4e-16;
        assert!(close(Rotation::turn(1, 6).cos, 0.5));
        assert!(close(Rotation::turn(1, 8).sin, 0.5f64.sqrt()));
        assert!(close(Rotation::turn(1, 12).sin, 0.5));
        for (k, n) in [(1, 7), (3, 720), (719, 720), (5, 9)] {
            let r = Rotation::turn(k, n);
            assert!(close(r.cos * r.cos + r.sin * r.sin, 1.0), "{k}/{n}");
            // Turning n times by 1/n comes back to the start.
            let mut total = Rotation::IDENTITY;
            for _ in 0..n {
                total = total.then(Rotation::turn(1, n));
            }
            assert!((total.cos - 1.0).abs() < 1e-12 && total.sin.abs() < 1e-12, "{n}");
        }
    }

    #[test]
    fn boundary_distance_of_squares() {
        assert_eq!(boundary_distance(&square(0.0, 0.0, 1.0), &square(3.0, 0.0, 1.0)), 2.0);
        let d = boundary_distance(&square(0.0, 0.0, 1.0), &square(2.0, 2.0, 1.0));
        assert!((d - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn faces_sharing_a_vertex_may_touch_up_to_rounding() {
        let a = square(0.0, 0.0, 1.0);
        let b = square(1.0 - 1e-9, 0.0, 1.0);
        assert!(!net_faces_overlap(&a, &b, true));
        assert!(net_faces_overlap(&a, &b, false));
        assert!(net_faces_overlap(&a, &square(0.9, 0.0, 1.0), true));
    }
}

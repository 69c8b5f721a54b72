//! The `openings` stage (the paper's 4.5, Figure 17): a window cut out of each large face, at the
//! same place in both layers. It runs on the nets `unfold` made, as part of that cached stage.
//!
//! An opening is defined once per mesh face, on the original mesh (not on either offset layer):
//! the face laid flat in its own plane and shrunk by `inset` mm, each edge moved inward and the
//! corners where the moved edges meet (for a convex face, the intersection of the inward
//! half-planes; edges too short to survive vanish). Its *size* is its narrowest width: the
//! smallest, over its edges, of its extent perpendicular to that edge (for a convex polygon this
//! is its least width in any direction; for a triangle, its smallest altitude). A face gets an
//! opening when that size is at least `min_size`.
//!
//! The opening is then mapped into each layer's net face by the affine map that takes the flat
//! original face onto the net face (exact for triangles; for quads and n-gons the least-squares
//! affine map of the corners, the offset face being nearly an affine image of the original), so
//! the two layers' windows are the same window in 3D up to the layers' distance. The mapped
//! window must keep `inset / 2` from every edge of the net face in both layers, else the face
//! gets none in either: openings stay inside their faces and clear of every fold line.
//!
//! Tags: a face carrying a strip's tag, in either layer, gets no opening (in both layers, which
//! keeps them aligned), when tags are drawn. The tag keeps the face with the largest incircle,
//! where it is easiest to read; moving it to a smaller face would shrink the text.

use std::collections::BTreeSet;

use crate::flat;
use crate::geom::{DVec2, clip_convex, signed_area};
use crate::mesh::{FaceId, Mesh};
use crate::stage::unfold::Nets;

/// `[openings]`: how openings are made.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct OpeningOptions {
    /// How far each edge of an opening lies inside its face's edge, mm.
    pub inset: f64,
    /// Smallest narrowest width of an opening, mm.
    pub min_size: f64,
    /// Whether faces carrying a tag are left without an opening (tags are drawn).
    pub clear_of_tags: bool,
}

impl OpeningOptions {
    /// Default `[openings] inset`, mm.
    pub const DEFAULT_INSET: f64 = 4.0;
    /// Smallest `[openings] inset`, mm.
    pub const MIN_INSET: f64 = 0.5;
    /// Default `[openings] min_size`, mm.
    pub const DEFAULT_MIN_SIZE: f64 = 10.0;
}

/// How many faces got an opening, and why the others did not.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct OpeningCounts {
    /// Faces with an opening (in both layers).
    pub made: usize,
    /// Faces whose opening would be smaller than `min_size`.
    pub too_small: usize,
    /// Faces left without one because they carry a tag.
    pub tagged: usize,
    /// Faces whose opening would not keep clear of the edges in one of the layers.
    pub misfit: usize,
}

/// The nets with an opening in every face that gets one (see the module doc), and the counts.
pub fn cut_openings(mesh: &Mesh, nets: &Nets, options: &OpeningOptions) -> (Nets, OpeningCounts) {
    let mut counts = OpeningCounts::default();
    // Where each face sits in each layer: (net, slot).
    let mut at: [Vec<Option<(usize, usize)>>; 2] =
        [vec![None; mesh.face_count()], vec![None; mesh.face_count()]];
    let mut tagged: BTreeSet<FaceId> = BTreeSet::new();
    for (layer, layer_nets) in nets.layers.iter().enumerate() {
        for (n, net) in layer_nets.iter().enumerate() {
            for (slot, face) in net.faces.iter().enumerate() {
                at[layer][face.face.index()] = Some((n, slot));
            }
            if options.clear_of_tags
                && let Some(face) = net.faces.iter().find(|f| contains(&f.points, net.tag.position))
            {
                tagged.insert(face.face);
            }
        }
    }
    let mut out = nets.clone();
    for (f, (&in_a, &in_b)) in at[0].iter().zip(&at[1]).enumerate() {
        let face = FaceId(f as u32);
        let flat = flat::place_root(mesh, mesh.vertices(), face);
        let Some(opening) = inset(&flat, options.inset) else {
            counts.too_small += 1;
            continue;
        };
        if narrowest_width(&opening) < options.min_size {
            counts.too_small += 1;
            continue;
        }
        if tagged.contains(&face) {
            counts.tagged += 1;
            continue;
        }
        let (Some((na, sa)), Some((nb, sb))) = (in_a, in_b) else { continue };
        let mapped = [(0, na, sa), (1, nb, sb)].map(|(layer, n, slot)| {
            let target = &nets.layers[layer][n].faces[slot].points;
            let map = Affine::fit(&flat, target);
            let points: Vec<DVec2> = opening.iter().map(|&p| map.apply(p)).collect();
            (clearance(target, &points) >= options.inset / 2.0).then_some(points)
        });
        let [Some(a), Some(b)] = mapped else {
            counts.misfit += 1;
            continue;
        };
        out.layers[0][na].faces[sa].opening = Some(a);
        out.layers[1][nb].faces[sb].opening = Some(b);
        counts.made += 1;
    }
    (out, counts)
}

/// A convex polygon shrunk by `distance`: each edge moved inward, the corners where the moved
/// edges meet; `None` when nothing of positive area is left.
pub fn inset(polygon: &[DVec2], distance: f64) -> Option<Vec<DVec2>> {
    let sign = if signed_area(polygon) < 0.0 { -1.0 } else { 1.0 };
    let n = polygon.len();
    let mut shape = polygon.to_vec();
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        let d = b - a;
        let length = d.length();
        if length.is_nan() || length <= 0.0 {
            continue;
        }
        // Inward normal: left of the edge for a counter-clockwise polygon.
        let normal = DVec2::new(-d.y, d.x) * (sign / length);
        let depth = |p: DVec2| (p - a).dot(normal) - distance;
        shape = clip_convex(&shape, depth);
        if shape.len() < 3 {
            return None;
        }
    }
    shape.dedup_by(|p, q| p.distance(*q) < 1e-9);
    while shape.len() > 1 && shape[0].distance(shape[shape.len() - 1]) < 1e-9 {
        shape.pop();
    }
    (shape.len() >= 3 && signed_area(&shape).abs() > 1e-9).then_some(shape)
}

/// The narrowest width of a convex polygon: the least, over its edges, of the farthest distance
/// of a corner from that edge's line.
pub fn narrowest_width(polygon: &[DVec2]) -> f64 {
    let n = polygon.len();
    (0..n)
        .filter_map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            let length = a.distance(b);
            (length > 0.0).then(|| {
                polygon.iter().map(|&p| (b - a).perp_dot(p - a).abs() / length).fold(0.0, f64::max)
            })
        })
        .fold(f64::INFINITY, f64::min)
}

/// The least distance of `points` inside the convex `face` from its edges' lines (negative when
/// a point lies outside).
pub fn clearance(face: &[DVec2], points: &[DVec2]) -> f64 {
    let sign = if signed_area(face) < 0.0 { -1.0 } else { 1.0 };
    let n = face.len();
    let mut least = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (face[i], face[(i + 1) % n]);
        let length = a.distance(b);
        if length.is_nan() || length <= 0.0 {
            continue;
        }
        for &p in points {
            least = least.min(sign * (b - a).perp_dot(p - a) / length);
        }
    }
    least
}

/// Whether the convex `face` contains `p` (on its edges counts).
fn contains(face: &[DVec2], p: DVec2) -> bool {
    clearance(face, &[p]) >= 0.0
}

/// A 2D affine map `p ↦ m · p + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    /// Columns of the linear part.
    pub m: [DVec2; 2],
    /// Translation.
    pub t: DVec2,
}

impl Affine {
    /// The least-squares affine map taking `from[i]` to `to[i]` (exact for three corners).
    pub fn fit(from: &[DVec2], to: &[DVec2]) -> Affine {
        let count = from.len().min(to.len()).max(1) as f64;
        let fc = from.iter().copied().sum::<DVec2>() / count;
        let tc = to.iter().copied().sum::<DVec2>() / count;
        // Normal equations: m · Σ p pᵀ = Σ q pᵀ, with p, q centred.
        let (mut pxx, mut pxy, mut pyy) = (0.0, 0.0, 0.0);
        let (mut qx, mut qy) = (DVec2::ZERO, DVec2::ZERO);
        for (&p, &q) in from.iter().zip(to) {
            let (p, q) = (p - fc, q - tc);
            pxx += p.x * p.x;
            pxy += p.x * p.y;
            pyy += p.y * p.y;
            qx += q * p.x;
            qy += q * p.y;
        }
        let det = pxx * pyy - pxy * pxy;
        let m = if det.abs() > 0.0 {
            // m = [qx qy] · inverse([[pxx, pxy], [pxy, pyy]]).
            [(qx * pyy - qy * pxy) / det, (qy * pxx - qx * pxy) / det]
        } else {
            [DVec2::X, DVec2::Y]
        };
        Affine { m, t: tc - (m[0] * fc.x + m[1] * fc.y) }
    }

    /// The image of `p`.
    pub fn apply(&self, p: DVec2) -> DVec2 {
        self.m[0] * p.x + self.m[1] * p.y + self.t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn inset_moves_every_edge_inward() {
        let square = [v(0.0, 0.0), v(30.0, 0.0), v(30.0, 20.0), v(0.0, 20.0)];
        let hole = inset(&square, 4.0).unwrap();
        assert_eq!(hole, vec![v(4.0, 4.0), v(26.0, 4.0), v(26.0, 16.0), v(4.0, 16.0)]);
        assert!((narrowest_width(&hole) - 12.0).abs() < 1e-12);
        assert!((clearance(&square, &hole) - 4.0).abs() < 1e-12);
        // Clockwise polygons shrink too.
        let clockwise: Vec<DVec2> = square.iter().rev().copied().collect();
        assert!((clearance(&clockwise, &inset(&clockwise, 4.0).unwrap()) - 4.0).abs() < 1e-12);
        // Nothing is left of a face narrower than twice the inset.
        assert_eq!(inset(&square, 10.0), None);
    }

    #[test]
    fn a_triangle_shrinks_to_a_similar_one() {
        let t = [v(0.0, 0.0), v(40.0, 0.0), v(0.0, 30.0)];
        let hole = inset(&t, 2.0).unwrap();
        assert_eq!(hole.len(), 3);
        // Inradius (a + b − c) / 2 = 10; the inset triangle's is 8, scale 0.8.
        let shrunk = narrowest_width(&hole) / narrowest_width(&t);
        assert!((shrunk - 0.8).abs() < 1e-9, "{shrunk}");
    }

    #[test]
    fn the_affine_fit_is_exact_on_triangles_and_affine_maps() {
        let from = [v(0.0, 0.0), v(10.0, 0.0), v(10.0, 5.0), v(0.0, 5.0)];
        let map = Affine { m: [v(0.8, 0.6), v(-0.6, 0.8)], t: v(3.0, -2.0) };
        let to: Vec<DVec2> = from.iter().map(|&p| map.apply(p)).collect();
        let fit = Affine::fit(&from, &to);
        for (&p, &q) in from.iter().zip(&to) {
            assert!(fit.apply(p).distance(q) < 1e-12);
        }
        let tri = Affine::fit(&from[..3], &[v(1.0, 1.0), v(2.0, 7.0), v(-3.0, 0.5)]);
        assert!(tri.apply(from[1]).distance(v(2.0, 7.0)) < 1e-12);
    }
}

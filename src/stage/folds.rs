//! Fold kinds for the `unfold` stage: whether a fold is a mountain or a valley as seen on the
//! sheet, and how far from flat it folds, from a layer's offset mesh.
//!
//! A net is laid with every face's outward side up (its faces run counter-clockwise, y up), so
//! an edge that is convex on the model (a ridge, seen from outside) folds the paper away from
//! whoever looks at the sheet: a mountain fold. A layer cut the other side up (`[paper]
//! side_up`) is mirrored after nesting, which turns each fold's kind ([`FoldKind::turned`]).

use crate::geom::DVec3;
use crate::mesh::{FaceId, Mesh, VertexId};

/// Mountain or valley, as seen from the side of the sheet that faces up (the cutter).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum FoldKind {
    /// The crease rises towards the viewer (the paper folds away from them).
    Mountain,
    /// The crease sinks away from the viewer (the paper folds towards them).
    Valley,
}

impl FoldKind {
    /// The kind seen from the other side of the paper.
    pub fn turned(self) -> FoldKind {
        match self {
            FoldKind::Mountain => FoldKind::Valley,
            FoldKind::Valley => FoldKind::Mountain,
        }
    }

    /// `"mountain"` or `"valley"`.
    pub fn name(self) -> &'static str {
        match self {
            FoldKind::Mountain => "mountain",
            FoldKind::Valley => "valley",
        }
    }
}

/// The kind of a fold (of either layer: each is laid outward side up) whose edge is `convex`
/// on the model (a ridge seen from
/// outside), when the sheet is cut with its printed side up (`flipped == false`: the net as
/// `unfold` lays it, outward side up) or turned over (`flipped == true`).
///
/// `unfold` lays every net outward side up (`flipped == false`); a sheet cut the other side up
/// (`[paper] side_up`) is mirrored after nesting, and `stage::sides::mirror` turns each fold's
/// kind there.
pub fn kind(flipped: bool, convex: bool) -> FoldKind {
    if convex != flipped { FoldKind::Mountain } else { FoldKind::Valley }
}

/// Whether the edge `a → b` of face `f` (in `f`'s vertex order) is convex between `f` and `g`,
/// and the fold angle in degrees away from flat (0 for coplanar faces, up to 180), from the
/// faces' normals in `points` (the layer's offset vertices).
pub fn dihedral(
    mesh: &Mesh,
    points: &[DVec3],
    f: FaceId,
    g: FaceId,
    [a, b]: [VertexId; 2],
) -> (bool, f64) {
    let (nf, ng) = (normal(mesh, points, f), normal(mesh, points, g));
    let cross = nf.cross(ng);
    // The edge as `f` runs it: for outward faces, a ridge turns the normals about it.
    let verts = mesh.face(f);
    let forward = (0..verts.len()).any(|i| verts[i] == a && verts[(i + 1) % verts.len()] == b);
    let edge = points[b.index()] - points[a.index()];
    let edge = if forward { edge } else { -edge };
    let convex = cross.dot(edge) > 0.0;
    (convex, degrees(cross.length(), nf.dot(ng)))
}

/// The unit normal of a face (Newell's method; zero for a degenerate face).
fn normal(mesh: &Mesh, points: &[DVec3], f: FaceId) -> DVec3 {
    let verts = mesh.face(f);
    let mut n = DVec3::ZERO;
    for i in 0..verts.len() {
        let p = points[verts[i].index()];
        let q = points[verts[(i + 1) % verts.len()].index()];
        n += DVec3::new(
            (p.y - q.y) * (p.z + q.z),
            (p.z - q.z) * (p.x + q.x),
            (p.x - q.x) * (p.y + q.y),
        );
    }
    n.try_normalize().unwrap_or(DVec3::ZERO)
}

/// The angle in degrees of the vector `(x, y)` with `y ≥ 0` (0 to 180), with `+ - * / sqrt`
/// only (platform float functions are not bit-identical, see clippy.toml).
pub fn degrees(y: f64, x: f64) -> f64 {
    let y = y.abs();
    if !(x.is_finite() && y.is_finite()) || (x == 0.0 && y == 0.0) {
        return 0.0;
    }
    let radians = if x >= y {
        atan(y / x)
    } else if -x >= y {
        std::f64::consts::PI - atan(y / -x)
    } else {
        std::f64::consts::FRAC_PI_2 - atan(x / y)
    };
    radians * (180.0 / std::f64::consts::PI)
}

/// `atan(t)` for `|t| ≤ 1`: three half-angle reductions, then its series.
fn atan(t: f64) -> f64 {
    let mut t = t;
    for _ in 0..3 {
        t /= 1.0 + (1.0 + t * t).sqrt();
    }
    // |t| ≤ tan(π/32) < 0.1: 12 terms leave an error far below 1e-16.
    let t2 = t * t;
    let mut sum = 0.0;
    for k in (0..12).rev() {
        sum = 1.0 / f64::from(2 * k + 1) - t2 * sum;
    }
    8.0 * t * sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_match_known_angles() {
        for (y, x, want) in [
            (0.0, 1.0, 0.0),
            (1.0, 1.0, 45.0),
            (1.0, 0.0, 90.0),
            (1.0, -1.0, 135.0),
            (0.0, -1.0, 180.0),
            (3.0_f64.sqrt(), 1.0, 60.0),
            (1.0, 3.0_f64.sqrt(), 30.0),
        ] {
            assert!((degrees(y, x) - want).abs() < 1e-12, "{y} {x}: {}", degrees(y, x));
        }
    }

    #[test]
    fn flipping_the_sheet_swaps_mountains_and_valleys() {
        assert_eq!(kind(false, true), FoldKind::Mountain);
        assert_eq!(kind(false, false), FoldKind::Valley);
        assert_eq!(kind(true, true), FoldKind::Valley);
        assert_eq!(kind(true, false), FoldKind::Mountain);
    }
}

//! Laying faces flat: the one unfolding primitive, shared by strip selection (which needs trial
//! unfoldings for its overlap and sheet-fit checks) and the unfold stage (which makes the nets).
//!
//! A face is placed from its own 3D geometry, never by composing rotations: the root face in its
//! plane's frame, every other face across a fold whose two endpoints are already placed, from
//! the exact distances of its vertices to that edge. The two shared points are copied, so fold
//! edges coincide bit for bit in the net.

use crate::geom::{DVec2, DVec3};
use crate::mesh::{FaceId, Mesh, VertexId};

/// The unit normal of a face (Newell), or +z for a degenerate face (which `load` rejects).
fn unit_normal(mesh: &Mesh, points: &[DVec3], f: FaceId) -> DVec3 {
    mesh.face_area_normal_in(f, points).try_normalize().unwrap_or(DVec3::Z)
}

/// Coordinates of face `f`'s vertices in the frame with origin at vertex `a`, x along the edge
/// from `a` to `b`, and y = normal × x (so the face is counter-clockwise, seen from its normal).
fn local_coordinates(
    mesh: &Mesh,
    points: &[DVec3],
    f: FaceId,
    a: VertexId,
    b: VertexId,
) -> Vec<DVec2> {
    let origin = points[a.index()];
    let x = (points[b.index()] - origin).normalize_or_zero();
    let y = unit_normal(mesh, points, f).cross(x);
    mesh.face(f)
        .iter()
        .map(|v| {
            let d = points[v.index()] - origin;
            DVec2::new(d.dot(x), d.dot(y))
        })
        .collect()
}

/// Places a root face: its first vertex at the origin, its first edge along +x.
pub fn place_root(mesh: &Mesh, points: &[DVec3], f: FaceId) -> Vec<DVec2> {
    let face = mesh.face(f);
    local_coordinates(mesh, points, f, face[0], face[1])
}

/// Places face `f` across the edge `a`–`b` whose flat positions are `pa` and `pb`, on the side
/// that keeps the net's orientation (the mesh is consistently oriented, so that is the side away
/// from the face already placed there). Points of `a` and `b` are copied exactly.
pub fn place_across(
    mesh: &Mesh,
    points: &[DVec3],
    f: FaceId,
    (a, pa): (VertexId, DVec2),
    (b, pb): (VertexId, DVec2),
) -> Vec<DVec2> {
    let local = local_coordinates(mesh, points, f, a, b);
    let x = (pb - pa).normalize_or_zero();
    let y = DVec2::new(-x.y, x.x);
    mesh.face(f)
        .iter()
        .zip(local)
        .map(|(&v, l)| {
            if v == a {
                pa
            } else if v == b {
                pb
            } else {
                pa + x * l.x + y * l.y
            }
        })
        .collect()
}

/// The flat position of vertex `v` of face `f`, given the face's placed points.
pub fn point_of(mesh: &Mesh, f: FaceId, placed: &[DVec2], v: VertexId) -> Option<DVec2> {
    mesh.face(f).iter().position(|&w| w == v).map(|i| placed[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folded_pair_unfolds_isometrically_and_shares_its_edge() {
        // Two triangles folded 90 degrees along the x axis.
        let points = vec![
            DVec3::ZERO,
            DVec3::new(10.0, 0.0, 0.0),
            DVec3::new(5.0, 0.0, 7.0),
            DVec3::new(5.0, -6.0, 0.0),
        ];
        let mesh = Mesh::new_validated(points.clone(), &[vec![0, 1, 2], vec![1, 0, 3]]);
        let root = place_root(&mesh, &points, FaceId(0));
        let pa = root[0];
        let pb = root[1];
        let child = place_across(&mesh, &points, FaceId(1), (VertexId(0), pa), (VertexId(1), pb));
        assert_eq!(child[1], pa);
        assert_eq!(child[0], pb);
        // Isometric: distances from the far vertex to the edge ends.
        assert!((child[2].distance(pa) - points[3].distance(points[0])).abs() < 1e-12);
        assert!((child[2].distance(pb) - points[3].distance(points[1])).abs() < 1e-12);
        // Opposite sides of the shared edge, both counter-clockwise.
        assert!(crate::geom::signed_area(&root) > 0.0);
        assert!(crate::geom::signed_area(&child) > 0.0);
        assert!(crate::geom::orient(pa, pb, root[2]) * crate::geom::orient(pa, pb, child[2]) < 0.0);
    }
}

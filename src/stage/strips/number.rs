//! Strip numbering, the last step of strip selection: each layer's strips put in the order that
//! gives them their ids (`A1`, `A2`, … by [`crate::stage::Layer::strip_id`]). The order is a
//! function of where the strips lie, so the strips a small edit of the mesh does not touch keep
//! their ids, and the tags on sheets already cut stay valid.
//!
//! A strip's *centre* is the mean of its faces' centroids weighted by their areas. The layer's
//! strips are then read like text over a grid of cubic *cells*:
//!
//! 1. Cells are as wide as the power of two nearest the mesh's mean edge length, laid from the
//!    origin (shifted by [`CELL_OFFSET`] of a cell, so that centres on round coordinates, 0 or
//!    a multiple of half a cell, lie well inside one).
//! 2. Strips are compared by their cells along y, then x, then z, skipping every *flat* axis:
//!    one along which the layer's centres all lie within one mean edge length of each other
//!    (rows of a grid all centred at the same x, say), whose differences are only the noise of
//!    a slightly irregular mesh.
//! 3. Strips in one cell by their centres (the same axes, exact, with `f64::total_cmp`), then
//!    along the flat axes; last, strips with the very same centre by their smallest face (its
//!    corners compared by position, x first).
//!
//! Why cells and not the exact centres: a symmetric mesh has strips whose centres tie exactly
//! along an axis (mirror images); an edit moves one of them a hair and an exact order would
//! then swap it with its mirror image, whose faces did not change. Why fixed axes and not the
//! axis of most spread: on a square grid the centres of a layer spread as far along x as along
//! y (190.352 against 190.380 mm on the 930-face hypar's layer B), so an edit at the edge could
//! swap the axes and renumber the whole layer.
//!
//! Everything comes from positions alone, summed in an order of positions, so a strip whose
//! faces did not change gets the very same centre, bit for bit, however the mesh file lists its
//! faces or vertices. What an edit can still do is change the strips themselves: a strip that
//! gains or loses faces moves in the order, and every strip between its old and its new place
//! moves by one; one strip more or fewer moves every strip after it.

use std::cmp::Ordering;

use crate::geom::DVec3;
use crate::mesh::{FaceId, Mesh};

use super::Strip;

/// The axes in the order they are compared: y, x, z (rows of a grid first, then along them),
/// as the canonical copy of the mesh sorts its vertices.
const AXES: [usize; 3] = super::canonical::AXES;

/// The grid of cells starts this fraction of a cell from the origin: (3 − √5) / 2, a number far
/// from every simple fraction, so that no round coordinate lies on a cell's boundary.
pub(super) const CELL_OFFSET: f64 = 0.381_966_011_250_105;

/// Puts each layer's strips in id order ([`order`]).
pub(super) fn number(mesh: &Mesh, layers: &mut [Vec<Strip>; 2]) {
    for strips in layers.iter_mut() {
        let order = order(mesh, strips);
        let mut taken: Vec<Option<Strip>> = std::mem::take(strips).into_iter().map(Some).collect();
        *strips = order.into_iter().map(|k| taken[k].take().expect("a permutation")).collect();
    }
}

/// The indices of `strips` (one layer's) in id order, as the module documentation describes:
/// a permutation of `0..strips.len()`.
pub(super) fn order(mesh: &Mesh, strips: &[Strip]) -> Vec<usize> {
    let centres: Vec<DVec3> = strips.iter().map(|s| centre(mesh, &s.faces)).collect();
    let edge = mesh.average_edge_length();
    let width = cell_width(edge);
    // The axes the centres spread along (in `AXES` order), then the flat ones.
    let (lo, hi) = centres
        .iter()
        .fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), &c| {
            (lo.min(c), hi.max(c))
        });
    let spread = |k: usize| hi[k] - lo[k] >= edge;
    let live: Vec<usize> = AXES.into_iter().filter(|&k| spread(k)).collect();
    let flat: Vec<usize> = AXES.into_iter().filter(|&k| !spread(k)).collect();
    let cell = |c: DVec3| -> Vec<i64> {
        live.iter().map(|&k| (c[k] / width + CELL_OFFSET).floor() as i64).collect()
    };
    let cells: Vec<Vec<i64>> = centres.iter().map(|&c| cell(c)).collect();
    let smallest: Vec<Vec<DVec3>> = strips
        .iter()
        .map(|s| s.faces.iter().map(|&f| sorted_corners(mesh, f)).min_by(|p, q| by_corners(p, q)))
        .map(Option::unwrap_or_default)
        .collect();
    let mut order: Vec<usize> = (0..strips.len()).collect();
    order.sort_by(|&i, &j| {
        let exact = |o: Ordering, &k: &usize| o.then(centres[i][k].total_cmp(&centres[j][k]));
        cells[i]
            .cmp(&cells[j])
            .then_with(|| live.iter().chain(&flat).fold(Ordering::Equal, exact))
            .then_with(|| by_corners(&smallest[i], &smallest[j]))
            .then_with(|| strips[i].faces.cmp(&strips[j].faces))
    });
    order
}

/// The width of a cell: the power of two nearest `edge` (1 mm for a mesh without edges), so
/// that the small change an edit makes to the mean edge length does not move the grid.
pub(super) fn cell_width(edge: f64) -> f64 {
    if !(edge.is_finite() && edge > 0.0) {
        return 1.0;
    }
    let mut width = 1.0;
    while width * std::f64::consts::SQRT_2 < edge {
        width *= 2.0;
    }
    while width / std::f64::consts::SQRT_2 > edge {
        width /= 2.0;
    }
    width
}

/// A strip's centre: its faces' centroids weighted by area, summed in the order of the
/// centroids' positions, so the rounding does not depend on face ids. The plain mean of the
/// centroids should every face have zero area.
pub(super) fn centre(mesh: &Mesh, faces: &[FaceId]) -> DVec3 {
    let mut parts: Vec<(DVec3, f64)> = faces
        .iter()
        .map(|&f| {
            let corners = corners(mesh, f);
            let mut sorted = corners.clone();
            sorted.sort_by(|&p, &q| by_position(p, q));
            let centroid = sorted.iter().copied().sum::<DVec3>() / sorted.len() as f64;
            let area = crate::mesh::newell_normal(corners.iter().copied()).length() / 2.0;
            (centroid, area)
        })
        .collect();
    parts.sort_by(|(p, a), (q, b)| by_position(*p, *q).then(a.total_cmp(b)));
    let total: f64 = parts.iter().map(|&(_, a)| a).sum();
    if total > 0.0 {
        parts.iter().map(|&(c, a)| c * a).sum::<DVec3>() / total
    } else {
        parts.iter().map(|&(c, _)| c).sum::<DVec3>() / parts.len().max(1) as f64
    }
}

/// A face's corner positions in their cyclic order from the smallest, so they do not depend on
/// where the mesh file starts the face.
fn corners(mesh: &Mesh, f: FaceId) -> Vec<DVec3> {
    let mut corners: Vec<DVec3> = mesh.face(f).iter().map(|&v| mesh.position(v)).collect();
    let first =
        (0..corners.len()).min_by(|&i, &j| by_position(corners[i], corners[j])).unwrap_or(0);
    corners.rotate_left(first);
    corners
}

/// A face's corner positions, sorted.
fn sorted_corners(mesh: &Mesh, f: FaceId) -> Vec<DVec3> {
    let mut corners: Vec<DVec3> = mesh.face(f).iter().map(|&v| mesh.position(v)).collect();
    corners.sort_by(|&p, &q| by_position(p, q));
    corners
}

/// Positions compared coordinate by coordinate, x first.
fn by_position(p: DVec3, q: DVec3) -> Ordering {
    p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)).then(p.z.total_cmp(&q.z))
}

/// Sorted corner lists compared position by position, then by length.
fn by_corners(p: &[DVec3], q: &[DVec3]) -> Ordering {
    p.iter()
        .zip(q)
        .map(|(&a, &b)| by_position(a, b))
        .find(|o| o.is_ne())
        .unwrap_or(p.len().cmp(&q.len()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    /// A mesh and the strips of a quad grid: its rows (`rows`), or its columns.
    fn grid(rows: bool) -> (Mesh, Vec<Strip>) {
        let (nx, ny) = (6, 4);
        let mesh = shapes::quad_grid(nx, ny, 10.0).to_mesh();
        // Group faces by the cell their centroid lies in.
        let mut strips: Vec<Strip> = (0..if rows { ny } else { nx })
            .map(|_| Strip { faces: Vec::new(), folds: Vec::new() })
            .collect();
        for f in mesh.face_ids() {
            let c = mesh.face_centroid(f);
            let k = if rows { c.y } else { c.x } / 10.0;
            strips[k as usize].faces.push(f);
        }
        (mesh, strips)
    }

    fn is_permutation(order: &[usize], n: usize) -> bool {
        let mut sorted = order.to_vec();
        sorted.sort_unstable();
        sorted == (0..n).collect::<Vec<_>>()
    }

    #[test]
    fn rows_are_numbered_along_the_axis_they_spread_on_and_columns_too() {
        for rows in [true, false] {
            let (mesh, mut strips) = grid(rows);
            // Given in reverse, numbered from the smallest coordinate up.
            strips.reverse();
            let order = order(&mesh, &strips);
            assert!(is_permutation(&order, strips.len()));
            let along = |k: usize| {
                let c = centre(&mesh, &strips[k].faces);
                if rows { c.y } else { c.x }
            };
            assert!(order.windows(2).all(|w| along(w[0]) < along(w[1])), "rows {rows}: {order:?}");
        }
    }

    #[test]
    fn the_order_is_of_positions_not_of_face_or_strip_ids() {
        let shape = shapes::jitter(&shapes::icosphere(2, 60.0), 3.0, 4);
        let mesh = shape.to_mesh();
        // Strips: faces grouped by a coarse cell of their centroids, so they spread in 3D.
        let mut groups = std::collections::BTreeMap::<[i64; 3], Vec<FaceId>>::new();
        for f in mesh.face_ids() {
            let c = mesh.face_centroid(f) / 25.0;
            groups.entry([c.x, c.y, c.z].map(|x| x.floor() as i64)).or_default().push(f);
        }
        let strips: Vec<Strip> =
            groups.into_values().map(|faces| Strip { faces, folds: Vec::new() }).collect();
        let first = order(&mesh, &strips);
        assert!(is_permutation(&first, strips.len()));
        assert_eq!(order(&mesh, &strips), first, "deterministic");

        // The same faces listed backwards and each turned by a corner, the strips reversed.
        let n = shape.faces.len() as u32;
        let faces = shape
            .faces
            .iter()
            .rev()
            .map(|f| {
                let mut f = f.clone();
                f.rotate_left(1);
                f
            })
            .collect();
        let other = shapes::MeshData { vertices: shape.vertices.clone(), faces }.to_mesh();
        let moved: Vec<Strip> = strips
            .iter()
            .rev()
            .map(|s| {
                let mut faces: Vec<FaceId> = s.faces.iter().map(|f| FaceId(n - 1 - f.0)).collect();
                faces.sort_unstable();
                Strip { faces, folds: Vec::new() }
            })
            .collect();
        let again = order(&other, &moved);
        let k = strips.len() - 1;
        assert_eq!(again.iter().map(|&i| k - i).collect::<Vec<_>>(), first);
        // Bit for bit the same centres.
        for (s, t) in strips.iter().zip(moved.iter().rev()) {
            assert_eq!(centre(&mesh, &s.faces), centre(&other, &t.faces));
        }
    }

    #[test]
    fn numbering_permutes_each_layer() {
        let (mesh, rows) = grid(true);
        let (_, columns) = grid(false);
        let mut layers = [rows.iter().rev().cloned().collect(), columns.clone()];
        number(&mesh, &mut layers);
        assert_eq!(layers[0], rows);
        assert_eq!(layers[1], columns);
    }

    #[test]
    fn strips_tied_along_an_axis_keep_their_order_when_one_moves_a_hair() {
        // The left and right halves of the first row tie exactly in y; the left comes first,
        // by x. Moved a hair to +y, an order by the exact y would put it second.
        let (mesh, rows) = grid(true);
        let (left, right): (Vec<FaceId>, Vec<FaceId>) =
            rows[0].faces.iter().partition(|&&f| mesh.face_centroid(f).x < 30.0);
        let mut strips = vec![
            Strip { faces: right, folds: Vec::new() },
            Strip { faces: left, folds: Vec::new() },
        ];
        strips.extend(rows[1..].iter().cloned());
        let before = order(&mesh, &strips);
        assert_eq!(before[..2], [1, 0]);
        let mut vertices = mesh.vertices().to_vec();
        let v = vertices.iter().position(|p| *p == DVec3::new(10.0, 10.0, 0.0)).expect("vertex");
        vertices[v].y += 1e-3;
        let moved = Mesh::new_validated(vertices, &mesh.face_lists());
        assert!(centre(&moved, &strips[1].faces).y > centre(&moved, &strips[0].faces).y);
        assert_eq!(order(&moved, &strips), before);
    }

    #[test]
    fn cells_are_powers_of_two_near_the_mean_edge() {
        assert_eq!(cell_width(10.0), 8.0);
        assert_eq!(cell_width(12.0), 16.0);
        assert_eq!(cell_width(0.3), 0.25);
        assert_eq!(cell_width(0.0), 1.0);
        assert_eq!(cell_width(f64::NAN), 1.0);
    }
}

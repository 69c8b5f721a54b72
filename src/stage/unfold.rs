//! Stage 4, `unfold`: each strip flattened from its layer's offset mesh, face by face from exact
//! edge lengths, and checked for self-overlap with robust predicates.

use crate::geom::DVec2;
use crate::mesh::FaceId;

/// A face laid flat.
#[derive(Clone, Debug, PartialEq)]
pub struct NetFace {
    /// The mesh face.
    pub face: FaceId,
    /// One point per face vertex, in the face's vertex order. In a net (y up) faces run
    /// counter-clockwise; on a sheet (y down) the same picture has them clockwise.
    pub points: Vec<DVec2>,
}

/// Where a strip's tag goes: inside one face, along a baseline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TagAnchor {
    /// Centre of the text.
    pub position: DVec2,
    /// Unit direction of the text baseline (left to right as read).
    pub direction: DVec2,
    /// Largest letter height that keeps the text inside the face.
    pub max_height: f64,
    /// Longest text width (mm) that keeps the text inside the face at `max_height`.
    pub max_width: f64,
}

/// One strip laid flat.
#[derive(Clone, Debug, PartialEq)]
pub struct Net {
    /// Faces in unfolding order (the root first).
    pub faces: Vec<NetFace>,
    /// Outline segments: edges that are not folds of this strip (to be cut).
    pub cuts: Vec<[DVec2; 2]>,
    /// Fold segments: edges shared by two faces of this strip (to be scored).
    pub folds: Vec<[DVec2; 2]>,
    /// Where the tag goes.
    pub tag: TagAnchor,
}

use crate::diagnostic::Diagnostic;
use crate::flat;
use crate::geom::{Bounds, DVec3, convex_interiors_overlap};
use crate::mesh::Mesh;
use crate::stage::Layer;
use crate::stage::dual::{ConnectionId, DualGraph};
use crate::stage::offset::OffsetMeshes;
use crate::stage::strips::{Strip, StripSets};

/// Bump when nets change for the same inputs.
pub const VERSION: u32 = 1;

/// The nets of both layers of one model, parallel to the strip sets' layers.
#[derive(Clone, Debug, PartialEq)]
pub struct Nets {
    /// Layer A and layer B nets; net `k` of a layer is that layer's strip `k`.
    pub layers: [Vec<Net>; 2],
}

/// Unfolds every strip from its layer's offset mesh and checks each net for self-overlap with
/// exact predicates. Fails if a net overlaps itself (strip selection leaves a clearance, so that
/// means the thickness offset distorted the strip more than expected).
pub fn unfold(
    mesh: &Mesh,
    dual: &DualGraph,
    strips: &StripSets,
    offsets: &OffsetMeshes,
) -> Result<Nets, Diagnostic> {
    let mut layers: [Vec<Net>; 2] = [Vec::new(), Vec::new()];
    for layer in Layer::BOTH {
        let points = &offsets.layers[layer.index()];
        let mut fold_neighbours: Vec<Vec<ConnectionId>> = vec![Vec::new(); mesh.face_count()];
        for strip in strips.layer(layer) {
            for &c in &strip.folds {
                let [f, g] = dual.connection(c).faces;
                fold_neighbours[f.index()].push(c);
                fold_neighbours[g.index()].push(c);
            }
        }
        for (k, strip) in strips.layer(layer).iter().enumerate() {
            let net = unfold_strip(mesh, dual, points, strip, &fold_neighbours);
            if let Some((f, g)) = first_overlap(&net) {
                return Err(Diagnostic::error(format!(
                    "strip {}{} overlaps itself after thickness compensation (faces {} and {})",
                    layer.letter(),
                    k + 1,
                    f.0,
                    g.0
                ))
                .with_help(
                    "try a smaller `compensation`; this is a limit of twofold, please report it",
                ));
            }
            debug_assert!(invariants::net_is_isometric(mesh, points, &net, 1e-6));
            layers[layer.index()].push(net);
        }
    }
    Ok(Nets { layers })
}

fn unfold_strip(
    mesh: &Mesh,
    dual: &DualGraph,
    points: &[DVec3],
    strip: &Strip,
    fold_neighbours: &[Vec<ConnectionId>],
) -> Net {
    let root = strip.faces[0];
    let mut faces = vec![NetFace { face: root, points: flat::place_root(mesh, points, root) }];
    // Depth-first, children in connection order: a deterministic tree walk.
    let mut stack = vec![(0usize, None::<ConnectionId>)];
    while let Some((slot, via)) = stack.pop() {
        let f = faces[slot].face;
        for &c in fold_neighbours[f.index()].iter().rev() {
            if Some(c) == via {
                continue;
            }
            let connection = dual.connection(c);
            let g = connection.other(f);
            let [a, b] = connection.edge;
            let parent = &faces[slot].points;
            let (Some(pa), Some(pb)) =
                (flat::point_of(mesh, f, parent, a), flat::point_of(mesh, f, parent, b))
            else {
                continue;
            };
            let placed = flat::place_across(mesh, points, g, (a, pa), (b, pb));
            faces.push(NetFace { face: g, points: placed });
            stack.push((faces.len() - 1, Some(c)));
        }
    }

    let mut cuts = Vec::new();
    let mut folds = Vec::new();
    for net_face in &faces {
        let f = net_face.face;
        let verts = mesh.face(f);
        for i in 0..verts.len() {
            let j = (i + 1) % verts.len();
            let (a, b) = (verts[i], verts[j]);
            let segment = [net_face.points[i], net_face.points[j]];
            let fold = fold_neighbours[f.index()].iter().find(|&&c| {
                let e = dual.connection(c).edge;
                (e[0] == a && e[1] == b) || (e[0] == b && e[1] == a)
            });
            match fold {
                Some(&c) => {
                    if dual.connection(c).faces[0] == f {
                        folds.push(segment);
                    }
                }
                None => cuts.push(segment),
            }
        }
    }
    let tag = tag_anchor(&faces);
    Net { faces, cuts, folds, tag }
}

/// The tag goes in the face with the largest inscribed circle, along its longest edge.
fn tag_anchor(faces: &[NetFace]) -> TagAnchor {
    let mut best = TagAnchor {
        position: faces[0].points[0],
        direction: DVec2::X,
        max_height: 0.0,
        max_width: 0.0,
    };
    let mut best_radius = -1.0;
    for face in faces {
        let p = &face.points;
        let n = p.len();
        let centre = if n == 3 {
            let (la, lb, lc) = (p[1].distance(p[2]), p[2].distance(p[0]), p[0].distance(p[1]));
            (p[0] * la + p[1] * lb + p[2] * lc) / (la + lb + lc)
        } else {
            p.iter().copied().sum::<DVec2>() / n as f64
        };
        let mut radius = f64::INFINITY;
        let mut longest = (0.0, DVec2::X);
        for i in 0..n {
            let d = p[(i + 1) % n] - p[i];
            let len = d.length();
            if len > 0.0 {
                radius = radius.min((centre - p[i]).perp_dot(d).abs() / len);
                if len > longest.0 {
                    longest = (len, d / len);
                }
            }
        }
        if radius > best_radius {
            best_radius = radius;
            let direction = if longest.1.x < 0.0 { -longest.1 } else { longest.1 };
            // A text box of 0.7 r × 1.7 r centred on the incircle stays inside it.
            best = TagAnchor {
                position: centre,
                direction,
                max_height: 0.7 * radius,
                max_width: 1.7 * radius,
            };
        }
    }
    best
}

/// The first pair of faces of a net whose interiors overlap (exact predicates).
fn first_overlap(net: &Net) -> Option<(crate::mesh::FaceId, crate::mesh::FaceId)> {
    let boxes: Vec<Bounds> =
        net.faces.iter().map(|f| Bounds::of(f.points.iter().copied())).collect();
    // Sweep over x: sort by min x, compare with the faces whose x-range is still open.
    let mut order: Vec<usize> = (0..net.faces.len()).collect();
    order.sort_by(|&i, &j| boxes[i].min.x.total_cmp(&boxes[j].min.x).then(i.cmp(&j)));
    let mut open: Vec<usize> = Vec::new();
    for &i in &order {
        open.retain(|&j| boxes[j].max.x > boxes[i].min.x);
        for &j in &open {
            let overlap_y = boxes[j].max.y > boxes[i].min.y && boxes[i].max.y > boxes[j].min.y;
            if overlap_y && convex_interiors_overlap(&net.faces[i].points, &net.faces[j].points) {
                return Some((
                    net.faces[i].face.min(net.faces[j].face),
                    net.faces[i].face.max(net.faces[j].face),
                ));
            }
        }
        open.push(i);
    }
    None
}

/// The nets' invariants as named predicates.
pub mod invariants {
    use super::*;

    /// Every placed face has the edge lengths and diagonals of its offset face, within `tol` mm.
    pub fn net_is_isometric(mesh: &Mesh, points: &[DVec3], net: &Net, tol: f64) -> bool {
        net.faces.iter().all(|nf| {
            let verts = mesh.face(nf.face);
            (0..verts.len()).all(|i| {
                (i + 1..verts.len()).all(|j| {
                    let d3 = points[verts[i].index()].distance(points[verts[j].index()]);
                    let d2 = nf.points[i].distance(nf.points[j]);
                    (d3 - d2).abs() <= tol * (1.0 + d3)
                })
            })
        })
    }

    /// No two faces of the net overlap.
    pub fn net_has_no_overlap(net: &Net) -> bool {
        first_overlap(net).is_none()
    }
}

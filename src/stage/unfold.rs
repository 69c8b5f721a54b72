//! The `unfold` stage: each strip flattened from its layer's offset mesh, face by face from exact
//! edge lengths, and checked for self-overlap with robust predicates.

use crate::geom::DVec2;

/// A face laid flat.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NetFace {
    /// The mesh face.
    pub face: FaceId,
    /// One point per face vertex, in the face's vertex order. In a net (y up) faces run
    /// counter-clockwise; on a sheet (y down) the same picture has them clockwise.
    pub points: Vec<DVec2>,
    /// The face's opening (`[openings]`, see [`crate::stage::openings`]): a hole to cut, in the
    /// same coordinates as `points`; `None` for most faces.
    pub opening: Option<Vec<DVec2>>,
}

/// Where a strip's tag goes: inside one face, along a baseline.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Net {
    /// Faces in unfolding order (the root first).
    pub faces: Vec<NetFace>,
    /// Outline segments: edges that are not folds of this strip (to be cut).
    pub cuts: Vec<[DVec2; 2]>,
    /// Fold segments: edges shared by two faces of this strip (to be scored).
    pub folds: Vec<Fold>,
    /// Where the tag goes.
    pub tag: TagAnchor,
    /// Where mating marks go: edges other strips of the layer lie across.
    #[serde(default)]
    pub marks: Vec<crate::stage::marks::MarkSite>,
}

/// One fold of a net: where it lies, which way it folds and how far.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fold {
    /// The fold line's two ends (the shared edge's corners).
    pub segment: [DVec2; 2],
    /// Mountain or valley, seen from the side of the sheet facing up (`folds::kind`).
    pub kind: FoldKind,
    /// Degrees away from flat: 0 for coplanar faces, up to 180.
    pub angle: f64,
}

use rayon::prelude::*;

use crate::diagnostic::Diagnostic;
use crate::flat;
use crate::geom::{Bounds, DVec3, net_faces_overlap};
use crate::mesh::{FaceId, Mesh};
use crate::stage::Layer;
use crate::stage::dual::{ConnectionId, DualGraph};
use crate::stage::folds::{self, FoldKind};
use crate::stage::offset::OffsetMeshes;
use crate::stage::strips::{Strip, StripSets};

/// Bump when nets change for the same inputs.
pub const VERSION: u32 = 6;

/// The nets of both layers of one model, parallel to the strip sets' layers.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Nets {
    /// Layer A and layer B nets; net `k` of a layer is that layer's strip `k`.
    pub layers: [Vec<Net>; 2],
}

/// The unfold stage's result: the nets and the strips they were made from.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Unfolded {
    /// The strips, as selected, except where a net overlapped itself: that strip was cut where
    /// the other layer folds, the part holding its smallest face keeping its index and the
    /// others appended to its layer by their smallest face.
    pub strips: StripSets,
    /// One net per strip.
    pub nets: Nets,
    /// Strips that had to be cut.
    pub warnings: Vec<Diagnostic>,
}

/// Unfolds every strip from its layer's offset mesh and checks each net for self-overlap.
///
/// Strip selection keeps a clearance so that the thickness offset cannot make a strip overlap
/// itself, but a strongly irregular mesh can beat it. Such a strip is cut where the other layer
/// folds, so every connection stays folded in one layer (`split`); layer A is unfolded
/// first, so layer B's cuts avoid the connections A had to cut. Only where the overlapping
/// faces are joined by folds of this layer alone is a connection lost: it is reported as
/// unconnected, with a warning. The nets are always valid.
pub fn unfold(
    mesh: &Mesh,
    dual: &DualGraph,
    strips: &StripSets,
    offsets: &OffsetMeshes,
) -> Unfolded {
    let mut layers: [Vec<Net>; 2] = [Vec::new(), Vec::new()];
    let mut final_strips = strips.layers.clone();
    let mut warnings = Vec::new();
    for layer in Layer::BOTH {
        let points = &offsets.layers[layer.index()];
        // Layer A is unfolded first, so B's cuts see A's folds as they end up.
        let mut other_folds = vec![false; dual.connections.len()];
        for strip in &final_strips[1 - layer.index()] {
            for &c in &strip.folds {
                other_folds[c.index()] = true;
            }
        }
        let strips = &mut final_strips[layer.index()];
        let mut fold_neighbours: Vec<Vec<ConnectionId>> = vec![Vec::new(); mesh.face_count()];
        for strip in strips.iter() {
            for &c in &strip.folds {
                let [f, g] = dual.connection(c).faces;
                fold_neighbours[f.index()].push(c);
                fold_neighbours[g.index()].push(c);
            }
        }
        let nets = &mut layers[layer.index()];
        // Each strip unfolds from its own folds: the layer's strips in parallel, then in
        // order; a strip cut in parts changes only its own folds, and its parts (added at the
        // end) unfold in turn.
        let unfold_one = |strip: &Strip, fold_neighbours: &[Vec<ConnectionId>]| {
            let (net, parents) = unfold_strip(mesh, dual, points, strip, fold_neighbours);
            let pairs = overlaps(mesh, &net);
            (net, parents, pairs)
        };
        let mut unfolded: Vec<Option<_>> =
            strips.par_iter().map(|strip| Some(unfold_one(strip, &fold_neighbours))).collect();
        let mut k = 0;
        while k < strips.len() {
            let (net, parents, pairs) = match unfolded.get_mut(k).and_then(Option::take) {
                Some(done) => done,
                None => unfold_one(&strips[k], &fold_neighbours),
            };
            if pairs.is_empty() {
                debug_assert!(invariants::net_is_isometric(mesh, points, &net, 1e-6));
                nets.push(net);
                k += 1;
                continue;
            }
            // Cut the strip where the other layer folds, so that no connection is lost, and
            // unfold its root's part again: every part is checked again like any strip.
            let Split { parts, cut } = split(&net, &parents, &pairs, &other_folds);
            for c in &cut {
                let [f, g] = dual.connection(*c).faces;
                fold_neighbours[f.index()].retain(|x| x != c);
                fold_neighbours[g.index()].retain(|x| x != c);
            }
            let (first, last) =
                (layer.strip_id(strips.len()), layer.strip_id(strips.len() + parts.len() - 2));
            let new = if first == last {
                format!("new strip {first}")
            } else {
                format!("new strips {first} to {last}")
            };
            warnings.push(Diagnostic::warning(format!(
                "strip {} overlapped itself after thickness compensation and was cut in {} ({new})",
                layer.strip_id(k),
                parts.len(),
            )));
            let mut parts = parts.into_iter();
            strips[k] = parts.next().expect("a split keeps the root's part");
            strips.extend(parts);
        }
    }
    for layer in Layer::BOTH {
        let (strips, nets) = (&final_strips[layer.index()], &mut layers[layer.index()]);
        let sites = crate::stage::marks::sites(mesh, dual, strips, nets);
        nets.iter_mut().zip(sites).for_each(|(net, sites)| net.marks = sites);
    }
    let mut folded = vec![false; dual.connections.len()];
    for strip in final_strips.iter().flatten() {
        for c in &strip.folds {
            folded[c.index()] = true;
        }
    }
    let unconnected: Vec<ConnectionId> = folded
        .iter()
        .enumerate()
        .filter(|(_, f)| !**f)
        .map(|(id, _)| ConnectionId(id as u32))
        .collect();
    let mut strip_warnings = strips.warnings.clone();
    if unconnected.len() > strips.unconnected.len() {
        strip_warnings.push(Diagnostic::warning(format!(
            "{} more connections are folded in neither layer after those cuts",
            unconnected.len() - strips.unconnected.len()
        )));
    }
    let strips = StripSets {
        layers: final_strips,
        unconnected,
        warnings: strip_warnings,
        algorithm: strips.algorithm,
        trials: strips.trials.clone(),
        footprint: strips.footprint,
    };
    debug_assert!(crate::stage::strips::invariants::hold(mesh, dual, &strips));
    Unfolded { strips, nets: Nets { layers }, warnings }
}

/// A strip whose net overlaps itself, cut.
struct Split {
    /// The parts: the one holding the root (the strip's smallest face) first, so it keeps the
    /// strip's id, then the others by their smallest face.
    parts: Vec<Strip>,
    /// The connections cut, sorted.
    cut: Vec<ConnectionId>,
}

/// Cuts a strip whose net overlaps itself (`pairs`: the overlapping faces, as net slots) into
/// parts that do not, losing no connection where the other layer folds one that separates them
/// (`other_folds`, by connection).
///
/// Faces are taken in unfolding order (parents first), each joining its parent's part. A net
/// is fixed by its tree, so a face `s` that overlaps faces `o` already in that part is
/// separated from each only by a cut on the tree path between them. Of the connections on
/// those paths that the other layer folds, the one on the most paths is cut, ties going to the
/// one on the way from `s` back to the root, nearest `s` (cut as late as possible: along a
/// chain, the greedy rule that stabs intervals with the fewest cuts), then to the one nearest
/// `o`; again until `s` overlaps nothing in its part. A cut moves the faces placed so far below
/// it into a new part, so every part is a piece of a part that did not overlap, less the faces
/// `s` overlaps: none overlaps. Only where no connection on the path to an overlapping face is
/// folded by the other layer is `s` cut off at its own fold, which loses that connection (the
/// caller reports it).
fn split(
    net: &Net,
    parents: &[Option<(usize, ConnectionId)>],
    pairs: &[(usize, usize)],
    other_folds: &[bool],
) -> Split {
    let n = net.faces.len();
    // Parents come before their children in unfolding order.
    let parent = |s: usize| parents[s].map_or(0, |(p, _)| p);
    let connection = |s: usize| parents[s].map(|(_, c)| c);
    let mut depth = vec![0usize; n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for s in 1..n {
        depth[s] = depth[parent(s)] + 1;
        children[parent(s)].push(s);
    }
    // The faces each face overlaps that come before it.
    let mut earlier: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(a, b) in pairs {
        earlier[a.max(b)].push(a.min(b));
    }
    earlier.iter_mut().for_each(|o| o.sort_unstable());

    // A tree edge is named by its child's slot; `part_of` is set for the faces placed so far.
    let mut part_of = vec![usize::MAX; n];
    part_of[0] = 0;
    let mut parts = 1;
    let mut cut_at = vec![false; n];
    for s in 1..n {
        part_of[s] = part_of[parent(s)];
        loop {
            let clashing: Vec<usize> =
                earlier[s].iter().copied().filter(|&o| part_of[o] == part_of[s]).collect();
            if clashing.is_empty() {
                break;
            }
            // Each candidate: the paths it lies on and whether it is on `s`'s way to the root;
            // ranked by those, then by depth (nearest `s`, or `o`), then by slot.
            let mut candidates: std::collections::BTreeMap<usize, (usize, bool)> =
                std::collections::BTreeMap::new();
            for &o in &clashing {
                let (mut a, mut b) = (s, o);
                while a != b {
                    let (edge, from_s) = if depth[a] >= depth[b] {
                        let edge = a;
                        a = parent(a);
                        (edge, true)
                    } else {
                        let edge = b;
                        b = parent(b);
                        (edge, false)
                    };
                    if connection(edge).is_some_and(|c| other_folds[c.index()]) {
                        candidates.entry(edge).or_insert((0, from_s)).0 += 1;
                    }
                }
            }
            let best = candidates
                .iter()
                .max_by_key(|&(&edge, &(paths, from_s))| (paths, from_s, depth[edge], edge))
                .map(|(&edge, _)| edge);
            // No connection the other layer folds separates them: `s` leaves at its own fold.
            let edge = best.unwrap_or(s);
            cut_at[edge] = true;
            // The faces placed so far that hang from `edge` inside the part leave with it.
            let (old, new) = (part_of[edge], parts);
            parts += 1;
            let mut stack = vec![edge];
            while let Some(x) = stack.pop() {
                part_of[x] = new;
                stack.extend(
                    children[x]
                        .iter()
                        .copied()
                        .filter(|&y| y <= s && !cut_at[y] && part_of[y] == old),
                );
            }
        }
    }

    let mut members: Vec<Vec<usize>> = vec![Vec::new(); parts];
    for s in 0..n {
        members[part_of[s]].push(s);
    }
    let mut strips: Vec<Strip> = members
        .iter()
        .filter(|slots| !slots.is_empty())
        .map(|slots| {
            let mut faces: Vec<FaceId> = slots.iter().map(|&s| net.faces[s].face).collect();
            faces.sort_unstable();
            let mut folds: Vec<ConnectionId> = slots
                .iter()
                .filter(|&&s| s != 0 && !cut_at[s])
                .filter_map(|&s| connection(s))
                .collect();
            folds.sort_unstable();
            Strip { faces, folds }
        })
        .collect();
    // Part 0 holds the root (no cut is above it) and keeps the strip's id; then by smallest face.
    strips[1..].sort_by_key(|strip| strip.faces[0]);
    let mut cut: Vec<ConnectionId> = (1..n).filter(|&s| cut_at[s]).filter_map(connection).collect();
    cut.sort_unstable();
    Split { parts: strips, cut }
}

fn shares_vertex(mesh: &Mesh, f: FaceId, g: FaceId) -> bool {
    let other = mesh.face(g);
    mesh.face(f).iter().any(|v| other.contains(v))
}

/// Lays a strip flat, depth-first from its smallest face. Also returns, per net face, the slot
/// of its parent and the fold between them.
fn unfold_strip(
    mesh: &Mesh,
    dual: &DualGraph,
    points: &[DVec3],
    strip: &Strip,
    fold_neighbours: &[Vec<ConnectionId>],
) -> (Net, Vec<Option<(usize, ConnectionId)>>) {
    let root = strip.faces[0];
    let mut faces =
        vec![NetFace { face: root, points: flat::place_root(mesh, points, root), opening: None }];
    let mut parents = vec![None];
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
            faces.push(NetFace { face: g, points: placed, opening: None });
            parents.push(Some((slot, c)));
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
                    let connection = dual.connection(c);
                    if connection.faces[0] == f {
                        let g = connection.other(f);
                        let (convex, angle) = folds::dihedral(mesh, points, f, g, [a, b]);
                        // Laid outward side up; `stage::sides` mirrors sheets cut the other way.
                        let kind = folds::kind(false, convex);
                        folds.push(Fold { segment, kind, angle });
                    }
                }
                None => cuts.push(segment),
            }
        }
    }
    let tag = tag_anchor(&faces);
    (Net { faces, cuts, folds, tag, marks: Vec::new() }, parents)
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

/// Every pair of faces of a net whose interiors overlap (exact predicates), as net slots, each
/// pair once, in sweep order.
fn overlaps(mesh: &Mesh, net: &Net) -> Vec<(usize, usize)> {
    let boxes: Vec<Bounds> =
        net.faces.iter().map(|f| Bounds::of(f.points.iter().copied())).collect();
    // Sweep over x: sort by min x, compare with the faces whose x-range is still open.
    let mut order: Vec<usize> = (0..net.faces.len()).collect();
    order.sort_by(|&i, &j| boxes[i].min.x.total_cmp(&boxes[j].min.x).then(i.cmp(&j)));
    let mut open: Vec<usize> = Vec::new();
    let mut pairs = Vec::new();
    for &i in &order {
        open.retain(|&j| boxes[j].max.x > boxes[i].min.x);
        for &j in &open {
            let overlap_y = boxes[j].max.y > boxes[i].min.y && boxes[i].max.y > boxes[j].min.y;
            let (fi, fj) = (net.faces[i].face, net.faces[j].face);
            let share = shares_vertex(mesh, fi, fj);
            if overlap_y && net_faces_overlap(&net.faces[i].points, &net.faces[j].points, share) {
                pairs.push((i, j));
            }
        }
        open.push(i);
    }
    pairs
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
    pub fn net_has_no_overlap(mesh: &Mesh, net: &Net) -> bool {
        overlaps(mesh, net).is_empty()
    }
}

#[cfg(test)]
mod tests;

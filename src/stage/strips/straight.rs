//! The `straight` strip algorithm: two layers of chains laid along a smooth direction field,
//! so that they unfold straight, then cut for the sheet.
//!
//! A strip's unfolded centreline bends as much as its path bends sideways on the surface, so
//! the rows follow the smoothest line field of the mesh (`field.rs`). On a triangle mesh:
//!
//! 1. **Layer A's sides.** Each face leaves one connection unfolded in A, its *side*: the
//!    sides are a heavy matching of the dual graph (`matching.rs`), heaviest where the edge
//!    runs along the field, so every face with a partner folds its two other connections and
//!    A is a set of rings and paths running along the field: the zigzag rows of a grid, found
//!    on any triangulation. A face left without a partner takes its edge most along the field.
//! 2. **Layer B's sides**, one per face among its A folds (B must fold every A side, so no
//!    connection is lost): chosen along each of A's rows by a small dynamic programme, in the
//!    phase whose sides run most along the field turned by a fixed angle (60° either way or
//!    90°: the other line families of a triangle or square grid). B then folds everything but
//!    its sides: its rows cross A's, and every connection that is neither layer's side is
//!    folded by both (where either layer may later be cut).
//! 3. **Geometry.** Each layer is laid flat row by row in path order, checked for overlap only.
//!    A ring is opened at a shared connection; where a row would overlap itself at a
//!    connection only it folds, the shared connection before it is cut instead and the layer
//!    laid again.
//! 4. **Cut for the sheet** (`cut.rs`): both layers' rows are cut where the other layer folds,
//!    into pieces that fit the sheet, trading pieces against sheet area.
//!
//! Meshes with faces of four or more sides get the same field, greedily: each layer folds its
//! connections in order of how much they cross its field. Every turn of B's field is tried
//! (in parallel) and each result returned; the caller keeps the best.

use rayon::prelude::*;

use crate::geom::DVec3;
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::{ConnectionId, DualGraph};

use super::field::{self, LineField};
use super::folding::Folding;
use super::matching::heavy_matching;
use super::patch::{PatchRules, Patches};
use super::sets::{assemble, strips_of_folds};
use super::sheet::{TooLarge, patch_rules, singletons};
use super::{Algorithm, StripOptions, StripSets};

/// Rounds of laying a layer flat again with its cuts moved to shared connections.
const RETRY_ROUNDS: usize = 4;

/// B's field against A's, as the doubled angle's (cos, sin): +60°, −60°, +90°.
const TURNS: [(f64, f64); 3] =
    [(-0.5, 0.866_025_403_784_438_6), (-0.5, -0.866_025_403_784_438_6), (-1.0, 0.0)];

/// One result per turn of B's field (see the module doc).
pub(super) fn select_straight(
    mesh: &Mesh,
    dual: &DualGraph,
    options: &StripOptions,
) -> Result<Vec<StripSets>, TooLarge> {
    let fit = patch_rules(mesh, options);
    // Fails on a face too large for the sheet.
    drop(singletons(mesh, dual, fit)?);
    let open = PatchRules { width: f64::INFINITY, height: f64::INFINITY, ..fit };
    let singles = singletons(mesh, dual, open)?;
    let along = field::smoothest(mesh, dual);
    let triangles = mesh.face_ids().all(|f| mesh.face(f).len() == 3);
    let sides_a = triangles.then(|| a_sides(mesh, dual, &along));
    Ok(TURNS
        .par_iter()
        .map(|&(c, s)| {
            let across = along.turned(mesh, c, s);
            match &sides_a {
                Some(sides_a) => rows(mesh, dual, &singles, sides_a, &across),
                None => greedy(mesh, dual, &singles, [&along, &across]),
            }
        })
        .collect())
}

/// How much each connection's edge crosses a field: per connection, sin² of the angle between
/// the edge and the field's line, averaged over the two faces.
fn crossing(mesh: &Mesh, dual: &DualGraph, field: &LineField) -> Vec<f64> {
    dual.connections
        .iter()
        .map(|c| {
            let [a, b] = c.edge;
            let d: DVec3 = mesh.position(b) - mesh.position(a);
            let [f, g] = c.faces;
            (field::sin2(field.directions[f.index()], d)
                + field::sin2(field.directions[g.index()], d))
                / 2.0
        })
        .collect()
}

/// Per connection, whether it is a side of layer A (unfolded in A): the heavy matching along
/// the field, and for each face left without a partner its connection most along the field.
fn a_sides(mesh: &Mesh, dual: &DualGraph, along: &LineField) -> Vec<bool> {
    let parallel = side_margins(mesh, dual, along);
    let mates = heavy_matching(dual, &parallel);
    let mut side = vec![false; dual.connections.len()];
    for (f, mate) in mates.iter().enumerate() {
        let c =
            match mate {
                Some(c) => Some(*c),
                None => dual.connections_of(FaceId(f as u32)).iter().copied().max_by(|x, y| {
                    parallel[x.index()].total_cmp(&parallel[y.index()]).then(y.cmp(x))
                }),
            };
        if let Some(c) = c {
            side[c.index()] = true;
        }
    }
    side
}

/// How surely each connection is a side for the field: per face, the line through its
/// centroid along the field crosses two of its edges and misses the third (the side a row
/// along that line leaves uncrossed); an edge's margin is how far its nearer end lies from the
/// line, positive when the line misses the edge, negative when it crosses it, over the mean
/// edge length. A connection's weight is the sum of its two faces' margins.
fn side_margins(mesh: &Mesh, dual: &DualGraph, field: &LineField) -> Vec<f64> {
    let scale = mesh.average_edge_length().max(f64::MIN_POSITIVE);
    let margin = |f: FaceId, [a, b]: [crate::mesh::VertexId; 2]| {
        let face = mesh.face(f);
        let centre = mesh.face_centroid(f);
        let normal = mesh.face_area_normal_in(f, mesh.vertices()).normalize_or_zero();
        let across = normal.cross(field.directions[f.index()]);
        let d = |v: crate::mesh::VertexId| (mesh.position(v) - centre).dot(across);
        let (da, db) = (d(a), d(b));
        // The sign of the other corners (a triangle's third; for larger faces their sum).
        let rest: f64 = face.iter().filter(|&&v| v != a && v != b).map(|&v| d(v)).sum();
        let sigma = if rest > 0.0 { -1.0 } else { 1.0 };
        (da * sigma).min(db * sigma) / scale
    };
    dual.connections
        .iter()
        .map(|c| margin(c.faces[0], c.edge) + margin(c.faces[1], c.edge))
        .collect()
}

/// A row of a layer: its faces in path order and the connections between them; a ring repeats
/// its first face at the end.
struct Row {
    faces: Vec<FaceId>,
    via: Vec<ConnectionId>,
    ring: bool,
}

/// The rows (paths and rings) that a set of folds with at most two per face makes, each from
/// its smallest end (rings from their smallest face), in order of that face.
fn rows_of(dual: &DualGraph, folded: &[bool]) -> Vec<Row> {
    let n = dual.face_count();
    let folds = |f: FaceId| -> Vec<ConnectionId> {
        dual.connections_of(f).iter().copied().filter(|c| folded[c.index()]).collect()
    };
    let mut seen = vec![false; n];
    let mut rows = Vec::new();
    let walk = |start: FaceId, seen: &mut Vec<bool>| {
        let mut row = Row { faces: vec![start], via: Vec::new(), ring: false };
        seen[start.index()] = true;
        let (mut at, mut came) = (start, None);
        loop {
            let next = folds(at).into_iter().find(|&c| Some(c) != came);
            let Some(c) = next else { break };
            let g = dual.connection(c).other(at);
            row.via.push(c);
            row.faces.push(g);
            if seen[g.index()] {
                row.ring = g == start;
                break;
            }
            seen[g.index()] = true;
            (at, came) = (g, Some(c));
        }
        row
    };
    for f in (0..n as u32).map(FaceId) {
        if !seen[f.index()] && folds(f).len() <= 1 {
            rows.push(walk(f, &mut seen));
        }
    }
    for f in (0..n as u32).map(FaceId) {
        if !seen[f.index()] {
            rows.push(walk(f, &mut seen));
        }
    }
    rows
}

/// Layer B's sides along A's rows: per row, connections of the row such that every face keeps
/// at most two B folds, as few as possible, and among those the ones most along B's field.
fn b_sides(dual: &DualGraph, a_rows: &[Row], a_folded: &[bool], parallel: &[f64]) -> Vec<bool> {
    let mut side = vec![false; dual.connections.len()];
    // B folds every connection A does not, and every A fold that is not a B side; a face of k
    // connections with a A folds must so leave at least k − 2 of its A folds as B sides.
    let need = |f: FaceId| {
        let k = dual.connections_of(f).len();
        let a = dual.connections_of(f).iter().filter(|c| a_folded[c.index()]).count();
        k.saturating_sub(2).min(a)
    };
    for row in a_rows {
        let m = row.via.len();
        if m == 0 {
            continue;
        }
        // A side costs 1 (fewer sides: more shared folds, fewer B strips), a little more the
        // less it runs along B's field.
        let cost = |k: usize| 1.0 + 0.5 * (1.0 - parallel[row.via[k].index()]);
        let firsts: &[Option<bool>] = if row.ring { &[Some(false), Some(true)] } else { &[None] };
        let mut answer: Option<(f64, Vec<bool>)> = None;
        for &first in firsts {
            // value[k][s]: the least cost of connections 0..=k with connection k a side (s).
            let mut value = vec![[f64::INFINITY; 2]; m];
            let mut back = vec![[0usize; 2]; m];
            for (s, slot) in value[0].iter_mut().enumerate() {
                let allowed = first.is_none_or(|x| usize::from(x) == s);
                // A path's first face has only this row connection.
                if allowed && (row.ring || need(row.faces[0]) <= s) {
                    *slot = s as f64 * cost(0);
                }
            }
            for k in 1..m {
                for s in 0..2 {
                    for p in 0..2 {
                        let v = value[k - 1][p] + s as f64 * cost(k);
                        if need(row.faces[k]) <= p + s && v < value[k][s] {
                            value[k][s] = v;
                            back[k][s] = p;
                        }
                    }
                }
            }
            // The last face: a path's other end, or the ring's first face again.
            let closing = first.map_or(0, usize::from);
            let end = (0..2)
                .filter(|&s| need(row.faces[m]) <= s + closing && value[m - 1][s].is_finite())
                .min_by(|&x, &y| value[m - 1][x].total_cmp(&value[m - 1][y]));
            let Some(mut s) = end else { continue };
            let total = value[m - 1][s];
            if answer.as_ref().is_some_and(|(best, _)| *best <= total) {
                continue;
            }
            let mut choices = vec![false; m];
            for k in (0..m).rev() {
                choices[k] = s == 1;
                s = back[k][s];
            }
            answer = Some((total, choices));
        }
        for (k, s) in
            answer.map(|(_, c)| c).unwrap_or_else(|| vec![true; m]).into_iter().enumerate()
        {
            if s {
                side[row.via[k].index()] = true;
            }
        }
    }
    side
}

/// Lays a layer flat along its rows (see step 3 of the module doc); `want` says which
/// connections it folds, `shared` which of those the other layer folds too.
fn lay_rows<'m>(
    singles: &Patches<'m>,
    dual: &'m DualGraph,
    want: &[bool],
    shared: &[bool],
) -> Folding<'m> {
    let rows = rows_of(dual, want);
    let mut avoid = vec![false; want.len()];
    for round in 0..RETRY_ROUNDS {
        let mut layer = Folding::new(singles.clone(), dual);
        let mut moved = false;
        for row in &rows {
            // A ring opens at its first shared connection: lay it from just after that.
            let m = row.via.len();
            let start = if row.ring {
                (0..m).find(|&k| shared[row.via[k].index()]).map_or(0, |k| k + 1)
            } else {
                0
            };
            let steps = if row.ring { m - 1 } else { m };
            let mut previous_shared: Option<ConnectionId> = None;
            for j in 0..steps {
                let c = row.via[(start + j) % m];
                if avoid[c.index()] {
                    previous_shared = None;
                    continue;
                }
                let ok = layer.try_fold(c);
                if !ok
                    && !shared[c.index()]
                    && round + 1 < RETRY_ROUNDS
                    && let Some(p) = previous_shared
                {
                    avoid[p.index()] = true;
                    moved = true;
                }
                if shared[c.index()] && layer.folded[c.index()] {
                    previous_shared = Some(c);
                }
            }
        }
        if !moved {
            return layer;
        }
    }
    unreachable!("the last round returns")
}

/// Both layers from A's sides and B's field (the triangle-mesh path of the module doc).
fn rows(
    mesh: &Mesh,
    dual: &DualGraph,
    singles: &Patches<'_>,
    sides_a: &[bool],
    across: &LineField,
) -> StripSets {
    let n = dual.connections.len();
    let a_want: Vec<bool> = sides_a.iter().map(|&s| !s).collect();
    let a_rows = rows_of(dual, &a_want);
    // Margins to 0..1 for the phase choice (more margin: a cheaper side).
    let parallel_b: Vec<f64> =
        side_margins(mesh, dual, across).iter().map(|x| 0.5 + 0.5 * x.clamp(-1.0, 1.0)).collect();
    let sides_b = b_sides(dual, &a_rows, &a_want, &parallel_b);
    let b_want: Vec<bool> = sides_b.iter().map(|&s| !s).collect();
    let shared: Vec<bool> = (0..n).map(|c| a_want[c] && b_want[c]).collect();
    let mut a = lay_rows(singles, dual, &a_want, &shared);
    // What A could not fold, B must.
    let shared: Vec<bool> = (0..n).map(|c| shared[c] && a.folded[c]).collect();
    let mut b = lay_rows(singles, dual, &b_want, &shared);
    finish_layers(mesh, dual, &mut a, &mut b)
}

/// Repairs what neither layer folds and makes the strip sets (still to be cut for the sheet).
fn finish_layers(
    mesh: &Mesh,
    dual: &DualGraph,
    a: &mut Folding<'_>,
    b: &mut Folding<'_>,
) -> StripSets {
    let n = dual.connections.len();
    for c in (0..n as u32).map(ConnectionId) {
        if !a.folded[c.index()] && !b.folded[c.index()] && !b.try_fold(c) {
            a.try_fold(c);
        }
    }
    let folded = [a.folded.clone(), b.folded.clone()];
    let layers = [strips_of_folds(mesh, dual, &folded[0]), strips_of_folds(mesh, dual, &folded[1])];
    assemble(mesh, dual, layers, folded, Algorithm::Straight)
}

/// Connections by decreasing weight, ties by index.
fn by_weight(weights: &[f64]) -> Vec<ConnectionId> {
    let mut order: Vec<ConnectionId> = (0..weights.len() as u32).map(ConnectionId).collect();
    order.sort_by(|&x, &y| weights[y.index()].total_cmp(&weights[x.index()]).then(x.cmp(&y)));
    order
}

/// Both layers greedily along their fields (meshes with faces of four or more sides).
fn greedy(
    mesh: &Mesh,
    dual: &DualGraph,
    singles: &Patches<'_>,
    [along, across]: [&LineField; 2],
) -> StripSets {
    let order_a = by_weight(&crossing(mesh, dual, along));
    let order_b = by_weight(&crossing(mesh, dual, across));
    let mut a = Folding::new(singles.clone(), dual);
    for &c in &order_a {
        a.try_fold(c);
    }
    let mut b = Folding::new(singles.clone(), dual);
    for &c in &order_b {
        if !a.folded[c.index()] {
            b.try_fold(c);
        }
    }
    for &c in &order_b {
        if a.folded[c.index()] {
            b.try_fold(c);
        }
    }
    finish_layers(mesh, dual, &mut a, &mut b)
}

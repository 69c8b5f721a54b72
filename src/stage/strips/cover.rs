//! The `cover` strip algorithm: two layers of *chains* (linear forests in G_C) that together
//! fold every connection whenever the topology and the sheet allow, for arbitrary meshes.
//!
//! A graph of maximum degree 3 (the dual of a triangle mesh) always splits into two linear
//! forests (Akiyama, Exoo, Harary 1980). The selection works in three steps:
//!
//! 1. **Split** (topology only): A grows as long paths, connections inside an orange-peel ring
//!    first (long, parallel chains), then B = E_C \ E_A. Local moves repair B where it is not a
//!    linear forest: a face left with three B connections takes one into A, pushing an A
//!    connection of the neighbour into B (an alternating path); a cycle of B gives one of its
//!    connections to A.
//! 2. **Geometry**: A's connections are joined in [`Patches`] (overlap and sheet fit); one that
//!    fails is cut, which costs nothing when B folds it instead. B then joins everything A does
//!    not fold; what B cannot fold is offered back to A. Where a cut landed on a face B has no
//!    room at, that connection goes first in A's order and both layers are folded again (a few
//!    rounds), so the cut moves along the chain; only what is left is reported unconnected.
//! 3. **Fewer strips**: a layer of chains has as many strips as faces minus folds, so each layer
//!    folds as many of the other layer's connections as its degrees allow (both layers may fold
//!    one connection): walking each chain of the other layer and offering its connections in
//!    turn, an optimal matching along a path.
//!
//! The whole runs for two peelings (the paper's rings, and fronts from a peripheral face, which
//! suit open sheets) and keeps the better result.

use rayon::prelude::*;

use crate::geom::DVec3;
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::{ConnectionId, DualGraph};

use crate::union_find::UnionFind;

use super::folding::{Chains, Folding, share_ends};
use super::patch::Patches;
use super::peel::face_rings;
use super::sets::finish;
use super::sheet::{TooLarge, patch_rules, singletons};
use super::{Algorithm, StripOptions, StripSets};

/// Moves the topological repair may make per violating face before it gives up (the face's
/// connections then reach the geometry step as they are, and the checks there decide).
const REPAIR_STEPS: usize = 64;

/// Rounds of moving A's cuts (each round re-folds both layers, a few milliseconds per thousand
/// faces); one misplaced cut rarely needs more than two.
const RETRY_ROUNDS: usize = 4;

/// Both layers as chains that cover every connection where possible, once per peeling, in
/// the order of the peelings ([`super::select`] keeps the best).
///
/// The peelings: the paper's (rings from the boundary, or from a seed face on closed parts),
/// and fronts swept from one peripheral face per part (the face farthest from the part's first
/// face), whose parallel rings suit open sheets such as grids better than concentric ones. On a
/// closed part the result depends much on the seed (on the 1280-face icosphere, 31 to 44 strips
/// in all over a dozen seeds), so unless the manifest names one, each extreme face of the mesh
/// (the farthest along −x, +x, −y, +y, −z, +z) seeds a peeling: a choice of positions, not of
/// the faces' order in the file. Peelings that come out the same (every seed on an open part,
/// which peels from its boundary) run once.
pub(super) fn select_cover(
    mesh: &Mesh,
    dual: &DualGraph,
    options: &StripOptions,
) -> Result<Vec<StripSets>, TooLarge> {
    let seeds: Vec<FaceId> = match options.seed_face {
        Some(f) => vec![f],
        None => extreme_faces(mesh),
    };
    let mut peelings: Vec<Vec<u32>> = Vec::new();
    let candidates = seeds.iter().map(|&f| face_rings(mesh, dual, &[f], true)).chain([face_rings(
        mesh,
        dual,
        &peripheral_faces(dual),
        false,
    )]);
    for rings in candidates {
        if !peelings.contains(&rings) {
            peelings.push(rings);
        }
    }
    // Every face laid flat once; each folding round starts from a copy.
    let singles = singletons(mesh, dual, patch_rules(mesh, options))?;
    peelings.par_iter().map(|rings| cover_with(mesh, dual, &singles, rings)).collect()
}

/// The faces whose centroids reach farthest along −x, +x, −y, +y, −z and +z (the first such
/// face on a tie), without repeats, in that order.
fn extreme_faces(mesh: &Mesh) -> Vec<FaceId> {
    let centroids: Vec<DVec3> = mesh.face_ids().map(|f| mesh.face_centroid(f)).collect();
    let mut extremes = Vec::with_capacity(6);
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let reach = |f: usize| sign * centroids[f][axis];
            let best = (0..centroids.len()).fold(None, |best: Option<usize>, f| match best {
                Some(b) if reach(b) >= reach(f) => Some(b),
                _ => Some(f),
            });
            if let Some(f) = best.map(|f| FaceId(f as u32))
                && !extremes.contains(&f)
            {
                extremes.push(f);
            }
        }
    }
    extremes
}

/// Per part of the dual graph, the face a breadth-first search from the part's first face
/// reaches last (an end of a long path across the part), in face order.
fn peripheral_faces(dual: &DualGraph) -> Vec<FaceId> {
    let faces = dual.face_count();
    let mut seen = vec![false; faces];
    let mut ends = Vec::new();
    let mut queue = std::collections::VecDeque::new();
    for start in 0..faces {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        queue.push_back(FaceId(start as u32));
        let mut last = FaceId(start as u32);
        while let Some(f) = queue.pop_front() {
            last = f;
            for &c in dual.connections_of(f) {
                let g = dual.connection(c).other(f);
                if !seen[g.index()] {
                    seen[g.index()] = true;
                    queue.push_back(g);
                }
            }
        }
        ends.push(last);
    }
    ends
}

/// The cover for one peeling (`rings`: per face, its orange-peel ring).
fn cover_with<'m>(
    mesh: &'m Mesh,
    dual: &'m DualGraph,
    singles: &Patches<'m>,
    rings: &[u32],
) -> Result<StripSets, TooLarge> {
    let n = dual.connections.len();

    // Inside-ring connections first (the orange peel's long parallel chains), ring by ring.
    let mut order: Vec<ConnectionId> = (0..n as u32).map(ConnectionId).collect();
    order.sort_by_key(|&c| {
        let [f, g] = dual.connection(c).faces;
        let (rf, rg) = (rings[f.index()], rings[g.index()]);
        (rf != rg, rf.min(rg), c)
    });

    let split = split(dual, &order);

    // Geometry. A connection of the split's A that fails the checks is cut, and B must fold
    // it; where B cannot (its face already has two B folds), the cut is in the wrong place.
    // Those connections then go first in A's order next round, while the patches are small,
    // so the cut moves along the chain to a face B has room at.
    let mut first: Vec<ConnectionId> = Vec::new();
    let mut is_first = vec![false; n];
    let mut round = 0;
    let (mut a, mut b) = loop {
        let (a, b) = fold_layers(dual, singles, &split, &first, &order);
        round += 1;
        let mut misplaced: Vec<ConnectionId> = Vec::new();
        for (id, connection) in dual.connections.iter().enumerate() {
            if a.folded[id] || b.folded[id] {
                continue;
            }
            for f in connection.faces {
                misplaced.extend(
                    dual.connections_of(f)
                        .iter()
                        .filter(|c| split[c.index()] && !a.folded[c.index()])
                        .filter(|c| !is_first[c.index()]),
                );
            }
        }
        if misplaced.is_empty() || round == RETRY_ROUNDS {
            break (a, b);
        }
        misplaced.sort_unstable();
        misplaced.dedup();
        for c in &misplaced {
            is_first[c.index()] = true;
        }
        first.extend(misplaced);
    };

    // Fewer strips: fold in each layer what the other folds, where the chains allow. Alternate
    // layers until neither changes (each round only adds folds, so this ends).
    share_ends(&mut a, &mut b);

    let sets = finish(mesh, dual, [&a.patches, &b.patches], [a.folded, b.folded], Algorithm::Cover);
    debug_assert!(super::invariants::strips_are_chains(dual, &sets), "cover strips are chains");
    Ok(sets)
}

/// Both layers folded for a split: A joins the split's A connections (`first` before the
/// rest, each group in `order`); B joins what A does not fold, the split's B first (B must
/// fold all of it), then A's cuts; what B refuses is offered back to A.
fn fold_layers<'m>(
    dual: &'m DualGraph,
    singles: &Patches<'m>,
    split: &[bool],
    first: &[ConnectionId],
    order: &[ConnectionId],
) -> (Folding<'m>, Folding<'m>) {
    let mut a = Folding::new(singles.clone(), dual);
    let mut b = Folding::new(singles.clone(), dual);
    for &c in first.iter().chain(order) {
        if split[c.index()] {
            a.try_fold(c);
        }
    }
    let mut refused = Vec::new();
    for in_split_a in [false, true] {
        for &c in order {
            if split[c.index()] == in_split_a && !a.folded[c.index()] && !b.try_fold(c) {
                refused.push(c);
            }
        }
    }
    for c in refused {
        a.try_fold(c);
    }
    (a, b)
}

/// A split of the connections: `true` for A. A is a linear forest; B (the rest) is one too
/// wherever the local repair succeeded.
fn split(dual: &DualGraph, order: &[ConnectionId]) -> Vec<bool> {
    let faces = dual.face_count();
    let mut a = Chains::new(faces);
    let mut in_a = vec![false; dual.connections.len()];
    let mut dsu = UnionFind::new(faces);
    for &c in order {
        let [f, g] = dual.connection(c).faces;
        if a.degree(f) < 2 && a.degree(g) < 2 && dsu.union(f.index(), g.index()) {
            a.link(c, f, g);
            in_a[c.index()] = true;
        }
    }

    let b_degree = |f: FaceId, in_a: &[bool]| {
        dual.connections_of(f).iter().filter(|c| !in_a[c.index()]).count()
    };
    // Faces B would have to branch at: give them A connections.
    for start in (0..faces as u32).map(FaceId) {
        let mut v = start;
        for step in 0..REPAIR_STEPS {
            if b_degree(v, &in_a) <= 2 {
                break;
            }
            // A face of five or more sides can have too many B connections with both of its A
            // places taken: nothing to do here, the geometry passes handle it.
            if a.degree(v) >= 2 {
                break;
            }
            // A free neighbour: join v to it in A (unless that closes an A cycle).
            let free = dual.connections_of(v).iter().copied().find(|&c| {
                let w = dual.connection(c).other(v);
                !in_a[c.index()] && a.degree(w) < 2 && !a.same_chain(v, w)
            });
            if let Some(c) = free {
                a.link(c, v, dual.connection(c).other(v));
                in_a[c.index()] = true;
                continue;
            }
            if a.degree(v) != 0 {
                break;
            }
            // Every neighbour is inside an A chain: take the neighbour's connection v–w into
            // A and push one of w's A connections w–x into B. v was alone in A, so A stays
            // acyclic; w's only B connection was v–w, so B gains no cycle. Only x can now have
            // too many B connections; continue from there (an alternating path). The
            // neighbour is rotated by step so the walk cannot circle forever.
            let choices = dual.connections_of(v);
            let c = choices[step % choices.len()];
            let w = dual.connection(c).other(v);
            let w_links: Vec<ConnectionId> = a.links(w).collect();
            let Some(&drop) = w_links
                .iter()
                .max_by_key(|&&d| (a.degree(dual.connection(d).other(w)), std::cmp::Reverse(d)))
            else {
                break;
            };
            let x = dual.connection(drop).other(w);
            a.unlink(drop, w, x);
            in_a[drop.index()] = false;
            a.link(c, v, w);
            in_a[c.index()] = true;
            v = x;
        }
    }

    // Cycles of B: give one of their connections to A.
    let mut b_dsu = UnionFind::new(faces);
    for (id, connection) in dual.connections.iter().enumerate() {
        if in_a[id] {
            continue;
        }
        let [f, g] = connection.faces;
        if !b_dsu.union(f.index(), g.index()) {
            // This connection closes a B cycle. Prefer it, else any connection of the cycle.
            let cycle = b_cycle_through(dual, &in_a, ConnectionId(id as u32));
            if let Some(c) = cycle.into_iter().find(|&c| {
                let [u, v] = dual.connection(c).faces;
                a.degree(u) < 2 && a.degree(v) < 2 && !a.same_chain(u, v)
            }) {
                let [u, v] = dual.connection(c).faces;
                a.link(c, u, v);
                in_a[c.index()] = true;
            }
        }
    }
    in_a
}

/// The connections of the B cycle closed by `closing` (B: the connections not in A), found by
/// walking B from one end of `closing` to the other.
fn b_cycle_through(dual: &DualGraph, in_a: &[bool], closing: ConnectionId) -> Vec<ConnectionId> {
    let [start, goal] = dual.connection(closing).faces;
    let mut cycle = vec![closing];
    let (mut at, mut came) = (start, closing);
    // B has at most two connections per face on a cycle once degrees are repaired; follow the
    // one we did not come by. Bounded by the face count in case degrees were not repaired.
    for _ in 0..dual.face_count() {
        if at == goal {
            return cycle;
        }
        let Some(next) =
            dual.connections_of(at).iter().copied().find(|&c| c != came && !in_a[c.index()])
        else {
            break;
        };
        cycle.push(next);
        at = dual.connection(next).other(at);
        came = next;
    }
    Vec::new()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::stage::dual::dual_graph;
    use crate::stage::offset::{OffsetOptions, offset};
    use crate::stage::strips::{Algorithm, invariants, select};
    use crate::stage::unfold::unfold;

    fn options(width: f64, height: f64, algorithm: Algorithm) -> StripOptions {
        fitted(width, height, algorithm)
    }

    /// The algorithm's own strips: cut only to fit the sheet.
    fn fitted(width: f64, height: f64, algorithm: Algorithm) -> StripOptions {
        StripOptions {
            economy: crate::stage::strips::Economy::Strips,
            ..StripOptions::new(width, height, algorithm)
        }
    }

    /// Coverage, strips per layer and the share of chains, as the report would show them.
    struct Figures {
        coverage: f64,
        strips: [usize; 2],
        chains: f64,
    }

    fn figures(dual: &DualGraph, sets: &StripSets) -> Figures {
        let n = dual.connections.len();
        let total: usize = sets.layers.iter().map(Vec::len).sum();
        let chains = sets.layers.iter().flatten().filter(|s| invariants::is_chain(dual, s)).count();
        Figures {
            coverage: if n == 0 { 1.0 } else { 1.0 - sets.unconnected.len() as f64 / n as f64 },
            strips: [sets.layers[0].len(), sets.layers[1].len()],
            chains: chains as f64 / total as f64,
        }
    }

    /// Runs both algorithms on a shape; asserts the cover's invariants; returns the cover's
    /// and the paper's strip totals.
    fn check(name: &str, shape: shapes::MeshData, width: f64, height: f64) -> (usize, usize) {
        let mesh = shape.to_mesh();
        let dual = dual_graph(&mesh);
        let mut totals = [0; 2];
        for (k, algorithm) in [Algorithm::Paper, Algorithm::Cover].into_iter().enumerate() {
            let begun = std::time::Instant::now();
            let sets = select(&mesh, &dual, &options(width, height, algorithm)).unwrap();
            let elapsed = begun.elapsed();
            let f = figures(&dual, &sets);
            // Selection is meant to be stricter than the nets: count the strips the unfold
            // stage still had to cut on the offset meshes (0.38 mm card).
            let offsets = offset(&mesh, &OffsetOptions { compensation: 0.38 });
            let unfolded = unfold(&mesh, &dual, &sets, &offsets);
            let cut = unfolded.strips.layers.iter().map(Vec::len).sum::<usize>()
                - f.strips[0]
                - f.strips[1];
            let n = dual.connections.len() as f64;
            let netted = 1.0 - unfolded.strips.unconnected.len() as f64 / n;
            eprintln!(
                "| {name} | {algorithm:?} | {:.4} | {} / {} | {:.2} | {cut} | {netted:.4} | {:.0} ms |",
                f.coverage,
                f.strips[0],
                f.strips[1],
                f.chains,
                elapsed.as_secs_f64() * 1000.0
            );
            assert!(invariants::hold(&mesh, &dual, &sets), "{name} {algorithm:?}");
            if algorithm == Algorithm::Cover {
                assert!(invariants::strips_are_chains(&dual, &sets), "{name}: chains");
                assert_eq!(f.coverage, 1.0, "{name}: every connection folded");
                // The offset meshes may still make a strip overlap; the cut costs a connection
                // only where the other layer does not fold it.
                assert!(netted >= 0.999, "{name}: coverage {netted} after the nets");
            }
            totals[k] = f.strips[0] + f.strips[1];
        }
        (totals[1], totals[0])
    }

    #[test]
    fn cover_folds_every_connection_in_chains_on_hypars() {
        for n in [10, 18, 30] {
            check(&format!("hypar {n}"), shapes::hypar_triangular(n), 410.0, 287.0);
        }
    }

    #[test]
    fn cover_folds_every_connection_in_chains_on_the_sine_wave() {
        check("sine wave", shapes::sine_wave(), 802.0, 498.0);
    }

    #[test]
    fn cover_on_closed_meshes_stays_within_1_5_times_the_paper_strips() {
        let closed = [
            ("icosphere 1280", shapes::icosphere(3, 80.0)),
            ("torus 48x16", shapes::torus(48, 16, 90.0, 30.0)),
            ("jittered sphere 1", shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 1)),
            ("jittered sphere 2", shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 2)),
            ("jittered sphere 3", shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 3)),
        ];
        for (name, shape) in closed {
            let (cover, paper) = check(name, shape, 410.0, 287.0);
            // The bound asked of `cover`; measured 0.83-0.96 (see the table in the test output).
            assert!(2 * cover <= 3 * paper, "{name}: {cover} strips against the paper's {paper}");
        }
    }

    #[test]
    fn cover_keeps_chains_on_quad_meshes() {
        // Degree 4: two chains through a face fold at most four of its connections, so some
        // may stay unconnected, but the strips stay chains and forests. A 6-quad cube has 12
        // connections and each layer at most 5 folds, so 10 is the optimum (the paper's
        // algorithm folds 8); the grid's 82 connections can all be folded.
        for (name, shape, optimum) in
            [("cube", shapes::cube(40.0), 10), ("quad grid 8x6", shapes::quad_grid(8, 6, 20.0), 82)]
        {
            let mesh = shape.to_mesh();
            let dual = dual_graph(&mesh);
            let sets = select(&mesh, &dual, &options(410.0, 287.0, Algorithm::Cover)).unwrap();
            assert!(invariants::hold(&mesh, &dual, &sets), "{name}");
            assert!(invariants::strips_are_chains(&dual, &sets), "{name}");
            let folded = dual.connections.len() - sets.unconnected.len();
            assert_eq!(folded, optimum, "{name}: folded of {}", dual.connections.len());
        }
    }

    /// A flat honeycomb of `n` × `n` hexagons of radius 10 mm.
    fn honeycomb(n: usize) -> Mesh {
        let h = 3f64.sqrt() / 2.0;
        let r = 10.0;
        let corners = [(1.0, 0.0), (0.5, h), (-0.5, h), (-1.0, 0.0), (-0.5, -h), (0.5, -h)];
        let mut index = std::collections::BTreeMap::new();
        let mut vertices = Vec::new();
        let mut faces = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let centre = (1.5 * r * i as f64, 2.0 * h * r * j as f64 + (i % 2) as f64 * h * r);
                let face = corners
                    .iter()
                    .map(|&(x, y)| {
                        let p = crate::geom::DVec3::new(centre.0 + r * x, centre.1 + r * y, 0.0);
                        let key = ((p.x * 1e3).round() as i64, (p.y * 1e3).round() as i64);
                        *index.entry(key).or_insert_with(|| {
                            vertices.push(p);
                            vertices.len() as u32 - 1
                        })
                    })
                    .collect();
                faces.push(face);
            }
        }
        Mesh::new_validated(vertices, &faces)
    }

    #[test]
    fn regression_hexagons_with_six_neighbours_do_not_overflow_a_chain() {
        // A face of six sides can keep three B connections with both A places taken; the
        // topology repair once linked it a third time and panicked.
        let mesh = honeycomb(8);
        let dual = dual_graph(&mesh);
        let sets = select(&mesh, &dual, &options(410.0, 287.0, Algorithm::Cover)).unwrap();
        assert!(invariants::hold(&mesh, &dual, &sets));
        assert!(invariants::strips_are_chains(&dual, &sets));
    }

    #[test]
    fn cover_is_deterministic() {
        let mesh = shapes::jitter(&shapes::icosphere(2, 60.0), 3.0, 5).to_mesh();
        let dual = dual_graph(&mesh);
        let options = options(410.0, 287.0, Algorithm::Cover);
        assert_eq!(
            select(&mesh, &dual, &options).unwrap(),
            select(&mesh, &dual, &options).unwrap()
        );
    }
}

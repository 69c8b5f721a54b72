//! `shape = "tree"`: each layer's strips grown into trees wherever a join still unfolds and
//! fits, and on meshes where that leaves more unfolded than the counting bound, two forests that
//! fold as many connections as any two can (`forests.rs`), laid flat instead where they do better.

use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::{ConnectionId, DualGraph};

use super::forests;
use super::optimum::unconnected_lower_bound;
use super::sets::{assemble, finish, outward, strips_of};
use super::sheet::{TooLarge, patch_rules, singletons};
use super::{Strip, StripOptions, StripSets};

/// Joins each layer's strips into trees across connections between two of its strips, in
/// connection order, wherever the joined strip still unfolds without overlap and fits. This
/// only adds folds, so coverage never drops and strips never grow in number.
///
/// Each strip is first laid flat again, fold by fold outward from one end. The sheet-fit test
/// tries the rotations of the hull's edges, so a part of a strip that fits is not always found
/// to fit; should that refuse a fold, the layer keeps its strips as they were.
///
/// Where connections stay unfolded beyond the counting bound (quadrilateral and n-gon meshes),
/// two forests that fold as many as any two can ([`forests::maximise`]) are laid flat as well,
/// and kept instead when they leave fewer unconnected (or as many in fewer strips).
pub(super) fn grow_trees(
    mesh: &Mesh,
    dual: &DualGraph,
    options: &StripOptions,
    sets: StripSets,
) -> Result<StripSets, TooLarge> {
    let rules = patch_rules(mesh, options);
    let n = dual.connections.len();
    let mut folded = [vec![false; n], vec![false; n]];
    let mut layers = Vec::with_capacity(2);
    for (l, strips) in sets.layers.iter().enumerate() {
        let mut patches = singletons(mesh, dual, rules)?;
        let laid = strips.iter().all(|strip| {
            outward(dual, strip).into_iter().all(|c| {
                folded[l][c.index()] = true;
                patches.try_join(c)
            })
        });
        if laid {
            for (c, folds) in folded[l].iter_mut().enumerate() {
                if !*folds && patches.try_join(ConnectionId(c as u32)) {
                    *folds = true;
                }
            }
            layers.push(strips_of(&patches, dual, &folded[l]));
        } else {
            folded[l].fill(false);
            for c in strips.iter().flat_map(|s| &s.folds) {
                folded[l][c.index()] = true;
            }
            layers.push(strips.clone());
        }
    }
    let [a, b]: [Vec<Strip>; 2] = layers.try_into().expect("two layers");
    let grown = assemble(mesh, dual, [a, b], folded, sets.algorithm);
    if grown.unconnected.len() <= unconnected_lower_bound(dual) {
        return Ok(grown);
    }

    // The most two forests can fold, from the grown layers (disjoint: shared folds stay in A).
    let mut forests = [vec![false; n], vec![false; n]];
    for (l, strips) in grown.layers.iter().enumerate() {
        for c in strips.iter().flat_map(|s| &s.folds) {
            forests[l][c.index()] = l == 0 || !forests[0][c.index()];
        }
    }
    forests::maximise(dual, &mut forests);
    let mut patches = [singletons(mesh, dual, rules)?, singletons(mesh, dual, rules)?];
    let mut folded = [vec![false; n], vec![false; n]];
    for l in 0..2 {
        for c in forest_order(dual, &forests[l]) {
            folded[l][c.index()] = patches[l].try_join(c);
        }
    }
    // What geometry kept out, then everything else both can still fold.
    for c in (0..n as u32).map(ConnectionId) {
        if !folded[0][c.index()] && !folded[1][c.index()] {
            for l in 0..2 {
                if !folded[0][c.index()] && !folded[1][c.index()] && patches[l].try_join(c) {
                    folded[l][c.index()] = true;
                }
            }
        }
    }
    for l in 0..2 {
        for (c, folds) in folded[l].iter_mut().enumerate() {
            if !*folds && patches[l].try_join(ConnectionId(c as u32)) {
                *folds = true;
            }
        }
    }
    let optimal = finish(mesh, dual, [&patches[0], &patches[1]], folded, sets.algorithm);
    let score = |s: &StripSets| (s.unconnected.len(), s.layers[0].len() + s.layers[1].len());
    Ok(if score(&optimal) < score(&grown) { optimal } else { grown })
}

/// A forest's connections tree by tree, each breadth-first from its first face.
fn forest_order(dual: &DualGraph, forest: &[bool]) -> Vec<ConnectionId> {
    let mut seen = vec![false; dual.face_count()];
    let mut order = Vec::new();
    let mut queue = std::collections::VecDeque::new();
    for start in 0..dual.face_count() {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        queue.push_back(FaceId(start as u32));
        while let Some(f) = queue.pop_front() {
            for &c in dual.connections_of(f) {
                let g = dual.connection(c).other(f);
                if forest[c.index()] && !seen[g.index()] {
                    seen[g.index()] = true;
                    order.push(c);
                    queue.push_back(g);
                }
            }
        }
    }
    order
}

//! Strips and strip sets from what a layer folds: the strips as the folds' connected
//! components, the connections neither layer folds and their warning, and the order a strip is
//! laid flat in again.

use crate::diagnostic::Diagnostic;
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::{ConnectionId, DualGraph};
use crate::union_find::UnionFind;

use super::patch::Patches;
use super::{Algorithm, Strip, StripSets, invariants};

/// A strip's folds in breadth-first order from its first face of fewest folds (an end).
pub(super) fn outward(dual: &DualGraph, strip: &Strip) -> Vec<ConnectionId> {
    let inside = |c: &ConnectionId| strip.folds.binary_search(c).is_ok();
    let degree = |f: FaceId| dual.connections_of(f).iter().filter(|c| inside(c)).count();
    let Some(&start) = strip.faces.iter().min_by_key(|&&f| degree(f)) else {
        return Vec::new();
    };
    let mut order = Vec::with_capacity(strip.folds.len());
    let mut seen = std::collections::BTreeSet::from([start]);
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(f) = queue.pop_front() {
        for &c in dual.connections_of(f).iter().filter(|c| inside(c)) {
            let g = dual.connection(c).other(f);
            if seen.insert(g) {
                order.push(c);
                queue.push_back(g);
            }
        }
    }
    order
}

/// The strip sets from both layers' patches and folds, with the unconnected connections and
/// their warning.
pub(super) fn finish(
    mesh: &Mesh,
    dual: &DualGraph,
    [a, b]: [&Patches<'_>; 2],
    folded: [Vec<bool>; 2],
    algorithm: Algorithm,
) -> StripSets {
    let layers = [strips_of(a, dual, &folded[0]), strips_of(b, dual, &folded[1])];
    assemble(mesh, dual, layers, folded, algorithm)
}

/// The strip sets from both layers' strips and folds, with the unconnected connections and
/// their warning.
pub(super) fn assemble(
    mesh: &Mesh,
    dual: &DualGraph,
    layers: [Vec<Strip>; 2],
    folded: [Vec<bool>; 2],
    algorithm: Algorithm,
) -> StripSets {
    let n = dual.connections.len();
    let unconnected: Vec<ConnectionId> = (0..n)
        .filter(|&id| !folded[0][id] && !folded[1][id])
        .map(|id| ConnectionId(id as u32))
        .collect();
    let mut warnings = Vec::new();
    if !unconnected.is_empty() {
        warnings.push(
            Diagnostic::warning(format!(
                "{} of {} connections are folded in neither layer; glue them by hand",
                unconnected.len(),
                n
            ))
            .with_help("the assembly sheet marks them; a larger sheet can help"),
        );
    }
    let sets = StripSets {
        layers,
        unconnected,
        warnings,
        algorithm,
        trials: Vec::new(),
        footprint: [0.0; 2],
    };
    debug_assert!(invariants::hold(mesh, dual, &sets), "strip set invariants");
    sets
}

/// The strips of a layer's patches: one per patch, with the folds `folded` marks inside it.
pub(super) fn strips_of(patches: &Patches<'_>, dual: &DualGraph, folded: &[bool]) -> Vec<Strip> {
    let groups = patches.groups();
    let mut index_of_owner = std::collections::BTreeMap::new();
    for (k, group) in groups.iter().enumerate() {
        index_of_owner.insert(patches.owner(group[0]), k);
    }
    let mut strips: Vec<Strip> =
        groups.into_iter().map(|faces| Strip { faces, folds: Vec::new() }).collect();
    for (id, connection) in dual.connections.iter().enumerate() {
        if folded[id] {
            let k = index_of_owner[&patches.owner(connection.faces[0])];
            strips[k].folds.push(ConnectionId(id as u32));
        }
    }
    strips
}

/// The strips a set of folds makes: its connected components, ordered by their smallest face.
pub(super) fn strips_of_folds(mesh: &Mesh, dual: &DualGraph, folded: &[bool]) -> Vec<Strip> {
    let faces = mesh.face_count();
    let mut dsu = UnionFind::new(faces);
    for (id, c) in dual.connections.iter().enumerate() {
        if folded[id] {
            dsu.union(c.faces[0].index(), c.faces[1].index());
        }
    }
    let mut index_of_root = vec![usize::MAX; faces];
    let mut strips: Vec<Strip> = Vec::new();
    for f in 0..faces {
        let root = dsu.find(f);
        if index_of_root[root] == usize::MAX {
            index_of_root[root] = strips.len();
            strips.push(Strip { faces: Vec::new(), folds: Vec::new() });
        }
        strips[index_of_root[root]].faces.push(FaceId(f as u32));
    }
    for (id, c) in dual.connections.iter().enumerate() {
        if folded[id] {
            let k = index_of_root[dsu.find(c.faces[0].index())];
            strips[k].folds.push(ConnectionId(id as u32));
        }
    }
    strips
}

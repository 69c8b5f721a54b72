//! The strip sets' invariants, as named predicates: checked by `debug_assert!` where strip sets
//! are made, and by the tests.

use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::{ConnectionId, DualGraph};
use crate::union_find::UnionFind;

use super::{Strip, StripSets};

/// Every face lies in exactly one strip of each layer.
pub fn every_face_in_one_strip(mesh: &Mesh, sets: &StripSets) -> bool {
    sets.layers.iter().all(|strips| {
        let mut seen = vec![0u32; mesh.face_count()];
        for s in strips {
            for f in &s.faces {
                seen[f.index()] += 1;
            }
        }
        seen.iter().all(|&k| k == 1)
    })
}

/// Each strip's folds form a spanning tree of its faces.
pub fn strips_are_trees(mesh: &Mesh, dual: &DualGraph, sets: &StripSets) -> bool {
    // Strips of one layer share no faces, so one union-find per layer serves them all.
    sets.layers.iter().all(|strips| {
        let mut dsu = UnionFind::new(mesh.face_count());
        strips.iter().all(|s| {
            let inside = |f: FaceId| s.faces.binary_search(&f).is_ok();
            s.folds.len() + 1 == s.faces.len()
                && s.folds.iter().all(|&c| {
                    let [f, g] = dual.connection(c).faces;
                    inside(f) && inside(g) && dsu.union(f.index(), g.index())
                })
        })
    })
}

/// Every connection is folded in a layer or reported unconnected, never both.
pub fn coverage_is_accounted(dual: &DualGraph, sets: &StripSets) -> bool {
    let mut state = vec![0u8; dual.connections.len()];
    for s in sets.layers.iter().flatten() {
        for c in &s.folds {
            state[c.index()] |= 1;
        }
    }
    sets.unconnected.iter().all(|c| state[c.index()] == 0)
        && state.iter().enumerate().all(|(id, &s)| {
            s != 0 || sets.unconnected.binary_search(&ConnectionId(id as u32)).is_ok()
        })
}

/// Whether a strip is a chain: no face has more than two folded neighbours in it.
pub fn is_chain(dual: &DualGraph, strip: &Strip) -> bool {
    // Every fold's two faces, sorted: no face may appear three times.
    let mut ends: Vec<FaceId> =
        strip.folds.iter().flat_map(|&c| dual.connection(c).faces).collect();
    ends.sort_unstable();
    ends.windows(3).all(|w| w[0] != w[2])
}

/// Every strip of both layers is a chain (the `cover` algorithm's promise; the paper's
/// strips are trees).
pub fn strips_are_chains(dual: &DualGraph, sets: &StripSets) -> bool {
    sets.layers.iter().flatten().all(|s| is_chain(dual, s))
}

/// All of the above but chains, which only the `cover` algorithm promises.
pub fn hold(mesh: &Mesh, dual: &DualGraph, sets: &StripSets) -> bool {
    every_face_in_one_strip(mesh, sets)
        && strips_are_trees(mesh, dual, sets)
        && coverage_is_accounted(dual, sets)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::stage::dual::dual_graph;

    /// The strip that folds `folds`.
    fn strip(dual: &DualGraph, folds: &[ConnectionId]) -> Strip {
        let mut faces: Vec<FaceId> = folds.iter().flat_map(|&c| dual.connection(c).faces).collect();
        faces.sort_unstable();
        faces.dedup();
        let mut folds = folds.to_vec();
        folds.sort_unstable();
        Strip { faces, folds }
    }

    #[test]
    fn a_face_with_three_folds_breaks_a_chain() {
        let mesh = shapes::saddle_grid(6, 10.0, 2.0).to_mesh();
        let dual = dual_graph(&mesh);
        let f = mesh.face_ids().find(|&f| dual.connections_of(f).len() == 3).expect("inner face");
        let around = dual.connections_of(f).to_vec();
        assert!(is_chain(&dual, &strip(&dual, &around[..2])));
        assert!(!is_chain(&dual, &strip(&dual, &around)));
        // On through a neighbour `g` with three connections: one more keeps a chain, both of
        // `g`'s others give `g` three folds.
        let (c, g) = around
            .iter()
            .map(|&c| (c, dual.connection(c).other(f)))
            .find(|&(_, g)| dual.connections_of(g).len() == 3)
            .expect("an inner neighbour");
        let others: Vec<ConnectionId> =
            dual.connections_of(g).iter().copied().filter(|&d| d != c).collect();
        let rest = around.iter().copied().find(|&d| d != c).expect("another of f's");
        assert!(is_chain(&dual, &strip(&dual, &[c, rest, others[0]])));
        assert!(!is_chain(&dual, &strip(&dual, &[c, rest, others[0], others[1]])));
    }
}

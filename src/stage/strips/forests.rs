//! Two forests of the dual graph that together fold as many connections as any two can: the
//! union of two graphic matroids, by augmenting paths (Edmonds' matroid partition).
//!
//! Triangle meshes never need this (two chains fold every connection), but on quadrilateral or
//! n-gon meshes chains cannot, and greedy trees fall short of the optimum: a cube subdivided
//! into 96 quads keeps 8 connections unfolded greedily where 2 is the optimum. Topology only;
//! the caller lays the forests flat and checks the geometry.
//!
//! An augmentation starts from a connection neither forest holds. It enters a forest directly
//! if its faces lie in two different trees there; otherwise it may replace any connection on
//! the tree path between its faces, which must then move to the other forest, and so on. A
//! breadth-first search over these exchanges finds a shortest sequence, which is always valid.

use std::collections::VecDeque;

use crate::mesh::FaceId;
use crate::stage::dual::{ConnectionId, DualGraph};

/// Augmentations tried at most, so a mesh with many unreachable connections stays near linear
/// (each costs a pass over the graph).
const MAX_AUGMENTATIONS: usize = 2048;

/// One forest, rooted: per face its parent face and the connection to it, and its depth.
struct Rooted {
    parent: Vec<Option<(FaceId, ConnectionId)>>,
    depth: Vec<u32>,
    root: Vec<u32>,
}

impl Rooted {
    fn new(dual: &DualGraph, forest: &[bool]) -> Self {
        let n = dual.face_count();
        let mut rooted =
            Rooted { parent: vec![None; n], depth: vec![0; n], root: vec![u32::MAX; n] };
        let mut queue = VecDeque::new();
        for start in 0..n {
            if rooted.root[start] != u32::MAX {
                continue;
            }
            rooted.root[start] = start as u32;
            queue.push_back(FaceId(start as u32));
            while let Some(f) = queue.pop_front() {
                for &c in dual.connections_of(f) {
                    let g = dual.connection(c).other(f);
                    if forest[c.index()] && rooted.root[g.index()] == u32::MAX {
                        rooted.root[g.index()] = start as u32;
                        rooted.parent[g.index()] = Some((f, c));
                        rooted.depth[g.index()] = rooted.depth[f.index()] + 1;
                        queue.push_back(g);
                    }
                }
            }
        }
        rooted
    }

    /// The connections on the tree path between `f` and `g` (same tree).
    fn path(&self, mut f: FaceId, mut g: FaceId) -> Vec<ConnectionId> {
        let mut path = Vec::new();
        while f != g {
            if self.depth[f.index()] < self.depth[g.index()] {
                std::mem::swap(&mut f, &mut g);
            }
            let (up, c) = self.parent[f.index()].expect("not a root below the meeting point");
            path.push(c);
            f = up;
        }
        path
    }
}

/// Grows two disjoint forests (`forests[l][c]`: connection `c` in forest `l`) by augmenting
/// paths until no connection outside both can be brought in; returns `false` when the budget
/// ran out first (the forests are then valid but perhaps not the most).
pub(super) fn maximise(dual: &DualGraph, forests: &mut [Vec<bool>; 2]) -> bool {
    let n = dual.connections.len();
    let mut tried = 0;
    for start in (0..n as u32).map(ConnectionId) {
        if forests[0][start.index()] || forests[1][start.index()] {
            continue;
        }
        if tried == MAX_AUGMENTATIONS {
            return false;
        }
        tried += 1;
        let rooted = [Rooted::new(dual, &forests[0]), Rooted::new(dual, &forests[1])];
        // label[c]: the connection whose exchange reached `c`, and the forest `c` leaves.
        let mut label: Vec<Option<(ConnectionId, usize)>> = vec![None; n];
        let mut seen = vec![false; n];
        seen[start.index()] = true;
        let mut queue = VecDeque::from([start]);
        let mut entry = None;
        'search: while let Some(x) = queue.pop_front() {
            let [f, g] = dual.connection(x).faces;
            for (l, tree) in rooted.iter().enumerate() {
                if forests[l][x.index()] {
                    continue;
                }
                if tree.root[f.index()] != tree.root[g.index()] {
                    entry = Some((x, l));
                    break 'search;
                }
                for y in tree.path(f, g) {
                    if !seen[y.index()] {
                        seen[y.index()] = true;
                        label[y.index()] = Some((x, l));
                        queue.push_back(y);
                    }
                }
            }
        }
        // Apply the exchanges back to the start: each connection enters the forest the next
        // one leaves.
        let Some((mut x, mut l)) = entry else { continue };
        loop {
            forests[l][x.index()] = true;
            match label[x.index()] {
                Some((previous, from)) => {
                    forests[from][x.index()] = false;
                    (x, l) = (previous, from);
                }
                None => break,
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::stage::dual::dual_graph;
    use crate::stage::strips::unconnected_lower_bound;
    use crate::union_find::UnionFind;

    fn is_forest(dual: &DualGraph, forest: &[bool]) -> bool {
        let mut dsu = UnionFind::new(dual.face_count());
        dual.connections
            .iter()
            .zip(forest)
            .filter(|(_, f)| **f)
            .all(|(c, _)| dsu.union(c.faces[0].index(), c.faces[1].index()))
    }

    #[test]
    fn two_forests_reach_the_counting_bound_where_it_is_tight() {
        for (name, shape) in [
            ("cube", shapes::cube(40.0)),
            ("quad sphere", shapes::quad_sphere(4, 100.0)),
            ("quad grid", shapes::quad_grid(7, 5, 10.0)),
            ("icosphere", shapes::icosphere(2, 50.0)),
        ] {
            let dual = dual_graph(&shape.to_mesh());
            let n = dual.connections.len();
            let mut forests = [vec![false; n], vec![false; n]];
            assert!(maximise(&dual, &mut forests), "{name}: within the budget");
            assert!(forests.iter().all(|f| is_forest(&dual, f)), "{name}");
            assert!((0..n).all(|c| !(forests[0][c] && forests[1][c])), "{name}: disjoint");
            let left = (0..n).filter(|&c| !forests[0][c] && !forests[1][c]).count();
            assert_eq!(left, unconnected_lower_bound(&dual), "{name}");
        }
    }
}

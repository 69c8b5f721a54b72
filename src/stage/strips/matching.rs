//! A heavy, nearly perfect matching of the dual graph: the connections layer A leaves unfolded.
//!
//! On a triangle mesh every face has three connections; when each face's unfolded connection is
//! shared with the face across it (the unfolded connections form a *perfect matching*), every
//! face has two folds and layer A is a set of disjoint rings and paths, with no strip ends but
//! those the sheet and the boundary force. The matching is made greedily by weight (the
//! connections most parallel to the field, so the rings run along it), then made as large as
//! possible by augmenting paths (Edmonds' blossom algorithm), each search touching only the
//! faces it visits, so a large mesh costs little more than its free faces' neighbourhoods.

use crate::stage::dual::{ConnectionId, DualGraph};

/// No face.
const NONE: u32 = u32::MAX;

/// Per face, the connection matching it to its partner, if any.
pub(super) fn heavy_matching(dual: &DualGraph, weights: &[f64]) -> Vec<Option<ConnectionId>> {
    let n = dual.face_count();
    let mut order: Vec<u32> = (0..dual.connections.len() as u32).collect();
    order.sort_by(|&x, &y| weights[y as usize].total_cmp(&weights[x as usize]).then(x.cmp(&y)));
    let mut mate = vec![NONE; n];
    for &c in &order {
        let [f, g] = dual.connections[c as usize].faces;
        if mate[f.index()] == NONE && mate[g.index()] == NONE {
            mate[f.index()] = g.0;
            mate[g.index()] = f.0;
        }
    }
    // Neighbours heaviest first, so augmenting paths prefer heavy connections.
    let neighbours: Vec<Vec<u32>> = (0..n)
        .map(|f| {
            let mut cs: Vec<ConnectionId> =
                dual.connections_of(crate::mesh::FaceId(f as u32)).to_vec();
            cs.sort_by(|x, y| weights[y.index()].total_cmp(&weights[x.index()]).then(x.cmp(y)));
            cs.iter().map(|&c| dual.connection(c).other(crate::mesh::FaceId(f as u32)).0).collect()
        })
        .collect();
    let mut search = Search::new(n);
    for root in 0..n as u32 {
        if mate[root as usize] == NONE {
            search.augment(root, &neighbours, &mut mate);
        }
    }
    (0..n)
        .map(|f| {
            let g = mate[f];
            (g != NONE).then(|| {
                dual.between(crate::mesh::FaceId(f as u32), crate::mesh::FaceId(g))
                    .expect("mates are neighbours")
            })
        })
        .collect()
}

/// The state of one augmenting-path search, reused across searches: arrays sized to the graph,
/// reset only where the last search wrote.
struct Search {
    parent: Vec<u32>,
    base: Vec<u32>,
    used: Vec<bool>,
    blossom: Vec<bool>,
    mark: Vec<u32>,
    stamp: u32,
    touched: Vec<u32>,
    queue: Vec<u32>,
}

impl Search {
    fn new(n: usize) -> Search {
        Search {
            parent: vec![NONE; n],
            base: (0..n as u32).collect(),
            used: vec![false; n],
            blossom: vec![false; n],
            mark: vec![0; n],
            stamp: 0,
            touched: Vec::new(),
            queue: Vec::new(),
        }
    }

    fn touch(&mut self, v: u32) {
        if !self.used[v as usize] {
            self.used[v as usize] = true;
            self.touched.push(v);
        }
    }

    fn reset(&mut self) {
        for &v in &self.touched {
            let v = v as usize;
            self.parent[v] = NONE;
            self.base[v] = v as u32;
            self.used[v] = false;
        }
        self.touched.clear();
        self.queue.clear();
    }

    /// The lowest common ancestor of `a` and `b` in the alternating tree (by bases).
    fn ancestor(&mut self, mut a: u32, mut b: u32, mate: &[u32]) -> u32 {
        self.stamp += 1;
        let stamp = self.stamp;
        loop {
            a = self.base[a as usize];
            self.mark[a as usize] = stamp;
            if mate[a as usize] == NONE {
                break;
            }
            a = self.parent[mate[a as usize] as usize];
        }
        loop {
            b = self.base[b as usize];
            if self.mark[b as usize] == stamp {
                return b;
            }
            b = self.parent[mate[b as usize] as usize];
        }
    }

    fn mark_path(&mut self, mut v: u32, b: u32, mut child: u32, mate: &[u32]) {
        while self.base[v as usize] != b {
            let m = mate[v as usize];
            self.blossom[self.base[v as usize] as usize] = true;
            self.blossom[self.base[m as usize] as usize] = true;
            self.parent[v as usize] = child;
            child = m;
            v = self.parent[m as usize];
        }
    }

    /// Searches an augmenting path from the free face `root` and flips it; says whether it did.
    fn augment(&mut self, root: u32, neighbours: &[Vec<u32>], mate: &mut [u32]) -> bool {
        self.reset();
        self.touch(root);
        self.queue.push(root);
        let mut head = 0;
        let mut end = NONE;
        'search: while head < self.queue.len() {
            let v = self.queue[head];
            head += 1;
            for &to in &neighbours[v as usize] {
                if self.base[v as usize] == self.base[to as usize] || mate[v as usize] == to {
                    continue;
                }
                let to_in_tree = to == root
                    || (mate[to as usize] != NONE
                        && self.parent[mate[to as usize] as usize] != NONE);
                if to_in_tree {
                    let b = self.ancestor(v, to, mate);
                    for &t in &self.touched {
                        self.blossom[t as usize] = false;
                    }
                    self.blossom[to as usize] = false;
                    self.mark_path(v, b, to, mate);
                    self.mark_path(to, b, v, mate);
                    let visited = self.touched.clone();
                    for t in visited.into_iter().chain([to]) {
                        if self.blossom[self.base[t as usize] as usize] {
                            self.base[t as usize] = b;
                            if !self.used[t as usize] {
                                self.touch(t);
                                self.queue.push(t);
                            }
                        }
                    }
                } else if self.parent[to as usize] == NONE {
                    self.parent[to as usize] = v;
                    if !self.used[to as usize] {
                        // Record it for the reset; it is not in the queue (an odd face).
                        self.used[to as usize] = true;
                        self.touched.push(to);
                        self.used[to as usize] = false;
                    }
                    if mate[to as usize] == NONE {
                        end = to;
                        break 'search;
                    }
                    let next = mate[to as usize];
                    self.touch(next);
                    self.queue.push(next);
                }
            }
        }
        let found = end != NONE;
        let mut v = end;
        while v != NONE {
            let pv = self.parent[v as usize];
            let ppv = mate[pv as usize];
            mate[v as usize] = pv;
            mate[pv as usize] = v;
            v = ppv;
        }
        // Faces whose parent was set but were never queued still need their reset.
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::stage::dual::dual_graph;

    fn matched(dual: &DualGraph, mates: &[Option<ConnectionId>]) -> usize {
        let _ = dual;
        mates.iter().filter(|m| m.is_some()).count()
    }

    #[test]
    fn closed_triangle_meshes_get_perfect_matchings() {
        for shape in [
            shapes::icosphere(3, 80.0),
            shapes::torus(48, 16, 90.0, 30.0),
            shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 1),
        ] {
            let mesh = shape.to_mesh();
            let dual = dual_graph(&mesh);
            let weights: Vec<f64> = (0..dual.connections.len()).map(|c| (c % 7) as f64).collect();
            let mates = heavy_matching(&dual, &weights);
            assert_eq!(matched(&dual, &mates), dual.face_count());
            // Symmetric: each face's connection names it.
            for (f, m) in mates.iter().enumerate() {
                let c = m.expect("matched");
                let [x, y] = dual.connection(c).faces;
                let g = if x.index() == f { y } else { x };
                assert_eq!(mates[g.index()], Some(c));
            }
        }
    }
}

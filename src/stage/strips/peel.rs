//! The orange peel (Taubin and Rossignac): each face's ring, the breadth-first level of its
//! vertices from the boundary or from a seed face, which `paper` and `cover` grow strips along.

use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::DualGraph;
use crate::union_find::UnionFind;

/// Orange-peel rings: per face, the lowest breadth-first level of its vertices, counted from the
/// boundary vertices of its part (when `from_boundary`), or from a seed face's vertices when the
/// part is closed or `from_boundary` is off: the first of `seeds` in the part, else its first
/// face.
pub(super) fn face_rings(
    mesh: &Mesh,
    dual: &DualGraph,
    seeds: &[FaceId],
    from_boundary: bool,
) -> Vec<u32> {
    let nv = mesh.vertex_count();
    // Vertex adjacency (CSR) from face edges.
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for f in mesh.face_ids() {
        let face = mesh.face(f);
        for (i, &a) in face.iter().enumerate() {
            let b = face[(i + 1) % face.len()];
            pairs.push((a.0, b.0));
            pairs.push((b.0, a.0));
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let mut start = vec![0usize; nv + 1];
    for &(a, _) in &pairs {
        start[a as usize + 1] += 1;
    }
    for k in 0..nv {
        start[k + 1] += start[k];
    }

    // Parts: faces joined by connections.
    let mut part = UnionFind::new(mesh.face_count());
    for c in &dual.connections {
        part.union(c.faces[0].index(), c.faces[1].index());
    }
    let mut level = vec![u32::MAX; nv];
    let mut queue = std::collections::VecDeque::new();
    let mut part_has_boundary = vec![false; mesh.face_count()];
    for f in mesh.face_ids() {
        let face = mesh.face(f);
        for (i, &a) in face.iter().enumerate() {
            let b = face[(i + 1) % face.len()];
            let interior = dual.connections_of(f).iter().any(|&c| {
                let e = dual.connection(c).edge;
                (e[0] == a && e[1] == b) || (e[0] == b && e[1] == a)
            });
            if !interior && from_boundary {
                part_has_boundary[part.find(f.index())] = true;
                for v in [a, b] {
                    if level[v.index()] == u32::MAX {
                        level[v.index()] = 0;
                        queue.push_back(v.0);
                    }
                }
            }
        }
    }
    // Closed parts: seed at the chosen face if it lies in the part, else the part's first face.
    let mut seeded = vec![false; mesh.face_count()];
    let chosen = seeds.iter().copied().filter(|f| f.index() < mesh.face_count());
    let mut seeds: Vec<FaceId> = chosen.collect();
    seeds.extend(mesh.face_ids());
    for f in seeds {
        let root = part.find(f.index());
        if part_has_boundary[root] || seeded[root] {
            continue;
        }
        seeded[root] = true;
        for &v in mesh.face(f) {
            if level[v.index()] == u32::MAX {
                level[v.index()] = 0;
                queue.push_back(v.0);
            }
        }
    }
    while let Some(v) = queue.pop_front() {
        let next = level[v as usize] + 1;
        for &(_, w) in &pairs[start[v as usize]..start[v as usize + 1]] {
            if level[w as usize] == u32::MAX {
                level[w as usize] = next;
                queue.push_back(w);
            }
        }
    }
    mesh.face_ids()
        .map(|f| mesh.face(f).iter().map(|v| level[v.index()]).min().unwrap_or(0))
        .collect()
}

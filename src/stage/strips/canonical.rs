//! The mesh as strip selection sees it: a copy with its vertices and faces in an order fixed by
//! their positions, not by the mesh file, so the same surface saved with its faces (or vertices)
//! listed in another order gets the same strips (and so the same strip ids).
//!
//! Every algorithm breaks ties by face and connection index (Kruskal's order, the first face of
//! a part, the start of a walk), so on the file's order a shuffled face list gave other strips
//! (on the examples, 0 to 55 % of them kept their faces). [`super::select`] runs them on this
//! copy and maps the strips back to the mesh's own ids.
//!
//! The order: vertices by position (y, then x, then z), each face turned to start at its
//! smallest vertex (its cyclic order kept), faces by their sorted corners. A face's place
//! depends on its own corners only, so a local edit (a vertex moved, a quad's diagonal flipped)
//! moves only the faces it touches. The greedy algorithms are sensitive to the order (`cover`
//! on the 342-face hypar: 37 strips in rows by y, as the examples' files list their faces, but
//! 44 swept by x first); rows by y first is the order grids are most often written in.

use std::cmp::Ordering;

use crate::geom::DVec3;
use crate::mesh::{FaceId, Mesh, VertexId};
use crate::stage::dual::{ConnectionId, DualGraph, dual_graph};

use super::{Strip, StripSets};

/// The canonical copy of a mesh and the maps between its ids and the mesh's.
pub(super) struct Canonical {
    /// The copy.
    pub(super) mesh: Mesh,
    /// Its dual graph.
    pub(super) dual: DualGraph,
    /// Per face of the copy, the mesh's face.
    original_face: Vec<FaceId>,
    /// Per face of the mesh, the copy's face.
    canonical_face: Vec<FaceId>,
    /// Per vertex of the copy, the mesh's vertex.
    original_vertex: Vec<VertexId>,
}

/// The axes vertices are sorted along, in turn: y, then x, then z.
pub(super) const AXES: [usize; 3] = [1, 0, 2];

impl Canonical {
    /// The canonical copy of `mesh`.
    pub(super) fn new(mesh: &Mesh) -> Self {
        let positions = mesh.vertices();
        // Welded vertices have distinct positions; the index settles any tie all the same.
        let mut original_vertex: Vec<VertexId> =
            (0..positions.len() as u32).map(VertexId).collect();
        original_vertex.sort_by(|&u, &v| {
            let (p, q) = (positions[u.index()], positions[v.index()]);
            let along = |o: Ordering, &k: &usize| o.then(p[k].total_cmp(&q[k]));
            AXES.iter().fold(Ordering::Equal, along).then(u.cmp(&v))
        });
        let mut canonical_vertex = vec![0u32; positions.len()];
        for (k, v) in original_vertex.iter().enumerate() {
            canonical_vertex[v.index()] = k as u32;
        }
        let vertices: Vec<DVec3> = original_vertex.iter().map(|&v| mesh.position(v)).collect();

        // Each face starting at its smallest vertex (the cyclic order, and so the orientation,
        // kept); faces then compared by their sorted corners, which no two faces share.
        let turned: Vec<Vec<u32>> = mesh
            .face_ids()
            .map(|f| {
                let mut face: Vec<u32> =
                    mesh.face(f).iter().map(|v| canonical_vertex[v.index()]).collect();
                let first = (0..face.len()).min_by_key(|&i| face[i]).unwrap_or(0);
                face.rotate_left(first);
                face
            })
            .collect();
        let corners: Vec<Vec<u32>> = turned
            .iter()
            .map(|face| {
                let mut sorted = face.clone();
                sorted.sort_unstable();
                sorted
            })
            .collect();
        let mut original_face: Vec<FaceId> = mesh.face_ids().collect();
        original_face.sort_by(|&f, &g| corners[f.index()].cmp(&corners[g.index()]).then(f.cmp(&g)));
        let mut canonical_face = vec![FaceId(0); original_face.len()];
        for (k, f) in original_face.iter().enumerate() {
            canonical_face[f.index()] = FaceId(k as u32);
        }
        let faces: Vec<Vec<u32>> =
            original_face.iter().map(|f| turned[f.index()].clone()).collect();
        let copy = Mesh::new_validated(vertices, &faces);
        let dual = dual_graph(&copy);
        Canonical { mesh: copy, dual, original_face, canonical_face, original_vertex }
    }

    /// The copy's id of the mesh's face `f`.
    pub(super) fn face(&self, f: FaceId) -> FaceId {
        self.canonical_face[f.index()]
    }

    /// The mesh's id of the copy's face `f`.
    pub(super) fn original(&self, f: FaceId) -> FaceId {
        self.original_face[f.index()]
    }

    /// The mesh's connection (in `dual`, the mesh's dual graph) for the copy's connection `c`:
    /// the one across the same edge.
    fn original_connection(&self, dual: &DualGraph, c: ConnectionId) -> ConnectionId {
        let connection = self.dual.connection(c);
        let f = self.original(connection.faces[0]);
        let [a, b] = connection.edge.map(|v| self.original_vertex[v.index()]);
        dual.connections_of(f)
            .iter()
            .copied()
            .find(|&d| {
                let [x, y] = dual.connection(d).edge;
                (x == a && y == b) || (x == b && y == a)
            })
            .expect("the copy has the mesh's edges")
    }

    /// Strip sets selected on the copy, in the mesh's ids (`dual`: the mesh's dual graph):
    /// faces, folds and unconnected connections mapped and sorted again, the strips of each
    /// layer ordered by their smallest face (the numbering orders them afterwards).
    pub(super) fn restore(&self, dual: &DualGraph, sets: StripSets) -> StripSets {
        let strip = |s: Strip| {
            let mut faces: Vec<FaceId> = s.faces.into_iter().map(|f| self.original(f)).collect();
            faces.sort_unstable();
            let mut folds: Vec<ConnectionId> =
                s.folds.into_iter().map(|c| self.original_connection(dual, c)).collect();
            folds.sort_unstable();
            Strip { faces, folds }
        };
        let layers = sets.layers.map(|strips| {
            let mut strips: Vec<Strip> = strips.into_iter().map(strip).collect();
            strips.sort_unstable_by_key(|s| s.faces[0]);
            strips
        });
        let mut unconnected: Vec<ConnectionId> =
            sets.unconnected.into_iter().map(|c| self.original_connection(dual, c)).collect();
        unconnected.sort_unstable();
        StripSets { layers, unconnected, ..sets }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn the_copy_does_not_depend_on_the_order_of_the_faces_or_vertices() {
        let shape = shapes::icosphere(1, 50.0);
        let mesh = shape.to_mesh();
        // The same surface with its faces reversed, each turned by one corner, and its
        // vertices listed backwards.
        let n = shape.vertices.len() as u32;
        let vertices = shape.vertices.iter().rev().copied().collect();
        let faces = shape
            .faces
            .iter()
            .rev()
            .map(|f| {
                let mut f: Vec<u32> = f.iter().map(|&v| n - 1 - v).collect();
                f.rotate_left(1);
                f
            })
            .collect();
        let other = shapes::MeshData { vertices, faces }.to_mesh();
        let (a, b) = (Canonical::new(&mesh), Canonical::new(&other));
        assert_eq!(a.mesh, b.mesh);
        assert_eq!(a.dual, b.dual);
        // The maps are inverse permutations.
        for f in mesh.face_ids() {
            assert_eq!(a.original(a.face(f)), f);
        }
        // Mapping the copy's connections back hits every connection of the mesh once.
        let dual = dual_graph(&mesh);
        let mut hit: Vec<ConnectionId> = (0..a.dual.connections.len() as u32)
            .map(|c| a.original_connection(&dual, ConnectionId(c)))
            .collect();
        hit.sort_unstable();
        hit.dedup();
        assert_eq!(hit.len(), dual.connections.len());
    }
}

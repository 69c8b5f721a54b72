//! The `dual` stage: the connectivity graph G_C of the paper (3.2), faces as vertices and interior
//! mesh edges as edges ("connections").

use crate::mesh::{FaceId, Mesh, VertexId};

/// Bump when the dual graph changes for the same mesh.
pub const VERSION: u32 = 1;

/// Index of a connection in [`DualGraph::connections`].
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(transparent)]
pub struct ConnectionId(pub u32);

impl ConnectionId {
    /// The id as an index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Two faces sharing a mesh edge.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub struct Connection {
    /// The two faces, smaller id first.
    pub faces: [FaceId; 2],
    /// The shared edge's vertices, smaller id first.
    pub edge: [VertexId; 2],
}

impl Connection {
    /// The face across this connection from `f`.
    pub fn other(&self, f: FaceId) -> FaceId {
        if self.faces[0] == f { self.faces[1] } else { self.faces[0] }
    }
}

/// The weak dual graph G_C of a mesh.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DualGraph {
    /// Connections sorted by their face pair.
    pub connections: Vec<Connection>,
    /// Per face, its connections (CSR: `adjacency[start[f]..start[f + 1]]`), in the face's edge
    /// order.
    start: Vec<u32>,
    adjacency: Vec<ConnectionId>,
    /// Mesh edges with only one face (naked edges), smaller vertex id first, sorted.
    pub boundary_edges: Vec<[VertexId; 2]>,
}

impl DualGraph {
    /// The connections of face `f`.
    pub fn connections_of(&self, f: FaceId) -> &[ConnectionId] {
        &self.adjacency[self.start[f.index()] as usize..self.start[f.index() + 1] as usize]
    }

    /// Connection by id.
    pub fn connection(&self, c: ConnectionId) -> &Connection {
        &self.connections[c.index()]
    }

    /// Number of faces (dual vertices).
    pub fn face_count(&self) -> usize {
        self.start.len() - 1
    }

    /// The connection between two faces, if they share an edge.
    pub fn between(&self, f: FaceId, g: FaceId) -> Option<ConnectionId> {
        self.connections_of(f).iter().copied().find(|&c| self.connection(c).other(f) == g)
    }
}

/// Builds G_C. The mesh is manifold (validated by `load`), so every edge has one or two faces.
pub fn dual_graph(mesh: &Mesh) -> DualGraph {
    // Every directed edge as (min vertex, max vertex, face, position in face), sorted: the two
    // halves of an interior edge become neighbours.
    let mut halves: Vec<(u32, u32, FaceId, u32)> = Vec::new();
    for f in mesh.face_ids() {
        let face = mesh.face(f);
        for (i, &a) in face.iter().enumerate() {
            let b = face[(i + 1) % face.len()];
            halves.push((a.0.min(b.0), a.0.max(b.0), f, i as u32));
        }
    }
    halves.sort_unstable();

    let mut connections = Vec::new();
    let mut boundary_edges = Vec::new();
    // (face, position in face, connection) for building the per-face lists in edge order.
    let mut slots: Vec<(FaceId, u32, u32)> = Vec::new();
    let mut i = 0;
    while i < halves.len() {
        let (a, b, f, fi) = halves[i];
        if i + 1 < halves.len() && halves[i + 1].0 == a && halves[i + 1].1 == b {
            let (_, _, g, gi) = halves[i + 1];
            let (lo, hi) = if f < g { (f, g) } else { (g, f) };
            connections.push((
                Connection { faces: [lo, hi], edge: [VertexId(a), VertexId(b)] },
                f,
                fi,
                g,
                gi,
            ));
            i += 2;
        } else {
            boundary_edges.push([VertexId(a), VertexId(b)]);
            i += 1;
        }
    }
    connections.sort_by_key(|(c, ..)| *c);
    for (id, &(_, f, fi, g, gi)) in connections.iter().enumerate() {
        slots.push((f, fi, id as u32));
        slots.push((g, gi, id as u32));
    }
    slots.sort_unstable();

    let mut start = vec![0u32; mesh.face_count() + 1];
    for &(f, ..) in &slots {
        start[f.index() + 1] += 1;
    }
    for k in 0..mesh.face_count() {
        start[k + 1] += start[k];
    }
    let adjacency = slots.into_iter().map(|(_, _, c)| ConnectionId(c)).collect();
    DualGraph {
        connections: connections.into_iter().map(|(c, ..)| c).collect(),
        start,
        adjacency,
        boundary_edges,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// Two triangles sharing the diagonal of a unit square.
    fn square() -> Mesh {
        let v = vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        Mesh::new_validated(v, &[vec![0, 1, 2], vec![0, 2, 3]])
    }

    #[test]
    fn two_triangles_have_one_connection_and_four_naked_edges() {
        let g = dual_graph(&square());
        assert_eq!(g.connections.len(), 1);
        assert_eq!(g.connections[0].faces, [FaceId(0), FaceId(1)]);
        assert_eq!(g.connections[0].edge, [VertexId(0), VertexId(2)]);
        assert_eq!(g.boundary_edges.len(), 4);
        assert_eq!(g.connections_of(FaceId(0)), &[ConnectionId(0)]);
        assert_eq!(g.between(FaceId(1), FaceId(0)), Some(ConnectionId(0)));
    }
}

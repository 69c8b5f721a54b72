//! The validated polygon mesh every stage after `load` works on, and its id newtypes.
//!
//! A [`Mesh`] can only be built by [`Mesh::new_validated`], which the load stage calls after it
//! has welded vertices and checked that the mesh is a consistently oriented 2-manifold (with
//! boundary) of planar, convex, non-degenerate faces. Later stages rely on that without checking.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Index of a vertex in a [`Mesh`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct VertexId(pub u32);

/// Index of a face in a [`Mesh`]; also a vertex of the dual graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct FaceId(pub u32);

impl VertexId {
    /// The id as an index into per-vertex arrays.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl FaceId {
    /// The id as an index into per-face arrays.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A welded, consistently oriented, manifold polygon mesh in millimetres.
///
/// Faces are stored flat (`face_start[f]..face_start[f + 1]` indexes `face_vertices`) so a
/// million-face mesh is three allocations, not a million. Only validation makes a `Mesh`; the
/// stage cache reads one back through `MeshParts`, which checks that the indices hold.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MeshParts")]
pub struct Mesh {
    vertices: Vec<DVec3>,
    face_start: Vec<u32>,
    face_vertices: Vec<VertexId>,
}

/// A [`Mesh`]'s fields as stored, before their indices are checked.
#[derive(Deserialize)]
struct MeshParts {
    vertices: Vec<DVec3>,
    face_start: Vec<u32>,
    face_vertices: Vec<VertexId>,
}

impl TryFrom<MeshParts> for Mesh {
    type Error = &'static str;

    /// Accepts only what indexing relies on: face starts rising from 0 to the end of the face
    /// vertices, three or more per face, every vertex index in range.
    fn try_from(parts: MeshParts) -> Result<Self, Self::Error> {
        let MeshParts { vertices, face_start, face_vertices } = parts;
        let starts_ok = face_start.first() == Some(&0)
            && face_start.last().map(|&end| end as usize) == Some(face_vertices.len())
            && face_start.windows(2).all(|w| w[1] >= w[0].saturating_add(3));
        let vertices_ok = face_vertices.iter().all(|v| v.index() < vertices.len());
        if starts_ok && vertices_ok {
            Ok(Mesh { vertices, face_start, face_vertices })
        } else {
            Err("a stored mesh whose indices do not hold")
        }
    }
}

impl Mesh {
    /// Builds a mesh from parts the caller has validated (the load stage, or tests building
    /// known-good fixtures). `faces` lists each face's vertices counter-clockwise seen from the
    /// side its normal points to.
    pub fn new_validated(vertices: Vec<DVec3>, faces: &[Vec<u32>]) -> Self {
        let mut face_start = Vec::with_capacity(faces.len() + 1);
        let mut face_vertices = Vec::with_capacity(faces.iter().map(Vec::len).sum());
        face_start.push(0);
        for face in faces {
            debug_assert!(face.len() >= 3, "a face needs three vertices");
            debug_assert!(face.iter().all(|&v| (v as usize) < vertices.len()));
            face_vertices.extend(face.iter().map(|&v| VertexId(v)));
            face_start.push(face_vertices.len() as u32);
        }
        Mesh { vertices, face_start, face_vertices }
    }

    /// The mean of a face's corners.
    pub fn face_centroid(&self, f: FaceId) -> DVec3 {
        let face = self.face(f);
        face.iter().map(|&v| self.position(v)).sum::<DVec3>() / face.len() as f64
    }

    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.face_start.len() - 1
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// All vertex positions, indexed by [`VertexId`].
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// The position of one vertex.
    pub fn position(&self, v: VertexId) -> DVec3 {
        self.vertices[v.index()]
    }

    /// The vertices of face `f`, counter-clockwise around its normal.
    pub fn face(&self, f: FaceId) -> &[VertexId] {
        let f = f.index();
        &self.face_vertices[self.face_start[f] as usize..self.face_start[f + 1] as usize]
    }

    /// Every face id in order.
    pub fn face_ids(&self) -> impl ExactSizeIterator<Item = FaceId> + use<> {
        (0..self.face_count() as u32).map(FaceId)
    }

    /// Faces as plain index lists (for output files).
    pub fn face_lists(&self) -> Vec<Vec<u32>> {
        self.face_ids().map(|f| self.face(f).iter().map(|v| v.0).collect()).collect()
    }

    /// Newell's normal of face `f` with positions `points` (the mesh's own or an offset copy):
    /// its length is twice the face's area.
    pub fn face_area_normal_in(&self, f: FaceId, points: &[DVec3]) -> DVec3 {
        newell_normal(self.face(f).iter().map(|v| points[v.index()]))
    }

    /// The area of face `f`.
    pub fn face_area(&self, f: FaceId) -> f64 {
        self.face_area_normal_in(f, &self.vertices).length() / 2.0
    }

    /// The mean length of all edges, each edge counted once.
    pub fn average_edge_length(&self) -> f64 {
        let (sum, count) = self.undirected_edge_lengths();
        if count == 0 { 0.0 } else { sum / count as f64 }
    }

    /// Sum and count of undirected edge lengths.
    fn undirected_edge_lengths(&self) -> (f64, usize) {
        let mut edges: Vec<(u32, u32)> = Vec::with_capacity(self.face_vertices.len());
        for f in self.face_ids() {
            let face = self.face(f);
            for (i, &a) in face.iter().enumerate() {
                let b = face[(i + 1) % face.len()];
                edges.push((a.0.min(b.0), a.0.max(b.0)));
            }
        }
        edges.sort_unstable();
        edges.dedup();
        let sum = edges
            .iter()
            .map(|&(a, b)| self.vertices[a as usize].distance(self.vertices[b as usize]))
            .sum();
        (sum, edges.len())
    }
}

/// Newell's method: a robust polygon normal whose length is twice the polygon's area.
pub fn newell_normal(points: impl Iterator<Item = DVec3> + Clone) -> DVec3 {
    let mut n = DVec3::ZERO;
    let mut iter = points.clone().peekable();
    let Some(first) = iter.peek().copied() else { return n };
    let mut prev = first;
    for p in points.skip(1).chain(std::iter::once(first)) {
        n.x += (prev.y - p.y) * (prev.z + p.z);
        n.y += (prev.z - p.z) * (prev.x + p.x);
        n.z += (prev.x - p.x) * (prev.y + p.y);
        prev = p;
    }
    n
}

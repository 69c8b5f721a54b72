//! The `offset` stage: the two layers' meshes, the mesh moved along its vertex normals by
//! +compensation/2 (layer A) and −compensation/2 (layer B), so that after assembly the two paper
//! layers meet instead of the concave one coming out too small (paper 3.3).

use crate::diagnostic::Diagnostic;
use crate::geom::DVec3;
use crate::mesh::Mesh;

/// Bump when offsets change for the same inputs.
pub const VERSION: u32 = 1;

/// What the offset stage reads from the project.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OffsetOptions {
    /// Distance between the two layers' surfaces, mm (normally the paper thickness).
    pub compensation: f64,
}

/// Vertex positions of each layer's mesh; faces are the model mesh's.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OffsetMeshes {
    /// Layer A (outer) and layer B (inner) positions, indexed by vertex id.
    pub layers: [Vec<DVec3>; 2],
    /// The distance between them, mm.
    pub compensation: f64,
    /// Non-fatal findings (vertices without a defined normal).
    pub warnings: Vec<Diagnostic>,
}

/// Offsets the mesh. Vertex normals are area-weighted face normals (only `+ * sqrt`, so the
/// result is the same on every machine).
pub fn offset(mesh: &Mesh, options: &OffsetOptions) -> OffsetMeshes {
    let mut normals = vec![DVec3::ZERO; mesh.vertex_count()];
    for f in mesh.face_ids() {
        let n = mesh.face_area_normal_in(f, mesh.vertices());
        for v in mesh.face(f) {
            normals[v.index()] += n;
        }
    }
    let half = options.compensation / 2.0;
    let mut flat = 0usize;
    let normals: Vec<DVec3> = normals
        .into_iter()
        .map(|n| {
            n.try_normalize().unwrap_or_else(|| {
                flat += 1;
                DVec3::ZERO
            })
        })
        .collect();
    let moved = |sign: f64| -> Vec<DVec3> {
        mesh.vertices().iter().zip(&normals).map(|(&p, &n)| p + n * (sign * half)).collect()
    };
    let mut warnings = Vec::new();
    if flat > 0 && half > 0.0 {
        warnings.push(Diagnostic::warning(format!(
            "{flat} vertices have no defined normal (their faces cancel out) and are not offset"
        )));
    }
    OffsetMeshes { layers: [moved(1.0), moved(-1.0)], compensation: options.compensation, warnings }
}

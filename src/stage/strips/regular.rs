//! The `regular` strip algorithm: the zigzag rows of a grid mesh (paper 3.2.1, Figure 5).

use crate::diagnostic::Diagnostic;
use crate::mesh::Mesh;
use crate::stage::dual::DualGraph;

use super::{StripOptions, StripSets};

/// The two layers as rows of the grid, or why the mesh is not a grid.
pub fn select_regular(
    _mesh: &Mesh,
    _dual: &DualGraph,
    _options: &StripOptions,
) -> Result<Result<StripSets, String>, Diagnostic> {
    Ok(Err("grid detection is not written yet".into()))
}

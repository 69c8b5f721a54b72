//! Stage 0, `load`: mesh file bytes (OBJ, STL, glTF/GLB) to a validated, welded [`Mesh`].
//!
//! TODO(helper): implementation in progress.

use crate::diagnostic::Diagnostic;
use crate::manifest::MeshFormat;
use crate::mesh::Mesh;

/// What the load stage needs besides the bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadOptions {
    /// File format.
    pub format: MeshFormat,
    /// Mesh units to millimetres.
    pub scale: f64,
}

/// A loaded mesh and the non-fatal findings about it (faces re-oriented, ...).
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// The validated mesh, in millimetres.
    pub mesh: Mesh,
    /// Warnings, without a file name (the driver adds it).
    pub warnings: Vec<Diagnostic>,
}

/// Reads a resource a mesh file refers to (a glTF's external `.bin` buffer), by the relative
/// URI written in the file. The driver implements it through its recording file seam.
pub type Resources<'a> = &'a dyn Fn(&str) -> std::io::Result<Vec<u8>>;

/// Parses and validates a mesh. Errors are diagnostics without a file name (the driver adds
/// it); they name the line (OBJ, ASCII STL), face or vertex.
pub fn load(
    bytes: &[u8],
    resources: Resources<'_>,
    options: &LoadOptions,
) -> Result<Loaded, Diagnostic> {
    let _ = (bytes, resources, options);
    Err(Diagnostic::error("mesh loading is not implemented yet"))
}

//! Stage 6a, `assembly`: the order in which to stick the strips together (paper 3.6) and the
//! drawings of the model with each strip's tag, for the assembly sheet.

use crate::geom::DVec2;
use crate::stage::Layer;

/// One step of the assembly: stick this strip on.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The strip's label (as on its sheet).
    pub label: String,
    /// Its layer.
    pub layer: Layer,
    /// Labels of the strips of the other layer it is face-glued to, already placed ones first.
    pub glued_to: Vec<String>,
    /// Number of faces in the strip.
    pub faces: usize,
}

/// A drawing of one layer of the model: the mesh projected flat, strip boundaries marked.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerView {
    /// Every face's projected outline (y up, mm, view origin arbitrary).
    pub faces: Vec<Vec<DVec2>>,
    /// Edges where two strips of this layer meet, or the mesh boundary.
    pub seams: Vec<[DVec2; 2]>,
    /// Each strip's label at a point inside it.
    pub labels: Vec<(String, DVec2)>,
}

/// The assembly instructions for one model.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelAssembly {
    /// Model name.
    pub name: String,
    /// Steps in order.
    pub steps: Vec<Step>,
    /// Drawings of layer A and layer B, seen from the same side.
    pub views: [LayerView; 2],
    /// Connections left unconnected (to glue by hand), as projected segments.
    pub unconnected: Vec<[DVec2; 2]>,
}

/// Assembly instructions for the whole build.
#[derive(Clone, Debug, PartialEq)]
pub struct AssemblyPlan {
    /// Project name.
    pub project: String,
    /// Per model, in manifest order.
    pub models: Vec<ModelAssembly>,
}

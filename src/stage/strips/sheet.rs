//! What every strip must fit: the sheet's printable area less the fit slack, the patch rules
//! that check it, and the one way selection fails (a face too large for the sheet on its own).

use crate::diagnostic::Diagnostic;
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::DualGraph;

use super::patch::{PatchRules, Patches};
use super::{CLEARANCE_MM, FIT_SLACK, FIT_SLACK_MM, StripOptions};

/// The patch rules for a mesh and sheet: the printable area less the fit slack.
pub(super) fn patch_rules(mesh: &Mesh, options: &StripOptions) -> PatchRules {
    let (width, height) = fit_size(options);
    PatchRules {
        width,
        height,
        // Tiny meshes (wrong units, say) keep a clearance in proportion to their faces.
        clearance: CLEARANCE_MM.min(0.05 * mesh.average_edge_length()),
        cell: collision_cell(mesh),
    }
}

/// What a strip must fit: the printable area less the fit slack, mm.
pub(super) fn fit_size(options: &StripOptions) -> (f64, f64) {
    let shrink = |d: f64| d * (1.0 - FIT_SLACK) - FIT_SLACK_MM;
    (shrink(options.printable_width), shrink(options.printable_height))
}

/// A face too large for the sheet on its own: the one way selection fails.
#[derive(Clone, Copy, Debug)]
pub(super) struct TooLarge {
    /// The face (of the mesh the algorithm ran on).
    pub(super) face: FaceId,
    /// Its size laid flat, mm.
    size: crate::geom::DVec2,
}

impl TooLarge {
    /// The error, naming the face as `name`.
    pub(super) fn diagnostic(self, name: FaceId, options: &StripOptions) -> Diagnostic {
        Diagnostic::error(format!(
            "face {} ({:.1} × {:.1} mm) does not fit the sheet's printable area ({:.1} × {:.1} mm, \
             less {:.0} % and {} mm kept for the thickness offset)",
            name.0,
            self.size.x,
            self.size.y,
            options.printable_width,
            options.printable_height,
            FIT_SLACK * 100.0,
            FIT_SLACK_MM
        ))
        .with_help("use a larger sheet, smaller margins, or a smaller `scale`")
    }
}

/// Every face its own patch, or the first face too large for the sheet.
pub(super) fn singletons<'m>(
    mesh: &'m Mesh,
    dual: &'m DualGraph,
    rules: PatchRules,
) -> Result<Patches<'m>, TooLarge> {
    Patches::singletons(mesh, dual, rules).map_err(|(face, size)| TooLarge { face, size })
}

/// The broad-phase grid cell: twice the mean edge, but coarse enough that the largest face
/// covers at most 16 × 16 cells (a mesh mixing huge and tiny faces would otherwise fill
/// memory with grid entries).
fn collision_cell(mesh: &Mesh) -> f64 {
    let largest = mesh
        .face_ids()
        .map(|f| {
            let points = mesh.face(f).iter().map(|&v| mesh.position(v));
            let (lo, hi) = points.fold(
                (
                    crate::geom::DVec3::splat(f64::INFINITY),
                    crate::geom::DVec3::splat(f64::NEG_INFINITY),
                ),
                |(lo, hi), p| (lo.min(p), hi.max(p)),
            );
            (hi - lo).max_element()
        })
        .fold(0.0, f64::max);
    (2.0 * mesh.average_edge_length()).max(largest / 16.0).max(1e-3)
}

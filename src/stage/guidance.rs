//! The paper's guidance on paper thickness (sections 3.3 and 4.4) as warnings: what the manifest
//! alone decides ([`project_warnings`], at the start of every build) and what needs the mesh
//! ([`mesh_warnings`], computed inside the cached unfold stage, keyed on the inputs it reads).
//!
//! - 0.15 to 0.7 mm is the range the paper found usable;
//! - below 0.20 mm a laser cuts badly;
//! - above 0.5 mm a sharp fold may crack: a fold is sharp when its faces turn more than
//!   [`SHARP_FOLD_DEGREES`] away from flat;
//! - with the thickness compensation off, paper thicker than 1 % of the mean edge makes the
//!   layers misalign visibly (Figure 16).

use crate::diagnostic::{Diagnostic, Shown};
use crate::manifest::{CutterProfile, Paper, SideUp, TagStyle, Tags};
use crate::mesh::{FaceId, Mesh};
use crate::stage::Layer;
use crate::stage::dual::DualGraph;
use crate::stage::strips::StripSets;

/// Bump when the warnings change for the same inputs (part of the unfold stage's key).
pub const VERSION: u32 = 1;

/// Thinnest paper the paper found usable, mm.
pub const MIN_THICKNESS: f64 = 0.15;
/// Thickest, mm.
pub const MAX_THICKNESS: f64 = 0.7;
/// Thinner than this (mm) is hard to cut on a laser.
pub const MIN_LASER_THICKNESS: f64 = 0.20;
/// Thicker than this (mm) may crack at a sharp fold.
pub const MAX_SHARP_FOLD_THICKNESS: f64 = 0.5;
/// A fold is sharp when its two faces turn more than this many degrees away from flat.
pub const SHARP_FOLD_DEGREES: f64 = 60.0;
/// Cosine of [`SHARP_FOLD_DEGREES`] (exact: cos 60° = 1/2): a fold is sharp when the dot
/// product of its faces' unit normals is below it.
const SHARP_FOLD_COSINE: f64 = 0.5;
/// With compensation off, paper thicker than this share of the mean edge length misaligns.
pub const MAX_UNCOMPENSATED_RATIO: f64 = 0.01;

/// Whether a cutter profile is a laser (its `machine`): the one place the guidance decides it.
pub fn is_laser(profile: &CutterProfile) -> bool {
    profile.machine == crate::manifest::Machine::Laser
}

/// Warnings the manifest alone decides: thickness out of the usable range, thin paper on a
/// laser, and tags engraved on the exposed side.
pub fn project_warnings(paper: &Paper, cutter: &CutterProfile, tags: &Tags) -> Vec<Diagnostic> {
    let t = paper.thickness;
    let shown = Shown(t);
    let mut warnings = Vec::new();
    if !(MIN_THICKNESS..=MAX_THICKNESS).contains(&t) {
        warnings.push(
            Diagnostic::warning(format!(
                "paper {shown} mm thick is outside the {MIN_THICKNESS}–{MAX_THICKNESS} mm the \
                 Double Shell method was tried with"
            ))
            .with_help(if t < MIN_THICKNESS {
                "thinner paper is floppy and tears at the folds; card of 0.2–0.4 mm works well"
            } else {
                "thicker card may not fold at all; card of 0.2–0.4 mm works well"
            }),
        );
    }
    if is_laser(cutter) && t < MIN_LASER_THICKNESS {
        warnings.push(
            Diagnostic::warning(format!(
                "paper {shown} mm thick is hard to cut on a laser (below {MIN_LASER_THICKNESS} mm)"
            ))
            .with_help("use card of at least 0.2 mm, or a drag knife (`[cutter] profile`)"),
        );
    }
    if paper.side_up == SideUp::Exposed && tags.style == TagStyle::Engrave {
        warnings.push(
            Diagnostic::warning(
                "tags and mating marks are engraved on the exposed side (`[paper] side_up = \
                 \"exposed\"`), so the finished model will show them",
            )
            .with_help(
                "set `[tags] style = \"none\"` and follow the assembly sheet, which names every \
                 strip, or cut with `side_up = \"gluing\"`",
            ),
        );
    }
    warnings
}

/// Warnings that need the mesh: sharp folds in thick paper, and thick paper without
/// compensation on a fine mesh.
pub fn mesh_warnings(
    mesh: &Mesh,
    dual: &DualGraph,
    strips: &StripSets,
    paper: &Paper,
) -> Vec<Diagnostic> {
    let t = paper.thickness;
    let mut warnings = Vec::new();
    if t > MAX_SHARP_FOLD_THICKNESS {
        let unit = |f: FaceId| mesh.face_area_normal_in(f, mesh.vertices()).normalize_or_zero();
        let mut sharp = 0usize;
        // (cosine, layer, strip, faces): the smallest cosine is the sharpest fold.
        let mut worst: Option<(f64, Layer, usize, [FaceId; 2])> = None;
        for layer in Layer::BOTH {
            for (k, strip) in strips.layer(layer).iter().enumerate() {
                for &c in &strip.folds {
                    let faces = dual.connection(c).faces;
                    let cosine = unit(faces[0]).dot(unit(faces[1]));
                    if cosine < SHARP_FOLD_COSINE {
                        sharp += 1;
                        if worst.is_none_or(|w| cosine < w.0) {
                            worst = Some((cosine, layer, k, faces));
                        }
                    }
                }
            }
        }
        if let Some((cosine, layer, k, [f, g])) = worst {
            warnings.push(
                Diagnostic::warning(format!(
                    "{sharp} folds turn more than {SHARP_FOLD_DEGREES}° and may crack paper {t} mm \
                     thick (above {MAX_SHARP_FOLD_THICKNESS} mm); the sharpest, {:.0}°, is in \
                     strip {} between faces {} and {}",
                    degrees(cosine),
                    layer.strip_id(k),
                    f.0,
                    g.0
                ))
                .with_help("use thinner card, or pre-fold the sharp folds gently along a ruler"),
            );
        }
    }
    let edge = mesh.average_edge_length();
    if paper.compensation == 0.0 && edge > 0.0 && t > MAX_UNCOMPENSATED_RATIO * edge {
        warnings.push(
            Diagnostic::warning(format!(
                "paper {t} mm thick is {:.1} % of the mean edge ({edge:.1} mm) and the thickness \
                 compensation is off: the two layers will misalign",
                100.0 * t / edge
            ))
            .with_help("remove `compensation = 0` from `[paper]` (it defaults to the thickness)"),
        );
    }
    warnings
}

/// The angle in degrees whose cosine is `cosine`, from `sqrt` alone (clippy.toml bans `acos`,
/// which is not the same on every machine): ten half-angle steps make the angle small enough
/// that it is `√(2 (1 − cos))` to well under a thousandth of a degree.
fn degrees(cosine: f64) -> f64 {
    let mut c = cosine.clamp(-1.0, 1.0);
    let steps = 10;
    for _ in 0..steps {
        c = ((1.0 + c) / 2.0).sqrt();
    }
    let small = (2.0 * (1.0 - c)).max(0.0).sqrt();
    small * f64::from(1u32 << steps) * 180.0 / std::f64::consts::PI
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::DVec3;
    use crate::manifest::SheetSize;
    use crate::stage::strips::Strip;

    fn paper(thickness: f64) -> Paper {
        Paper {
            thickness,
            compensation: thickness,
            sheet: SheetSize { width: 420.0, height: 297.0, name: None },
            margin: 5.0,
            spacing: 2.0,
            side_up: SideUp::Gluing,
        }
    }

    fn profile(name: &str) -> CutterProfile {
        crate::manifest::resolve::cutter_profile(name).expect("a built-in profile")
    }

    fn tags(style: TagStyle) -> Tags {
        Tags { style, size: 4.0, marks: true, mark_size: 2.0 }
    }

    fn messages(warnings: &[Diagnostic]) -> Vec<&str> {
        warnings.iter().map(|d| d.message.as_str()).collect()
    }

    #[test]
    fn tiny_thickness_is_shown_short() {
        let warnings =
            project_warnings(&paper(1e-300), &profile("laser"), &tags(TagStyle::Engrave));
        assert!(
            messages(&warnings).iter().any(|m| m.starts_with("paper 1e-300 mm thick is outside"))
        );
        assert!(messages(&warnings).iter().all(|m| m.len() < 120), "{warnings:#?}");
    }

    #[test]
    fn laser_is_named() {
        assert!(is_laser(&profile("laser")));
        assert!(is_laser(&profile("epilog")));
        assert!(!is_laser(&profile("print")));
        assert!(!is_laser(&profile("drag-knife")));
    }

    #[test]
    fn thickness_range_and_laser() {
        let engrave = tags(TagStyle::Engrave);
        for t in [0.2, 0.3, 0.7] {
            assert!(project_warnings(&paper(t), &profile("laser"), &engrave).is_empty(), "{t}");
        }
        assert!(project_warnings(&paper(0.15), &profile("drag-knife"), &engrave).is_empty());
        let thin = project_warnings(&paper(0.1), &profile("laser"), &engrave);
        assert_eq!(thin.len(), 2, "{thin:#?}");
        assert!(thin[0].message.contains("outside the 0.15–0.7 mm"));
        assert!(thin[1].message.contains("hard to cut on a laser"));
        let knife = project_warnings(&paper(0.18), &profile("drag-knife"), &engrave);
        assert!(knife.is_empty(), "{knife:#?}");
        let laser = project_warnings(&paper(0.18), &profile("epilog"), &engrave);
        assert_eq!(messages(&laser).len(), 1);
        let thick = project_warnings(&paper(0.8), &profile("drag-knife"), &engrave);
        assert!(thick[0].help.as_deref().unwrap().contains("may not fold"));
    }

    #[test]
    fn exposed_side_up_with_tags_warns() {
        let mut exposed = paper(0.3);
        exposed.side_up = SideUp::Exposed;
        let warned = project_warnings(&exposed, &profile("laser"), &tags(TagStyle::Engrave));
        assert_eq!(warned.len(), 1);
        assert!(warned[0].help.as_deref().unwrap().contains("style = \"none\""));
        assert!(project_warnings(&exposed, &profile("laser"), &tags(TagStyle::None)).is_empty());
    }

    /// Three faces in a row: the first fold turns 90°, the second 30°.
    fn hinge() -> (Mesh, DualGraph, StripSets) {
        let s = 0.5;
        let h = 3f64.sqrt() / 2.0;
        let vertices = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(10.0, 0.0, 0.0),
            DVec3::new(10.0, 10.0, 0.0),
            DVec3::new(0.0, 10.0, 0.0),
            DVec3::new(0.0, 0.0, -10.0),
            DVec3::new(10.0, 0.0, -10.0),
            DVec3::new(0.0, 10.0 + 10.0 * h, 10.0 * s),
            DVec3::new(10.0, 10.0 + 10.0 * h, 10.0 * s),
        ];
        let faces = vec![vec![4, 5, 1, 0], vec![0, 1, 2, 3], vec![3, 2, 7, 6]];
        let mesh = Mesh::new_validated(vertices, &faces);
        let dual = crate::stage::dual::dual_graph(&mesh);
        let mut folds: Vec<_> = (0..dual.connections.len())
            .map(|c| crate::stage::dual::ConnectionId(c as u32))
            .collect();
        folds.sort_unstable();
        let strip = Strip { faces: vec![FaceId(0), FaceId(1), FaceId(2)], folds };
        let sets = StripSets {
            layers: [vec![strip], vec![]],
            unconnected: vec![],
            warnings: vec![],
            algorithm: crate::stage::strips::Algorithm::Paper,
            trials: vec![],
            footprint: [0.0; 2],
        };
        (mesh, dual, sets)
    }

    #[test]
    fn sharp_folds_in_thick_paper_are_counted_and_the_worst_named() {
        let (mesh, dual, sets) = hinge();
        assert!(mesh_warnings(&mesh, &dual, &sets, &paper(0.5)).is_empty());
        let warned = mesh_warnings(&mesh, &dual, &sets, &paper(0.6));
        assert_eq!(warned.len(), 1, "{warned:#?}");
        assert!(
            warned[0].message.starts_with("1 folds turn more than 60°"),
            "{}",
            warned[0].message
        );
        assert!(warned[0].message.contains("90°, is in strip A1 between faces 0 and 1"));
    }

    #[test]
    fn thick_paper_without_compensation_on_a_fine_mesh() {
        let (mesh, dual, sets) = hinge();
        // Mean edge 10 mm: 0.1 mm is 1 %, not over it.
        let mut off = paper(0.1);
        off.compensation = 0.0;
        assert!(mesh_warnings(&mesh, &dual, &sets, &off).is_empty());
        off.thickness = 0.3;
        let warned = mesh_warnings(&mesh, &dual, &sets, &off);
        assert_eq!(warned.len(), 1);
        assert!(warned[0].message.contains("3.0 % of the mean edge (10.0 mm)"), "{warned:#?}");
        assert!(mesh_warnings(&mesh, &dual, &sets, &paper(0.3)).is_empty());
    }

    #[test]
    fn degrees_from_sqrt_alone() {
        for (cosine, angle) in [(1.0, 0.0), (0.5, 60.0), (0.0, 90.0), (-1.0, 180.0)] {
            assert!((degrees(cosine) - angle).abs() < 1e-3, "{cosine}: {}", degrees(cosine));
        }
        assert!((degrees(3f64.sqrt() / 2.0) - 30.0).abs() < 1e-3);
    }
}

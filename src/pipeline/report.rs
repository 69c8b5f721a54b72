//! `report.json`, the build's figures as data: per model the strips, coverage and pieces, per
//! build the sheets, material use, nesting, mating marks and cutting estimates.

use super::sheets::RenderedSheet;
use super::{ModelBuild, printable_area};
use crate::diagnostic::Diagnostic;
use crate::manifest::Project;
use crate::output::{self, Report, Rounded};
use crate::stage::material::{self, MaterialUse};
use crate::stage::nest::Nesting;
use crate::stage::render::{self, Lettering, cutting::Estimate};
use crate::stage::{Layer, strips};

/// The material figures of a nesting of `models`' final strips (not cached: measuring is a
/// small part of writing the report, and a no-op rebuild reuses the report).
pub(super) fn material_use(
    project: &Project,
    models: &[ModelBuild],
    nesting: &Nesting,
) -> MaterialUse {
    let strips: Vec<material::ModelStrips<'_>> = models
        .iter()
        .map(|m| material::ModelStrips { mesh: &m.mesh, dual: &m.dual, strips: &m.strips })
        .collect();
    material::measure(&strips, nesting, printable_area(project))
}

/// `report.json` from the build, but for the stages run and the cutting estimates (known once
/// the sheets are drawn, [`cutting`]); `letters` holds each placed piece's lettering, per sheet.
pub(super) fn report(
    project: &Project,
    models: &[ModelBuild],
    nesting: &Nesting,
    material: &MaterialUse,
    letters: &[Vec<Lettering>],
    warnings: &[Diagnostic],
) -> Report {
    use output::{BuildReport, ModelReport, PerLayer, PieceReport, TrialReport};
    let length = |segments: &mut dyn Iterator<Item = &[crate::geom::DVec2; 2]>| -> f64 {
        segments.map(|s| s[0].distance(s[1])).sum()
    };
    let pieces = || nesting.sheets.iter().flat_map(|s| &s.pieces);
    let cut_length = length(&mut pieces().flat_map(|p| &p.cuts));
    let fold_length = length(&mut pieces().flat_map(|p| p.folds.iter().map(|f| &f.segment)));
    let face_area: f64 =
        pieces().flat_map(|p| &p.faces).map(|f| crate::geom::signed_area(&f.points).abs()).sum();
    let sheet_area: f64 = nesting.sheets.iter().map(|s| s.width * s.height).sum();
    let count = |layer: Layer| nesting.sheets.iter().filter(|s| s.layer == layer).count();
    Report {
        format: "twofold-report".into(),
        version: output::REPORT_VERSION,
        project: project.name.clone(),
        models: models
            .iter()
            .zip(&material.pieces)
            .map(|(m, pieces)| {
                let figures = m.strips.figures(&m.dual);
                let optimum = strips::optimum(&m.dual);
                let edge = m.mesh.average_edge_length();
                ModelReport {
                    name: m.name.clone(),
                    faces: m.mesh.face_count(),
                    vertices: m.mesh.vertex_count(),
                    connections: m.dual.connections.len(),
                    average_edge_length: Rounded(edge),
                    thickness_ratio: Rounded(if edge > 0.0 {
                        project.paper.thickness / edge
                    } else {
                        0.0
                    }),
                    strips: PerLayer { a: figures.strips[0], b: figures.strips[1] },
                    longest_strip: PerLayer { a: figures.longest[0], b: figures.longest[1] },
                    unconnected: figures.unconnected,
                    coverage: Rounded(figures.coverage),
                    chains: Rounded(figures.chains),
                    algorithm: m.strips.algorithm.name().into(),
                    algorithms_tried: m
                        .strips
                        .trials
                        .iter()
                        .map(|t| TrialReport::new(t.algorithm.name(), &t.figures))
                        .collect(),
                    unconnected_optimum: optimum.unconnected,
                    unconnected_optimum_proven: optimum.proven,
                    pieces: {
                        let of = |layer: Layer| {
                            pieces[layer.index()]
                                .iter()
                                .map(|p| PieceReport::of(layer, p))
                                .collect()
                        };
                        PerLayer { a: of(Layer::A), b: of(Layer::B) }
                    },
                    repairs: output::RepairReport::new(&m.repairs),
                    // Known once the plan is made (`finish`).
                    assembly: output::AssemblyReport::default(),
                }
            })
            .collect(),
        build: BuildReport {
            sheets: nesting.sheets.len(),
            sheets_per_layer: PerLayer { a: count(Layer::A), b: count(Layer::B) },
            sheet_size: [Rounded(project.paper.sheet.width), Rounded(project.paper.sheet.height)],
            material_use: output::MaterialUseReport::of(material),
            cut_length: Rounded(cut_length),
            fold_length: Rounded(fold_length),
            utilisation: Rounded(if sheet_area > 0.0 { face_area / sheet_area } else { 0.0 }),
            nesting: {
                let mut figures = output::NestingReport::new(nesting);
                for (sheet, report) in nesting.sheets.iter().zip(&mut figures.sheets) {
                    report.material = Some((&project.materials[sheet.layer.index()]).into());
                }
                figures
            },
            marks: letters.iter().flatten().fold(
                output::MarksReport::default(),
                |mut counts, letters| {
                    counts.placed += letters.marks.len();
                    counts.skipped += letters.skipped;
                    counts
                },
            ),
            cutting: output::CuttingReport::default(),
        },
        // Paths relative to the manifest, so the report does not depend on where twofold ran.
        warnings: warnings
            .iter()
            .map(|w| {
                let base = project.manifest_path.parent().unwrap_or(std::path::Path::new(""));
                let mut w = w.clone();
                if let Some(file) = &w.file
                    && let Ok(relative) = file.strip_prefix(base)
                {
                    w.file = Some(relative.to_path_buf());
                }
                w.to_string()
            })
            .collect(),
        stages: Vec::new(),
    }
}

/// The cutting figures of the drawn `sheets` of `nesting`: per sheet and in total.
pub(super) fn cutting(
    project: &Project,
    nesting: &Nesting,
    sheets: &[RenderedSheet],
) -> output::CuttingReport {
    let total = sheets.iter().fold(Estimate::default(), |sum, s| sum.plus(s.estimate));
    output::CuttingReport {
        profile: project.cutter.name.clone(),
        total: output::CuttingFigures::of(&total),
        sheets: nesting
            .sheets
            .iter()
            .zip(sheets)
            .map(|(sheet, s)| output::SheetCutting {
                id: sheet.id(),
                figures: output::CuttingFigures::of(&s.estimate),
            })
            .collect(),
    }
}

/// What the assembly sheet's cutting table shows of the drawn `sheets`.
pub(super) fn sheets_summary(
    nesting: &Nesting,
    sheets: &[RenderedSheet],
    report: &Report,
    material: MaterialUse,
) -> render::SheetsSummary {
    render::SheetsSummary {
        sheets: nesting
            .sheets
            .iter()
            .zip(sheets)
            .map(|(sheet, s)| render::SheetLine {
                id: sheet.id(),
                layer: sheet.layer,
                estimate: s.estimate,
                printable_density: material::printable_density(sheet),
            })
            .collect(),
        utilisation: report.build.utilisation.0,
        layers: material.layers,
    }
}

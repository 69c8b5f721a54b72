//! `layout.json`, the build's geometry as data: built from the models and the nesting, and
//! checked by [`crate::verify`] as written, so what the checker passes is what reaches the disk.

use super::{BuildError, ModelBuild, Runner};
use crate::cache::{Key, StageKey};
use crate::geom::{DVec2, DVec3};
use crate::manifest::{Material, OutputFormat, Project};
use crate::output::{
    self, Layout, LayoutFace, LayoutLayer, LayoutLayers, LayoutModel, LayoutPiece, LayoutSheet,
    LayoutStrip, LayoutText, Rounded,
};
use crate::stage::nest::{Nesting, Sheet};
use crate::stage::render::{Lettering, Text};
use crate::stage::{Layer, render};

/// `layout.json` as text, through the cache: a function of the models' meshes, offsets and
/// final strips, the nesting (whose pieces' `letters` it records) and the spacing it is
/// checked against. A layout that fails the check is twofold's bug, not the user's.
pub(super) fn stage(
    runner: &mut Runner<'_>,
    project: &Project,
    models: &[ModelBuild],
    nesting: (&Nesting, Key),
    letters: &[Vec<Lettering>],
) -> Result<String, BuildError> {
    let (nesting, nesting_hash) = nesting;
    let spacing = project.paper.spacing;
    let (text, _) = runner.stage("layout", key(project, models, nesting_hash), || {
        let text = output::to_json(&layout(project, models, nesting, letters), false);
        let problems = match serde_json::from_str::<Layout>(&text) {
            Ok(written) => crate::verify::check_layout(&written, spacing),
            Err(e) => vec![format!("layout.json does not read back: {e}")],
        };
        if problems.is_empty() {
            Ok(text)
        } else {
            Err(BuildError::Internal(format!(
                "the finished layout failed twofold's own check (a bug, please report it):\n  {}",
                problems.join("\n  ")
            )))
        }
    })?;
    Ok(text)
}

/// The layout stage's key: everything [`layout`] and the check read.
fn key(project: &Project, models: &[ModelBuild], nesting_hash: Key) -> StageKey {
    let mut key = StageKey::new("layout", output::LAYOUT_VERSION)
        .option("twofold's checks", &crate::verify::VERSION);
    for m in models {
        key = key
            .input(format!("mesh of {}", m.name), m.hashes.mesh)
            .input(format!("offsets of {}", m.name), m.hashes.offsets)
            .input(format!("strips of {}", m.name), m.hashes.strips);
    }
    key.input("nesting", nesting_hash)
        .option("[paper] spacing", &project.paper.spacing)
        .option("[output]", &project.output)
        .option("[tags]", &project.tags)
        .option("[paper.a] and [paper.b]", &project.materials)
}

/// `layout.json` from the build; `letters` holds each placed piece's lettering, per sheet.
fn layout(
    project: &Project,
    models: &[ModelBuild],
    nesting: &Nesting,
    letters: &[Vec<Lettering>],
) -> Layout {
    Layout {
        format: "twofold-layout".into(),
        version: 1,
        units: "mm".into(),
        models: models.iter().map(model).collect(),
        sheets: nesting
            .sheets
            .iter()
            .zip(letters)
            .map(|(sheet, letters)| layout_sheet(project, models, sheet, letters))
            .collect(),
    }
}

/// A model's mesh, offset layers and strips.
fn model(m: &ModelBuild) -> LayoutModel {
    let layer_of = |layer: Layer| LayoutLayer {
        vertices: m.offsets.layers[layer.index()].iter().map(|&p| mm3(p)).collect(),
        strips: m
            .strips
            .layer(layer)
            .iter()
            .enumerate()
            .map(|(k, s)| LayoutStrip {
                id: layer.strip_id(k),
                faces: s.faces.iter().map(|f| f.0).collect(),
                folds: s.folds.iter().map(|&c| m.dual.connection(c).faces.map(|f| f.0)).collect(),
            })
            .collect(),
    };
    LayoutModel {
        name: m.name.clone(),
        compensation: Rounded(m.offsets.compensation),
        vertices: m.mesh.vertices().iter().map(|&p| mm3(p)).collect(),
        faces: m.mesh.face_lists(),
        layers: LayoutLayers { a: layer_of(Layer::A), b: layer_of(Layer::B) },
        unconnected: m
            .strips
            .unconnected
            .iter()
            .map(|&c| m.dual.connection(c).faces.map(|f| f.0))
            .collect(),
    }
}

/// One sheet and its placed pieces, with their lettering.
fn layout_sheet(
    project: &Project,
    models: &[ModelBuild],
    sheet: &Sheet,
    letters: &[Lettering],
) -> LayoutSheet {
    let material: &Material = &project.materials[sheet.layer.index()];
    LayoutSheet {
        id: sheet.id(),
        layer: sheet.layer.letter().into(),
        width: Rounded(sheet.width),
        height: Rounded(sheet.height),
        margin: Rounded(sheet.margin),
        svg: sheet.svg_path(),
        pdf: sheet.pdf_path(),
        dxf: project.output.has(OutputFormat::Dxf).then(|| sheet.dxf_path()),
        material: Some(material.into()),
        pieces: sheet
            .pieces
            .iter()
            .zip(letters)
            .map(|(p, letters)| {
                let text = |t: &Text| LayoutText {
                    face: p.faces[t.face].face.0,
                    text: t.text.clone(),
                    position: mm2(&t.position),
                    direction: mm2(&t.direction),
                    height: Rounded(t.height),
                    width: Rounded(t.width),
                };
                LayoutPiece {
                    model: models[p.model].name.clone(),
                    strip: sheet.layer.strip_id(p.strip),
                    placed: p
                        .faces
                        .iter()
                        .map(|f| LayoutFace {
                            face: f.face.0,
                            points: f.points.iter().map(mm2).collect(),
                            openings: f
                                .opening
                                .iter()
                                .map(|o| o.iter().map(mm2).collect())
                                .collect(),
                        })
                        .collect(),
                    tag: letters.tag.as_ref().map(text),
                    marks: letters.marks.iter().map(text).collect(),
                }
            })
            .collect(),
    }
}

/// Every placed piece's lettering, per sheet: computed once per build for the layout, the
/// report's mark counts and the drawings.
pub(super) fn letterings(project: &Project, nesting: &Nesting) -> Vec<Vec<Lettering>> {
    nesting
        .sheets
        .iter()
        .map(|s| s.pieces.iter().map(|p| render::lettering(p, &project.tags)).collect())
        .collect()
}

fn mm2(q: &DVec2) -> [Rounded; 2] {
    [Rounded(q.x), Rounded(q.y)]
}

fn mm3(p: DVec3) -> [Rounded; 3] {
    [Rounded(p.x), Rounded(p.y), Rounded(p.z)]
}

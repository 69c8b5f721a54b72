//! Fixtures shared by the integration tests.

use std::path::PathBuf;

use twofold::manifest::{
    CutterProfile, MeshFormat, ModelSpec, Paper, Project, SheetSize, Stroke, TagStyle, Tags,
};
use twofold::pipeline::{self, Build};
use twofold::shapes::Shape;

/// A laser project on a `width` × `height` sheet with the paper's 0.38 mm card.
pub fn project(width: f64, height: f64) -> Project {
    Project {
        manifest_path: PathBuf::from("twofold.toml"),
        name: "test".into(),
        out_dir: PathBuf::from("out"),
        paper: Paper {
            thickness: 0.38,
            compensation: 0.38,
            sheet: SheetSize { width, height, name: None },
            margin: 5.0,
            spacing: 2.0,
        },
        cutter: CutterProfile {
            name: "laser".into(),
            cut: Stroke { color: "#ff0000".into(), width: 0.025 },
            fold: Stroke { color: "#0000ff".into(), width: 0.025 },
            engrave: Stroke { color: "#000000".into(), width: 0.1 },
            fold_dash: None,
        },
        tags: Tags { style: TagStyle::Engrave, size: 4.0 },
        models: Vec::new(),
    }
}

/// Runs every stage after loading on the given shapes (one model each).
pub fn build_shapes(mut project: Project, shapes: &[(&str, Shape)]) -> Build {
    project.models = shapes
        .iter()
        .map(|(name, _)| ModelSpec {
            name: name.to_string(),
            mesh: PathBuf::from(format!("{name}.obj")),
            mesh_display: PathBuf::from(format!("{name}.obj")),
            format: MeshFormat::Obj,
            scale: 1.0,
            seed_face: None,
        })
        .collect();
    let quiet = |_: &str| {};
    let mut models = Vec::new();
    let mut warnings = Vec::new();
    for (spec, (_, shape)) in project.models.iter().zip(shapes) {
        let (model, w) = pipeline::model_stages(&project, spec, shape.to_mesh(), &quiet)
            .unwrap_or_else(|e| panic!("{}: {e:?}", spec.name));
        models.push(model);
        warnings.extend(w);
    }
    pipeline::finish(&project, models, warnings, &quiet).unwrap_or_else(|e| panic!("{e:?}"))
}

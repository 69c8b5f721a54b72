//! The pipeline driver: the only code that knows the order of the stages. It reads input files
//! through the recording [`files::Files`] seam, runs every stage, checks the result with
//! [`crate::verify`], and hands back the output files in memory; [`write::write_outputs`] puts them on disk.

pub mod files;
pub mod write;

use std::path::PathBuf;

use rayon::prelude::*;

use std::time::Instant;

use crate::cache::{Cache, Key, KeyBuilder};
use crate::diagnostic::Diagnostic;
use crate::manifest::{ModelSpec, Project, StripAlgorithm, StripChoice};
use crate::mesh::{FaceId, Mesh};
use crate::output::{self, Layout, Mm, Report, StageRun, StageStatus};
use crate::stage::assembly::{self, AssemblyPlan};
use crate::stage::dual::{self, DualGraph};
use crate::stage::load::{self, LoadOptions};
use crate::stage::nest::{self, NestItem, NestOptions, Nesting};
use crate::stage::offset::{self, OffsetMeshes, OffsetOptions};
use crate::stage::strips::{self, StripOptions, StripSets};
use crate::stage::unfold::{self, Nets};
use crate::stage::{Layer, render};
pub use files::Files;

/// One model carried through the per-model stages.
#[derive(Clone, Debug)]
pub struct ModelBuild {
    /// Model name.
    pub name: String,
    /// The validated mesh.
    pub mesh: Mesh,
    /// G_C.
    pub dual: DualGraph,
    /// G_A and G_B.
    pub strips: StripSets,
    /// Offset meshes.
    pub offsets: OffsetMeshes,
    /// Nets, parallel to the strips.
    pub nets: Nets,
    /// Tag text per layer and strip.
    pub labels: [Vec<String>; 2],
    /// The stages run for this model, in order, each built or read from the cache.
    pub stages: Vec<StageRun>,
}

/// An output file, path relative to the output directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputFile {
    /// Relative path (`sheets/S1-A.svg`).
    pub path: PathBuf,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// A finished build, not yet written.
#[derive(Clone, Debug)]
pub struct Build {
    /// Per model.
    pub models: Vec<ModelBuild>,
    /// Sheets.
    pub nesting: Nesting,
    /// The assembly plan.
    pub plan: AssemblyPlan,
    /// `layout.json` as data.
    pub layout: Layout,
    /// `report.json` as data.
    pub report: Report,
    /// Every output file.
    pub outputs: Vec<OutputFile>,
    /// Warnings from every stage, with the files they concern.
    pub warnings: Vec<Diagnostic>,
}

/// Why a build stopped.
#[derive(Debug)]
pub enum BuildError {
    /// The user's input is wrong (exit code 1).
    Input(Vec<Diagnostic>),
    /// twofold's own self-check failed: a bug (exit code 3).
    Internal(String),
}

impl From<Diagnostic> for BuildError {
    fn from(d: Diagnostic) -> Self {
        BuildError::Input(vec![d])
    }
}

/// Stage names reported to a progress callback.
pub type Progress<'a> = &'a dyn Fn(&str);

/// Runs the whole pipeline for a project, without a cache.
pub fn build(
    project: &Project,
    files: &Files,
    progress: Progress<'_>,
) -> Result<Build, BuildError> {
    build_cached(project, files, &Cache::disabled(), progress)
}

/// Runs the whole pipeline for a project, reading and storing stage results in `cache`.
pub fn build_cached(
    project: &Project,
    files: &Files,
    cache: &Cache,
    progress: Progress<'_>,
) -> Result<Build, BuildError> {
    let mut warnings = Vec::new();
    let mut models = Vec::with_capacity(project.models.len());
    for spec in &project.models {
        progress(&format!("loading {}", spec.name));
        let begun = Instant::now();
        let bytes = files.read(&spec.mesh).map_err(|e| {
            Diagnostic::error(format!("cannot read mesh file of model `{}`: {e}", spec.name))
                .in_file(&spec.mesh_display)
        })?;
        let base = spec.mesh.parent().map(PathBuf::from).unwrap_or_default();
        let resources = |uri: &str| files.read(&base.join(uri));
        let loaded =
            load::load(&bytes, &resources, &LoadOptions { format: spec.format, scale: spec.scale })
                .map_err(|d| d.in_file(&spec.mesh_display))?;
        warnings.extend(loaded.warnings.into_iter().map(|d| d.in_file(&spec.mesh_display)));
        let mesh = loaded.mesh;
        let load = StageRun::new(Some(&spec.name), "load", StageStatus::Built, begun.elapsed());
        let (mut model, model_warnings) =
            model_stages_cached(project, spec, mesh, cache, progress)?;
        model.stages.insert(0, load);
        warnings.extend(model_warnings);
        models.push(model);
    }
    finish_cached(project, models, warnings, cache, progress)
}

/// The per-model stages after loading: dual graph, strips, offsets, nets; without a cache.
pub fn model_stages(
    project: &Project,
    spec: &ModelSpec,
    mesh: Mesh,
    progress: Progress<'_>,
) -> Result<(ModelBuild, Vec<Diagnostic>), BuildError> {
    model_stages_cached(project, spec, mesh, &Cache::disabled(), progress)
}

/// The per-model stages after loading, strip selection through `cache`.
pub fn model_stages_cached(
    project: &Project,
    spec: &ModelSpec,
    mesh: Mesh,
    cache: &Cache,
    progress: Progress<'_>,
) -> Result<(ModelBuild, Vec<Diagnostic>), BuildError> {
    let mut warnings = Vec::new();
    let mut stages = Vec::new();
    let several = project.models.len() > 1;
    let model = Some(spec.name.as_str());

    progress(&format!("selecting strips of {}", spec.name));
    let begun = Instant::now();
    let dual = dual::dual_graph(&mesh);
    stages.push(StageRun::new(model, "dual", StageStatus::Built, begun.elapsed()));
    let seed_face = match spec.seed_face {
        Some(choice) if choice.face as usize >= mesh.face_count() => {
            let f = choice.face;
            return Err(Diagnostic::error(format!(
                "seed_face {f} of model `{}` does not exist: the mesh has {} faces",
                spec.name,
                mesh.face_count()
            ))
            .in_file(&project.manifest_path)
            .at_line(choice.location.line)
            .into());
        }
        other => other.map(|choice| FaceId(choice.face)),
    };
    let strip_options = strip_options(project, seed_face, spec.strips);
    // Strip selection reads the mesh (the dual graph is a function of it) and its options.
    let begun = Instant::now();
    let key = strips_key(&mesh, &strip_options);
    let strips = match cache.get::<StripSets>(key) {
        Some(strips) => {
            stages.push(StageRun::new(model, "strips", StageStatus::Cached, begun.elapsed()));
            strips
        }
        None => {
            let strips = strips::select(&mesh, &dual, &strip_options)
                .map_err(|d| d.in_file(&spec.mesh_display))?;
            cache.put(key, &strips);
            stages.push(StageRun::new(model, "strips", StageStatus::Built, begun.elapsed()));
            strips
        }
    };

    progress(&format!("unfolding {}", spec.name));
    let begun = Instant::now();
    let offsets =
        offset::offset(&mesh, &OffsetOptions { compensation: project.paper.compensation });
    stages.push(StageRun::new(model, "offset", StageStatus::Built, begun.elapsed()));
    let begun = Instant::now();
    warnings.extend(offsets.warnings.iter().map(|d| d.clone().in_file(&spec.mesh_display)));
    let unfold::Unfolded { strips, nets, warnings: cuts } =
        unfold::unfold(&mesh, &dual, &strips, &offsets);
    stages.push(StageRun::new(model, "unfold", StageStatus::Built, begun.elapsed()));
    warnings
        .extend(strips.warnings.iter().chain(&cuts).map(|d| d.clone().in_file(&spec.mesh_display)));
    let labels = Layer::BOTH.map(|layer| {
        (0..strips.layer(layer).len())
            .map(|k| {
                let id = layer.strip_id(k);
                if several { format!("{} {id}", spec.name) } else { id }
            })
            .collect()
    });
    Ok((
        ModelBuild { name: spec.name.clone(), mesh, dual, strips, offsets, nets, labels, stages },
        warnings,
    ))
}

/// Built, or read from the cache.
fn status(cached: bool) -> StageStatus {
    if cached { StageStatus::Cached } else { StageStatus::Built }
}

/// The cache key of strip selection: its version, the mesh and every option it reads.
fn strips_key(mesh: &Mesh, options: &StripOptions) -> Key {
    KeyBuilder::new("strips", strips::VERSION)
        .mesh(mesh)
        .f64(options.printable_width)
        .f64(options.printable_height)
        .option_u64(options.seed_face.map(|f| u64::from(f.0)))
        .str(options.algorithm.name())
        .str(options.shape.name())
        .str(options.direction.name())
        .finish()
}

/// What strip selection reads from the project, for one model.
fn strip_options(
    project: &Project,
    seed_face: Option<FaceId>,
    choice: StripChoice,
) -> StripOptions {
    StripOptions {
        printable_width: project.paper.sheet.width - 2.0 * project.paper.margin,
        printable_height: project.paper.sheet.height - 2.0 * project.paper.margin,
        seed_face,
        algorithm: choice.algorithm,
        shape: choice.shape,
        direction: choice.direction,
    }
}

/// One model's strip figures under every algorithm (`twofold build --compare-algorithms`).
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Model name.
    pub model: String,
    /// The algorithm its build used.
    pub used: StripAlgorithm,
    /// Per algorithm, in [`StripAlgorithm::CONCRETE`] order; `None` where it does not apply
    /// (`regular` on a mesh that is not a grid) or selection failed.
    pub figures: Vec<(StripAlgorithm, Option<strips::Figures>)>,
}

/// Selects each model's strips with every algorithm, for comparison. Pure: the built models
/// carry their meshes and dual graphs.
pub fn compare_algorithms(project: &Project, models: &[ModelBuild]) -> Vec<Comparison> {
    models
        .iter()
        .zip(&project.models)
        .map(|(m, spec)| {
            let seed_face =
                spec.seed_face.map(|c| FaceId(c.face)).filter(|f| f.index() < m.mesh.face_count());
            let figures = StripAlgorithm::CONCRETE
                .iter()
                .map(|&algorithm| {
                    let choice = StripChoice { algorithm, ..spec.strips };
                    let options = strip_options(project, seed_face, choice);
                    let sets = strips::select(&m.mesh, &m.dual, &options).ok();
                    let sets = sets.filter(|s| s.algorithm == algorithm);
                    (algorithm, sets.map(|s| s.figures(&m.dual)))
                })
                .collect();
            Comparison { model: m.name.clone(), used: m.strips.algorithm, figures }
        })
        .collect()
}

/// The stages over all models: nesting, the assembly plan, rendering, the layout check.
pub fn finish(
    project: &Project,
    models: Vec<ModelBuild>,
    warnings: Vec<Diagnostic>,
    progress: Progress<'_>,
) -> Result<Build, BuildError> {
    finish_cached(project, models, warnings, &Cache::disabled(), progress)
}

/// [`finish`], each sheet's drawing through `cache`, keyed by the sheet's own content (so a
/// build whose nesting did not change renders nothing).
pub fn finish_cached(
    project: &Project,
    models: Vec<ModelBuild>,
    warnings: Vec<Diagnostic>,
    cache: &Cache,
    progress: Progress<'_>,
) -> Result<Build, BuildError> {
    progress("nesting");
    let begun = Instant::now();
    let mut stages: Vec<StageRun> = models.iter().flat_map(|m| m.stages.iter().cloned()).collect();
    let items: Vec<NestItem<'_>> = models
        .iter()
        .enumerate()
        .flat_map(|(m, model)| {
            Layer::BOTH.into_iter().flat_map(move |layer| {
                model.nets.layers[layer.index()].iter().enumerate().map(move |(k, net)| NestItem {
                    model: m,
                    layer,
                    strip: k,
                    label: &model.labels[layer.index()][k],
                    net,
                })
            })
        })
        .collect();
    let paper = &project.paper;
    let nesting = nest::nest(
        &items,
        &NestOptions {
            width: paper.sheet.width,
            height: paper.sheet.height,
            margin: paper.margin,
            spacing: paper.spacing,
            strategy: project.nesting,
        },
    )?;
    stages.push(StageRun::new(None, "nest", StageStatus::Built, begun.elapsed()));

    progress("rendering");
    let begun = Instant::now();
    let inputs: Vec<assembly::ModelInput<'_>> = models
        .iter()
        .map(|m| assembly::ModelInput {
            name: &m.name,
            mesh: &m.mesh,
            dual: &m.dual,
            strips: &m.strips,
            labels: [&m.labels[0], &m.labels[1]],
        })
        .collect();
    let plan = assembly::plan(&project.name, &inputs, project.assembly);
    let layout = layout(&models, &nesting);
    // Check the file as written, not the values before they were rounded and serialised.
    let layout_text = output::to_json(&layout, false);
    let problems = match serde_json::from_str::<Layout>(&layout_text) {
        Ok(written) => crate::verify::check_layout(&written, paper.spacing),
        Err(e) => vec![format!("layout.json does not read back: {e}")],
    };
    if !problems.is_empty() {
        return Err(BuildError::Internal(format!(
            "the finished layout failed twofold's own check (a bug, please report it):\n  {}",
            problems.join("\n  ")
        )));
    }
    let mut report = report(project, &models, &nesting, &warnings);

    let mut outputs = Vec::new();
    // Sheets and the assembly sheet render independently; `collect` keeps the sheets' order,
    // so the output is the same whatever the number of threads.
    let render_sheets = || -> Vec<([OutputFile; 2], bool)> {
        nesting
            .sheets
            .par_iter()
            .map(|sheet| {
                let key = KeyBuilder::new("sheet", render::VERSION)
                    .serialized(&(sheet, &project.cutter, &project.tags))
                    .finish();
                let (drawing, cached) = match cache.get::<render::Drawing>(key) {
                    Some(drawing) => (drawing, true),
                    None => {
                        let drawing = render::sheet(sheet, &project.cutter, &project.tags);
                        cache.put(key, &drawing);
                        (drawing, false)
                    }
                };
                let files = [
                    OutputFile { path: sheet.svg_path().into(), bytes: drawing.svg.into_bytes() },
                    OutputFile { path: sheet.pdf_path().into(), bytes: drawing.pdf },
                ];
                (files, cached)
            })
            .collect()
    };
    let assembly_key = KeyBuilder::new("assembly", render::VERSION).serialized(&plan).finish();
    let render_assembly = || {
        let begun = Instant::now();
        let (drawing, cached) = match cache.get::<render::Drawing>(assembly_key) {
            Some(drawing) => (drawing, true),
            None => {
                let drawing = render::assembly(&plan);
                cache.put(assembly_key, &drawing);
                (drawing, false)
            }
        };
        (drawing, StageRun::new(None, "assembly", status(cached), begun.elapsed()))
    };
    let ((sheets, sheets_ms), (assembly, assembly_run)) =
        rayon::join(|| (render_sheets(), begun.elapsed()), render_assembly);
    let all_cached = sheets.iter().all(|(_, cached)| *cached);
    let sheets_run = StageRun::new(None, "sheets", status(all_cached), sheets_ms);
    outputs.extend(sheets.into_iter().flat_map(|(files, _)| files));
    outputs.push(OutputFile { path: "assembly.svg".into(), bytes: assembly.svg.into_bytes() });
    outputs.push(OutputFile { path: "assembly.pdf".into(), bytes: assembly.pdf });
    outputs.push(OutputFile { path: "layout.json".into(), bytes: layout_text.into_bytes() });
    stages.push(sheets_run);
    stages.push(assembly_run);
    report.stages = stages;
    outputs.push(OutputFile {
        path: "report.json".into(),
        bytes: output::to_json(&report, true).into_bytes(),
    });
    Ok(Build { models, nesting, plan, layout, report, outputs, warnings })
}

fn mm3(p: crate::geom::DVec3) -> [Mm; 3] {
    [Mm(p.x), Mm(p.y), Mm(p.z)]
}

/// `layout.json` from the build.
fn layout(models: &[ModelBuild], nesting: &Nesting) -> Layout {
    use output::{
        LayoutFace, LayoutLayer, LayoutLayers, LayoutModel, LayoutPiece, LayoutSheet, LayoutStrip,
    };
    let layer_of = |m: &ModelBuild, layer: Layer| LayoutLayer {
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
    Layout {
        format: "twofold-layout".into(),
        version: 1,
        units: "mm".into(),
        models: models
            .iter()
            .map(|m| LayoutModel {
                name: m.name.clone(),
                compensation: Mm(m.offsets.compensation),
                vertices: m.mesh.vertices().iter().map(|&p| mm3(p)).collect(),
                faces: m.mesh.face_lists(),
                layers: LayoutLayers { a: layer_of(m, Layer::A), b: layer_of(m, Layer::B) },
                unconnected: m
                    .strips
                    .unconnected
                    .iter()
                    .map(|&c| m.dual.connection(c).faces.map(|f| f.0))
                    .collect(),
            })
            .collect(),
        sheets: nesting
            .sheets
            .iter()
            .map(|sheet| LayoutSheet {
                id: sheet.id(),
                layer: sheet.layer.letter().into(),
                width: Mm(sheet.width),
                height: Mm(sheet.height),
                margin: Mm(sheet.margin),
                svg: sheet.svg_path(),
                pdf: sheet.pdf_path(),
                pieces: sheet
                    .pieces
                    .iter()
                    .map(|p| LayoutPiece {
                        model: models[p.model].name.clone(),
                        strip: sheet.layer.strip_id(p.strip),
                        placed: p
                            .faces
                            .iter()
                            .map(|f| LayoutFace {
                                face: f.face.0,
                                points: f.points.iter().map(|q| [Mm(q.x), Mm(q.y)]).collect(),
                            })
                            .collect(),
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// `report.json` from the build.
fn report(
    project: &Project,
    models: &[ModelBuild],
    nesting: &Nesting,
    warnings: &[Diagnostic],
) -> Report {
    use output::{BuildReport, ModelReport, PerLayer, TrialReport};
    let length = |segments: &mut dyn Iterator<Item = &[crate::geom::DVec2; 2]>| -> f64 {
        segments.map(|s| s[0].distance(s[1])).sum()
    };
    let pieces = || nesting.sheets.iter().flat_map(|s| &s.pieces);
    let cut_length = length(&mut pieces().flat_map(|p| &p.cuts));
    let fold_length = length(&mut pieces().flat_map(|p| &p.folds));
    let face_area: f64 =
        pieces().flat_map(|p| &p.faces).map(|f| crate::geom::signed_area(&f.points).abs()).sum();
    let sheet_area: f64 = nesting.sheets.iter().map(|s| s.width * s.height).sum();
    let count = |layer: Layer| nesting.sheets.iter().filter(|s| s.layer == layer).count();
    Report {
        format: "twofold-report",
        version: 1,
        project: project.name.clone(),
        models: models
            .iter()
            .map(|m| {
                let figures = m.strips.figures(&m.dual);
                let optimum = strips::optimum(&m.dual);
                let edge = m.mesh.average_edge_length();
                ModelReport {
                    name: m.name.clone(),
                    faces: m.mesh.face_count(),
                    vertices: m.mesh.vertex_count(),
                    connections: m.dual.connections.len(),
                    average_edge_length: Mm(edge),
                    thickness_ratio: Mm(if edge > 0.0 {
                        project.paper.thickness / edge
                    } else {
                        0.0
                    }),
                    strips: PerLayer { a: figures.strips[0], b: figures.strips[1] },
                    longest_strip: PerLayer { a: figures.longest[0], b: figures.longest[1] },
                    unconnected: figures.unconnected,
                    coverage: Mm(figures.coverage),
                    chains: Mm(figures.chains),
                    algorithm: m.strips.algorithm.name(),
                    algorithms_tried: m
                        .strips
                        .trials
                        .iter()
                        .map(|t| TrialReport::new(t.algorithm.name(), &t.figures))
                        .collect(),
                    unconnected_optimum: optimum.unconnected,
                    unconnected_optimum_proven: optimum.proven,
                }
            })
            .collect(),
        build: BuildReport {
            sheets: nesting.sheets.len(),
            sheets_per_layer: PerLayer { a: count(Layer::A), b: count(Layer::B) },
            sheet_size: [Mm(project.paper.sheet.width), Mm(project.paper.sheet.height)],
            cut_length: Mm(cut_length),
            fold_length: Mm(fold_length),
            utilisation: Mm(if sheet_area > 0.0 { face_area / sheet_area } else { 0.0 }),
            nesting: output::NestingReport::new(nesting),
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

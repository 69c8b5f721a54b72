//! The pipeline driver: the only code that knows the order of the stages. It reads input files
//! through the recording [`files::Files`] seam, runs every stage, checks the result with
//! [`crate::verify`], and hands back the output files in memory; [`write::write_outputs`] puts them on disk.

pub mod files;
pub mod fresh;
mod layout;
mod report;
mod sheets;
pub mod write;

use std::path::PathBuf;

use rayon::prelude::*;

use std::time::Instant;

use crate::cache::{Cache, Key, KeyBuilder, StageKey};
use crate::diagnostic::Diagnostic;
use crate::manifest::{ModelSpec, Project, RepairMode, StripAlgorithm, StripChoice};
use crate::mesh::{FaceId, Mesh};
use crate::output::{self, Layout, Report, StageRun, StageStatus};
use crate::stage::assembly::{self, AssemblyPlan};
use crate::stage::dual::{self, DualGraph};
use crate::stage::load::{self, LoadOptions};
use crate::stage::material::{self, MaterialUse};
use crate::stage::nest::{self, NestItem, NestOptions, Nesting};
use crate::stage::offset::{self, OffsetMeshes, OffsetOptions};
use crate::stage::strips::{self, StripOptions, StripSets};
use crate::stage::unfold::{self, Nets};
use crate::stage::{self, Layer, render};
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
    /// What loading repaired in its mesh (none for a mesh handed in built).
    pub repairs: load::Repairs,
    /// Content hashes of its results, for the keys of the stages over all models.
    pub hashes: ModelHashes,
}

/// Content hashes of one model's stage results ([`Key::NONE`] when built without a cache).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelHashes {
    /// The loaded mesh.
    pub mesh: Key,
    /// The unfold stage's result: the final strips and their nets.
    pub unfolded: Key,
    /// The final strips (after unfold's cuts).
    pub strips: Key,
    /// The offset meshes.
    pub offsets: Key,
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
    /// `report.json` as data.
    pub report: Report,
    /// Every output file.
    pub outputs: Vec<OutputFile>,
    /// Warnings from every stage, with the files they concern.
    pub warnings: Vec<Diagnostic>,
}

impl Build {
    /// `layout.json` read back as data.
    pub fn layout(&self) -> Layout {
        let file = self.outputs.iter().find(|f| f.path.as_os_str() == "layout.json");
        let text = file.map_or(&[][..], |f| &f.bytes[..]);
        serde_json::from_slice(text).expect("every build writes a layout.json that reads back")
    }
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

/// What a running build tells whoever runs it: each stage as it begins, and the pieces placed
/// while nesting. Any `Fn(&str)` hears the stages only.
pub trait Progress: Sync {
    /// A stage begins: its name and, for a model's stages, the model's.
    fn stage(&self, name: &str);
    /// Pieces placed so far while a layer nests (told from the nester's threads).
    fn placed(&self, _placed: nest::Placed) {}
}

impl<F: Fn(&str) + Sync> Progress for F {
    fn stage(&self, name: &str) {
        self(name)
    }
}

/// Runs the whole pipeline for a project, reading and storing stage results in `cache`.
///
/// Every stage is keyed by the options it reads and the content hashes of its inputs' results
/// (not their keys), so a change that leaves a result as it was stops there: a mesh re-saved
/// with the same geometry loads again and rebuilds nothing after.
pub fn build(
    project: &Project,
    files: &Files,
    cache: &Cache,
    progress: &dyn Progress,
) -> Result<Build, BuildError> {
    let mut warnings = Vec::new();
    let mut models = Vec::with_capacity(project.models.len());
    for spec in &project.models {
        let (model, model_warnings) = model_cached(project, spec, files, cache, false, progress)?;
        // A face folds to at most two neighbours in each layer of chains (and a closed mesh of
        // quads has more connections than two forests hold), so where polygons leave edges
        // unfolded, the mesh is split into triangles and the strips chosen again; the split
        // mesh is kept when it folds more.
        let retry = spec.repair.mode == RepairMode::Auto
            && !model.strips.unconnected.is_empty()
            && model.mesh.face_ids().any(|f| model.mesh.face(f).len() > 3);
        // Should the split mesh fail where the mesh as loaded did not, the first build stands.
        let split =
            retry.then(|| model_cached(project, spec, files, cache, true, progress).ok()).flatten();
        let (model, model_warnings) = match split {
            Some(split) if split.0.strips.unconnected.len() < model.strips.unconnected.len() => {
                split
            }
            _ => (model, model_warnings),
        };
        warnings.extend(model_warnings);
        models.push(model);
    }
    finish(project, models, warnings, cache, progress)
}

/// One model through the cache, from its mesh file to its nets, with its load warnings
/// first; `split_polygons` splits the mesh's polygons into triangles as it loads.
fn model_cached(
    project: &Project,
    spec: &ModelSpec,
    files: &Files,
    cache: &Cache,
    split_polygons: bool,
    progress: &dyn Progress,
) -> Result<(ModelBuild, Vec<Diagnostic>), BuildError> {
    progress.stage(&format!("loading {}", spec.name));
    let mut runner = Runner::new(cache, Some(&spec.name));
    let (loaded, mesh_hash) = load_stage(project, spec, files, split_polygons, &mut runner)?;
    let spec = &seed_in_mesh(project, spec, &loaded.source_faces, loaded.file_faces)?;
    let mut warnings: Vec<Diagnostic> =
        loaded.warnings.into_iter().map(|d| d.in_file(&spec.mesh_display)).collect();
    let (mut model, model_warnings) =
        model_stages_with(project, spec, loaded.mesh, mesh_hash, runner, progress)?;
    model.repairs = loaded.repairs;
    warnings.extend(model_warnings);
    Ok((model, warnings))
}

/// The model with its `seed_face`, which counts the file's faces, moved to the mesh's
/// numbering: repairs split and drop faces, and the first face made from the file's face
/// stands for it. A face past the file's is left for the strips' own check to report.
fn seed_in_mesh(
    project: &Project,
    spec: &ModelSpec,
    source_faces: &[u32],
    file_faces: u32,
) -> Result<ModelSpec, BuildError> {
    let mut spec = spec.clone();
    if let Some(choice) = spec.seed_face.as_mut() {
        // Sources rise with the mesh's faces (repairs keep the file's order).
        let first = source_faces.partition_point(|&s| s < choice.face);
        match source_faces.get(first) {
            Some(&s) if s == choice.face => choice.face = first as u32,
            _ if choice.face >= file_faces => {}
            _ => {
                return Err(Diagnostic::error(format!(
                    "seed_face {} of model `{}` was dropped when its mesh was repaired",
                    choice.face, spec.name
                ))
                .in_file(&project.manifest_path)
                .at_line(choice.location.line)
                .with_help("pick another face; the build's warnings list the faces dropped")
                .into());
            }
        }
    }
    Ok(spec)
}

/// What the load stage stores: the loaded mesh and the content of each resource it read (a
/// glTF's buffers), which a cached load checks again before it is used.
#[derive(serde::Serialize, serde::Deserialize)]
struct LoadEntry {
    loaded: load::Loaded,
    resources: Vec<(String, Key)>,
}

/// Loads one model's mesh through the cache: keyed by the file's bytes and the load options.
fn load_stage(
    project: &Project,
    spec: &ModelSpec,
    files: &Files,
    split_polygons: bool,
    runner: &mut Runner<'_>,
) -> Result<(load::Loaded, Key), BuildError> {
    let (bytes, bytes_hash) =
        files.read_hashed_at_most(&spec.mesh, load::MAX_FILE_BYTES).map_err(|e| {
            let error =
                Diagnostic::error(format!("cannot read mesh file of model `{}`: {e}", spec.name))
                    .in_file(&spec.mesh_display);
            match e.kind() {
                std::io::ErrorKind::FileTooLarge => error.with_help(
                    "decimate the mesh in your modeller: a paper model has hundreds or \
                     thousands of faces",
                ),
                _ => error,
            }
        })?;
    let base = spec.mesh.parent().map(PathBuf::from).unwrap_or_default();
    let options = LoadOptions {
        format: spec.format,
        scale: spec.scale,
        repair: spec.repair,
        compensation: project.paper.compensation,
        split_polygons,
    };
    // Compensation is a load option (faces must stay flat in both layers), but a mesh that
    // loads the same under a new thickness has the same content hash: nothing after reruns.
    let key = StageKey::new("load", load::VERSION)
        .input("mesh file", bytes_hash)
        .option("format, scale, repair, min_part_faces, compensation and polygons split", &options);
    let unchanged = |entry: &LoadEntry| {
        entry.resources.iter().all(|(uri, hash)| {
            files.read_hashed(&base.join(uri)).is_ok_and(|(_, read)| read == *hash)
        })
    };
    let (entry, hash) = runner.stage_checked("load", key, unchanged, || {
        let read = std::cell::RefCell::new(Vec::new());
        let resources = |uri: &str| {
            let (bytes, hash) = files.read_hashed(&base.join(uri))?;
            read.borrow_mut().push((uri.to_owned(), hash));
            Ok(bytes)
        };
        let loaded = load::load(&bytes, &resources, &options)
            .map_err(|d| BuildError::from(d.in_file(&spec.mesh_display)))?;
        Ok::<_, BuildError>(LoadEntry { loaded, resources: read.into_inner() })
    })?;
    Ok((entry.loaded, hash))
}

/// Runs stages through the cache and records each run: built or cached, its time, and why it
/// was built.
struct Runner<'a> {
    cache: &'a Cache,
    model: Option<&'a str>,
    runs: Vec<StageRun>,
}

impl<'a> Runner<'a> {
    fn new(cache: &'a Cache, model: Option<&'a str>) -> Self {
        Runner { cache, model, runs: Vec::new() }
    }

    /// The result of `stage` under `key`: read from the cache, or built and stored. Returns it
    /// with the hash of its content, which downstream stages key on.
    fn stage<T, E>(
        &mut self,
        stage: &'static str,
        key: StageKey,
        build: impl FnOnce() -> Result<T, E>,
    ) -> Result<(T, Key), E>
    where
        T: serde::Serialize + serde::de::DeserializeOwned,
    {
        self.stage_checked(stage, key, |_| true, build)
    }

    /// [`Runner::stage`] for a stage that cannot fail.
    fn pure<T>(&mut self, stage: &'static str, key: StageKey, build: impl FnOnce() -> T) -> (T, Key)
    where
        T: serde::Serialize + serde::de::DeserializeOwned,
    {
        let result = self.stage(stage, key, || Ok::<_, std::convert::Infallible>(build()));
        result.unwrap_or_else(|never| match never {})
    }

    /// [`Runner::stage`], using a cached result only if `usable` accepts it.
    fn stage_checked<T, E>(
        &mut self,
        stage: &'static str,
        key: StageKey,
        usable: impl FnOnce(&T) -> bool,
        build: impl FnOnce() -> Result<T, E>,
    ) -> Result<(T, Key), E>
    where
        T: serde::Serialize + serde::de::DeserializeOwned,
    {
        let begun = Instant::now();
        let scope = match self.model {
            Some(model) => format!("{model}/{stage}"),
            None => stage.to_owned(),
        };
        let k = key.key();
        if let Some((value, hash)) = self.cache.fetch::<T>(k).filter(|(v, _)| usable(v)) {
            self.cache.explain(&scope, &key, false);
            self.runs.push(StageRun::new(self.model, stage, StageStatus::Cached, begun.elapsed()));
            return Ok((value, hash));
        }
        let value = build()?;
        let hash = self.cache.store(k, &value);
        let because = self.cache.explain(&scope, &key, true);
        let run = StageRun::new(self.model, stage, StageStatus::Built, begun.elapsed());
        self.runs.push(run.because(because));
        Ok((value, hash))
    }
}

/// The per-model stages after loading: dual graph, strips, offsets, nets; without a cache.
pub fn model_stages(
    project: &Project,
    spec: &ModelSpec,
    mesh: Mesh,
    progress: &dyn Progress,
) -> Result<(ModelBuild, Vec<Diagnostic>), BuildError> {
    let cache = Cache::disabled();
    let runner = Runner::new(&cache, Some(&spec.name));
    model_stages_with(project, spec, mesh, Key::NONE, runner, progress)
}

/// The per-model stages after loading, each through the runner's cache; `mesh_hash` is the
/// loaded mesh's content hash.
fn model_stages_with(
    project: &Project,
    spec: &ModelSpec,
    mesh: Mesh,
    mesh_hash: Key,
    mut runner: Runner<'_>,
    progress: &dyn Progress,
) -> Result<(ModelBuild, Vec<Diagnostic>), BuildError> {
    let mut warnings = Vec::new();
    let several = project.models.len() > 1;

    progress.stage(&format!("selecting strips of {}", spec.name));
    let dual_key = StageKey::new("dual", dual::VERSION).input("mesh", mesh_hash);
    let (dual, _) = runner.pure("dual", dual_key, || dual::dual_graph(&mesh));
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
    let (strips, strips_hash) =
        runner.stage("strips", strips_key(mesh_hash, &strip_options), || {
            strips::select(&mesh, &dual, &strip_options).map_err(|d| d.in_file(&spec.mesh_display))
        })?;

    progress.stage(&format!("unfolding {}", spec.name));
    let offset_options = OffsetOptions { compensation: project.paper.compensation };
    let offset_key = StageKey::new("offset", offset::VERSION)
        .input("mesh", mesh_hash)
        .option("[paper] thickness and compensate", &offset_options.compensation);
    let (offsets, offsets_hash) =
        runner.pure("offset", offset_key, || offset::offset(&mesh, &offset_options));
    warnings.extend(offsets.warnings.iter().map(|d| d.clone().in_file(&spec.mesh_display)));
    let paper = &project.paper;
    let unfold_key = StageKey::new("unfold", unfold::VERSION)
        .input("mesh", mesh_hash)
        .input("strips", strips_hash)
        .input("offsets", offsets_hash)
        .option(
            "[paper] thickness and compensation (guidance)",
            &(paper.thickness, paper.compensation),
        )
        .option("guidance", &stage::guidance::VERSION)
        .option("[openings]", &project.openings);
    let (unfolded, unfold_hash) = runner.pure("unfold", unfold_key, || {
        let mut unfolded = unfold::unfold(&mesh, &dual, &strips, &offsets);
        let guidance = stage::guidance::mesh_warnings(&mesh, &dual, &unfolded.strips, paper);
        unfolded.warnings.extend(guidance);
        if let Some(options) = &project.openings {
            unfolded.nets = crate::stage::openings::cut_openings(&mesh, &unfolded.nets, options).0;
        }
        unfolded
    });
    let unfold::Unfolded { strips, nets, warnings: cuts } = unfolded;
    // The final strips alone (the assembly plan reads them, not the nets).
    let final_strips = if runner.cache.is_enabled() {
        KeyBuilder::new("final strips", 0).serialized(&strips).finish()
    } else {
        Key::NONE
    };
    warnings
        .extend(strips.warnings.iter().chain(&cuts).map(|d| d.clone().in_file(&spec.mesh_display)));
    let labels = strip_labels(several, &spec.name, &strips);
    let stages = runner.runs;
    Ok((
        ModelBuild {
            name: spec.name.clone(),
            mesh,
            dual,
            strips,
            offsets,
            nets,
            labels,
            stages,
            repairs: load::Repairs::default(),
            hashes: ModelHashes {
                mesh: mesh_hash,
                unfolded: unfold_hash,
                strips: final_strips,
                offsets: offsets_hash,
            },
        },
        warnings,
    ))
}

/// Built, or read from the cache.
fn status(cached: bool) -> StageStatus {
    if cached { StageStatus::Cached } else { StageStatus::Built }
}

/// The cache key of strip selection: its version, the mesh and every option it reads.
fn strips_key(mesh_hash: Key, options: &StripOptions) -> StageKey {
    // Taken apart field by field, so an option added to selection cannot be left out of its key.
    let StripOptions {
        printable_width,
        printable_height,
        seed_face,
        algorithm,
        shape,
        direction,
        economy,
        spacing,
        nesting,
    } = options;
    StageKey::new("strips", strips::VERSION)
        .input("mesh", mesh_hash)
        .option("[paper] sheet, margin and spacing", &(printable_width, printable_height, spacing))
        .option("seed_face", &seed_face.map(|f| f.0))
        .option("[strips]", &(algorithm.name(), shape.name(), direction.name(), economy.name()))
        .option("[nesting]", nesting)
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
        economy: choice.economy,
        spacing: project.paper.spacing,
        nesting: project.nesting,
    }
}

/// One model's figures under every algorithm (`twofold build --compare-algorithms`).
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Model name.
    pub model: String,
    /// The algorithm its build used.
    pub used: StripAlgorithm,
    /// Per algorithm, in [`StripAlgorithm::CONCRETE`] order; `None` where it does not apply
    /// (`regular` on a mesh that is not a grid) or selection failed.
    pub figures: Vec<(StripAlgorithm, Option<Compared>)>,
}

/// What one algorithm gives on one model.
#[derive(Clone, Debug, PartialEq)]
pub struct Compared {
    /// The strips' figures, as cut (after unfold's cuts, as `report.json`'s).
    pub strips: strips::Figures,
    /// The strips unfolded and nested on the project's sheets, the model alone; `None` when a
    /// strip fits no sheet.
    pub material: Option<MaterialUse>,
}

/// Selects, unfolds and nests each model's strips with every algorithm, for comparison: each
/// model on sheets of its own (in a build of several models they share sheets), with the
/// build's offsets, sheet and nesting options. Pure: the built models carry their meshes, dual
/// graphs and offsets. The runs are independent and run in parallel, collected in order.
pub fn compare_algorithms(project: &Project, models: &[ModelBuild]) -> Vec<Comparison> {
    let runs: Vec<(usize, StripAlgorithm)> = (0..models.len())
        .flat_map(|m| StripAlgorithm::CONCRETE.into_iter().map(move |a| (m, a)))
        .collect();
    let several = project.models.len() > 1;
    let results: Vec<Option<Compared>> = runs
        .par_iter()
        .map(|&(k, algorithm)| {
            let (m, spec) = (&models[k], &project.models[k]);
            let seed_face =
                spec.seed_face.map(|c| FaceId(c.face)).filter(|f| f.index() < m.mesh.face_count());
            let choice = StripChoice { algorithm, ..spec.strips };
            let options = strip_options(project, seed_face, choice);
            let sets = strips::select(&m.mesh, &m.dual, &options).ok();
            let sets = sets.filter(|s| s.algorithm == algorithm)?;
            let unfolded = unfold::unfold(&m.mesh, &m.dual, &sets, &m.offsets);
            let labels = strip_labels(several, &m.name, &unfolded.strips);
            let items: Vec<NestItem<'_>> = nest_items(0, &unfolded.nets, &labels).collect();
            let material = nest::nest(&items, &nest_options(project)).ok().map(|nesting| {
                let strips = material::ModelStrips {
                    mesh: &m.mesh,
                    dual: &m.dual,
                    strips: &unfolded.strips,
                };
                material::measure(&[strips], &nesting, printable_area(project))
            });
            Some(Compared { strips: unfolded.strips.figures(&m.dual), material })
        })
        .collect();
    let mut results = results.into_iter();
    models
        .iter()
        .map(|m| Comparison {
            model: m.name.clone(),
            used: m.strips.algorithm,
            figures: StripAlgorithm::CONCRETE
                .into_iter()
                .map(|a| (a, results.next().flatten()))
                .collect(),
        })
        .collect()
}

/// The tag texts of a model's strips per layer: their ids, after the model's name in a build of
/// several models.
fn strip_labels(several: bool, name: &str, strips: &StripSets) -> [Vec<String>; 2] {
    Layer::BOTH.map(|layer| {
        (0..strips.layer(layer).len())
            .map(|k| {
                let id = layer.strip_id(k);
                if several { format!("{name} {id}") } else { id }
            })
            .collect()
    })
}

/// The nets of model `model` to nest, layer A first.
pub fn nest_items<'a>(
    model: usize,
    nets: &'a Nets,
    labels: &'a [Vec<String>; 2],
) -> impl Iterator<Item = NestItem<'a>> {
    Layer::BOTH.into_iter().flat_map(move |layer| {
        nets.layers[layer.index()].iter().enumerate().map(move |(k, net)| NestItem {
            model,
            layer,
            strip: k,
            label: &labels[layer.index()][k],
            layer_labels: &labels[layer.index()],
            net,
        })
    })
}

/// What nesting reads from the project.
pub fn nest_options(project: &Project) -> NestOptions {
    let paper = &project.paper;
    NestOptions {
        width: paper.sheet.width,
        height: paper.sheet.height,
        margin: paper.margin,
        spacing: paper.spacing,
        strategy: project.nesting,
    }
}

/// One sheet's area inside the margins, mm².
pub(super) fn printable_area(project: &Project) -> f64 {
    let paper = &project.paper;
    (paper.sheet.width - 2.0 * paper.margin) * (paper.sheet.height - 2.0 * paper.margin)
}

/// The stages over all models, reading and storing their results in `cache`: nesting, the
/// layout and its check, the report, the sheets' and the assembly plan's drawings.
pub fn finish(
    project: &Project,
    models: Vec<ModelBuild>,
    warnings: Vec<Diagnostic>,
    cache: &Cache,
    progress: &dyn Progress,
) -> Result<Build, BuildError> {
    let warnings = with_guidance(project, warnings);
    let mut stages: Vec<StageRun> = models.iter().flat_map(|m| m.stages.iter().cloned()).collect();
    let mut runner = Runner::new(cache, None);
    progress.stage("nesting");
    let (nesting, nesting_hash) = nest_stage(&mut runner, project, &models, progress)?;
    let letters = layout::letterings(project, &nesting);
    stages.append(&mut runner.runs);

    progress.stage("rendering");
    // The layout and its check, the sheets' drawings and the assembly plan read only the
    // nesting and the models: they run side by side, each stage recorded in this order.
    let mut layout_runner = Runner::new(cache, None);
    let (layout_text, (sheets, (plan, plan_hash))) = rayon::join(
        || layout::stage(&mut layout_runner, project, &models, (&nesting, nesting_hash), &letters),
        || {
            rayon::join(
                || sheets::render(project, (&nesting, nesting_hash), &letters, cache),
                || plan_stage(&mut runner, project, &models),
            )
        },
    );
    let layout_text = layout_text?;
    stages.append(&mut layout_runner.runs);
    let material = report::material_use(project, &models, &nesting);
    let mut report = report::report(project, &models, &nesting, &material, &letters, &warnings);
    // The assembly sheet shows the sheets' estimates, so it is drawn once they are known.
    report.build.cutting = report::cutting(project, &nesting, &sheets.sheets);
    for ((model, assembly), built) in report.models.iter_mut().zip(&plan.models).zip(&models) {
        model.assembly = output::AssemblyReport::of(assembly, plan.order.name(), &built.labels);
    }
    let summary = report::sheets_summary(&nesting, &sheets.sheets, &report, material);
    let assembly = assembly_sheet_stage(&mut runner, project, (&plan, plan_hash), &summary);
    stages.push(sheets.run);
    stages.append(&mut runner.runs);
    report.stages = stages;

    let mut outputs: Vec<OutputFile> = sheets.sheets.into_iter().flat_map(|s| s.files).collect();
    outputs.push(OutputFile { path: "assembly.svg".into(), bytes: assembly.svg.into_bytes() });
    outputs.push(OutputFile { path: "assembly.pdf".into(), bytes: assembly.pdf });
    outputs.push(OutputFile { path: "layout.json".into(), bytes: layout_text.into_bytes() });
    outputs.extend(preview_file(project, &models));
    outputs.push(OutputFile {
        path: "report.json".into(),
        bytes: output::to_json(&report, true).into_bytes(),
    });
    Ok(Build { models, nesting, plan, report, outputs, warnings })
}

/// `preview.glb`, when `[output] formats` asks for it: every model's two layers in 3D.
fn preview_file(project: &Project, models: &[ModelBuild]) -> Option<OutputFile> {
    if !project.output.has(crate::manifest::OutputFormat::Glb) {
        return None;
    }
    let shells: Vec<render::PreviewModel<'_>> = models
        .iter()
        .map(|m| render::PreviewModel {
            name: &m.name,
            mesh: &m.mesh,
            dual: &m.dual,
            strips: &m.strips,
            labels: [&m.labels[0], &m.labels[1]],
            offsets: &m.offsets,
        })
        .collect();
    let bytes = render::preview(&shells, &project.materials);
    Some(OutputFile { path: PREVIEW_FILE.into(), bytes })
}

/// The 3D preview's file, relative to the output directory.
pub const PREVIEW_FILE: &str = "preview.glb";

/// The build's warnings after the project's own (paper, cutter and tags that will not work
/// well together), which come first and name the manifest.
fn with_guidance(project: &Project, warnings: Vec<Diagnostic>) -> Vec<Diagnostic> {
    let guidance =
        stage::guidance::project_warnings(&project.paper, &project.cutter, &project.tags);
    let mut all: Vec<Diagnostic> =
        guidance.into_iter().map(|d| d.in_file(&project.manifest_path)).collect();
    all.extend(warnings);
    all
}

/// Every model's nets nested on sheets, turned over for the side that is cut face up.
/// Nesting reads every model's nets and labels, in order.
fn nest_stage(
    runner: &mut Runner<'_>,
    project: &Project,
    models: &[ModelBuild],
    progress: &dyn Progress,
) -> Result<(Nesting, Key), Diagnostic> {
    let paper = &project.paper;
    let options = nest_options(project);
    let mut key = StageKey::new("nest", nest::VERSION);
    for m in models {
        key = key
            .input(format!("nets of {}", m.name), m.hashes.unfolded)
            .option(format!("labels of {}", m.name), &m.labels);
    }
    let key = key
        .option("[paper] sheet, margin and spacing, [nesting]", &options)
        .option("[paper] side_up", &paper.side_up.name());
    runner.stage("nest", key, || {
        let items: Vec<NestItem<'_>> = models
            .iter()
            .enumerate()
            .flat_map(|(m, model)| nest_items(m, &model.nets, &model.labels))
            .collect();
        let mut nesting =
            nest::nest_reporting(&items, &options, &|placed| progress.placed(placed))?;
        // Turned over here, so layout.json, the sheets and the tags see the pieces as cut.
        stage::sides::orient(&mut nesting, paper.side_up);
        Ok::<_, Diagnostic>(nesting)
    })
}

/// The assembly plan: it reads the meshes (the dual graphs are functions of them), the final
/// strips and their labels.
fn plan_stage(
    runner: &mut Runner<'_>,
    project: &Project,
    models: &[ModelBuild],
) -> (AssemblyPlan, Key) {
    let mut key = StageKey::new("assembly", assembly::VERSION)
        .option("[project] name", &project.name)
        .option("[assembly] order", &project.assembly.name());
    for m in models {
        key = key
            .input(format!("mesh of {}", m.name), m.hashes.mesh)
            .input(format!("strips of {}", m.name), m.hashes.strips)
            .option(format!("labels of {}", m.name), &m.labels);
    }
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
    runner.pure("assembly", key, || assembly::plan(&project.name, &inputs, project.assembly))
}

/// The assembly sheet's drawing; early cut-off: a plan and sheets that came out as before are
/// not drawn again.
fn assembly_sheet_stage(
    runner: &mut Runner<'_>,
    project: &Project,
    (plan, plan_hash): (&AssemblyPlan, Key),
    summary: &render::SheetsSummary,
) -> render::Drawing {
    let key = StageKey::new("assembly sheet", render::VERSION)
        .input("plan", plan_hash)
        .option("sheets", summary)
        .option("[paper.a] and [paper.b]", &project.materials);
    let (drawing, _) =
        runner.pure("assembly sheet", key, || render::assembly(plan, summary, &project.materials));
    drawing
}

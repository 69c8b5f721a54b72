//! No-op rebuilds: a build remembers what it read and wrote, so the next one can tell, from
//! hashes of its input files and the state of its output files alone, that nothing would
//! change, and skip every stage (as `make` and `cargo` skip a fresh target).
//!
//! A build is a pure function of twofold's version and the files it read (the manifest, the
//! meshes, their resources): so if every file it read still has the same content, it would
//! read the same files again and write the same outputs. The memory is kept in the stage cache
//! under the manifest's path and the output directory; the outputs are checked against the
//! stamp the last write left (each file's hash, length and modification time).

use std::path::PathBuf;

use crate::cache::{Cache, Key, KeyBuilder};
use crate::diagnostic::Diagnostic;
use crate::manifest::Project;
use crate::output::Report;

use super::{Build, Files, write};

/// Bump when what is remembered changes.
const VERSION: u32 = 1;

/// What a finished, written build remembers.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Remembered {
    /// Every file the build read, with the hash of what it read.
    inputs: Vec<(PathBuf, Key)>,
    /// Every output but `report.json` (whose stage timings change at every build), with the
    /// hash of its bytes.
    outputs: Vec<(PathBuf, Key)>,
    /// The build's report as JSON (whose optional fields postcard could not read back).
    report: String,
    /// Its warnings.
    pub warnings: Vec<Diagnostic>,
}

impl Remembered {
    /// The build's report.
    pub fn report(&self) -> Option<Report> {
        serde_json::from_str(&self.report).ok()
    }

    /// The paths of the build's outputs, relative to its output directory, `report.json`
    /// among them.
    pub fn outputs(&self) -> Vec<PathBuf> {
        let mut paths: Vec<PathBuf> = self.outputs.iter().map(|(p, _)| p.clone()).collect();
        paths.push("report.json".into());
        paths
    }
}

/// Where a project's memory is kept: its manifest and output directory (two builds of one
/// manifest into two directories are remembered apart).
fn key(project: &Project) -> Key {
    use crate::stage::{assembly, dual, load, nest, offset, render, strips, unfold};
    // Every stage's version too: a stage whose output changed must not leave a build fresh.
    let versions = [
        load::VERSION,
        dual::VERSION,
        strips::VERSION,
        offset::VERSION,
        unfold::VERSION,
        nest::VERSION,
        assembly::VERSION,
        render::VERSION,
        crate::output::LAYOUT_VERSION,
        crate::output::REPORT_VERSION,
        crate::verify::VERSION,
    ];
    let mut builder = KeyBuilder::new("remembered build", VERSION);
    for version in versions {
        builder.u64(u64::from(version));
    }
    builder
        .str(&project.manifest_path.to_string_lossy())
        .str(&project.out_dir.to_string_lossy())
        .finish()
}

/// Remembers a build just written, if it read one version of every file.
pub fn remember(project: &Project, files: &Files, cache: &Cache, build: &Build) {
    let Some(inputs) = files.contents() else { return };
    let outputs = build
        .outputs
        .iter()
        .filter(|f| f.path.as_os_str() != "report.json")
        .map(|f| (f.path.clone(), Key::of(&f.bytes)))
        .collect();
    let remembered = Remembered {
        inputs,
        outputs,
        report: crate::output::to_json(&build.report, false),
        warnings: build.warnings.clone(),
    };
    cache.put(key(project), &remembered);
}

/// The last build of this project, if it would come out the same: every file it read (read
/// again through `files`, so watch mode sees them) has the same content, and its outputs are
/// as it wrote them.
pub fn up_to_date(project: &Project, files: &Files, cache: &Cache) -> Option<Remembered> {
    let remembered: Remembered = cache.get(key(project))?;
    remembered.report()?;
    let same_inputs = remembered
        .inputs
        .iter()
        .all(|(path, hash)| files.read_hashed(path).is_ok_and(|(_, read)| read == *hash));
    let same_outputs = write::outputs_unchanged(&project.out_dir, &remembered.outputs);
    (same_inputs && same_outputs).then_some(remembered)
}

/// Marks every stage of the remembered build cached and not run, and writes its `report.json`
/// again (the one output that changes); returns the report. `None` when the outputs changed
/// after [`up_to_date`] looked (another build wrote them meanwhile: this one must build), which
/// is checked again under the output directory's lock.
pub fn confirm(project: &Project, remembered: &Remembered) -> std::io::Result<Option<Report>> {
    let mut report = remembered
        .report()
        .ok_or_else(|| std::io::Error::other("the remembered report does not read back"))?;
    for stage in &mut report.stages {
        stage.status = crate::output::StageStatus::Cached;
        stage.ms = crate::output::Rounded(0.0);
        stage.because.clear();
    }
    let file = super::OutputFile {
        path: "report.json".into(),
        bytes: crate::output::to_json(&report, true).into_bytes(),
    };
    let written = write::replace_output_if(&project.out_dir, &file, &remembered.outputs)?;
    Ok(written.then_some(report))
}

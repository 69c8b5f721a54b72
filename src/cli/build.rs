//! `twofold build`: reads the manifest, runs the pipeline with a progress indicator, writes
//! the outputs (only when everything succeeded) and prints a summary.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use crate::cache::Cache;
use crate::manifest::{self, Project};
use crate::pipeline::{self, Build, BuildError, Files};

/// The result of running the pipeline from a manifest path.
pub(super) enum BuildOutcome {
    /// Built in memory.
    Built { project: Box<Project>, build: Box<Build> },
    /// Failed; the problem was printed; the exit code.
    Failed(u8),
}

/// A pipeline run and every input file it read (the manifest, meshes, their resources), in
/// order and without duplicates: what `twofold watch` watches.
pub(super) struct PipelineRun {
    /// Built or failed.
    pub outcome: BuildOutcome,
    /// Paths read, whether or not the build succeeded.
    pub inputs: Vec<PathBuf>,
}

/// Which stage cache a run uses.
#[derive(Clone, Copy, Debug)]
pub(super) enum CacheChoice<'a> {
    /// None: nothing read or written (`twofold check`, `--no-cache`).
    Off,
    /// `.twofold/cache/` beside the manifest.
    Default,
    /// `--cache DIR`.
    In(&'a Path),
}

/// The cache directory a choice means for a manifest.
pub(super) fn cache_dir(manifest_path: &Path, choice: CacheChoice<'_>) -> Option<PathBuf> {
    match choice {
        CacheChoice::Off => None,
        CacheChoice::Default => {
            let dir = manifest_path.parent().unwrap_or(Path::new(""));
            Some(dir.join(crate::cache::DEFAULT_DIR))
        }
        CacheChoice::In(dir) => Some(dir.to_path_buf()),
    }
}

/// `twofold build MANIFEST` means the manifest in that folder when it is one.
pub(super) fn manifest_file(manifest_path: &Path) -> PathBuf {
    if manifest_path.is_dir() {
        manifest_path.join(manifest::FILE_NAME)
    } else {
        manifest_path.to_path_buf()
    }
}

/// Reads and resolves the manifest and runs the pipeline, printing problems as they come.
pub(super) fn run_pipeline(
    manifest_path: &Path,
    out: Option<&Path>,
    cache: CacheChoice<'_>,
    progress: bool,
) -> PipelineRun {
    let manifest_path = &manifest_file(manifest_path);
    let files = Files::new();
    let outcome = run_with(&files, manifest_path, out, cache, progress);
    PipelineRun { outcome, inputs: files.paths() }
}

fn run_with(
    files: &Files,
    manifest_path: &Path,
    out: Option<&Path>,
    cache: CacheChoice<'_>,
    progress: bool,
) -> BuildOutcome {
    let text = match files.read(manifest_path) {
        Ok(bytes) => match String::from_utf8(bytes) {
            Ok(text) => text,
            Err(_) => {
                eprintln!("{}: error: the manifest is not UTF-8 text", manifest_path.display());
                return BuildOutcome::Failed(super::EXIT_INPUT);
            }
        },
        Err(e) => {
            eprintln!("{}: error: cannot read the manifest: {e}", manifest_path.display());
            return BuildOutcome::Failed(super::EXIT_USAGE_OR_IO);
        }
    };
    let mut project = match manifest::load_manifest(manifest_path, &text) {
        Ok(project) => project,
        Err(problems) => {
            for p in &problems {
                super::report::eprint(p);
            }
            return BuildOutcome::Failed(super::EXIT_INPUT);
        }
    };
    if let Some(out) = out {
        project.out_dir = out.to_path_buf();
    }
    let bar = if progress { ProgressBar::new_spinner() } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(Duration::from_millis(120));
    let cache = match cache_dir(manifest_path, cache) {
        Some(dir) => {
            let (cache, problem) = Cache::open(&dir);
            if let Some(problem) = problem {
                eprintln!("warning: cannot use the stage cache, building everything: {problem}");
            }
            cache
        }
        None => Cache::disabled(),
    };
    let result = pipeline::build_cached(&project, files, &cache, &|stage| {
        bar.set_message(stage.to_string())
    });
    bar.finish_and_clear();
    match result {
        Ok(build) => BuildOutcome::Built { project: Box::new(project), build: Box::new(build) },
        Err(BuildError::Input(problems)) => {
            for p in &problems {
                super::report::eprint(p);
            }
            BuildOutcome::Failed(super::EXIT_INPUT)
        }
        Err(BuildError::Internal(message)) => {
            eprintln!("internal error: {message}");
            BuildOutcome::Failed(super::EXIT_INTERNAL)
        }
    }
}

pub(super) fn run(
    manifest_path: &Path,
    out: Option<&Path>,
    cache: CacheChoice<'_>,
    quiet: bool,
    compare: bool,
) -> u8 {
    let started = Instant::now();
    let (project, build) = match run_pipeline(manifest_path, out, cache, !quiet).outcome {
        BuildOutcome::Built { project, build } => (project, build),
        BuildOutcome::Failed(code) => return code,
    };
    if let Err(code) = write(&project, &build) {
        return code;
    }
    if !quiet {
        for w in &build.warnings {
            super::report::eprint(w);
        }
        for m in &build.report.models {
            eprintln!(
                "{}: {} faces, strips A {} / B {}, coverage {:.1} % ({} unconnected)",
                m.name,
                m.faces,
                m.strips.a,
                m.strips.b,
                m.coverage.0 * 100.0,
                m.unconnected
            );
        }
        let b = &build.report.build;
        let stages = &build.report.stages;
        let cached =
            stages.iter().filter(|s| s.status == crate::output::StageStatus::Cached).count();
        eprintln!(
            "built {} sheet(s) (A {}, B {}) in {} ms, {cached} of {} stages from the cache → {}",
            b.sheets,
            b.sheets_per_layer.a,
            b.sheets_per_layer.b,
            started.elapsed().as_millis(),
            stages.len(),
            project.out_dir.display()
        );
    }
    if compare {
        print!("{}", comparison_table(&project, &build));
    }
    super::EXIT_OK
}

/// Writes a finished build's outputs, printing the problem if that fails.
pub(super) fn write(project: &Project, build: &Build) -> Result<(), u8> {
    pipeline::write::write_outputs(&project.out_dir, &build.outputs).map_err(|e| {
        eprintln!("{}: error: cannot write the outputs: {e}", project.out_dir.display());
        super::EXIT_USAGE_OR_IO
    })
}

/// The `--compare-algorithms` table; `*` marks the algorithm the build used.
fn comparison_table(project: &Project, build: &Build) -> String {
    let mut text = String::from(
        "model            algorithm  strips A/B  coverage  unconnected  chains  longest A/B\n",
    );
    for comparison in pipeline::compare_algorithms(project, &build.models) {
        for (algorithm, figures) in &comparison.figures {
            let used = if *algorithm == comparison.used { "*" } else { " " };
            let name = format!("{}{used}", algorithm.name());
            let row = match figures {
                Some(f) => format!(
                    "{:>5} / {:<4} {:>7.1} % {:>12} {:>5.0} % {:>6} / {}",
                    f.strips[0],
                    f.strips[1],
                    f.coverage * 100.0,
                    f.unconnected,
                    f.chains * 100.0,
                    f.longest[0],
                    f.longest[1]
                ),
                None => "    -   (not a grid)".to_string(),
            };
            text.push_str(&format!("{:<16} {:<10} {row}\n", comparison.model, name));
        }
    }
    text
}

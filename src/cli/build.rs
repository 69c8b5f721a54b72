//! `twofold build`: reads the manifest, runs the pipeline with a progress indicator, writes
//! the outputs (only when everything succeeded) and prints a summary.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cache::Cache;
use crate::manifest::{self, Project};
use crate::pipeline::{self, Build, BuildError, Files};

/// The result of running the pipeline from a manifest path.
pub(super) enum BuildOutcome {
    /// Built in memory.
    Built { project: Box<Project>, build: Box<Build> },
    /// Nothing changed since the last build into the same output directory: its outputs stand.
    /// `report.json` is written again with every stage cached (`report`).
    UpToDate {
        project: Box<Project>,
        last: Box<pipeline::fresh::Remembered>,
        report: Box<crate::output::Report>,
    },
    /// Failed; the problem was printed.
    Failed(Failure),
}

/// A failed build: its exit code and what was printed, without colours.
#[derive(Clone, Debug)]
pub(super) struct Failure {
    /// The exit code.
    pub code: u8,
    /// The problems as printed (for the live page).
    pub text: String,
}

impl Failure {
    /// Prints a one-line problem and keeps it.
    fn line(code: u8, text: String) -> Self {
        eprintln!("{text}");
        Failure { code, text }
    }

    /// Prints diagnostics and keeps their plain text.
    fn diagnostics(code: u8, problems: &[crate::diagnostic::Diagnostic]) -> Self {
        for p in problems {
            super::report::eprint(p);
        }
        let text =
            problems.iter().map(super::report::render_plain).collect::<Vec<_>>().join("\n\n");
        Failure { code, text }
    }
}

/// A pipeline run and every input file it read (the manifest, meshes, their resources), in
/// order and without duplicates: what `twofold watch` watches.
pub(super) struct PipelineRun {
    /// Built or failed.
    pub outcome: BuildOutcome,
    /// Paths read, whether or not the build succeeded.
    pub inputs: Vec<PathBuf>,
    /// The seam the run read through (what it read, and the hashes of what it read).
    pub files: Files,
    /// The stage cache it used.
    pub cache: Cache,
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

/// How a build runs, beside its manifest, outputs and cache.
#[derive(Clone, Copy, Debug)]
pub(super) struct PipelineOptions {
    /// Show the progress line (on a terminal, after a second).
    pub progress: bool,
    /// Write nothing when the outputs on disk are already those of these inputs.
    pub skip_if_fresh: bool,
    /// Also write `preview.glb`, whatever `[output] formats` says (the live page shows it).
    pub preview: bool,
}

/// Reads and resolves the manifest and runs the pipeline, printing problems as they come.
pub(super) fn run_pipeline(
    manifest_path: &Path,
    out: Option<&Path>,
    cache: CacheChoice<'_>,
    options: PipelineOptions,
) -> PipelineRun {
    let manifest_path = &manifest_file(manifest_path);
    let files = Files::new();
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
    let outcome = run_with(&files, &cache, manifest_path, out, options);
    PipelineRun { outcome, inputs: files.paths(), files, cache }
}

fn run_with(
    files: &Files,
    cache: &Cache,
    manifest_path: &Path,
    out: Option<&Path>,
    PipelineOptions { progress, skip_if_fresh, preview }: PipelineOptions,
) -> BuildOutcome {
    let text = match files.read(manifest_path) {
        Ok(bytes) => match String::from_utf8(bytes) {
            Ok(text) => text,
            Err(_) => {
                return BuildOutcome::Failed(Failure::line(
                    super::EXIT_INPUT,
                    format!("{}: error: the manifest is not UTF-8 text", manifest_path.display()),
                ));
            }
        },
        Err(e) => {
            return BuildOutcome::Failed(Failure::line(
                super::EXIT_USAGE_OR_IO,
                format!("{}: error: cannot read the manifest: {e}", manifest_path.display()),
            ));
        }
    };
    let read = |path: &Path| files.read(path);
    let mut project = match manifest::load_manifest_with(manifest_path, &text, &read) {
        Ok(project) => project,
        Err(problems) => {
            return BuildOutcome::Failed(Failure::diagnostics(super::EXIT_INPUT, &problems));
        }
    };
    if let Some(out) = out {
        project.out_dir = out.to_path_buf();
    }
    if preview {
        project.output.add(manifest::OutputFormat::Glb);
    }
    if skip_if_fresh && let Some(last) = pipeline::fresh::up_to_date(&project, files, cache) {
        match pipeline::fresh::confirm(&project, &last) {
            Ok(Some(report)) => {
                return BuildOutcome::UpToDate {
                    project: Box::new(project),
                    last: Box::new(last),
                    report: Box::new(report),
                };
            }
            // Another build wrote the outputs after they were looked at: build after all.
            Ok(None) => {}
            Err(e) => {
                return BuildOutcome::Failed(Failure::line(
                    super::EXIT_USAGE_OR_IO,
                    format!("{}: error: cannot write the outputs: {e}", project.out_dir.display()),
                ));
            }
        }
    }
    let line = super::progress::Line::start(progress);
    let result = pipeline::build(&project, files, cache, &line);
    line.finish();
    match result {
        Ok(build) => BuildOutcome::Built { project: Box::new(project), build: Box::new(build) },
        Err(BuildError::Input(problems)) => {
            BuildOutcome::Failed(Failure::diagnostics(super::EXIT_INPUT, &problems))
        }
        Err(BuildError::Internal(message)) => BuildOutcome::Failed(Failure::line(
            super::EXIT_INTERNAL,
            format!("internal error: {message}"),
        )),
    }
}

/// What `twofold build` prints besides the outputs.
#[derive(Clone, Copy, Debug)]
pub(super) struct RunOptions {
    /// Nothing but errors.
    pub quiet: bool,
    /// The `--compare-algorithms` table.
    pub compare: bool,
    /// Every stage and why it was built (`--explain`).
    pub explain: bool,
}

pub(super) fn run(
    manifest_path: &Path,
    out: Option<&Path>,
    cache: CacheChoice<'_>,
    RunOptions { quiet, compare, explain }: RunOptions,
) -> u8 {
    let started = Instant::now();
    // The comparison needs the models in memory, so it never stops at "up to date".
    let options = PipelineOptions { progress: !quiet, skip_if_fresh: !compare, preview: false };
    let run = run_pipeline(manifest_path, out, cache, options);
    let (project, build) = match run.outcome {
        BuildOutcome::Built { project, build } => (project, build),
        BuildOutcome::UpToDate { project, last, report } => {
            return up_to_date(&project, &last, &report, started, quiet, explain);
        }
        BuildOutcome::Failed(failure) => return failure.code,
    };
    if let Err(failure) = keep(&project, &run.files, &run.cache, &build) {
        return failure.code;
    }
    if !quiet {
        summary(&project, &build.warnings, &build.report, started);
    }
    if explain {
        print!("{}", explanation(&build.report.stages));
    }
    if compare {
        print!("{}", comparison_table(&project, &build));
    }
    super::EXIT_OK
}

/// A build whose outputs stand (`report.json` was written again with every stage cached).
fn up_to_date(
    project: &Project,
    last: &pipeline::fresh::Remembered,
    report: &crate::output::Report,
    started: Instant,
    quiet: bool,
    explain: bool,
) -> u8 {
    if !quiet {
        summary(project, &last.warnings, report, started);
    }
    if explain {
        println!("nothing changed since the last build: its outputs stand");
        print!("{}", explanation(&report.stages));
    }
    super::EXIT_OK
}

/// The warnings and the summary lines of a build.
fn summary(
    project: &Project,
    warnings: &[crate::diagnostic::Diagnostic],
    report: &crate::output::Report,
    started: Instant,
) {
    for w in warnings {
        super::report::eprint(w);
    }
    for m in &report.models {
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
    let b = &report.build;
    let m = &b.material_use;
    eprintln!(
        "sheets against the area bound (at 60 % density): A {} / {} ({}), B {} / {} ({}); \
         strip fill median {:.2}",
        m.a.sheets,
        m.a.area_bound,
        m.a.area_bound_60,
        m.b.sheets,
        m.b.area_bound,
        m.b.area_bound_60,
        m.total.fill_median.0
    );
    let stages = &report.stages;
    let cached = stages.iter().filter(|s| s.status == crate::output::StageStatus::Cached).count();
    let how = if cached == stages.len() && stages.iter().all(|s| s.ms.0 == 0.0) {
        "up to date, nothing built".to_owned()
    } else {
        format!("{cached} of {} stages from the cache", stages.len())
    };
    eprintln!(
        "{} sheet(s) (A {}, B {}) in {} ms, {how} → {}",
        b.sheets,
        b.sheets_per_layer.a,
        b.sheets_per_layer.b,
        started.elapsed().as_millis(),
        project.out_dir.display()
    );
}

/// Writes a finished build's outputs and remembers what it read, so that the next run with
/// nothing changed can stop at "up to date"; says why it could not write.
pub(super) fn keep(
    project: &Project,
    files: &Files,
    cache: &Cache,
    build: &Build,
) -> Result<(), Failure> {
    pipeline::write::write_outputs(&project.out_dir, &build.outputs).map_err(|e| {
        Failure::line(
            super::EXIT_USAGE_OR_IO,
            format!("{}: error: cannot write the outputs: {e}", project.out_dir.display()),
        )
    })?;
    pipeline::fresh::remember(project, files, cache, build);
    Ok(())
}

/// `--explain`: one line per stage run, and for a built one what changed since it last ran.
pub(super) fn explanation(stages: &[crate::output::StageRun]) -> String {
    let mut text = String::new();
    for run in stages {
        let name = match &run.model {
            Some(model) => format!("{} of {model}", run.stage),
            None => run.stage.to_owned(),
        };
        let status = match run.status {
            crate::output::StageStatus::Built => "built ",
            crate::output::StageStatus::Cached => "cached",
        };
        let why = match (run.status, run.because.as_slice()) {
            (crate::output::StageStatus::Cached, _) => String::new(),
            (_, []) => "  (no stage cache)".to_owned(),
            (_, reasons) => format!("  because {}", reasons.join(", ")),
        };
        text.push_str(&format!("{status} {name:<28} {:>9.1} ms{why}\n", run.ms.0));
    }
    text
}

/// The `--compare-algorithms` tables; `*` marks the algorithm the build used. The first gives
/// each algorithm's strips, the second the sheets they take, each model nested alone.
fn comparison_table(project: &Project, build: &Build) -> String {
    let comparisons = pipeline::compare_algorithms(project, &build.models);
    let name = |comparison: &pipeline::Comparison, algorithm: crate::manifest::StripAlgorithm| {
        let used = if algorithm == comparison.used { "*" } else { " " };
        format!("{}{used}", algorithm.name())
    };
    let mut text = String::from(
        "model            algorithm  strips A/B  coverage  unconnected  chains  longest A/B\n",
    );
    for comparison in &comparisons {
        for (algorithm, compared) in &comparison.figures {
            let row = match compared {
                Some(c) => {
                    let f = &c.strips;
                    format!(
                        "{:>5} / {:<4} {:>7.1} % {:>12} {:>5.0} % {:>6} / {}",
                        f.strips[0],
                        f.strips[1],
                        f.coverage * 100.0,
                        f.unconnected,
                        f.chains * 100.0,
                        f.longest[0],
                        f.longest[1]
                    )
                }
                None => "    -   (not a grid)".to_string(),
            };
            let name = name(comparison, *algorithm);
            text.push_str(&format!("{:<16} {name:<10} {row}\n", comparison.model));
        }
    }
    let alone = if comparisons.len() > 1 { ", each model nested alone" } else { "" };
    text.push_str(&format!(
        "\nsheets per layer: used (area bound, at 60 % density); density: face area over the \
         sheets' printable area{alone}\n\
         model            algorithm  sheets A    sheets B    density A/B  fill median\n"
    ));
    for comparison in &comparisons {
        for (algorithm, compared) in &comparison.figures {
            let row = match compared.as_ref().map(|c| c.material.as_ref()) {
                Some(Some(m)) => {
                    let layer = |l: &crate::stage::material::LayerUse| {
                        format!("{} ({}, {})", l.sheets, l.area_bound, l.area_bound_60)
                    };
                    let [a, b] = &m.layers;
                    let density = format!(
                        "{:.0} / {:.0} %",
                        a.printable_density() * 100.0,
                        b.printable_density() * 100.0
                    );
                    format!(
                        "{:<11} {:<11} {density:<12} {:>11.2}",
                        layer(a),
                        layer(b),
                        m.fill_median
                    )
                }
                Some(None) => "-   (a strip fits no sheet)".to_string(),
                None => "-   (not a grid)".to_string(),
            };
            let name = name(comparison, *algorithm);
            text.push_str(&format!("{:<16} {name:<10} {row}\n", comparison.model));
        }
    }
    text
}

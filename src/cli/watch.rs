//! `twofold watch`: builds once, then rebuilds (with the same stage cache as `build`) whenever
//! the manifest or a file the last build read changes, printing one summary line per rebuild.
//!
//! The watcher watches the *folders* of those files, not the files: editors save by writing a
//! temporary file and renaming it over the old one, which a watch on the old file would lose.
//! Events are then kept only when they name a file of interest; the output and cache folders
//! are never of interest, so the build's own writes trigger nothing. A failed build writes
//! nothing (the last good outputs stay) and keeps watching what it and the builds before it
//! read, so a manifest broken mid-edit that names no mesh still rebuilds when a mesh changes.
//! The manifest's folder is watched from the start, any other folder from the end of the first
//! build that read from it: a file there changed while that very build ran is seen at its next
//! save. Ctrl-C is a message on the same channel as the events, read only between builds, so a
//! build's writes always finish before the process exits.

use std::collections::BTreeSet;
use std::net::SocketAddr;
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, Sender};
use std::time::{Duration, Instant};

use notify::{EventKind, EventKindMask, PollWatcher, RecommendedWatcher, RecursiveMode, Watcher};
use notify_debouncer_full::{
    Config, DebounceEventResult, Debouncer, RecommendedCache, new_debouncer_opt,
};

use super::build::{self, BuildOutcome, CacheChoice};
use super::serve::LivePage;
use crate::cache;
use crate::manifest::resolve::DEFAULT_OUT;
use crate::output::StageStatus;

/// How long the files must be quiet before a rebuild: an editor's save is several events
/// (write, flush, rename) within a few milliseconds; a person's next save is seconds away.
const DEBOUNCE: Duration = Duration::from_millis(150);

/// How often `--poll` looks at the files: network drives send no change events.
const POLL_INTERVAL: Duration = Duration::from_millis(500);

/// What `twofold watch` was asked to do.
pub(super) struct Settings<'a> {
    /// The manifest, or its folder, as named on the command line.
    pub manifest: &'a Path,
    /// `--out`.
    pub out: Option<&'a Path>,
    /// The stage cache.
    pub cache: CacheChoice<'a>,
    /// `--poll`: look at the files every [`POLL_INTERVAL`] instead of asking the system.
    pub poll: bool,
    /// `--quiet`: only the summaries and errors.
    pub quiet: bool,
    /// `--serve`: the live page's address.
    pub serve: Option<SocketAddr>,
}

/// What reaches the watch loop, from the watcher's thread or the Ctrl-C handler.
enum Message {
    /// Paths that were created, changed, renamed or removed (debounced).
    Changed(Vec<PathBuf>),
    /// The watcher reported problems.
    Trouble(Vec<notify::Error>),
    /// Ctrl-C.
    Interrupted,
}

/// Runs `twofold watch` until Ctrl-C; returns the exit code.
pub(super) fn run(settings: &Settings<'_>) -> u8 {
    let page = match settings.serve.map(LivePage::start).transpose() {
        Ok(page) => page,
        Err(e) => {
            eprintln!("error: {e}");
            return super::EXIT_USAGE_OR_IO;
        }
    };
    if let Some(page) = &page {
        // First, so that a browser can be opened while the first build runs.
        eprintln!("live page at {}", page.url());
    }
    let (sender, receiver) = mpsc::channel();
    let interrupt = sender.clone();
    if let Err(e) = ctrlc::set_handler(move || {
        let _ = interrupt.send(Message::Interrupted);
    }) {
        eprintln!("error: cannot catch Ctrl-C: {e}");
        return super::EXIT_USAGE_OR_IO;
    }
    let events = Config::default().with_timeout(DEBOUNCE);
    if settings.poll {
        let config = events.with_notify_config(
            notify::Config::default()
                .with_event_kinds(EventKindMask::CORE)
                .with_poll_interval(POLL_INTERVAL),
        );
        match new_debouncer_opt::<_, PollWatcher, _>(
            config,
            handler(sender),
            RecommendedCache::new(),
        ) {
            Ok(debouncer) => watch(debouncer, &receiver, settings, page.as_ref()),
            Err(e) => cannot_watch(&e),
        }
    } else {
        match new_debouncer_opt::<_, RecommendedWatcher, _>(
            events,
            handler(sender),
            RecommendedCache::new(),
        ) {
            Ok(debouncer) => watch(debouncer, &receiver, settings, page.as_ref()),
            Err(e) => cannot_watch(&e),
        }
    }
}

fn cannot_watch(e: &notify::Error) -> u8 {
    eprintln!("error: cannot watch files: {e}");
    super::EXIT_USAGE_OR_IO
}

/// Turns the debouncer's batches into messages; access events (a build reading its inputs)
/// are not changes.
fn handler(sender: Sender<Message>) -> impl FnMut(DebounceEventResult) + Send + 'static {
    move |result| {
        let message = match result {
            Ok(events) => Message::Changed(
                events
                    .into_iter()
                    .filter(|e| !matches!(e.event.kind, EventKind::Access(_)))
                    .flat_map(|e| e.event.paths)
                    .collect(),
            ),
            Err(errors) => Message::Trouble(errors),
        };
        let _ = sender.send(message);
    }
}

/// The loop: first build, then one rebuild per batch of relevant changes, until Ctrl-C; each
/// shown on the live page when there is one.
fn watch<T: Watcher>(
    debouncer: Debouncer<T, RecommendedCache>,
    receiver: &Receiver<Message>,
    settings: &Settings<'_>,
    page: Option<&LivePage>,
) -> u8 {
    let manifest = build::manifest_file(settings.manifest);
    let mut interest = Interest::new(&manifest, settings);
    let mut folders = Folders { debouncer, watched: BTreeSet::new() };

    // The manifest's folder is watched before the first build reads it, so a save during that
    // build is not lost; the folders that build finds are watched after it.
    folders.update(interest.folders());
    let (attempt, elapsed) = try_build(settings, page);
    let line = summary_line(&attempt, elapsed, None);
    show(page, &attempt, &line);
    interest.learn(attempt);
    folders.update(interest.folders());
    if folders.watched.is_empty() {
        eprintln!("{}: error: cannot watch the manifest's folder", manifest.display());
        return super::EXIT_USAGE_OR_IO;
    }
    // Printed once the watches are in place: a save after the line is always seen.
    eprintln!("{line}");
    let mut announced = interest.inputs.clone();
    if !settings.quiet {
        eprintln!("{}", interest.watching_line(folders.watched.len()));
    }

    // The channel never closes: the Ctrl-C handler keeps a sender for the life of the process.
    while let Ok(first) = receiver.recv() {
        // Everything that queued up during the last build makes one rebuild.
        let mut changed = BTreeSet::new();
        for message in std::iter::once(first).chain(receiver.try_iter()) {
            match message {
                Message::Interrupted => {
                    if !settings.quiet {
                        eprintln!("stopped watching");
                    }
                    return super::EXIT_OK;
                }
                Message::Changed(paths) => {
                    changed.extend(paths.iter().filter_map(|p| interest.relevant(p)));
                }
                Message::Trouble(errors) => {
                    for e in errors {
                        eprintln!("warning: watching files: {e}");
                    }
                }
            }
        }
        if changed.is_empty() {
            continue;
        }
        let names: Vec<String> = changed.iter().map(|p| interest.name(p)).collect();
        let (attempt, elapsed) = try_build(settings, page);
        let line = summary_line(&attempt, elapsed, Some(&names));
        show(page, &attempt, &line);
        interest.learn(attempt);
        folders.update(interest.folders());
        eprintln!("{line}");
        if interest.inputs != announced {
            announced = interest.inputs.clone();
            if !settings.quiet {
                eprintln!("{}", interest.watching_line(folders.watched.len()));
            }
        }
    }
    super::EXIT_OK
}

/// One build: run, then write only on success.
enum Attempt {
    /// Built and written.
    Built {
        /// For the summary line.
        figures: Figures,
        /// Where the outputs went.
        out_dir: PathBuf,
        /// Every file it read.
        inputs: Vec<PathBuf>,
        /// Every file it wrote (or found written), relative to `out_dir`.
        outputs: Vec<PathBuf>,
    },
    /// Failed (the problem was printed); nothing was written.
    Failed {
        /// Every file it read before it failed; none when it panicked.
        inputs: Vec<PathBuf>,
        /// The problem, as printed but without colours.
        error: String,
    },
}

/// Shows a finished build on the live page.
fn show(page: Option<&LivePage>, attempt: &Attempt, line: &str) {
    match (page, attempt) {
        (Some(page), Attempt::Built { out_dir, outputs, .. }) => page.built(out_dir, outputs, line),
        (Some(page), Attempt::Failed { error, .. }) => page.failed(error, line),
        (None, _) => {}
    }
}

/// A successful build as its summary line tells it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Figures {
    /// Stages run (not from the cache).
    built: usize,
    /// Stages in all.
    stages: usize,
    /// Sheets written.
    sheets: usize,
}

impl Figures {
    /// `3 of 14 stages built, 41 ms, 23 sheets`.
    fn line(self, elapsed: Duration) -> String {
        let Figures { built, stages, sheets } = self;
        let plural = if sheets == 1 { "" } else { "s" };
        format!(
            "{built} of {stages} stages built, {} ms, {sheets} sheet{plural}",
            elapsed.as_millis()
        )
    }
}

/// Builds and writes, printing problems as `build` does; a panic is reported, not fatal.
fn try_build(settings: &Settings<'_>, page: Option<&LivePage>) -> (Attempt, Duration) {
    let started = Instant::now();
    if let Some(page) = page {
        page.building();
    }
    let result = std::panic::catch_unwind(AssertUnwindSafe(|| {
        let options = build::PipelineOptions {
            progress: !settings.quiet,
            skip_if_fresh: true,
            preview: page.is_some(),
        };
        let run = build::run_pipeline(settings.manifest, settings.out, settings.cache, options);
        let (project, build) = match run.outcome {
            BuildOutcome::Built { project, build } => (project, build),
            BuildOutcome::UpToDate { project, report, last } => {
                // Nothing changed (a save that put back what was built last): the outputs stand.
                let figures =
                    Figures { built: 0, stages: report.stages.len(), sheets: report.build.sheets };
                return Attempt::Built {
                    figures,
                    out_dir: project.out_dir.clone(),
                    inputs: run.inputs,
                    outputs: last.outputs(),
                };
            }
            BuildOutcome::Failed(failure) => {
                return Attempt::Failed { inputs: run.inputs, error: failure.text };
            }
        };
        if let Err(failure) = build::keep(&project, &run.files, &run.cache, &build) {
            return Attempt::Failed { inputs: run.inputs, error: failure.text };
        }
        if !settings.quiet {
            for w in &build.warnings {
                super::report::eprint(w);
            }
        }
        let stages = &build.report.stages;
        let figures = Figures {
            built: stages.iter().filter(|s| s.status == StageStatus::Built).count(),
            stages: stages.len(),
            sheets: build.report.build.sheets,
        };
        Attempt::Built {
            figures,
            out_dir: project.out_dir.clone(),
            inputs: run.inputs,
            outputs: build.outputs.iter().map(|o| o.path.clone()).collect(),
        }
    }));
    let attempt = result.unwrap_or_else(|_| {
        let error = "internal error: the build panicked (a bug); still watching";
        eprintln!("{error}");
        Attempt::Failed { inputs: Vec::new(), error: error.into() }
    });
    (attempt, started.elapsed())
}

/// The files whose changes rebuild, as the watcher names them (see [`resolved`]).
#[derive(Debug)]
struct Interest {
    /// The manifest: always of interest, even before it exists or parses.
    manifest: PathBuf,
    /// The manifest's folder: names in messages are relative to it.
    base: PathBuf,
    /// What the builds read: the last good one's, and any failed one's since.
    inputs: BTreeSet<PathBuf>,
    /// The output folder: `--out`, or the last good build's.
    outputs: PathBuf,
    /// The cache folders (`.twofold/` beside the manifest, and `--cache`).
    caches: Vec<PathBuf>,
}

impl Interest {
    fn new(manifest: &Path, settings: &Settings<'_>) -> Self {
        let manifest = resolved(manifest);
        let base = manifest.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        // Until a build says where its outputs go: `--out`, or the default beside the manifest.
        let outputs = settings.out.map_or_else(|| base.join(DEFAULT_OUT), resolved);
        // The cache's folder (`.twofold/`), not only the cache itself: the write journal and
        // locks live beside it.
        let state = Path::new(cache::DEFAULT_DIR).parent().unwrap_or(Path::new(""));
        let mut caches = vec![base.join(state)];
        caches.extend(build::cache_dir(&manifest, settings.cache).map(|d| resolved(&d)));
        Interest { inputs: BTreeSet::from([manifest.clone()]), manifest, base, outputs, caches }
    }

    /// Takes in what a build read: a good build's inputs replace the set (a model removed is
    /// no longer watched), a failed one's are added to it.
    fn learn(&mut self, attempt: Attempt) {
        let inputs = match attempt {
            Attempt::Built { out_dir, inputs, .. } => {
                self.outputs = resolved(&out_dir);
                self.inputs.clear();
                inputs
            }
            Attempt::Failed { inputs, .. } => inputs,
        };
        self.inputs.insert(self.manifest.clone());
        self.inputs.extend(inputs.iter().map(|p| resolved(p)));
    }

    /// Whether `path` is in the output folder or a cache, where only the build writes. An
    /// output folder that holds the manifest (`out = "."`) cannot be ignored.
    fn ignored(&self, path: &Path) -> bool {
        *path != self.manifest
            && std::iter::once(&self.outputs)
                .chain(&self.caches)
                .any(|d| path.starts_with(d) && !self.base.starts_with(d))
    }

    /// The path as the interest set knows it, when a change to it should rebuild.
    fn relevant(&self, path: &Path) -> Option<PathBuf> {
        let path = resolved(path);
        (self.inputs.contains(&path) && !self.ignored(&path)).then_some(path)
    }

    /// The folders to watch (non-recursively).
    fn folders(&self) -> BTreeSet<PathBuf> {
        self.inputs
            .iter()
            .filter(|p| !self.ignored(p))
            .filter_map(|p| p.parent().map(Path::to_path_buf))
            .collect()
    }

    /// A path as messages show it: relative to the manifest's folder when inside it.
    fn name(&self, path: &Path) -> String {
        path.strip_prefix(&self.base).unwrap_or(path).display().to_string()
    }

    /// `watching 2 files in 1 folder (Ctrl-C to stop)`.
    fn watching_line(&self, folders: usize) -> String {
        let files = self.inputs.len();
        format!(
            "watching {files} file{} in {folders} folder{} (Ctrl-C to stop)",
            if files == 1 { "" } else { "s" },
            if folders == 1 { "" } else { "s" }
        )
    }
}

/// The watcher and the folders it watches.
struct Folders<T: Watcher> {
    debouncer: Debouncer<T, RecommendedCache>,
    watched: BTreeSet<PathBuf>,
}

impl<T: Watcher> Folders<T> {
    /// Watches exactly `wanted`. A folder that does not exist (a mesh path with a typo) is
    /// skipped silently, as the build has said what is missing; it is tried again after the
    /// next build.
    fn update(&mut self, wanted: BTreeSet<PathBuf>) {
        for gone in self.watched.difference(&wanted) {
            let _ = self.debouncer.unwatch(gone);
        }
        self.watched.retain(|d| wanted.contains(d));
        for folder in wanted {
            if self.watched.contains(&folder) || !folder.is_dir() {
                continue;
            }
            match self.debouncer.watch(&folder, RecursiveMode::NonRecursive) {
                Ok(()) => {
                    self.watched.insert(folder);
                }
                Err(e) => eprintln!("warning: cannot watch {}: {e}", folder.display()),
            }
        }
    }
}

/// A path as the watcher names it in events: its folder made absolute with links resolved
/// (the watcher reports paths below the folder it was given), the file name kept (the file
/// itself may be missing, or be replaced by a rename).
fn resolved(path: &Path) -> PathBuf {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match (std::fs::canonicalize(folder), path.file_name()) {
        (Ok(folder), Some(name)) => folder.join(name),
        _ => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
    }
}

/// The one line a build prints: `first build: …` or `rebuilt after mesh.obj changed: …`, or
/// that it failed.
fn summary_line(attempt: &Attempt, elapsed: Duration, changed: Option<&[String]>) -> String {
    match (attempt, changed) {
        (Attempt::Built { figures, .. }, None) => format!("first build: {}", figures.line(elapsed)),
        (Attempt::Built { figures, .. }, Some(names)) => {
            format!("rebuilt after {}: {}", changed_list(names), figures.line(elapsed))
        }
        (Attempt::Failed { .. }, None) => "first build failed; watching for the next save".into(),
        (Attempt::Failed { .. }, Some(names)) => {
            format!("build failed after {}; the last good outputs are kept", changed_list(names))
        }
    }
}

/// `mesh.obj changed`, `a.obj, b.obj changed`, `a.obj, b.obj, c.obj and 2 more changed`.
fn changed_list(names: &[String]) -> String {
    const SHOWN: usize = 3;
    let mut text = names.iter().take(SHOWN).cloned().collect::<Vec<_>>().join(", ");
    if names.len() > SHOWN {
        text.push_str(&format!(" and {} more", names.len() - SHOWN));
    }
    text.push_str(" changed");
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(manifest: &Path) -> Settings<'_> {
        Settings {
            manifest,
            out: None,
            cache: CacheChoice::Default,
            poll: false,
            quiet: true,
            serve: None,
        }
    }

    #[test]
    fn the_summary_line_says_what_changed_what_was_built_and_the_sheets() {
        let figures = Figures { built: 3, stages: 14, sheets: 23 };
        let built = Attempt::Built {
            figures,
            out_dir: PathBuf::new(),
            inputs: Vec::new(),
            outputs: Vec::new(),
        };
        let line = summary_line(&built, Duration::from_millis(41), Some(&["mesh.obj".into()]));
        assert_eq!(line, "rebuilt after mesh.obj changed: 3 of 14 stages built, 41 ms, 23 sheets");
        let failed = Attempt::Failed { inputs: Vec::new(), error: String::new() };
        let line = summary_line(&failed, Duration::ZERO, Some(&["twofold.toml".into()]));
        assert_eq!(line, "build failed after twofold.toml changed; the last good outputs are kept");
        let one = Figures { built: 0, stages: 8, sheets: 1 };
        assert_eq!(one.line(Duration::from_millis(5)), "0 of 8 stages built, 5 ms, 1 sheet");
        let names: Vec<String> = ["a", "b", "c", "d", "e"].iter().map(|s| s.to_string()).collect();
        assert_eq!(changed_list(&names), "a, b, c and 2 more changed");
    }

    #[test]
    fn only_the_inputs_are_of_interest_and_never_the_outputs_or_the_cache() {
        let dir = tempfile::tempdir().unwrap();
        let manifest = dir.path().join("twofold.toml");
        let mut interest = Interest::new(&manifest, &settings(&manifest));
        let base = interest.base.clone();
        assert!(interest.relevant(&manifest).is_some(), "the manifest, before any build");
        interest.learn(Attempt::Built {
            figures: Figures { built: 1, stages: 1, sheets: 1 },
            out_dir: dir.path().join("out"),
            outputs: Vec::new(),
            inputs: vec![manifest.clone(), dir.path().join("mesh.obj")],
        });
        assert_eq!(interest.relevant(&base.join("mesh.obj")), Some(base.join("mesh.obj")));
        assert_eq!(interest.name(&base.join("mesh.obj")), "mesh.obj");
        // An editor's temporary file, the outputs and the cache are no change.
        for other in ["mesh.obj.tmp", "out/report.json", ".twofold/cache/x", "out"] {
            assert_eq!(interest.relevant(&base.join(other)), None, "{other}");
        }
        assert_eq!(interest.folders(), BTreeSet::from([base.clone()]));
    }

    #[test]
    fn a_failed_build_adds_to_what_is_watched_and_a_good_one_replaces_it() {
        let dir = tempfile::tempdir().unwrap();
        let manifest = dir.path().join("twofold.toml");
        let mut interest = Interest::new(&manifest, &settings(&manifest));
        let base = interest.base.clone();
        let built = |inputs: Vec<PathBuf>| Attempt::Built {
            figures: Figures { built: 1, stages: 1, sheets: 1 },
            out_dir: dir.path().join("out"),
            outputs: Vec::new(),
            inputs,
        };
        interest.learn(built(vec![manifest.clone(), dir.path().join("a.obj")]));
        // A broken manifest reads nothing else: a.obj stays watched.
        interest.learn(Attempt::Failed { inputs: vec![manifest.clone()], error: String::new() });
        assert!(interest.relevant(&base.join("a.obj")).is_some());
        // A panicked build reads nothing: the manifest stays watched.
        interest.learn(Attempt::Failed { inputs: Vec::new(), error: String::new() });
        assert!(interest.relevant(&manifest).is_some());
        // The model now names b.obj: a.obj is no longer of interest.
        interest.learn(built(vec![manifest.clone(), dir.path().join("b.obj")]));
        assert!(interest.relevant(&base.join("a.obj")).is_none());
        assert!(interest.relevant(&base.join("b.obj")).is_some());
    }

    #[test]
    fn the_output_folder_the_build_names_is_ignored() {
        let dir = tempfile::tempdir().unwrap();
        let manifest = dir.path().join("twofold.toml");
        let mut interest = Interest::new(&manifest, &settings(&manifest));
        let base = interest.base.clone();
        // `[project] out = "cuts"`, and a file read from there (a mesh exported into it).
        interest.learn(Attempt::Built {
            figures: Figures { built: 1, stages: 1, sheets: 1 },
            out_dir: dir.path().join("cuts"),
            outputs: Vec::new(),
            inputs: vec![manifest.clone(), dir.path().join("cuts/mesh.obj")],
        });
        assert_eq!(interest.relevant(&base.join("cuts/mesh.obj")), None);
        assert_eq!(interest.folders(), BTreeSet::from([base.clone()]));
    }
}

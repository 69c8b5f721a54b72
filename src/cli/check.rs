//! `twofold check`: validates the manifest and runs the build in memory, writing nothing.

use std::path::Path;

use super::build::{BuildOutcome, CacheChoice, PipelineOptions, run_pipeline};

pub(super) fn run(manifest: &Path) -> u8 {
    // No progress line, and a full build even when the outputs on disk are current.
    let options = PipelineOptions { progress: false, skip_if_fresh: false, preview: false };
    match run_pipeline(manifest, None, CacheChoice::Off, options).outcome {
        BuildOutcome::Built { build, .. } => {
            for w in &build.warnings {
                super::report::eprint(w);
            }
            let sheets = build.nesting.sheets.len();
            eprintln!("ok: {} model(s), {sheets} sheet(s) would be written", build.models.len());
            super::EXIT_OK
        }
        // Asked never to stop at "up to date": it builds in memory, without a cache.
        BuildOutcome::UpToDate { .. } => super::EXIT_OK,
        BuildOutcome::Failed(failure) => failure.code,
    }
}

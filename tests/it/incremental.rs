//! The stage cache as a user meets it: unchanged stages come from the cache, edits rebuild
//! what they concern, damaged entries rebuild, and the outputs never depend on the cache, the
//! output directory or the number of threads.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::common::{copy_example, snapshot, twofold, twofold_with_env};

/// Builds `dir/twofold.toml`; returns `report.json`.
fn build(dir: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["build", "twofold.toml", "--quiet"];
    args.extend_from_slice(extra);
    let run = twofold(dir, &args);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    serde_json::from_slice(&std::fs::read(dir.join("out/report.json")).unwrap()).unwrap()
}

/// The statuses of one stage's runs (per model for per-model stages).
fn status_of(report: &serde_json::Value, stage: &str) -> Vec<String> {
    report["stages"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["stage"] == stage)
        .map(|s| s["status"].as_str().unwrap().to_owned())
        .collect()
}

/// Per model, the status of its strip selection.
fn strips_status(report: &serde_json::Value) -> Vec<String> {
    status_of(report, "strips")
}

fn edit(dir: &Path, from: &str, to: &str) {
    let path = dir.join("twofold.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "the manifest contains {from:?}");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn strip_selection_comes_from_the_cache_until_what_it_reads_changes() {
    let project = copy_example("two-models");
    let dir = project.path();
    let report = build(dir, &[]);
    assert_eq!(strips_status(&report), ["built", "built"]);
    assert!(dir.join(".twofold/cache/CACHEDIR.TAG").is_file());
    // Every stage of every model is reported.
    let stages: Vec<&str> =
        report["stages"].as_array().unwrap().iter().map(|s| s["stage"].as_str().unwrap()).collect();
    assert_eq!(
        stages,
        [
            "load", "dual", "strips", "offset", "unfold", "load", "dual", "strips", "offset",
            "unfold"
        ]
        .iter()
        .chain(&["nest", "sheets", "assembly"])
        .copied()
        .collect::<Vec<_>>()
    );

    let unchanged = build(dir, &[]);
    assert_eq!(strips_status(&unchanged), ["cached", "cached"], "unchanged");
    assert_eq!(status_of(&unchanged, "sheets"), ["cached"], "the same sheets are not drawn again");
    assert_eq!(status_of(&unchanged, "assembly"), ["cached"]);
    // Spacing and thickness are not read by strip selection; spacing moves the pieces.
    edit(dir, "spacing = 2.0", "spacing = 3.0");
    let spaced = build(dir, &[]);
    assert_eq!(strips_status(&spaced), ["cached", "cached"], "spacing");
    assert_eq!(status_of(&spaced, "sheets"), ["built"], "spacing");
    edit(dir, "thickness = 0.38", "thickness = 0.3");
    assert_eq!(strips_status(&build(dir, &[])), ["cached", "cached"], "thickness");
    // A mesh file saved again with the same geometry.
    let mesh = dir.join("hypar.obj");
    let text = std::fs::read_to_string(&mesh).unwrap();
    std::fs::write(&mesh, format!("# saved again\n{text}")).unwrap();
    assert_eq!(strips_status(&build(dir, &[])), ["cached", "cached"], "same geometry");
    // The sheet size is: both models select again.
    edit(dir, "sheet = \"A4\"", "sheet = \"A3\"");
    assert_eq!(strips_status(&build(dir, &[])), ["built", "built"], "sheet size");
    // One model's mesh (a corner moved by a millimetre): only that model.
    assert!(text.contains("\nv -100 -100 40\n"));
    std::fs::write(&mesh, text.replacen("\nv -100 -100 40\n", "\nv -101 -100 40\n", 1)).unwrap();
    assert_eq!(strips_status(&build(dir, &[])), ["built", "cached"], "one mesh changed");

    // `--no-cache` builds everything; `twofold clean` removes the cache.
    assert_eq!(strips_status(&build(dir, &["--no-cache"])), ["built", "built"]);
    let run = twofold(dir, &["clean"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(!dir.join(".twofold/cache").exists());
    assert_eq!(strips_status(&build(dir, &[])), ["built", "built"], "after clean");
}

#[test]
fn damaged_cache_entries_are_rebuilt_to_the_same_outputs() {
    let project = copy_example("hypar-110");
    let dir = project.path();
    build(dir, &[]);
    let first = outputs(&dir.join("out"));
    let cache = dir.join(".twofold/cache");
    let entries: Vec<PathBuf> = std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_some_and(|n| n != "CACHEDIR.TAG"))
        .collect();
    assert!(!entries.is_empty());
    for (k, entry) in entries.iter().enumerate() {
        let bytes = std::fs::read(entry).unwrap();
        // Truncated, or garbage of the same length.
        let damaged =
            if k % 2 == 0 { bytes[..bytes.len() / 2].to_vec() } else { vec![7; bytes.len()] };
        std::fs::write(entry, damaged).unwrap();
    }
    let report = build(dir, &[]);
    assert_eq!(strips_status(&report), ["built"]);
    assert_eq!(outputs(&dir.join("out")), first);
    assert_eq!(strips_status(&build(dir, &[])), ["cached"], "rewritten whole");
}

/// Every output file's bytes, `report.json` without its `stages` section (timings and cache
/// states, the one part allowed to differ).
fn outputs(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = snapshot(dir);
    let report = files.get_mut(Path::new("report.json")).unwrap();
    let mut value: serde_json::Value = serde_json::from_slice(report).unwrap();
    value.as_object_mut().unwrap().remove("stages");
    *report = serde_json::to_vec(&value).unwrap();
    files
}

#[test]
fn outputs_do_not_depend_on_cache_output_directory_or_threads() {
    let project = copy_example("two-models");
    let dir = project.path();
    let runs = [("out-a", "cache-a", "1"), ("out-b", "cache-b", "2"), ("out-b", "cache-a", "4")];
    let mut seen = Vec::new();
    for (out, cache, threads) in runs {
        let run = twofold_with_env(
            dir,
            &["build", "twofold.toml", "--quiet", "--out", out, "--cache", cache],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        seen.push(outputs(&dir.join(out)));
    }
    assert!(seen[0].len() > 4);
    assert!(seen.iter().all(|s| *s == seen[0]), "the same bytes from every build");
}

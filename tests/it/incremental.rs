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

/// The stages a build ran rather than read from the cache, as `model/stage` or `stage`.
fn built(report: &serde_json::Value) -> Vec<String> {
    report["stages"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["status"] == "built")
        .map(|s| match s["model"].as_str() {
            Some(model) => format!("{model}/{}", s["stage"].as_str().unwrap()),
            None => s["stage"].as_str().unwrap().to_owned(),
        })
        .collect()
}

fn edit(dir: &Path, from: &str, to: &str) {
    let path = dir.join("twofold.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "the manifest contains {from:?}");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
}

/// Every per-model stage of these models, in order.
fn model_stages(models: &[&str]) -> Vec<String> {
    let stages = ["load", "dual", "strips", "offset", "unfold"];
    models.iter().flat_map(|m| stages.iter().map(move |s| format!("{m}/{s}"))).collect()
}

#[test]
fn each_edit_rebuilds_only_the_stages_that_read_what_it_changed() {
    let project = copy_example("two-models");
    let dir = project.path();
    let report = build(dir, &[]);
    assert!(dir.join(".twofold/cache/CACHEDIR.TAG").is_file());
    // A first build builds every stage of every model, then the shared ones.
    let mut everything = model_stages(&["hypar", "sphere"]);
    everything.extend(["nest", "layout", "sheets", "assembly", "assembly sheet"].map(String::from));
    assert_eq!(built(&report), everything);
    assert!(report["stages"].as_array().unwrap().iter().all(|s| s["ms"].as_f64().unwrap() >= 0.0));

    assert_eq!(built(&build(dir, &[])), Vec::<String>::new(), "unchanged: every stage cached");

    // Spacing is read by strip selection (its estimate of the sheets) and by nesting: the
    // strips are selected again, to the same strips here, so the unfolding stays; the sheets it
    // moves are drawn again, and the assembly sheet, which shows their cutting estimates (sums
    // of lengths, changed in the last bits).
    edit(dir, "spacing = 2.0", "spacing = 3.0");
    assert_eq!(
        built(&build(dir, &[])),
        ["hypar/strips", "sphere/strips", "nest", "layout", "sheets", "assembly sheet"],
        "spacing"
    );

    // Thickness is read by loading (a face must stay flat in both layers, issue 12) and by the
    // offsets; the meshes load the same, so the dual graph and the strips stay.
    edit(dir, "thickness = 0.38", "thickness = 0.3");
    assert_eq!(
        built(&build(dir, &[])),
        [
            "hypar/load",
            "hypar/offset",
            "hypar/unfold",
            "sphere/load",
            "sphere/offset",
            "sphere/unfold",
            "nest",
            "layout",
            "sheets",
            "assembly sheet"
        ],
        "thickness"
    );

    // The mesh file touched without a change: nothing past load, not even load.
    let mesh = dir.join("hypar.obj");
    let text = std::fs::read_to_string(&mesh).unwrap();
    std::fs::write(&mesh, &text).unwrap();
    assert_eq!(built(&build(dir, &[])), Vec::<String>::new(), "touched");
    // Saved again with other bytes but the same geometry: it loads again, and stops there.
    std::fs::write(&mesh, format!("# saved again\n{text}")).unwrap();
    assert_eq!(built(&build(dir, &[])), ["hypar/load"], "same geometry");

    // The sheet size is read by strip selection (what fits) and nesting, not by load or dual.
    edit(dir, "sheet = \"A4\"", "sheet = \"A3\"");
    let resized = built(&build(dir, &[]));
    for stage in ["hypar/load", "hypar/dual", "sphere/load", "sphere/dual", "hypar/offset"] {
        assert!(!resized.contains(&stage.to_owned()), "sheet size rebuilt {stage}: {resized:?}");
    }
    assert!(resized.contains(&"hypar/strips".to_owned()) && resized.contains(&"nest".to_owned()));

    // One model's mesh (a corner moved by a millimetre): that model's stages and the shared ones.
    assert!(text.contains("\nv -100 -100 40\n"));
    std::fs::write(&mesh, text.replacen("\nv -100 -100 40\n", "\nv -101 -100 40\n", 1)).unwrap();
    let mut expected = model_stages(&["hypar"]);
    expected.extend(["nest", "layout", "sheets", "assembly"].map(String::from));
    let one = built(&build(dir, &[]));
    assert_eq!(one[..expected.len() - 1], expected[..expected.len() - 1], "one mesh changed");
    assert!(one.contains(&"assembly".to_owned()), "{one:?}");
    assert!(one.iter().all(|s| !s.starts_with("sphere/")), "the other model stays: {one:?}");

    // `--no-cache` builds everything; `twofold clean` removes the cache.
    assert_eq!(strips_status(&build(dir, &["--no-cache"])), ["built", "built"]);
    let run = twofold(dir, &["clean"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(!dir.join(".twofold/cache").exists());
    assert_eq!(strips_status(&build(dir, &[])), ["built", "built"], "after clean");
}

#[test]
fn every_strips_option_is_part_of_the_strips_key() {
    // Each `[strips]` key picks other strips on this hypar; edited into the manifest of a
    // cached project, it must select them again, to what a build without the cache gives.
    let project = copy_example("hypar-342");
    let dir = project.path();
    build(dir, &[]);
    for (key, value) in [("economy", "\"sheets\""), ("algorithm", "\"paper\"")] {
        let path = dir.join("twofold.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let text = match text.find("[strips]\n") {
            Some(at) => format!("{}[strips]\n{key} = {value}\n{}", &text[..at], &text[at + 9..]),
            None => format!("{text}\n[strips]\n{key} = {value}\n"),
        };
        std::fs::write(&path, text).unwrap();
        let cached = build(dir, &[]);
        assert_eq!(strips_status(&cached), ["built"], "{key} changed");
        let run =
            twofold(dir, &["build", "twofold.toml", "--quiet", "--no-cache", "--out", "fresh"]);
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        let fresh: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("fresh/report.json")).unwrap()).unwrap();
        assert_eq!(cached["models"][0]["strips"], fresh["models"][0]["strips"], "{key}");
    }
}

#[test]
fn explain_says_which_input_changed() {
    let project = copy_example("hypar-110");
    let dir = project.path();
    build(dir, &[]);
    edit(dir, "thickness = 0.38", "thickness = 0.3");
    let run = twofold(dir, &["build", "twofold.toml", "--quiet", "--explain"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let line = |stage: &str| {
        run.stdout
            .lines()
            .find(|l| l.split_whitespace().nth(1) == Some(stage))
            .unwrap_or_else(|| panic!("no line for {stage} in\n{}", run.stdout))
            .to_owned()
    };
    assert!(line("offset").starts_with("built"), "{}", run.stdout);
    assert!(line("offset").contains("because [paper] thickness and compensate changed"));
    assert!(line("unfold").contains("because offsets changed"), "{}", run.stdout);
    assert!(line("strips").starts_with("cached"), "{}", run.stdout);
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/report.json")).unwrap()).unwrap();
    let offset = report["stages"].as_array().unwrap().iter().find(|s| s["stage"] == "offset");
    assert_eq!(offset.unwrap()["because"][0], "[paper] thickness and compensate changed");
}

#[test]
fn outputs_of_a_removed_model_are_cleaned_up() {
    let project = copy_example("two-models");
    let dir = project.path();
    build(dir, &[]);
    let before = snapshot(&dir.join("out"));
    let manifest = std::fs::read_to_string(dir.join("twofold.toml")).unwrap();
    let (kept, _) = manifest.split_once("[[model]]\nname = \"sphere\"").unwrap();
    std::fs::write(dir.join("twofold.toml"), kept).unwrap();
    let report = build(dir, &[]);
    let after = snapshot(&dir.join("out"));
    let sheets = report["build"]["sheets"].as_u64().unwrap() as usize;
    let sheet_files = after.keys().filter(|p| p.starts_with("sheets")).count();
    assert_eq!(sheet_files, 2 * sheets, "only this build's sheets: {:?}", after.keys());
    assert!(before.keys().filter(|p| p.starts_with("sheets")).count() > sheet_files);
    let layout = String::from_utf8(after[Path::new("layout.json")].clone()).unwrap();
    assert!(!layout.contains("sphere"));
    for (path, bytes) in &after {
        if path.extension().is_some_and(|e| e == "svg") {
            assert!(!String::from_utf8_lossy(bytes).contains("sphere"), "{}", path.display());
        }
    }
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
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "CACHEDIR.TAG"))
        .collect();
    assert!(entries.len() >= 8, "an entry per stage at least: {entries:?}");
    for (k, entry) in entries.iter().enumerate() {
        let bytes = std::fs::read(entry).unwrap();
        // Truncated, or garbage of the same length.
        let damaged =
            if k % 2 == 0 { bytes[..bytes.len() / 2].to_vec() } else { vec![7; bytes.len()] };
        std::fs::write(entry, damaged).unwrap();
    }
    let report = build(dir, &[]);
    let every = built(&report);
    assert_eq!(&every[..5], model_stages(&["hypar"]), "every damaged stage built again");
    assert!(report["stages"][0]["because"][0].as_str().unwrap().contains("missing or damaged"));
    assert!(outputs(&dir.join("out")) == first, "the same outputs");
    assert_eq!(built(&build(dir, &[])), Vec::<String>::new(), "rewritten whole");
}

/// Every output file's bytes, `report.json` without its `stages` section (timings and cache
/// states, the one part allowed to differ).
fn outputs(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = snapshot(dir);
    // Not the lock, stamp, journal or temporary files.
    files.retain(|path, _| !path.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')));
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
    // With every format, so the DXF sheets are compared too.
    let manifest = dir.join("twofold.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, format!("{text}\n[output]\nformats = [\"svg\", \"pdf\", \"dxf\"]\n"))
        .unwrap();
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
    let dxf = seen[0].keys().filter(|p| p.extension().is_some_and(|e| e == "dxf")).count();
    let svg =
        seen[0].keys().filter(|p| p.starts_with("sheets") && p.extension() == Some("svg".as_ref()));
    assert_eq!(dxf, svg.count(), "a DXF per sheet: {:?}", seen[0].keys());
    assert!(seen.iter().all(|s| *s == seen[0]), "the same bytes from every build");
}

/// The `.dxf` sheets in `dir/out/sheets`.
fn dxf_sheets(dir: &Path) -> Vec<PathBuf> {
    let files = snapshot(&dir.join("out"));
    files.into_keys().filter(|p| p.extension().is_some_and(|e| e == "dxf")).collect()
}

#[test]
fn turning_dxf_on_and_off_redraws_only_the_sheets() {
    let project = copy_example("hypar-110");
    let dir = project.path();
    let manifest = dir.join("twofold.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    assert!(!text.contains("[output]"));
    let report = build(dir, &[]);
    let sheets = report["build"]["sheets"].as_u64().unwrap() as usize;
    assert!(sheets > 0);
    assert!(dxf_sheets(dir).is_empty());
    let without = outputs(&dir.join("out"));

    // On: the layout names the DXF files and the sheets are drawn again; nothing else runs.
    std::fs::write(&manifest, format!("{text}\n[output]\nformats = [\"svg\", \"pdf\", \"dxf\"]\n"))
        .unwrap();
    let report = build(dir, &[]);
    assert_eq!(built(&report), ["layout", "sheets"], "DXF on");
    let sheets_run = report["stages"].as_array().unwrap().iter().find(|s| s["stage"] == "sheets");
    let because = sheets_run.unwrap()["because"].to_string();
    assert!(because.contains("[output]"), "{because}");
    let dxf = dxf_sheets(dir);
    assert_eq!(dxf.len(), sheets, "{dxf:?}");
    let with = outputs(&dir.join("out"));
    for (path, bytes) in &without {
        if path != Path::new("layout.json") && path != Path::new("report.json") {
            assert!(with.get(path) == Some(bytes), "{} changed", path.display());
        }
    }

    // Off: both stages come back from the cache, and the DXF files of the last build go.
    std::fs::write(&manifest, &text).unwrap();
    assert_eq!(built(&build(dir, &[])), Vec::<String>::new(), "DXF off");
    assert!(dxf_sheets(dir).is_empty());
    assert!(outputs(&dir.join("out")) == without, "the outputs of the first build");

    // On again: from the cache too, the same DXF bytes.
    std::fs::write(&manifest, format!("{text}\n[output]\nformats = [\"dxf\", \"svg\", \"pdf\"]\n"))
        .unwrap();
    assert_eq!(built(&build(dir, &[])), Vec::<String>::new(), "DXF on again");
    assert!(outputs(&dir.join("out")) == with, "the outputs of the DXF build");
}

#[test]
fn a_killed_build_leaves_the_previous_outputs_or_the_new_ones() {
    let project = copy_example("sine-wave");
    let dir = project.path();
    // The two states: spacing 2 and spacing 3 (different placements and sheet counts).
    let manifest = std::fs::read_to_string(dir.join("twofold.toml")).unwrap();
    let variants = [manifest.clone(), manifest.replacen("spacing = 2.0", "spacing = 3.0", 1)];
    assert_ne!(variants[0], variants[1]);
    let mut expected = Vec::new();
    let begun = std::time::Instant::now();
    for (k, text) in variants.iter().enumerate() {
        std::fs::write(dir.join("twofold.toml"), text).unwrap();
        let out = format!("reference-{k}");
        let run = twofold(dir, &["build", "twofold.toml", "--quiet", "--no-cache", "--out", &out]);
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        expected.push(outputs(&dir.join(out)));
    }
    assert_ne!(expected[0], expected[1]);
    // Kills spread over about one and a half builds' time (whatever this machine's speed).
    let tick = begun.elapsed() / 20;
    std::fs::write(dir.join("twofold.toml"), &variants[0]).unwrap();
    build(dir, &["--no-cache"]);
    let mut current = 0;
    let (mut killed, mut finished) = (0, 0);
    for step in 0..16u64 {
        let target = 1 - current;
        std::fs::write(dir.join("twofold.toml"), &variants[target]).unwrap();
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_twofold"))
            .args(["build", "twofold.toml", "--quiet", "--no-cache"])
            .current_dir(dir)
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(tick * step as u32);
        match child.try_wait().unwrap() {
            Some(_) => finished += 1,
            None => {
                child.kill().unwrap();
                killed += 1;
            }
        }
        child.wait().unwrap();
        let out = dir.join("out");
        if out.join(".twofold-commit").exists() {
            // Killed between commit and the last rename: the next build completes it first.
            build(dir, &["--no-cache"]);
            assert!(outputs(&out) == expected[target], "step {step}: completed");
            current = target;
            continue;
        }
        let now = outputs(&out);
        if now == expected[target] {
            current = target;
        } else {
            assert!(now == expected[current], "step {step}: neither the old nor the new outputs");
        }
    }
    // (How many finish depends on the machine's load; the last build below always does.)
    assert!(killed > 0, "{killed} killed, {finished} finished");
    // Whatever the kills left behind, the next build cleans it.
    build(dir, &["--no-cache"]);
    let hidden: Vec<_> = std::fs::read_dir(dir.join("out/sheets"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");
}

#[test]
fn an_unchanged_project_is_up_to_date_until_an_output_is_touched() {
    let project = copy_example("hypar-110");
    let dir = project.path();
    build(dir, &[]);
    let first = outputs(&dir.join("out"));
    let run = twofold(dir, &["build", "twofold.toml"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stderr.contains("up to date, nothing built"), "{}", run.stderr);
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/report.json")).unwrap()).unwrap();
    assert!(built(&report).is_empty());
    assert!(report["stages"].as_array().unwrap().iter().all(|s| s["ms"] == 0.0));
    assert!(outputs(&dir.join("out")) == first, "the same outputs");

    // A sheet edited or deleted by hand: the next build puts it back (from the stage cache).
    let sheet = dir.join("out/sheets/S1-A.svg");
    std::fs::write(&sheet, "edited").unwrap();
    std::fs::remove_file(dir.join("out/sheets/S2-B.pdf")).unwrap();
    let run = twofold(dir, &["build", "twofold.toml"]);
    assert!(!run.stderr.contains("up to date"), "{}", run.stderr);
    assert!(run.stderr.contains("stages from the cache"), "{}", run.stderr);
    assert!(outputs(&dir.join("out")) == first, "the same outputs");
    // An input changed back and forth: not up to date while it differs.
    let mesh = dir.join("hypar.obj");
    let text = std::fs::read_to_string(&mesh).unwrap();
    std::fs::write(&mesh, text.replacen("\nv -100 -100 40\n", "\nv -101 -100 40\n", 1)).unwrap();
    assert_eq!(built(&build(dir, &[]))[0], "hypar/load");
    std::fs::write(&mesh, &text).unwrap();
    let back = build(dir, &[]);
    assert!(built(&back).is_empty(), "every stage of the first version is still cached");
    assert!(outputs(&dir.join("out")) == first, "the same outputs");
}

#[test]
fn two_builds_of_one_project_at_once_leave_one_of_them_whole() {
    let project = copy_example("hypar-110");
    let dir = project.path();
    // Two manifests of one project writing to one output folder through one cache.
    let manifest = std::fs::read_to_string(dir.join("twofold.toml")).unwrap();
    let variants = [
        manifest.replacen("spacing = 2.0", "spacing = 2.5", 1),
        manifest.replacen("spacing = 2.0", "spacing = 3.5", 1),
    ];
    let mut expected = Vec::new();
    for (k, text) in variants.iter().enumerate() {
        std::fs::write(dir.join(format!("v{k}.toml")), text).unwrap();
        let out = format!("reference-{k}");
        let run =
            twofold(dir, &["build", &format!("v{k}.toml"), "-q", "--no-cache", "--out", &out]);
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        expected.push(outputs(&dir.join(out)));
    }
    assert!(expected[0] != expected[1]);
    let cache = dir.join("shared-cache");
    for round in 0..4 {
        let children: Vec<_> = (0..2)
            .map(|k| {
                std::process::Command::new(env!("CARGO_BIN_EXE_twofold"))
                    .args(["build", &format!("v{k}.toml"), "-q", "--out", "out", "--cache"])
                    .arg(&cache)
                    .current_dir(dir)
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut child in children {
            assert!(child.wait().unwrap().success(), "round {round}");
        }
        let now = outputs(&dir.join("out"));
        assert!(now == expected[0] || now == expected[1], "round {round}: a mix of two builds");
        let hidden: Vec<_> = std::fs::read_dir(dir.join("out/sheets"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(hidden.is_empty(), "round {round}: {hidden:?}");
    }
    // Whichever won, each manifest now builds its own outputs, whether up to date or not.
    for (k, want) in expected.iter().enumerate() {
        let run = twofold(
            dir,
            &["build", &format!("v{k}.toml"), "-q", "--out", "out", "--cache", "shared-cache"],
        );
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        assert!(outputs(&dir.join("out")) == *want, "manifest {k}");
    }
}

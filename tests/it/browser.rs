//! The live page in a real browser: `twofold watch --serve` on a copied example, Debian's
//! Chromium headless driven over the DevTools protocol ([`crate::cdp`]). Every sheet appears,
//! the 3D view draws, a save updates the page without reloading it, a broken save shows its
//! error and line over the last good result, and an assembly step highlights its strip.
//!
//! Screenshots go to `target/tmp/live-page/` (CI keeps them). Without Chromium the test says so
//! and passes, unless `TWOFOLD_REQUIRE_BROWSER=1` (set by `.ci/run`) asks for it.

use std::path::{Path, PathBuf};
use std::time::Duration;

use serde_json::Value;

use crate::cdp::Browser;
use crate::common::copy_example;
use crate::watch::Watch;

/// How long the page may take to show a build (the first one loads the page as well).
const SHOWN: Duration = Duration::from_secs(30);

fn chromium_present() -> bool {
    let binary =
        std::env::var_os("CHROMIUM").map_or_else(|| "/usr/bin/chromium".into(), PathBuf::from);
    if binary.exists() {
        return true;
    }
    assert!(
        std::env::var_os("TWOFOLD_REQUIRE_BROWSER").is_none(),
        "TWOFOLD_REQUIRE_BROWSER is set but there is no Chromium at {}",
        binary.display()
    );
    eprintln!("no Chromium at {}: the browser test is skipped", binary.display());
    false
}

fn screenshots() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("live-page");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// What the page shows, for a failure's message.
const PAGE_STATE: &str = "JSON.stringify({
    hooks: window.twofold,
    summary: document.getElementById('summary')?.innerText,
    notices: [...document.querySelectorAll('.notice, #error')].filter(e => !e.hidden).map(e => e.innerText),
    sheets: document.querySelectorAll('#sheets .sheet').length,
    loaded: performance.getEntriesByType('resource').map(e => e.name.replace(location.origin, '')),
})";

/// Waits until the page has shown build `generation` (rendered, nothing loading).
fn shown(browser: &mut Browser, generation: u64, watch: &mut Watch) {
    let ready = format!(
        "window.twofold && twofold.ready && twofold.generation === {generation} \
         && document.querySelectorAll('#sheets .sheet svg').length > 0"
    );
    if let Err(e) = browser.wait_for(&ready, SHOWN) {
        let page = browser.evaluate(PAGE_STATE);
        watch.drain();
        panic!(
            "build {generation} not shown: {e}\nthe page: {page:?}\nlog: {}",
            watch.log.join("\n")
        );
    }
}

fn eval(browser: &mut Browser, expression: &str) -> Value {
    browser.evaluate(expression).unwrap_or_else(|e| panic!("{expression}: {e}"))
}

/// The ids of the sheets on the page, in order.
fn sheets_shown(browser: &mut Browser) -> Vec<String> {
    let ids =
        eval(browser, "[...document.querySelectorAll('#sheets .sheet')].map(s => s.dataset.sheet)");
    ids.as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect()
}

/// The ids of the sheets in a build's `layout.json`.
fn sheets_built(out: &Path) -> Vec<String> {
    let layout: Value =
        serde_json::from_slice(&std::fs::read(out.join("layout.json")).unwrap()).unwrap();
    layout["sheets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["id"].as_str().unwrap().to_string())
        .collect()
}

/// Share of the 3D canvas's pixels that differ from its corner's (the background).
const DRAWN_SHARE: &str = "(() => {
    const shell = document.getElementById('shell');
    const copy = document.createElement('canvas');
    copy.width = shell.width; copy.height = shell.height;
    const context = copy.getContext('2d');
    context.drawImage(shell, 0, 0);
    const pixels = context.getImageData(0, 0, copy.width, copy.height).data;
    let drawn = 0;
    for (let i = 0; i < pixels.length; i += 4) {
        if (Math.abs(pixels[i] - pixels[0]) + Math.abs(pixels[i + 1] - pixels[1])
            + Math.abs(pixels[i + 2] - pixels[2]) > 24) drawn++;
    }
    return drawn / (pixels.length / 4);
})()";

#[test]
fn the_live_page_shows_the_build_follows_the_saves_and_the_assembly_steps() {
    if !chromium_present() {
        return;
    }
    let project = copy_example("two-models");
    let dir = project.path();
    let out = dir.join("out");
    let pictures = screenshots();
    let mut watch = Watch::start(dir, &["--serve", "--port", "0", "--quiet"]);
    let url = watch.page_address();
    watch.next_outcome();
    let mut browser = Browser::launch(1400, 1000).expect("Chromium starts");
    browser.navigate(&url).unwrap();
    shown(&mut browser, 1, &mut watch);

    // Every sheet of the build, each with its drawing, layer and size.
    assert_eq!(sheets_shown(&mut browser), sheets_built(&out), "every sheet appears");
    let a4 = eval(
        &mut browser,
        "[...document.querySelectorAll('#sheets .sheet')].every(s => s.dataset.width === '297' && s.querySelector('svg path'))",
    );
    assert_eq!(a4, true, "A4 sheets, drawn");
    // The 3D view draws the shell.
    let drawn = eval(&mut browser, DRAWN_SHARE).as_f64().unwrap();
    assert!(drawn > 0.02, "the 3D view is drawn: {drawn:.4} of its pixels");
    assert!(eval(&mut browser, "twofold.drawnTriangles").as_u64().unwrap() > 0);
    browser.screenshot(&pictures.join("1-first-build.png")).unwrap();

    // A save of the manifest with another sheet size: the page follows without reloading.
    eval(&mut browser, "window.notReloaded = true");
    let manifest = dir.join("twofold.toml");
    let good = std::fs::read_to_string(&manifest).unwrap();
    let a3 = good.replacen("sheet = \"A4\"", "sheet = \"A3\"", 1);
    assert_ne!(a3, good);
    let saved = std::time::Instant::now();
    std::fs::write(&manifest, &a3).unwrap();
    watch.next_outcome();
    shown(&mut browser, 2, &mut watch);
    // Not asserted (no timed tests): the figure for the "within a second".
    eprintln!("save to page updated: {} ms", saved.elapsed().as_millis());
    assert_eq!(eval(&mut browser, "window.notReloaded === true"), true, "no reload");
    assert_eq!(sheets_shown(&mut browser), sheets_built(&out), "the new sheets");
    let widths = eval(
        &mut browser,
        "[...document.querySelectorAll('#sheets .sheet')].every(s => s.dataset.width === '420')",
    );
    assert_eq!(widths, true, "A3 sheets now");
    browser.screenshot(&pictures.join("2-sheet-size-changed.png")).unwrap();

    // A broken save: its error and line over the last good result.
    std::fs::write(&manifest, good.replacen("sheet = \"A4\"", "sheet = \"A3x\"", 1)).unwrap();
    watch.next_outcome();
    browser
        .wait_for("twofold.status === 'failed' && !document.getElementById('error').hidden", SHOWN)
        .expect("the error is shown");
    let error = eval(&mut browser, "document.getElementById('error').innerText");
    let error = error.as_str().unwrap();
    assert!(error.contains("twofold.toml:6:9") && error.contains("A3x"), "{error}");
    assert_eq!(sheets_shown(&mut browser), sheets_built(&out), "the last good sheets stay");
    browser.screenshot(&pictures.join("3-broken-manifest.png")).unwrap();

    // Fixed again: the error goes.
    std::fs::write(&manifest, &a3).unwrap();
    watch.next_outcome();
    browser
        .wait_for(
            "twofold.status === 'ok' && twofold.ready && document.getElementById('error').hidden",
            SHOWN,
        )
        .expect("the error goes when the build is good again");

    // An assembly step: its strip highlighted on one sheet, the page naming it and what it is
    // glued onto; the 3D view shows only the strips placed so far.
    let report: Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let steps = &report["models"][0]["assembly"]["steps"];
    let step = &steps[2];
    assert_eq!(step["strips"].as_array().unwrap().len(), 1, "zigzag: one strip a step");
    let all = eval(&mut browser, "twofold.drawnTriangles").as_u64().unwrap();
    eval(&mut browser, "twofold.selectStep(3)");
    browser
        .wait_for("document.querySelectorAll('#sheets .highlight').length > 0", SHOWN)
        .expect("a highlight");
    let highlighted = eval(
        &mut browser,
        "[...new Set([...document.querySelectorAll('#sheets .highlight')].map(h => h.closest('.sheet').dataset.sheet))]",
    );
    let sheet = report["models"][0]["pieces"][step["strips"][0]["layer"].as_str().unwrap()]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["strip"] == step["strips"][0]["strip"])
        .unwrap()["sheet"]
        .clone();
    assert_eq!(highlighted, serde_json::json!([sheet]), "one strip, on its sheet");
    let info = eval(&mut browser, "document.getElementById('step-info').innerText");
    let info = info.as_str().unwrap();
    let tag = step["strips"][0]["tag"].as_str().unwrap();
    assert!(info.contains(tag), "{info} names {tag}");
    for onto in step["onto"].as_array().unwrap() {
        assert!(info.contains(onto.as_str().unwrap()), "{info} names {onto}");
    }
    let partial = eval(&mut browser, "twofold.drawnTriangles").as_u64().unwrap();
    assert!(0 < partial && partial < all, "steps 1 to 3 only: {partial} of {all} triangles");
    browser.screenshot(&pictures.join("4-assembly-step-3.png")).unwrap();

    // Another save: the page keeps the chosen step (and its highlight) across the reload.
    let spaced = a3.replacen("spacing = 2.0", "spacing = 2.5", 1);
    assert_ne!(spaced, a3);
    std::fs::write(&manifest, &spaced).unwrap();
    watch.next_outcome();
    shown(&mut browser, 5, &mut watch);
    let info = eval(&mut browser, "document.getElementById('step-info').innerText");
    assert!(info.as_str().unwrap().starts_with("Step 3 of"), "the step is kept: {info}");
    let kept = eval(&mut browser, "document.querySelectorAll('#sheets .highlight').length > 0");
    assert_eq!(kept, true, "and its highlight");

    assert_eq!(browser.console_errors(), Vec::<String>::new(), "no errors in the page");
    eprintln!("screenshots in {}", pictures.display());
}

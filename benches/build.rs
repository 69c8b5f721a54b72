//! Criterion benchmarks of whole builds: the examples from manifest to every output file in
//! memory, and the sine wave (1380 faces, the paper's Figure 15) as `twofold build` runs it,
//! cold (empty cache and output directory) and as a no-op rebuild (nothing changed).

use std::path::Path;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use twofold::cache::Cache;
use twofold::pipeline::{self, Files};

fn project(name: &str) -> twofold::manifest::Project {
    let manifest =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("projects").join(name).join("twofold.toml");
    let text = std::fs::read_to_string(&manifest).expect("example manifest");
    twofold::manifest::load_manifest(&manifest, &text).expect("valid manifest")
}

fn full_build(c: &mut Criterion) {
    let quiet = |_: &str| {};
    for name in ["sine-wave", "hypar-930", "icosphere"] {
        let project = project(name);
        c.bench_function(&format!("build {name}"), |b| {
            b.iter(|| {
                let files = Files::new();
                let build = pipeline::build(&project, &files, &Cache::disabled(), &quiet)
                    .expect("example builds");
                std::hint::black_box(build.outputs.len())
            })
        });
    }
}

/// What `twofold build` does after parsing its arguments: read and resolve the manifest;
/// stop there if nothing changed since the last build (writing only `report.json`), else run
/// the pipeline through the stage cache, write the outputs and remember them.
fn cli_build(manifest: &Path, out: &Path, cache: &Path) -> usize {
    let quiet = |_: &str| {};
    let files = Files::new();
    let text = String::from_utf8(files.read(manifest).expect("manifest")).expect("UTF-8");
    let mut project = twofold::manifest::load_manifest(manifest, &text).expect("valid manifest");
    project.out_dir = out.to_path_buf();
    let (cache, _) = Cache::open(cache);
    if let Some(last) = pipeline::fresh::up_to_date(&project, &files, &cache)
        && let Some(report) = pipeline::fresh::confirm(&project, &last).expect("writes")
    {
        return report.stages.len();
    }
    let build = pipeline::build(&project, &files, &cache, &quiet).expect("builds");
    pipeline::write::write_outputs(out, &build.outputs).expect("writes");
    pipeline::fresh::remember(&project, &files, &cache, &build);
    build.report.stages.len()
}

fn rebuild(c: &mut Criterion) {
    let manifest =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("projects/sine-wave").join("twofold.toml");
    c.bench_function("twofold build sine-wave, cold", |b| {
        b.iter_batched(
            || tempfile::tempdir().expect("temporary directory"),
            |dir| cli_build(&manifest, &dir.path().join("out"), &dir.path().join("cache")),
            BatchSize::PerIteration,
        )
    });
    let dir = tempfile::tempdir().expect("temporary directory");
    let (out, cache) = (dir.path().join("out"), dir.path().join("cache"));
    cli_build(&manifest, &out, &cache);
    c.bench_function("twofold build sine-wave, no-op rebuild", |b| {
        b.iter(|| cli_build(&manifest, &out, &cache))
    });
    // Every stage from the cache (the outputs were touched, so the build is not up to date).
    c.bench_function("twofold build sine-wave, every stage cached", |b| {
        b.iter_batched(
            || std::fs::write(out.join("layout.json"), b"touched").expect("writable"),
            |()| cli_build(&manifest, &out, &cache),
            BatchSize::PerIteration,
        )
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = full_build, rebuild
}
criterion_main!(benches);

//! Criterion benchmarks of whole builds: the sine-wave example (1380 faces, the paper's Figure
//! 15) from manifest to every output file in memory, and its stages after loading.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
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
                let build = pipeline::build(&project, &files, &quiet).expect("example builds");
                std::hint::black_box(build.outputs.len())
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = full_build
}
criterion_main!(benches);

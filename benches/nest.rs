//! Criterion benchmarks of the nest stage alone (`nest::nest`) on every example project's nets,
//! and on two builds from issue 11's table: the sine wave on A3 and the 5120-face icosphere
//! (`shapes::icosphere(4, 100.0)`) on A3. The nets are built once through the library's
//! pipeline, outside the timed loop; each benchmark times one nest of all of a build's nets,
//! both layers, as `twofold build` runs it. One untimed nest first prints its sheets per layer
//! (and the shelves' floor), so a run shows what the time bought.
//!
//! The larger nests take about a second, so every benchmark takes the fewest samples criterion
//! allows (ten); `cargo bench --bench nest -- icosphere` runs a part.

use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use twofold::cache::Cache;
use twofold::manifest::Project;
use twofold::pipeline::{self, Files, ModelBuild};
use twofold::shapes;
use twofold::stage::Layer;
use twofold::stage::nest::{self, NestItem};

/// The example projects, each also an end-to-end test.
const EXAMPLES: [&str; 6] =
    ["hypar-110", "hypar-342", "hypar-930", "icosphere", "sine-wave", "two-models"];

fn project(name: &str) -> Project {
    let manifest =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("projects").join(name).join("twofold.toml");
    let text = std::fs::read_to_string(&manifest).expect("example manifest");
    twofold::manifest::load_manifest(&manifest, &text).expect("valid manifest")
}

/// Every model's nets, as the pipeline builds them.
fn models(project: &Project) -> Vec<ModelBuild> {
    let quiet = |_: &str| {};
    pipeline::build(project, &Files::new(), &Cache::disabled(), &quiet)
        .expect("example builds")
        .models
}

/// The project on an A3 sheet (420 × 297 mm).
fn on_a3(mut project: Project) -> Project {
    project.paper.sheet.width = 420.0;
    project.paper.sheet.height = 297.0;
    project.paper.sheet.name = Some("A3".to_owned());
    project
}

/// What the driver hands the nest stage: every model's nets, both layers, in order.
fn items(models: &[ModelBuild]) -> Vec<NestItem<'_>> {
    models
        .iter()
        .enumerate()
        .flat_map(|(m, model)| pipeline::nest_items(m, &model.nets, &model.labels))
        .collect()
}

/// Times the nest of one build's nets.
fn bench_nest(c: &mut Criterion, name: &str, project: &Project, models: &[ModelBuild]) {
    let items = items(models);
    let options = pipeline::nest_options(project);
    let nesting = nest::nest(&items, &options).expect("nets fit the sheet");
    let sheets = Layer::BOTH.map(|l| nesting.sheets.iter().filter(|s| s.layer == l).count());
    eprintln!(
        "nest {name}: {} nets, sheets A {} B {} (shelves {} / {})",
        items.len(),
        sheets[0],
        sheets[1],
        nesting.shelf_sheets[0],
        nesting.shelf_sheets[1]
    );
    let mut group = c.benchmark_group("nest");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    group.bench_function(name, |b| {
        b.iter_with_large_drop(|| nest::nest(&items, &options).expect("nets fit the sheet"))
    });
    group.finish();
}

fn examples(c: &mut Criterion) {
    for name in EXAMPLES {
        let project = project(name);
        let models = models(&project);
        bench_nest(c, name, &project, &models);
    }
}

fn issue_builds(c: &mut Criterion) {
    let sine = on_a3(project("sine-wave"));
    bench_nest(c, "sine-wave on A3", &sine, &models(&sine));
    let sphere = project("icosphere");
    let mesh = shapes::icosphere(4, 100.0).to_mesh();
    let quiet = |_: &str| {};
    let (model, _) = pipeline::model_stages(&sphere, &sphere.models[0], mesh, &quiet)
        .unwrap_or_else(|_| panic!("the 5120-face icosphere builds"));
    bench_nest(c, "icosphere 5120 on A3", &sphere, &[model]);
}

criterion_group!(benches, examples, issue_builds);
criterion_main!(benches);

//! Criterion benchmarks of how a build grows with the mesh: the whole build (from the OBJ file's
//! bytes to every output in memory) and each stage alone, at about 1k, 10k and 100k faces, on
//! an open mesh (a triangulated saddle grid with 2 mm edges) and a closed one (an icosphere
//! with edges of about 3 mm), on a 1000 × 1000 mm sheet. `TWOFOLD_BENCH_MILLION=1` adds the
//! million-face meshes (minutes per sample). Throughput is in faces per second, so a stage that
//! grows linearly shows a flat rate across sizes.
//!
//! Groups are named by kind and face count (`grid 968`, `sphere 1280`, `grid 10082`, `sphere
//! 20480`, `grid 100352`, `sphere 81920`). Each benchmark takes criterion's fewest samples
//! (ten): `cargo bench --bench scale -- "grid 968"` runs one mesh. "finish" is what
//! `pipeline::finish` does after the models' stages: nesting, `layout.json`, sheets and the
//! assembly sheet.

use std::path::Path;
use std::time::Duration;

use criterion::{
    BatchSize, BenchmarkGroup, Criterion, SamplingMode, Throughput, criterion_group,
    criterion_main, measurement::WallTime,
};
use twofold::cache::Cache;
use twofold::manifest::{MeshFormat, Project, RepairOptions};
use twofold::pipeline::{self, Files};
use twofold::shapes::{self, MeshData};
use twofold::stage::dual::dual_graph;
use twofold::stage::load::{self, LoadOptions};
use twofold::stage::nest::{self, NestItem};
use twofold::stage::offset::{self, OffsetOptions};
use twofold::stage::strips::{self, Algorithm, StripOptions};
use twofold::stage::unfold;

/// Card thickness, mm (the offsets are ± half of it).
const THICKNESS: f64 = 0.3;

/// `n` × `n` quads of 2 mm centred at the origin, split along one diagonal, on the saddle
/// z = x·y / (2 · half-width): 2 n² faces.
fn saddle_grid(n: usize) -> MeshData {
    shapes::saddle_grid(n, 2.0, 2.0 * n as f64)
}

/// An icosphere of 20 · 4^k faces whose edges are about 3 mm.
fn sphere(k: u32) -> MeshData {
    // The icosahedron's edge is 1.05 radii; each subdivision halves it.
    let radius = 3.0 * f64::from(1u32 << k) / 1.05;
    shapes::icosphere(k, radius)
}

/// The meshes, small to large, each named by its kind and face count: grids of about 1k,
/// 10k, 100k (and 1M) faces, icospheres of the nearest sizes there are (20 · 4^k faces).
fn meshes() -> Vec<(String, MeshData)> {
    let mut list =
        vec![saddle_grid(22), sphere(3), saddle_grid(71), sphere(5), saddle_grid(224), sphere(6)];
    if std::env::var_os("TWOFOLD_BENCH_MILLION").is_some() {
        list.push(saddle_grid(707));
        list.push(sphere(8));
    }
    let kind = |k: usize| if k.is_multiple_of(2) { "grid" } else { "sphere" };
    list.into_iter()
        .enumerate()
        .map(|(k, s)| (format!("{} {}", kind(k), s.faces.len()), s))
        .collect()
}

/// A project of one model, the mesh written as OBJ into `dir`.
fn project(dir: &Path, shape: &MeshData) -> Project {
    let mesh = dir.join("mesh.obj");
    std::fs::write(&mesh, shape.to_obj("twofold scale benchmark")).expect("temporary mesh");
    let manifest = dir.join("twofold.toml");
    let text = format!(
        "[project]\nname = \"scale\"\n[paper]\nthickness = {THICKNESS}\nsheet = [1000, 1000]\n\
         [cutter]\nprofile = \"laser\"\n[[model]]\nname = \"m\"\nmesh = \"mesh.obj\"\n"
    );
    std::fs::write(&manifest, &text).expect("temporary manifest");
    twofold::manifest::load_manifest(&manifest, &text).expect("valid manifest")
}

fn group<'c>(c: &'c mut Criterion, name: &str, faces: usize) -> BenchmarkGroup<'c, WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(1))
        .throughput(Throughput::Elements(faces as u64));
    group
}

fn scale(c: &mut Criterion) {
    let quiet = |_: &str| {};
    for (name, shape) in meshes() {
        let dir = tempfile::tempdir().expect("temporary directory");
        let project = project(dir.path(), &shape);
        let bytes = std::fs::read(dir.path().join("mesh.obj")).expect("mesh written");
        let faces = shape.faces.len();
        let mut group = group(c, &name, faces);

        group.bench_function("whole build", |b| {
            b.iter_with_large_drop(|| {
                pipeline::build(&project, &Files::new(), &Cache::disabled(), &quiet)
                    .expect("the mesh builds")
            })
        });

        let no_files = |_: &str| Err(std::io::Error::other("no resources"));
        let load_options = LoadOptions {
            format: MeshFormat::Obj,
            scale: 1.0,
            repair: RepairOptions::default(),
            compensation: THICKNESS,
            split_polygons: false,
        };
        group.bench_function("load", |b| {
            b.iter_with_large_drop(|| load::load(&bytes, &no_files, &load_options).expect("loads"))
        });
        let mesh = load::load(&bytes, &no_files, &load_options).expect("loads").mesh;
        group.bench_function("dual", |b| b.iter_with_large_drop(|| dual_graph(&mesh)));
        let dual = dual_graph(&mesh);

        let paper = &project.paper;
        let printable =
            (paper.sheet.width - 2.0 * paper.margin, paper.sheet.height - 2.0 * paper.margin);
        let strip_options = StripOptions::new(printable.0, printable.1, Algorithm::Auto);
        group.bench_function("strips", |b| {
            b.iter_with_large_drop(|| strips::select(&mesh, &dual, &strip_options).expect("fits"))
        });
        let sets = strips::select(&mesh, &dual, &strip_options).expect("fits");

        let offset_options = OffsetOptions { compensation: paper.compensation };
        group.bench_function("offset and unfold", |b| {
            b.iter_with_large_drop(|| {
                let offsets = offset::offset(&mesh, &offset_options);
                unfold::unfold(&mesh, &dual, &sets, &offsets)
            })
        });

        let (model, _) = pipeline::model_stages(&project, &project.models[0], mesh.clone(), &quiet)
            .expect("the mesh builds");
        let items: Vec<NestItem<'_>> =
            pipeline::nest_items(0, &model.nets, &model.labels).collect();
        let nest_options = pipeline::nest_options(&project);
        group.bench_function("nest", |b| {
            b.iter_with_large_drop(|| nest::nest(&items, &nest_options).expect("nets fit"))
        });

        group.bench_function("finish: nest, layout, sheets, assembly", |b| {
            b.iter_batched(
                || vec![model.clone()],
                |models| {
                    pipeline::finish(&project, models, Vec::new(), &Cache::disabled(), &quiet)
                        .expect("finishes")
                },
                BatchSize::PerIteration,
            )
        });
        group.finish();
    }
}

criterion_group!(benches, scale);
criterion_main!(benches);

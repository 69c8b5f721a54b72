//! Criterion benchmarks of strip selection alone (`strips::select`; the mesh and its dual graph
//! are built outside the timed loop) on meshes of 20k to 100k faces for an A3 sheet (410 × 287
//! mm printable), so large that strips have to be split for the sheet: a saddle-shaped
//! triangulated grid of 25k, 50k and 100k faces (how the time grows with size) and icospheres of
//! 20,480 and 81,920 faces, for `auto`, `cover` and `paper`; and a jittered 81,920-face
//! icosphere for `auto`. Throughput is in faces per second, so near-linear growth shows as a
//! flat rate.
//!
//! One selection takes seconds, so each benchmark takes the fewest samples criterion allows
//! (ten, one selection each): measuring takes about four minutes on two cores, after the
//! release build; `cargo bench --bench strips -- grid` runs a part.

use std::time::Duration;

use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use twofold::shapes::{self, MeshData};
use twofold::stage::dual::dual_graph;
use twofold::stage::strips::{self, Algorithm, StripOptions};

/// An A3 sheet (420 × 297 mm) less 5 mm margins.
const PRINTABLE: (f64, f64) = (410.0, 287.0);

/// Quads per side of the grids: 2 · n² triangles, about 25k, 50k and 100k faces.
const GRID_SIDES: [usize; 3] = [112, 158, 224];

/// `n` × `n` quads of 5 mm centred at the origin (n = 224: 1.12 m across), each split along the
/// same diagonal, lifted onto the saddle z = x·y / 2000 mm (the paper's hyperbolic paraboloid,
/// gentler), so strips are curved and must be split for the sheet.
fn saddle_grid(n: usize) -> MeshData {
    shapes::saddle_grid(n, 5.0, 2000.0)
}

/// Times `select` on one mesh for each algorithm, after one untimed selection whose figures are
/// printed (so a run shows that strips were split and how well they cover).
fn bench_mesh(c: &mut Criterion, group_name: &str, shape: &MeshData, algorithms: &[Algorithm]) {
    let mesh = shape.to_mesh();
    let dual = dual_graph(&mesh);
    let faces = mesh.face_count();
    let mut group = c.benchmark_group(group_name);
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(1))
        .throughput(Throughput::Elements(faces as u64));
    for &algorithm in algorithms {
        let options = StripOptions::new(PRINTABLE.0, PRINTABLE.1, algorithm);
        let sets = strips::select(&mesh, &dual, &options).expect("every face fits A3");
        let figures = sets.figures(&dual);
        assert!(figures.strips.iter().all(|&n| n > 1), "{group_name}: strips were not split");
        eprintln!(
            "{group_name} {} faces (mean edge {:.2} mm), {}: strips {} + {}, longest {} / {} \
             faces, {} unconnected",
            faces,
            mesh.average_edge_length(),
            algorithm.name(),
            figures.strips[0],
            figures.strips[1],
            figures.longest[0],
            figures.longest[1],
            figures.unconnected
        );
        group.bench_with_input(BenchmarkId::new(algorithm.name(), faces), &options, |b, o| {
            b.iter_with_large_drop(|| strips::select(&mesh, &dual, o).expect("every face fits A3"))
        });
    }
    group.finish();
}

fn select(c: &mut Criterion) {
    let all = [Algorithm::Auto, Algorithm::Cover, Algorithm::Paper];
    for n in GRID_SIDES {
        bench_mesh(
            c,
            "select saddle grid",
            &saddle_grid(n),
            &[Algorithm::Regular, Algorithm::Auto, Algorithm::Cover, Algorithm::Paper],
        );
    }
    // 5 mm edges on both spheres: radius 150 mm at 20,480 faces, 300 mm at 81,920.
    bench_mesh(c, "select icosphere", &shapes::icosphere(5, 150.0), &all);
    let sphere = shapes::icosphere(6, 300.0);
    bench_mesh(c, "select icosphere", &sphere, &all);
    // Irregular faces: every vertex moved up to 0.75 mm (15 % of an edge).
    bench_mesh(
        c,
        "select jittered icosphere",
        &shapes::jitter(&sphere, 0.75, 1),
        &[Algorithm::Auto],
    );
}

criterion_group!(benches, select);
criterion_main!(benches);

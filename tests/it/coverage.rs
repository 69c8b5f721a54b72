//! Coverage survives thickness compensation (issue 11): strips are selected on the mesh itself,
//! the nets are made from the offset meshes, and where the offset makes a net overlap itself,
//! `unfold` cuts it only where the other layer folds, so no connection is lost.
//!
//! Random triangle meshes (jittered icospheres, tori, lifted grids and the sine wave, any size
//! from a few millimetres), random sheets, a random card of 0.1–0.7 mm; strips selected by the
//! default algorithm and by `cover`. After `unfold` on the offset meshes: every net free of
//! overlap and isometric to its offset faces, the strips' invariants kept, no connection folded
//! in neither layer that selection had folded, and the ids kept (a cut strip's root part keeps
//! its index, the other parts come after the layer's last strip). The random seed is fixed and
//! failures are not persisted, so CI runs the same cases every time.
//!
//! With the real offset, selection's clearance is enough on these meshes: the stage rarely has
//! to cut at all, so the cuts themselves are tested in `stage::unfold`'s unit tests, on meshes
//! whose layers are moved far more than any card moves them.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

use twofold::geom::DVec3;
use twofold::manifest::{MeshFormat, RepairMode, RepairOptions};
use twofold::mesh::Mesh;
use twofold::shapes;
use twofold::stage::dual::{DualGraph, dual_graph};
use twofold::stage::load::LoadOptions;
use twofold::stage::offset::{OffsetOptions, offset};
use twofold::stage::strips::{
    self, Algorithm, FIT_SLACK, FIT_SLACK_MM, StripOptions, StripSets, invariants,
};
use twofold::stage::unfold;

use crate::common::{jittered, lifted_grid, mix, validated};

/// Cases of the property (each runs two selections and unfolds each twice).
const CASES: u32 = 40;

fn config() -> Config {
    Config {
        cases: CASES,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x11_c0fe),
        failure_persistence: None,
        max_shrink_iters: 256,
        ..Config::default()
    }
}

/// The parameters of one random triangle mesh, printed when the property fails.
#[derive(Clone, Debug)]
enum Generator {
    /// `shapes::icosphere`, jittered by `jitter` × its mean edge.
    Icosphere { subdivisions: u32, radius: f64, jitter: f64, seed: u64 },
    /// `shapes::torus` with tube radius `tube` × `radius`, jittered by `jitter` × its mean edge.
    Torus { major: u32, minor: u32, radius: f64, tube: f64, jitter: f64, seed: u64 },
    /// `nx` × `ny` squares of `cell` mm, each split along a diagonal chosen by `seed` (or all
    /// the same way), lifted to z = (saddle·(x² − y²) + dome·(x² + y²)) / half-extent, every
    /// vertex jittered by `jitter` × `cell`.
    Grid {
        nx: usize,
        ny: usize,
        cell: f64,
        mixed: bool,
        saddle: f64,
        dome: f64,
        jitter: f64,
        seed: u64,
    },
    /// `shapes::sine_wave()` scaled by `scale`, jittered by `jitter` × its mean edge.
    SineWave { scale: f64, jitter: f64, seed: u64 },
}

impl Generator {
    fn shape(&self) -> shapes::MeshData {
        match *self {
            Generator::Icosphere { subdivisions, radius, jitter, seed } => {
                jittered(&shapes::icosphere(subdivisions, radius), jitter, seed)
            }
            Generator::Torus { major, minor, radius, tube, jitter, seed } => {
                jittered(&shapes::torus(major, minor, radius, tube * radius), jitter, seed)
            }
            Generator::Grid { nx, ny, cell, mixed, saddle, dome, jitter, seed } => {
                let other = |k: usize, _, _| mixed && mix(seed ^ k as u64) & 1 == 1;
                let grid = lifted_grid((nx, ny, cell), (saddle, dome), |_, _| true, other);
                shapes::jitter(&grid, jitter * cell, seed)
            }
            Generator::SineWave { scale, jitter, seed } => {
                let wave = shapes::sine_wave();
                let vertices = wave.vertices.iter().map(|&v| v * scale).collect();
                jittered(&shapes::MeshData { vertices, faces: wave.faces }, jitter, seed)
            }
        }
    }

    /// The mesh as the load stage validates it (closed parts turned outwards).
    fn mesh(&self) -> Result<Mesh, TestCaseError> {
        let options = LoadOptions {
            format: MeshFormat::Obj,
            scale: 1.0,
            repair: RepairOptions { mode: RepairMode::Strict, min_part_faces: 1 },
            compensation: 0.7,
            split_polygons: false,
        };
        validated(&self.shape(), &options).map_err(TestCaseError::fail)
    }
}

fn triangle_mesh() -> impl Strategy<Value = Generator> {
    prop_oneof![
        3 => (1u32..=3, 5.0..150.0f64, 0.0..0.2f64, any::<u64>()).prop_map(
            |(subdivisions, radius, jitter, seed)| Generator::Icosphere {
                subdivisions,
                radius,
                jitter,
                seed,
            }
        ),
        2 => (8u32..=28, 5u32..=12, 10.0..120.0f64, 0.2..0.45f64, 0.0..0.15f64, any::<u64>())
            .prop_map(|(major, minor, radius, tube, jitter, seed)| Generator::Torus {
                major,
                minor,
                radius,
                tube,
                jitter,
                seed,
            }),
        3 => (
            (3usize..=20, 3usize..=20, 1.0..30.0f64, any::<bool>()),
            (-1.5..1.5f64, -1.5..1.5f64),
            (0.0..0.25f64, any::<u64>()),
        )
            .prop_map(|((nx, ny, cell, mixed), (saddle, dome), (jitter, seed))| {
                Generator::Grid { nx, ny, cell, mixed, saddle, dome, jitter, seed }
            }),
        1 => (0.03..1.0f64, 0.0..0.15f64, any::<u64>())
            .prop_map(|(scale, jitter, seed)| Generator::SineWave { scale, jitter, seed }),
    ]
}

/// The printable side every face fits in, with selection's slack.
fn smallest_side(mesh: &Mesh) -> f64 {
    let diameter = mesh
        .face_ids()
        .map(|f| {
            let points: Vec<DVec3> = mesh.face(f).iter().map(|&v| mesh.position(v)).collect();
            let mut d: f64 = 0.0;
            for (i, p) in points.iter().enumerate() {
                for q in &points[i + 1..] {
                    d = d.max(p.distance(*q));
                }
            }
            d
        })
        .fold(0.0, f64::max);
    ((diameter + FIT_SLACK_MM) / (1.0 - FIT_SLACK)) * 1.001 + 0.01
}

/// A printable side as a multiple of the smallest one: 1 is "just big enough for the largest
/// face", 40 more than any strip needs.
fn factor() -> impl Strategy<Value = f64> {
    prop_oneof![Just(1.0), 1.0..3.0f64, 3.0..40.0f64]
}

/// The unfold stage on strips `sets` from offset meshes `compensation` apart: the nets valid,
/// the strips' invariants kept, no connection lost, the ids kept.
fn check_unfold(
    mesh: &Mesh,
    dual: &DualGraph,
    sets: &StripSets,
    compensation: f64,
    what: &str,
) -> Result<(), TestCaseError> {
    let offsets = offset(mesh, &OffsetOptions { compensation });
    let unfolded = unfold::unfold(mesh, dual, sets, &offsets);
    prop_assert!(
        unfolded == unfold::unfold(mesh, dual, sets, &offsets),
        "{what}: unfold is not deterministic"
    );
    let after = &unfolded.strips;
    prop_assert!(invariants::hold(mesh, dual, after), "{what}: strip invariants after the cuts");
    prop_assert_eq!(
        &after.unconnected,
        &sets.unconnected,
        "{}: connections lost to the cuts ({:?})",
        what,
        &unfolded.warnings
    );
    for l in 0..2 {
        let (before, cut, nets) = (&sets.layers[l], &after.layers[l], &unfolded.nets.layers[l]);
        prop_assert_eq!(nets.len(), cut.len(), "{}: layer {}: one net per strip", what, l);
        for (k, net) in nets.iter().enumerate() {
            prop_assert!(
                unfold::invariants::net_has_no_overlap(mesh, net),
                "{what}: layer {l} net {k} overlaps itself"
            );
            prop_assert!(
                unfold::invariants::net_is_isometric(mesh, &offsets.layers[l], net, 1e-6),
                "{what}: layer {l} net {k} is distorted"
            );
        }
        // Ids: strip k keeps the root (smallest face) of the selected strip k and is part of
        // it; the parts cut off come after the layer's last strip, each inside one selected
        // strip, and together with the root part they make it up again.
        prop_assert!(cut.len() >= before.len(), "{what}: layer {l} lost strips");
        let mut made_of: Vec<Vec<u32>> = Vec::with_capacity(before.len());
        let mut strip_of = vec![usize::MAX; mesh.face_count()];
        for (k, (selected, part)) in before.iter().zip(cut).enumerate() {
            prop_assert_eq!(part.faces[0], selected.faces[0], "{}: layer {} strip {}", what, l, k);
            made_of.push(part.faces.iter().map(|f| f.0).collect());
            for f in &selected.faces {
                strip_of[f.index()] = k;
            }
        }
        for part in &cut[before.len()..] {
            let k = strip_of[part.faces[0].index()];
            prop_assert!(
                part.faces.iter().all(|f| strip_of[f.index()] == k),
                "{what}: layer {l}: a part cut off spans two strips"
            );
            made_of[k].extend(part.faces.iter().map(|f| f.0));
        }
        for (k, (selected, mut faces)) in before.iter().zip(made_of).enumerate() {
            faces.sort_unstable();
            let whole: Vec<u32> = selected.faces.iter().map(|f| f.0).collect();
            prop_assert_eq!(faces, whole, "{}: layer {} strip {}: parts", what, l, k);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn coverage_survives_thickness_compensation(
        generator in triangle_mesh(),
        (width, height) in (factor(), factor()),
        thickness in 0.1..0.7f64,
    ) {
        let mesh = generator.mesh()?;
        let dual = dual_graph(&mesh);
        let side = smallest_side(&mesh);
        let (width, height) = (width * side, height * side);
        for algorithm in [Algorithm::Auto, Algorithm::Cover] {
            let what = format!(
                "{} on {} faces, printable {width:.1} × {height:.1} mm, {thickness:.3} mm",
                algorithm.name(),
                mesh.face_count(),
            );
            let options = StripOptions::new(width, height, algorithm);
            let sets = strips::select(&mesh, &dual, &options)
                .map_err(|d| TestCaseError::fail(format!("{what}: selection failed: {d}")))?;
            check_unfold(&mesh, &dual, &sets, thickness, &what)?;
        }
    }
}

/// The issue's case: the 1380-face sine wave on A3 (420 × 297 mm, margins of 5 mm), seen to
/// lose six connections when its B strips were cut; by every algorithm that applies to it, at
/// both ends of the card range and in between.
#[test]
fn issue_11_sine_wave_on_a3_keeps_every_connection() {
    let mesh = Generator::SineWave { scale: 1.0, jitter: 0.0, seed: 0 }.mesh().unwrap();
    let dual = dual_graph(&mesh);
    for algorithm in [Algorithm::Auto, Algorithm::Cover, Algorithm::Regular] {
        let sets = strips::select(&mesh, &dual, &StripOptions::new(410.0, 287.0, algorithm))
            .unwrap_or_else(|d| panic!("{}: {d}", algorithm.name()));
        assert_eq!(sets.unconnected, [], "{}: selection folds every connection", algorithm.name());
        for thickness in [0.1, 0.38, 0.7] {
            let what = format!("sine wave on A3, {}, {thickness} mm", algorithm.name());
            check_unfold(&mesh, &dual, &sets, thickness, &what).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

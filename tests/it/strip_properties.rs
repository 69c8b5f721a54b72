//! Property tests of strip selection on random meshes and sheets: for every algorithm (`auto`,
//! `paper`, `cover`) and shape (`chain`, `tree`), the strip sets' invariants are recomputed here
//! from the strips themselves, the selection's own flat layout is checked at zero thickness
//! (no overlap, fits the printable area), and the whole build with the card's thickness is
//! checked by `verify::check_layout`.
//!
//! Meshes go through the load stage (OBJ text), so every generated mesh is validated as a real
//! input would be. The random seed is fixed and failures are not persisted, so CI runs the same
//! cases every time.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

use twofold::cache::Cache;
use twofold::geom::{Bounds, DVec2, DVec3, convex_hull, fit_rotation_any_angle, net_faces_overlap};
use twofold::manifest::{MeshFormat, ModelSpec, Project, StripChoice};
use twofold::mesh::Mesh;
use twofold::pipeline;
use twofold::shapes;
use twofold::stage::dual::{ConnectionId, DualGraph, dual_graph};
use twofold::stage::load::LoadOptions;
use twofold::stage::offset::{OffsetOptions, offset};
use twofold::stage::strips::{
    self, Algorithm, FIT_SLACK, FIT_SLACK_MM, Shape, Strip, StripOptions, StripSets, invariants,
};
use twofold::stage::unfold::{self, Net};

use crate::common::{self, jittered, lifted_grid, mix, validated};

/// Cases per test function (four functions; each case runs six selections, unfolds each twice
/// and builds one). About ten seconds in all on two cores.
const CASES: u32 = 32;

fn config() -> Config {
    Config {
        cases: CASES,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x2f01_d5e1),
        failure_persistence: None,
        // A failing case still shrinks, but a CI run cannot spend an hour doing it.
        max_shrink_iters: 512,
        ..Config::default()
    }
}

/// How a triangulated grid splits its quads.
#[derive(Clone, Copy, Debug)]
enum Diagonals {
    /// Every quad along the same diagonal (valence 6 inside).
    Same,
    /// Alternating like a chessboard (valences 4 and 8).
    Chessboard,
    /// Chosen per quad from a seed.
    Random(u64),
}

/// The parameters of one random mesh, printed when a property fails.
#[derive(Clone, Debug)]
enum Generator {
    /// `nx` × `ny` quads of `cell` mm centred at the origin, each split in two triangles, lifted
    /// to z = (saddle·(x² − y²) + dome·(x² + y²)) / half-extent, the quads of `hole`
    /// (columns i0..=i1, rows j0..=j1) removed, every vertex jittered by `jitter` × `cell`.
    TriangleGrid {
        nx: usize,
        ny: usize,
        cell: f64,
        diagonals: Diagonals,
        saddle: f64,
        dome: f64,
        hole: Option<[usize; 4]>,
        jitter: f64,
        seed: u64,
    },
    /// `shapes::hypar_triangular(rows)`, jittered by `jitter` × its mean edge.
    Hypar { rows: usize, jitter: f64, seed: u64 },
    /// `shapes::sine_wave()` (1380 faces), jittered by `jitter` × its mean edge.
    SineWave { jitter: f64, seed: u64 },
    /// `shapes::icosphere`, jittered by `jitter` × its mean edge.
    Icosphere { subdivisions: u32, radius: f64, jitter: f64, seed: u64 },
    /// `shapes::torus` with tube radius `tube` × `radius`, jittered by `jitter` × its mean edge.
    Torus { major: u32, minor: u32, radius: f64, tube: f64, jitter: f64, seed: u64 },
    /// `shapes::quad_grid`: flat squares.
    QuadGrid { nx: usize, ny: usize, cell: f64 },
    /// `shapes::cube`.
    Cube { size: f64 },
}

impl Generator {
    fn shape(&self) -> shapes::MeshData {
        match *self {
            Generator::TriangleGrid {
                nx,
                ny,
                cell,
                diagonals,
                saddle,
                dome,
                hole,
                jitter,
                seed,
            } => {
                let keep = |i, j| {
                    hole.is_none_or(|[i0, i1, j0, j1]: [usize; 4]| {
                        !((i0..=i1).contains(&i) && (j0..=j1).contains(&j))
                    })
                };
                let other = |k: usize, i: usize, j: usize| match diagonals {
                    Diagonals::Same => false,
                    Diagonals::Chessboard => (i + j) % 2 == 1,
                    Diagonals::Random(s) => mix(s ^ k as u64) & 1 == 1,
                };
                let grid = lifted_grid((nx, ny, cell), (saddle, dome), keep, other);
                shapes::jitter(&grid, jitter * cell, seed)
            }
            Generator::Hypar { rows, jitter, seed } => {
                jittered(&shapes::hypar_triangular(rows), jitter, seed)
            }
            Generator::SineWave { jitter, seed } => jittered(&shapes::sine_wave(), jitter, seed),
            Generator::Icosphere { subdivisions, radius, jitter, seed } => {
                jittered(&shapes::icosphere(subdivisions, radius), jitter, seed)
            }
            Generator::Torus { major, minor, radius, tube, jitter, seed } => {
                jittered(&shapes::torus(major, minor, radius, tube * radius), jitter, seed)
            }
            Generator::QuadGrid { nx, ny, cell } => shapes::quad_grid(nx, ny, cell),
            Generator::Cube { size } => shapes::cube(size),
        }
    }

    /// The mesh as the load stage validates it (unused vertices dropped, closed parts turned
    /// outwards).
    fn mesh(&self) -> Result<Mesh, TestCaseError> {
        let options = LoadOptions {
            format: MeshFormat::Obj,
            scale: 1.0,
            repair: twofold::manifest::RepairOptions::default(),
            compensation: 0.0,
            split_polygons: false,
        };
        validated(&self.shape(), &options).map_err(TestCaseError::fail)
    }
}

fn diagonals() -> impl Strategy<Value = Diagonals> {
    prop_oneof![
        Just(Diagonals::Same),
        Just(Diagonals::Chessboard),
        any::<u64>().prop_map(Diagonals::Random),
    ]
}

/// Open triangle meshes: random grids mostly, sometimes the paper's hypar and sine wave.
fn open_triangle_mesh() -> impl Strategy<Value = Generator> {
    prop_oneof![
        6 => triangle_grid(),
        2 => (1usize..=10, 0.0..0.15f64, any::<u64>())
            .prop_map(|(half, jitter, seed)| Generator::Hypar { rows: 2 * half, jitter, seed }),
        1 => (0.0..0.15f64, any::<u64>())
            .prop_map(|(jitter, seed)| Generator::SineWave { jitter, seed }),
    ]
}

fn triangle_grid() -> impl Strategy<Value = Generator> {
    (3usize..=14, 3usize..=14)
        .prop_flat_map(|(nx, ny)| {
            (
                (Just(nx), Just(ny), 2.0..40.0f64, diagonals()),
                (-1.5..1.5f64, -1.5..1.5f64),
                prop::option::of((0..nx, 0..nx, 0..ny, 0..ny)),
                (0.0..0.25f64, any::<u64>()),
            )
        })
        .prop_map(|((nx, ny, cell, diagonals), (saddle, dome), hole, (jitter, seed))| {
            let hole = hole.map(|(a, b, c, d)| [a.min(b), a.max(b), c.min(d), c.max(d)]);
            Generator::TriangleGrid { nx, ny, cell, diagonals, saddle, dome, hole, jitter, seed }
        })
        .prop_filter("the hole leaves some faces", |g| match g {
            Generator::TriangleGrid { nx, ny, hole: Some([i0, i1, j0, j1]), .. } => {
                !(*i0 == 0 && *i1 == nx - 1 && *j0 == 0 && *j1 == ny - 1)
            }
            _ => true,
        })
}

fn icosphere() -> impl Strategy<Value = Generator> {
    (1u32..=2, 20.0..150.0f64, 0.0..0.15f64, any::<u64>()).prop_map(
        |(subdivisions, radius, jitter, seed)| Generator::Icosphere {
            subdivisions,
            radius,
            jitter,
            seed,
        },
    )
}

fn torus() -> impl Strategy<Value = Generator> {
    (6u32..=24, 4u32..=12, 40.0..120.0f64, 0.2..0.45f64, 0.0..0.1f64, any::<u64>()).prop_map(
        |(major, minor, radius, tube, jitter, seed)| Generator::Torus {
            major,
            minor,
            radius,
            tube,
            jitter,
            seed,
        },
    )
}

fn quad_mesh() -> impl Strategy<Value = Generator> {
    prop_oneof![
        3 => (2usize..=12, 2usize..=12, 5.0..40.0f64)
            .prop_map(|(nx, ny, cell)| Generator::QuadGrid { nx, ny, cell }),
        1 => (10.0..100.0f64).prop_map(|size| Generator::Cube { size }),
    ]
}

/// The printable area as multiples of the smallest one every face fits: 1 is "just big enough
/// for the largest face", 40 is far more than any strip needs.
#[derive(Clone, Copy, Debug)]
struct Sheet {
    width: f64,
    height: f64,
}

fn factor() -> impl Strategy<Value = f64> {
    prop_oneof![Just(1.0), 1.0..3.0f64, 3.0..40.0f64]
}

fn sheet() -> impl Strategy<Value = Sheet> {
    (factor(), factor()).prop_map(|(width, height)| Sheet { width, height })
}

/// The printable side every face fits in, with selection's slack: a face of diameter d fits a
/// d × d box in any orientation.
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

/// A laser project whose printable area is `sheet` times the smallest side.
fn project_for(mesh: &Mesh, sheet: Sheet) -> Project {
    let side = smallest_side(mesh);
    let margin = common::project(0.0, 0.0).paper.margin;
    common::project(sheet.width * side + 2.0 * margin, sheet.height * side + 2.0 * margin)
}

/// The printable area as the pipeline computes it.
fn printable(project: &Project) -> (f64, f64) {
    let paper = &project.paper;
    (paper.sheet.width - 2.0 * paper.margin, paper.sheet.height - 2.0 * paper.margin)
}

/// Union–find root with path halving.
fn root(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// Whether no face of the strip has more than two folds.
fn chain(dual: &DualGraph, strip: &Strip) -> bool {
    let mut degree = std::collections::BTreeMap::new();
    for &c in &strip.folds {
        for f in dual.connection(c).faces {
            *degree.entry(f).or_insert(0) += 1;
        }
    }
    degree.values().all(|&d| d <= 2)
}

/// Every face in exactly one strip per layer; each strip's folds a spanning tree of its faces;
/// the unconnected connections exactly those neither layer folds; the figures those counts.
/// Recomputed here, then compared with the crate's own predicates.
fn check_strip_sets(
    mesh: &Mesh,
    dual: &DualGraph,
    sets: &StripSets,
    what: &str,
) -> Result<(), TestCaseError> {
    let faces = mesh.face_count();
    let n = dual.connections.len();
    let mut folded = vec![false; n];
    for (l, strips) in sets.layers.iter().enumerate() {
        let mut strip_of = vec![None; faces];
        for (k, strip) in strips.iter().enumerate() {
            prop_assert!(!strip.faces.is_empty(), "{what}: layer {l} strip {k} is empty");
            for f in &strip.faces {
                prop_assert!(f.index() < faces, "{what}: face {} out of range", f.0);
                prop_assert!(
                    strip_of[f.index()].is_none(),
                    "{what}: layer {l}: face {} in two strips",
                    f.0
                );
                strip_of[f.index()] = Some(k);
            }
        }
        if let Some(f) = strip_of.iter().position(Option::is_none) {
            prop_assert!(false, "{what}: layer {l}: face {f} in no strip");
        }
        let mut parent: Vec<usize> = (0..faces).collect();
        let mut in_layer = vec![false; n];
        for (k, strip) in strips.iter().enumerate() {
            prop_assert_eq!(
                strip.folds.len() + 1,
                strip.faces.len(),
                "{}: layer {} strip {}: folds do not make a tree",
                what,
                l,
                k
            );
            for &c in &strip.folds {
                prop_assert!(c.index() < n, "{what}: connection {} out of range", c.0);
                prop_assert!(!in_layer[c.index()], "{what}: layer {l} folds {} twice", c.0);
                in_layer[c.index()] = true;
                let [f, g] = dual.connection(c).faces;
                prop_assert!(
                    strip_of[f.index()] == Some(k) && strip_of[g.index()] == Some(k),
                    "{what}: layer {l} strip {k}: fold {} leaves the strip",
                    c.0
                );
                let (rf, rg) = (root(&mut parent, f.index()), root(&mut parent, g.index()));
                prop_assert!(rf != rg, "{what}: layer {l} strip {k}: folds close a cycle");
                parent[rf.max(rg)] = rf.min(rg);
            }
        }
        for (c, &here) in in_layer.iter().enumerate() {
            folded[c] |= here;
        }
    }
    let unconnected: Vec<ConnectionId> =
        (0..n).filter(|&c| !folded[c]).map(|c| ConnectionId(c as u32)).collect();
    prop_assert_eq!(&sets.unconnected, &unconnected, "{}: unconnected connections", what);

    let figures = sets.figures(dual);
    let coverage = if n == 0 { 1.0 } else { (n - unconnected.len()) as f64 / n as f64 };
    prop_assert_eq!(figures.unconnected, unconnected.len(), "{}: unconnected figure", what);
    prop_assert!(
        (figures.coverage - coverage).abs() <= 1e-12,
        "{what}: coverage figure {} but {coverage} recomputed",
        figures.coverage
    );
    prop_assert_eq!(figures.strips, [sets.layers[0].len(), sets.layers[1].len()]);
    let longest = |l: usize| sets.layers[l].iter().map(|s| s.faces.len()).max().unwrap_or(0);
    prop_assert_eq!(figures.longest, [longest(0), longest(1)], "{}: longest strips", what);
    let all: Vec<&Strip> = sets.layers.iter().flatten().collect();
    let chains = all.iter().filter(|s| chain(dual, s)).count();
    let share = if all.is_empty() { 1.0 } else { chains as f64 / all.len() as f64 };
    prop_assert!((figures.chains - share).abs() <= 1e-12, "{what}: chains figure");

    prop_assert!(invariants::every_face_in_one_strip(mesh, sets), "{what}: crate says faces");
    prop_assert!(invariants::strips_are_trees(mesh, dual, sets), "{what}: crate says trees");
    prop_assert!(invariants::coverage_is_accounted(dual, sets), "{what}: crate says coverage");
    Ok(())
}

/// No two faces of a net overlap (every pair, exact predicates), every face keeps its shape,
/// and the whole net fits the printable area in some orientation.
fn check_net(
    mesh: &Mesh,
    points: &[DVec3],
    net: &Net,
    (width, height): (f64, f64),
    what: &str,
) -> Result<(), TestCaseError> {
    let boxes: Vec<Bounds> =
        net.faces.iter().map(|f| Bounds::of(f.points.iter().copied())).collect();
    for i in 0..net.faces.len() {
        for j in i + 1..net.faces.len() {
            let (a, b) = (&boxes[i], &boxes[j]);
            if a.max.x < b.min.x || b.max.x < a.min.x || a.max.y < b.min.y || b.max.y < a.min.y {
                continue;
            }
            let (fi, fj) = (net.faces[i].face, net.faces[j].face);
            let share = mesh.face(fi).iter().any(|v| mesh.face(fj).contains(v));
            prop_assert!(
                !net_faces_overlap(&net.faces[i].points, &net.faces[j].points, share),
                "{what}: faces {} and {} overlap in the net",
                fi.0,
                fj.0
            );
        }
    }
    prop_assert!(
        unfold::invariants::net_is_isometric(mesh, points, net, 1e-6),
        "{what}: a net face is distorted"
    );
    let all: Vec<DVec2> = net.faces.iter().flat_map(|f| f.points.iter().copied()).collect();
    let size = Bounds::of(all.iter().copied()).size();
    prop_assert!(
        fit_rotation_any_angle(&convex_hull(&all), width, height).is_some(),
        "{what}: a net of {} faces ({:.1} × {:.1} mm) does not fit {width:.1} × {height:.1} mm",
        net.faces.len(),
        size.x,
        size.y
    );
    Ok(())
}

/// The strips unfolded by the unfold stage from offset meshes `compensation` apart: every net
/// free of overlap and fitting the sheet. At zero thickness (the geometry the selection itself
/// checked) the stage must not have had to cut any strip; with a thickness it may cut, and the
/// strips it returns keep their invariants.
fn check_nets(
    mesh: &Mesh,
    dual: &DualGraph,
    sets: &StripSets,
    compensation: f64,
    area: (f64, f64),
    what: &str,
) -> Result<(), TestCaseError> {
    let what = format!("{what}, nets {compensation} mm apart");
    let offsets = offset(mesh, &OffsetOptions { compensation });
    let unfolded = unfold::unfold(mesh, dual, sets, &offsets);
    if compensation == 0.0 {
        prop_assert!(
            unfolded.strips.layers == sets.layers,
            "{what}: the unfold stage cut strips: {:?}",
            unfolded.warnings
        );
    } else {
        check_strip_sets(mesh, dual, &unfolded.strips, &what)?;
    }
    for (l, nets) in unfolded.nets.layers.iter().enumerate() {
        prop_assert_eq!(
            nets.len(),
            unfolded.strips.layers[l].len(),
            "{}: one net per strip",
            &what
        );
        for (k, net) in nets.iter().enumerate() {
            check_net(mesh, &offsets.layers[l], net, area, &format!("{what}, layer {l} net {k}"))?;
        }
    }
    Ok(())
}

/// The whole build with the card's thickness: it must succeed (nesting fails on a strip that
/// does not fit, and `finish` fails on any problem `verify` finds in the written layout), the
/// layout must verify, and the strips after the unfold stage's cuts keep their invariants.
/// Rendering every sheet makes this the slow part, so each case builds one of its selections.
fn check_build(
    project: &Project,
    mesh: &Mesh,
    choice: StripChoice,
    what: &str,
) -> Result<(), TestCaseError> {
    let mut project = project.clone();
    project.models = vec![ModelSpec {
        name: "model".into(),
        mesh: "model.obj".into(),
        mesh_display: "model.obj".into(),
        format: MeshFormat::Obj,
        scale: 1.0,
        seed_face: None,
        strips: choice,
        repair: twofold::manifest::RepairOptions::default(),
    }];
    let quiet = |_: &str| {};
    let (model, warnings) =
        pipeline::model_stages(&project, &project.models[0], mesh.clone(), &quiet)
            .map_err(|e| TestCaseError::fail(format!("{what}: model stages failed: {e:?}")))?;
    check_strip_sets(&model.mesh, &model.dual, &model.strips, &format!("{what}, after the nets"))?;
    let build = pipeline::finish(&project, vec![model], warnings, &Cache::disabled(), &quiet)
        .map_err(|e| TestCaseError::fail(format!("{what}: build failed: {e:?}")))?;
    let problems = twofold::verify::check_layout(&build.layout(), project.paper.spacing);
    prop_assert!(problems.is_empty(), "{what}: layout problems: {problems:?}");
    Ok(())
}

/// The algorithms and shapes every case runs, in order (chains first: trees are compared with
/// them).
const CHOICES: [(Algorithm, Shape); 6] = [
    (Algorithm::Auto, Shape::Chain),
    (Algorithm::Paper, Shape::Chain),
    (Algorithm::Cover, Shape::Chain),
    (Algorithm::Auto, Shape::Tree),
    (Algorithm::Paper, Shape::Tree),
    (Algorithm::Cover, Shape::Tree),
];

/// Every property, for every algorithm and shape, on one mesh and sheet; the whole build for
/// the choice `built` (an index into [`CHOICES`]).
fn check(generator: &Generator, sheet: Sheet, built: usize) -> Result<(), TestCaseError> {
    let mesh = generator.mesh()?;
    let dual = dual_graph(&mesh);
    let project = project_for(&mesh, sheet);
    let area = printable(&project);
    let triangles = mesh.face_ids().all(|f| mesh.face(f).len() == 3);
    let mut chains_of: Vec<(Algorithm, StripSets)> = Vec::new();
    for (index, &(algorithm, shape)) in CHOICES.iter().enumerate() {
        let what = format!(
            "{} / {} on {} faces, printable {:.1} × {:.1} mm",
            algorithm.name(),
            shape.name(),
            mesh.face_count(),
            area.0,
            area.1
        );
        let mut options = StripOptions::new(area.0, area.1, algorithm);
        options.shape = shape;
        let sets = strips::select(&mesh, &dual, &options)
            .map_err(|d| TestCaseError::fail(format!("{what}: selection failed: {d}")))?;

        check_strip_sets(&mesh, &dual, &sets, &what)?;
        prop_assert!(sets.algorithm != Algorithm::Auto, "{what}: reports `auto` as used");
        if algorithm != Algorithm::Auto {
            prop_assert_eq!(sets.algorithm, algorithm, "{}: algorithm used", &what);
        }
        let chosen = sets.figures(&dual);
        prop_assert!(
            sets.trials.iter().any(|t| t.algorithm == sets.algorithm && t.figures == chosen),
            "{what}: the chosen selection is not among the trials"
        );

        // Chains: `cover` promises them on any mesh. `auto` ranks coverage before
        // branching, so it is held to chains on triangle meshes only, where two layers of
        // chains can always fold every connection.
        let promised = shape == Shape::Chain
            && (algorithm == Algorithm::Cover || (algorithm == Algorithm::Auto && triangles));
        if promised {
            let branching = sets.layers.iter().flatten().filter(|s| !chain(&dual, s)).count();
            prop_assert_eq!(branching, 0, "{}: strips that branch", &what);
            prop_assert!(invariants::strips_are_chains(&dual, &sets), "{what}: crate says");
        }

        // Trees never do worse than the chains the same algorithm selects: no more
        // unconnected, and at equal coverage no more strips (they add folds to the chains, or
        // replace them by two forests of more folds).
        match shape {
            Shape::Chain => chains_of.push((algorithm, sets.clone())),
            Shape::Tree if algorithm != Algorithm::Auto => {
                let (_, chains) = chains_of
                    .iter()
                    .find(|(a, _)| *a == algorithm)
                    .expect("chains run before trees");
                let total = |s: &StripSets| s.layers[0].len() + s.layers[1].len();
                let (before, after) = (chains.unconnected.len(), sets.unconnected.len());
                prop_assert!(after <= before, "{what}: {after} unconnected, chains {before}");
                if after == before {
                    prop_assert!(total(&sets) <= total(chains), "{what}: more strips than chains");
                }
            }
            Shape::Tree => {}
        }

        check_nets(&mesh, &dual, &sets, 0.0, area, &what)?;
        check_nets(&mesh, &dual, &sets, project.paper.compensation, area, &what)?;
        if index == built {
            let choice = StripChoice { algorithm, shape, ..StripChoice::default() };
            check_build(&project, &mesh, choice, &what)?;
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn strips_of_open_triangle_meshes_hold_their_invariants(
        g in open_triangle_mesh(),
        sheet in sheet(),
        built in 0..CHOICES.len(),
    ) {
        check(&g, sheet, built)?;
    }

    #[test]
    fn strips_of_icospheres_hold_their_invariants(
        g in icosphere(),
        sheet in sheet(),
        built in 0..CHOICES.len(),
    ) {
        check(&g, sheet, built)?;
    }

    #[test]
    fn strips_of_tori_hold_their_invariants(
        g in torus(),
        sheet in sheet(),
        built in 0..CHOICES.len(),
    ) {
        check(&g, sheet, built)?;
    }

    #[test]
    fn strips_of_quad_meshes_hold_their_invariants(
        g in quad_mesh(),
        sheet in sheet(),
        built in 0..CHOICES.len(),
    ) {
        check(&g, sheet, built)?;
    }
}

//! Tests of the unfold stage's cuts: a strip whose net overlaps itself is cut where the other
//! layer folds (hand-made fans around a saddle vertex), a connection is lost only where no
//! such cut exists, and, on random meshes unfolded from positions moved far more than any
//! thickness offset moves them, every net is valid, the ids follow their rule and every lost
//! connection was forced.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

use super::*;
use crate::shapes::{self, MeshData};
use crate::stage::dual::dual_graph;
use crate::stage::offset::{OffsetOptions, offset};
use crate::stage::strips::{Algorithm, StripOptions, invariants as strip_invariants, select};

/// Six triangles around a vertex at the origin, their ring of radius 10 mm at heights `rise`
/// (alternately up and down make a saddle, whose angles at the centre add up to more than
/// 360°; all down a cone, less).
fn fan(rise: [f64; 6]) -> Mesh {
    let half = 0.75_f64.sqrt();
    let ring = [(1.0, 0.0), (0.5, half), (-0.5, half), (-1.0, 0.0), (-0.5, -half), (0.5, -half)];
    let ring = ring.iter().zip(rise).map(|(&(x, y), z)| DVec3::new(10.0 * x, 10.0 * y, z));
    let vertices: Vec<DVec3> = std::iter::once(DVec3::ZERO).chain(ring).collect();
    let faces: Vec<Vec<u32>> = (0..6).map(|k| vec![0, 1 + k, 1 + (k + 1) % 6]).collect();
    MeshData { vertices, faces }.to_mesh()
}

/// The connection between faces `f` and `g`.
fn between(dual: &DualGraph, f: u32, g: u32) -> ConnectionId {
    let (f, g) = (FaceId(f.min(g)), FaceId(f.max(g)));
    let found = dual.connections_of(f).iter().find(|&&c| dual.connection(c).faces == [f, g]);
    *found.expect("the faces are neighbours")
}

/// A strip of the faces `faces` folded along the connections between consecutive ones.
fn chain(dual: &DualGraph, faces: &[u32]) -> Strip {
    let mut folds: Vec<ConnectionId> =
        faces.windows(2).map(|w| between(dual, w[0], w[1])).collect();
    folds.sort_unstable();
    let mut faces: Vec<FaceId> = faces.iter().map(|&f| FaceId(f)).collect();
    faces.sort_unstable();
    Strip { faces, folds }
}

/// Strip sets with these layers (selection's other fields as it left them), every connection
/// folded by one of them.
fn strip_sets(mesh: &Mesh, dual: &DualGraph, layers: [Vec<Strip>; 2]) -> StripSets {
    let options = StripOptions::new(400.0, 400.0, Algorithm::Cover);
    let mut sets = select(mesh, dual, &options).expect("the fan fits");
    sets.layers = layers;
    sets.unconnected = Vec::new();
    sets.warnings = Vec::new();
    assert!(strip_invariants::hold(mesh, dual, &sets), "the fixture's strips are valid");
    sets
}

/// Layer A folds a saddle's fan into one chain from face 0 round to face 5, whose net overlaps
/// face 0 with face 5 (the centre's angles add up to 407°); layer B pairs faces (5, 0) and
/// those of `b_pairs`, the others alone.
fn fan_unfolded(b_pairs: &[[u32; 2]]) -> (Mesh, DualGraph, StripSets, Unfolded) {
    let mesh = fan([3.0, -3.0, 3.0, -3.0, 3.0, -3.0]);
    let dual = dual_graph(&mesh);
    let a = vec![chain(&dual, &[0, 1, 2, 3, 4, 5])];
    let mut b = vec![chain(&dual, &[0, 5])];
    let paired: Vec<u32> = b_pairs.iter().flatten().copied().collect();
    b.extend(b_pairs.iter().map(|pair| chain(&dual, pair)));
    b.extend((1..5).filter(|f| !paired.contains(f)).map(|f| chain(&dual, &[f])));
    let sets = strip_sets(&mesh, &dual, [a, b]);
    let offsets = offset(&mesh, &OffsetOptions { compensation: 0.38 });
    let unfolded = unfold(&mesh, &dual, &sets, &offsets);
    (mesh, dual, sets, unfolded)
}

#[test]
fn an_overlapping_strip_is_cut_where_the_other_layer_folds() {
    // B folds (1, 2) and (3, 4) on the path from face 5 back to face 0: the cut takes the one
    // nearer face 5, so A keeps four faces and loses nothing. Cutting at face 5 itself, where
    // only A folds, would lose the connection (4, 5).
    let (mesh, dual, sets, unfolded) = fan_unfolded(&[[1, 2], [3, 4]]);
    assert_eq!(unfolded.strips.layers[0], vec![chain(&dual, &[0, 1, 2, 3]), chain(&dual, &[4, 5])]);
    assert_eq!(unfolded.strips.layers[1], sets.layers[1], "B needed no cut");
    assert!(unfolded.strips.unconnected.is_empty(), "{:?}", unfolded.strips.warnings);
    assert_eq!(unfolded.warnings.len(), 1, "{:?}", unfolded.warnings);
    assert!(unfolded.warnings[0].message.contains("strip A1"), "{:?}", unfolded.warnings);
    assert!(unfolded.strips.warnings.is_empty(), "{:?}", unfolded.strips.warnings);
    for net in unfolded.nets.layers.iter().flatten() {
        assert!(invariants::net_has_no_overlap(&mesh, net));
    }
}

#[test]
fn a_connection_is_lost_only_where_no_cut_keeps_it() {
    // B folds none of the chain's connections: one of them must go, and it is reported.
    let (mesh, dual, _, unfolded) = fan_unfolded(&[]);
    assert_eq!(unfolded.strips.layers[0], vec![chain(&dual, &[0, 1, 2, 3, 4]), chain(&dual, &[5])]);
    assert_eq!(unfolded.strips.unconnected, vec![between(&dual, 4, 5)]);
    let lost = unfolded.strips.warnings.iter().map(|d| d.message.as_str()).collect::<Vec<_>>();
    assert_eq!(lost, ["1 more connections are folded in neither layer after those cuts"]);
    assert!(strip_invariants::hold(&mesh, &dual, &unfolded.strips));
}

#[test]
fn a_fan_that_fits_is_not_cut() {
    // The same chain round a cone's tip (angles adding up to 348°) is one net.
    let mesh = fan([-2.0; 6]);
    let dual = dual_graph(&mesh);
    let a = vec![chain(&dual, &[0, 1, 2, 3, 4, 5])];
    let b = [[0, 5], [1, 2], [3, 4]].iter().map(|pair| chain(&dual, pair)).collect();
    let sets = strip_sets(&mesh, &dual, [a, b]);
    let offsets = offset(&mesh, &OffsetOptions { compensation: 0.38 });
    let unfolded = unfold(&mesh, &dual, &sets, &offsets);
    assert_eq!(unfolded.strips.layers, sets.layers);
    assert!(unfolded.warnings.is_empty(), "{:?}", unfolded.warnings);
}

/// A random closed or open triangle mesh, jittered by `jitter` × its mean edge.
#[derive(Clone, Debug)]
enum Generator {
    Icosphere { subdivisions: u32, radius: f64 },
    Torus { major: u32, minor: u32, radius: f64 },
    Hypar { rows: usize },
}

fn generator() -> impl Strategy<Value = Generator> {
    prop_oneof![
        (1u32..=3, 20.0..100.0f64)
            .prop_map(|(subdivisions, radius)| Generator::Icosphere { subdivisions, radius }),
        (8u32..=16, 5u32..=8, 40.0..100.0f64).prop_map(|(major, minor, radius)| Generator::Torus {
            major,
            minor,
            radius
        }),
        (2usize..=6).prop_map(|half| Generator::Hypar { rows: 2 * half }),
    ]
}

fn shape(generator: &Generator) -> MeshData {
    match *generator {
        Generator::Icosphere { subdivisions, radius } => shapes::icosphere(subdivisions, radius),
        Generator::Torus { major, minor, radius } => {
            shapes::torus(major, minor, radius, 0.35 * radius)
        }
        Generator::Hypar { rows } => shapes::hypar_triangular(rows),
    }
}

/// Layer `l`'s positions: the mesh's vertices moved by up to `amplitude` mm, far more than a
/// thickness offset moves them, so that strips selected on the mesh do overlap.
fn moved(mesh: &Mesh, amplitude: f64, seed: u64) -> Vec<DVec3> {
    let shape = MeshData { vertices: mesh.vertices().to_vec(), faces: Vec::new() };
    shapes::jitter(&shape, amplitude, seed).vertices
}

/// Whether the loss of connection `c` was forced in `layer`: the layer's selected strip that
/// folded `c` has two faces overlapping in its net (unfolded as the stage first unfolds it) and
/// every connection on the tree path between them is folded by this layer alone
/// (`other_folds`: the other layer's folds in the end).
fn loss_was_forced(
    mesh: &Mesh,
    dual: &DualGraph,
    sets: &StripSets,
    offsets: &OffsetMeshes,
    layer: Layer,
    other_folds: &[bool],
    c: ConnectionId,
) -> bool {
    let selected = &sets.layers[layer.index()];
    let Some(strip) = selected.iter().find(|s| s.folds.binary_search(&c).is_ok()) else {
        return false;
    };
    let mut fold_neighbours: Vec<Vec<ConnectionId>> = vec![Vec::new(); mesh.face_count()];
    for &d in selected.iter().flat_map(|s| &s.folds) {
        let [f, g] = dual.connection(d).faces;
        fold_neighbours[f.index()].push(d);
        fold_neighbours[g.index()].push(d);
    }
    let points = &offsets.layers[layer.index()];
    let (net, parents) = unfold_strip(mesh, dual, points, strip, &fold_neighbours);
    let up = |s: usize| parents[s].expect("only the root has no parent");
    let depth = |mut s: usize| {
        let mut d = 0;
        while s != 0 {
            s = up(s).0;
            d += 1;
        }
        d
    };
    overlaps(mesh, &net).into_iter().any(|(mut a, mut b)| {
        let mut path = Vec::new();
        let (mut da, mut db) = (depth(a), depth(b));
        while a != b {
            let (s, d) = if da >= db { (&mut a, &mut da) } else { (&mut b, &mut db) };
            let (parent, fold) = up(*s);
            path.push(fold);
            *s = parent;
            *d -= 1;
        }
        path.contains(&c) && path.iter().all(|d| !other_folds[d.index()])
    })
}

fn config() -> Config {
    Config {
        cases: 64,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x0f01_d0ff),
        failure_persistence: None,
        max_shrink_iters: 128,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn cuts_keep_coverage_and_ids_on_strongly_moved_meshes(
        generator in generator(),
        jitter in 0.0..0.15f64,
        seed in any::<u64>(),
        sheet in 0.4..3.0f64,
        moves in 0.05..0.35f64,
        cover in any::<bool>(),
    ) {
        let shape = shape(&generator);
        let mesh = shapes::jitter(&shape, jitter * shape.to_mesh().average_edge_length(), seed)
            .to_mesh();
        let dual = dual_graph(&mesh);
        let edge = mesh.average_edge_length();
        let extent = Bounds::of(mesh.vertices().iter().map(|v| v.truncate())).size().length();
        let side = (sheet * extent).max(4.0 * edge + 2.0);
        let algorithm = if cover { Algorithm::Cover } else { Algorithm::Auto };
        let sets = select(&mesh, &dual, &StripOptions::new(side, side, algorithm))
            .map_err(|d| TestCaseError::fail(format!("selection failed: {d}")))?;
        let mut offsets = offset(&mesh, &OffsetOptions { compensation: 0.38 });
        offsets.layers = [moved(&mesh, moves * edge, seed ^ 1), moved(&mesh, moves * edge, seed ^ 2)];
        let unfolded = unfold(&mesh, &dual, &sets, &offsets);
        prop_assert!(unfolded == unfold(&mesh, &dual, &sets, &offsets), "deterministic");
        let after = &unfolded.strips;
        prop_assert!(strip_invariants::hold(&mesh, &dual, after));

        let mut folds = [vec![false; dual.connections.len()], vec![false; dual.connections.len()]];
        for (l, strips) in after.layers.iter().enumerate() {
            for &c in strips.iter().flat_map(|s| &s.folds) {
                folds[l][c.index()] = true;
            }
        }
        for layer in Layer::BOTH {
            let l = layer.index();
            let (before, cut) = (&sets.layers[l], &after.layers[l]);
            let nets = &unfolded.nets.layers[l];
            prop_assert_eq!(nets.len(), cut.len());
            for net in nets {
                prop_assert!(invariants::net_has_no_overlap(&mesh, net));
                prop_assert!(invariants::net_is_isometric(&mesh, &offsets.layers[l], net, 1e-6));
            }
            // Ids: strip k keeps the smallest face of the selected strip k and lies inside it;
            // the parts cut off follow, each inside one selected strip.
            prop_assert!(cut.len() >= before.len());
            let mut strip_of = vec![usize::MAX; mesh.face_count()];
            for (k, (selected, part)) in before.iter().zip(cut).enumerate() {
                prop_assert_eq!(part.faces[0], selected.faces[0]);
                prop_assert!(part.faces.iter().all(|f| selected.faces.binary_search(f).is_ok()));
                selected.faces.iter().for_each(|f| strip_of[f.index()] = k);
            }
            for part in &cut[before.len()..] {
                let k = strip_of[part.faces[0].index()];
                prop_assert!(part.faces.iter().all(|f| strip_of[f.index()] == k));
            }
        }
        // Every connection lost was forced in a layer that folded it.
        for &c in after.unconnected.iter().filter(|c| !sets.unconnected.contains(c)) {
            let forced = Layer::BOTH.into_iter().any(|layer| {
                let other = &folds[1 - layer.index()];
                loss_was_forced(&mesh, &dual, &sets, &offsets, layer, other, c)
            });
            prop_assert!(forced, "connection {} was lost without need", c.0);
        }
    }
}

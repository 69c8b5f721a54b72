//! The assembly plan (`stage::assembly`) on procedural shapes run through the whole pipeline:
//! zigzag and pairs order, checked against the strips themselves rather than against the plan's
//! own `onto` lists (every step glued onto pieces already placed, every strip once, layers
//! alternating in zigzag order, pairs sharing faces).

use std::collections::{BTreeMap, BTreeSet};

use twofold::geom::DVec3;
use twofold::manifest::AssemblyOrder;
use twofold::pipeline::{Build, ModelBuild};
use twofold::shapes::{self, MeshData};
use twofold::stage::Layer;
use twofold::stage::assembly::{self, ModelAssembly, Order, Piece, steps_place_every_strip_once};

use crate::common::{build_shapes, project};

/// The shapes the tests run on, with a sheet that fits them.
fn cases() -> Vec<(&'static str, MeshData, [f64; 2])> {
    vec![
        ("hypar", shapes::hypar_triangular(10), [420.0, 297.0]),
        ("wave", shapes::sine_wave(), [812.0, 508.0]),
        ("sphere", shapes::icosphere(2, 100.0), [420.0, 297.0]),
        ("torus", shapes::torus(32, 12, 90.0, 30.0), [420.0, 297.0]),
    ]
}

/// One build per shape (zigzag, the default), and that model's plan in both orders.
fn plans() -> Vec<(&'static str, Build, [ModelAssembly; 2])> {
    cases()
        .into_iter()
        .map(|(name, shape, [w, h])| {
            let build = build_shapes(project(w, h), &[(name, shape)]);
            let [zigzag, pairs] = Order::ALL.map(|order| replan(&build.models[0], order));
            assert_eq!(build.plan.models[0], zigzag, "{name}: the build's plan is zigzag");
            (name, build, [zigzag, pairs])
        })
        .collect()
}

/// The plan of one built model in `order`.
fn replan(model: &ModelBuild, order: Order) -> ModelAssembly {
    let input = assembly::ModelInput {
        name: &model.name,
        mesh: &model.mesh,
        dual: &model.dual,
        strips: &model.strips,
        labels: [&model.labels[0], &model.labels[1]],
    };
    let mut plan = assembly::plan("test", &[input], order);
    assert_eq!(plan.order, order);
    plan.models.remove(0)
}

/// `(layer index, strip index)` of each label, and per layer which strip holds each face.
struct Strips {
    by_label: BTreeMap<(usize, String), usize>,
    strip_of: [Vec<usize>; 2],
    faces: [Vec<Vec<usize>>; 2],
}

impl Strips {
    fn of(model: &ModelBuild) -> Strips {
        let faces = model.mesh.face_count();
        let mut strip_of = [vec![usize::MAX; faces], vec![usize::MAX; faces]];
        let mut by_label = BTreeMap::new();
        let mut strip_faces = [Vec::new(), Vec::new()];
        for layer in Layer::BOTH {
            let l = layer.index();
            for (k, strip) in model.strips.layer(layer).iter().enumerate() {
                by_label.insert((l, model.labels[l][k].clone()), k);
                for f in &strip.faces {
                    strip_of[l][f.index()] = k;
                }
                strip_faces[l].push(strip.faces.iter().map(|f| f.index()).collect());
            }
        }
        Strips { by_label, strip_of, faces: strip_faces }
    }

    /// `(layer, strip)` of each strip of a piece.
    fn members(&self, piece: &Piece) -> Vec<(usize, usize)> {
        piece
            .strips()
            .into_iter()
            .map(|s| {
                let l = s.layer.index();
                (l, self.by_label[&(l, s.label.clone())])
            })
            .collect()
    }

    /// Faces strip `(l, k)` shares with strip `(1 - l, m)`.
    fn shared(&self, (l, k): (usize, usize), m: usize) -> usize {
        self.faces[l][k].iter().filter(|&&f| self.strip_of[1 - l][f] == m).count()
    }

    /// Whether a piece shares a face with one of `placed`'s strips of the other layer.
    fn glued_to(&self, piece: &[(usize, usize)], placed: &BTreeSet<(usize, usize)>) -> bool {
        piece.iter().any(|&(l, k)| {
            self.faces[l][k].iter().any(|&f| placed.contains(&(1 - l, self.strip_of[1 - l][f])))
        })
    }
}

/// Checks that every step after the first is glued onto strips placed before it (found from
/// the strips' faces), and that `onto` names exactly earlier pieces.
fn check_glued_in_order(name: &str, model: &ModelAssembly, strips: &Strips) {
    let mut placed = BTreeSet::new();
    let mut names = BTreeSet::new();
    for (i, step) in model.steps.iter().enumerate() {
        let members = strips.members(&step.piece);
        if i > 0 {
            assert!(
                strips.glued_to(&members, &placed),
                "{name}: step {} is glued to nothing",
                i + 1
            );
            assert!(!step.onto.is_empty(), "{name}: step {} has no onto", i + 1);
        }
        for other in &step.onto {
            assert!(names.contains(other), "{name}: step {} onto {other}, not placed", i + 1);
        }
        placed.extend(members);
        names.insert(step.piece.name());
    }
}

/// Consecutive steps placing strips of the same layer (zigzag order).
fn same_layer_neighbours(model: &ModelAssembly) -> usize {
    let layers: Vec<Layer> = model
        .steps
        .iter()
        .map(|s| match &s.piece {
            Piece::Strip(strip) => strip.layer,
            Piece::Pair { .. } => panic!("a pair in zigzag order"),
        })
        .collect();
    layers.windows(2).filter(|w| w[0] == w[1]).count()
}

#[test]
fn zigzag_glues_every_step_onto_placed_strips_and_alternates_layers() {
    for (name, build, [zigzag, _]) in plans() {
        let model = &build.models[0];
        let strips = Strips::of(model);
        let labels = [&model.labels[0][..], &model.labels[1][..]];
        assert!(steps_place_every_strip_once(&zigzag.steps, labels), "{name}");
        assert!(zigzag.steps.iter().all(|s| matches!(s.piece, Piece::Strip(_))), "{name}");
        assert_eq!(zigzag.pairs().count(), 0, "{name}");
        check_glued_in_order(name, &zigzag, &strips);

        // Alternation: a sequence of nA A's and nB B's has at least |nA - nB| - 1 neighbours of
        // the same layer; the plan stays close to that bound.
        let counts = [model.labels[0].len(), model.labels[1].len()];
        let bound = counts[0].abs_diff(counts[1]).saturating_sub(1);
        let same = same_layer_neighbours(&zigzag);
        let total = counts[0] + counts[1];
        eprintln!(
            "{name}: A {} B {} same-layer neighbours {same} (bound {bound})",
            counts[0], counts[1]
        );
        if name == "hypar" {
            assert_eq!(same, bound, "{name}: the hypar alternates strictly");
        } else {
            // Where one layer's strips cover only part of the model (the sine wave's U-joined
            // half columns), a run of the other layer must come first: allow one in eight.
            assert!(same <= bound + total / 8, "{name}: {same} same-layer neighbours of {total}");
        }
    }
}

#[test]
fn zigzag_starts_at_one_edge_of_the_longest_axis() {
    for (name, build, [zigzag, _]) in plans() {
        let model = &build.models[0];
        let mesh = &model.mesh;
        let centroids: Vec<DVec3> = mesh.face_ids().map(|f| mesh.face_centroid(f)).collect();
        let lo = centroids.iter().copied().reduce(|a, b| a.min(b)).unwrap();
        let hi = centroids.iter().copied().reduce(|a, b| a.max(b)).unwrap();
        let extent = hi - lo;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let strips = Strips::of(model);
        let first = strips.members(&zigzag.steps[0].piece)[0];
        let reach = strips.faces[first.0][first.1]
            .iter()
            .map(|&f| centroids[f][axis])
            .fold(f64::INFINITY, f64::min);
        assert!(reach <= lo[axis] + 1e-3, "{name}: first strip reaches {reach}, edge {}", lo[axis]);
    }
}

#[test]
fn pairs_share_faces_and_are_assembled_onto_earlier_pieces() {
    for (name, build, [_, pairs]) in plans() {
        let model = &build.models[0];
        let strips = Strips::of(model);
        let labels = [&model.labels[0][..], &model.labels[1][..]];
        assert!(steps_place_every_strip_once(&pairs.steps, labels), "{name}");
        check_glued_in_order(name, &pairs, &strips);
        let mut made = 0;
        for piece in pairs.pairs() {
            let Piece::Pair { a, b, shared } = piece else { unreachable!() };
            assert_eq!((a.layer, b.layer), (Layer::A, Layer::B), "{name}");
            let members = strips.members(piece);
            let counted = strips.shared(members[0], members[1].1);
            assert!(counted > 0, "{name}: {} shares no face", piece.name());
            assert_eq!(*shared, counted, "{name}: {}", piece.name());
            made += 1;
        }
        // The matching leaves single only what it must: never an A and a B strip that share
        // faces (a greedy matching is maximal).
        let singles: Vec<(usize, usize)> = pairs
            .steps
            .iter()
            .filter(|s| matches!(s.piece, Piece::Strip(_)))
            .flat_map(|s| strips.members(&s.piece))
            .collect();
        for &(l, k) in singles.iter().filter(|s| s.0 == 0) {
            for &(_, m) in singles.iter().filter(|s| s.0 == 1) {
                assert_eq!(
                    strips.shared((l, k), m),
                    0,
                    "{name}: A{} and B{} left single",
                    k + 1,
                    m + 1
                );
            }
        }
        let counts = [model.labels[0].len(), model.labels[1].len()];
        eprintln!("{name}: {made} pairs, {} singles, {} steps", singles.len(), pairs.steps.len());
        assert!(made >= counts[0].min(counts[1]) / 2, "{name}: only {made} pairs");
    }
}

#[test]
fn the_manifest_order_reaches_the_plan_and_the_sheet() {
    let mut pairs_project = project(420.0, 297.0);
    pairs_project.assembly = AssemblyOrder::Pairs;
    let build = build_shapes(pairs_project, &[("hypar", shapes::hypar_triangular(10))]);
    assert_eq!(build.plan.order, Order::Pairs);
    assert!(build.plan.models[0].pairs().count() > 0);
    let sheet = build.outputs.iter().find(|o| o.path.to_str() == Some("assembly.svg")).unwrap();
    let svg = std::str::from_utf8(&sheet.bytes).unwrap();
    let document = roxmltree::Document::parse(svg).unwrap();
    let count = |class: &str| {
        document.descendants().filter(|n| n.attribute("class") == Some(class)).count()
    };
    assert_eq!(count("pair"), build.plan.models[0].pairs().count());
    assert_eq!(count("step"), build.plan.models[0].steps.len());
}

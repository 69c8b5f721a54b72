//! Tests of strip selection as a whole: the algorithms against each other, `auto`'s choice and
//! the lower bound on what two layers leave unfolded.

use super::*;
use crate::shapes;
use crate::stage::dual::dual_graph;

fn run(shape: &shapes::MeshData, algorithm: Algorithm, shape_of_strips: Shape) -> StripSets {
    run_for(shape, algorithm, shape_of_strips, Economy::Balanced)
}

fn run_for(
    shape: &shapes::MeshData,
    algorithm: Algorithm,
    shape_of_strips: Shape,
    economy: Economy,
) -> StripSets {
    let mesh = shape.to_mesh();
    let dual = dual_graph(&mesh);
    let mut options = StripOptions::new(410.0, 287.0, algorithm);
    options.shape = shape_of_strips;
    options.economy = economy;
    let sets = select(&mesh, &dual, &options).expect("selects");
    assert!(invariants::hold(&mesh, &dual, &sets));
    sets
}

fn total(sets: &StripSets) -> usize {
    sets.layers[0].len() + sets.layers[1].len()
}

#[test]
fn trees_take_fewer_strips_than_the_paper_on_closed_meshes() {
    for (name, shape) in [
        ("icosphere 1280", shapes::icosphere(3, 80.0)),
        ("torus", shapes::torus(48, 16, 90.0, 30.0)),
        ("jittered sphere", shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 2)),
    ] {
        let paper = run(&shape, Algorithm::Paper, Shape::Chain);
        let trees = run(&shape, Algorithm::Auto, Shape::Tree);
        // Chains cut only to fit the sheet, as the trees are grown from.
        let chains = run_for(&shape, Algorithm::Auto, Shape::Chain, Economy::Strips);
        assert!(trees.unconnected.is_empty(), "{name}");
        assert!(total(&trees) < total(&paper), "{name}: {} vs {}", total(&trees), total(&paper));
        // Trees only add folds to the chains they grow from.
        assert!(total(&trees) <= total(&chains), "{name}");
    }
}

#[test]
fn trees_fold_more_of_a_quad_mesh_than_chains() {
    // Chains fold at most four of a quad's connections in both layers together; two forests
    // can fold all but two of a closed quad mesh's (the bound), geometry permitting.
    // Measured: 16 unconnected against the chains' 22.
    let shape = shapes::quad_sphere(8, 200.0);
    let chains = run(&shape, Algorithm::Auto, Shape::Chain);
    let trees = run(&shape, Algorithm::Auto, Shape::Tree);
    assert!(
        trees.unconnected.len() <= 16 && trees.unconnected.len() < chains.unconnected.len(),
        "{} against {}",
        trees.unconnected.len(),
        chains.unconnected.len()
    );
    assert!(total(&trees) < total(&chains));
}

#[test]
fn the_paper_algorithm_ignores_the_shape() {
    let shape = shapes::icosphere(2, 60.0);
    assert_eq!(
        run(&shape, Algorithm::Paper, Shape::Tree).layers,
        run(&shape, Algorithm::Paper, Shape::Chain).layers
    );
}

#[test]
fn auto_reports_every_candidate_and_keeps_the_best() {
    let sets = run(&shapes::hypar_triangular(10), Algorithm::Auto, Shape::Chain);
    let tried: Vec<Algorithm> = sets.trials.iter().map(|t| t.algorithm).collect();
    assert_eq!(tried, [Algorithm::Regular, Algorithm::Cover, Algorithm::Straight]);
    let chosen = sets.trials.iter().find(|t| t.algorithm == sets.algorithm).expect("chosen");
    let options = StripOptions::new(410.0, 287.0, Algorithm::Auto);
    let (width, height) = fit_size(&options);
    let sheet = width * height;
    for t in &sets.trials {
        let key = |f: &Figures| {
            let sheets: usize = f.footprint.iter().map(|&a| cut::predicted_sheets(a, sheet)).sum();
            (f.unconnected, sheets, f.strips[0] + f.strips[1])
        };
        assert!(key(&chosen.figures) <= key(&t.figures), "{:?}", sets.trials);
    }
    // Not a grid: regular is not among them.
    let sets = run(&shapes::icosphere(2, 60.0), Algorithm::Auto, Shape::Chain);
    let tried: Vec<Algorithm> = sets.trials.iter().map(|t| t.algorithm).collect();
    assert_eq!(tried, [Algorithm::Cover, Algorithm::Straight]);
}

#[test]
fn the_lower_bound_counts_what_two_forests_can_fold() {
    let bound = |shape: shapes::MeshData| unconnected_lower_bound(&dual_graph(&shape.to_mesh()));
    // 12 connections, 6 faces: each layer folds at most 5 (Figure 7).
    assert_eq!(bound(shapes::cube(40.0)), 2);
    assert_eq!(bound(shapes::icosphere(2, 60.0)), 0);
    assert_eq!(bound(shapes::quad_grid(5, 4, 10.0)), 0);
    // A torus of quads: 2 connections per face, 2 (faces − 1) foldable.
    let torus_quads = {
        let t = shapes::torus(8, 6, 50.0, 20.0);
        // Merge each pair of triangles (a, b, c), (a, c, d) back into its quad.
        let faces = t.faces.chunks(2).map(|p| vec![p[0][0], p[0][1], p[0][2], p[1][2]]).collect();
        shapes::MeshData { vertices: t.vertices, faces }
    };
    assert_eq!(bound(torus_quads.clone()), 2);
    // The union of two forests proves these exactly.
    let exact = |shape: shapes::MeshData| optimum(&dual_graph(&shape.to_mesh()));
    assert_eq!(exact(shapes::cube(40.0)), Optimum { unconnected: 2, proven: true });
    assert_eq!(exact(torus_quads), Optimum { unconnected: 2, proven: true });
    assert_eq!(exact(shapes::icosphere(2, 60.0)), Optimum { unconnected: 0, proven: true });
}

/// Results that are the same strips are kept once, at their first appearance, the others in
/// their order; on a saddle grid `straight`'s turned fields do give the same strips twice.
#[test]
fn the_same_strips_are_cut_once() {
    let mesh = shapes::saddle_grid(24, 4.0, 400.0).to_mesh();
    let options = StripOptions::new(410.0, 287.0, Algorithm::Straight);
    let copy = canonical::Canonical::new(&mesh);
    let results = straight::select_straight(&copy.mesh, &copy.dual, &options).expect("fits");
    assert!(distinct(results.clone()).len() < results.len(), "a grid's fields repeat strips");
    let a = results[0].clone();
    let mut b = a.clone();
    b.layers.swap(0, 1);
    let kept = distinct(vec![a.clone(), b.clone(), a.clone(), b.clone(), a.clone()]);
    assert_eq!(kept.len(), 2);
    assert_eq!(kept[0].layers, a.layers);
    assert_eq!(kept[1].layers, b.layers);
    // The same layers with other connections left unconnected are other strips.
    let mut c = a.clone();
    c.unconnected.push(ConnectionId(0));
    assert_eq!(distinct(vec![a, c]).len(), 2);
}

/// The balanced economy's trade: a candidate must cost (strips plus `SHEET_IN_STRIPS` per
/// estimated sheet) a tenth of the first best's strips less than it, within the cap in each
/// layer; the cheapest wins, ties to the fewer strips, and candidates that could not win on
/// their strips and the floor are not estimated.
#[test]
fn a_trade_is_the_cheapest_that_saves_enough() {
    use std::cell::RefCell;
    // First best: 100 strips on 3 + 3 sheets, cost 136; a trade must cost at most 126.
    let costs = Costs { best: (100, [3, 3]), floor: [2, 2], cap: [3, 3] };
    let estimates = [
        (80, [3, 4]), // over the cap in B
        (85, [3, 3]), // cost 121
        (88, [2, 3]), // cost 118, with more strips: wins
        (90, [2, 3]), // would cost 120: over what it may take to cost less
        (95, [2, 2]), // 95 + 6 × 4 = 119 ≥ 118 even on the floor: never estimated
    ];
    let asked = RefCell::new(Vec::new());
    let sheets = |k: usize, caps: [usize; 2]| {
        asked.borrow_mut().push((estimates[k].0, caps));
        estimates[k].1
    };
    let candidates = estimates.iter().enumerate().map(|(k, e)| (e.0, k));
    // The one a sheet over in B is nested for real (B on 3 sheets), here without room.
    let nested = RefCell::new(Vec::new());
    let fits = |k: usize, l: usize, sheets: usize| {
        nested.borrow_mut().push((k, l, sheets));
        false
    };
    assert_eq!(costs.cheapest(candidates, sheets, fits), Some(2));
    assert_eq!(*nested.borrow(), [(0, 1, 3)]);
    let strips: Vec<usize> = asked.borrow().iter().map(|a| a.0).collect();
    assert_eq!(strips, [80, 85, 88, 90]);
    // Each asked only as far as could still pay: 90 strips after a cost of 118 may take
    // (117 − 90) / 6 = 4 sheets, 2 in a layer beside the other's floor of 2.
    assert_eq!(asked.borrow()[3].1, [2, 2]);
    assert_eq!(asked.borrow()[0].1, [3, 3]);

    // Without a saving of a tenth nothing trades: 95 strips on the same sheets save 5.
    let costs = Costs { best: (100, [3, 3]), floor: [2, 2], cap: [3, 3] };
    let one = [(95, [3, 3])];
    let never = |_: usize, _: usize, _: usize| -> bool { panic!("nothing to nest") };
    assert_eq!(costs.cheapest([(95, 0)].into_iter(), |k, _| one[k].1, never), None);
    // A sheet more than the first best's within the cap, for enough strips.
    let costs = Costs { best: (100, [2, 2]), floor: [1, 1], cap: [3, 3] };
    let more = [(70, [3, 2])];
    assert_eq!(costs.cheapest([(70, 0)].into_iter(), |k, _| more[k].1, never), Some(0));
}

/// The estimate can put a layer of few long strips a sheet over what the nester gets: a
/// candidate a sheet over its cap in one layer is nested for real when, a sheet fewer, it
/// would take no more sheets per layer than the first best and cost less; it wins if it fits.
/// Only the first such candidate is nested.
#[test]
fn a_trade_a_sheet_over_is_nested_for_real() {
    use std::cell::RefCell;
    // First best: 100 strips on 3 + 3 sheets, cost 136; a trade must cost at most 126.
    let costs = Costs { best: (100, [3, 3]), floor: [2, 2], cap: [3, 3] };
    let estimates = [
        (60, [3, 5]), // two sheets over: the estimate is trusted
        (70, [3, 4]), // a sheet over in B: nested, and it fits
        (75, [4, 3]), // a sheet over in A: after 70 strips cannot pay; else the check is spent
        (85, [3, 3]), // cost 121, more than 70 + 36 = 106
    ];
    let candidates = || estimates.iter().enumerate().map(|(k, e)| (e.0, k));
    let sheets = |k: usize, _: [usize; 2]| estimates[k].1;
    let nested = RefCell::new(Vec::new());
    let fits = |k: usize, l: usize, sheets: usize| {
        nested.borrow_mut().push((k, l, sheets));
        k == 1
    };
    assert_eq!(costs.cheapest(candidates(), sheets, fits), Some(1));
    assert_eq!(*nested.borrow(), [(1, 1, 3)]);
    // Where it does not fit, the estimate stands and the next that fits wins.
    nested.borrow_mut().clear();
    let fits = |k: usize, l: usize, sheets: usize| {
        nested.borrow_mut().push((k, l, sheets));
        false
    };
    assert_eq!(costs.cheapest(candidates(), sheets, fits), Some(3));
    assert_eq!(*nested.borrow(), [(1, 1, 3)]);
    // A sheet fewer would still be a sheet more than the first best's in B (the cap allows
    // 3, the first best takes 2): not nested, since it could only trade sheets for strips on
    // the estimate's word.
    let costs = Costs { best: (100, [2, 2]), floor: [1, 1], cap: [3, 3] };
    let over = [(60, [2, 4])];
    let never = |_: usize, _: usize, _: usize| -> bool { panic!("not worth nesting") };
    assert_eq!(costs.cheapest([(60, 0)].into_iter(), |k, _| over[k].1, never), None);
}

/// Cuttings asked for beyond the first leave the first as it would be alone, and each is a
/// valid strip set of its own; on a jittered sphere a sheet weighed as pieces cuts fewer.
#[test]
fn more_cuttings_leave_the_first_as_it_was() {
    let shape = shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 2);
    let mesh = shape.to_mesh();
    let dual = dual_graph(&mesh);
    let options = StripOptions::new(410.0, 287.0, Algorithm::Cover);
    let results = cover::select_cover(&mesh, &dual, &options).expect("fits");
    let sets = fewest_strips(&dual, Shape::Chain, results);
    let rules = sheet::patch_rules(&mesh, &options);
    let costs = options.piece_costs();
    let cut = |picks: &[[Pick; 2]]| {
        cut::for_sheet(&mesh, &dual, sets.clone(), rules, &costs, picks, true).expect("fits")
    };
    let (alone, none) = cut(&[[Pick::Sheets; 2]]);
    assert!(none.is_empty());
    let weighed = Pick::Weighed(SHEET_IN_STRIPS);
    let (first, pending) =
        cut(&[[Pick::Sheets; 2], [weighed, Pick::Sheets], [Pick::Sheets, weighed], [weighed; 2]]);
    assert_eq!(first.layers, alone.layers);
    assert_eq!(first.footprint, alone.footprint);
    let trades: Vec<StripSets> = pending
        .into_iter()
        .flat_map(|p| {
            let (mesh, dual) = (&mesh, &dual);
            p.finish(cut::Joining {
                mesh,
                dual,
                fit: rules,
                hold_sheets: true,
                algorithm: Algorithm::Cover,
            })
        })
        .collect();
    assert!(!trades.is_empty() && trades.len() <= 3);
    for t in &trades {
        assert!(invariants::hold(&mesh, &dual, t));
        assert!(invariants::strips_are_chains(&dual, t));
        assert_ne!(t.layers, first.layers);
    }
    assert!(trades.iter().any(|t| total(t) < total(&first)), "fewer pieces");
}

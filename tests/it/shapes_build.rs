//! Procedural shapes through every stage; `finish` runs `verify::check_layout` itself, and
//! these tests check the figures a user reads in `report.json`.

use twofold::shapes;

use twofold::manifest::{StripAlgorithm, StripChoice};
use twofold::output::ModelReport;

use crate::common::{build_shapes, build_shapes_with, project};

/// Full coverage in chains, as `report.json` tells it.
fn assert_chains_and_full_coverage(m: &ModelReport) {
    assert_eq!(m.unconnected, 0, "{}: {m:?}", m.name);
    assert_eq!(m.coverage.0, 1.0, "{}", m.name);
    assert_eq!(m.chains.0, 1.0, "{}: every strip a chain", m.name);
}

#[test]
fn hypar_110_builds_on_a3_in_ten_rows_per_layer() {
    let build = build_shapes(project(420.0, 297.0), &[("hypar", shapes::hypar_triangular(10))]);
    let m = &build.report.models[0];
    assert_eq!(m.faces, 110);
    assert_chains_and_full_coverage(m);
    assert_eq!(m.algorithm, "regular");
    assert!(m.strips.a <= 10 && m.strips.b <= 10, "{:?}", m.strips);
}

#[test]
fn issue_11_the_sine_wave_builds_on_its_bed_in_two_sheets_per_layer() {
    // Its columns (855-907 mm) fit the 812 x 508 bed only across its diagonal: cut for the
    // sheet, each is a piece as long as the bed and a rest (8 + 2 sheets before).
    let build = build_shapes(project(812.0, 508.0), &[("wave", shapes::sine_wave())]);
    let m = &build.report.models[0];
    assert_eq!(m.faces, 1380);
    assert_chains_and_full_coverage(m);
    let sheets = &build.report.build.sheets_per_layer;
    assert!(sheets.a <= 2 && sheets.b <= 2, "{sheets:?}");
    assert!(m.strips.a + m.strips.b <= 100, "{:?}", m.strips);
}

#[test]
fn icosphere_builds_on_a3_in_chains() {
    let build = build_shapes(project(420.0, 297.0), &[("sphere", shapes::icosphere(3, 80.0))]);
    assert_chains_and_full_coverage(&build.report.models[0]);
}

#[test]
fn a_six_quad_cube_leaves_the_optimal_two_connections_unfolded() {
    // Figure 7: each layer folds at most five of the cube's twelve connections. The paper's
    // algorithm leaves four in the paper; ours leaves three on the canonical order of the
    // faces (four on the order `shapes::cube` lists them; issue 4), still short of the optimum.
    let cube = [("cube", shapes::cube(40.0))];
    let build = build_shapes(project(297.0, 210.0), &cube);
    let m = &build.report.models[0];
    assert_eq!(m.unconnected, 2);
    assert_eq!((m.unconnected_optimum, m.unconnected_optimum_proven), (2, true));
    let paper = StripChoice { algorithm: StripAlgorithm::Paper, ..StripChoice::default() };
    let build = build_shapes_with(project(297.0, 210.0), &cube, paper);
    assert_eq!(build.report.models[0].unconnected, 3);
}

/// Splits every quad of a shape along its first diagonal.
fn triangulated(shape: shapes::MeshData) -> shapes::MeshData {
    let faces = shape
        .faces
        .iter()
        .flat_map(|f| (1..f.len() - 1).map(move |i| vec![f[0], f[i], f[i + 1]]))
        .collect();
    shapes::MeshData { vertices: shape.vertices, faces }
}

#[test]
fn regression_flat_grid_of_1mm_triangles_is_not_an_overlap() {
    // Faces sharing an edge but reached along different fold paths agree only up to rounding;
    // the exact overlap test once called that an overlap.
    for cells in [20, 30] {
        let grid = triangulated(shapes::quad_grid(cells, cells, 1.0));
        let build = build_shapes(project(297.0, 210.0), &[("grid", grid)]);
        assert_eq!(build.report.models[0].unconnected, 0, "{cells} x {cells}");
    }
}

#[test]
fn regression_jittered_closed_meshes_build_and_verify() {
    // Irregular closed meshes, where the thickness offset distorts strips the most.
    for seed in 1..=3 {
        let sphere = shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, seed);
        let build = build_shapes(project(420.0, 297.0), &[("sphere", sphere)]);
        assert_chains_and_full_coverage(&build.report.models[0]);
    }
    let torus = shapes::jitter(&shapes::torus(48, 16, 90.0, 30.0), 2.0, 7);
    let build = build_shapes(project(420.0, 297.0), &[("torus", torus)]);
    assert_chains_and_full_coverage(&build.report.models[0]);
}

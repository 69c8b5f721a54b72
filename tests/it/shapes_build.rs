//! Procedural shapes through every stage; `finish` runs `verify::check_layout` itself, and
//! these tests check the figures a user reads in `report.json`.

use twofold::shapes;

use twofold::manifest::{StripAlgorithm, StripChoice};
use twofold::output::{ModelReport, Rounded};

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

#[test]
fn the_layout_check_finds_overlapping_missing_and_misplaced_pieces() {
    // The sheets, and the pieces of a sheet, are checked in parallel: each fault is still
    // found, named by its sheet, in the same order every time.
    let build = build_shapes(project(420.0, 297.0), &[("sphere", shapes::icosphere(3, 80.0))]);
    let layout = build.layout();
    let check = |layout: &twofold::output::Layout| twofold::verify::check_layout(layout, 2.0);
    assert_eq!(check(&layout), Vec::<String>::new());
    let sheet_of = |layer: &str| layout.sheets.iter().position(|s| s.layer == layer).unwrap();
    let (a, b) = (sheet_of("A"), sheet_of("B"));
    assert!(layout.sheets[a].pieces.len() >= 2);

    // A piece moved onto another: its first corner at the centre of the other's first face.
    let mut moved = layout.clone();
    let target = &moved.sheets[a].pieces[0].placed[0].points;
    let centre = target.iter().fold([0.0, 0.0], |c, p| [c[0] + p[0].0, c[1] + p[1].0]);
    let centre = centre.map(|x| x / target.len() as f64);
    let piece = &mut moved.sheets[a].pieces[1];
    let from = piece.placed[0].points[0];
    let shift = [centre[0] - from[0].0, centre[1] - from[1].0];
    for p in piece.placed.iter_mut().flat_map(|f| f.points.iter_mut()) {
        *p = [Rounded(p[0].0 + shift[0]), Rounded(p[1].0 + shift[1])];
    }
    let problems = check(&moved);
    let id = &layout.sheets[a].id;
    assert!(
        problems.iter().any(|p| p.starts_with(&format!("sheet {id}: faces of pieces 0 and 1"))),
        "{problems:?}"
    );
    assert_eq!(check(&moved), problems, "the same findings in the same order");

    // A piece left out: its strip is placed no times.
    let mut missing = layout.clone();
    let gone = missing.sheets[b].pieces.pop().unwrap();
    assert_eq!(
        check(&missing),
        vec![format!("strip {}/{} placed 0 times", gone.model, gone.strip)]
    );

    // A piece of layer A copied onto a sheet of layer B: on the wrong sheet, and twice.
    let mut copied = layout.clone();
    let piece = copied.sheets[a].pieces[0].clone();
    copied.sheets[b].pieces.push(piece.clone());
    let problems = check(&copied);
    let wrong = format!(
        "sheet {}: strip {}/{} is not of layer B",
        layout.sheets[b].id, piece.model, piece.strip
    );
    assert!(problems.contains(&wrong), "{problems:?}");
    let twice = format!("strip {}/{} placed 2 times", piece.model, piece.strip);
    assert_eq!(problems.last(), Some(&twice), "{problems:?}");
}

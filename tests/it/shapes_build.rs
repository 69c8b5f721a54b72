//! Procedural shapes through every stage; `finish` runs `verify::check_layout` itself, and
//! these tests check the figures a user reads in `report.json`.

use twofold::shapes;

use crate::common::{build_shapes, project};

#[test]
fn hypar_110_builds_on_a3_with_full_coverage() {
    let build = build_shapes(project(420.0, 297.0), &[("hypar", shapes::hypar_triangular(10))]);
    let m = &build.report.models[0];
    assert_eq!(m.faces, 110);
    eprintln!("{m:?} sheets {}", build.report.build.sheets);
    assert!(m.coverage.0 > 0.9, "coverage {}", m.coverage.0);
}

#[test]
fn sine_wave_builds_on_its_bed() {
    let build = build_shapes(project(812.0, 508.0), &[("wave", shapes::sine_wave())]);
    let m = &build.report.models[0];
    assert_eq!(m.faces, 1380);
    eprintln!("{m:?} sheets {}", build.report.build.sheets);
}

#[test]
fn icosphere_builds_on_a3() {
    let build = build_shapes(project(420.0, 297.0), &[("sphere", shapes::icosphere(3, 80.0))]);
    let m = &build.report.models[0];
    eprintln!("{m:?} sheets {}", build.report.build.sheets);
}

/// Splits every quad of a shape along its first diagonal.
fn triangulated(shape: shapes::Shape) -> shapes::Shape {
    let faces = shape
        .faces
        .iter()
        .flat_map(|f| (1..f.len() - 1).map(move |i| vec![f[0], f[i], f[i + 1]]))
        .collect();
    shapes::Shape { vertices: shape.vertices, faces }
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
        let m = &build.report.models[0];
        assert!(m.coverage.0 > 0.98, "seed {seed}: coverage {}", m.coverage.0);
    }
    let torus = shapes::jitter(&shapes::torus(48, 16, 90.0, 30.0), 2.0, 7);
    let build = build_shapes(project(420.0, 297.0), &[("torus", torus)]);
    assert!(build.report.models[0].coverage.0 > 0.98);
}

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

//! twofold's own check of a finished layout (`verify::check_layout`) catches strips and folds
//! that do not hold together: a fold that is no edge of the mesh, one that leaves its strip, a
//! strip its folds do not connect, a folded edge reported unconnected, a fold torn apart on
//! the sheet.

use twofold::output::Layout;
use twofold::shapes;

use crate::common::{build_shapes, project};

fn layout() -> Layout {
    let models = [("saddle", shapes::hypar_triangular(6))];
    let layout = build_shapes(project(420.0, 297.0), &models).layout();
    assert_eq!(twofold::verify::check_layout(&layout, 2.0), Vec::<String>::new());
    layout
}

/// Asserts that the check finds `expected` among the problems of the layout after `break_it`.
fn problems_after(break_it: impl FnOnce(&mut Layout), expected: &str) {
    let mut broken = layout();
    break_it(&mut broken);
    let problems = twofold::verify::check_layout(&broken, 2.0);
    assert!(problems.iter().any(|p| p.contains(expected)), "{expected}: {problems:#?}");
}

/// Whether faces `f` and `g` of `layout`'s first model share a mesh edge.
fn neighbours(layout: &Layout, f: u32, g: u32) -> bool {
    let faces = &layout.models[0].faces;
    let (a, b) = (&faces[f as usize], &faces[g as usize]);
    a.iter().filter(|v| b.contains(v)).count() == 2
}

#[test]
fn a_fold_across_no_edge_or_out_of_its_strip_is_caught() {
    problems_after(
        |l| {
            let strips = &mut l.models[0].layers.a.strips;
            let (a, far) = (strips[0].faces[0], strips[1].faces[0]);
            strips[0].folds[0] = [a, far];
            assert!(!neighbours(l, a, far));
        },
        "is not a dual edge",
    );
    problems_after(
        |l| {
            // A face of the first strip beside a face of another: the edge between them is a
            // cut of layer A, and folding it would leave the strip.
            let strips = &l.models[0].layers.a.strips;
            let (f, g) = strips[0]
                .faces
                .iter()
                .flat_map(|&f| strips[1..].iter().flat_map(|s| &s.faces).map(move |&g| (f, g)))
                .find(|&(f, g)| neighbours(l, f, g))
                .expect("the first strip has a neighbour");
            l.models[0].layers.a.strips[0].folds[0] = [f, g];
        },
        "leaves the strip",
    );
}

#[test]
fn a_strip_missing_a_fold_or_a_folded_edge_reported_unconnected_is_caught() {
    problems_after(
        |l| {
            l.models[0].layers.b.strips[0].folds.pop();
        },
        "do not connect",
    );
    problems_after(
        |l| {
            let fold = l.models[0].layers.a.strips[0].folds[0];
            l.models[0].unconnected.push(fold);
        },
        "reported unconnected is folded",
    );
}

#[test]
fn a_fold_torn_apart_on_the_sheet_is_caught() {
    problems_after(
        |l| {
            let piece = l.sheets[0].pieces.iter_mut().find(|p| p.placed.len() > 1).unwrap();
            for p in &mut piece.placed[0].points {
                p[0].0 += 0.5;
            }
        },
        "is torn apart",
    );
}

//! Which side of the paper faces the cutter (`[paper] side_up`), read back from `layout.json`
//! against the 3D geometry; mating marks counted and checked against the strips; `verify`
//! catching a text box outside its face; the assembly sheet naming the pieces' ids.

use std::collections::{BTreeMap, BTreeSet};

use twofold::geom::{DVec2, DVec3, signed_area};
use twofold::manifest::SideUp;
use twofold::output::{Layout, Rounded};
use twofold::pipeline::Build;
use twofold::shapes;

use crate::common::{build_shapes, project};

fn build(up: SideUp) -> Build {
    let mut project = project(420.0, 297.0);
    project.paper.side_up = up;
    let models = [("ball", shapes::icosphere(1, 60.0)), ("saddle", shapes::hypar_triangular(6))];
    build_shapes(project, &models)
}

fn v3(p: &[Rounded; 3]) -> DVec3 {
    DVec3::new(p[0].0, p[1].0, p[2].0)
}

/// Per placed face, (layer, whether its gluing side faces up), decided from the layout alone: the
/// gluing side is the side of the face towards the other layer's offset face; on the sheet
/// (y down, seen from above) a face whose corners run counter-clockwise on screen shows the side
/// its 3D normal (by the right-hand rule over its vertex order) points to.
fn gluing_up(layout: &Layout) -> Vec<(String, bool)> {
    let mut found = Vec::new();
    for sheet in &layout.sheets {
        for piece in &sheet.pieces {
            let model = layout.models.iter().find(|m| m.name == piece.model).unwrap();
            let (own, other) = match sheet.layer.as_str() {
                "A" => (&model.layers.a, &model.layers.b),
                _ => (&model.layers.b, &model.layers.a),
            };
            for placed in &piece.placed {
                let corners = &model.faces[placed.face as usize];
                let p: Vec<DVec3> =
                    corners.iter().map(|&v| v3(&own.vertices[v as usize])).collect();
                let normal = (p[1] - p[0]).cross(p[2] - p[0]);
                let towards_other: DVec3 = corners
                    .iter()
                    .map(|&v| v3(&other.vertices[v as usize]) - v3(&own.vertices[v as usize]))
                    .sum();
                let gluing_along_normal = towards_other.dot(normal) > 0.0;
                let sheet_points: Vec<DVec2> =
                    placed.points.iter().map(|q| DVec2::new(q[0].0, q[1].0)).collect();
                // y down: clockwise in the formula's (y up) sense is counter-clockwise on screen.
                let normal_up = signed_area(&sheet_points) < 0.0;
                found.push((sheet.layer.clone(), normal_up == gluing_along_normal));
            }
        }
    }
    found
}

#[test]
fn side_up_puts_the_side_asked_for_up() {
    for up in SideUp::ALL {
        let built = build(up);
        let faces = gluing_up(&built.layout());
        assert!(faces.len() > 100);
        for (layer, gluing) in faces {
            let expected = match (up, layer.as_str()) {
                (SideUp::Gluing, _) => true,
                (SideUp::Exposed, _) => false,
                // Figure 8: the outer side up, A's exposed side and B's gluing side.
                (SideUp::Same, "A") => false,
                (SideUp::Same, _) => true,
            };
            assert_eq!(gluing, expected, "{} layer {layer}", up.name());
        }
    }
}

#[test]
fn exposed_side_up_with_engraved_tags_warns() {
    let warned = |up| {
        build(up).warnings.iter().any(|d| d.message.contains("exposed side") && d.help.is_some())
    };
    assert!(warned(SideUp::Exposed));
    assert!(!warned(SideUp::Gluing));
}

#[test]
fn mating_marks_name_the_strip_across_and_are_all_counted() {
    let built = build(SideUp::Gluing);
    let layout = built.layout();
    // Every edge between two strips of a layer gives two sites, one on each side.
    let mut sites = 0;
    let mut across: BTreeMap<(String, String), BTreeSet<String>> = BTreeMap::new();
    for model in &layout.models {
        let mut owners: BTreeMap<(u32, u32), Vec<u32>> = BTreeMap::new();
        for (f, corners) in model.faces.iter().enumerate() {
            for i in 0..corners.len() {
                let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
                owners.entry((a.min(b), a.max(b))).or_default().push(f as u32);
            }
        }
        for layer in [&model.layers.a, &model.layers.b] {
            let strip_of: BTreeMap<u32, &str> = layer
                .strips
                .iter()
                .flat_map(|s| s.faces.iter().map(move |&f| (f, s.id.as_str())))
                .collect();
            for faces in owners.values().filter(|f| f.len() == 2) {
                let (s, t) = (strip_of[&faces[0]], strip_of[&faces[1]]);
                if s != t {
                    sites += 2;
                    let label = |id: &str| format!("{} {id}", model.name);
                    across.entry((model.name.clone(), s.into())).or_default().insert(label(t));
                    across.entry((model.name.clone(), t.into())).or_default().insert(label(s));
                }
            }
        }
    }
    let marks = built.report.build.marks;
    assert!(marks.placed > sites / 2, "{marks:?} of {sites}");
    assert_eq!(marks.placed + marks.skipped, sites);
    let mut placed = 0;
    for piece in layout.sheets.iter().flat_map(|s| &s.pieces) {
        let neighbours = &across[&(piece.model.clone(), piece.strip.clone())];
        for mark in &piece.marks {
            assert!(neighbours.contains(&mark.text), "{}: {}", piece.strip, mark.text);
            assert!(mark.height.0 <= 2.0 && mark.height.0 >= 0.8);
        }
        // Multi-model builds prefix the model name, as the tags do.
        assert_eq!(piece.tag.as_ref().unwrap().text, format!("{} {}", piece.model, piece.strip));
        placed += piece.marks.len();
    }
    assert_eq!(placed, marks.placed);
}

#[test]
fn verify_rejects_a_mark_or_tag_outside_its_face() {
    let layout = build(SideUp::Gluing).layout();
    assert_eq!(twofold::verify::check_layout(&layout, 2.0), Vec::<String>::new());
    let mut moved = layout.clone();
    let piece = moved.sheets[0].pieces.iter_mut().find(|p| !p.marks.is_empty()).unwrap();
    piece.marks[0].position[1].0 += 30.0;
    let problems = twofold::verify::check_layout(&moved, 2.0);
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert!(problems[0].contains("mark") && problems[0].contains("leaves face"), "{problems:?}");
    let mut wide = layout;
    let piece = &mut wide.sheets[0].pieces[0];
    piece.tag.as_mut().unwrap().width.0 = 500.0;
    let problems = twofold::verify::check_layout(&wide, 2.0);
    assert!(
        problems.iter().any(|p| p.contains("tag") && p.contains("leaves face")),
        "{problems:?}"
    );
}

#[test]
fn the_assembly_sheet_names_the_strips_as_their_tags_do() {
    let built = build(SideUp::Gluing);
    let on_sheets: BTreeSet<String> =
        built.nesting.sheets.iter().flat_map(|s| &s.pieces).map(|p| p.label.clone()).collect();
    let on_plan: BTreeSet<String> = built
        .plan
        .models
        .iter()
        .flat_map(|m| m.steps.iter().flat_map(|s| s.piece.strips()))
        .map(|s| s.label.clone())
        .collect();
    assert_eq!(on_sheets, on_plan);
    let drawn: BTreeSet<String> = built
        .plan
        .models
        .iter()
        .flat_map(|m| m.views.iter().flat_map(|v| v.labels.iter().map(|(l, _)| l.clone())))
        .collect();
    // The drawings show the strips seen from one side (a ball's far half is hidden); every one
    // they name is a tag on the sheets, and the open saddle shows all of its strips.
    assert!(drawn.is_subset(&on_sheets), "{drawn:?}");
    assert!(on_sheets.iter().filter(|l| l.starts_with("saddle")).all(|l| drawn.contains(l)));
}

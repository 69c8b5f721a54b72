//! Face openings (`[openings]`, the paper's 4.5): inside their faces in both layers, the same
//! window in 3D in layer A and layer B, none on small or tagged faces, and `verify` rejects an
//! opening that leaves its face.

use twofold::geom::{DVec2, DVec3};
use twofold::manifest::{Openings, Project};
use twofold::mesh::FaceId;
use twofold::output::{Layout, Rounded};
use twofold::pipeline::Build;
use twofold::shapes::{self, MeshData};
use twofold::stage::openings::{self, OpeningCounts};
use twofold::stage::unfold::Nets;

use crate::common::{build_shapes, project};

fn with_openings(inset: f64, min_size: f64) -> Project {
    let mut project = project(420.0, 297.0);
    project.openings = Some(Openings { inset, min_size, clear_of_tags: true });
    project
}

/// The shapes the tests run on: triangles (an icosphere) and quads (a cube).
fn shapes() -> Vec<(&'static str, MeshData)> {
    vec![("sphere", shapes::icosphere(2, 80.0)), ("cube", shapes::cube(60.0))]
}

/// Every placed face's opening, by (model, layer, face): its face's points and its own.
type Placed = Vec<((String, String, u32), Vec<DVec2>, Vec<DVec2>)>;

fn placed_openings(layout: &Layout) -> Placed {
    let point = |p: &[Rounded; 2]| DVec2::new(p[0].0, p[1].0);
    let mut out = Vec::new();
    for sheet in &layout.sheets {
        for piece in &sheet.pieces {
            for face in &piece.placed {
                for opening in &face.openings {
                    out.push((
                        (piece.model.clone(), sheet.layer.clone(), face.face),
                        face.points.iter().map(point).collect(),
                        opening.iter().map(point).collect(),
                    ));
                }
            }
        }
    }
    out
}

/// A 2D point of a placed face mapped back onto its offset face in 3D, by the least-squares
/// affine map of the face's corners (exact on triangles).
fn to_3d(face_2d: &[DVec2], face_3d: &[DVec3], p: DVec2) -> DVec3 {
    let xy: Vec<DVec2> = face_3d.iter().map(|q| DVec2::new(q.x, q.y)).collect();
    let z: Vec<DVec2> = face_3d.iter().map(|q| DVec2::new(q.z, 0.0)).collect();
    let (a, b) = (openings::Affine::fit(face_2d, &xy), openings::Affine::fit(face_2d, &z));
    let (p_xy, p_z) = (a.apply(p), b.apply(p));
    DVec3::new(p_xy.x, p_xy.y, p_z.x)
}

/// The openings stage run again on each model's nets (their openings removed).
fn recut(build: &Build, options: &Openings) -> Vec<(Nets, OpeningCounts)> {
    build
        .models
        .iter()
        .map(|m| {
            let mut bare = m.nets.clone();
            for face in bare.layers.iter_mut().flatten().flat_map(|n| n.faces.iter_mut()) {
                face.opening = None;
            }
            openings::cut_openings(&m.mesh, &bare, options)
        })
        .collect()
}

fn counts(build: &Build, options: &Openings) -> Vec<OpeningCounts> {
    recut(build, options).into_iter().map(|(_, c)| c).collect()
}

/// The narrowest width of each face's opening, inset by `inset` (0 when none is left).
fn widths(mesh: &twofold::mesh::Mesh, inset: f64) -> Vec<f64> {
    (0..mesh.face_count())
        .map(|f| {
            let flat = twofold::flat::place_root(mesh, mesh.vertices(), FaceId(f as u32));
            openings::inset(&flat, inset).map_or(0.0, |hole| openings::narrowest_width(&hole))
        })
        .collect()
}

#[test]
fn openings_lie_inside_their_faces_in_both_layers_and_align_in_3d() {
    let project = with_openings(3.0, 8.0);
    let build = build_shapes(project.clone(), &shapes());
    let layout = build.layout();
    let placed = placed_openings(&layout);
    let made: usize =
        counts(&build, project.openings.as_ref().unwrap()).iter().map(|c| c.made).sum();
    assert!(made > 20, "{made} openings");
    assert_eq!(placed.len(), 2 * made, "each opening is in both layers");
    for ((model, layer, face), points, opening) in &placed {
        let clearance = openings::clearance(points, opening);
        assert!(clearance >= 1.5 - 1e-6, "{model}/{layer} face {face}: {clearance}");
    }
    // The A and B windows of a face are the same window in 3D: across the face they are less
    // than the paper's thickness apart, and through it about the layers' distance.
    let thickness = project.paper.thickness;
    let compensation = project.paper.compensation;
    let mut compared = 0;
    for model in &layout.models {
        let offset = |layer: &str| -> Vec<DVec3> {
            let layer = if layer == "A" { &model.layers.a } else { &model.layers.b };
            layer.vertices.iter().map(|p| DVec3::new(p[0].0, p[1].0, p[2].0)).collect()
        };
        let (a3, b3) = (offset("A"), offset("B"));
        for ((m, layer, face), points, opening) in &placed {
            if m != &model.name || layer != "A" {
                continue;
            }
            let (_, points_b, opening_b) = placed
                .iter()
                .find(|((mb, lb, fb), _, _)| mb == m && lb == "B" && fb == face)
                .expect("the same face has an opening in layer B");
            let corners = &model.faces[*face as usize];
            let original: Vec<DVec3> = corners
                .iter()
                .map(|&v| {
                    let p = model.vertices[v as usize];
                    DVec3::new(p[0].0, p[1].0, p[2].0)
                })
                .collect();
            let normal = (original[1] - original[0]).cross(original[2] - original[0]).normalize();
            let corners_a: Vec<DVec3> = corners.iter().map(|&v| a3[v as usize]).collect();
            let corners_b: Vec<DVec3> = corners.iter().map(|&v| b3[v as usize]).collect();
            assert_eq!(opening.len(), opening_b.len());
            for (&p, &q) in opening.iter().zip(opening_b) {
                let (pa, pb) = (to_3d(points, &corners_a, p), to_3d(points_b, &corners_b, q));
                let d = pa - pb;
                let across = (d - normal * d.dot(normal)).length();
                assert!(across < thickness, "{m} face {face}: {across} mm apart across the face");
                assert!(d.length() < 2.0 * compensation, "{m} face {face}: {d}");
            }
            compared += 1;
        }
    }
    assert_eq!(compared, made);
}

#[test]
fn small_and_tagged_faces_get_no_opening() {
    let build = build_shapes(with_openings(3.0, 8.0), &shapes());
    // The icosphere's faces differ in size: at the median width, half are too small.
    let sphere = &build.models[0].mesh;
    let mut sizes = widths(sphere, 3.0);
    sizes.sort_by(f64::total_cmp);
    let median = sizes[sizes.len() / 2];
    let options = Openings { inset: 3.0, min_size: median, clear_of_tags: true };
    for (m, (nets, c)) in build.models.iter().zip(recut(&build, &options)) {
        assert_eq!(c.made + c.too_small + c.tagged + c.misfit, m.mesh.face_count(), "{c:?}");
        if m.name == "sphere" {
            assert!(c.too_small >= sizes.len() / 3 && c.made > 0, "{c:?}");
        }
        // Every face that has one is large enough, and every large one that is neither tagged
        // nor a misfit has one.
        let sizes = widths(&m.mesh, 3.0);
        let mut with = 0;
        for net in nets.layers.iter().flatten() {
            for face in net.faces.iter().filter(|f| f.opening.is_some()) {
                assert!(sizes[face.face.index()] >= median);
                with += 1;
            }
        }
        assert_eq!(with, 2 * c.made);
        assert_eq!(sizes.iter().filter(|&&s| s < median).count(), c.too_small);
    }
    // No face that carries a tag has an opening, in either layer.
    let mut tagged = 0;
    for piece in build.nesting.sheets.iter().flat_map(|s| &s.pieces) {
        let tag_face = piece
            .faces
            .iter()
            .find(|f| openings::clearance(&f.points, &[piece.tag.position]) >= 0.0)
            .expect("the tag lies in a face");
        assert!(tag_face.opening.is_none(), "{} face {:?}", piece.label, tag_face.face);
        tagged += 1;
    }
    assert!(tagged > 0);
    // A size no face reaches makes none at all.
    let none = build_shapes(with_openings(3.0, 500.0), &shapes());
    assert!(placed_openings(&none.layout()).is_empty());
    // Without tags, tagged faces get theirs.
    let untagged = Openings { clear_of_tags: false, min_size: 8.0, ..options };
    let c = counts(&build, &untagged);
    assert!(c.iter().all(|c| c.tagged == 0));
}

#[test]
fn verify_rejects_an_opening_that_leaves_its_face() {
    let build = build_shapes(with_openings(3.0, 8.0), &shapes());
    let layout = build.layout();
    assert!(twofold::verify::check_layout(&layout, 2.0).is_empty());
    let bad = |shift: f64| {
        let mut broken = layout.clone();
        let face = broken
            .sheets
            .iter_mut()
            .flat_map(|s| s.pieces.iter_mut())
            .flat_map(|p| p.placed.iter_mut())
            .find(|f| !f.openings.is_empty())
            .unwrap();
        // Move one corner of the opening onto (and past) the face's first corner.
        let corner = face.points[0];
        let target = &mut face.openings[0][0];
        let (dx, dy) = (target[0].0 - corner[0].0, target[1].0 - corner[1].0);
        *target = [Rounded(corner[0].0 - shift * dx), Rounded(corner[1].0 - shift * dy)];
        twofold::verify::check_layout(&broken, 2.0)
    };
    for shift in [0.0, 0.5] {
        let problems = bad(shift);
        // The opening leaves its face; a mating mark it now runs into is reported too.
        let outside = problems.iter().filter(|p| p.contains("is not inside the face")).count();
        assert_eq!(outside, 1, "{problems:?}");
        assert!(problems.iter().all(|p| p.contains("opening")), "{problems:?}");
    }
}

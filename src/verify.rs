//! Independent verification of a finished [`Layout`]: it trusts nothing the stages computed and
//! rechecks, from the layout file alone, that the strips fold back onto the surface.
//!
//! The same checks as `verify_layout.py`: the dual graph recomputed from the faces; per layer
//! every face in exactly one strip, folds that are dual edges forming a tree per strip; every
//! dual edge folded or reported unconnected; layers about `compensation` apart; every placed
//! face isometric to its offset face, one handedness per piece, folds coinciding in 2D; faces
//! inside the margins, not overlapping (exact predicates), pieces at least `spacing` apart; every
//! strip placed once on a sheet of its layer; every tag's and mating mark's text box inside its
//! face. Every build runs it before writing anything.
//!
//! Beyond `verify_layout.py` (which ignores them), face openings: every opening of a placed face
//! lies strictly inside that face, at least [`OPENING_CLEARANCE`] from each of its edges (faces
//! are convex, so that is polygon containment with a clearance), in both layers.

use std::collections::{BTreeMap, BTreeSet};

use rayon::prelude::*;

use crate::geom::{
    Bounds, DVec2, DVec3, boundary_distance, convex_separated_by, net_faces_overlap, signed_area,
};
use crate::output::{Layout, LayoutFace, LayoutLayer, LayoutModel, LayoutPiece, LayoutSheet};
use crate::union_find::UnionFind;

/// A strip's faces and folds, by (model, strip id).
type StripFaces = (Vec<u32>, Vec<[u32; 2]>);

/// A placed face: its piece, its mesh vertices, its points.
type SheetFace = (usize, Vec<u32>, Vec<DVec2>);

/// Bump when the checks change: a layout passed by an earlier version is checked again.
pub const VERSION: u32 = 3;

/// How far every opening must keep inside its face's edges, mm.
pub const OPENING_CLEARANCE: f64 = 0.05;

/// Absolute length tolerance, mm (as `verify_layout.py`).
const TOL_ABS: f64 = 1e-4;
/// Relative length tolerance.
const TOL_REL: f64 = 1e-6;

/// Checks a layout; returns every violation found (empty: the layout is right). The sheets are
/// checked in parallel, their findings taken in sheet order.
pub fn check_layout(layout: &Layout, spacing: f64) -> Vec<String> {
    let mut errors = Vec::new();
    let mut models = Models::default();
    for model in &layout.models {
        check_model(model, &mut models, &mut errors);
    }
    let sheets: Vec<SheetCheck> =
        layout.sheets.par_iter().map(|sheet| check_sheet(sheet, &models, spacing)).collect();
    let mut placed: BTreeMap<(String, String), usize> = BTreeMap::new();
    for sheet in sheets {
        for key in sheet.placed {
            *placed.entry(key).or_default() += 1;
        }
        errors.extend(sheet.errors);
    }
    for (key, _) in models.strip_layer {
        let n = placed.get(&key).copied().unwrap_or(0);
        if n != 1 {
            errors.push(format!("strip {}/{} placed {n} times", key.0, key.1));
        }
    }
    errors
}

/// What one sheet's check finds: the strips it places, by (model, strip id), and its
/// violations.
struct SheetCheck {
    placed: Vec<(String, String)>,
    errors: Vec<String>,
}

/// What the models' checks learn that the sheets' checks need, from the models that pass the
/// first checks.
#[derive(Default)]
struct Models {
    /// Each strip's layer (`A` or `B`), by (model, strip id).
    strip_layer: BTreeMap<(String, String), String>,
    /// Each layer's offset vertices, by (model, layer).
    offsets: BTreeMap<(String, String), Vec<DVec3>>,
    /// Each strip's faces and folds, by (model, strip id).
    strip_faces: BTreeMap<(String, String), StripFaces>,
    /// Each model's faces, by model.
    faces_of: BTreeMap<String, Vec<Vec<u32>>>,
}

/// What one model's strip checks gather across both of its layers.
struct Folds {
    /// The model's dual edges, recomputed from its faces: sorted, each once.
    edges: Vec<(u32, u32)>,
    /// Per dual edge (as `edges` orders them), whether either layer folds it.
    covered: Vec<bool>,
    /// The strip ids met so far, in either layer.
    ids: BTreeSet<String>,
}

/// One model: its faces, each layer's offset mesh and strips, its coverage and the layers'
/// distance. A model whose faces are unreadable is checked no further.
fn check_model(model: &LayoutModel, models: &mut Models, errors: &mut Vec<String>) {
    let name = &model.name;
    let nv = model.vertices.len();
    if model.faces.iter().any(|f| f.len() < 3 || f.iter().any(|&v| v as usize >= nv)) {
        errors.push(format!("{name}: a face has bad vertex indices"));
        return;
    }
    models.faces_of.insert(name.clone(), model.faces.clone());
    let edges = dual_edges(&model.faces);
    let covered = vec![false; edges.len()];
    let mut folds = Folds { edges, covered, ids: BTreeSet::new() };
    for (letter, layer) in [("A", &model.layers.a), ("B", &model.layers.b)] {
        let points: Vec<DVec3> =
            layer.vertices.iter().map(|p| DVec3::new(p[0].0, p[1].0, p[2].0)).collect();
        if points.len() != nv || points.iter().any(|p| !p.is_finite()) {
            errors.push(format!(
                "{name}/{letter}: offset mesh has {} vertices, model has {nv}",
                points.len()
            ));
            continue;
        }
        models.offsets.insert((name.clone(), letter.to_string()), points);
        check_layer_strips(model, letter, layer, &mut folds, models, errors);
    }
    check_coverage(model, &folds, errors);
    check_compensation(model, models, errors);
}

/// One layer's strips: unique ids, faces in range and each in exactly one strip, folds that are
/// dual edges inside their strip forming a tree of its faces.
fn check_layer_strips(
    model: &LayoutModel,
    letter: &str,
    layer: &LayoutLayer,
    folds: &mut Folds,
    models: &mut Models,
    errors: &mut Vec<String>,
) {
    let name = &model.name;
    let nf = model.faces.len();
    let mut seen = vec![0u32; nf];
    let mut trees = UnionFind::new(nf);
    // Per face, the number (from 1) of the last strip that holds it.
    let mut holder = vec![0usize; nf];
    for (number, strip) in (1..).zip(&layer.strips) {
        if !folds.ids.insert(strip.id.clone()) {
            errors.push(format!("{name}: strip id {} is used twice", strip.id));
        }
        models.strip_layer.insert((name.clone(), strip.id.clone()), letter.to_string());
        models
            .strip_faces
            .insert((name.clone(), strip.id.clone()), (strip.faces.clone(), strip.folds.clone()));
        for &f in &strip.faces {
            match seen.get_mut(f as usize) {
                Some(s) => {
                    *s += 1;
                    holder[f as usize] = number;
                }
                None => errors.push(format!("{name}/{}: face {f} out of range", strip.id)),
            }
        }
        let inside = |f: u32| holder.get(f as usize) == Some(&number);
        for &[a, b] in &strip.folds {
            let e = (a.min(b), a.max(b));
            let Ok(edge) = folds.edges.binary_search(&e) else {
                errors.push(format!("{name}/{}: fold {a}-{b} is not a dual edge", strip.id));
                continue;
            };
            if !inside(a) || !inside(b) {
                errors.push(format!("{name}/{}: fold {a}-{b} leaves the strip", strip.id));
            }
            if !trees.union(a as usize, b as usize) {
                errors.push(format!("{name}/{}: folds form a cycle at {a}-{b}", strip.id));
            }
            folds.covered[edge] = true;
        }
        if strip.folds.len() + 1 != strip.faces.len() {
            errors.push(format!(
                "{name}/{}: {} folds do not connect {} faces",
                strip.id,
                strip.folds.len(),
                strip.faces.len()
            ));
        }
    }
    if let Some(f) = seen.iter().position(|&k| k != 1) {
        errors.push(format!("{name}/{letter}: face {f} appears in {} strips", seen[f]));
    }
}

/// Every dual edge is folded in a layer or reported unconnected, never both.
fn check_coverage(model: &LayoutModel, folds: &Folds, errors: &mut Vec<String>) {
    let name = &model.name;
    let unconnected: BTreeSet<(u32, u32)> =
        model.unconnected.iter().map(|&[a, b]| (a.min(b), a.max(b))).collect();
    let covered = |e: &(u32, u32)| folds.edges.binary_search(e).is_ok_and(|k| folds.covered[k]);
    if unconnected.iter().any(covered) {
        errors.push(format!("{name}: an edge reported unconnected is folded"));
    }
    let missing = (folds.edges.iter().zip(&folds.covered))
        .filter(|&(e, &folded)| !folded && !unconnected.contains(e))
        .count();
    if missing > 0 {
        errors
            .push(format!("{name}: {missing} dual edges neither folded nor reported unconnected"));
    }
}

/// The two layers' offset meshes lie about `compensation` apart (on average over the vertices).
fn check_compensation(model: &LayoutModel, models: &Models, errors: &mut Vec<String>) {
    let name = &model.name;
    let nv = model.vertices.len();
    let offsets = &models.offsets;
    if let (Some(a), Some(b)) =
        (offsets.get(&(name.clone(), "A".into())), offsets.get(&(name.clone(), "B".into())))
    {
        let mean = a.iter().zip(b).map(|(p, q)| p.distance(*q)).sum::<f64>() / nv.max(1) as f64;
        let c = model.compensation.0;
        if (c > 0.0 && !(0.5 * c..=2.0 * c).contains(&mean)) || (c == 0.0 && mean > 1e-6) {
            errors.push(format!(
                "{name}: layers are {mean:.4} mm apart on average, compensation is {c} mm"
            ));
        }
    }
}

/// One sheet: every piece a strip of the sheet's layer, checked as placed ([`check_piece`],
/// the pieces in parallel); then its faces' overlaps and spacing.
fn check_sheet(sheet: &LayoutSheet, models: &Models, spacing: f64) -> SheetCheck {
    let placed = sheet.pieces.iter().map(|p| (p.model.clone(), p.strip.clone())).collect();
    let pieces: Vec<(Vec<SheetFace>, Vec<String>)> = sheet
        .pieces
        .par_iter()
        .enumerate()
        .map(|(pi, piece)| {
            let (mut polygons, mut errors) = (Vec::new(), Vec::new());
            let key = (piece.model.clone(), piece.strip.clone());
            if models.strip_layer.get(&key) == Some(&sheet.layer) {
                check_piece(sheet, pi, piece, models, &mut polygons, &mut errors);
            } else {
                errors.push(format!(
                    "sheet {}: strip {}/{} is not of layer {}",
                    sheet.id, piece.model, piece.strip, sheet.layer
                ));
            }
            (polygons, errors)
        })
        .collect();
    let mut polygons: Vec<SheetFace> = Vec::new();
    let mut errors = Vec::new();
    for (faces, found) in pieces {
        polygons.extend(faces);
        errors.extend(found);
    }
    check_sheet_overlaps(&sheet.id, &polygons, spacing, &mut errors);
    SheetCheck { placed, errors }
}

/// One piece (the `pi`-th of its sheet): each placed face checked ([`check_isometric`], [`check_face_on_sheet`]) and
/// added to `polygons`, its texts inside their faces, its faces its strip's, its folds unbroken.
fn check_piece(
    sheet: &LayoutSheet,
    pi: usize,
    piece: &LayoutPiece,
    models: &Models,
    polygons: &mut Vec<SheetFace>,
    errors: &mut Vec<String>,
) {
    let (Some(points3), Some(faces)) = (
        models.offsets.get(&(piece.model.clone(), sheet.layer.clone())),
        models.faces_of.get(&piece.model),
    ) else {
        return;
    };
    let mut handedness = None;
    let mut at: Vec<((u32, u32), DVec2)> = Vec::new();
    for pf in &piece.placed {
        let Some(fv) = faces.get(pf.face as usize) else {
            errors.push(format!("{}/{}: face {} out of range", piece.model, piece.strip, pf.face));
            continue;
        };
        let pts: Vec<DVec2> = pf.points.iter().map(|p| DVec2::new(p[0].0, p[1].0)).collect();
        if pts.len() != fv.len() || pts.iter().any(|p| !p.is_finite()) {
            errors
                .push(format!("{}/{}: face {} has bad points", piece.model, piece.strip, pf.face));
            continue;
        }
        check_isometric(piece, pf, fv, &pts, points3, errors);
        let sign = signed_area(&pts) > 0.0;
        if *handedness.get_or_insert(sign) != sign {
            errors.push(format!(
                "{}/{}: face {} is mirrored against its piece",
                piece.model, piece.strip, pf.face
            ));
        }
        check_face_on_sheet(sheet, piece, pf, &pts, errors);
        at.extend(fv.iter().zip(&pts).map(|(&v, &p)| ((pf.face, v), p)));
        polygons.push((pi, fv.clone(), pts));
    }
    check_texts(piece, errors);
    let key = (piece.model.clone(), piece.strip.clone());
    if let Some((strip_faces, folds)) = models.strip_faces.get(&key) {
        // By (face, vertex); where a face is placed twice (an error found below), its last.
        at.sort_by_key(|&(key, _)| key);
        let at = |key: (u32, u32)| {
            let k = at.partition_point(|e| e.0 <= key);
            (k > 0 && at[k - 1].0 == key).then(|| at[k - 1].1)
        };
        check_piece_is_its_strip(piece, faces, strip_faces, folds, at, errors);
    }
}

/// A placed face (its mesh vertices `fv`, its points `pts`) is isometric to its face on the
/// layer's offset mesh (`points3`).
fn check_isometric(
    piece: &LayoutPiece,
    pf: &LayoutFace,
    fv: &[u32],
    pts: &[DVec2],
    points3: &[DVec3],
    errors: &mut Vec<String>,
) {
    for i in 0..fv.len() {
        for j in i + 1..fv.len() {
            let d3 = points3[fv[i] as usize].distance(points3[fv[j] as usize]);
            let d2 = pts[i].distance(pts[j]);
            if (d3 - d2).abs() > TOL_ABS + TOL_REL * d3 {
                errors.push(format!(
                    "{}/{}: face {} is not isometric ({d2:.6} vs {d3:.6} mm)",
                    piece.model, piece.strip, pf.face
                ));
            }
        }
    }
}

/// A placed face (its points `pts`) lies inside the sheet's margins, and each of its openings
/// inside it, at least [`OPENING_CLEARANCE`] from its edges.
fn check_face_on_sheet(
    sheet: &LayoutSheet,
    piece: &LayoutPiece,
    pf: &LayoutFace,
    pts: &[DVec2],
    errors: &mut Vec<String>,
) {
    let (w, h, m) = (sheet.width.0, sheet.height.0, sheet.margin.0);
    if pts.iter().any(|p| {
        p.x < m - TOL_ABS || p.y < m - TOL_ABS || p.x > w - m + TOL_ABS || p.y > h - m + TOL_ABS
    }) {
        errors.push(format!(
            "sheet {}: {}/{} face {} leaves the printable area",
            sheet.id, piece.model, piece.strip, pf.face
        ));
    }
    for opening in &pf.openings {
        let hole: Vec<DVec2> = opening.iter().map(|p| DVec2::new(p[0].0, p[1].0)).collect();
        let clearance = crate::stage::openings::clearance(pts, &hole);
        if hole.len() < 3
            || hole.iter().any(|p| !p.is_finite())
            || clearance.is_nan()
            || clearance < OPENING_CLEARANCE
        {
            errors.push(format!(
                "{}/{}: an opening of face {} is not inside the face ({clearance:.4} \
                 mm from its edges, at least {OPENING_CLEARANCE} mm needed)",
                piece.model, piece.strip, pf.face
            ));
        }
    }
}

/// A piece places exactly its strip's faces, each once, and every fold's two faces meet along
/// it (`at`: each placed face's points by (face, mesh vertex)).
fn check_piece_is_its_strip(
    piece: &LayoutPiece,
    faces: &[Vec<u32>],
    strip_faces: &[u32],
    folds: &[[u32; 2]],
    at: impl Fn((u32, u32)) -> Option<DVec2>,
    errors: &mut Vec<String>,
) {
    let placed_faces: BTreeSet<u32> = piece.placed.iter().map(|p| p.face).collect();
    if placed_faces.len() != piece.placed.len() || placed_faces.iter().ne(strip_faces.iter()) {
        errors.push(format!(
            "{}/{}: placed faces differ from the strip's faces",
            piece.model, piece.strip
        ));
    }
    for &[a, b] in folds {
        // A fold naming a face out of range was reported with the strip.
        for &v in faces.get(a as usize).map(Vec::as_slice).unwrap_or_default() {
            if let (Some(p), Some(q)) = (at((a, v)), at((b, v)))
                && p.distance(q) > TOL_ABS * 10.0
            {
                errors.push(format!("{}/{}: fold {a}-{b} is torn apart", piece.model, piece.strip));
            }
        }
    }
}

/// Every tag's and mark's text box (`height` × `width` around `position`, the baseline along
/// a unit `direction`) lies inside the placed face it names.
fn check_texts(piece: &LayoutPiece, errors: &mut Vec<String>) {
    let what = |i: usize| if i == 0 { "tag" } else { "mark" };
    let texts = piece.tag.iter().map(|t| (0, t)).chain(piece.marks.iter().map(|t| (1, t)));
    for (kind, t) in texts {
        let name = format!("{}/{}: {} `{}`", piece.model, piece.strip, what(kind), t.text);
        let Some(face) = piece.placed.iter().find(|f| f.face == t.face) else {
            errors.push(format!("{name} names face {}, not of the piece", t.face));
            continue;
        };
        let pts: Vec<DVec2> = face.points.iter().map(|p| DVec2::new(p[0].0, p[1].0)).collect();
        let direction = DVec2::new(t.direction[0].0, t.direction[1].0);
        let centre = DVec2::new(t.position[0].0, t.position[1].0);
        let (height, width) = (t.height.0, t.width.0);
        let finite = centre.is_finite() && height.is_finite() && width.is_finite();
        if !finite || (direction.length() - 1.0).abs() > 1e-4 || height <= 0.0 || width < 0.0 {
            errors.push(format!("{name} has a bad box"));
            continue;
        }
        let along = direction * (width / 2.0);
        let up = DVec2::new(direction.y, -direction.x) * (height / 2.0);
        let corners =
            [centre - along - up, centre + along - up, centre + along + up, centre - along + up];
        let sign = if signed_area(&pts) < 0.0 { -1.0 } else { 1.0 };
        let n = pts.len();
        let outside = corners.iter().any(|&c| {
            (0..n).any(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % n]);
                let length = a.distance(b);
                length > 0.0 && sign * (b - a).perp_dot(c - a) / length < -TOL_ABS
            })
        });
        if outside {
            errors.push(format!("{name} leaves face {}", t.face));
        }
        for opening in &face.openings {
            let hole: Vec<DVec2> = opening.iter().map(|p| DVec2::new(p[0].0, p[1].0)).collect();
            if convex_overlap(&corners, &hole) {
                errors.push(format!("{name} runs into the opening of face {}", t.face));
            }
        }
    }
}

/// Whether two convex polygons (either orientation) overlap by more than [`TOL_ABS`]: no edge
/// normal of either separates them (separating axes).
fn convex_overlap(p: &[DVec2], q: &[DVec2]) -> bool {
    let axes = |poly: &[DVec2]| -> Vec<DVec2> {
        (0..poly.len())
            .filter_map(|i| (poly[(i + 1) % poly.len()] - poly[i]).perp().try_normalize())
            .collect()
    };
    let span = |poly: &[DVec2], axis: DVec2| {
        poly.iter()
            .map(|v| v.dot(axis))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
    };
    !axes(p).into_iter().chain(axes(q)).any(|axis| {
        let ((a0, a1), (b0, b1)) = (span(p, axis), span(q, axis));
        a1 <= b0 + TOL_ABS || b1 <= a0 + TOL_ABS
    })
}

/// The dual edges of a list of faces: for every mesh edge of exactly two different faces,
/// that pair, smaller face first.
fn dual_edges(faces: &[Vec<u32>]) -> Vec<(u32, u32)> {
    // Each face's sides as (mesh edge, face), sorted: the faces of one mesh edge side by side.
    let mut sides: Vec<((u32, u32), u32)> = Vec::new();
    for (f, fv) in faces.iter().enumerate() {
        for i in 0..fv.len() {
            let (a, b) = (fv[i], fv[(i + 1) % fv.len()]);
            sides.push(((a.min(b), a.max(b)), f as u32));
        }
    }
    sides.sort_unstable();
    let mut edges: Vec<(u32, u32)> = sides
        .chunk_by(|x, y| x.0 == y.0)
        .filter(|fs| fs.len() == 2 && fs[0].1 != fs[1].1)
        .map(|fs| (fs[0].1, fs[1].1))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges
}

/// Faces on one sheet must not overlap; faces of different pieces must keep `spacing`.
fn check_sheet_overlaps(
    sheet: &str,
    polygons: &[SheetFace],
    spacing: f64,
    errors: &mut Vec<String>,
) {
    // Counter-clockwise copies for the convex tests (sheet faces are clockwise, y down).
    let ccw: Vec<Vec<DVec2>> = polygons
        .iter()
        .map(
            |(_, _, p)| {
                if signed_area(p) < 0.0 { p.iter().rev().copied().collect() } else { p.clone() }
            },
        )
        .collect();
    let boxes: Vec<Bounds> = ccw.iter().map(|p| Bounds::of(p.iter().copied())).collect();
    let bad: Vec<(usize, usize, &str)> = near_pairs(&boxes, spacing.max(0.0))
        .into_par_iter()
        .filter_map(|(i, j)| {
            let different_pieces = polygons[i].0 != polygons[j].0;
            // Faces of one piece sharing a mesh vertex may be placed along different fold
            // paths and so touch only up to rounding; every other pair is tested exactly.
            let share =
                !different_pieces && polygons[i].1.iter().any(|v| polygons[j].1.contains(v));
            let what = if net_faces_overlap(&ccw[i], &ccw[j], share) {
                "overlap"
            } else if different_pieces
                && spacing > 0.0
                && !convex_separated_by(&ccw[i], &ccw[j], spacing - 1e-3)
                && boundary_distance(&ccw[i], &ccw[j]) < spacing - 1e-3
            {
                "are closer than the spacing"
            } else {
                return None;
            };
            Some((polygons[i].0, polygons[j].0, what))
        })
        .collect();
    for (a, b, what) in bad.into_iter().take(5) {
        errors.push(format!("sheet {sheet}: faces of pieces {a} and {b} {what}"));
    }
}

/// The pairs `(i, j)`, `i < j`, of boxes closer than `reach` in both x and y (each grown by
/// `reach` meets the other), in order. A grid of square cells buckets the boxes grown by half
/// the reach; a pair is taken in the first cell (by row, then column) both meet, so once. The
/// cells are about as large as most boxes, so a box meets few cells and a cell holds few
/// boxes: the work grows with the boxes, not with their pairs.
fn near_pairs(boxes: &[Bounds], reach: f64) -> Vec<(usize, usize)> {
    let half = reach / 2.0;
    let mut extents: Vec<f64> =
        boxes.iter().map(|b| b.size().x.max(b.size().y)).filter(|e| e.is_finite()).collect();
    extents.sort_by(f64::total_cmp);
    // Nine boxes in ten span at most two cells each way; larger ones span more, and where a
    // few are much larger than the rest the cells grow until the boxes meet at most 16 each
    // on average.
    let typical = extents.get(extents.len() * 9 / 10).copied().unwrap_or(0.0);
    let mut cell = (typical + reach).max(1e-3);
    let memberships =
        |cell: f64| -> f64 { extents.iter().map(|e| ((e + reach) / cell + 2.0).powi(2)).sum() };
    while memberships(cell) > 16.0 * boxes.len() as f64 {
        cell *= 2.0;
    }
    let origin = boxes.iter().fold(DVec2::splat(f64::INFINITY), |m, b| m.min(b.min));
    let range = |b: &Bounds| {
        let lo = ((b.min - half - origin) / cell).floor();
        let hi = ((b.max + half - origin) / cell).floor();
        // Cell indices fit an i64 for any sheet a build can have (the faces' points were
        // checked finite before they came here).
        (lo.x as i64, lo.y as i64, hi.x as i64, hi.y as i64)
    };
    let ranges: Vec<(i64, i64, i64, i64)> = boxes.iter().map(range).collect();
    let mut members: Vec<((i64, i64), usize)> = Vec::new();
    for (i, &(x0, y0, x1, y1)) in ranges.iter().enumerate() {
        for y in y0..=y1 {
            for x in x0..=x1 {
                members.push(((y, x), i));
            }
        }
    }
    members.sort_unstable();
    let near = |a: &Bounds, b: &Bounds| {
        a.max.x + reach > b.min.x
            && b.max.x + reach > a.min.x
            && a.max.y + reach > b.min.y
            && b.max.y + reach > a.min.y
    };
    let mut pairs = Vec::new();
    for group in members.chunk_by(|a, b| a.0 == b.0) {
        let (y, x) = group[0].0;
        for (k, &(_, i)) in group.iter().enumerate() {
            for &(_, j) in &group[k + 1..] {
                let (a, b) = (ranges[i], ranges[j]);
                // The first cell both meet.
                if (a.1.max(b.1), a.0.max(b.0)) == (y, x) && near(&boxes[i], &boxes[j]) {
                    pairs.push((i.min(j), i.max(j)));
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random boxes of mixed sizes.
    fn boxes(seed: u64, n: usize) -> Vec<Bounds> {
        let mut unit = crate::geom::units(seed);
        (0..n)
            .map(|_| {
                let min = DVec2::new(unit() * 200.0, unit() * 120.0);
                // Most small, some large, a few degenerate.
                let scale = if unit() < 0.1 { 60.0 } else { 4.0 };
                let size = DVec2::new(unit() * scale, unit() * scale) * f64::from(unit() > 0.05);
                Bounds { min, max: min + size }
            })
            .collect()
    }

    #[test]
    fn near_pairs_are_every_pair_of_boxes_within_reach() {
        for (seed, n, reach) in [(1, 300, 2.0), (2, 500, 0.0), (3, 200, 10.0), (4, 1, 2.0)] {
            let boxes = boxes(seed, n);
            let mut all = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    let (a, b) = (&boxes[i], &boxes[j]);
                    if a.max.x + reach > b.min.x
                        && b.max.x + reach > a.min.x
                        && a.max.y + reach > b.min.y
                        && b.max.y + reach > a.min.y
                    {
                        all.push((i, j));
                    }
                }
            }
            assert!(n < 2 || !all.is_empty());
            assert_eq!(near_pairs(&boxes, reach), all, "seed {seed}");
        }
        assert!(near_pairs(&[], 2.0).is_empty());
    }
}

//! Material figures (issue 11): `report.json`'s sheets, area bounds, densities, fills and
//! turnings equal what is recomputed here from `layout.json` alone, by code of its own (a hull,
//! the rectangle on each hull edge, the centreline from the strips' folds); the smallest
//! rectangle against a fine sweep of angles; the centreline of constructed bands (straight: no
//! turning; along an arc: the arc's angle); and every example's report against
//! `../shared/tools/sheet_bound.py`, which reads `layout.json` only.
//!
//! Property tests run with a fixed seed and no persisted failures, so CI runs the same cases.

use std::collections::BTreeMap;
use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

use twofold::geom::{DVec2, DVec3, Rotation};
use twofold::manifest::{NestPacker, StripChoice, StripShape};
use twofold::mesh::{FaceId, Mesh};
use twofold::output::{Layout, LayoutSheet, Report};
use twofold::shapes;
use twofold::stage::dual::{ConnectionId, dual_graph};
use twofold::stage::material::{centreline, smallest_rectangle, turning};
use twofold::stage::strips::Strip;
use twofold::stage::unfold::NetFace;

use crate::common;

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x11_5eed),
        failure_persistence: None,
        max_shrink_iters: 256,
        ..Config::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Recomputing the figures from layout.json.

fn point(p: &[twofold::output::Rounded; 2]) -> DVec2 {
    DVec2::new(p[0].0, p[1].0)
}

fn shoelace(points: &[DVec2]) -> f64 {
    let n = points.len();
    let twice: f64 = (0..n).map(|i| points[i].perp_dot(points[(i + 1) % n])).sum();
    twice.abs() / 2.0
}

/// Monotone chain, collinear points dropped (as `sheet_bound.py` does).
fn hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    let mut lower: Vec<DVec2> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<DVec2> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The smallest rectangle with a side on a hull edge: (area, long side, short side); of equal
/// areas (within 1e-9), the longest.
fn rectangle(points: &[DVec2]) -> (f64, f64, f64) {
    let hull = hull(points);
    let mut all = Vec::new();
    for i in 0..hull.len() {
        let d = hull[(i + 1) % hull.len()] - hull[i];
        if d.length() == 0.0 {
            continue;
        }
        let u = d / d.length();
        let s: Vec<f64> = hull.iter().map(|p| p.dot(u)).collect();
        let t: Vec<f64> = hull.iter().map(|p| u.perp_dot(*p)).collect();
        let extent = |v: &[f64]| {
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let (a, b) = (extent(&s), extent(&t));
        all.push((a * b, a.max(b), a.min(b)));
    }
    let smallest = all.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
    let mut best = (0.0, 0.0, 0.0);
    for r in all {
        if r.0 <= smallest * (1.0 + 1e-9) && r.1 > best.1 {
            best = r;
        }
    }
    best
}

/// The angle between two vectors in degrees: the platform's `atan2` is fine for a test, which
/// compares within a tolerance (clippy.toml bans it in twofold for bit-identical outputs).
#[allow(clippy::disallowed_methods)]
fn angle(a: DVec2, b: DVec2) -> f64 {
    a.perp_dot(b).atan2(a.dot(b)).abs().to_degrees()
}

fn polyline_turning(points: &[DVec2]) -> f64 {
    let segments: Vec<DVec2> = points.windows(2).map(|w| w[1] - w[0]).collect();
    segments.windows(2).map(|w| angle(w[0], w[1])).sum()
}

/// From one face: each face's depth, and its predecessor with the fold point between them.
type Walk = (BTreeMap<u32, usize>, BTreeMap<u32, (u32, DVec2)>);

/// The turnings of every longest path (most faces) of a strip, from its folds and placed
/// faces: for a chain just one, for a tree each diameter's.
fn longest_path_turnings(
    faces: &[Vec<u32>],
    folds: &[[u32; 2]],
    placed: &BTreeMap<u32, Vec<DVec2>>,
) -> Vec<f64> {
    // Fold midpoints, from the corners the two faces share.
    let mut next: BTreeMap<u32, Vec<(u32, DVec2)>> = BTreeMap::new();
    for &[f, g] in folds {
        let corners: Vec<usize> = (0..faces[f as usize].len())
            .filter(|&i| faces[g as usize].contains(&faces[f as usize][i]))
            .collect();
        assert_eq!(corners.len(), 2, "faces {f} and {g} share one edge");
        let at = &placed[&f];
        let middle = (at[corners[0]] + at[corners[1]]) / 2.0;
        next.entry(f).or_default().push((g, middle));
        next.entry(g).or_default().push((f, middle));
    }
    // From every face, each other face's predecessor on the way there (a tree has one way).
    let nodes: Vec<u32> = placed.keys().copied().collect();
    let walks: Vec<Walk> = nodes
        .iter()
        .map(|&from| {
            let mut depth = BTreeMap::from([(from, 0usize)]);
            let mut parent = BTreeMap::new();
            let mut queue = std::collections::VecDeque::from([from]);
            while let Some(f) = queue.pop_front() {
                for &(g, m) in next.get(&f).into_iter().flatten() {
                    if !depth.contains_key(&g) {
                        depth.insert(g, depth[&f] + 1);
                        parent.insert(g, (f, m));
                        queue.push_back(g);
                    }
                }
            }
            (depth, parent)
        })
        .collect();
    let most = walks.iter().flat_map(|(d, _)| d.values().copied()).max().unwrap_or(0);
    let mut longest: Vec<Vec<DVec2>> = Vec::new();
    for (k, (depth, parent)) in walks.iter().enumerate() {
        for (&to, _) in depth.iter().filter(|(to, d)| **d == most && **to >= nodes[k]) {
            let mut points = Vec::new();
            let mut at = to;
            while let Some(&(p, m)) = parent.get(&at) {
                points.push(m);
                at = p;
            }
            longest.push(points);
        }
    }
    longest.iter().map(|p| polyline_turning(p)).collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

fn printable(sheet: &LayoutSheet) -> f64 {
    (sheet.width.0 - 2.0 * sheet.margin.0) * (sheet.height.0 - 2.0 * sheet.margin.0)
}

/// The sheets `area` needs at `density`, as `sheet_bound.py` counts them.
fn needed(area: f64, printable: f64, density: f64) -> usize {
    if area <= 0.0 {
        return 0;
    }
    ((area / (density * printable) - 1e-9).ceil() as usize).max(1)
}

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance * (1.0 + a.abs().max(b.abs()))
}

/// Checks every material figure of `report` against `layout`, recomputed here.
fn check_report(layout: &Layout, report: &Report) -> Result<(), TestCaseError> {
    let figures = &report.build.material_use;
    let mut fills: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let mut pieces_seen = 0;
    for (letter, layer) in [("A", &figures.a), ("B", &figures.b)] {
        let sheets: Vec<&LayoutSheet> =
            layout.sheets.iter().filter(|s| s.layer == letter).collect();
        let area_of = |sheet: &LayoutSheet| -> f64 {
            sheet
                .pieces
                .iter()
                .flat_map(|p| &p.placed)
                .map(|f| shoelace(&f.points.iter().map(point).collect::<Vec<_>>()))
                .sum()
        };
        let area: f64 = sheets.iter().map(|s| area_of(s)).sum();
        prop_assert_eq!(layer.sheets, sheets.len(), "layer {}", letter);
        let one = sheets.first().map_or(layer.printable_area.0, |s| printable(s));
        prop_assert!(close(layer.printable_area.0, one, 1e-7));
        prop_assert!(
            close(layer.face_area.0, area, 1e-7),
            "{} {} {}",
            letter,
            layer.face_area.0,
            area
        );
        prop_assert_eq!(layer.area_bound, needed(area, one, 1.0));
        prop_assert_eq!(layer.area_bound_60, needed(area, one, 0.6));
        prop_assert!(close(layer.area_in_sheets.0, area / one, 1e-6));
        let density = if sheets.is_empty() { 0.0 } else { area / (one * sheets.len() as f64) };
        prop_assert!(close(layer.printable_density.0, density, 1e-6));
        for sheet in &sheets {
            let own = report.build.nesting.sheets.iter().find(|s| s.id == sheet.id).unwrap();
            prop_assert!(close(own.printable_density.0, area_of(sheet) / printable(sheet), 1e-6));
        }
        let pieces: usize = sheets.iter().map(|s| s.pieces.len()).sum();
        prop_assert_eq!(layer.pieces, pieces);
        pieces_seen += pieces;
    }
    prop_assert_eq!(figures.total.pieces, pieces_seen);
    prop_assert_eq!(figures.total.sheets, layout.sheets.len());
    prop_assert_eq!(figures.total.area_bound, figures.a.area_bound + figures.b.area_bound);

    // Per piece: where it is, its shape, its centreline.
    for (model, model_report) in layout.models.iter().zip(&report.models) {
        for (letter, strips, reported) in [
            ("A", &model.layers.a.strips, &model_report.pieces.a),
            ("B", &model.layers.b.strips, &model_report.pieces.b),
        ] {
            let ids: Vec<&str> = strips.iter().map(|s| s.id.as_str()).collect();
            let listed: Vec<&str> = reported.iter().map(|p| p.strip.as_str()).collect();
            prop_assert_eq!(
                ids,
                listed,
                "every strip of {} {} once, in order",
                &model.name,
                letter
            );
            for (strip, piece) in strips.iter().zip(reported) {
                let (sheet, placed) = layout
                    .sheets
                    .iter()
                    .find_map(|s| {
                        s.pieces
                            .iter()
                            .find(|p| p.model == model.name && p.strip == strip.id)
                            .map(|p| (s, p))
                    })
                    .unwrap();
                prop_assert_eq!(&sheet.layer, letter);
                prop_assert_eq!(&piece.sheet, &sheet.id);
                prop_assert_eq!(piece.faces, strip.faces.len());
                let faces: BTreeMap<u32, Vec<DVec2>> = placed
                    .placed
                    .iter()
                    .map(|f| (f.face, f.points.iter().map(point).collect()))
                    .collect();
                let area: f64 = faces.values().map(|p| shoelace(p)).sum();
                let all: Vec<DVec2> = faces.values().flatten().copied().collect();
                let (rect, length, width) = rectangle(&all);
                prop_assert!(close(piece.area.0, area, 1e-7));
                prop_assert!(close(piece.length.0, length, 1e-6), "{} {}", piece.length.0, length);
                prop_assert!(close(piece.width.0, width, 1e-6), "{} {}", piece.width.0, width);
                prop_assert!(
                    close(piece.fill.0, area / rect, 1e-6),
                    "{} {}",
                    piece.fill.0,
                    area / rect
                );
                fills.entry(letter).or_default().push(piece.fill.0);
                let turnings = longest_path_turnings(&model.faces, &strip.folds, &faces);
                let tolerance = 1e-4 * (strip.faces.len() as f64 + 1.0);
                prop_assert!(
                    turnings.iter().any(|t| (t - piece.turning.0).abs() <= tolerance),
                    "{} {}: turning {} not among the longest paths' {:?}",
                    &model.name,
                    &strip.id,
                    piece.turning.0,
                    turnings
                );
            }
        }
    }
    let all: Vec<f64> = fills.values().flatten().copied().collect();
    prop_assert!(close(figures.total.fill_median.0, median(all), 1e-6));
    prop_assert!(close(
        figures.a.fill_median.0,
        median(fills.remove("A").unwrap_or_default()),
        1e-6
    ));
    prop_assert!(close(
        figures.b.fill_median.0,
        median(fills.remove("B").unwrap_or_default()),
        1e-6
    ));
    Ok(())
}

/// A small random model: a jittered triangulated grid, a hypar, an icosphere or a grid of
/// quads.
fn small_shape() -> impl Strategy<Value = (String, shapes::MeshData)> {
    prop_oneof![
        (3usize..=10, 3usize..=10, 8.0..30.0f64, 0.0..0.2f64, any::<u64>()).prop_map(
            |(nx, ny, cell, jitter, seed)| {
                let grid = shapes::quad_grid(nx, ny, cell);
                let faces = grid
                    .faces
                    .iter()
                    .flat_map(|q| [vec![q[0], q[1], q[2]], vec![q[0], q[2], q[3]]])
                    .collect();
                let lifted = grid
                    .vertices
                    .iter()
                    .map(|v| DVec3::new(v.x, v.y, (v.x * v.x - v.y * v.y) / (cell * 20.0)))
                    .collect();
                let shape = shapes::MeshData { vertices: lifted, faces };
                (format!("grid {nx}x{ny}"), shapes::jitter(&shape, jitter * cell, seed))
            }
        ),
        (1usize..=5).prop_map(|half| ("hypar".to_owned(), shapes::hypar_triangular(2 * half))),
        (1u32..=2, 20.0..80.0f64).prop_map(|(s, r)| ("sphere".to_owned(), shapes::icosphere(s, r))),
        (2usize..=6, 2usize..=6, 10.0..40.0f64)
            .prop_map(|(nx, ny, cell)| ("quads".to_owned(), shapes::quad_grid(nx, ny, cell))),
    ]
}

proptest! {
    #![proptest_config(config(24))]

    /// Random small meshes (one model or two sharing the sheets), sheets, packers and strip
    /// shapes through the whole pipeline: every material figure of the report equals the one
    /// recomputed from the layout.
    #[test]
    fn report_figures_equal_those_recomputed_from_the_layout(
        shapes in prop::collection::vec(small_shape(), 1..=2),
        width in 180.0..420.0f64,
        aspect in 0.6..1.0f64,
        shelf in any::<bool>(),
        tree in any::<bool>(),
    ) {
        let mut project = common::project(width, width * aspect);
        if shelf {
            project.nesting.packer = NestPacker::Shelf;
        }
        let named: Vec<(String, shapes::MeshData)> =
            shapes.into_iter().enumerate().map(|(k, (n, s))| (format!("{n} {k}"), s)).collect();
        let borrowed: Vec<(&str, shapes::MeshData)> =
            named.iter().map(|(n, s)| (n.as_str(), s.clone())).collect();
        let shape = if tree { StripShape::Tree } else { StripShape::Chain };
        let build = common::build_shapes_with(
            project,
            &borrowed,
            StripChoice { shape, ..StripChoice::default() },
        );
        let layout = build.layout();
        // As written: the report read back from its JSON.
        let file = build.outputs.iter().find(|f| f.path.as_os_str() == "report.json").unwrap();
        let report: Report = serde_json::from_slice(&file.bytes).unwrap();
        check_report(&layout, &report)?;
    }
}

// ---------------------------------------------------------------------------------------------
// The smallest rectangle against a sweep of angles.

/// The smallest axis-aligned bounding box area of `points` turned by each of `steps` angles over
/// a quarter turn (a rectangle turned a quarter is the same rectangle), and the largest
/// distance between two points.
#[allow(clippy::disallowed_methods)]
fn swept_rectangle(points: &[DVec2], steps: usize) -> (f64, f64) {
    let mut best = f64::INFINITY;
    for k in 0..steps {
        let theta = std::f64::consts::FRAC_PI_2 * k as f64 / steps as f64;
        let (sin, cos) = theta.sin_cos();
        let (mut x0, mut x1, mut y0, mut y1) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for p in points {
            let (x, y) = (p.x * cos - p.y * sin, p.x * sin + p.y * cos);
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        best = best.min((x1 - x0) * (y1 - y0));
    }
    let diameter =
        points.iter().flat_map(|p| points.iter().map(move |q| p.distance(*q))).fold(0.0, f64::max);
    (best, diameter)
}

/// Random pieces: a chain of random triangles, each sharing an edge with the last (a strip's
/// outline, curling or straight), and random clouds.
fn piece_points() -> impl Strategy<Value = Vec<DVec2>> {
    let chain = prop::collection::vec((-1.0..1.0f64, 2.0..12.0f64), 1..40).prop_map(|steps| {
        let mut points = vec![DVec2::new(0.0, 0.0), DVec2::new(10.0, 0.0)];
        for (bend, reach) in steps {
            let (a, b) = (points[points.len() - 2], points[points.len() - 1]);
            let along = (b - a).normalize();
            let side = DVec2::new(-along.y, along.x);
            points.push((a + b) / 2.0 + along * (reach * bend) + side * reach);
        }
        points
    });
    let cloud = prop::collection::vec((-50.0..50.0f64, -20.0..20.0f64), 3..60)
        .prop_map(|v| v.into_iter().map(|(x, y)| DVec2::new(x, y)).collect());
    prop_oneof![3 => chain, 1 => cloud]
}

proptest! {
    #![proptest_config(config(64))]

    /// The rectangle on the best hull edge is never larger than any swept rectangle, and a
    /// sweep at 1/4000 of a quarter turn comes within what that step can miss.
    #[test]
    fn the_smallest_rectangle_is_as_small_as_a_fine_sweep_finds(points in piece_points()) {
        let found = smallest_rectangle(&points);
        let steps = 4000;
        let (swept, diameter) = swept_rectangle(&points, steps);
        prop_assume!(swept > 1e-6);
        prop_assert!(found.area <= swept * (1.0 + 1e-9), "{} > swept {}", found.area, swept);
        // Turning by δ changes each side by at most diameter × δ.
        let slack = diameter * (std::f64::consts::FRAC_PI_2 / steps as f64);
        let bound = (found.length + slack) * (found.width + slack);
        prop_assert!(swept <= bound * (1.0 + 1e-9), "swept {} > {} + slack", swept, found.area);
        prop_assert!((found.length * found.width - found.area).abs() <= 1e-9 * found.area);
        prop_assert!(found.length >= found.width);
    }
}

// ---------------------------------------------------------------------------------------------
// Centrelines of constructed bands.

/// A flat mesh of `faces` over `points` (z = 0), its one strip folding every connection, laid
/// out turned by `turn`, shifted by `shift` and mirrored when asked: the strip and its net.
fn band(
    points: &[DVec2],
    faces: &[Vec<u32>],
    turn: Rotation,
    shift: DVec2,
    mirror: bool,
) -> (Mesh, twofold::stage::dual::DualGraph, Strip, Vec<NetFace>) {
    // Counter-clockwise faces, as a mesh has them.
    let faces: Vec<Vec<u32>> = faces
        .iter()
        .map(|f| {
            let corners: Vec<DVec2> = f.iter().map(|&v| points[v as usize]).collect();
            let twice: f64 =
                (0..f.len()).map(|i| corners[i].perp_dot(corners[(i + 1) % f.len()])).sum();
            if twice < 0.0 { f.iter().rev().copied().collect() } else { f.clone() }
        })
        .collect();
    let mesh =
        Mesh::new_validated(points.iter().map(|p| DVec3::new(p.x, p.y, 0.0)).collect(), &faces);
    let dual = dual_graph(&mesh);
    let strip = Strip {
        faces: mesh.face_ids().collect(),
        folds: (0..dual.connections.len() as u32).map(ConnectionId).collect(),
    };
    let place = |p: DVec2| {
        let q = turn.apply(p) + shift;
        if mirror { DVec2::new(-q.x, q.y) } else { q }
    };
    let net = (0..faces.len() as u32)
        .map(|f| NetFace {
            face: FaceId(f),
            points: faces[f as usize].iter().map(|&v| place(points[v as usize])).collect(),
            opening: None,
        })
        .collect();
    (mesh, dual, strip, net)
}

fn turn_of(direction: (f64, f64)) -> Rotation {
    Rotation::aligning(DVec2::new(direction.0, direction.1))
}

fn direction() -> impl Strategy<Value = (f64, f64)> {
    (-1.0..1.0f64, -1.0..1.0f64).prop_filter("a direction", |(x, y)| x * x + y * y > 0.01)
}

proptest! {
    #![proptest_config(config(64))]

    /// A zigzag of triangles between two parallel lines, its corners at random places along
    /// them: every fold's midpoint lies on the middle line, so the centreline turns 0 however
    /// the band is turned, shifted or mirrored.
    #[test]
    fn a_straight_zigzag_band_does_not_turn(
        gaps in prop::collection::vec(1.0..20.0f64, 4..40),
        height in 2.0..30.0f64,
        along in direction(),
        shift in (-500.0..500.0f64, -500.0..500.0f64),
        mirror in any::<bool>(),
    ) {
        // Corners along the band in turn on the lower and the upper line.
        let mut points = Vec::new();
        let mut x = 0.0;
        for (k, gap) in gaps.iter().enumerate() {
            points.push(DVec2::new(x, if k % 2 == 0 { 0.0 } else { height }));
            x += gap;
        }
        let faces: Vec<Vec<u32>> = (0..points.len() as u32 - 2).map(|k| vec![k, k + 1, k + 2]).collect();
        let (mesh, dual, strip, net) =
            band(&points, &faces, turn_of(along), DVec2::new(shift.0, shift.1), mirror);
        let line = centreline(&mesh, &dual, &strip, &net);
        prop_assert_eq!(line.len(), faces.len() - 1);
        prop_assert!(turning(&line) < 1e-6, "{}", turning(&line));
    }

    /// A band along an arc (triangles zigzagging between two circles, or quads between them),
    /// `step` of arc per face: its fold midpoints lie on one circle, so its centreline turns
    /// by the arc between its first and last chord, (faces − 3) × `step`.
    #[test]
    fn a_band_along_an_arc_turns_by_its_angle(
        faces in 4usize..40,
        step_degrees in 0.5..12.0f64,
        inner in 20.0..200.0f64,
        width in 2.0..20.0f64,
        quads in any::<bool>(),
        along in direction(),
        mirror in any::<bool>(),
    ) {
        let step = step_degrees.to_radians();
        #[allow(clippy::disallowed_methods)]
        let at = |radius: f64, angle: f64| DVec2::new(radius * angle.cos(), radius * angle.sin());
        let outer = inner + width;
        let (points, list): (Vec<DVec2>, Vec<Vec<u32>>) = if quads {
            let points = (0..=faces)
                .flat_map(|k| [at(inner, k as f64 * step), at(outer, k as f64 * step)])
                .collect();
            let list = (0..faces as u32).map(|k| vec![2 * k, 2 * k + 2, 2 * k + 3, 2 * k + 1]).collect();
            (points, list)
        } else {
            let points = (0..faces + 2)
                .map(|k| at(if k % 2 == 0 { inner } else { outer }, k as f64 * step))
                .collect();
            let list = (0..faces as u32).map(|k| vec![k, k + 1, k + 2]).collect();
            (points, list)
        };
        let (mesh, dual, strip, net) = band(&points, &list, turn_of(along), DVec2::ZERO, mirror);
        let line = centreline(&mesh, &dual, &strip, &net);
        prop_assert_eq!(line.len(), faces - 1);
        let want = (faces - 3) as f64 * step_degrees;
        prop_assert!((turning(&line) - want).abs() < 1e-6, "{} against {}", turning(&line), want);
    }
}

// ---------------------------------------------------------------------------------------------
// ../shared/tools/sheet_bound.py.

/// Set (by `.ci/run`) where `../shared/tools/sheet_bound.py` must be there: a missing script
/// or python3 then fails the test instead of skipping the comparison.
const REQUIRE_TOOLS: &str = "TWOFOLD_REQUIRE_SHARED_TOOLS";

/// Runs `sheet_bound.py` on a build's output folder and checks its last line against the
/// build's `report.json`, at the script's rounding (two decimals). Skips, saying so, when the
/// script or python3 is absent, unless [`REQUIRE_TOOLS`] is set.
pub fn check_sheet_bound(name: &str, out: &Path) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/tools/sheet_bound.py");
    let required = std::env::var_os(REQUIRE_TOOLS).is_some();
    let run = script
        .is_file()
        .then(|| std::process::Command::new("python3").arg(&script).arg(out).output().ok())
        .flatten();
    let Some(run) = run else {
        assert!(!required, "{REQUIRE_TOOLS} is set but {} or python3 is missing", script.display());
        eprintln!("{name}: sheet_bound.py or python3 not found, comparison skipped");
        return;
    };
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{name}: sheet_bound.py failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let line = stdout.lines().last().unwrap_or_default();
    let fields: BTreeMap<&str, &str> = line
        .strip_prefix("material: ")
        .unwrap_or_else(|| panic!("{name}: {line}"))
        .split(' ')
        .filter_map(|f| f.split_once('='))
        .collect();
    let report: Report =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let m = &report.build.material_use;
    // Within half a unit of the script's last decimal of the exact figure.
    let agrees = |field: &str, value: f64| {
        let shown: f64 = fields[field].parse().unwrap();
        assert!(
            (shown - value).abs() <= 0.005 + 1e-6,
            "{name}: {field}={shown}, report {value}: {line}"
        );
    };
    for (letter, layer) in [("A", &m.a), ("B", &m.b)] {
        if layer.sheets == 0 {
            assert!(!fields.contains_key(letter), "{name}: {line}");
            continue;
        }
        let (counts, fraction) = fields[letter].trim_end_matches(')').split_once('(').unwrap();
        let counts: Vec<usize> = counts.split('/').map(|c| c.parse().unwrap()).collect();
        assert_eq!(
            counts,
            [layer.sheets, layer.area_bound, layer.area_bound_60],
            "{name} {letter}: {line}"
        );
        let shown: f64 = fraction.parse().unwrap();
        assert!((shown - layer.area_in_sheets.0).abs() <= 0.005 + 1e-6, "{name} {letter}: {line}");
    }
    agrees("ratio", m.total.ratio.0);
    agrees("ratio60", m.total.ratio_60.0);
    agrees("fill_median", m.total.fill_median.0);
    assert_eq!(fields["pieces"].parse::<usize>().unwrap(), m.total.pieces, "{name}: {line}");
    // And the report's own figures against this module's recomputation.
    let layout: Layout =
        serde_json::from_slice(&std::fs::read(out.join("layout.json")).unwrap()).unwrap();
    check_report(&layout, &report).unwrap_or_else(|e| panic!("{name}: {e}"));
}

/// The figures of a build do not depend on the side of the card facing up, which mirrors
/// sheets: the same fills, turnings, sheets and bounds.
#[test]
fn mirrored_sheets_have_the_same_figures() {
    let mut project = common::project(297.0, 210.0);
    let shape = shapes::icosphere(1, 40.0);
    project.paper.side_up = twofold::manifest::SideUp::Same;
    let same = common::build_shapes(project.clone(), &[("ball", shape.clone())]);
    project.paper.side_up = twofold::manifest::SideUp::Gluing;
    let gluing = common::build_shapes(project, &[("ball", shape)]);
    let json =
        |b: &twofold::pipeline::Build| serde_json::to_string(&b.report.build.material_use).unwrap();
    assert_eq!(json(&same), json(&gluing));
    let pieces = |b: &twofold::pipeline::Build| b.report.models[0].pieces.clone();
    let (a, b) = (pieces(&same), pieces(&gluing));
    for (p, q) in a.a.iter().chain(&a.b).zip(b.a.iter().chain(&b.b)) {
        assert_eq!((&p.strip, &p.sheet, p.faces), (&q.strip, &q.sheet, q.faces));
        for (x, y) in
            [(p.fill, q.fill), (p.turning, q.turning), (p.area, q.area), (p.length, q.length)]
        {
            assert!((x.0 - y.0).abs() < 1e-5, "{} {}", x.0, y.0);
        }
    }
}

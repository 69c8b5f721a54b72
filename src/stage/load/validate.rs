//! Format-independent checks of a parsed mesh, and the only caller of [`Mesh::new_validated`].
//!
//! Steps, in order (each error names the vertex or face, and its line when the format has
//! lines): finite and not absurdly large coordinates after scaling; welding of coincident
//! vertices; per-face checks (degenerate, repeated vertex, planar, convex); edge checks
//! (manifold, no two faces sharing two edges); consistent orientation per connected part, with
//! closed parts turned to face outwards.
//!
//! Determinism: hash maps are only ever looked up by key, never iterated, so no hash order can
//! reach the output; everything that is iterated is a `Vec` in file order or a sorted `Vec`.

use glam::DVec3;

use super::repair::{self, Faces, Repairs};
use crate::cell_hash::CellMap;
use crate::diagnostic::{Diagnostic, Shown};
use crate::manifest::{RepairMode, RepairOptions};
use crate::mesh::{Mesh, newell_normal};

/// Coordinates beyond this (in mm, after scaling) are a unit mistake, not a paper model, and
/// would make the relative tolerances below meaningless.
const MAX_COORDINATE_MM: f64 = 1e7;
/// More faces than this (in the file, or after splitting) are refused: a paper model has
/// hundreds or thousands, and a mesh this large would take the strip selection hours.
pub const MAX_FACES: usize = 1_000_000;
/// Mesh files larger than this (bytes) are not read: an ASCII STL of [`MAX_FACES`] faces is
/// about 270 MB, and reading and parsing more would take minutes and gigabytes for a mesh
/// that is refused anyway.
pub const MAX_FILE_BYTES: u64 = 512 << 20;
/// Welding tolerance relative to the bounding-box diagonal.
const WELD_RELATIVE: f64 = 1e-9;
/// The welding tolerance never drops below this, so a mesh of one repeated point still welds.
const WELD_MINIMUM_MM: f64 = 1e-12;
/// A mesh smaller than this across, mm, is taken to be scaled wrongly when no face survives.
const TINY_MESH_MM: f64 = 1e-3;
/// A face whose area is below this times the squared diagonal is degenerate.
const AREA_RELATIVE: f64 = 1e-12;
/// A polygon may leave its plane by this fraction of its diameter (exporters round).
const PLANARITY_RELATIVE: f64 = 1e-3;
/// Absolute slack on the planarity test, for tiny faces.
const PLANARITY_ABSOLUTE_MM: f64 = 1e-9;
/// A corner counts as turning the wrong way only beyond this relative amount, so that a
/// vertex lying on a straight edge (collinear corner) is still accepted as convex.
const CONVEXITY_RELATIVE: f64 = 1e-9;

/// A mesh as a format reader produced it: positions in file units, faces as indices into
/// `positions`, and where each came from.
#[derive(Clone, Debug, Default)]
pub(super) struct RawMesh {
    /// Vertex positions in file units.
    pub positions: Vec<DVec3>,
    /// Faces as indices into `positions`, in file order.
    pub faces: Vec<Vec<usize>>,
    /// The source line of each face (same length as `faces`), where the format has lines.
    pub face_lines: Vec<Option<usize>>,
    /// The source line of each vertex (same length as `positions`, or empty).
    pub vertex_lines: Vec<Option<usize>>,
    /// How the format numbers vertices in messages.
    pub vertex_naming: VertexNaming,
    /// How faces are numbered, for messages about faces without a line (ends a help text).
    pub face_numbering: &'static str,
    /// What the reader skipped or ignored (glTF points and lines, ...).
    pub warnings: Vec<Diagnostic>,
}

/// How to name a raw vertex so the user can find it in the file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) enum VertexNaming {
    /// OBJ: vertices are numbered from 1 as in `f` statements.
    FromOne,
    /// STL: three vertices per facet, named by their facet.
    #[default]
    PerFacet,
    /// glTF: numbered from 0 across all primitives in scene order.
    FromZero,
    /// OFF, ASCII PLY: numbered from 0 in file order, each on its own line.
    FromZeroWithLines,
}

impl RawMesh {
    /// "face 17", with the line when known.
    pub(super) fn face_label(&self, face: usize) -> String {
        match self.face_line(face) {
            Some(line) => format!("face {face} (line {line})"),
            None => format!("face {face}"),
        }
    }

    fn face_line(&self, face: usize) -> Option<usize> {
        self.face_lines.get(face).copied().flatten()
    }

    /// A warning about several faces; the location is the first face with a line, and the help
    /// explains the numbering when one has none.
    pub(super) fn faces_warning(&self, faces: &[usize], message: String) -> Diagnostic {
        let mut warning = Diagnostic::warning(message);
        if let Some(line) = faces.iter().find_map(|&f| self.face_line(f)) {
            warning = warning.at_line(line);
        }
        if !faces.iter().all(|&f| self.face_line(f).is_some()) {
            warning = warning.with_help(self.face_numbering);
        }
        warning
    }

    /// An error about one face: points at its line, or explains the face numbering.
    pub(super) fn face_error(
        &self,
        face: usize,
        message: String,
        help: Option<&str>,
    ) -> Diagnostic {
        self.faces_error(&[face], message, help)
    }

    /// An error about several faces; the location is the first face with a line.
    pub(super) fn faces_error(
        &self,
        faces: &[usize],
        message: String,
        help: Option<&str>,
    ) -> Diagnostic {
        let mut diagnostic = Diagnostic::error(message);
        if let Some(line) = faces.iter().find_map(|&f| self.face_line(f)) {
            diagnostic = diagnostic.at_line(line);
        }
        let all_have_lines = faces.iter().all(|&f| self.face_line(f).is_some());
        match (help, all_have_lines) {
            (Some(help), true) => diagnostic.with_help(help),
            (Some(help), false) => {
                diagnostic.with_help(format!("{help} ({})", self.face_numbering))
            }
            (None, true) => diagnostic,
            (None, false) => diagnostic.with_help(self.face_numbering),
        }
    }

    /// An error about one raw vertex.
    fn vertex_error(&self, vertex: usize, problem: &str) -> Diagnostic {
        match self.vertex_naming {
            VertexNaming::FromOne => {
                let diagnostic = Diagnostic::error(format!("vertex {} {problem}", vertex + 1));
                match self.vertex_lines.get(vertex).copied().flatten() {
                    Some(line) => diagnostic.at_line(line),
                    None => diagnostic,
                }
            }
            VertexNaming::PerFacet => {
                let (facet, corner) = (vertex / 3, vertex % 3);
                let diagnostic =
                    Diagnostic::error(format!("vertex {corner} of facet {facet} {problem}"));
                match self.face_line(facet) {
                    Some(line) => diagnostic.at_line(line),
                    None => diagnostic.with_help("facets are numbered from 0 in file order"),
                }
            }
            VertexNaming::FromZeroWithLines => {
                let diagnostic = Diagnostic::error(format!("vertex {vertex} {problem}"));
                match self.vertex_lines.get(vertex).copied().flatten() {
                    Some(line) => diagnostic.at_line(line),
                    None => diagnostic.with_help("vertices are numbered from 0 in file order"),
                }
            }
            VertexNaming::FromZero => Diagnostic::error(format!("vertex {vertex} {problem}"))
                .with_help(
                    "vertices are numbered from 0 across all primitives, in the order of the \
                     scene's nodes",
                ),
        }
    }
}

/// The message for a face naming a vertex past the last one, worded once for the readers that
/// number vertices from 0 (OFF, PLY) so that both say it alike.
pub(super) fn vertex_out_of_range(
    face: usize,
    index: impl std::fmt::Display,
    vertices: usize,
) -> String {
    format!(
        "face {face} refers to vertex {index} but only {vertices} vertices are defined (numbered \
         from 0)"
    )
}

/// The message for a face of fewer than three corners (a point or an edge, not part of a
/// surface), worded once for the OFF and PLY readers.
pub(super) fn too_few_corners(face: usize, corners: usize) -> String {
    format!("face {face} has {corners} corners; a face needs at least 3")
}

/// What validation produced: the mesh and, per face, the file's face it came from.
pub(super) struct Validated {
    /// The mesh.
    pub mesh: Mesh,
    /// Non-fatal findings (the reader's first), without a file name.
    pub warnings: Vec<Diagnostic>,
    /// What the repair step changed.
    pub repairs: Repairs,
    /// Per face of the mesh, the face of the file (as the reader numbers them) it came from.
    pub source_faces: Vec<u32>,
    /// The file's face count.
    pub file_faces: u32,
}

/// Validates `raw` (in file units, scaled by `scale` to mm) and builds the [`Mesh`], with the
/// warnings found on the way. Under [`RepairMode::Auto`] the repair step (`repair.rs`) mends
/// what it can; under [`RepairMode::Strict`] the same problems are errors.
pub(super) fn validate(
    raw: RawMesh,
    scale: f64,
    compensation: f64,
    repair: &RepairOptions,
    split_polygons: bool,
) -> Result<Validated, Diagnostic> {
    let positions = scaled_positions(&raw, scale)?;
    if raw.faces.is_empty() {
        return Err(Diagnostic::error("the mesh has no faces").with_help(
            "check that this is the right file and that the exporter wrote faces, not only \
             points or lines",
        ));
    }
    if raw.faces.len() > MAX_FACES {
        return Err(Diagnostic::error(format!(
            "the mesh has {} faces, more than twofold reads ({MAX_FACES})",
            raw.faces.len()
        ))
        .with_help(
            "decimate it in your modeller: a paper model has hundreds or thousands of faces",
        ));
    }
    let welded = weld(&raw, &positions)?;
    let mut warnings = raw.warnings.clone();
    let mut repairs = Repairs::default();
    let mut positions = welded.positions.clone();
    let faces = match repair.mode {
        RepairMode::Strict => {
            let faces = checked_faces(&raw, &welded)?;
            let sources = (0..faces.len()).collect();
            Faces { faces, sources }
        }
        RepairMode::Auto => {
            let min_area = AREA_RELATIVE * welded.diagonal * welded.diagonal;
            let tolerances = repair::Tolerances { min_area };
            let faces = repair::clean_faces(
                &raw,
                &welded.of_raw,
                &positions,
                tolerances,
                &mut repairs,
                &mut warnings,
            )?;
            let faces = repair::drop_duplicates(&raw, faces, &mut repairs, &mut warnings);
            let faces =
                repair::split_fans(&raw, faces, &mut positions, &mut repairs, &mut warnings)?;
            let min_part_faces = usize::try_from(repair.min_part_faces).unwrap_or(usize::MAX);
            repair::drop_small_parts(&raw, faces, min_part_faces, &mut repairs, &mut warnings)?
        }
    };
    if faces.faces.is_empty() {
        let help = if welded.diagonal < TINY_MESH_MM {
            format!(
                "the mesh is less than {} mm across after scaling, too small for any face to \
                 keep its shape; check the model's `scale` and the units the file was exported in",
                Shown(TINY_MESH_MM)
            )
        } else {
            "every face was degenerate or a duplicate; check that this is the right file".into()
        };
        return Err(Diagnostic::error("the mesh has no faces left after repair").with_help(help));
    }
    let oriented = orient(&raw, &positions, faces, &mut warnings)?;
    repairs.faces_reoriented = oriented.reoriented;
    repairs.parts_turned_outwards = oriented.turned_parts;
    let strict = repair.mode == RepairMode::Strict;
    let flat = repair::split_for_offsets(
        &raw,
        &positions,
        oriented.faces,
        compensation,
        strict,
        &mut repairs,
        &mut warnings,
    )?;
    let flat = if split_polygons && !strict {
        repair::split_for_strips(&raw, &positions, flat, &mut repairs, &mut warnings)?
    } else {
        flat
    };
    let Faces { faces, sources } = flat;
    debug_assert!(interior_edges_run_both_ways(&faces));
    let (positions, faces) = compact(&positions, faces);
    let source_faces = sources.into_iter().map(|s| s as u32).collect();
    // Fits: the face count was checked against MAX_FACES.
    let file_faces = raw.faces.len() as u32;
    Ok(Validated {
        mesh: Mesh::new_validated(positions, &faces),
        warnings,
        repairs,
        source_faces,
        file_faces,
    })
}

/// Drops unreferenced vertices (of dropped faces), numbering the rest in order of first use
/// by the faces, as welding does.
fn compact(positions: &[DVec3], mut faces: Vec<Vec<u32>>) -> (Vec<DVec3>, Vec<Vec<u32>>) {
    let mut new_id = vec![u32::MAX; positions.len()];
    let mut kept = Vec::with_capacity(positions.len());
    for face in &mut faces {
        for v in face.iter_mut() {
            let slot = &mut new_id[*v as usize];
            if *slot == u32::MAX {
                *slot = kept.len() as u32;
                kept.push(positions[*v as usize]);
            }
            *v = *slot;
        }
    }
    (kept, faces)
}

/// Step 1: every coordinate finite before and after scaling, and within a sane range.
fn scaled_positions(raw: &RawMesh, scale: f64) -> Result<Vec<DVec3>, Diagnostic> {
    let mut positions = Vec::with_capacity(raw.positions.len());
    for (i, &p) in raw.positions.iter().enumerate() {
        if !p.is_finite() {
            return Err(
                raw.vertex_error(i, &format!("has a coordinate that is not a finite number ({p})"))
            );
        }
        let scaled = p * scale;
        if !scaled.is_finite() || scaled.abs().max_element() > MAX_COORDINATE_MM {
            return Err(raw
                .vertex_error(
                    i,
                    &format!(
                        "has coordinates too large: {:.3e} mm after scaling (the limit is \
                         {MAX_COORDINATE_MM:e} mm)",
                        scaled.abs().max_element()
                    ),
                )
                .with_help("check the model's `scale` and the units the file was exported in"));
        }
        positions.push(scaled);
    }
    Ok(positions)
}

/// The welded vertices and the raw-to-welded index map.
struct Welded {
    /// Welded positions, in order of first use by the faces.
    positions: Vec<DVec3>,
    /// Per raw vertex, its welded index (`u32::MAX` for unreferenced vertices).
    of_raw: Vec<u32>,
    /// The bounding-box diagonal of the referenced vertices, the scale of all tolerances.
    diagonal: f64,
}

/// Step 2: merges vertices closer than a tolerance relative to the model size.
///
/// Points go into a grid of cells as wide as the tolerance, so a point within tolerance of
/// another is in the same or a neighbouring cell; checking all 27 neighbours welds points just
/// across a cell boundary too. Each new point welds to the lowest-numbered welded vertex within
/// tolerance, and welded vertices are numbered in order of first use by the faces, which drops
/// unreferenced vertices and makes the result independent of hash order.
fn weld(raw: &RawMesh, positions: &[DVec3]) -> Result<Welded, Diagnostic> {
    let mut min = DVec3::splat(f64::INFINITY);
    let mut max = DVec3::splat(f64::NEG_INFINITY);
    for (f, face) in raw.faces.iter().enumerate() {
        for &v in face {
            let Some(&p) = positions.get(v) else {
                return Err(raw.face_error(
                    f,
                    format!("face {f} refers to vertex {v}, which does not exist"),
                    None,
                ));
            };
            min = min.min(p);
            max = max.max(p);
        }
    }
    let diagonal = if min.x <= max.x { min.distance(max) } else { 0.0 };
    let tolerance = (WELD_RELATIVE * diagonal).max(WELD_MINIMUM_MM);
    // Cells are counted from `min`, so cell coordinates stay below diagonal / tolerance
    // (at most 1e9) and fit an i64 easily.
    let cell_of = |p: DVec3| -> (i64, i64, i64) {
        let c = ((p - min) / tolerance).floor();
        (c.x as i64, c.y as i64, c.z as i64)
    };
    // Only looked up, never iterated.
    let mut grid: CellMap<(i64, i64, i64), Vec<u32>> = CellMap::default();
    let mut welded_positions: Vec<DVec3> = Vec::new();
    let mut of_raw = vec![u32::MAX; positions.len()];
    for face in &raw.faces {
        for &v in face {
            if of_raw.get(v).is_none_or(|&w| w != u32::MAX) {
                continue;
            }
            let Some(&p) = positions.get(v) else { continue };
            let cell = cell_of(p);
            let mut found: Option<u32> = None;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let key = (cell.0 + dx, cell.1 + dy, cell.2 + dz);
                        for &w in grid.get(&key).into_iter().flatten() {
                            let close = welded_positions
                                .get(w as usize)
                                .is_some_and(|&q| q.distance_squared(p) <= tolerance * tolerance);
                            if close && found.is_none_or(|best| w < best) {
                                found = Some(w);
                            }
                        }
                    }
                }
            }
            let w = match found {
                Some(w) => w,
                None => {
                    let w = u32::try_from(welded_positions.len()).map_err(|_| {
                        Diagnostic::error("the mesh has more than 4294967295 vertices, too many")
                    })?;
                    welded_positions.push(p);
                    grid.entry(cell).or_default().push(w);
                    w
                }
            };
            if let Some(slot) = of_raw.get_mut(v) {
                *slot = w;
            }
        }
    }
    Ok(Welded { positions: welded_positions, of_raw, diagonal })
}

/// A position for messages.
fn point(p: DVec3) -> String {
    format!("({:.3}, {:.3}, {:.3})", p.x, p.y, p.z)
}

/// Step 3: maps faces to welded vertices and checks each face on its own.
fn checked_faces(raw: &RawMesh, welded: &Welded) -> Result<Vec<Vec<u32>>, Diagnostic> {
    let positions = &welded.positions;
    let at = |v: u32| positions.get(v as usize).copied().unwrap_or(DVec3::ZERO);
    let min_area = AREA_RELATIVE * welded.diagonal * welded.diagonal;
    let mut faces = Vec::with_capacity(raw.faces.len());
    for (f, raw_face) in raw.faces.iter().enumerate() {
        let face = welded_face(raw_face, &welded.of_raw);
        let degenerate = |why: &str| {
            raw.face_error(
                f,
                format!("face {f} is degenerate ({why})"),
                Some("delete it or merge its vertices in your modeller"),
            )
        };
        if face.len() < 3 {
            return Err(degenerate("its vertices coincide"));
        }
        let mut sorted = face.clone();
        sorted.sort_unstable();
        if let Some(pair) = sorted.windows(2).find(|pair| pair[0] == pair[1]) {
            return Err(raw.face_error(
                f,
                format!("face {f} passes through the vertex at {} twice", point(at(pair[0]))),
                Some("split it into simple polygons in your modeller"),
            ));
        }
        let points: Vec<DVec3> = face.iter().map(|&v| at(v)).collect();
        let normal = newell_normal(points.iter().copied());
        if normal.length() / 2.0 < min_area || normal.length() == 0.0 {
            return Err(degenerate("its area is zero: its vertices lie on a line"));
        }
        if points.len() > 3 {
            check_planar_convex(raw, f, &points, normal / normal.length())?;
        }
        faces.push(face);
    }
    Ok(faces)
}

/// A raw face's welded vertices, with consecutive repeats (a vertex welded onto its
/// neighbour) removed.
pub(super) fn welded_face(raw_face: &[usize], of_raw: &[u32]) -> Vec<u32> {
    let mut face: Vec<u32> = Vec::with_capacity(raw_face.len());
    for &v in raw_face {
        let w = of_raw.get(v).copied().unwrap_or(u32::MAX);
        if face.last() != Some(&w) {
            face.push(w);
        }
    }
    // The face is a cycle, so its last vertex also follows its first.
    while face.len() > 1 && face.first() == face.last() {
        face.pop();
    }
    face
}

/// How far the polygon's corners leave the plane through their centroid, and how far they
/// may: a fraction of the polygon's diameter. Within it, the face unfolds whole and stays
/// isometric within `verify`'s tolerance (a corner `h` out of plane shortens the flat
/// distances by about `h² / 2d`, a millionth of `d` at the limit).
pub(super) fn out_of_plane(points: &[DVec3], unit_normal: DVec3) -> (f64, f64) {
    let centroid = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let mut diameter: f64 = 0.0;
    for (i, &p) in points.iter().enumerate() {
        for &q in points.iter().skip(i + 1) {
            diameter = diameter.max(p.distance(q));
        }
    }
    let out_of_plane =
        points.iter().map(|&p| (p - centroid).dot(unit_normal).abs()).fold(0.0, f64::max);
    (out_of_plane, PLANARITY_RELATIVE * diameter + PLANARITY_ABSOLUTE_MM)
}

/// Whether the polygon is flat enough to unfold whole (see [`out_of_plane`]).
pub(super) fn is_planar(points: &[DVec3], unit_normal: DVec3) -> bool {
    let (out, tolerance) = out_of_plane(points, unit_normal);
    out <= tolerance
}

/// Whether the polygon is convex (and so simple) around `unit_normal`.
///
/// Convex (and simple) means every vertex lies on the inner side of every edge; checking only
/// the corners would accept a pentagram, whose corners all turn the same way.
pub(super) fn is_convex(points: &[DVec3], unit_normal: DVec3) -> bool {
    let n = points.len();
    for i in 0..n {
        let (Some(&a), Some(&b)) = (points.get(i), points.get((i + 1) % n)) else { continue };
        let edge = b - a;
        for &p in points {
            let side = edge.cross(p - a).dot(unit_normal);
            if side < -CONVEXITY_RELATIVE * edge.length() * (p - a).length() {
                return false;
            }
        }
    }
    true
}

/// Quads and n-gons must be flat and convex: later stages unfold them as one rigid polygon.
fn check_planar_convex(
    raw: &RawMesh,
    f: usize,
    points: &[DVec3],
    unit_normal: DVec3,
) -> Result<(), Diagnostic> {
    let (out, tolerance) = out_of_plane(points, unit_normal);
    if out > tolerance {
        return Err(raw.face_error(
            f,
            format!("face {f} is not planar ({out:.3} mm out of its plane)"),
            Some("triangulate it or flatten it in your modeller"),
        ));
    }
    if !is_convex(points, unit_normal) {
        return Err(raw.face_error(
            f,
            format!("face {f} is not convex"),
            Some(
                "triangulate it in your modeller (twofold keeps polygons whole, so each \
                 must be convex)",
            ),
        ));
    }
    Ok(())
}

/// One face's use of an undirected edge `a < b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct EdgeUse {
    a: u32,
    b: u32,
    face: u32,
    /// Whether the face runs from `a` to `b`.
    forward: bool,
}

/// Every edge use of `faces`, sorted by edge then face.
fn edge_uses(faces: &[Vec<u32>]) -> Vec<EdgeUse> {
    let mut uses = Vec::with_capacity(faces.iter().map(Vec::len).sum());
    for (f, face) in faces.iter().enumerate() {
        let face_id = f as u32; // Fits: the face count was checked against u32.
        for (i, &from) in face.iter().enumerate() {
            let Some(&to) = face.get((i + 1) % face.len()) else { continue };
            uses.push(EdgeUse {
                a: from.min(to),
                b: from.max(to),
                face: face_id,
                forward: from < to,
            });
        }
    }
    uses.sort_unstable();
    uses
}

/// A manifold edge between two faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Link {
    from: u32,
    to: u32,
    /// Both faces run along the edge the same way, so one of them must be flipped.
    same_direction: bool,
}

/// The faces in their final orientation, and what orienting changed.
struct Oriented {
    faces: Faces,
    /// Faces turned to match their neighbours.
    reoriented: usize,
    /// Closed parts turned outwards.
    turned_parts: usize,
}

/// Step 4: manifold checks, then consistent orientation per connected part, closed parts
/// turned outwards. Messages name each face by its source face in the file.
fn orient(
    raw: &RawMesh,
    positions: &[DVec3],
    faces: Faces,
    warnings: &mut Vec<Diagnostic>,
) -> Result<Oriented, Diagnostic> {
    let Faces { mut faces, sources } = faces;
    let neighbours = Neighbours::of(raw, positions, &faces, &sources)?;
    let parts = orient_parts(raw, &neighbours, &sources)?;
    let reoriented = apply_flips(raw, &mut faces, &parts.flip, &sources, warnings);
    let turned_parts = turn_outwards(positions, &mut faces, &parts, warnings);
    Ok(Oriented { faces: Faces { faces, sources }, reoriented, turned_parts })
}

/// The file's face that face `f` came from.
fn source_of(sources: &[usize], f: usize) -> usize {
    sources.get(f).copied().unwrap_or(f)
}

/// Which faces meet at manifold edges, as an adjacency list, and how many boundary edges each
/// face has.
struct Neighbours {
    /// Sorted by `from`: `starts[f]..starts[f + 1]` are face f's links.
    links: Vec<Link>,
    starts: Vec<usize>,
    /// Per face, its edges used by no other face.
    boundary_edges: Vec<usize>,
}

impl Neighbours {
    /// The links of `faces`; an error at an edge of three or more faces, or at two faces that
    /// share more than one edge.
    fn of(
        raw: &RawMesh,
        positions: &[DVec3],
        faces: &[Vec<u32>],
        sources: &[usize],
    ) -> Result<Neighbours, Diagnostic> {
        let source = |f: usize| source_of(sources, f);
        let at = |v: u32| positions.get(v as usize).copied().unwrap_or(DVec3::ZERO);
        let uses = edge_uses(faces);
        let mut links: Vec<Link> = Vec::new();
        let mut boundary_edges = vec![0usize; faces.len()];
        for group in uses.chunk_by(|x, y| (x.a, x.b) == (y.a, y.b)) {
            match group {
                [single] => {
                    if let Some(count) = boundary_edges.get_mut(single.face as usize) {
                        *count += 1;
                    }
                }
                [x, y] => {
                    let same_direction = x.forward == y.forward;
                    links.push(Link { from: x.face, to: y.face, same_direction });
                    links.push(Link { from: y.face, to: x.face, same_direction });
                }
                [first, ..] => {
                    let sharing: Vec<usize> =
                        group.iter().map(|u| source(u.face as usize)).collect();
                    let labels: Vec<String> = sharing.iter().map(|&f| raw.face_label(f)).collect();
                    return Err(raw.faces_error(
                        &sharing,
                        format!(
                            "edge between vertices {} and {} is shared by {} faces \
                             (non-manifold): {}",
                            point(at(first.a)),
                            point(at(first.b)),
                            group.len(),
                            labels.join(", ")
                        ),
                        Some(
                            "an edge can join at most two faces of a paper model; separate the \
                             parts or delete the extra faces",
                        ),
                    ));
                }
                [] => {}
            }
        }
        links.sort_unstable();
        // `links` holds each face pair once per shared edge and direction, so a repeated
        // (from, to) means two faces share more than one edge.
        if let Some(pair) = links.windows(2).find(|p| (p[0].from, p[0].to) == (p[1].from, p[1].to))
        {
            let (f, g) = (source(pair[0].from as usize), source(pair[0].to as usize));
            return Err(raw.faces_error(
                &[f, g],
                format!(
                    "{} and {} share more than one edge, which twofold does not support",
                    raw.face_label(f),
                    raw.face_label(g)
                ),
                Some("merge the two faces or split one of them in your modeller"),
            ));
        }
        let mut starts = vec![0usize; faces.len() + 1];
        for link in &links {
            if let Some(s) = starts.get_mut(link.from as usize + 1) {
                *s += 1;
            }
        }
        for i in 1..starts.len() {
            starts[i] += starts[i - 1];
        }
        Ok(Neighbours { links, starts, boundary_edges })
    }

    /// Face f's links.
    fn of_face(&self, f: usize) -> &[Link] {
        self.links.get(self.starts[f]..self.starts[f + 1]).unwrap_or(&[])
    }
}

/// The connected parts and how to orient each face consistently with its part.
struct Parts {
    /// Per face, whether it must be reversed to match its part's lowest face.
    flip: Vec<Option<bool>>,
    /// Per face, its part.
    part_of: Vec<usize>,
    parts: Vec<Part>,
}

/// Walks each part breadth-first from its lowest face, which keeps its orientation, and
/// decides every other face's from its neighbours'; an error where they disagree (a Möbius
/// strip).
fn orient_parts(
    raw: &RawMesh,
    neighbours: &Neighbours,
    sources: &[usize],
) -> Result<Parts, Diagnostic> {
    let count = neighbours.boundary_edges.len();
    let mut flip: Vec<Option<bool>> = vec![None; count];
    let mut part_of = vec![0usize; count];
    let mut parts: Vec<Part> = Vec::new();
    let mut queue = std::collections::VecDeque::new();
    for seed in 0..count {
        if flip[seed].is_some() {
            continue;
        }
        let part = parts.len();
        parts.push(Part { closed: true });
        flip[seed] = Some(false);
        queue.push_back(seed);
        while let Some(f) = queue.pop_front() {
            part_of[f] = part;
            if neighbours.boundary_edges[f] > 0 {
                parts[part].closed = false;
            }
            let flipped = flip[f].unwrap_or(false);
            for link in neighbours.of_face(f) {
                let g = link.to as usize;
                let wanted = flipped ^ link.same_direction;
                match flip[g] {
                    None => {
                        flip[g] = Some(wanted);
                        queue.push_back(g);
                    }
                    Some(actual) if actual != wanted => {
                        let g = source_of(sources, g);
                        return Err(raw.face_error(
                            g,
                            format!(
                                "the mesh is not orientable (like a Möbius strip) near face {g}"
                            ),
                            Some(
                                "paper has two sides: look for a twisted band or faces glued \
                                 inside out",
                            ),
                        ));
                    }
                    Some(_) => {}
                }
            }
        }
    }
    Ok(Parts { flip, part_of, parts })
}

/// Reverses the faces `flip` marks, with a warning naming the first; returns how many.
fn apply_flips(
    raw: &RawMesh,
    faces: &mut [Vec<u32>],
    flip: &[Option<bool>],
    sources: &[usize],
    warnings: &mut Vec<Diagnostic>,
) -> usize {
    let mut reoriented = 0usize;
    let mut first_reoriented = None;
    for (f, (face, flipped)) in faces.iter_mut().zip(flip).enumerate() {
        if *flipped == Some(true) {
            reverse(face);
            reoriented += 1;
            first_reoriented.get_or_insert(source_of(sources, f));
        }
    }
    if let Some(first) = first_reoriented {
        // Point at the first one so the user can find where the file's winding goes wrong.
        let mut warning = Diagnostic::warning(format!(
            "re-oriented {reoriented} faces to match their neighbours (the first is {})",
            raw.face_label(first)
        ));
        if let Some(line) = raw.face_line(first) {
            warning = warning.at_line(line);
        }
        warnings.push(warning);
    }
    reoriented
}

/// Turns the closed parts whose faces point inwards the other way round, with a warning;
/// returns how many.
fn turn_outwards(
    positions: &[DVec3],
    faces: &mut [Vec<u32>],
    parts: &Parts,
    warnings: &mut Vec<Diagnostic>,
) -> usize {
    let at = |v: u32| positions.get(v as usize).copied().unwrap_or(DVec3::ZERO);
    // Closed parts enclose a volume; a negative one means their faces point inwards. The
    // origin at the centre of the bounding box keeps the sum's terms small.
    let origin = bounding_centre(positions);
    let mut volume = vec![0.0f64; parts.parts.len()];
    for (face, &part) in faces.iter().zip(&parts.part_of) {
        if let (Some(&first), Some(v)) = (face.first(), volume.get_mut(part)) {
            let p0 = at(first) - origin;
            for pair in face.get(1..).unwrap_or(&[]).windows(2) {
                *v += p0.dot((at(pair[0]) - origin).cross(at(pair[1]) - origin)) / 6.0;
            }
        }
    }
    let inside_out: Vec<bool> =
        parts.parts.iter().zip(&volume).map(|(part, &v)| part.closed && v < 0.0).collect();
    let turned_parts = inside_out.iter().filter(|&&x| x).count();
    if turned_parts > 0 {
        let mut turned_faces = 0usize;
        for (face, &part) in faces.iter_mut().zip(&parts.part_of) {
            if inside_out.get(part) == Some(&true) {
                reverse(face);
                turned_faces += 1;
            }
        }
        warnings.push(Diagnostic::warning(format!(
            "turned {turned_parts} closed part(s) ({turned_faces} faces) the other way round so \
             that their faces point outwards"
        )));
    }
    turned_parts
}

/// A connected part of the mesh (faces connected through manifold edges).
struct Part {
    /// No boundary edges: it encloses a volume.
    closed: bool,
}

/// Reverses a face's orientation, keeping its first vertex first.
fn reverse(face: &mut [u32]) {
    if let Some(rest) = face.get_mut(1..) {
        rest.reverse();
    }
}

fn bounding_centre(positions: &[DVec3]) -> DVec3 {
    let Some(&first) = positions.first() else { return DVec3::ZERO };
    let (min, max) = positions.iter().fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    (min + max) / 2.0
}

/// The orientation invariant [`Mesh`] relies on: every edge is used by at most two faces, and
/// when by two, in opposite directions.
pub(super) fn interior_edges_run_both_ways(faces: &[Vec<u32>]) -> bool {
    edge_uses(faces).chunk_by(|x, y| (x.a, x.b) == (y.a, y.b)).all(|group| match group {
        [_] => true,
        [x, y] => x.forward != y.forward,
        _ => false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_just_across_a_cell_boundary_weld() {
        // The diagonal is 1000, so the tolerance (and cell size) is about 1e-6.
        let mut positions = vec![DVec3::ZERO, DVec3::new(1000.0, 0.0, 0.0)];
        let tolerance = WELD_RELATIVE * 1000.0;
        let mut faces = vec![vec![0, 1]];
        let mut straddling = 0;
        for i in 0..40 {
            // Pairs 0.3 tolerance apart, at positions whose fraction of a cell varies.
            let x = 1.0 + f64::from(i) * 3.37 * tolerance;
            let y = x + 0.3 * tolerance;
            if (x / tolerance).floor() != (y / tolerance).floor() {
                straddling += 1;
            }
            faces.push(vec![positions.len(), positions.len() + 1]);
            positions.push(DVec3::new(x, 0.0, 0.0));
            positions.push(DVec3::new(y, 0.0, 0.0));
        }
        assert!(straddling > 5, "the fixture should cross cell boundaries");
        let raw = RawMesh { positions: positions.clone(), faces, ..RawMesh::default() };
        let welded = weld(&raw, &positions).unwrap();
        assert_eq!(welded.positions.len(), 2 + 40);
        // Each pair welds to its first point, numbered in order of first use.
        assert_eq!(welded.of_raw[2..6], [2, 2, 3, 3]);
    }
}

//! The repair step of `load` (`[[model]] repair = "auto"`, the default): what modellers export
//! and a paper model can still be made of, changed so that it can, each change counted
//! ([`Repairs`], in `report.json`) and reported as one warning per kind naming the first faces
//! and their lines.
//!
//! Steps, on the welded faces in file order (so the lowest face wins every tie):
//!
//! 1. **Faces, one at a time** ([`clean_faces`]): fewer than three distinct corners, or all on
//!    a line (zero area): dropped. Out of plane beyond the tolerance, concave, or running out
//!    to a hole and back along a bridge edge: split into triangles by ear clipping
//!    (`triangulate.rs`); a polygon that overlaps itself stays an error.
//! 2. **Duplicates**: a face with the same corners in the same cyclic order (either way round)
//!    as an earlier face is dropped.
//! 3. **Edges shared by three or more faces** and **bow-tie vertices** ([`split_fans`]): the
//!    fans around each vertex are the faces joined through its edges of exactly two faces. At
//!    an edge of three or more faces, two that lie in the same fan at both of its ends are
//!    joined around it through the rest of the surface anyway, and stay joined (a fin standing
//!    on a surface is cut off the surface; Suzanne's chin has one); where no such pair exists,
//!    the pair that meets most naturally (running the edge in opposite directions, then the
//!    flattest angle, then the lowest faces) stays joined. Every other face is cut loose there.
//!    Then every vertex whose faces form separate fans gets one copy per fan, the fan with the
//!    lowest face keeping the original: that is what cuts the loose faces off, and splits a
//!    bow-tie vertex (two cones of faces touching at a point). Copies are coincident vertices:
//!    the mesh is then manifold, but no longer free of coincident vertices (see
//!    `docs/architecture.md`, "Invariants"). Three faces in one fan at both ends cannot be cut
//!    apart and stay an error.
//! 4. **Small parts** ([`drop_small_parts`]): parts (faces joined through edges) with fewer
//!    than `min_part_faces` faces are dropped (stray triangles). Orientation is then made
//!    consistent per part by `validate::orient`, as for strict loading.
//!
//! Determinism: only `Vec`s in file order or sorted are iterated; no hash map is used.

use glam::DVec3;

use super::triangulate::triangulate;
use super::validate::RawMesh;
use crate::diagnostic::Diagnostic;
use crate::mesh::newell_normal;

/// How many faces (or edges, vertices, parts) a repair warning names before "and N more".
const NAMED: usize = 3;

/// What the repair step changed, by kind; all zero for a mesh loaded as it was (and always
/// under `repair = "strict"`, which refuses instead).
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Repairs {
    /// Faces out of their plane beyond the tolerance, split into triangles.
    pub non_planar_faces_split: usize,
    /// Faces flat on the mesh but not in a layer after thickness compensation, split.
    pub offset_faces_split: usize,
    /// Concave faces split into triangles.
    pub concave_faces_split: usize,
    /// Faces whose outline runs to a hole and back along a bridge edge, split into triangles.
    pub bridged_faces_split: usize,
    /// Flat faces of four or more corners split into triangles because strips could not fold
    /// every edge around them (`LoadOptions::split_polygons`).
    pub polygons_split_for_strips: usize,
    /// Triangles the split faces became.
    pub triangles_from_splits: usize,
    /// Faces with fewer than three distinct corners, dropped.
    pub collapsed_faces_dropped: usize,
    /// Faces of zero area (their corners on a line), dropped.
    pub zero_area_faces_dropped: usize,
    /// Faces repeating an earlier face, dropped.
    pub duplicate_faces_dropped: usize,
    /// Edges shared by three or more faces, cut apart.
    pub non_manifold_edges_cut: usize,
    /// Faces cut loose at those edges (all but the pair kept joined at each).
    pub faces_cut_loose: usize,
    /// Bow-tie vertices (separate fans of faces meeting at one point) split, not counting the
    /// ends of cut edges.
    pub bow_tie_vertices_split: usize,
    /// Vertex copies made by cutting edges and splitting bow-ties.
    pub vertices_added: usize,
    /// Loose parts smaller than `min_part_faces`, dropped.
    pub small_parts_dropped: usize,
    /// The faces of those parts.
    pub small_part_faces_dropped: usize,
    /// Faces re-oriented to match their neighbours (strict loading does this too).
    pub faces_reoriented: usize,
    /// Closed parts turned inside out so that their faces point outwards (strict too).
    pub parts_turned_outwards: usize,
}

/// Faces after a repair step: welded vertex ids, and the file's face each came from.
#[derive(Clone, Debug, Default)]
pub(super) struct Faces {
    /// Corner lists.
    pub faces: Vec<Vec<u32>>,
    /// Per face, its face in the file (numbered as the reader numbers them).
    pub sources: Vec<usize>,
}

impl Faces {
    fn push(&mut self, face: Vec<u32>, source: usize) {
        self.faces.push(face);
        self.sources.push(source);
    }
}

/// One kind of repair: how often, and the first few places for the warning.
#[derive(Default)]
struct Tally {
    count: usize,
    /// Text naming each of the first places, and the file face it concerns.
    first: Vec<(String, usize)>,
}

impl Tally {
    fn add(&mut self, raw: &RawMesh, face: usize) {
        self.add_named(raw.face_label(face), face);
    }

    fn add_named(&mut self, text: String, face: usize) {
        self.count += 1;
        if self.first.len() < NAMED {
            self.first.push((text, face));
        }
    }

    /// The warning `"{what} {count} {items}: A, B, C and N more"`, at the first named face's
    /// line.
    fn warning(&self, raw: &RawMesh, message: String) -> Option<Diagnostic> {
        if self.count == 0 {
            return None;
        }
        let names: Vec<&str> = self.first.iter().map(|(text, _)| text.as_str()).collect();
        let mut list = names.join(", ");
        if self.count > names.len() {
            list.push_str(&format!(" and {} more", self.count - names.len()));
        }
        let faces: Vec<usize> = self.first.iter().map(|&(_, f)| f).collect();
        Some(raw.faces_warning(&faces, format!("{message}: {list}")))
    }
}

/// The geometric tolerances of one mesh, from its welded size.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tolerances {
    /// Below this area (mm²) a face is degenerate.
    pub min_area: f64,
}

/// Step 1: every face on its own. Drops degenerate faces, splits the ones later stages cannot
/// unfold whole; errors on a face that overlaps itself. Also returns the warnings.
pub(super) fn clean_faces(
    raw: &RawMesh,
    welded_of_raw: &[u32],
    positions: &[DVec3],
    tolerances: Tolerances,
    repairs: &mut Repairs,
    warnings: &mut Vec<Diagnostic>,
) -> Result<Faces, Diagnostic> {
    let mut tallies = CleanTallies::default();
    let mut out = Faces::default();
    for (f, raw_face) in raw.faces.iter().enumerate() {
        let mut face = super::validate::welded_face(raw_face, welded_of_raw);
        remove_spikes(&mut face);
        let mut distinct = face.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() < 3 {
            tallies.collapsed.add(raw, f);
            continue;
        }
        let points: Vec<DVec3> = face.iter().map(|&v| position_of(positions, v)).collect();
        let normal = newell_normal(points.iter().copied());
        if normal.length() / 2.0 < tolerances.min_area || normal.length() == 0.0 {
            if spread_area(&points) < tolerances.min_area {
                tallies.zero_area.add(raw, f);
                continue;
            }
            return Err(winds_round(raw, f));
        }
        let unit = normal / normal.length();
        let Some(reason) = split_reason(&face, distinct.len(), &points, unit) else {
            out.push(face, f);
            continue;
        };
        let triangles = triangles_of(raw, f, &face, &points, normal, positions, tolerances)?;
        tallies.triangles[reason as usize] += triangles.len();
        tallies.split[reason as usize].add(raw, f);
        for triangle in triangles {
            out.push(triangle, f);
        }
    }
    tallies.report(raw, repairs, warnings);
    Ok(out)
}

/// Why step 1 splits a face into triangles; the index of its tallies in [`CleanTallies`].
#[derive(Clone, Copy)]
enum SplitReason {
    NonPlanar = 0,
    Concave = 1,
    Bridged = 2,
}

/// Why `face` (with `distinct` distinct corners, at `points`, its unit normal `unit`) must be
/// split, or `None` when later stages can unfold it whole. A corner visited twice means the
/// outline runs out to a hole and back along a bridge edge.
fn split_reason(
    face: &[u32],
    distinct: usize,
    points: &[DVec3],
    unit: DVec3,
) -> Option<SplitReason> {
    if distinct < face.len() {
        Some(SplitReason::Bridged)
    } else if face.len() > 3 && !super::validate::is_planar(points, unit) {
        Some(SplitReason::NonPlanar)
    } else if face.len() > 3 && !super::validate::is_convex(points, unit) {
        Some(SplitReason::Concave)
    } else {
        None
    }
}

/// `face` (the file's face `f`, corners at `points`, Newell normal `normal`) split into
/// triangles by ear clipping, winding as the face does. An error when the face overlaps
/// itself, or a triangle comes out degenerate (which only a self-touching outline gives).
fn triangles_of(
    raw: &RawMesh,
    f: usize,
    face: &[u32],
    points: &[DVec3],
    normal: DVec3,
    positions: &[DVec3],
    tolerances: Tolerances,
) -> Result<Vec<Vec<u32>>, Diagnostic> {
    let Some(triangles) = triangulate(points, face, normal) else {
        return Err(winds_round(raw, f));
    };
    let mut made = Vec::with_capacity(triangles.len());
    for [a, b, c] in triangles {
        let triangle = vec![face[a], face[b], face[c]];
        let corners = triangle.iter().map(|&v| position_of(positions, v));
        if newell_normal(corners).length() / 2.0 < tolerances.min_area {
            return Err(winds_round(raw, f));
        }
        made.push(triangle);
    }
    Ok(made)
}

/// What step 1 changed, by kind, for [`Repairs`] and the warnings.
#[derive(Default)]
struct CleanTallies {
    /// Faces split, by [`SplitReason`].
    split: [Tally; 3],
    /// Triangles they became, by [`SplitReason`].
    triangles: [usize; 3],
    collapsed: Tally,
    zero_area: Tally,
}

impl CleanTallies {
    /// Counts the changes into `repairs` and adds one warning per kind that happened.
    fn report(self, raw: &RawMesh, repairs: &mut Repairs, warnings: &mut Vec<Diagnostic>) {
        let [non_planar, concave, bridged] = &self.split;
        let (collapsed, zero_area, triangles_made) =
            (&self.collapsed, &self.zero_area, self.triangles);
        repairs.non_planar_faces_split = non_planar.count;
        repairs.concave_faces_split = concave.count;
        repairs.bridged_faces_split = bridged.count;
        repairs.triangles_from_splits = triangles_made.iter().sum();
        repairs.collapsed_faces_dropped = collapsed.count;
        repairs.zero_area_faces_dropped = zero_area.count;
        let fold_note = "(the new edges fold; those flatter than the cutter's `flat_fold` are not \
                         scored)";
        warnings.extend(
            [
                non_planar.warning(
                    raw,
                    format!(
                        "split {} faces that were not planar into {} triangles {fold_note}",
                        non_planar.count, triangles_made[0]
                    ),
                ),
                concave.warning(
                    raw,
                    format!(
                        "split {} concave faces into {} triangles {fold_note}",
                        concave.count, triangles_made[1]
                    ),
                ),
                bridged.warning(
                    raw,
                    format!(
                        "split {} faces whose outline runs round a hole (along a bridge edge) \
                         into {} triangles {fold_note}",
                        bridged.count, triangles_made[2]
                    ),
                ),
                collapsed.warning(
                    raw,
                    format!(
                        "dropped {} faces with fewer than three distinct corners",
                        collapsed.count
                    ),
                ),
                zero_area.warning(
                    raw,
                    format!(
                        "dropped {} faces of zero area (their corners on a line)",
                        zero_area.count
                    ),
                ),
            ]
            .into_iter()
            .flatten(),
        );
    }
}

/// The error for a face that crosses or touches itself, which no split can mend.
fn winds_round(raw: &RawMesh, f: usize) -> Diagnostic {
    raw.face_error(
        f,
        format!("face {f} overlaps itself (its outline crosses or touches itself)"),
        Some("redraw it as one or more simple polygons in your modeller"),
    )
}

/// Removes zero-width spikes: a corner whose neighbours are the same vertex (`… a b a …`),
/// which a face walking out along an edge and straight back has.
fn remove_spikes(face: &mut Vec<u32>) {
    let mut i = 0;
    while face.len() >= 3 && i < face.len() {
        let n = face.len();
        let (prev, next) = (face[(i + n - 1) % n], face[(i + 1) % n]);
        if prev == next {
            // Drop the tip and one of the two copies of its base.
            let (first, second) = (i, (i + 1) % n);
            let (high, low) = (first.max(second), first.min(second));
            face.remove(high);
            face.remove(low);
            i = i.saturating_sub(2);
        } else {
            i += 1;
        }
    }
}

/// The area spanned by the points: largest triangle from the first point to the farthest one.
fn spread_area(points: &[DVec3]) -> f64 {
    let Some(&origin) = points.first() else { return 0.0 };
    let far = points.iter().copied().fold(origin, |best, p| {
        if p.distance_squared(origin) > best.distance_squared(origin) { p } else { best }
    });
    let axis = far - origin;
    points.iter().map(|&p| axis.cross(p - origin).length() / 2.0).fold(0.0, f64::max)
}

/// A face's corners in a canonical cyclic order: started at the smallest vertex, and walked in
/// the direction whose second corner is smaller, so that a face and its reverse compare equal.
fn cyclic_key(face: &[u32]) -> Vec<u32> {
    let n = face.len();
    let start = (0..n).min_by_key(|&i| face[i]).unwrap_or(0);
    let forward: Vec<u32> = (0..n).map(|k| face[(start + k) % n]).collect();
    let backward: Vec<u32> = (0..n).map(|k| face[(start + n - k) % n]).collect();
    forward.min(backward)
}

/// Step 2: drops every face that repeats an earlier one (the same corners in the same cyclic
/// order, either way round).
pub(super) fn drop_duplicates(
    raw: &RawMesh,
    faces: Faces,
    repairs: &mut Repairs,
    warnings: &mut Vec<Diagnostic>,
) -> Faces {
    let mut keys: Vec<(Vec<u32>, usize)> =
        faces.faces.iter().enumerate().map(|(i, f)| (cyclic_key(f), i)).collect();
    keys.sort_unstable();
    let mut duplicate_of: Vec<Option<usize>> = vec![None; faces.faces.len()];
    for group in keys.chunk_by(|x, y| x.0 == y.0) {
        let first = group[0].1;
        for &(_, i) in &group[1..] {
            duplicate_of[i] = Some(first);
        }
    }
    let mut tally = Tally::default();
    let mut out = Faces::default();
    let sources = faces.sources.clone();
    for (i, (face, source)) in faces.faces.into_iter().zip(faces.sources).enumerate() {
        match duplicate_of[i] {
            Some(first) => {
                let original = sources[first];
                let text =
                    format!("{} repeats {}", raw.face_label(source), raw.face_label(original));
                tally.add_named(text, source);
            }
            None => out.push(face, source),
        }
    }
    repairs.duplicate_faces_dropped = tally.count;
    warnings.extend(tally.warning(raw, format!("dropped {} duplicate faces", tally.count)));
    out
}

/// One face's use of an undirected edge `a < b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Half {
    a: u32,
    b: u32,
    face: u32,
    /// Where the edge starts in the face.
    at: u32,
    /// Whether the face runs from `a` to `b`.
    forward: bool,
}

/// Every edge use, sorted by edge then face.
fn halves(faces: &[Vec<u32>]) -> Vec<Half> {
    let mut halves = Vec::with_capacity(faces.iter().map(Vec::len).sum());
    for (f, face) in faces.iter().enumerate() {
        for (i, &from) in face.iter().enumerate() {
            let to = face[(i + 1) % face.len()];
            halves.push(Half {
                a: from.min(to),
                b: from.max(to),
                face: f as u32,
                at: i as u32,
                forward: from < to,
            });
        }
    }
    halves.sort_unstable();
    halves
}

/// A union-find over indices, with path halving; unions keep the smaller root.
struct UnionFind(Vec<u32>);

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n as u32).collect())
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let parent = self.0[x as usize];
            self.0[x as usize] = self.0[parent as usize];
            x = parent;
        }
        x
    }

    fn union(&mut self, x: u32, y: u32) {
        let (x, y) = (self.find(x), self.find(y));
        let (low, high) = (x.min(y), x.max(y));
        self.0[high as usize] = low;
    }
}

/// Step 3: cuts edges shared by three or more faces apart and splits bow-tie vertices, by
/// giving each fan of faces around a vertex its own copy of it. `positions` grows by the
/// copies.
pub(super) fn split_fans(
    raw: &RawMesh,
    faces: Faces,
    positions: &mut Vec<DVec3>,
    repairs: &mut Repairs,
    warnings: &mut Vec<Diagnostic>,
) -> Result<Faces, Diagnostic> {
    let Faces { faces: mut lists, sources } = faces;
    let corners = Corners::of(&lists);
    let mut fans = UnionFind::new(corners.count());
    let all = halves(&lists);
    // Faces joined through edges of exactly two faces form the fans around each vertex.
    for group in all.chunk_by(same_edge) {
        if let [x, y] = group {
            corners.join(&mut fans, x, y, &lists);
        }
    }
    let cuts = cut_shared_edges(raw, &lists, &sources, positions, &corners, &mut fans, &all)?;
    let copies =
        copy_vertex_per_fan(&mut lists, &sources, &corners, &mut fans, positions, &cuts.ends)?;
    check_edges_separated(raw, positions, &lists, &sources)?;
    repairs.non_manifold_edges_cut = cuts.edges.count;
    repairs.faces_cut_loose = cuts.loose.len();
    repairs.bow_tie_vertices_split = copies.bow_ties.count;
    repairs.vertices_added = copies.added;
    warnings.extend(cuts.edges.warning(
        raw,
        format!(
            "cut {} edges shared by three or more faces (non-manifold): at each, the two faces \
             that meet most naturally stay joined and the other {} faces are cut loose",
            cuts.edges.count,
            cuts.loose.len()
        ),
    ));
    warnings.extend(copies.bow_ties.warning(
        raw,
        format!(
            "split {} bow-tie vertices (separate fans of faces meeting at one point), one copy \
             per fan",
            copies.bow_ties.count
        ),
    ));
    Ok(Faces { faces: lists, sources })
}

/// Whether two edge uses are of the same edge, for `chunk_by` over sorted [`halves`].
fn same_edge(x: &Half, y: &Half) -> bool {
    (x.a, x.b) == (y.a, y.b)
}

/// Vertex `v`'s position; a vertex past the end (never made by the steps) at the origin.
fn position_of(positions: &[DVec3], v: u32) -> DVec3 {
    positions.get(v as usize).copied().unwrap_or(DVec3::ZERO)
}

/// Every corner of a face list, numbered in face order: face `f`'s corners are
/// `start[f]..start[f + 1]`. The fans around a vertex are classes of its corners.
struct Corners {
    start: Vec<u32>,
}

impl Corners {
    fn of(lists: &[Vec<u32>]) -> Self {
        let mut start = Vec::with_capacity(lists.len() + 1);
        start.push(0u32);
        for face in lists {
            start.push(start.last().copied().unwrap_or(0) + face.len() as u32);
        }
        Corners { start }
    }

    fn count(&self) -> usize {
        self.start.last().copied().unwrap_or(0) as usize
    }

    /// The corner of `half`'s face at `vertex`, one of the edge's two ends.
    fn at(&self, half: &Half, vertex: u32, lists: &[Vec<u32>]) -> u32 {
        let face = &lists[half.face as usize];
        let here = half.at as usize;
        let i = if face[here] == vertex { here } else { (here + 1) % face.len() };
        self.start[half.face as usize] + i as u32
    }

    /// The fans of `half`'s face at the edge's two ends.
    fn fans_at(&self, fans: &mut UnionFind, half: &Half, lists: &[Vec<u32>]) -> (u32, u32) {
        (fans.find(self.at(half, half.a, lists)), fans.find(self.at(half, half.b, lists)))
    }

    /// Joins the fans of the faces of `x` and `y` (uses of one edge) at both of its ends.
    fn join(&self, fans: &mut UnionFind, x: &Half, y: &Half, lists: &[Vec<u32>]) {
        for vertex in [x.a, x.b] {
            fans.union(self.at(x, vertex, lists), self.at(y, vertex, lists));
        }
    }
}

/// The edges of three or more faces, once the faces that stay joined at each are chosen.
struct Cuts {
    /// The edges, for the warning.
    edges: Tally,
    /// Their ends, sorted: vertices split there are not also bow-ties.
    ends: Vec<u32>,
    /// The faces cut loose at some edge, sorted.
    loose: Vec<u32>,
}

/// Chooses at every edge of three or more faces which of them stay joined (joining their fans
/// in `fans`); the rest are cut loose when vertices are copied per fan.
fn cut_shared_edges(
    raw: &RawMesh,
    lists: &[Vec<u32>],
    sources: &[usize],
    positions: &[DVec3],
    corners: &Corners,
    fans: &mut UnionFind,
    all: &[Half],
) -> Result<Cuts, Diagnostic> {
    let mut cuts = Cuts { edges: Tally::default(), ends: Vec::new(), loose: Vec::new() };
    for group in all.chunk_by(same_edge).filter(|g| g.len() > 2) {
        let kept = pairs_kept(raw, group, lists, sources, positions, corners, fans)?;
        let labels: Vec<String> =
            group.iter().map(|h| raw.face_label(sources[h.face as usize])).collect();
        // Triangles split from one face of the file name it once.
        let mut named = labels.clone();
        named.dedup();
        let kept_faces: Vec<usize> = kept.iter().flat_map(|&(i, j)| [i, j]).collect();
        let kept_text: Vec<String> =
            kept.iter().map(|&(i, j)| format!("{} and {}", labels[i], labels[j])).collect();
        cuts.edges.add_named(
            format!(
                "the edge {}–{} of {} (kept: {})",
                point(position_of(positions, group[0].a)),
                point(position_of(positions, group[0].b)),
                named.join(", "),
                if kept_text.is_empty() { "none".to_owned() } else { kept_text.join("; ") }
            ),
            sources[group[0].face as usize],
        );
        cuts.ends.extend([group[0].a, group[0].b]);
        cuts.loose
            .extend((0..group.len()).filter(|k| !kept_faces.contains(k)).map(|k| group[k].face));
    }
    cuts.ends.sort_unstable();
    cuts.ends.dedup();
    cuts.loose.sort_unstable();
    cuts.loose.dedup();
    Ok(cuts)
}

/// The pairs of `group` (uses of one edge of three or more faces, by index in `group`) that
/// stay joined at the edge. Faces in the same fan at both ends are joined around the edge
/// through the rest of the surface: they keep sharing it whatever is cut (a fin on a surface is
/// cut off the surface, never the surface off the fin); three such faces are an error. Where
/// no pair is joined so, the pair meeting most naturally is joined.
fn pairs_kept(
    raw: &RawMesh,
    group: &[Half],
    lists: &[Vec<u32>],
    sources: &[usize],
    positions: &[DVec3],
    corners: &Corners,
    fans: &mut UnionFind,
) -> Result<Vec<(usize, usize)>, Diagnostic> {
    let mut classes: Vec<((u32, u32), usize)> =
        group.iter().enumerate().map(|(k, h)| (corners.fans_at(fans, h, lists), k)).collect();
    classes.sort_unstable();
    let mut kept: Vec<(usize, usize)> = Vec::new();
    for class in classes.chunk_by(|x, y| x.0 == y.0) {
        match class {
            [_] => {}
            [x, y] => kept.push((x.1.min(y.1), x.1.max(y.1))),
            _ => return Err(inseparable(raw, positions, group, sources)),
        }
    }
    if kept.is_empty()
        && let Some((i, j)) = most_natural_pair(group, lists, positions, corners, fans)
    {
        corners.join(fans, &group[i], &group[j], lists);
        kept.push((i, j));
    }
    Ok(kept)
}

/// The pair of `group` meeting most naturally: opposite directions first, then the flattest
/// angle (normals closest, one of them turned if they run the same way), then the lowest faces
/// (the group is sorted by face). Joining it must not bring a third face into the fans of both;
/// `None` when every pair would.
fn most_natural_pair(
    group: &[Half],
    lists: &[Vec<u32>],
    positions: &[DVec3],
    corners: &Corners,
    fans: &mut UnionFind,
) -> Option<(usize, usize)> {
    let normals: Vec<DVec3> = group
        .iter()
        .map(|h| {
            let face = &lists[h.face as usize];
            newell_normal(face.iter().map(|&v| position_of(positions, v))).normalize_or_zero()
        })
        .collect();
    let fans_at: Vec<(u32, u32)> = group.iter().map(|h| corners.fans_at(fans, h, lists)).collect();
    let mut best: Option<(bool, f64, usize, usize)> = None;
    for i in 0..group.len() {
        for j in i + 1..group.len() {
            let (fi, fj) = (fans_at[i], fans_at[j]);
            let third = (0..group.len()).any(|k| {
                k != i
                    && k != j
                    && (fans_at[k].0 == fi.0 || fans_at[k].0 == fj.0)
                    && (fans_at[k].1 == fi.1 || fans_at[k].1 == fj.1)
            });
            if third {
                continue;
            }
            let opposite = group[i].forward != group[j].forward;
            let cos = normals[i].dot(normals[j]);
            let flatness = if opposite { cos } else { -cos };
            if best.is_none_or(|(o, c, ..)| (opposite, flatness) > (o, c)) {
                best = Some((opposite, flatness, i, j));
            }
        }
    }
    best.map(|(_, _, i, j)| (i, j))
}

/// What copying vertices per fan did.
struct VertexCopies {
    /// Vertices split that are not the end of a cut edge, for the warning.
    bow_ties: Tally,
    /// Copies made.
    added: usize,
}

/// Gives every fan around a vertex its own copy of it and renumbers `lists` to match. By
/// vertex then corner: the fan of the lowest corner (the lowest face) keeps the vertex, every
/// other fan gets a copy, in order of its lowest corner. A vertex split that is not an end of a
/// cut edge (`cut_edge_ends`) is a bow-tie.
fn copy_vertex_per_fan(
    lists: &mut [Vec<u32>],
    sources: &[usize],
    corners: &Corners,
    fans: &mut UnionFind,
    positions: &mut Vec<DVec3>,
    cut_edge_ends: &[u32],
) -> Result<VertexCopies, Diagnostic> {
    let mut by_vertex: Vec<(u32, u32)> = Vec::with_capacity(corners.count());
    for (f, face) in lists.iter().enumerate() {
        for (i, &v) in face.iter().enumerate() {
            by_vertex.push((v, corners.start[f] + i as u32));
        }
    }
    by_vertex.sort_unstable();
    let mut new_vertex = vec![0u32; corners.count()];
    let mut copies = VertexCopies { bow_ties: Tally::default(), added: 0 };
    for group in by_vertex.chunk_by(|x, y| x.0 == y.0) {
        let v = group[0].0;
        let mut roots: Vec<(u32, u32)> = Vec::new();
        for &(_, c) in group {
            let root = fans.find(c);
            let id = match roots.iter().find(|(r, _)| *r == root) {
                Some(&(_, id)) => id,
                None => {
                    let id = if roots.is_empty() {
                        v
                    } else {
                        let id = u32::try_from(positions.len()).map_err(|_| {
                            Diagnostic::error(
                                "the mesh has more than 4294967295 vertices, too many",
                            )
                        })?;
                        positions.push(position_of(positions, v));
                        copies.added += 1;
                        id
                    };
                    roots.push((root, id));
                    id
                }
            };
            new_vertex[c as usize] = id;
        }
        if roots.len() > 1 && cut_edge_ends.binary_search(&v).is_err() {
            // The face of the corner group[0] is the lowest face at the vertex.
            let face = face_of_corner(&corners.start, group[0].1);
            copies.bow_ties.add_named(
                format!(
                    "the vertex at {} ({} fans)",
                    point(position_of(positions, v)),
                    roots.len()
                ),
                sources[face],
            );
        }
    }
    for (f, face) in lists.iter_mut().enumerate() {
        for (i, v) in face.iter_mut().enumerate() {
            *v = new_vertex[corners.start[f] as usize + i];
        }
    }
    Ok(copies)
}

/// Checks that no edge is left with three or more faces. Cutting faces loose fails only where
/// a third face is joined to a pair around both ends through other edges (checked per edge
/// while cutting; a later join can still bring one in).
fn check_edges_separated(
    raw: &RawMesh,
    positions: &[DVec3],
    lists: &[Vec<u32>],
    sources: &[usize],
) -> Result<(), Diagnostic> {
    let after = halves(lists);
    match after.chunk_by(same_edge).find(|g| g.len() > 2) {
        Some(group) => Err(inseparable(raw, positions, group, sources)),
        None => Ok(()),
    }
}

/// The error for an edge of three or more faces (`group`, its uses) that splitting vertices
/// cannot cut apart.
fn inseparable(
    raw: &RawMesh,
    positions: &[DVec3],
    group: &[Half],
    sources: &[usize],
) -> Diagnostic {
    let sharing: Vec<usize> = group.iter().map(|h| sources[h.face as usize]).collect();
    let labels: Vec<String> = sharing.iter().map(|&f| raw.face_label(f)).collect();
    raw.faces_error(
        &sharing,
        format!(
            "edge between vertices {} and {} is shared by {} faces (non-manifold), and they \
             cannot be cut apart there (three of them are joined around it by other edges): {}",
            point(position_of(positions, group[0].a)),
            point(position_of(positions, group[0].b)),
            group.len(),
            labels.join(", ")
        ),
        Some(
            "an edge can join at most two faces of a paper model; separate the parts or delete \
             the extra faces",
        ),
    )
}

/// The face a corner index (from `start`) belongs to.
fn face_of_corner(start: &[u32], corner: u32) -> usize {
    start.partition_point(|&s| s <= corner).saturating_sub(1)
}

/// A position for messages.
fn point(p: DVec3) -> String {
    format!("({:.3}, {:.3}, {:.3})", p.x, p.y, p.z)
}

/// Step 4: drops the parts (faces joined through edges) with fewer than `min_part_faces`
/// faces. Errors when nothing would be left.
pub(super) fn drop_small_parts(
    raw: &RawMesh,
    faces: Faces,
    min_part_faces: usize,
    repairs: &mut Repairs,
    warnings: &mut Vec<Diagnostic>,
) -> Result<Faces, Diagnostic> {
    let count = faces.faces.len();
    let mut parts = UnionFind::new(count);
    for group in halves(&faces.faces).chunk_by(|x, y| (x.a, x.b) == (y.a, y.b)) {
        if let [x, y] = group {
            parts.union(x.face, y.face);
        }
    }
    let root: Vec<u32> = (0..count as u32).map(|f| parts.find(f)).collect();
    let mut size = vec![0usize; count];
    for &r in &root {
        size[r as usize] += 1;
    }
    let mut tally = Tally::default();
    let mut dropped_faces = 0usize;
    let mut out = Faces::default();
    for (f, (face, source)) in faces.faces.into_iter().zip(faces.sources).enumerate() {
        let part = root[f] as usize;
        if size[part] >= min_part_faces {
            out.push(face, source);
            continue;
        }
        dropped_faces += 1;
        // A part's root is its lowest face, so it is named once, by that face.
        if part == f {
            tally.add_named(
                format!("the part of {} ({} faces)", raw.face_label(source), size[part]),
                source,
            );
        }
    }
    if out.faces.is_empty() && count > 0 {
        return Err(Diagnostic::error(format!(
            "every part of the mesh has fewer than `min_part_faces` = {min_part_faces} faces, so \
             none is left"
        ))
        .with_help("set `min_part_faces` lower in this [[model]] (1 keeps every face)"));
    }
    repairs.small_parts_dropped = tally.count;
    repairs.small_part_faces_dropped = dropped_faces;
    warnings.extend(tally.warning(
        raw,
        format!(
            "dropped {} loose parts with fewer than `min_part_faces` = {min_part_faces} faces \
             ({dropped_faces} faces in all)",
            tally.count
        ),
    ));
    Ok(out)
}

/// Step 6, on the oriented mesh: a face flat on the mesh need not be flat in the two layers'
/// meshes, which `offset` moves by ±`compensation`/2 along the vertex normals, and a face that
/// is not flat there does not unfold isometrically (`verify` would refuse the layout). Faces of
/// four or more corners that leave their plane in either layer beyond the tolerance are split
/// into triangles (`Auto`) or refused (`Strict`). The vertex normals are computed as `offset`
/// computes them, on the faces as they are, so splitting (which changes them a little) repeats
/// until every face passes.
pub(super) fn split_for_offsets(
    raw: &RawMesh,
    positions: &[DVec3],
    faces: Faces,
    compensation: f64,
    strict: bool,
    repairs: &mut Repairs,
    warnings: &mut Vec<Diagnostic>,
) -> Result<Faces, Diagnostic> {
    let half = compensation / 2.0;
    let mut faces = faces;
    let mut tally = Tally::default();
    let mut triangles_made = 0usize;
    if half == 0.0 {
        return Ok(faces);
    }
    loop {
        let at = |v: u32| positions.get(v as usize).copied().unwrap_or(DVec3::ZERO);
        // As `stage::offset::offset`: area-weighted face normals summed per vertex.
        let mut normals = vec![DVec3::ZERO; positions.len()];
        for face in &faces.faces {
            let n = newell_normal(face.iter().map(|&v| at(v)));
            for &v in face {
                normals[v as usize] += n;
            }
        }
        let normals: Vec<DVec3> =
            normals.into_iter().map(|n| n.try_normalize().unwrap_or(DVec3::ZERO)).collect();
        let bent = |face: &[u32]| -> Option<char> {
            if face.len() <= 3 {
                return None;
            }
            [(1.0, 'A'), (-1.0, 'B')].into_iter().find_map(|(sign, layer)| {
                let moved: Vec<DVec3> =
                    face.iter().map(|&v| at(v) + normals[v as usize] * (sign * half)).collect();
                (!unfolds_isometrically(&moved)).then_some(layer)
            })
        };
        let mut changed = false;
        let mut out = Faces::default();
        for (face, source) in faces.faces.into_iter().zip(faces.sources) {
            let Some(layer) = bent(&face) else {
                out.push(face, source);
                continue;
            };
            if strict {
                return Err(raw.face_error(
                    source,
                    format!(
                        "face {source} is not planar in layer {layer}: thickness compensation \
                         moves its corners along their normals, out of one plane"
                    ),
                    Some("triangulate it in your modeller, or lower `compensation`"),
                ));
            }
            let points: Vec<DVec3> = face.iter().map(|&v| at(v)).collect();
            triangles_made += split_into_triangles(raw, &points, &face, source, &mut out)?;
            if !tally.first.iter().any(|&(_, f)| f == source) {
                tally.add(raw, source);
            }
            changed = true;
        }
        faces = out;
        if !changed {
            break;
        }
    }
    repairs.offset_faces_split = tally.count;
    repairs.triangles_from_splits += triangles_made;
    warnings.extend(tally.warning(
        raw,
        format!(
            "split {} faces that would not be planar after thickness compensation (the two \
             layers move each corner along its own normal) into {triangles_made} triangles",
            tally.count
        ),
    ));
    Ok(faces)
}

/// Splits `face` (corners at `points`, from the file's face `source`) into triangles by ear
/// clipping, winding as the face does, onto `out`; returns how many. An error when the face
/// overlaps itself.
fn split_into_triangles(
    raw: &RawMesh,
    points: &[DVec3],
    face: &[u32],
    source: usize,
    out: &mut Faces,
) -> Result<usize, Diagnostic> {
    let normal = newell_normal(points.iter().copied());
    let Some(triangles) = triangulate(points, face, normal) else {
        return Err(winds_round(raw, source));
    };
    for &[a, b, c] in &triangles {
        out.push(vec![face[a], face[b], face[c]], source);
    }
    Ok(triangles.len())
}

/// Splits every face of four or more corners into triangles (each face's source kept, its
/// winding kept), for a mesh whose strips could not fold every edge around its polygons: a
/// face folds to at most two neighbours in each layer of chains, so a closed mesh of quads, or
/// a 32-gon cap, always leaves edges unfolded, and its triangles do not. The new edges lie in
/// the polygon's plane, so they are folds of 0° and are not scored.
pub(super) fn split_for_strips(
    raw: &RawMesh,
    positions: &[DVec3],
    faces: Faces,
    repairs: &mut Repairs,
    warnings: &mut Vec<Diagnostic>,
) -> Result<Faces, Diagnostic> {
    let mut tally = Tally::default();
    let mut triangles_made = 0usize;
    let mut out = Faces::default();
    for (face, source) in faces.faces.into_iter().zip(faces.sources) {
        if face.len() <= 3 {
            out.push(face, source);
            continue;
        }
        let points: Vec<DVec3> = face.iter().map(|&v| positions[v as usize]).collect();
        triangles_made += split_into_triangles(raw, &points, &face, source, &mut out)?;
        if !tally.first.iter().any(|&(_, f)| f == source) {
            tally.add(raw, source);
        }
    }
    repairs.polygons_split_for_strips = tally.count;
    repairs.triangles_from_splits += triangles_made;
    warnings.extend(tally.warning(
        raw,
        format!(
            "split {} faces of four or more corners into {triangles_made} triangles, because \
             strips of the faces as they were left edges unfolded (a face folds to at most two \
             neighbours in each layer); the new edges are flat and not scored",
            tally.count
        ),
    ));
    Ok(out)
}

/// Whether a polygon lays flat isometrically from any of its edges, as `flat` lays faces
/// (origin at the edge's start, x along it, y = normal × x): every distance between two
/// corners kept within 0.9 × 1e-6 × (1 + length) mm, under the tolerance `unfold` checks its
/// nets against (`net_is_isometric`, 1e-6 × (1 + length)), which is far under `verify`'s.
fn unfolds_isometrically(points: &[DVec3]) -> bool {
    let normal = newell_normal(points.iter().copied()).normalize_or_zero();
    let n = points.len();
    (0..n).all(|k| {
        let (a, b) = (points[k], points[(k + 1) % n]);
        let x = (b - a).normalize_or_zero();
        let y = normal.cross(x);
        let flat: Vec<(f64, f64)> =
            points.iter().map(|&p| ((p - a).dot(x), (p - a).dot(y))).collect();
        (0..n).all(|i| {
            (i + 1..n).all(|j| {
                let d3 = points[i].distance(points[j]);
                let (dx, dy) = (flat[i].0 - flat[j].0, flat[i].1 - flat[j].1);
                let d2 = (dx * dx + dy * dy).sqrt();
                (d3 - d2).abs() <= 0.9e-6 * (1.0 + d3)
            })
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spikes_are_removed_and_a_face_and_its_reverse_share_a_key() {
        let mut face = vec![1, 2, 7, 2, 3];
        remove_spikes(&mut face);
        assert_eq!(face, vec![1, 2, 3]);
        let mut wrapped = vec![7, 1, 2, 3, 1];
        remove_spikes(&mut wrapped);
        assert_eq!(wrapped, vec![2, 3, 1]);
        let mut flat = vec![1, 2, 1];
        remove_spikes(&mut flat);
        assert!(flat.len() < 3);
        assert_eq!(cyclic_key(&[3, 1, 2]), cyclic_key(&[2, 1, 3]));
        assert_ne!(cyclic_key(&[1, 2, 3, 4]), cyclic_key(&[1, 3, 2, 4]));
    }

    #[test]
    fn corners_map_back_to_their_faces() {
        let start = [0, 3, 7, 10];
        assert_eq!(face_of_corner(&start, 0), 0);
        assert_eq!(face_of_corner(&start, 2), 0);
        assert_eq!(face_of_corner(&start, 3), 1);
        assert_eq!(face_of_corner(&start, 9), 2);
    }
}

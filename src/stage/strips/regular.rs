//! The `regular` strip algorithm: the zigzag rows of a grid mesh (paper 3.2.1, Figure 5),
//! one direction per layer, joined end to end where they still fit.
//!
//! **Grid detection.** A *strip family* gives every face a *side*: for a triangle, the one edge
//! its strip does not cross; for a quadrilateral, the pair of opposite edges it does not cross.
//! The strips are what is left of the dual graph without the sides, so every face has at most
//! two strip neighbours: each strip is a chain (or a loop, on a closed grid). On a grid a family
//! is fixed by one face's side and spreads to every face by two local rules:
//!
//! - across a side, the neighbour's side is the same edge (the side lies on a grid line that
//!   bounds the strips on both of its sides);
//! - across a crossed edge `e`, from a triangle whose side meets `e` at vertex `p`: the next
//!   triangle's side is the edge through `e`'s other vertex where `p` has six faces around it
//!   (three on the boundary), which makes the alternating zigzag of a valence-6 grid, and the
//!   edge through `p` where `p` has four (the grid line runs straight on). At any other vertex
//!   (one with five faces next to a boundary of half triangles, say, or a boundary vertex with
//!   two faces, which may be a corner or a straight boundary) the geometry decides: the
//!   candidate that lines up better with the grid line. For quadrilaterals the next face simply
//!   crosses the edge opposite `e`.
//!
//! These rules reproduce the rows of square grids split into triangles (either diagonal
//! pattern), valence-6 triangular grids, valence-4/8 ("union jack") grids and quad grids. Every
//! family is spread from each side of the first face of each part; a face reached with two
//! different sides keeps the first (it still has one side, so strips stay chains) and counts as
//! a disagreement. A mesh is a grid when some family disagrees at no more than 5 % of faces.
//!
//! **Layers.** Layer A folds a family's strips. Layer B folds another family that differs from
//! A's in nearly every face (so every connection is crossed by at least one of them), or *B's
//! least*: everything A does not fold (A's sides), joined end to end along A's strips, which
//! makes the vertical zigzags of Figure 5 where no second family exists (the Table 1 hypars,
//! whose slanted families break at the half triangles of the row ends). A strip too long for
//! the sheet, or overlapping itself when unfolded, is cut only where the other layer folds too,
//! so cutting costs no coverage: A joins the connections only it can fold first, then the
//! shared ones in order along each strip, so a strip is cut exactly where it stops fitting. B
//! then folds everything A left, and both layers fold the other's connections where a strip
//! end meets another strip's end (U turns and serpentines), which is what makes few strips.
//!
//! Every family with B's least, and every pair of families, is folded (in parallel); the one
//! with the fewest unconnected connections, then the fewest strips, is kept. `direction = "u"`
//! gives layer A the side with fewer strips, `"v"` the other.

use rayon::prelude::*;

use crate::mesh::{FaceId, Mesh, VertexId};
use crate::stage::dual::{ConnectionId, DualGraph};

use super::folding::{Folding, share_ends};
use super::patch::Patches;
use super::sets::finish;
use super::sheet::{TooLarge, patch_rules, singletons};
use super::{Algorithm, Direction, StripOptions, StripSets};

/// The share of faces where a family's spreading rules may disagree, or two families agree,
/// for the mesh to count as a grid.
const IRREGULAR_SHARE: f64 = 0.05;

/// Why a mesh is not a grid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum NotAGrid {
    /// Some face has neither three nor four corners.
    Polygons,
    /// Triangles and quadrilaterals mixed.
    Mixed,
    /// Every family's grid lines disagree at too many faces.
    Disagree {
        /// The faces where the best family disagrees.
        at: Vec<FaceId>,
        /// Faces of the mesh.
        of: usize,
    },
}

impl NotAGrid {
    /// Why, in words, naming a face by `name` (the mesh's id for the one the algorithm saw).
    pub(super) fn describe(&self, name: impl Fn(FaceId) -> FaceId) -> String {
        match self {
            NotAGrid::Polygons => "its faces are not triangles or quadrilaterals".into(),
            NotAGrid::Mixed => "it mixes triangles and quadrilaterals".into(),
            NotAGrid::Disagree { at, of } => format!(
                "its grid lines disagree at {} of {of} faces, the first face {}",
                at.len(),
                at.iter().map(|&f| name(f).0).min().unwrap_or(0)
            ),
        }
    }
}

/// Each face's edges as connections (`None` on the boundary), in the face's vertex order:
/// edge `i` runs from vertex `i` to vertex `i + 1`.
struct FaceEdges {
    /// Corners per face: 3 or 4, the same for every face.
    corners: usize,
    edges: Vec<[Option<ConnectionId>; 4]>,
}

impl FaceEdges {
    fn new(mesh: &Mesh, dual: &DualGraph) -> Result<Self, NotAGrid> {
        let corners = mesh.face_ids().next().map_or(3, |f| mesh.face(f).len());
        if !matches!(corners, 3 | 4) {
            return Err(NotAGrid::Polygons);
        }
        let mut edges = Vec::with_capacity(mesh.face_count());
        for f in mesh.face_ids() {
            let face = mesh.face(f);
            if face.len() != corners {
                return Err(NotAGrid::Mixed);
            }
            let mut row = [None; 4];
            for (i, slot) in row.iter_mut().enumerate().take(corners) {
                let (a, b) = (face[i], face[(i + 1) % corners]);
                *slot = dual.connections_of(f).iter().copied().find(|&c| {
                    let [x, y] = dual.connection(c).edge;
                    (x == a && y == b) || (x == b && y == a)
                });
            }
            edges.push(row);
        }
        Ok(FaceEdges { corners, edges })
    }

    /// The local index of connection `c` in face `f`.
    fn local(&self, f: FaceId, c: ConnectionId) -> usize {
        self.edges[f.index()].iter().position(|&e| e == Some(c)).expect("c borders f")
    }
}

/// A strip family: per face, its side (a triangle's uncrossed edge, or a quadrilateral's
/// uncrossed pair of opposite edges, 0 for edges 0 and 2, 1 for edges 1 and 3).
#[derive(Clone, Debug, PartialEq, Eq)]
struct Family {
    side: Vec<u8>,
    /// Faces where the spreading rules disagreed, sorted.
    disagreements: Vec<FaceId>,
}

impl Family {
    /// Whether the family's strips cross local edge `i` of face `f`.
    fn crosses(&self, edges: &FaceEdges, f: FaceId, i: usize) -> bool {
        let side = self.side[f.index()] as usize;
        if edges.corners == 3 { i != side } else { i % 2 != side }
    }

    /// Per connection, whether the family's strips cross it.
    fn crossed(&self, edges: &FaceEdges, dual: &DualGraph) -> Vec<bool> {
        let mut crossed = vec![false; dual.connections.len()];
        for (f, row) in edges.edges.iter().enumerate() {
            for (i, c) in row.iter().enumerate().take(edges.corners) {
                if let Some(c) = c {
                    crossed[c.index()] = self.crosses(edges, FaceId(f as u32), i);
                }
            }
        }
        crossed
    }
}

/// How a grid line behaves at a vertex, between two faces sharing an edge there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Turn {
    /// Six faces around it (three on the boundary): the zigzag of a valence-6 grid.
    Zigzag,
    /// Four faces around it: the line runs straight on.
    Straight,
    /// Anything else (an irregular vertex, say next to a boundary with half triangles, or a
    /// boundary vertex with two faces, which may be a corner or a straight boundary): the
    /// geometry decides, by which candidate side lies closer to the grid line's direction.
    Ask,
}

fn turns(mesh: &Mesh, dual: &DualGraph) -> Vec<Turn> {
    let mut faces = vec![0u32; mesh.vertex_count()];
    for f in mesh.face_ids() {
        for v in mesh.face(f) {
            faces[v.index()] += 1;
        }
    }
    let mut boundary = vec![false; mesh.vertex_count()];
    for e in &dual.boundary_edges {
        for v in e {
            boundary[v.index()] = true;
        }
    }
    faces
        .iter()
        .zip(&boundary)
        .map(|(&n, &b)| match (b, n) {
            (false, 6) | (true, 3) => Turn::Zigzag,
            (false, 4) => Turn::Straight,
            _ => Turn::Ask,
        })
        .collect()
}

/// |cos| of the angle between two mesh edges.
fn alignment(mesh: &Mesh, [a, b]: [VertexId; 2], [c, d]: [VertexId; 2]) -> f64 {
    let u = mesh.position(b) - mesh.position(a);
    let v = mesh.position(d) - mesh.position(c);
    let norm = u.length() * v.length();
    if norm > 0.0 { (u.dot(v) / norm).abs() } else { 0.0 }
}

/// Spreads a family from `seed_side` on the first face of every part. A face reached with two
/// different sides keeps the first and is recorded as a disagreement (an irregular spot: every
/// face still has one side, so the strips stay chains).
fn spread(
    mesh: &Mesh,
    dual: &DualGraph,
    edges: &FaceEdges,
    turns: &[Turn],
    seed_side: u8,
) -> Family {
    const UNSET: u8 = u8::MAX;
    let mut side = vec![UNSET; mesh.face_count()];
    let mut disagreements = Vec::new();
    let mut stack = Vec::new();
    for seed in mesh.face_ids() {
        if side[seed.index()] != UNSET {
            continue;
        }
        side[seed.index()] = seed_side;
        stack.push(seed);
        while let Some(f) = stack.pop() {
            let s = side[f.index()] as usize;
            for i in 0..edges.corners {
                let Some(c) = edges.edges[f.index()][i] else { continue };
                let g = dual.connection(c).other(f);
                let j = edges.local(g, c);
                let next = if edges.corners == 4 {
                    // Across a side the neighbour keeps that grid line as its side; across a
                    // crossed edge it crosses the opposite one.
                    if i % 2 == s { j % 2 } else { (j + 1) % 2 }
                } else if i == s {
                    j
                } else {
                    let face = mesh.face(f);
                    let (e0, e1) = (face[i], face[(i + 1) % 3]);
                    let side_vertices = [face[s], face[(s + 1) % 3]];
                    let (p, q) = if side_vertices.contains(&e0) { (e0, e1) } else { (e1, e0) };
                    let other = mesh.face(g);
                    let through = |v: VertexId| {
                        (0..3)
                            .find(|&k| k != j && (other[k] == v || other[(k + 1) % 3] == v))
                            .expect("a triangle has two edges through each corner")
                    };
                    let (on_p, on_q) = (through(p), through(q));
                    let straight_on = match turns[p.index()] {
                        Turn::Zigzag => false,
                        Turn::Straight => true,
                        Turn::Ask => {
                            let edge = |k: usize| [other[k], other[(k + 1) % 3]];
                            alignment(mesh, side_vertices, edge(on_p))
                                > alignment(mesh, side_vertices, edge(on_q))
                        }
                    };
                    if straight_on { on_p } else { on_q }
                } as u8;
                match side[g.index()] {
                    UNSET => {
                        side[g.index()] = next;
                        stack.push(g);
                    }
                    existing if existing != next => disagreements.push(g),
                    _ => {}
                }
            }
        }
    }
    disagreements.sort_unstable();
    disagreements.dedup();
    Family { side, disagreements }
}

/// A family's strips as connection sequences, each in order along its strip; a loop (closed
/// grid) starts just after a connection `shared` marks, so the one a chain cannot fold
/// (closing the loop) is one the other layer folds.
fn walks(dual: &DualGraph, crossed: &[bool], shared: &[bool]) -> Vec<Vec<ConnectionId>> {
    let faces = dual.face_count();
    let links = |f: FaceId| dual.connections_of(f).iter().copied().filter(|c| crossed[c.index()]);
    let mut seen = vec![false; faces];
    let mut walks = Vec::new();
    let walk_from = |start: FaceId, seen: &mut Vec<bool>| {
        let mut path = Vec::new();
        let (mut at, mut came) = (start, None);
        seen[start.index()] = true;
        while let Some(c) = links(at).find(|&c| Some(c) != came) {
            let next = dual.connection(c).other(at);
            path.push(c);
            if seen[next.index()] {
                break; // back at the start of a loop
            }
            seen[next.index()] = true;
            (at, came) = (next, Some(c));
        }
        path
    };
    // Chains from their ends first, then loops.
    for pass_loops in [false, true] {
        for f in (0..faces as u32).map(FaceId) {
            if seen[f.index()] || (!pass_loops && links(f).count() == 2) {
                continue;
            }
            let mut path = walk_from(f, &mut seen);
            if pass_loops && let Some(k) = path.iter().position(|c| shared[c.index()]) {
                path.rotate_left(k + 1);
            }
            if !path.is_empty() {
                walks.push(path);
            }
        }
    }
    walks
}

/// A pair of families tried, with both layers it folds.
struct Candidate<'m> {
    score: Score,
    /// The families: A's, and B's if any (else B's least).
    pair: (usize, Option<usize>),
    a: Folding<'m>,
    b: Folding<'m>,
}

/// How good a pair of families is: the less the better, field by field in this order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Score {
    /// Connections folded in neither layer.
    unconnected: usize,
    /// Strips in both layers.
    strips: usize,
    /// Strips in the layer with more of them.
    larger_layer: usize,
    /// Strips in layer A.
    strips_a: usize,
}

/// What [`select_regular`] finds.
pub(super) enum GridRows {
    /// The mesh is a grid: both layers as its rows.
    Rows(StripSets),
    /// Why the mesh is not a grid.
    NotAGrid(NotAGrid),
}

/// Both layers for a family in A and, in B, another family or (`None`) B's least: everything
/// A does not fold, joined end to end along A's strips.
fn fold_pair<'m>(
    dual: &'m DualGraph,
    singles: &Patches<'m>,
    crossed_a: &[bool],
    crossed_b: Option<&[bool]>,
) -> (Folding<'m>, Folding<'m>) {
    let n = dual.connections.len();
    let shared: Vec<bool> = match crossed_b {
        Some(crossed_b) => (0..n).map(|c| crossed_a[c] && crossed_b[c]).collect(),
        None => crossed_a.to_vec(),
    };
    let walks_a = walks(dual, crossed_a, &shared);
    let walks_b = crossed_b.map_or_else(Vec::new, |crossed_b| walks(dual, crossed_b, &shared));

    // A: what only A crosses first (B cannot fold it), then the shared connections in order
    // along each strip, so a strip stops exactly where the next piece would not fit.
    let mut a = Folding::new(singles.clone(), dual);
    for only_a in [true, false] {
        for &c in walks_a.iter().flatten() {
            if shared[c.index()] != only_a {
                a.try_fold(c);
            }
        }
    }
    // B: everything A does not fold, along B's strips, then whatever is left; then the
    // shared connections in order along B's strips.
    let mut b = Folding::new(singles.clone(), dual);
    for &c in walks_b.iter().flatten() {
        if !a.folded[c.index()] {
            b.try_fold(c);
        }
    }
    for c in (0..n as u32).map(ConnectionId) {
        if !a.folded[c.index()] && !b.folded[c.index()] && !b.try_fold(c) {
            a.try_fold(c);
        }
    }
    for &c in walks_b.iter().flatten() {
        if a.folded[c.index()] {
            b.try_fold(c);
        }
    }
    // End to end: fold the other layer's connections where two strip ends meet (for B's
    // least, this is all of its joins: every other connection along A's strips).
    share_ends(&mut a, &mut b);
    (a, b)
}

/// The two layers as rows of the mesh's grid, or why the mesh is not a grid.
pub(super) fn select_regular(
    mesh: &Mesh,
    dual: &DualGraph,
    options: &StripOptions,
) -> Result<GridRows, TooLarge> {
    let edges = match FaceEdges::new(mesh, dual) {
        Ok(edges) => edges,
        Err(why) => return Ok(GridRows::NotAGrid(why)),
    };
    let turns = turns(mesh, dual);
    let sides: &[u8] = if edges.corners == 3 { &[0, 1, 2] } else { &[0, 1] };
    let families: Vec<Family> =
        sides.iter().map(|&s| spread(mesh, dual, &edges, &turns, s)).collect();
    // A grid: a family that spreads with only a few disagreements (irregular spots next to a
    // boundary, say). B takes another such family that differs from it in nearly every face,
    // or B's least (`None`).
    let allowed = IRREGULAR_SHARE * mesh.face_count() as f64;
    let regular = |f: &Family| (f.disagreements.len() as f64) <= allowed;
    // A pair of families in either order gives nearly the same strips (`direction` swaps the
    // layers anyway), so each unordered pair is folded once.
    let mut pairs: Vec<(usize, Option<usize>)> = Vec::new();
    for (i, fa) in families.iter().enumerate().filter(|(_, f)| regular(f)) {
        pairs.push((i, None));
        for (j, fb) in families.iter().enumerate().skip(i + 1).filter(|(_, f)| regular(f)) {
            let same = fa.side.iter().zip(&fb.side).filter(|(x, y)| x == y).count();
            if same as f64 <= allowed {
                pairs.push((i, Some(j)));
            }
        }
    }
    if pairs.is_empty() {
        let best = families.iter().min_by_key(|f| f.disagreements.len()).expect("a family");
        return Ok(GridRows::NotAGrid(NotAGrid::Disagree {
            at: best.disagreements.clone(),
            of: mesh.face_count(),
        }));
    }

    let singles = singletons(mesh, dual, patch_rules(mesh, options))?;
    let crossed: Vec<Vec<bool>> = families.iter().map(|f| f.crossed(&edges, dual)).collect();
    let fold = |(i, j): (usize, Option<usize>)| {
        fold_pair(dual, &singles, &crossed[i], j.map(|j| crossed[j].as_slice()))
    };
    // Each pair folded in parallel; the reduction keeps the best by (score, pair), a total
    // order, so the result does not depend on the threads.
    let best = pairs
        .par_iter()
        .map(|&pair| {
            let (a, b) = fold(pair);
            let strips =
                |l: &Folding<'_>| dual.face_count() - l.folded.iter().filter(|&&f| f).count();
            let (sa, sb) = (strips(&a), strips(&b));
            let unconnected = a.folded.iter().zip(&b.folded).filter(|(x, y)| !**x && !**y).count();
            let score =
                Score { unconnected, strips: sa + sb, larger_layer: sa.max(sb), strips_a: sa };
            Candidate { score, pair, a, b }
        })
        .reduce_with(|x, y| if (x.score, x.pair) <= (y.score, y.pair) { x } else { y });
    let Candidate { score: Score { strips: total, strips_a, .. }, a, b, .. } =
        best.expect("at least one pair");
    // `u`: layer A takes the direction with fewer strips; `v` the other.
    let a_has_fewer = 2 * strips_a <= total;
    let [a, b] = if a_has_fewer == (options.direction == Direction::U) { [a, b] } else { [b, a] };
    let sets =
        finish(mesh, dual, [&a.patches, &b.patches], [a.folded, b.folded], Algorithm::Regular);
    Ok(GridRows::Rows(sets))
}

#[cfg(test)]
mod tests {
    /// The algorithm's own strips: cut only to fit the sheet.
    fn fitted(width: f64, height: f64, algorithm: Algorithm) -> StripOptions {
        StripOptions {
            economy: crate::stage::strips::Economy::Strips,
            ..StripOptions::new(width, height, algorithm)
        }
    }

    use super::*;
    use crate::shapes::{self, MeshData};
    use crate::stage::dual::dual_graph;
    use crate::stage::offset::{OffsetOptions, offset};
    use crate::stage::strips::{Figures, invariants, select};
    use crate::stage::unfold::unfold;

    /// An `nx` × `ny` grid of 10 mm squares, each split along a diagonal that alternates like
    /// a chequerboard, so vertices have four or eight faces (Figure 5 (e)).
    fn union_jack(nx: u32, ny: u32) -> MeshData {
        let mut vertices = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                vertices.push(crate::geom::DVec3::new(
                    10.0 * f64::from(i),
                    10.0 * f64::from(j),
                    0.0,
                ));
            }
        }
        let at = |i: u32, j: u32| j * (nx + 1) + i;
        let mut faces = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                if (i + j) % 2 == 0 {
                    faces.extend([vec![a, b, c], vec![a, c, d]]);
                } else {
                    faces.extend([vec![a, b, d], vec![b, c, d]]);
                }
            }
        }
        MeshData { vertices, faces }
    }

    /// Regular strips of a shape on a printable area, checked: the invariants, chains, and the
    /// nets of the offset meshes needing no further cut. Returns the figures.
    fn regular(name: &str, shape: &MeshData, width: f64, height: f64) -> Figures {
        let mesh = shape.to_mesh();
        let dual = dual_graph(&mesh);
        let options = fitted(width, height, Algorithm::Regular);
        let sets = select(&mesh, &dual, &options).expect("selects");
        assert_eq!(sets.algorithm, Algorithm::Regular, "{name}: detected as a grid");
        assert!(invariants::hold(&mesh, &dual, &sets), "{name}");
        assert!(invariants::strips_are_chains(&dual, &sets), "{name}: chains");
        let offsets = offset(&mesh, &OffsetOptions { compensation: 0.38 });
        let unfolded = unfold(&mesh, &dual, &sets, &offsets);
        assert_eq!(unfolded.strips.layers, sets.layers, "{name}: the nets needed no more cuts");
        sets.figures(&dual)
    }

    #[test]
    fn table_1_hypars_on_a3_take_at_most_n_strips_per_layer() {
        for n in [10, 18, 30] {
            let f = regular(&format!("hypar {n}"), &shapes::hypar_triangular(n), 410.0, 287.0);
            assert_eq!(f.unconnected, 0, "hypar {n}");
            assert!(f.strips[0] <= n && f.strips[1] <= n, "hypar {n}: {:?}", f.strips);
        }
    }

    #[test]
    fn the_sine_wave_on_its_bed_takes_at_most_30_strips_per_layer() {
        let f = regular("sine wave", &shapes::sine_wave(), 802.0, 498.0);
        assert_eq!(f.unconnected, 0);
        assert!(f.strips[0] <= 30 && f.strips[1] <= 30, "{:?}", f.strips);
    }

    #[test]
    fn quad_grids_reach_their_optimum_in_rows_and_columns() {
        // Every connection folded (the lower bound is 0): rows in one layer, columns in the
        // other, and on a sheet this large each layer's rows join end to end into a single
        // serpentine.
        let shape = shapes::quad_grid(8, 6, 20.0);
        let f = regular("quad grid", &shape, 410.0, 287.0);
        assert_eq!(f.unconnected, 0);
        let dual = dual_graph(&shape.to_mesh());
        assert_eq!(super::super::unconnected_lower_bound(&dual), 0);
        assert_eq!(f.strips, [1, 1]);
        // On a sheet a row barely fits, the rows stay apart.
        let f = regular("quad grid, narrow sheet", &shape, 170.0, 23.0);
        assert_eq!(f.unconnected, 0);
        assert_eq!(f.strips[0].min(f.strips[1]), 6, "{:?}", f.strips);
    }

    #[test]
    fn grids_are_found_from_the_topology() {
        // Valence 4/8, a closed valence-6 grid (loops cut where the other layer folds), and a
        // grid whose rows must be cut for a small sheet.
        for (name, shape, width, height) in [
            ("union jack", union_jack(12, 9), 410.0, 287.0),
            ("torus", shapes::torus(36, 12, 80.0, 25.0), 410.0, 287.0),
            ("small sheet", shapes::sine_wave(), 290.0, 200.0),
        ] {
            let f = regular(name, &shape, width, height);
            assert_eq!(f.unconnected, 0, "{name}");
        }
        // Union jack rows are straight: on a strip-wide sheet, one strip per row of squares.
        let f = regular("union jack", &union_jack(12, 9), 125.0, 12.0);
        assert_eq!(f.unconnected, 0);
        assert_eq!(f.strips[0], 9, "{:?}", f.strips);
    }

    #[test]
    fn meshes_that_are_not_grids_fall_back_to_cover_with_a_warning() {
        for (name, shape) in [
            ("icosphere", shapes::icosphere(2, 60.0)),
            ("jittered sphere", shapes::jitter(&shapes::icosphere(2, 60.0), 3.0, 7)),
            ("cube", shapes::cube(40.0)),
        ] {
            let mesh = shape.to_mesh();
            let dual = dual_graph(&mesh);
            let options = fitted(410.0, 287.0, Algorithm::Regular);
            let sets = select(&mesh, &dual, &options).expect("selects");
            assert_eq!(sets.algorithm, Algorithm::Cover, "{name}");
            assert!(
                sets.warnings.iter().any(|w| w.message.contains("not a regular grid")),
                "{name}: {:?}",
                sets.warnings
            );
            // `auto` chooses among the others silently.
            let auto =
                select(&mesh, &dual, &fitted(410.0, 287.0, Algorithm::Auto)).expect("selects");
            assert_ne!(auto.algorithm, Algorithm::Regular, "{name}");
            assert!(auto.warnings.iter().all(|w| !w.message.contains("regular")), "{name}");
        }
    }

    #[test]
    fn direction_v_swaps_the_layers() {
        let mesh = shapes::sine_wave().to_mesh();
        let dual = dual_graph(&mesh);
        let mut options = fitted(802.0, 498.0, Algorithm::Regular);
        let u = select(&mesh, &dual, &options).expect("selects");
        options.direction = Direction::V;
        let v = select(&mesh, &dual, &options).expect("selects");
        assert!(u.layers[0].len() <= u.layers[1].len(), "u: layer A has the fewer strips");
        assert_eq!(u.layers[0], v.layers[1]);
        assert_eq!(u.layers[1], v.layers[0]);
    }

    #[test]
    fn meshes_with_holes_keep_chains_and_full_coverage() {
        use crate::geom::DVec3;
        // A grid with a hole is still a grid where it is not cut; closed meshes with holes
        // go to the cover. Either way: chains, every connection folded, nets uncut.
        for (name, shape, width, height) in [
            (
                "sine wave with a hole",
                shapes::punch_hole(&shapes::sine_wave(), DVec3::new(200.0, 400.0, 75.0), 90.0),
                802.0,
                498.0,
            ),
            (
                "hypar with a hole",
                shapes::punch_hole(&shapes::hypar_triangular(18), DVec3::ZERO, 45.0),
                410.0,
                287.0,
            ),
            (
                "sphere with two holes",
                shapes::punch_hole(
                    &shapes::punch_hole(
                        &shapes::icosphere(3, 80.0),
                        DVec3::new(0.0, 0.0, 80.0),
                        30.0,
                    ),
                    DVec3::new(80.0, 0.0, 0.0),
                    25.0,
                ),
                410.0,
                287.0,
            ),
        ] {
            let mesh = shape.to_mesh();
            let dual = dual_graph(&mesh);
            assert!(!dual.boundary_edges.is_empty(), "{name} has a hole");
            let sets =
                select(&mesh, &dual, &fitted(width, height, Algorithm::Auto)).expect("selects");
            assert!(invariants::hold(&mesh, &dual, &sets), "{name}");
            assert!(invariants::strips_are_chains(&dual, &sets), "{name}: chains");
            assert!(sets.unconnected.is_empty(), "{name}: {:?}", sets.figures(&dual));
            let offsets = offset(&mesh, &OffsetOptions { compensation: 0.38 });
            let unfolded = unfold(&mesh, &dual, &sets, &offsets);
            assert!(unfolded.strips.unconnected.is_empty(), "{name}: after the nets");
        }
    }

    #[test]
    fn regular_is_deterministic() {
        let mesh = shapes::hypar_triangular(18).to_mesh();
        let dual = dual_graph(&mesh);
        let options = fitted(410.0, 287.0, Algorithm::Regular);
        assert_eq!(
            select(&mesh, &dual, &options).expect("selects"),
            select(&mesh, &dual, &options).expect("selects")
        );
    }
}

//! Joining pieces: after chains are cut for the sheet, pieces of one layer become fewer,
//! longer pieces wherever the joined piece still unfolds without overlap, fits the sheet, and
//! costs less sheet area than the piece it saves.
//!
//! Two pieces whose *ends* meet across a connection join there. Rows of a grid end beside
//! each other at the grid's border, and rows of a direction field where the field's rows stop;
//! joined, they make one wider piece (a boustrophedon band) whose rectangle is about the sum of
//! theirs. Often an end meets the *middle* of another piece instead (a row's last triangle
//! beside the next row's second-last, an irregular mesh's rows stopping anywhere): the end
//! joins there and the other piece is cut beside the face it joins, only where the other
//! layer folds (no connection is lost, the other layer's cuts stay bridged); the part cut off
//! has a new free end, which joins another piece's end or splices on in the same way, up to
//! [`DEPTH`] splices deep. A move that ends in a join leaves one piece fewer, every piece
//! still a chain.
//!
//! Moves are greedy in rounds: every move found is priced by the sheet area its pieces add
//! (their smallest fitting rectangles, [`super::cut`]'s footprint), the cheapest tried first,
//! each piece moved at most once a round, until a round moves nothing. A move must add less
//! area than the layer's piece cost (any area when the layer asked for the fewest pieces) and,
//! except at the fewest-strips end, must not raise the sheets the layer's pieces are predicted
//! to take.

use std::sync::{Arc, OnceLock};

use rayon::prelude::*;

use crate::flat;
use crate::geom::{
    Bounds, DVec2, convex_hull, convex_hull_of_sorted, convex_separated_by, lowest_first,
};
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::{ConnectionId, DualGraph};

use super::cut::{CutRules, footprint, predicted_sheets};
use super::patch::{Motion, PatchRules, gap};

/// A piece as the splices see it: its faces in chain order, the connections between them, and
/// each face laid flat in the piece's frame.
#[derive(Clone, Debug)]
pub(super) struct Net {
    pub(super) faces: Vec<FaceId>,
    pub(super) links: Vec<ConnectionId>,
    pub(super) points: Vec<Vec<DVec2>>,
    hull: Vec<DVec2>,
    area: f64,
    /// Every face's points with the face's place in the chain, in [`lowest_first`] order:
    /// made when the net is first cut in parts, so that a long part's hull needs no sort.
    sorted: OnceLock<Arc<[(DVec2, u32)]>>,
}

impl Net {
    /// The sheet area the piece takes ([`piece_area`]), a whole sheet if it fits no way.
    pub(super) fn area(&self) -> f64 {
        self.area
    }

    /// The net read backwards.
    fn reversed(mut self) -> Net {
        self.faces.reverse();
        self.links.reverse();
        self.points.reverse();
        // The faces' places changed; sorted again if ever needed.
        self.sorted = OnceLock::new();
        self
    }

    /// Faces `from..to` of the net (its area unknown until measured). A part of more than a
    /// quarter of the faces takes its points in hull order from the whole net's, sorted once;
    /// a smaller one sorts its own.
    fn part(&self, from: usize, to: usize) -> Net {
        let (faces, links) = (self.faces[from..to].to_vec(), self.links[from..to - 1].to_vec());
        let points = self.points[from..to].to_vec();
        if 4 * (to - from) <= self.faces.len() {
            return Net::new(faces, links, points);
        }
        let sorted = self.sorted.get_or_init(|| {
            let mut all: Vec<(DVec2, u32)> = (0..)
                .zip(&self.points)
                .flat_map(|(k, face)| face.iter().map(move |&p| (p, k)))
                .collect();
            all.sort_by(|a, b| lowest_first(&a.0, &b.0));
            all.into()
        });
        let range = from as u32..to as u32;
        let mut all: Vec<DVec2> =
            sorted.iter().filter(|(_, k)| range.contains(k)).map(|&(p, _)| p).collect();
        let mut hull = Vec::new();
        convex_hull_of_sorted(&mut all, &mut hull);
        Net { faces, links, points, hull, area: f64::NAN, sorted: OnceLock::new() }
    }

    /// A net of these faces, links and flat points (its area unknown until measured).
    fn new(faces: Vec<FaceId>, links: Vec<ConnectionId>, points: Vec<Vec<DVec2>>) -> Net {
        let all: Vec<DVec2> = points.iter().flatten().copied().collect();
        let hull = convex_hull(&all);
        Net { faces, links, points, hull, area: f64::NAN, sorted: OnceLock::new() }
    }
}

/// The pieces of the chains `folded` makes, each laid flat along its chain. The chains were
/// laid flat once without overlap (they are a cut layer's), so they are not checked again.
pub(super) fn nets(mesh: &Mesh, dual: &DualGraph, folded: &[bool]) -> Vec<Net> {
    let faces = dual.face_count();
    let links = |f: FaceId| dual.connections_of(f).iter().copied().filter(|c| folded[c.index()]);
    let mut seen = vec![false; faces];
    let mut nets = Vec::new();
    for start in (0..faces as u32).map(FaceId) {
        if seen[start.index()] || links(start).count() == 2 {
            continue;
        }
        let mut points = vec![flat::place_root(mesh, mesh.vertices(), start)];
        let (mut faces, mut chain) = (vec![start], vec![]);
        let (mut prev, mut at) = (None, start);
        seen[start.index()] = true;
        while let Some(c) = links(at).find(|&c| Some(c) != prev) {
            let next = dual.connection(c).other(at);
            let [a, b] = dual.connection(c).edge;
            let placed = points.last().expect("placed");
            let (Some(pa), Some(pb)) =
                (flat::point_of(mesh, at, placed, a), flat::point_of(mesh, at, placed, b))
            else {
                break;
            };
            points.push(flat::place_across(mesh, mesh.vertices(), next, (a, pa), (b, pb)));
            seen[next.index()] = true;
            faces.push(next);
            chain.push(c);
            (prev, at) = (Some(c), next);
        }
        nets.push(Net::new(faces, chain, points));
    }
    debug_assert!(seen.iter().all(|&s| s), "chains have ends (no rings)");
    nets
}

/// The folds of pieces `nets`, by connection.
pub(super) fn folds(dual: &DualGraph, nets: &[Net]) -> Vec<bool> {
    let mut folded = vec![false; dual.connections.len()];
    for c in nets.iter().flat_map(|n| &n.links) {
        folded[c.index()] = true;
    }
    folded
}

/// What the splices need to know about the mesh and the sheet.
pub(super) struct Splicer<'m> {
    pub(super) mesh: &'m Mesh,
    pub(super) dual: &'m DualGraph,
    pub(super) fit: PatchRules,
    pub(super) rules: CutRules,
    /// Whether a move must not raise the sheets the layer's pieces are predicted to take.
    pub(super) hold_sheets: bool,
}

/// The most splices one move makes before its final join.
const DEPTH: usize = 3;

/// The layer as one round of the search sees it.
struct Search<'a> {
    nets: &'a [Option<Net>],
    owner: &'a [u32],
    slot: &'a [u32],
    other: &'a [bool],
    limit: f64,
}

/// One splice: the pieces it replaces (`gone`, by id) and the pieces that replace them, one
/// fewer, adding `added` sheet area; `key` (the piece it starts from, the connection of its
/// final join) orders moves of equal area.
struct Move {
    added: f64,
    key: (u32, u32),
    joined: Vec<Net>,
    gone: Vec<usize>,
}

impl Splicer<'_> {
    /// Joins and splices the layer's pieces `nets` (see the module doc), cutting only
    /// connections `other` folds, each move adding less sheet area than `piece_cost` (`None`:
    /// any). Returns the pieces after, in no particular order.
    pub(super) fn splice(
        &self,
        nets: Vec<Net>,
        other: &[bool],
        piece_cost: Option<f64>,
    ) -> Vec<Net> {
        let sheet = self.rules.width * self.rules.height;
        let limit = piece_cost.unwrap_or(f64::INFINITY);
        let faces = self.dual.face_count();
        let mut nets: Vec<Option<Net>> = nets
            .into_iter()
            .map(|mut net| {
                net.area = self.area(&net).unwrap_or(sheet);
                Some(net)
            })
            .collect();
        let mut total: f64 = nets.iter().flatten().map(|n| n.area).sum();
        let mut owner = vec![0u32; faces];
        let mut slot = vec![0u32; faces];
        let place = |owner: &mut [u32], slot: &mut [u32], id: usize, net: &Net| {
            for (k, f) in net.faces.iter().enumerate() {
                owner[f.index()] = id as u32;
                slot[f.index()] = k as u32;
            }
        };
        for (id, net) in nets.iter().enumerate() {
            place(&mut owner, &mut slot, id, net.as_ref().expect("all live"));
        }
        // Per piece that found no move: the pieces its search looked at. While they all stand,
        // searching from it again would find nothing again.
        let mut idle: Vec<Option<Vec<usize>>> = vec![None; nets.len()];
        loop {
            let at = Search { nets: &nets, owner: &owner, slot: &slot, other, limit };
            idle.resize(nets.len(), None);
            // Each piece's search reads the layer as the round found it: they run in
            // parallel, their moves taken in the order of the pieces.
            let searched: Vec<(usize, Vec<Move>, Vec<usize>)> = (0..nets.len())
                .into_par_iter()
                .filter_map(|pid| {
                    let p = nets[pid].as_ref()?;
                    let unchanged = |seen: &Vec<usize>| seen.iter().all(|&q| nets[q].is_some());
                    if idle[pid].as_ref().is_some_and(unchanged) {
                        return None;
                    }
                    let (mut seen, mut found) = (Vec::new(), Vec::new());
                    let ends = [p.clone(), p.clone().reversed()];
                    for p in ends.into_iter().take(p.faces.len().min(2)) {
                        let mut best = None;
                        self.search(&at, &p, &mut vec![pid], &mut Vec::new(), &mut best, &mut seen);
                        found.extend(best);
                    }
                    Some((pid, found, seen))
                })
                .collect();
            let mut moves = Vec::new();
            for (pid, found, seen) in searched {
                idle[pid] = found.is_empty().then_some(seen);
                moves.extend(found);
            }
            moves.sort_by(|x, y| x.added.total_cmp(&y.added).then(x.key.cmp(&y.key)));
            let mut touched = vec![false; nets.len()];
            let mut moved = false;
            for m in moves {
                if m.gone.iter().any(|&t| touched[t]) {
                    continue;
                }
                let more =
                    predicted_sheets(total + m.added, sheet) > predicted_sheets(total, sheet);
                if self.hold_sheets && more {
                    continue;
                }
                for &t in &m.gone {
                    touched[t] = true;
                    nets[t] = None;
                }
                for net in m.joined {
                    let id = nets.len();
                    place(&mut owner, &mut slot, id, &net);
                    nets.push(Some(net));
                    touched.push(true);
                }
                total += m.added;
                moved = true;
            }
            if !moved {
                break;
            }
        }
        nets.into_iter().flatten().collect()
    }

    /// Searches, from the free end (last face) of `free`, a chain of at most [`DEPTH`]
    /// splices that ends in a join with another piece's end; keeps the cheapest found in
    /// `best`. `gone` are the pieces used so far (their faces are in `made` and `free`);
    /// every piece looked at goes into `seen`.
    #[allow(clippy::too_many_arguments)]
    fn search(
        &self,
        at: &Search<'_>,
        free: &Net,
        gone: &mut Vec<usize>,
        made: &mut Vec<Net>,
        best: &mut Option<Move>,
        seen: &mut Vec<usize>,
    ) {
        let r = *free.faces.last().expect("pieces have faces");
        for &c in self.dual.connections_of(r) {
            if free.links.last() == Some(&c) {
                continue;
            }
            let g = self.dual.connection(c).other(r);
            let qid = at.owner[g.index()] as usize;
            seen.push(qid);
            if gone.contains(&qid) {
                continue;
            }
            let q = at.nets[qid].as_ref().expect("owners are live");
            let k = at.slot[g.index()] as usize;
            let n = q.faces.len();
            if k == 0 || k == n - 1 {
                // The free end meets `q`'s end: join, and the splice is complete.
                let tail = if k == 0 { q.clone() } else { q.clone().reversed() };
                gone.push(qid);
                let area = |id: &usize| at.nets[*id].as_ref().expect("owners are live").area;
                let before: f64 = gone.iter().map(area).sum();
                let made_area: f64 = made.iter().map(|m| m.area).sum();
                let bound = best.as_ref().map_or(at.limit, |b| b.added.min(at.limit));
                // Joined, the move must add less than `bound` (ties go to the first found).
                let max_area = before - made_area + bound;
                if let Some(joined) = self.join(free, c, tail, max_area) {
                    let added = made_area + joined.area - before;
                    if added < bound {
                        let mut all = made.clone();
                        all.push(joined);
                        let key = (gone[0] as u32, c.0);
                        *best = Some(Move { added, key, joined: all, gone: gone.clone() });
                    }
                }
                gone.pop();
                continue;
            }
            if made.len() >= DEPTH {
                continue;
            }
            // Into `q`'s middle: cut it before `g` (the new piece goes on from `g` to the
            // last face, the faces before are freed) or after it.
            for before in [true, false] {
                let cut = if before { q.links[k - 1] } else { q.links[k] };
                if !at.other[cut.index()] {
                    continue;
                }
                let on = if before { q.part(k, n) } else { q.part(0, k + 1).reversed() };
                let Some(joined) = self.join(free, c, on, f64::INFINITY) else { continue };
                let rest = if before { q.part(0, k) } else { q.part(k + 1, n).reversed() };
                gone.push(qid);
                made.push(joined);
                self.search(at, &rest, gone, made, best, seen);
                made.pop();
                gone.pop();
            }
        }
    }

    /// `tail` laid on to `head`'s last face across `c` (its first face on the other side):
    /// the joined piece, if it fits the sheet in no more than `max_area` and unfolds without
    /// overlap (checked last, the dearest).
    fn join(&self, head: &Net, c: ConnectionId, tail: Net, max_area: f64) -> Option<Net> {
        let fb = (*head.faces.last()?, head.points.last()?.as_slice());
        let fs = (tail.faces[0], tail.points[0].as_slice());
        let motion = Motion::across(self.mesh, self.dual, c, fb, fs)?;
        // The joined hull and area first: most joins fail there, before anything is copied.
        let mut hull = head.hull.clone();
        hull.extend(tail.hull.iter().map(|&p| motion.apply(p)));
        let hull = convex_hull(&hull);
        let area = piece_area(&hull, head.faces.len() + tail.faces.len(), &self.rules)?;
        if area > max_area {
            return None;
        }
        let moved: Vec<Vec<DVec2>> =
            tail.points.iter().map(|pts| pts.iter().map(|&p| motion.apply(p)).collect()).collect();
        if self.collide(head, &tail.faces, &moved) {
            return None;
        }
        let mut net = Net {
            faces: head.faces.clone(),
            links: head.links.clone(),
            points: head.points.clone(),
            hull,
            area,
            sorted: OnceLock::new(),
        };
        net.faces.extend(&tail.faces);
        net.links.push(c);
        net.links.extend(&tail.links);
        net.points.extend(moved);
        Some(net)
    }

    /// Whether any of `faces` at `points` comes closer to a face of `net` than the patches
    /// allow (touching where they share a vertex, the clearance elsewhere).
    fn collide(&self, net: &Net, faces: &[FaceId], points: &[Vec<DVec2>]) -> bool {
        let clearance = self.fit.clearance;
        let cell = self.fit.cell;
        let cell_of = |p: DVec2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
        // The cells the moved faces cover: faces of the fixed net elsewhere cannot meet them.
        let reach = Bounds::of(points.iter().flatten().copied());
        let (reach_lo, reach_hi) = (cell_of(reach.min), cell_of(reach.max));
        // A sorted list of (cell, face slot) for the fixed net: a grid without a hash map.
        let mut grid: Vec<((i64, i64), u32)> = Vec::new();
        for (k, pts) in net.points.iter().enumerate() {
            let b = Bounds::of(pts.iter().copied());
            let (lo, hi) = (cell_of(b.min - clearance), cell_of(b.max + clearance));
            let apart = hi.0 < reach_lo.0 || lo.0 > reach_hi.0;
            if apart || hi.1 < reach_lo.1 || lo.1 > reach_hi.1 {
                continue;
            }
            for gx in lo.0..=hi.0 {
                for gy in lo.1..=hi.1 {
                    grid.push(((gx, gy), k as u32));
                }
            }
        }
        grid.sort_unstable();
        for (&face, pts) in faces.iter().zip(points) {
            let b = Bounds::of(pts.iter().copied());
            let (lo, hi) = (cell_of(b.min), cell_of(b.max));
            for gx in lo.0..=hi.0 {
                for gy in lo.1..=hi.1 {
                    let start = grid.partition_point(|e| e.0 < (gx, gy));
                    for &(key, k) in &grid[start..] {
                        if key != (gx, gy) {
                            break;
                        }
                        let gap = gap(self.mesh, face, net.faces[k as usize], clearance);
                        if !convex_separated_by(pts, &net.points[k as usize], gap) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }

    /// The sheet area the piece takes, `None` if it does not fit.
    fn area(&self, net: &Net) -> Option<f64> {
        piece_area(&net.hull, net.faces.len(), &self.rules)
    }
}

/// The sheet area a piece of `faces` faces with convex hull `hull` takes ([`footprint`]),
/// `None` if it does not fit. A single face always fits (the strips stage checked it).
pub(super) fn piece_area(hull: &[DVec2], faces: usize, rules: &CutRules) -> Option<f64> {
    let (w, h) =
        if faces == 1 { (f64::INFINITY, f64::INFINITY) } else { (rules.width, rules.height) };
    footprint(hull, w, h).area
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::{self, MeshData};
    use crate::stage::dual::dual_graph;
    use crate::stage::strips::folding::Folding;
    use crate::stage::strips::patch::Patches;

    /// Joins and splices `pieces` (chains of `shape`'s faces, in order) on a sheet of
    /// `width` × `height`, cutting where `other` says the other layer folds. Returns the
    /// pieces after, each in chain order, sorted.
    fn merged(
        shape: &MeshData,
        pieces: &[Vec<u32>],
        other: impl Fn(FaceId, FaceId) -> bool,
        (width, height): (f64, f64),
        piece_cost: Option<f64>,
        hold_sheets: bool,
    ) -> Vec<Vec<u32>> {
        let mesh = shape.to_mesh();
        let dual = dual_graph(&mesh);
        let fit =
            PatchRules { width: f64::INFINITY, height: f64::INFINITY, clearance: 0.05, cell: 10.0 };
        let singles = Patches::singletons(&mesh, &dual, fit).expect("faces fit");
        let mut layer = Folding::new(singles, &dual);
        for piece in pieces {
            for pair in piece.windows(2) {
                let c = dual.between(FaceId(pair[0]), FaceId(pair[1])).expect("neighbours");
                assert!(layer.try_fold(c));
            }
        }
        let other: Vec<bool> =
            dual.connections.iter().map(|c| other(c.faces[0], c.faces[1])).collect();
        let splicer = Splicer {
            mesh: &mesh,
            dual: &dual,
            fit,
            rules: CutRules { width, height },
            hold_sheets,
        };
        let after = splicer.splice(nets(&mesh, &dual, &layer.folded), &other, piece_cost);
        for net in &after {
            // Each piece a chain, its links between its consecutive faces.
            for (k, c) in net.links.iter().enumerate() {
                let [f, g] = dual.connection(*c).faces;
                let pair = [net.faces[k], net.faces[k + 1]];
                assert!(pair == [f, g] || pair == [g, f]);
            }
        }
        // Only connections the other layer folds were cut.
        let folded = folds(&dual, &after);
        for piece in pieces {
            for pair in piece.windows(2) {
                let c = dual.between(FaceId(pair[0]), FaceId(pair[1])).expect("neighbours");
                assert!(folded[c.index()] || other[c.index()], "cut where the other layer cuts");
            }
        }
        let mut groups: Vec<Vec<u32>> =
            after.iter().map(|n| n.faces.iter().map(|f| f.0).collect()).collect();
        groups.sort();
        let mut all: Vec<u32> = groups.iter().flatten().copied().collect();
        all.sort_unstable();
        assert_eq!(all, (0..shape.faces.len() as u32).collect::<Vec<_>>(), "every face once");
        groups
    }

    /// A flat 5 × 2 grid of 10 mm quads (faces 0–4 the first row, 5–9 the second), its first
    /// `faces` faces kept, each row one piece: the rows' ends meet across the connection
    /// between faces 0 and 5 (and 4 and 9).
    fn join_rows(faces: usize, sheet: (f64, f64), piece_cost: Option<f64>) -> usize {
        join_rows_holding(faces, sheet, piece_cost, true)
    }

    fn join_rows_holding(
        faces: usize,
        sheet: (f64, f64),
        piece_cost: Option<f64>,
        hold_sheets: bool,
    ) -> usize {
        let mut grid = shapes::quad_grid(5, 2, 10.0);
        grid.faces.truncate(faces);
        let rows: Vec<Vec<u32>> = vec![(0..5).collect(), (5..faces as u32).collect()]
            .into_iter()
            .filter(|r: &Vec<u32>| !r.is_empty())
            .collect();
        merged(&grid, &rows, |_, _| false, sheet, piece_cost, hold_sheets).len()
    }

    #[test]
    fn a_part_has_the_hull_of_its_own_faces() {
        // The first zigzag row of a saddle grid (collinear and near-collinear corners, some
        // jittered), laid flat: each square's second triangle, then its first.
        let grid = shapes::jitter(&shapes::saddle_grid(40, 10.0, 400.0), 0.02, 3);
        let mesh = grid.to_mesh();
        let dual = dual_graph(&mesh);
        let chain: Vec<u32> = (0..40).flat_map(|q| [2 * q + 1, 2 * q]).collect();
        let mut folded = vec![false; dual.connections.len()];
        for pair in chain.windows(2) {
            let c = dual.between(FaceId(pair[0]), FaceId(pair[1])).expect("a zigzag row");
            folded[c.index()] = true;
        }
        let nets = nets(&mesh, &dual, &folded);
        let net = nets.iter().find(|n| n.faces.len() == 80).expect("the row is one net");
        let n = net.faces.len();
        for (from, to) in [(0, n), (1, n), (0, n - 1), (0, 2), (n - 3, n), (10, 70), (0, 21)] {
            let part = net.part(from, to);
            let fresh = Net::new(part.faces.clone(), part.links.clone(), part.points.clone());
            assert_eq!(part.hull, fresh.hull, "faces {from}..{to}");
            assert_eq!(part.faces, net.faces[from..to]);
        }
    }

    #[test]
    fn rows_that_end_side_by_side_join_into_one_band() {
        // 50 × 20 mm joined: as much sheet as the two rows, one piece fewer.
        assert_eq!(join_rows(10, (100.0, 60.0), Some(1.0)), 1);
        assert_eq!(join_rows(10, (100.0, 60.0), None), 1);
    }

    #[test]
    fn rows_stay_apart_where_the_band_would_not_fit() {
        // The band is 20 mm wide, the sheet 15 mm.
        assert_eq!(join_rows(10, (100.0, 15.0), None), 2);
    }

    #[test]
    fn a_join_must_save_more_than_the_sheet_area_it_adds() {
        // A row of five and one face beside its end: joined, an L whose rectangle (50 × 20)
        // is 400 mm² more than the row's and the face's.
        assert_eq!(join_rows(6, (100.0, 60.0), Some(10.0)), 2);
        assert_eq!(join_rows(6, (100.0, 60.0), Some(1000.0)), 1);
        assert_eq!(join_rows(6, (100.0, 60.0), None), 1);
    }

    #[test]
    fn only_the_fewest_strips_end_joins_into_another_sheet() {
        // The L of a row of five and one face (50 × 20 mm, 1000 mm²) against the row and the
        // face (500 + 100 mm²) on a 55 × 21 mm sheet: predicted at 0.85 of its 1155 mm², one
        // sheet apart, two joined.
        assert_eq!(join_rows_holding(6, (55.0, 21.0), None, true), 2);
        assert_eq!(join_rows_holding(6, (55.0, 21.0), None, false), 1);
    }

    #[test]
    fn ends_beside_middles_splice_in_and_leave_fewer_pieces() {
        // Chains grown greedily in face order on a jittered sphere: most ends meet the middle
        // of another chain, few meet an end.
        let shape = shapes::jitter(&shapes::icosphere(2, 50.0), 0.3, 7);
        let mesh = shape.to_mesh();
        let dual = dual_graph(&mesh);
        let mut pieces: Vec<Vec<u32>> = Vec::new();
        let mut used = vec![false; mesh.face_count()];
        for start in 0..mesh.face_count() as u32 {
            if used[start as usize] {
                continue;
            }
            let mut chain = vec![start];
            used[start as usize] = true;
            while let Some(next) = dual
                .connections_of(FaceId(*chain.last().expect("a face")))
                .iter()
                .map(|&c| dual.connection(c).other(FaceId(*chain.last().expect("a face"))).0)
                .find(|&g| !used[g as usize])
            {
                used[next as usize] = true;
                chain.push(next);
                if chain.len() == 12 {
                    break;
                }
            }
            pieces.push(chain);
        }
        let after = merged(&shape, &pieces, |_, _| true, (1000.0, 1000.0), None, true);
        assert!(after.len() < pieces.len(), "{} pieces, {} before", after.len(), pieces.len());
        // Some piece was cut and its parts went to two pieces: a splice, not only joins.
        let piece_of = |f: u32| after.iter().position(|p| p.contains(&f));
        assert!(pieces.iter().any(|p| p.iter().any(|&f| piece_of(f) != piece_of(p[0]))));
        // Each piece laid flat afresh along its chain: no two faces overlap.
        for ordered in &after {
            let mut placed: Vec<Vec<DVec2>> =
                vec![flat::place_root(&mesh, mesh.vertices(), FaceId(ordered[0]))];
            for pair in ordered.windows(2) {
                let (f, g) = (FaceId(pair[0]), FaceId(pair[1]));
                let c = dual.between(f, g).expect("a chain's faces are neighbours");
                let [a, b] = dual.connection(c).edge;
                let last = placed.last().expect("placed");
                let pa = flat::point_of(&mesh, f, last, a).expect("on the face");
                let pb = flat::point_of(&mesh, f, last, b).expect("on the face");
                placed.push(flat::place_across(&mesh, mesh.vertices(), g, (a, pa), (b, pb)));
            }
            for i in 0..placed.len() {
                for j in i + 1..placed.len() {
                    let share = mesh
                        .face(FaceId(ordered[i]))
                        .iter()
                        .any(|v| mesh.face(FaceId(ordered[j])).contains(v));
                    assert!(!crate::geom::net_faces_overlap(&placed[i], &placed[j], share));
                }
            }
        }
    }
}

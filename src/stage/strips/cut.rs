//! Cutting chains for the sheet: where a layer's chains are cut, chosen so that the pieces
//! fit the sheet and pack.
//!
//! A chain is cut only where the other layer folds too (so no connection is lost), and only
//! into pieces that fit the sheet. Among those cuttings, a dynamic programme over each chain's
//! cut points picks the one of least *cost*: the area each piece takes on the sheet (its
//! smallest bounding rectangle that fits, its length along the sheet's long side counting part
//! of the row it leaves unfilled, [`row_length`]), plus a *piece cost* per piece. A curl is so
//! cut where the area it wastes outweighs a piece; a straight band takes its length times its
//! width wherever it is cut, so it is cut only to fit, into a piece as long as the sheet and a
//! rest. With no piece cost the fewest pieces win, the area breaking ties.
//!
//! Each layer tries every piece cost it is given and keeps the cutting whose pieces are
//! predicted to take the fewest sheets (their area over [`PACKING`] of a sheet), then the one
//! with the fewest pieces: cuts are made where they save sheets, not where the layer fits its
//! sheets anyway.
//!
//! Where a stretch of chain longer than the sheet has no connection the other layer folds,
//! the programme cuts elsewhere, at the price of a connection folded in neither layer (each
//! such cut counts before anything else).

use rayon::prelude::*;

use crate::geom::{DVec2, convex_hull, convex_hull_into, signed_area};
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::{ConnectionId, DualGraph};

use super::folding::Folding;
use super::merge;
use super::patch::{PatchRules, Patches};
use super::sets::{assemble, outward, strips_of_folds};
use super::sheet::{TooLarge, singletons};
use super::{Algorithm, Strip, StripSets, invariants};

/// The share of a sheet's printable area that the nester fills with the pieces' rectangles
/// (measured 0.7 to 1.0 on the examples: true shapes nest closer than their rectangles).
pub(super) const PACKING: f64 = 0.85;

/// The sheets pieces of this total [`footprint`] area are predicted to take, on sheets of
/// `sheet` printable area.
pub(super) fn predicted_sheets(area: f64, sheet: f64) -> usize {
    if area <= 0.0 { 0 } else { (area / (PACKING * sheet)).ceil() as usize }
}

/// How a layer picks among the cuttings of its piece costs, after the fewest connections lost:
/// the fewest predicted sheets, then the fewest pieces (of the cuttings whose piece cost is at
/// most [`WEIGHED_ONLY`]); or the least pieces plus a sheet weighed as so many pieces (a
/// cutting may save pieces at a sheet's price).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Pick {
    Sheets,
    Weighed(usize),
}

/// Piece costs above this share of the sheet's area make cuttings that only [`Pick::Weighed`]
/// may choose. Such a cutting saves pieces where the cheaper ones save sheet area; where both
/// are predicted to take the same sheets, [`Pick::Sheets`] would take it for the piece saved,
/// though its longer pieces can nest worse (on a jittered torus, 89 → 102 strips: its first
/// best became another algorithm's), so it is left to the trades, which weigh it by a nest.
pub(super) const WEIGHED_ONLY: f64 = 0.2;

/// What pieces must fit: the printable area less the fit slack, mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct CutRules {
    /// Width a piece must fit, mm.
    pub width: f64,
    /// Height a piece must fit, mm.
    pub height: f64,
}

/// Cuts both layers' chains for the sheet (layer A first, where B folds; then B, where A
/// still folds), each layer with the best of `piece_costs` by its [`Pick`] (see the module
/// doc), joins the pieces again ([`merge`]; never raising a layer's predicted sheets if
/// `hold_sheets`), and measures the result: what each layer's strips take on the sheet.
/// Strips that branch are measured but not cut. `fit` is what a strip must fit.
///
/// `picks` name the picks of layers A and B; the first's cutting is made, the other distinct
/// cuttings are returned cut but not yet joined ([`Pending`]): they share the first's
/// programmes, and picks that choose alike are made once. The paper's algorithm, kept as the
/// paper has it for comparison, is not joined.
pub(super) fn for_sheet<'m>(
    mesh: &'m Mesh,
    dual: &'m DualGraph,
    sets: StripSets,
    fit: PatchRules,
    piece_costs: &[Option<f64>],
    picks: &[[Pick; 2]],
    hold_sheets: bool,
) -> Result<(StripSets, Vec<Pending<'m>>), TooLarge> {
    let open = PatchRules { width: f64::INFINITY, height: f64::INFINITY, ..fit };
    let singles = singletons(mesh, dual, open)?;
    let rules = CutRules { width: fit.width, height: fit.height };
    if !invariants::strips_are_chains(dual, &sets) {
        let footprint = measure(dual, &singles, &sets, &rules);
        return Ok((StripSets { footprint, ..sets }, Vec::new()));
    }
    let mut layers = [Folding::new(singles.clone(), dual), Folding::new(singles.clone(), dual)];
    for (layer, strips) in layers.iter_mut().zip(&sets.layers) {
        for strip in strips {
            for c in outward(dual, strip) {
                // A strip that was laid flat once lays flat again; should rounding refuse a
                // fold, the strip is cut there.
                layer.try_fold(c);
            }
        }
    }
    let [a, b] = layers;
    let sheet = rules.width * rules.height;
    let of_a = cuttings(&a, &b.folded, &rules, piece_costs);
    let picked_a: Vec<usize> = picks.iter().map(|p| of_a.pick(p[0], sheet)).collect();
    let mut distinct_a: Vec<usize> = Vec::new();
    for &k in &picked_a {
        if !distinct_a.contains(&k) {
            distinct_a.push(k);
        }
    }
    // The first pick's cutting of A is cut through B now; A's other cuttings only when their
    // results are asked for (each with a copy of B as it stands before any of A's cuts).
    let b_picks = |ka: usize| -> Vec<Pick> {
        picks.iter().zip(&picked_a).filter(|(_, k)| **k == ka).map(|(p, _)| p[1]).collect()
    };
    let later: Vec<Pending<'_>> = distinct_a[1..]
        .iter()
        .map(|&ka| {
            let mut folded_a = a.folded.clone();
            let lost = of_a.apply(ka, &mut folded_a, &b.folded);
            let cost_a = of_a.piece_cost(ka);
            let half = HalfCut { folded_a, lost, cost_a, b: b.clone(), picks: b_picks(ka) };
            Pending::HalfCut(Box::new(half), piece_costs.to_vec())
        })
        .collect();
    let ka = distinct_a[0];
    let mut folded_a = a.folded.clone();
    let lost = of_a.apply(ka, &mut folded_a, &b.folded);
    let half = HalfCut { folded_a, lost, cost_a: of_a.piece_cost(ka), b, picks: b_picks(ka) };
    drop(a);
    let mut cut = half.cut_b(&rules, piece_costs).into_iter();
    let first = cut.next().expect("a pick");
    let others: Vec<Pending<'_>> = cut.map(Pending::Cut).chain(later).collect();
    if sets.algorithm != Algorithm::Paper {
        let joining = Joining { mesh, dual, fit, hold_sheets, algorithm: sets.algorithm };
        return Ok((first.join(joining), others));
    }
    // The paper's strips, laid flat afresh, as they were cut.
    let [a, b] = first.folded.map(|folded| {
        let mut layer = Folding::new(singles.clone(), dual);
        for strip in strips_of_folds(mesh, dual, &folded) {
            for c in outward(dual, &strip) {
                layer.try_fold(c);
            }
        }
        layer
    });
    let footprint = [&a, &b].map(|layer| {
        let strips = strips_of_folds(mesh, dual, &layer.folded);
        // Each piece lies within one of its layer's patches, in that patch's frame.
        layer_area(&layer.patches, &strips, &rules)
    });
    let folded = [a.folded, b.folded];
    Ok((measured(mesh, dual, folded, footprint, sets.algorithm), others))
}

/// Cuttings [`for_sheet`] was asked for beyond the first, made when their results are asked
/// for ([`Pending::finish`]).
pub(super) enum Pending<'m> {
    /// Both layers cut; the pieces are still to be joined.
    Cut(Cut),
    /// Layer A cut; B still to be cut, once per pick, with these piece costs.
    HalfCut(Box<HalfCut<'m>>, Vec<Option<f64>>),
}

impl Pending<'_> {
    /// The strip sets of these cuttings (one per distinct cutting of B), their pieces joined.
    pub(super) fn finish(self, joining: Joining<'_>) -> Vec<StripSets> {
        let cuts = match self {
            Pending::Cut(cut) => vec![cut],
            Pending::HalfCut(half, piece_costs) => {
                let fit = joining.fit;
                half.cut_b(&CutRules { width: fit.width, height: fit.height }, &piece_costs)
            }
        };
        cuts.into_iter().map(|cut| cut.join(joining)).collect()
    }
}

/// What joining a cutting's pieces needs ([`merge`]): the mesh, what a strip must fit, whether
/// a join must not raise the layer's predicted sheets, and the algorithm the strips are from.
#[derive(Clone, Copy)]
pub(super) struct Joining<'m> {
    pub(super) mesh: &'m Mesh,
    pub(super) dual: &'m DualGraph,
    pub(super) fit: PatchRules,
    pub(super) hold_sheets: bool,
    pub(super) algorithm: Algorithm,
}

/// Layer A cut (its folds, the connections its cuts lose, its piece cost) and layer B as it
/// was before, to be cut with each of `picks`.
pub(super) struct HalfCut<'m> {
    folded_a: Vec<bool>,
    lost: Vec<ConnectionId>,
    cost_a: Option<f64>,
    b: Folding<'m>,
    picks: Vec<Pick>,
}

impl HalfCut<'_> {
    /// Layer B cut with each pick, where A still folds: one cutting per distinct choice, in
    /// the order of the picks.
    fn cut_b(mut self, rules: &CutRules, piece_costs: &[Option<f64>]) -> Vec<Cut> {
        // What A's cuts lose, B may still fold before it is cut in turn (its patches check
        // overlap only; the cut after them makes every piece fit). What B's cuts lose stays
        // unfolded: A is cut already, and folding it there would join pieces unchecked.
        for &c in &self.lost {
            self.b.try_fold(c);
        }
        let of_b = cuttings(&self.b, &self.folded_a, rules, piece_costs);
        let sheet = rules.width * rules.height;
        let mut chosen: Vec<usize> = Vec::new();
        for &pick in &self.picks {
            let kb = of_b.pick(pick, sheet);
            if !chosen.contains(&kb) {
                chosen.push(kb);
            }
        }
        chosen
            .into_iter()
            .map(|kb| {
                let mut folded_b = self.b.folded.clone();
                of_b.apply(kb, &mut folded_b, &self.folded_a);
                let costs = [self.cost_a, of_b.piece_cost(kb)];
                Cut { folded: [self.folded_a.clone(), folded_b], costs }
            })
            .collect()
    }
}

/// Both layers cut, the pieces not yet joined again: each layer's folds, and the piece cost
/// its cutting was made with.
pub(super) struct Cut {
    folded: [Vec<bool>; 2],
    costs: [Option<f64>; 2],
}

impl Cut {
    /// The pieces laid flat afresh and joined where that pays ([`merge`]), one layer at a
    /// time, B seeing A's cuts; the strip sets they make, with what each layer takes.
    fn join(self, joining: Joining<'_>) -> StripSets {
        let Joining { mesh, dual, fit, hold_sheets, algorithm } = joining;
        let rules = CutRules { width: fit.width, height: fit.height };
        let splicer = merge::Splicer { mesh, dual, fit, rules, hold_sheets };
        let [folded_a, folded_b] = self.folded;
        let a = splicer.splice(merge::nets(mesh, dual, &folded_a), &folded_b, self.costs[0]);
        let folded_a = merge::folds(dual, &a);
        let b = splicer.splice(merge::nets(mesh, dual, &folded_b), &folded_a, self.costs[1]);
        let folded_b = merge::folds(dual, &b);
        let footprint = [&a, &b].map(|nets| nets.iter().map(|n| n.area()).sum());
        measured(mesh, dual, [folded_a, folded_b], footprint, algorithm)
    }
}

/// The strip sets of two layers' folds, with what each layer takes on the sheet.
fn measured(
    mesh: &Mesh,
    dual: &DualGraph,
    [folded_a, folded_b]: [Vec<bool>; 2],
    footprint: [f64; 2],
    algorithm: Algorithm,
) -> StripSets {
    let cut_layers =
        [strips_of_folds(mesh, dual, &folded_a), strips_of_folds(mesh, dual, &folded_b)];
    let mut cut_sets = assemble(mesh, dual, cut_layers, [folded_a, folded_b], algorithm);
    cut_sets.footprint = footprint;
    cut_sets
}

/// What each layer's strips take on the sheet, each layer laid flat once.
fn measure(
    dual: &DualGraph,
    singles: &Patches<'_>,
    sets: &StripSets,
    rules: &CutRules,
) -> [f64; 2] {
    [0, 1].map(|l| {
        let strips = &sets.layers[l];
        let mut patches = singles.clone();
        for strip in strips {
            for c in outward(dual, strip) {
                patches.try_join(c);
            }
        }
        layer_area(&patches, strips, rules)
    })
}

/// [`piece_area`] summed over a layer's strips, a whole sheet for a strip that fits in no
/// orientation tried.
fn layer_area(patches: &Patches<'_>, strips: &[Strip], rules: &CutRules) -> f64 {
    let sheet = rules.width * rules.height;
    strips.iter().map(|s| piece_area(patches, s, rules).unwrap_or(sheet)).sum()
}

/// A strip's rectangle on the sheet, if it fits and was laid flat as one patch.
fn piece_area(patches: &Patches<'_>, strip: &Strip, rules: &CutRules) -> Option<f64> {
    let owner = patches.owner(*strip.faces.first()?);
    if strip.faces.iter().any(|&f| patches.owner(f) != owner) {
        return None;
    }
    let points: Vec<DVec2> =
        strip.faces.iter().flat_map(|&f| patches.placed(f).iter().copied()).collect();
    let hull = convex_hull(&points);
    if strip.faces.len() == 1 {
        return Some(footprint(&hull, f64::INFINITY, f64::INFINITY).area.unwrap_or(0.0));
    }
    footprint(&hull, rules.width, rules.height).area
}

/// The value of a cutting, compared in this order: connections lost, then (with no piece
/// cost) pieces, then area plus piece costs.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Value {
    lost: u32,
    pieces: u32,
    cost: f64,
    area: f64,
}

impl Value {
    const ZERO: Value = Value { lost: 0, pieces: 0, cost: 0.0, area: 0.0 };

    fn better(&self, other: &Value, count_pieces: bool) -> bool {
        if self.lost != other.lost {
            return self.lost < other.lost;
        }
        if count_pieces && self.pieces != other.pieces {
            return self.pieces < other.pieces;
        }
        self.cost < other.cost
    }

    /// This cutting followed by one more piece taking `area`, at `piece_cost` (`None`: none),
    /// its cut losing a connection if `loses`.
    fn then(&self, area: f64, piece_cost: Option<f64>, loses: bool) -> Value {
        Value {
            lost: self.lost + u32::from(loses),
            pieces: self.pieces + 1,
            cost: self.cost + area + piece_cost.unwrap_or(0.0),
            area: self.area + area,
        }
    }
}

/// How a piece sits on the sheet: its rectangle's area in the best orientation that fits, and
/// whether it fits at all (`None`: it does not, in any hull-edge orientation).
pub(super) struct Footprint {
    pub(super) area: Option<f64>,
    /// The piece can no longer fit, however it grows (wider than the sheet every way, or
    /// longer than its diagonal).
    hopeless: bool,
}

pub(super) fn footprint(hull: &[DVec2], width: f64, height: f64) -> Footprint {
    footprint_with(hull, width, height, &mut Vec::new())
}

/// [`footprint`] with a buffer of its own to reuse (`clean`).
fn footprint_with(hull: &[DVec2], width: f64, height: f64, clean: &mut Vec<DVec2>) -> Footprint {
    let (long, short) = (width.max(height), width.min(height));
    // A point this close to the one before it (a hull's rounding twin) makes an edge with no
    // trustworthy direction, and stalls the calipers: it is dropped.
    let scale = hull.iter().map(|p| p.distance(hull[0])).fold(0.0, f64::max);
    clean.clear();
    for &p in hull {
        if clean.last().is_none_or(|q| q.distance(p) > 1e-9 * scale) {
            clean.push(p);
        }
    }
    while clean.len() > 1 && clean[0].distance(clean[clean.len() - 1]) <= 1e-9 * scale {
        clean.pop();
    }
    let h = clean.len();
    if h < 3 {
        return Footprint { area: Some(0.0), hopeless: false };
    }
    // The hull three times round, so the calipers index corners without a remainder.
    clean.extend_from_within(..);
    clean.extend_from_within(..h);
    let hull = clean.as_slice();
    // Rotating calipers over the hull's edges (counter-clockwise): for each edge direction the
    // extreme points ahead (`far`), to the right (`right`) and to the left (`left`) move
    // forward only, so all rectangles cost O(h).
    let mut best: Option<f64> = None;
    let mut narrowest = f64::INFINITY;
    let mut longest: f64 = 0.0;
    let (mut far, mut right, mut left) = (1usize, 1usize, 0usize);
    let mut started = false;
    for i in 0..h {
        let a = hull[i];
        let d = hull[i + 1] - a;
        let length = d.length();
        if length == 0.0 {
            continue;
        }
        let u = d / length;
        let v = DVec2::new(-u.y, u.x);
        let along = |k: usize| (hull[k] - a).dot(u);
        let up = |k: usize| (hull[k] - a).dot(v);
        if !started {
            far = i + 1;
            right = i + 1;
            started = true;
        }
        far = far.max(i + 1);
        while far < i + h && up(far + 1) >= up(far) {
            far += 1;
        }
        right = right.max(i + 1);
        while right < i + h && along(right + 1) >= along(right) {
            right += 1;
        }
        if left < far {
            left = far;
        }
        while left < i + 2 * h && along(left + 1) <= along(left) {
            left += 1;
        }
        let size = DVec2::new(along(right) - along(left), up(far));
        narrowest = narrowest.min(size.y);
        longest = longest.max(size.x);
        let (x, y) = (size.x.max(size.y), size.x.min(size.y));
        if x <= long && y <= short {
            let area = y * row_length(x, long, short);
            if best.is_none_or(|b| area < b) {
                best = Some(area);
            }
        }
    }
    let hopeless = narrowest > short || longest * longest > long * long + short * short;
    Footprint { area: best, hopeless }
}

/// Of a row along the sheet's long side, how much a piece `length` long takes: a piece
/// longer than the sheet is wide can only lie along that side, and the rest of its row is
/// filled only by pieces short enough, so half of that rest counts against it. Pieces that
/// fill the side, or leave half of it or more, cost their length: a strip too long for the
/// sheet is cut into a piece as long as the sheet and the rest, not into two halves that
/// each take a row.
fn row_length(length: f64, long: f64, short: f64) -> f64 {
    if length > short && length < long { length + ROW_WASTE * (long - length) } else { length }
}

/// The share of a row's unfilled rest counted against a piece (see [`row_length`]).
const ROW_WASTE: f64 = 0.5;

/// A chain's faces in path order, and the connection between each face and the one before.
fn chain_order(
    dual: &DualGraph,
    folded: &[bool],
    faces: &[FaceId],
) -> Option<(Vec<FaceId>, Vec<ConnectionId>)> {
    let folds_of = |f: FaceId| {
        dual.connections_of(f).iter().copied().filter(|c| folded[c.index()]).collect::<Vec<_>>()
    };
    let start = *faces.iter().find(|&&f| folds_of(f).len() <= 1)?;
    let mut order = vec![start];
    let mut via = Vec::new();
    let (mut prev, mut at) = (None, start);
    loop {
        let folds = folds_of(at);
        if folds.len() > 2 {
            return None;
        }
        let Some(&c) = folds.iter().find(|&&c| Some(c) != prev) else { break };
        at = dual.connection(c).other(at);
        order.push(at);
        via.push(c);
        prev = Some(c);
    }
    (order.len() == faces.len()).then_some((order, via))
}

/// Whether a chain of faces `points` (their area `faces`) whose whole footprint is `area` is
/// best left whole at every piece cost of at least `least_cost` (and at the fewest pieces): a
/// cutting into two or more pieces takes at least the faces' area (each piece's rectangle
/// holds its faces, which do not overlap; a part in a million spared for rounding), and a
/// piece cost more. That needs every face to fit the sheet alone in any direction: a single
/// face that fits in no direction tried counts as taking nothing.
fn whole_is_best(
    points: &[&[DVec2]],
    faces: f64,
    area: f64,
    rules: &CutRules,
    least_cost: f64,
) -> bool {
    let short = rules.width.min(rules.height);
    let small = points
        .iter()
        .all(|face| face.iter().all(|&p| face.iter().all(|&q| p.distance(q) <= short)));
    small && area - faces * (1.0 - 1e-6) < least_cost
}

/// One chain's cutting: the positions cut, and what its pieces take.
struct Plan {
    cuts: Vec<usize>,
    value: Value,
}

/// A layer's cuttings, one per piece cost: what each loses and takes, and its cuts.
struct Cuttings {
    tried: Vec<Tried>,
}

/// One piece cost's cutting of a layer: connections it loses (cuts where the other layer does
/// not fold), pieces and the area they take, and the cuts.
struct Tried {
    lost: u32,
    pieces: u32,
    area: f64,
    cuts: Vec<ConnectionId>,
    piece_cost: Option<f64>,
}

impl Cuttings {
    /// The cutting `pick` chooses (the first of equals), on sheets of `sheet` area.
    fn pick(&self, pick: Pick, sheet: f64) -> usize {
        let may = |t: &Tried| {
            pick != Pick::Sheets || t.piece_cost.is_none_or(|c| c <= WEIGHED_ONLY * sheet)
        };
        let key = |t: &Tried| {
            let sheets = predicted_sheets(t.area, sheet);
            match pick {
                Pick::Sheets => (t.lost, sheets, t.pieces),
                Pick::Weighed(pieces) => (t.lost, t.pieces as usize + pieces * sheets, t.pieces),
            }
        };
        (0..self.tried.len())
            .filter(|&k| may(&self.tried[k]))
            .fold(None, |best: Option<usize>, k| match best {
                Some(b) if key(&self.tried[b]) <= key(&self.tried[k]) => Some(b),
                _ => Some(k),
            })
            .unwrap_or(0)
    }

    /// The piece cost cutting `k` was made with (none where there is no cutting).
    fn piece_cost(&self, k: usize) -> Option<f64> {
        self.tried.get(k).and_then(|t| t.piece_cost)
    }

    /// Makes cutting `k`'s cuts in a layer's `folded`; returns the connections cut that
    /// `other` (the other layer's folds) does not fold, lost unless someone folds them again,
    /// sorted. No cutting (no chains to cut) cuts nothing.
    fn apply(&self, k: usize, folded: &mut [bool], other: &[bool]) -> Vec<ConnectionId> {
        let Some(tried) = self.tried.get(k) else { return Vec::new() };
        for c in &tried.cuts {
            folded[c.index()] = false;
        }
        let mut lost: Vec<ConnectionId> =
            tried.cuts.iter().copied().filter(|c| !other[c.index()]).collect();
        lost.sort_unstable();
        lost
    }
}

/// Every chain of `layer` cut (see the module doc) with each of `piece_costs`. `other` says
/// which connections the other layer folds.
fn cuttings(
    layer: &Folding<'_>,
    other: &[bool],
    rules: &CutRules,
    piece_costs: &[Option<f64>],
) -> Cuttings {
    let dual = layer.dual();
    let mut chains: Vec<(Vec<&[DVec2]>, Vec<ConnectionId>)> = Vec::new();
    // Pieces that are not chains of two or more (single faces) take what they take whatever
    // the cutting.
    let mut fixed = (0usize, 0.0);
    for faces in layer.patches.groups() {
        let order = (faces.len() > 1).then(|| chain_order(dual, &layer.folded, &faces)).flatten();
        match order {
            Some((order, via)) => {
                chains.push((order.iter().map(|&f| layer.patches.placed(f)).collect(), via));
            }
            None => {
                let strip = Strip { faces, folds: Vec::new() };
                fixed.0 += 1;
                fixed.1 += piece_area(&layer.patches, &strip, rules).unwrap_or(0.0);
            }
        }
    }
    // Each chain's programme is its own: they run in parallel, their plans in chain order.
    let plans: Vec<Vec<Plan>> = chains
        .par_iter()
        .map(|(points, via)| plans(points, via, other, rules, piece_costs))
        .collect();
    let tried = (0..piece_costs.len())
        .map(|p| {
            let mut cuts = Vec::new();
            let mut total = Value { pieces: fixed.0 as u32, area: fixed.1, ..Value::ZERO };
            for ((_, via), plans) in chains.iter().zip(&plans) {
                let plan = &plans[p];
                cuts.extend(plan.cuts.iter().map(|&k| via[k - 1]));
                total.lost += plan.value.lost;
                total.pieces += plan.value.pieces;
                total.area += plan.value.area;
            }
            Tried {
                lost: total.lost,
                pieces: total.pieces,
                area: total.area,
                cuts,
                piece_cost: piece_costs[p],
            }
        })
        .collect();
    Cuttings { tried }
}

/// Cut points per sheet diagonal the programme chooses among, at most: finer than that moves
/// a cut by less than a tenth of a sheet's side, and the work grows with its square.
const CUT_POINTS_PER_DIAGONAL: f64 = 48.0;

/// The best cutting of one chain for each of `piece_costs` (`None`: the fewest pieces), by the
/// dynamic programme of the module doc (positions `k`: between face `k − 1` and face `k`).
/// `points` are the faces laid flat in one frame, `via[k − 1]` the connection between faces
/// `k − 1` and `k`.
///
/// The programme runs over *cut points*: where the other layer folds, thinned to at most
/// [`CUT_POINTS_PER_DIAGONAL`] per sheet diagonal of chain. Between two cut points the faces
/// form a segment whose hull is computed once; a piece's hull is merged segment by segment.
/// A cut where the other layer does not fold loses that connection, so those are offered only
/// when no cutting at the other layer's folds fits.
///
/// The programmes of all piece costs run together, cut point by cut point, and share what a
/// piece takes on the sheet: a piece is measured (its rectangle by rotating calipers) only
/// when it could do better than the best cutting found so far to its end in some programme,
/// judged by what it takes at least: its faces' area before its hull is made, its hull's
/// after (a piece's rectangle holds its hull, which holds its faces, which do not overlap; a
/// part in a million spared for rounding). A chain that fits whole and
/// whose footprint exceeds its face area by less than the least piece cost is best left whole
/// (any cutting takes at least its face area and one more piece): the pieces from later cut
/// points are not looked at. Either way each programme finds what it would find measuring
/// every piece.
fn plans(
    points: &[&[DVec2]],
    via: &[ConnectionId],
    other: &[bool],
    rules: &CutRules,
    piece_costs: &[Option<f64>],
) -> Vec<Plan> {
    let n = points.len();
    let centres: Vec<DVec2> = points
        .iter()
        .map(|p| p.iter().copied().fold(DVec2::ZERO, |a, q| a + q) / p.len() as f64)
        .collect();
    // Face area before face `k`, for what a piece takes at least.
    let mut before = vec![0.0];
    for face in points {
        before.push(before[before.len() - 1] + signed_area(face).abs());
    }
    let least_cost = piece_costs.iter().flatten().copied().fold(f64::INFINITY, f64::min);
    let diagonal = (rules.width * rules.width + rules.height * rules.height).sqrt();
    let step = diagonal / CUT_POINTS_PER_DIAGONAL;
    for strict in [true, false] {
        let cuts = cut_points(&centres, via, other, step, strict);
        let m = cuts.len();
        let loses: Vec<bool> =
            cuts.iter().map(|&k| k > 0 && k < n && !other[via[k - 1].index()]).collect();
        let segments: Vec<Vec<DVec2>> = (0..m - 1)
            .map(|j| {
                let cloud: Vec<DVec2> =
                    (cuts[j]..cuts[j + 1]).flat_map(|k| points[k].iter().copied()).collect();
                convex_hull(&cloud)
            })
            .collect();
        // Per programme, best[j]: the best cutting of faces 0..cuts[j] (a cut before face
        // cuts[j]), and the cut point of its last piece's start.
        let mut best: Vec<Vec<Option<(Value, usize)>>> = vec![vec![None; m]; piece_costs.len()];
        for programme in &mut best {
            programme[0] = Some((Value::ZERO, 0));
        }
        // Buffers reused by every piece: the hull so far with the next segment's, the hull,
        // the footprint's, the pieces to measure.
        let (mut cloud, mut hull, mut clean) = (Vec::new(), Vec::new(), Vec::new());
        let mut wanted = Vec::new();
        let mut whole = false;
        for i in 0..m - 1 {
            // The pieces from cut point i that some programme may take: up to where two of
            // their faces lie further apart than the sheet's diagonal.
            wanted.clear();
            // Whether the piece up to cut point j, taking at least `least`, could improve
            // some programme.
            let may_improve = |best: &[Vec<Option<(Value, usize)>>], j: usize, least: f64| {
                piece_costs.iter().zip(best).any(|(&cost, programme)| {
                    let Some((base, _)) = programme[i] else { return false };
                    let at_least = base.then(least, cost, loses[j]);
                    programme[j]
                        .is_none_or(|(current, _)| at_least.better(&current, cost.is_none()))
                })
            };
            for j in i + 1..m {
                if centres[cuts[i]].distance(centres[cuts[j] - 1]) > diagonal {
                    break;
                }
                let single = cuts[j] - cuts[i] == 1;
                let least =
                    if single { 0.0 } else { (before[cuts[j]] - before[cuts[i]]) * (1.0 - 1e-6) };
                if may_improve(&best, j, least) {
                    wanted.push(j);
                }
            }
            let Some(&last) = wanted.last() else { continue };
            hull.clear();
            let mut next = wanted.iter().copied().peekable();
            for j in i + 1..=last {
                cloud.clear();
                cloud.extend_from_slice(&hull);
                cloud.extend_from_slice(&segments[j - 1]);
                convex_hull_into(&mut cloud, &mut hull);
                if next.next_if_eq(&j).is_none() {
                    continue;
                }
                let single = cuts[j] - cuts[i] == 1;
                // A piece's rectangle holds its hull too: where the hull's area already
                // improves nothing, the rectangle is not measured (the whole chain always is,
                // for `whole_is_best`).
                if !(single || i == 0 && j == m - 1) {
                    let least = signed_area(&hull).abs() * (1.0 - 1e-6);
                    if !may_improve(&best, j, least) {
                        continue;
                    }
                }
                let print = footprint_with(&hull, rules.width, rules.height, &mut clean);
                let Some(area) = print.area.or(single.then_some(0.0)) else {
                    if print.hopeless {
                        break;
                    }
                    continue;
                };
                for (&cost, programme) in piece_costs.iter().zip(&mut best) {
                    let Some((base, _)) = programme[i] else { continue };
                    let value = base.then(area, cost, loses[j]);
                    if programme[j].is_none_or(|(b, _)| value.better(&b, cost.is_none())) {
                        programme[j] = Some((value, i));
                    }
                }
                whole = i == 0
                    && j == m - 1
                    && whole_is_best(points, before[n], area, rules, least_cost);
            }
            if whole {
                break;
            }
        }
        // Every face alone counts as fitting, so the second pass always reaches the end.
        let reached = best.iter().any(|programme| programme[m - 1].is_some());
        if reached || !strict {
            return best.iter().map(|programme| plan_of(programme, &cuts, &loses)).collect();
        }
    }
    unreachable!("the second pass returns")
}

/// A chain's cut points, 0 and its length included: with `strict`, where the other layer folds
/// (`other`, by connection), at least `step` of chain apart (by its faces' `centres`);
/// otherwise every position.
fn cut_points(
    centres: &[DVec2],
    via: &[ConnectionId],
    other: &[bool],
    step: f64,
    strict: bool,
) -> Vec<usize> {
    let n = centres.len();
    let mut cuts = vec![0usize];
    let mut run = 0.0;
    for k in 1..n {
        run += centres[k].distance(centres[k - 1]);
        if !strict || (other[via[k - 1].index()] && run >= step) {
            cuts.push(k);
            run = 0.0;
        }
    }
    cuts.push(n);
    cuts
}

/// The cutting a programme's table `best` gives (see [`plans`]).
fn plan_of(best: &[Option<(Value, usize)>], cuts: &[usize], loses: &[bool]) -> Plan {
    let m = cuts.len();
    let Some((value, _)) = best[m - 1] else {
        // Not reached (no cutting fits): every cut point cut.
        let lost = loses.iter().filter(|&&l| l).count() as u32;
        let value = Value { lost, pieces: m as u32 - 1, ..Value::ZERO };
        return Plan { cuts: cuts[1..m - 1].to_vec(), value };
    };
    let mut chosen = Vec::new();
    let mut j = m - 1;
    while j > 0 {
        let Some((_, i)) = best[j] else { break };
        if i > 0 {
            chosen.push(cuts[i]);
        }
        j = i;
    }
    chosen.reverse();
    Plan { cuts: chosen, value }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sheets' pick takes the fewest predicted sheets, then pieces, but never a cutting
    /// made with a piece cost above `WEIGHED_ONLY`; a weighed pick may take that one.
    #[test]
    fn only_weighed_picks_take_the_dearest_piece_cost() {
        let sheet = 100.0;
        let tried = |pieces: u32, area: f64, cost: Option<f64>| Tried {
            lost: 0,
            pieces,
            area,
            cuts: Vec::new(),
            piece_cost: cost,
        };
        // Predicted sheets: 255 and 250 take 3 (at 0.85 of a sheet each), 160 takes 2.
        let cuttings = Cuttings {
            tried: vec![
                tried(12, 255.0, None),
                tried(20, 250.0, Some(8.0)),
                tried(30, 160.0, Some(3.0)),
                tried(10, 250.0, Some(25.0)),
            ],
        };
        assert_eq!(cuttings.pick(Pick::Sheets, sheet), 2);
        // Weighed as 6 pieces a sheet: 12 + 18 = 30, 20 + 18, 30 + 12 = 42, 10 + 18 = 28.
        assert_eq!(cuttings.pick(Pick::Weighed(6), sheet), 3);
        // Without the cutting for fewer sheets, the sheets' pick takes the fewest pieces of the
        // rest on 3 sheets, not the dearest cost's 10.
        let mut without = cuttings;
        without.tried.remove(2);
        assert_eq!(without.pick(Pick::Sheets, sheet), 0);
        assert_eq!(without.pick(Pick::Weighed(6), sheet), 2);
    }

    fn square(x: f64) -> Vec<DVec2> {
        vec![
            DVec2::new(x, 0.0),
            DVec2::new(x + 10.0, 0.0),
            DVec2::new(x + 10.0, 10.0),
            DVec2::new(x, 10.0),
        ]
    }

    /// The rectangles of every hull-edge direction, by projecting every point.
    fn footprint_by_brute_force(hull: &[DVec2], width: f64, height: f64) -> Option<f64> {
        let (long, short) = (width.max(height), width.min(height));
        let mut best: Option<f64> = None;
        for i in 0..hull.len() {
            let d = hull[(i + 1) % hull.len()] - hull[i];
            let (u, v) = (d.normalize(), d.perp().normalize());
            let xs: Vec<f64> = hull.iter().map(|p| p.dot(u)).collect();
            let ys: Vec<f64> = hull.iter().map(|p| p.dot(v)).collect();
            let span = |z: &[f64]| {
                z.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    - z.iter().copied().fold(f64::INFINITY, f64::min)
            };
            let (a, b) = (span(&xs), span(&ys));
            let area = a.min(b) * row_length(a.max(b), long, short);
            if a.max(b) <= long && a.min(b) <= short && best.is_none_or(|x| area < x) {
                best = Some(area);
            }
        }
        best
    }

    #[test]
    fn calipers_agree_with_brute_force() {
        let mut unit = crate::geom::units(7u64);
        for case in 0..500 {
            let k = 3 + case % 40;
            let points: Vec<DVec2> = (0..k)
                .map(|_| DVec2::new(unit() * 300.0, unit() * (5.0 + 100.0 * unit())))
                .collect();
            let hull = convex_hull(&points);
            if hull.len() < 3 {
                continue;
            }
            let fast = footprint(&hull, 200.0, 120.0).area;
            let slow = footprint_by_brute_force(&hull, 200.0, 120.0);
            match (fast, slow) {
                (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9 * b.max(1.0), "{a} {b}"),
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "case {case}: {a:?} {b:?}"),
            }
        }
    }

    #[test]
    fn a_hull_with_rounding_twins_keeps_its_rectangle() {
        // A hull as `convex_hull` gave it for six faces laid flat: two of its points are
        // 2e-15 mm apart, an edge with no trustworthy direction.
        let hull: Vec<DVec2> = [
            (-24.893257677988572, 18.16007015892179),
            (-13.931688699602196, 6.715085045967068),
            (-13.931688699602194, 6.715085045967066),
            (11.773322005657509, -10.403056282358063),
            (22.01683561905136, -11.773000581081174),
            (10.792110200493921, 5.10702591327572e-15),
            (-15.334646491255938, 19.115588593514605),
        ]
        .map(|(x, y)| DVec2::new(x, y))
        .to_vec();
        let polygon: f64 = (0..hull.len())
            .map(|i| hull[i].perp_dot(hull[(i + 1) % hull.len()]) / 2.0)
            .sum::<f64>()
            .abs();
        let area = footprint(&hull, 200.0, 120.0).area.expect("fits");
        let slow = footprint_by_brute_force(&hull, 200.0, 120.0).expect("fits");
        assert!(area >= polygon, "{area} < the hull's own area {polygon}");
        assert!((area - slow).abs() <= 1e-9 * slow, "{area} {slow}");
    }

    #[test]
    fn a_straight_band_is_cut_only_to_fit() {
        // 30 squares of 10 mm in a row on a 100 × 50 sheet: three pieces of 100 mm.
        let faces: Vec<Vec<DVec2>> = (0..30).map(|k| square(10.0 * k as f64)).collect();
        let points: Vec<&[DVec2]> = faces.iter().map(Vec::as_slice).collect();
        let via: Vec<ConnectionId> = (0..29).map(ConnectionId).collect();
        let other = vec![true; 29];
        let rules = CutRules { width: 100.0, height: 50.0 };
        let cuts = plans(&points, &via, &other, &rules, &[Some(1.0)]).remove(0).cuts;
        assert_eq!(cuts.len(), 2, "{cuts:?}");
        assert!(cuts.iter().all(|k| k % 10 == 0), "{cuts:?}");
    }

    /// The programme as it was before pieces were measured only when wanted: every piece
    /// that fits measured, then solved for each piece cost. The reference [`plans`] must agree
    /// with.
    struct Pieces {
        cuts: Vec<usize>,
        from: Vec<Vec<(usize, f64)>>,
        loses: Vec<bool>,
    }

    impl Pieces {
        fn of(
            points: &[&[DVec2]],
            via: &[ConnectionId],
            other: &[bool],
            rules: &CutRules,
        ) -> Pieces {
            let n = points.len();
            let centres: Vec<DVec2> = points
                .iter()
                .map(|p| p.iter().copied().fold(DVec2::ZERO, |a, q| a + q) / p.len() as f64)
                .collect();
            let diagonal = (rules.width * rules.width + rules.height * rules.height).sqrt();
            let step = diagonal / CUT_POINTS_PER_DIAGONAL;
            for strict in [true, false] {
                let cuts = cut_points(&centres, via, other, step, strict);
                let m = cuts.len();
                let segments: Vec<Vec<DVec2>> = (0..m - 1)
                    .map(|j| {
                        let cloud: Vec<DVec2> = (cuts[j]..cuts[j + 1])
                            .flat_map(|k| points[k].iter().copied())
                            .collect();
                        convex_hull(&cloud)
                    })
                    .collect();
                let mut from = vec![Vec::new(); m];
                let mut reached = vec![false; m];
                reached[0] = true;
                // Buffers reused by every piece: the hull so far with the next segment's, the
                // hull, the footprint's.
                let (mut cloud, mut hull, mut clean) = (Vec::new(), Vec::new(), Vec::new());
                for i in 0..m - 1 {
                    hull.clear();
                    for j in i + 1..m {
                        cloud.clear();
                        cloud.extend_from_slice(&hull);
                        cloud.extend_from_slice(&segments[j - 1]);
                        convex_hull_into(&mut cloud, &mut hull);
                        let single = cuts[j] - cuts[i] == 1;
                        let print = footprint_with(&hull, rules.width, rules.height, &mut clean);
                        if let Some(area) = print.area.or(single.then_some(0.0)) {
                            from[i].push((j, area));
                            reached[j] |= reached[i];
                        } else if print.hopeless {
                            break;
                        }
                    }
                }
                // Every face alone counts as fitting, so the second pass always reaches the end.
                if reached[m - 1] || !strict {
                    let loses = cuts.iter().map(|&k| k > 0 && k < n && !other[via[k - 1].index()]);
                    return Pieces { loses: loses.collect(), cuts, from };
                }
            }
            unreachable!("the second pass returns")
        }

        /// The best cutting with `piece_cost` per piece (`None`: the fewest pieces).
        fn plan(&self, piece_cost: Option<f64>) -> Plan {
            let m = self.cuts.len();
            let count_pieces = piece_cost.is_none();
            let piece_cost = piece_cost.unwrap_or(0.0);
            // best[j]: the best cutting of faces 0..cuts[j], a cut before face cuts[j].
            let mut best: Vec<Option<(Value, usize)>> = vec![None; m];
            best[0] = Some((Value::ZERO, 0));
            for i in 0..m - 1 {
                let Some((base, _)) = best[i] else { continue };
                for &(j, area) in &self.from[i] {
                    let value = Value {
                        lost: base.lost + u32::from(self.loses[j]),
                        pieces: base.pieces + 1,
                        cost: base.cost + area + piece_cost,
                        area: base.area + area,
                    };
                    if best[j].is_none_or(|(b, _)| value.better(&b, count_pieces)) {
                        best[j] = Some((value, i));
                    }
                }
            }
            let Some((value, _)) = best[m - 1] else {
                // Not reached (no cutting fits): every cut point cut.
                let lost = self.loses.iter().filter(|&&l| l).count() as u32;
                let value = Value { lost, pieces: m as u32 - 1, ..Value::ZERO };
                return Plan { cuts: self.cuts[1..m - 1].to_vec(), value };
            };
            let mut chosen = Vec::new();
            let mut j = m - 1;
            while j > 0 {
                let Some((_, i)) = best[j] else { break };
                if i > 0 {
                    chosen.push(self.cuts[i]);
                }
                j = i;
            }
            chosen.reverse();
            Plan { cuts: chosen, value }
        }
    }

    /// A band of `n` quads 8 mm wide along an arc, each quad 5 mm long and turned from the one
    /// before by the rotation of half-angle tangent `t` (about `2 t` radians).
    fn arc(n: usize, t: f64) -> Vec<Vec<DVec2>> {
        let turn = DVec2::new(1.0 - t * t, 2.0 * t) / (1.0 + t * t);
        let (mut at, mut heading) = (DVec2::ZERO, DVec2::X);
        let side =
            |at: DVec2, heading: DVec2| [at - heading.perp() * 4.0, at + heading.perp() * 4.0];
        (0..n)
            .map(|_| {
                let [a, b] = side(at, heading);
                at += heading * 5.0;
                heading = heading.rotate(turn);
                let [c, d] = side(at, heading);
                vec![a, c, d, b]
            })
            .collect()
    }

    #[test]
    fn measuring_only_the_pieces_that_may_do_better_cuts_as_measuring_them_all() {
        let rules = CutRules { width: 120.0, height: 80.0 };
        let mut unit = crate::geom::units(7);
        let (mut whole, mut cut) = (0, 0);
        for _ in 0..120 {
            let n = 4 + (unit() * 120.0) as usize;
            let faces = arc(n, (unit() - 0.5) * 0.15);
            let points: Vec<&[DVec2]> = faces.iter().map(Vec::as_slice).collect();
            let via: Vec<ConnectionId> = (0..n as u32 - 1).map(ConnectionId).collect();
            let other: Vec<bool> = (0..n - 1).map(|_| unit() < 0.8).collect();
            let least = unit() * 2000.0;
            let costs = [None, Some(least), Some(least * 1.5 + 1.0), Some(least * 4.0 + 10.0)];
            let all = Pieces::of(&points, &via, &other, &rules);
            for (plan, cost) in plans(&points, &via, &other, &rules, &costs).iter().zip(costs) {
                let expected = all.plan(cost);
                assert_eq!(plan.cuts, expected.cuts, "{n} faces at {cost:?}");
                assert_eq!(plan.value, expected.value, "{n} faces at {cost:?}");
                if plan.cuts.is_empty() { whole += 1 } else { cut += 1 }
            }
        }
        assert!(whole >= 40 && cut >= 40, "{whole} chains left whole, {cut} cut");
    }

    #[test]
    fn cuts_fall_where_the_other_layer_folds() {
        let faces: Vec<Vec<DVec2>> = (0..30).map(|k| square(10.0 * k as f64)).collect();
        let points: Vec<&[DVec2]> = faces.iter().map(Vec::as_slice).collect();
        let via: Vec<ConnectionId> = (0..29).map(ConnectionId).collect();
        // The other layer folds only every third connection.
        let other: Vec<bool> = (0..29).map(|k| (k + 1) % 3 == 0).collect();
        let rules = CutRules { width: 100.0, height: 50.0 };
        let cuts = plans(&points, &via, &other, &rules, &[None]).remove(0).cuts;
        assert!(cuts.iter().all(|&k| other[k - 1]), "{cuts:?}");
        assert_eq!(cuts.len(), 3, "{cuts:?}");
    }
}

//! The `strips` stage: the two strip sets G_A and G_B, every strip free of self-overlap and
//! fitting the sheet, by one of four algorithms ([`select`]):
//!
//! - `regular` (`regular.rs`): the zigzag rows of a grid mesh, one direction per layer (3.2.1);
//! - `cover` (`cover.rs`): two layers of chains for any mesh;
//! - `straight` (`straight.rs`): rows along the smoothest direction field (`field.rs`,
//!   `matching.rs`), so strips unfold straight;
//! - `auto`: all of those (regular only on a grid), the best kept;
//! - `paper` (`paper.rs`): the paper's algorithm for arbitrary topology (3.2.2), for comparison.
//!
//! This file holds the public types, [`select`] (which runs the candidates on a canonical copy
//! of the mesh, `canonical.rs`) and the choice among their results. The other files, by job:
//!
//! - `peel.rs`: the orange-peel rings that `paper` and `cover` grow strips along;
//! - `patch.rs`: rigid flat patches, the overlap and sheet-fit test every join passes;
//!   `sheet.rs`: the sheet's rules for them and the one way selection fails (a face too large);
//! - `folding.rs`: a layer of chains while it is folded and cut (`cover`, `regular`,
//!   `straight`, `cut.rs`);
//! - `sets.rs`: strips and strip sets from a layer's folds, with the unconnected connections;
//! - `cut.rs`: every result's chains cut for the sheet; `merge.rs`: their pieces joined again,
//!   end to end or spliced into each other's middles, where that saves a strip and no sheet;
//! - `trees.rs`: `shape = "tree"`, chains grown into trees, with `forests.rs` (two forests that
//!   fold as many connections as any two can) where quads need it; `optimum.rs`: how few
//!   connections two layers can leave unfolded;
//! - `number.rs`: each layer's strips in the order that gives them their ids;
//! - `invariants.rs`: the strip sets' invariants as named predicates; `tests.rs`: the tests.
//!
//! What remains folded in neither layer is reported as unconnected.

mod canonical;
mod cover;
mod cut;
mod field;
mod folding;
mod forests;
pub mod invariants;
mod matching;
mod merge;
mod number;
mod optimum;
mod paper;
mod patch;
mod peel;
mod regular;
mod sets;
mod sheet;
mod straight;
mod trees;

#[cfg(test)]
mod tests;

use rayon::prelude::*;

use crate::diagnostic::Diagnostic;
use crate::mesh::{FaceId, Mesh};
use crate::stage::Layer;
use crate::stage::dual::{ConnectionId, DualGraph};
use canonical::Canonical;
use cut::Pick;
use sheet::{TooLarge, fit_size};

pub use optimum::{Optimum, optimum, unconnected_lower_bound};

/// Bump when the selection changes for the same inputs (it is part of the stage's cache key).
pub const VERSION: u32 = 9;

/// The sheet's printable area may shrink by this fraction when the nets are made from the
/// offset meshes (a strip on the convex side of a curved surface is a little longer); strips are
/// fitted into the printable area reduced by it (plus [`FIT_SLACK_MM`]).
pub const FIT_SLACK: f64 = 0.02;
/// Absolute part of the sheet-fit slack, mm.
pub const FIT_SLACK_MM: f64 = 1.0;
/// Faces of one strip that share no mesh vertex stay this far apart in the trial unfolding, mm,
/// so the thickness offset cannot make them overlap (at most 5 % of the mean edge length).
pub const CLEARANCE_MM: f64 = 0.05;

/// What strip selection reads from the project.
#[derive(Clone, Debug, PartialEq)]
pub struct StripOptions {
    /// Printable width of a sheet (sheet width minus both margins), mm.
    pub printable_width: f64,
    /// Printable height of a sheet, mm.
    pub printable_height: f64,
    /// Face whose vertices seed the orange peel on closed parts.
    pub seed_face: Option<FaceId>,
    /// Which selection runs.
    pub algorithm: Algorithm,
    /// Chains only, or branching strips allowed.
    pub shape: Shape,
    /// The grid direction layer A follows ([`Algorithm::Regular`]).
    pub direction: Direction,
    /// What the strips economise on: sheets, strips, or a balance.
    pub economy: Economy,
    /// Distance between pieces on the sheet, mm (what the sheets' estimate keeps them apart).
    pub spacing: f64,
    /// How the nest stage nests (`[nesting]`): the balanced economy nests a layer as it will,
    /// where the quick estimate decides a trade by a sheet.
    pub nesting: crate::stage::nest::Strategy,
}

impl StripOptions {
    /// Options for a printable area and algorithm, everything else at the manifest's defaults
    /// (chains, direction `u`, no seed face, `balanced`, spacing 2 mm).
    pub fn new(printable_width: f64, printable_height: f64, algorithm: Algorithm) -> Self {
        StripOptions {
            printable_width,
            printable_height,
            seed_face: None,
            algorithm,
            shape: Shape::Chain,
            direction: Direction::U,
            economy: Economy::Balanced,
            spacing: 2.0,
            nesting: crate::stage::nest::Strategy::default(),
        }
    }

    /// Whether selection weighs strips against sheets by a quick nest ([`choose`], [`trade`]):
    /// in the balanced economy, with chains.
    fn weighs_by_estimate(&self) -> bool {
        self.economy == Economy::Balanced && self.shape == Shape::Chain
    }

    /// The piece costs chains are cut with, mm² of sheet area per piece (`None`: as few pieces
    /// as fit); each layer keeps the one whose pieces are predicted to take the fewest sheets,
    /// then the fewest pieces (`cut.rs`). The balanced economy's last, above
    /// `cut::WEIGHED_ONLY`, is cut for its trades of sheets for strips only.
    pub fn piece_costs(&self) -> Vec<Option<f64>> {
        let area = self.printable_width * self.printable_height;
        match self.economy {
            Economy::Sheets => vec![Some(0.002 * area)],
            Economy::Balanced => {
                vec![None, Some(0.08 * area), Some(0.03 * area), Some(0.25 * area)]
            }
            Economy::Strips => vec![None],
        }
    }
}

/// What strip selection economises on (`[strips] economy`): card and cutting time (sheets),
/// assembly time (strips), or a balance of both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Economy {
    /// Fewest sheets: strips are cut wherever that saves sheet area.
    Sheets,
    /// Strips are cut where that saves sheets (as predicted from the pieces' rectangles), no
    /// more.
    Balanced,
    /// Fewest strips: cut only to fit the sheet.
    Strips,
}

impl Economy {
    /// Every setting, in the order the manifest documents them.
    pub const ALL: [Economy; 3] = [Economy::Sheets, Economy::Balanced, Economy::Strips];

    /// The manifest's name for it.
    pub fn name(self) -> &'static str {
        match self {
            Economy::Sheets => "sheets",
            Economy::Balanced => "balanced",
            Economy::Strips => "strips",
        }
    }
}

/// The strip selection algorithms (`[strips] algorithm`).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub enum Algorithm {
    /// Regular when the mesh is a grid, else cover; the best result of those tried.
    Auto,
    /// The paper's algorithm (3.2.2): orange-peel trees in A, the rest plus A's connections
    /// added back in B.
    Paper,
    /// The zigzag rows of a grid mesh (Figure 5), joined end to end where they fit.
    Regular,
    /// Two layers of chains covering every connection where possible (`cover.rs`).
    Cover,
    /// Two layers of chains along a smooth direction field, cut for the sheet
    /// (`straight.rs`).
    Straight,
}

impl Algorithm {
    /// Every algorithm, in the order the manifest documents them.
    pub const ALL: [Algorithm; 5] = [
        Algorithm::Auto,
        Algorithm::Paper,
        Algorithm::Regular,
        Algorithm::Cover,
        Algorithm::Straight,
    ];

    /// The algorithms that select strips themselves (all but `auto`).
    pub const CONCRETE: [Algorithm; 4] =
        [Algorithm::Paper, Algorithm::Regular, Algorithm::Cover, Algorithm::Straight];

    /// The manifest's name for it.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Auto => "auto",
            Algorithm::Paper => "paper",
            Algorithm::Regular => "regular",
            Algorithm::Cover => "cover",
            Algorithm::Straight => "straight",
        }
    }
}

/// The shape of strips (`[strips] shape`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Shape {
    /// No face with more than two folded neighbours: the easiest strips to fold and align.
    Chain,
    /// Strips may branch, for fewer of them.
    Tree,
}

impl Shape {
    /// Every shape, in the order the manifest documents them.
    pub const ALL: [Shape; 2] = [Shape::Chain, Shape::Tree];

    /// The manifest's name for it.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Chain => "chain",
            Shape::Tree => "tree",
        }
    }
}

/// Which of a grid's two strip directions layer A follows (`[strips] direction`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Direction {
    /// Layer A along the grid's first direction: the one whose rows are the fewest strips.
    U,
    /// Layer A along the other direction (layer B then takes the first).
    V,
}

impl Direction {
    /// Both directions, in the order the manifest documents them.
    pub const ALL: [Direction; 2] = [Direction::U, Direction::V];

    /// The manifest's name for it.
    pub fn name(self) -> &'static str {
        match self {
            Direction::U => "u",
            Direction::V => "v",
        }
    }
}

/// One strip: a tree of faces in the dual graph.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Strip {
    /// Its faces, sorted.
    pub faces: Vec<FaceId>,
    /// The connections it folds (tree edges), sorted.
    pub folds: Vec<ConnectionId>,
}

/// The two strip sets of one model.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StripSets {
    /// Strips of layer A and of layer B, each in the order of their ids (by where they lie,
    /// `number.rs`): strip `k` of layer A has id `A{k+1}`.
    pub layers: [Vec<Strip>; 2],
    /// Connections folded in neither layer, sorted.
    pub unconnected: Vec<ConnectionId>,
    /// Non-fatal findings (unconnected connections).
    pub warnings: Vec<Diagnostic>,
    /// The algorithm that made these strips (never [`Algorithm::Auto`]).
    pub algorithm: Algorithm,
    /// Every algorithm tried for this selection and its figures, the chosen one included, in
    /// the order tried (one entry unless `auto` chose).
    pub trials: Vec<Trial>,
    /// What each layer's strips take on the sheets: the sum over its strips of the smallest
    /// bounding rectangle that fits the sheet, its length along the sheet's long side counting
    /// part of the row it leaves unfilled (`cut.rs`), mm².
    #[serde(default)]
    pub footprint: [f64; 2],
}

/// One algorithm tried by a selection.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trial {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// What it gave.
    pub figures: Figures,
}

impl StripSets {
    /// The strips of one layer.
    pub fn layer(&self, layer: Layer) -> &[Strip] {
        &self.layers[layer.index()]
    }
}

/// Selects both strip sets with the chosen algorithm; `auto` tries `regular` (when the mesh is
/// a grid) and `cover` and keeps the better (fewer unconnected connections, then fewer strips
/// that branch when chains were asked for, then fewer strips). With [`Shape::Tree`], each
/// result's strips are then joined into trees wherever a join still unfolds and fits. Fails only
/// when a single face does not fit the sheet.
///
/// The algorithms never see the file's order of faces: they run on a copy of the mesh whose
/// faces are sorted by position (`canonical.rs`), so the same surface gives the same strips
/// however its faces and vertices are listed. Last, each layer's strips are put in the order
/// that gives them their ids (`number.rs`).
pub fn select(
    mesh: &Mesh,
    dual: &DualGraph,
    options: &StripOptions,
) -> Result<StripSets, Diagnostic> {
    let copy = Canonical::new(mesh);
    let candidates: &[Algorithm] = match options.algorithm {
        Algorithm::Auto => &[Algorithm::Regular, Algorithm::Cover, Algorithm::Straight],
        Algorithm::Paper => &[Algorithm::Paper],
        Algorithm::Regular => &[Algorithm::Regular],
        Algorithm::Cover => &[Algorithm::Cover],
        Algorithm::Straight => &[Algorithm::Straight],
    };
    // One candidate: its strip sets, or `None` where `regular` finds no grid under `auto`;
    // with a note when `regular` was asked for by name and had to fall back.
    let run =
        |algorithm: Algorithm| -> Result<Option<(StripSets, Trades<'_>, Option<Diagnostic>)>, Diagnostic> {
            Ok(Some(match attempt(&copy, dual, options, algorithm)? {
                Attempt::Sets(sets, trades) => (sets, trades, None),
                Attempt::NotAGrid(_) if options.algorithm != Algorithm::Regular => {
                    return Ok(None);
                }
                Attempt::NotAGrid(why) => {
                    // Asked for by name: say why, and still give the user strips.
                    let note = Diagnostic::warning(format!(
                        "the mesh is not a regular grid ({why}); used the `cover` algorithm \
                         instead"
                    ))
                    .with_help("`algorithm = \"auto\"` makes this choice silently");
                    let Attempt::Sets(sets, trades) =
                        attempt(&copy, dual, options, Algorithm::Cover)?
                    else {
                        unreachable!("only `regular` asks for a grid")
                    };
                    (sets, trades, Some(note))
                }
            }))
        };
    // The candidates run in parallel; the first best in candidate order wins. They start
    // last first: `straight` takes longest (it solves its direction field on one thread), so
    // it starts at once while the others share the other threads.
    let mut results: Vec<_> = candidates.par_iter().rev().map(|&a| run(a)).collect();
    results.reverse();
    let mut trials = Vec::new();
    let mut kept = Vec::new();
    let mut trades = Vec::new();
    let mut notes = Vec::new();
    for result in results {
        let Some((sets, own, note)) = result? else { continue };
        notes.extend(note);
        trials.push(Trial { algorithm: sets.algorithm, figures: sets.figures(dual) });
        kept.push(sets);
        trades.push(own);
    }
    // The layers' estimates serve the choice and the trade.
    let estimates = Estimates::new(mesh, dual, options);
    let best = choose(&estimates, &kept).expect("cover always runs or is the fallback");
    let chosen = kept.swap_remove(best);
    // In the balanced economy the first best may still be traded for its own chains cut
    // otherwise, or for another algorithm's result, where that costs less; its algorithm's
    // trial then reports what it was traded for.
    let mut best = if options.weighs_by_estimate() {
        let mut offers = trades.swap_remove(best).finish(&copy, dual);
        offers.extend(kept);
        trade(&estimates, chosen, offers)
    } else {
        chosen
    };
    for trial in trials.iter_mut().filter(|t| t.algorithm == best.algorithm) {
        trial.figures = best.figures(dual);
    }
    best.warnings.extend(notes);
    best.trials = trials;
    number::number(mesh, &mut best.layers);
    debug_assert!(invariants::hold(mesh, dual, &best), "strip set invariants");
    Ok(best)
}

/// What one algorithm gives on a mesh.
enum Attempt<'m> {
    /// Its strip sets, in the mesh's own ids, and the same chains cut otherwise.
    Sets(StripSets, Trades<'m>),
    /// Only from `regular`: why the mesh is not a grid, naming faces by the mesh's own ids.
    NotAGrid(String),
}

/// One algorithm on the canonical copy of the mesh, grown into trees where asked (the paper's
/// strips are trees already, as the paper makes them), in the mesh's own ids (`dual` is the
/// mesh's dual graph). `cover` gives one result per peeling; the one with the fewest strips
/// ([`fewest_strips`]) is kept, after growing each into trees when trees were asked for (the
/// best chains do not always grow into the best trees). Fails only on a face too large for the
/// sheet.
fn attempt<'m>(
    copy: &'m Canonical,
    dual: &DualGraph,
    options: &StripOptions,
    algorithm: Algorithm,
) -> Result<Attempt<'m>, Diagnostic> {
    let seed_face =
        options.seed_face.map(|f| if f.index() < dual.face_count() { copy.face(f) } else { f });
    let inner = StripOptions { seed_face, ..options.clone() };
    let (mesh, copy_dual) = (&copy.mesh, &copy.dual);
    let too_large = |e: TooLarge| e.diagnostic(copy.original(e.face), options);
    let results = match algorithm {
        Algorithm::Paper => {
            vec![paper::select_paper(mesh, copy_dual, &inner).map_err(too_large)?]
        }
        Algorithm::Cover => cover::select_cover(mesh, copy_dual, &inner).map_err(too_large)?,
        Algorithm::Straight => {
            straight::select_straight(mesh, copy_dual, &inner).map_err(too_large)?
        }
        _ => match regular::select_regular(mesh, copy_dual, &inner).map_err(too_large)? {
            regular::GridRows::Rows(sets) => vec![sets],
            regular::GridRows::NotAGrid(why) => {
                return Ok(Attempt::NotAGrid(why.describe(|f| copy.original(f))));
            }
        },
    };
    // The same strips twice (a grid's turned fields often meet the same rows) are cut once:
    // the later copy could only tie, and ties go to the first.
    let results = distinct(results);
    let rules = sheet::patch_rules(mesh, options);
    // At the fewest-strips end the joins may take more sheets; otherwise they must not.
    let hold_sheets = options.economy != Economy::Strips;
    let for_sheet = |sets, costs: &[Option<f64>], pick| {
        cut::for_sheet(mesh, copy_dual, sets, rules, costs, pick, hold_sheets)
    };
    // Trees grow from the chains as they would be cut for the sheet, so they never do worse
    // than those chains; asked for to have fewer strips, they are then only measured.
    let results: Vec<StripSets> = match options.shape {
        Shape::Tree if algorithm != Algorithm::Paper => results
            .into_par_iter()
            .map(|sets| {
                let (cut, _) = for_sheet(sets, &options.piece_costs(), &[[Pick::Sheets; 2]])?;
                trees::grow_trees(mesh, copy_dual, &inner, cut)
            })
            .collect::<Result<_, _>>()
            .map_err(too_large)?,
        _ => results,
    };
    // Cover's peelings differ in where their rings run, not in how they cut: the one with
    // the fewest strips is the one worth cutting for the sheet.
    let results = match algorithm {
        Algorithm::Cover => vec![fewest_strips(copy_dual, options.shape, results)],
        _ => results,
    };
    // Chains cut for the sheet, every result measured. In the balanced economy each is also
    // cut where a sheet is worth `SHEET_IN_STRIPS` pieces, in either layer or both: the
    // chosen result's other cuttings are then offered as trades ([`trade`]).
    const WEIGHED: Pick = Pick::Weighed(SHEET_IN_STRIPS);
    let picks: &[[Pick; 2]] = if options.weighs_by_estimate() && algorithm != Algorithm::Paper {
        &[[Pick::Sheets; 2], [WEIGHED, Pick::Sheets], [Pick::Sheets, WEIGHED], [WEIGHED; 2]]
    } else {
        &[[Pick::Sheets; 2]]
    };
    let cut: Vec<(StripSets, Vec<cut::Pending>)> = results
        .into_par_iter()
        .map(|sets| for_sheet(sets, &economy_costs(options), picks))
        .collect::<Result<_, _>>()
        .map_err(too_large)?;
    let (mut results, mut pending): (Vec<StripSets>, Vec<_>) = cut.into_iter().unzip();
    let best = choose(&Estimates::new(mesh, copy_dual, options), &results).expect("a result");
    let joining = cut::Joining { mesh, dual: copy_dual, fit: rules, hold_sheets, algorithm };
    let trades = Trades { pending: pending.swap_remove(best), joining };
    Ok(Attempt::Sets(copy.restore(dual, results.swap_remove(best)), trades))
}

/// A result's chains cut otherwise ([`cut::Pending`]), on the canonical copy: offered as
/// trades ([`trade`]) if the result is chosen, and only then joined.
struct Trades<'m> {
    pending: Vec<cut::Pending<'m>>,
    joining: cut::Joining<'m>,
}

impl Trades<'_> {
    /// The trades' strip sets, in the mesh's own ids (`dual` is the mesh's dual graph).
    fn finish(self, copy: &Canonical, dual: &DualGraph) -> Vec<StripSets> {
        let joining = self.joining;
        self.pending
            .into_par_iter()
            .flat_map_iter(|p| p.finish(joining))
            .map(|sets| copy.restore(dual, sets))
            .collect()
    }
}

/// The results in order, each strip set only at its first appearance.
fn distinct(results: Vec<StripSets>) -> Vec<StripSets> {
    let mut kept: Vec<StripSets> = Vec::with_capacity(results.len());
    for sets in results {
        if !kept.iter().any(|k| k.layers == sets.layers && k.unconnected == sets.unconnected) {
            kept.push(sets);
        }
    }
    kept
}

/// The piece costs selection cuts chains with: the economy's, but only to fit for trees
/// (asked for to have fewer strips).
fn economy_costs(options: &StripOptions) -> Vec<Option<f64>> {
    match options.shape {
        Shape::Chain => options.piece_costs(),
        Shape::Tree => vec![None],
    }
}

/// The result with the fewest unconnected connections, then strips that branch (when chains
/// were asked for), then strips; ties to the first.
fn fewest_strips(dual: &DualGraph, shape: Shape, results: Vec<StripSets>) -> StripSets {
    let key = |s: &StripSets| {
        let branching = match shape {
            Shape::Chain => {
                s.layers.iter().flatten().filter(|t| !invariants::is_chain(dual, t)).count()
            }
            Shape::Tree => 0,
        };
        (s.unconnected.len(), branching, s.layers[0].len() + s.layers[1].len())
    };
    let mut best: Option<StripSets> = None;
    for sets in results {
        if best.as_ref().is_none_or(|b| key(&sets) < key(b)) {
            best = Some(sets);
        }
    }
    best.expect("an algorithm gives at least one result")
}

/// The selection kept of several (on the estimates' mesh), by index: the first best by
/// [`first_best`]; in the `balanced` economy with chains, then, of those that leave no more
/// connections unconnected and have at least [`MIN_SAVING`] fewer strips, the one with the
/// fewest strips among those a quick nest ([`nest::estimate`](crate::stage::nest::estimate))
/// finds taking no more sheets than it in either layer. Sheets predicted from the pieces'
/// rectangles misjudge curled strips, which nest into each other: on the 1280-face icosphere
/// `cover`'s 51 strips take the 2 + 2 sheets `straight`'s 72 take, though their rectangles add
/// up to more.
fn choose(estimates: &Estimates<'_>, results: &[StripSets]) -> Option<usize> {
    let (dual, options) = (estimates.dual, estimates.options);
    let strips = |s: &StripSets| s.layers[0].len() + s.layers[1].len();
    let chains = |s: &StripSets| invariants::strips_are_chains(dual, s);
    let best = first_best(dual, options, results)?;
    let mut chosen = best;
    if options.weighs_by_estimate() && chains(&results[best]) {
        let most = (1.0 - MIN_SAVING) * strips(&results[best]) as f64;
        let mut fewer: Vec<usize> = (0..results.len())
            .filter(|&k| {
                let s = &results[k];
                s.unconnected.len() <= results[best].unconnected.len()
                    && strips(s) as f64 <= most
                    && chains(s)
            })
            .collect();
        if !fewer.is_empty() {
            // Fewest strips first (ties in the order given): the first within the limit wins.
            fewer.sort_by_key(|&k| strips(&results[k]));
            let both = |k: usize, cap: [usize; 2]| estimates.both(&results[k], cap);
            let limit = both(best, [usize::MAX; 2]);
            let within = |&k: &usize| {
                let [a, b] = both(k, limit);
                a <= limit[0] && b <= limit[1]
            };
            chosen = fewer.into_iter().find(within).unwrap_or(best);
        }
    }
    Some(chosen)
}

/// The balanced economy's trade of sheets for strips: `chosen`, or the one of `trades` with
/// fewer strips (its chains cut otherwise, [`Pick::Weighed`] in one layer or both, or another
/// algorithm's) that costs least by [`Costs`], its sheets per layer estimated by a quick nest.
/// A trade must keep chains and leave no more connections unconnected.
fn trade(estimates: &Estimates<'_>, chosen: StripSets, trades: Vec<StripSets>) -> StripSets {
    let (dual, options) = (estimates.dual, estimates.options);
    let strips = |s: &StripSets| s.layers[0].len() + s.layers[1].len();
    if !invariants::strips_are_chains(dual, &chosen) {
        return chosen;
    }
    let mut trades: Vec<StripSets> = trades
        .into_iter()
        .filter(|t| {
            strips(t) < strips(&chosen)
                && t.unconnected.len() <= chosen.unconnected.len()
                && invariants::strips_are_chains(dual, t)
        })
        .collect();
    if trades.is_empty() {
        return chosen;
    }
    // Fewest strips first (ties in the order given).
    trades.sort_by_key(strips);
    let limit = estimates.both(&chosen, [usize::MAX; 2]);
    let (floor, cap) = sheet_bounds(estimates.mesh, options, limit);
    let costs = Costs { best: (strips(&chosen), limit), floor, cap };
    let estimate = |k: usize, caps: [usize; 2]| estimates.both(&trades[k], caps);
    let fits = |k: usize, l: usize, sheets: usize| estimates.fits(&trades[k], l, sheets);
    let candidates = trades.iter().enumerate().map(|(k, t)| (strips(t), k));
    match costs.cheapest(candidates, estimate, fits) {
        Some(k) => trades.swap_remove(k),
        None => chosen,
    }
}

/// What a sheet is worth in strips where the balanced economy trades them (`cut.rs`'s
/// [`Pick::Weighed`]). A judgement from the paper's Table 1: its 930-face hypar took 79 min to
/// assemble, about 1.3 min for each of the 60 strips twofold makes of it, and 16 min to cut;
/// a sheet more (its card, its handling, its share of the cutting) is priced at about 8 min
/// of assembly.
const SHEET_IN_STRIPS: usize = 6;

/// The sheets per layer no nest of the mesh's faces can go below (the area bound), and how
/// many each layer may take when strips are traded for sheets: as many as the first best
/// takes (`limit`), or a sheet more than a nest at 60 % density needs
/// ([`material::DENSITY_60`](crate::stage::material::DENSITY_60)), whichever is more.
fn sheet_bounds(
    mesh: &Mesh,
    options: &StripOptions,
    limit: [usize; 2],
) -> ([usize; 2], [usize; 2]) {
    use crate::stage::material::{DENSITY_60, sheets_needed};
    let area: f64 = mesh.face_ids().map(|f| mesh.face_area(f)).sum();
    let printable = options.printable_width * options.printable_height;
    let floor = sheets_needed(area, printable, 1.0);
    let at_60 = sheets_needed(area, printable, DENSITY_60);
    ([floor; 2], limit.map(|sheets| sheets.max(at_60 + 1)))
}

/// The balanced economy's trade of strips against sheets: a selection costs its strips plus
/// [`SHEET_IN_STRIPS`] per sheet its layers are estimated to take.
struct Costs {
    /// The first best's strips and estimated sheets per layer.
    best: (usize, [usize; 2]),
    /// Fewer sheets than this no selection takes, per layer (the area bound).
    floor: [usize; 2],
    /// The most sheets per layer a selection may take.
    cap: [usize; 2],
}

impl Costs {
    fn cost(strips: usize, sheets: [usize; 2]) -> usize {
        strips + SHEET_IN_STRIPS * (sheets[0] + sheets[1])
    }

    /// Of `candidates` (strips, id), in order of strips, the one that costs least, within the
    /// cap per layer, if it costs at least [`MIN_SAVING`] of the first best's strips less than
    /// the first best (the estimate can be a sheet off: a trade must be worth that risk).
    /// `sheets` estimates a candidate's sheets per layer, asked only whether each layer fits
    /// so many (above that it may stop counting): the cap, or fewer where more would cost too
    /// much. Candidates are estimated only while their strips and the floor could still cost
    /// less; ties go to the earlier.
    ///
    /// The estimate can put a layer of few long strips a sheet over what the nester gets (its
    /// cells are coarse and it does not compact). A candidate estimated one sheet over its cap
    /// in one layer, that would otherwise take no more sheets per layer than the first best
    /// and cost less, has that layer nested for real (`fits`: candidate, layer, sheets), and
    /// wins if it fits the cap: fewer strips on the first best's sheets. Only the first such
    /// candidate is nested ([`NESTED_CHECKS`]).
    fn cheapest(
        &self,
        candidates: impl Iterator<Item = (usize, usize)>,
        sheets: impl Fn(usize, [usize; 2]) -> [usize; 2],
        fits: impl Fn(usize, usize, usize) -> bool,
    ) -> Option<usize> {
        let margin = (MIN_SAVING * self.best.0 as f64).ceil() as usize;
        // What a candidate must cost less than.
        let mut least = (Costs::cost(self.best.0, self.best.1) + 1).saturating_sub(margin);
        let mut chosen = None;
        let mut checks = NESTED_CHECKS;
        for (strips, k) in candidates {
            if strips + SHEET_IN_STRIPS * (self.floor[0] + self.floor[1]) >= least {
                break;
            }
            // The most sheets both layers may take and still cost less than `least`.
            let budget = (least - 1 - strips) / SHEET_IN_STRIPS;
            let caps =
                [self.cap[0].min(budget - self.floor[1]), self.cap[1].min(budget - self.floor[0])];
            let mut estimate = sheets(k, caps);
            let mut within = estimate[0] <= caps[0] && estimate[1] <= caps[1];
            if let Some(l) = self.worth_nesting(strips, estimate, caps, least)
                && checks > 0
            {
                checks -= 1;
                if fits(k, l, caps[l]) {
                    estimate[l] = caps[l];
                    within = true;
                }
            }
            if within && Costs::cost(strips, estimate) < least {
                least = Costs::cost(strips, estimate);
                chosen = Some(k);
            }
        }
        chosen
    }

    /// The layer of a candidate of `strips` to nest for real ([`Costs::cheapest`]): the only
    /// one the estimate puts over its cap, by one sheet, where with a sheet fewer the candidate
    /// takes no more sheets per layer than the first best and costs less than `least`.
    fn worth_nesting(
        &self,
        strips: usize,
        estimate: [usize; 2],
        caps: [usize; 2],
        least: usize,
    ) -> Option<usize> {
        let over: Vec<usize> = (0..2).filter(|&l| estimate[l] > caps[l]).collect();
        let &[l] = over.as_slice() else { return None };
        let mut fewer = estimate;
        fewer[l] = caps[l];
        (estimate[l] == caps[l] + 1
            && (0..2).all(|m| fewer[m] <= self.best.1[m])
            && Costs::cost(strips, fewer) < least)
            .then_some(l)
    }
}

/// The candidates a trade nests for real ([`Costs::cheapest`]): each costs about a third of a
/// layer's nest, and the estimate is right more often than not (on 33 builds, four candidates
/// of three meshes qualified and one of them fit).
const NESTED_CHECKS: usize = 1;

/// The share of strips a selection must save to replace the first best on the strength of the
/// sheets' estimate ([`choose`]): the estimate can be a sheet off where a layer only just fits
/// its sheets, a risk not worth a strip or two.
const MIN_SAVING: f64 = 0.1;

/// Estimates of the sheets layers of chains take, each laid flat as one piece per strip
/// ([`nest::estimate`](crate::stage::nest::estimate)), on one mesh. Each layer's strips are
/// estimated once: a known answer serves again if it was exact (within the cap it was asked
/// with; above it the estimate may stop counting) or over a cap no lower than the one asked.
struct Estimates<'a> {
    mesh: &'a Mesh,
    dual: &'a DualGraph,
    options: &'a StripOptions,
    /// Per layer estimated: its strips, the cap asked, the answer.
    made: std::sync::Mutex<Vec<(Vec<Strip>, usize, usize)>>,
}

impl<'a> Estimates<'a> {
    fn new(mesh: &'a Mesh, dual: &'a DualGraph, options: &'a StripOptions) -> Self {
        Estimates { mesh, dual, options, made: std::sync::Mutex::new(Vec::new()) }
    }

    /// The sheets layer `l` of `sets` is estimated to take; above `cap` as soon as that is
    /// clear.
    fn sheets(&self, sets: &StripSets, l: usize, cap: usize) -> usize {
        let strips = &sets.layers[l];
        let known = self.made.lock().expect("no panics").iter().find_map(|(s, asked, got)| {
            (s == strips && (got <= asked || cap <= *asked)).then_some(*got)
        });
        if let Some(got) = known {
            return got;
        }
        let nets = self.nets(strips);
        let pieces: Vec<&[Vec<crate::geom::DVec2>]> =
            nets.iter().map(|n| n.points.as_slice()).collect();
        let got = crate::stage::nest::estimate::sheets(
            &pieces,
            self.options.printable_width,
            self.options.printable_height,
            self.options.spacing,
            cap,
        );
        self.made.lock().expect("no panics").push((strips.clone(), cap, got));
        got
    }

    /// Whether layer `l` of `sets` nests on `sheets` sheets as the nest stage may nest it
    /// ([`nest::fits_sheets`](crate::stage::nest::fits_sheets); from the mesh itself, not
    /// its offset copies).
    fn fits(&self, sets: &StripSets, l: usize, sheets: usize) -> bool {
        let nets = self.nets(&sets.layers[l]);
        let pieces: Vec<&[Vec<crate::geom::DVec2>]> =
            nets.iter().map(|n| n.points.as_slice()).collect();
        let options = crate::stage::nest::NestOptions {
            width: self.options.printable_width,
            height: self.options.printable_height,
            margin: 0.0,
            spacing: self.options.spacing,
            strategy: self.options.nesting,
        };
        crate::stage::nest::fits_sheets(&pieces, &options, sheets)
    }

    /// The strips laid flat, one piece each.
    fn nets(&self, strips: &[Strip]) -> Vec<merge::Net> {
        let mut folded = vec![false; self.dual.connections.len()];
        for c in strips.iter().flat_map(|s| &s.folds) {
            folded[c.index()] = true;
        }
        merge::nets(self.mesh, self.dual, &folded)
    }

    /// Both layers at once (each estimate is a small nest of its own).
    fn both(&self, sets: &StripSets, cap: [usize; 2]) -> [usize; 2] {
        let (a, b) = rayon::join(|| self.sheets(sets, 0, cap[0]), || self.sheets(sets, 1, cap[1]));
        [a, b]
    }
}

/// Which of several selections is the first best (on the mesh of `dual`): fewer unconnected
/// connections, then fewer strips that branch when chains were asked for, then what the
/// economy asks for: the fewest sheets their pieces are predicted to take and then the fewest
/// strips (`balanced`), the fewest sheets (`sheets`), or the fewest strips (`strips`, and
/// trees); last, the least footprint.
fn first_best(dual: &DualGraph, options: &StripOptions, results: &[StripSets]) -> Option<usize> {
    let (width, height) = fit_size(options);
    let sheet = width * height;
    let score = |s: &StripSets| {
        let branching = match options.shape {
            Shape::Chain => {
                s.layers.iter().flatten().filter(|t| !invariants::is_chain(dual, t)).count()
            }
            Shape::Tree => 0,
        };
        let strips = s.layers[0].len() + s.layers[1].len();
        let sheets: usize = s.footprint.iter().map(|&a| cut::predicted_sheets(a, sheet)).sum();
        let (first, second) = match (options.shape, options.economy) {
            (Shape::Tree, _) | (_, Economy::Strips) => (strips, 0),
            (_, Economy::Balanced) => (sheets, strips),
            (_, Economy::Sheets) => (sheets, 0),
        };
        let footprint = s.footprint[0] + s.footprint[1];
        (s.unconnected.len(), branching, first, second, footprint)
    };
    (0..results.len()).fold(None, |best, k| match best {
        Some(b)
            if score(&results[b]).partial_cmp(&score(&results[k]))
                != Some(std::cmp::Ordering::Greater) =>
        {
            Some(b)
        }
        _ => Some(k),
    })
}

/// The figures a user compares strip sets by.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Figures {
    /// Share of connections folded in at least one layer.
    pub coverage: f64,
    /// Connections folded in neither layer.
    pub unconnected: usize,
    /// Strips per layer.
    pub strips: [usize; 2],
    /// Share of strips (both layers) that are chains.
    pub chains: f64,
    /// Faces in the longest strip per layer.
    pub longest: [usize; 2],
    /// What each layer's strips take on the sheets ([`StripSets::footprint`]), mm².
    #[serde(default)]
    pub footprint: [f64; 2],
}

impl StripSets {
    /// This selection's figures.
    pub fn figures(&self, dual: &DualGraph) -> Figures {
        let connections = dual.connections.len();
        let all: Vec<&Strip> = self.layers.iter().flatten().collect();
        let chains = all.iter().filter(|s| invariants::is_chain(dual, s)).count();
        let longest = |l: usize| self.layers[l].iter().map(|s| s.faces.len()).max().unwrap_or(0);
        Figures {
            coverage: if connections == 0 {
                1.0
            } else {
                (connections - self.unconnected.len()) as f64 / connections as f64
            },
            unconnected: self.unconnected.len(),
            strips: [self.layers[0].len(), self.layers[1].len()],
            chains: if all.is_empty() { 1.0 } else { chains as f64 / all.len() as f64 },
            longest: [longest(0), longest(1)],
            footprint: self.footprint,
        }
    }
}

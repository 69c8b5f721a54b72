//! Stage 2, `strips`: the two strip sets G_A and G_B, every strip free of self-overlap and
//! fitting the sheet, by one of four algorithms ([`select`]):
//!
//! - `regular` (`regular.rs`): the zigzag rows of a grid mesh, one direction per layer (3.2.1);
//! - `cover` (`cover.rs`): two layers of chains for any mesh;
//! - `straight` (`straight.rs`): rows along the smoothest direction field (`field.rs`,
//!   `matching.rs`), so strips unfold straight;
//! - `auto`: all of those (regular only on a grid), the best kept;
//! - `paper` (here): the paper's algorithm for arbitrary topology (3.2.2), for comparison.
//!
//! Every result's chains are cut for the sheet (`cut.rs`) and their pieces joined again, end to
//! end or spliced into each other's middles, where that saves a strip and no sheet (`merge.rs`). `shape = "tree"` grows chains into
//! trees (`forests.rs` where quads need it). All of them grow strips in rigid flat patches
//! (`patch.rs`), chains in `layer.rs`.
//!
//! The paper's algorithm:
//!
//! 1. Orange peel: breadth-first levels ("rings") of mesh *vertices* from the boundary, or from
//!    a seed face's vertices on a closed part (Taubin and Rossignac); a face's ring is the lowest
//!    level of its vertices; a connection weighs 0 inside a ring and 1 across.
//! 2. G_A: Kruskal over the weight-0 connections, each union accepted only when the joined strip
//!    still unfolds without overlap and fits the sheet (the paper's "unfold and split invalid
//!    chains", done as the tree grows, so a strip is split exactly where it stops being valid).
//! 3. G_B: the same over E_C \ E_A, then each connection of E_A added back when it joins two
//!    different trees of G_B and the joined strip passes the same checks.
//! 4. Repair: a connection still folded by neither layer is offered to A, then to B, under the
//!    same rule, so strips split for the sheet lose as little coverage as possible.
//!
//! What remains folded in neither layer is reported as unconnected.

mod canonical;
mod cover;
mod cut;
mod field;
mod forests;
mod layer;
mod matching;
mod merge;
mod number;
mod patch;
mod regular;
mod straight;

use canonical::Canonical;
use cover::select_cover;

use rayon::prelude::*;

use crate::diagnostic::Diagnostic;
use crate::mesh::{FaceId, Mesh};
use crate::stage::Layer;
use crate::stage::dual::{ConnectionId, DualGraph};
use patch::{PatchRules, Patches};

/// Bump when the selection changes for the same inputs (cache keys, issue 4).
pub const VERSION: u32 = 5;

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
}

impl StripOptions {
    /// Options for a printable area and algorithm, everything else at the manifest's defaults
    /// (chains, direction `u`, no seed face).
    pub fn new(printable_width: f64, printable_height: f64, algorithm: Algorithm) -> Self {
        StripOptions {
            printable_width,
            printable_height,
            seed_face: None,
            algorithm,
            shape: Shape::Chain,
            direction: Direction::U,
            economy: Economy::Balanced,
        }
    }

    /// The piece costs chains are cut with, mm² of sheet area per piece (`None`: as few pieces
    /// as fit); each layer keeps the one whose pieces are predicted to take the fewest sheets,
    /// then the fewest pieces (`cut.rs`).
    pub fn piece_costs(&self) -> Vec<Option<f64>> {
        let area = self.printable_width * self.printable_height;
        match self.economy {
            Economy::Sheets => vec![Some(0.002 * area)],
            Economy::Balanced => vec![None, Some(0.08 * area), Some(0.03 * area)],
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
        |algorithm: Algorithm| -> Result<Option<(StripSets, Option<Diagnostic>)>, Diagnostic> {
            Ok(Some(match attempt(&copy, dual, options, algorithm)? {
                Ok(sets) => (sets, None),
                Err(_) if options.algorithm != Algorithm::Regular => return Ok(None),
                Err(why) => {
                    // Asked for by name: say why, and still give the user strips.
                    let note = Diagnostic::warning(format!(
                        "the mesh is not a regular grid ({why}); used the `cover` algorithm \
                         instead"
                    ))
                    .with_help("`algorithm = \"auto\"` makes this choice silently");
                    let sets = attempt(&copy, dual, options, Algorithm::Cover)?;
                    (sets.expect("only `regular` asks for a grid"), Some(note))
                }
            }))
        };
    // The candidates run in parallel; the first best in candidate order wins.
    let results: Vec<_> = candidates.par_iter().map(|&a| run(a)).collect();
    let mut trials = Vec::new();
    let mut kept = Vec::new();
    let mut notes = Vec::new();
    for result in results {
        let Some((sets, note)) = result? else { continue };
        notes.extend(note);
        trials.push(Trial { algorithm: sets.algorithm, figures: sets.figures(dual) });
        kept.push(sets);
    }
    let mut best = first_best(dual, options, kept).expect("cover always runs or is the fallback");
    best.warnings.extend(notes);
    best.trials = trials;
    number::number(mesh, &mut best.layers);
    debug_assert!(invariants::hold(mesh, dual, &best), "strip set invariants");
    Ok(best)
}

/// One algorithm on the canonical copy of the mesh, grown into trees where asked (the paper's
/// strips are trees already, as the paper makes them), in the mesh's own ids (`dual` is the
/// mesh's dual graph); for `regular`, `Err` says why the mesh is not a grid. `cover` gives one
/// result per peeling; the first best by `score` is kept, after growing each into trees when
/// trees were asked for (the best chains do not always grow into the best trees).
fn attempt(
    copy: &Canonical,
    dual: &DualGraph,
    options: &StripOptions,
    algorithm: Algorithm,
) -> Result<Result<StripSets, String>, Diagnostic> {
    let seed_face =
        options.seed_face.map(|f| if f.index() < dual.face_count() { copy.face(f) } else { f });
    let inner = StripOptions { seed_face, ..options.clone() };
    let (mesh, copy_dual) = (&copy.mesh, &copy.dual);
    let too_large = |e: TooLarge| e.diagnostic(copy.original(e.face), options);
    let results = match algorithm {
        Algorithm::Paper => vec![select_paper(mesh, copy_dual, &inner).map_err(too_large)?],
        Algorithm::Cover => select_cover(mesh, copy_dual, &inner).map_err(too_large)?,
        Algorithm::Straight => {
            straight::select_straight(mesh, copy_dual, &inner).map_err(too_large)?
        }
        _ => match regular::select_regular(mesh, copy_dual, &inner).map_err(too_large)? {
            Ok(sets) => vec![sets],
            Err(why) => return Ok(Err(why.describe(|f| copy.original(f)))),
        },
    };
    let rules = patch_rules(mesh, options);
    // At the fewest-strips end the joins may take more sheets; otherwise they must not.
    let hold_sheets = options.economy != Economy::Strips;
    let for_sheet = |sets, costs: &[Option<f64>]| {
        cut::for_sheet(mesh, copy_dual, sets, rules, costs, hold_sheets)
    };
    // Trees grow from the chains as they would be cut for the sheet, so they never do worse
    // than those chains; asked for to have fewer strips, they are then only measured.
    let results: Vec<StripSets> = match options.shape {
        Shape::Tree if algorithm != Algorithm::Paper => results
            .into_par_iter()
            .map(|sets| {
                grow_trees(mesh, copy_dual, &inner, for_sheet(sets, &options.piece_costs())?)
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
    // Chains cut for the sheet, every result measured.
    let results: Vec<StripSets> = results
        .into_par_iter()
        .map(|sets| for_sheet(sets, &economy_costs(options)))
        .collect::<Result<_, _>>()
        .map_err(too_large)?;
    let best = first_best(copy_dual, options, results).expect("a result");
    Ok(Ok(copy.restore(dual, best)))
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

/// The first best of several selections (on the mesh of `dual`): fewer unconnected
/// connections, then fewer strips that branch when chains were asked for, then what the
/// economy asks for: the fewest sheets their pieces are predicted to take and then the fewest
/// strips (`balanced`), the fewest sheets (`sheets`), or the fewest strips (`strips`, and
/// trees); last, the least footprint.
fn first_best(
    dual: &DualGraph,
    options: &StripOptions,
    results: Vec<StripSets>,
) -> Option<StripSets> {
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
    results.into_iter().fold(None, |best, sets| match best {
        Some(b) if score(&b).partial_cmp(&score(&sets)) != Some(std::cmp::Ordering::Greater) => {
            Some(b)
        }
        _ => Some(sets),
    })
}

/// The fewest connections any two forests can leave unfolded, by counting: each layer folds
/// at most (faces − parts) connections. Zero for triangle meshes (whose chains reach it), two
/// for a cube of six quads (Figure 7). A selection that reaches it is provably optimal.
pub fn unconnected_lower_bound(dual: &DualGraph) -> usize {
    let mut dsu = Dsu::new(dual.face_count());
    let mut parts = dual.face_count();
    for c in &dual.connections {
        if dsu.union(c.faces[0].index(), c.faces[1].index()) {
            parts -= 1;
        }
    }
    dual.connections.len().saturating_sub(2 * (dual.face_count() - parts))
}

/// The fewest connections two layers of strips can leave unfolded on a mesh, geometry aside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Optimum {
    /// That many connections.
    pub unconnected: usize,
    /// Whether it is proven: always on triangle meshes (every graph of maximum degree 3 splits
    /// into two linear forests, Akiyama, Exoo and Harary 1980), and where the two-forest union
    /// was computed in full; otherwise it is the counting bound, which may be below the optimum.
    pub proven: bool,
}

/// Connections above which [`optimum`] settles for the counting bound on meshes that are not
/// all triangles (the exact union costs a pass over the graph per unfolded connection).
const OPTIMUM_MAX_CONNECTIONS: usize = 50_000;

/// The fewest connections two forests can leave unfolded ([`Optimum`]).
pub fn optimum(dual: &DualGraph) -> Optimum {
    let bound = unconnected_lower_bound(dual);
    let subcubic = (0..dual.face_count()).all(|f| dual.connections_of(FaceId(f as u32)).len() <= 3);
    if subcubic || bound == dual.connections.len() {
        return Optimum { unconnected: bound, proven: true };
    }
    if dual.connections.len() > OPTIMUM_MAX_CONNECTIONS {
        return Optimum { unconnected: bound, proven: false };
    }
    let n = dual.connections.len();
    let mut forests = [vec![false; n], vec![false; n]];
    let proven = forests::maximise(dual, &mut forests);
    let unconnected = (0..n).filter(|&c| !forests[0][c] && !forests[1][c]).count();
    Optimum { unconnected: if proven { unconnected } else { bound }, proven }
}

/// Joins each layer's strips into trees across connections between two of its strips, in
/// connection order, wherever the joined strip still unfolds without overlap and fits. This
/// only adds folds, so coverage never drops and strips never grow in number.
///
/// Each strip is first laid flat again, fold by fold outward from one end. The sheet-fit test
/// tries the rotations of the hull's edges, so a part of a strip that fits is not always found
/// to fit; should that refuse a fold, the layer keeps its strips as they were.
///
/// Where connections stay unfolded beyond the counting bound (quadrilateral and n-gon meshes),
/// two forests that fold as many as any two can ([`forests::maximise`]) are laid flat as well,
/// and kept instead when they leave fewer unconnected (or as many in fewer strips).
fn grow_trees(
    mesh: &Mesh,
    dual: &DualGraph,
    options: &StripOptions,
    sets: StripSets,
) -> Result<StripSets, TooLarge> {
    let rules = patch_rules(mesh, options);
    let n = dual.connections.len();
    let mut folded = [vec![false; n], vec![false; n]];
    let mut layers = Vec::with_capacity(2);
    for (l, strips) in sets.layers.iter().enumerate() {
        let mut patches = singletons(mesh, dual, rules)?;
        let laid = strips.iter().all(|strip| {
            outward(dual, strip).into_iter().all(|c| {
                folded[l][c.index()] = true;
                patches.try_join(c)
            })
        });
        if laid {
            for (c, folds) in folded[l].iter_mut().enumerate() {
                if !*folds && patches.try_join(ConnectionId(c as u32)) {
                    *folds = true;
                }
            }
            layers.push(strips_of(&patches, dual, &folded[l]));
        } else {
            folded[l].fill(false);
            for c in strips.iter().flat_map(|s| &s.folds) {
                folded[l][c.index()] = true;
            }
            layers.push(strips.clone());
        }
    }
    let [a, b]: [Vec<Strip>; 2] = layers.try_into().expect("two layers");
    let grown = assemble(mesh, dual, [a, b], folded, sets.algorithm);
    if grown.unconnected.len() <= unconnected_lower_bound(dual) {
        return Ok(grown);
    }

    // The most two forests can fold, from the grown layers (disjoint: shared folds stay in A).
    let mut forests = [vec![false; n], vec![false; n]];
    for (l, strips) in grown.layers.iter().enumerate() {
        for c in strips.iter().flat_map(|s| &s.folds) {
            forests[l][c.index()] = l == 0 || !forests[0][c.index()];
        }
    }
    forests::maximise(dual, &mut forests);
    let mut patches = [singletons(mesh, dual, rules)?, singletons(mesh, dual, rules)?];
    let mut folded = [vec![false; n], vec![false; n]];
    for l in 0..2 {
        for c in forest_order(dual, &forests[l]) {
            folded[l][c.index()] = patches[l].try_join(c);
        }
    }
    // What geometry kept out, then everything else both can still fold.
    for c in (0..n as u32).map(ConnectionId) {
        if !folded[0][c.index()] && !folded[1][c.index()] {
            for l in 0..2 {
                if !folded[0][c.index()] && !folded[1][c.index()] && patches[l].try_join(c) {
                    folded[l][c.index()] = true;
                }
            }
        }
    }
    for l in 0..2 {
        for (c, folds) in folded[l].iter_mut().enumerate() {
            if !*folds && patches[l].try_join(ConnectionId(c as u32)) {
                *folds = true;
            }
        }
    }
    let optimal = finish(mesh, dual, [&patches[0], &patches[1]], folded, sets.algorithm);
    let score = |s: &StripSets| (s.unconnected.len(), s.layers[0].len() + s.layers[1].len());
    Ok(if score(&optimal) < score(&grown) { optimal } else { grown })
}

/// A forest's connections tree by tree, each breadth-first from its first face.
fn forest_order(dual: &DualGraph, forest: &[bool]) -> Vec<ConnectionId> {
    let mut seen = vec![false; dual.face_count()];
    let mut order = Vec::new();
    let mut queue = std::collections::VecDeque::new();
    for start in 0..dual.face_count() {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        queue.push_back(FaceId(start as u32));
        while let Some(f) = queue.pop_front() {
            for &c in dual.connections_of(f) {
                let g = dual.connection(c).other(f);
                if forest[c.index()] && !seen[g.index()] {
                    seen[g.index()] = true;
                    order.push(c);
                    queue.push_back(g);
                }
            }
        }
    }
    order
}

/// A strip's folds in breadth-first order from its first face of fewest folds (an end).
fn outward(dual: &DualGraph, strip: &Strip) -> Vec<ConnectionId> {
    let inside = |c: &ConnectionId| strip.folds.binary_search(c).is_ok();
    let degree = |f: FaceId| dual.connections_of(f).iter().filter(|c| inside(c)).count();
    let Some(&start) = strip.faces.iter().min_by_key(|&&f| degree(f)) else {
        return Vec::new();
    };
    let mut order = Vec::with_capacity(strip.folds.len());
    let mut seen = std::collections::BTreeSet::from([start]);
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(f) = queue.pop_front() {
        for &c in dual.connections_of(f).iter().filter(|c| inside(c)) {
            let g = dual.connection(c).other(f);
            if seen.insert(g) {
                order.push(c);
                queue.push_back(g);
            }
        }
    }
    order
}

/// The patch rules for a mesh and sheet: the printable area less the fit slack.
fn patch_rules(mesh: &Mesh, options: &StripOptions) -> PatchRules {
    let (width, height) = fit_size(options);
    PatchRules {
        width,
        height,
        // Tiny meshes (wrong units, say) keep a clearance in proportion to their faces.
        clearance: CLEARANCE_MM.min(0.05 * mesh.average_edge_length()),
        cell: collision_cell(mesh),
    }
}

/// What a strip must fit: the printable area less the fit slack, mm.
fn fit_size(options: &StripOptions) -> (f64, f64) {
    let shrink = |d: f64| d * (1.0 - FIT_SLACK) - FIT_SLACK_MM;
    (shrink(options.printable_width), shrink(options.printable_height))
}

/// A face too large for the sheet on its own: the one way selection fails.
#[derive(Clone, Copy, Debug)]
struct TooLarge {
    /// The face (of the mesh the algorithm ran on).
    face: FaceId,
    /// Its size laid flat, mm.
    size: crate::geom::DVec2,
}

impl TooLarge {
    /// The error, naming the face as `name`.
    fn diagnostic(self, name: FaceId, options: &StripOptions) -> Diagnostic {
        Diagnostic::error(format!(
            "face {} ({:.1} × {:.1} mm) does not fit the sheet's printable area ({:.1} × {:.1} mm, \
             less {:.0} % and {} mm kept for the thickness offset)",
            name.0,
            self.size.x,
            self.size.y,
            options.printable_width,
            options.printable_height,
            FIT_SLACK * 100.0,
            FIT_SLACK_MM
        ))
        .with_help("use a larger sheet, smaller margins, or a smaller `scale`")
    }
}

/// Every face its own patch, or the first face too large for the sheet.
fn singletons<'m>(
    mesh: &'m Mesh,
    dual: &'m DualGraph,
    rules: PatchRules,
) -> Result<Patches<'m>, TooLarge> {
    Patches::singletons(mesh, dual, rules).map_err(|(face, size)| TooLarge { face, size })
}

/// The paper's algorithm (3.2.2), as described at the top of this module.
fn select_paper(
    mesh: &Mesh,
    dual: &DualGraph,
    options: &StripOptions,
) -> Result<StripSets, TooLarge> {
    let rules = patch_rules(mesh, options);
    let singletons = |mesh| singletons(mesh, dual, rules);

    let rings = face_rings(mesh, dual, options.seed_face.as_slice(), true);
    let n = dual.connections.len();
    let mut folded = [vec![false; n], vec![false; n]];

    // G_A: Kruskal over the weight-0 (same ring) connections.
    let mut a = singletons(mesh)?;
    for (id, connection) in dual.connections.iter().enumerate() {
        let [f, g] = connection.faces;
        if rings[f.index()] == rings[g.index()] && a.try_join(ConnectionId(id as u32)) {
            folded[0][id] = true;
        }
    }

    // G_B: E_C \ E_A, then E_A added back one by one.
    let mut b = singletons(mesh)?;
    let [in_a, in_b] = &mut folded;
    for pass_folded_in_a in [false, true] {
        for (id, (&a_folds, b_folds)) in in_a.iter().zip(in_b.iter_mut()).enumerate() {
            if a_folds == pass_folded_in_a && b.try_join(ConnectionId(id as u32)) {
                *b_folds = true;
            }
        }
    }

    // Repair: what neither layer folds, offered to A, then to B.
    for (id, (a_folds, b_folds)) in in_a.iter_mut().zip(in_b.iter_mut()).enumerate() {
        if !*a_folds && !*b_folds {
            let c = ConnectionId(id as u32);
            if a.try_join(c) {
                *a_folds = true;
            } else if b.try_join(c) {
                *b_folds = true;
            }
        }
    }

    Ok(finish(mesh, dual, [&a, &b], folded, Algorithm::Paper))
}

/// The strip sets from both layers' patches and folds, with the unconnected connections and
/// their warning.
fn finish(
    mesh: &Mesh,
    dual: &DualGraph,
    [a, b]: [&Patches<'_>; 2],
    folded: [Vec<bool>; 2],
    algorithm: Algorithm,
) -> StripSets {
    let layers = [strips_of(a, dual, &folded[0]), strips_of(b, dual, &folded[1])];
    assemble(mesh, dual, layers, folded, algorithm)
}

/// The strip sets from both layers' strips and folds, with the unconnected connections and
/// their warning.
fn assemble(
    mesh: &Mesh,
    dual: &DualGraph,
    layers: [Vec<Strip>; 2],
    folded: [Vec<bool>; 2],
    algorithm: Algorithm,
) -> StripSets {
    let n = dual.connections.len();
    let unconnected: Vec<ConnectionId> = (0..n)
        .filter(|&id| !folded[0][id] && !folded[1][id])
        .map(|id| ConnectionId(id as u32))
        .collect();
    let mut warnings = Vec::new();
    if !unconnected.is_empty() {
        warnings.push(
            Diagnostic::warning(format!(
                "{} of {} connections are folded in neither layer; glue them by hand",
                unconnected.len(),
                n
            ))
            .with_help("the assembly sheet marks them; a larger sheet can help"),
        );
    }
    let sets = StripSets {
        layers,
        unconnected,
        warnings,
        algorithm,
        trials: Vec::new(),
        footprint: [0.0; 2],
    };
    debug_assert!(invariants::hold(mesh, dual, &sets), "strip set invariants");
    sets
}

/// The broad-phase grid cell: twice the mean edge, but coarse enough that the largest face
/// covers at most 16 × 16 cells (a mesh mixing huge and tiny faces would otherwise fill
/// memory with grid entries).
fn collision_cell(mesh: &Mesh) -> f64 {
    let largest = mesh
        .face_ids()
        .map(|f| {
            let points = mesh.face(f).iter().map(|&v| mesh.position(v));
            let (lo, hi) = points.fold(
                (
                    crate::geom::DVec3::splat(f64::INFINITY),
                    crate::geom::DVec3::splat(f64::NEG_INFINITY),
                ),
                |(lo, hi), p| (lo.min(p), hi.max(p)),
            );
            (hi - lo).max_element()
        })
        .fold(0.0, f64::max);
    (2.0 * mesh.average_edge_length()).max(largest / 16.0).max(1e-3)
}

fn strips_of(patches: &Patches<'_>, dual: &DualGraph, folded: &[bool]) -> Vec<Strip> {
    let groups = patches.groups();
    let mut index_of_owner = std::collections::BTreeMap::new();
    for (k, group) in groups.iter().enumerate() {
        index_of_owner.insert(patches.owner(group[0]), k);
    }
    let mut strips: Vec<Strip> =
        groups.into_iter().map(|faces| Strip { faces, folds: Vec::new() }).collect();
    for (id, connection) in dual.connections.iter().enumerate() {
        if folded[id] {
            let k = index_of_owner[&patches.owner(connection.faces[0])];
            strips[k].folds.push(ConnectionId(id as u32));
        }
    }
    strips
}

/// The strips a set of folds makes: its connected components, ordered by their smallest face.
fn strips_of_folds(mesh: &Mesh, dual: &DualGraph, folded: &[bool]) -> Vec<Strip> {
    let faces = mesh.face_count();
    let mut dsu = Dsu::new(faces);
    for (id, c) in dual.connections.iter().enumerate() {
        if folded[id] {
            dsu.union(c.faces[0].index(), c.faces[1].index());
        }
    }
    let mut index_of_root = vec![usize::MAX; faces];
    let mut strips: Vec<Strip> = Vec::new();
    for f in 0..faces {
        let root = dsu.find(f);
        if index_of_root[root] == usize::MAX {
            index_of_root[root] = strips.len();
            strips.push(Strip { faces: Vec::new(), folds: Vec::new() });
        }
        strips[index_of_root[root]].faces.push(FaceId(f as u32));
    }
    for (id, c) in dual.connections.iter().enumerate() {
        if folded[id] {
            let k = index_of_root[dsu.find(c.faces[0].index())];
            strips[k].folds.push(ConnectionId(id as u32));
        }
    }
    strips
}

/// Orange-peel rings: per face, the lowest breadth-first level of its vertices, counted from the
/// boundary vertices of its part (when `from_boundary`), or from a seed face's vertices when the
/// part is closed or `from_boundary` is off: the first of `seeds` in the part, else its first
/// face.
fn face_rings(mesh: &Mesh, dual: &DualGraph, seeds: &[FaceId], from_boundary: bool) -> Vec<u32> {
    let nv = mesh.vertex_count();
    // Vertex adjacency (CSR) from face edges.
    let mut pairs: Vec<(u32, u32)> = Vec::new();
    for f in mesh.face_ids() {
        let face = mesh.face(f);
        for (i, &a) in face.iter().enumerate() {
            let b = face[(i + 1) % face.len()];
            pairs.push((a.0, b.0));
            pairs.push((b.0, a.0));
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let mut start = vec![0usize; nv + 1];
    for &(a, _) in &pairs {
        start[a as usize + 1] += 1;
    }
    for k in 0..nv {
        start[k + 1] += start[k];
    }

    // Parts: faces joined by connections.
    let mut part = Dsu::new(mesh.face_count());
    for c in &dual.connections {
        part.union(c.faces[0].index(), c.faces[1].index());
    }
    let mut level = vec![u32::MAX; nv];
    let mut queue = std::collections::VecDeque::new();
    let mut part_has_boundary = vec![false; mesh.face_count()];
    for f in mesh.face_ids() {
        let face = mesh.face(f);
        for (i, &a) in face.iter().enumerate() {
            let b = face[(i + 1) % face.len()];
            let interior = dual.connections_of(f).iter().any(|&c| {
                let e = dual.connection(c).edge;
                (e[0] == a && e[1] == b) || (e[0] == b && e[1] == a)
            });
            if !interior && from_boundary {
                part_has_boundary[part.find(f.index())] = true;
                for v in [a, b] {
                    if level[v.index()] == u32::MAX {
                        level[v.index()] = 0;
                        queue.push_back(v.0);
                    }
                }
            }
        }
    }
    // Closed parts: seed at the chosen face if it lies in the part, else the part's first face.
    let mut seeded = vec![false; mesh.face_count()];
    let chosen = seeds.iter().copied().filter(|f| f.index() < mesh.face_count());
    let mut seeds: Vec<FaceId> = chosen.collect();
    seeds.extend(mesh.face_ids());
    for f in seeds {
        let root = part.find(f.index());
        if part_has_boundary[root] || seeded[root] {
            continue;
        }
        seeded[root] = true;
        for &v in mesh.face(f) {
            if level[v.index()] == u32::MAX {
                level[v.index()] = 0;
                queue.push_back(v.0);
            }
        }
    }
    while let Some(v) = queue.pop_front() {
        let next = level[v as usize] + 1;
        for &(_, w) in &pairs[start[v as usize]..start[v as usize + 1]] {
            if level[w as usize] == u32::MAX {
                level[w as usize] = next;
                queue.push_back(w);
            }
        }
    }
    mesh.face_ids()
        .map(|f| mesh.face(f).iter().map(|v| level[v.index()]).min().unwrap_or(0))
        .collect()
}

/// Union–find over indices.
pub(crate) struct Dsu {
    parent: Vec<usize>,
}

impl Dsu {
    pub(crate) fn new(n: usize) -> Self {
        Dsu { parent: (0..n).collect() }
    }

    pub(crate) fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    /// Returns false when `a` and `b` were already joined.
    pub(crate) fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        self.parent[ra.max(rb)] = ra.min(rb);
        true
    }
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

/// The strip sets' invariants, as named predicates (also used by the tests).
pub mod invariants {
    use super::*;

    /// Every face lies in exactly one strip of each layer.
    pub fn every_face_in_one_strip(mesh: &Mesh, sets: &StripSets) -> bool {
        sets.layers.iter().all(|strips| {
            let mut seen = vec![0u32; mesh.face_count()];
            for s in strips {
                for f in &s.faces {
                    seen[f.index()] += 1;
                }
            }
            seen.iter().all(|&k| k == 1)
        })
    }

    /// Each strip's folds form a spanning tree of its faces.
    pub fn strips_are_trees(mesh: &Mesh, dual: &DualGraph, sets: &StripSets) -> bool {
        // Strips of one layer share no faces, so one union-find per layer serves them all.
        sets.layers.iter().all(|strips| {
            let mut dsu = Dsu::new(mesh.face_count());
            strips.iter().all(|s| {
                let inside = |f: FaceId| s.faces.binary_search(&f).is_ok();
                s.folds.len() + 1 == s.faces.len()
                    && s.folds.iter().all(|&c| {
                        let [f, g] = dual.connection(c).faces;
                        inside(f) && inside(g) && dsu.union(f.index(), g.index())
                    })
            })
        })
    }

    /// Every connection is folded in a layer or reported unconnected, never both.
    pub fn coverage_is_accounted(dual: &DualGraph, sets: &StripSets) -> bool {
        let mut state = vec![0u8; dual.connections.len()];
        for s in sets.layers.iter().flatten() {
            for c in &s.folds {
                state[c.index()] |= 1;
            }
        }
        sets.unconnected.iter().all(|c| state[c.index()] == 0)
            && state.iter().enumerate().all(|(id, &s)| {
                s != 0 || sets.unconnected.binary_search(&ConnectionId(id as u32)).is_ok()
            })
    }

    /// Whether a strip is a chain: no face has more than two folded neighbours in it.
    pub fn is_chain(dual: &DualGraph, strip: &Strip) -> bool {
        let mut degree = std::collections::BTreeMap::new();
        for &c in &strip.folds {
            for f in dual.connection(c).faces {
                *degree.entry(f).or_insert(0u32) += 1;
            }
        }
        degree.values().all(|&d| d <= 2)
    }

    /// Every strip of both layers is a chain (the `cover` algorithm's promise; the paper's
    /// strips are trees).
    pub fn strips_are_chains(dual: &DualGraph, sets: &StripSets) -> bool {
        sets.layers.iter().flatten().all(|s| is_chain(dual, s))
    }

    /// All of the above but chains, which only the `cover` algorithm promises.
    pub fn hold(mesh: &Mesh, dual: &DualGraph, sets: &StripSets) -> bool {
        every_face_in_one_strip(mesh, sets)
            && strips_are_trees(mesh, dual, sets)
            && coverage_is_accounted(dual, sets)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::stage::dual::dual_graph;

    fn run(shape: &shapes::Shape, algorithm: Algorithm, shape_of_strips: Shape) -> StripSets {
        run_for(shape, algorithm, shape_of_strips, Economy::Balanced)
    }

    fn run_for(
        shape: &shapes::Shape,
        algorithm: Algorithm,
        shape_of_strips: Shape,
        economy: Economy,
    ) -> StripSets {
        let mesh = shape.to_mesh();
        let dual = dual_graph(&mesh);
        let mut options = StripOptions::new(410.0, 287.0, algorithm);
        options.shape = shape_of_strips;
        options.economy = economy;
        let sets = select(&mesh, &dual, &options).expect("selects");
        assert!(invariants::hold(&mesh, &dual, &sets));
        sets
    }

    fn total(sets: &StripSets) -> usize {
        sets.layers[0].len() + sets.layers[1].len()
    }

    #[test]
    fn trees_take_fewer_strips_than_the_paper_on_closed_meshes() {
        for (name, shape) in [
            ("icosphere 1280", shapes::icosphere(3, 80.0)),
            ("torus", shapes::torus(48, 16, 90.0, 30.0)),
            ("jittered sphere", shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 2)),
        ] {
            let paper = run(&shape, Algorithm::Paper, Shape::Chain);
            let trees = run(&shape, Algorithm::Auto, Shape::Tree);
            // Chains cut only to fit the sheet, as the trees are grown from.
            let chains = run_for(&shape, Algorithm::Auto, Shape::Chain, Economy::Strips);
            assert!(trees.unconnected.is_empty(), "{name}");
            assert!(
                total(&trees) < total(&paper),
                "{name}: {} vs {}",
                total(&trees),
                total(&paper)
            );
            // Trees only add folds to the chains they grow from.
            assert!(total(&trees) <= total(&chains), "{name}");
        }
    }

    #[test]
    fn trees_fold_more_of_a_quad_mesh_than_chains() {
        // Chains fold at most four of a quad's connections in both layers together; two forests
        // can fold all but two of a closed quad mesh's (the bound), geometry permitting.
        // Measured: 16 unconnected against the chains' 22 (13 against 28 on the file's order of
        // faces, before selection ran on the canonical order; issue 4).
        let shape = shapes::quad_sphere(8, 200.0);
        let chains = run(&shape, Algorithm::Auto, Shape::Chain);
        let trees = run(&shape, Algorithm::Auto, Shape::Tree);
        assert!(
            trees.unconnected.len() <= 16 && trees.unconnected.len() < chains.unconnected.len(),
            "{} against {}",
            trees.unconnected.len(),
            chains.unconnected.len()
        );
        assert!(total(&trees) < total(&chains));
    }

    #[test]
    fn the_paper_algorithm_ignores_the_shape() {
        let shape = shapes::icosphere(2, 60.0);
        assert_eq!(
            run(&shape, Algorithm::Paper, Shape::Tree).layers,
            run(&shape, Algorithm::Paper, Shape::Chain).layers
        );
    }

    #[test]
    fn auto_reports_every_candidate_and_keeps_the_best() {
        let sets = run(&shapes::hypar_triangular(10), Algorithm::Auto, Shape::Chain);
        let tried: Vec<Algorithm> = sets.trials.iter().map(|t| t.algorithm).collect();
        assert_eq!(tried, [Algorithm::Regular, Algorithm::Cover, Algorithm::Straight]);
        let chosen = sets.trials.iter().find(|t| t.algorithm == sets.algorithm).expect("chosen");
        let options = StripOptions::new(410.0, 287.0, Algorithm::Auto);
        let (width, height) = fit_size(&options);
        let sheet = width * height;
        for t in &sets.trials {
            let key = |f: &Figures| {
                let sheets: usize =
                    f.footprint.iter().map(|&a| cut::predicted_sheets(a, sheet)).sum();
                (f.unconnected, sheets, f.strips[0] + f.strips[1])
            };
            assert!(key(&chosen.figures) <= key(&t.figures), "{:?}", sets.trials);
        }
        // Not a grid: regular is not among them.
        let sets = run(&shapes::icosphere(2, 60.0), Algorithm::Auto, Shape::Chain);
        let tried: Vec<Algorithm> = sets.trials.iter().map(|t| t.algorithm).collect();
        assert_eq!(tried, [Algorithm::Cover, Algorithm::Straight]);
    }

    #[test]
    fn the_lower_bound_counts_what_two_forests_can_fold() {
        let bound = |shape: shapes::Shape| unconnected_lower_bound(&dual_graph(&shape.to_mesh()));
        // 12 connections, 6 faces: each layer folds at most 5 (Figure 7).
        assert_eq!(bound(shapes::cube(40.0)), 2);
        assert_eq!(bound(shapes::icosphere(2, 60.0)), 0);
        assert_eq!(bound(shapes::quad_grid(5, 4, 10.0)), 0);
        // A torus of quads: 2 connections per face, 2 (faces − 1) foldable.
        let torus_quads = {
            let t = shapes::torus(8, 6, 50.0, 20.0);
            // Merge each pair of triangles (a, b, c), (a, c, d) back into its quad.
            let faces =
                t.faces.chunks(2).map(|p| vec![p[0][0], p[0][1], p[0][2], p[1][2]]).collect();
            shapes::Shape { vertices: t.vertices, faces }
        };
        assert_eq!(bound(torus_quads.clone()), 2);
        // The union of two forests proves these exactly.
        let exact = |shape: shapes::Shape| optimum(&dual_graph(&shape.to_mesh()));
        assert_eq!(exact(shapes::cube(40.0)), Optimum { unconnected: 2, proven: true });
        assert_eq!(exact(torus_quads), Optimum { unconnected: 2, proven: true });
        assert_eq!(exact(shapes::icosphere(2, 60.0)), Optimum { unconnected: 0, proven: true });
    }
}

//! The true-shape nester: each net's outline, grown by half the spacing, nested on sheets with
//! jagua-rs's collision detection engine; a constructive bottom-left fill, sheet by sheet.
//!
//! - **Shapes.** Every orientation of a net is its own jagua item, turned here in f64 by an
//!   exact [`Rotation`] (jagua turns items with the platform's `sin`/`cos`, which are not the
//!   same on every machine); jagua only translates. The item is the outline of
//!   [`outline::grown_outline`], grown by `spacing / 2 + CLEARANCE`; the container is the
//!   printable area grown by `spacing / 2`. Non-overlapping items then keep their nets
//!   `spacing + 2 CLEARANCE` apart and inside the margins, with `CLEARANCE` to spare for jagua's
//!   f32 arithmetic.
//! - **Exact check.** jagua's answer is a search heuristic, not the proof: every placement is
//!   rechecked on the net's own faces, moved in f64 exactly as they will be written, with the
//!   exact predicates of [`super::invariants`], and rejected if it fails.
//! - **Search.** Parts by decreasing area; each sheet is filled from the parts left, each part
//!   in its best position over its orientations. Candidate positions come from a raster of the
//!   sheet's free cells ([`super::raster`]): for every orientation, the free position with the
//!   least top + lean × right edge (attempts cycle through leans for rows, columns and between),
//!   over the whole sheet, holes between pieces included; the collision engine then slides it down and
//!   left as far as it goes. The part that opens a sheet tries each of its orientations with a
//!   short look-ahead fill of the next few parts and keeps the one that fills most (the first
//!   orientation alone when its fill holds every one of those parts: none can hold more).
//! - **Improvement.** After the constructive fill, while the nest takes more sheets than the
//!   area bound, the least filled sheet is emptied: each of its pieces (largest first) moves onto
//!   another sheet (emptier sheets first), directly or into the room a smaller piece of that
//!   sheet leaves when it moves on; what cannot move is nested afresh together with another
//!   sheet's pieces on one sheet (given up at the first piece that does not go on: only a
//!   sheet that holds them all is kept). Every move is a search of the same kind, so it is
//!   checked like any placement; a budget of searches per part bounds the work. A sheet
//!   remembers the parts its raster had no room for: they are not searched there again until a
//!   piece comes off, and then only at positions that meet the rows that piece freed (the
//!   answer is the same).
//! - **Effort.** `effort` whole nests are made, the first in order of decreasing area and the
//!   others in orders perturbed by the seed; the one with fewest sheets (then the most compact)
//!   wins; a nest at the area bound ends the search. The first nest is made alone, the others
//!   two at a time. Work depends on `effort` only, never on the clock, and nests run in
//!   parallel with their results picked by index, so the outcome is the same on every machine
//!   and thread count.

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use jagua_rs::collision_detection::hazards::filter::NoFilter;
use jagua_rs::collision_detection::hazards::{Hazard, HazardEntity};
use jagua_rs::collision_detection::{CDEConfig, CDEngine};
use jagua_rs::geometry::Transformation;
use jagua_rs::geometry::fail_fast::SPSurrogateConfig;
use jagua_rs::geometry::geo_enums::GeoPosition;
use jagua_rs::geometry::geo_traits::{Transformable, TransformableFrom};
use jagua_rs::geometry::primitives::{Point, Rect, SPolygon};
use rayon::prelude::*;

use super::invariants::{PlacedFace, faces_apart, inside};
use super::raster::{Cells, FreeSpace, Grid};
use super::{NestItem, NestOptions, Placement, SheetPlan, outline, shelf};
use crate::geom::{Bounds, DVec2, Rotation, convex_hull, signed_area, smallest_rectangle};

/// Extra growth of every outline beyond half the spacing, mm: room for jagua's f32 rounding
/// (about 1e-4 mm on a metre-wide sheet) and its removal of very short edges.
const CLEARANCE: f64 = 0.05;

/// Directions scanned for a net that fits the sheet in none of its regular orientations.
const SCAN_STEPS: u32 = 720;

/// Raster cells a scanned direction leaves free across the sheet, where it can.
const ROOM_CELLS: f64 = 4.0;

/// What a grown outline leaves free of the container in each direction at least, mm: room for
/// the f32 rounding of its points (about 1e-4 mm on a metre-wide sheet).
const F32_SPARE: f64 = 1e-3;

/// Smallest side of the raster's cells, mm: fine enough to find the gaps a spacing leaves
/// between grown outlines.
const CELL: f64 = 0.5;

/// Most cells along the container's longer side: larger sheets get larger cells, so a
/// search costs about the same on any sheet.
const CELLS_ALONG: f64 = 820.0;

/// A slide stops when it knows the free distance to this, mm.
const SLIDE_PRECISION: f32 = 0.02;

/// Furthest one slide of a compaction goes, mm: the raster's position is already close to the
/// pieces below and left of it.
const SLIDE_REACH: f32 = 4.0;

/// Most down-and-left rounds of one candidate's compaction.
const COMPACTION_ROUNDS: usize = 8;

/// Attempts made at once (in parallel) after the first, which runs alone, before the search
/// checks for the area bound: a constant, so the outcome does not depend on the number of
/// threads. (The first alone: most nests of a sheet or two meet the bound at once, and a
/// second attempt beside it could only make the sheets more compact, at twice the work.)
const ATTEMPTS_AT_ONCE: usize = 2;

/// Searches the emptying of sheets may spend per part, in each attempt.
const RELOCATIONS: usize = 2;

/// Parts the look-ahead fill of a new sheet tries, after the part that opens it.
const LOOKAHEAD: usize = 8;

/// What a hazard on a sheet is: the outside of the container, or a piece placed on it (by a
/// number unique on its sheet).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum SheetHazard {
    Outside,
    Piece(usize),
}

impl HazardEntity for SheetHazard {
    fn scope(&self) -> GeoPosition {
        match self {
            SheetHazard::Outside => GeoPosition::Exterior,
            SheetHazard::Piece(_) => GeoPosition::Interior,
        }
    }
}

/// A net in one orientation.
struct Orientation {
    /// Net coordinates to the turned frame.
    rotation: Rotation,
    /// The grown outline in the turned frame, moved by `shift` to be centred on the origin
    /// (where f32 is finest).
    outline: Vec<Point>,
    /// Its bounds.
    bounds: Rect,
    /// Turned frame to the outline's: a point q of the turned net is at q + shift.
    shift: DVec2,
    /// The cells the outline touches on a grid whose origin is its bottom-left corner.
    cells: Cells,
    /// A point inside the outline (a face's centroid: the outline holds every face, grown),
    /// which jagua takes for its containment tests instead of searching for one.
    inside: Point,
    /// The outline as a jagua shape (or its hull, if jagua rejects it), made when first asked
    /// for: most orientations are only ever tried on the raster.
    shape: OnceLock<Option<Arc<SPolygon>>>,
}

impl Orientation {
    fn shape(&self) -> Option<&Arc<SPolygon>> {
        self.shape
            .get_or_init(|| {
                let shape = |points| SPolygon::with_interior(points, self.inside);
                let hull = || {
                    let points: Vec<DVec2> = self.outline.iter().map(|p| point(*p)).collect();
                    let hull = convex_hull(&points);
                    shape(hull.iter().map(|p| Point(p.x as f32, p.y as f32)).collect())
                };
                shape(self.outline.clone()).or_else(|_| hull()).ok().map(Arc::new)
            })
            .as_ref()
    }
}

/// A jagua point in f64 (exactly).
fn point(p: Point) -> DVec2 {
    DVec2::new(p.0.into(), p.1.into())
}

/// A net ready to nest.
struct Part {
    /// Face area, mm².
    area: f64,
    /// Its orientations, at least one.
    orientations: Vec<Orientation>,
}

/// What a placed piece occupies, shared between copies of its sheet.
struct Footprint {
    /// Its faces in sheet coordinates, for the exact check.
    faces: Vec<PlacedFace>,
    /// Their bounds.
    bounds: Bounds,
    /// Its shape where jagua sees it.
    shape: Arc<SPolygon>,
    /// The cells the shape touches on the sheet's grid.
    cells: Cells,
}

/// A piece on a sheet being filled.
#[derive(Clone)]
struct Placed {
    part: usize,
    placement: Placement,
    /// Its hazard's number.
    hazard: usize,
    footprint: Arc<Footprint>,
}

/// One sheet being filled.
#[derive(Clone)]
struct SheetState {
    engine: CDEngine<SheetHazard>,
    pieces: Vec<Placed>,
    /// Face area placed, mm².
    area: f64,
    /// The cells left free.
    free: FreeSpace,
    /// The next hazard's number.
    hazards: usize,
    /// Which state of the free cells this is: a new number whenever a piece is taken off (the
    /// free cells grow); placing pieces (they shrink) keeps it.
    generation: u32,
    /// The next new generation's number.
    generations: u32,
    /// Per part, the generation in which the raster found no room for it in any orientation
    /// (`u32::MAX`: none known). Free cells only shrink within a generation, so a part with no
    /// room stays without: it is not searched again.
    no_room: Vec<u32>,
    /// The generation before the last piece was taken off, and the rows that piece freed: a
    /// part with no room then can have room now only where it meets those rows.
    freed: Option<(u32, Range<i32>)>,
}

impl SheetState {
    fn plan(&self) -> SheetPlan {
        self.pieces.iter().map(|p| (p.part, p.placement)).collect()
    }

    fn holds(&self, part: usize) -> bool {
        self.pieces.iter().any(|p| p.part == part)
    }

    /// Where the raster may have room for `part`: nowhere (`None`), only where it meets some
    /// rows, or anywhere.
    fn room_for(&self, part: usize) -> Option<Range<i32>> {
        let anywhere = 0..self.free.rows();
        match self.no_room.get(part) {
            Some(&g) if g == self.generation => None,
            Some(&g) => match &self.freed {
                Some((before, rows)) if *before == g => Some(rows.clone()),
                _ => Some(anywhere),
            },
            None => Some(anywhere),
        }
    }

    /// Notes that the raster has no room for `part` as the sheet is.
    fn full_for(&mut self, part: usize) {
        if self.no_room.len() <= part {
            self.no_room.resize(part + 1, u32::MAX);
        }
        self.no_room[part] = self.generation;
    }

    /// Its free cells have grown in `rows` (a piece was taken off): what had no room may have
    /// some there now.
    fn grown(&mut self, rows: Range<i32>) {
        self.freed = Some((self.generation, rows));
        self.generation = self.generations;
        self.generations += 1;
    }
}

/// A position found for a part.
#[derive(Clone, Copy)]
struct Candidate {
    orientation: usize,
    translation: (f32, f32),
}

/// One whole nest's choices.
struct Attempt {
    number: u32,
    /// Pieces on the sheets this attempt's constructive pass has closed so far.
    placed: AtomicUsize,
    /// How much a position's right edge counts against it, per mm of its top edge.
    lean: f32,
    /// Whether the order of decreasing area is perturbed.
    shuffled: bool,
}

/// The leans attempts cycle through: bottom first (rows), left first (columns), and between.
const LEANS: [f32; 3] = [1e-3, 10.0, 0.1];

impl Attempt {
    fn new(number: u32) -> Attempt {
        let cycle = number as usize;
        Attempt {
            number,
            placed: AtomicUsize::new(0),
            lean: LEANS[cycle % LEANS.len()],
            shuffled: cycle >= LEANS.len(),
        }
    }
}

/// The nest of one layer's nets, shared by every search.
struct Nester<'a> {
    items: &'a [&'a NestItem<'a>],
    parts: Vec<Part>,
    /// The collision engine of an empty sheet: the container's outside its only hazard.
    empty: CDEngine<SheetHazard>,
    /// The container: the printable area grown by half the spacing, origin at its bottom-left
    /// corner's inner side (printable coordinates, y up).
    room: Rect,
    /// The raster over the container that proposes positions.
    grid: Grid,
    /// The sheets that end the search: the area bound (no nest of these parts takes fewer),
    /// or more when fewer are not asked for ([`Attempts`]).
    goal: usize,
    /// The sheets a constructive fill may open before the attempt gives up.
    most: usize,
    options: &'a NestOptions,
    /// Told the pieces an attempt's constructive pass has placed, as it places them.
    report: &'a (dyn Fn(usize) + Sync),
}

/// Whether a fill's placements count as pieces placed (the constructive pass) or are trials
/// and improvements.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Tally {
    Counted,
    Uncounted,
}

/// Which sheets a fill is for: any (the parts that do not fit are left for later sheets), or
/// only one that holds every part (the fill gives up at the first part that does not fit).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Need {
    Any,
    All,
}

impl Need {
    /// Whether a sheet is kept, `whole` if it holds every part it was filled from.
    fn keeps(self, whole: bool) -> bool {
        whole || self == Need::Any
    }
}

/// Nests one layer's nets; one plan per sheet. A net that cannot be nested (too tight a fit for
/// its grown outline, or an outline jagua rejects) takes a sheet of its own, placed as the
/// shelves place it; `None` when even the shelves cannot place it.
pub(super) fn pack(
    items: &[&NestItem<'_>],
    options: &NestOptions,
    report: &(dyn Fn(usize) + Sync),
) -> Option<Vec<SheetPlan>> {
    let attempts = Attempts { numbers: 0..options.strategy.effort.max(1), enough: None };
    pack_trying(items, options, report, attempts)
}

/// Which whole nests [`pack_trying`] makes: those numbered `numbers` (see [`Attempt::new`]),
/// until one takes the area bound, or, if `enough` is asked, at most that many sheets: then a
/// nest also stops improving there, and gives up (`None`) where its constructive fill opens
/// two sheets more (emptying a sheet rarely gives back more than one).
pub(super) struct Attempts {
    pub numbers: Range<u32>,
    pub enough: Option<usize>,
}

/// [`pack`] by the attempts asked for.
pub(super) fn pack_trying(
    items: &[&NestItem<'_>],
    options: &NestOptions,
    report: &(dyn Fn(usize) + Sync),
    attempts: Attempts,
) -> Option<Vec<SheetPlan>> {
    if items.is_empty() {
        return Some(Vec::new());
    }
    let printable = options.printable();
    let (room, empty, grid) = frame(options)?;
    let prepared: Vec<Option<Part>> =
        items.par_iter().map(|item| prepare(item, options, room, grid.cell)).collect();
    // A net that cannot be nested goes on a sheet of its own, as the shelves place it; the
    // others nest (one such net no longer sends the whole layer to the shelves).
    let (mut kept, mut parts, mut alone) = (Vec::new(), Vec::new(), Vec::new());
    for (k, part) in prepared.into_iter().enumerate() {
        match part {
            Some(part) => {
                kept.push(k);
                parts.push(part);
            }
            None => alone.push(k),
        }
    }
    let mut lone_sheets: Vec<SheetPlan> = Vec::new();
    for &k in &alone {
        for plan in shelf::pack(&[items[k]], options).ok()? {
            lone_sheets.push(plan.into_iter().map(|(_, placement)| (k, placement)).collect());
        }
    }
    if parts.is_empty() {
        return Some(lone_sheets);
    }
    let kept_items: Vec<&NestItem<'_>> = kept.iter().map(|&k| items[k]).collect();
    let area: f64 = parts.iter().map(|p| p.area).sum();
    let bound = (area / (printable.x * printable.y)).ceil() as usize;
    let Attempts { numbers: asked, enough } = attempts;
    // Sheets enough for the nested parts, beside the lone nets'.
    let enough = enough.map(|e| e.saturating_sub(lone_sheets.len()));
    let goal = enough.unwrap_or(0).max(bound);
    let most = enough.map_or(usize::MAX, |e| e + 1);
    let nester =
        Nester { items: &kept_items, parts, empty, room, grid, goal, most, options, report };

    // The first attempt runs alone, then the others a few at a time, in parallel; a nest at
    // the area bound (or with the sheets enough asked) ends the search, as no later one can
    // take fewer sheets. Fewest sheets, then the smallest total of the sheets' used bounding
    // boxes win; ties go to the earlier attempt.
    let mut best: Option<(usize, f64, Vec<SheetState>)> = None;
    let mut first = asked.start;
    while first < asked.end {
        let at_once = if first == 0 { 1 } else { ATTEMPTS_AT_ONCE as u32 };
        let numbers = first..(first + at_once).min(asked.end);
        first = numbers.end;
        let nests: Vec<Option<Vec<SheetState>>> =
            numbers.into_par_iter().map(|number| nester.nest(&Attempt::new(number))).collect();
        for sheets in nests.into_iter().flatten() {
            let (count, used) = (sheets.len(), used_area(&sheets));
            if best.as_ref().is_none_or(|b| count < b.0 || (count == b.0 && used < b.1)) {
                best = Some((count, used, sheets));
            }
        }
        if best.as_ref().is_some_and(|b| b.0 <= nester.goal) {
            break;
        }
    }
    let mut plans: Vec<SheetPlan> = best?
        .2
        .iter()
        .map(|sheet| sheet.plan().into_iter().map(|(k, placement)| (kept[k], placement)).collect())
        .collect();
    plans.extend(lone_sheets);
    Some(plans)
}

/// The container of `options`' sheet (the printable area grown by half the spacing), the
/// collision engine of an empty sheet, and the raster over the container.
fn frame(options: &NestOptions) -> Option<(Rect, CDEngine<SheetHazard>, Grid)> {
    let printable = options.printable();
    let half = options.spacing / 2.0;
    let room = Rect::try_new(
        -half as f32,
        -half as f32,
        (printable.x + half) as f32,
        (printable.y + half) as f32,
    )
    .ok()?;
    let container = Arc::new(SPolygon::try_from(room).ok()?);
    // No fail-fast surrogates: building their poles costs more than they save here.
    let config = CDEConfig { item_surrogate_config: SPSurrogateConfig::none() };
    let empty = CDEngine::new(
        room.inflate_to_square(),
        vec![Hazard::new(SheetHazard::Outside, container)],
        config,
    );
    let corner = |x: f32, y: f32| DVec2::new(x.into(), y.into());
    let longest = (room.x_max - room.x_min).max(room.y_max - room.y_min);
    let cell = (f64::from(longest) / CELLS_ALONG).max(CELL);
    let grid = Grid::new(corner(room.x_min, room.y_min), corner(room.x_max, room.y_max), cell);
    Some((room, empty, grid))
}

/// Sum over sheets of the area of the bounding box of the shapes on it.
fn used_area(sheets: &[SheetState]) -> f64 {
    sheets
        .iter()
        .map(|s| {
            let b = Bounds::of(s.pieces.iter().flat_map(|p| {
                let r = p.footprint.shape.bbox();
                [
                    DVec2::new(r.x_min.into(), r.y_min.into()),
                    DVec2::new(r.x_max.into(), r.y_max.into()),
                ]
            }));
            b.size().x * b.size().y
        })
        .sum()
}

/// A net's orientations as jagua shapes, those whose grown outline fits the container; `None`
/// when none does. The outline is grown once, in the net's frame, and turned: the octagon it
/// is grown by contains the disk of the clearance in every orientation.
fn prepare(item: &NestItem<'_>, options: &NestOptions, room: Rect, cell: f64) -> Option<Part> {
    let faces: Vec<Vec<DVec2>> = item.net.faces.iter().map(|f| f.points.clone()).collect();
    let area = faces.iter().map(|f| signed_area(f).abs()).sum();
    let outline = outline::grown_outline(&faces, options.spacing / 2.0 + CLEARANCE);
    let first = faces.first()?;
    let centre = first.iter().copied().sum::<DVec2>() / first.len() as f64;
    let mut result = Vec::new();
    let room_size =
        DVec2::new(f64::from(room.x_max - room.x_min), f64::from(room.y_max - room.y_min));
    for rotation in orientations(item, options, &outline, room_size, cell)? {
        let turned: Vec<DVec2> = outline.iter().map(|&p| rotation.apply(p)).collect();
        let bounds = Bounds::of(turned.iter().copied());
        let shift = -(bounds.min + bounds.max) / 2.0;
        let points: Vec<Point> =
            turned.iter().map(|&p| p + shift).map(|p| Point(p.x as f32, p.y as f32)).collect();
        let bounds = SPolygon::generate_bounding_box(&points);
        if bounds.x_max - bounds.x_min > room.x_max - room.x_min
            || bounds.y_max - bounds.y_min > room.y_max - room.y_min
        {
            continue;
        }
        let local = Grid::at(point(Point(bounds.x_min, bounds.y_min)), cell);
        let cells = local.cells(&points.iter().map(|&p| point(p)).collect::<Vec<_>>());
        let inside = rotation.apply(centre) + shift;
        result.push(Orientation {
            rotation,
            outline: points,
            bounds,
            shift,
            cells,
            inside: Point(inside.x as f32, inside.y as f32),
            shape: OnceLock::new(),
        });
    }
    (!result.is_empty()).then_some(Part { area, orientations: result })
}

/// A jagua shape's vertices in f64 (exactly).
fn vertices(shape: &SPolygon) -> Vec<DVec2> {
    shape.vertices().iter().map(|&p| point(p)).collect()
}

/// The rotations a net is tried in: k × 360° / `rotations` from its smallest bounding rectangle
/// (long side along x), those that fit the printable area. A net that fits in none is turned
/// to the ends and the middle of each window of directions (over a scan of 720) where it fits:
/// a long strip fits around a sheet's diagonals, both of them, either way round, and at a
/// window's end nearest the sheet's long side it lies flattest, leaving most room beside it.
fn orientations(
    item: &NestItem<'_>,
    options: &NestOptions,
    outline: &[DVec2],
    room: DVec2,
    cell: f64,
) -> Option<Vec<Rotation>> {
    let points: Vec<DVec2> = item.net.faces.iter().flat_map(|f| f.points.iter().copied()).collect();
    let hull = convex_hull(&points);
    // What must fit is the grown outline (its octagon corners reach further than the spacing
    // along some directions), in the container, with room for the f32 rounding of its points.
    let grown = convex_hull(outline);
    let grown_size = |r: Rotation| Bounds::of(grown.iter().map(|&p| r.apply(p))).size();
    let fits_within = |r: Rotation, spare: f64| {
        let s = grown_size(r);
        s.x <= room.x - spare && s.y <= room.y - spare
    };
    let fits = |r: Rotation| fits_within(r, F32_SPARE);
    let base = smallest_rectangle(&hull);
    let n = options.strategy.rotations.max(1);
    let regular: Vec<Rotation> =
        (0..n).map(|k| base.then(Rotation::turn(k, n))).filter(|&r| fits(r)).collect();
    if !regular.is_empty() {
        return Some(regular);
    }
    // Scanned with room for the raster's cells to spare (they cover a shape's outline
    // conservatively, a cell or more wider): at a window's very end a net fits the sheet by
    // less than a cell, so the raster finds no place for it beside another, and a sheet holds
    // one long strip where several fit flatter side by side. Without such room, the plain scan.
    let roomy = |r: Rotation| fits_within(r, F32_SPARE + ROOM_CELLS * cell);
    let scan = |fits: &dyn Fn(Rotation) -> bool| -> Vec<bool> {
        (0..SCAN_STEPS).map(|j| fits(base.then(Rotation::turn(j, SCAN_STEPS)))).collect()
    };
    let mut windows = windows(&scan(&roomy));
    if windows.is_empty() {
        windows = self::windows(&scan(&fits));
    }
    if windows.is_empty() {
        // Narrower than the scan: the shelf packer's own choice.
        return shelf::fitting_rotation(item, options.printable()).ok().map(|(r, _)| vec![r]);
    }
    Some(windows.into_iter().map(|j| base.then(Rotation::turn(j, SCAN_STEPS))).collect())
}

/// The first, middle and last step of every run of `true` in a cyclic scan.
fn windows(scan: &[bool]) -> Vec<u32> {
    let n = scan.len();
    let Some(start) = scan.iter().position(|&f| !f) else {
        return vec![0];
    };
    let mut steps = Vec::new();
    let mut run: Option<usize> = None;
    for step in 1..=n {
        let j = (start + step) % n;
        match (scan[j], run) {
            (true, None) => run = Some(step),
            (false, Some(first)) => {
                let last = step - 1;
                for k in [first, (first + last) / 2, last] {
                    steps.push(((start + k) % n) as u32);
                }
                run = None;
            }
            _ => {}
        }
    }
    steps.sort_unstable();
    steps.dedup();
    steps
}

/// A small, fast, seedable generator (SplitMix64), so nests do not depend on a library's
/// choice of algorithm.
struct Random(u64);

impl Random {
    /// A generator for one search, from the seed and everything that names the search.
    fn new(keys: &[u64]) -> Random {
        let mut state = 0x243f_6a88_85a3_08d3;
        for &k in keys {
            state = Random(state ^ k).next();
        }
        Random(state)
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}

impl Nester<'_> {
    /// The order parts are placed in: by decreasing area, perturbed by the seed after the
    /// first attempts.
    fn order(&self, attempt: &Attempt) -> Vec<usize> {
        let mut random = Random::new(&[self.options.strategy.seed, u64::from(attempt.number)]);
        let mut keys: Vec<(f64, usize)> = self
            .parts
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let noise =
                    if attempt.shuffled { 0.6 + 0.8 * f64::from(random.unit()) } else { 1.0 };
                (p.area * noise, k)
            })
            .collect();
        keys.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        keys.into_iter().map(|(_, k)| k).collect()
    }

    /// A whole nest in this attempt's order, or `None` when a part fits no empty sheet.
    fn nest(&self, attempt: &Attempt) -> Option<Vec<SheetState>> {
        let mut left = self.order(attempt);
        let mut sheets = Vec::new();
        while !left.is_empty() {
            let sheet = self.open(&left, attempt, Tally::Counted, Need::Any)?;
            let placed = attempt.placed.fetch_add(sheet.pieces.len(), Ordering::Relaxed);
            // The fill told its own placements; not the opener's, nor the look-ahead's.
            (self.report)(placed + sheet.pieces.len());
            left.retain(|&k| !sheet.holds(k));
            sheets.push(sheet);
            if sheets.len() > self.most {
                return None;
            }
        }
        let mut budget = RELOCATIONS * self.parts.len();
        self.tighten(&mut sheets, attempt, &mut budget);
        Some(sheets)
    }

    /// A new sheet filled from `queue` (in order): its first part opens it in the orientation
    /// that lets a short look-ahead fill most, then every part that fits goes on. `None` when
    /// the first part fits no empty sheet, or (`Need::All`) when the sheet cannot hold every
    /// part: such a fill stops at the first part that does not fit, and a look-ahead that
    /// leaves one out is not kept (one that holds them all holds more).
    fn open(
        &self,
        queue: &[usize],
        attempt: &Attempt,
        tally: Tally,
        need: Need,
    ) -> Option<SheetState> {
        let (&opener, rest) = queue.split_first()?;
        let empty = self.empty_sheet();
        let opening = |o: usize| {
            let candidate = self.search(&empty, opener, o, attempt)?;
            let mut sheet = empty.clone();
            self.commit(&mut sheet, opener, candidate).then_some(sheet)
        };
        let orientations = self.parts[opener].orientations.len();
        let (first, mut sheet) = (0..orientations).find_map(|o| Some((o, opening(o)?)))?;
        // Each opening filled from the next few parts; the one that holds most goes on from
        // there (the look-ahead is the start of its fill), ties to the earlier orientation. The
        // first opening's trial comes first: when it holds every part, no other can hold more,
        // and the others are not tried. (They run one after another: the attempts and layers
        // around them keep the threads busy, and nesting parallel work inside them made idle
        // threads wait on each other.)
        let ahead = rest.len().min(LOOKAHEAD);
        let whole = self.fill(&mut sheet, &rest[..ahead], attempt, Tally::Uncounted, need);
        let mut sheet = need.keeps(whole).then_some(sheet);
        if !whole {
            let others: Vec<SheetState> = (first + 1..orientations)
                .filter_map(|o| {
                    let mut sheet = opening(o)?;
                    let whole =
                        self.fill(&mut sheet, &rest[..ahead], attempt, Tally::Uncounted, need);
                    need.keeps(whole).then_some(sheet)
                })
                .collect();
            for trial in others {
                if sheet.as_ref().is_none_or(|s| trial.area > s.area) {
                    sheet = Some(trial);
                }
            }
        }
        let mut sheet = sheet?;
        let whole = self.fill(&mut sheet, &rest[ahead..], attempt, tally, need);
        need.keeps(whole).then_some(sheet)
    }

    /// Tries to empty the least filled sheet, again and again: first by moving its pieces onto
    /// the other sheets, each directly or into the room a smaller piece leaves when it moves on
    /// (see [`Nester::relocate`]), then by nesting what is left of it afresh together with
    /// another sheet's pieces on one. Stops at the goal (the area bound), or when `budget`
    /// searches are spent.
    fn tighten(&self, sheets: &mut Vec<SheetState>, attempt: &Attempt, budget: &mut usize) {
        loop {
            if sheets.len() <= self.goal {
                return;
            }
            // The least filled sheet; ties to the later one.
            let emptiest = (0..sheets.len())
                .fold(0, |e, k| if sheets[k].area <= sheets[e].area { k } else { e });
            for part in self.by_area(sheets[emptiest].pieces.iter().map(|p| p.part)) {
                self.relocate(sheets, emptiest, part, attempt, budget);
            }
            if sheets[emptiest].pieces.is_empty() {
                sheets.remove(emptiest);
                continue;
            }
            let pieces = self.by_area(sheets[emptiest].pieces.iter().map(|p| p.part));
            let mut partners: Vec<usize> = (0..sheets.len()).filter(|&j| j != emptiest).collect();
            partners.sort_by(|&a, &b| sheets[a].area.total_cmp(&sheets[b].area).then(a.cmp(&b)));
            let merged = partners.into_iter().find_map(|j| {
                let queue = self
                    .by_area(pieces.iter().copied().chain(sheets[j].pieces.iter().map(|p| p.part)));
                let sheet = self.open(&queue, attempt, Tally::Uncounted, Need::All)?;
                Some((j, sheet))
            });
            let Some((j, sheet)) = merged else { return };
            sheets[j] = sheet;
            sheets.remove(emptiest);
        }
    }

    /// Moves `part` off sheet `from` onto another sheet: where it fits as the sheets are, or
    /// where one smaller piece of that sheet leaves room when it moves on, to any sheet but
    /// `from` or, failing that, onto `from` itself. Either way `from` loses face area. Each
    /// search costs a unit of `budget`; says whether the part moved.
    fn relocate(
        &self,
        sheets: &mut [SheetState],
        from: usize,
        part: usize,
        attempt: &Attempt,
        budget: &mut usize,
    ) -> bool {
        // Emptier sheets first: they have the most room.
        let mut others: Vec<usize> = (0..sheets.len()).filter(|&j| j != from).collect();
        others.sort_by(|&a, &b| sheets[a].area.total_cmp(&sheets[b].area).then(a.cmp(&b)));
        for &j in &others {
            if *budget == 0 {
                return false;
            }
            *budget -= 1;
            if self.place(&mut sheets[j], part, attempt) {
                self.take(&mut sheets[from], part);
                return true;
            }
        }
        let area = self.parts[part].area;
        for &j in &others {
            let smaller = self.by_area(
                sheets[j].pieces.iter().map(|p| p.part).filter(|&q| self.parts[q].area < area),
            );
            for q in smaller {
                if *budget == 0 {
                    return false;
                }
                *budget -= 1;
                // A piece taken off and put back leaves the free cells as they were.
                let state = |s: &SheetState| (s.generation, s.freed.clone());
                let (before_j, before_from) = (state(&sheets[j]), state(&sheets[from]));
                let ejected = self.take(&mut sheets[j], q);
                if !self.place(&mut sheets[j], part, attempt) {
                    self.restore(&mut sheets[j], ejected);
                    (sheets[j].generation, sheets[j].freed) = before_j;
                    continue;
                }
                let moved = self.take(&mut sheets[from], part);
                let homes = others.iter().copied().chain([from]);
                let mut settled = false;
                for home in homes {
                    if *budget == 0 {
                        break;
                    }
                    *budget -= 1;
                    if self.place(&mut sheets[home], q, attempt) {
                        settled = true;
                        break;
                    }
                }
                if settled {
                    return true;
                }
                self.take(&mut sheets[j], part);
                self.restore(&mut sheets[j], ejected);
                self.restore(&mut sheets[from], moved);
                (sheets[j].generation, sheets[j].freed) = before_j;
                (sheets[from].generation, sheets[from].freed) = before_from;
            }
        }
        false
    }

    /// Parts by decreasing area, ties by index.
    fn by_area(&self, parts: impl Iterator<Item = usize>) -> Vec<usize> {
        let mut parts: Vec<usize> = parts.collect();
        parts.sort_by(|&a, &b| self.parts[b].area.total_cmp(&self.parts[a].area).then(a.cmp(&b)));
        parts
    }

    fn empty_sheet(&self) -> SheetState {
        SheetState {
            engine: self.empty.clone(),
            pieces: Vec::new(),
            area: 0.0,
            free: FreeSpace::new(&self.grid),
            hazards: 0,
            generation: 0,
            generations: 1,
            no_room: Vec::new(),
            freed: None,
        }
    }

    /// Places each part of `queue` that fits, in order, at its best position: the orientations
    /// ranked by their lowest free positions on the raster, the first that settles and passes
    /// the exact check kept. The best is found first, each orientation searched only below the
    /// best score so far (most parts settle there); the others are ranked only if it does not.
    /// Says whether every part went on; with `Need::All` it stops at the first that does not.
    fn fill(
        &self,
        sheet: &mut SheetState,
        queue: &[usize],
        attempt: &Attempt,
        tally: Tally,
        need: Need,
    ) -> bool {
        let lean = f64::from(attempt.lean);
        let mut whole = true;
        for &part in queue {
            if !self.fill_one(sheet, part, attempt, tally, lean) {
                whole = false;
                if need == Need::All {
                    break;
                }
            }
        }
        whole
    }

    /// [`Nester::fill`] with one part: says whether it went on.
    fn fill_one(
        &self,
        sheet: &mut SheetState,
        part: usize,
        attempt: &Attempt,
        tally: Tally,
        lean: f64,
    ) -> bool {
        let Some(rows) = sheet.room_for(part) else { return false };
        let orientations = &self.parts[part].orientations;
        let lowest = |free: &FreeSpace, o: usize, below: Option<f64>| {
            free.lowest_meeting(&orientations[o].cells, lean, rows.clone(), below)
        };
        let mut best: Option<(f64, usize, (i32, i32))> = None;
        for o in 0..orientations.len() {
            if let Some((shift, score)) = lowest(&sheet.free, o, best.map(|b| b.0)) {
                best = Some((score, o, shift));
            }
        }
        let Some((_, first, shift)) = best else {
            sheet.full_for(part);
            return false;
        };
        let tried = |sheet: &mut SheetState, o: usize, shift: (i32, i32)| {
            let settled = self.settle(sheet, part, o, shift);
            let placed = settled.is_some_and(|candidate| self.commit(sheet, part, candidate));
            if placed && tally == Tally::Counted {
                (self.report)(attempt.placed.load(Ordering::Relaxed) + sheet.pieces.len());
            }
            placed
        };
        if tried(sheet, first, shift) {
            return true;
        }
        let free = &sheet.free;
        let mut others: Vec<(f64, usize, (i32, i32))> = (0..orientations.len())
            .filter(|&o| o != first)
            .filter_map(|o| lowest(free, o, None).map(|(shift, score)| (score, o, shift)))
            .collect();
        others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        others.into_iter().any(|(_, o, shift)| tried(sheet, o, shift))
    }

    /// The exact motion of a part's net for a jagua translation of orientation `o`.
    fn placement(&self, part: usize, o: usize, (tx, ty): (f32, f32)) -> Placement {
        let orientation = &self.parts[part].orientations[o];
        let options = self.options;
        // Printable-area coordinates (y up) of a turned net point q: q + shift + t; the sheet's
        // are (margin + x, margin + printable height − y).
        let local = DVec2::new(tx.into(), ty.into()) + orientation.shift;
        let printable = options.printable();
        Placement {
            rotation: orientation.rotation,
            offset: DVec2::new(options.margin + local.x, options.margin + printable.y - local.y),
        }
    }

    /// Places the candidate if the exact check passes; says whether it did.
    fn commit(&self, sheet: &mut SheetState, part: usize, candidate: Candidate) -> bool {
        let placement = self.placement(part, candidate.orientation, candidate.translation);
        let faces: Vec<PlacedFace> = self.items[part]
            .net
            .faces
            .iter()
            .map(|f| {
                let points: Vec<DVec2> = f.points.iter().map(|&p| placement.apply(p)).collect();
                PlacedFace::new(&points)
            })
            .collect();
        let options = self.options;
        let lo = DVec2::splat(options.margin);
        let hi = DVec2::new(options.width - options.margin, options.height - options.margin);
        if !inside(&faces, lo, hi) {
            return false;
        }
        let bounds = Bounds::of(faces.iter().flat_map(|f| [f.bounds.min, f.bounds.max]));
        let reach = DVec2::splat(options.spacing);
        let near = |b: &Bounds| {
            b.min.cmplt(bounds.max + reach).all() && bounds.min.cmplt(b.max + reach).all()
        };
        let apart = sheet.pieces.iter().filter(|p| near(&p.footprint.bounds)).all(|p| {
            faces
                .iter()
                .all(|f| p.footprint.faces.iter().all(|g| faces_apart(f, g, options.spacing)))
        });
        if !apart {
            return false;
        }
        let orientation = &self.parts[part].orientations[candidate.orientation];
        let Some(shape) = orientation.shape() else { return false };
        let shape = Arc::new(
            shape.transform_clone(&Transformation::from_translation(candidate.translation)),
        );
        let cells = self.grid.cells(&vertices(&shape));
        sheet.free.occupy(&cells);
        let hazard = sheet.hazards;
        sheet.hazards += 1;
        sheet.engine.register_hazard(Hazard::new(SheetHazard::Piece(hazard), shape.clone()));
        let footprint = Arc::new(Footprint { faces, bounds, shape, cells });
        sheet.pieces.push(Placed { part, placement, hazard, footprint });
        sheet.area += self.parts[part].area;
        true
    }

    /// Places `part` on a sheet at its best position, if it fits; says whether it did.
    fn place(&self, sheet: &mut SheetState, part: usize, attempt: &Attempt) -> bool {
        self.fill_one(sheet, part, attempt, Tally::Uncounted, f64::from(attempt.lean))
    }

    /// Takes `part` off a sheet that holds it.
    fn take(&self, sheet: &mut SheetState, part: usize) -> Placed {
        let k = sheet.pieces.iter().position(|p| p.part == part).unwrap_or(0);
        let piece = sheet.pieces.remove(k);
        sheet.engine.deregister_hazard_by_entity(SheetHazard::Piece(piece.hazard));
        sheet.area -= self.parts[piece.part].area;
        let cells = &piece.footprint.cells;
        let rows = cells.bottom..cells.bottom + cells.rows.len() as i32;
        sheet.free.rebuild(rows.clone(), sheet.pieces.iter().map(|p| &p.footprint.cells));
        sheet.grown(rows);
        piece
    }

    /// Puts a piece taken off a sheet back where it was (nothing has moved into its place).
    fn restore(&self, sheet: &mut SheetState, piece: Placed) {
        let footprint = &piece.footprint;
        sheet.free.occupy(&footprint.cells);
        let hazard = Hazard::new(SheetHazard::Piece(piece.hazard), footprint.shape.clone());
        sheet.engine.register_hazard(hazard);
        sheet.area += self.parts[piece.part].area;
        sheet.pieces.push(piece);
    }

    /// The best position of orientation `o` of a part on a sheet, if it fits anywhere: the
    /// raster's lowest free position, settled.
    fn search(
        &self,
        sheet: &SheetState,
        part: usize,
        o: usize,
        attempt: &Attempt,
    ) -> Option<Candidate> {
        let cells = &self.parts[part].orientations[o].cells;
        let (shift, _) = sheet.free.lowest(cells, f64::from(attempt.lean))?;
        self.settle(sheet, part, o, shift)
    }

    /// Orientation `o` of a part at the raster position `shift`, checked by jagua and pushed
    /// down and left as far as it goes.
    fn settle(
        &self,
        sheet: &SheetState,
        part: usize,
        o: usize,
        (dx, dy): (i32, i32),
    ) -> Option<Candidate> {
        let orientation = &self.parts[part].orientations[o];
        let b = orientation.bounds;
        let room = self.room;
        // Translations that keep the shape's bounds in the container.
        let (x0, x1) = (room.x_min - b.x_min, room.x_max - b.x_max);
        let (y0, y1) = (room.y_min - b.y_min, room.y_max - b.y_max);
        if x0 > x1 || y0 > y1 {
            return None;
        }
        let grid = &self.grid;
        let start = grid.origin - point(Point(b.x_min, b.y_min))
            + DVec2::new(f64::from(dx), f64::from(dy)) * grid.cell;
        let start = ((start.x as f32).clamp(x0, x1), (start.y as f32).clamp(y0, y1));
        let mut probe = Probe::new(&sheet.engine, orientation.shape()?);
        if !probe.free(start) {
            return None;
        }
        let translation = probe.compact(start, (x0, y0));
        Some(Candidate { orientation: o, translation })
    }
}

/// Collision queries for one shape on one sheet.
struct Probe<'a> {
    engine: &'a CDEngine<SheetHazard>,
    shape: &'a SPolygon,
    buffer: SPolygon,
}

impl<'a> Probe<'a> {
    fn new(engine: &'a CDEngine<SheetHazard>, shape: &'a SPolygon) -> Probe<'a> {
        Probe { engine, shape, buffer: shape.clone() }
    }

    /// Whether the shape moved by `t` collides with nothing.
    fn free(&mut self, t: (f32, f32)) -> bool {
        self.buffer.transform_from(self.shape, &Transformation::from_translation(t));
        !self.engine.detect_poly_collision(&self.buffer, &NoFilter)
    }

    /// From a free position, down as far as it goes, then left, until neither moves; `min`
    /// is the lowest translation in x and y that keeps the shape in the container.
    fn compact(&mut self, mut t: (f32, f32), min: (f32, f32)) -> (f32, f32) {
        for _ in 0..COMPACTION_ROUNDS {
            let down = self.slide(t, (0.0, -1.0), (t.1 - min.1).min(SLIDE_REACH));
            let left = self.slide(down, (-1.0, 0.0), (down.0 - min.0).min(SLIDE_REACH));
            let moved = (t.0 - left.0).abs() + (t.1 - left.1).abs();
            t = left;
            if moved < SLIDE_PRECISION {
                break;
            }
        }
        t
    }

    /// The free position furthest along `direction`, up to `reach`, found by halving.
    fn slide(&mut self, t: (f32, f32), direction: (f32, f32), reach: f32) -> (f32, f32) {
        let at = |d: f32| (t.0 + direction.0 * d, t.1 + direction.1 * d);
        if reach <= 0.0 {
            return t;
        }
        if self.free(at(reach)) {
            return at(reach);
        }
        let (mut free, mut blocked) = (0.0, reach);
        while blocked - free > SLIDE_PRECISION {
            let middle = 0.5 * (free + blocked);
            if self.free(at(middle)) {
                free = middle;
            } else {
                blocked = middle;
            }
        }
        at(free)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_are_the_ends_and_middles_of_runs() {
        let scan = |s: &str| s.chars().map(|c| c == '1').collect::<Vec<bool>>();
        assert_eq!(windows(&scan("0011100000")), vec![2, 3, 4]);
        assert_eq!(windows(&scan("1100000011")), vec![1, 8, 9]);
        assert_eq!(windows(&scan("0110001110")), vec![1, 2, 6, 7, 8]);
        assert_eq!(windows(&scan("0000000000")), Vec::<u32>::new());
        assert_eq!(windows(&scan("1111")), vec![0]);
    }

    #[test]
    fn shapes_made_from_a_point_inside_collide_as_jaguas_own() {
        // jagua finds a point inside a shape (its pole) for its containment tests; ours are
        // made from a face's centre. Placed pieces and probes, convex and not, inside one
        // another and not, must collide at the same translations either way.
        use super::super::tests::{items, labels, net, options};
        let rect = |x0: f64, y0: f64, x1: f64, y1: f64| {
            vec![DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)]
        };
        let plate = (0..9)
            .map(|k| {
                let (x, y) = (f64::from(k % 3) * 10.0, f64::from(k / 3) * 10.0);
                rect(x, y, x + 10.0, y + 10.0)
            })
            .collect();
        let cup =
            vec![rect(0.0, 0.0, 3.0, 24.0), rect(3.0, 0.0, 21.0, 3.0), rect(21.0, 0.0, 24.0, 24.0)];
        let nets = vec![net(plate), net(cup), net(vec![rect(0.0, 0.0, 2.0, 2.0)])];
        let (labels, options) = (labels(3), options(300.0, 200.0, super::super::Packer::TrueShape));
        let items = items(&nets, &labels);
        let (room, empty, grid) = frame(&options).unwrap();
        let parts: Vec<Part> =
            items.iter().map(|item| prepare(item, &options, room, grid.cell).unwrap()).collect();
        let theirs = |o: &Orientation| Arc::new(SPolygon::new(o.outline.clone()).unwrap());
        let at = |shape: &SPolygon, t: (f32, f32)| {
            let mut moved = shape.clone();
            moved.transform_from(shape, &Transformation::from_translation(t));
            moved
        };
        let centre = (150.0, 100.0);
        // An empty sheet with `piece` placed at the centre.
        let holding = |piece: &SPolygon| {
            let mut engine = empty.clone();
            engine.register_hazard(Hazard::new(SheetHazard::Piece(0), Arc::new(at(piece, centre))));
            engine
        };
        let ours = |p: &Part| Arc::clone(p.orientations[0].shape().unwrap());
        let collides = |placed: usize, probe: usize, t: (f32, f32)| {
            let moved = at(&ours(&parts[probe]), (centre.0 + t.0, centre.1 + t.1));
            holding(&ours(&parts[placed])).detect_poly_collision(&moved, &NoFilter)
        };
        // No edges cross in these: the square deep inside the plate, the plate over the
        // square, the square in the cup's hollow (which it does not touch).
        assert!(collides(0, 2, (1.0, -2.0)));
        assert!(collides(2, 0, (-3.0, 2.0)));
        assert!(!collides(1, 2, (0.0, 3.0)));
        let (mut tests, mut collisions) = (0, 0);
        for placed in &parts {
            for probe in &parts {
                let ours = (holding(&ours(placed)), ours(probe));
                let theirs =
                    (holding(&theirs(&placed.orientations[0])), theirs(&probe.orientations[0]));
                for i in -40..=40 {
                    for j in -40..=40 {
                        let t = (centre.0 + 0.7 * i as f32, centre.1 + 0.7 * j as f32);
                        let [a, b] = [&ours, &theirs].map(|(engine, probe)| {
                            engine.detect_poly_collision(&at(probe, t), &NoFilter)
                        });
                        assert_eq!(a, b, "at {t:?}");
                        tests += 1;
                        collisions += usize::from(a);
                    }
                }
            }
        }
        assert!(collisions > 0 && collisions < tests);
    }

    #[test]
    fn every_direction_tried_fits_the_grown_outline_in_the_container() {
        // Bars that fit a 140 × 100 printable area only around a diagonal, up to nearly as
        // long as it: at a window's ends the bar fits by a hair, its grown outline (octagon
        // corners included) not at all, so the directions must be scanned with the outline.
        use super::super::tests::{bar, items, labels, options};
        for length in [150.0, 158.0, 162.0] {
            let nets = vec![bar(length, 6.0, 12)];
            let labels = labels(1);
            let items = items(&nets, &labels);
            let options = options(150.0, 110.0, super::super::Packer::TrueShape);
            let room = options.printable() + DVec2::splat(options.spacing);
            let faces: Vec<Vec<DVec2>> = nets[0].faces.iter().map(|f| f.points.clone()).collect();
            let outline = outline::grown_outline(&faces, options.spacing / 2.0 + CLEARANCE);
            let rotations = orientations(&items[0], &options, &outline, room, CELL).unwrap();
            assert!(rotations.len() >= 2, "{length}: {} directions", rotations.len());
            for r in rotations {
                let size = Bounds::of(outline.iter().map(|&p| r.apply(p))).size();
                assert!(size.x <= room.x && size.y <= room.y, "{length}: {size:?} in {room:?}");
            }
        }
    }

    #[test]
    fn a_sheet_that_must_hold_every_part_is_kept_only_when_it_does() {
        use super::super::tests::{bar, items, labels, options};
        // Bars 120 × 10 on a 140 × 100 printable area: eight fit, in rows.
        let nets: Vec<_> = (0..12).map(|_| bar(120.0, 10.0, 6)).collect();
        let labels = labels(nets.len());
        let items = items(&nets, &labels);
        let items: Vec<&NestItem<'_>> = items.iter().collect();
        let options = options(150.0, 110.0, super::super::Packer::TrueShape);
        let (room, empty, grid) = frame(&options).unwrap();
        let parts =
            items.iter().map(|item| prepare(item, &options, room, grid.cell).unwrap()).collect();
        fn quiet(_: usize) {}
        let nester = Nester {
            items: &items,
            parts,
            empty,
            room,
            grid,
            goal: 2,
            most: usize::MAX,
            options: &options,
            report: &quiet,
        };
        let attempt = Attempt::new(0);
        let open =
            |queue: &[usize], need: Need| nester.open(queue, &attempt, Tally::Uncounted, need);
        let all: Vec<usize> = (0..12).collect();
        let some = open(&all, Need::Any).unwrap();
        assert!((2..12).contains(&some.pieces.len()), "{} bars on a sheet", some.pieces.len());
        assert!(open(&all, Need::All).is_none());
        let fitting = &all[..some.pieces.len()];
        let whole = open(fitting, Need::All).unwrap();
        assert_eq!(whole.plan(), open(fitting, Need::Any).unwrap().plan());
        assert_eq!(whole.pieces.len(), fitting.len());
    }

    #[test]
    fn random_streams_depend_on_every_key() {
        let a = Random::new(&[1, 2, 3]).next();
        assert_ne!(a, Random::new(&[1, 2, 4]).next());
        assert_ne!(a, Random::new(&[2, 1, 3]).next());
        assert_eq!(a, Random::new(&[1, 2, 3]).next());
        let mut r = Random::new(&[7]);
        assert!((0..1000).map(|_| r.unit()).all(|u| (0.0..1.0).contains(&u)));
    }
}

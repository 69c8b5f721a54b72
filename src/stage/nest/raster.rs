//! Free space on a sheet as a raster, for the true-shape nester's candidate positions: every
//! shape is covered by the cells of a square grid it touches (conservatively: a cell any point of
//! the shape lies in or on), stored per row as runs of columns, and the sheet keeps per row its
//! runs of free cells. A shape whose cells all lie in free cells overlaps nothing placed, so
//! [`FreeSpace::lowest`] finds the lowest free position of a shape (then the leftmost) over the
//! whole sheet, holes between pieces included, in integer arithmetic: its cost grows with the
//! sheet's rows times the shape's, and with the free runs in them, not with the pieces placed.
//!
//! The raster only proposes: positions are checked by the collision engine and the exact
//! predicates before they are used (see `true_shape.rs`).

use std::sync::Arc;

use crate::geom::DVec2;

/// Extra reach of every shape's cells, mm: a shape moved in f32 may shift by rounding.
const SLACK: f64 = 1e-2;

/// A square grid over the container: cell (i, j) is
/// `[origin.x + i·cell, origin.x + (i+1)·cell] × [origin.y + j·cell, …]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Grid {
    pub origin: DVec2,
    pub cell: f64,
    /// Whole cells inside the container, in x and y.
    pub columns: i32,
    pub rows: i32,
}

impl Grid {
    /// The grid of whole cells of side `cell` in the rectangle from `min` to `max`.
    pub fn new(min: DVec2, max: DVec2, cell: f64) -> Grid {
        let size = (max - min) / cell;
        Grid { origin: min, cell, columns: size.x.floor() as i32, rows: size.y.floor() as i32 }
    }

    /// A grid at `origin` without bounds, for a shape's own cells.
    pub fn at(origin: DVec2, cell: f64) -> Grid {
        Grid { origin, cell, columns: 0, rows: 0 }
    }

    /// The cells `polygon` (simple, either orientation) touches, in this grid.
    pub fn cells(&self, polygon: &[DVec2]) -> Cells {
        self.cells_of(&Outline::of([polygon]))
    }

    /// The cells the region `outline` encloses touches, in this grid. The rows run from the
    /// lowest edge's to the highest's (none for an outline without edges).
    pub fn cells_of(&self, outline: &Outline) -> Cells {
        let (origin, cell) = (self.origin, self.cell);
        let slack = SLACK / cell;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in outline.edges.iter().flatten() {
            let y = (p.y - origin.y) / cell;
            lo = lo.min(y);
            hi = hi.max(y);
        }
        if outline.edges.is_empty() {
            return Cells::new(0, Vec::new());
        }
        let (bottom, top) = ((lo - slack).floor() as i32, (hi + slack).floor() as i32 + 1);
        let mut rows = vec![Vec::new(); (top - bottom) as usize];
        edge_runs(&outline.edges, (origin, cell), (&mut rows, bottom));
        for row in &mut rows {
            merge(row);
        }
        Cells::new(bottom, rows)
    }
}

/// A region as directed edges: a point lies in it where the edges wind round it other than zero
/// times (for one polygon's edges in order, its inside).
#[derive(Clone, Debug)]
pub(super) struct Outline {
    edges: Vec<[DVec2; 2]>,
}

impl Outline {
    /// The union of `polygons` (each simple, either orientation; those of fewer than three
    /// points, or with a point not finite, left out): each polygon's edges counter-clockwise, less
    /// every pair of edges two of them share in opposite directions, as the faces of a net do
    /// (their points copied exactly). Such an edge lies inside the union, and the pair winds
    /// round no point: the region is the same, and its cells ([`Grid::cells_of`]) are the
    /// union of each polygon's, from a third of a strip's edges.
    pub fn of<'p>(polygons: impl IntoIterator<Item = &'p [DVec2]>) -> Outline {
        // Every edge with its polygon, counter-clockwise.
        let mut edges: Vec<([DVec2; 2], usize)> = Vec::new();
        let mut kept = 0;
        for (k, polygon) in polygons.into_iter().enumerate() {
            if polygon.len() < 3 || !polygon.iter().all(|p| p.is_finite()) {
                continue;
            }
            kept += 1;
            let n = polygon.len();
            let turned = crate::geom::signed_area(polygon) < 0.0;
            for i in 0..n {
                let (a, b) = (polygon[i], polygon[(i + 1) % n]);
                edges.push((if turned { [b, a] } else { [a, b] }, k));
            }
        }
        // Only edges of two polygons cancel: one polygon (the nester's outlines) keeps all.
        if kept < 2 {
            return Outline { edges: edges.into_iter().map(|(e, _)| e).collect() };
        }
        // Edges by their ends whichever way round: a shared pair falls together.
        let bits = |p: DVec2| (p.x.to_bits(), p.y.to_bits());
        let key = |[a, b]: [DVec2; 2]| {
            let (a, b) = (bits(a), bits(b));
            if a <= b { (a, b) } else { (b, a) }
        };
        let mut order: Vec<usize> = (0..edges.len()).collect();
        order.sort_unstable_by_key(|&i| (key(edges[i].0), i));
        let mut dropped = vec![false; edges.len()];
        for group in order.chunk_by(|&i, &j| key(edges[i].0) == key(edges[j].0)) {
            for (x, &i) in group.iter().enumerate() {
                if dropped[i] || edges[i].0[0] == edges[i].0[1] {
                    continue;
                }
                let opposite = group[x + 1..].iter().copied().find(|&j| {
                    !dropped[j]
                        && edges[j].1 != edges[i].1
                        && bits(edges[j].0[0]) == bits(edges[i].0[1])
                });
                if let Some(j) = opposite {
                    dropped[i] = true;
                    dropped[j] = true;
                }
            }
        }
        let edges = edges.iter().zip(&dropped).filter(|(_, d)| !**d).map(|(e, _)| e.0).collect();
        Outline { edges }
    }

    /// The same region turned by `rotation` about the origin.
    pub fn turned(&self, rotation: crate::geom::Rotation) -> Outline {
        let edges = self.edges.iter().map(|e| e.map(|p| rotation.apply(p))).collect();
        Outline { edges }
    }
}

/// The cells a shape touches: row `bottom + k` holds the runs `rows[k]`, each `[start, end)`
/// in columns, sorted and disjoint; `widest[k]` is the longest of them.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Cells {
    pub bottom: i32,
    pub rows: Vec<Vec<(i32, i32)>>,
    widest: Vec<i32>,
    /// Leftmost covered column, and one past the rightmost.
    columns: (i32, i32),
    /// The rows in the order a search tests them ([`spread`]).
    order: Vec<u32>,
}

impl Cells {
    fn new(bottom: i32, rows: Vec<Vec<(i32, i32)>>) -> Cells {
        let widest =
            rows.iter().map(|r| r.iter().map(|&(a, b)| b - a).max().unwrap_or(0)).collect();
        let left = rows.iter().filter_map(|r| r.first()).map(|r| r.0).min().unwrap_or(0);
        let right = rows.iter().filter_map(|r| r.last()).map(|r| r.1).max().unwrap_or(0);
        let order = spread(rows.len()).into_iter().map(|k| k as u32).collect();
        Cells { bottom, rows, widest, columns: (left, right), order }
    }

    /// The same cells moved by `(dx, dy)`.
    pub fn shifted(&self, (dx, dy): (i32, i32)) -> Cells {
        let rows = self.rows.iter().map(|r| r.iter().map(|&(a, b)| (a + dx, b + dx)).collect());
        Cells::new(self.bottom + dy, rows.collect())
    }

    /// Leftmost covered column.
    pub fn left(&self) -> i32 {
        self.columns.0
    }

    /// One past the rightmost covered column.
    pub fn right(&self) -> i32 {
        self.columns.1
    }

    fn height(&self) -> i32 {
        self.rows.len() as i32
    }
}

/// The cells of the region `edges` enclose ([`Outline`]) on the grid at `origin` with side
/// `cell`: each row's runs `[first, past)` of columns are appended, unmerged, to
/// `rows[row − base]` (`rows` spans the edges' rows).
///
/// A point of the region in row band j either lies on a vertical segment that reaches the
/// band's middle line inside the region, or that segment leaves the region through an edge
/// within the band at the same x: so the band's covered x are the region's spans on the middle
/// line (where the edges crossing it wind round) together with the x ranges of its edges
/// clipped to the band.
fn edge_runs(
    edges: &[[DVec2; 2]],
    (origin, cell): (DVec2, f64),
    (rows, base): (&mut [Vec<(i32, i32)>], i32),
) {
    let slack = SLACK / cell;
    let column = |x: f64| (x - slack).floor() as i32;
    let past = |x: f64| (x + slack).floor() as i32 + 1;
    let row = |j: i32| (j - base) as usize;
    // Crossings of the bands' middle lines: row, x, +1 upwards or -1 downwards.
    let mut crossings: Vec<(i32, f64, i32)> = Vec::new();
    for edge in edges {
        let [a, b] = edge.map(|p| (p - origin) / cell);
        let (low, high, up) = if a.y <= b.y { (a, b, 1) } else { (b, a, -1) };
        let first = (low.y - slack).floor() as i32;
        let last = (high.y + slack).floor() as i32;
        let x_at = |y: f64| {
            let t = ((y - low.y) / (high.y - low.y)).clamp(0.0, 1.0);
            low.x + (high.x - low.x) * t
        };
        for j in first..=last {
            let (y0, y1) = (f64::from(j) - slack, f64::from(j + 1) + slack);
            let (xa, xb) = if high.y == low.y {
                (low.x, high.x)
            } else {
                (x_at(y0.max(low.y)), x_at(y1.min(high.y)))
            };
            rows[row(j)].push((column(xa.min(xb)), past(xa.max(xb))));
            // Crossing of the band's middle line, half-open in y so a vertex counts once.
            let middle = f64::from(j) + 0.5;
            if low.y <= middle && middle < high.y {
                crossings.push((j, x_at(middle), up));
            }
        }
    }
    // Per row, the middle line's crossings in order: the spans where the edges wind round.
    crossings.sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
    for run in crossings.chunk_by(|a, b| a.0 == b.0) {
        let k = row(run[0].0);
        let (mut winding, mut start) = (0, 0.0);
        for &(_, x, up) in run {
            if winding == 0 {
                start = x;
            }
            winding += up;
            if winding == 0 {
                rows[k].push((column(start), past(x)));
            }
        }
    }
}

/// Sorts runs and merges those that overlap or touch.
fn merge(runs: &mut Vec<(i32, i32)>) {
    runs.sort_unstable();
    let mut kept = 0;
    for i in 0..runs.len() {
        let (a, b) = runs[i];
        if kept > 0 && a <= runs[kept - 1].1 {
            runs[kept - 1].1 = runs[kept - 1].1.max(b);
        } else {
            runs[kept] = (a, b);
            kept += 1;
        }
    }
    runs.truncate(kept);
}

/// The free cells of a sheet's grid: per row, runs `[start, end)` of free columns, and the
/// longest of them. Rows are shared between copies until one changes them, so trying a piece
/// on a copy of a sheet costs only the rows it covers.
#[derive(Clone, Debug)]
pub(super) struct FreeSpace {
    columns: i32,
    free: Vec<Arc<[(i32, i32)]>>,
    widest: Vec<i32>,
}

impl FreeSpace {
    /// An empty sheet.
    pub fn new(grid: &Grid) -> FreeSpace {
        let row = if grid.columns > 0 { vec![(0, grid.columns)] } else { Vec::new() };
        let rows = grid.rows.max(0) as usize;
        // Every row shares the one free run until a piece covers it (copy on write).
        let shared: Arc<[(i32, i32)]> = Arc::from(row);
        FreeSpace {
            columns: grid.columns,
            free: vec![shared; rows],
            widest: vec![grid.columns.max(0); rows],
        }
    }

    /// Rows of the sheet.
    pub fn rows(&self) -> i32 {
        self.free.len() as i32
    }

    /// Marks the cells `shape` covers as used.
    pub fn occupy(&mut self, shape: &Cells) {
        for (k, runs) in shape.rows.iter().enumerate() {
            let row = shape.bottom + k as i32;
            let Some(r) = usize::try_from(row).ok().filter(|&r| r < self.free.len()) else {
                continue;
            };
            let mut free = self.free[r].to_vec();
            for &(a, b) in runs {
                subtract(&mut free, a, b);
            }
            self.widest[r] = free.iter().map(|&(a, b)| b - a).max().unwrap_or(0);
            self.free[r] = Arc::from(free);
        }
    }

    /// The free rows `rows` recomputed from the shapes still placed (after a piece was taken
    /// off): from those that meet them, found once.
    pub fn rebuild<'a>(
        &mut self,
        rows: std::ops::Range<i32>,
        placed: impl Iterator<Item = &'a Cells>,
    ) {
        let rows = rows.start.max(0)..rows.end.min(self.free.len() as i32);
        let meeting: Vec<&Cells> = placed
            .filter(|c| c.bottom < rows.end && c.bottom + c.rows.len() as i32 > rows.start)
            .collect();
        for row in rows {
            let mut used: Vec<(i32, i32)> = meeting
                .iter()
                .filter_map(|c| c.rows.get(usize::try_from(row - c.bottom).ok()?))
                .flatten()
                .copied()
                .collect();
            merge(&mut used);
            let mut free = Vec::with_capacity(used.len() + 1);
            let mut x = 0;
            for (a, b) in used {
                if a > x {
                    free.push((x, a.min(self.columns)));
                }
                x = x.max(b);
            }
            if x < self.columns {
                free.push((x, self.columns));
            }
            free.retain(|&(a, b)| a < b);
            self.widest[row as usize] = free.iter().map(|&(a, b)| b - a).max().unwrap_or(0);
            self.free[row as usize] = Arc::from(free);
        }
    }

    /// The free position of `shape` with the least `top + lean · right` (in cells), ties to the
    /// lower, then the leftmost: the shift `(dx, dy)` of its cells, and that score.
    pub fn lowest(&self, shape: &Cells, lean: f64) -> Option<((i32, i32), f64)> {
        self.search(shape, lean, true, 0..self.free.len() as i32, None)
    }

    /// [`FreeSpace::lowest`] if its score is below `below`, else `None`: the search stops at the
    /// heights where no position can score less, so comparing shapes (or a shape's turns) costs
    /// little more than finding the best.
    pub fn lowest_below(
        &self,
        shape: &Cells,
        lean: f64,
        below: Option<f64>,
    ) -> Option<((i32, i32), f64)> {
        self.search(shape, lean, true, 0..self.free.len() as i32, below)
    }

    /// [`FreeSpace::lowest_below`] among the positions where the shape meets the sheet's
    /// `rows`: the same answer where it has no room that misses them (as when they are the rows
    /// of a piece taken off a sheet that had no room for it).
    pub fn lowest_meeting(
        &self,
        shape: &Cells,
        lean: f64,
        rows: std::ops::Range<i32>,
        below: Option<f64>,
    ) -> Option<((i32, i32), f64)> {
        self.search(shape, lean, true, rows, below)
    }

    /// [`FreeSpace::lowest`] among the positions that meet `meeting` and score below `below`;
    /// `lead_first`: test first at each height the shape's row that ruled out the last (the
    /// answer is the same either way, only sooner).
    fn search(
        &self,
        shape: &Cells,
        lean: f64,
        lead_first: bool,
        meeting: std::ops::Range<i32>,
        below: Option<f64>,
    ) -> Option<((i32, i32), f64)> {
        let height = shape.height();
        let (left, right) = (shape.left(), shape.right());
        let rows = self.free.len() as i32;
        if height == 0 || right - left > self.columns || height > rows {
            return None;
        }
        let mut best: Option<(f64, (i32, i32))> = None;
        // Every position kept must score below this: the bound asked for, then the best so far.
        let mut limit = below;
        let mut scratch = (Vec::new(), Vec::new());
        // The shape's row that ruled out the last shift at the last height: tested first at the
        // next, where it most likely rules them all out again.
        let mut lead = None;
        // The shape's rows `base..base + height` meet `meeting` and lie on the sheet.
        let mut dy = (-shape.bottom).max(meeting.start - height + 1 - shape.bottom);
        let last = (rows - height - shape.bottom).min(meeting.end - 1 - shape.bottom);
        while dy <= last {
            let base = shape.bottom + dy;
            let top = f64::from(base + height);
            // Shifts in x that keep the shape on the sheet; only those that would beat the best
            // so far.
            let mut most = self.columns - right;
            if let Some(score) = limit {
                if top + lean * f64::from(right - left) >= score {
                    break;
                }
                let bound = (score - top) / lean - f64::from(right);
                most = most.min(bound.ceil() as i32 - 1);
            }
            match self.test(shape, base, (-left, most), lead, &mut scratch) {
                Test::Skip(rows) => {
                    dy += rows;
                    continue;
                }
                Test::Blocked(k) if lead_first => lead = k,
                Test::Blocked(_) => {}
                Test::Free(dx) => {
                    let score = top + lean * f64::from(right + dx);
                    if limit.is_none_or(|s| score < s) {
                        best = Some((score, (dx, dy)));
                        limit = Some(score);
                    }
                }
            }
            dy += 1;
        }
        best.map(|(score, shift)| (shift, score))
    }

    /// Tests `shape` with its bottom row on row `base` at the shifts in x of `range`
    /// (inclusive), its rows in the order of [`spread`] after `lead`; `scratch` holds two
    /// buffers of shift ranges.
    fn test(
        &self,
        shape: &Cells,
        base: i32,
        range: (i32, i32),
        lead: Option<u32>,
        (allowed, next): &mut (Shifts, Shifts),
    ) -> Test {
        // Shifts in x that keep every run tested free, as inclusive ranges.
        allowed.clear();
        allowed.push(range);
        let order = shape.order.iter().copied().filter(|&k| Some(k) != lead);
        for k in lead.into_iter().chain(order) {
            let k = k as usize;
            let row = (base + k as i32) as usize;
            // A row too narrow for the shape's row over it rules out every shift that puts a
            // row at least as wide there: skip past them.
            let room = self.widest[row];
            if room < shape.widest[k] {
                let mut first = k;
                while first > 0 && shape.widest[first - 1] > room {
                    first -= 1;
                }
                return Test::Skip((k - first) as i32 + 1);
            }
            let free = &self.free[row];
            for &(a, b) in &shape.rows[k] {
                next.clear();
                // Free runs that can hold [a, b) at a shift of at least the first allowed.
                let first = allowed[0].0;
                let start = free.partition_point(|&(_, f1)| f1 - b < first);
                let mut i = 0;
                for &(f0, f1) in &free[start..] {
                    let (lo, hi) = (f0 - a, f1 - b);
                    if lo > allowed[allowed.len() - 1].1 {
                        break;
                    }
                    if hi < lo {
                        continue;
                    }
                    while i < allowed.len() && allowed[i].1 < lo {
                        i += 1;
                    }
                    let mut j = i;
                    while j < allowed.len() && allowed[j].0 <= hi {
                        let (s, e) = (allowed[j].0.max(lo), allowed[j].1.min(hi));
                        if s <= e {
                            next.push((s, e));
                        }
                        j += 1;
                    }
                }
                std::mem::swap(allowed, next);
                if allowed.is_empty() {
                    return Test::Blocked(Some(k as u32));
                }
            }
        }
        Test::Free(allowed[0].0)
    }
}

/// Shifts in x as sorted disjoint inclusive ranges.
type Shifts = Vec<(i32, i32)>;

/// What testing a shape at one height found.
enum Test {
    /// No shift fits at this height, nor at the next so many - 1.
    Skip(i32),
    /// No shift fits; the shape's row that ruled out the last.
    Blocked(Option<u32>),
    /// The least shift in x that fits.
    Free(i32),
}

/// The indices `0..n` in an order that spreads them: the ends and the middle first, then the
/// quarters, and so on, so the rows of a shape that fail a position are met early.
fn spread(n: usize) -> Vec<usize> {
    let mut order = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    let mut step = n.next_power_of_two();
    while step > 0 {
        let mut k = 0;
        while k < n {
            if !seen[k] {
                seen[k] = true;
                order.push(k);
            }
            k += step;
        }
        if n > 0 && !seen[n - 1] {
            seen[n - 1] = true;
            order.push(n - 1);
        }
        step /= 2;
    }
    order
}

/// Removes the columns `[a, b)` from sorted disjoint free runs.
fn subtract(free: &mut Vec<(i32, i32)>, a: i32, b: i32) {
    if a >= b {
        return;
    }
    let mut result = Vec::with_capacity(free.len() + 1);
    for &(f0, f1) in free.iter() {
        if f1 <= a || f0 >= b {
            result.push((f0, f1));
            continue;
        }
        if f0 < a {
            result.push((f0, a));
        }
        if f1 > b {
            result.push((b, f1));
        }
    }
    *free = result;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, s: f64) -> Vec<DVec2> {
        vec![DVec2::new(x, y), DVec2::new(x + s, y), DVec2::new(x + s, y + s), DVec2::new(x, y + s)]
    }

    /// One polygon's cells on the grid at `origin`.
    fn cells(polygon: &[DVec2], origin: DVec2, cell: f64) -> Cells {
        Grid::at(origin, cell).cells(polygon)
    }

    /// Each polygon's cells alone, laid into one set of rows and merged (the empty ones left
    /// out).
    fn union_of_each(grid: &Grid, polygons: &[Vec<DVec2>]) -> Cells {
        let each: Vec<Cells> = polygons.iter().map(|p| grid.cells(p)).collect();
        let live = || each.iter().filter(|c| !c.rows.is_empty());
        let Some(bottom) = live().map(|c| c.bottom).min() else { return Cells::new(0, vec![]) };
        let top = live().map(|c| c.bottom + c.rows.len() as i32).max().expect("live");
        let mut rows = vec![Vec::new(); (top - bottom) as usize];
        for c in live() {
            for (k, runs) in c.rows.iter().enumerate() {
                rows[(c.bottom - bottom) as usize + k].extend_from_slice(runs);
            }
        }
        rows.iter_mut().for_each(merge);
        Cells::new(bottom, rows)
    }

    #[test]
    fn the_cells_of_many_polygons_are_the_union_of_each_ones() {
        // Triangles overlapping each other either way round, a stray square far below,
        // degenerate ones.
        let mut unit = crate::geom::units(7u64);
        for case in 0..200 {
            let cell = 0.3 + 2.0 * unit();
            let mut polygons: Vec<Vec<DVec2>> = (0..1 + case % 40)
                .map(|k| {
                    let at = DVec2::new(k as f64 * 1.7, (k % 2) as f64 * 1.5 + unit());
                    (0..3).map(|_| at + DVec2::new(3.0 * unit(), 3.0 * unit())).collect()
                })
                .collect();
            if case % 3 == 0 {
                polygons.push(square(4.0, -30.0 * unit(), 2.0));
            }
            if case % 5 == 0 {
                polygons.push(vec![DVec2::new(1.0, 1.0), DVec2::new(2.0, 2.0)]);
            }
            if case % 7 == 0 {
                // A point not finite leaves its polygon out, whole.
                let bad = [f64::NAN, f64::INFINITY][case % 2];
                polygons.push(vec![DVec2::new(bad, 0.0), DVec2::X, DVec2::Y]);
            }
            let grid = Grid::at(DVec2::new(-0.37, 0.11), cell);
            let all = grid.cells_of(&Outline::of(polygons.iter().map(Vec::as_slice)));
            assert_eq!(all, union_of_each(&grid, &polygons), "case {case}");
        }
        let none = Cells::new(0, vec![]);
        assert_eq!(Grid::at(DVec2::ZERO, 1.0).cells_of(&Outline::of([])), none);
        let bad = [DVec2::new(0.0, f64::NAN), DVec2::X, DVec2::Y];
        assert_eq!(Grid::at(DVec2::ZERO, 1.0).cells(&bad), none);
    }

    #[test]
    fn the_edges_a_net_shares_cancel_and_its_cells_stay_the_union() {
        // Wandering strips of triangles laid as a net lays them: each face across an edge of
        // the one before, those two points copied; a fan round a point shares its first
        // face's edge with its last at the same points. Either orientation of the whole.
        let mut unit = crate::geom::units(11u64);
        for case in 0..200 {
            let mut faces: Vec<Vec<DVec2>> = Vec::new();
            if case % 4 == 3 {
                let centre = DVec2::new(unit(), unit());
                let n = 3 + case % 7;
                let rim: Vec<DVec2> = (0..n)
                    .map(|k| {
                        let t = crate::geom::Rotation::turn(k as u32, n as u32);
                        centre + (1.0 + unit()) * DVec2::new(t.cos, t.sin)
                    })
                    .collect();
                faces.extend((0..n).map(|k| vec![centre, rim[k], rim[(k + 1) % n]]));
            } else {
                let (mut a, mut b) = (DVec2::ZERO, DVec2::new(1.0, 0.2));
                for _ in 0..2 + case % 30 {
                    let across = (b - a).perp() * (0.5 + unit());
                    let c = a + (b - a) * unit() + across;
                    faces.push(vec![a, b, c]);
                    // The next face across b–c or c–a, on the side away from this one.
                    (a, b) = if unit() < 0.5 { (c, b) } else { (a, c) };
                }
            }
            if case % 2 == 1 {
                faces.iter_mut().for_each(|f| f.reverse());
            }
            let outline = Outline::of(faces.iter().map(Vec::as_slice));
            // A face's edges are its own, but for the ones it shares with a neighbour.
            let shared = 2 * (faces.len() - 1) + usize::from(case % 4 == 3) * 2;
            assert_eq!(outline.edges.len(), 3 * faces.len() - shared, "case {case}");
            let grid = Grid::at(DVec2::new(-0.37, 0.11), 0.05 + 0.5 * unit());
            assert_eq!(grid.cells_of(&outline), union_of_each(&grid, &faces), "case {case}");
            // Turned, the edges still cancel and cover the turned faces.
            let turn = crate::geom::Rotation::turn(1 + case as u32 % 5, 7);
            let turned: Vec<Vec<DVec2>> =
                faces.iter().map(|f| f.iter().map(|&p| turn.apply(p)).collect()).collect();
            let cells = grid.cells_of(&outline.turned(turn));
            assert_eq!(cells, union_of_each(&grid, &turned), "case {case} turned");
        }
    }

    #[test]
    fn cells_cover_the_shape_and_little_more() {
        let square = cells(&square(0.5, 0.5, 2.0), DVec2::ZERO, 1.0);
        assert_eq!(square.bottom, 0);
        assert_eq!(square.rows, vec![vec![(0, 3)]; 3]);
        // A diamond: its middle row is widest, its tips touch one column.
        let diamond = vec![
            DVec2::new(5.5, 0.5),
            DVec2::new(10.5, 5.5),
            DVec2::new(5.5, 10.5),
            DVec2::new(0.5, 5.5),
        ];
        let cells = cells(&diamond, DVec2::ZERO, 1.0);
        assert_eq!(cells.rows.len(), 11);
        // The slack reaches a hair into the next columns.
        assert_eq!(cells.rows[0], vec![(4, 7)]);
        assert_eq!(cells.rows[5], vec![(0, 11)]);
        // Every point of the diamond lies in a covered cell.
        for i in 0..=200 {
            for j in 0..=200 {
                let p = DVec2::new(f64::from(i) * 0.055, f64::from(j) * 0.055);
                if (p.x - 5.5).abs() + (p.y - 5.5).abs() > 5.0 {
                    continue;
                }
                let (cx, cy) = (p.x.floor() as i32, p.y.floor() as i32);
                let row = &cells.rows[(cy - cells.bottom) as usize];
                assert!(row.iter().any(|&(a, b)| a <= cx && cx < b), "{p}");
            }
        }
    }

    #[test]
    fn a_u_shape_has_two_runs_in_its_arms() {
        let u = vec![
            DVec2::new(0.2, 0.2),
            DVec2::new(9.8, 0.2),
            DVec2::new(9.8, 9.8),
            DVec2::new(7.2, 9.8),
            DVec2::new(7.2, 3.2),
            DVec2::new(2.8, 3.2),
            DVec2::new(2.8, 9.8),
            DVec2::new(0.2, 9.8),
        ];
        let cells = cells(&u, DVec2::ZERO, 1.0);
        assert_eq!(cells.rows[6], vec![(0, 3), (7, 10)]);
        assert_eq!(cells.rows[1], vec![(0, 10)]);
    }

    #[test]
    fn the_lowest_position_finds_the_hole() {
        let grid = Grid::new(DVec2::ZERO, DVec2::new(20.0, 20.0), 1.0);
        let mut space = FreeSpace::new(&grid);
        // A floor with a hole 4 wide at x 8..12, 5 deep.
        space.occupy(&grid.cells(&[
            DVec2::new(0.0, 0.0),
            DVec2::new(7.9, 0.0),
            DVec2::new(7.9, 4.9),
            DVec2::new(0.0, 4.9),
        ]));
        space.occupy(&grid.cells(&[
            DVec2::new(12.1, 0.0),
            DVec2::new(20.0, 0.0),
            DVec2::new(20.0, 4.9),
            DVec2::new(12.1, 4.9),
        ]));
        let block = grid.cells(&square(0.1, 0.1, 2.8));
        assert_eq!(block.rows.len(), 3);
        assert_eq!(space.lowest(&block, 1e-3).map(|l| l.0), Some((8, 0)));
        let wide = grid.cells(&square(0.1, 0.1, 4.8));
        assert_eq!(space.lowest(&wide, 1e-3).map(|l| l.0), Some((0, 5)));
        // Taken off again, the floor frees its rows.
        space.rebuild(0..20, std::iter::empty::<&Cells>());
        assert_eq!(space.lowest(&wide, 1e-3).map(|l| l.0), Some((0, 0)));
    }

    /// An x-monotone polygon (simple, often concave) from `n` columns of a lower and an upper
    /// chain, and a way to name points inside it: `(column, t)` with t in [0, 1] across.
    fn monotone(xs: &[f64], low: &[f64], high: &[f64]) -> Vec<DVec2> {
        let mut polygon: Vec<DVec2> = xs.iter().zip(low).map(|(&x, &y)| DVec2::new(x, y)).collect();
        polygon.extend(xs.iter().zip(high).rev().map(|(&x, &y)| DVec2::new(x, y)));
        polygon
    }

    /// A random shape's seeds ([`random_cells`]) and its shift in x and y.
    type Placed = (Vec<(u8, u8, u8, u8)>, i32, i32);

    /// A sheet of `grid` with random shapes placed (overlapping as they come), and the shapes.
    fn filled(grid: &Grid, placed: &[Placed]) -> (FreeSpace, Vec<Cells>) {
        let mut space = FreeSpace::new(grid);
        let shapes: Vec<Cells> = placed
            .iter()
            .map(|(seeds, dx, dy)| random_cells(seeds, *dy).shifted((*dx, 0)))
            .collect();
        for shape in &shapes {
            space.occupy(shape);
        }
        (space, shapes)
    }

    /// A random shape of cells: a row of one or two runs for each seed, from row `bottom`.
    fn random_cells(seeds: &[(u8, u8, u8, u8)], bottom: i32) -> Cells {
        let rows = seeds
            .iter()
            .map(|&(a, w, gap, w2)| {
                let a = i32::from(a % 40);
                let b = a + 1 + i32::from(w % 30);
                let mut runs = vec![(a, b)];
                if gap % 3 == 0 {
                    let c = b + 1 + i32::from(gap % 7);
                    runs.push((c, c + 1 + i32::from(w2 % 9)));
                }
                runs
            })
            .collect();
        Cells::new(bottom, rows)
    }

    /// Random shapes (as [`random_cells`] reads them) and where they go, x and y from -3 up to
    /// `x` and `y`, `count` of them.
    fn placements(
        x: i32,
        y: i32,
        count: std::ops::Range<usize>,
    ) -> impl proptest::strategy::Strategy<Value = Vec<Placed>> {
        let shape = proptest::collection::vec(proptest::prelude::any::<(u8, u8, u8, u8)>(), 1..30);
        proptest::collection::vec((shape, -3i32..x, -3i32..y), count)
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 64,
            rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_ce11),
            failure_persistence: None,
            ..proptest::test_runner::Config::default()
        })]

        /// Every point of a shape lies in one of its cells, whatever the cell size and where
        /// the grid starts; and the lowest free position a sheet offers overlaps nothing
        /// placed.
        #[test]
        fn cells_are_conservative_and_free_positions_free(
            steps in proptest::collection::vec((0.3f64..9.0, -6.0f64..6.0, 0.2f64..12.0), 2..12),
            cell in 0.25f64..3.0,
            origin in (-5.0f64..5.0, -5.0f64..5.0),
        ) {
            let mut x = 0.0;
            let (mut xs, mut low, mut high) = (Vec::new(), Vec::new(), Vec::new());
            let mut y = 0.0;
            for &(dx, dy, thickness) in &steps {
                xs.push(x);
                low.push(y);
                high.push(y + thickness);
                x += dx;
                y += dy;
            }
            let polygon = monotone(&xs, &low, &high);
            let origin = DVec2::new(origin.0, origin.1);
            let shape = cells(&polygon, origin, cell);
            let covered = |p: DVec2| {
                let q = (p - origin) / cell;
                let (cx, cy) = (q.x.floor() as i32, q.y.floor() as i32);
                usize::try_from(cy - shape.bottom).ok().and_then(|r| shape.rows.get(r)).is_some_and(
                    |row| row.iter().any(|&(a, b)| a <= cx && cx < b),
                )
            };
            for i in 0..xs.len() - 1 {
                for k in 0..=8 {
                    let s = f64::from(k) / 8.0;
                    let (x, a, b) = (
                        xs[i] + (xs[i + 1] - xs[i]) * s,
                        low[i] + (low[i + 1] - low[i]) * s,
                        high[i] + (high[i + 1] - high[i]) * s,
                    );
                    for j in 0..=8 {
                        let p = DVec2::new(x, a + (b - a) * f64::from(j) / 8.0);
                        proptest::prop_assert!(covered(p), "{p} not covered");
                    }
                }
            }
            // The shape placed on a sheet with another copy of it: the second copy's lowest
            // position shares no cell with the first.
            let grid = Grid::new(DVec2::ZERO, DVec2::new(60.0, 60.0), cell);
            let mut space = FreeSpace::new(&grid);
            let local = Grid::at(polygon.iter().fold(DVec2::INFINITY, |m, &p| m.min(p)), cell);
            let piece = local.cells(&polygon);
            if let Some((shift, _)) = space.lowest(&piece, 1e-3) {
                let first = piece.shifted(shift);
                space.occupy(&first);
                if let Some((again, _)) = space.lowest(&piece, 0.1) {
                    let second = piece.shifted(again);
                    for (k, row) in second.rows.iter().enumerate() {
                        let r = second.bottom + k as i32 - first.bottom;
                        let Some(other) = usize::try_from(r).ok().and_then(|r| first.rows.get(r))
                        else {
                            continue;
                        };
                        for &(a, b) in row {
                            proptest::prop_assert!(
                                other.iter().all(|&(c, d)| b <= c || d <= a),
                                "row {k}: ({a}, {b}) meets {other:?}"
                            );
                        }
                    }
                }
            }
        }

        /// The search that tests first the row that ruled out the last height finds exactly
        /// what the search in the plain order finds, on sheets filled with random shapes, some
        /// taken off again, for every lean.
        #[test]
        fn the_lead_row_changes_no_position(
            columns in 1i32..150,
            rows in 1i32..90,
            placed in placements(80, 120, 0..14),
            taken in 0usize..4,
            tried in proptest::collection::vec(proptest::prelude::any::<(u8, u8, u8, u8)>(), 1..25),
        ) {
            let grid = Grid { origin: DVec2::ZERO, cell: 1.0, columns, rows };
            let (mut space, mut shapes) = filled(&grid, &placed);
            for _ in 0..taken.min(shapes.len()) {
                let gone = shapes.remove(shapes.len() / 2);
                space.rebuild(gone.bottom..gone.bottom + gone.rows.len() as i32, shapes.iter());
            }
            // The shape, and its first rows alone (smaller, so fitting more often).
            for rows in [tried.len(), tried.len().div_ceil(2), 3] {
                let shape = random_cells(&tried[..rows.min(tried.len())], 0);
                for lean in [1e-3, 0.1, 10.0] {
                    proptest::prop_assert_eq!(
                        space.lowest(&shape, lean),
                        space.search(&shape, lean, false, 0..grid.rows, None)
                    );
                }
            }
        }

        /// A search below a bound finds the best position when it scores below the bound and
        /// nothing otherwise: bounds at, just above and just below the best score, and far
        /// above it, on sheets filled with random shapes.
        #[test]
        fn a_bound_keeps_the_best_below_it_and_nothing_else(
            columns in 1i32..150,
            rows in 1i32..90,
            placed in placements(80, 120, 0..14),
            tried in proptest::collection::vec(proptest::prelude::any::<(u8, u8, u8, u8)>(), 1..25),
        ) {
            let grid = Grid { origin: DVec2::ZERO, cell: 1.0, columns, rows };
            let (space, _) = filled(&grid, &placed);
            for rows in [tried.len(), 3] {
                let shape = random_cells(&tried[..rows.min(tried.len())], 0);
                for lean in [1e-3, 0.1, 10.0] {
                    let best = space.lowest(&shape, lean);
                    let score = best.map_or(10.0, |(_, s)| s);
                    for bound in [score, score + 1e-6, score - 1e-6, score - 1.0, 1e9] {
                        let kept = best.filter(|&(_, s)| s < bound);
                        proptest::prop_assert_eq!(
                            space.lowest_below(&shape, lean, Some(bound)),
                            kept,
                            "bound {}",
                            bound
                        );
                    }
                }
            }
        }

        /// Where a sheet has no room for a shape, taking a piece off gives it room only where
        /// it meets the rows that piece freed: the search of those rows alone finds what the
        /// whole search finds. Shapes tried: the piece itself and its halves (which then fit),
        /// and a random one.
        #[test]
        fn room_after_a_piece_comes_off_meets_its_rows(
            columns in 1i32..60,
            rows in 1i32..60,
            placed in placements(50, 50, 1..14),
            gone in 0usize..14,
            tried in proptest::collection::vec(proptest::prelude::any::<(u8, u8, u8, u8)>(), 1..25),
        ) {
            let grid = Grid { origin: DVec2::ZERO, cell: 1.0, columns, rows };
            let (space, mut shapes) = filled(&grid, &placed);
            let off = shapes.remove(gone % shapes.len());
            let freed = off.bottom..off.bottom + off.rows.len() as i32;
            let mut after = space.clone();
            after.rebuild(freed.clone(), shapes.iter());
            let half = off.rows.len().div_ceil(2);
            let tries = [
                Cells::new(0, off.rows.clone()),
                Cells::new(0, off.rows[..half].to_vec()),
                Cells::new(0, off.rows[half..].to_vec()),
                random_cells(&tried, 0),
            ];
            for shape in &tries {
                for lean in [1e-3, 0.1, 10.0] {
                    if space.lowest(shape, lean).is_some() {
                        continue;
                    }
                    proptest::prop_assert_eq!(
                        after.lowest(shape, lean),
                        after.lowest_meeting(shape, lean, freed.clone(), None)
                    );
                }
            }
        }
    }
}

//! A quick estimate of the sheets a layer's pieces take, for strip selection to compare
//! strip sets by what they take on the sheets rather than by their rectangles: the pieces'
//! cells on a coarse raster (cells as large as the spacing, so two pieces' true outlines lie
//! about a spacing apart on average), each piece in turn, largest first, at its lowest then
//! leftmost free position on the first sheet that holds it, in four quarter turns from its
//! smallest bounding rectangle (directions scanned for a piece that fits none); then, as the
//! nester does, the emptiest sheet emptied into the others while that works. No collision
//! engine, no exact check, no look-ahead: on 176 strip sets of 11 meshes it gave the nester's
//! sheets per layer or one more, rarely one fewer.

use rayon::prelude::*;

use super::raster::{Cells, FreeSpace, Grid, Outline};
use crate::geom::{Bounds, DVec2, Rotation, convex_hull, signed_area, smallest_rectangle};

/// Cells at least this large, mm (finer costs more and gains nothing an estimate needs).
const MIN_CELL: f64 = 1.0;
/// At most this many cells along the sheet's longer side.
const MAX_CELLS: f64 = 300.0;
/// Directions scanned for a piece that fits no quarter turn of its smallest rectangle.
const SCAN: u32 = 64;

/// The sheets of printable `width` × `height` (mm) that `pieces` (each its faces as flat
/// polygons in one frame) take with `spacing` between them, estimated (see the module doc). A
/// caller that only asks whether they fit `cap` sheets gets a number above it as soon as the
/// fill opens two sheets more (emptying a sheet rarely gives back more than one), sooner.
pub(crate) fn sheets(
    pieces: &[&[Vec<DVec2>]],
    width: f64,
    height: f64,
    spacing: f64,
    cap: usize,
) -> usize {
    let cell = spacing.max(MIN_CELL).max(width.max(height) / MAX_CELLS);
    let grid = Grid::new(DVec2::ZERO, DVec2::new(width, height), cell);
    let mut order: Vec<(f64, usize)> = pieces
        .iter()
        .enumerate()
        .map(|(i, faces)| (faces.iter().map(|f| signed_area(f).abs()).sum(), i))
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    // Each piece's cells are its own: made in parallel, kept in order.
    let shapes: Vec<Vec<Cells>> =
        order.par_iter().map(|&(_, i)| orientations(pieces[i], &grid)).collect();
    // Per sheet: its free space and the pieces on it (by rank in `order`).
    let mut sheets: Vec<(FreeSpace, Vec<usize>)> = Vec::new();
    // Pieces the raster cannot place (none here that fits the sheet): a sheet each.
    let mut alone = 0;
    for (rank, shapes) in shapes.iter().enumerate() {
        if sheets.len() + alone > cap.saturating_add(1) {
            return sheets.len() + alone;
        }
        if shapes.is_empty() {
            alone += 1;
            continue;
        }
        let mut placed = false;
        for (sheet, on) in &mut sheets {
            if let Some(shape) = lowest(sheet, shapes) {
                sheet.occupy(&shape);
                on.push(rank);
                placed = true;
                break;
            }
        }
        if !placed {
            let mut sheet = FreeSpace::new(&grid);
            match lowest(&sheet, shapes) {
                Some(shape) => {
                    sheet.occupy(&shape);
                    sheets.push((sheet, vec![rank]));
                }
                None => alone += 1,
            }
        }
    }
    // As the nester does: the least filled sheet emptied into the others, while that works.
    while sheets.len() > 1 {
        let area = |on: &[usize]| on.iter().map(|&r| order[r].0).sum::<f64>();
        let emptiest = (0..sheets.len())
            .min_by(|&a, &b| area(&sheets[a].1).total_cmp(&area(&sheets[b].1)).then(b.cmp(&a)))
            .expect("sheets");
        let mut others = sheets.clone();
        let (_, moving) = others.remove(emptiest);
        let all = moving.iter().all(|&rank| {
            others.iter_mut().any(|(sheet, on)| match lowest(sheet, &shapes[rank]) {
                Some(shape) => {
                    sheet.occupy(&shape);
                    on.push(rank);
                    true
                }
                None => false,
            })
        });
        if !all {
            break;
        }
        sheets = others;
    }
    sheets.len() + alone
}

/// The cells of the best free position of any of `shapes` on `sheet`, moved there.
fn lowest(sheet: &FreeSpace, shapes: &[Cells]) -> Option<Cells> {
    let mut best: Option<(f64, usize, (i32, i32))> = None;
    for (k, shape) in shapes.iter().enumerate() {
        if let Some((shift, score)) = sheet.lowest_below(shape, 1e-3, best.map(|b| b.0)) {
            best = Some((score, k, shift));
        }
    }
    best.map(|(_, k, shift)| shapes[k].shifted(shift))
}

/// The piece's cells in its quarter turns from its smallest bounding rectangle that fit the
/// sheet with a cell to spare (in scanned directions if none does, at most four of them), each
/// with its lowest corner at the origin. Turned by exact rotations (no `sin`/`cos`), so the
/// estimate is the same on every machine.
fn orientations(faces: &[Vec<DVec2>], grid: &Grid) -> Vec<Cells> {
    let points: Vec<DVec2> = faces.iter().flatten().copied().collect();
    let hull = convex_hull(&points);
    let size = DVec2::new(f64::from(grid.columns), f64::from(grid.rows)) * grid.cell;
    let fits = |r: Rotation| {
        let bounds = Bounds::of(hull.iter().map(|&p| r.apply(p)));
        let extent = bounds.size();
        (extent.x + grid.cell < size.x && extent.y + grid.cell < size.y).then_some(bounds.min)
    };
    let base = smallest_rectangle(&hull);
    let turned = |n: u32| -> Vec<(Rotation, DVec2)> {
        (0..n)
            .map(|k| base.then(Rotation::turn(k, n)))
            .filter_map(|r| Some((r, fits(r)?)))
            .take(4)
            .collect()
    };
    let mut turns = turned(4);
    if turns.is_empty() {
        turns = turned(SCAN);
    }
    // The faces' union once, its edges turned for each orientation.
    let outline = Outline::of(faces.iter().map(Vec::as_slice));
    turns
        .into_iter()
        .map(|(r, corner)| Grid::at(corner, grid.cell).cells_of(&outline.turned(r)))
        .collect()
}

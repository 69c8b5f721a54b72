//! The shelf packer: each net turned to its smallest fitting bounding box, the boxes put on
//! shelves (first fit, tallest first). Fast and correct by construction, and the floor the
//! true-shape nester is held to.

use super::{NestItem, NestOptions, Placement, SheetPlan};
use crate::diagnostic::Diagnostic;
use crate::geom::{Bounds, DVec2, Rotation, convex_hull, fit_rotation_any_angle};

/// A net turned to its smallest fitting bounding box, ready to be put on a shelf.
struct Oriented {
    item: usize,
    rotation: Rotation,
    min: DVec2,
    size: DVec2,
}

struct Shelf {
    sheet: usize,
    y: f64,
    height: f64,
    x: f64,
}

/// The smallest fitting rotation of a net and its rotated bounds, or the error that it fits in
/// no orientation.
pub(super) fn fitting_rotation(
    item: &NestItem<'_>,
    printable: DVec2,
) -> Result<(Rotation, Bounds), Diagnostic> {
    let points: Vec<DVec2> = item.net.faces.iter().flat_map(|f| f.points.iter().copied()).collect();
    let hull = convex_hull(&points);
    fit_rotation_any_angle(&hull, printable.x, printable.y).ok_or_else(|| {
        let b = Bounds::of(points.iter().copied());
        Diagnostic::error(format!(
            "strip {} ({:.1} × {:.1} mm) does not fit the printable area ({:.1} × {:.1} mm)",
            item.label,
            b.size().x,
            b.size().y,
            printable.x,
            printable.y
        ))
        .with_help("use a larger sheet or smaller margins")
    })
}

/// Packs one layer's nets; one plan per sheet. Boxes lie inside the margins and at least
/// `spacing` apart, and each net lies inside its box.
pub(super) fn pack(
    items: &[&NestItem<'_>],
    options: &NestOptions,
) -> Result<Vec<SheetPlan>, Diagnostic> {
    let printable = options.printable();
    let mut oriented = Vec::new();
    for (index, item) in items.iter().enumerate() {
        let (rotation, bounds) = fitting_rotation(item, printable)?;
        oriented.push(Oriented { item: index, rotation, min: bounds.min, size: bounds.size() });
    }
    // Tallest first; ties by input order, so the result is deterministic.
    oriented.sort_by(|a, b| b.size.y.total_cmp(&a.size.y).then(a.item.cmp(&b.item)));

    let mut sheets: Vec<SheetPlan> = Vec::new();
    let mut shelves: Vec<Shelf> = Vec::new();
    for o in &oriented {
        let fits = |s: &Shelf| s.x + o.size.x <= printable.x + 1e-9 && o.size.y <= s.height + 1e-9;
        let shelf = match shelves.iter().position(fits) {
            Some(k) => k,
            None => {
                // A new shelf under the last one of the newest sheet, or a new sheet.
                let newest = sheets.len().checked_sub(1);
                let last = shelves.iter().rev().find(|s| Some(s.sheet) == newest);
                let y = last.map(|s| s.y + s.height + options.spacing);
                let (sheet, y) = match y {
                    Some(y) if y + o.size.y <= printable.y + 1e-9 => (sheets.len() - 1, y),
                    _ => {
                        sheets.push(Vec::new());
                        (sheets.len() - 1, 0.0)
                    }
                };
                shelves.push(Shelf { sheet, y, height: o.size.y, x: 0.0 });
                shelves.len() - 1
            }
        };
        let s = &mut shelves[shelf];
        let corner = DVec2::new(options.margin + s.x, options.margin + s.y);
        s.x += o.size.x + options.spacing;
        // The box's top-left corner at `corner` (y down), the net's y-up picture kept: sheet
        // y = box top + (box height − (rotated y − min y)).
        let offset = DVec2::new(corner.x - o.min.x, corner.y + o.size.y + o.min.y);
        sheets[s.sheet].push((o.item, Placement { rotation: o.rotation, offset }));
    }
    Ok(sheets)
}

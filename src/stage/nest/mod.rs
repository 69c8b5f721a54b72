//! The `nest` stage: every net placed on sheets of its own layer, inside the margins, at least
//! `spacing` apart, turned but never mirrored.
//!
//! Two packers: `shelf.rs` puts each net's smallest bounding box on shelves (fast, and the
//! floor), `true_shape.rs` nests the nets' real outlines with jagua-rs's collision detection
//! (see `docs/architecture.md`). Both run per layer and the true-shape result is kept only when
//! it uses no more sheets than the shelves.

pub(crate) mod estimate;
mod outline;
mod raster;
mod shelf;
mod true_shape;

use crate::diagnostic::Diagnostic;
use crate::geom::{DVec2, Rotation};
use crate::stage::Layer;
use crate::stage::unfold::{Fold, Net, NetFace, TagAnchor};

/// One strip placed on a sheet. Coordinates are sheet millimetres, origin top-left, y down.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Piece {
    /// Index of the model in the project.
    pub model: usize,
    /// Index of the strip in its model's layer.
    pub strip: usize,
    /// Text of the tag (the strip id, prefixed by the model name in multi-model builds).
    pub label: String,
    /// Placed faces.
    pub faces: Vec<NetFace>,
    /// Cut segments.
    pub cuts: Vec<[DVec2; 2]>,
    /// Folds, their segments placed.
    pub folds: Vec<Fold>,
    /// Tag placement (direction in sheet coordinates).
    pub tag: TagAnchor,
    /// Mating marks, each on an edge of one of `faces`.
    #[serde(default)]
    pub marks: Vec<crate::stage::marks::PieceMark>,
}

/// One sheet of paper.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sheet {
    /// 1-based sheet number across the build (`S1`, `S2`, …).
    pub number: usize,
    /// The layer all its pieces belong to.
    pub layer: Layer,
    /// Width, mm.
    pub width: f64,
    /// Height, mm.
    pub height: f64,
    /// Margin kept free at each edge, mm.
    pub margin: f64,
    /// Pieces on it.
    pub pieces: Vec<Piece>,
}

impl Sheet {
    /// `S3`.
    pub fn id(&self) -> String {
        format!("S{}", self.number)
    }

    /// File stem of its outputs, `S3-A`.
    pub fn file_stem(&self) -> String {
        format!("S{}-{}", self.number, self.layer.letter())
    }

    /// Its SVG file, relative to the output directory: `sheets/S3-A.svg`.
    pub fn svg_path(&self) -> String {
        format!("sheets/{}.svg", self.file_stem())
    }

    /// Its PDF file, relative to the output directory: `sheets/S3-A.pdf`.
    pub fn pdf_path(&self) -> String {
        format!("sheets/{}.pdf", self.file_stem())
    }

    /// Its DXF file, relative to the output directory: `sheets/S3-A.dxf`.
    pub fn dxf_path(&self) -> String {
        format!("sheets/{}.dxf", self.file_stem())
    }

    /// Area of its pieces' faces, mm².
    pub fn face_area(&self) -> f64 {
        self.pieces
            .iter()
            .flat_map(|p| &p.faces)
            .map(|f| crate::geom::signed_area(&f.points).abs())
            .sum()
    }
}

/// All sheets of a build.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Nesting {
    /// Sheets, layer A first, then B.
    pub sheets: Vec<Sheet>,
    /// The packer whose sheets each layer got (A, B).
    pub packers: [Packer; 2],
    /// Sheets the shelf packer needed per layer: the floor the true-shape nester is held to.
    pub shelf_sheets: [usize; 2],
}

/// Bump when placements change for the same inputs.
pub const VERSION: u32 = 9;

/// Which packer lays the strips out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Packer {
    /// The nets' outlines nested with jagua-rs collision detection, with the shelves as floor.
    TrueShape,
    /// Bounding boxes on shelves only.
    Shelf,
}

impl Packer {
    /// Every packer, in manifest order.
    pub const ALL: [Packer; 2] = [Packer::TrueShape, Packer::Shelf];

    /// The manifest's name.
    pub fn name(self) -> &'static str {
        match self {
            Packer::TrueShape => "true-shape",
            Packer::Shelf => "shelf",
        }
    }
}

/// How the nester searches (`[nesting]`); the sheet comes from `[paper]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Strategy {
    /// The packer.
    pub packer: Packer,
    /// Each net may turn by k × 360° / `rotations` from its own smallest bounding rectangle.
    pub rotations: u32,
    /// Seed of the true-shape nester's pseudo-random choices.
    pub seed: u64,
    /// How hard the true-shape nester searches: whole nests tried, best kept.
    pub effort: u32,
}

impl Strategy {
    /// Default `rotations`: quarter turns.
    pub const DEFAULT_ROTATIONS: u32 = 4;
    /// Largest `rotations`.
    pub const MAX_ROTATIONS: u32 = 64;
    /// Default `seed`.
    pub const DEFAULT_SEED: u64 = 0;
    /// Default `effort`.
    pub const DEFAULT_EFFORT: u32 = 4;
    /// Largest `effort`.
    pub const MAX_EFFORT: u32 = 100;
}

impl Default for Strategy {
    fn default() -> Self {
        Strategy {
            packer: Packer::TrueShape,
            rotations: Strategy::DEFAULT_ROTATIONS,
            seed: Strategy::DEFAULT_SEED,
            effort: Strategy::DEFAULT_EFFORT,
        }
    }
}

/// What nesting reads from the project.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NestOptions {
    /// Sheet width, mm.
    pub width: f64,
    /// Sheet height, mm.
    pub height: f64,
    /// Free band at each edge, mm.
    pub margin: f64,
    /// Minimum distance between pieces, mm.
    pub spacing: f64,
    /// How to search.
    pub strategy: Strategy,
}

impl NestOptions {
    /// Width and height of the area inside the margins.
    fn printable(&self) -> DVec2 {
        DVec2::new(self.width - 2.0 * self.margin, self.height - 2.0 * self.margin)
    }
}

/// One net to place.
#[derive(Clone, Copy, Debug)]
pub struct NestItem<'a> {
    /// Model index.
    pub model: usize,
    /// Layer of the strip.
    pub layer: Layer,
    /// Strip index within the model's layer.
    pub strip: usize,
    /// The tag text.
    pub label: &'a str,
    /// The tag texts of the model's strips of this layer, by index: what mating marks show.
    pub layer_labels: &'a [String],
    /// The net.
    pub net: &'a Net,
}

/// A rigid motion from net coordinates (y up) to sheet coordinates (y down) that keeps the
/// picture unmirrored: `sheet = (x + offset.x, offset.y − y)` for `(x, y)` the rotated net point.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Placement {
    rotation: Rotation,
    offset: DVec2,
}

impl Placement {
    fn apply(&self, p: DVec2) -> DVec2 {
        let q = self.rotation.apply(p);
        DVec2::new(q.x + self.offset.x, self.offset.y - q.y)
    }
}

/// Places every net on sheets of its own layer.
///
/// The shelf packer always runs: its sheets are the result for [`Packer::Shelf`], and for
/// [`Packer::TrueShape`] the floor: a layer keeps the true-shape nest only when it needs no more
/// sheets than the shelves (and the shelves also when the nester cannot place a net at all).
/// Fails when a net fits the printable area in no orientation.
pub fn nest(items: &[NestItem<'_>], options: &NestOptions) -> Result<Nesting, Diagnostic> {
    nest_reporting(items, options, &|_| {})
}

/// Pieces placed so far while a layer nests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Placed {
    /// The layer nesting.
    pub layer: Layer,
    /// Its pieces placed so far, by the attempt furthest along.
    pub placed: usize,
    /// Its pieces.
    pub pieces: usize,
}

/// [`nest`], telling `report` the pieces placed as the true-shape nester places them (from
/// several threads; never fewer than it said before, for a layer).
pub fn nest_reporting(
    items: &[NestItem<'_>],
    options: &NestOptions,
    report: &(dyn Fn(Placed) + Sync),
) -> Result<Nesting, Diagnostic> {
    // The layers share no sheet: they nest at once, and their sheets are numbered A first.
    let layer_items = Layer::BOTH
        .map(|layer| items.iter().filter(|i| i.layer == layer).collect::<Vec<&NestItem<'_>>>());
    let (a, b) = rayon::join(
        || nest_layer(Layer::A, &layer_items[0], options, report),
        || nest_layer(Layer::B, &layer_items[1], options, report),
    );
    let mut sheets: Vec<Sheet> = Vec::new();
    let mut packers = [options.strategy.packer; 2];
    let mut shelf_sheets = [0; 2];
    for (layer, nested) in Layer::BOTH.into_iter().zip([a?, b?]) {
        packers[layer.index()] = nested.packer;
        shelf_sheets[layer.index()] = nested.shelf_sheets;
        for placements in nested.sheets {
            let mut pieces: Vec<Piece> = placements
                .iter()
                .map(|&(k, placement)| place(layer_items[layer.index()][k], &placement))
                .collect();
            // Pieces in a stable order on each sheet: by model, then strip.
            pieces.sort_by_key(|p| (p.model, p.strip));
            sheets.push(Sheet {
                number: sheets.len() + 1,
                layer,
                width: options.width,
                height: options.height,
                margin: options.margin,
                pieces,
            });
        }
    }
    debug_assert!(sheets.iter().all(|s| invariants::sheet_is_valid(s, options.spacing, 1e-6)));
    Ok(Nesting { sheets, packers, shelf_sheets })
}

/// Whether `pieces` (each its faces as flat polygons in one frame) nest as one layer on at
/// most `sheets` sheets: by the shelves, or by the true-shape nester's second or third whole
/// nest (its other two leans, made at once), for strip selection to check its quick estimate
/// where that decides. The estimate is of the first nest's kind (largest first, lowest first)
/// and a nest that fits ends the search, so this costs about a third of the layer's nest.
pub(crate) fn fits_sheets(pieces: &[&[Vec<DVec2>]], options: &NestOptions, sheets: usize) -> bool {
    let tag =
        TagAnchor { position: DVec2::ZERO, direction: DVec2::X, max_height: 0.0, max_width: 0.0 };
    let net = |faces: &[Vec<DVec2>]| Net {
        faces: faces
            .iter()
            .map(|points| NetFace {
                face: crate::mesh::FaceId(0),
                points: points.clone(),
                opening: None,
            })
            .collect(),
        cuts: Vec::new(),
        folds: Vec::new(),
        tag,
        marks: Vec::new(),
    };
    let nets: Vec<Net> = pieces.iter().map(|faces| net(faces)).collect();
    let labels: Vec<String> = (1..=nets.len()).map(|k| k.to_string()).collect();
    let items: Vec<NestItem<'_>> = (nets.iter().zip(&labels).enumerate())
        .map(|(strip, (net, label))| NestItem {
            model: 0,
            layer: Layer::A,
            strip,
            label,
            layer_labels: &labels,
            net,
        })
        .collect();
    let items: Vec<&NestItem<'_>> = items.iter().collect();
    match shelf::pack(&items, options) {
        Ok(shelves) if shelves.len() <= sheets => return true,
        Ok(_) => {}
        Err(_) => return false,
    }
    if options.strategy.packer == Packer::Shelf {
        return false;
    }
    let attempts = true_shape::Attempts {
        numbers: 1..options.strategy.effort.clamp(1, 3),
        enough: Some(sheets),
    };
    true_shape::pack_trying(&items, options, &|_| {}, attempts)
        .is_some_and(|nested| nested.len() <= sheets)
}

/// One layer's nest: its sheets' plans, the packer they came from, the shelves' sheet count.
struct LayerNest {
    sheets: Vec<SheetPlan>,
    packer: Packer,
    shelf_sheets: usize,
}

/// Nests one layer's items (see [`nest`]).
fn nest_layer(
    layer: Layer,
    items: &[&NestItem<'_>],
    options: &NestOptions,
    report: &(dyn Fn(Placed) + Sync),
) -> Result<LayerNest, Diagnostic> {
    let shelves = shelf::pack(items, options)?;
    let shelf_sheets = shelves.len();
    let pieces = items.len();
    let furthest = std::sync::atomic::AtomicUsize::new(0);
    let placed = |placed: usize| {
        let before = furthest.fetch_max(placed, std::sync::atomic::Ordering::Relaxed);
        if placed > before {
            report(Placed { layer, placed, pieces });
        }
    };
    let (sheets, packer) = match options.strategy.packer {
        Packer::Shelf => (shelves, Packer::Shelf),
        Packer::TrueShape => match true_shape::pack(items, options, &placed) {
            Some(nested) if nested.len() <= shelves.len() => (nested, Packer::TrueShape),
            _ => (shelves, Packer::Shelf),
        },
    };
    Ok(LayerNest { sheets, packer, shelf_sheets })
}

/// The pieces of one sheet: indices into the layer's items, each with its placement.
type SheetPlan = Vec<(usize, Placement)>;

/// Moves a net onto its sheet.
fn place(item: &NestItem<'_>, placement: &Placement) -> Piece {
    let segment = |s: &[DVec2; 2]| [placement.apply(s[0]), placement.apply(s[1])];
    let net = item.net;
    let d = placement.rotation.apply(net.tag.direction);
    // Sheet y runs down: flip the direction's y, and keep text reading left to right.
    let mut direction = DVec2::new(d.x, -d.y);
    if direction.x < 0.0 || (direction.x == 0.0 && direction.y > 0.0) {
        direction = -direction;
    }
    Piece {
        model: item.model,
        strip: item.strip,
        label: item.label.to_string(),
        faces: net
            .faces
            .iter()
            .map(|f| NetFace {
                face: f.face,
                points: f.points.iter().map(|&p| placement.apply(p)).collect(),
                opening: f
                    .opening
                    .as_ref()
                    .map(|o| o.iter().map(|&p| placement.apply(p)).collect()),
            })
            .collect(),
        cuts: net.cuts.iter().map(segment).collect(),
        folds: net.folds.iter().map(|f| Fold { segment: segment(&f.segment), ..*f }).collect(),
        tag: TagAnchor { position: placement.apply(net.tag.position), direction, ..net.tag },
        marks: crate::stage::marks::piece_marks(&net.marks, item.layer_labels),
    }
}

/// The nest's invariants as named predicates, exact (robust orientation tests and plain
/// distances in f64), for `debug_assert!`, tests, and the true-shape nester's own final check.
pub mod invariants {
    use crate::geom::{
        Bounds, DVec2, boundary_distance, convex_interiors_overlap, convex_separated_by,
        signed_area,
    };

    use super::Sheet;

    /// A placed face ready for the exact tests: positively oriented, with its bounds.
    #[derive(Clone, Debug)]
    pub struct PlacedFace {
        /// The face's points, counter-clockwise in the frame they are given in.
        pub points: Vec<DVec2>,
        /// Their bounds.
        pub bounds: Bounds,
    }

    impl PlacedFace {
        /// A face from its points in either orientation.
        pub fn new(points: &[DVec2]) -> PlacedFace {
            let points: Vec<DVec2> = if signed_area(points) < 0.0 {
                points.iter().rev().copied().collect()
            } else {
                points.to_vec()
            };
            PlacedFace { bounds: Bounds::of(points.iter().copied()), points }
        }
    }

    /// Every point of the faces inside the sheet's margins (`lo` to `hi` in x and y).
    pub fn inside(faces: &[PlacedFace], lo: DVec2, hi: DVec2) -> bool {
        faces.iter().all(|f| f.bounds.min.cmpge(lo).all() && f.bounds.max.cmple(hi).all())
    }

    /// Two convex faces of different pieces: interiors disjoint and at least `spacing` apart.
    pub fn faces_apart(p: &PlacedFace, q: &PlacedFace, spacing: f64) -> bool {
        let reach = DVec2::splat(spacing);
        if p.bounds.max.x + reach.x <= q.bounds.min.x
            || q.bounds.max.x + reach.x <= p.bounds.min.x
            || p.bounds.max.y + reach.y <= q.bounds.min.y
            || q.bounds.max.y + reach.y <= p.bounds.min.y
        {
            return true;
        }
        !convex_interiors_overlap(&p.points, &q.points)
            && (convex_separated_by(&p.points, &q.points, spacing)
                || boundary_distance(&p.points, &q.points) >= spacing)
    }

    /// Two pieces (their faces) at least `spacing` apart.
    pub fn pieces_apart(p: &[PlacedFace], q: &[PlacedFace], spacing: f64) -> bool {
        p.iter().all(|f| q.iter().all(|g| faces_apart(f, g, spacing)))
    }

    /// A sheet whose pieces lie inside its margins and at least `spacing` apart, both up to
    /// `tolerance` mm (the shelf packer's boxes touch the margins and each other exactly, so
    /// rounding may cross by a few ulps).
    pub fn sheet_is_valid(sheet: &Sheet, spacing: f64, tolerance: f64) -> bool {
        let pieces: Vec<Vec<PlacedFace>> = sheet
            .pieces
            .iter()
            .map(|p| p.faces.iter().map(|f| PlacedFace::new(&f.points)).collect())
            .collect();
        let lo = DVec2::splat(sheet.margin - tolerance);
        let hi = DVec2::new(sheet.width - sheet.margin, sheet.height - sheet.margin) + tolerance;
        let spacing = spacing - tolerance;
        pieces.iter().all(|p| inside(p, lo, hi))
            && pieces
                .iter()
                .enumerate()
                .all(|(i, p)| pieces[i + 1..].iter().all(|q| pieces_apart(p, q, spacing)))
    }
}

#[cfg(test)]
mod tests;

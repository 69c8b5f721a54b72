//! Stage 5, `nest`: every net placed on sheets of its own layer, inside the margins, at least
//! `spacing` apart, rotated as needed.

use crate::geom::DVec2;
use crate::stage::Layer;
use crate::stage::unfold::{NetFace, TagAnchor};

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
    /// Fold segments.
    pub folds: Vec<[DVec2; 2]>,
    /// Tag placement (direction in sheet coordinates).
    pub tag: TagAnchor,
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
}

/// All sheets of a build.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Nesting {
    /// Sheets, layer A first, then B.
    pub sheets: Vec<Sheet>,
}

use crate::diagnostic::Diagnostic;
use crate::geom::{Rotation, convex_hull, fit_rotation_any_angle};
use crate::stage::unfold::Net;

/// Bump when placements change for the same inputs.
pub const VERSION: u32 = 1;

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
    /// The net.
    pub net: &'a Net,
}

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

/// Places every net on sheets of its own layer: each net turned to the smallest bounding box
/// that fits the printable area, then shelf-packed (first fit, tallest first). Correct by
/// construction: boxes lie inside the margins and at least `spacing` apart, and each net lies
/// inside its box. True-shape nesting is a later refinement.
pub fn nest(items: &[NestItem<'_>], options: &NestOptions) -> Result<Nesting, Diagnostic> {
    let printable =
        DVec2::new(options.width - 2.0 * options.margin, options.height - 2.0 * options.margin);
    let mut sheets: Vec<Sheet> = Vec::new();
    for layer in Layer::BOTH {
        let mut oriented = Vec::new();
        for (index, item) in items.iter().enumerate().filter(|(_, i)| i.layer == layer) {
            let points: Vec<DVec2> =
                item.net.faces.iter().flat_map(|f| f.points.iter().copied()).collect();
            let hull = convex_hull(&points);
            let Some((rotation, bounds)) = fit_rotation_any_angle(&hull, printable.x, printable.y)
            else {
                let b = crate::geom::Bounds::of(points.iter().copied());
                return Err(Diagnostic::error(format!(
                    "strip {} ({:.1} × {:.1} mm) does not fit the printable area ({:.1} × {:.1} mm)",
                    item.label,
                    b.size().x,
                    b.size().y,
                    printable.x,
                    printable.y
                ))
                .with_help("use a larger sheet or smaller margins"));
            };
            oriented.push(Oriented { item: index, rotation, min: bounds.min, size: bounds.size() });
        }
        // Tallest first; ties by input order, so the result is deterministic.
        oriented.sort_by(|a, b| b.size.y.total_cmp(&a.size.y).then(a.item.cmp(&b.item)));

        let first_sheet = sheets.len();
        let mut shelves: Vec<Shelf> = Vec::new();
        for o in &oriented {
            let fits =
                |s: &Shelf| s.x + o.size.x <= printable.x + 1e-9 && o.size.y <= s.height + 1e-9;
            let shelf = match shelves.iter().position(fits) {
                Some(k) => k,
                None => {
                    // A new shelf under the last one of the newest sheet, or a new sheet.
                    let newest = (sheets.len() > first_sheet).then(|| sheets.len() - 1);
                    let last = shelves.iter().rev().find(|s| Some(s.sheet) == newest);
                    let y = last.map(|s| s.y + s.height + options.spacing);
                    let (sheet, y) = match y {
                        Some(y) if y + o.size.y <= printable.y + 1e-9 => (sheets.len() - 1, y),
                        _ => {
                            sheets.push(Sheet {
                                number: sheets.len() + 1,
                                layer,
                                width: options.width,
                                height: options.height,
                                margin: options.margin,
                                pieces: Vec::new(),
                            });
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
            let item = &items[o.item];
            sheets[s.sheet].pieces.push(place(item, o, corner));
        }
    }
    // Pieces in a stable order on each sheet: by model, then strip.
    for sheet in &mut sheets {
        sheet.pieces.sort_by_key(|p| (p.model, p.strip));
    }
    Ok(Nesting { sheets })
}

/// Moves a net into its box with top-left `corner` on the sheet (y down). The net's y-up picture
/// is kept (not mirrored): sheet y = box top + (box height − rotated net y).
fn place(item: &NestItem<'_>, o: &Oriented, corner: DVec2) -> Piece {
    let to_sheet = |p: DVec2| {
        let q = o.rotation.apply(p) - o.min;
        DVec2::new(corner.x + q.x, corner.y + (o.size.y - q.y))
    };
    let segment = |s: &[DVec2; 2]| [to_sheet(s[0]), to_sheet(s[1])];
    let net = item.net;
    let d = o.rotation.apply(net.tag.direction);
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
                points: f.points.iter().map(|&p| to_sheet(p)).collect(),
            })
            .collect(),
        cuts: net.cuts.iter().map(segment).collect(),
        folds: net.folds.iter().map(segment).collect(),
        tag: TagAnchor { position: to_sheet(net.tag.position), direction, ..net.tag },
    }
}

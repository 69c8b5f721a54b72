//! Stage 5, `nest`: every net placed on sheets of its own layer, inside the margins, at least
//! `spacing` apart, rotated as needed.

use crate::stage::Layer;
use crate::stage::unfold::{NetFace, TagAnchor};
use crate::geom::DVec2;

/// One strip placed on a sheet. Coordinates are sheet millimetres, origin top-left, y down.
#[derive(Clone, Debug, PartialEq)]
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
#[derive(Clone, Debug, PartialEq)]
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
}

/// All sheets of a build.
#[derive(Clone, Debug, PartialEq)]
pub struct Nesting {
    /// Sheets, layer A first, then B.
    pub sheets: Vec<Sheet>,
}

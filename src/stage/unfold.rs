//! Stage 4, `unfold`: each strip flattened from its layer's offset mesh, face by face from exact
//! edge lengths, and checked for self-overlap with robust predicates.

use crate::geom::DVec2;
use crate::mesh::FaceId;

/// A face laid flat.
#[derive(Clone, Debug, PartialEq)]
pub struct NetFace {
    /// The mesh face.
    pub face: FaceId,
    /// One point per face vertex, in the face's vertex order. In a net (y up) faces run
    /// counter-clockwise; on a sheet (y down) the same picture has them clockwise.
    pub points: Vec<DVec2>,
}

/// Where a strip's tag goes: inside one face, along a baseline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TagAnchor {
    /// Centre of the text.
    pub position: DVec2,
    /// Unit direction of the text baseline (left to right as read).
    pub direction: DVec2,
    /// Largest letter height that keeps the text inside the face.
    pub max_height: f64,
    /// Longest text width (mm) that keeps the text inside the face at `max_height`.
    pub max_width: f64,
}

/// One strip laid flat.
#[derive(Clone, Debug, PartialEq)]
pub struct Net {
    /// Faces in unfolding order (the root first).
    pub faces: Vec<NetFace>,
    /// Outline segments: edges that are not folds of this strip (to be cut).
    pub cuts: Vec<[DVec2; 2]>,
    /// Fold segments: edges shared by two faces of this strip (to be scored).
    pub folds: Vec<[DVec2; 2]>,
    /// Where the tag goes.
    pub tag: TagAnchor,
}

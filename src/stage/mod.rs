//! The pipeline stages, in order. Each module holds one public stage function and its output
//! type; stages are pure (no files, clock or environment) and only the driver in
//! [`crate::pipeline`] knows their order.

pub mod assembly;
pub mod dual;
pub mod folds;
pub mod guidance;
pub mod load;
pub mod marks;
pub mod material;
pub mod nest;
pub mod offset;
pub mod openings;
pub mod render;
pub mod sides;
pub mod strips;
pub mod unfold;

/// Which of the two shells a strip belongs to.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Layer {
    /// Offset outwards (+compensation/2 along the normals); its exposed side faces out.
    A,
    /// Offset inwards; its exposed side faces in.
    B,
}

impl Layer {
    /// Both layers, A first.
    pub const BOTH: [Layer; 2] = [Layer::A, Layer::B];

    /// `"A"` or `"B"`.
    pub fn letter(self) -> &'static str {
        match self {
            Layer::A => "A",
            Layer::B => "B",
        }
    }

    /// The id of this layer's strip at index `k`: `A1` for the first strip of layer A. Strip
    /// selection orders each layer by where its strips lie, so that ids survive small edits of
    /// the mesh (`docs/architecture.md`, strip ids).
    pub fn strip_id(self, k: usize) -> String {
        format!("{}{}", self.letter(), k + 1)
    }

    /// 0 for A, 1 for B (index into per-layer pairs).
    pub fn index(self) -> usize {
        self as usize
    }
}

//! twofold: Double Shell paper models from 3D surfaces.
//!
//! The Double Shell method (Leung and others, "Double Shell", see `docs/architecture.md`) makes
//! two layers of paper strips split at different seams: every fold of layer A bridges a cut of
//! layer B and vice versa, and the layers are face-glued, without tabs.
//!
//! # Steps
//!
//! A build is a chain of pure stage functions, driven by [`pipeline::build`]:
//!
//! 1. [`stage::load::load`]: mesh file bytes → validated, welded [`mesh::Mesh`] (mm).
//! 2. [`stage::dual::dual_graph`]: mesh → [`stage::dual::DualGraph`] G_C (faces, connections).
//! 3. [`stage::strips::select`]: G_C → [`stage::strips::StripSets`] G_A and G_B, each strip
//!    free of self-overlap and fitting the sheet; unconnected connections reported.
//! 4. [`stage::offset::offset`]: mesh → [`stage::offset::OffsetMeshes`], layer A at
//!    +compensation/2 along the vertex normals, layer B at −compensation/2.
//! 5. [`stage::unfold::unfold`]: strips + offset meshes → [`stage::unfold::Net`]s.
//! 6. [`stage::nest::nest`]: nets of every model → [`stage::nest::Nesting`], sheets per layer,
//!    the nets' outlines nested (jagua-rs collision detection), the shelf packer as the floor.
//! 7. [`stage::material::measure`]: the nesting → [`stage::material::MaterialUse`], sheets per
//!    layer against the area bounds, printable density, each piece's fill and turning.
//! 8. [`stage::assembly::plan`] and [`stage::render`]: sheets and the assembly plan → SVG and
//!    PDF bytes; the driver builds `layout.json` and `report.json` in the formats of [`output`].
//!
//! Each module's doc names its stage; this list is the one place that numbers them.
//!
//! The manifest is read by [`manifest`] (raw serde types, then a resolved [`manifest::Project`]).
//! [`verify`] checks a finished layout independently of the stages that made it. [`cache`] keeps
//! stage results on disk under content keys, so the driver runs only what changed.

pub mod cache;
pub mod cell_hash;
pub mod cli;
pub mod diagnostic;
pub mod flat;
pub mod geom;
pub mod manifest;
pub mod mesh;
pub mod output;
pub mod pipeline;
pub mod shapes;
pub mod stage;
pub mod union_find;
pub mod verify;

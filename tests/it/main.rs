//! twofold's integration tests, one binary (faster to link, one place to look). Modules:
//!
//! - `common`: fixtures (a hand-made project, running the pipeline on a procedural shape).
//! - `shapes_build`: procedural shapes through every stage, checked by `verify`.
mod common;
mod shapes_build;

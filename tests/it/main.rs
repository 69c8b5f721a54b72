//! twofold's integration tests, one binary (faster to link, one place to look). Modules:
//!
//! - `common`: fixtures (a hand-made project, running the pipeline on a procedural shape, running
//!   the `twofold` binary).
//! - `shapes_build`: procedural shapes through every stage, checked by `verify`.
//! - `cutter`: cutter profiles: operations' layers and colours, drag-knife dashes, overrides,
//!   custom profile files and their errors, estimates equal to the lines drawn.
//! - `examples`: every project in `projects/` built by the binary, its outputs read back.
//! - `assembly_order`: the assembly plan in zigzag and pairs order on procedural shapes.
//! - `strip_properties`: property tests (proptest) of strip selection on random meshes and
//!   sheets, every algorithm and shape.
//! - `openings`: face openings inside their faces in both layers, aligned in 3D, checked by
//!   `verify`.
//! - `incremental`: the stage cache, and outputs independent of cache, directory and threads.
//! - `mesh_mutations`: every mesh reader on fixture bytes mutated by proptest never panics.
//! - `meshes`: issue 12, real meshes in: a corpus of faulty mesh files and Blender's exports
//!   repaired, reported, refused when strict, checked by `verify` and `verify_layout.py`;
//!   broken files refused with a message under a memory limit.
//! - `lettering`: which side of the paper faces the cutter, mating marks, text boxes checked by
//!   `verify`, the assembly sheet's ids.
//! - `material`: material figures (issue 11): the report's sheets, area bounds, densities,
//!   fills and turnings recomputed from the layout on random meshes and against
//!   `../shared/tools/sheet_bound.py`; the smallest rectangle against a sweep; centrelines of
//!   straight and bent bands.
//! - `coverage`: coverage survives thickness compensation (issue 11): random triangle meshes,
//!   sheets and cards, strips selected by `auto` and `cover`, unfolded from the offset meshes
//!   with no connection lost, nets valid, ids kept; the sine wave on A3.
//! - `strip_ids`: small edits of an example's mesh keep the ids of the strips they do not touch.
//! - `cli`: the command line: exit codes, messages for broken inputs, untouched outputs, schema,
//!   reproducible bytes.
//! - `dxf`: DXF sheets read back with the `dxf` crate (millimetres, layers per operation,
//!   the SVG's lengths), and no DXF unless `[output] formats` asks for it.
//! - `watch`: `twofold watch` on real file changes: one rebuild per save, broken saves, Ctrl-C.
//! - `browser`: the live page in headless Chromium (over `cdp`, a small DevTools-protocol
//!   client): sheets, the 3D view, a save followed without reload, a broken save's error, an
//!   assembly step; screenshots in `target/tmp/live-page/`.
//! - `live_page`: `twofold watch --serve` over raw HTTP: the page, the state, the outputs, the
//!   event stream across good and broken saves, and every path leading elsewhere refused.
//! - `preview`: `preview.glb` read back with the `gltf` crate: a node per strip, its faces at
//!   its layer's offset positions, its folds as lines, its card's colour.
// Tests fail loudly on any unexpected error; unwrap is the clearest way to say so here.
#![allow(clippy::unwrap_used)]

mod assembly_order;
mod browser;
mod cdp;
mod cli;
mod common;
mod coverage;
mod cutter;
mod dxf;
mod examples;
mod incremental;
mod layout_check;
mod lettering;
mod live_page;
mod material;
mod mesh_mutations;
mod meshes;
mod openings;
mod preview;
mod shapes_build;
mod strip_ids;
mod strip_properties;
mod watch;

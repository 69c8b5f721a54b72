//! Stage 6b, `render`: sheets and the assembly plan to SVG and PDF bytes.
//!
//! TODO(helper): implementation in progress.

//! Raw manifest types (temporary stub until the manifest layer lands).
/// The manifest.
#[derive(schemars::JsonSchema, serde::Deserialize)]
pub struct Manifest {}

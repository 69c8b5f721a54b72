//! Manifest resolution. TODO(helper).
use super::Project;
use crate::diagnostic::Diagnostic;
use std::path::Path;
/// Reads and resolves a manifest file's text.
pub fn load_manifest(path: &Path, text: &str) -> Result<Project, Vec<Diagnostic>> { let _ = (path, text); Err(vec![]) }
/// Resolves raw manifest types.
pub fn resolve() {}

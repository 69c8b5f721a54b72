//! The one seam through which a build reads files: it records every path read, so watch mode
//! and cache invalidation (issue 4) know exactly what a build depended on.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

/// Reads files and remembers which.
#[derive(Debug, Default)]
pub struct Files {
    read: RefCell<Vec<PathBuf>>,
}

impl Files {
    /// A seam that has read nothing yet.
    pub fn new() -> Self {
        Files::default()
    }

    /// Reads a whole file, recording its path.
    pub fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        self.read.borrow_mut().push(path.to_path_buf());
        std::fs::read(path)
    }

    /// Every path read so far, sorted, without duplicates.
    pub fn paths(&self) -> Vec<PathBuf> {
        let mut paths = self.read.borrow().clone();
        paths.sort();
        paths.dedup();
        paths
    }
}

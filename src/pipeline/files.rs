//! The one seam through which a build reads files: it records every path read and a hash of
//! what it read, so watch mode knows what to watch and a no-op rebuild knows what a build
//! depended on.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use crate::cache::Key;

/// Reads files and remembers which, and their content's hash.
#[derive(Debug, Default)]
pub struct Files {
    read: RefCell<Vec<(PathBuf, Option<Key>)>>,
}

impl Files {
    /// A seam that has read nothing yet.
    pub fn new() -> Self {
        Files::default()
    }

    /// Reads a whole file, recording its path and the hash of its bytes (none if it could
    /// not be read).
    pub fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        self.read_hashed(path).map(|(bytes, _)| bytes)
    }

    /// [`Files::read`], also returning the hash of the bytes (computed once, for the record).
    pub fn read_hashed(&self, path: &Path) -> std::io::Result<(Vec<u8>, Key)> {
        let read = std::fs::read(path).map(|bytes| {
            let hash = Key::of(&bytes);
            (bytes, hash)
        });
        self.read.borrow_mut().push((path.to_path_buf(), read.as_ref().ok().map(|(_, h)| *h)));
        read
    }

    /// [`Files::read_hashed`] of a file of at most `limit` bytes. A larger file is not read:
    /// the error (of kind `FileTooLarge`) says its size, and its path is recorded as one that
    /// could not be read, so watch mode still sees it change.
    pub fn read_hashed_at_most(&self, path: &Path, limit: u64) -> std::io::Result<(Vec<u8>, Key)> {
        if let Ok(meta) = std::fs::metadata(path)
            && meta.len() > limit
        {
            self.read.borrow_mut().push((path.to_path_buf(), None));
            let mb = |bytes: u64| bytes.div_ceil(1 << 20);
            return Err(std::io::Error::new(
                std::io::ErrorKind::FileTooLarge,
                format!("it is {} MB, more than twofold reads ({} MB)", mb(meta.len()), mb(limit)),
            ));
        }
        self.read_hashed(path)
    }

    /// Every path read so far, sorted, without duplicates.
    pub fn paths(&self) -> Vec<PathBuf> {
        let mut paths: Vec<PathBuf> = self.read.borrow().iter().map(|(p, _)| p.clone()).collect();
        paths.sort();
        paths.dedup();
        paths
    }

    /// Every path read, sorted, with the hash of what was read; `None` if a file could not
    /// be read, or was read twice and changed in between (the build then depended on no one
    /// version of it).
    pub fn contents(&self) -> Option<Vec<(PathBuf, Key)>> {
        let mut read: Vec<(PathBuf, Key)> = self
            .read
            .borrow()
            .iter()
            .map(|(path, hash)| hash.map(|h| (path.clone(), h)))
            .collect::<Option<_>>()?;
        read.sort();
        read.dedup();
        let one_version_each = read.windows(2).all(|w| w[0].0 != w[1].0);
        one_version_each.then_some(read)
    }
}

//! The content-addressed stage cache: a stage's result stored on disk under a key that hashes
//! everything the result depends on, so an unchanged stage is read back instead of run.
//!
//! A key is BLAKE3 over canonical bytes (never `std::hash::Hash`, whose output may change
//! between Rust releases): the stage's name, its version constant, the crate version, exactly
//! the options the stage reads, and the content of its inputs. Entries are postcard bytes behind
//! a header that repeats the key and a BLAKE3 checksum of the payload; an entry that is missing,
//! truncated, corrupt or from another format is a miss (the stage runs again), never an error.
//! Entries are written to a temporary file and renamed into place, so a crash or a second build
//! writing the same entry at once leaves a whole entry or none.
//!
//! The cache directory holds a `CACHEDIR.TAG` (so backup tools skip it) and one file per entry,
//! named by the key's hex digits.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::mesh::Mesh;

/// Where the cache lives by default, relative to the manifest's directory.
pub const DEFAULT_DIR: &str = ".twofold/cache";

/// The `CACHEDIR.TAG` contents (<https://bford.info/cachedir/>).
const CACHEDIR_TAG: &str = "Signature: 8a477f597d28d172789f06886806bc55\n\
# This file is a cache directory tag created by twofold.\n\
# For information about cache directory tags see https://bford.info/cachedir/\n";

/// The first bytes of every entry: format name and version.
const MAGIC: &[u8; 16] = b"twofold-cache-01";

/// A stage result's key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Key(pub [u8; 32]);

impl Key {
    /// No key: never found, never stored.
    pub const NONE: Key = Key([0; 32]);

    /// The key as 64 hex digits.
    pub fn hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// Builds a [`Key`] from canonical bytes: every value is written with a type tag and, for
/// variable-length data, its length, so two different inputs never feed the same bytes.
pub struct KeyBuilder {
    hasher: blake3::Hasher,
    /// False once an input could not be written: the key is then [`Key::NONE`].
    sound: bool,
}

impl KeyBuilder {
    /// A key for `stage` at its `version`, under this build of twofold.
    pub fn new(stage: &str, version: u32) -> Self {
        let mut builder = KeyBuilder { hasher: blake3::Hasher::new(), sound: true };
        builder.str("twofold").str(env!("CARGO_PKG_VERSION")).str(stage).u64(u64::from(version));
        builder
    }

    /// Adds raw bytes (length first).
    pub fn bytes(&mut self, bytes: &[u8]) -> &mut Self {
        self.hasher.update(b"b");
        self.hasher.update(&(bytes.len() as u64).to_le_bytes());
        self.hasher.update(bytes);
        self
    }

    /// Adds a string.
    pub fn str(&mut self, s: &str) -> &mut Self {
        self.bytes(s.as_bytes())
    }

    /// Adds an integer.
    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.hasher.update(b"u");
        self.hasher.update(&v.to_le_bytes());
        self
    }

    /// Adds a number by its bits (so `-0.0` and `0.0` differ, and NaN never reaches here:
    /// resolution rejects it).
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.hasher.update(b"f");
        self.hasher.update(&v.to_bits().to_le_bytes());
        self
    }

    /// Adds an optional integer.
    pub fn option_u64(&mut self, v: Option<u64>) -> &mut Self {
        match v {
            Some(v) => self.hasher.update(b"S").update(&v.to_le_bytes()),
            None => self.hasher.update(b"N"),
        };
        self
    }

    /// Adds a value by its postcard bytes (deterministic: fields in order, numbers by their
    /// bits), for an upstream stage's result keyed by its content.
    pub fn serialized<T: Serialize>(&mut self, value: &T) -> &mut Self {
        match postcard::to_allocvec(value) {
            Ok(bytes) => self.bytes(&bytes),
            // Serializing plain data cannot fail; a key that cannot be made never hits.
            Err(_) => {
                self.sound = false;
                self
            }
        }
    }

    /// Adds another key (an upstream stage's result).
    pub fn key(&mut self, key: Key) -> &mut Self {
        self.hasher.update(b"k");
        self.hasher.update(&key.0);
        self
    }

    /// Adds a mesh's content: vertex positions by their bits and faces as vertex indices.
    pub fn mesh(&mut self, mesh: &Mesh) -> &mut Self {
        self.hasher.update(b"m");
        self.hasher.update(&(mesh.vertex_count() as u64).to_le_bytes());
        for v in mesh.vertices() {
            for c in v.to_array() {
                self.hasher.update(&c.to_bits().to_le_bytes());
            }
        }
        self.hasher.update(&(mesh.face_count() as u64).to_le_bytes());
        for f in mesh.face_ids() {
            let face = mesh.face(f);
            self.hasher.update(&(face.len() as u32).to_le_bytes());
            for v in face {
                self.hasher.update(&v.0.to_le_bytes());
            }
        }
        self
    }

    /// The key.
    pub fn finish(&self) -> Key {
        if self.sound { Key(*self.hasher.finalize().as_bytes()) } else { Key::NONE }
    }
}

/// The stage cache: a directory, or nothing (every lookup a miss, nothing stored).
#[derive(Clone, Debug, Default)]
pub struct Cache {
    dir: Option<PathBuf>,
}

impl Cache {
    /// A cache that stores nothing.
    pub fn disabled() -> Self {
        Cache { dir: None }
    }

    /// The cache in `dir`, created with its `CACHEDIR.TAG` if missing. A directory that cannot
    /// be created leaves the cache disabled, with the reason: the build still works.
    pub fn open(dir: &Path) -> (Self, Option<String>) {
        let tag = dir.join("CACHEDIR.TAG");
        let made = std::fs::create_dir_all(dir).and_then(|()| {
            if tag.exists() { Ok(()) } else { write_atomically(&tag, CACHEDIR_TAG.as_bytes()) }
        });
        match made {
            Ok(()) => (Cache { dir: Some(dir.to_owned()) }, None),
            Err(e) => (Cache::disabled(), Some(format!("{}: {e}", dir.display()))),
        }
    }

    /// The entry for `key`, if there is a whole, readable one.
    pub fn get<T: DeserializeOwned>(&self, key: Key) -> Option<T> {
        let dir = self.dir.as_ref().filter(|_| key != Key::NONE)?;
        let bytes = std::fs::read(dir.join(key.hex())).ok()?;
        let payload = bytes.strip_prefix(MAGIC.as_slice())?;
        let (stored_key, rest) = payload.split_at_checked(32)?;
        let (checksum, payload) = rest.split_at_checked(32)?;
        if stored_key != key.0 || checksum != blake3::hash(payload).as_bytes() {
            return None;
        }
        postcard::from_bytes(payload).ok()
    }

    /// Stores `value` under `key`. Best effort: a cache that cannot be written only costs
    /// time on the next build.
    pub fn put<T: Serialize>(&self, key: Key, value: &T) {
        let Some(dir) = self.dir.as_ref().filter(|_| key != Key::NONE) else { return };
        let Ok(payload) = postcard::to_allocvec(value) else { return };
        let mut bytes = Vec::with_capacity(MAGIC.len() + 64 + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&key.0);
        bytes.extend_from_slice(blake3::hash(&payload).as_bytes());
        bytes.extend_from_slice(&payload);
        let _ = write_atomically(&dir.join(key.hex()), &bytes);
    }
}

/// Writes `bytes` to a temporary file beside `path` and renames it into place. The temporary
/// name is unique to the process and the call, so two writers of one entry never share it.
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    static WRITES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut file| file.write_all(bytes).and_then(|()| file.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Removes a cache directory, only if it is one (holds a `CACHEDIR.TAG`). Returns whether
/// there was one.
pub fn clean(dir: &Path) -> std::io::Result<bool> {
    if !dir.join("CACHEDIR.TAG").is_file() {
        return Ok(false);
    }
    std::fs::remove_dir_all(dir)?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(stage: &str) -> Key {
        KeyBuilder::new(stage, 1).str("options").finish()
    }

    #[test]
    fn keys_differ_with_every_input() {
        let base = || KeyBuilder::new("strips", 1);
        let keys = [
            base().finish(),
            KeyBuilder::new("strips", 2).finish(),
            KeyBuilder::new("unfold", 1).finish(),
            base().f64(0.0).finish(),
            base().f64(-0.0).finish(),
            base().str("ab").str("c").finish(),
            base().str("a").str("bc").finish(),
            base().option_u64(None).finish(),
            base().option_u64(Some(0)).finish(),
        ];
        let mut sorted = keys.to_vec();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), keys.len());
        assert_eq!(base().str("x").finish(), base().str("x").finish(), "stable");
    }

    #[test]
    fn a_mesh_key_follows_geometry_not_allocation() {
        let a = crate::shapes::icosphere(1, 10.0).to_mesh();
        let b = crate::shapes::icosphere(1, 10.0).to_mesh();
        let c = crate::shapes::icosphere(1, 10.5).to_mesh();
        let k = |m: &Mesh| KeyBuilder::new("load", 1).mesh(m).finish();
        assert_eq!(k(&a), k(&b));
        assert_ne!(k(&a), k(&c));
    }

    #[test]
    fn entries_round_trip_and_damage_is_a_miss() {
        let dir = tempfile::tempdir().expect("temp dir");
        let (cache, problem) = Cache::open(&dir.path().join("cache"));
        assert!(problem.is_none());
        assert!(dir.path().join("cache/CACHEDIR.TAG").is_file());
        let value = (vec![1u32, 2, 3], String::from("strips"));
        cache.put(key("a"), &value);
        assert_eq!(cache.get::<(Vec<u32>, String)>(key("a")), Some(value.clone()));
        assert_eq!(cache.get::<(Vec<u32>, String)>(key("b")), None, "another key misses");

        let path = dir.path().join("cache").join(key("a").hex());
        let whole = std::fs::read(&path).expect("entry");
        // Truncated, one byte flipped, another entry's bytes under this name: all misses.
        std::fs::write(&path, &whole[..whole.len() - 1]).expect("write");
        assert_eq!(cache.get::<(Vec<u32>, String)>(key("a")), None);
        let mut flipped = whole.clone();
        *flipped.last_mut().expect("payload") ^= 1;
        std::fs::write(&path, &flipped).expect("write");
        assert_eq!(cache.get::<(Vec<u32>, String)>(key("a")), None);
        cache.put(key("b"), &value);
        std::fs::copy(dir.path().join("cache").join(key("b").hex()), &path).expect("copy");
        assert_eq!(cache.get::<(Vec<u32>, String)>(key("a")), None);
        // Rewritten, it hits again.
        cache.put(key("a"), &value);
        assert_eq!(cache.get::<(Vec<u32>, String)>(key("a")), Some(value));

        assert!(clean(&dir.path().join("cache")).expect("clean"));
        assert!(!dir.path().join("cache").exists());
        assert!(!clean(dir.path()).expect("not a cache"), "only tagged directories go");
    }

    #[test]
    fn a_disabled_cache_stores_nothing() {
        let cache = Cache::disabled();
        cache.put(key("a"), &1u32);
        assert_eq!(cache.get::<u32>(key("a")), None);
    }
}

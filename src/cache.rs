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
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub struct Key(pub [u8; 32]);

impl Key {
    /// No key: never found, never stored.
    pub const NONE: Key = Key([0; 32]);

    /// BLAKE3 of raw bytes (a file's content).
    pub fn of(bytes: &[u8]) -> Key {
        Key(*blake3::hash(bytes).as_bytes())
    }

    /// The key as 64 hex digits.
    pub fn hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The key from [`Key::hex`]'s digits.
    pub fn from_hex(hex: &str) -> Option<Key> {
        let bytes = hex.as_bytes();
        if bytes.len() != 64 {
            return None;
        }
        let mut key = [0u8; 32];
        for (k, pair) in bytes.chunks(2).enumerate() {
            let digits = std::str::from_utf8(pair).ok()?;
            key[k] = u8::from_str_radix(digits, 16).ok()?;
        }
        Some(Key(key))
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

/// A stage's key made of named parts (the stage and its version, each option it reads, each
/// upstream result's content hash), so that a miss can say which part changed.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct StageKey {
    stage: String,
    parts: Vec<(String, Key)>,
}

impl StageKey {
    /// The key of `stage` at its `version`, under this build of twofold, with no inputs yet.
    pub fn new(stage: &str, version: u32) -> Self {
        let version_key = KeyBuilder::new(stage, version).finish();
        StageKey { stage: stage.to_owned(), parts: vec![("twofold version".into(), version_key)] }
    }

    /// Adds an upstream result by its content hash (or its key).
    pub fn input(mut self, name: impl Into<String>, key: Key) -> Self {
        self.parts.push((name.into(), key));
        self
    }

    /// Adds an option the stage reads, by its canonical bytes.
    pub fn option<T: Serialize>(self, name: impl Into<String>, value: &T) -> Self {
        let key = KeyBuilder::new("option", 0).serialized(value).finish();
        self.input(name, key)
    }

    /// The key: all parts, in order. Not sound if any part is not.
    pub fn key(&self) -> Key {
        if self.parts.iter().any(|(_, k)| *k == Key::NONE) {
            return Key::NONE;
        }
        let mut builder = KeyBuilder::new(&self.stage, 0);
        for (name, key) in &self.parts {
            builder.str(name).key(*key);
        }
        builder.finish()
    }

    /// Names of the parts that differ from `earlier`'s (added, removed or changed), in order.
    pub fn changes_from(&self, earlier: &StageKey) -> Vec<String> {
        let mut changed: Vec<String> = self
            .parts
            .iter()
            .filter(|part| !earlier.parts.contains(part))
            .map(|(name, _)| name.clone())
            .collect();
        for (name, _) in &earlier.parts {
            if !self.parts.iter().any(|(n, _)| n == name) {
                changed.push(format!("{name} (now gone)"));
            }
        }
        changed.dedup();
        changed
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

    /// Whether entries are read and stored at all.
    pub fn is_enabled(&self) -> bool {
        self.dir.is_some()
    }

    /// The entry for `key`, if there is a whole, readable one.
    pub fn get<T: DeserializeOwned>(&self, key: Key) -> Option<T> {
        self.fetch(key).map(|(value, _)| value)
    }

    /// The entry for `key` and the hash of its content (what a downstream stage keys on).
    pub fn fetch<T: DeserializeOwned>(&self, key: Key) -> Option<(T, Key)> {
        let dir = self.dir.as_ref().filter(|_| key != Key::NONE)?;
        let bytes = std::fs::read(dir.join(key.hex())).ok()?;
        let payload = bytes.strip_prefix(MAGIC.as_slice())?;
        let (stored_key, rest) = payload.split_at_checked(32)?;
        let (checksum, payload) = rest.split_at_checked(32)?;
        if stored_key != key.0 || checksum != blake3::hash(payload).as_bytes() {
            return None;
        }
        let checksum = Key(checksum.try_into().ok()?);
        postcard::from_bytes(payload).ok().map(|value| (value, checksum))
    }

    /// Stores `value` under `key`. Best effort: a cache that cannot be written only costs
    /// time on the next build.
    pub fn put<T: Serialize>(&self, key: Key, value: &T) {
        self.store(key, value);
    }

    /// Stores `value` under `key` and returns the hash of its content, the same hash
    /// [`Cache::fetch`] returns for it later. [`Key::NONE`] when nothing is stored (a disabled
    /// cache, no key): downstream keys made from it are never looked up either.
    pub fn store<T: Serialize>(&self, key: Key, value: &T) -> Key {
        let Some(dir) = self.dir.as_ref().filter(|_| key != Key::NONE) else { return Key::NONE };
        let Ok(payload) = postcard::to_allocvec(value) else { return Key::NONE };
        let checksum = blake3::hash(&payload);
        let mut bytes = Vec::with_capacity(MAGIC.len() + 64 + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&key.0);
        bytes.extend_from_slice(checksum.as_bytes());
        bytes.extend_from_slice(&payload);
        let _ = write_atomically(&dir.join(key.hex()), &bytes);
        Key(*checksum.as_bytes())
    }

    /// Why a stage that `scope` names (`"sine/strips"`) had to be built: the parts of its key
    /// that differ from the last time it ran, as the cache recorded then (`"mesh changed"`). Records the key for
    /// the next run (built or not), writing only when it changed. Empty with a disabled cache.
    pub fn explain(&self, scope: &str, key: &StageKey, built: bool) -> Vec<String> {
        let Some(dir) = &self.dir else { return Vec::new() };
        let record =
            dir.join("last").join(KeyBuilder::new("last-run", 0).str(scope).finish().hex());
        let earlier = std::fs::read(&record)
            .ok()
            .and_then(|bytes| postcard::from_bytes::<StageKey>(&bytes).ok());
        if earlier.as_ref() != Some(key)
            && let Ok(bytes) = postcard::to_allocvec(key)
        {
            let _ = std::fs::create_dir_all(dir.join("last"))
                .and_then(|()| write_atomically(&record, &bytes));
        }
        if !built {
            return Vec::new();
        }
        match earlier {
            None => vec!["not built before with this cache".into()],
            Some(earlier) => {
                let changes = key.changes_from(&earlier);
                if changes.is_empty() {
                    vec!["its cache entry was missing or damaged".into()]
                } else {
                    changes.into_iter().map(|name| format!("{name} changed")).collect()
                }
            }
        }
    }
}

/// Writes `bytes` to a temporary file beside `path` and renames it into place. The temporary
/// name is unique to the process and the call, so two writers of one entry never share it.
/// Not flushed to disk: after a crash an entry may be torn, and its checksum makes it a miss,
/// so flushing would only slow every cold build (by several milliseconds per entry).
fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    static WRITES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut file| file.write_all(bytes))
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

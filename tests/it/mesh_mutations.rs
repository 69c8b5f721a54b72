//! Issue 12: every mesh reader, and the repair step after it, on real fixture bytes mutated by
//! proptest (bytes flipped or replaced, the file truncated, bytes inserted or deleted, runs of
//! 0xff written): an error or a mesh, never a panic. Each reader gets its own test, so a
//! failure names the format; `PROPTEST_CASES` sets the cases per reader (a long run:
//! `PROPTEST_CASES=100000 cargo test --test it mesh_mutations`).

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

use twofold::manifest::{MeshFormat, RepairMode, RepairOptions};
use twofold::stage::load::{self, LoadOptions};

/// Cases per reader in CI: nine readers, a few thousand cases in all, well under a minute.
const CASES: u32 = 400;

/// One change to the bytes; positions are taken modulo the length at the time.
#[derive(Clone, Debug)]
enum Mutation {
    Flip {
        at: usize,
        bit: u8,
    },
    Set {
        at: usize,
        byte: u8,
    },
    Truncate {
        at: usize,
    },
    Insert {
        at: usize,
        byte: u8,
    },
    Delete {
        at: usize,
    },
    /// A run of 0xff bytes, which turns counts and lengths huge.
    Saturate {
        at: usize,
        len: usize,
    },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(at, bit)| Mutation::Flip { at, bit }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Set { at, byte }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Insert { at, byte }),
        any::<usize>().prop_map(|at| Mutation::Delete { at }),
        (any::<usize>(), 1usize..9).prop_map(|(at, len)| Mutation::Saturate { at, len }),
    ]
}

fn apply(bytes: &mut Vec<u8>, mutation: &Mutation) {
    let len = bytes.len().max(1);
    match *mutation {
        Mutation::Flip { at, bit } => {
            if let Some(b) = bytes.get_mut(at % len) {
                *b ^= 1 << bit;
            }
        }
        Mutation::Set { at, byte } => {
            if let Some(b) = bytes.get_mut(at % len) {
                *b = byte;
            }
        }
        Mutation::Truncate { at } => bytes.truncate(at % len),
        Mutation::Insert { at, byte } => bytes.insert(at % (bytes.len() + 1), byte),
        Mutation::Delete { at } => {
            if !bytes.is_empty() {
                bytes.remove(at % len);
            }
        }
        Mutation::Saturate { at, len: run } => {
            let start = at % len;
            for b in bytes.iter_mut().skip(start).take(run) {
                *b = 0xff;
            }
        }
    }
}

fn fixture(name: &str) -> Vec<u8> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Loads `bytes`, mutated, as `format` under both repair modes, many times over.
fn never_panics(format: MeshFormat, valid: Vec<u8>) {
    let no_resources = |uri: &str| -> std::io::Result<Vec<u8>> {
        Err(std::io::Error::new(std::io::ErrorKind::NotFound, uri.to_owned()))
    };
    let options = |mode| LoadOptions {
        format,
        scale: 1.0,
        repair: RepairOptions { mode, min_part_faces: 3 },
        compensation: 0.3,
        split_polygons: false,
    };
    assert!(load::load(&valid, &no_resources, &options(RepairMode::Auto)).is_ok(), "{format:?}");
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(CASES);
    let mut runner =
        TestRunner::new(Config { cases, failure_persistence: None, ..Config::default() });
    let strategy = (proptest::collection::vec(mutation(), 1..5), any::<bool>());
    let result = runner.run(&strategy, |(mutations, strict)| {
        let mut bytes = valid.clone();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        let mode = if strict { RepairMode::Strict } else { RepairMode::Auto };
        // Any result is fine; a panic fails the case (proptest catches it and shrinks).
        let _ = load::load(&bytes, &no_resources, &options(mode));
        Ok(())
    });
    if let Err(failure) = result {
        panic!("{format:?}: {failure}");
    }
}

#[test]
fn obj_reader_never_panics() {
    never_panics(MeshFormat::Obj, fixture("mutations/l.obj"));
}

#[test]
fn stl_ascii_reader_never_panics() {
    never_panics(MeshFormat::Stl, fixture("mutations/tetrahedron-ascii.stl"));
}

#[test]
fn stl_binary_reader_never_panics() {
    never_panics(MeshFormat::Stl, fixture("blender/cone.stl"));
}

#[test]
fn gltf_reader_never_panics() {
    never_panics(MeshFormat::Gltf, fixture("mutations/prism.gltf"));
}

#[test]
fn glb_reader_never_panics() {
    never_panics(MeshFormat::Gltf, fixture("blender/cylinder.glb"));
}

#[test]
fn ply_ascii_reader_never_panics() {
    never_panics(MeshFormat::Ply, fixture("mutations/l-ascii.ply"));
}

#[test]
fn ply_little_endian_reader_never_panics() {
    never_panics(MeshFormat::Ply, fixture("blender/ico-sphere.ply"));
}

#[test]
fn ply_big_endian_reader_never_panics() {
    never_panics(MeshFormat::Ply, fixture("mutations/l-be.ply"));
}

#[test]
fn off_reader_never_panics() {
    never_panics(MeshFormat::Off, fixture("mutations/frame.off"));
}

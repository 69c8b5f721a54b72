//! A hash map for integer grid cells, shared by the stages that bucket points or faces in a
//! grid (welding a mesh's vertices, a patch's collision grid).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A map keyed by grid cells. Use it only for lookups, never iterate it into an output: its
/// order is the hash's.
pub type CellMap<K, V> = HashMap<K, V, BuildHasherDefault<CellHasher>>;

/// A hash of grid cells by multiply and rotate (as rustc's `FxHasher`): cells are small
/// integer tuples from the mesh itself, which need no defence against chosen collisions.
#[derive(Default)]
pub struct CellHasher(u64);

impl Hasher for CellHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbouring_cells_hash_apart_and_the_map_finds_each() {
        let mut map: CellMap<(i64, i64, i64), usize> = CellMap::default();
        let cells: Vec<(i64, i64, i64)> = (-3..3)
            .flat_map(|x| (-3..3).flat_map(move |y| (-3..3).map(move |z| (x, y, z))))
            .collect();
        for (k, &c) in cells.iter().enumerate() {
            map.insert(c, k);
        }
        assert_eq!(map.len(), cells.len());
        for (k, c) in cells.iter().enumerate() {
            assert_eq!(map.get(c), Some(&k));
        }
        let hash = |c: (i64, i64, i64)| {
            let mut h = CellHasher::default();
            std::hash::Hash::hash(&c, &mut h);
            h.finish()
        };
        let mut hashes: Vec<u64> = cells.iter().map(|&c| hash(c)).collect();
        hashes.sort_unstable();
        hashes.dedup();
        assert_eq!(hashes.len(), cells.len(), "no two of these cells collide");
    }
}

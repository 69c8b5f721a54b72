//! Stable strip ids (issue 4): a small edit of a mesh keeps the ids of the strips it does not
//! touch. An example is built by the binary, its mesh file edited (a vertex moved, a quad's
//! diagonal flipped, the face list shuffled), built again, and the two `layout.json` compared:
//! faces matched by their vertex positions, strips by their sets of faces.

use std::collections::BTreeMap;
use std::path::Path;

use twofold::output::{Layout, LayoutModel, LayoutStrip};

use crate::common::{copy_example, twofold};

/// A mesh file of the examples: `v x y z` and `f a b c` lines (1-based), comments kept.
#[derive(Clone)]
struct Obj {
    comments: Vec<String>,
    vertices: Vec<[f64; 3]>,
    faces: Vec<Vec<usize>>,
}

impl Obj {
    fn read(path: &Path) -> Obj {
        let text = std::fs::read_to_string(path).unwrap();
        let mut obj = Obj { comments: Vec::new(), vertices: Vec::new(), faces: Vec::new() };
        for line in text.lines() {
            let mut words = line.split_whitespace();
            match words.next() {
                Some("v") => {
                    let p: Vec<f64> = words.map(|w| w.parse().unwrap()).collect();
                    obj.vertices.push([p[0], p[1], p[2]]);
                }
                Some("f") => {
                    obj.faces.push(words.map(|w| w.parse::<usize>().unwrap() - 1).collect())
                }
                _ => obj.comments.push(line.to_owned()),
            }
        }
        obj
    }

    fn write(&self, path: &Path) {
        let mut text = self.comments.join("\n");
        for [x, y, z] in &self.vertices {
            text += &format!("\nv {x} {y} {z}");
        }
        for face in &self.faces {
            let corners: Vec<String> = face.iter().map(|v| (v + 1).to_string()).collect();
            text += &format!("\nf {}", corners.join(" "));
        }
        std::fs::write(path, text + "\n").unwrap();
    }

    /// Every edge (smaller vertex first) with the faces on it.
    fn edges(&self) -> BTreeMap<(usize, usize), Vec<usize>> {
        let mut edges: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
        for (f, face) in self.faces.iter().enumerate() {
            for (i, &a) in face.iter().enumerate() {
                let b = face[(i + 1) % face.len()];
                edges.entry((a.min(b), a.max(b))).or_default().push(f);
            }
        }
        edges
    }

    fn mean_edge(&self) -> f64 {
        let edges = self.edges();
        let length = |&(a, b): &(usize, usize)| {
            let (p, q) = (self.vertices[a], self.vertices[b]);
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        };
        edges.keys().map(length).sum::<f64>() / edges.len() as f64
    }

    /// The point at fractions `at` of the bounding box.
    fn point(&self, at: [f64; 3]) -> [f64; 3] {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        [0, 1, 2].map(|k| lo[k] + at[k] * (hi[k] - lo[k]))
    }

    /// Edit (a): the interior vertex nearest `at` (fractions of the bounding box) moved by 5 %
    /// of the mean edge length.
    fn move_vertex(&self, at: [f64; 3]) -> Obj {
        let target = self.point(at);
        let mut boundary = vec![false; self.vertices.len()];
        for ((a, b), faces) in self.edges() {
            if faces.len() == 1 {
                boundary[a] = true;
                boundary[b] = true;
            }
        }
        let v = (0..self.vertices.len())
            .filter(|&v| !boundary[v])
            .min_by(|&u, &v| {
                distance(self.vertices[u], target).total_cmp(&distance(self.vertices[v], target))
            })
            .unwrap();
        let step = 0.05 * self.mean_edge() / 14f64.sqrt();
        let mut moved = self.clone();
        for (k, d) in [1.0, 2.0, -3.0].into_iter().enumerate() {
            moved.vertices[v][k] += step * d;
        }
        moved
    }

    /// Edit (b): the interior edge whose midpoint is nearest `at` (fractions of the bounding
    /// box) flipped: its two triangles replaced by the two across the other diagonal of their
    /// quad, appended at the end of the face list. With `diagonals`, only edges that are the
    /// longest of both their triangles count: the diagonals of a grid of quads split in two.
    fn flip_edge(&self, at: [f64; 3], diagonals: bool) -> Obj {
        let target = self.point(at);
        let edges = self.edges();
        let midpoint = |(a, b): (usize, usize)| {
            let (p, q) = (self.vertices[a], self.vertices[b]);
            [0, 1, 2].map(|k| (p[k] + q[k]) / 2.0)
        };
        let longest = |f: usize| {
            let face = &self.faces[f];
            let edge = |i: usize| (face[i].min(face[(i + 1) % 3]), face[i].max(face[(i + 1) % 3]));
            let length = |(a, b): (usize, usize)| distance(self.vertices[a], self.vertices[b]);
            (0..3).map(edge).max_by(|&e, &g| length(e).total_cmp(&length(g))).unwrap()
        };
        let (&(a, b), faces) = edges
            .iter()
            .filter(|(_, faces)| faces.len() == 2)
            .filter(|&(&e, faces)| !diagonals || faces.iter().all(|&f| longest(f) == e))
            .min_by(|x, y| {
                distance(midpoint(*x.0), target).total_cmp(&distance(midpoint(*y.0), target))
            })
            .unwrap();
        // Orient: `first` runs a → b, `second` b → a; c and d are their third corners.
        let runs = |f: usize, from: usize, to: usize| {
            let face = &self.faces[f];
            let i = face.iter().position(|&v| v == from).unwrap();
            face[(i + 1) % 3] == to
        };
        let (first, second) =
            if runs(faces[0], a, b) { (faces[0], faces[1]) } else { (faces[1], faces[0]) };
        let third = |f: usize| *self.faces[f].iter().find(|&&v| v != a && v != b).unwrap();
        let (c, d) = (third(first), third(second));
        assert!(!edges.contains_key(&(c.min(d), c.max(d))), "the new diagonal is not an edge yet");
        let mut flipped = self.clone();
        flipped.faces = (0..self.faces.len())
            .filter(|&f| f != first && f != second)
            .map(|f| self.faces[f].clone())
            .collect();
        // The quad a d b c, split along d c.
        flipped.faces.extend([vec![a, d, c], vec![d, b, c]]);
        flipped
    }

    /// Edit (c): the faces listed in a (seeded) random order, the same geometry.
    fn shuffle_faces(&self, seed: u64) -> Obj {
        let mut state = seed;
        let mut next = || {
            // splitmix64
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        let mut shuffled = self.clone();
        for i in (1..shuffled.faces.len()).rev() {
            let j = (next() % (i as u64 + 1)) as usize;
            shuffled.faces.swap(i, j);
        }
        shuffled
    }
}

fn distance(p: [f64; 3], q: [f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// A face as its sorted vertex positions (bits), which identify it across meshes.
type FaceKey = Vec<[u64; 3]>;

/// Builds the project in `dir` (without the cache); returns its only model in `layout.json`.
fn build(dir: &Path) -> LayoutModel {
    let run = twofold(dir, &["build", "twofold.toml", "--quiet", "--no-cache"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let layout: Layout =
        serde_json::from_slice(&std::fs::read(dir.join("out/layout.json")).unwrap()).unwrap();
    layout.models.into_iter().next().unwrap()
}

/// Per layer, each strip's id by its set of faces.
fn strips_by_faces(model: &LayoutModel) -> [BTreeMap<Vec<FaceKey>, String>; 2] {
    let keys: Vec<FaceKey> = model
        .faces
        .iter()
        .map(|face| {
            let mut key: FaceKey =
                face.iter().map(|&v| model.vertices[v as usize].map(|x| x.0.to_bits())).collect();
            key.sort_unstable();
            key
        })
        .collect();
    let by_faces = |strips: &[LayoutStrip]| {
        strips
            .iter()
            .map(|s| {
                let mut faces: Vec<FaceKey> =
                    s.faces.iter().map(|&f| keys[f as usize].clone()).collect();
                faces.sort_unstable();
                (faces, s.id.clone())
            })
            .collect()
    };
    [by_faces(&model.layers.a.strips), by_faces(&model.layers.b.strips)]
}

/// What an edit kept: strips before it, strips whose faces it left as they were, and (of
/// those, in layers of as many strips as before) strips with another id after it, listed.
struct Kept {
    strips: usize,
    unchanged: usize,
    renamed: Vec<(String, String)>,
}

fn compare(before: &LayoutModel, after: &LayoutModel) -> Kept {
    let (before, after) = (strips_by_faces(before), strips_by_faces(after));
    let mut kept = Kept { strips: 0, unchanged: 0, renamed: Vec::new() };
    for (old, new) in before.iter().zip(&after) {
        kept.strips += old.len();
        // A layer that gained or lost a strip renumbers every strip after it (ids are dense,
        // docs/architecture.md "Strip ids"): only layers of as many strips keep every id.
        let same_count = old.len() == new.len();
        for (faces, id) in old {
            if let Some(new_id) = new.get(faces) {
                kept.unchanged += 1;
                if new_id != id && same_count {
                    kept.renamed.push((id.clone(), new_id.clone()));
                }
            }
        }
    }
    kept
}

/// An edit of a mesh: its name, the edit, and the least share of strips it leaves unchanged.
type Edit<'a> = (&'a str, &'a dyn Fn(&Obj) -> Obj, f64);

/// Builds `example`, then each edit of its mesh (from the original); checks that every strip
/// whose faces an edit did not change keeps its id, and that at least `floor` of the strips are
/// unchanged.
fn check(example: &str, mesh: &str, edits: &[Edit<'_>]) {
    let project = copy_example(example);
    let dir = project.path();
    let original = Obj::read(&dir.join(mesh));
    let base = build(dir);
    for (name, edit, floor) in edits {
        edit(&original).write(&dir.join(mesh));
        let kept = compare(&base, &build(dir));
        let share = kept.unchanged as f64 / kept.strips as f64;
        eprintln!("{example} {name}: {} of {} strips unchanged", kept.unchanged, kept.strips);
        assert!(kept.renamed.is_empty(), "{example} {name}: renamed {:?}", kept.renamed);
        assert!(
            share >= *floor,
            "{example} {name}: {} of {} unchanged",
            kept.unchanged,
            kept.strips
        );
    }
}

// Measured on these sites: hypar-342 32 of 36 strips unchanged after either vertex move, 34 of
// 36 after the flip; the sine wave 54 of 58 after the move, 56 of 58 after the flip; shuffles
// change nothing. The floors leave a margin. Over 8 random sites per example and edit
// (`docs/architecture.md`, strip ids), every unchanged strip kept its id after 40 of 40 vertex
// moves, but only after 30 of 40 flips of any edge: the rest made the selection itself give a
// layer another number of strips, which renumbers every strip after the new one. The sine
// wave's flip is of a quad's diagonal (a re-triangulation); flipping one of its grid lines
// instead breaks the grid and changes the strips throughout. The hypar's flip is of an edge
// inside a row (a hypar's are a triangular tiling, without quads); one across two rows also
// re-selects everything.

#[test]
fn issue_4_small_edits_of_a_hypar_keep_the_ids_of_the_strips_they_do_not_touch() {
    check(
        "hypar-342",
        "hypar.obj",
        &[
            ("vertex moved", &|m: &Obj| m.move_vertex([0.5, 0.5, 0.5]), 0.85),
            ("vertex moved near an edge", &|m: &Obj| m.move_vertex([0.1, 0.7, 0.5]), 0.85),
            ("edge flipped", &|m: &Obj| m.flip_edge([0.7, 0.3, 0.5], false), 0.85),
            ("faces shuffled", &|m: &Obj| m.shuffle_faces(4), 1.0),
        ],
    );
}

#[test]
fn issue_4_small_edits_of_the_sine_wave_keep_the_ids_of_the_strips_they_do_not_touch() {
    check(
        "sine-wave",
        "wave.obj",
        &[
            ("vertex moved", &|m: &Obj| m.move_vertex([0.5, 0.5, 0.5]), 0.9),
            ("diagonal flipped", &|m: &Obj| m.flip_edge([0.3, 0.2, 0.5], true), 0.9),
            ("faces shuffled", &|m: &Obj| m.shuffle_faces(4), 1.0),
        ],
    );
}

#[test]
fn issue_4_the_icosphere_keeps_its_strips_when_its_faces_are_shuffled() {
    // A closed mesh: the cover algorithm's seeds are extreme faces, found by position.
    check("icosphere", "sphere.obj", &[("faces shuffled", &|m: &Obj| m.shuffle_faces(9), 1.0)]);
}

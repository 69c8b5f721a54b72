//! Procedural meshes as plain data: the paper's example surfaces and small test fixtures.
//!
//! A [`MeshData`] is a vertex list and a face list with no invariants beyond "indices are in
//! range", so generators stay simple; [`MeshData::to_mesh`] hands it to the rest of the crate and
//! [`MeshData::to_obj`] writes it as the mesh file of an example project
//! (`examples/generate_projects.rs`). Every generator emits faces counter-clockwise seen from
//! outside (closed shapes) or from +z (height fields), in millimetres.
//!
//! Coordinates use only `+ - * / sqrt`, which IEEE 754 rounds identically everywhere. The sine
//! wave and the torus cannot avoid `sin`/`cos`; those generators allow the banned methods
//! explicitly. That is safe for determinism because the generated files are committed: a build
//! reads the `.obj` bytes, never a platform's trigonometry.

use glam::DVec3;

use crate::mesh::Mesh;

/// A polygon mesh as plain data: positions in millimetres and faces as 0-based vertex indices,
/// counter-clockwise seen from the side the face's normal points to.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshData {
    /// Vertex positions (mm).
    pub vertices: Vec<DVec3>,
    /// Faces as lists of indices into `vertices`, counter-clockwise around the outward normal.
    pub faces: Vec<Vec<u32>>,
}

impl MeshData {
    /// Wavefront OBJ text: each line of `header` as a `# ` comment, then `v x y z` lines (at most
    /// six decimals, trailing zeros trimmed) and `f a b c …` lines (1-based indices).
    pub fn to_obj(&self, header: &str) -> String {
        let mut out = String::new();
        for line in header.lines() {
            if line.is_empty() {
                out.push_str("#\n");
            } else {
                out.push_str("# ");
                out.push_str(line);
                out.push('\n');
            }
        }
        for v in &self.vertices {
            out.push_str(&format!(
                "v {} {} {}\n",
                format_coordinate(v.x),
                format_coordinate(v.y),
                format_coordinate(v.z)
            ));
        }
        for face in &self.faces {
            out.push('f');
            for &index in face {
                out.push_str(&format!(" {}", index + 1));
            }
            out.push('\n');
        }
        out
    }

    /// The shape as a validated [`Mesh`]. Generators build meshes that are manifold and
    /// consistently oriented by construction; the tests below check that.
    pub fn to_mesh(&self) -> Mesh {
        Mesh::new_validated(self.vertices.clone(), &self.faces)
    }
}

/// Formats a coordinate with at most six decimals, trailing zeros (and a bare point) trimmed,
/// and negative zero written as `0`, so equal geometry gives equal bytes.
fn format_coordinate(value: f64) -> String {
    let text = format!("{value:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" { "0".to_string() } else { text.to_string() }
}

/// The hyperbolic paraboloid of the paper's Table 1: a 200 × 200 mm footprint centred at the
/// origin, z = 40 · (x/100) · (y/100) (corners at ±40 mm), with a triangular tiling of `rows`
/// rows of `rows + 1` triangles each.
///
/// The horizontal lines (y constant, 200/`rows` apart) alternate between `rows/2 + 1` vertices
/// at x = 0, w, 2w, … and `rows/2 + 2` vertices at x = 0, w/2, 3w/2, …, 200 (w = 200/(rows/2),
/// measured from the left edge), so neighbouring rows are staggered by half a column and the
/// boundary stays straight with half triangles at the row ends. `rows` = 10, 18 and 30 give the
/// paper's 110, 342 and 930 triangles.
///
/// # Panics
///
/// If `rows` is odd or zero: the tiling needs whole columns on the unstaggered lines.
pub fn hypar_triangular(rows: usize) -> MeshData {
    assert!(rows >= 2 && rows.is_multiple_of(2), "hypar rows must be even and positive");
    let columns = rows / 2;
    // Positions along a line in half-column units (0..=2 * columns): integers, so the zipper
    // below compares exact keys rather than floats.
    let plain: Vec<usize> = (0..=columns).map(|k| 2 * k).collect();
    let staggered: Vec<usize> = std::iter::once(0)
        .chain((0..columns).map(|k| 2 * k + 1))
        .chain(std::iter::once(2 * columns))
        .collect();
    let half_column = 200.0 / (2 * columns) as f64;
    let row_height = 200.0 / rows as f64;

    let mut vertices = Vec::new();
    // For each line: (first vertex index, half-column keys).
    let mut lines: Vec<(u32, &[usize])> = Vec::with_capacity(rows + 1);
    for line in 0..=rows {
        let keys: &[usize] = if line % 2 == 0 { &plain } else { &staggered };
        lines.push((vertices.len() as u32, keys));
        let y = -100.0 + line as f64 * row_height;
        for &key in keys {
            let x = -100.0 + key as f64 * half_column;
            vertices.push(DVec3::new(x, y, x * y / 250.0));
        }
    }

    let mut faces = Vec::with_capacity(rows * (rows + 1));
    for pair in lines.windows(2) {
        let (lower_start, lower) = pair[0];
        let (upper_start, upper) = pair[1];
        zip_lines(lower_start, lower, upper_start, upper, &mut faces);
    }
    MeshData { vertices, faces }
}

/// Triangulates the band between two polylines running in +x, `lower` below `upper` in y, by
/// always advancing the line whose next vertex lies further left (ties: the lower line).
/// Triangles come out counter-clockwise seen from +z.
fn zip_lines(
    lower_start: u32,
    lower: &[usize],
    upper_start: u32,
    upper: &[usize],
    faces: &mut Vec<Vec<u32>>,
) {
    let (mut i, mut j) = (0, 0);
    while i + 1 < lower.len() || j + 1 < upper.len() {
        let advance_lower =
            j + 1 == upper.len() || (i + 1 < lower.len() && lower[i + 1] <= upper[j + 1]);
        let (l, u) = (lower_start + i as u32, upper_start + j as u32);
        if advance_lower {
            faces.push(vec![l, l + 1, u]);
            i += 1;
        } else {
            faces.push(vec![l, u + 1, u]);
            j += 1;
        }
    }
}

/// The paper's Figure 15 surface: a 400 × 800 × 150 mm diminishing sine wave of 1380 triangles.
///
/// A height field over x ∈ [0, 400] (width) and y ∈ [0, 800] (length), sampled on a 23 × 30 grid
/// of quads, each split along the same diagonal (a regular valence-6 grid). The wave runs along
/// the length for one and a half periods; its amplitude shrinks along the length (the
/// "diminishing") and, more gently, across the width, which gives the surface the non-zero
/// Gaussian curvature the paper credits for its rigidity (a wave depending on y alone would be
/// developable). Heights are then scaled to span exactly 0..150 mm over the vertices.
#[allow(clippy::disallowed_methods)] // sin: the generated file is committed, so platform trig
// differences never reach a build.
pub fn sine_wave() -> MeshData {
    const ACROSS: usize = 23;
    const ALONG: usize = 30;
    const WIDTH: f64 = 400.0;
    const LENGTH: f64 = 800.0;
    const HEIGHT: f64 = 150.0;
    const PERIODS: f64 = 1.5;

    let mut vertices = Vec::with_capacity((ACROSS + 1) * (ALONG + 1));
    for j in 0..=ALONG {
        let y = LENGTH * j as f64 / ALONG as f64;
        for i in 0..=ACROSS {
            let x = WIDTH * i as f64 / ACROSS as f64;
            let amplitude = (1.0 - 0.75 * y / LENGTH) * (1.0 - 0.3 * x / WIDTH);
            let z = amplitude * (std::f64::consts::TAU * PERIODS * y / LENGTH).sin();
            vertices.push(DVec3::new(x, y, z));
        }
    }
    let (low, high) = vertices
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), v| (low.min(v.z), high.max(v.z)));
    for v in &mut vertices {
        v.z = HEIGHT * (v.z - low) / (high - low);
    }
    MeshData { vertices, faces: grid_triangles(ACROSS, ALONG) }
}

/// Triangles of an `across` × `along` grid of quads over vertices numbered row by row
/// (`(across + 1)` per row), every quad split along the same diagonal, counter-clockwise seen
/// from +z when rows advance in +y and columns in +x.
fn grid_triangles(across: usize, along: usize) -> Vec<Vec<u32>> {
    let stride = across as u32 + 1;
    let mut faces = Vec::with_capacity(2 * across * along);
    for j in 0..along as u32 {
        for i in 0..across as u32 {
            let a = j * stride + i;
            let (b, c, d) = (a + 1, a + stride + 1, a + stride);
            faces.push(vec![a, b, c]);
            faces.push(vec![a, c, d]);
        }
    }
    faces
}

/// An icosphere: the regular icosahedron with every triangle split into four `subdivisions`
/// times (20 · 4^subdivisions faces), every vertex projected onto the sphere of `radius` about
/// the origin, faces counter-clockwise seen from outside. Needs only `sqrt`.
pub fn icosphere(subdivisions: u32, radius: f64) -> MeshData {
    let phi = (1.0 + 5.0_f64.sqrt()) / 2.0;
    let mut vertices: Vec<DVec3> = [
        (-1.0, phi, 0.0),
        (1.0, phi, 0.0),
        (-1.0, -phi, 0.0),
        (1.0, -phi, 0.0),
        (0.0, -1.0, phi),
        (0.0, 1.0, phi),
        (0.0, -1.0, -phi),
        (0.0, 1.0, -phi),
        (phi, 0.0, -1.0),
        (phi, 0.0, 1.0),
        (-phi, 0.0, -1.0),
        (-phi, 0.0, 1.0),
    ]
    .into_iter()
    .map(|(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        // Midpoints keyed by their (sorted) edge; a BTreeMap keeps numbering independent of
        // hashing, so the output is byte-identical run to run.
        let mut midpoints = std::collections::BTreeMap::new();
        let mut midpoint = |a: u32, b: u32, vertices: &mut Vec<DVec3>| -> u32 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let m = (vertices[a as usize] + vertices[b as usize]).normalize();
                vertices.push(m);
                vertices.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut vertices);
            let bc = midpoint(b, c, &mut vertices);
            let ca = midpoint(c, a, &mut vertices);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    MeshData {
        vertices: vertices.into_iter().map(|v| v * radius).collect(),
        faces: faces.into_iter().map(Vec::from).collect(),
    }
}

/// A torus about the z axis: `major_segments` steps around the axis, `minor_segments` around the
/// tube, each quad split into two triangles (2 · major · minor faces), outward counter-clockwise.
#[allow(clippy::disallowed_methods)] // sin, cos: the generated files are committed, so platform
// trig differences never reach a build.
pub fn torus(
    major_segments: u32,
    minor_segments: u32,
    major_radius: f64,
    minor_radius: f64,
) -> MeshData {
    let mut vertices = Vec::with_capacity((major_segments * minor_segments) as usize);
    for i in 0..major_segments {
        let u = std::f64::consts::TAU * f64::from(i) / f64::from(major_segments);
        for j in 0..minor_segments {
            let v = std::f64::consts::TAU * f64::from(j) / f64::from(minor_segments);
            let ring = major_radius + minor_radius * v.cos();
            vertices.push(DVec3::new(ring * u.cos(), ring * u.sin(), minor_radius * v.sin()));
        }
    }
    let index = |i: u32, j: u32| (i % major_segments) * minor_segments + j % minor_segments;
    let mut faces = Vec::with_capacity(2 * (major_segments * minor_segments) as usize);
    for i in 0..major_segments {
        for j in 0..minor_segments {
            // u grows counter-clockwise about +z, v grows from the outer equator upward, so
            // (du, dv) is a right-handed frame around the outward normal.
            let (a, b, c, d) = (index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1));
            faces.push(vec![a, b, c]);
            faces.push(vec![a, c, d]);
        }
    }
    MeshData { vertices, faces }
}

/// A planar `nx` × `ny` grid of square quads with edge `size`, in the z = 0 plane with one
/// corner at the origin, counter-clockwise seen from +z.
pub fn quad_grid(nx: usize, ny: usize, size: f64) -> MeshData {
    let mut vertices = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            vertices.push(DVec3::new(i as f64 * size, j as f64 * size, 0.0));
        }
    }
    let stride = nx as u32 + 1;
    let mut faces = Vec::with_capacity(nx * ny);
    for j in 0..ny as u32 {
        for i in 0..nx as u32 {
            let a = j * stride + i;
            faces.push(vec![a, a + 1, a + stride + 1, a + stride]);
        }
    }
    MeshData { vertices, faces }
}

/// An `n` × `n` grid of square quads with edge `edge`, centred at the origin, each split along
/// the same diagonal into two triangles (2 n² faces), lifted onto the saddle z = x·y / `lift`:
/// the benchmarks' open mesh of any size.
pub fn saddle_grid(n: usize, edge: f64, lift: f64) -> MeshData {
    let grid = quad_grid(n, n, edge);
    let half = n as f64 * edge / 2.0;
    let vertices = grid
        .vertices
        .iter()
        .map(|v| {
            let (x, y) = (v.x - half, v.y - half);
            DVec3::new(x, y, x * y / lift)
        })
        .collect();
    let faces =
        grid.faces.iter().flat_map(|q| [vec![q[0], q[1], q[2]], vec![q[0], q[2], q[3]]]).collect();
    MeshData { vertices, faces }
}

/// A cube with edge `size` centred at the origin, each side split into `n` × `n` square quads
/// (6 n² faces), outward counter-clockwise: a closed mesh of quadrilaterals.
pub fn quad_sphere(n: u32, size: f64) -> MeshData {
    let h = size / 2.0;
    let mut vertices: Vec<DVec3> = Vec::new();
    let mut index = std::collections::BTreeMap::new();
    let mut faces = Vec::with_capacity(6 * (n * n) as usize);
    // Each side: its outward axis w and two in-plane axes u, v with u × v = w.
    let sides = [
        (DVec3::X, DVec3::Y, DVec3::Z),
        (DVec3::Y, DVec3::Z, DVec3::X),
        (DVec3::Z, DVec3::X, DVec3::Y),
    ];
    for (u, v, w) in sides {
        for sign in [1.0, -1.0] {
            // On the negative side, u flips so the quads still wind around the outward normal.
            let point = |a: u32, b: u32| {
                let s = |k: u32| -h + size * f64::from(k) / f64::from(n);
                w * (h * sign) + u * (s(a) * sign) + v * s(b)
            };
            let mut at = |a: u32, b: u32| {
                // Grid coordinates on the cube as integers, so shared edge vertices weld.
                let p = point(a, b);
                let key = [p.x, p.y, p.z].map(|c| ((c + h) / size * f64::from(n)).round() as i64);
                *index.entry(key).or_insert_with(|| {
                    vertices.push(p);
                    vertices.len() as u32 - 1
                })
            };
            for a in 0..n {
                for b in 0..n {
                    faces.push(vec![at(a, b), at(a + 1, b), at(a + 1, b + 1), at(a, b + 1)]);
                }
            }
        }
    }
    MeshData { vertices, faces }
}

/// An axis-aligned cube with edge `size` centred at the origin: six quads, outward
/// counter-clockwise.
pub fn cube(size: f64) -> MeshData {
    let h = size / 2.0;
    // Vertex k has x = +h if bit 0 is set, y = +h for bit 1, z = +h for bit 2.
    let vertices = (0..8)
        .map(|k| {
            let pick = |bit: u32| if k & (1 << bit) != 0 { h } else { -h };
            DVec3::new(pick(0), pick(1), pick(2))
        })
        .collect();
    let faces = vec![
        vec![0, 2, 3, 1], // z = -h
        vec![4, 5, 7, 6], // z = +h
        vec![0, 1, 5, 4], // y = -h
        vec![2, 6, 7, 3], // y = +h
        vec![0, 4, 6, 2], // x = -h
        vec![1, 3, 7, 5], // x = +h
    ];
    MeshData { vertices, faces }
}

/// `shape` with a hole: the faces whose centroid lies within `radius` of `centre` removed, and
/// the vertices no face uses any more dropped (the rest keep their order).
pub fn punch_hole(shape: &MeshData, centre: DVec3, radius: f64) -> MeshData {
    let centroid = |face: &[u32]| {
        face.iter().map(|&v| shape.vertices[v as usize]).sum::<DVec3>() / face.len() as f64
    };
    let kept: Vec<&Vec<u32>> =
        shape.faces.iter().filter(|f| centroid(f).distance(centre) > radius).collect();
    let mut index = vec![u32::MAX; shape.vertices.len()];
    let mut vertices = Vec::new();
    for face in &kept {
        for &v in face.iter() {
            if index[v as usize] == u32::MAX {
                index[v as usize] = vertices.len() as u32;
                vertices.push(v);
            }
        }
    }
    // Keep the original vertex order.
    vertices.sort_unstable();
    for (k, &v) in vertices.iter().enumerate() {
        index[v as usize] = k as u32;
    }
    MeshData {
        vertices: vertices.iter().map(|&v| shape.vertices[v as usize]).collect(),
        faces: kept.iter().map(|f| f.iter().map(|&v| index[v as usize]).collect()).collect(),
    }
}

/// `shape` with every vertex moved by a deterministic pseudo-random offset, each coordinate
/// uniform in [−`amplitude`, `amplitude`], from `seed` (splitmix64, so no RNG crate and the same
/// result everywhere). Faces are unchanged; quads generally stop being planar, so jitter
/// triangle meshes when a test needs valid input.
pub fn jitter(shape: &MeshData, amplitude: f64, seed: u64) -> MeshData {
    let mut state = seed;
    let mut unit = || {
        // splitmix64 (Steele, Lea, Flood 2014): a full-period 64-bit generator.
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // Top 53 bits as a float in [0, 1), mapped to [-1, 1).
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let vertices = shape
        .vertices
        .iter()
        .map(|&v| v + DVec3::new(unit(), unit(), unit()) * amplitude)
        .collect();
    MeshData { vertices, faces: shape.faces.clone() }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;

    /// Asserts that every directed edge is used at most once (so each edge has at most two
    /// faces, using it in opposite directions) and returns the edges with only one face.
    fn boundary_edges(shape: &MeshData) -> Vec<(u32, u32)> {
        let mut directed = BTreeMap::new();
        for (f, face) in shape.faces.iter().enumerate() {
            assert!(face.len() >= 3, "face {f} has fewer than three vertices");
            for (k, &a) in face.iter().enumerate() {
                let b = face[(k + 1) % face.len()];
                assert_ne!(a, b, "face {f} repeats a vertex");
                assert!((b as usize) < shape.vertices.len(), "face {f} indexes out of range");
                let previous = directed.insert((a, b), f);
                assert!(previous.is_none(), "edge {a}->{b} used twice in one direction");
            }
        }
        directed.keys().filter(|&&(a, b)| !directed.contains_key(&(b, a))).copied().collect()
    }

    /// Signed volume by the divergence theorem over fan triangles: positive when faces wind
    /// counter-clockwise seen from outside.
    fn signed_volume(shape: &MeshData) -> f64 {
        let p = |i: u32| shape.vertices[i as usize];
        let mut volume = 0.0;
        for face in &shape.faces {
            for k in 1..face.len() - 1 {
                volume += p(face[0]).dot(p(face[k]).cross(p(face[k + 1]))) / 6.0;
            }
        }
        volume
    }

    /// Every face's normal points up (height fields seen from +z).
    fn all_faces_up(shape: &MeshData) -> bool {
        let mesh = shape.to_mesh();
        mesh.face_ids().all(|f| mesh.face_area_normal_in(f, mesh.vertices()).z > 0.0)
    }

    fn bounding_box(shape: &MeshData) -> (DVec3, DVec3) {
        shape.vertices.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(low, high), &v| (low.min(v), high.max(v)),
        )
    }

    fn check_closed(shape: &MeshData, faces: usize) {
        assert_eq!(shape.faces.len(), faces);
        assert_eq!(boundary_edges(shape), Vec::new(), "closed shape has boundary edges");
        assert!(signed_volume(shape) > 0.0, "closed shape is inside out");
    }

    fn check_hypar(rows: usize, faces: usize, paper_edge: f64) {
        let shape = hypar_triangular(rows);
        assert_eq!(shape.faces.len(), faces);
        assert!(shape.faces.iter().all(|f| f.len() == 3));
        assert!(!boundary_edges(&shape).is_empty());
        assert!(all_faces_up(&shape));
        let (low, high) = bounding_box(&shape);
        assert_eq!((low.x, low.y, high.x, high.y), (-100.0, -100.0, 100.0, 100.0));
        assert!((low.z + 40.0).abs() < 1e-9 && (high.z - 40.0).abs() < 1e-9);
        let edge = shape.to_mesh().average_edge_length();
        println!(
            "hypar rows {rows}: {faces} faces, average edge {edge:.2} mm (paper {paper_edge})"
        );
        assert!((edge / paper_edge - 1.0).abs() < 0.2, "average edge {edge} vs paper {paper_edge}");
    }

    #[test]
    fn hypar_matches_table_1() {
        check_hypar(10, 110, 34.8);
        check_hypar(18, 342, 19.8);
        check_hypar(30, 930, 12.0);
    }

    #[test]
    fn hypar_boundary_is_the_square() {
        let shape = hypar_triangular(10);
        for (a, b) in boundary_edges(&shape) {
            let (p, q) = (shape.vertices[a as usize], shape.vertices[b as usize]);
            let on_side = (p.x == q.x && p.x.abs() == 100.0) || (p.y == q.y && p.y.abs() == 100.0);
            assert!(on_side, "boundary edge {p} - {q} is not on the square's boundary");
        }
    }

    #[test]
    fn sine_wave_matches_figure_15() {
        let shape = sine_wave();
        assert_eq!(shape.faces.len(), 1380);
        assert!(!boundary_edges(&shape).is_empty());
        assert!(all_faces_up(&shape));
        let (low, high) = bounding_box(&shape);
        let size = high - low;
        assert_eq!((size.x, size.y), (400.0, 800.0));
        assert!((size.z - 150.0).abs() <= 1.0, "height {}", size.z);
        let edge = shape.to_mesh().average_edge_length();
        println!("sine wave: average edge {edge:.2} mm (paper 24.2)");
        assert!((edge / 24.2 - 1.0).abs() < 0.25, "average edge {edge}");
    }

    #[test]
    fn sine_wave_grid_is_regular() {
        let shape = sine_wave();
        let mut valence = vec![0usize; shape.vertices.len()];
        // Undirected edges per vertex: interior vertices of a one-diagonal grid have six.
        let mut edges: Vec<(u32, u32)> = shape
            .faces
            .iter()
            .flat_map(|f| (0..3).map(move |k| (f[k].min(f[(k + 1) % 3]), f[k].max(f[(k + 1) % 3]))))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        for (a, b) in edges {
            valence[a as usize] += 1;
            valence[b as usize] += 1;
        }
        for j in 1..30 {
            for i in 1..23 {
                assert_eq!(valence[j * 24 + i], 6, "vertex ({i}, {j})");
            }
        }
    }

    #[test]
    fn icosphere_is_closed_and_round() {
        for (subdivisions, faces) in [(0, 20), (1, 80), (2, 320), (3, 1280)] {
            let shape = icosphere(subdivisions, 80.0);
            check_closed(&shape, faces);
            // Euler characteristic of a sphere: V - E + F = 2 with E = 3F/2.
            assert_eq!(shape.vertices.len() + faces - 3 * faces / 2, 2);
            assert!(shape.vertices.iter().all(|v| (v.length() - 80.0).abs() < 1e-9));
        }
    }

    #[test]
    fn torus_is_closed() {
        let shape = torus(24, 12, 60.0, 20.0);
        check_closed(&shape, 2 * 24 * 12);
        let expected = 2.0 * std::f64::consts::PI.powi(2) * 60.0 * 20.0 * 20.0;
        let volume = signed_volume(&shape);
        // Inscribed polygons lose a few per cent of the volume at this resolution.
        assert!((volume / expected - 1.0).abs() < 0.1, "volume {volume} vs {expected}");
    }

    #[test]
    fn quad_sphere_is_closed() {
        let shape = quad_sphere(4, 100.0);
        assert_eq!(shape.vertices.len(), 6 * 16 + 2);
        check_closed(&shape, 96);
    }

    #[test]
    fn cube_is_closed() {
        let shape = cube(10.0);
        check_closed(&shape, 6);
        assert!((signed_volume(&shape) - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn quad_grid_faces_up() {
        let shape = quad_grid(3, 2, 5.0);
        assert_eq!(shape.faces.len(), 6);
        assert_eq!(boundary_edges(&shape).len(), 2 * (3 + 2));
        assert!(all_faces_up(&shape));
    }

    #[test]
    fn jitter_is_deterministic_and_bounded() {
        let shape = icosphere(1, 10.0);
        let a = jitter(&shape, 0.5, 7);
        assert_eq!(a, jitter(&shape, 0.5, 7));
        assert_ne!(a, jitter(&shape, 0.5, 8));
        assert_eq!(a.faces, shape.faces);
        for (moved, original) in a.vertices.iter().zip(&shape.vertices) {
            let offset = *moved - *original;
            assert!(offset.abs().max_element() <= 0.5);
            assert!(offset.length() > 0.0);
        }
    }

    #[test]
    fn obj_text_is_trimmed_and_one_based() {
        let shape = MeshData {
            vertices: vec![
                DVec3::new(0.0, -0.0, 1.5),
                DVec3::new(1.0 / 3.0, -2.25, 100.0),
                DVec3::new(-0.0000001, 2.0, 0.1234567),
            ],
            faces: vec![vec![0, 1, 2]],
        };
        let text = shape.to_obj("first\n\nsecond");
        assert_eq!(
            text,
            "# first\n#\n# second\nv 0 0 1.5\nv 0.333333 -2.25 100\nv 0 2 0.123457\nf 1 2 3\n"
        );
    }

    #[test]
    fn to_mesh_keeps_faces() {
        let shape = hypar_triangular(10);
        let mesh = shape.to_mesh();
        assert_eq!(mesh.face_count(), 110);
        assert_eq!(mesh.vertex_count(), shape.vertices.len());
        assert_eq!(mesh.face_lists(), shape.faces);
    }
}

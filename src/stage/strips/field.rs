//! A smooth line field on the faces of a mesh: the direction the straight strips follow.
//!
//! A strip unfolds as straight as its path is straight on the surface (its geodesic curvature),
//! so the `straight` algorithm lays its rows along a field of directions that turns as little
//! as possible from face to face: the smoothest *line* field (directions up to sign), found as
//! the eigenvector of the smallest eigenvalue of the connection Laplacian (Knöppel, Crane,
//! Pinkall and Schröder, "Globally optimal direction fields", 2013).
//!
//! Each face has its own frame (x along its first edge, y = normal × x). A line at angle θ in
//! that frame is stored as the unit complex number e^{2iθ}, so a line and its reverse are the
//! same number. Moving a line across an edge keeps its angle to that edge: with the edge's
//! direction ζ_f in f's frame and ζ_g in g's, z_g = z_f (ζ_g ζ̄_f)². The field minimises
//! Σ_edges w |z_g − r_fg z_f|² over Σ_faces area |z|² = 1, by inverse iteration, each step a
//! conjugate-gradient solve preconditioned by an aggregation multigrid V-cycle (faces grouped
//! with their neighbours, each face's frame transported to its group's, so that the coarse
//! levels see the smooth fields the iteration is after). Each solve starts from the previous
//! field scaled by its Rayleigh quotient, so it only has to remove what is not yet an
//! eigenvector; the iteration stops as soon as that start already meets the tolerance. Only
//! `+ − * / sqrt` are used, in a fixed order and on one thread, so the field is the same bits on
//! every machine.

use crate::geom::{DVec2, DVec3};
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::DualGraph;

/// Inverse-iteration steps (each one conjugate-gradient solve), at most.
const INVERSE_STEPS: usize = 8;
/// Conjugate-gradient iterations per solve, at most.
const CG_STEPS: usize = 400;
/// Relative residual at which a solve stops. The iteration stops when its warm start already
/// meets it, i.e. when ‖A z − ρ M z‖ ≤ this · ρ ‖M z‖: the field only steers discrete choices,
/// and on the corpus 1e-2 already gives the same strips, bit for bit, as solving to 1e-7.
const CG_TOLERANCE: f64 = 1e-3;
/// The shift ε of (L + ε M): small against the Laplacian's spectrum, so the iteration finds its
/// bottom.
const EPSILON: f64 = 1e-4;
/// Multigrid: levels are coarsened until at most this many nodes, solved there by a dense
/// Cholesky factorisation.
const COARSEST: usize = 300;
/// Multigrid: the coarse correction is scaled by this (plain aggregation's piecewise-constant
/// prolongation underestimates smooth errors; 2 halves the iterations on a 100k-face grid).
const COARSE_SCALE: f64 = 2.0;

/// A complex number as (re, im).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Complex {
    re: f64,
    im: f64,
}

impl Complex {
    fn mul(self, o: Complex) -> Complex {
        Complex { re: self.re * o.re - self.im * o.im, im: self.re * o.im + self.im * o.re }
    }
    fn conj(self) -> Complex {
        Complex { re: self.re, im: -self.im }
    }
    fn scale(self, s: f64) -> Complex {
        Complex { re: self.re * s, im: self.im * s }
    }
    fn add(self, o: Complex) -> Complex {
        Complex { re: self.re + o.re, im: self.im + o.im }
    }
    fn sub(self, o: Complex) -> Complex {
        Complex { re: self.re - o.re, im: self.im - o.im }
    }
    fn norm2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
}

/// A face's tangent frame: unit x along its first edge, unit y = normal × x.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    /// First axis.
    pub x: DVec3,
    /// Second axis.
    pub y: DVec3,
}

impl Frame {
    fn of(mesh: &Mesh, f: FaceId) -> Frame {
        let face = mesh.face(f);
        let normal = mesh.face_area_normal_in(f, mesh.vertices()).normalize_or_zero();
        let x = (mesh.position(face[1]) - mesh.position(face[0])).normalize_or_zero();
        Frame { x, y: normal.cross(x) }
    }

    /// A 3D vector in this frame's coordinates.
    pub fn local(&self, d: DVec3) -> DVec2 {
        DVec2::new(d.dot(self.x), d.dot(self.y))
    }
}

/// One line per face, as a unit tangent vector in 3D (its sign means nothing).
#[derive(Clone, Debug)]
pub(super) struct LineField {
    /// Per face, a unit direction in the face's plane.
    pub directions: Vec<DVec3>,
}

impl LineField {
    /// The same field turned by the angle whose doubled angle is (`cos2`, `sin2`), i.e. by
    /// half of that (a line turned by 60° multiplies its complex number by e^{i 120°}).
    pub fn turned(&self, mesh: &Mesh, cos2: f64, sin2: f64) -> LineField {
        let directions = mesh
            .face_ids()
            .map(|f| {
                let frame = Frame::of(mesh, f);
                let z = double(frame.local(self.directions[f.index()]));
                let w = z.mul(Complex { re: cos2, im: sin2 });
                let d = halve(w);
                frame.x * d.x + frame.y * d.y
            })
            .collect();
        LineField { directions }
    }
}

/// The line of a unit vector as e^{2iθ}.
fn double(d: DVec2) -> Complex {
    let d = d.normalize_or_zero();
    Complex { re: d.x * d.x - d.y * d.y, im: 2.0 * d.x * d.y }
}

/// A unit direction of the line e^{2iθ} (one of its two).
fn halve(z: Complex) -> DVec2 {
    let len = z.norm2().sqrt();
    if len == 0.0 {
        return DVec2::X;
    }
    let (c, s) = (z.re / len, z.im / len);
    let x = ((1.0 + c) / 2.0).max(0.0).sqrt();
    let y = ((1.0 - c) / 2.0).max(0.0).sqrt();
    DVec2::new(x, if s < 0.0 { -y } else { y })
}

/// The smoothest line field of `mesh` (see the module doc). Faces of a part with no interior
/// edge keep their first edge's direction.
pub(super) fn smoothest(mesh: &Mesh, dual: &DualGraph) -> LineField {
    Solver::new(mesh, dual).field()
}

/// The connection Laplacian of a mesh and what solving with it needs.
struct Solver {
    frames: Vec<Frame>,
    mass: Vec<f64>,
    /// Per connection: the two faces, the transport f → g, and a weight (edge length over the
    /// distance of the centroids: the cotangent-like dual-edge ratio, scale-free).
    links: Vec<(usize, usize, Complex, f64)>,
}

impl Solver {
    fn new(mesh: &Mesh, dual: &DualGraph) -> Solver {
        let n = mesh.face_count();
        let frames: Vec<Frame> = mesh.face_ids().map(|f| Frame::of(mesh, f)).collect();
        let area: Vec<f64> = mesh.face_ids().map(|f| mesh.face_area(f)).collect();
        let mean_area = area.iter().sum::<f64>() / n.max(1) as f64;
        let links = dual
            .connections
            .iter()
            .map(|c| {
                let [f, g] = c.faces;
                let [a, b] = c.edge;
                let d = mesh.position(b) - mesh.position(a);
                let zf = double(frames[f.index()].local(d));
                let zg = double(frames[g.index()].local(d));
                let r = zg.mul(zf.conj());
                let span = mesh.face_centroid(f).distance(mesh.face_centroid(g));
                let weight = if span > 0.0 { d.length() / span } else { 1.0 };
                (f.index(), g.index(), r, weight)
            })
            .collect();
        let mass = area.iter().map(|a| a / mean_area.max(f64::MIN_POSITIVE)).collect();
        Solver { frames, mass, links }
    }

    /// A deterministic start that varies enough to excite every mode.
    fn start(&self) -> Vec<Complex> {
        (0..self.frames.len())
            .map(|f| {
                let t = (f as f64 * 0.618_033_988_749_894_9).fract();
                Complex { re: 1.0 - 2.0 * t, im: 1.0 - t }
            })
            .collect()
    }

    /// The field's lines as 3D directions.
    fn lines(&self, z: &[Complex]) -> LineField {
        let directions = (0..z.len())
            .map(|f| {
                let d = halve(z[f]);
                self.frames[f].x * d.x + self.frames[f].y * d.y
            })
            .collect();
        LineField { directions }
    }

    /// The smoothest field: inverse iteration from [`Solver::start`].
    fn field(&self) -> LineField {
        self.lines(&self.solve(self.start()))
    }

    /// (L + ε M).
    fn operator(&self) -> Hermitian {
        Hermitian::from_links(&self.mass, EPSILON, &self.links)
    }

    /// Inverse iteration from `z`, each solve preconditioned by multigrid.
    fn solve(&self, z: Vec<Complex>) -> Vec<Complex> {
        let hierarchy = Hierarchy::new(self.operator());
        inverse_iteration(
            &hierarchy.levels[0].op,
            &|r| hierarchy.cycle(0, r),
            &self.mass,
            z,
            CG_TOLERANCE,
        )
        .0
    }
}

/// Inverse iteration with (L + ε M) = `a` from `z`: each step solves A x = M z from x = z / ρ
/// (ρ the Rayleigh quotient) by conjugate gradients preconditioned by `pre`, to `tolerance`,
/// and stops after [`INVERSE_STEPS`] or when the start already meets the tolerance. Returns the
/// M-unit field and the conjugate-gradient iterations per step.
fn inverse_iteration(
    a: &Hermitian,
    pre: &dyn Fn(&[Complex]) -> Vec<Complex>,
    mass: &[f64],
    mut z: Vec<Complex>,
    tolerance: f64,
) -> (Vec<Complex>, Vec<usize>) {
    let n = a.len();
    normalise(&mut z, mass);
    let mut rhs = vec![Complex::default(); n];
    let mut az = vec![Complex::default(); n];
    let mut iterations = Vec::new();
    for _ in 0..INVERSE_STEPS {
        for (r, (v, m)) in rhs.iter_mut().zip(z.iter().zip(mass)) {
            *r = v.scale(*m);
        }
        let rq = a.apply(&z, &mut az);
        let mz = dot(&z, &rhs);
        if !(mz > 0.0 && rq > 0.0) {
            break;
        }
        let s = mz / rq;
        let start = z.iter().map(|v| v.scale(s)).collect();
        let (x, steps) = conjugate_gradient(a, pre, &rhs, start, tolerance);
        z = x;
        normalise(&mut z, mass);
        iterations.push(steps);
        if steps == 0 {
            break;
        }
    }
    (z, iterations)
}

/// Re ⟨p, q⟩ (A is Hermitian, so the real part is what CG needs).
fn dot(p: &[Complex], q: &[Complex]) -> f64 {
    p.iter().zip(q).map(|(a, c)| a.re * c.re + a.im * c.im).sum()
}

fn normalise(z: &mut [Complex], mass: &[f64]) {
    let total: f64 = z.iter().zip(mass).map(|(v, m)| v.norm2() * m).sum();
    if total > 0.0 {
        let s = 1.0 / total.sqrt();
        z.iter_mut().for_each(|v| *v = v.scale(s));
    }
}

/// The unit complex number in the direction of `z` (1 for 0).
fn unit(z: Complex) -> Complex {
    let len = z.norm2().sqrt();
    if len > 0.0 { z.scale(1.0 / len) } else { Complex { re: 1.0, im: 0.0 } }
}

/// A sparse Hermitian matrix: a real diagonal and, per row, its off-diagonal entries sorted by
/// column (CSR).
struct Hermitian {
    diag: Vec<f64>,
    /// 1 / the diagonal (0 where it is not positive), for Gauss–Seidel.
    inverse_diag: Vec<f64>,
    start: Vec<u32>,
    /// Per row, where its entries right of the diagonal begin.
    split: Vec<u32>,
    cols: Vec<u32>,
    coefs: Vec<Complex>,
}

impl Hermitian {
    fn new(diag: Vec<f64>, start: Vec<usize>, cols: Vec<u32>, coefs: Vec<Complex>) -> Hermitian {
        let split = (0..diag.len())
            .map(|i| {
                let row = &cols[start[i]..start[i + 1]];
                (start[i] + row.partition_point(|&c| (c as usize) < i)) as u32
            })
            .collect();
        let inverse_diag = diag.iter().map(|&d| if d > 0.0 { 1.0 / d } else { 0.0 }).collect();
        let start = start.iter().map(|&s| s as u32).collect();
        Hermitian { diag, inverse_diag, start, split, cols, coefs }
    }

    /// Row `i`'s entries left of the diagonal, right of it, and all.
    fn lower(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i] as usize..self.split[i] as usize
    }
    fn upper(&self, i: usize) -> std::ops::Range<usize> {
        self.split[i] as usize..self.start[i + 1] as usize
    }
    fn entries(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i] as usize..self.start[i + 1] as usize
    }

    fn len(&self) -> usize {
        self.diag.len()
    }

    /// ε M + the connection Laplacian of `links`: w |x_g − r x_f|² has gradient
    /// w (x_f − r̄ x_g) at f and w (x_g − r x_f) at g.
    fn from_links(mass: &[f64], epsilon: f64, links: &[(usize, usize, Complex, f64)]) -> Hermitian {
        let n = mass.len();
        let mut diag: Vec<f64> = mass.iter().map(|m| epsilon * m).collect();
        let mut entries: Vec<(u32, u32, Complex)> = Vec::with_capacity(2 * links.len());
        for &(f, g, r, w) in links {
            diag[f] += w;
            diag[g] += w;
            entries.push((f as u32, g as u32, r.conj().scale(-w)));
            entries.push((g as u32, f as u32, r.scale(-w)));
        }
        // Stable, so entries of one pair of faces stay in link order.
        entries.sort_by_key(|&(i, j, _)| (i, j));
        let mut start = vec![0usize; n + 1];
        for &(i, _, _) in &entries {
            start[i as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let cols = entries.iter().map(|e| e.1).collect();
        let coefs = entries.iter().map(|e| e.2).collect();
        Hermitian::new(diag, start, cols, coefs)
    }

    fn row(&self, i: usize) -> impl Iterator<Item = (usize, Complex)> + '_ {
        self.entries(i).map(|k| (self.cols[k] as usize, self.coefs[k]))
    }

    /// A x into `out`; returns Re ⟨x, A x⟩.
    fn apply(&self, x: &[Complex], out: &mut [Complex]) -> f64 {
        let mut energy = 0.0;
        for (i, o) in out.iter_mut().enumerate() {
            let mut s = x[i].scale(self.diag[i]);
            for k in self.entries(i) {
                s = s.add(self.coefs[k].mul(x[self.cols[k] as usize]));
            }
            *o = s;
            energy += x[i].re * s.re + x[i].im * s.im;
        }
        energy
    }

    /// One forward Gauss–Seidel sweep on A x = b from x = 0.
    fn forward_from_zero(&self, b: &[Complex]) -> Vec<Complex> {
        let mut x = vec![Complex::default(); self.len()];
        for i in 0..self.len() {
            let mut s = b[i];
            for k in self.lower(i) {
                s = s.sub(self.coefs[k].mul(x[self.cols[k] as usize]));
            }
            x[i] = s.scale(self.inverse_diag[i]);
        }
        x
    }

    /// One Gauss–Seidel sweep on A x = b, forward or backward.
    fn gauss_seidel(&self, x: &mut [Complex], b: &[Complex], forward: bool) {
        let n = self.len();
        for step in 0..n {
            let i = if forward { step } else { n - 1 - step };
            let mut s = b[i];
            for k in self.entries(i) {
                s = s.sub(self.coefs[k].mul(x[self.cols[k] as usize]));
            }
            x[i] = s.scale(self.inverse_diag[i]);
        }
    }
}

/// One level of the multigrid hierarchy: its operator and, but on the coarsest, how it maps to
/// the next: each node to one aggregate, with the unit transport that carries the aggregate's
/// value to the node (the prolongation P has one entry per row).
struct Level {
    op: Hermitian,
    aggregate: Vec<u32>,
    transport: Vec<Complex>,
}

/// Aggregation multigrid for a connection Laplacian: a V-cycle with one forward Gauss–Seidel
/// sweep before the coarse correction and one backward after (so the preconditioner is
/// Hermitian positive definite, as conjugate gradients need), exact on the coarsest level.
struct Hierarchy {
    levels: Vec<Level>,
    /// The coarsest operator's Cholesky factor, or none when it is not positive definite (then
    /// Gauss–Seidel sweeps).
    coarsest: Option<Vec<Complex>>,
}

impl Hierarchy {
    fn new(op: Hermitian) -> Hierarchy {
        let mut levels = vec![Level { op, aggregate: Vec::new(), transport: Vec::new() }];
        loop {
            let last = levels.last_mut().expect("the finest level");
            if last.op.len() <= COARSEST {
                break;
            }
            let (aggregate, transport, count) = aggregate(&last.op);
            if count * 10 > last.op.len() * 9 {
                // Too little coarsening to pay (faces without neighbours).
                break;
            }
            let coarse = galerkin(&last.op, &aggregate, &transport, count);
            last.aggregate = aggregate;
            last.transport = transport;
            levels.push(Level { op: coarse, aggregate: Vec::new(), transport: Vec::new() });
        }
        let coarsest = cholesky(&levels.last().expect("a level").op);
        Hierarchy { levels, coarsest }
    }

    /// The V-cycle from level `l` applied to `b` (from x = 0).
    fn cycle(&self, l: usize, b: &[Complex]) -> Vec<Complex> {
        let level = &self.levels[l];
        let op = &level.op;
        let n = op.len();
        if l + 1 == self.levels.len() {
            let mut x = vec![Complex::default(); n];
            match &self.coarsest {
                Some(factor) => cholesky_solve(factor, b, &mut x),
                None => {
                    for _ in 0..4 {
                        op.gauss_seidel(&mut x, b, true);
                        op.gauss_seidel(&mut x, b, false);
                    }
                }
            }
            return x;
        }
        let mut x = op.forward_from_zero(b);
        // From x = 0, one forward sweep leaves the residual −Σ_{j>i} a_ij x_j; restrict it
        // (Pᴴ: each node's residual carried back to its aggregate's frame).
        let mut coarse_b = vec![Complex::default(); self.levels[l + 1].op.len()];
        for i in 0..n {
            let mut s = Complex::default();
            for k in op.upper(i) {
                s = s.sub(op.coefs[k].mul(x[op.cols[k] as usize]));
            }
            let a = level.aggregate[i] as usize;
            coarse_b[a] = coarse_b[a].add(level.transport[i].conj().mul(s));
        }
        let e = self.cycle(l + 1, &coarse_b);
        for i in 0..n {
            let c = level.transport[i].mul(e[level.aggregate[i] as usize]);
            x[i] = x[i].add(c.scale(COARSE_SCALE));
        }
        op.gauss_seidel(&mut x, b, false);
        x
    }
}

/// Groups the nodes of `op` into aggregates, in node order: a node none of whose neighbours is
/// grouped yet seeds an aggregate with all of them; then each node left joins the aggregate of
/// the neighbour it is most strongly coupled to; a node with no neighbour is its own. Each
/// node's transport carries its aggregate's value to it: where A couples i to j by a_ij, a
/// smooth field has z_i ≈ −a_ij / |a_ij| z_j. Returns the aggregate per node, the transports
/// and the number of aggregates.
fn aggregate(op: &Hermitian) -> (Vec<u32>, Vec<Complex>, usize) {
    const NONE: u32 = u32::MAX;
    let n = op.len();
    let mut agg = vec![NONE; n];
    let mut transport = vec![Complex { re: 1.0, im: 0.0 }; n];
    let mut count = 0u32;
    for i in 0..n {
        if agg[i] != NONE || op.row(i).any(|(j, _)| agg[j] != NONE) {
            continue;
        }
        agg[i] = count;
        for (j, a) in op.row(i) {
            // a_ji = conj(a_ij).
            agg[j] = count;
            transport[j] = unit(a.conj().scale(-1.0));
        }
        count += 1;
    }
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let mut best: Option<(usize, Complex)> = None;
        for (j, a) in op.row(i) {
            if agg[j] != NONE && best.is_none_or(|(_, b)| a.norm2() > b.norm2()) {
                best = Some((j, a));
            }
        }
        match best {
            Some((j, a)) => {
                agg[i] = agg[j];
                transport[i] = unit(a.scale(-1.0)).mul(transport[j]);
            }
            None => {
                agg[i] = count;
                count += 1;
            }
        }
    }
    (agg, transport, count as usize)
}

/// The coarse operator Pᴴ A P for the prolongation P: coarse value c ↦ t_i c at each node i of
/// its aggregate.
fn galerkin(op: &Hermitian, agg: &[u32], transport: &[Complex], count: usize) -> Hermitian {
    let n = op.len();
    // The members of each aggregate, in node order.
    let mut first = vec![0usize; count + 1];
    for &a in agg {
        first[a as usize + 1] += 1;
    }
    for a in 0..count {
        first[a + 1] += first[a];
    }
    let mut fill = first.clone();
    let mut members = vec![0usize; n];
    for (i, &a) in agg.iter().enumerate() {
        members[fill[a as usize]] = i;
        fill[a as usize] += 1;
    }
    let mut diag = vec![0.0; count];
    let mut start = vec![0usize; count + 1];
    let mut cols = Vec::new();
    let mut coefs = Vec::new();
    let mut row: Vec<(u32, Complex)> = Vec::new();
    for a in 0..count {
        row.clear();
        let mut d = 0.0;
        for &i in &members[first[a]..first[a + 1]] {
            let ti = transport[i];
            d += op.diag[i] * ti.norm2();
            for (j, c) in op.row(i) {
                let v = ti.conj().mul(c).mul(transport[j]);
                if agg[j] as usize == a {
                    // With its mirror entry, 2 Re: the imaginary parts cancel.
                    d += v.re;
                } else {
                    row.push((agg[j], v));
                }
            }
        }
        row.sort_by_key(|&(b, _)| b);
        let mut k = 0;
        while k < row.len() {
            let b = row[k].0;
            let mut v = Complex::default();
            while k < row.len() && row[k].0 == b {
                v = v.add(row[k].1);
                k += 1;
            }
            cols.push(b);
            coefs.push(v);
        }
        diag[a] = d;
        start[a + 1] = cols.len();
    }
    Hermitian::new(diag, start, cols, coefs)
}

/// The dense Cholesky factor L (A = L Lᴴ) of a small Hermitian matrix, row-major, or none when
/// it is not positive definite.
fn cholesky(op: &Hermitian) -> Option<Vec<Complex>> {
    let n = op.len();
    let mut a = vec![Complex::default(); n * n];
    for i in 0..n {
        a[i * n + i] = Complex { re: op.diag[i], im: 0.0 };
        for (j, c) in op.row(i) {
            a[i * n + j] = a[i * n + j].add(c);
        }
    }
    for j in 0..n {
        let mut d = a[j * n + j].re;
        for k in 0..j {
            d -= a[j * n + k].norm2();
        }
        if d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[j * n + j] = Complex { re: d, im: 0.0 };
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s = s.sub(a[i * n + k].mul(a[j * n + k].conj()));
            }
            a[i * n + j] = s.scale(1.0 / d);
        }
    }
    Some(a)
}

/// Solves L Lᴴ x = b with the factor from [`cholesky`].
fn cholesky_solve(l: &[Complex], b: &[Complex], x: &mut [Complex]) {
    let n = b.len();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s = s.sub(l[i * n + k].mul(x[k]));
        }
        x[i] = s.scale(1.0 / l[i * n + i].re);
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s = s.sub(l[k * n + i].conj().mul(x[k]));
        }
        x[i] = s.scale(1.0 / l[i * n + i].re);
    }
}

/// Solves A x = b for a Hermitian positive definite A from `x`, by conjugate gradients
/// preconditioned by `pre` (Hermitian positive definite too), to a relative residual of
/// `tolerance` or [`CG_STEPS`] iterations. Returns x and the iterations taken.
fn conjugate_gradient(
    a: &Hermitian,
    pre: &dyn Fn(&[Complex]) -> Vec<Complex>,
    b: &[Complex],
    mut x: Vec<Complex>,
    tolerance: f64,
) -> (Vec<Complex>, usize) {
    let n = b.len();
    let mut ax = vec![Complex::default(); n];
    a.apply(&x, &mut ax);
    let mut r: Vec<Complex> = b.iter().zip(&ax).map(|(bi, ai)| bi.sub(*ai)).collect();
    let mut rr = dot(&r, &r);
    let goal = tolerance * tolerance * dot(b, b);
    if rr <= goal {
        return (x, 0);
    }
    let mut z = pre(&r);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = ax;
    let mut steps = 0;
    while steps < CG_STEPS && rr > goal {
        steps += 1;
        let pap = a.apply(&p, &mut ap);
        if pap <= 0.0 || rz <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        rr = 0.0;
        for i in 0..n {
            x[i] = x[i].add(p[i].scale(alpha));
            r[i] = r[i].sub(ap[i].scale(alpha));
            rr += r[i].norm2();
        }
        z = pre(&r);
        let next = dot(&r, &z);
        let beta = next / rz;
        rz = next;
        for i in 0..n {
            p[i] = z[i].add(p[i].scale(beta));
        }
    }
    (x, steps)
}

/// How far a line is from the direction `d` (both in 3D, in one face's plane): the squared
/// sine of the angle between them, 0 when parallel, 1 when perpendicular.
pub(super) fn sin2(line: DVec3, d: DVec3) -> f64 {
    let (l, d) = (line.normalize_or_zero(), d.normalize_or_zero());
    l.cross(d).length_squared()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::stage::dual::dual_graph;

    /// The mean, over connections, of how much the field turns across them (sin² of the
    /// angle between a face's line and its neighbour's, moved across flat).
    fn roughness(mesh: &Mesh, dual: &DualGraph, field: &LineField) -> f64 {
        let turns: Vec<f64> = dual
            .connections
            .iter()
            .map(|c| {
                let [f, g] = c.faces;
                sin2(field.directions[f.index()], field.directions[g.index()])
            })
            .collect();
        let _ = mesh;
        turns.iter().sum::<f64>() / turns.len().max(1) as f64
    }

    /// The mean, over faces, of sin² of the angle between two fields' lines.
    fn difference(a: &[Complex], b: &[Complex]) -> f64 {
        let sum: f64 =
            a.iter().zip(b).map(|(x, y)| (1.0 - unit(*x).mul(unit(*y).conj()).re) / 2.0).sum();
        sum / a.len().max(1) as f64
    }

    /// The Rayleigh quotient of L (without the shift) at `z`.
    fn rayleigh(solver: &Solver, z: &[Complex]) -> f64 {
        let a = solver.operator();
        let mut az = vec![Complex::default(); z.len()];
        a.apply(z, &mut az);
        let mz: Vec<Complex> = z.iter().zip(&solver.mass).map(|(v, m)| v.scale(*m)).collect();
        dot(z, &az) / dot(z, &mz) - EPSILON
    }

    #[test]
    fn the_multigrid_field_matches_a_tight_plain_solve() {
        // Inverse iteration as it was: unpreconditioned conjugate gradients, every step solved
        // to 1e-9 (so all eight steps are taken), against the multigrid solve to 1e-3.
        let shapes = [
            ("sphere", shapes::icosphere(3, 80.0)),
            ("jittered torus", shapes::jitter(&shapes::torus(40, 16, 60.0, 20.0), 1.5, 7)),
            ("saddle", shapes::saddle_grid(30, 5.0, 150.0)),
        ];
        for (name, shape) in shapes {
            let mesh = shape.to_mesh();
            let dual = dual_graph(&mesh);
            let solver = Solver::new(&mesh, &dual);
            let fast = solver.solve(solver.start());
            let a = solver.operator();
            let (tight, steps) =
                inverse_iteration(&a, &|r| r.to_vec(), &solver.mass, solver.start(), 1e-9);
            assert_eq!(steps.len(), INVERSE_STEPS, "{name}");
            let d = difference(&fast, &tight);
            let (rf, rt) = (rayleigh(&solver, &fast), rayleigh(&solver, &tight));
            eprintln!("{name}: mean sin² {d:.3e}, rayleigh {rf:.6e} vs {rt:.6e}");
            assert!(d < 1e-6, "{name}: {d}");
            assert!((rf - rt).abs() <= 1e-5 * rt, "{name}: {rf} vs {rt}");
        }
    }

    #[test]
    fn multigrid_cuts_the_conjugate_gradient_iterations() {
        let mesh = shapes::saddle_grid(60, 5.0, 300.0).to_mesh();
        let dual = dual_graph(&mesh);
        let solver = Solver::new(&mesh, &dual);
        let hierarchy = Hierarchy::new(solver.operator());
        assert!(hierarchy.levels.len() >= 3, "{}", hierarchy.levels.len());
        let a = &hierarchy.levels[0].op;
        let b: Vec<Complex> =
            solver.start().iter().zip(&solver.mass).map(|(v, m)| v.scale(*m)).collect();
        let zero = vec![Complex::default(); b.len()];
        let (_, plain) = conjugate_gradient(a, &|r| r.to_vec(), &b, zero.clone(), 1e-6);
        let (x, multigrid) = conjugate_gradient(a, &|r| hierarchy.cycle(0, r), &b, zero, 1e-6);
        eprintln!("7200 faces to 1e-6: {plain} plain, {multigrid} with multigrid");
        assert!(multigrid * 5 < plain, "{multigrid} vs {plain}");
        let mut ax = vec![Complex::default(); b.len()];
        a.apply(&x, &mut ax);
        let r: Vec<Complex> = b.iter().zip(&ax).map(|(p, q)| p.sub(*q)).collect();
        assert!(dot(&r, &r).sqrt() <= 1e-6 * dot(&b, &b).sqrt());
    }

    #[test]
    fn the_coarse_operator_is_the_galerkin_product() {
        let mesh = shapes::jitter(&shapes::icosphere(3, 80.0), 1.0, 3).to_mesh();
        let dual = dual_graph(&mesh);
        let solver = Solver::new(&mesh, &dual);
        let a = solver.operator();
        let (agg, transport, count) = aggregate(&a);
        assert!(count * 3 < a.len(), "{count} of {}", a.len());
        let coarse = galerkin(&a, &agg, &transport, count);
        // Hermitian: each entry is its mirror's conjugate.
        for i in 0..coarse.len() {
            for (j, c) in coarse.row(i) {
                let mirror = coarse.row(j).find(|&(k, _)| k == i).expect("a mirror entry").1;
                assert!(c.sub(mirror.conj()).norm2().sqrt() < 1e-12 * (1.0 + c.norm2().sqrt()));
            }
        }
        // ⟨P c, A P c⟩ = ⟨c, Pᴴ A P c⟩ for any c.
        let c: Vec<Complex> = (0..count)
            .map(|k| Complex { re: ((k * 7) % 11) as f64 - 5.0, im: ((k * 3) % 5) as f64 - 2.0 })
            .collect();
        let pc: Vec<Complex> = (0..a.len()).map(|i| transport[i].mul(c[agg[i] as usize])).collect();
        let mut apc = vec![Complex::default(); a.len()];
        a.apply(&pc, &mut apc);
        let mut acc = vec![Complex::default(); count];
        coarse.apply(&c, &mut acc);
        let (fine, coarse) = (dot(&pc, &apc), dot(&c, &acc));
        assert!((fine - coarse).abs() <= 1e-9 * fine.abs(), "{fine} vs {coarse}");
    }

    #[test]
    fn a_flat_grid_gets_a_parallel_field() {
        let mesh = shapes::hypar_triangular(10).to_mesh();
        let dual = dual_graph(&mesh);
        let flat = {
            // The hypar's mesh flattened: same faces, z = 0.
            let v: Vec<DVec3> = mesh.vertices().iter().map(|p| DVec3::new(p.x, p.y, 0.0)).collect();
            Mesh::new_validated(v, &mesh.face_lists())
        };
        let field = smoothest(&flat, &dual);
        assert!(roughness(&flat, &dual, &field) < 1e-6, "{}", roughness(&flat, &dual, &field));
    }

    #[test]
    fn the_field_on_a_sphere_is_smooth_and_deterministic() {
        let mesh = shapes::icosphere(3, 80.0).to_mesh();
        let dual = dual_graph(&mesh);
        let field = smoothest(&mesh, &dual);
        let r = roughness(&mesh, &dual, &field);
        // Neighbouring faces of a 1280-face sphere differ by a few degrees (sin² 5° = 0.0076),
        // more only near the field's four singular points.
        assert!(r < 0.02, "{r}");
        let again = smoothest(&mesh, &dual);
        assert_eq!(field.directions, again.directions);
    }
}

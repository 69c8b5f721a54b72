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
//! conjugate-gradient solve. Only `+ − * / sqrt` are used, in a fixed order, so the field is
//! the same bits on every machine.

use crate::geom::{DVec2, DVec3};
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::DualGraph;

/// Inverse-iteration steps (each one conjugate-gradient solve).
const INVERSE_STEPS: usize = 8;
/// Conjugate-gradient iterations per solve, at most.
const CG_STEPS: usize = 400;
/// Relative residual at which a solve stops.
const CG_TOLERANCE: f64 = 1e-7;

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
        let area: Vec<f64> = mesh
            .face_ids()
            .map(|f| mesh.face_area_normal_in(f, mesh.vertices()).length() / 2.0)
            .collect();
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

    /// Inverse iteration from `z`.
    fn solve(&self, mut z: Vec<Complex>) -> Vec<Complex> {
        let n = self.frames.len();
        let mass = &self.mass;
        // (L + ε M): ε small against the Laplacian's spectrum, so the iteration finds its bottom.
        let epsilon = 1e-4;
        let apply = |x: &[Complex], out: &mut [Complex]| {
            for (o, (m, v)) in out.iter_mut().zip(mass.iter().zip(x)) {
                *o = v.scale(epsilon * m);
            }
            for &(f, g, r, w) in &self.links {
                // w |x_g − r x_f|²: gradient w (x_f − r̄ x_g) at f, w (x_g − r x_f) at g.
                let at_f = x[f].sub(r.conj().mul(x[g])).scale(w);
                let at_g = x[g].sub(r.mul(x[f])).scale(w);
                out[f] = out[f].add(at_f);
                out[g] = out[g].add(at_g);
            }
        };
        normalise(&mut z, mass);
        let mut rhs = vec![Complex::default(); n];
        for _ in 0..INVERSE_STEPS {
            for (r, (v, m)) in rhs.iter_mut().zip(z.iter().zip(mass)) {
                *r = v.scale(*m);
            }
            let start = z.clone();
            z = conjugate_gradient(&apply, &rhs, start);
            normalise(&mut z, mass);
        }
        z
    }
}

fn normalise(z: &mut [Complex], mass: &[f64]) {
    let total: f64 = z.iter().zip(mass).map(|(v, m)| v.norm2() * m).sum();
    if total > 0.0 {
        let s = 1.0 / total.sqrt();
        z.iter_mut().for_each(|v| *v = v.scale(s));
    }
}

/// Solves A x = b for a Hermitian positive definite A given by `apply`, from `x`.
fn conjugate_gradient(
    apply: &dyn Fn(&[Complex], &mut [Complex]),
    b: &[Complex],
    mut x: Vec<Complex>,
) -> Vec<Complex> {
    let n = b.len();
    let dot = |p: &[Complex], q: &[Complex]| -> f64 {
        // Re ⟨p, q⟩ (A is Hermitian, so the real part is what CG needs).
        p.iter().zip(q).map(|(a, c)| a.re * c.re + a.im * c.im).sum()
    };
    let mut ax = vec![Complex::default(); n];
    apply(&x, &mut ax);
    let mut r: Vec<Complex> = b.iter().zip(&ax).map(|(bi, ai)| bi.sub(*ai)).collect();
    let mut p = r.clone();
    let mut rr = dot(&r, &r);
    let goal = CG_TOLERANCE * CG_TOLERANCE * dot(b, b);
    let mut ap = vec![Complex::default(); n];
    for _ in 0..CG_STEPS {
        if rr <= goal {
            break;
        }
        apply(&p, &mut ap);
        let pap = dot(&p, &ap);
        if pap <= 0.0 {
            break;
        }
        let alpha = rr / pap;
        for i in 0..n {
            x[i] = x[i].add(p[i].scale(alpha));
            r[i] = r[i].sub(ap[i].scale(alpha));
        }
        let next = dot(&r, &r);
        let beta = next / rr;
        rr = next;
        for i in 0..n {
            p[i] = r[i].add(p[i].scale(beta));
        }
    }
    x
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

//! Rigid flat patches of faces: the trial unfoldings strip selection grows and joins.
//!
//! Every face starts as its own patch, laid flat. Joining two patches across a connection moves
//! the smaller one rigidly onto the larger, so only pairs of faces from different patches can
//! newly collide; a join is refused when such a pair would overlap or the joined patch would no
//! longer fit the sheet. These checks are deliberately a little stricter than the final ones in
//! the unfold stage (a clearance between faces, a slack on the sheet size): selection runs on the
//! mesh itself, the nets on the thickness-offset meshes, which differ by a fraction of a
//! millimetre.

use std::sync::Arc;

use crate::flat;
use crate::geom::{
    Bounds, DVec2, Rotation, convex_hull, convex_separated_by, fit_rotation_any_angle, fits,
    hull_insert,
};
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::{ConnectionId, DualGraph};

/// Where patches must fit and how far apart unrelated faces of one patch must stay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatchRules {
    /// Printable width available to one patch, mm.
    pub width: f64,
    /// Printable height available to one patch, mm.
    pub height: f64,
    /// Minimum distance between faces of one patch that share no mesh vertex, mm.
    pub clearance: f64,
    /// Grid cell for the collision broad phase, mm.
    pub cell: f64,
}

/// Faces sharing a mesh vertex may touch there; allow this much rounding across the join.
const TOUCH_TOLERANCE: f64 = 1e-7;

/// How far apart faces `f` and `g` of one flat piece must stay: the clearance, or touching (up
/// to rounding) where they share a mesh vertex.
pub(super) fn gap(mesh: &Mesh, f: FaceId, g: FaceId, clearance: f64) -> f64 {
    let verts = mesh.face(f);
    if mesh.face(g).iter().any(|v| verts.contains(v)) { -TOUCH_TOLERANCE } else { clearance }
}

/// A rigid motion `p ↦ pa + rotation (p − qa)` in the plane.
#[derive(Clone, Copy, Debug)]
pub(super) struct Motion {
    pub pa: DVec2,
    pub qa: DVec2,
    pub rotation: Rotation,
}

impl Motion {
    /// The motion that lays face `fs`, placed at `fs_points`, across connection `c` onto its
    /// neighbour `fb` placed at `fb_points` (its copy of the shared edge onto `fb`'s); `None`
    /// if the edge is degenerate.
    pub(super) fn across(
        mesh: &Mesh,
        dual: &DualGraph,
        c: ConnectionId,
        (fb, fb_points): (FaceId, &[DVec2]),
        (fs, fs_points): (FaceId, &[DVec2]),
    ) -> Option<Motion> {
        let [a, b] = dual.connection(c).edge;
        let pa = flat::point_of(mesh, fb, fb_points, a)?;
        let pb = flat::point_of(mesh, fb, fb_points, b)?;
        let qa = flat::point_of(mesh, fs, fs_points, a)?;
        let qb = flat::point_of(mesh, fs, fs_points, b)?;
        let u = qb - qa;
        let w = pb - pa;
        let norm = u.length() * w.length();
        if norm == 0.0 {
            return None;
        }
        let rotation = Rotation { cos: u.dot(w) / norm, sin: u.perp_dot(w) / norm };
        Some(Motion { pa, qa, rotation })
    }

    /// Where the motion takes `p`.
    pub(super) fn apply(&self, p: DVec2) -> DVec2 {
        self.pa + self.rotation.apply(p - self.qa)
    }
}

/// A patch of two or more faces, laid flat in one frame.
#[derive(Clone, Debug)]
struct Patch {
    faces: Vec<FaceId>,
    /// Every face's points, face after face: face `k`'s are `points[starts[k]..starts[k + 1]]`
    /// (one allocation per patch, not per face).
    points: Vec<DVec2>,
    starts: Vec<u32>,
    grid: CellMap,
    hull: Vec<DVec2>,
    /// The hull's bounds (neither is kept up for patches that fit anything).
    bounds: Bounds,
}

impl Patch {
    /// The points of its `k`-th face.
    fn face(&self, k: usize) -> &[DVec2] {
        &self.points[self.starts[k] as usize..self.starts[k + 1] as usize]
    }
}

/// Every face laid flat alone, as a patch of one face: shared by every copy of the patches,
/// so a copy costs a few bytes per face until its faces are joined.
#[derive(Debug)]
struct Singles {
    /// Face `f` itself, at index `f` (a patch's faces are a slice).
    faces: Vec<FaceId>,
    /// Face `f`'s points are `points[starts[f]..starts[f + 1]]`.
    points: Vec<DVec2>,
    starts: Vec<u32>,
    /// Face `f`'s convex hull is `hulls[hull_starts[f]..hull_starts[f + 1]]`.
    hulls: Vec<DVec2>,
    hull_starts: Vec<u32>,
}

/// What a patch id stands for: its face alone (as [`Singles`] has it), faces joined, or
/// nothing (joined into another patch).
#[derive(Clone, Debug)]
enum Slot {
    Single,
    Joined(Box<Patch>),
    Gone,
}

/// A patch as its joins read it, one face alone or joined.
#[derive(Clone, Copy)]
struct View<'a> {
    faces: &'a [FaceId],
    /// The points face `k`'s are in: `points[starts[k]..starts[k + 1]]`.
    points: &'a [DVec2],
    starts: &'a [u32],
    /// The collision grid (`None`: check every face).
    grid: Option<&'a CellMap>,
    hull: &'a [DVec2],
    /// The hull's bounds, where kept ([`View::bounds`] has them for a face alone).
    kept_bounds: Option<Bounds>,
}

impl<'a> View<'a> {
    /// The points of its `k`-th face.
    fn face(&self, k: usize) -> &'a [DVec2] {
        &self.points[self.starts[k] as usize..self.starts[k + 1] as usize]
    }

    /// The hull's bounds: kept by a joined patch, a face alone's from its hull.
    fn bounds(&self) -> Bounds {
        self.kept_bounds.unwrap_or_else(|| Bounds::of(self.hull.iter().copied()))
    }

    /// Every face's points, face after face.
    fn all_points(&self) -> &'a [DVec2] {
        &self.points[self.starts[0] as usize..self.starts[self.faces.len()] as usize]
    }
}

/// Patch `id` as `slot` has it.
fn view<'a>(singles: &'a Singles, id: u32, slot: &'a Slot) -> View<'a> {
    let i = id as usize;
    match slot {
        Slot::Single => {
            let hull = singles.hull_starts[i] as usize..singles.hull_starts[i + 1] as usize;
            View {
                faces: &singles.faces[i..=i],
                points: &singles.points,
                starts: &singles.starts[i..i + 2],
                grid: None,
                hull: &singles.hulls[hull],
                kept_bounds: None,
            }
        }
        Slot::Joined(patch) => View {
            faces: &patch.faces,
            points: &patch.points,
            starts: &patch.starts,
            grid: Some(&patch.grid),
            hull: &patch.hull,
            kept_bounds: Some(patch.bounds),
        },
        Slot::Gone => unreachable!("owners point at live patches"),
    }
}

/// Two patches about to be joined across a connection: the small one moves by `motion`.
struct Join {
    big_id: u32,
    small_id: u32,
    motion: Motion,
}

/// The hull of two patches joined, as far as it is known before the join is decided.
enum JoinedHull {
    /// Patches that fit anything keep no hull.
    None,
    /// The small patch's hull corners, moved, to be added to the big one's when it joins.
    Corners(Vec<DVec2>),
    /// The joined hull itself.
    Whole(Vec<DVec2>),
}

/// A partition of the mesh's faces into patches, each laid flat.
#[derive(Clone, Debug)]
pub struct Patches<'m> {
    mesh: &'m Mesh,
    dual: &'m DualGraph,
    rules: PatchRules,
    owner: Vec<u32>,
    slot: Vec<u32>,
    singles: Arc<Singles>,
    /// Per patch id (a face's own id is its patch's while it is alone).
    patches: Vec<Slot>,
}

impl<'m> Patches<'m> {
    /// Every face its own patch. Fails with the first face that alone does not fit.
    pub fn singletons(
        mesh: &'m Mesh,
        dual: &'m DualGraph,
        rules: PatchRules,
    ) -> Result<Self, (FaceId, DVec2)> {
        let n = mesh.face_count();
        let mut singles = Singles {
            faces: mesh.face_ids().collect(),
            points: Vec::with_capacity(3 * n),
            starts: Vec::with_capacity(n + 1),
            hulls: Vec::with_capacity(3 * n),
            hull_starts: Vec::with_capacity(n + 1),
        };
        singles.starts.push(0);
        singles.hull_starts.push(0);
        for f in mesh.face_ids() {
            let points = flat::place_root(mesh, mesh.vertices(), f);
            let hull = convex_hull(&points);
            if fit_rotation_any_angle(&hull, rules.width, rules.height).is_none() {
                return Err((f, Bounds::of(points.iter().copied()).size()));
            }
            singles.points.extend_from_slice(&points);
            singles.starts.push(singles.points.len() as u32);
            singles.hulls.extend_from_slice(&hull);
            singles.hull_starts.push(singles.hulls.len() as u32);
        }
        let n = n as u32;
        Ok(Patches {
            mesh,
            dual,
            rules,
            owner: (0..n).collect(),
            slot: vec![0; n as usize],
            singles: Arc::new(singles),
            patches: vec![Slot::Single; n as usize],
        })
    }

    /// The patch holding face `f`.
    pub fn owner(&self, f: FaceId) -> u32 {
        self.owner[f.index()]
    }

    /// Joins the patches on either side of connection `c` if they differ and the joined patch
    /// stays free of overlaps and fits. Returns whether it joined.
    pub fn try_join(&mut self, c: ConnectionId) -> bool {
        let Some(Join { big_id, small_id, motion }) = self.join_across(c) else { return false };
        let moved = |p: DVec2| motion.apply(p);
        let (big, small) = (self.patch(big_id), self.patch(small_id));
        // The joined hull's bounds are those of both hulls' corners, so the quick test needs no
        // hull; the hull is made before the join only when the test by its edges is needed.
        let mut hull = JoinedHull::None;
        let mut bounds = None;
        if !self.unbounded() {
            let corners: Vec<DVec2> = small.hull.iter().map(|&p| moved(p)).collect();
            let kept = big.bounds();
            let joined = Bounds::of(corners.iter().copied().chain([kept.min, kept.max]));
            bounds = Some(joined);
            let size = joined.size();
            let (w_fit, h_fit) = (self.rules.width, self.rules.height);
            let quick =
                (size.x <= w_fit && size.y <= h_fit) || (size.x <= h_fit && size.y <= w_fit);
            hull = if corners.len() > SMALL_HULL {
                let mut points = big.hull.to_vec();
                points.extend(corners);
                JoinedHull::Whole(convex_hull(&points))
            } else if quick {
                JoinedHull::Corners(corners)
            } else {
                let mut joined = big.hull.to_vec();
                for &p in &corners {
                    hull_insert(&mut joined, p);
                }
                JoinedHull::Whole(joined)
            };
            if let JoinedHull::Whole(joined) = &hull
                && !quick
                && !fits(joined, w_fit, h_fit)
            {
                return false;
            }
        }

        let first = small.starts[0] as usize;
        let moved_points: Vec<DVec2> = small.all_points().iter().map(|&p| moved(p)).collect();
        // Face `k` of the small patch, moved.
        let moved_face = |small: &View<'_>, k: usize| {
            &moved_points[small.starts[k] as usize - first..small.starts[k + 1] as usize - first]
        };
        for (k, &face) in small.faces.iter().enumerate() {
            if self.collides(big, face, moved_face(&small, k)) {
                return false;
            }
        }

        // Commit: move the small patch's faces into the big one (made a patch of its own
        // first, if its face was alone).
        let singles = Arc::clone(&self.singles);
        let small_slot = std::mem::replace(&mut self.patches[small_id as usize], Slot::Gone);
        let small = view(&singles, small_id, &small_slot);
        if matches!(self.patches[big_id as usize], Slot::Single) {
            let alone = view(&singles, big_id, &Slot::Single);
            let patch = Patch {
                faces: alone.faces.to_vec(),
                points: alone.all_points().to_vec(),
                starts: vec![0, alone.all_points().len() as u32],
                grid: CellMap::default(),
                hull: if self.unbounded() { Vec::new() } else { alone.hull.to_vec() },
                bounds: alone.bounds(),
            };
            self.patches[big_id as usize] = Slot::Joined(Box::new(patch));
        }
        let cell = self.rules.cell;
        let Slot::Joined(big) = &mut self.patches[big_id as usize] else {
            unreachable!("the big patch is joined now")
        };
        for (k, &face) in small.faces.iter().enumerate() {
            self.owner[face.index()] = big_id;
            self.slot[face.index()] = big.faces.len() as u32;
            big.faces.push(face);
            insert(big, face, moved_face(&small, k), cell);
        }
        match hull {
            JoinedHull::None => {}
            JoinedHull::Corners(corners) => {
                for p in corners {
                    hull_insert(&mut big.hull, p);
                }
            }
            JoinedHull::Whole(joined) => big.hull = joined,
        }
        if let Some(bounds) = bounds {
            big.bounds = bounds;
        }
        true
    }

    /// The rigid motion that lays the smaller patch beside `c` onto the larger one.
    fn join_across(&self, c: ConnectionId) -> Option<Join> {
        let connection = *self.dual.connection(c);
        let [f, g] = connection.faces;
        let (pf, pg) = (self.owner(f), self.owner(g));
        if pf == pg {
            return None;
        }
        let (big_id, small_id, fb, fs) = {
            let nf = self.patch(pf).faces.len();
            let ng = self.patch(pg).faces.len();
            if nf >= ng { (pf, pg, f, g) } else { (pg, pf, g, f) }
        };
        let big = self.patch(big_id);
        let small = self.patch(small_id);
        let fb_points = big.face(self.slot[fb.index()] as usize);
        let fs_points = small.face(self.slot[fs.index()] as usize);
        // The rigid motion taking the small patch's copy of the edge onto the big one's.
        let motion = Motion::across(self.mesh, self.dual, c, (fb, fb_points), (fs, fs_points))?;
        Some(Join { big_id, small_id, motion })
    }

    /// Whether the rules let a patch of any size fit (cutting folds with these first, and
    /// cuts for the sheet afterwards).
    fn unbounded(&self) -> bool {
        self.rules.width == f64::INFINITY && self.rules.height == f64::INFINITY
    }

    /// Whether face `face` at `points` would collide with any face of `patch`.
    fn collides(&self, patch: View<'_>, face: FaceId, points: &[DVec2]) -> bool {
        let clearance = self.rules.clearance;
        let collides_with = |k: u32| {
            let gap = gap(self.mesh, face, patch.faces[k as usize], clearance);
            !convex_separated_by(points, patch.face(k as usize), gap)
        };
        let Some(grid) = patch.grid.filter(|g| !g.is_empty()) else {
            return (0..patch.faces.len() as u32).any(collides_with);
        };
        let b = Bounds::of(points.iter().copied());
        let (lo, hi) = (
            cell_of(b.min - clearance, self.rules.cell),
            cell_of(b.max + clearance, self.rules.cell),
        );
        for gx in lo.0..=hi.0 {
            for gy in lo.1..=hi.1 {
                let Some(bucket) = grid.get(&(gx, gy)) else { continue };
                if bucket.iter().any(|&k| collides_with(k)) {
                    return true;
                }
            }
        }
        false
    }

    fn patch(&self, id: u32) -> View<'_> {
        view(&self.singles, id, &self.patches[id as usize])
    }

    /// Face `f` laid flat, in its patch's frame (every face of a patch in one frame).
    pub fn placed(&self, f: FaceId) -> &[DVec2] {
        self.patch(self.owner(f)).face(self.slot[f.index()] as usize)
    }

    /// The live patches' faces, each sorted, patches ordered by their smallest face.
    pub fn groups(&self) -> Vec<Vec<FaceId>> {
        let mut groups: Vec<Vec<FaceId>> = (0..self.patches.len())
            .filter(|&i| !matches!(self.patches[i], Slot::Gone))
            .map(|i| {
                let mut faces = self.patch(i as u32).faces.to_vec();
                faces.sort_unstable();
                faces
            })
            .collect();
        groups.sort_unstable_by_key(|g| g[0]);
        groups
    }
}

/// A patch's collision grid: per cell, the faces (by slot) whose bounds meet it. Only looked
/// up, never iterated, so its order cannot reach an output.
type CellMap = crate::cell_hash::CellMap<(i64, i64), Vec<u32>>;

fn cell_of(p: DVec2, cell: f64) -> (i64, i64) {
    ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64)
}

/// A smaller patch's hull has its corners added to the larger one's one by one
/// ([`hull_insert`]); a larger one is merged with it by a new hull of both.
const SMALL_HULL: usize = 8;

/// Patches of fewer faces keep no collision grid: a new face is checked against each of
/// theirs (most patches are single faces, and a grid per face would be most of their memory).
const GRID_FROM: usize = 16;

fn insert(patch: &mut Patch, face: FaceId, points: &[DVec2], cell: f64) {
    debug_assert_eq!(patch.faces.last(), Some(&face));
    patch.points.extend_from_slice(points);
    patch.starts.push(patch.points.len() as u32);
    let faces = patch.faces.len();
    if faces < GRID_FROM {
        return;
    }
    let first = if patch.grid.is_empty() { 0 } else { faces - 1 };
    for k in first..faces {
        let b = Bounds::of(patch.face(k).iter().copied());
        let (lo, hi) = (cell_of(b.min, cell), cell_of(b.max, cell));
        for gx in lo.0..=hi.0 {
            for gy in lo.1..=hi.1 {
                patch.grid.entry((gx, gy)).or_default().push(k as u32);
            }
        }
    }
}

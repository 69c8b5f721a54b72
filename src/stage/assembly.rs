//! The `assembly` stage: the order in which to stick the strips together (paper 3.6) and the
//! drawings of the model with each strip's tag, for the assembly sheet.

use crate::geom::DVec2;
use crate::stage::Layer;

/// A strip as the assembly sheet names it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StripRef {
    /// The strip's label (as on its sheet).
    pub label: String,
    /// Its layer.
    pub layer: Layer,
    /// Number of faces in the strip.
    pub faces: usize,
}

/// What one step puts onto the model.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Piece {
    /// One strip on its own: every step of [`Order::Zigzag`], and in [`Order::Pairs`] the strips
    /// the pairing left without a partner.
    Strip(StripRef),
    /// [`Order::Pairs`]: a layer-A strip and a layer-B strip that share faces, stuck together
    /// face to face (A's glued side onto B's) before the assembly proper, then placed as one.
    Pair {
        /// The layer-A strip.
        a: StripRef,
        /// The layer-B strip.
        b: StripRef,
        /// Faces the two share: the area glued when making the pair (at least 1).
        shared: usize,
    },
}

impl Piece {
    /// The name the sheet gives it: the strip's label, or `A3+B2` for a pair.
    pub fn name(&self) -> String {
        match self {
            Piece::Strip(strip) => strip.label.clone(),
            Piece::Pair { a, b, .. } => format!("{}+{}", a.label, b.label),
        }
    }

    /// Its strips: one, or a pair's A then B.
    pub fn strips(&self) -> Vec<&StripRef> {
        match self {
            Piece::Strip(strip) => vec![strip],
            Piece::Pair { a, b, .. } => vec![a, b],
        }
    }
}

/// One step of the assembly: glue this piece onto the pieces already placed.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Step {
    /// What is placed.
    pub piece: Piece,
    /// Names ([`Piece::name`]) of the pieces placed in earlier steps that this one is face-glued
    /// to (a strip of one layer on a strip of the other sharing faces with it), in the order they
    /// were placed. Empty only for the first step, and for the first step of each further part
    /// of a model whose strips share no face with what came before.
    pub onto: Vec<String>,
}

/// A drawing of one layer of the model: the mesh projected flat, strip boundaries marked.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayerView {
    /// Every face's projected outline (y up, mm, view origin arbitrary).
    pub faces: Vec<Vec<DVec2>>,
    /// Edges where two strips of this layer meet, or the mesh boundary.
    pub seams: Vec<[DVec2; 2]>,
    /// Each strip's label at a point inside it.
    pub labels: Vec<(String, DVec2)>,
}

/// The assembly instructions for one model.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModelAssembly {
    /// Model name.
    pub name: String,
    /// Steps in order. Every strip of the model is in exactly one step's [`Step::piece`]; in
    /// [`Order::Pairs`] the pairs to make first are the steps' [`Piece::Pair`]s
    /// ([`ModelAssembly::pairs`]).
    pub steps: Vec<Step>,
    /// Drawings of layer A and layer B, seen from the same side.
    pub views: [LayerView; 2],
    /// Connections left unconnected (to glue by hand), as projected segments.
    pub unconnected: Vec<[DVec2; 2]>,
}

impl ModelAssembly {
    /// The pairs to stick together before the assembly proper ([`Order::Pairs`]; none in
    /// zigzag order), in the order they are then placed.
    pub fn pairs(&self) -> impl Iterator<Item = &Piece> {
        self.steps.iter().map(|s| &s.piece).filter(|p| matches!(p, Piece::Pair { .. }))
    }
}

/// The order of assembly (`[assembly] order`, paper 3.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Order {
    /// One strip at a time from one edge of the model, each glued onto strips of the other layer
    /// already placed, alternating layers where the strips allow.
    Zigzag,
    /// First each layer-A strip stuck to the layer-B strip it shares the most faces with, then
    /// the pairs (and the strips left single) assembled from one edge like zigzag; the paper's
    /// remedy for shifting that accumulates between the layers.
    Pairs,
}

impl Order {
    /// Both orders, in the order the manifest documents them.
    pub const ALL: [Order; 2] = [Order::Zigzag, Order::Pairs];

    /// The manifest's name for it.
    pub fn name(self) -> &'static str {
        match self {
            Order::Zigzag => "zigzag",
            Order::Pairs => "pairs",
        }
    }
}

/// Assembly instructions for the whole build.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AssemblyPlan {
    /// Project name.
    pub project: String,
    /// The order the steps follow.
    pub order: Order,
    /// Per model, in manifest order.
    pub models: Vec<ModelAssembly>,
}

use std::cmp::Reverse;
use std::collections::{BTreeMap, BTreeSet, BinaryHeap};

use crate::geom::DVec3;
use crate::mesh::{FaceId, Mesh, VertexId};
use crate::stage::dual::DualGraph;
use crate::stage::strips::StripSets;

/// Bump when the plan changes for the same inputs.
pub const VERSION: u32 = 2;

/// One model's inputs to the plan.
#[derive(Clone, Copy, Debug)]
pub struct ModelInput<'a> {
    /// Model name.
    pub name: &'a str,
    /// Its mesh.
    pub mesh: &'a Mesh,
    /// Its dual graph.
    pub dual: &'a DualGraph,
    /// Its strips.
    pub strips: &'a StripSets,
    /// Strip labels per layer, parallel to the strips.
    pub labels: [&'a [String]; 2],
}

/// Orders the strips for assembly and draws each layer.
///
/// The order follows the paper (3.6): start at one edge of the model, the piece reaching
/// furthest towards the negative end of the model's longest axis, then keep adding a piece glued
/// to pieces already placed (sharing faces with them), the one reaching nearest that start edge
/// first, so the work sweeps across the surface (ties: more faces in contact, then lower index).
/// In [`Order::Zigzag`] a piece is one strip and the next strip is of the other layer whenever
/// one glued to the placed strips remains; in [`Order::Pairs`] the strips are first paired
/// ([`pair_strips`]) and a piece is a pair or a strip left single. `O(E log E)` per model for
/// `E` pairs of strips sharing faces (at most the face count).
pub fn plan(project: &str, models: &[ModelInput<'_>], order: Order) -> AssemblyPlan {
    AssemblyPlan {
        project: project.to_string(),
        order,
        models: models.iter().map(|m| plan_model(m, order)).collect(),
    }
}

/// Faces shared by strip `a` of layer A and strip `b` of layer B, keyed `(a, b)`; only pairs
/// sharing at least one face.
type Shared = BTreeMap<(usize, usize), usize>;

/// Pairs each layer-A strip with at most one layer-B strip and back, greedily by shared faces:
/// the two strips sharing the most faces first (ties by lower A index, then lower B index), then
/// the most among the strips still free, and so on. Returns `(a, b, shared faces)` by A index;
/// strips left out stay single. Deterministic; `O(E log E)`.
pub fn pair_strips(shared: &Shared, counts: [usize; 2]) -> Vec<(usize, usize, usize)> {
    let mut edges: Vec<(usize, usize, usize)> =
        shared.iter().filter(|&(_, &n)| n > 0).map(|(&(a, b), &n)| (a, b, n)).collect();
    edges.sort_by(|x, y| y.2.cmp(&x.2).then(x.0.cmp(&y.0)).then(x.1.cmp(&y.1)));
    let mut taken = [vec![false; counts[0]], vec![false; counts[1]]];
    let mut pairs = Vec::new();
    for (a, b, n) in edges {
        if !taken[0][a] && !taken[1][b] {
            taken[0][a] = true;
            taken[1][b] = true;
            pairs.push((a, b, n));
        }
    }
    pairs.sort_unstable();
    pairs
}

/// What the sweep knows of one piece.
#[derive(Clone, Copy, Debug)]
struct Unit {
    /// Which queue it waits in when the sweep alternates: its layer's index.
    queue: usize,
    /// How near it reaches the start edge: its lowest face centroid along the sweep axis, in
    /// micrometres (rounded, so mirror-image pieces tie and the tie-breaks decide).
    start: i64,
}

/// The order of the sweep over `units`, whose contacts are `adjacency` (per unit, `(other unit,
/// shared faces)`, sorted by other unit). With `alternate`, the next unit comes from the other
/// queue than the last one's whenever that queue holds a unit in contact; without, all units
/// wait in one queue.
///
/// Each queue is a heap of `(start, contact, index)` keys; a unit's contact only grows, so an
/// entry whose contact is no longer the unit's is stale and skipped. A new part of a model in
/// several parts starts from the unplaced unit nearest the start edge.
fn sweep(units: &[Unit], adjacency: &[Vec<(usize, usize)>], alternate: bool) -> Vec<usize> {
    type Key = Reverse<(i64, Reverse<usize>, usize)>;
    let n = units.len();
    let queue_of = |i: usize| if alternate { units[i].queue } else { 0 };
    let mut seeds: Vec<usize> = (0..n).collect();
    seeds.sort_by_key(|&i| (units[i].start, units[i].queue, i));
    let mut seeds = seeds.into_iter();
    let mut placed = vec![false; n];
    let mut contact = vec![0usize; n];
    let mut queues: [BinaryHeap<Key>; 2] = [BinaryHeap::new(), BinaryHeap::new()];
    let mut order = Vec::with_capacity(n);
    let mut last_queue = None;
    while order.len() < n {
        let preferred = match last_queue {
            Some(q) if alternate => [1 - q, q],
            _ => [0, 1],
        };
        let mut next = None;
        for q in preferred {
            while let Some(Reverse((_, Reverse(c), i))) = queues[q].pop() {
                if !placed[i] && contact[i] == c {
                    next = Some(i);
                    break;
                }
            }
            if next.is_some() {
                break;
            }
        }
        let next = next.or_else(|| seeds.by_ref().find(|&i| !placed[i]));
        let Some(i) = next else { break };
        placed[i] = true;
        order.push(i);
        last_queue = Some(queue_of(i));
        for &(j, shared) in &adjacency[i] {
            if !placed[j] {
                contact[j] += shared;
                queues[queue_of(j)].push(Reverse((units[j].start, Reverse(contact[j]), j)));
            }
        }
    }
    order
}

/// Per unit, `(other unit, shared faces)` sorted by other unit, from the strips' shared faces
/// and the unit of each strip; faces shared within a unit (a pair) do not count.
fn unit_adjacency(
    shared: &Shared,
    unit_of: &[Vec<usize>; 2],
    units: usize,
) -> Vec<Vec<(usize, usize)>> {
    let mut between: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    for (&(a, b), &n) in shared {
        let (u, v) = (unit_of[0][a], unit_of[1][b]);
        if u != v {
            *between.entry((u, v)).or_default() += n;
            *between.entry((v, u)).or_default() += n;
        }
    }
    let mut adjacency = vec![Vec::new(); units];
    for ((u, v), n) in between {
        adjacency[u].push((v, n));
    }
    adjacency
}

/// Every strip of both layers (by its label) appears in exactly one step, and nothing else.
pub fn steps_place_every_strip_once(steps: &[Step], labels: [&[String]; 2]) -> bool {
    let mut expected: BTreeSet<(usize, &str)> = BTreeSet::new();
    for (l, layer) in labels.iter().enumerate() {
        expected.extend(layer.iter().map(|s| (l, s.as_str())));
    }
    let mut seen: BTreeSet<(usize, &str)> = BTreeSet::new();
    let all_known_once = steps.iter().flat_map(|s| s.piece.strips()).all(|strip| {
        let key = (strip.layer.index(), strip.label.as_str());
        expected.contains(&key) && seen.insert(key)
    });
    all_known_once && seen.len() == expected.len()
}

/// One model's plan: its steps in `order`, its two layer views and its unconnected edges.
fn plan_model(input: &ModelInput<'_>, order: Order) -> ModelAssembly {
    let mesh = input.mesh;
    let centroids: Vec<DVec3> = mesh.face_ids().map(|f| mesh.face_centroid(f)).collect();
    let (sweep_axis, view) = axes(&centroids);
    let strip_of = strip_of_faces(input);
    let shared = shared_faces(&strip_of);
    let start = strip_starts(input, &strip_of, &centroids, sweep_axis);
    let Pieces { pieces, units, unit_of } = pieces(input, order, &shared, &start);
    let adjacency = unit_adjacency(&shared, &unit_of, units.len());
    let sequence = sweep(&units, &adjacency, order == Order::Zigzag);
    let steps = steps(&pieces, &adjacency, &sequence);
    debug_assert!(steps_place_every_strip_once(&steps, input.labels));
    let visible: Vec<bool> = mesh
        .face_ids()
        .map(|f| mesh.face_area_normal_in(f, mesh.vertices())[view.axis] >= 0.0)
        .collect();
    let views = [0, 1].map(|l| layer_view(input, l, view, &strip_of[l], &visible, &centroids));
    let unconnected = input
        .strips
        .unconnected
        .iter()
        .map(|&c| {
            let e = input.dual.connection(c).edge;
            [view.project(mesh.position(e[0])), view.project(mesh.position(e[1]))]
        })
        .collect();
    ModelAssembly { name: input.name.to_string(), steps, views, unconnected }
}

/// The direction the drawings look along: the axis (0, 1, 2 for x, y, z) of the model's
/// shortest extent, so that they show the most of it.
#[derive(Clone, Copy, Debug)]
struct View {
    axis: usize,
}

impl View {
    /// `p` projected along the view axis, the other two axes in cyclic order.
    fn project(self, p: DVec3) -> DVec2 {
        match self.axis {
            2 => DVec2::new(p.x, p.y),
            0 => DVec2::new(p.y, p.z),
            _ => DVec2::new(p.z, p.x),
        }
    }
}

/// The sweep axis (of the face centroids' longest extent, where the assembly starts at the
/// negative end) and the view (along their shortest).
fn axes(centroids: &[DVec3]) -> (usize, View) {
    let (lo, hi) = centroids
        .iter()
        .fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), &c| {
            (lo.min(c), hi.max(c))
        });
    let extent = hi - lo;
    let sweep_axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let view_axis = if extent.z <= extent.x && extent.z <= extent.y {
        2
    } else if extent.y <= extent.x {
        1
    } else {
        0
    };
    (sweep_axis, View { axis: view_axis })
}

/// Per layer, per face, the index of the layer's strip that holds the face.
fn strip_of_faces(input: &ModelInput<'_>) -> [Vec<usize>; 2] {
    let face_count = input.mesh.face_count();
    let mut strip_of = [vec![0usize; face_count], vec![0usize; face_count]];
    for layer in Layer::BOTH {
        for (k, strip) in input.strips.layer(layer).iter().enumerate() {
            for f in &strip.faces {
                strip_of[layer.index()][f.index()] = k;
            }
        }
    }
    strip_of
}

/// The faces shared by each strip of layer A and strip of layer B.
fn shared_faces(strip_of: &[Vec<usize>; 2]) -> Shared {
    let mut shared: Shared = BTreeMap::new();
    for (&a, &b) in strip_of[0].iter().zip(&strip_of[1]) {
        *shared.entry((a, b)).or_default() += 1;
    }
    shared
}

/// Per layer, each strip's lowest face centroid along the sweep axis, in micrometres.
fn strip_starts(
    input: &ModelInput<'_>,
    strip_of: &[Vec<usize>; 2],
    centroids: &[DVec3],
    sweep_axis: usize,
) -> [Vec<i64>; 2] {
    let counts = [input.strips.layers[0].len(), input.strips.layers[1].len()];
    let mut lowest = [vec![f64::INFINITY; counts[0]], vec![f64::INFINITY; counts[1]]];
    for (f, c) in centroids.iter().enumerate() {
        for l in 0..2 {
            let s = &mut lowest[l][strip_of[l][f]];
            *s = s.min(c[sweep_axis]);
        }
    }
    // Rounded to micrometres (mesh units are mm): exact, and mirror images tie.
    lowest.map(|layer| layer.into_iter().map(|x| (x * 1000.0).round() as i64).collect())
}

/// The pieces of the assembly and what the sweep knows of each.
struct Pieces {
    pieces: Vec<Piece>,
    /// Parallel to `pieces`.
    units: Vec<Unit>,
    /// `unit_of[l][k]` is the piece of strip `k` of layer `l`.
    unit_of: [Vec<usize>; 2],
}

/// The pieces `order` places: every strip on its own ([`Order::Zigzag`]), or the pairs
/// [`pair_strips`] makes and the strips it leaves single ([`Order::Pairs`]), in layer then
/// strip order, a pair at its A strip.
fn pieces(input: &ModelInput<'_>, order: Order, shared: &Shared, start: &[Vec<i64>; 2]) -> Pieces {
    let counts = [input.strips.layers[0].len(), input.strips.layers[1].len()];
    let strip = |l: usize, k: usize| StripRef {
        label: input.labels[l][k].clone(),
        layer: Layer::BOTH[l],
        faces: input.strips.layers[l][k].faces.len(),
    };
    let mut out = Pieces {
        pieces: Vec::new(),
        units: Vec::new(),
        unit_of: [vec![0usize; counts[0]], vec![0usize; counts[1]]],
    };
    let mut partner = [vec![None; counts[0]], vec![None; counts[1]]];
    if order == Order::Pairs {
        for (a, b, n) in pair_strips(shared, counts) {
            partner[0][a] = Some((b, n));
            partner[1][b] = Some((a, n));
        }
    }
    for l in 0..2 {
        for k in 0..counts[l] {
            let (piece, reach) = match partner[l][k] {
                None => (Piece::Strip(strip(l, k)), start[l][k]),
                // A pair is made once, at its A strip.
                Some(_) if l == 1 => continue,
                Some((b, shared)) => {
                    out.unit_of[1][b] = out.pieces.len();
                    let pair = Piece::Pair { a: strip(0, k), b: strip(1, b), shared };
                    (pair, start[0][k].min(start[1][b]))
                }
            };
            out.unit_of[l][k] = out.pieces.len();
            out.pieces.push(piece);
            out.units.push(Unit { queue: l, start: reach });
        }
    }
    out
}

/// The steps placing `pieces` in the order `sequence`, each naming the pieces placed before it
/// that it is glued to (its contacts in `adjacency`), in the order they were placed.
fn steps(pieces: &[Piece], adjacency: &[Vec<(usize, usize)>], sequence: &[usize]) -> Vec<Step> {
    let mut position = vec![0usize; pieces.len()];
    for (p, &u) in sequence.iter().enumerate() {
        position[u] = p;
    }
    let names: Vec<String> = pieces.iter().map(Piece::name).collect();
    sequence
        .iter()
        .map(|&u| {
            let mut earlier: Vec<usize> = adjacency[u]
                .iter()
                .map(|&(v, _)| v)
                .filter(|&v| position[v] < position[u])
                .collect();
            earlier.sort_unstable_by_key(|&v| position[v]);
            let onto = earlier.into_iter().map(|v| names[v].clone()).collect();
            Step { piece: pieces[u].clone(), onto }
        })
        .collect()
}

/// The drawing of layer `l` seen along `view`: the faces facing the viewer (`visible`), the
/// seams (the mesh boundary, and connections between two strips of this layer, `strip_of`,
/// where either face is visible) and each strip's label at its visible face nearest the mean
/// of its visible faces' centroids (none when no face of it is visible).
fn layer_view(
    input: &ModelInput<'_>,
    l: usize,
    view: View,
    strip_of: &[usize],
    visible: &[bool],
    centroids: &[DVec3],
) -> LayerView {
    let mesh = input.mesh;
    let segment =
        |e: [VertexId; 2]| [view.project(mesh.position(e[0])), view.project(mesh.position(e[1]))];
    let outline =
        |f: FaceId| mesh.face(f).iter().map(|&v| view.project(mesh.position(v))).collect();
    let faces = mesh.face_ids().filter(|f| visible[f.index()]).map(outline).collect();
    let mut seams = Vec::new();
    for e in &input.dual.boundary_edges {
        seams.push(segment(*e));
    }
    for c in &input.dual.connections {
        let [f, g] = c.faces;
        let cut = strip_of[f.index()] != strip_of[g.index()];
        if cut && (visible[f.index()] || visible[g.index()]) {
            seams.push(segment(c.edge));
        }
    }
    let labels = input
        .strips
        .layer(Layer::BOTH[l])
        .iter()
        .enumerate()
        .filter_map(|(k, strip)| {
            let shown: Vec<DVec2> = strip
                .faces
                .iter()
                .filter(|f| visible[f.index()])
                .map(|f| view.project(centroids[f.index()]))
                .collect();
            let mean = shown.iter().copied().sum::<DVec2>() / shown.len().max(1) as f64;
            let at = shown
                .iter()
                .copied()
                .min_by(|a, b| a.distance_squared(mean).total_cmp(&b.distance_squared(mean)))?;
            Some((input.labels[l][k].clone(), at))
        })
        .collect();
    LayerView { faces, seams, labels }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shared(entries: &[((usize, usize), usize)]) -> Shared {
        entries.iter().copied().collect()
    }

    #[test]
    fn pairing_takes_the_largest_shares_first_and_ties_by_index() {
        let s = shared(&[((0, 0), 3), ((0, 1), 5), ((1, 1), 4), ((1, 0), 1)]);
        assert_eq!(pair_strips(&s, [2, 2]), vec![(0, 1, 5), (1, 0, 1)]);
        let s = shared(&[((0, 0), 2), ((1, 0), 2), ((1, 1), 2)]);
        assert_eq!(pair_strips(&s, [2, 2]), vec![(0, 0, 2), (1, 1, 2)]);
        // A strip of the larger layer stays single.
        let s = shared(&[((0, 0), 2), ((1, 0), 2), ((2, 0), 1)]);
        assert_eq!(pair_strips(&s, [3, 1]), vec![(0, 0, 2)]);
        assert_eq!(pair_strips(&Shared::new(), [0, 0]), vec![]);
    }

    /// A band of strips like a zigzag model's: A0 B0 A1 B1 … side by side, each sharing faces
    /// with its two neighbours of the other layer, `start` growing along the band.
    fn band(n: usize) -> (Vec<Unit>, Vec<Vec<(usize, usize)>>) {
        let units = (0..n).map(|i| Unit { queue: i % 2, start: i as i64 }).collect();
        let mut adjacency = vec![Vec::new(); n];
        for i in 1..n {
            adjacency[i - 1].push((i, 2));
            adjacency[i].push((i - 1, 2));
        }
        (units, adjacency)
    }

    #[test]
    fn sweep_starts_at_the_edge_and_follows_contact() {
        let (units, adjacency) = band(7);
        assert_eq!(sweep(&units, &adjacency, true), vec![0, 1, 2, 3, 4, 5, 6]);
        // Started from the other end, the order runs back.
        let reversed: Vec<Unit> = units.iter().map(|u| Unit { start: -u.start, ..*u }).collect();
        assert_eq!(sweep(&reversed, &adjacency, true), vec![6, 5, 4, 3, 2, 1, 0]);
    }

    #[test]
    fn sweep_prefers_the_other_layer_over_a_nearer_strip() {
        // A0 (unit 0) touches B0 and B1; B0 touches A1. After A0, B0 (nearer than B1); then
        // A1, although B1 is nearer the edge, because the last strip was a B.
        let units = vec![
            Unit { queue: 0, start: 0 },
            Unit { queue: 1, start: 1 },
            Unit { queue: 1, start: 2 },
            Unit { queue: 0, start: 5 },
        ];
        let adjacency =
            vec![vec![(1, 1), (2, 1)], vec![(0, 1), (3, 1)], vec![(0, 1)], vec![(1, 1)]];
        assert_eq!(sweep(&units, &adjacency, true), vec![0, 1, 3, 2]);
        // Without alternation (pairs order), the nearer one first.
        assert_eq!(sweep(&units, &adjacency, false), vec![0, 1, 2, 3]);
        // Same start: the unit with more contact first, then the lower index.
        let units = vec![
            Unit { queue: 0, start: 0 },
            Unit { queue: 1, start: 3 },
            Unit { queue: 1, start: 3 },
            Unit { queue: 1, start: 3 },
        ];
        let adjacency =
            vec![vec![(1, 1), (2, 4), (3, 1)], vec![(0, 1)], vec![(0, 4)], vec![(0, 1)]];
        assert_eq!(sweep(&units, &adjacency, true), vec![0, 2, 1, 3]);
    }

    #[test]
    fn sweep_covers_separate_parts_from_the_edge() {
        // Two bands with no contact: the second starts from its unit nearest the edge.
        let units = vec![
            Unit { queue: 0, start: 0 },
            Unit { queue: 1, start: 1 },
            Unit { queue: 0, start: 9 },
            Unit { queue: 1, start: 4 },
        ];
        let adjacency = vec![vec![(1, 1)], vec![(0, 1)], vec![(3, 1)], vec![(2, 1)]];
        assert_eq!(sweep(&units, &adjacency, true), vec![0, 1, 3, 2]);
    }

    #[test]
    fn unit_adjacency_sums_contacts_and_ignores_faces_inside_a_pair() {
        // A0 and B0 are one pair (unit 0), A1 is unit 1, B1 unit 2.
        let s = shared(&[((0, 0), 4), ((0, 1), 2), ((1, 0), 1), ((1, 1), 3)]);
        let unit_of = [vec![0, 1], vec![0, 2]];
        assert_eq!(
            unit_adjacency(&s, &unit_of, 3),
            vec![vec![(1, 1), (2, 2)], vec![(0, 1), (2, 3)], vec![(0, 2), (1, 3)]]
        );
    }
}

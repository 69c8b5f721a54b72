//! Stage 6a, `assembly`: the order in which to stick the strips together (paper 3.6) and the
//! drawings of the model with each strip's tag, for the assembly sheet.

use crate::geom::DVec2;
use crate::stage::Layer;

/// One step of the assembly: stick this strip on.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The strip's label (as on its sheet).
    pub label: String,
    /// Its layer.
    pub layer: Layer,
    /// Labels of the strips of the other layer it is face-glued to, already placed ones first.
    pub glued_to: Vec<String>,
    /// Number of faces in the strip.
    pub faces: usize,
}

/// A drawing of one layer of the model: the mesh projected flat, strip boundaries marked.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerView {
    /// Every face's projected outline (y up, mm, view origin arbitrary).
    pub faces: Vec<Vec<DVec2>>,
    /// Edges where two strips of this layer meet, or the mesh boundary.
    pub seams: Vec<[DVec2; 2]>,
    /// Each strip's label at a point inside it.
    pub labels: Vec<(String, DVec2)>,
}

/// The assembly instructions for one model.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelAssembly {
    /// Model name.
    pub name: String,
    /// Steps in order.
    pub steps: Vec<Step>,
    /// Drawings of layer A and layer B, seen from the same side.
    pub views: [LayerView; 2],
    /// Connections left unconnected (to glue by hand), as projected segments.
    pub unconnected: Vec<[DVec2; 2]>,
}

/// The order of assembly (`[assembly] order`, paper 3.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// One strip at a time from one edge of the model, each glued onto strips already placed.
    Zigzag,
    /// First each layer-A strip glued to its layer-B partner, then the pairs assembled.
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
#[derive(Clone, Debug, PartialEq)]
pub struct AssemblyPlan {
    /// Project name.
    pub project: String,
    /// The order the steps follow.
    pub order: Order,
    /// Per model, in manifest order.
    pub models: Vec<ModelAssembly>,
}

use std::collections::BTreeMap;

use crate::geom::DVec3;
use crate::mesh::{FaceId, Mesh};
use crate::stage::dual::DualGraph;
use crate::stage::strips::StripSets;

/// Bump when the plan changes for the same inputs.
pub const VERSION: u32 = 1;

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
/// The order follows the paper (3.6): start at one edge of the model (the strip holding the face
/// furthest along the model's longest axis, negative end) and keep adding the strip that shares
/// the most faces with the strips of the other layer already placed, so every strip is glued onto
/// ones already there and the work progresses across the surface, alternating layers.
pub fn plan(project: &str, models: &[ModelInput<'_>], order: Order) -> AssemblyPlan {
    AssemblyPlan {
        project: project.to_string(),
        order,
        models: models.iter().map(plan_model).collect(),
    }
}

fn plan_model(input: &ModelInput<'_>) -> ModelAssembly {
    let mesh = input.mesh;
    let centroids: Vec<DVec3> = mesh
        .face_ids()
        .map(|f| {
            let face = mesh.face(f);
            face.iter().map(|&v| mesh.position(v)).sum::<DVec3>() / face.len() as f64
        })
        .collect();
    let (lo, hi) = centroids
        .iter()
        .fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), &c| {
            (lo.min(c), hi.max(c))
        });
    let extent = hi - lo;
    let sweep = if extent.x >= extent.y && extent.x >= extent.z {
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

    // Which strip of each layer holds each face.
    let mut strip_of = [vec![0usize; mesh.face_count()], vec![0usize; mesh.face_count()]];
    for layer in Layer::BOTH {
        for (k, strip) in input.strips.layer(layer).iter().enumerate() {
            for f in &strip.faces {
                strip_of[layer.index()][f.index()] = k;
            }
        }
    }
    // Faces shared by strip a of A and strip b of B.
    let mut shared: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    for (&a, &b) in strip_of[0].iter().zip(&strip_of[1]) {
        *shared.entry((a, b)).or_default() += 1;
    }
    let counts = [input.strips.layers[0].len(), input.strips.layers[1].len()];
    // Each strip's lowest position along the sweep axis.
    let mut start = [vec![f64::INFINITY; counts[0]], vec![f64::INFINITY; counts[1]]];
    for (f, c) in centroids.iter().enumerate() {
        for l in 0..2 {
            let s = &mut start[l][strip_of[l][f]];
            *s = s.min(c[sweep]);
        }
    }

    let mut placed = [vec![false; counts[0]], vec![false; counts[1]]];
    let mut order: Vec<(usize, usize)> = Vec::new();
    // Contact of each unplaced strip with placed strips of the other layer.
    let mut contact = [vec![0usize; counts[0]], vec![0usize; counts[1]]];
    while order.len() < counts[0] + counts[1] {
        let mut best: Option<(usize, usize)> = None;
        for l in 0..2 {
            for k in 0..counts[l] {
                if placed[l][k] {
                    continue;
                }
                let better = match best {
                    None => true,
                    Some((bl, bk)) => {
                        let (c, bc) = (contact[l][k], contact[bl][bk]);
                        c > bc || (c == bc && start[l][k] < start[bl][bk])
                    }
                };
                if better {
                    best = Some((l, k));
                }
            }
        }
        let Some((l, k)) = best else { break };
        placed[l][k] = true;
        order.push((l, k));
        for (&(a, b), &n) in &shared {
            if l == 0 && a == k {
                contact[1][b] += n;
            } else if l == 1 && b == k {
                contact[0][a] += n;
            }
        }
    }

    let position: BTreeMap<(usize, usize), usize> =
        order.iter().enumerate().map(|(i, &lk)| (lk, i)).collect();
    let steps = order
        .iter()
        .map(|&(l, k)| {
            let layer = Layer::BOTH[l];
            let mut partners: Vec<(usize, usize)> = shared
                .keys()
                .filter_map(|&(a, b)| {
                    if l == 0 && a == k {
                        Some(b)
                    } else if l == 1 && b == k {
                        Some(a)
                    } else {
                        None
                    }
                })
                .map(|other| (position[&(1 - l, other)], other))
                .collect();
            partners.sort_unstable();
            Step {
                label: input.labels[l][k].clone(),
                layer,
                glued_to: partners.iter().map(|&(_, o)| input.labels[1 - l][o].clone()).collect(),
                faces: input.strips.layers[l][k].faces.len(),
            }
        })
        .collect();

    let project = |p: DVec3| match view_axis {
        2 => DVec2::new(p.x, p.y),
        0 => DVec2::new(p.y, p.z),
        _ => DVec2::new(p.z, p.x),
    };
    let visible: Vec<bool> = mesh
        .face_ids()
        .map(|f| mesh.face_area_normal_in(f, mesh.vertices())[view_axis] >= 0.0)
        .collect();
    let outline = |f: FaceId| mesh.face(f).iter().map(|&v| project(mesh.position(v))).collect();
    let views = [0, 1].map(|l| {
        let layer = Layer::BOTH[l];
        let faces = mesh.face_ids().filter(|f| visible[f.index()]).map(outline).collect();
        let mut seams = Vec::new();
        // Mesh boundary, and connections not folded in this layer.
        for e in &input.dual.boundary_edges {
            seams.push([project(mesh.position(e[0])), project(mesh.position(e[1]))]);
        }
        for c in &input.dual.connections {
            let [f, g] = c.faces;
            let cut = strip_of[l][f.index()] != strip_of[l][g.index()];
            if cut && (visible[f.index()] || visible[g.index()]) {
                seams.push([project(mesh.position(c.edge[0])), project(mesh.position(c.edge[1]))]);
            }
        }
        let labels = input
            .strips
            .layer(layer)
            .iter()
            .enumerate()
            .filter_map(|(k, strip)| {
                let shown: Vec<DVec2> = strip
                    .faces
                    .iter()
                    .filter(|f| visible[f.index()])
                    .map(|f| project(centroids[f.index()]))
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
    });
    let unconnected = input
        .strips
        .unconnected
        .iter()
        .map(|&c| {
            let e = input.dual.connection(c).edge;
            [project(mesh.position(e[0])), project(mesh.position(e[1]))]
        })
        .collect();
    ModelAssembly { name: input.name.to_string(), steps, views, unconnected }
}

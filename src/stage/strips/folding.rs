//! A layer of chains while it is folded and cut ([`Folding`]), shared by the `cover`, `regular`
//! and `straight` algorithms and by the cuts for the sheet: rigid patches (overlap and sheet
//! fit) plus the degree limit that keeps every strip a chain.

use crate::mesh::FaceId;
use crate::stage::dual::{ConnectionId, DualGraph};

use super::patch::Patches;

/// Chains as adjacency: per face, up to two linked connections.
#[derive(Clone)]
pub(super) struct Chains {
    pub(super) links: Vec<[Option<ConnectionId>; 2]>,
    pub(super) faces: Vec<[Option<FaceId>; 2]>,
}

impl Chains {
    pub(super) fn new(faces: usize) -> Self {
        Chains { links: vec![[None; 2]; faces], faces: vec![[None; 2]; faces] }
    }

    pub(super) fn degree(&self, f: FaceId) -> usize {
        self.links[f.index()].iter().flatten().count()
    }

    pub(super) fn links(&self, f: FaceId) -> impl Iterator<Item = ConnectionId> + '_ {
        self.links[f.index()].iter().flatten().copied()
    }

    pub(super) fn link(&mut self, c: ConnectionId, f: FaceId, g: FaceId) {
        for (x, y) in [(f, g), (g, f)] {
            let k = self.links[x.index()].iter().position(Option::is_none).expect("degree < 2");
            self.links[x.index()][k] = Some(c);
            self.faces[x.index()][k] = Some(y);
        }
    }

    pub(super) fn unlink(&mut self, c: ConnectionId, f: FaceId, g: FaceId) {
        for x in [f, g] {
            let k = self.links[x.index()].iter().position(|&l| l == Some(c)).expect("linked");
            self.links[x.index()][k] = None;
            self.faces[x.index()][k] = None;
        }
    }

    /// Whether `g` lies on `f`'s chain. Walks the chain: chains are short next to the mesh.
    pub(super) fn same_chain(&self, f: FaceId, g: FaceId) -> bool {
        self.faces[f.index()].iter().flatten().any(|&first| {
            let (mut prev, mut at) = (f, first);
            loop {
                if at == g {
                    return true;
                }
                let next = self.faces[at.index()].iter().flatten().copied().find(|&y| y != prev);
                match next {
                    Some(y) if y != f => (prev, at) = (at, y),
                    _ => return false,
                }
            }
        })
    }
}

/// One layer's fold state while its strips are folded and cut: its rigid patches, its folds,
/// and its chain structure (the degree limit the patches do not know about).
#[derive(Clone)]
pub(super) struct Folding<'m> {
    pub(super) patches: Patches<'m>,
    dual: &'m DualGraph,
    pub(super) folded: Vec<bool>,
    pub(super) chains: Chains,
}

impl<'m> Folding<'m> {
    pub(super) fn new(patches: Patches<'m>, dual: &'m DualGraph) -> Self {
        Folding {
            patches,
            dual,
            folded: vec![false; dual.connections.len()],
            chains: Chains::new(dual.face_count()),
        }
    }

    /// Folds `c` if both faces are chain ends (or alone) and the joined strip passes the
    /// overlap and fit checks. The degree is checked first: a join cannot be undone.
    pub(super) fn try_fold(&mut self, c: ConnectionId) -> bool {
        let [f, g] = self.dual.connection(c).faces;
        if self.folded[c.index()] || self.chains.degree(f) >= 2 || self.chains.degree(g) >= 2 {
            return false;
        }
        if !self.patches.try_join(c) {
            return false;
        }
        self.folded[c.index()] = true;
        self.chains.link(c, f, g);
        true
    }

    /// The dual graph the layer folds.
    pub(super) fn dual(&self) -> &'m DualGraph {
        self.dual
    }

    /// Folds, where it still can, connections the other layer folds: walking each of the
    /// other layer's chains from one end, it offers every connection in turn. A fold joins two
    /// of this layer's chains end to end, and this layer can only share connections the other
    /// folds, which lie on those chains; along a path, trying each connection in order is an
    /// optimal (degree-limited) matching, so this shares as many as the degrees allow, short of
    /// cycles and geometry. Returns whether anything was folded.
    pub(super) fn share_along(&mut self, other: &Chains) -> bool {
        let mut shared = false;
        let faces = self.dual.face_count();
        let mut visited = vec![false; faces];
        for start in (0..faces as u32).map(FaceId) {
            if visited[start.index()] || other.degree(start) == 2 {
                continue;
            }
            let (mut prev, mut at) = (None, start);
            loop {
                visited[at.index()] = true;
                let step = other.faces[at.index()]
                    .iter()
                    .zip(other.links[at.index()])
                    .find_map(|(&f, c)| f.filter(|&f| Some(f) != prev).zip(c));
                let Some((next, c)) = step else { break };
                shared |= self.try_fold(c);
                (prev, at) = (Some(at), next);
            }
        }
        shared
    }
}

/// Folds, in each layer, the other's connections where two of its strip ends meet
/// ([`Folding::share_along`]), alternating layers until neither changes (each round only adds
/// folds, so this ends).
pub(super) fn share_ends(a: &mut Folding<'_>, b: &mut Folding<'_>) {
    loop {
        let shared_b = b.share_along(&a.chains);
        let shared_a = a.share_along(&b.chains);
        if !shared_a && !shared_b {
            break;
        }
    }
}

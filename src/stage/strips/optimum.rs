//! How few connections two layers of strips can leave unfolded on a mesh, geometry aside: the
//! counting bound, and where it may not be reached, the exact union of two forests.

use crate::mesh::FaceId;
use crate::stage::dual::DualGraph;
use crate::union_find::UnionFind;

use super::forests;

/// The fewest connections any two forests can leave unfolded, by counting: each layer folds
/// at most (faces − parts) connections. Zero for triangle meshes (whose chains reach it), two
/// for a cube of six quads (Figure 7). A selection that reaches it is provably optimal.
pub fn unconnected_lower_bound(dual: &DualGraph) -> usize {
    let mut dsu = UnionFind::new(dual.face_count());
    let mut parts = dual.face_count();
    for c in &dual.connections {
        if dsu.union(c.faces[0].index(), c.faces[1].index()) {
            parts -= 1;
        }
    }
    dual.connections.len().saturating_sub(2 * (dual.face_count() - parts))
}

/// The fewest connections two layers of strips can leave unfolded on a mesh, geometry aside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Optimum {
    /// That many connections.
    pub unconnected: usize,
    /// Whether it is proven: always on triangle meshes (every graph of maximum degree 3 splits
    /// into two linear forests, Akiyama, Exoo and Harary 1980), and where the two-forest union
    /// was computed in full; otherwise it is the counting bound, which may be below the optimum.
    pub proven: bool,
}

/// Connections above which [`optimum`] settles for the counting bound on meshes that are not
/// all triangles (the exact union costs a pass over the graph per unfolded connection).
const OPTIMUM_MAX_CONNECTIONS: usize = 50_000;

/// The fewest connections two forests can leave unfolded ([`Optimum`]).
pub fn optimum(dual: &DualGraph) -> Optimum {
    let bound = unconnected_lower_bound(dual);
    let subcubic = (0..dual.face_count()).all(|f| dual.connections_of(FaceId(f as u32)).len() <= 3);
    if subcubic || bound == dual.connections.len() {
        return Optimum { unconnected: bound, proven: true };
    }
    if dual.connections.len() > OPTIMUM_MAX_CONNECTIONS {
        return Optimum { unconnected: bound, proven: false };
    }
    let n = dual.connections.len();
    let mut forests = [vec![false; n], vec![false; n]];
    let proven = forests::maximise(dual, &mut forests);
    let unconnected = (0..n).filter(|&c| !forests[0][c] && !forests[1][c]).count();
    Optimum { unconnected: if proven { unconnected } else { bound }, proven }
}

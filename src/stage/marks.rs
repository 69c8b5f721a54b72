//! Mating-mark sites: where two strips of one layer meet along a cut edge, each side gets a mark
//! naming the strip on the other side. Found by the unfold stage once its final strips are known
//! (it may cut strips); the text is placed and sized later, with the labels, by
//! `render::lettering`.

use crate::mesh::{FaceId, Mesh, VertexId};
use crate::stage::dual::DualGraph;
use crate::stage::strips::Strip;
use crate::stage::unfold::Net;

/// One mating-mark site of a net: an edge of one of its faces that another strip of the same
/// layer lies across (an edge folded in neither strip).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MarkSite {
    /// The face, as its index in the net's (or piece's) faces.
    pub face: usize,
    /// The edge: from the face's point `edge` to the next.
    pub edge: usize,
    /// Index, in the same layer, of the strip across the edge (whose label the mark shows).
    pub strip: usize,
}

/// The mark sites of each net of one layer (`nets[k]` is the net of `strips[k]`), in face order,
/// then edge order.
pub fn sites(mesh: &Mesh, dual: &DualGraph, strips: &[Strip], nets: &[Net]) -> Vec<Vec<MarkSite>> {
    let mut strip_of = vec![usize::MAX; dual.face_count()];
    for (k, strip) in strips.iter().enumerate() {
        for f in &strip.faces {
            strip_of[f.index()] = k;
        }
    }
    nets.iter()
        .enumerate()
        .map(|(k, net)| {
            let mut found = Vec::new();
            for (slot, net_face) in net.faces.iter().enumerate() {
                let f = net_face.face;
                for &c in dual.connections_of(f) {
                    let connection = dual.connection(c);
                    let g = connection.other(f);
                    let other = strip_of[g.index()];
                    // A mating edge joins two strips; an edge between two faces of one strip is
                    // either a fold or (rarely) a cut closing a loop, which needs no mark.
                    if other == k || other == usize::MAX {
                        continue;
                    }
                    if let Some(edge) = edge_index(mesh, f, connection.edge) {
                        found.push(MarkSite { face: slot, edge, strip: other });
                    }
                }
            }
            found.sort_by_key(|s| (s.face, s.edge));
            found
        })
        .collect()
}

/// Which edge of face `f` (from point `i` to point `i + 1`) joins the vertices `edge`.
fn edge_index(mesh: &Mesh, f: FaceId, edge: [VertexId; 2]) -> Option<usize> {
    let verts = mesh.face(f);
    (0..verts.len()).find(|&i| {
        let (a, b) = (verts[i], verts[(i + 1) % verts.len()]);
        (a == edge[0] && b == edge[1]) || (a == edge[1] && b == edge[0])
    })
}

/// A mating mark of a placed piece: a [`MarkSite`] with the text it shows.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PieceMark {
    /// The face, as its index in the piece's faces.
    pub face: usize,
    /// The edge: from the face's point `edge` to the next.
    pub edge: usize,
    /// The label of the strip across the edge.
    pub text: String,
}

/// The marks of a piece: each site with the label of the strip across (`labels` are the tag
/// texts of the site's layer, by strip index).
pub fn piece_marks(sites: &[MarkSite], labels: &[String]) -> Vec<PieceMark> {
    sites
        .iter()
        .filter_map(|s| {
            let text = labels.get(s.strip)?.clone();
            Some(PieceMark { face: s.face, edge: s.edge, text })
        })
        .collect()
}

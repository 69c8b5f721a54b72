//! Joining pieces end to end: after chains are cut for the sheet, two pieces of one layer whose
//! ends meet across a connection become one piece wherever the joined piece still unfolds
//! without overlap, fits the sheet, and costs less sheet area than the piece it saves.
//!
//! Rows of a grid end beside each other at the grid's border, and rows of a direction field
//! end beside each other where the field's rows stop; joined there, they make one wider piece
//! (a boustrophedon band) whose rectangle is about the sum of theirs, so the layer needs fewer
//! strips for the same sheets. A join only adds a fold, so coverage never drops and the other
//! layer's cuts stay bridged.
//!
//! The joins are greedy in rounds: every possible join is priced by the area its rectangle
//! adds ([`super::cut`]'s footprint), the cheapest tried first, each piece joined at most once
//! a round, until a round joins nothing. A join must add less area than the layer's piece cost
//! (any area when the layer asked for the fewest pieces) and must not raise the sheets the
//! layer's pieces are predicted to take.

use crate::geom::DVec2;
use crate::mesh::FaceId;
use crate::stage::dual::ConnectionId;

use super::cut::{CutRules, footprint, predicted_sheets};
use super::layer::Layer;

/// Joins `layer`'s pieces end to end (see the module doc), where each piece was cut to fit
/// `rules` with `piece_cost` per piece (`None`: the fewest pieces). The layer's patches must
/// hold exactly its pieces, laid flat without the fit check (it is made here).
pub(super) fn join_ends(layer: &mut Layer<'_>, rules: &CutRules, piece_cost: Option<f64>) {
    let dual = layer.dual();
    let sheet = rules.width * rules.height;
    let area_of = |hull: &[DVec2], faces: usize| {
        let (w, h) =
            if faces == 1 { (f64::INFINITY, f64::INFINITY) } else { (rules.width, rules.height) };
        footprint(hull, w, h).area
    };
    // Area per piece, by the piece's patch id, and the layer's total.
    let faces = dual.face_count();
    let mut area = vec![0.0f64; faces];
    let mut total = 0.0;
    for f in (0..faces as u32).map(FaceId) {
        let owner = layer.patches.owner(f) as usize;
        if owner == f.index() {
            let size = layer.patches.size(f);
            area[owner] = area_of(layer.patches.hull(f), size).unwrap_or(sheet);
            total += area[owner];
        }
    }
    let limit = piece_cost.unwrap_or(f64::INFINITY);
    loop {
        let mut offers: Vec<(f64, ConnectionId, f64)> = Vec::new();
        for (id, connection) in dual.connections.iter().enumerate() {
            let c = ConnectionId(id as u32);
            let [f, g] = connection.faces;
            if layer.folded[id] || layer.chains.degree(f) >= 2 || layer.chains.degree(g) >= 2 {
                continue;
            }
            let (pf, pg) = (layer.patches.owner(f) as usize, layer.patches.owner(g) as usize);
            if pf == pg {
                continue;
            }
            let Some(hull) = layer.patches.joined_hull(c) else { continue };
            let size = layer.patches.size(f) + layer.patches.size(g);
            let Some(joined) = area_of(&hull, size) else { continue };
            let added = joined - area[pf] - area[pg];
            if added < limit {
                offers.push((added, c, joined));
            }
        }
        offers.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut touched = vec![false; faces];
        let mut joined_any = false;
        for (added, c, joined) in offers {
            let [f, g] = dual.connection(c).faces;
            let (pf, pg) = (layer.patches.owner(f) as usize, layer.patches.owner(g) as usize);
            if touched[pf] || touched[pg] {
                continue;
            }
            if predicted_sheets(total + added, sheet) > predicted_sheets(total, sheet) {
                continue;
            }
            if !layer.try_fold(c) {
                continue;
            }
            let kept = layer.patches.owner(f) as usize;
            area[kept] = joined;
            total += added;
            touched[kept] = true;
            joined_any = true;
        }
        if !joined_any {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;
    use crate::stage::dual::dual_graph;
    use crate::stage::strips::patch::{PatchRules, Patches};

    /// A flat 5 × 2 grid of 10 mm quads (faces 0–4 the first row, 5–9 the second), its
    /// first `faces` faces kept, each row one piece: the rows' ends meet across the
    /// connection between faces 0 and 5 (and 4 and 9). Returns how many connections are
    /// folded after joining on a sheet of `width` × `height`.
    fn join_rows(faces: usize, width: f64, height: f64, piece_cost: Option<f64>) -> usize {
        let mut grid = shapes::quad_grid(5, 2, 10.0);
        grid.faces.truncate(faces);
        let mesh = grid.to_mesh();
        let dual = dual_graph(&mesh);
        let open =
            PatchRules { width: f64::INFINITY, height: f64::INFINITY, clearance: 0.05, cell: 10.0 };
        let singles = Patches::singletons(&mesh, &dual, open).expect("faces fit");
        let mut layer = Layer::new(singles, &dual);
        for i in (0..faces as u32 - 1).filter(|i| i % 5 != 4) {
            let c = dual.between(FaceId(i), FaceId(i + 1)).expect("neighbours in a row");
            assert!(layer.try_fold(c));
        }
        join_ends(&mut layer, &CutRules { width, height }, piece_cost);
        layer.folded.iter().filter(|&&f| f).count()
    }

    #[test]
    fn rows_that_end_side_by_side_join_into_one_band() {
        // 50 × 20 mm joined: as much sheet as the two rows, one piece fewer. The second
        // join (faces 4 and 9) would close a ring.
        assert_eq!(join_rows(10, 100.0, 60.0, Some(1.0)), 9);
        assert_eq!(join_rows(10, 100.0, 60.0, None), 9);
    }

    #[test]
    fn rows_stay_apart_where_the_band_would_not_fit() {
        // The band is 20 mm wide, the sheet 15 mm.
        assert_eq!(join_rows(10, 100.0, 15.0, None), 8);
    }

    #[test]
    fn a_join_must_save_more_than_the_sheet_area_it_adds() {
        // A row of five and one face beside its end: joined, an L whose rectangle (50 × 20)
        // is 400 mm² more than the row's and the face's.
        assert_eq!(join_rows(6, 100.0, 60.0, Some(10.0)), 4);
        assert_eq!(join_rows(6, 100.0, 60.0, Some(1000.0)), 5);
        assert_eq!(join_rows(6, 100.0, 60.0, None), 5);
    }
}

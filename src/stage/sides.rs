//! Which side of each layer's paper faces up on the cutter (`[paper] side_up`), and the mirroring
//! of sheets that puts it there; run inside the nest stage, right after nesting, so
//! `layout.json`, the sheets, tags and marks all see the pieces as they will be cut.
//!
//! Every sheet of paper has two sides. Once the model is assembled, one side of each layer is
//! glued to the other layer (the **gluing side**) and the other side shows (the **exposed
//! side**). Layer A is offset outwards, so on a closed model its exposed side faces out and its
//! gluing side faces the mesh's inside; layer B is offset inwards, the other way round:
//!
//! ```text
//!            outside (the mesh's normals point this way)
//!   ───────────────  A exposed side
//!   ═══════════════  A (card)
//!   ───────────────  A gluing side   ┐ glue
//!   ───────────────  B gluing side   ┘
//!   ═══════════════  B (card)
//!   ───────────────  B exposed side
//!            inside
//! ```
//!
//! A cutter works on the side facing up: a laser engraves it (and chars the side facing down), a
//! drag knife or a pen draws on it. [`flipped`] decides, per layer, whether the nets must be
//! mirrored so that the side `side_up` names faces up.
//!
//! `unfold` lays every net out as seen from the side the mesh's normals point to (its faces run
//! counter-clockwise, y up; `flat::local_coordinates`), and nest keeps that picture on the sheet
//! as seen from above. So an unmirrored net has the outer side up: A's exposed side, B's gluing
//! side (the paper's Figure 8, both layers the same way up). Mirroring a sheet (x → width − x,
//! every face keeping its vertex order) turns the paper over.

use crate::geom::DVec2;
use crate::stage::Layer;
use crate::stage::nest::{Nesting, Piece};

/// `[paper] side_up`: which side of each layer faces up on the cutter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SideUp {
    /// Both layers with their gluing side up: tags and marks are engraved there and hidden in
    /// the finished model (best for drag knives; on a laser the char lands on the exposed sides).
    Gluing,
    /// Both layers with their exposed side up (paper 4.2: on a laser, the char lands on the
    /// gluing sides and both exposed sides come out clean); engraved tags would show.
    Exposed,
    /// Both layers the same way up, the outer side up (the paper's Figure 8): A exposed side up,
    /// B gluing side up.
    Same,
}

impl SideUp {
    /// Every choice, in manifest order.
    pub const ALL: [SideUp; 3] = [SideUp::Gluing, SideUp::Exposed, SideUp::Same];

    /// The manifest's name.
    pub fn name(self) -> &'static str {
        match self {
            SideUp::Gluing => "gluing",
            SideUp::Exposed => "exposed",
            SideUp::Same => "same",
        }
    }
}

/// Whether a layer's gluing side is the side its faces' normals point to (B's, glued to A
/// outside it) rather than the other (A's, glued to B inside it).
pub fn gluing_side_along_normals(layer: Layer) -> bool {
    match layer {
        Layer::A => false,
        Layer::B => true,
    }
}

/// Whether `layer`'s nets are mirrored on the sheets so that `up` faces up: an unmirrored net
/// shows the side the normals point to (see the module doc).
pub fn flipped(layer: Layer, up: SideUp) -> bool {
    let gluing_up = match up {
        SideUp::Gluing => true,
        SideUp::Exposed => false,
        SideUp::Same => return false,
    };
    // Unmirrored, the normals' side is up; mirror when the side wanted is the other one.
    gluing_up != gluing_side_along_normals(layer)
}

/// Mirrors every sheet of the layers [`flipped`] names, in place, across its vertical centre
/// line (x → width − x): each piece becomes the mirror image of its net, rigidly placed.
///
/// Mirroring whole sheets after nesting, rather than the nets before it, keeps the nest itself
/// the same for every `side_up` (the nester's search is not symmetric, so mirrored nets would
/// nest differently, sometimes onto more sheets); the margins are the same on both sides, so
/// a valid sheet stays valid.
pub fn orient(nesting: &mut Nesting, up: SideUp) {
    for sheet in &mut nesting.sheets {
        if flipped(sheet.layer, up) {
            let width = sheet.width;
            sheet.pieces.iter_mut().for_each(|piece| mirror(piece, width));
        }
    }
}

/// Mirrors a placed piece across the vertical line x = width / 2: faces keep their vertex order
/// (so they turn the other way round), segments and the tag follow, and the tag still reads
/// left to right, face openings turn with their faces, and mountain folds become valleys (and
/// valleys mountains), as they are seen from the side now facing up. Mating marks name faces and edges,
/// so they follow by themselves.
pub fn mirror(piece: &mut Piece, width: f64) {
    let m = |p: &mut DVec2| p.x = width - p.x;
    for face in &mut piece.faces {
        face.points.iter_mut().for_each(m);
        face.opening.iter_mut().flatten().for_each(m);
    }
    for segment in piece.cuts.iter_mut() {
        segment.iter_mut().for_each(m);
    }
    for fold in &mut piece.folds {
        fold.segment.iter_mut().for_each(m);
        // Seen from the other side of the paper, a mountain fold is a valley.
        fold.kind = fold.kind.turned();
    }
    m(&mut piece.tag.position);
    // A baseline is a line, not an arrow: (−x, y) is the same line as (x, −y), which reads
    // left to right like the original (nest keeps x ≥ 0).
    let d = piece.tag.direction;
    piece.tag.direction = DVec2::new(d.x, -d.y);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gluing_mirrors_a_exposed_mirrors_b_same_mirrors_nothing() {
        assert!(flipped(Layer::A, SideUp::Gluing));
        assert!(!flipped(Layer::B, SideUp::Gluing));
        assert!(!flipped(Layer::A, SideUp::Exposed));
        assert!(flipped(Layer::B, SideUp::Exposed));
        assert!(!flipped(Layer::A, SideUp::Same));
        assert!(!flipped(Layer::B, SideUp::Same));
    }

    #[test]
    fn a_mirrored_piece_turns_round_its_folds_swap_kinds_and_its_tag_still_reads_left_to_right() {
        use crate::mesh::FaceId;
        use crate::stage::unfold::{NetFace, TagAnchor};
        let points = vec![DVec2::new(10.0, 10.0), DVec2::new(40.0, 10.0), DVec2::new(10.0, 30.0)];
        let direction = DVec2::new(0.6, 0.8);
        let mut piece = Piece {
            model: 0,
            strip: 0,
            label: "A1".into(),
            faces: vec![NetFace {
                face: FaceId(0),
                points: points.clone(),
                opening: Some(vec![
                    DVec2::new(12.0, 12.0),
                    DVec2::new(20.0, 12.0),
                    DVec2::new(12.0, 18.0),
                ]),
            }],
            cuts: vec![[points[0], points[1]]],
            folds: vec![crate::stage::unfold::Fold {
                segment: [points[1], points[2]],
                kind: crate::stage::folds::FoldKind::Mountain,
                angle: 30.0,
            }],
            tag: TagAnchor { position: points[0], direction, max_height: 1.0, max_width: 1.0 },
            marks: vec![],
        };
        let before = crate::geom::signed_area(&piece.faces[0].points);
        mirror(&mut piece, 100.0);
        assert_eq!(piece.faces[0].points[1], DVec2::new(60.0, 10.0));
        assert_eq!(crate::geom::signed_area(&piece.faces[0].points), -before);
        assert_eq!(piece.cuts[0], [DVec2::new(90.0, 10.0), DVec2::new(60.0, 10.0)]);
        assert_eq!(piece.faces[0].opening.as_ref().unwrap()[1], DVec2::new(80.0, 12.0));
        // Seen from the other side, the mountain fold is a valley.
        let fold = &piece.folds[0];
        assert_eq!(fold.segment, [DVec2::new(60.0, 10.0), DVec2::new(90.0, 30.0)]);
        assert_eq!(fold.kind, crate::stage::folds::FoldKind::Valley);
        assert_eq!(piece.tag.position, DVec2::new(90.0, 10.0));
        assert_eq!(piece.tag.direction, DVec2::new(0.6, -0.8));
    }

    #[test]
    fn names_are_distinct() {
        let names: Vec<&str> = SideUp::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names, ["gluing", "exposed", "same"]);
    }
}

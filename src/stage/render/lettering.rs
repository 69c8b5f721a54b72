//! Where the text of a piece goes: its tag, and a mating mark beside each edge another strip of
//! its layer lies across (`[tags] marks`). One pure function, [`lettering`], decides position,
//! direction and letter height from the piece and `[tags]`; the sheet drawing, `layout.json`
//! and `report.json` all read it, so they agree.
//!
//! Rules: every text box (letter height × `text::width`) lies inside its face, at least
//! [`EDGE_CLEARANCE`] from the face's edges (so it crosses neither a cut nor a fold line), and at
//! least [`TEXT_CLEARANCE`] from every other text box of the piece. The tag is placed first, as
//! `unfold` anchored it; then marks in face order, then edge order, each parallel to its edge:
//! at `mark_size`, or shrunk until it fits (not below the smallest tag height), centred along
//! the edge or else pushed to either end of it; a mark that fits nowhere is skipped and counted.
//! In a face with an opening, a mark keeps between its edge and the opening.

use super::{MIN_TAG_HEIGHT, tag_height, text};
use crate::geom::DVec2;
use crate::manifest::{TagStyle, Tags};
use crate::stage::nest::Piece;

/// Least distance (mm) from a text box to the edges of its face.
pub const EDGE_CLEARANCE: f64 = 0.3;
/// Least distance (mm) between two text boxes of a piece.
pub const TEXT_CLEARANCE: f64 = 0.4;

/// One line of text placed on a piece (sheet mm, y down).
#[derive(Clone, Debug, PartialEq)]
pub struct Text {
    /// What it says.
    pub text: String,
    /// The face it lies in, as its index in the piece's faces.
    pub face: usize,
    /// Centre of its box.
    pub position: DVec2,
    /// Unit direction of its baseline, reading left to right.
    pub direction: DVec2,
    /// Letter height, mm.
    pub height: f64,
    /// Box width, mm (`text::width`).
    pub width: f64,
}

impl Text {
    /// The corners of its box, in order around it.
    pub fn corners(&self) -> [DVec2; 4] {
        let along = self.direction * (self.width / 2.0);
        let up = DVec2::new(self.direction.y, -self.direction.x) * (self.height / 2.0);
        let c = self.position;
        [c - along - up, c + along - up, c + along + up, c - along + up]
    }

    /// Its strokes.
    pub fn strokes(&self) -> Vec<Vec<DVec2>> {
        text::centred(&self.text, self.height, self.position, self.direction)
    }
}

/// The text of one piece.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Lettering {
    /// The tag, unless tags are off, it is blank or its face is too small.
    pub tag: Option<Text>,
    /// The mating marks placed.
    pub marks: Vec<Text>,
    /// Mating marks left off: no room in their face.
    pub skipped: usize,
}

/// The tag and mating marks of a piece under `[tags]` (nothing when `style = "none"`).
pub fn lettering(piece: &Piece, tags: &Tags) -> Lettering {
    if tags.style == TagStyle::None {
        return Lettering::default();
    }
    let mut out = Lettering::default();
    if !piece.label.trim().is_empty()
        && let Some(height) = tag_height(&piece.label, &piece.tag, tags.size)
    {
        let direction = piece.tag.direction.try_normalize().unwrap_or(DVec2::X);
        let position = piece.tag.position;
        let face = piece.faces.iter().position(|f| contains(&f.points, position)).unwrap_or(0);
        out.tag = Some(Text {
            text: piece.label.clone(),
            face,
            position,
            direction,
            height,
            width: text::width(&piece.label, height),
        });
    }
    if !tags.marks {
        return out;
    }
    for mark in &piece.marks {
        let Some(face) = piece.faces.get(mark.face) else { continue };
        let placed =
            mark_text(&face.points, face.opening.as_deref(), mark.edge, &mark.text, tags.mark_size)
                .and_then(|candidates| {
                    candidates.into_iter().find(|t| {
                        out.tag
                            .iter()
                            .chain(&out.marks)
                            .all(|other| apart(t, other, TEXT_CLEARANCE))
                    })
                });
        match placed {
            Some(mut text) => {
                text.face = mark.face;
                out.marks.push(text);
            }
            None => out.skipped += 1,
        }
    }
    out
}

/// Whether `p` lies inside the convex polygon (either orientation), boundary included.
fn contains(polygon: &[DVec2], p: DVec2) -> bool {
    let n = polygon.len();
    let sides: Vec<f64> =
        (0..n).map(|i| (polygon[(i + 1) % n] - polygon[i]).perp_dot(p - polygon[i])).collect();
    sides.iter().all(|&s| s >= 0.0) || sides.iter().all(|&s| s <= 0.0)
}

/// A face's edges as half-planes: (a point on the edge, its inward unit normal).
fn inward_edges(points: &[DVec2]) -> Vec<(DVec2, DVec2)> {
    let n = points.len();
    let centre = points.iter().copied().sum::<DVec2>() / n as f64;
    (0..n)
        .filter_map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            let normal = (b - a).perp().try_normalize()?;
            Some((a, if (centre - a).dot(normal) >= 0.0 { normal } else { -normal }))
        })
        .collect()
}

/// The candidate boxes of a mark beside edge `edge` of the face, best first (centred along the
/// edge, then at either end of the room there is), or `None` when it fits in no height. A face
/// with an opening leaves the mark the band between the edge and the opening, less
/// [`TEXT_CLEARANCE`].
fn mark_text(
    points: &[DVec2],
    opening: Option<&[DVec2]>,
    edge: usize,
    label: &str,
    size: f64,
) -> Option<Vec<Text>> {
    let n = points.len();
    let (p, q) = (*points.get(edge)?, points[(edge + 1) % n]);
    let along = (q - p).try_normalize()?;
    let half_planes = inward_edges(points);
    let centre = points.iter().copied().sum::<DVec2>() / n as f64;
    let mut inward = along.perp();
    if (centre - p).dot(inward) < 0.0 {
        inward = -inward;
    }
    // The room along the edge for a box from depth `d0` to `d1`: the positions `s` (from `p`
    // along the edge) where both ends of the box stay `EDGE_CLEARANCE` inside every edge.
    let room = |d0: f64, d1: f64| -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for &(a, normal) in &half_planes {
            for d in [d0, d1] {
                let constant = (p + inward * d - a).dot(normal) - EDGE_CLEARANCE;
                let slope = along.dot(normal);
                if slope.abs() < 1e-12 {
                    if constant < -1e-12 {
                        return None;
                    }
                } else if slope > 0.0 {
                    lo = lo.max(-constant / slope);
                } else {
                    hi = hi.min(-constant / slope);
                }
            }
        }
        (lo <= hi).then_some((lo, hi))
    };
    // How deep into the face a box may reach: to the opening's nearest corner (it is convex).
    let deepest = opening.map_or(f64::INFINITY, |hole| {
        hole.iter().map(|&v| (v - p).dot(inward)).fold(f64::INFINITY, f64::min) - TEXT_CLEARANCE
    });
    let fit = |height: f64| -> Option<(f64, f64, f64)> {
        if EDGE_CLEARANCE + height > deepest {
            return None;
        }
        let width = text::width(label, height);
        let (lo, hi) = room(EDGE_CLEARANCE, EDGE_CLEARANCE + height)?;
        (hi - lo >= width).then_some((lo, hi, width))
    };
    let mut height = size;
    let mut found = fit(size);
    if found.is_none() {
        // The largest height that fits, by bisection between the smallest readable one and
        // `size` (a fixed number of steps: deterministic).
        let small = MIN_TAG_HEIGHT.min(size);
        found = fit(small);
        found?;
        let (mut good, mut bad) = (small, size);
        for _ in 0..24 {
            let middle = 0.5 * (good + bad);
            match fit(middle) {
                Some(f) => {
                    good = middle;
                    found = Some(f);
                }
                None => bad = middle,
            }
        }
        height = good;
    }
    let (lo, hi, width) = found?;
    let mut direction = along;
    if direction.x < 0.0 || (direction.x == 0.0 && direction.y > 0.0) {
        direction = -direction;
    }
    let depth = EDGE_CLEARANCE + height / 2.0;
    let at = |s: f64| Text {
        text: label.to_owned(),
        face: 0,
        position: p + along * s + inward * depth,
        direction,
        height,
        width,
    };
    let middle = 0.5 * (lo + hi);
    let mut candidates = vec![at(middle)];
    for s in [lo + width / 2.0, hi - width / 2.0] {
        if (s - middle).abs() > 1e-9 {
            candidates.push(at(s));
        }
    }
    Some(candidates)
}

/// Whether two text boxes are at least `clearance` apart (separating axes of two rectangles).
pub fn apart(a: &Text, b: &Text, clearance: f64) -> bool {
    let frame = |t: &Text| {
        let u = t.direction;
        (u, DVec2::new(u.y, -u.x), t.width / 2.0, t.height / 2.0)
    };
    let (ua, va, wa, ha) = frame(a);
    let (ub, vb, wb, hb) = frame(b);
    let gap = b.position - a.position;
    [ua, va, ub, vb].iter().any(|&axis| {
        let ra = wa * ua.dot(axis).abs() + ha * va.dot(axis).abs();
        let rb = wb * ub.dot(axis).abs() + hb * vb.dot(axis).abs();
        gap.dot(axis).abs() >= ra + rb + clearance
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::DVec2;
    use crate::mesh::FaceId;
    use crate::stage::marks::PieceMark;
    use crate::stage::unfold::{NetFace, TagAnchor};

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn tags(marks: bool) -> Tags {
        Tags { style: TagStyle::Engrave, size: 4.0, marks, mark_size: 2.0 }
    }

    /// Two triangles forming a 40 mm square, marks on the two outer edges of the first and
    /// the long edge of a tiny third face.
    fn piece() -> Piece {
        let (a, b, c, d) = (v(10.0, 10.0), v(50.0, 10.0), v(50.0, 50.0), v(10.0, 50.0));
        let tiny = [v(60.0, 10.0), v(63.0, 10.0), v(61.5, 11.0)];
        let mark = |face, edge, text: &str| PieceMark { face, edge, text: text.to_owned() };
        Piece {
            model: 0,
            strip: 0,
            label: "A1".to_owned(),
            faces: vec![
                NetFace { face: FaceId(0), points: vec![a, b, d], opening: None },
                NetFace { face: FaceId(1), points: vec![b, c, d], opening: None },
                NetFace { face: FaceId(2), points: tiny.to_vec(), opening: None },
            ],
            cuts: vec![],
            folds: vec![crate::stage::unfold::Fold {
                segment: [b, d],
                kind: crate::stage::folds::FoldKind::Valley,
                angle: 30.0,
            }],
            tag: TagAnchor {
                position: v(38.28, 38.28),
                direction: DVec2::X,
                max_height: 5.0,
                max_width: 14.0,
            },
            marks: vec![mark(0, 0, "A2"), mark(0, 2, "A17"), mark(1, 0, "A3"), mark(2, 0, "A4")],
        }
    }

    fn inside_with_clearance(t: &Text, face: &[DVec2]) -> bool {
        t.corners().iter().all(|&corner| {
            inward_edges(face).iter().all(|&(a, n)| (corner - a).dot(n) >= EDGE_CLEARANCE - 1e-9)
        })
    }

    #[test]
    fn marks_lie_in_their_faces_apart_from_each_other_and_the_tag() {
        let piece = piece();
        let letters = lettering(&piece, &tags(true));
        let tag = letters.tag.as_ref().unwrap();
        assert_eq!(tag.face, 1);
        assert_eq!(tag.height, 4.0);
        // The tiny face has no room.
        assert_eq!(letters.skipped, 1);
        assert_eq!(letters.marks.len(), 3);
        let texts: Vec<&str> = letters.marks.iter().map(|m| m.text.as_str()).collect();
        assert_eq!(texts, ["A2", "A17", "A3"]);
        let all: Vec<&Text> = letters.marks.iter().chain([tag]).collect();
        for (i, t) in all.iter().enumerate() {
            assert!(inside_with_clearance(t, &piece.faces[t.face].points), "{t:?}");
            for u in &all[i + 1..] {
                assert!(apart(t, u, TEXT_CLEARANCE), "{t:?} {u:?}");
            }
        }
        // Parallel to its edge, at full size, beside it.
        let first = &letters.marks[0];
        assert_eq!(first.direction, DVec2::X);
        assert_eq!(first.height, 2.0);
        assert!((first.position.y - (10.0 + EDGE_CLEARANCE + 1.0)).abs() < 1e-9);
        // The left edge runs down the page (d to a reversed): text reads upwards, x stays.
        let second = &letters.marks[1];
        assert!((second.position.x - (10.0 + EDGE_CLEARANCE + 1.0)).abs() < 1e-9);
        assert_eq!(second.direction, v(0.0, -1.0));
    }

    #[test]
    fn marks_off_or_style_none_place_nothing() {
        let piece = piece();
        let letters = lettering(&piece, &tags(false));
        assert!(letters.tag.is_some());
        assert!(letters.marks.is_empty() && letters.skipped == 0);
        let none = Tags { style: TagStyle::None, ..tags(true) };
        assert_eq!(lettering(&piece, &none), Lettering::default());
    }

    #[test]
    fn a_mark_shrinks_to_fit_a_short_edge() {
        // A 6 mm triangle: "B12" at 2 mm is 4.7 mm wide, too wide near the corners.
        let face = [v(0.0, 0.0), v(6.0, 0.0), v(3.0, 5.196)];
        let candidates = mark_text(&face, None, 0, "B12", 2.0).unwrap();
        let t = &candidates[0];
        assert!(t.height < 2.0 && t.height >= MIN_TAG_HEIGHT, "{t:?}");
        assert!(inside_with_clearance(t, &face));
        assert!(mark_text(&face, None, 0, "B12345678", 2.0).is_none());
    }

    #[test]
    fn a_mark_keeps_between_its_edge_and_the_face_opening() {
        // A 40 mm triangle with an opening 3 mm inside its edges: a 2 mm mark fits in the band
        // below the opening, a 4 mm one shrinks to it, and no room at all leaves none.
        let face = [v(0.0, 0.0), v(40.0, 0.0), v(20.0, 34.64)];
        let hole = [v(5.196, 3.0), v(34.804, 3.0), v(20.0, 28.64)];
        let t = &mark_text(&face, Some(&hole), 0, "B12", 2.0).unwrap()[0];
        assert_eq!(t.height, 2.0);
        let bigger = &mark_text(&face, Some(&hole), 0, "B12", 4.0).unwrap()[0];
        assert!(bigger.height < 3.0 - EDGE_CLEARANCE - TEXT_CLEARANCE + 1e-9, "{bigger:?}");
        for t in [t, bigger] {
            let deepest = t.corners().iter().map(|c| c.y).fold(f64::NEG_INFINITY, f64::max);
            assert!(deepest <= 3.0 - TEXT_CLEARANCE + 1e-9, "{t:?}");
        }
        let tight = [v(5.196, 1.0), v(34.804, 1.0), v(20.0, 28.64)];
        assert!(mark_text(&face, Some(&tight), 0, "B12", 2.0).is_none());
    }

    #[test]
    fn boxes_apart_by_separating_axes() {
        let text = |x: f64, y: f64, d: DVec2| Text {
            text: "A1".into(),
            face: 0,
            position: v(x, y),
            direction: d,
            height: 2.0,
            width: 4.0,
        };
        let a = text(0.0, 0.0, DVec2::X);
        assert!(apart(&a, &text(4.5, 0.0, DVec2::X), 0.4));
        assert!(!apart(&a, &text(4.3, 0.0, DVec2::X), 0.4));
        assert!(!apart(&a, &text(0.0, 0.0, v(0.0, 1.0)), 0.4));
        assert!(apart(&a, &text(0.0, 3.5, DVec2::X), 0.4));
    }
}

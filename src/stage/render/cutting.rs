//! The operations of a sheet, as the cutter profile says: one layer per operation (layers of
//! the same name are one), folds by kind (mountain, valley) and method (scored, perforated),
//! and the sheet's cutting estimate measured from the very lines drawn.

use super::{
    Bridges, Group, GroupKind, Lettering, Node, Path, Pen, Polyline, cut_loops, parse_color,
    shrink_fold,
};
use crate::geom::DVec2;
use crate::manifest::{
    CutterProfile, FoldMethod, FoldOperation, FoldStyle, Machine, Operation as ProfileOperation,
    Perforation, TagStyle, Tags,
};
use crate::stage::folds::FoldKind;
use crate::stage::nest::Sheet;

/// What a line is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Operation {
    /// Through-cut of an outline.
    Cut,
    /// A scored fold.
    Score,
    /// A perforated fold.
    Perforate,
    /// An engraved (or pen-drawn) tag.
    Engrave,
}

/// Lengths and time of one sheet's operations, measured from the lines drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// Length of cut lines, mm.
    pub cut: f64,
    /// Length of scored folds, mm.
    pub score: f64,
    /// Length of perforated folds, mm (the cuts only, where a knife draws them as dashes).
    pub perforate: f64,
    /// Length of engraved lines, mm.
    pub engrave: f64,
    /// Separate paths (polylines) drawn.
    pub paths: usize,
    /// Estimated time, s: each operation's length over its speed, plus the overhead per path.
    pub seconds: f64,
}

impl Estimate {
    /// The sum of two estimates.
    pub fn plus(self, other: Estimate) -> Estimate {
        Estimate {
            cut: self.cut + other.cut,
            score: self.score + other.score,
            perforate: self.perforate + other.perforate,
            engrave: self.engrave + other.engrave,
            paths: self.paths + other.paths,
            seconds: self.seconds + other.seconds,
        }
    }
}

/// Lines of one operation bound for one layer.
struct Stroked {
    /// Layer name.
    layer: String,
    /// What they are for.
    operation: Operation,
    /// Speed, mm/s.
    speed: f64,
    /// The paths.
    paths: Vec<Path>,
}

/// A pen of a profile operation.
fn pen(color: &str, width: f64, dash: &[f64], round: bool) -> Pen {
    Pen { color: parse_color(color), width, dash: dash.to_vec(), round }
}

/// The fold style of a kind.
fn style(operation: &FoldOperation, kind: FoldKind) -> &FoldStyle {
    match kind {
        FoldKind::Mountain => &operation.mountain,
        FoldKind::Valley => &operation.valley,
    }
}

/// A perforation as separate cuts of exactly `cut` mm, with gaps of at least `gap` mm at both
/// ends and between (the leftover shared among the gaps). A fold too short for one cut and two
/// gaps gets one shorter cut centred, or none when it is shorter than two gaps.
pub fn perforation([a, b]: [DVec2; 2], Perforation { cut, gap }: Perforation) -> Vec<[DVec2; 2]> {
    let length = a.distance(b);
    if length.is_nan() || length <= 0.0 {
        return Vec::new();
    }
    let along = (b - a) / length;
    let count = ((length - gap) / (cut + gap)).floor();
    if count < 1.0 {
        let short = length - 2.0 * gap;
        if short <= 0.0 {
            return Vec::new();
        }
        return vec![[a + along * gap, a + along * (gap + short)]];
    }
    let count = count as usize;
    let spread = (length - count as f64 * cut) / (count as f64 + 1.0);
    (0..count)
        .map(|i| {
            let start = spread + i as f64 * (cut + spread);
            [a + along * start, a + along * (start + cut)]
        })
        .collect()
}

/// The operation layers of a sheet, in profile order (cut, folds, engraving), and the sheet's
/// estimate from those same lines.
///
/// In the cut layer each piece's face openings come first, each its own closed path, then its
/// outline with its bridges left out: a laser cuts the holes while the piece is still held by
/// the sheet. Engraving is the tag and the mating marks, as [`super::lettering`] placed them
/// (`letters`, one per piece).
pub(super) fn layers(
    sheet: &Sheet,
    letters: &[Lettering],
    cutter: &CutterProfile,
    tags: &Tags,
    bridges: &Bridges,
) -> (Vec<Node>, Estimate) {
    let cut = &cutter.cut;
    let (fold_operation, fold_op) = match cutter.folds {
        FoldMethod::Score => (&cutter.score, Operation::Score),
        FoldMethod::Perforate => (&cutter.perforate, Operation::Perforate),
    };
    let as_dashes = cutter.folds == FoldMethod::Perforate && cutter.machine == Machine::Knife;
    let engrave = cutter.engrave.as_ref().filter(|_| tags.style == TagStyle::Engrave);

    let mut cuts = Vec::new();
    let mut folds: [Vec<Path>; 2] = [Vec::new(), Vec::new()];
    let mut engraves = Vec::new();
    let cut_pen = pen(&cut.color, cut.width, &[], false);
    for (k, piece) in sheet.pieces.iter().enumerate() {
        for opening in piece.faces.iter().filter_map(|f| f.opening.as_ref()) {
            let line = Polyline { points: opening.clone(), closed: true };
            cuts.push(Path { pen: cut_pen.clone(), lines: vec![line] });
        }
        for line in cut_loops(&piece.cuts) {
            cuts.push(Path { pen: cut_pen.clone(), lines: super::bridges::split(&line, bridges) });
        }
        for (slot, kind) in [FoldKind::Valley, FoldKind::Mountain].into_iter().enumerate() {
            let style = style(fold_operation, kind);
            let lines: Vec<Polyline> = piece
                .folds
                .iter()
                .filter(|f| f.kind == kind && f.angle >= cutter.flat_fold)
                .filter_map(|f| shrink_fold(f.segment))
                .flat_map(|segment| {
                    if as_dashes { perforation(segment, cutter.perforation) } else { vec![segment] }
                })
                .map(|[a, b]| Polyline::open(vec![a, b]))
                .collect();
            if !lines.is_empty() {
                // Dashes are cut as separate paths, a solid fold as one path per line.
                let dash: &[f64] = if as_dashes { &[] } else { &style.dash };
                let pen = pen(&style.color, fold_operation.width, dash, false);
                folds[slot].extend(
                    lines.into_iter().map(|line| Path { pen: pen.clone(), lines: vec![line] }),
                );
            }
        }
        if let Some(engrave) = engrave {
            let letters = &letters[k];
            let lines: Vec<Polyline> = letters
                .tag
                .iter()
                .chain(&letters.marks)
                .flat_map(super::Text::strokes)
                .map(Polyline::open)
                .collect();
            if !lines.is_empty() {
                engraves.push(Path { pen: pen(&engrave.color, engrave.width, &[], true), lines });
            }
        }
    }

    let [valleys, mountains] = folds;
    let mut stroked = vec![
        Stroked {
            layer: cut.layer.clone(),
            operation: Operation::Cut,
            speed: cut.speed,
            paths: cuts,
        },
        Stroked {
            layer: fold_operation.valley.layer.clone(),
            operation: fold_op,
            speed: fold_operation.speed,
            paths: valleys,
        },
        Stroked {
            layer: fold_operation.mountain.layer.clone(),
            operation: fold_op,
            speed: fold_operation.speed,
            paths: mountains,
        },
    ];
    if let Some(ProfileOperation { layer, speed, .. }) = engrave {
        stroked.push(Stroked {
            layer: layer.clone(),
            operation: Operation::Engrave,
            speed: *speed,
            paths: engraves,
        });
    }

    let mut estimate = Estimate::default();
    for s in &stroked {
        let length: f64 = s.paths.iter().flat_map(|p| &p.lines).map(polyline_length).sum();
        let paths = s.paths.iter().map(|p| p.lines.len()).sum::<usize>();
        match s.operation {
            Operation::Cut => estimate.cut += length,
            Operation::Score => estimate.score += length,
            Operation::Perforate => estimate.perforate += length,
            Operation::Engrave => estimate.engrave += length,
        }
        estimate.paths += paths;
        estimate.seconds += length / s.speed + paths as f64 * cutter.overhead;
    }

    // One layer per name, in the order the names first come.
    let mut groups: Vec<Group> = Vec::new();
    for s in stroked {
        let nodes = s.paths.into_iter().map(Node::Path);
        match groups.iter_mut().find(|g| g.kind == GroupKind::Layer(s.layer.clone())) {
            Some(group) => group.nodes.extend(nodes),
            None => groups.push(Group { kind: GroupKind::Layer(s.layer), nodes: nodes.collect() }),
        }
    }
    (groups.into_iter().map(Node::Group).collect(), estimate)
}

/// The length of a polyline, closing segment included.
pub(super) fn polyline_length(line: &Polyline) -> f64 {
    let mut length: f64 = line.points.windows(2).map(|w| w[0].distance(w[1])).sum();
    if line.closed && line.points.len() > 2 {
        length += line.points[line.points.len() - 1].distance(line.points[0]);
    }
    length
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn perforations_are_cuts_of_the_given_length_between_gaps() {
        let p = Perforation { cut: 2.0, gap: 1.0 };
        let dashes = perforation([v(0.0, 0.0), v(10.0, 0.0)], p);
        // (10 - 1) / 3 = 3 cuts; gaps (10 - 6) / 4 = 1 mm.
        assert_eq!(dashes.len(), 3);
        for d in &dashes {
            assert!((d[0].distance(d[1]) - 2.0).abs() < 1e-12);
        }
        assert!((dashes[0][0].x - 1.0).abs() < 1e-12);
        assert!((10.0 - dashes[2][1].x - 1.0).abs() < 1e-12);
        // Too short for a full cut: one shorter cut; shorter than two gaps: none.
        let short = perforation([v(0.0, 0.0), v(3.5, 0.0)], p);
        assert_eq!(short.len(), 1);
        assert!((short[0][0].x - 1.0).abs() < 1e-12 && (short[0][1].x - 2.5).abs() < 1e-12);
        assert!(perforation([v(0.0, 0.0), v(1.5, 0.0)], p).is_empty());
    }
}

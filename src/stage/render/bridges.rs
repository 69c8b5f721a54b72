//! Bridges (the paper's 3.5): small uncut gaps along each piece's outline, so a strip stays in
//! its sheet while the sheet is cut and sprayed, and is cut free by hand afterwards.
//!
//! The gaps are placed along each closed outline loop by arc length from the loop's first point
//! (the loops themselves are deterministic, see `cut_loops`): about one per `spacing` mm and at
//! least one per loop, each moved to the nearest place where the whole gap lies on one straight
//! edge at least [`Bridges::corner_clearance`] from both of its ends, so no gap ever takes a
//! corner away. Holes (face openings) get none: their slug must fall out.

use super::Polyline;
use crate::geom::DVec2;

/// `[bridges]`: the gaps' length and their spacing along an outline, mm.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Bridges {
    /// Length of each gap along the outline; 0 makes none.
    pub width: f64,
    /// About how far apart the gaps are along an outline.
    pub spacing: f64,
}

impl Bridges {
    /// No bridges (the default when the manifest has no `[bridges]`).
    pub const NONE: Bridges = Bridges { width: 0.0, spacing: Bridges::DEFAULT_SPACING };
    /// Default `[bridges] width`.
    pub const DEFAULT_WIDTH: f64 = 1.0;
    /// Default `[bridges] spacing`.
    pub const DEFAULT_SPACING: f64 = 60.0;
    /// Largest `[bridges] width`.
    pub const MAX_WIDTH: f64 = 10.0;

    /// Whether any gaps are made.
    pub fn enabled(&self) -> bool {
        self.width > 0.0
    }

    /// How far every gap stays from the corners of the outline (its polyline vertices):
    /// `max(width, 1 mm)`.
    pub fn corner_clearance(&self) -> f64 {
        self.width.max(1.0)
    }
}

/// A closed loop measured by arc length.
struct Loop<'a> {
    points: &'a [DVec2],
    /// Arc length at each point (the start of the edge leaving it).
    starts: Vec<f64>,
    /// Length of the edge leaving each point.
    lengths: Vec<f64>,
    total: f64,
}

impl<'a> Loop<'a> {
    fn new(points: &'a [DVec2]) -> Loop<'a> {
        let n = points.len();
        let lengths: Vec<f64> = (0..n).map(|i| points[i].distance(points[(i + 1) % n])).collect();
        let mut starts = Vec::with_capacity(n);
        let mut total = 0.0;
        for &length in &lengths {
            starts.push(total);
            total += length;
        }
        Loop { points, starts, lengths, total }
    }

    /// The point at arc length `s` (taken modulo the loop's length, `0 ≤ s < 2 × total`).
    fn point_at(&self, s: f64) -> DVec2 {
        let s = if s >= self.total { s - self.total } else { s };
        let n = self.points.len();
        // The last edge starting at or before `s`.
        let i = self.starts.partition_point(|&start| start <= s).saturating_sub(1);
        let t = if self.lengths[i] > 0.0 { (s - self.starts[i]) / self.lengths[i] } else { 0.0 };
        let (a, b) = (self.points[i], self.points[(i + 1) % n]);
        a + (b - a) * t
    }

    /// Distance between two arc lengths around the loop.
    fn around(&self, a: f64, b: f64) -> f64 {
        let d = (a - b).abs();
        d.min(self.total - d)
    }
}

/// Arc lengths (from the loop's first point, ascending) of the centres of the gaps along a
/// closed loop; empty when bridges are off or no edge is long enough for a gap and its corner
/// clearance on both sides (`width + 2 × clearance`).
pub fn gap_centres(points: &[DVec2], bridges: &Bridges) -> Vec<f64> {
    if !bridges.enabled() || points.len() < 2 {
        return Vec::new();
    }
    let outline = Loop::new(points);
    let (width, clearance) = (bridges.width, bridges.corner_clearance());
    let reach = clearance + width / 2.0;
    // Where a gap's centre may go: per edge long enough, the middle part of it.
    let places: Vec<(f64, f64)> = outline
        .starts
        .iter()
        .zip(&outline.lengths)
        .filter(|&(_, &length)| length >= width + 2.0 * clearance)
        .map(|(&start, &length)| (start + reach, start + length - reach))
        .collect();
    if places.is_empty() || outline.total.is_nan() || outline.total <= 0.0 {
        return Vec::new();
    }
    let count = ((outline.total / bridges.spacing).round() as usize).max(1);
    let mut centres: Vec<f64> = Vec::with_capacity(count);
    for k in 0..count {
        let target = (k as f64 + 0.5) * outline.total / count as f64;
        // The nearest allowed place around the loop (the first such on a tie).
        let mut best = (f64::INFINITY, 0.0);
        for &(lo, hi) in &places {
            let candidate = if (lo..=hi).contains(&target) {
                target
            } else if outline.around(target, lo) <= outline.around(target, hi) {
                lo
            } else {
                hi
            };
            let distance = outline.around(target, candidate);
            if distance < best.0 {
                best = (distance, candidate);
            }
        }
        let centre = best.1;
        // Two gaps keep at least a corner clearance of outline between them.
        if centres.iter().all(|&c| outline.around(c, centre) >= width + clearance) {
            centres.push(centre);
        }
    }
    centres.sort_by(f64::total_cmp);
    centres
}

/// A closed outline loop with its gaps left out: one open polyline per stretch between two
/// gaps (the loop itself when there are none).
pub fn split(line: &Polyline, bridges: &Bridges) -> Vec<Polyline> {
    if !line.closed {
        return vec![line.clone()];
    }
    let centres = gap_centres(&line.points, bridges);
    if centres.is_empty() {
        return vec![line.clone()];
    }
    let outline = Loop::new(&line.points);
    let half = bridges.width / 2.0;
    let n = line.points.len();
    (0..centres.len())
        .map(|k| {
            let from = centres[k] + half;
            let mut to = centres[(k + 1) % centres.len()] - half;
            if to <= from {
                to += outline.total;
            }
            let mut points = vec![outline.point_at(from)];
            // The corners passed on the way, over two laps of the loop's vertices.
            for lap in [0.0, outline.total] {
                for i in 0..n {
                    let s = outline.starts[i] + lap;
                    if s > from && s < to {
                        points.push(line.points[i]);
                    }
                }
            }
            points.push(outline.point_at(to));
            Polyline::open(points)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn length(line: &Polyline) -> f64 {
        line.points.windows(2).map(|w| w[0].distance(w[1])).sum()
    }

    fn square(side: f64) -> Polyline {
        Polyline {
            points: vec![v(0.0, 0.0), v(side, 0.0), v(side, side), v(0.0, side)],
            closed: true,
        }
    }

    #[test]
    fn gaps_have_the_width_and_shorten_the_cut_by_it() {
        let bridges = Bridges { width: 1.0, spacing: 60.0 };
        let outline = square(50.0);
        let parts = split(&outline, &bridges);
        // 200 mm of outline at 60 mm: 3 gaps.
        assert_eq!(parts.len(), 3);
        let cut: f64 = parts.iter().map(length).sum();
        assert!((cut - (200.0 - 3.0)).abs() < 1e-9, "{cut}");
        for k in 0..parts.len() {
            let end = *parts[k].points.last().unwrap();
            let start = parts[(k + 1) % parts.len()].points[0];
            assert!((end.distance(start) - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn gaps_keep_clear_of_corners_and_short_edges() {
        let bridges = Bridges { width: 2.0, spacing: 5.0 };
        // A 20 × 4 rectangle: the 4 mm ends are shorter than a gap and its clearances (6 mm).
        let points = vec![v(0.0, 0.0), v(20.0, 0.0), v(20.0, 4.0), v(0.0, 4.0)];
        let centres = gap_centres(&points, &bridges);
        assert!(centres.len() >= 4, "{centres:?}");
        let reach = bridges.corner_clearance() + bridges.width / 2.0;
        for &c in &centres {
            // On a long edge, clear of both its corners.
            let on_first = c >= reach - 1e-12 && c <= 20.0 - reach + 1e-12;
            let on_third = c >= 24.0 + reach - 1e-12 && c <= 44.0 - reach + 1e-12;
            assert!(on_first || on_third, "{c}");
        }
        // Gaps never overlap one another.
        for w in centres.windows(2) {
            assert!(w[1] - w[0] >= bridges.width + bridges.corner_clearance() - 1e-12);
        }
        // A loop with no edge long enough gets no gap.
        assert!(gap_centres(&square(5.0).points, &bridges).is_empty());
    }

    #[test]
    fn every_loop_gets_one_and_none_without_width() {
        let short = Bridges { width: 1.0, spacing: 1000.0 };
        assert_eq!(split(&square(10.0), &short).len(), 1);
        let one = &split(&square(10.0), &short)[0];
        assert!(!one.closed);
        assert!((length(one) - 39.0).abs() < 1e-9);
        assert_eq!(split(&square(10.0), &Bridges::NONE), vec![square(10.0)]);
    }
}

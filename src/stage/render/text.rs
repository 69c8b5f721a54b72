//! A tiny single-stroke vector font for tags and the assembly sheet: every glyph is a few
//! polylines on a 4-wide × 6-high grid, so a cutter can engrave the text as lines and neither the
//! SVG nor the PDF needs a font.
//!
//! Glyph coordinates are y up from the baseline; [`place`] maps them into a page frame (y down).
//! Lower-case letters use the upper-case shapes; an unknown character draws as `?`.

use crate::geom::DVec2;

/// Glyph cell height in grid units (the cap height: the text height maps to this).
const CELL_HEIGHT: f64 = 6.0;
/// Glyph width in grid units.
const CELL_WIDTH: f64 = 4.0;
/// Distance from one glyph's origin to the next, grid units (width plus one unit of spacing).
const ADVANCE: f64 = 5.0;

/// One glyph: polylines of grid points `(x, y)`, y up from the baseline.
type Glyph = &'static [&'static [(f64, f64)]];

/// Width in mm of `text` set at letter height `height` (from the first glyph's left edge to the
/// last one's right edge).
pub fn width(text: &str, height: f64) -> f64 {
    let count = text.chars().count();
    if count == 0 {
        return 0.0;
    }
    ((count - 1) as f64 * ADVANCE + CELL_WIDTH) * height / CELL_HEIGHT
}

/// The polylines of `text` at letter height `height`, its box (cap height × [`width`]) centred
/// at `centre`, the baseline along the unit vector `direction`.
///
/// The frame is a page's (y down): with `direction = (1, 0)` the text reads upright.
pub fn centred(text: &str, height: f64, centre: DVec2, direction: DVec2) -> Vec<Vec<DVec2>> {
    let up = up_of(direction);
    let origin = centre - direction * (width(text, height) / 2.0) - up * (height / 2.0);
    place(text, height, origin, direction)
}

/// The polylines of `text` at letter height `height`, the left end of its baseline at `origin`,
/// the baseline along the unit vector `direction` (page frame, y down).
pub fn place(text: &str, height: f64, origin: DVec2, direction: DVec2) -> Vec<Vec<DVec2>> {
    let scale = height / CELL_HEIGHT;
    let up = up_of(direction);
    let mut lines = Vec::new();
    for (index, c) in text.chars().enumerate() {
        let left = index as f64 * ADVANCE;
        for stroke in glyph(c) {
            let line: Vec<DVec2> = stroke
                .iter()
                .map(|&(x, y)| origin + direction * ((left + x) * scale) + up * (y * scale))
                .collect();
            lines.push(line);
        }
    }
    lines
}

/// The "up" of glyphs whose baseline runs along `direction`, in a y-down frame: `direction`
/// turned a quarter turn counter-clockwise as seen on the page.
fn up_of(direction: DVec2) -> DVec2 {
    DVec2::new(direction.y, -direction.x)
}

/// The strokes of every character drawn, upper case only: a table rather than code, so that a
/// glyph is read and changed as the points it is.
const GLYPHS: &[(char, Glyph)] = &[
    (' ', &[]),
    (
        '0',
        &[
            &[
                (1., 0.),
                (3., 0.),
                (4., 1.),
                (4., 5.),
                (3., 6.),
                (1., 6.),
                (0., 5.),
                (0., 1.),
                (1., 0.),
            ],
            &[(0.8, 1.2), (3.2, 4.8)],
        ],
    ),
    ('1', &[&[(1., 5.), (2., 6.), (2., 0.)], &[(1., 0.), (3., 0.)]]),
    ('2', &[&[(0., 5.), (1., 6.), (3., 6.), (4., 5.), (4., 4.), (0., 0.), (4., 0.)]]),
    (
        '3',
        &[
            &[(0., 5.), (1., 6.), (3., 6.), (4., 5.), (4., 4.), (3., 3.), (1.5, 3.)],
            &[(3., 3.), (4., 2.), (4., 1.), (3., 0.), (1., 0.), (0., 1.)],
        ],
    ),
    ('4', &[&[(3., 0.), (3., 6.), (0., 2.), (4., 2.)]]),
    (
        '5',
        &[&[
            (4., 6.),
            (0., 6.),
            (0., 3.5),
            (3., 3.5),
            (4., 2.5),
            (4., 1.),
            (3., 0.),
            (1., 0.),
            (0., 1.),
        ]],
    ),
    (
        '6',
        &[&[
            (3.5, 6.),
            (1.5, 6.),
            (0., 4.),
            (0., 1.),
            (1., 0.),
            (3., 0.),
            (4., 1.),
            (4., 2.5),
            (3., 3.5),
            (1., 3.5),
            (0., 2.5),
        ]],
    ),
    ('7', &[&[(0., 6.), (4., 6.), (1.5, 0.)]]),
    (
        '8',
        &[&[
            (1., 3.),
            (0., 4.),
            (0., 5.),
            (1., 6.),
            (3., 6.),
            (4., 5.),
            (4., 4.),
            (3., 3.),
            (1., 3.),
            (0., 2.),
            (0., 1.),
            (1., 0.),
            (3., 0.),
            (4., 1.),
            (4., 2.),
            (3., 3.),
        ]],
    ),
    (
        '9',
        &[&[
            (0.5, 0.),
            (2.5, 0.),
            (4., 2.),
            (4., 5.),
            (3., 6.),
            (1., 6.),
            (0., 5.),
            (0., 3.5),
            (1., 2.5),
            (3., 2.5),
            (4., 3.5),
        ]],
    ),
    ('A', &[&[(0., 0.), (2., 6.), (4., 0.)], &[(0.7, 2.1), (3.3, 2.1)]]),
    (
        'B',
        &[
            &[(0., 3.), (0., 6.), (3., 6.), (4., 5.), (4., 4.), (3., 3.), (0., 3.)],
            &[(3., 3.), (4., 2.), (4., 1.), (3., 0.), (0., 0.), (0., 3.)],
        ],
    ),
    ('C', &[&[(4., 5.), (3., 6.), (1., 6.), (0., 5.), (0., 1.), (1., 0.), (3., 0.), (4., 1.)]]),
    ('D', &[&[(0., 0.), (0., 6.), (2.5, 6.), (4., 4.5), (4., 1.5), (2.5, 0.), (0., 0.)]]),
    ('E', &[&[(4., 6.), (0., 6.), (0., 0.), (4., 0.)], &[(0., 3.), (3., 3.)]]),
    ('F', &[&[(4., 6.), (0., 6.), (0., 0.)], &[(0., 3.), (3., 3.)]]),
    (
        'G',
        &[&[
            (4., 5.),
            (3., 6.),
            (1., 6.),
            (0., 5.),
            (0., 1.),
            (1., 0.),
            (3., 0.),
            (4., 1.),
            (4., 3.),
            (2., 3.),
        ]],
    ),
    ('H', &[&[(0., 0.), (0., 6.)], &[(4., 0.), (4., 6.)], &[(0., 3.), (4., 3.)]]),
    ('I', &[&[(1., 6.), (3., 6.)], &[(2., 6.), (2., 0.)], &[(1., 0.), (3., 0.)]]),
    ('J', &[&[(2., 6.), (4., 6.), (4., 1.), (3., 0.), (1., 0.), (0., 1.), (0., 2.)]]),
    ('K', &[&[(0., 0.), (0., 6.)], &[(4., 6.), (0., 2.)], &[(1.4, 3.4), (4., 0.)]]),
    ('L', &[&[(0., 6.), (0., 0.), (4., 0.)]]),
    ('M', &[&[(0., 0.), (0., 6.), (2., 3.), (4., 6.), (4., 0.)]]),
    ('N', &[&[(0., 0.), (0., 6.), (4., 0.), (4., 6.)]]),
    (
        'O',
        &[&[
            (1., 0.),
            (3., 0.),
            (4., 1.5),
            (4., 4.5),
            (3., 6.),
            (1., 6.),
            (0., 4.5),
            (0., 1.5),
            (1., 0.),
        ]],
    ),
    ('P', &[&[(0., 0.), (0., 6.), (3., 6.), (4., 5.), (4., 3.5), (3., 2.5), (0., 2.5)]]),
    (
        'Q',
        &[
            &[
                (1., 0.),
                (3., 0.),
                (4., 1.5),
                (4., 4.5),
                (3., 6.),
                (1., 6.),
                (0., 4.5),
                (0., 1.5),
                (1., 0.),
            ],
            &[(2.5, 1.5), (4., 0.)],
        ],
    ),
    (
        'R',
        &[
            &[(0., 0.), (0., 6.), (3., 6.), (4., 5.), (4., 3.5), (3., 2.5), (0., 2.5)],
            &[(2., 2.5), (4., 0.)],
        ],
    ),
    (
        'S',
        &[&[
            (4., 5.),
            (3., 6.),
            (1., 6.),
            (0., 5.),
            (0., 4.),
            (1., 3.),
            (3., 3.),
            (4., 2.),
            (4., 1.),
            (3., 0.),
            (1., 0.),
            (0., 1.),
        ]],
    ),
    ('T', &[&[(0., 6.), (4., 6.)], &[(2., 6.), (2., 0.)]]),
    ('U', &[&[(0., 6.), (0., 1.), (1., 0.), (3., 0.), (4., 1.), (4., 6.)]]),
    ('V', &[&[(0., 6.), (2., 0.), (4., 6.)]]),
    ('W', &[&[(0., 6.), (1., 0.), (2., 4.), (3., 0.), (4., 6.)]]),
    ('X', &[&[(0., 0.), (4., 6.)], &[(0., 6.), (4., 0.)]]),
    ('Y', &[&[(0., 6.), (2., 3.), (4., 6.)], &[(2., 3.), (2., 0.)]]),
    ('Z', &[&[(0., 6.), (4., 6.), (0., 0.), (4., 0.)]]),
    ('-', &[&[(0.5, 3.), (3.5, 3.)]]),
    ('+', &[&[(0.5, 3.), (3.5, 3.)], &[(2., 1.5), (2., 4.5)]]),
    ('=', &[&[(0.5, 2.), (3.5, 2.)], &[(0.5, 4.), (3.5, 4.)]]),
    ('/', &[&[(0.5, 0.), (3.5, 6.)]]),
    (
        '%',
        &[
            &[(0.2, 0.), (3.8, 6.)],
            &[(0.2, 4.8), (1., 5.8), (1.8, 4.8), (1., 3.8), (0.2, 4.8)],
            &[(2.2, 1.2), (3., 2.2), (3.8, 1.2), (3., 0.2), (2.2, 1.2)],
        ],
    ),
    ('_', &[&[(0., 0.), (4., 0.)]]),
    ('.', &[&[(1.7, 0.), (2.3, 0.), (2.3, 0.6), (1.7, 0.6), (1.7, 0.)]]),
    (',', &[&[(2.3, 1.2), (2.3, 0.5), (1.5, 0.)]]),
    (
        ':',
        &[
            &[(1.7, 0.), (2.3, 0.), (2.3, 0.6), (1.7, 0.6), (1.7, 0.)],
            &[(1.7, 3.), (2.3, 3.), (2.3, 3.6), (1.7, 3.6), (1.7, 3.)],
        ],
    ),
    ('(', &[&[(3., 6.), (2., 5.), (1.6, 3.8), (1.6, 2.2), (2., 1.), (3., 0.)]]),
    (')', &[&[(1., 6.), (2., 5.), (2.4, 3.8), (2.4, 2.2), (2., 1.), (1., 0.)]]),
];

/// What a character missing from [`GLYPHS`] draws: `?`.
const UNKNOWN: Glyph = &[
    &[(0., 5.), (1., 6.), (3., 6.), (4., 5.), (4., 4.), (2., 2.5), (2., 1.5)],
    &[(1.7, 0.), (2.3, 0.), (2.3, 0.6), (1.7, 0.6), (1.7, 0.)],
];

/// The strokes of one character; lower case draws as upper case.
fn glyph(c: char) -> Glyph {
    let upper = c.to_ascii_uppercase();
    GLYPHS.iter().find(|&&(key, _)| key == upper).map_or(UNKNOWN, |&(_, strokes)| strokes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounds(lines: &[Vec<DVec2>]) -> (DVec2, DVec2) {
        let mut min = DVec2::splat(f64::INFINITY);
        let mut max = DVec2::splat(f64::NEG_INFINITY);
        for p in lines.iter().flatten() {
            min = min.min(*p);
            max = max.max(*p);
        }
        (min, max)
    }

    #[test]
    fn a1_fits_the_requested_height_and_width() {
        let height = 3.0;
        let lines = centred("A1", height, DVec2::new(10.0, 20.0), DVec2::X);
        assert!(!lines.is_empty());
        assert!(lines.iter().all(|l| l.len() >= 2));
        let (min, max) = bounds(&lines);
        assert!(max.y - min.y <= height + 1e-9, "height {}", max.y - min.y);
        assert!(max.x - min.x <= width("A1", height) + 1e-9);
        // Centred on the requested point.
        assert!(((min.x + max.x) / 2.0 - 10.0).abs() < 0.5);
        assert!(((min.y + max.y) / 2.0 - 20.0).abs() < 1e-9);
    }

    #[test]
    fn upright_when_the_baseline_runs_right() {
        // In a y-down frame the top of a "T" (smallest y) lies one letter height above the
        // baseline.
        let lines = place("T", 6.0, DVec2::new(0.0, 10.0), DVec2::X);
        let (min, max) = bounds(&lines);
        assert_eq!(max.y, 10.0);
        assert_eq!(min.y, 4.0);
    }

    #[test]
    fn every_supported_character_stays_in_its_cell() {
        let all = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz-/._ +=,:()?#";
        for c in all.chars() {
            for stroke in glyph(c) {
                assert!(stroke.len() >= 2, "{c:?}");
                for &(x, y) in stroke.iter() {
                    assert!((0.0..=CELL_WIDTH).contains(&x), "{c:?}");
                    assert!((0.0..=CELL_HEIGHT).contains(&y), "{c:?}");
                }
            }
        }
        assert!(glyph(' ').is_empty());
        assert_eq!(glyph('a'), glyph('A'));
    }
}

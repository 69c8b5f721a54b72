//! Tests of the nest stage on hand-made nets: both packers' sheets checked with the exact
//! predicates of [`super::invariants`], every placement a rigid motion without mirroring, the
//! true-shape nester deterministic and never above the shelves' sheet count.

use super::invariants::sheet_is_valid;
use super::*;
use crate::geom::{Rotation, signed_area};
use crate::mesh::FaceId;

/// A net of convex faces (counter-clockwise, y up); folds and cuts are left empty, which the
/// nester does not read.
pub(super) fn net(faces: Vec<Vec<DVec2>>) -> Net {
    let centre = faces[0].iter().copied().sum::<DVec2>() / faces[0].len() as f64;
    Net {
        faces: faces
            .into_iter()
            .enumerate()
            .map(|(k, points)| NetFace { face: FaceId(k as u32), points, opening: None })
            .collect(),
        cuts: Vec::new(),
        folds: Vec::new(),
        tag: TagAnchor { position: centre, direction: DVec2::X, max_height: 1.0, max_width: 1.0 },
        marks: Vec::new(),
    }
}

/// A right triangle with legs `a` along x and `b` along y, turned by `turn`.
fn triangle(a: f64, b: f64, turn: Rotation) -> Net {
    let points = [DVec2::ZERO, DVec2::new(a, 0.0), DVec2::new(0.0, b)];
    net(vec![points.iter().map(|&p| turn.apply(p)).collect()])
}

/// An L of three unit squares of side `s`, at `origin`.
fn l_shape(s: f64, origin: DVec2) -> Net {
    let square = |x: f64, y: f64| {
        [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|&(dx, dy)| origin + DVec2::new((x + dx) * s, (y + dy) * s))
            .collect()
    };
    net(vec![square(0.0, 0.0), square(1.0, 0.0), square(0.0, 1.0)])
}

/// A bar `length` × `width` made of `n` squares-ish quads, along x.
pub(super) fn bar(length: f64, width: f64, n: usize) -> Net {
    let step = length / n as f64;
    net((0..n)
        .map(|k| {
            let x = k as f64 * step;
            vec![
                DVec2::new(x, 0.0),
                DVec2::new(x + step, 0.0),
                DVec2::new(x + step, width),
                DVec2::new(x, width),
            ]
        })
        .collect())
}

pub(super) fn options(width: f64, height: f64, packer: Packer) -> NestOptions {
    NestOptions {
        width,
        height,
        margin: 5.0,
        spacing: 2.0,
        strategy: Strategy { packer, ..Strategy::default() },
    }
}

pub(super) fn items<'a>(nets: &'a [Net], labels: &'a [String]) -> Vec<NestItem<'a>> {
    nets.iter()
        .enumerate()
        .map(|(k, net)| NestItem {
            model: 0,
            layer: if k % 3 == 2 { Layer::B } else { Layer::A },
            strip: k,
            label: &labels[k],
            layer_labels: labels,
            net,
        })
        .collect()
}

/// [`items`], every one in layer A.
fn items_in_a<'a>(nets: &'a [Net], labels: &'a [String]) -> Vec<NestItem<'a>> {
    items(nets, labels).into_iter().map(|item| NestItem { layer: Layer::A, ..item }).collect()
}

/// Everything a nesting must be: each item on exactly one sheet of its layer, sheets valid
/// (inside the margins, `spacing` apart; exactly for the true-shape nester, whose own check is
/// exact), each piece a rigid motion of its net that keeps the picture unmirrored, and no more
/// sheets per layer than the shelves.
fn check(nets: &[Net], nesting: &Nesting, options: &NestOptions) {
    let mut seen = vec![0; nets.len()];
    for sheet in &nesting.sheets {
        let tolerance = match nesting.packers[sheet.layer.index()] {
            Packer::TrueShape => 0.0,
            Packer::Shelf => 1e-6,
        };
        assert!(sheet_is_valid(sheet, options.spacing, tolerance), "sheet {}", sheet.number);
        for piece in &sheet.pieces {
            seen[piece.strip] += 1;
            let layer = if piece.strip % 3 == 2 { Layer::B } else { Layer::A };
            assert_eq!(sheet.layer, layer);
            let net = &nets[piece.strip];
            let from: Vec<DVec2> = net.faces.iter().flat_map(|f| f.points.clone()).collect();
            let to: Vec<DVec2> = piece.faces.iter().flat_map(|f| f.points.clone()).collect();
            for i in 0..from.len() {
                for j in i + 1..from.len() {
                    let (d, e) = (from[i].distance(from[j]), to[i].distance(to[j]));
                    assert!((d - e).abs() < 1e-9, "strip {}: not rigid", piece.strip);
                }
            }
            // Counter-clockwise in the net (y up) is clockwise on the sheet (y down).
            for (f, g) in net.faces.iter().zip(&piece.faces) {
                assert!(signed_area(&f.points) > 0.0 && signed_area(&g.points) < 0.0);
            }
        }
    }
    assert!(seen.iter().all(|&n| n == 1), "{seen:?}");
    for layer in Layer::BOTH {
        let count = nesting.sheets.iter().filter(|s| s.layer == layer).count();
        assert!(count <= nesting.shelf_sheets[layer.index()], "{layer:?}: {count} sheets");
    }
    let numbers: Vec<usize> = nesting.sheets.iter().map(|s| s.number).collect();
    assert_eq!(numbers, (1..=nesting.sheets.len()).collect::<Vec<_>>());
    assert!(nesting.sheets.iter().all(|s| s.width == options.width && s.margin == options.margin));
}

fn mixed_nets() -> Vec<Net> {
    let mut nets = Vec::new();
    for k in 0..12 {
        let turn = Rotation::turn(k * 5, 36);
        nets.push(triangle(60.0 + 7.0 * k as f64, 30.0 + 3.0 * k as f64, turn));
        nets.push(l_shape(15.0 + k as f64, DVec2::new(k as f64 * 3.0, -40.0)));
    }
    nets.push(bar(180.0, 12.0, 6));
    nets.push(bar(150.0, 9.0, 5));
    nets
}

pub(super) fn labels(n: usize) -> Vec<String> {
    (0..n).map(|k| format!("S{k}")).collect()
}

#[test]
fn both_packers_place_every_net_inside_apart_and_unmirrored() {
    let nets = mixed_nets();
    let labels = labels(nets.len());
    let items = items(&nets, &labels);
    for packer in Packer::ALL {
        let options = options(297.0, 210.0, packer);
        let nesting = nest(&items, &options).unwrap();
        check(&nets, &nesting, &options);
        if packer == Packer::Shelf {
            assert_eq!(nesting.packers, [Packer::Shelf; 2]);
        }
    }
}

#[test]
fn the_true_shape_nester_uses_fewer_sheets_where_shapes_interlock() {
    // Right triangles 100 × 50: their boxes go two to a shelf of a 220 × 60 printable area, so
    // four need two sheets; turned half a turn they pair into rectangles, and four fit one.
    let nets: Vec<Net> = (0..4).map(|_| triangle(100.0, 50.0, Rotation::IDENTITY)).collect();
    let labels = labels(nets.len());
    let items = items_in_a(&nets, &labels);
    let options = options(230.0, 70.0, Packer::TrueShape);
    let nesting = nest(&items, &options).unwrap();
    assert_eq!(nesting.shelf_sheets, [2, 0]);
    assert_eq!(nesting.sheets.len(), 1);
    assert_eq!(nesting.packers[0], Packer::TrueShape);
    assert!(sheet_is_valid(&nesting.sheets[0], options.spacing, 0.0));
}

#[test]
fn bars_that_fit_only_diagonally_are_turned_and_share_a_sheet() {
    // 150 × 6 bars on a 140 × 100 printable area: no quarter turn fits, the diagonals do; two
    // bars fit side by side along a diagonal, which the shelves cannot see.
    let nets: Vec<Net> = (0..4).map(|_| bar(150.0, 6.0, 10)).collect();
    let labels = labels(nets.len());
    let items = items_in_a(&nets, &labels);
    let options = options(150.0, 110.0, Packer::TrueShape);
    let nesting = nest(&items, &options).unwrap();
    assert_eq!(nesting.shelf_sheets[0], 4);
    assert_eq!(nesting.sheets.len(), 2);
    for sheet in &nesting.sheets {
        assert!(sheet_is_valid(sheet, options.spacing, 0.0));
    }
}

#[test]
fn a_net_the_nester_cannot_take_gets_a_sheet_of_its_own_and_the_rest_still_nest() {
    // A 139.99 × 99.99 plate fits the 140 × 100 printable area, but not with the spacing
    // around it: the nester cannot take it; it goes on a sheet of its own as the shelves place
    // it, and the L shapes still nest into each other.
    let mut nets = vec![bar(139.99, 99.99, 4)];
    nets.extend((0..6).map(|k| l_shape(20.0, DVec2::new(k as f64, 0.0))));
    let labels = labels(nets.len());
    let items = items_in_a(&nets, &labels);
    let options = options(150.0, 110.0, Packer::TrueShape);
    let nesting = nest(&items, &options).unwrap();
    assert_eq!(nesting.packers[0], Packer::TrueShape);
    let plate = nesting.sheets.iter().find(|s| s.pieces.iter().any(|p| p.strip == 0)).unwrap();
    assert_eq!(plate.pieces.len(), 1, "the plate is alone on its sheet");
    assert_eq!(nesting.sheets.len(), 2);
    for sheet in &nesting.sheets {
        assert!(sheet_is_valid(sheet, options.spacing, 1e-6));
    }
}

/// The check strip selection makes of its estimate: the shelves, or the true-shape nester's
/// second and third nests, on at most so many sheets.
#[test]
fn the_nest_check_fits_what_the_shelves_or_the_true_shapes_fit() {
    let faces = |net: &Net| net.faces.iter().map(|f| f.points.clone()).collect::<Vec<_>>();
    let fits = |nets: &[Net], options: &NestOptions, sheets: usize| {
        let pieces: Vec<Vec<Vec<DVec2>>> = nets.iter().map(faces).collect();
        let refs: Vec<&[Vec<DVec2>]> = pieces.iter().map(|p| p.as_slice()).collect();
        fits_sheets(&refs, options, sheets)
    };
    // Four 100 × 50 triangles: two shelves' sheets, one sheet turned into pairs.
    let triangles: Vec<Net> = (0..4).map(|_| triangle(100.0, 50.0, Rotation::IDENTITY)).collect();
    let true_shape = options(230.0, 70.0, Packer::TrueShape);
    assert!(fits(&triangles, &true_shape, 1));
    assert!(fits(&triangles, &true_shape, 2));
    let shelves = options(230.0, 70.0, Packer::Shelf);
    assert!(!fits(&triangles, &shelves, 1));
    assert!(fits(&triangles, &shelves, 2));
    // Only the first nest asked for (effort 1): the check has none of its own to make.
    let first_only =
        NestOptions { strategy: Strategy { effort: 1, ..true_shape.strategy }, ..true_shape };
    assert!(!fits(&triangles, &first_only, 1));
    // Bars that fit only around a diagonal, two to a sheet.
    let bars: Vec<Net> = (0..4).map(|_| bar(150.0, 6.0, 10)).collect();
    let options = options(150.0, 110.0, Packer::TrueShape);
    assert!(fits(&bars, &options, 2));
    assert!(!fits(&bars, &options, 1));
    assert!(fits(&[], &options, 0));
}

#[test]
fn the_sheets_estimate_counts_what_fits_and_finds_the_diagonals() {
    use super::estimate::sheets;
    let faces = |net: &Net| net.faces.iter().map(|f| f.points.clone()).collect::<Vec<_>>();
    let pieces = |nets: &[Net]| nets.iter().map(faces).collect::<Vec<_>>();
    let estimate = |nets: &[Net], width, height| {
        let pieces = pieces(nets);
        let refs: Vec<&[Vec<DVec2>]> = pieces.iter().map(|p| p.as_slice()).collect();
        sheets(&refs, width, height, 2.0, usize::MAX)
    };
    // Four 90 × 90 plates on a 200 × 200 area, spaced 2 mm: one sheet; a fifth needs another.
    let plates: Vec<Net> = (0..5).map(|_| bar(90.0, 90.0, 3)).collect();
    assert_eq!(estimate(&plates[..4], 200.0, 200.0), 1);
    assert_eq!(estimate(&plates, 200.0, 200.0), 2);
    // 150 × 6 bars fit a 140 × 100 area only around a diagonal, two side by side.
    let bars: Vec<Net> = (0..4).map(|_| bar(150.0, 6.0, 10)).collect();
    assert_eq!(estimate(&bars, 140.0, 100.0), 2);
    // A plate goes into an L's hollow (their rectangles would take two sheets).
    let hollow = [l_shape(30.0, DVec2::ZERO), bar(24.0, 24.0, 1)];
    assert_eq!(estimate(&hollow, 64.0, 64.0), 1);
    assert_eq!(estimate(&[], 100.0, 100.0), 0);
    // Asked whether nine plates fit one sheet, the fill gives up at the third sheet.
    let many: Vec<Net> = (0..9).map(|_| bar(90.0, 90.0, 3)).collect();
    let pieces = pieces(&many);
    let refs: Vec<&[Vec<DVec2>]> = pieces.iter().map(|p| p.as_slice()).collect();
    assert_eq!(sheets(&refs, 200.0, 200.0, 2.0, usize::MAX), 3);
    assert_eq!(sheets(&refs, 200.0, 200.0, 2.0, 0), 2);
}

#[test]
fn the_same_inputs_give_the_same_nest_on_any_number_of_threads() {
    let nets = mixed_nets();
    let labels = labels(nets.len());
    let items = items(&nets, &labels);
    let options = options(297.0, 210.0, Packer::TrueShape);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| nest(&items, &options).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
    // Another seed is another nest, just as valid.
    let other = Strategy { seed: 7, ..options.strategy };
    let reseeded = nest(&items, &NestOptions { strategy: other, ..options }).unwrap();
    check(&nets, &reseeded, &options);
}

#[test]
fn the_true_shape_nester_reports_the_pieces_it_places_layer_by_layer() {
    let nets = mixed_nets();
    let labels = labels(nets.len());
    let items = items(&nets, &labels);
    let options = options(297.0, 210.0, Packer::TrueShape);
    let told = std::sync::Mutex::new(Vec::new());
    let reported =
        nest_reporting(&items, &options, &|placed| told.lock().unwrap().push(placed)).unwrap();
    assert_eq!(reported, nest(&items, &options).unwrap(), "reporting changes nothing");
    let told = told.into_inner().unwrap();
    for layer in Layer::BOTH {
        let pieces = items.iter().filter(|i| i.layer == layer).count();
        let counts: Vec<usize> =
            told.iter().filter(|p| p.layer == layer).map(|p| p.placed).collect();
        assert!(told.iter().filter(|p| p.layer == layer).all(|p| p.pieces == pieces));
        assert!(counts.windows(2).all(|w| w[0] < w[1]), "{layer:?} counts rise: {counts:?}");
        assert_eq!(counts.last(), Some(&pieces), "{layer:?} ends with every piece placed");
    }
}

#[test]
fn a_net_too_large_for_the_sheet_is_an_error() {
    let nets = vec![bar(400.0, 30.0, 4)];
    let labels = labels(1);
    let items = items(&nets, &labels);
    for packer in Packer::ALL {
        let error = nest(&items, &options(297.0, 210.0, packer)).unwrap_err();
        assert!(error.message.contains("does not fit the printable area"), "{error:?}");
    }
}

#[test]
fn no_nets_no_sheets() {
    let nesting = nest(&[], &options(297.0, 210.0, Packer::TrueShape)).unwrap();
    assert!(nesting.sheets.is_empty());
    assert_eq!(nesting.shelf_sheets, [0, 0]);
}

/// A strip of `segments` quads of `step` × `width` along a centreline that turns by `turn` at
/// every joint: straight for the identity, a gentle arc or a hook for small turns.
fn chain(segments: usize, step: f64, width: f64, turn: Rotation) -> Net {
    let mut direction = DVec2::X;
    let mut node = DVec2::ZERO;
    let mut previous: Option<(DVec2, DVec2)> = None;
    let mut faces = Vec::new();
    for _ in 0..=segments {
        let normal = DVec2::new(-direction.y, direction.x) * (width / 2.0);
        let (right, left) = (node - normal, node + normal);
        if let Some((r0, l0)) = previous {
            let mut quad = vec![r0, right, left, l0];
            if signed_area(&quad) < 0.0 {
                quad.reverse();
            }
            faces.push(quad);
        }
        previous = Some((right, left));
        node += direction * step;
        direction = turn.apply(direction);
    }
    net(faces)
}

/// A straight band of `length` × `width` in triangles whose long edges zigzag by `zig`, its
/// ends slanted by `slant`: the bands the strip engineers aim for.
fn zigzag_band(length: f64, width: f64, slant: f64, zig: f64) -> Net {
    let n = ((length / width).ceil() as usize).max(1);
    let step = length / n as f64;
    let mut faces = Vec::new();
    for k in 0..n {
        let x = k as f64 * step;
        let dz = if k % 2 == 0 { zig } else { -zig };
        let (b0, b1) = (DVec2::new(x, 0.0), DVec2::new(x + step, 0.0));
        let t0 = DVec2::new(x + slant + dz, width);
        let t1 = DVec2::new(x + step + slant - dz, width);
        faces.push(vec![b0, b1, t1]);
        faces.push(vec![b0, t1, t0]);
    }
    net(faces)
}

/// Numbers in [0, 1) from a seed (xorshift), for fixtures.
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn straight_bands_pack_in_rows_near_the_area_bound() {
    // 100 bands per layer, 100–400 mm by 8–25 mm, on A3 (margin 5, spacing 2): face area
    // 3.1 and 3.4 sheets; the spacing alone adds about an eighth, so 4 sheets would need a
    // nest denser than 90 %. Today: 5 and 5 (as the shelves), the first four of layer A at
    // 0.69–0.77 faces.
    let mut unit = uniform(1);
    let nets: Vec<Net> = (0..200)
        .map(|_| {
            let length = 100.0 + 300.0 * unit();
            let width = 8.0 + 17.0 * unit();
            let slant = width * (unit() - 0.5);
            zigzag_band(length, width, slant, width * 0.3 * unit())
        })
        .collect();
    let labels = labels(nets.len());
    let items: Vec<NestItem<'_>> = items(&nets, &labels)
        .into_iter()
        .enumerate()
        .map(|(k, item)| NestItem { layer: if k % 2 == 0 { Layer::A } else { Layer::B }, ..item })
        .collect();
    let options = options(420.0, 297.0, Packer::TrueShape);
    let nesting = nest(&items, &options).unwrap();
    let printable = 410.0 * 287.0;
    for layer in Layer::BOTH {
        let sheets: Vec<&Sheet> = nesting.sheets.iter().filter(|s| s.layer == layer).collect();
        let area: f64 = sheets.iter().map(|s| s.face_area()).sum();
        let bound = (area / printable).ceil() as usize;
        assert!(sheets.len() <= bound + 1, "{layer:?}: {} sheets, bound {bound}", sheets.len());
        assert!(sheets.iter().all(|s| sheet_is_valid(s, options.spacing, 0.0)));
        // Every sheet but the last of the layer is at least 65 % faces.
        let full = sheets.iter().filter(|s| s.face_area() >= 0.65 * printable).count();
        assert!(full + 1 >= sheets.len(), "{layer:?}: {full} of {} sheets full", sheets.len());
    }
}

#[test]
fn a_piece_goes_into_the_hollow_of_another() {
    // A U of three 20 mm squares' worth of bars, 100 × 60 with a 60 × 40 hollow, and a 30 mm
    // square: on a 110 × 70 printable area the square fits only in the hollow.
    let bar = |x0: f64, y0: f64, x1: f64, y1: f64| {
        vec![DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)]
    };
    let u = net(vec![
        bar(0.0, 0.0, 20.0, 20.0),
        bar(20.0, 0.0, 80.0, 20.0),
        bar(80.0, 0.0, 100.0, 20.0),
        bar(0.0, 20.0, 20.0, 60.0),
        bar(80.0, 20.0, 100.0, 60.0),
    ]);
    let square = net(vec![bar(0.0, 0.0, 30.0, 30.0)]);
    let nets = vec![u, square];
    let labels = labels(nets.len());
    let items: Vec<NestItem<'_>> = items(&nets, &labels);
    let options = NestOptions { spacing: 2.0, ..options(120.0, 80.0, Packer::TrueShape) };
    let nesting = nest(&items, &options).unwrap();
    assert_eq!(nesting.shelf_sheets, [2, 0]);
    assert_eq!(nesting.sheets.len(), 1);
    check(&nets, &nesting, &options);
}

mod properties {
    use proptest::prelude::{Strategy as Generator, prop, prop_assert, proptest};
    use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

    use super::*;

    /// One random strip: a kind (straight chain, arc, hook, zigzag band, triangle, L), its
    /// size and how it lies in its net.
    fn strip() -> impl Generator<Value = Net> {
        (0usize..6, 20.0f64..420.0, 4.0f64..40.0, 0u32..64).prop_map(
            |(kind, length, width, turn)| match kind {
                0 => {
                    let segments = ((length / 15.0) as usize).max(1);
                    chain(segments, length / segments as f64, width / 2.0, Rotation::IDENTITY)
                }
                1 => chain(12, length / 12.0, width / 2.0, Rotation::turn(1, 96)),
                2 => chain(10, length / 10.0, width / 3.0, Rotation::turn(3, 64)),
                3 => zigzag_band(length, width / 2.0, width / 4.0, width / 10.0),
                4 => triangle(length / 3.0 + 5.0, width + 5.0, Rotation::turn(turn, 64)),
                _ => l_shape(width / 2.0 + 3.0, DVec2::new(length, -width)),
            },
        )
    }

    proptest! {
        #![proptest_config(Config {
            cases: 24,
            rng_algorithm: RngAlgorithm::ChaCha,
            rng_seed: RngSeed::Fixed(0x0e57_5eed),
            failure_persistence: None,
            max_shrink_iters: 256,
            ..Config::default()
        })]

        /// Whatever the strips and the sheet, the true-shape nest holds every invariant of
        /// [`check`]: each strip once, inside the margins, `spacing` apart (exactly), rigid and
        /// unmirrored, and never more sheets per layer than the shelves.
        #[test]
        fn sheets_are_never_above_the_shelf_floor(
            nets in proptest::collection::vec(strip(), 1..14),
            width in 150.0f64..450.0,
            height in 100.0f64..320.0,
            margin in 0.0f64..8.0,
            spacing in 0.5f64..3.0,
            rotations in prop::sample::select(vec![1u32, 2, 4, 8]),
            effort in 1u32..4,
            seed in 0u64..1000,
        ) {
            let labels = labels(nets.len());
            let items = items(&nets, &labels);
            let strategy = Strategy { packer: Packer::TrueShape, rotations, seed, effort };
            let options = NestOptions { width, height, margin, spacing, strategy };
            match nest(&items, &options) {
                Ok(nesting) => check(&nets, &nesting, &options),
                // A strip too long for the sheet in every direction is refused by both packers.
                Err(error) => {
                    prop_assert!(error.message.contains("does not fit the printable area"));
                    let shelf = Strategy { packer: Packer::Shelf, ..strategy };
                    let shelves = nest(&items, &NestOptions { strategy: shelf, ..options });
                    prop_assert!(shelves.is_err());
                }
            }
        }
    }
}

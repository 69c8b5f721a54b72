//! Every number key of the manifest and of a cutter profile, with the bounds its value must
//! keep, its unit and the hint shown when it does not: the one place to look up or change what
//! a number may be. [`super::check::Checks`] applies them.

use super::check::{Bound, CountKey, NumberKey, Unit};
use super::resolve::{MAX_THICKNESS, MIN_THICKNESS};
use super::{Bridges, NestStrategy, Openings, RepairOptions};

/// More than 0.
const POSITIVE: &[Bound] = &[Bound::MoreThan(0.0)];
/// 0 or more.
const NON_NEGATIVE: &[Bound] = &[Bound::AtLeast(0.0)];

/// `[paper] thickness`.
pub const THICKNESS: NumberKey = NumberKey {
    name: "thickness",
    bounds: &[Bound::AtLeast(MIN_THICKNESS), Bound::AtMost(MAX_THICKNESS)],
    unit: Unit::Mm,
    hint: Some("the paper thickness in mm: printer paper is about 0.1, card 0.2 to 0.4"),
};
/// `[paper] compensation`.
pub const COMPENSATION: NumberKey = NumberKey {
    name: "compensation",
    bounds: &[Bound::AtLeast(0.0), Bound::AtMost(MAX_THICKNESS)],
    unit: Unit::Mm,
    hint: Some("the distance in mm between the two layers; 0 turns it off"),
};
/// `[paper] margin`.
pub const MARGIN: NumberKey = NumberKey {
    name: "margin",
    bounds: NON_NEGATIVE,
    unit: Unit::Mm,
    hint: Some("the free band in mm along each sheet edge"),
};
/// `[paper] spacing`.
pub const SPACING: NumberKey = NumberKey {
    name: "spacing",
    bounds: NON_NEGATIVE,
    unit: Unit::Mm,
    hint: Some("the gap in mm between pieces"),
};
/// `[tags] size`.
pub const TAG_SIZE: NumberKey = NumberKey {
    name: "tag size",
    bounds: POSITIVE,
    unit: Unit::Mm,
    hint: Some("the tags' largest letter height in mm"),
};
/// `[tags] mark_size`.
pub const MARK_SIZE: NumberKey = NumberKey {
    name: "mark size",
    bounds: POSITIVE,
    unit: Unit::Mm,
    hint: Some("the mating marks' largest letter height in mm"),
};
/// `[bridges] width`.
pub const BRIDGE_WIDTH: NumberKey = NumberKey {
    name: "bridge width",
    bounds: &[Bound::AtLeast(0.0), Bound::AtMost(Bridges::MAX_WIDTH)],
    unit: Unit::Mm,
    hint: Some("the length in mm of each uncut gap, 0 for none; 1 is typical"),
};
/// `[bridges] spacing`.
pub const BRIDGE_SPACING: NumberKey = NumberKey {
    name: "bridge spacing",
    bounds: POSITIVE,
    unit: Unit::Mm,
    hint: Some("about how far apart in mm the gaps are along an outline"),
};
/// `[openings] inset`.
pub const OPENING_INSET: NumberKey = NumberKey {
    name: "opening inset",
    bounds: &[Bound::MoreThan(0.0), Bound::AtLeast(Openings::MIN_INSET)],
    unit: Unit::Mm,
    hint: Some("the width in mm of the paper frame left around each opening"),
};
/// `[openings] min_size`.
pub const OPENING_MIN_SIZE: NumberKey = NumberKey {
    name: "opening min_size",
    bounds: POSITIVE,
    unit: Unit::Mm,
    hint: Some("the narrowest opening in mm worth cutting"),
};
/// `[[model]] scale`.
pub const SCALE: NumberKey = NumberKey {
    name: "scale",
    bounds: POSITIVE,
    unit: Unit::None,
    hint: Some("millimetres per mesh unit: 1 for a mesh in mm, 10 for cm, 1000 for m"),
};
/// `[cutter] flat_fold`.
pub const FLAT_FOLD: NumberKey = NumberKey {
    name: "flat_fold",
    bounds: &[Bound::AtLeast(0.0), Bound::LessThan(180.0)],
    unit: Unit::Degrees,
    hint: None,
};
/// `[cutter] kerf`.
pub const KERF: NumberKey =
    NumberKey { name: "kerf", bounds: NON_NEGATIVE, unit: Unit::Mm, hint: None };
/// `[cutter] overhead`, seconds per path.
pub const OVERHEAD: NumberKey =
    NumberKey { name: "overhead", bounds: NON_NEGATIVE, unit: Unit::None, hint: None };
/// `width` of a cutter operation.
pub const STROKE_WIDTH: NumberKey =
    NumberKey { name: "width", bounds: POSITIVE, unit: Unit::Mm, hint: None };
/// `speed` of a cutter operation, mm/s.
pub const SPEED: NumberKey =
    NumberKey { name: "speed", bounds: POSITIVE, unit: Unit::None, hint: None };
/// `[cutter.perforate] cut`.
pub const PERFORATION_CUT: NumberKey =
    NumberKey { name: "cut", bounds: POSITIVE, unit: Unit::Mm, hint: None };
/// `[cutter.perforate] gap`.
pub const PERFORATION_GAP: NumberKey =
    NumberKey { name: "gap", bounds: POSITIVE, unit: Unit::Mm, hint: None };

/// `[nesting] rotations`.
pub const ROTATIONS: CountKey = CountKey {
    name: "rotations",
    max: NestStrategy::MAX_ROTATIONS,
    hint: Some("how many ways a strip may be turned: 4 for quarter turns, 1 for none"),
};
/// `[nesting] effort`.
pub const EFFORT: CountKey = CountKey {
    name: "effort",
    max: NestStrategy::MAX_EFFORT,
    hint: Some("how many whole nests the nester tries, keeping the best; 4 is the default"),
};
/// `[[model]] min_part_faces`.
pub const MIN_PART_FACES: CountKey =
    CountKey { name: "min_part_faces", max: RepairOptions::MAX_MIN_PART_FACES, hint: None };

//! The assembly sheet of the render stage: one page (A3 landscape, taller when needed) with a
//! title line, a line saying which order the steps follow and, per model, a heading, in pairs
//! order the pairs to make first, the numbered steps in columns and the drawings of layer A and
//! layer B side by side, all text in the stroke font.

use super::{Group, GroupKind, Node, Page, Path, Pen, Polyline, SheetsSummary, parse_color, text};
use crate::geom::DVec2;
use crate::manifest::Material;
use crate::stage::Layer;
use crate::stage::assembly::{AssemblyPlan, LayerView, ModelAssembly, Order, Piece, Step};

/// Page width (A3 landscape), mm.
const PAGE_WIDTH: f64 = 420.0;
/// Smallest page height (A3 landscape), mm; the page grows downwards to fit.
const MIN_PAGE_HEIGHT: f64 = 297.0;
/// Free band at each page edge, mm.
const MARGIN: f64 = 12.0;
/// Letter heights, mm (all ≥ 2.5 to stay legible).
const TITLE_HEIGHT: f64 = 7.0;
const HEADING_HEIGHT: f64 = 5.0;
const STEP_HEIGHT: f64 = 2.5;
const CAPTION_HEIGHT: f64 = 3.5;
const LABEL_HEIGHT: f64 = 3.0;
/// Distance between step lines, mm.
const STEP_PITCH: f64 = 4.2;
/// Most pieces a step names as those it is glued onto; a model whose strips cross many others
/// would otherwise fill the page with names.
const MAX_ONTO: usize = 6;
/// Step columns across the page and the gap between them, mm.
const STEP_COLUMNS: usize = 4;
const COLUMN_GAP: f64 = 6.0;
/// Gap between the two drawings, mm.
const VIEW_GAP: f64 = 12.0;
/// Tallest drawing, mm.
const MAX_VIEW_HEIGHT: f64 = 170.0;
/// Vertical space between blocks, mm.
const GAP: f64 = 6.0;

/// Faces whose edges are shorter than this on the page (on average, mm) are not drawn: their
/// thin lines (0.15 mm) would run together into grey, and a model of a million faces would
/// fill the assembly sheet's files with hundreds of megabytes of it.
const MIN_DRAWN_EDGE: f64 = 1.0;

/// Colours.
const BLACK: [u8; 3] = [0, 0, 0];
const WHITE: [u8; 3] = [255, 255, 255];
const FACE_GREY: [u8; 3] = [0xa0, 0xa0, 0xa0];
const WARNING: [u8; 3] = [0xe6, 0x5c, 0x00];

/// The assembly sheet of a plan, with the table of the sheets' estimates (`sheets`); with
/// `materials`, a line under the order names each layer's card, and each drawing's caption
/// names it beside a swatch of its colour.
pub(super) fn page(
    plan: &AssemblyPlan,
    sheets: &SheetsSummary,
    materials: Option<&[Material; 2]>,
) -> Page {
    let mut nodes = Vec::new();
    let mut y = MARGIN;
    let title = format!("{} assembly order", plan.project);
    nodes.push(class("title", vec![text_path(&title, TITLE_HEIGHT, DVec2::new(MARGIN, y))]));
    y += TITLE_HEIGHT + GAP;
    let order = order_text(plan.order);
    nodes.push(class("order", vec![text_path(order, CAPTION_HEIGHT, DVec2::new(MARGIN, y))]));
    y += CAPTION_HEIGHT + GAP * 1.5;
    if let Some([a, b]) = materials {
        let cards = format!("Cards: layer A on {}, layer B on {}", a.name, b.name);
        nodes.push(class("cards", vec![text_path(&cards, CAPTION_HEIGHT, DVec2::new(MARGIN, y))]));
        y += CAPTION_HEIGHT + GAP * 1.5;
    }
    for model in &plan.models {
        let (node, bottom) = model_section(model, plan.order, y, materials);
        nodes.push(node);
        y = bottom + GAP * 2.0;
    }
    if !sheets.sheets.is_empty() {
        let (table, bottom) = cutting_table(sheets, y);
        nodes.push(class("cutting", table));
        y = bottom + GAP * 2.0;
    }
    let height = MIN_PAGE_HEIGHT.max(y - GAP * 2.0 + MARGIN).ceil();
    Page {
        width: PAGE_WIDTH,
        height,
        title,
        description: format!(
            "twofold assembly sheet of {}: {} model(s), {} step(s)",
            plan.project,
            plan.models.len(),
            plan.models.iter().map(|m| m.steps.len()).sum::<usize>()
        ),
        nodes,
    }
}

/// The cutting table from `top`: the sheets used and their utilisation; per layer, the sheets
/// against the area bounds, the printable density and the median fill; per sheet, its printable
/// density, the lengths of each operation in metres and the estimated minutes. Returns its
/// lines and its bottom.
fn cutting_table(summary: &SheetsSummary, top: f64) -> (Vec<Node>, f64) {
    let total =
        summary.sheets.iter().fold(super::cutting::Estimate::default(), |t, s| t.plus(s.estimate));
    let mut y = top;
    let caption = format!(
        "Cutting: {} sheets, utilisation {:.1} percent, about {:.0} min in all",
        summary.sheets.len(),
        summary.utilisation * 100.0,
        (total.seconds / 60.0).ceil()
    );
    let mut nodes = vec![text_path(&caption, CAPTION_HEIGHT, DVec2::new(MARGIN, y))];
    y += CAPTION_HEIGHT + GAP;

    // Per layer: the material figures.
    const LAYER_COLUMNS: [&str; 7] =
        ["layer", "sheets", "area bound", "at 60 %", "density", "fill median", "strips"];
    const LAYER_WIDTH: f64 = 30.0;
    let cell = |text: &str, column: usize, width: f64, x0: f64, y: f64| {
        text_path(text, STEP_HEIGHT, DVec2::new(x0 + column as f64 * width, y))
    };
    for (c, name) in LAYER_COLUMNS.iter().enumerate() {
        nodes.push(cell(name, c, LAYER_WIDTH, MARGIN, y));
    }
    for (layer, figures) in Layer::BOTH.into_iter().zip(&summary.layers) {
        if figures.sheets == 0 && figures.pieces == 0 {
            continue;
        }
        y += STEP_PITCH;
        let cells = [
            layer.letter().to_owned(),
            figures.sheets.to_string(),
            figures.area_bound.to_string(),
            figures.area_bound_60.to_string(),
            percent(figures.printable_density()),
            format!("{:.2}", figures.fill_median),
            figures.pieces.to_string(),
        ];
        for (c, text) in cells.iter().enumerate() {
            nodes.push(cell(text, c, LAYER_WIDTH, MARGIN, y));
        }
    }
    y += STEP_PITCH + GAP * 0.5;
    for note in [
        "area bound: the fewest sheets the strips can take (their face area over the area within \
         the margins of one sheet, rounded up), at 60 %: the sheets of a nest 60 % dense",
        "density: face area over the area within the margins of the sheets used, fill: the area \
         of a strip over that of its smallest rectangle (1 for a rectangle, low for a curled strip)",
    ] {
        nodes.push(class("note", vec![text_path(note, STEP_HEIGHT, DVec2::new(MARGIN, y))]));
        y += STEP_PITCH;
    }
    y += GAP;

    // Per sheet: its density and cutting estimate, in blocks of rows side by side, and the
    // blocks in bands down the page, so a long list stays within the page's width.
    const COLUMNS: [&str; 8] =
        ["sheet", "layer", "density", "cut", "score", "perforate", "engrave", "min"];
    const WIDTH: f64 = 24.0;
    let units = "lengths in m, times in min";
    nodes.push(class("note", vec![text_path(units, STEP_HEIGHT, DVec2::new(MARGIN, y))]));
    y += STEP_PITCH + GAP * 0.5;
    let rows_per_block = 24;
    let block_width = WIDTH * COLUMNS.len() as f64 + COLUMN_GAP;
    let usable = PAGE_WIDTH - 2.0 * MARGIN;
    let blocks_across = (((usable + COLUMN_GAP) / block_width) as usize).max(1);
    let band_height = STEP_PITCH * (rows_per_block + 1) as f64 + GAP;
    let mut bottom = y;
    for (block, rows) in summary.sheets.chunks(rows_per_block).enumerate() {
        let x0 = MARGIN + (block % blocks_across) as f64 * block_width;
        let mut row_y = y + (block / blocks_across) as f64 * band_height;
        for (c, name) in COLUMNS.iter().enumerate() {
            nodes.push(cell(name, c, WIDTH, x0, row_y));
        }
        for line in rows {
            row_y += STEP_PITCH;
            let e = &line.estimate;
            let cells = [
                line.id.clone(),
                line.layer.letter().to_owned(),
                percent(line.printable_density),
                format!("{:.2}", e.cut / 1000.0),
                format!("{:.2}", e.score / 1000.0),
                format!("{:.2}", e.perforate / 1000.0),
                format!("{:.2}", e.engrave / 1000.0),
                format!("{:.1}", e.seconds / 60.0),
            ];
            for (c, text) in cells.iter().enumerate() {
                nodes.push(cell(text, c, WIDTH, x0, row_y));
            }
        }
        bottom = bottom.max(row_y + STEP_PITCH);
    }
    (nodes, bottom)
}

/// A share as a whole percentage, `17 %`.
fn percent(share: f64) -> String {
    format!("{:.0} %", share * 100.0)
}

/// The line under the title saying how the steps go.
fn order_text(order: Order) -> &'static str {
    match order {
        Order::Zigzag => {
            "Assembly order: zigzag from one edge - glue each strip onto the strips of the other \
             layer already placed, A and B in turn"
        }
        Order::Pairs => {
            "Assembly order: pairs - first glue each pair (its A strip onto its B strip), then \
             the pairs in order, each onto those already placed"
        }
    }
}

/// One model's block starting at `top`; returns it and its bottom edge.
fn model_section(
    model: &ModelAssembly,
    order: Order,
    top: f64,
    materials: Option<&[Material; 2]>,
) -> (Node, f64) {
    let mut nodes = Vec::new();
    let mut y = top;
    nodes.push(class(
        "heading",
        vec![text_path(&model.name, HEADING_HEIGHT, DVec2::new(MARGIN, y))],
    ));
    y += HEADING_HEIGHT + GAP;

    let steps: Vec<String> =
        model.steps.iter().enumerate().map(|(i, s)| step_text(i + 1, s)).collect();
    if order == Order::Pairs {
        let pairs: Vec<String> = model.pairs().filter_map(pair_text).collect();
        if !pairs.is_empty() {
            let caption =
                "First make the pairs: stick each A strip onto its B strip, faces aligned:";
            nodes.push(class("note", vec![text_path(caption, STEP_HEIGHT, DVec2::new(MARGIN, y))]));
            y += STEP_PITCH + GAP * 0.5;
            let (list, bottom) = text_columns(&pairs, "pair", y);
            nodes.extend(list);
            y = bottom + GAP;
        }
        let caption =
            "Then place the pairs and single strips in this order, each onto those already placed:";
        nodes.push(class("note", vec![text_path(caption, STEP_HEIGHT, DVec2::new(MARGIN, y))]));
        y += STEP_PITCH + GAP * 0.5;
    }
    let (list, steps_bottom) = text_columns(&steps, "step", y);
    nodes.extend(list);
    y = steps_bottom + GAP;

    let (views, views_bottom) = drawings(model, y, materials);
    nodes.extend(views);
    (class("model", nodes), views_bottom)
}

/// The text of step `number` (from 1).
fn step_text(number: usize, step: &Step) -> String {
    let what = match &step.piece {
        Piece::Strip(strip) => format!("{}, layer {}", strip.label, strip.layer.letter()),
        pair @ Piece::Pair { .. } => format!("pair {}", pair.name()),
    };
    let single = match &step.piece {
        Piece::Strip(_) => "strip",
        Piece::Pair { .. } => "pair",
    };
    match (step.onto.is_empty(), number) {
        (true, 1) => format!("{number}. {what} (first {single})"),
        (true, _) => format!("{number}. {what} (starts a separate part)"),
        (false, _) => format!("{number}. {what} - glue onto {}", onto_text(&step.onto)),
    }
}

/// The pieces a step is glued onto: all of them, or when there are more than [`MAX_ONTO`] the
/// last placed (those along the edge being worked on) and how many earlier ones.
fn onto_text(onto: &[String]) -> String {
    let shown = onto.len().min(MAX_ONTO);
    let (earlier, last) = onto.split_at(onto.len() - shown);
    match earlier.len() {
        0 => last.join(", "),
        n => format!("{} and {n} earlier", last.join(", ")),
    }
}

/// The text of a pair to make, `None` for a single strip.
fn pair_text(piece: &Piece) -> Option<String> {
    match piece {
        Piece::Strip(_) => None,
        Piece::Pair { a, b, shared } => {
            let faces = if *shared == 1 { "face" } else { "faces" };
            Some(format!("{} onto {} ({shared} {faces})", a.label, b.label))
        }
    }
}

/// Entries in columns from `top`, each a group of class `name`; returns them and the bottom
/// edge of the longest column.
fn text_columns(entries: &[String], name: &'static str, top: f64) -> (Vec<Node>, f64) {
    let usable = PAGE_WIDTH - 2.0 * MARGIN;
    let column_width = (usable - COLUMN_GAP * (STEP_COLUMNS - 1) as f64) / STEP_COLUMNS as f64;
    let max_chars = characters_within(column_width, STEP_HEIGHT);
    let wrapped: Vec<Vec<String>> = entries.iter().map(|e| wrap(e, max_chars)).collect();
    let columns = columns(&wrapped.iter().map(Vec::len).collect::<Vec<_>>(), STEP_COLUMNS);

    let mut nodes = Vec::new();
    let mut bottom = top;
    for (step_lines, &(column, row)) in wrapped.iter().zip(&columns) {
        let x = MARGIN + column as f64 * (column_width + COLUMN_GAP);
        let mut lines = Vec::new();
        for (i, line) in step_lines.iter().enumerate() {
            let baseline = top + (row + i) as f64 * STEP_PITCH + STEP_HEIGHT;
            let polylines = text::place(line, STEP_HEIGHT, DVec2::new(x, baseline), DVec2::X);
            lines.extend(polylines.into_iter().map(Polyline::open));
            bottom = bottom.max(baseline);
        }
        nodes.push(class(name, vec![Node::Path(Path { pen: text_pen(STEP_HEIGHT), lines })]));
    }
    (nodes, bottom)
}

/// How many characters at letter height `height` fit in `width`.
fn characters_within(width: f64, height: f64) -> usize {
    let mut count = 1;
    while text::width(&"M".repeat(count + 1), height) <= width {
        count += 1;
    }
    count
}

/// Greedy word wrap to lines of at most `max_chars`; continuation lines are indented, words
/// longer than a line are split.
fn wrap(text: &str, max_chars: usize) -> Vec<String> {
    const INDENT: &str = "    ";
    let max_chars = max_chars.max(INDENT.len() + 8);
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let mut word: Vec<char> = word.chars().collect();
        loop {
            let fresh = line.is_empty() || line == INDENT;
            let used = line.chars().count();
            let gap = usize::from(!fresh);
            if used + gap + word.len() <= max_chars {
                if !fresh {
                    line.push(' ');
                }
                line.extend(word.iter());
                break;
            }
            if fresh {
                // The word alone is longer than a line: split it.
                let rest = word.split_off(max_chars - used);
                line.extend(word.iter());
                word = rest;
            }
            lines.push(std::mem::replace(&mut line, INDENT.to_owned()));
        }
    }
    if !line.trim().is_empty() {
        lines.push(line);
    }
    lines
}

/// `(column, first row)` of each entry of `heights` lines, filled column by column with the
/// shortest column height that keeps them within `columns` columns; entries stay whole.
fn columns(heights: &[usize], columns: usize) -> Vec<(usize, usize)> {
    let total: usize = heights.iter().sum();
    let tallest = heights.iter().copied().max().unwrap_or(0);
    let mut limit = total.div_ceil(columns.max(1)).max(tallest);
    loop {
        let mut placed = Vec::with_capacity(heights.len());
        let (mut column, mut row) = (0, 0);
        for &h in heights {
            if row > 0 && row + h > limit {
                column += 1;
                row = 0;
            }
            placed.push((column, row));
            row += h;
        }
        if column < columns.max(1) {
            return placed;
        }
        limit += 1;
    }
}

/// Both layers' drawings side by side from `top`, with captions and, when there are any, the
/// unconnected connections and their legend; returns them and the bottom edge.
fn drawings(
    model: &ModelAssembly,
    top: f64,
    materials: Option<&[Material; 2]>,
) -> (Vec<Node>, f64) {
    let usable = PAGE_WIDTH - 2.0 * MARGIN;
    let box_width = (usable - VIEW_GAP) / 2.0;
    // One scale and frame for both, so the two layers can be compared.
    let bounds = view_bounds(model);
    let mut nodes = Vec::new();
    let mut bottom = top;
    let frame = bounds.and_then(|(min, max)| {
        let size = max - min;
        let scale = match (size.x > 0.0, size.y > 0.0) {
            (true, true) => (box_width / size.x).min(MAX_VIEW_HEIGHT / size.y),
            (true, false) => box_width / size.x,
            (false, true) => MAX_VIEW_HEIGHT / size.y,
            (false, false) => return None,
        };
        Some((min, max, scale))
    });
    let drawing_height = frame.map_or(0.0, |(min, max, scale)| (max.y - min.y) * scale);
    let captions = ["Layer A (outer)", "Layer B (inner)"];
    for (index, (view, caption)) in model.views.iter().zip(captions).enumerate() {
        let left = MARGIN + index as f64 * (box_width + VIEW_GAP);
        let mut view_nodes = Vec::new();
        if let Some((min, max, scale)) = frame {
            let offset_x = left + (box_width - (max.x - min.x) * scale) / 2.0;
            // View coordinates are y up: flip onto the page.
            let map = |p: DVec2| {
                DVec2::new(offset_x + (p.x - min.x) * scale, top + (max.y - p.y) * scale)
            };
            view_nodes.extend(view_paths(view, &model.unconnected, &map));
        }
        let caption_top = top + drawing_height + GAP * 0.5;
        let caption_centre = DVec2::new(left + box_width / 2.0, caption_top + CAPTION_HEIGHT / 2.0);
        let caption = match materials {
            Some(cards) => format!("{caption} - {}", cards[index].name),
            None => caption.to_owned(),
        };
        let caption_lines = text::centred(&caption, CAPTION_HEIGHT, caption_centre, DVec2::X);
        if let Some(cards) = materials {
            // A swatch of the card's colour left of the caption: a square of one thick stroke
            // in the colour, outlined in black (so white card shows too).
            let width = text::width(&caption, CAPTION_HEIGHT);
            let side = CAPTION_HEIGHT;
            let x = caption_centre.x - width / 2.0 - side - 2.0;
            let (top, bottom) = (caption_top, caption_top + side);
            let colour = Pen {
                color: parse_color(&cards[index].color),
                width: side,
                dash: Vec::new(),
                round: false,
            };
            let middle = (top + bottom) / 2.0;
            view_nodes.push(Node::Path(Path {
                pen: colour,
                lines: vec![Polyline::open(vec![
                    DVec2::new(x, middle),
                    DVec2::new(x + side, middle),
                ])],
            }));
            let outline = Pen { color: BLACK, width: 0.2, dash: Vec::new(), round: false };
            view_nodes.push(Node::Path(Path {
                pen: outline,
                lines: vec![Polyline {
                    points: vec![
                        DVec2::new(x, top),
                        DVec2::new(x + side, top),
                        DVec2::new(x + side, bottom),
                        DVec2::new(x, bottom),
                    ],
                    closed: true,
                }],
            }));
        }
        view_nodes.push(Node::Path(Path {
            pen: text_pen(CAPTION_HEIGHT),
            lines: caption_lines.into_iter().map(Polyline::open).collect(),
        }));
        bottom = bottom.max(caption_top + CAPTION_HEIGHT);
        nodes.push(class("view", view_nodes));
    }
    if !model.unconnected.is_empty() {
        let y = bottom + GAP;
        let sample = Polyline::open(vec![
            DVec2::new(MARGIN, y + LABEL_HEIGHT / 2.0),
            DVec2::new(MARGIN + 10.0, y + LABEL_HEIGHT / 2.0),
        ]);
        let legend = text::place(
            "connections to glue by hand",
            STEP_HEIGHT,
            DVec2::new(MARGIN + 13.0, y + STEP_HEIGHT),
            DVec2::X,
        );
        nodes.push(class(
            "legend",
            vec![
                Node::Path(Path { pen: warning_pen(), lines: vec![sample] }),
                Node::Path(Path {
                    pen: text_pen(STEP_HEIGHT),
                    lines: legend.into_iter().map(Polyline::open).collect(),
                }),
            ],
        ));
        bottom = y + STEP_HEIGHT;
    }
    (nodes, bottom)
}

/// Faces (thin grey, unless too small to draw: [`MIN_DRAWN_EDGE`]), seams (black), unconnected
/// connections (warning colour) and strip labels (haloed) of one view, mapped onto the page.
fn view_paths(
    view: &LayerView,
    unconnected: &[[DVec2; 2]],
    map: &dyn Fn(DVec2) -> DVec2,
) -> Vec<Node> {
    let mut nodes = Vec::new();
    let drawn = view.faces.iter().filter(|f| f.len() >= 2);
    // Faces too small on the page to tell apart are left out; the strips' seams and tags still
    // show.
    let (edges, count) = drawn
        .clone()
        .fold((0.0, 0usize), |(sum, n), f| (sum + map(f[0]).distance(map(f[1])), n + 1));
    if count > 0 && edges / count as f64 >= MIN_DRAWN_EDGE {
        let faces: Vec<Polyline> = drawn
            .map(|f| Polyline { points: f.iter().map(|&p| map(p)).collect(), closed: f.len() >= 3 })
            .collect();
        let thin = Pen { color: FACE_GREY, width: 0.15, dash: Vec::new(), round: true };
        push_path(&mut nodes, thin, faces);
    }
    let segments = |segments: &[[DVec2; 2]]| -> Vec<Polyline> {
        segments.iter().map(|&[a, b]| Polyline::open(vec![map(a), map(b)])).collect()
    };
    let seam = Pen { color: BLACK, width: 0.5, dash: Vec::new(), round: true };
    push_path(&mut nodes, seam, segments(&view.seams));
    push_path(&mut nodes, warning_pen(), segments(unconnected));

    let mut labels = Vec::new();
    for (label, at) in &view.labels {
        let lines = text::centred(label, LABEL_HEIGHT, map(*at), DVec2::X);
        labels.extend(lines.into_iter().map(Polyline::open));
    }
    // A white halo under the letters keeps them readable across the lines.
    let halo = Pen { color: WHITE, width: 0.9, dash: Vec::new(), round: true };
    push_path(&mut nodes, halo, labels.clone());
    push_path(&mut nodes, text_pen(LABEL_HEIGHT), labels);
    nodes
}

/// Adds a path unless it has no lines.
fn push_path(nodes: &mut Vec<Node>, pen: Pen, lines: Vec<Polyline>) {
    if !lines.is_empty() {
        nodes.push(Node::Path(Path { pen, lines }));
    }
}

/// The bounding box of everything drawn in a model's views, or `None` when they are empty.
fn view_bounds(model: &ModelAssembly) -> Option<(DVec2, DVec2)> {
    let points = model
        .views
        .iter()
        .flat_map(|v| {
            v.faces
                .iter()
                .flatten()
                .copied()
                .chain(v.seams.iter().flatten().copied())
                .chain(v.labels.iter().map(|(_, p)| *p))
        })
        .chain(model.unconnected.iter().flatten().copied())
        .filter(|p| p.is_finite());
    points.fold(None, |bounds, p| match bounds {
        None => Some((p, p)),
        Some((min, max)) => Some((min.min(p), max.max(p))),
    })
}

/// A text path with its baseline's left end at `top_left` + one letter height down.
fn text_path(text_line: &str, height: f64, top_left: DVec2) -> Node {
    let origin = DVec2::new(top_left.x, top_left.y + height);
    let lines = text::place(text_line, height, origin, DVec2::X);
    Node::Path(Path {
        pen: text_pen(height),
        lines: lines.into_iter().map(Polyline::open).collect(),
    })
}

/// The pen of text at letter height `height`.
fn text_pen(height: f64) -> Pen {
    Pen { color: BLACK, width: (height * 0.09).max(0.2), dash: Vec::new(), round: true }
}

/// The pen of unconnected connections.
fn warning_pen() -> Pen {
    Pen { color: WARNING, width: 0.7, dash: Vec::new(), round: true }
}

/// A classed group.
fn class(name: &'static str, nodes: Vec<Node>) -> Node {
    Node::Group(Group { kind: GroupKind::Class(name), nodes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stage::Layer;
    use crate::stage::assembly::StripRef;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn strip(label: &str, layer: Layer) -> StripRef {
        StripRef { label: label.to_owned(), layer, faces: 2 }
    }

    fn step(label: &str, layer: Layer, onto: &[&str]) -> Step {
        Step {
            piece: Piece::Strip(strip(label, layer)),
            onto: onto.iter().map(|s| (*s).to_owned()).collect(),
        }
    }

    fn pair_step(a: &str, b: &str, shared: usize, onto: &[&str]) -> Step {
        Step {
            piece: Piece::Pair { a: strip(a, Layer::A), b: strip(b, Layer::B), shared },
            onto: onto.iter().map(|s| (*s).to_owned()).collect(),
        }
    }

    /// A square of two triangles per layer, the two layers split differently.
    fn view(diagonal: [DVec2; 2], labels: &[(&str, DVec2)]) -> LayerView {
        let (a, b, c, d) = (v(0.0, 0.0), v(40.0, 0.0), v(40.0, 30.0), v(0.0, 30.0));
        LayerView {
            faces: vec![vec![a, b, c], vec![a, c, d]],
            seams: vec![[a, b], [b, c], [c, d], [d, a], diagonal],
            labels: labels.iter().map(|(s, p)| ((*s).to_owned(), *p)).collect(),
        }
    }

    #[test]
    fn faces_too_small_on_the_page_are_left_out_but_seams_stay() {
        let square = view([v(0.0, 0.0), v(40.0, 30.0)], &[("A1", v(28.0, 8.0))]);
        let pens = |scale: f64| -> Vec<[u8; 3]> {
            view_paths(&square, &[], &|p| p * scale)
                .iter()
                .filter_map(|n| match n {
                    Node::Path(path) => Some(path.pen.color),
                    Node::Group(_) => None,
                })
                .collect()
        };
        // Faces whose edges measured (40 and 50 mm) average 45 mm: drawn at full size and at
        // 1/40 (1.125 mm on the page)...
        assert!(pens(1.0).contains(&FACE_GREY));
        assert!(pens(1.0 / 40.0).contains(&FACE_GREY));
        // ... not at 1/50 (0.9 mm); the seams and the label are drawn either way.
        let small = pens(1.0 / 50.0);
        assert!(!small.contains(&FACE_GREY), "{small:?}");
        assert!(small.contains(&BLACK));
        assert_eq!(small.len(), pens(1.0).len() - 1);
    }

    fn plan(steps: Vec<Step>, unconnected: Vec<[DVec2; 2]>) -> AssemblyPlan {
        plan_in(Order::Zigzag, steps, unconnected)
    }

    fn plan_in(order: Order, steps: Vec<Step>, unconnected: Vec<[DVec2; 2]>) -> AssemblyPlan {
        let a = view([v(0.0, 0.0), v(40.0, 30.0)], &[("A1", v(28.0, 8.0)), ("A2", v(12.0, 22.0))]);
        let b = view([v(40.0, 0.0), v(0.0, 30.0)], &[("B1", v(12.0, 8.0)), ("B2", v(28.0, 22.0))]);
        AssemblyPlan {
            project: "demo".to_owned(),
            order,
            models: vec![ModelAssembly {
                name: "cube".to_owned(),
                steps,
                views: [a, b],
                unconnected,
            }],
        }
    }

    fn four_steps() -> Vec<Step> {
        vec![
            step("A1", Layer::A, &[]),
            step("B1", Layer::B, &["A1"]),
            step("A2", Layer::A, &["B1"]),
            step("B2", Layer::B, &["A1", "A2"]),
        ]
    }

    fn groups<'a>(document: &'a roxmltree::Document<'a>, class: &str) -> usize {
        document
            .descendants()
            .filter(|n| n.has_tag_name("g") && n.attribute("class") == Some(class))
            .count()
    }

    #[test]
    fn assembly_svg_has_one_step_group_per_step() {
        let svg = super::super::assembly_svg(&plan(four_steps(), vec![]));
        let document = roxmltree::Document::parse(&svg).unwrap();
        let root = document.root_element();
        assert_eq!(root.attribute("width"), Some("420mm"));
        assert_eq!(root.attribute("height"), Some("297mm"));
        assert_eq!(root.attribute("viewBox"), Some("0 0 420 297"));
        assert_eq!(groups(&document, "step"), 4);
        assert_eq!(groups(&document, "view"), 2);
        assert_eq!(groups(&document, "title"), 1);
        assert_eq!(groups(&document, "heading"), 1);
        assert_eq!(groups(&document, "legend"), 0);
        assert_eq!(groups(&document, "order"), 1);
        assert_eq!(groups(&document, "pair"), 0);
        assert_eq!(groups(&document, "note"), 0);
        let title = root.children().find(|n| n.has_tag_name("title")).unwrap();
        assert_eq!(title.text(), Some("demo assembly order"));
    }

    #[test]
    fn unconnected_connections_get_a_legend() {
        let plan = plan(four_steps(), vec![[v(0.0, 0.0), v(40.0, 0.0)]]);
        let svg = super::super::assembly_svg(&plan);
        let document = roxmltree::Document::parse(&svg).unwrap();
        assert_eq!(groups(&document, "legend"), 1);
        assert!(svg.contains("stroke=\"#e65c00\""));
    }

    #[test]
    fn step_texts_name_layer_and_partners() {
        assert_eq!(step_text(1, &step("A1", Layer::A, &[])), "1. A1, layer A (first strip)");
        assert_eq!(
            step_text(4, &step("B2", Layer::B, &["A1", "A2"])),
            "4. B2, layer B - glue onto A1, A2"
        );
    }

    #[test]
    fn step_texts_of_first_pieces_new_parts_and_pairs() {
        assert_eq!(step_text(1, &pair_step("A1", "B1", 3, &[])), "1. pair A1+B1 (first pair)");
        assert_eq!(
            step_text(2, &pair_step("A2", "B2", 4, &["A1+B1", "B3"])),
            "2. pair A2+B2 - glue onto A1+B1, B3"
        );
        assert_eq!(
            step_text(7, &step("B9", Layer::B, &[])),
            "7. B9, layer B (starts a separate part)"
        );
        assert_eq!(
            pair_text(&pair_step("A3", "B2", 12, &[]).piece).as_deref(),
            Some("A3 onto B2 (12 faces)")
        );
        assert_eq!(
            pair_text(&pair_step("A3", "B2", 1, &[]).piece).as_deref(),
            Some("A3 onto B2 (1 face)")
        );
        assert_eq!(pair_text(&step("B3", Layer::B, &[]).piece), None);
    }

    #[test]
    fn long_onto_lists_name_the_last_placed() {
        let onto: Vec<String> = (1..=9).map(|i| format!("B{i}")).collect();
        assert_eq!(onto_text(&onto), "B4, B5, B6, B7, B8, B9 and 3 earlier");
        assert_eq!(onto_text(&onto[..6]), "B1, B2, B3, B4, B5, B6");
        assert_eq!(onto_text(&onto[..1]), "B1");
    }

    #[test]
    fn order_line_names_the_order() {
        assert!(order_text(Order::Zigzag).starts_with("Assembly order: zigzag from one edge"));
        assert!(
            order_text(Order::Pairs).starts_with("Assembly order: pairs - first glue each pair")
        );
    }

    #[test]
    fn pairs_sheet_lists_the_pairs_then_the_steps() {
        let steps = vec![
            pair_step("A1", "B1", 1, &[]),
            pair_step("A2", "B2", 1, &["A1+B1"]),
            step("B3", Layer::B, &["A2+B2"]),
        ];
        let svg = super::super::assembly_svg(&plan_in(Order::Pairs, steps, vec![]));
        let document = roxmltree::Document::parse(&svg).unwrap();
        assert_eq!(groups(&document, "pair"), 2);
        assert_eq!(groups(&document, "step"), 3);
        assert_eq!(groups(&document, "note"), 2);
        assert_eq!(groups(&document, "order"), 1);
        // The pair list comes before the steps.
        let order: Vec<&str> = document
            .descendants()
            .filter_map(|n| n.attribute("class"))
            .filter(|c| ["pair", "step"].contains(c))
            .collect();
        assert_eq!(order, ["pair", "pair", "step", "step", "step"]);
    }

    #[test]
    fn the_page_grows_to_fit_many_steps() {
        let steps: Vec<Step> = (0..400)
            .map(|i| step(&format!("A{i}"), Layer::A, &["B1", "B2", "B3", "B4", "B5", "B6", "B7"]))
            .collect();
        let page = page(&plan(steps, vec![]), &SheetsSummary::default(), None);
        assert!(page.height > MIN_PAGE_HEIGHT);
        let DVec2 { x: max_x, y: max_y } = extent(&page);
        assert!(max_y <= page.height - MARGIN + 1e-9, "{max_y} {}", page.height);
        assert!(max_x <= PAGE_WIDTH - MARGIN + 1e-9, "{max_x}");
    }

    /// The greatest x and y of everything drawn on a page.
    fn extent(page: &Page) -> DVec2 {
        let mut max = DVec2::splat(f64::NEG_INFINITY);
        let mut stack: Vec<&Node> = page.nodes.iter().collect();
        while let Some(node) = stack.pop() {
            match node {
                Node::Group(g) => stack.extend(&g.nodes),
                Node::Path(p) => {
                    for q in p.lines.iter().flat_map(|l| &l.points) {
                        max = max.max(*q);
                    }
                }
            }
        }
        max
    }

    #[test]
    fn a_long_cutting_table_stays_within_the_page() {
        for count in [1, 24, 48, 49, 130] {
            let summary = SheetsSummary {
                sheets: (0..count)
                    .map(|k| super::super::SheetLine {
                        id: format!("S{}", k + 1),
                        layer: if k < count / 2 { Layer::A } else { Layer::B },
                        estimate: super::super::cutting::Estimate::default(),
                        printable_density: 0.5,
                    })
                    .collect(),
                utilisation: 0.4,
                layers: Default::default(),
            };
            let page = page(&plan(four_steps(), vec![]), &summary, None);
            let max = extent(&page);
            assert!(max.x <= PAGE_WIDTH - MARGIN + 1e-9, "{count} sheets: {max}");
            assert!(max.y <= page.height - MARGIN + 1e-9, "{count} sheets: {max} {}", page.height);
            let svg = super::super::svg::write(&page);
            let document = roxmltree::Document::parse(&svg).unwrap();
            assert_eq!(groups(&document, "cutting"), 1);
        }
    }

    #[test]
    fn the_cutting_table_shows_each_layers_sheets_and_bounds() {
        let figures = crate::stage::material::LayerUse {
            sheets: 4,
            pieces: 20,
            face_area: 0.68 * 1000.0,
            printable_area: 1000.0,
            area_bound: 1,
            area_bound_60: 2,
            fill_median: 0.25,
        };
        let summary = SheetsSummary {
            sheets: vec![super::super::SheetLine {
                id: "S1".into(),
                layer: Layer::A,
                estimate: super::super::cutting::Estimate::default(),
                printable_density: 0.29,
            }],
            utilisation: 0.16,
            layers: [figures, crate::stage::material::LayerUse::default()],
        };
        let (nodes, _) = cutting_table(&summary, 0.0);
        let drawn = |text: &str| {
            let want = text_path(text, STEP_HEIGHT, DVec2::ZERO);
            let Node::Path(want) = want else { unreachable!() };
            nodes.iter().any(|n| match n {
                Node::Path(p) => {
                    p.lines.len() == want.lines.len()
                        && p.lines.iter().zip(&want.lines).all(|(a, b)| {
                            let d = a.points[0] - b.points[0];
                            a.points
                                .iter()
                                .zip(&b.points)
                                .all(|(p, q)| (*p - *q - d).length() < 1e-9)
                        })
                }
                Node::Group(_) => false,
            })
        };
        for cell in ["17 %", "0.25", "20", "29 %", "AREA BOUND", "AT 60 %", "FILL MEDIAN"] {
            assert!(drawn(cell), "{cell}");
        }
    }

    #[test]
    fn wrap_keeps_lines_short_and_indents_continuations() {
        let lines = wrap("12. B2, layer B - glue onto A1, A2, A3, A4, A5", 20);
        assert!(lines.len() > 1);
        assert!(lines.iter().all(|l| l.chars().count() <= 20), "{lines:?}");
        assert!(lines[1..].iter().all(|l| l.starts_with("    ")));
        assert_eq!(
            lines.join(" ").split_whitespace().collect::<Vec<_>>().join(" "),
            "12. B2, layer B - glue onto A1, A2, A3, A4, A5"
        );
        let long = wrap(&"X".repeat(50), 20);
        assert!(long.iter().all(|l| l.chars().count() <= 20), "{long:?}");
        assert_eq!(long.concat().replace(' ', ""), "X".repeat(50));
    }

    #[test]
    fn columns_balance_and_keep_entries_whole() {
        assert_eq!(columns(&[1, 1, 1, 1], 4), vec![(0, 0), (1, 0), (2, 0), (3, 0)]);
        assert_eq!(
            columns(&[1; 8], 4),
            vec![(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1), (3, 0), (3, 1)]
        );
        let placed = columns(&[2, 1, 2, 1, 2, 1, 3], 4);
        assert!(placed.iter().all(|&(c, _)| c < 4));
        assert_eq!(columns(&[], 4), vec![]);
    }

    #[test]
    fn assembly_pdf_is_deterministic_and_loads() {
        let plan = plan(four_steps(), vec![[v(0.0, 0.0), v(40.0, 0.0)]]);
        let first = super::super::assembly_pdf(&plan);
        assert_eq!(super::super::assembly_pdf(&plan), first);
        let document = lopdf::Document::load_mem(&first).unwrap();
        assert_eq!(document.get_pages().len(), 1);
    }
}

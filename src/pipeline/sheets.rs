//! The sheets' drawings through the cache: each sheet's drawing is keyed by the sheet's own
//! content, so a nesting that moved some pieces draws only their sheets again; the list of
//! those keys is itself cached under the nesting's hash, so an unchanged nesting need not
//! serialise its sheets to find them.

use std::time::Instant;

use rayon::prelude::*;

use super::{OutputFile, status};
use crate::cache::{Cache, Key, KeyBuilder, StageKey};
use crate::manifest::Project;
use crate::output::StageRun;
use crate::stage::nest::{Nesting, Sheet};
use crate::stage::render::{self, Lettering, SheetOptions, cutting::Estimate};

/// One sheet drawn: its files, whether its drawing came from the cache, and its cutting
/// estimate.
pub(super) struct RenderedSheet {
    /// SVG, PDF and (when asked for) DXF.
    pub files: Vec<OutputFile>,
    /// Whether the drawing was read from the cache.
    pub cached: bool,
    /// Its cutting estimate.
    pub estimate: Estimate,
}

/// Every sheet drawn, in order, and the stage's record.
pub(super) struct RenderedSheets {
    pub sheets: Vec<RenderedSheet>,
    pub run: StageRun,
}

/// Draws every sheet of `nesting` (whose content hash is `nesting_hash`), each piece with its
/// lettering from `letters`, reading and storing drawings in `cache`.
pub(super) fn render(
    project: &Project,
    nesting: (&Nesting, Key),
    letters: &[Vec<Lettering>],
    cache: &Cache,
) -> RenderedSheets {
    let begun = Instant::now();
    let (nesting, nesting_hash) = nesting;
    let sheets_key = key(project, nesting_hash);
    let known_keys =
        cache.get::<Vec<Key>>(sheets_key.key()).filter(|k| k.len() == nesting.sheets.len());
    let (sheets, keys): (Vec<RenderedSheet>, Vec<Key>) = nesting
        .sheets
        .par_iter()
        .zip(letters)
        .enumerate()
        .map(|(k, (sheet, letters))| {
            let options = options(project, sheet);
            let key = match &known_keys {
                Some(keys) => keys[k],
                None if !cache.is_enabled() => Key::NONE,
                // Everything the drawing reads besides the letters, which follow from the
                // sheet and `[tags]`: the key and the drawing cannot disagree.
                None => {
                    KeyBuilder::new("sheet", render::VERSION).serialized(&(sheet, options)).finish()
                }
            };
            (draw(sheet, letters, &options, cache, key), key)
        })
        .unzip();
    let elapsed = begun.elapsed();
    if known_keys.is_none() {
        cache.put(sheets_key.key(), &keys);
    }
    let all_cached = sheets.iter().all(|s| s.cached);
    let built = sheets.iter().filter(|s| !s.cached).count();
    let mut because = cache.explain("sheets", &sheets_key, !all_cached);
    if built > 0 && cache.is_enabled() {
        because.push(format!("{built} of {} sheets drawn again", sheets.len()));
    }
    let run = StageRun::new(None, "sheets", status(all_cached), elapsed).because(because);
    RenderedSheets { sheets, run }
}

/// The key of the list of the sheets' keys: the nesting and every option a drawing reads.
fn key(project: &Project, nesting_hash: Key) -> StageKey {
    StageKey::new("sheets", render::VERSION)
        .input("nesting", nesting_hash)
        .option("[cutter]", &project.cutter)
        .option("[tags]", &project.tags)
        .option("[output]", &project.output)
        .option("[bridges]", &project.bridges)
        .option("[paper.a] and [paper.b]", &project.materials)
}

/// What the drawing of `sheet` reads from the project.
fn options<'p>(project: &'p Project, sheet: &Sheet) -> SheetOptions<'p> {
    SheetOptions {
        cutter: &project.cutter,
        tags: &project.tags,
        bridges: &project.bridges,
        material: &project.materials[sheet.layer.index()],
        output: &project.output,
    }
}

/// One sheet's drawing, from the cache under `key` or drawn and stored, as its output files.
fn draw(
    sheet: &Sheet,
    letters: &[Lettering],
    options: &SheetOptions<'_>,
    cache: &Cache,
    key: Key,
) -> RenderedSheet {
    let (drawing, cached) = match cache.get::<render::Drawing>(key) {
        Some(drawing) => (drawing, true),
        None => {
            let drawing = render::sheet(sheet, letters, options);
            cache.put(key, &drawing);
            (drawing, false)
        }
    };
    let mut files = vec![
        OutputFile { path: sheet.svg_path().into(), bytes: drawing.svg.into_bytes() },
        OutputFile { path: sheet.pdf_path().into(), bytes: drawing.pdf },
    ];
    files.extend(
        drawing
            .dxf
            .map(|dxf| OutputFile { path: sheet.dxf_path().into(), bytes: dxf.into_bytes() }),
    );
    RenderedSheet { files, cached, estimate: drawing.estimate }
}

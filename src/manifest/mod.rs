//! The manifest (`twofold.toml`) in two layers: [`raw`] is what serde reads (and what the JSON
//! schema is generated from); [`resolve()`] validates it into a [`Project`] with defaults applied,
//! paths absolute and units in millimetres. Stage code never sees TOML.

mod check;
pub mod cutter;
mod keys;
pub mod raw;
pub mod resolve;

use std::path::PathBuf;

pub use resolve::{load_manifest, load_manifest_with, resolve};

pub use crate::stage::assembly::Order as AssemblyOrder;
pub use crate::stage::nest::{Packer as NestPacker, Strategy as NestStrategy};
pub use crate::stage::openings::OpeningOptions as Openings;
pub use crate::stage::render::Bridges;
pub use crate::stage::sides::SideUp;
pub use crate::stage::strips::{
    Algorithm as StripAlgorithm, Direction, Economy, Shape as StripShape,
};

/// The manifest's file name, looked for when a command is given a folder or nothing.
pub const FILE_NAME: &str = "twofold.toml";

/// A validated project: everything a build needs, nothing left to default.
#[derive(Clone, Debug, PartialEq)]
pub struct Project {
    /// The manifest file as the user named it (for messages).
    pub manifest_path: PathBuf,
    /// `[project] name`.
    pub name: String,
    /// Where outputs go (absolute, or relative to the working directory when the manifest path
    /// was relative).
    pub out_dir: PathBuf,
    /// `[paper]`.
    pub paper: Paper,
    /// `[cutter]`, resolved to a full profile.
    pub cutter: CutterProfile,
    /// `[tags]`.
    pub tags: Tags,
    /// `[bridges]` ([`Bridges::NONE`] when absent).
    pub bridges: Bridges,
    /// `[openings]` (`None` when absent: no openings).
    pub openings: Option<Openings>,
    /// `[paper.a]` and `[paper.b]`: the card of layer A and of layer B.
    pub materials: [Material; 2],
    /// `[nesting]`.
    pub nesting: NestStrategy,
    /// `[assembly] order`.
    pub assembly: AssemblyOrder,
    /// `[[model]]` entries in manifest order; names are unique.
    pub models: Vec<ModelSpec>,
    /// `[output]`.
    pub output: Output,
}

/// Paper and sheet settings, millimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct Paper {
    /// Paper thickness.
    pub thickness: f64,
    /// Distance between the two layers' surfaces (defaults to the thickness; 0 turns the
    /// thickness compensation off).
    pub compensation: f64,
    /// Sheet size, width × height (landscape for the named sizes).
    pub sheet: SheetSize,
    /// Free band at each sheet edge.
    pub margin: f64,
    /// Minimum distance between pieces.
    pub spacing: f64,
    /// Which side of each layer faces up on the cutter.
    pub side_up: SideUp,
}

/// The card one layer is cut from (`[paper.a]`, `[paper.b]`).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// What it is, in words (`"black 300 g card"`).
    pub name: String,
    /// What it looks like, `#rrggbb` in lower case.
    pub color: String,
}

impl Material {
    /// The default card of either layer: white card.
    pub fn default_card() -> Material {
        Material { name: "white card".to_owned(), color: "#ffffff".to_owned() }
    }
}

/// A sheet's size.
#[derive(Clone, Debug, PartialEq)]
pub struct SheetSize {
    /// Width in mm (x, to the right).
    pub width: f64,
    /// Height in mm (y, downwards on the sheet).
    pub height: f64,
    /// The name it was given (`"A3"`), if any.
    pub name: Option<String>,
}

/// How the cutter is told what to do with each line: a built-in or custom profile
/// (`manifest::cutter`) with the manifest's `[cutter]` keys over it. docs/cutters.md describes
/// every field.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CutterProfile {
    /// Profile name (`laser`, `epilog`, `drag-knife`, `print`, or a custom file's).
    pub name: String,
    /// One line saying what it is for.
    pub description: String,
    /// What kind of machine (how perforations are drawn).
    pub machine: Machine,
    /// Bed or mat size `[width, height]`, mm: the sheet when `[paper] sheet` is not given.
    pub bed: Option<[f64; 2]>,
    /// How folds are made.
    pub folds: FoldMethod,
    /// Folds flatter than this (degrees) are not drawn.
    pub flat_fold: f64,
    /// Width the beam or blade removes, mm. Recorded only: outlines are not offset.
    pub kerf: f64,
    /// Seconds per separate path added to the time estimate.
    pub overhead: f64,
    /// Through-cuts (strip outlines).
    pub cut: Operation,
    /// Scored folds.
    pub score: FoldOperation,
    /// Perforated folds.
    pub perforate: FoldOperation,
    /// Perforation lengths.
    pub perforation: Perforation,
    /// Engraved (or pen-drawn) tags; `None`: no tags on the strips.
    pub engrave: Option<Operation>,
}

/// What kind of machine a profile is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Machine {
    /// A laser: perforations are solid lines in their own colour (its software perforates).
    Laser,
    /// A drag knife or plotter: perforations are drawn as separate dashes.
    Knife,
    /// A printer: sheets cut and folded by hand.
    Printer,
}

impl Machine {
    /// Every kind, in documentation order.
    pub const ALL: [Machine; 3] = [Machine::Laser, Machine::Knife, Machine::Printer];

    /// Its name in a profile (`machine = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            Machine::Laser => "laser",
            Machine::Knife => "knife",
            Machine::Printer => "printer",
        }
    }
}

/// How folds are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum FoldMethod {
    /// A shallow line that does not go through.
    Score,
    /// A line of short cuts.
    Perforate,
}

impl FoldMethod {
    /// Both methods, in documentation order.
    pub const ALL: [FoldMethod; 2] = [FoldMethod::Score, FoldMethod::Perforate];

    /// Its name in a profile (`folds = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            FoldMethod::Score => "score",
            FoldMethod::Perforate => "perforate",
        }
    }
}

/// One operation: its lines' colour, layer, width and speed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Operation {
    /// `#rrggbb`.
    pub color: String,
    /// Layer name.
    pub layer: String,
    /// Stroke width, mm.
    pub width: f64,
    /// Speed, mm/s.
    pub speed: f64,
}

/// A fold operation: the two kinds of fold drawn apart, one width and speed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FoldOperation {
    /// Valley folds.
    pub valley: FoldStyle,
    /// Mountain folds.
    pub mountain: FoldStyle,
    /// Stroke width, mm.
    pub width: f64,
    /// Speed, mm/s.
    pub speed: f64,
}

/// How one kind of fold is drawn.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FoldStyle {
    /// `#rrggbb`.
    pub color: String,
    /// Layer name.
    pub layer: String,
    /// Dash pattern for printed sheets (mm, on/off pairs); empty: solid.
    pub dash: Vec<f64>,
}

/// Lengths of a perforation's cuts and gaps, mm.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Perforation {
    /// Each cut.
    pub cut: f64,
    /// Each gap between cuts (a fold starts and ends with one).
    pub gap: f64,
}

/// Identification tags on the strips.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Tags {
    /// Whether and how tags are made.
    pub style: TagStyle,
    /// Largest letter height in mm (smaller where the face is small).
    pub size: f64,
    /// Whether mating marks are drawn where two strips of a layer meet.
    pub marks: bool,
    /// Largest letter height of mating marks, mm.
    pub mark_size: f64,
}

/// `[tags] style`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum TagStyle {
    /// Tags engraved (laser) or drawn (pen) on the strips.
    Engrave,
    /// No tags on the strips (the assembly sheet still names them).
    None,
}

impl TagStyle {
    /// Both styles, in documentation order.
    pub const ALL: [TagStyle; 2] = [TagStyle::Engrave, TagStyle::None];

    /// Its name in the manifest (`style = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            TagStyle::Engrave => "engrave",
            TagStyle::None => "none",
        }
    }
}

/// Supported mesh file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum MeshFormat {
    /// Wavefront OBJ.
    Obj,
    /// STL, ASCII or binary.
    Stl,
    /// glTF 2.0, JSON (`.gltf`) or binary (`.glb`).
    Gltf,
    /// Stanford PLY, ASCII or binary (either byte order).
    Ply,
    /// Object File Format (`OFF`, ASCII).
    Off,
}

impl MeshFormat {
    /// Every format, in documentation order.
    pub const ALL: [MeshFormat; 5] =
        [MeshFormat::Obj, MeshFormat::Stl, MeshFormat::Gltf, MeshFormat::Ply, MeshFormat::Off];

    /// Its name in the manifest (`format = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Obj => "obj",
            MeshFormat::Stl => "stl",
            MeshFormat::Gltf => "gltf",
            MeshFormat::Ply => "ply",
            MeshFormat::Off => "off",
        }
    }

    /// The format a file extension (lower case, without the dot) names.
    pub fn of_extension(extension: &str) -> Option<MeshFormat> {
        match extension {
            "obj" => Some(MeshFormat::Obj),
            "stl" => Some(MeshFormat::Stl),
            "gltf" | "glb" => Some(MeshFormat::Gltf),
            "ply" => Some(MeshFormat::Ply),
            "off" => Some(MeshFormat::Off),
            _ => None,
        }
    }
}

/// `[[model]] repair`: what `load` does with a mesh a paper model can be made of only after
/// changes (faces out of plane, edges shared by three faces, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum RepairMode {
    /// Repair it, count every change in `report.json` and warn once per kind.
    Auto,
    /// Refuse it with the error that names the first problem.
    Strict,
}

impl RepairMode {
    /// Both modes, in documentation order.
    pub const ALL: [RepairMode; 2] = [RepairMode::Auto, RepairMode::Strict];

    /// Its name in the manifest.
    pub fn name(self) -> &'static str {
        match self {
            RepairMode::Auto => "auto",
            RepairMode::Strict => "strict",
        }
    }
}

/// How `load` treats one model's mesh: `[[model]] repair` and `min_part_faces`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct RepairOptions {
    /// Repair or refuse.
    pub mode: RepairMode,
    /// Loose parts with fewer faces are dropped (under `Auto`).
    pub min_part_faces: u32,
}

impl RepairOptions {
    /// The default of `min_part_faces`: a stray triangle or a stray pair of triangles goes,
    /// the smallest closed part (a tetrahedron, 4 faces) and anything with a face more stays.
    pub const DEFAULT_MIN_PART_FACES: u32 = 3;
    /// The largest `min_part_faces` the manifest accepts.
    pub const MAX_MIN_PART_FACES: u32 = 1_000_000;
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions { mode: RepairMode::Auto, min_part_faces: Self::DEFAULT_MIN_PART_FACES }
    }
}

/// One `[[model]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    /// Unique name; prefixes nothing in strip ids (ids are unique per model).
    pub name: String,
    /// The mesh file, resolved against the manifest's directory.
    pub mesh: PathBuf,
    /// The mesh file for messages: the manifest's directory as the user named it, joined with
    /// the path written in the manifest (so it reads the way the user invoked twofold).
    pub mesh_display: PathBuf,
    /// File format (from the extension unless given).
    pub format: MeshFormat,
    /// Mesh units to millimetres.
    pub scale: f64,
    /// Face whose vertices seed the orange peel on closed parts (default: each part's first face).
    pub seed_face: Option<FaceChoice>,
    /// How its faces are grouped into strips.
    pub strips: StripChoice,
    /// How its mesh is repaired on loading.
    pub repair: RepairOptions,
}

/// `[strips]` for one model (its own keys over the project's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StripChoice {
    /// `algorithm`.
    pub algorithm: StripAlgorithm,
    /// `shape`.
    pub shape: StripShape,
    /// `direction`.
    pub direction: Direction,
    /// `economy` (`[strips]` only: sheets are shared by the models).
    pub economy: Economy,
}

impl Default for StripChoice {
    fn default() -> Self {
        StripChoice {
            algorithm: StripAlgorithm::Auto,
            shape: StripShape::Chain,
            direction: Direction::U,
            economy: Economy::Balanced,
        }
    }
}

/// A face the manifest names, and where: the mesh is only read later, so an index past its
/// faces is reported then, pointing back here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FaceChoice {
    /// Face index, from 0.
    pub face: u32,
    /// Where the manifest says so.
    pub location: crate::diagnostic::Location,
}

// ---------------------------------------------------------------------------------------------
// `[output]`: which files each sheet gets.

/// `[output]`, resolved.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Output {
    /// `formats`: each at most once, in [`OutputFormat::ALL`] order. SVG and PDF are written
    /// whatever the list says (the layout, the verifier and `check` read them); `dxf` adds a DXF
    /// file per sheet, `glb` the 3D `preview.glb`.
    pub formats: Vec<OutputFormat>,
}

impl Output {
    /// The default, `formats = ["svg", "pdf"]`.
    pub fn svg_and_pdf() -> Output {
        Output { formats: vec![OutputFormat::Svg, OutputFormat::Pdf] }
    }

    /// Whether `format` was asked for.
    pub fn has(&self, format: OutputFormat) -> bool {
        self.formats.contains(&format)
    }

    /// Asks for `format` too, keeping the list in [`OutputFormat::ALL`] order.
    pub fn add(&mut self, format: OutputFormat) {
        if !self.has(format) {
            self.formats.push(format);
            self.formats.sort();
        }
    }
}

/// A sheet file format, `[output] formats`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub enum OutputFormat {
    /// `sheets/S1-A.svg`, Inkscape layers per operation.
    Svg,
    /// `sheets/S1-A.pdf`, optional content groups per operation.
    Pdf,
    /// `sheets/S1-A.dxf`: DXF R12, millimetres, one layer per operation.
    Dxf,
    /// `preview.glb`: both layers of every model in 3D, one node per strip.
    Glb,
}

impl OutputFormat {
    /// Every format, in manifest-documentation order.
    pub const ALL: [OutputFormat; 4] =
        [OutputFormat::Svg, OutputFormat::Pdf, OutputFormat::Dxf, OutputFormat::Glb];

    /// Its name in the manifest.
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::Svg => "svg",
            OutputFormat::Pdf => "pdf",
            OutputFormat::Dxf => "dxf",
            OutputFormat::Glb => "glb",
        }
    }
}

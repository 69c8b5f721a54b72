//! The machine-readable outputs: `layout.json` (the contract checked by
//! `verify_layout.py` and by [`crate::verify`]) and `report.json`, as serde types with their
//! own file format, separate from the stage types they are built from.
//!
//! Numbers are rounded to 1e-6 mm (a nanometre) before they are written, so the files are the
//! same on every machine and free of float noise like `0.30000000000000004`.

use serde::{Deserialize, Serialize, Serializer};

/// A number written with at most six decimals: millimetres, milliseconds and ratios alike, so
/// every figure in the files is free of float noise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(transparent)]
pub struct Rounded(pub f64);

impl Serialize for Rounded {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_f64(round6(self.0))
    }
}

/// Rounds to six decimals; no negative zero.
pub fn round6(x: f64) -> f64 {
    let r = (x * 1e6).round() / 1e6;
    if r == 0.0 { 0.0 } else { r }
}

/// Bump when `layout.json` changes for the same inputs (it keys the cached layout).
pub const LAYOUT_VERSION: u32 = 3;

/// `layout.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// Always `"twofold-layout"`.
    pub format: String,
    /// Format version, 1.
    pub version: u32,
    /// Always `"mm"`.
    pub units: String,
    /// Per model.
    pub models: Vec<LayoutModel>,
    /// Every sheet.
    pub sheets: Vec<LayoutSheet>,
}

/// A model in `layout.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutModel {
    /// Model name.
    pub name: String,
    /// Distance between the layers' surfaces, mm.
    pub compensation: Rounded,
    /// Welded mesh vertices, mm.
    pub vertices: Vec<[Rounded; 3]>,
    /// Faces as vertex index lists.
    pub faces: Vec<Vec<u32>>,
    /// Layers A and B.
    pub layers: LayoutLayers,
    /// Face pairs folded in neither layer.
    pub unconnected: Vec<[u32; 2]>,
}

/// Both layers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutLayers {
    /// Layer A.
    #[serde(rename = "A")]
    pub a: LayoutLayer,
    /// Layer B.
    #[serde(rename = "B")]
    pub b: LayoutLayer,
}

/// One layer: its offset mesh and strips.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutLayer {
    /// Offset mesh vertices (same indices as the model's).
    pub vertices: Vec<[Rounded; 3]>,
    /// Strips.
    pub strips: Vec<LayoutStrip>,
}

/// A strip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutStrip {
    /// Id, unique within the model (`A1`).
    pub id: String,
    /// Faces, sorted.
    pub faces: Vec<u32>,
    /// Folds as face pairs.
    pub folds: Vec<[u32; 2]>,
}

/// A sheet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutSheet {
    /// `S1`.
    pub id: String,
    /// `"A"` or `"B"`.
    pub layer: String,
    /// Width, mm.
    pub width: Rounded,
    /// Height, mm.
    pub height: Rounded,
    /// Margin, mm.
    pub margin: Rounded,
    /// SVG file, relative to the output directory.
    pub svg: String,
    /// PDF file, relative to the output directory.
    pub pdf: String,
    /// DXF file, relative to the output directory, when `[output] formats` has `"dxf"` (left
    /// out otherwise, so layouts without DXF read as before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dxf: Option<String>,
    /// The card the sheet is cut from (`[paper.a]` or `[paper.b]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<LayoutMaterial>,
    /// Pieces.
    pub pieces: Vec<LayoutPiece>,
}

/// The card of a sheet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutMaterial {
    /// What it is, in words.
    pub name: String,
    /// What it looks like, `#rrggbb`.
    pub color: String,
}

impl From<&crate::manifest::Material> for LayoutMaterial {
    fn from(m: &crate::manifest::Material) -> Self {
        LayoutMaterial { name: m.name.clone(), color: m.color.clone() }
    }
}

/// A placed strip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutPiece {
    /// Model name.
    pub model: String,
    /// Strip id.
    pub strip: String,
    /// Placed faces.
    pub placed: Vec<LayoutFace>,
    /// Its engraved tag, if it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tag: Option<LayoutText>,
    /// Its engraved mating marks, each naming the strip across the edge it lies beside.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub marks: Vec<LayoutText>,
}

/// A line of engraved text on a piece (a tag or a mating mark): its box is `height` × `width`
/// mm, centred at `position`, its baseline along `direction`; sheet mm, y down.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutText {
    /// The mesh face it lies in.
    pub face: u32,
    /// What it says.
    pub text: String,
    /// Centre of its box.
    pub position: [Rounded; 2],
    /// Unit direction of its baseline, reading left to right.
    pub direction: [Rounded; 2],
    /// Letter height.
    pub height: Rounded,
    /// Width of its box.
    pub width: Rounded,
}

/// A placed face: one point per face vertex, in the face's vertex order; sheet mm, y down.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayoutFace {
    /// Face index.
    pub face: u32,
    /// Points.
    pub points: Vec<[Rounded; 2]>,
    /// Holes cut out of the face (`[openings]`), each a polygon in the same coordinates;
    /// absent when it has none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub openings: Vec<Vec<[Rounded; 2]>>,
}

/// Bump when `report.json` changes its format (fields added, removed or redefined); the
/// report's `version`. 2: `build.material_use`, `models[].pieces`, each sheet's
/// `printable_density`. 3: `models[].assembly`.
pub const REPORT_VERSION: u32 = 3;

/// `report.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Always `"twofold-report"`.
    pub format: String,
    /// Format version, [`REPORT_VERSION`].
    pub version: u32,
    /// Project name.
    pub project: String,
    /// Per model.
    pub models: Vec<ModelReport>,
    /// Whole build.
    pub build: BuildReport,
    /// Warnings, as text.
    pub warnings: Vec<String>,
    /// Every stage run, in order, built or read from the cache, with its time. The only part
    /// of the report that differs between builds of the same inputs.
    pub stages: Vec<StageRun>,
}

/// How a stage's result was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StageStatus {
    /// Run.
    Built,
    /// Read from the stage cache.
    Cached,
}

/// One stage run of a build.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageRun {
    /// The model, for per-model stages.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// The stage (`load`, `dual`, `strips`, `offset`, `unfold`, `nest`, `render`).
    pub stage: String,
    /// Built or cached.
    pub status: StageStatus,
    /// Wall time, ms.
    pub ms: Rounded,
    /// For a built stage, what changed since it last ran with this cache (the parts of its
    /// key: an option such as `[paper] thickness`, or an upstream result such as `mesh`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub because: Vec<String>,
}

impl StageRun {
    /// A run that took `elapsed`.
    pub fn new(
        model: Option<&str>,
        stage: &str,
        status: StageStatus,
        elapsed: std::time::Duration,
    ) -> Self {
        let ms = (elapsed.as_secs_f64() * 1e3 * 1e3).round() / 1e3;
        StageRun {
            model: model.map(str::to_owned),
            stage: stage.to_owned(),
            status,
            ms: Rounded(ms),
            because: Vec::new(),
        }
    }

    /// The run, with the reasons it was built.
    pub fn because(mut self, reasons: Vec<String>) -> Self {
        self.because = reasons;
        self
    }
}

/// Per-model figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelReport {
    /// Model name.
    pub name: String,
    /// Faces.
    pub faces: usize,
    /// Welded vertices.
    pub vertices: usize,
    /// Connections (interior edges, dual-graph edges).
    pub connections: usize,
    /// Mean edge length, mm.
    pub average_edge_length: Rounded,
    /// Paper thickness over mean edge length (the paper's 0.01 rule of thumb, 3.3).
    pub thickness_ratio: Rounded,
    /// Strips per layer.
    pub strips: PerLayer<usize>,
    /// Faces in the longest strip per layer.
    pub longest_strip: PerLayer<usize>,
    /// Connections folded in neither layer.
    pub unconnected: usize,
    /// Share of connections folded in at least one layer.
    pub coverage: Rounded,
    /// Share of strips that are chains (no branches).
    pub chains: Rounded,
    /// The strip selection algorithm that made the strips.
    pub algorithm: String,
    /// Every algorithm the selection tried (`auto` tries several), with its figures before
    /// the unfold stage's cuts; the one used is among them.
    pub algorithms_tried: Vec<TrialReport>,
    /// The fewest connections any two layers of strips can leave unfolded on this mesh,
    /// geometry aside: 0 on triangle meshes, 2 on a cube of six quads (Figure 7); what
    /// `unconnected` is measured against.
    pub unconnected_optimum: usize,
    /// Whether `unconnected_optimum` is proven (a theorem for triangle meshes, the exact union
    /// of two forests otherwise); when `false` it is a counting bound, perhaps below the optimum.
    pub unconnected_optimum_proven: bool,
    /// Every strip as cut: its sheet and the figures of its shape, per layer, in the order of
    /// the strips' ids (see [`crate::stage::material`]).
    pub pieces: PerLayer<Vec<PieceReport>>,
    /// What loading repaired in the mesh (`[[model]] repair`); all 0 for a mesh taken as it was.
    pub repairs: RepairReport,
    /// The assembly order, as the assembly sheet gives it.
    #[serde(default)]
    pub assembly: AssemblyReport,
}

/// One model's assembly order (`models[].assembly`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AssemblyReport {
    /// `"zigzag"` or `"pairs"` (`[assembly] order`).
    pub order: String,
    /// The steps in order.
    pub steps: Vec<StepReport>,
}

/// One assembly step: what it places and what that is glued onto.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    /// The strip it places, or in `pairs` order the A and B strips of a pair made first.
    pub strips: Vec<StepStrip>,
    /// The names of the pieces placed before that it is face-glued to (tag texts; a pair is
    /// `A3+B2`), in the order they were placed; empty for the first step of a part.
    pub onto: Vec<String>,
}

/// A strip in an assembly step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepStrip {
    /// Its layer, `"A"` or `"B"`.
    pub layer: String,
    /// Its id (`A7`), as in `pieces` and `layout.json`.
    pub strip: String,
    /// Its tag text, as on its sheet.
    pub tag: String,
}

impl AssemblyReport {
    /// The report of one model's plan; `labels` are its strips' tag texts per layer, which
    /// the plan names them by.
    pub fn of(
        model: &crate::stage::assembly::ModelAssembly,
        order: &str,
        labels: &[Vec<String>; 2],
    ) -> Self {
        let steps = model
            .steps
            .iter()
            .map(|step| StepReport {
                strips: step
                    .piece
                    .strips()
                    .into_iter()
                    .map(|s| {
                        let k = labels[s.layer.index()].iter().position(|l| *l == s.label);
                        StepStrip {
                            layer: s.layer.letter().to_string(),
                            strip: k.map(|k| s.layer.strip_id(k)).unwrap_or_default(),
                            tag: s.label.clone(),
                        }
                    })
                    .collect(),
                onto: step.onto.clone(),
            })
            .collect();
        AssemblyReport { order: order.into(), steps }
    }
}

/// The repair step's counts for one model (`stage::load::Repairs`, as the report writes them).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RepairReport {
    /// Faces out of their plane beyond the tolerance, split into triangles.
    pub non_planar_faces_split: usize,
    /// Faces flat on the mesh but not in a layer after thickness compensation, split.
    pub offset_faces_split: usize,
    /// Concave faces split into triangles.
    pub concave_faces_split: usize,
    /// Faces running round a hole along a bridge edge, split into triangles.
    pub bridged_faces_split: usize,
    /// Flat faces of four or more corners split into triangles so that strips fold every edge.
    pub polygons_split_for_strips: usize,
    /// Triangles the split faces became.
    pub triangles_from_splits: usize,
    /// Faces with fewer than three distinct corners, dropped.
    pub collapsed_faces_dropped: usize,
    /// Faces of zero area, dropped.
    pub zero_area_faces_dropped: usize,
    /// Faces repeating an earlier face, dropped.
    pub duplicate_faces_dropped: usize,
    /// Edges shared by three or more faces, cut apart.
    pub non_manifold_edges_cut: usize,
    /// Faces cut loose at those edges.
    pub faces_cut_loose: usize,
    /// Bow-tie vertices split.
    pub bow_tie_vertices_split: usize,
    /// Vertex copies made by cutting edges and splitting bow-ties.
    pub vertices_added: usize,
    /// Loose parts smaller than `min_part_faces`, dropped.
    pub small_parts_dropped: usize,
    /// The faces of those parts.
    pub small_part_faces_dropped: usize,
    /// Faces re-oriented to match their neighbours.
    pub faces_reoriented: usize,
    /// Closed parts turned so that their faces point outwards.
    pub parts_turned_outwards: usize,
}

impl RepairReport {
    /// The report of one model's repairs.
    pub fn new(r: &crate::stage::load::Repairs) -> Self {
        RepairReport {
            non_planar_faces_split: r.non_planar_faces_split,
            offset_faces_split: r.offset_faces_split,
            concave_faces_split: r.concave_faces_split,
            bridged_faces_split: r.bridged_faces_split,
            polygons_split_for_strips: r.polygons_split_for_strips,
            triangles_from_splits: r.triangles_from_splits,
            collapsed_faces_dropped: r.collapsed_faces_dropped,
            zero_area_faces_dropped: r.zero_area_faces_dropped,
            duplicate_faces_dropped: r.duplicate_faces_dropped,
            non_manifold_edges_cut: r.non_manifold_edges_cut,
            faces_cut_loose: r.faces_cut_loose,
            bow_tie_vertices_split: r.bow_tie_vertices_split,
            vertices_added: r.vertices_added,
            small_parts_dropped: r.small_parts_dropped,
            small_part_faces_dropped: r.small_part_faces_dropped,
            faces_reoriented: r.faces_reoriented,
            parts_turned_outwards: r.parts_turned_outwards,
        }
    }
}

/// One strip as cut (`models[].pieces`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PieceReport {
    /// The strip's id (`A7`).
    pub strip: String,
    /// The sheet it is on (`S2`).
    pub sheet: String,
    /// Faces.
    pub faces: usize,
    /// Face area, mm².
    pub area: Rounded,
    /// Long side of its smallest bounding rectangle (at any angle), mm.
    pub length: Rounded,
    /// Short side of that rectangle, mm.
    pub width: Rounded,
    /// Face area over that rectangle's area: 1 for a rectangle, about 0.85 for a straight
    /// zigzag band of triangles, low for a curled strip.
    pub fill: Rounded,
    /// Total turning of its unfolded centreline (the midpoints of its folds along its longest
    /// path), degrees: the sum of the absolute angles between consecutive segments; 0 for a
    /// straight band.
    pub turning: Rounded,
}

impl PieceReport {
    /// The report of one piece of `layer`.
    pub fn of(layer: crate::stage::Layer, piece: &crate::stage::material::PieceShape) -> Self {
        PieceReport {
            strip: layer.strip_id(piece.strip),
            sheet: format!("S{}", piece.sheet),
            faces: piece.faces,
            area: Rounded(piece.area),
            length: Rounded(piece.length),
            width: Rounded(piece.width),
            fill: Rounded(piece.fill),
            turning: Rounded(piece.turning),
        }
    }
}

/// Material figures of a build (`build.material_use`): per layer, over every model, and in all.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialUseReport {
    /// Layer A.
    #[serde(rename = "A")]
    pub a: LayerUseReport,
    /// Layer B.
    #[serde(rename = "B")]
    pub b: LayerUseReport,
    /// Both layers.
    pub total: MaterialTotalReport,
}

/// One layer's material figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LayerUseReport {
    /// Sheets used.
    pub sheets: usize,
    /// `ceil(face_area / printable_area)`: no layout can use fewer sheets.
    pub area_bound: usize,
    /// `ceil(face_area / (0.6 × printable_area))`: the sheets of a nest at 60 % printable
    /// density.
    pub area_bound_60: usize,
    /// Face area of the layer's pieces as placed (openings not taken off), mm².
    pub face_area: Rounded,
    /// One sheet's area inside the margins, mm².
    pub printable_area: Rounded,
    /// `face_area / printable_area`: the face area in sheets (`area_bound` is its ceiling).
    pub area_in_sheets: Rounded,
    /// Face area over the printable area of the sheets used, `face_area / (sheets ×
    /// printable_area)` (each sheet's own is its `printable_density`).
    pub printable_density: Rounded,
    /// Median fill of the layer's pieces.
    pub fill_median: Rounded,
    /// Pieces (strips) of the layer.
    pub pieces: usize,
}

/// Material figures of both layers together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialTotalReport {
    /// Sheets used.
    pub sheets: usize,
    /// The layers' area bounds, added.
    pub area_bound: usize,
    /// The layers' area bounds at 60 %, added.
    pub area_bound_60: usize,
    /// `sheets / area_bound` (1 at the bound).
    pub ratio: Rounded,
    /// `sheets / area_bound_60` (at most 1: as good as a 60 % dense nest).
    pub ratio_60: Rounded,
    /// Median fill of every piece.
    pub fill_median: Rounded,
    /// Pieces.
    pub pieces: usize,
}

impl MaterialUseReport {
    /// The report of a build's material figures.
    pub fn of(figures: &crate::stage::material::MaterialUse) -> Self {
        let layer = |l: &crate::stage::material::LayerUse| LayerUseReport {
            sheets: l.sheets,
            area_bound: l.area_bound,
            area_bound_60: l.area_bound_60,
            face_area: Rounded(l.face_area),
            printable_area: Rounded(l.printable_area),
            area_in_sheets: Rounded(l.area_in_sheets()),
            printable_density: Rounded(l.printable_density()),
            fill_median: Rounded(l.fill_median),
            pieces: l.pieces,
        };
        let [a, b] = &figures.layers;
        let sheets = figures.sheets();
        let over = |bound: usize| Rounded(sheets as f64 / bound.max(1) as f64);
        MaterialUseReport {
            a: layer(a),
            b: layer(b),
            total: MaterialTotalReport {
                sheets,
                area_bound: figures.area_bound(),
                area_bound_60: figures.area_bound_60(),
                ratio: over(figures.area_bound()),
                ratio_60: over(figures.area_bound_60()),
                fill_median: Rounded(figures.fill_median),
                pieces: figures.pieces(),
            },
        }
    }
}

/// One strip selection algorithm tried, and what it gave.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialReport {
    /// The algorithm.
    pub algorithm: String,
    /// Strips per layer.
    pub strips: PerLayer<usize>,
    /// Faces in the longest strip per layer.
    pub longest_strip: PerLayer<usize>,
    /// Connections folded in neither layer.
    pub unconnected: usize,
    /// Share of connections folded in at least one layer.
    pub coverage: Rounded,
    /// Share of strips that are chains.
    pub chains: Rounded,
}

impl TrialReport {
    /// The report of one trial's figures.
    pub fn new(algorithm: &str, figures: &crate::stage::strips::Figures) -> Self {
        TrialReport {
            algorithm: algorithm.to_owned(),
            strips: PerLayer { a: figures.strips[0], b: figures.strips[1] },
            longest_strip: PerLayer { a: figures.longest[0], b: figures.longest[1] },
            unconnected: figures.unconnected,
            coverage: Rounded(figures.coverage),
            chains: Rounded(figures.chains),
        }
    }
}

/// A value per layer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PerLayer<T> {
    /// Layer A.
    #[serde(rename = "A")]
    pub a: T,
    /// Layer B.
    #[serde(rename = "B")]
    pub b: T,
}

/// Whole-build figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BuildReport {
    /// Sheets in all.
    pub sheets: usize,
    /// Sheets per layer.
    pub sheets_per_layer: PerLayer<usize>,
    /// Sheet size, mm.
    pub sheet_size: [Rounded; 2],
    /// Sheets against what the face area needs, per layer and in all, and how well the pieces'
    /// shapes fill their rectangles (see [`crate::stage::material`]).
    pub material_use: MaterialUseReport,
    /// Total length of cut lines, mm.
    pub cut_length: Rounded,
    /// Total length of fold lines, mm.
    pub fold_length: Rounded,
    /// Placed face area over total sheet area, margins included (the card used of the card
    /// bought; `material_use` measures against the printable area inside the margins).
    pub utilisation: Rounded,
    /// How the sheets were nested, and each sheet's figures.
    pub nesting: NestingReport,
    /// Mating marks drawn and left off for want of room.
    #[serde(default)]
    pub marks: MarksReport,
    /// Cutting lengths and estimated times, per sheet and in all.
    pub cutting: CuttingReport,
}

/// Mating marks of a build (`[tags] marks`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MarksReport {
    /// Marks drawn.
    pub placed: usize,
    /// Marks left off: no room beside their edge.
    pub skipped: usize,
}

/// Cutting lengths and times from the cutter profile's speeds, measured from the lines the
/// sheets draw.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CuttingReport {
    /// The cutter profile's name.
    pub profile: String,
    /// All sheets together.
    pub total: CuttingFigures,
    /// Per sheet, in sheet order.
    pub sheets: Vec<SheetCutting>,
}

/// One sheet's cutting figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SheetCutting {
    /// `S1`.
    pub id: String,
    /// Its figures.
    #[serde(flatten)]
    pub figures: CuttingFigures,
}

/// Lengths (mm) per operation, paths, and the estimated time (s).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CuttingFigures {
    /// Cut lines, mm.
    pub cut: Rounded,
    /// Scored folds, mm.
    pub score: Rounded,
    /// Perforated folds, mm (the cuts only, where a knife draws them as dashes).
    pub perforate: Rounded,
    /// Engraved lines, mm.
    pub engrave: Rounded,
    /// Separate paths.
    pub paths: usize,
    /// Estimated time, s (length over speed per operation, plus the profile's overhead per
    /// path).
    pub seconds: Rounded,
}

impl CuttingFigures {
    /// The figures of an estimate.
    pub fn of(estimate: &crate::stage::render::cutting::Estimate) -> Self {
        CuttingFigures {
            cut: Rounded(estimate.cut),
            score: Rounded(estimate.score),
            perforate: Rounded(estimate.perforate),
            engrave: Rounded(estimate.engrave),
            paths: estimate.paths,
            seconds: Rounded(estimate.seconds),
        }
    }
}

/// How the sheets were nested.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NestingReport {
    /// The packer whose sheets each layer got (`"true-shape"`, or `"shelf"` when it asked for
    /// the shelves or when they needed fewer sheets).
    pub packer: PerLayer<String>,
    /// Sheets the shelf packer needs per layer (the floor of the true-shape nester).
    pub shelf_sheets: PerLayer<usize>,
    /// Face area of all sheets over the sum of the areas of each sheet's pieces' joint
    /// axis-aligned bounding box: how tightly the pieces are nested, even where the sheet count
    /// cannot change (not the printable density of `material_use`).
    pub density: Rounded,
    /// Every sheet's figures, in sheet order.
    pub sheets: Vec<SheetReport>,
}

impl NestingReport {
    /// The report of a nesting.
    pub fn new(nesting: &crate::stage::nest::Nesting) -> Self {
        let [a, b] = nesting.packers.map(|p| p.name());
        let [shelf_a, shelf_b] = nesting.shelf_sheets;
        let figures: Vec<(f64, f64)> = nesting
            .sheets
            .iter()
            .map(|sheet| {
                let points = sheet.pieces.iter().flat_map(|p| &p.faces).flat_map(|f| &f.points);
                let used = crate::geom::Bounds::of(points.copied()).size();
                (sheet.face_area(), if sheet.pieces.is_empty() { 0.0 } else { used.x * used.y })
            })
            .collect();
        let ratio = |a: f64, b: f64| Rounded(if b > 0.0 { a / b } else { 0.0 });
        let (area, used) = figures.iter().fold((0.0, 0.0), |(a, u), f| (a + f.0, u + f.1));
        NestingReport {
            packer: PerLayer { a: a.to_owned(), b: b.to_owned() },
            shelf_sheets: PerLayer { a: shelf_a, b: shelf_b },
            density: ratio(area, used),
            sheets: nesting
                .sheets
                .iter()
                .zip(&figures)
                .map(|(sheet, &(area, used))| SheetReport {
                    id: sheet.id(),
                    layer: sheet.layer.letter().into(),
                    pieces: sheet.pieces.len(),
                    material: None,
                    utilisation: ratio(area, sheet.width * sheet.height),
                    density: ratio(area, used),
                    printable_density: Rounded(crate::stage::material::printable_density(sheet)),
                })
                .collect(),
        }
    }
}

/// One sheet's figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SheetReport {
    /// `S1`.
    pub id: String,
    /// `"A"` or `"B"`.
    pub layer: String,
    /// Pieces on it.
    pub pieces: usize,
    /// The card it is cut from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<LayoutMaterial>,
    /// Its pieces' face area over the sheet's area, margins included.
    pub utilisation: Rounded,
    /// Its pieces' face area over the area of their joint axis-aligned bounding box: how tightly
    /// they are nested, whatever the sheet's size (the rest of the sheet is one free offcut).
    pub density: Rounded,
    /// Its pieces' face area over the sheet's printable area (inside the margins): the density
    /// the area bounds of `material_use` speak of.
    pub printable_density: Rounded,
}

/// JSON text of a value: compact for the layout (large), pretty for the report (read by
/// people); always a trailing newline.
pub fn to_json<T: Serialize>(value: &T, pretty: bool) -> String {
    let mut text =
        if pretty { serde_json::to_string_pretty(value) } else { serde_json::to_string(value) }
            .expect("output types serialize");
    text.push('\n');
    text
}

//! Raw manifest types: exactly what serde reads from `twofold.toml`, and the source of the
//! generated JSON schema (`schemas/twofold.schema.json`).
//!
//! Nothing here is validated beyond TOML types; [`super::resolve()`] checks values, applies
//! defaults and builds the [`super::Project`]. Values that resolution checks are wrapped in
//! [`Located`] so its errors can point at the value's line and column. The `///` comments on the
//! fields become the schema's descriptions (shown by editors), so they are written for users.

use std::borrow::Cow;
use std::ops::Range;

use schemars::generate::SchemaSettings;
use schemars::transform::RecursiveTransform;
use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::de::{self, Deserialize, Deserializer, SeqAccess, Visitor};
use serde_json::Value;

/// The top-level keys of a manifest, in schema order (resolution checks them one by one).
pub const TOP_LEVEL_KEYS: [&str; 11] = [
    "project", "paper", "cutter", "tags", "bridges", "openings", "strips", "nesting", "assembly",
    "model", "output",
];

/// A `twofold.toml` manifest: one paper model project.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "twofold.toml")]
pub struct Manifest {
    /// The project: its name and where the cut files go. Required.
    pub project: Project,
    /// The paper: its thickness and the sheet size the pieces are laid out on. Required.
    pub paper: Paper,
    /// The cutting machine the files are made for. Optional; defaults to `profile = "laser"`.
    pub cutter: Option<Cutter>,
    /// Identification tags on the strips. Optional; defaults to engraved tags of 4 mm.
    pub tags: Option<Tags>,
    /// Small uncut gaps along each strip's outline that hold it in the sheet while it is cut.
    /// Optional; default: none.
    pub bridges: Option<Bridges>,
    /// Windows cut out of every large face, the same in both layers. Optional; default: none.
    pub openings: Option<Openings>,
    /// How faces are grouped into strips. Optional; defaults to `algorithm = "auto"`.
    pub strips: Option<Strips>,
    /// How the strips are laid out on the sheets. Optional; defaults to the true-shape nester.
    pub nesting: Option<Nesting>,
    /// The order of assembly on the assembly sheet. Optional; defaults to `order = "zigzag"`.
    pub assembly: Option<Assembly>,
    /// The 3D models to unfold, one `[[model]]` table each. At least one is required.
    #[serde(rename = "model")]
    #[schemars(extend("minItems" = 1))]
    pub models: Vec<Model>,
    /// Which files each sheet gets. Optional; defaults to `formats = ["svg", "pdf"]`.
    pub output: Option<Output>,
}

/// `[project]`: the project's name and output directory.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Project {
    /// The project's name, shown on the assembly sheet and in reports. Required, not empty.
    #[schemars(extend("minLength" = 1))]
    pub name: Located<String>,
    /// The directory the cut files are written to, relative to this manifest's directory.
    /// Default: `"out"`.
    #[schemars(extend("default" = "out", "minLength" = 1))]
    pub out: Option<Located<String>>,
}

/// `[paper]`: the paper and the sheets it comes in. All lengths in millimetres.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Paper {
    /// Paper thickness in mm, at least 0.01 and at most 5. Required. Ordinary printer paper
    /// is about 0.1 mm, card 0.2 to 0.4 mm.
    #[schemars(extend("minimum" = 0.01, "maximum" = 5))]
    pub thickness: Located<f64>,
    /// Distance in mm between the surfaces of the two layers: one layer is moved out by half
    /// of it and the other in by half, so that the glued layers nest. At least 0; 0 turns the
    /// compensation off. Default: the paper thickness.
    #[schemars(extend("minimum" = 0))]
    pub compensation: Option<Located<f64>>,
    /// Sheet size: a name (`"A4"`, `"A3"`, `"A2"`, `"A1"`, `"letter"`, `"tabloid"`, any case),
    /// always used landscape, or `[width, height]` in mm. Required unless the cutter profile
    /// gives a bed size (`drag-knife`: its 12 × 12 in mat; `epilog`: its bed), which is then
    /// the default.
    pub sheet: Option<Located<Sheet>>,
    /// Free band in mm along every sheet edge, where no piece is placed. At least 0.
    /// Default: 5.
    #[schemars(extend("default" = 5.0, "minimum" = 0))]
    pub margin: Option<Located<f64>>,
    /// Smallest gap in mm between two pieces on a sheet. At least 0, less than the printable
    /// width. Default: 2.
    #[schemars(extend("default" = 2.0, "minimum" = 0))]
    pub spacing: Option<Located<f64>>,
    /// Which side of the paper faces up on the cutter, for both layers. Every strip has a
    /// gluing side (glued to the other layer) and an exposed side (seen on the finished model).
    /// `"gluing"`: the gluing sides face up, so tags and marks are drawn there and hidden in the
    /// model (a laser's char then lands on the exposed sides). `"exposed"`: the exposed sides
    /// face up (cleaner on a laser, but engraved tags would show; use `[tags] style = "none"`).
    /// `"same"`: both layers the same way up, the model's outer side up (the paper's Figure 8).
    /// Default: `"gluing"`.
    #[schemars(extend("enum" = ["gluing", "exposed", "same"], "default" = "gluing"))]
    pub side_up: Option<Located<String>>,
    /// `[paper.a]`: the card layer A is cut from (named on its sheets and the assembly
    /// sheet). Default: white card.
    pub a: Option<Material>,
    /// `[paper.b]`: the card layer B is cut from. Default: white card.
    pub b: Option<Material>,
}

/// `[paper.a]` / `[paper.b]`: the card one layer is cut from.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// What the card is, in words (`"black 300 g card"`), shown on the layer's sheets and on
    /// the assembly sheet; not empty. Default: `"white card"`.
    #[schemars(extend("minLength" = 1, "default" = "white card"))]
    pub name: Option<Located<String>>,
    /// What the card looks like, as `"#rrggbb"` (the assembly sheet draws the layer in it).
    /// Default: `"#ffffff"`.
    #[schemars(extend("pattern" = "^#[0-9a-fA-F]{6}$", "default" = "#ffffff"))]
    pub color: Option<Located<String>>,
}

/// `[bridges]`: small uncut gaps along the strip outlines, so the strips stay in the sheet
/// while it is cut and sprayed (cut them free with a knife afterwards).
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Bridges {
    /// Length in mm of each uncut gap, at least 0 and at most 10; 0 makes none. Default: 1.
    #[schemars(extend("default" = 1.0, "minimum" = 0, "maximum" = 10))]
    pub width: Option<Located<f64>>,
    /// About how far apart in mm the gaps are along an outline, more than 0; every strip gets
    /// at least one. Default: 60.
    #[schemars(extend("default" = 60.0, "exclusiveMinimum" = 0))]
    pub spacing: Option<Located<f64>>,
}

/// `[openings]`: a window cut out of each face that is large enough, its edges `inset` mm
/// inside the face's edges, at the same place in both layers (the paper's Figure 17).
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Openings {
    /// How far in mm each edge of the window lies inside the face's edge: the width of the
    /// paper frame left around it, at least 0.5. Default: 4.
    #[schemars(extend("default" = 4.0, "minimum" = 0.5))]
    pub inset: Option<Located<f64>>,
    /// The smallest window made, in mm: a face gets one only when its window is at least this
    /// wide in every direction (its narrowest width). More than 0. Default: 10.
    #[schemars(extend("default" = 10.0, "exclusiveMinimum" = 0))]
    pub min_size: Option<Located<f64>>,
}

pub use super::cutter::Cutter;

/// `[tags]`: the small labels that say which strip goes where.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Tags {
    /// `"engrave"` marks each strip with its tag (engraved by a laser, drawn by a pen);
    /// `"none"` leaves the strips blank (the assembly sheet still names them).
    /// Default: `"engrave"`.
    #[schemars(extend("enum" = ["engrave", "none"], "default" = "engrave"))]
    pub style: Option<Located<String>>,
    /// Largest letter height in mm, more than 0; tags on small faces are made smaller.
    /// Default: 4.
    #[schemars(extend("default" = 4.0, "exclusiveMinimum" = 0))]
    pub size: Option<Located<f64>>,
    /// Mating marks: where two strips of a layer meet along a cut edge, each is marked beside
    /// that edge with the id of the strip that goes on the other side. A mark with no room in
    /// its face is left off. Default: `true`.
    #[schemars(extend("default" = true))]
    pub marks: Option<Located<bool>>,
    /// Largest letter height of mating marks in mm, more than 0; marks beside short edges are
    /// made smaller. Default: 2.
    #[schemars(extend("default" = 2.0, "exclusiveMinimum" = 0))]
    pub mark_size: Option<Located<f64>>,
}

/// `[strips]`: how the faces are grouped into strips, for every model (a `[[model]]` may
/// choose its own `algorithm`, `shape` and `direction`).
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Strips {
    /// `"auto"`: `"regular"` when the mesh is a grid, else `"cover"`, keeping the better result.
    /// `"regular"`: straight zigzag rows of a grid mesh, crossed by the other layer's rows.
    /// `"cover"`: two layers of chains for any mesh that together fold every connection
    /// wherever the mesh allows. `"paper"`: the Double Shell paper's algorithm (rings of faces
    /// around the boundary for layer A, the rest for layer B; strips branch). Default: `"auto"`.
    #[schemars(extend("enum" = ["auto", "paper", "regular", "cover"], "default" = "auto"))]
    pub algorithm: Option<Located<String>>,
    /// `"chain"`: strips without branches, the easiest to fold and align. `"tree"`: strips may
    /// branch, which gives fewer strips. Default: `"chain"`.
    #[schemars(extend("enum" = ["chain", "tree"], "default" = "chain"))]
    pub shape: Option<Located<String>>,
    /// Which grid direction layer A's strips follow (`"regular"` and `"auto"` on grids):
    /// `"u"`, the direction with the fewest strips, or `"v"`, the other one. Default: `"u"`.
    #[schemars(extend("enum" = ["u", "v"], "default" = "u"))]
    pub direction: Option<Located<String>>,
    /// What the strips economise on. `"sheets"`: the fewest sheets (card and cutting time),
    /// long strips cut wherever that saves sheet area. `"strips"`: the fewest strips (assembly
    /// time), cut only to fit the sheet. `"balanced"`: a strip is cut where that saves about
    /// 2 % of a sheet. Default: `"balanced"`.
    #[schemars(extend("enum" = ["sheets", "balanced", "strips"], "default" = "balanced"))]
    pub economy: Option<Located<String>>,
}

/// `[nesting]`: how the strips are laid out on the sheets. Whatever the settings, the same
/// manifest gives the same sheets on every machine.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Nesting {
    /// `"true-shape"`: the strips' real outlines nested into each other (jagua-rs collision
    /// detection), never using more sheets than the shelves. `"shelf"`: each strip's bounding
    /// box on shelves, fast but loose. Default: `"true-shape"`.
    #[schemars(extend("enum" = ["true-shape", "shelf"], "default" = "true-shape"))]
    pub packer: Option<Located<String>>,
    /// How many ways a strip may be turned: by multiples of 360° / `rotations`, counted from
    /// the strip's smallest bounding rectangle laid along the sheet's width. 1 keeps that
    /// rectangle's orientation, 2 adds the half turn, 4 the quarter turns. A strip that fits the
    /// sheet in none of them is still turned diagonally to fit. From 1 to 64. Default: 4.
    #[schemars(extend("default" = 4, "minimum" = 1, "maximum" = 64))]
    pub rotations: Option<Located<u32>>,
    /// Seed of the true-shape nester's pseudo-random choices: another seed gives another,
    /// equally valid nest. A whole number, 0 or more. Default: 0.
    #[schemars(extend("default" = 0, "minimum" = 0))]
    pub seed: Option<Located<u64>>,
    /// How hard the true-shape nester searches: the number of complete nests it makes (the
    /// first by decreasing strip area, the others in orders varied by the seed), keeping the
    /// best. Time grows with it; the result does not depend on the machine's speed. From 1 to
    /// 100. Default: 4.
    #[schemars(extend("default" = 4, "minimum" = 1, "maximum" = 100))]
    pub effort: Option<Located<u32>>,
}

/// `[assembly]`: how the assembly sheet orders the strips.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Assembly {
    /// `"zigzag"`: one strip at a time from one edge of the model, alternating layers, each
    /// glued onto strips already placed. `"pairs"`: first glue each layer-A strip to its
    /// layer-B partner, then assemble the pairs (keeps the layers from shifting).
    /// Default: `"zigzag"`.
    #[schemars(extend("enum" = ["zigzag", "pairs"], "default" = "zigzag"))]
    pub order: Option<Located<String>>,
}

/// `[[model]]`: one 3D model to unfold.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// The model's name, unique in the project and not empty. Default: the mesh file's name
    /// without its extension.
    #[schemars(extend("minLength" = 1))]
    pub name: Option<Located<String>>,
    /// The mesh file, relative to this manifest's directory. Required.
    #[schemars(extend("minLength" = 1))]
    pub mesh: Located<String>,
    /// How many millimetres one mesh unit is (10 for a mesh modelled in centimetres), more
    /// than 0. Default: 1.
    #[schemars(extend("default" = 1.0, "exclusiveMinimum" = 0))]
    pub scale: Option<Located<f64>>,
    /// The mesh file's format: `"obj"`, `"stl"`, `"gltf"` (which covers `.glb` too), `"ply"`
    /// or `"off"`. Default: from the file's extension (`.obj`, `.stl`, `.gltf`, `.glb`, `.ply`,
    /// `.off`, any case).
    #[schemars(extend("enum" = ["obj", "stl", "gltf", "ply", "off"]))]
    pub format: Option<Located<String>>,
    /// `"auto"`: repair what a paper model can still be made of (split faces that are not
    /// flat or are concave into triangles, drop degenerate and duplicate faces, cut edges
    /// shared by three or more faces apart, drop tiny loose parts), counting every change in
    /// `report.json` and warning once per kind. `"strict"`: refuse such a mesh with an error
    /// naming the first problem, to fix it in the modeller. Default: `"auto"`.
    #[schemars(extend("enum" = ["auto", "strict"], "default" = "auto"))]
    pub repair: Option<Located<String>>,
    /// With `repair = "auto"`, loose parts of the mesh (faces joined through edges) with fewer
    /// faces than this are dropped with a warning: stray triangles from an export. 1 keeps
    /// every face. From 1 to 1000000. Default: 3.
    #[schemars(extend("default" = 3, "minimum" = 1, "maximum" = 1_000_000))]
    pub min_part_faces: Option<Located<u32>>,
    /// Index (from 0) of the face whose corners seed the unfolding of a closed mesh.
    /// Default: chosen by position, not by the file's order (`cover` tries the faces reaching
    /// farthest along each axis and keeps the best; `paper` starts at the lowest face).
    pub seed_face: Option<Located<u32>>,
    /// The strip algorithm for this model (see `[strips]`). Default: the `[strips]` one.
    #[schemars(extend("enum" = ["auto", "paper", "regular", "cover"]))]
    pub algorithm: Option<Located<String>>,
    /// The strip shape for this model: `"chain"` or `"tree"` (see `[strips]`).
    /// Default: the `[strips]` one.
    #[schemars(extend("enum" = ["chain", "tree"]))]
    pub shape: Option<Located<String>>,
    /// The grid direction of layer A for this model: `"u"` or `"v"` (see `[strips]`).
    /// Default: the `[strips]` one.
    #[schemars(extend("enum" = ["u", "v"]))]
    pub direction: Option<Located<String>>,
}

/// `[output]`: the files written for each sheet.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// File formats: `"svg"`, `"pdf"`, `"dxf"` (DXF R12 in millimetres, one layer per
    /// operation, named as the SVG's layers) and `"glb"` (`preview.glb`, both layers of every
    /// model in 3D, one node per strip). SVG and PDF are always written; add `"dxf"` for a
    /// `sheets/S1-A.dxf` beside them. Default: `["svg", "pdf"]`.
    #[schemars(extend(
        "items" = { "type": "string", "enum": ["svg", "pdf", "dxf", "glb"] },
        "uniqueItems" = true,
        "default" = ["svg", "pdf"]
    ))]
    pub formats: Option<Vec<Located<String>>>,
}

/// The JSON schema of [`Manifest`] (what `schemas/twofold.schema.json` holds).
///
/// Draft 2020-12, with the `null` that schemars allows for optional fields removed: TOML has no
/// null, a key is either there or not.
pub fn schema() -> Schema {
    SchemaSettings::draft2020_12()
        .with_transform(RecursiveTransform(drop_null))
        .into_generator()
        .into_root_schema_for::<Manifest>()
}

/// The schema as the text of `schemas/twofold.schema.json`: pretty JSON, trailing newline.
pub fn schema_text() -> String {
    let mut text = serde_json::to_string_pretty(&schema()).expect("schemas serialize");
    text.push('\n');
    text
}

/// Removes `null` from one schema's `type` list and `anyOf` alternatives.
fn drop_null(schema: &mut Schema) {
    let Some(object) = schema.as_object_mut() else { return };
    if let Some(Value::Array(types)) = object.get_mut("type") {
        types.retain(|t| t != "null");
        if let [only] = types.as_slice() {
            let only = only.clone();
            object.insert("type".to_owned(), only);
        }
    }
    if let Some(Value::Array(alternatives)) = object.get_mut("anyOf") {
        alternatives.retain(|a| a.get("type").is_none_or(|t| t != "null"));
        if let [Value::Object(only)] = alternatives.as_slice() {
            let only = only.clone();
            object.remove("anyOf");
            for (key, value) in only {
                object.entry(key).or_insert(value);
            }
        }
    }
}

/// `sheet = "A3"` or `sheet = [width, height]`.
#[derive(Clone, Debug, PartialEq)]
pub enum Sheet {
    /// A named size, as written.
    Named(String),
    /// `[width, height]` in mm, as written.
    Custom([f64; 2]),
}

impl<'de> Deserialize<'de> for Sheet {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(SheetVisitor)
    }
}

/// Reads a sheet name or a `[width, height]` pair, with messages in the manifest's terms
/// (an untagged enum would only say "did not match any variant").
struct SheetVisitor;

impl<'de> Visitor<'de> for SheetVisitor {
    type Value = Sheet;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a sheet name such as \"A3\" or a size [width, height] in mm")
    }

    fn visit_str<E: de::Error>(self, value: &str) -> Result<Sheet, E> {
        Ok(Sheet::Named(value.to_owned()))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Sheet, A::Error> {
        let mut size = [0.0; 2];
        for (index, slot) in size.iter_mut().enumerate() {
            *slot = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(index, &self))?;
        }
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(3, &self));
        }
        Ok(Sheet::Custom(size))
    }
}

impl JsonSchema for Sheet {
    fn schema_name() -> Cow<'static, str> {
        "Sheet".into()
    }

    fn json_schema(_generator: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "anyOf": [
                {
                    "description": "A named size, used landscape (any case).",
                    "type": "string",
                    "examples": ["A4", "A3", "A2", "A1", "letter", "tabloid"]
                },
                {
                    "description": "[width, height] in mm, each more than 0 and at most 10000.",
                    "type": "array",
                    "items": { "type": "number", "exclusiveMinimum": 0, "maximum": 10000 },
                    "minItems": 2,
                    "maxItems": 2
                }
            ]
        })
    }
}

/// A value with the byte range it was read from, so that resolution errors can point at it.
///
/// Deserializes exactly like `T` (it only asks the TOML reader for the span) and has `T`'s
/// schema.
#[derive(Clone, Debug, PartialEq)]
pub struct Located<T>(pub toml::Spanned<T>);

impl<T> Located<T> {
    /// A value with the given span (for building manifests in code).
    pub fn new(span: Range<usize>, value: T) -> Self {
        Located(toml::Spanned::new(span, value))
    }

    /// The value.
    pub fn get(&self) -> &T {
        self.0.get_ref()
    }

    /// Where the value was written: a byte range of the manifest's text.
    pub fn span(&self) -> Range<usize> {
        self.0.span()
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Located<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        toml::Spanned::deserialize(deserializer).map(Located)
    }
}

impl<T: JsonSchema> JsonSchema for Located<T> {
    fn inline_schema() -> bool {
        T::inline_schema()
    }

    fn schema_name() -> Cow<'static, str> {
        T::schema_name()
    }

    fn schema_id() -> Cow<'static, str> {
        T::schema_id()
    }

    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        T::json_schema(generator)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCHEMA_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/twofold.schema.json");

    /// The checked-in schema is what the raw types generate (style guide 4).
    #[test]
    fn schema_is_fresh() {
        let fresh = schema_text();
        if std::env::var_os("UPDATE_SCHEMA").is_some_and(|v| v == "1") {
            std::fs::write(SCHEMA_PATH, &fresh).expect("write schema");
            return;
        }
        let stored = std::fs::read_to_string(SCHEMA_PATH).unwrap_or_default();
        assert!(
            stored == fresh,
            "{SCHEMA_PATH} is stale or missing: run `UPDATE_SCHEMA=1 cargo test` and commit it"
        );
    }

    #[test]
    fn schema_has_no_null() {
        assert!(!schema_text().contains("null"), "TOML has no null; see `drop_null`");
    }

    #[test]
    fn top_level_keys_match_schema() {
        let schema = schema();
        let properties = schema.get("properties").and_then(|p| p.as_object()).expect("properties");
        let keys: Vec<&str> = properties.keys().map(String::as_str).collect();
        let mut expected = TOP_LEVEL_KEYS.to_vec();
        expected.sort_unstable();
        let mut keys = keys;
        keys.sort_unstable();
        assert_eq!(keys, expected);
    }
}

//! Fixtures shared by the integration tests.

use std::path::PathBuf;

use twofold::cache::Cache;
use twofold::manifest::{
    AssemblyOrder, Bridges, Material, MeshFormat, ModelSpec, NestStrategy, Output, Paper, Project,
    SheetSize, SideUp, StripChoice, TagStyle, Tags,
};
use twofold::pipeline::{self, Build};
use twofold::shapes::MeshData;

/// A laser project on a `width` × `height` sheet with the paper's 0.38 mm card.
pub fn project(width: f64, height: f64) -> Project {
    Project {
        manifest_path: PathBuf::from("twofold.toml"),
        name: "test".into(),
        out_dir: PathBuf::from("out"),
        paper: Paper {
            thickness: 0.38,
            compensation: 0.38,
            sheet: SheetSize { width, height, name: None },
            margin: 5.0,
            spacing: 2.0,
            side_up: SideUp::Gluing,
        },
        cutter: twofold::manifest::resolve::cutter_profile("laser").expect("built-in"),
        tags: Tags { style: TagStyle::Engrave, size: 4.0, marks: true, mark_size: 2.0 },
        bridges: Bridges::NONE,
        openings: None,
        materials: [Material::default_card(), Material::default_card()],
        nesting: NestStrategy::default(),
        assembly: AssemblyOrder::Zigzag,
        models: Vec::new(),
        output: Output::svg_and_pdf(),
    }
}

/// Runs every stage after loading on the given shapes (one model each), default strips.
pub fn build_shapes(project: Project, shapes: &[(&str, MeshData)]) -> Build {
    build_shapes_with(project, shapes, StripChoice::default())
}

/// Runs every stage after loading on the given shapes (one model each) with these strips.
pub fn build_shapes_with(
    mut project: Project,
    shapes: &[(&str, MeshData)],
    strips: StripChoice,
) -> Build {
    project.models = shapes
        .iter()
        .map(|(name, _)| ModelSpec {
            name: name.to_string(),
            mesh: PathBuf::from(format!("{name}.obj")),
            mesh_display: PathBuf::from(format!("{name}.obj")),
            format: MeshFormat::Obj,
            scale: 1.0,
            seed_face: None,
            strips,
            repair: twofold::manifest::RepairOptions::default(),
        })
        .collect();
    let quiet = |_: &str| {};
    let mut models = Vec::new();
    let mut warnings = Vec::new();
    for (spec, (_, shape)) in project.models.iter().zip(shapes) {
        let (model, w) = pipeline::model_stages(&project, spec, shape.to_mesh(), &quiet)
            .unwrap_or_else(|e| panic!("{}: {e:?}", spec.name));
        models.push(model);
        warnings.extend(w);
    }
    pipeline::finish(&project, models, warnings, &Cache::disabled(), &quiet)
        .unwrap_or_else(|e| panic!("{e:?}"))
}

/// The example projects' manifests, sorted.
pub fn example_manifests() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("projects");
    let mut manifests: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("projects/ exists")
        .map(|e| e.expect("readable entry").path().join("twofold.toml"))
        .filter(|p| p.is_file())
        .collect();
    manifests.sort();
    manifests
}

/// The output of one run of the `twofold` binary.
pub struct Run {
    /// Exit code (`None` when killed by a signal).
    pub code: Option<i32>,
    /// Standard error, as text.
    pub stderr: String,
    /// Standard output, as text.
    pub stdout: String,
}

/// Runs the `twofold` binary with `args` in `dir`.
pub fn twofold(dir: &std::path::Path, args: &[&str]) -> Run {
    twofold_with_env(dir, args, &[])
}

/// Runs the `twofold` binary with `args` in `dir`, with extra environment variables.
pub fn twofold_with_env(dir: &std::path::Path, args: &[&str], env: &[(&str, &str)]) -> Run {
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_twofold"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(dir)
        .output()
        .expect("the binary runs");
    Run {
        code: output.status.code(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
    }
}

/// Copies an example project into a fresh temporary directory.
pub fn copy_example(name: &str) -> tempfile::TempDir {
    let source = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("projects").join(name);
    let dir = tempfile::tempdir().expect("temporary directory");
    for entry in std::fs::read_dir(source).expect("example exists") {
        let path = entry.expect("entry").path();
        if path.is_file() {
            std::fs::copy(&path, dir.path().join(path.file_name().expect("file name")))
                .expect("copy");
        }
    }
    dir
}

/// Every file below `dir` with its bytes, by relative path.
pub fn snapshot(dir: &std::path::Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut files = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("readable directory") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let relative = path.strip_prefix(dir).expect("below dir").to_path_buf();
                files.insert(relative, std::fs::read(&path).expect("readable file"));
            }
        }
    }
    files
}

/// splitmix64, for per-face choices in generated meshes.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `shape` jittered by `jitter` times its mean edge.
pub fn jittered(shape: &MeshData, jitter: f64, seed: u64) -> MeshData {
    twofold::shapes::jitter(shape, jitter * shape.to_mesh().average_edge_length(), seed)
}

/// An `nx` × `ny` grid of squares of `cell` mm lifted to
/// z = (saddle·(x² − y²) + dome·(x² + y²)) / half-extent, each square split into two triangles
/// along the diagonal `other(k, i, j)` chooses (square `k`, column `i`, row `j`), or left out
/// where `keep(i, j)` says so.
pub fn lifted_grid(
    (nx, ny, cell): (usize, usize, f64),
    (saddle, dome): (f64, f64),
    keep: impl Fn(usize, usize) -> bool,
    other: impl Fn(usize, usize, usize) -> bool,
) -> MeshData {
    let grid = twofold::shapes::quad_grid(nx, ny, cell);
    let (hx, hy) = (nx as f64 * cell / 2.0, ny as f64 * cell / 2.0);
    let half = hx.max(hy);
    let vertices = grid
        .vertices
        .iter()
        .map(|v| {
            let (x, y) = (v.x - hx, v.y - hy);
            let z = (saddle * (x * x - y * y) + dome * (x * x + y * y)) / half;
            twofold::geom::DVec3::new(x, y, z)
        })
        .collect();
    let mut faces = Vec::new();
    for (k, quad) in grid.faces.iter().enumerate() {
        let (i, j) = (k % nx, k / nx);
        if !keep(i, j) {
            continue;
        }
        let [a, b, c, d] = [quad[0], quad[1], quad[2], quad[3]];
        if other(k, i, j) {
            faces.extend([vec![a, b, d], vec![b, c, d]]);
        } else {
            faces.extend([vec![a, b, c], vec![a, c, d]]);
        }
    }
    MeshData { vertices, faces }
}

/// `shape` as the load stage validates it with `options` (its format is OBJ).
pub fn validated(
    shape: &MeshData,
    options: &twofold::stage::load::LoadOptions,
) -> Result<twofold::mesh::Mesh, String> {
    let text = shape.to_obj("");
    let no_resources = |uri: &str| -> std::io::Result<Vec<u8>> {
        Err(std::io::Error::new(std::io::ErrorKind::NotFound, uri.to_owned()))
    };
    twofold::stage::load::load(text.as_bytes(), &no_resources, options)
        .map(|loaded| loaded.mesh)
        .map_err(|d| format!("the generated mesh does not load: {d}"))
}

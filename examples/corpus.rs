//! Writes the issue-11 measurement corpus (procedural meshes) as OBJ files into a directory.
use std::path::PathBuf;
use twofold::shapes::{self, MeshData};
fn tri(shape: MeshData) -> MeshData {
    let faces = shape
        .faces
        .iter()
        .flat_map(|f| (1..f.len() - 1).map(move |i| vec![f[0], f[i], f[i + 1]]))
        .collect();
    MeshData { vertices: shape.vertices, faces }
}
fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).expect("dir"));
    let list: Vec<(&str, MeshData)> = vec![
        ("ico1280", shapes::icosphere(3, 80.0)),
        ("ico5120", shapes::icosphere(4, 100.0)),
        ("torus", shapes::torus(48, 16, 90.0, 30.0)),
        ("jit1", shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 1)),
        ("jit2", shapes::jitter(&shapes::icosphere(3, 80.0), 6.0, 2)),
        ("jtorus", shapes::jitter(&shapes::torus(48, 16, 90.0, 30.0), 2.0, 7)),
        ("sine", shapes::sine_wave()),
        (
            "gridhole",
            shapes::punch_hole(
                &tri(shapes::quad_grid(40, 30, 8.0)),
                glam::DVec3::new(160.0, 120.0, 0.0),
                50.0,
            ),
        ),
        ("hypar930", shapes::hypar_triangular(30)),
    ];
    // The speed corpus: saddle grids with 2 mm edges (`scripts/corpus.sh` puts the first two on
    // A3 and the rest on a 1000 x 1000 sheet).
    let grids = [(112, "grid25088"), (158, "grid49928"), (224, "grid100k"), (388, "grid300k")];
    let list = list
        .into_iter()
        .chain(grids.map(|(n, name)| (name, shapes::saddle_grid(n, 2.0, 2.0 * n as f64))));
    for (name, s) in list {
        std::fs::write(dir.join(format!("{name}.obj")), s.to_obj(name)).expect("write");
    }
}

//! `preview.glb` (`[output] formats = [..., "glb"]`): read back with the `gltf` crate (which
//! validates it), one node per strip named by its tag, each strip's triangles at its layer's
//! offset positions and its folds as lines on the edges it folds, coloured by its layer's card;
//! and no preview unless the formats ask for it.

use twofold::manifest::{Material, Output, OutputFormat};
use twofold::pipeline::{Build, PREVIEW_FILE};
use twofold::shapes;
use twofold::stage::Layer;

use crate::common::{build_shapes, project};

/// An icosphere and a holed saddle, two models in one build, on two cards.
fn build(formats: Vec<OutputFormat>) -> Build {
    let mut project = project(420.0, 297.0);
    project.output = Output { formats };
    project.materials = [
        Material { name: "red".into(), color: "#ff0000".into() },
        Material { name: "blue".into(), color: "#0000ff".into() },
    ];
    let saddle = shapes::saddle_grid(12, 8.0, 20.0);
    let holed = shapes::punch_hole(&saddle, glam::DVec3::new(48.0, 48.0, 0.0), 14.0);
    build_shapes(project, &[("ball", shapes::icosphere(2, 60.0)), ("saddle", holed)])
}

/// The values of an accessor of the file's one buffer, as 32-bit words.
fn words(accessor: &gltf::Accessor<'_>, blob: &[u8]) -> Vec<[u8; 4]> {
    let view = accessor.view().expect("no sparse accessors");
    let start = view.offset() + accessor.offset();
    let size = accessor.size();
    (0..accessor.count())
        .flat_map(|i| {
            let at = start + i * size;
            blob[at..at + size].chunks_exact(4).map(|w| [w[0], w[1], w[2], w[3]])
        })
        .collect()
}

/// The points an indexed primitive draws, in index order, in millimetres.
fn corners(primitive: &gltf::Primitive<'_>, blob: &[u8]) -> Vec<glam::DVec3> {
    let position = primitive.get(&gltf::Semantic::Positions).expect("positions");
    let points: Vec<f32> = words(&position, blob).into_iter().map(f32::from_le_bytes).collect();
    let indices = primitive.indices().expect("indexed");
    words(&indices, blob)
        .into_iter()
        .map(|w| {
            let i = u32::from_le_bytes(w) as usize * 3;
            glam::DVec3::new(points[i].into(), points[i + 1].into(), points[i + 2].into()) * 1000.0
        })
        .collect()
}

#[test]
fn preview_has_a_node_per_strip_at_its_layers_offset_positions() {
    let build = build(vec![OutputFormat::Svg, OutputFormat::Pdf, OutputFormat::Glb]);
    let file = build.outputs.iter().find(|f| f.path.as_os_str() == PREVIEW_FILE).expect("written");
    let gltf = gltf::Gltf::from_slice(&file.bytes).expect("a valid glTF file");
    let blob = gltf.blob.as_deref().expect("a binary chunk");
    // Node names, from the JSON chunk itself (the crate reads them only with its `names`).
    let length = u32::from_le_bytes(file.bytes[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&file.bytes[20..20 + length]).unwrap();
    let name =
        |node: &gltf::Node<'_>| json["nodes"][node.index()]["name"].as_str().map(str::to_owned);
    let nodes: Vec<gltf::Node<'_>> = gltf.nodes().collect();
    let strips: usize =
        build.models.iter().map(|m| m.strips.layers[0].len() + m.strips.layers[1].len()).sum();
    assert_eq!(nodes.len(), strips, "one node per strip");
    assert_eq!(gltf.scenes().next().expect("a scene").nodes().count(), strips);

    let mut nodes = nodes.into_iter();
    for model in &build.models {
        for layer in Layer::BOTH {
            let points = &model.offsets.layers[layer.index()];
            for (k, strip) in model.strips.layer(layer).iter().enumerate() {
                let node = nodes.next().expect("a node for every strip");
                assert_eq!(name(&node), Some(model.labels[layer.index()][k].clone()));
                let mesh = node.mesh().expect("a mesh");
                let mut primitives = mesh.primitives();
                let surface = primitives.next().expect("the strip's faces");
                assert_eq!(surface.mode(), gltf::mesh::Mode::Triangles);
                // Every face as a fan of its corners, at the layer's offset positions.
                let expected: Vec<glam::DVec3> = strip
                    .faces
                    .iter()
                    .flat_map(|&f| {
                        let c = model.mesh.face(f);
                        (1..c.len() - 1).flat_map(move |i| [c[0], c[i], c[i + 1]])
                    })
                    .map(|v| points[v.index()])
                    .collect();
                let drawn = corners(&surface, blob);
                assert_eq!(drawn.len(), expected.len(), "{:?}", name(&node));
                for (d, e) in drawn.iter().zip(&expected) {
                    assert!(d.distance(*e) < 1e-3, "{d} drawn for {e}");
                }
                // Its card's colour, shaded.
                let colour = surface.material().pbr_metallic_roughness().base_color_factor();
                let card = if layer == Layer::A { [1.0, 0.0, 0.0] } else { [0.0, 0.0, 1.0] };
                assert!(colour[..3].iter().zip(card).all(|(&c, k)| (c == 0.0) == (k == 0.0)));
                assert!(colour[..3].iter().any(|&c| c > 0.5), "{colour:?}");
                // Its folds as lines on the edges it folds.
                let lines = primitives.next();
                assert_eq!(lines.is_some(), !strip.folds.is_empty());
                if let Some(lines) = lines {
                    assert_eq!(lines.mode(), gltf::mesh::Mode::Lines);
                    let drawn = corners(&lines, blob);
                    assert_eq!(drawn.len(), 2 * strip.folds.len());
                    for (segment, &c) in drawn.chunks(2).zip(&strip.folds) {
                        let edge = model.dual.connection(c).edge.map(|v| points[v.index()]);
                        assert!(segment[0].distance(edge[0]) < 1e-3);
                        assert!(segment[1].distance(edge[1]) < 1e-3);
                    }
                }
                assert!(primitives.next().is_none());
            }
        }
    }
    assert!(nodes.next().is_none());
}

#[test]
fn no_preview_unless_asked_and_the_same_bytes_each_time() {
    let plain = build(vec![OutputFormat::Svg, OutputFormat::Pdf]);
    assert!(plain.outputs.iter().all(|f| f.path.as_os_str() != PREVIEW_FILE));
    let preview = |b: &Build| {
        b.outputs.iter().find(|f| f.path.as_os_str() == PREVIEW_FILE).map(|f| f.bytes.clone())
    };
    let formats = vec![OutputFormat::Svg, OutputFormat::Pdf, OutputFormat::Glb];
    let first = preview(&build(formats.clone())).expect("written");
    assert_eq!(Some(first), preview(&build(formats)), "reproducible");
}

#[test]
fn turning_the_preview_off_removes_the_earlier_one() {
    let dir = crate::common::copy_example("hypar-110");
    let manifest = dir.path().join("twofold.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let base = text.split("\n[output]").next().unwrap().to_owned();
    let build = |output: &str| {
        std::fs::write(&manifest, format!("{base}{output}")).unwrap();
        let run = crate::common::twofold(dir.path(), &["build", "twofold.toml", "--quiet"]);
        assert_eq!(run.code, Some(0), "{}", run.stderr);
    };
    let preview = dir.path().join("out").join(PREVIEW_FILE);
    build("\n[output]\nformats = [\"svg\", \"pdf\", \"glb\"]\n");
    let bytes = std::fs::read(&preview).expect("written");
    assert!(gltf::Gltf::from_slice(&bytes).is_ok());
    build("\n");
    assert!(!preview.exists(), "a preview of an earlier build is not left behind");
}

//! Tests of [`super::load_manifest`]: valid manifests resolve with their defaults, and each kind
//! of mistake is reported at its file, line and key, all mistakes in one run.

use super::*;

const MANIFEST: &str = "projects/sine/twofold.toml";

const EXAMPLE: &str = r#"#:schema ../../schemas/twofold.schema.json
[project]
name = "sine-wave"
out = "out"
[paper]
thickness = 0.38
compensation = 0.38
sheet = "A3"
margin = 5.0
spacing = 2.0
[cutter]
profile = "laser"
[tags]
style = "engrave"
size = 4.0
[[model]]
name = "wave"
mesh = "wave.obj"
scale = 1.0
format = "obj"
seed_face = 0
"#;

/// The smallest valid manifest, for tests to extend.
const MINIMAL: &str = r#"[project]
name = "p"
[paper]
thickness = 0.3
sheet = "A4"
[[model]]
mesh = "m.obj"
"#;

fn check(text: &str) -> Result<Project, Vec<Diagnostic>> {
    load_manifest(Path::new(MANIFEST), text)
}

/// The diagnostics of a manifest that must fail.
fn errors(text: &str) -> Vec<Diagnostic> {
    match check(text) {
        Ok(project) => panic!("expected errors, got {project:#?}"),
        Err(diagnostics) => {
            assert!(!diagnostics.is_empty(), "an error must come with diagnostics");
            for d in &diagnostics {
                assert_eq!(d.file.as_deref(), Some(Path::new(MANIFEST)));
            }
            diagnostics
        }
    }
}

/// The single diagnostic of a manifest that must fail.
fn error(text: &str) -> Diagnostic {
    let mut diagnostics = errors(text);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:#?}");
    diagnostics.remove(0)
}

fn line(d: &Diagnostic) -> usize {
    d.location.expect("location").line
}

fn help(d: &Diagnostic) -> &str {
    d.help.as_deref().unwrap_or("")
}

fn ok(text: &str) -> Project {
    match check(text) {
        Ok(project) => project,
        Err(diagnostics) => panic!("{diagnostics:#?}"),
    }
}

#[test]
fn full_example_resolves() {
    let project = ok(EXAMPLE);
    assert_eq!(project.manifest_path, Path::new(MANIFEST));
    assert_eq!(project.name, "sine-wave");
    assert_eq!(project.out_dir, Path::new("projects/sine/out"));
    assert_eq!(
        project.paper,
        Paper {
            thickness: 0.38,
            compensation: 0.38,
            sheet: SheetSize { width: 420.0, height: 297.0, name: Some("A3".into()) },
            margin: 5.0,
            spacing: 2.0,
            side_up: SideUp::Gluing,
        }
    );
    assert_eq!(project.cutter, cutter_profile("laser").expect("laser"));
    assert_eq!(project.cutter.cut.color, "#ff0000");
    assert_eq!(
        project.tags,
        Tags { style: TagStyle::Engrave, size: 4.0, marks: true, mark_size: 2.0 }
    );
    assert_eq!(
        project.models,
        vec![ModelSpec {
            name: "wave".into(),
            mesh: PathBuf::from("projects/sine/wave.obj"),
            mesh_display: PathBuf::from("projects/sine/wave.obj"),
            format: MeshFormat::Obj,
            scale: 1.0,
            seed_face: Some(FaceChoice {
                face: 0,
                location: crate::diagnostic::Location {
                    line: EXAMPLE.lines().position(|l| l.starts_with("seed_face")).unwrap() + 1,
                    column: 13,
                },
            }),
            strips: StripChoice::default(),
            repair: RepairOptions::default(),
        }]
    );
}

#[test]
fn strip_algorithm_defaults_and_per_model_choice() {
    let project = ok(MINIMAL);
    assert_eq!(project.models[0].strips, StripChoice::default());
    assert_eq!(project.models[0].strips.algorithm, StripAlgorithm::Auto);
    assert_eq!(project.assembly, AssemblyOrder::Zigzag);
    let text = MINIMAL.replace(
        "[[model]]",
        "[strips]\nalgorithm = \"cover\"\nshape = \"tree\"\ndirection = \"v\"\n\
         [assembly]\norder = \"pairs\"\n[[model]]",
    );
    let project = ok(&text);
    assert_eq!(
        project.models[0].strips,
        StripChoice {
            algorithm: StripAlgorithm::Cover,
            shape: StripShape::Tree,
            direction: Direction::V,
            economy: Economy::Balanced,
        }
    );
    assert_eq!(project.assembly, AssemblyOrder::Pairs);
    let text = format!("{MINIMAL}algorithm = \"paper\"\nshape = \"chain\"\n");
    let text = text.replace(
        "[[model]]",
        "[strips]\nalgorithm = \"cover\"\nshape = \"tree\"\ndirection = \"v\"\n[[model]]",
    );
    assert_eq!(
        ok(&text).models[0].strips,
        StripChoice {
            algorithm: StripAlgorithm::Paper,
            shape: StripShape::Chain,
            direction: Direction::V,
            economy: Economy::Balanced,
        },
        "the model's own keys win, the rest is inherited"
    );
}

#[test]
fn bridges_openings_and_cards_default_and_resolve() {
    let project = ok(MINIMAL);
    assert_eq!(project.bridges, Bridges::NONE);
    assert_eq!(project.openings, None);
    assert_eq!(project.materials, [Material::default_card(), Material::default_card()]);
    let text = MINIMAL.replace(
        "[[model]]",
        "[paper.b]\nname = \"black 300 g card\"\ncolor = \"#1A1A1A\"\n[bridges]\n\
         [openings]\nmin_size = 6\n[tags]\nstyle = \"none\"\n[[model]]",
    );
    let project = ok(&text);
    assert_eq!(project.bridges, Bridges { width: 1.0, spacing: 60.0 });
    assert_eq!(
        project.openings,
        Some(Openings { inset: 4.0, min_size: 6.0, clear_of_tags: false })
    );
    assert_eq!(project.materials[0], Material::default_card());
    assert_eq!(
        project.materials[1],
        Material { name: "black 300 g card".into(), color: "#1a1a1a".into() }
    );
}

#[test]
fn bridge_opening_and_card_mistakes_are_all_reported() {
    // An unknown key inside `[paper.a]` is an error on its line.
    let text = MINIMAL.replace("[[model]]", "[paper.a]\ncolour = \"#ffffff\"\n[[model]]");
    let problems = check(&text).expect_err("unknown key");
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert!(problems[0].message.contains("unknown key `colour`"), "{problems:?}");
    assert_eq!(line(&problems[0]), 7);
    // Wrong values are all reported in one run.
    let text = MINIMAL.replace(
        "[[model]]",
        "[paper.b]\ncolor = \"black\"\n[bridges]\nwidth = -1\n[openings]\ninset = 0.1\n\
         [[model]]",
    );
    let problems = check(&text).expect_err("three mistakes");
    let messages: Vec<&str> = problems.iter().map(|d| d.message.as_str()).collect();
    assert_eq!(problems.len(), 3, "{messages:#?}");
    assert_eq!(messages[0], "[paper.b] color `black` is not a colour");
    assert!(help(&problems[0]).contains("#rrggbb"), "{problems:?}");
    assert_eq!(line(&problems[0]), 7);
    assert_eq!(messages[1], "bridge width must be at least 0 (it is -1)");
    assert_eq!(line(&problems[1]), 9);
    assert!(messages[2].contains("opening inset must be at least 0.5 mm"), "{messages:?}");
    assert_eq!(line(&problems[2]), 11);
}

#[test]
fn unknown_strip_algorithm_lists_the_known_ones() {
    let text = MINIMAL.replace("[[model]]", "[strips]\nalgorithm = \"cuver\"\n[[model]]");
    let problems = check(&text).expect_err("unknown algorithm");
    assert_eq!(problems.len(), 1);
    assert!(problems[0].message.contains("cuver"), "{}", problems[0].message);
    assert!(problems[0].help.as_deref().unwrap_or("").contains("`cover`"));
}

#[test]
fn unknown_shape_direction_and_order_are_all_reported() {
    let text = MINIMAL.replace(
        "[[model]]",
        "[strips]\nshape = \"tee\"\ndirection = \"w\"\n[assembly]\norder = \"pair\"\n[[model]]",
    );
    let problems = check(&text).expect_err("three unknown names");
    assert_eq!(problems.len(), 3, "{problems:#?}");
    assert!(problems.iter().any(|p| p.message.contains("strip shape `tee`")));
    assert!(problems.iter().any(|p| p.message.contains("grid direction `w`")));
    let order = problems.iter().find(|p| p.message.contains("assembly order `pair`"));
    assert!(order.and_then(|p| p.help.as_deref()).unwrap_or("").contains("`pairs`"));
}

#[test]
fn nesting_defaults_and_choices() {
    assert_eq!(ok(MINIMAL).nesting, NestStrategy::default());
    assert_eq!(NestStrategy::default().packer, NestPacker::TrueShape);
    let text = MINIMAL.replace(
        "[[model]]",
        "[nesting]\npacker = \"shelf\"\nrotations = 8\nseed = 42\neffort = 2\n[[model]]",
    );
    assert_eq!(
        ok(&text).nesting,
        NestStrategy { packer: NestPacker::Shelf, rotations: 8, seed: 42, effort: 2 }
    );
}

#[test]
fn nesting_mistakes_are_all_reported() {
    let text = MINIMAL.replace(
        "[[model]]",
        "[nesting]\npacker = \"true_shape\"\nrotations = 0\neffort = 1000\n[[model]]",
    );
    let problems = errors(&text);
    assert_eq!(problems.iter().map(line).collect::<Vec<_>>(), vec![7, 8, 9], "{problems:#?}");
    assert!(help(&problems[0]).contains("did you mean `true-shape`?"), "{problems:#?}");
    assert!(problems[1].message.contains("rotations must be from 1 to 64"));
    assert!(problems[2].message.contains("effort must be from 1 to 100"));
    let d = error(&MINIMAL.replace("[[model]]", "[nesting]\nrotation = 4\n[[model]]"));
    assert!(d.message.contains("unknown key `rotation` in [nesting]"), "{d:#?}");
    assert!(help(&d).contains("`rotations`"), "{d:#?}");
    let d = error(&MINIMAL.replace("[[model]]", "[nesting]\nseed = -1\n[[model]]"));
    assert!(d.message.contains("whole number"), "{d:#?}");
    let d = error(&format!("{MINIMAL}[nestng]\n"));
    assert!(help(&d).contains("`nesting`"), "{d:#?}");
}

#[test]
fn defaults_apply() {
    let project = ok(MINIMAL);
    assert_eq!(project.out_dir, Path::new("projects/sine/out"));
    assert_eq!(project.paper.compensation, 0.3);
    assert_eq!(project.paper.margin, DEFAULT_MARGIN);
    assert_eq!(project.paper.spacing, DEFAULT_SPACING);
    assert_eq!(project.cutter.name, "laser");
    assert_eq!(
        project.tags,
        Tags {
            style: TagStyle::Engrave,
            size: DEFAULT_TAG_SIZE,
            marks: true,
            mark_size: DEFAULT_MARK_SIZE
        }
    );
    assert_eq!(project.paper.side_up, SideUp::Gluing);
    let model = &project.models[0];
    assert_eq!((model.name.as_str(), model.format, model.scale), ("m", MeshFormat::Obj, 1.0));
    assert_eq!(model.seed_face, None);
}

#[test]
fn bare_manifest_name_resolves_against_dot() {
    let project = load_manifest(Path::new("twofold.toml"), MINIMAL).expect("valid");
    assert_eq!(project.out_dir, Path::new("./out"));
    assert_eq!(project.models[0].mesh, Path::new("./m.obj"));
}

#[test]
fn drag_knife_profile_and_no_tags() {
    let text = format!("{MINIMAL}[cutter]\nprofile = \"drag-knife\"\n[tags]\nstyle = \"none\"\n");
    let project = ok(&text);
    assert_eq!(project.cutter.perforation, crate::manifest::Perforation { cut: 3.0, gap: 1.5 });
    assert_eq!(project.cutter.engrave, None);
    assert_eq!(project.tags.style, TagStyle::None);
}

#[test]
fn side_up_and_marks() {
    let text = MINIMAL.replace("thickness = 0.3", "thickness = 0.3\nside_up = \"exposed\"");
    let text = format!("{text}[tags]\nmarks = false\nmark_size = 1.5\n");
    let project = ok(&text);
    assert_eq!(project.paper.side_up, SideUp::Exposed);
    assert!(!project.tags.marks);
    assert_eq!(project.tags.mark_size, 1.5);
    let text = MINIMAL.replace("thickness = 0.3", "thickness = 0.3\nside_up = \"glueing\"");
    let text = format!("{text}[tags]\nmark_size = 0\n");
    let problems = errors(&text);
    assert_eq!(problems.len(), 2, "{problems:#?}");
    assert!(problems[0].message.contains("unknown side_up `glueing`"), "{problems:#?}");
    assert!(help(&problems[0]).contains("did you mean `gluing`?"), "{problems:#?}");
    assert_eq!(line(&problems[0]), 5);
    assert!(problems[1].message.contains("mark size must be more than 0"), "{problems:#?}");
}

#[test]
fn compensation_zero_turns_it_off() {
    let text = MINIMAL.replace("thickness = 0.3", "thickness = 0.3\ncompensation = 0");
    assert_eq!(ok(&text).paper.compensation, 0.0);
}

#[test]
fn unknown_key_suggests_the_known_one() {
    let text = "[paper]\nsheet = \"A4\"\nthikness = 0.3\n[project]\nname = \"p\"\n[[model]]\nmesh = \"m.obj\"\n";
    let d = error(text);
    assert_eq!(d.location.expect("location").line, 3);
    assert_eq!(d.location.expect("location").column, 1);
    assert!(d.message.contains("thikness"), "{d:#?}");
    assert!(help(&d).contains("`thickness`"), "{d:#?}");
}

#[test]
fn unknown_keys_and_wrong_values_are_reported_in_one_run() {
    let text = "[project]\nname = \"p\"\ncolour = 1\n[paper]\nthickness = -1\nsheet = \"A9\"\n\
                spacin = 2\n[[model]]\nmesh = \"m.obj\"\nscal = 2\n";
    let diagnostics = errors(text);
    let lines: Vec<usize> = diagnostics.iter().map(line).collect();
    assert_eq!(lines, [3, 7, 10, 5, 6], "{diagnostics:#?}");
    assert!(diagnostics[1].message.contains("spacin"));
    assert!(diagnostics[3].message.contains("thickness must be at least 0.01"));
    assert!(diagnostics[4].message.contains("A9"));
}

#[test]
fn unknown_table_suggests_the_known_one() {
    let d = error(&format!("{MINIMAL}[tag]\nsize = 3\n"));
    assert_eq!(line(&d), 8);
    assert!(help(&d).contains("`tags`"), "{d:#?}");
}

#[test]
fn wrong_type_names_its_line() {
    let d = error(&MINIMAL.replace("thickness = 0.3", "thickness = \"thin\""));
    assert_eq!(line(&d), 4);
    assert!(d.message.contains("expected a number"), "{d:#?}");
}

#[test]
fn negative_thickness() {
    let d = error(&MINIMAL.replace("0.3", "-0.3"));
    assert_eq!(line(&d), 4);
    assert!(d.message.contains("at least 0.01"), "{d:#?}");
}

/// A thickness thinner than any paper is a unit mistake, not a warning.
#[test]
fn vanishing_thickness() {
    let d = error(&MINIMAL.replace("0.3", "1e-300"));
    assert_eq!(line(&d), 4);
    assert!(d.message.contains("thickness must be at least 0.01 mm (it is 1e-300 mm)"), "{d:#?}");
    assert!(check(&MINIMAL.replace("0.3", "0.01")).is_ok());
}

#[test]
fn nan_thickness() {
    let d = error(&MINIMAL.replace("0.3", "nan"));
    assert_eq!(line(&d), 4);
    assert!(d.message.contains("finite"), "{d:#?}");
}

#[test]
fn too_thick() {
    let d = error(&MINIMAL.replace("0.3", "6"));
    assert!(d.message.contains("at most 5 mm"), "{d:#?}");
}

#[test]
fn huge_numbers_are_shown_short() {
    let d = error(&MINIMAL.replace("sheet = \"A4\"", "sheet = \"A3\"\nmargin = 1e300"));
    assert_eq!(d.message, "the sheet (420 × 297 mm) is smaller than its margins (2 × 1e300 mm)");
    let d = error(&MINIMAL.replace("sheet = \"A4\"", "sheet = \"A3\"\nspacing = 1e300"));
    assert_eq!(
        d.message,
        "spacing (1e300 mm) leaves no room for pieces: the printable width is 410 mm"
    );
    let d = error(&MINIMAL.replace("sheet = \"A4\"", "sheet = [1e308, 1e308]"));
    assert_eq!(d.message, "the sheet size [1e308, 1e308] is not usable");
}

#[test]
fn sheet_smaller_than_margins() {
    let text = MINIMAL.replace("sheet = \"A4\"", "sheet = \"A3\"\nmargin = 200");
    let d = error(&text);
    assert_eq!(line(&d), 6);
    assert_eq!(d.message, "the sheet (420 × 297 mm) is smaller than its margins (2 × 200 mm)");
}

#[test]
fn spacing_wider_than_printable_area() {
    let text = MINIMAL.replace("sheet = \"A4\"", "sheet = [100, 100]\nmargin = 10\nspacing = 80");
    let d = error(&text);
    assert_eq!(line(&d), 7);
    assert!(d.message.contains("printable width is 80 mm"), "{d:#?}");
}

#[test]
fn unknown_sheet_name_lists_names() {
    let d = error(&MINIMAL.replace("\"A4\"", "\"A5\""));
    assert_eq!(line(&d), 5);
    for name in ["A4", "A3", "A2", "A1", "letter", "tabloid"] {
        assert!(help(&d).contains(name), "{d:#?}");
    }
}

#[test]
fn sheet_names_ignore_case() {
    let sheet = ok(&MINIMAL.replace("\"A4\"", "\"Tabloid\"")).paper.sheet;
    assert_eq!(sheet, SheetSize { width: 431.8, height: 279.4, name: Some("tabloid".into()) });
}

#[test]
fn custom_sheet() {
    let sheet = ok(&MINIMAL.replace("\"A4\"", "[812, 508]")).paper.sheet;
    assert_eq!(sheet, SheetSize { width: 812.0, height: 508.0, name: None });
}

#[test]
fn custom_sheet_out_of_range() {
    let d = error(&MINIMAL.replace("\"A4\"", "[20000, 0]"));
    assert_eq!(line(&d), 5);
}

#[test]
fn custom_sheet_needs_two_sides() {
    let d = error(&MINIMAL.replace("\"A4\"", "[812]"));
    assert_eq!(line(&d), 5);
}

#[test]
fn duplicate_model_names() {
    let text = format!("{MINIMAL}[[model]]\nname = \"m\"\nmesh = \"other.stl\"\n");
    let d = error(&text);
    assert_eq!(line(&d), 9);
    assert!(d.message.contains("`m`"), "{d:#?}");
    assert!(help(&d).contains("line 7"), "{d:#?}");
}

#[test]
fn unknown_mesh_extension() {
    let d = error(&MINIMAL.replace("m.obj", "m.3ds"));
    assert_eq!(line(&d), 7);
    assert!(help(&d).contains("format"), "{d:#?}");
    assert!(help(&d).contains(".ply and .off"), "{d:#?}");
}

#[test]
fn ply_and_off_by_extension_or_name() {
    assert_eq!(ok(&MINIMAL.replace("m.obj", "m.PLY")).models[0].format, MeshFormat::Ply);
    assert_eq!(ok(&MINIMAL.replace("m.obj", "m.off")).models[0].format, MeshFormat::Off);
    let named = MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.txt\"\nformat = \"off\"");
    assert_eq!(ok(&named).models[0].format, MeshFormat::Off);
    let d = error(&MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.obj\"\nformat = \"plyy\""));
    assert!(help(&d).contains("did you mean `ply`?"), "{d:#?}");
}

#[test]
fn repair_defaults_and_choices() {
    assert_eq!(ok(MINIMAL).models[0].repair, RepairOptions::default());
    assert_eq!(RepairOptions::default().min_part_faces, 3);
    let text = MINIMAL
        .replace("mesh = \"m.obj\"", "mesh = \"m.obj\"\nrepair = \"strict\"\nmin_part_faces = 1");
    let repair = ok(&text).models[0].repair;
    assert_eq!((repair.mode, repair.min_part_faces), (RepairMode::Strict, 1));
    let d = error(&MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.obj\"\nrepair = \"strikt\""));
    assert!(d.message.contains("unknown repair mode `strikt`"), "{d:#?}");
    assert!(help(&d).contains("did you mean `strict`?"), "{d:#?}");
    let d = error(&MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.obj\"\nmin_part_faces = 0"));
    assert!(d.message.contains("min_part_faces must be from 1 to 1000000"), "{d:#?}");
}

#[test]
fn format_overrides_extension() {
    let text = MINIMAL.replace("mesh = \"m.obj\"", "mesh = \"m.mesh\"\nformat = \"stl\"");
    assert_eq!(ok(&text).models[0].format, MeshFormat::Stl);
    let text = MINIMAL.replace("m.obj", "M.GLB");
    assert_eq!(ok(&text).models[0].format, MeshFormat::Gltf);
}

#[test]
fn unknown_profile_lists_builtins() {
    let d = error(&format!("{MINIMAL}[cutter]\nprofile = \"plotter\"\n"));
    assert!(help(&d).contains("`laser`") && help(&d).contains("`drag-knife`"), "{d:#?}");
}

#[test]
fn several_errors_at_once() {
    let text = MINIMAL.replace("0.3", "-1").replace("\"A4\"", "\"A4\"\nmargin = -2");
    let diagnostics = errors(&text);
    assert_eq!(diagnostics.len(), 2, "{diagnostics:#?}");
    assert_eq!(diagnostics.iter().map(line).collect::<Vec<_>>(), vec![4, 6]);
}

#[test]
fn type_errors_in_several_tables_at_once() {
    let text =
        MINIMAL.replace("0.3", "\"thin\"").replace("\"m.obj\"", "\"m.obj\"\nscale = \"big\"");
    let diagnostics = errors(&text);
    assert_eq!(diagnostics.iter().map(line).collect::<Vec<_>>(), vec![4, 8], "{diagnostics:#?}");
}

#[test]
fn missing_model() {
    let d = error("[project]\nname = \"p\"\n[paper]\nthickness = 0.3\nsheet = \"A4\"\n");
    assert!(d.message.contains("[[model]]"), "{d:#?}");
    assert!(help(&d).contains("[[model]]\nmesh = "), "{d:#?}");
}

#[test]
fn empty_model_list() {
    let d =
        error("model = []\n[project]\nname = \"p\"\n[paper]\nthickness = 0.3\nsheet = \"A4\"\n");
    assert!(help(&d).contains("[[model]]"), "{d:#?}");
}

#[test]
fn missing_required_key() {
    let d = error(&MINIMAL.replace("thickness = 0.3\n", ""));
    assert!(d.message.contains("`thickness`"), "{d:#?}");
    assert!(help(&d).contains("thickness = "), "{d:#?}");
}

#[test]
fn syntax_error_points_at_it() {
    let d = error(&MINIMAL.replace("thickness = 0.3", "thickness = = 0.3"));
    assert_eq!(line(&d), 4);
}

#[test]
fn empty_names_are_errors() {
    let text = MINIMAL.replace("name = \"p\"", "name = \"\"").replace("mesh", "name = \" \"\nmesh");
    assert_eq!(errors(&text).iter().map(line).collect::<Vec<_>>(), vec![2, 7]);
}

#[test]
fn key_set_twice() {
    let d = error(&MINIMAL.replace("sheet = \"A4\"", "sheet = \"A4\"\nsheet = \"A3\""));
    assert_eq!((line(&d), d.message.as_str()), (6, "`sheet` is set twice"));
}

#[test]
fn negative_seed_face() {
    let d = error(&MINIMAL.replace("\"m.obj\"", "\"m.obj\"\nseed_face = -1"));
    assert_eq!(line(&d), 8);
}

/// The messages shown in `docs/manifest.md`.
#[test]
fn documented_messages() {
    let text = EXAMPLE
        .replace("thickness = 0.38", "thickness = -0.38")
        .replace("margin = 5.0", "margin = 200");
    let shown: Vec<String> = errors(&text).iter().map(ToString::to_string).collect();
    assert_eq!(
        shown,
        [
            "projects/sine/twofold.toml:6:13: error: thickness must be at least 0.01 mm (it is -0.38 mm)\n  \
             help: the paper thickness in mm: printer paper is about 0.1, card 0.2 to 0.4",
            "projects/sine/twofold.toml:9:10: error: the sheet (420 × 297 mm) is smaller than its \
             margins (2 × 200 mm)\n  help: make `margin` smaller or `sheet` larger",
        ]
    );
}

// `[output]`.

#[test]
fn output_formats_default_to_svg_and_pdf() {
    assert_eq!(ok(MINIMAL).output, Output::svg_and_pdf());
    let text = format!("{MINIMAL}[output]\nformats = [\"dxf\", \"svg\"]\n");
    assert_eq!(ok(&text).output.formats, [OutputFormat::Svg, OutputFormat::Dxf]);
    assert!(ok(&text).output.has(OutputFormat::Dxf));
    assert!(!ok(MINIMAL).output.has(OutputFormat::Dxf));
}

#[test]
fn unknown_and_repeated_output_formats_are_reported() {
    let text = format!("{MINIMAL}[output]\nformats = [\"svg\", \"dfx\", \"svg\"]\n");
    let problems = errors(&text);
    assert_eq!(problems.len(), 2, "{problems:#?}");
    assert!(problems[0].message.contains("output format `dfx`"), "{problems:#?}");
    assert!(help(&problems[0]).contains("`dxf`"), "{problems:#?}");
    assert!(problems[1].message.contains("`svg` is listed twice"), "{problems:#?}");
    let d = error(&format!("{MINIMAL}[output]\nformat = [\"dxf\"]\n"));
    assert!(help(&d).contains("`formats`"), "{d:#?}");
}

//! The command-line interface: one module per subcommand, and the rendering of diagnostics.
//! The library's stages know nothing of terminals; this is the only place that prints.

mod build;
mod check;
mod init;
mod report;
mod schema;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exit code: the build succeeded (warnings allowed).
pub const EXIT_OK: u8 = 0;
/// Exit code: the input (manifest, mesh) is wrong; the message says where.
pub const EXIT_INPUT: u8 = 1;
/// Exit code: bad command line, or a file could not be read or written.
pub const EXIT_USAGE_OR_IO: u8 = 2;
/// Exit code: twofold's own self-check failed (a bug).
pub const EXIT_INTERNAL: u8 = 3;

/// twofold: Double Shell paper models from 3D surfaces.
#[derive(Debug, Parser)]
#[command(name = "twofold", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Build the cut files (sheets, assembly sheet, report.json, layout.json).
    Build {
        /// The project manifest, or a folder holding a `twofold.toml`.
        #[arg(default_value = crate::manifest::FILE_NAME)]
        manifest: PathBuf,
        /// Output directory (default: `[project] out` of the manifest, `out/` beside it).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
        /// Also select each model's strips with every algorithm and print their figures.
        #[arg(long)]
        compare_algorithms: bool,
    },
    /// Check the manifest and the meshes without writing anything.
    Check {
        /// The project manifest, or a folder holding a `twofold.toml`.
        #[arg(default_value = crate::manifest::FILE_NAME)]
        manifest: PathBuf,
    },
    /// Start a project: write a commented starter `twofold.toml` and `twofold.schema.json`.
    Init {
        /// The project folder, created if missing.
        #[arg(default_value = ".")]
        dir: PathBuf,
        /// The mesh of the starter's `[[model]]` (OBJ, STL, glTF or GLB).
        #[arg(long)]
        mesh: Option<PathBuf>,
    },
    /// Print the manifest's JSON schema.
    Schema,
}

/// Runs the command line and returns the process exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { EXIT_USAGE_OR_IO } else { EXIT_OK });
        }
    };
    let code = match cli.command {
        Command::Build { manifest, out, quiet, compare_algorithms } => {
            build::run(&manifest, out.as_deref(), quiet, compare_algorithms)
        }
        Command::Check { manifest } => check::run(&manifest),
        Command::Init { dir, mesh } => init::run(&dir, mesh.as_deref()),
        Command::Schema => schema::run(),
    };
    ExitCode::from(code)
}

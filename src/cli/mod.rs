//! The command-line interface: one module per subcommand, and the rendering of diagnostics.
//! The library's stages know nothing of terminals; this is the only place that prints.

mod build;
mod check;
mod init;
mod progress;
mod report;
mod schema;
mod serve;
mod watch;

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

/// What `build` and `watch` build, where, and with which cache.
#[derive(Debug, clap::Args)]
struct Target {
    /// The project manifest, or a folder holding a `twofold.toml`.
    #[arg(default_value = crate::manifest::FILE_NAME)]
    manifest: PathBuf,
    /// Output directory (default: `[project] out` of the manifest, `out/` beside it).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Stage cache directory (default: `.twofold/cache/` beside the manifest).
    #[arg(long, value_name = "DIR", conflicts_with = "no_cache")]
    cache: Option<PathBuf>,
    /// Build every stage, reading and writing no cache.
    #[arg(long)]
    no_cache: bool,
}

impl Target {
    /// The stage cache that `--cache DIR` and `--no-cache` ask for.
    fn cache(&self) -> build::CacheChoice<'_> {
        match (&self.cache, self.no_cache) {
            (_, true) => build::CacheChoice::Off,
            (Some(dir), false) => build::CacheChoice::In(dir),
            (None, false) => build::CacheChoice::Default,
        }
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Build the cut files (sheets, assembly sheet, report.json, layout.json).
    Build {
        #[command(flatten)]
        target: Target,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
        /// Also select each model's strips with every algorithm and print their figures.
        #[arg(long)]
        compare_algorithms: bool,
        /// Print every stage, cached or built, and why each built one was not cached.
        #[arg(long)]
        explain: bool,
    },
    /// Build, then rebuild whenever the manifest or a file it names changes, until Ctrl-C.
    Watch {
        #[command(flatten)]
        target: Target,
        /// Print only the summary line of each build and errors.
        #[arg(long, short)]
        quiet: bool,
        /// Look at the files twice a second instead of waiting for change events (network
        /// drives, some containers).
        #[arg(long)]
        poll: bool,
        /// Serve a live page of the sheets, the shell in 3D and the assembly steps, updated at
        /// every rebuild (open the address it prints in a browser).
        #[arg(long)]
        serve: bool,
        /// The live page's port (0: any free port).
        #[arg(long, requires = "serve", default_value_t = serve::DEFAULT_PORT)]
        port: u16,
        /// The address the live page listens on; other machines can reach it only when this is
        /// not the loopback address.
        #[arg(long, requires = "serve", value_name = "ADDR", default_value = "127.0.0.1")]
        bind: std::net::IpAddr,
    },
    /// Remove the stage cache (`.twofold/cache/` beside the manifest, or `--cache DIR`).
    Clean {
        /// The project manifest, or a folder holding a `twofold.toml`.
        #[arg(default_value = crate::manifest::FILE_NAME)]
        manifest: PathBuf,
        /// The cache directory, if not the default.
        #[arg(long, value_name = "DIR")]
        cache: Option<PathBuf>,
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

/// `twofold clean`: removes the stage cache, only a directory that is one (has a
/// `CACHEDIR.TAG`).
fn clean(manifest: &std::path::Path, choice: build::CacheChoice<'_>) -> u8 {
    let manifest = build::manifest_file(manifest);
    let Some(dir) = build::cache_dir(&manifest, choice) else { return EXIT_OK };
    match crate::cache::clean(&dir) {
        Ok(true) => {
            eprintln!("removed the stage cache {}", dir.display());
            EXIT_OK
        }
        Ok(false) if !dir.exists() => {
            eprintln!("no stage cache at {}", dir.display());
            EXIT_OK
        }
        Ok(false) => {
            eprintln!(
                "{}: error: not a twofold cache (no CACHEDIR.TAG), left alone",
                dir.display()
            );
            EXIT_USAGE_OR_IO
        }
        Err(e) => {
            eprintln!("{}: error: cannot remove the stage cache: {e}", dir.display());
            EXIT_USAGE_OR_IO
        }
    }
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
        Command::Build { target, quiet, compare_algorithms, explain } => {
            let options = build::RunOptions { quiet, compare: compare_algorithms, explain };
            build::run(&target.manifest, target.out.as_deref(), target.cache(), options)
        }
        Command::Watch { target, quiet, poll, serve, port, bind } => watch::run(&watch::Settings {
            manifest: &target.manifest,
            out: target.out.as_deref(),
            cache: target.cache(),
            poll,
            quiet,
            serve: serve.then_some(std::net::SocketAddr::new(bind, port)),
        }),
        Command::Clean { manifest, cache } => {
            let choice =
                cache.as_deref().map_or(build::CacheChoice::Default, build::CacheChoice::In);
            clean(&manifest, choice)
        }
        Command::Check { manifest } => check::run(&manifest),
        Command::Init { dir, mesh } => init::run(&dir, mesh.as_deref()),
        Command::Schema => schema::run(),
    };
    ExitCode::from(code)
}

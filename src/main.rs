//! The `twofold` command: parses arguments, runs the subcommand, maps the outcome to the
//! documented exit codes (0 built, 1 the input is wrong, 2 usage or IO error, 3 internal error).

use std::process::ExitCode;

fn main() -> ExitCode {
    twofold::cli::main()
}

//! The `twofold` command: parses arguments, runs the subcommand, maps the outcome to the
//! documented exit codes (0 built, 1 the input is wrong, 2 usage or IO error, 3 internal error).

use std::process::ExitCode;

/// Many small, short-lived allocations on several threads: mimalloc serves them with less work
/// and returns more of the memory than the system allocator (the library leaves the choice to
/// the program).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    twofold::cli::main()
}

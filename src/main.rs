//! The `twofold` command: parses arguments, runs, maps the outcome to an exit code.
fn main() {}

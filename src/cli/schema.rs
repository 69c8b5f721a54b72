//! `twofold schema`: prints the manifest's JSON schema (the same text as
//! `schemas/twofold.schema.json`, which a test keeps fresh).

pub(super) fn run() -> u8 {
    print!("{}", crate::manifest::raw::schema_text());
    super::EXIT_OK
}

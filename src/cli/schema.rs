//! `twofold schema`: prints the manifest's JSON schema (the same text as
//! `schemas/twofold.schema.json`).

/// The schema as pretty JSON with a trailing newline.
pub fn text() -> String {
    let schema = schemars::schema_for!(crate::manifest::raw::Manifest);
    let mut text = serde_json::to_string_pretty(&schema).expect("schemas serialize");
    text.push('\n');
    text
}

pub(super) fn run() -> u8 {
    print!("{}", text());
    super::EXIT_OK
}

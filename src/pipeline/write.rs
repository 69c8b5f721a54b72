//! Writing a finished build to its output directory without ever leaving a damaged one.
//!
//! Nothing is written until the whole build has succeeded. Then every file is first written
//! beside its destination under a temporary name and renamed into place (a rename within one
//! directory is atomic), so a reader, or a crash, sees either the old file or the new one.
//! Sheet files of an earlier build that this build did not produce are removed last.

use std::fs;
use std::io::Write;
use std::path::Path;

use super::OutputFile;

/// Writes the outputs into `out_dir`, creating it if needed.
pub fn write_outputs(out_dir: &Path, outputs: &[OutputFile]) -> std::io::Result<()> {
    fs::create_dir_all(out_dir.join("sheets"))?;
    for file in outputs {
        let target = out_dir.join(&file.path);
        let dir = target.parent().unwrap_or(out_dir);
        fs::create_dir_all(dir)?;
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let temporary = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        {
            let mut f = fs::File::create(&temporary)?;
            f.write_all(&file.bytes)?;
            f.sync_all()?;
        }
        if let Err(e) = fs::rename(&temporary, &target) {
            let _ = fs::remove_file(&temporary);
            return Err(e);
        }
    }
    // Stale sheets of an earlier, larger build.
    let fresh: Vec<&Path> = outputs.iter().map(|f| f.path.as_path()).collect();
    for entry in fs::read_dir(out_dir.join("sheets"))? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let ours = name.starts_with('S') && (name.ends_with(".svg") || name.ends_with(".pdf"));
        let relative = Path::new("sheets").join(&name);
        if ours && !fresh.contains(&relative.as_path()) {
            fs::remove_file(entry.path())?;
        }
    }
    Ok(())
}

//! Writing a finished build to its output directory without ever leaving a damaged one.
//!
//! Nothing is written until the whole build has succeeded. Then every file is first written
//! beside its destination under a temporary name (and flushed); only when all of them are
//! written are they renamed into place, each rename atomic. A full disk or a permission error
//! therefore leaves the previous outputs untouched. Sheet files of an earlier build that this
//! build did not produce are removed last; nothing else in the directory is touched.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::OutputFile;

/// Writes the outputs into `out_dir`, creating it if needed.
pub fn write_outputs(out_dir: &Path, outputs: &[OutputFile]) -> std::io::Result<()> {
    fs::create_dir_all(out_dir.join("sheets"))?;
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::with_capacity(outputs.len());
    let result = stage_all(out_dir, outputs, &mut staged).and_then(|()| {
        for (temporary, target) in &staged {
            fs::rename(temporary, target)?;
        }
        Ok(())
    });
    if result.is_err() {
        for (temporary, _) in &staged {
            let _ = fs::remove_file(temporary);
        }
        return result;
    }
    remove_stale_sheets(out_dir, outputs)
}

/// Writes every output to a temporary file beside its target.
fn stage_all(
    out_dir: &Path,
    outputs: &[OutputFile],
    staged: &mut Vec<(PathBuf, PathBuf)>,
) -> std::io::Result<()> {
    for file in outputs {
        let target = out_dir.join(&file.path);
        let dir = target.parent().unwrap_or(out_dir);
        fs::create_dir_all(dir)?;
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let temporary = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        staged.push((temporary.clone(), target));
        let mut f = fs::File::create(&temporary)?;
        f.write_all(&file.bytes)?;
        f.sync_all()?;
    }
    Ok(())
}

/// Whether `name` is one of twofold's sheet files: `S<number>-<A|B>.<svg|pdf>`.
fn is_sheet_file(name: &str) -> bool {
    let Some(stem) = name.strip_suffix(".svg").or_else(|| name.strip_suffix(".pdf")) else {
        return false;
    };
    let Some(rest) = stem.strip_prefix('S') else { return false };
    let Some((number, layer)) = rest.split_once('-') else { return false };
    !number.is_empty()
        && number.bytes().all(|b| b.is_ascii_digit())
        && (layer == "A" || layer == "B")
}

/// Removes sheet files of an earlier, larger build.
fn remove_stale_sheets(out_dir: &Path, outputs: &[OutputFile]) -> std::io::Result<()> {
    let fresh: Vec<&Path> = outputs.iter().map(|f| f.path.as_path()).collect();
    for entry in fs::read_dir(out_dir.join("sheets"))? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let relative = Path::new("sheets").join(&name);
        if is_sheet_file(&name) && !fresh.contains(&relative.as_path()) {
            fs::remove_file(entry.path())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_sheet_files_count_as_stale() {
        for name in ["S1-A.svg", "S12-B.pdf"] {
            assert!(is_sheet_file(name), "{name}");
        }
        for name in ["Sketch.svg", "S1-C.svg", "S-A.svg", "S1-A.png", "notes.pdf", "S1A.svg"] {
            assert!(!is_sheet_file(name), "{name}");
        }
    }

    #[test]
    fn a_failed_write_leaves_the_previous_outputs() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        let old = [OutputFile { path: "report.json".into(), bytes: b"old".to_vec() }];
        write_outputs(out, &old).unwrap();
        // A directory where a new file must go makes staging fail half way.
        fs::create_dir_all(out.join("blocked.json")).unwrap();
        fs::write(out.join("blocked.json/keep"), b"x").unwrap();
        let new = [
            OutputFile { path: "report.json".into(), bytes: b"new".to_vec() },
            OutputFile { path: "blocked.json/keep/deeper".into(), bytes: b"new".to_vec() },
        ];
        assert!(write_outputs(out, &new).is_err());
        assert_eq!(fs::read(out.join("report.json")).unwrap(), b"old");
        let leftovers: Vec<_> = fs::read_dir(out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }
}

//! Writing a finished build to its output directory without ever leaving a damaged one.
//!
//! Nothing is written until the whole build has succeeded. Then, holding a lock on the
//! directory (so two builds of one project write one after the other, never interleaved):
//!
//! 1. every file whose bytes changed is written beside its destination under a temporary name
//!    and flushed; files that are already as they should be are left alone;
//! 2. a commit journal listing the renames is written and flushed;
//! 3. the temporary files are renamed into place (each rename atomic), and sheet files and
//!    the 3D preview of an earlier build that this build did not produce are removed;
//! 4. the journal is removed.
//!
//! A full disk or a kill before step 2 leaves the previous outputs untouched (the next write
//! removes the stray temporary files). A kill during step 3, a window of well under a
//! millisecond, leaves the journal: the next write completes it before anything else, so the
//! directory never stays a mix of two builds, and never holds a half-written file.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::OutputFile;
use crate::cache::Key;

/// The commit journal, in the output directory.
const JOURNAL: &str = ".twofold-commit";
/// The lock file, in the output directory.
const LOCK: &str = ".twofold-lock";
/// What the last write left: per output, its content hash, length and modification time.
const STAMP: &str = ".twofold-stamp";

/// Locks the output directory until the returned file is dropped.
fn lock(out_dir: &Path) -> std::io::Result<fs::File> {
    let lock =
        fs::OpenOptions::new().create(true).truncate(false).write(true).open(out_dir.join(LOCK))?;
    lock.lock()?;
    Ok(lock)
}

/// Writes the outputs into `out_dir`, creating it if needed.
pub fn write_outputs(out_dir: &Path, outputs: &[OutputFile]) -> std::io::Result<()> {
    fs::create_dir_all(out_dir.join("sheets"))?;
    let _lock = lock(out_dir)?;
    recover(out_dir)?;
    remove_temporaries(out_dir)?;
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::with_capacity(outputs.len());
    let result = stage_all(out_dir, outputs, &mut staged).and_then(|()| {
        let journal = Journal {
            renames: staged
                .iter()
                .map(|(t, target)| (relative(out_dir, t), relative(out_dir, target)))
                .collect(),
            outputs: outputs.iter().map(|f| f.path.clone()).collect(),
        };
        // The rename is the commit: a journal is whole or absent.
        let temporary = out_dir.join(temporary_name(JOURNAL));
        write_synced(&temporary, journal.to_text().as_bytes())?;
        fs::rename(&temporary, out_dir.join(JOURNAL))
    });
    if result.is_err() {
        for (temporary, _) in &staged {
            let _ = fs::remove_file(temporary);
        }
        return result;
    }
    recover(out_dir)?;
    let stamp: Vec<(PathBuf, Key)> =
        outputs.iter().map(|f| (f.path.clone(), Key::of(&f.bytes))).collect();
    write_stamp(out_dir, &stamp);
    Ok(())
}

/// Replaces one output file (atomically, under the lock), leaving every other as it is, if
/// every `(path, hash)` of `unchanged` is still as the last write left it ([`outputs_unchanged`],
/// checked under the lock, so a build writing in between is seen); returns whether it did.
pub fn replace_output_if(
    out_dir: &Path,
    file: &OutputFile,
    unchanged: &[(PathBuf, Key)],
) -> std::io::Result<bool> {
    let _lock = lock(out_dir)?;
    recover(out_dir)?;
    if !outputs_unchanged(out_dir, unchanged) {
        return Ok(false);
    }
    let target = out_dir.join(&file.path);
    let dir = target.parent().unwrap_or(out_dir);
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let temporary = dir.join(temporary_name(&name));
    write_synced(&temporary, &file.bytes)?;
    fs::rename(&temporary, &target)?;
    let mut stamp = read_stamp(out_dir).unwrap_or_default();
    stamp.retain(|(path, _)| *path != file.path);
    let mut entries: Vec<(PathBuf, Key)> = stamp.into_iter().map(|(p, s)| (p, s.hash)).collect();
    entries.push((file.path.clone(), Key::of(&file.bytes)));
    write_stamp(out_dir, &entries);
    Ok(true)
}

/// Whether every `(path, hash)` is in the output directory as the last write left it: the
/// stamp records that hash for it, and the file's length and modification time are still
/// those it had then (a file edited or replaced since has another).
pub fn outputs_unchanged(out_dir: &Path, expected: &[(PathBuf, Key)]) -> bool {
    let Some(stamp) = read_stamp(out_dir) else { return false };
    expected.iter().all(|(path, hash)| {
        stamp.iter().any(|(p, s)| {
            p == path && s.hash == *hash && file_state(&out_dir.join(path)) == Some(s.state)
        })
    })
}

/// A stamp entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Stamped {
    hash: Key,
    state: (u64, i128),
}

/// A file's length and modification time in nanoseconds.
fn file_state(path: &Path) -> Option<(u64, i128)> {
    let meta = fs::metadata(path).ok()?;
    let modified = meta.modified().ok()?;
    let nanos = match modified.duration_since(std::time::UNIX_EPOCH) {
        Ok(d) => d.as_nanos() as i128,
        Err(e) => -(e.duration().as_nanos() as i128),
    };
    Some((meta.len(), nanos))
}

/// Records each output's hash and its file's state. Best effort and not flushed: a stamp that
/// is missing, torn or stale only makes the next build run its (cached) stages.
fn write_stamp(out_dir: &Path, entries: &[(PathBuf, Key)]) {
    let mut text = String::from("twofold-stamp 1\n");
    for (path, hash) in entries {
        let Some((len, modified)) = file_state(&out_dir.join(path)) else { return };
        text.push_str(&format!("{}\t{len}\t{modified}\t{}\n", hash.hex(), path.display()));
    }
    text.push_str("end\n");
    let temporary = out_dir.join(temporary_name(STAMP));
    if fs::write(&temporary, text)
        .and_then(|()| fs::rename(&temporary, out_dir.join(STAMP)))
        .is_err()
    {
        let _ = fs::remove_file(&temporary);
        let _ = fs::remove_file(out_dir.join(STAMP));
    }
}

/// The stamp, if there is a whole one.
fn read_stamp(out_dir: &Path) -> Option<Vec<(PathBuf, Stamped)>> {
    let text = fs::read_to_string(out_dir.join(STAMP)).ok()?;
    let mut lines = text.lines();
    if lines.next()? != "twofold-stamp 1" {
        return None;
    }
    let mut entries = Vec::new();
    for line in lines {
        if line == "end" {
            return Some(entries);
        }
        let mut fields = line.splitn(4, '\t');
        let hex = fields.next()?;
        let len = fields.next()?.parse().ok()?;
        let modified = fields.next()?.parse().ok()?;
        let path = PathBuf::from(fields.next()?);
        let hash = Key::from_hex(hex)?;
        entries.push((path, Stamped { hash, state: (len, modified) }));
    }
    None
}

/// The renames and the full list of outputs of one write, as written to the journal.
struct Journal {
    /// (temporary, target), relative to the output directory.
    renames: Vec<(PathBuf, PathBuf)>,
    /// Every output of the build, relative (what stale-file removal keeps).
    outputs: Vec<PathBuf>,
}

impl Journal {
    /// One line per entry: `R\ttemporary\ttarget` or `O\tpath`.
    fn to_text(&self) -> String {
        let mut text = String::from("twofold-commit 1\n");
        for (temporary, target) in &self.renames {
            text.push_str(&format!("R\t{}\t{}\n", temporary.display(), target.display()));
        }
        for path in &self.outputs {
            text.push_str(&format!("O\t{}\n", path.display()));
        }
        text.push_str("end\n");
        text
    }

    /// The journal from its text; `None` if it is not one (never complete: it is written
    /// whole and renamed into place).
    fn from_text(text: &str) -> Option<Journal> {
        let mut lines = text.lines();
        if lines.next()? != "twofold-commit 1" {
            return None;
        }
        let mut journal = Journal { renames: Vec::new(), outputs: Vec::new() };
        for line in lines {
            if line == "end" {
                return Some(journal);
            }
            let mut fields = line.split('\t');
            match (fields.next()?, fields.next()?, fields.next()) {
                ("R", temporary, Some(target)) => {
                    journal.renames.push((temporary.into(), target.into()))
                }
                ("O", path, None) => journal.outputs.push(path.into()),
                _ => return None,
            }
        }
        None
    }
}

/// Completes a write the journal says was committed: renames what is still to rename, removes
/// stale sheets, then the journal. Nothing to do without a journal.
fn recover(out_dir: &Path) -> std::io::Result<()> {
    let path = out_dir.join(JOURNAL);
    let text = match fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
    };
    if let Some(journal) = Journal::from_text(&text) {
        for (temporary, target) in &journal.renames {
            let temporary = out_dir.join(temporary);
            if temporary.exists() {
                fs::rename(&temporary, out_dir.join(target))?;
            }
        }
        remove_stale_outputs(out_dir, &journal.outputs)?;
    }
    fs::remove_file(&path)
}

/// `path` below `dir`, relative to it.
fn relative(dir: &Path, path: &Path) -> PathBuf {
    path.strip_prefix(dir).unwrap_or(path).to_path_buf()
}

/// The temporary name of a staged output: hidden, unique to the process.
fn temporary_name(name: &str) -> String {
    format!(".{name}.tmp-{}", std::process::id())
}

/// Whether `name` is a temporary file of [`temporary_name`]'s form.
fn is_temporary(name: &str) -> bool {
    name.starts_with('.')
        && name
            .rsplit_once(".tmp-")
            .is_some_and(|(_, pid)| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
}

/// Removes temporary files a killed write left (the lock is held: no write is running).
fn remove_temporaries(out_dir: &Path) -> std::io::Result<()> {
    for dir in [out_dir.to_path_buf(), out_dir.join("sheets")] {
        for entry in fs::read_dir(&dir)? {
            let entry = entry?;
            if is_temporary(&entry.file_name().to_string_lossy()) && entry.path().is_file() {
                fs::remove_file(entry.path())?;
            }
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` and flushes it to disk.
fn write_synced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = fs::File::create(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Writes every output whose bytes changed to a temporary file beside its target.
fn stage_all(
    out_dir: &Path,
    outputs: &[OutputFile],
    staged: &mut Vec<(PathBuf, PathBuf)>,
) -> std::io::Result<()> {
    for file in outputs {
        let target = out_dir.join(&file.path);
        let dir = target.parent().unwrap_or(out_dir);
        fs::create_dir_all(dir)?;
        if fs::read(&target).is_ok_and(|old| old == file.bytes) {
            continue;
        }
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let temporary = dir.join(temporary_name(&name));
        staged.push((temporary.clone(), target));
        write_synced(&temporary, &file.bytes)?;
    }
    Ok(())
}

/// Whether `name` is one of twofold's sheet files: `S<number>-<A|B>.<svg|pdf>`.
fn is_sheet_file(name: &str) -> bool {
    let Some(stem) = [".svg", ".pdf", ".dxf"].iter().find_map(|suffix| name.strip_suffix(suffix))
    else {
        return false;
    };
    let Some(rest) = stem.strip_prefix('S') else { return false };
    let Some((number, layer)) = rest.split_once('-') else { return false };
    !number.is_empty()
        && number.bytes().all(|b| b.is_ascii_digit())
        && (layer == "A" || layer == "B")
}

/// Removes the sheet files of an earlier, larger build, and its 3D preview if this one has none.
fn remove_stale_outputs(out_dir: &Path, outputs: &[PathBuf]) -> std::io::Result<()> {
    let fresh: Vec<&Path> = outputs.iter().map(PathBuf::as_path).collect();
    let preview = Path::new(super::PREVIEW_FILE);
    if !fresh.contains(&preview) && out_dir.join(preview).is_file() {
        fs::remove_file(out_dir.join(preview))?;
    }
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
        for name in ["S1-A.svg", "S12-B.pdf", "S3-A.dxf"] {
            assert!(is_sheet_file(name), "{name}");
        }
        for name in
            ["Sketch.svg", "S1-C.svg", "S-A.svg", "S1-A.png", "notes.pdf", "S1A.svg", "S1-C.dxf"]
        {
            assert!(!is_sheet_file(name), "{name}");
        }
    }

    fn file(path: &str, bytes: &[u8]) -> OutputFile {
        OutputFile { path: path.into(), bytes: bytes.to_vec() }
    }

    #[test]
    fn unchanged_files_are_not_written_again() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        write_outputs(out, &[file("report.json", b"same"), file("layout.json", b"old")]).unwrap();
        // Replace the file by a hard link's twin: rewriting it would break the link.
        let report = out.join("report.json");
        let twin = out.join("twin");
        fs::hard_link(&report, &twin).unwrap();
        write_outputs(out, &[file("report.json", b"same"), file("layout.json", b"new")]).unwrap();
        assert_eq!(fs::read(out.join("layout.json")).unwrap(), b"new");
        fs::write(&twin, b"SAME").unwrap();
        assert_eq!(fs::read(&report).unwrap(), b"SAME", "still the same file: not rewritten");
        assert!(!out.join(JOURNAL).exists());
    }

    #[test]
    fn a_report_is_replaced_only_while_the_outputs_it_stands_for_are_unchanged() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        write_outputs(out, &[file("report.json", b"first"), file("layout.json", b"first")])
            .unwrap();
        let layout = [(PathBuf::from("layout.json"), Key::of(b"first"))];
        assert!(replace_output_if(out, &file("report.json", b"again"), &layout).unwrap());
        assert_eq!(fs::read(out.join("report.json")).unwrap(), b"again");
        // Another build wrote in between: the report of the first must not join its outputs.
        write_outputs(out, &[file("report.json", b"other"), file("layout.json", b"other")])
            .unwrap();
        assert!(!replace_output_if(out, &file("report.json", b"stale"), &layout).unwrap());
        assert_eq!(fs::read(out.join("report.json")).unwrap(), b"other");
    }

    #[test]
    fn a_write_killed_after_its_commit_is_completed_and_strays_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        let old = [
            file("report.json", b"old"),
            file("sheets/S1-A.svg", b"old"),
            file("sheets/S2-A.svg", b"old"),
        ];
        write_outputs(out, &old).unwrap();
        // A build staged two files and committed, then died after one rename.
        fs::write(out.join(".report.json.tmp-1"), b"new").unwrap();
        fs::write(out.join("sheets/S1-A.svg"), b"new").unwrap();
        let journal = Journal {
            renames: vec![
                (".report.json.tmp-1".into(), "report.json".into()),
                ("sheets/.S1-A.svg.tmp-1".into(), "sheets/S1-A.svg".into()),
            ],
            outputs: vec!["report.json".into(), "sheets/S1-A.svg".into()],
        };
        fs::write(out.join(JOURNAL), journal.to_text()).unwrap();
        // And an earlier one died before committing.
        fs::write(out.join("sheets/.S9-B.svg.tmp-77"), b"stray").unwrap();
        recover(out).unwrap();
        assert_eq!(fs::read(out.join("report.json")).unwrap(), b"new");
        assert_eq!(fs::read(out.join("sheets/S1-A.svg")).unwrap(), b"new");
        assert!(!out.join("sheets/S2-A.svg").exists(), "the committed build had one sheet");
        assert!(!out.join(JOURNAL).exists());
        write_outputs(out, &[file("report.json", b"newer")]).unwrap();
        assert!(!out.join("sheets/.S9-B.svg.tmp-77").exists(), "strays go at the next write");
        // A journal cut short is no commit.
        let text = journal.to_text();
        fs::write(out.join(JOURNAL), &text[..text.len() - 4]).unwrap();
        fs::write(out.join(".report.json.tmp-1"), b"torn").unwrap();
        recover(out).unwrap();
        assert_eq!(fs::read(out.join("report.json")).unwrap(), b"newer");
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

//! `twofold watch` driven by real file changes: the binary runs in the background on a copied
//! example while the test saves files as editors do, reading its summary lines from stderr.
//!
//! No test measures time: each waits for the next summary line up to [`DEADLINE`], and checks
//! that every change gives exactly one rebuild by matching the whole sequence of summary lines.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use crate::common::{copy_example, snapshot};

/// How long to wait for a build or an exit before calling it lost. The issue asks for a
/// rebuild within 2 s of a save (about 0.3 s here); a loaded CI machine gets five times that.
const DEADLINE: Duration = Duration::from_secs(10);

/// A running `twofold watch`, killed when dropped (a failed test leaves no process behind).
pub(crate) struct Watch {
    child: Child,
    lines: Receiver<String>,
    /// Every line of stderr so far, for failure messages.
    pub(crate) log: Vec<String>,
    /// The summary lines so far: `first build…`, `rebuilt after…`, `build failed after…`.
    outcomes: Vec<String>,
}

impl Watch {
    pub(crate) fn start(dir: &Path, extra: &[&str]) -> Watch {
        let mut child = Command::new(env!("CARGO_BIN_EXE_twofold"))
            .args(["watch", "twofold.toml"])
            .args(extra)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        let stderr = child.stderr.take().expect("stderr is piped");
        let (sender, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines() {
                let Ok(line) = line else { break };
                if sender.send(line).is_err() {
                    break;
                }
            }
        });
        Watch { child, lines, log: Vec::new(), outcomes: Vec::new() }
    }

    /// Waits for the next summary line and returns it.
    pub(crate) fn next_outcome(&mut self) -> String {
        let line = self.next_line("summary line", |line| is_outcome(line).then(|| line.into()));
        self.outcomes.push(line.clone());
        line
    }

    /// Waits for the next line of stderr that `wanted` takes, and returns what it gives; every
    /// line read goes to the log. `what` names it in the failure.
    fn next_line(&mut self, what: &str, wanted: impl Fn(&str) -> Option<String>) -> String {
        let deadline = Instant::now() + DEADLINE;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    let found = wanted(&line);
                    self.log.push(line);
                    if let Some(found) = found {
                        return found;
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    panic!("no {what} within {DEADLINE:?}; stderr:\n{}", self.log.join("\n"))
                }
                Err(RecvTimeoutError::Disconnected) => {
                    panic!("twofold watch exited; stderr:\n{}", self.log.join("\n"))
                }
            }
        }
    }

    /// The stderr lines after the summary line before `outcome`, up to `outcome`: what that
    /// build printed.
    fn log_since_outcome(&self, outcome: &str) -> String {
        let start = self.log.iter().rposition(|l| l == outcome).unwrap_or(0);
        let before = self.log[..start].iter().rposition(|l| is_outcome(l)).map_or(0, |i| i + 1);
        self.log[before..=start].join("\n")
    }

    /// Waits for the line that gives the live page's address (`--serve`) and returns the
    /// address.
    pub(crate) fn page_address(&mut self) -> String {
        self.next_line("live page address", |line| {
            line.strip_prefix("live page at ").map(str::to_string)
        })
    }

    /// Takes in the lines printed so far.
    pub(crate) fn drain(&mut self) {
        while let Ok(line) = self.lines.try_recv() {
            self.log.push(line);
        }
    }

    fn is_running(&mut self) -> bool {
        self.child.try_wait().expect("the child can be polled").is_none()
    }

    /// Sends SIGINT (Ctrl-C) and waits for the exit; reads the rest of stderr.
    fn interrupt(&mut self) -> ExitStatus {
        let sent = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(sent.success(), "kill -INT");
        let deadline = Instant::now() + DEADLINE;
        let status = loop {
            if let Some(status) = self.child.try_wait().expect("the child can be polled") {
                break status;
            }
            assert!(
                Instant::now() < deadline,
                "still running {DEADLINE:?} after Ctrl-C; stderr:\n{}",
                self.log.join("\n")
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        // The pipe is closed now: the reader thread ends.
        for line in self.lines.iter() {
            if is_outcome(&line) {
                self.outcomes.push(line.clone());
            }
            self.log.push(line);
        }
        status
    }
}

impl Drop for Watch {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn is_outcome(line: &str) -> bool {
    ["first build", "rebuilt after ", "build failed after "].iter().any(|p| line.starts_with(p))
}

/// Saves `path` as editors do: the new text goes to a temporary file in the same folder,
/// which is then renamed over the old one.
fn atomic_save(path: &Path, text: &str) {
    let temporary = path.with_file_name("mesh.tmp");
    std::fs::write(&temporary, text).unwrap();
    std::fs::rename(&temporary, path).unwrap();
}

/// The mesh with its first vertex raised by 1 mm.
fn moved_vertex(mesh: &Path) -> String {
    let text = std::fs::read_to_string(mesh).unwrap();
    assert!(text.contains("\nv -100 -100 40\n"), "the first vertex of the hypar");
    text.replacen("\nv -100 -100 40\n", "\nv -100 -100 41\n", 1)
}

#[test]
fn a_save_rebuilds_once_a_broken_manifest_keeps_the_outputs_and_ctrl_c_exits_cleanly() {
    let project = copy_example("hypar-110");
    let dir = project.path();
    let mut watch = Watch::start(dir, &[]);
    let first = watch.next_outcome();
    assert!(first.starts_with("first build: "), "{first}");
    let report_path = dir.join("out/report.json");
    let report = std::fs::read(&report_path).unwrap();

    // An editor's atomic save of the mesh: one rebuild, of what the changed geometry concerns.
    let mesh = dir.join("hypar.obj");
    let saved = Instant::now();
    atomic_save(&mesh, &moved_vertex(&mesh));
    let rebuilt = watch.next_outcome();
    eprintln!("save to summary line: {} ms", saved.elapsed().as_millis());
    assert!(rebuilt.starts_with("rebuilt after hypar.obj changed: "), "{rebuilt}");
    assert!(rebuilt.contains(" stages built, ") && rebuilt.ends_with(" sheets"), "{rebuilt}");
    assert_ne!(std::fs::read(&report_path).unwrap(), report, "report.json was written again");

    // A manifest broken mid-edit: the error is printed, nothing is written, the watch goes on.
    let outputs = snapshot(&dir.join("out"));
    let manifest = dir.join("twofold.toml");
    let good = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, good.replacen("[paper]", "[paper", 1)).unwrap();
    let failed = watch.next_outcome();
    // Naming only the manifest: the save above gave no second, late rebuild.
    assert_eq!(failed, "build failed after twofold.toml changed; the last good outputs are kept");
    let printed = watch.log_since_outcome(&failed);
    assert!(printed.contains("twofold.toml:4:") && printed.contains("error"), "{printed}");
    assert!(watch.is_running(), "the watcher is alive");
    assert_eq!(snapshot(&dir.join("out")), outputs, "the last good outputs are intact");

    // The next good save rebuilds.
    std::fs::write(&manifest, good.replacen("spacing = 2.0", "spacing = 3.0", 1)).unwrap();
    let fixed = watch.next_outcome();
    assert!(fixed.starts_with("rebuilt after twofold.toml changed: "), "{fixed}");
    assert_ne!(snapshot(&dir.join("out")), outputs, "the new spacing is written");

    let status = watch.interrupt();
    assert_eq!(status.code(), Some(0), "Ctrl-C exits cleanly; stderr:\n{}", watch.log.join("\n"));
    assert_eq!(watch.outcomes, [first, rebuilt, failed, fixed], "one build per change");
}

#[test]
fn a_model_added_is_watched_and_a_broken_mesh_keeps_the_outputs() {
    let project = copy_example("hypar-110");
    let dir = project.path();
    std::fs::create_dir(dir.join("parts")).unwrap();
    let second = dir.join("parts/second.obj");
    std::fs::copy(dir.join("hypar.obj"), &second).unwrap();
    let mut watch = Watch::start(dir, &["--quiet"]);
    let first = watch.next_outcome();
    assert!(first.starts_with("first build: "), "{first}");

    let manifest = dir.join("twofold.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let added = format!("{text}[[model]]\nname = \"second\"\nmesh = \"parts/second.obj\"\n");
    std::fs::write(&manifest, added).unwrap();
    let both = watch.next_outcome();
    assert!(both.starts_with("rebuilt after twofold.toml changed: "), "{both}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/report.json")).unwrap()).unwrap();
    assert_eq!(report["models"].as_array().unwrap().len(), 2);

    // The new model's folder is watched now.
    atomic_save(&second, &moved_vertex(&second));
    let moved = watch.next_outcome();
    assert!(moved.starts_with("rebuilt after parts/second.obj changed: "), "{moved}");

    // A mesh broken mid-export: the error names the line, the outputs stay.
    let outputs = snapshot(&dir.join("out"));
    let good = std::fs::read_to_string(&second).unwrap();
    atomic_save(&second, &format!("{good}f 1 2 999\n"));
    let failed = watch.next_outcome();
    assert_eq!(
        failed,
        "build failed after parts/second.obj changed; the last good outputs are kept"
    );
    let printed = watch.log_since_outcome(&failed);
    assert!(printed.contains("second.obj:") && printed.contains("999"), "{printed}");
    assert_eq!(snapshot(&dir.join("out")), outputs, "the last good outputs are intact");
    atomic_save(&second, &good);
    let fixed = watch.next_outcome();
    assert!(fixed.starts_with("rebuilt after parts/second.obj changed: "), "{fixed}");

    assert_eq!(watch.interrupt().code(), Some(0));
    assert_eq!(watch.outcomes, [first, both, moved, failed, fixed], "one build per change");
}

#[test]
fn polling_sees_an_atomic_save() {
    let project = copy_example("hypar-110");
    let dir = project.path();
    let mut watch = Watch::start(dir, &["--poll", "--quiet"]);
    let first = watch.next_outcome();
    assert!(first.starts_with("first build: "), "{first}");
    let mesh = dir.join("hypar.obj");
    let saved = Instant::now();
    atomic_save(&mesh, &moved_vertex(&mesh));
    let rebuilt = watch.next_outcome();
    eprintln!("save to summary line, polling: {} ms", saved.elapsed().as_millis());
    assert!(rebuilt.starts_with("rebuilt after hypar.obj changed: "), "{rebuilt}");
    assert_eq!(watch.interrupt().code(), Some(0));
    assert_eq!(watch.outcomes, [first, rebuilt], "one build per change");
}

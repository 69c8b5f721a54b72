//! `twofold watch --serve`: the live page's HTTP server, beside the watcher.
//!
//! It serves the page's own files (compiled into the binary from `serve/page/`), the state of
//! the builds (`/api/state`, and as Server-Sent Events on `/api/events`, one message when a
//! build starts and one when it ends) and the last good build's outputs under `/out/`, and
//! nothing else. An output is served only when the last good build wrote it, named by a
//! relative path of plain segments (no `..`, `.`, empty segment, backslash or NUL, after
//! percent-decoding), and only when the file, links resolved, is still inside the output
//! folder. On the loopback address (the default) it also answers only requests that name a
//! loopback host, so that a web page elsewhere cannot reach it through a DNS name of its own.
//!
//! The watch loop publishes; each request runs on a thread of its own (an event stream lives
//! as long as its page), so a slow client never holds up a build.

use std::io::Write;
use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::Duration;

use tiny_http::{Header, Method, Request, Response, Server};

/// The port `--serve` listens on unless `--port` says otherwise.
pub(super) const DEFAULT_PORT: u16 = 8321;

/// How often an idle event stream sends a comment, so that a page gone away is noticed.
const KEEP_ALIVE: Duration = Duration::from_secs(15);

/// The page's own files: URL path, content type, bytes.
const PAGE: [(&str, &str, &str); 4] = [
    ("/", "text/html; charset=utf-8", include_str!("serve/page/index.html")),
    ("/page/style.css", "text/css; charset=utf-8", include_str!("serve/page/style.css")),
    ("/page/app.js", "text/javascript; charset=utf-8", include_str!("serve/page/app.js")),
    ("/page/viewer.js", "text/javascript; charset=utf-8", include_str!("serve/page/viewer.js")),
];

/// What the page is told about the builds (`/api/state` and every event).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
struct State {
    /// Finished build attempts, good or failed; the page reloads when it changes.
    generation: u64,
    /// `"none"` before the first build ends, then `"ok"` or `"failed"` for the latest one.
    status: &'static str,
    /// Whether a build is running.
    building: bool,
    /// The latest build's summary line, as the terminal shows it.
    summary: String,
    /// The latest build's problems, without colours, when it failed.
    error: Option<String>,
    /// The generation of the last good build, whose outputs are served (0: none yet).
    outputs_generation: u64,
    /// The files of the last good build, relative to its output folder, sorted.
    outputs: Vec<String>,
}

/// The state and where the last good build's outputs are.
#[derive(Debug, Default)]
struct Published {
    state: State,
    /// Bumped at every publication (a build starting or ending): what event streams wait on.
    version: u64,
    /// The last good build's output folder.
    out_dir: Option<PathBuf>,
}

#[derive(Debug, Default)]
struct Shared {
    published: Mutex<Published>,
    changed: Condvar,
}

impl Shared {
    fn lock(&self) -> std::sync::MutexGuard<'_, Published> {
        self.published.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn publish(&self, change: impl FnOnce(&mut Published)) {
        let mut published = self.lock();
        change(&mut published);
        published.version += 1;
        self.changed.notify_all();
    }
}

/// The running server; the watch loop tells it about each build.
pub(super) struct LivePage {
    shared: Arc<Shared>,
    url: String,
}

impl LivePage {
    /// Listens on `address` (port 0: any free port) and answers in the background.
    pub fn start(address: SocketAddr) -> Result<LivePage, String> {
        let server = Server::http(address)
            .map_err(|e| format!("cannot serve the live page on {address}: {e}"))?;
        let local = server
            .server_addr()
            .to_ip()
            .ok_or_else(|| format!("cannot serve the live page on {address}"))?;
        let shared = Arc::new(Shared::default());
        let hosts = allowed_hosts(local);
        let serving = Arc::clone(&shared);
        std::thread::spawn(move || {
            for request in server.incoming_requests() {
                let shared = Arc::clone(&serving);
                let hosts = hosts.clone();
                std::thread::spawn(move || answer(request, &shared, hosts.as_deref()));
            }
        });
        let host = match local.ip() {
            IpAddr::V6(ip) => format!("[{ip}]"),
            IpAddr::V4(ip) => ip.to_string(),
        };
        Ok(LivePage { shared, url: format!("http://{host}:{}/", local.port()) })
    }

    /// The page's address.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// A build has started.
    pub fn building(&self) {
        self.shared.publish(|p| p.state.building = true);
    }

    /// A build wrote `outputs` (relative paths) into `out_dir`.
    pub fn built(&self, out_dir: &Path, outputs: &[PathBuf], summary: &str) {
        let mut names: Vec<String> = outputs.iter().filter_map(|p| url_path(p)).collect();
        names.sort();
        names.dedup();
        self.shared.publish(|p| {
            p.state = State {
                generation: p.state.generation + 1,
                status: "ok",
                building: false,
                summary: summary.into(),
                error: None,
                outputs_generation: p.state.generation + 1,
                outputs: names,
            };
            p.out_dir = Some(out_dir.to_path_buf());
        });
    }

    /// A build failed with `error`; the last good outputs stay served.
    pub fn failed(&self, error: &str, summary: &str) {
        self.shared.publish(|p| {
            p.state.generation += 1;
            p.state.status = "failed";
            p.state.building = false;
            p.state.summary = summary.into();
            p.state.error = Some(error.into());
        });
    }
}

/// A relative output path as the page names it: `/`-separated plain segments.
fn url_path(path: &Path) -> Option<String> {
    let segments: Option<Vec<&str>> = path
        .components()
        .map(|c| match c {
            std::path::Component::Normal(s) => s.to_str(),
            _ => None,
        })
        .collect();
    segments.map(|s| s.join("/")).filter(|s| !s.is_empty())
}

/// The `Host` headers a server on `local` answers: on loopback, only loopback names with its
/// port; elsewhere (`--bind`), any.
fn allowed_hosts(local: SocketAddr) -> Option<Vec<String>> {
    if !local.ip().is_loopback() {
        return None;
    }
    let port = local.port();
    Some(["127.0.0.1", "localhost", "[::1]"].iter().map(|host| format!("{host}:{port}")).collect())
}

/// Answers one request.
fn answer(request: Request, shared: &Shared, hosts: Option<&[String]>) {
    if let Some(hosts) = hosts {
        let host = request
            .headers()
            .iter()
            .find(|h| h.field.equiv("Host"))
            .map(|h| h.value.as_str().to_ascii_lowercase());
        if !host.is_some_and(|h| hosts.contains(&h)) {
            return respond(request, text(403, "this server answers only to its loopback address"));
        }
    }
    if !matches!(request.method(), Method::Get | Method::Head) {
        return respond(request, text(405, "only GET and HEAD"));
    }
    let path = request.url().split(['?', '#']).next().unwrap_or_default().to_string();
    if let Some(&(_, kind, body)) = PAGE.iter().find(|(p, ..)| *p == path) {
        return respond(request, bytes(200, kind, body.as_bytes().to_vec()));
    }
    match path.as_str() {
        "/api/state" => {
            let json = state_json(&shared.lock().state);
            respond(request, bytes(200, "application/json", json.into_bytes()));
        }
        "/api/events" => events(request, shared),
        _ => match path.strip_prefix("/out/") {
            Some(rest) => {
                let response = output(rest, shared);
                respond(request, response);
            }
            None => respond(request, text(404, "not found")),
        },
    }
}

fn state_json(state: &State) -> String {
    serde_json::to_string(state).unwrap_or_default()
}

type Answer = Response<std::io::Cursor<Vec<u8>>>;

fn respond(request: Request, response: Answer) {
    // The page went away: nothing to do.
    let _ = request.respond(response);
}

fn bytes(status: u16, kind: &str, body: Vec<u8>) -> Answer {
    let mut response = Response::from_data(body).with_status_code(status);
    for (field, value) in [("Content-Type", kind), ("Cache-Control", "no-store")] {
        if let Ok(header) = Header::from_bytes(field, value) {
            response.add_header(header);
        }
    }
    response
}

fn text(status: u16, message: &str) -> Answer {
    bytes(status, "text/plain; charset=utf-8", format!("{message}\n").into_bytes())
}

/// The relative output path a request under `/out/` names, decoded and checked: plain
/// segments only; `None` for anything that could lead elsewhere.
fn requested(rest: &str) -> Option<String> {
    let decoded = percent_decode(rest)?;
    let plain = !decoded.is_empty()
        && !decoded.contains(['\\', '\0', ':'])
        && decoded.split('/').all(|s| !s.is_empty() && s != "." && s != "..");
    plain.then_some(decoded)
}

/// `%xx` decoding to UTF-8; `None` for a malformed escape or bytes that are not UTF-8.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// An output of the last good build, read from its folder.
fn output(rest: &str, shared: &Shared) -> Answer {
    const UNKNOWN: &str = "not an output of this build";
    const OUTSIDE: &str = "outside the build's outputs";
    let Some(name) = requested(rest) else { return text(403, OUTSIDE) };
    let (file, out_dir) = {
        let published = shared.lock();
        match &published.out_dir {
            Some(dir) if published.state.outputs.binary_search(&name).is_ok() => {
                (dir.join(&name), dir.clone())
            }
            _ => return text(404, UNKNOWN),
        }
    };
    // A link in the output folder leading out of it is not followed.
    match (std::fs::canonicalize(&file), std::fs::canonicalize(&out_dir)) {
        (Ok(real), Ok(dir)) if real.starts_with(&dir) => match std::fs::read(&real) {
            Ok(body) => bytes(200, content_type(&file), body),
            Err(_) => text(404, UNKNOWN),
        },
        (Ok(_), Ok(_)) => text(403, OUTSIDE),
        _ => text(404, UNKNOWN),
    }
}

fn content_type(file: &Path) -> &'static str {
    match file.extension().and_then(|e| e.to_str()) {
        Some("svg") => "image/svg+xml",
        Some("pdf") => "application/pdf",
        Some("json") => "application/json",
        Some("glb") => "model/gltf-binary",
        Some("dxf") => "image/vnd.dxf",
        _ => "application/octet-stream",
    }
}

/// `/api/events`: the state now, then again at every publication, until the page goes away.
fn events(request: Request, shared: &Shared) {
    let mut writer = request.into_writer();
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n\
                Connection: close\r\n\r\n";
    if writer.write_all(head.as_bytes()).is_err() {
        return;
    }
    let mut seen = None;
    loop {
        let message = {
            let mut published = shared.lock();
            if seen == Some(published.version) {
                let (guard, _) = shared
                    .changed
                    .wait_timeout_while(published, KEEP_ALIVE, |p| seen == Some(p.version))
                    .unwrap_or_else(PoisonError::into_inner);
                published = guard;
            }
            if seen == Some(published.version) {
                ": still here\n\n".to_string()
            } else {
                seen = Some(published.version);
                format!("data: {}\n\n", state_json(&published.state))
            }
        };
        if writer.write_all(message.as_bytes()).and_then(|()| writer.flush()).is_err() {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_plain_relative_paths_name_an_output() {
        assert_eq!(requested("sheets/S1-A.svg").as_deref(), Some("sheets/S1-A.svg"));
        assert_eq!(requested("report.json").as_deref(), Some("report.json"));
        assert_eq!(requested("sheets%2FS1-A.svg").as_deref(), Some("sheets/S1-A.svg"));
        for bad in [
            "",
            "../twofold.toml",
            "sheets/../../etc/passwd",
            "%2e%2e/twofold.toml",
            "%2E%2E%2Ftwofold.toml",
            "/etc/passwd",
            "%2fetc/passwd",
            "sheets//S1-A.svg",
            "./report.json",
            "..\\twofold.toml",
            "C:/Windows",
            "report.json%00.svg",
            "%zz",
            "%c0%ae%c0%ae/x",
        ] {
            assert_eq!(requested(bad), None, "{bad}");
        }
    }

    #[test]
    fn output_paths_are_named_with_slashes() {
        assert_eq!(url_path(Path::new("sheets/S1-A.svg")).as_deref(), Some("sheets/S1-A.svg"));
        assert_eq!(url_path(Path::new("../x")), None);
        assert_eq!(url_path(Path::new("/x")), None);
    }

    #[test]
    fn on_loopback_only_loopback_hosts_are_answered() {
        let local: SocketAddr = "127.0.0.1:8321".parse().unwrap();
        let hosts = allowed_hosts(local).unwrap();
        assert!(hosts.contains(&"localhost:8321".to_string()));
        assert!(!hosts.contains(&"evil.example:8321".to_string()));
        assert_eq!(allowed_hosts("0.0.0.0:8321".parse().unwrap()), None);
    }
}

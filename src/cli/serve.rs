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
//! The watch loop publishes; each connection runs on a thread of its own (an event stream lives
//! as long as its page), so a slow client never holds up a build. The HTTP is the little a page
//! on this machine needs, written here on `std::net`: `GET` and `HEAD`, one request per
//! connection, every body sent whole with its length. (tiny_http 0.12 was tried first: under
//! load its connection pool left a connection accepted but never read, and a page's sixth file
//! never came.)

use std::io::{Read, Write};
use std::net::{IpAddr, SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::Duration;

/// The port `--serve` listens on unless `--port` says otherwise.
pub(super) const DEFAULT_PORT: u16 = 8321;

/// How often an idle event stream sends a comment, so that a page gone away is noticed.
const KEEP_ALIVE: Duration = Duration::from_secs(15);

/// How long a client may take to send its request.
const REQUEST_TIMEOUT: Duration = Duration::from_secs(10);

/// The longest request head read; a page's requests are a few hundred bytes.
const REQUEST_LIMIT: usize = 16 * 1024;

/// The page's own files: URL path, content type, bytes.
const PAGE: [(&str, &str, &str); 4] = [
    ("/", "text/html; charset=utf-8", include_str!("serve/page/index.html")),
    ("/page/style.css", "text/css; charset=utf-8", include_str!("serve/page/style.css")),
    ("/page/app.js", "text/javascript; charset=utf-8", include_str!("serve/page/app.js")),
    ("/page/viewer.js", "text/javascript; charset=utf-8", include_str!("serve/page/viewer.js")),
];

/// What the page is told about the builds (`/api/state` and every event).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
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

impl Default for State {
    /// Before the first build ends.
    fn default() -> Self {
        State {
            generation: 0,
            status: "none",
            building: false,
            summary: String::new(),
            error: None,
            outputs_generation: 0,
            outputs: Vec::new(),
        }
    }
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
        let cannot = |e: std::io::Error| {
            format!(
                "cannot serve the live page on {address}: {e}; choose another port with \
                 `--port N` (`--port 0`: any free port)"
            )
        };
        let listener = TcpListener::bind(address).map_err(cannot)?;
        let local = listener.local_addr().map_err(cannot)?;
        let shared = Arc::new(Shared::default());
        let hosts: Arc<Option<Vec<String>>> = Arc::new(allowed_hosts(local));
        let serving = Arc::clone(&shared);
        std::thread::spawn(move || {
            // A failed accept (the client gave up, too many open files) concerns that client.
            for stream in listener.incoming().flatten() {
                let (shared, hosts) = (Arc::clone(&serving), Arc::clone(&hosts));
                std::thread::spawn(move || connection(stream, &shared, hosts.as_deref()));
            }
        });
        // Every address (`--bind 0.0.0.0`) includes this machine's own: the address to open here.
        let host = match local.ip() {
            IpAddr::V4(ip) if ip.is_unspecified() => "127.0.0.1".to_string(),
            IpAddr::V6(ip) if ip.is_unspecified() => "[::1]".to_string(),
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

/// A request as the page sends it: what the server looks at.
#[derive(Debug, PartialEq)]
struct Request {
    method: String,
    /// The path and query, as sent.
    target: String,
    /// The `Host` header, lower-case.
    host: Option<String>,
}

/// Reads a request's head: its request line and headers, up to the blank line.
fn read_request(stream: &mut TcpStream) -> Option<Request> {
    stream.set_read_timeout(Some(REQUEST_TIMEOUT)).ok()?;
    // A page that stops reading is given up on, never waited for.
    stream.set_write_timeout(Some(REQUEST_TIMEOUT)).ok()?;
    let mut head = Vec::new();
    let mut chunk = [0; 1024];
    while !head.windows(4).any(|w| w == b"\r\n\r\n") {
        let n = stream.read(&mut chunk).ok()?;
        if n == 0 || head.len() + n > REQUEST_LIMIT {
            return None;
        }
        head.extend_from_slice(&chunk[..n]);
    }
    parse_request(std::str::from_utf8(&head).ok()?)
}

/// `GET /path HTTP/1.1`, then `Field: value` lines.
fn parse_request(head: &str) -> Option<Request> {
    let mut lines = head.split("\r\n");
    let mut first = lines.next()?.split(' ');
    let (method, target, version) = (first.next()?, first.next()?, first.next()?);
    if first.next().is_some() || !version.starts_with("HTTP/1.") {
        return None;
    }
    let host = lines.find_map(|line| {
        let (field, value) = line.split_once(':')?;
        field.eq_ignore_ascii_case("host").then(|| value.trim().to_ascii_lowercase())
    });
    Some(Request { method: method.into(), target: target.into(), host })
}

/// Answers one connection's request.
fn connection(mut stream: TcpStream, shared: &Shared, hosts: Option<&[String]>) {
    let Some(request) = read_request(&mut stream) else {
        return send(&mut stream, &text(400, "not an HTTP request"), false);
    };
    let head_only = request.method == "HEAD";
    if let Some(hosts) = hosts
        && !request.host.as_ref().is_some_and(|h| hosts.contains(h))
    {
        let refusal = text(403, "this server answers only to its loopback address");
        return send(&mut stream, &refusal, head_only);
    }
    if !matches!(request.method.as_str(), "GET" | "HEAD") {
        return send(&mut stream, &text(405, "only GET and HEAD"), head_only);
    }
    let path = request.target.split(['?', '#']).next().unwrap_or_default();
    if path == "/api/events" && !head_only {
        return events(stream, shared);
    }
    let answer = if let Some(&(_, kind, body)) = PAGE.iter().find(|(p, ..)| *p == path) {
        bytes(200, kind, body.as_bytes().to_vec())
    } else if path == "/api/state" {
        bytes(200, "application/json", state_json(&shared.lock().state).into_bytes())
    } else if let Some(rest) = path.strip_prefix("/out/") {
        output(rest, shared)
    } else {
        text(404, "not found")
    };
    send(&mut stream, &answer, head_only);
}

fn state_json(state: &State) -> String {
    serde_json::to_string(state).unwrap_or_default()
}

/// A response: status, content type, body.
#[derive(Debug)]
struct Answer {
    status: u16,
    kind: &'static str,
    body: Vec<u8>,
}

/// Writes a response and closes the connection (one request each).
fn send(stream: &mut TcpStream, answer: &Answer, head_only: bool) {
    let reason = match answer.status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        _ => "Method Not Allowed",
    };
    let head = format!(
        "HTTP/1.1 {} {reason}\r\nContent-Type: {}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        answer.status,
        answer.kind,
        answer.body.len()
    );
    let body: &[u8] = if head_only { &[] } else { &answer.body };
    // The page went away: nothing to do.
    let _ = stream.write_all(head.as_bytes()).and_then(|()| stream.write_all(body));
    let _ = stream.flush();
}

fn bytes(status: u16, kind: &'static str, body: Vec<u8>) -> Answer {
    Answer { status, kind, body }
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
fn events(mut writer: TcpStream, shared: &Shared) {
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
    fn a_request_head_gives_its_method_target_and_host() {
        let head =
            "GET /out/report.json?g=2 HTTP/1.1\r\nhost: LocalHost:8321\r\nAccept: */*\r\n\r\n";
        let request = parse_request(head).unwrap();
        assert_eq!(request.method, "GET");
        assert_eq!(request.target, "/out/report.json?g=2");
        assert_eq!(request.host.as_deref(), Some("localhost:8321"));
        assert_eq!(parse_request("GET / HTTP/1.0\r\n\r\n").unwrap().host, None);
        for bad in ["", "GET /\r\n\r\n", "GET / SPDY/3\r\n\r\n", "GET / x HTTP/1.1\r\n\r\n"] {
            assert_eq!(parse_request(bad), None, "{bad:?}");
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

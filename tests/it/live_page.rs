//! `twofold watch --serve`: the live page's server on a copied example, spoken to with raw
//! HTTP requests (so that paths reach it exactly as written, `..` and all): the page, the
//! state, the outputs, the event stream across a good and a broken save, and every request
//! that would lead outside the outputs refused.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use crate::common::copy_example;
use crate::watch::Watch;

/// How long a request or an event may take before the test calls it lost.
const DEADLINE: Duration = Duration::from_secs(20);

/// `host:port` of a printed address `http://host:port/`.
fn authority(url: &str) -> String {
    url.trim_start_matches("http://").trim_end_matches('/').to_string()
}

/// Sends `GET path` with `Host: host` and returns the status and body.
fn get_as(address: &str, host: &str, method: &str, path: &str) -> (u16, Vec<u8>) {
    let mut stream = TcpStream::connect(address).unwrap();
    stream.set_read_timeout(Some(DEADLINE)).unwrap();
    write!(stream, "{method} {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n")
        .unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).unwrap();
    let end = response.windows(4).position(|w| w == b"\r\n\r\n").expect("a header");
    let head = String::from_utf8_lossy(&response[..end]).to_ascii_lowercase();
    let status = head.split(' ').nth(1).and_then(|s| s.parse().ok()).expect("a status");
    let body = &response[end + 4..];
    if head.contains("\r\ntransfer-encoding: chunked") {
        (status, dechunked(body))
    } else {
        (status, body.to_vec())
    }
}

/// A chunked body's bytes: `size in hex CRLF bytes CRLF`, until a chunk of size 0.
fn dechunked(mut body: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let line = body.windows(2).position(|w| w == b"\r\n").expect("a chunk size");
        let size = std::str::from_utf8(&body[..line]).unwrap();
        let size = usize::from_str_radix(size.split(';').next().unwrap().trim(), 16).unwrap();
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&body[line + 2..line + 2 + size]);
        body = &body[line + 4 + size..];
    }
}

fn get(address: &str, path: &str) -> (u16, Vec<u8>) {
    get_as(address, address, "GET", path)
}

/// The event stream: one JSON state per `data:` line.
struct Events {
    reader: BufReader<TcpStream>,
}

impl Events {
    fn open(address: &str) -> Events {
        let mut stream = TcpStream::connect(address).unwrap();
        stream.set_read_timeout(Some(DEADLINE)).unwrap();
        write!(stream, "GET /api/events HTTP/1.1\r\nHost: {address}\r\n\r\n").unwrap();
        let mut reader = BufReader::new(stream);
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        assert!(line.starts_with("HTTP/1.1 200"), "{line}");
        loop {
            line.clear();
            reader.read_line(&mut line).unwrap();
            if line.to_ascii_lowercase().starts_with("content-type:") {
                assert!(line.contains("text/event-stream"), "{line}");
            }
            if line == "\r\n" {
                break;
            }
        }
        Events { reader }
    }

    /// The next state that satisfies `wanted`.
    fn until(&mut self, wanted: impl Fn(&serde_json::Value) -> bool) -> serde_json::Value {
        let deadline = Instant::now() + DEADLINE;
        let mut line = String::new();
        while Instant::now() < deadline {
            line.clear();
            if self.reader.read_line(&mut line).unwrap() == 0 {
                break;
            }
            if let Some(data) = line.strip_prefix("data: ") {
                let state: serde_json::Value = serde_json::from_str(data.trim()).unwrap();
                if wanted(&state) {
                    return state;
                }
            }
        }
        panic!("no such event within {DEADLINE:?}");
    }
}

#[test]
fn the_live_page_serves_the_outputs_and_follows_the_builds() {
    let project = copy_example("two-models");
    let dir = project.path();
    let mut watch = Watch::start(dir, &["--serve", "--port", "0"]);
    let url = watch.page_address();
    assert!(url.starts_with("http://127.0.0.1:"), "loopback by default: {url}");
    let address = authority(&url);
    let first = watch.next_outcome();
    assert!(first.starts_with("first build: "), "{first}");

    let (status, page) = get(&address, "/");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&page).contains("<html"), "the page");
    for asset in ["/page/app.js", "/page/viewer.js", "/page/style.css"] {
        assert_eq!(get(&address, asset).0, 200, "{asset}");
    }
    let (status, state) = get(&address, "/api/state?g=1");
    assert_eq!(status, 200);
    let state: serde_json::Value = serde_json::from_slice(&state).unwrap();
    assert_eq!(state["status"], "ok");
    assert_eq!(state["generation"], 1);
    let outputs: Vec<&str> =
        state["outputs"].as_array().unwrap().iter().map(|o| o.as_str().unwrap()).collect();
    // Serving writes the 3D preview whatever `[output] formats` says.
    assert!(
        outputs.contains(&"preview.glb") && outputs.contains(&"sheets/S1-A.svg"),
        "{outputs:?}"
    );
    for output in &outputs {
        let (status, body) = get(&address, &format!("/out/{output}"));
        assert_eq!(status, 200, "{output}");
        // Not assert_eq: a failure would print every byte.
        assert!(body == std::fs::read(dir.join("out").join(output)).unwrap(), "{output}");
    }

    // Nothing but the outputs and the page: not the manifest, the mesh or the system.
    for (path, expected) in [
        ("/out/../twofold.toml", 403),
        ("/out/%2e%2e/twofold.toml", 403),
        ("/out/%2E%2E%2Ftwofold.toml", 403),
        ("/out/sheets/..%2F..%2Ftwofold.toml", 403),
        ("/out//etc/passwd", 403),
        ("/out/%2Fetc%2Fpasswd", 403),
        ("/out/..\\twofold.toml", 403),
        ("/out/hypar.obj", 404),
        ("/out/.twofold-stamp", 404),
        ("/../twofold.toml", 404),
        ("/etc/passwd", 404),
        ("/page/../twofold.toml", 404),
        ("/twofold.toml", 404),
    ] {
        assert_eq!(get(&address, path).0, expected, "{path}");
    }
    // An output replaced by a link leading out of the folder is not followed.
    let layout = dir.join("out/layout.json");
    std::fs::remove_file(&layout).unwrap();
    std::os::unix::fs::symlink(dir.join("twofold.toml"), &layout).unwrap();
    assert_eq!(get(&address, "/out/layout.json").0, 403, "a link leading out");
    std::fs::remove_file(&layout).unwrap();
    // Another host name (DNS rebinding) and other methods are refused.
    assert_eq!(get_as(&address, "attacker.example", "GET", "/api/state").0, 403);
    assert_eq!(get_as(&address, &address, "POST", "/api/state").0, 405);

    // A save: the stream tells of the build starting and of its end, with the new outputs.
    let mut events = Events::open(&address);
    let now = events.until(|_| true);
    assert_eq!(now["generation"], 1, "the state at once");
    let manifest = dir.join("twofold.toml");
    let good = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, good.replacen("sheet = \"A4\"", "sheet = \"A3\"", 1)).unwrap();
    events.until(|s| s["building"] == true);
    let rebuilt = events.until(|s| s["generation"] == 2);
    assert_eq!(rebuilt["status"], "ok", "{rebuilt}");
    assert!(rebuilt["summary"].as_str().unwrap().starts_with("rebuilt after twofold.toml"));
    let (_, report) = get(&address, "/out/report.json");
    let report: serde_json::Value = serde_json::from_slice(&report).unwrap();
    assert_eq!(report["build"]["sheet_size"][0], 420.0, "A3 now");

    // A broken save: its error with the manifest's line, and the last good outputs still served.
    std::fs::write(&manifest, good.replacen("sheet = \"A4\"", "sheet = \"A3x\"", 1)).unwrap();
    let failed = events.until(|s| s["generation"] == 3);
    assert_eq!(failed["status"], "failed");
    let error = failed["error"].as_str().unwrap();
    assert!(error.contains("twofold.toml:6:9") && error.contains("A3x"), "{error}");
    assert!(!error.contains('\u{1b}'), "no terminal colours: {error}");
    assert_eq!(failed["outputs"], rebuilt["outputs"], "the last good outputs");
    assert_eq!(get(&address, "/out/report.json").0, 200);
    watch.next_outcome();
    watch.next_outcome();
}

#[test]
fn a_port_in_use_is_a_clear_error() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let project = copy_example("hypar-110");
    let run = crate::common::twofold(project.path(), &["watch", "--serve", "--port", &port]);
    assert_eq!(run.code, Some(2), "{}", run.stderr);
    assert!(run.stderr.contains("cannot serve the live page on 127.0.0.1:"), "{}", run.stderr);
    assert!(run.stderr.contains("--port"), "a hint: {}", run.stderr);
}

/// This machine's address on its network, if it has one (the route a datagram would take; no
/// packet is sent).
fn network_address() -> Option<std::net::IpAddr> {
    let socket = std::net::UdpSocket::bind("0.0.0.0:0").ok()?;
    socket.connect("192.0.2.1:9").ok()?;
    let ip = socket.local_addr().ok()?.ip();
    (!ip.is_loopback() && !ip.is_unspecified()).then_some(ip)
}

#[test]
fn the_page_is_on_loopback_unless_bind_says_otherwise() {
    let Some(ip) = network_address() else {
        eprintln!("this machine has no network address: nothing to reach the page from");
        return;
    };
    let project = copy_example("hypar-110");
    let mut watch = Watch::start(project.path(), &["--serve", "--port", "0", "--quiet"]);
    let port = authority(&watch.page_address()).rsplit(':').next().unwrap().to_string();
    watch.next_outcome();
    let outside = format!("{ip}:{port}");
    assert!(TcpStream::connect(&outside).is_err(), "{outside} answers by default");
    drop(watch);

    let mut watch =
        Watch::start(project.path(), &["--serve", "--port", "0", "--bind", "0.0.0.0", "--quiet"]);
    let url = watch.page_address();
    let port = authority(&url).rsplit(':').next().unwrap().to_string();
    watch.next_outcome();
    let outside = format!("{ip}:{port}");
    let (status, state) = get(&outside, "/api/state");
    assert_eq!(status, 200, "--bind 0.0.0.0 answers on {outside}");
    let state: serde_json::Value = serde_json::from_slice(&state).unwrap();
    assert_eq!(state["status"], "ok");
}

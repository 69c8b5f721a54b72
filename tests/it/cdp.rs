//! A small blocking Chrome DevTools Protocol client for browser tests: headless Chromium, one page.
//!
//! [`Browser::launch`] starts `/usr/bin/chromium` (or `$CHROMIUM`) headless in a process group of
//! its own with a fresh profile, creates a page through the browser's WebSocket, then talks to
//! that page over the page's own WebSocket. Every call has a deadline, so a test fails with a
//! message instead of hanging; dropping the [`Browser`] kills the process group and removes the
//! temporary directory (Chromium's stderr is in it while it runs).

use base64::Engine as _;
use serde_json::{Value, json};
use std::fs::{self, File};
use std::io::ErrorKind;
use std::net::{SocketAddr, TcpStream};
use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use tungstenite::{Message, WebSocket, protocol::WebSocketConfig};

/// How long Chromium may take to write `DevToolsActivePort`.
const STARTUP: Duration = Duration::from_secs(20);
/// How long one socket read may block before the call's deadline is checked again.
const READ_TICK: Duration = Duration::from_millis(100);

/// A headless Chromium with one page, driven over the DevTools protocol.
pub struct Browser {
    // Before `_process` (kept for its `Drop`), so the socket closes before Chromium is killed.
    ws: WebSocket<TcpStream>,
    _process: Process,
    next_id: u64,
    loads: u64,
    console_errors: Vec<String>,
    /// The deadline of one protocol call, and of [`Browser::navigate`] (30 s unless changed).
    pub timeout: Duration,
}

/// Chromium's process and temporary directory; dropping it kills the one and removes the other.
struct Process {
    child: Child,
    dir: PathBuf,
}

impl Drop for Process {
    fn drop(&mut self) {
        // The group's id is the child's pid, not reusable before the `wait` below reaps it.
        let group = format!("-{}", self.child.id());
        let _ = Command::new("kill").args(["-KILL", "--", &group]).stderr(Stdio::null()).status();
        let _ = self.child.kill();
        let _ = self.child.wait();
        for _ in 0..20 {
            if fs::remove_dir_all(&self.dir).is_ok() || !self.dir.exists() {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Browser {
    /// Starts headless Chromium and opens a blank page with a `width`×`height` CSS-pixel viewport.
    pub fn launch(width: u32, height: u32) -> Result<Browser, String> {
        static N: AtomicU32 = AtomicU32::new(0);
        let nanos = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
        let n = N.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("cdp-{}-{n}-{nanos}", std::process::id()));
        let child = spawn(&dir, width, height).inspect_err(|_| {
            let _ = fs::remove_dir_all(&dir);
        })?;
        // From here on an early return drops `process`: Chromium is killed, `dir` removed.
        let mut process = Process { child, dir };
        let (port, path) = wait_for_port(&process.dir, &mut process.child)?;
        let mut browser = Browser {
            ws: connect(port, &path)?,
            _process: process,
            next_id: 0,
            loads: 0,
            console_errors: Vec::new(),
            timeout: Duration::from_secs(30),
        };
        let target = browser.call("Target.createTarget", json!({"url": "about:blank"}))?;
        let id = target["targetId"].as_str().ok_or(format!("Target.createTarget: {target}"))?;
        browser.ws = connect(port, &format!("/devtools/page/{id}"))?;
        // Headless Chromium's window keeps ~87 px for browser UI nobody sees: pin the viewport.
        let metrics =
            json!({"width": width, "height": height, "deviceScaleFactor": 1, "mobile": false});
        browser.call("Emulation.setDeviceMetricsOverride", metrics)?;
        browser.call("Page.enable", json!({}))?;
        browser.call("Runtime.enable", json!({}))?;
        Ok(browser)
    }

    /// Sends `method` with `params` and returns the reply's `result`, reading past events.
    pub fn call(&mut self, method: &str, params: Value) -> Result<Value, String> {
        self.call_until(method, params, Instant::now() + self.timeout)
    }

    fn call_until(
        &mut self,
        method: &str,
        params: Value,
        deadline: Instant,
    ) -> Result<Value, String> {
        let start = Instant::now();
        self.next_id += 1;
        let id = self.next_id;
        let text = json!({"id": id, "method": method, "params": params}).to_string();
        self.ws.send(Message::text(text)).map_err(|e| format!("{method}: sending: {e}"))?;
        loop {
            let Some(msg) = self.next_message(deadline).map_err(|e| format!("{method}: {e}"))?
            else {
                return Err(format!("{method}: no reply within {:?}", start.elapsed()));
            };
            // Replies to earlier calls that timed out have other ids and are skipped too.
            if msg["id"].as_u64() == Some(id) {
                return match msg.get("error") {
                    Some(error) => Err(format!("{method}: protocol error {error}")),
                    None => Ok(msg["result"].clone()),
                };
            }
        }
    }

    /// Reads one message before `deadline` (`None` once it has passed), noting the events seen.
    fn next_message(&mut self, deadline: Instant) -> Result<Option<Value>, String> {
        while Instant::now() < deadline {
            let text = match self.ws.read() {
                Ok(Message::Text(text)) => text,
                Ok(_) => continue,
                Err(tungstenite::Error::Io(e))
                    if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) =>
                {
                    continue;
                }
                Err(e) => return Err(format!("reading from Chromium: {e}")),
            };
            let msg: Value =
                serde_json::from_str(&text).map_err(|e| format!("bad JSON from Chromium: {e}"))?;
            let params = &msg["params"];
            match msg["method"].as_str() {
                Some("Page.loadEventFired") => self.loads += 1,
                Some("Runtime.exceptionThrown") => {
                    self.console_errors.push(exception_text(&params["exceptionDetails"]))
                }
                Some("Runtime.consoleAPICalled") if params["type"] == "error" => {
                    let args = params["args"].as_array().map_or(&[][..], Vec::as_slice);
                    self.console_errors
                        .push(args.iter().map(remote_text).collect::<Vec<_>>().join(" "));
                }
                _ => {}
            }
            return Ok(Some(msg));
        }
        Ok(None)
    }

    /// Navigates to `url` and waits for the new document's `load` event (a same-document
    /// navigation, such as to a `#fragment`, returns at once).
    pub fn navigate(&mut self, url: &str) -> Result<(), String> {
        let start = Instant::now();
        let deadline = start + self.timeout;
        let loads = self.loads;
        let reply = self.call_until("Page.navigate", json!({"url": url}), deadline)?;
        if let Some(error) = reply["errorText"].as_str() {
            return Err(format!("navigating to {url}: {error}"));
        }
        while reply.get("loaderId").is_some() && self.loads == loads {
            if self.next_message(deadline)?.is_none() {
                return Err(format!(
                    "navigating to {url}: no load event within {:?}",
                    start.elapsed()
                ));
            }
        }
        Ok(())
    }

    /// Evaluates `expression` in the page, awaiting it if it is a promise, and returns its value
    /// as JSON (`undefined` as null). A thrown exception is an `Err` with its message and stack.
    pub fn evaluate(&mut self, expression: &str) -> Result<Value, String> {
        self.evaluate_until(expression, Instant::now() + self.timeout)?
    }

    /// [`Browser::evaluate`] with a deadline: the outer `Err` is the protocol's, the inner the page's.
    fn evaluate_until(
        &mut self,
        expression: &str,
        deadline: Instant,
    ) -> Result<Result<Value, String>, String> {
        let params = json!({"expression": expression, "returnByValue": true, "awaitPromise": true});
        let reply = self.call_until("Runtime.evaluate", params, deadline)?;
        Ok(match reply.get("exceptionDetails") {
            Some(details) => Err(format!("evaluating `{expression}`: {}", exception_text(details))),
            None => Ok(reply["result"].get("value").cloned().unwrap_or(Value::Null)),
        })
    }

    /// Evaluates `expression` every 50 ms until its value is truthy, and returns that value.
    ///
    /// Exceptions in the page count as "not yet"; after `timeout` the error shows the last value
    /// or exception.
    pub fn wait_for(&mut self, expression: &str, timeout: Duration) -> Result<Value, String> {
        let deadline = Instant::now() + timeout;
        let mut last = "no reply yet".to_string();
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Err(format!("waiting {timeout:?} for `{expression}`; last: {last}"));
            }
            match self.evaluate_until(expression, deadline.min(now + self.timeout)) {
                Ok(Ok(value)) if truthy(&value) => return Ok(value),
                Ok(Ok(value)) => last = value.to_string(),
                Ok(Err(exception)) => last = exception,
                // Cut short by this wait's own deadline: the loop's top reports the last news.
                Err(_) if Instant::now() >= deadline => {}
                Err(error) => return Err(error),
            }
            std::thread::sleep(
                Duration::from_millis(50).min(deadline.saturating_duration_since(now)),
            );
        }
    }

    /// Captures the viewport as a PNG file at `path`.
    pub fn screenshot(&mut self, path: &Path) -> Result<(), String> {
        let reply = self.call("Page.captureScreenshot", json!({"format": "png"}))?;
        let data = reply["data"].as_str().ok_or("Page.captureScreenshot: no data in the reply")?;
        let png = base64::engine::general_purpose::STANDARD
            .decode(data)
            .map_err(|e| format!("screenshot: {e}"))?;
        fs::write(path, png).map_err(|e| format!("writing {}: {e}", path.display()))
    }

    /// Uncaught exceptions and `console.error` messages seen so far, in order. Events are read
    /// only during calls: one logged after the last call shows up after the next one.
    pub fn console_errors(&self) -> Vec<String> {
        self.console_errors.clone()
    }
}

/// Creates `dir` with a profile and a stderr log in it, and starts Chromium there.
fn spawn(dir: &Path, width: u32, height: u32) -> Result<Child, String> {
    let profile = dir.join("profile");
    fs::create_dir_all(&profile).map_err(|e| format!("creating {}: {e}", profile.display()))?;
    let log = dir.join("stderr.log");
    let stderr = File::create(&log).map_err(|e| format!("creating {}: {e}", log.display()))?;
    let bin = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    Command::new(&bin)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run"])
        .args(["--disable-background-networking", "--disable-component-update", "--disable-sync"])
        .args(["--enable-unsafe-swiftshader", "--use-angle=swiftshader"])
        .arg(format!("--window-size={width},{height}"))
        .arg("--remote-debugging-port=0")
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("about:blank")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(stderr)
        .process_group(0)
        .spawn()
        .map_err(|e| format!("starting {bin}: {e}"))
}

/// Polls `DevToolsActivePort` for the port Chromium chose and its browser WebSocket's path.
fn wait_for_port(dir: &Path, child: &mut Child) -> Result<(u16, String), String> {
    let file = dir.join("profile/DevToolsActivePort");
    let stderr = || fs::read_to_string(dir.join("stderr.log")).unwrap_or_default();
    let start = Instant::now();
    while start.elapsed() < STARTUP {
        // Both lines, or the file is still being written.
        let text = fs::read_to_string(&file).unwrap_or_default();
        let mut lines = text.lines().map(str::trim);
        if let (Some(Ok(port)), Some(path)) = (lines.next().map(str::parse), lines.next()) {
            return Ok((port, path.to_string()));
        }
        if let Ok(Some(status)) = child.try_wait() {
            return Err(format!("Chromium exited ({status}) at start; its stderr:\n{}", stderr()));
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    Err(format!("no {} after {STARTUP:?}; Chromium's stderr:\n{}", file.display(), stderr()))
}

/// Opens the WebSocket at `path` on the port; its reads then time out every [`READ_TICK`].
fn connect(port: u16, path: &str) -> Result<WebSocket<TcpStream>, String> {
    let addr = SocketAddr::from(([127, 0, 0, 1], port));
    let url = format!("ws://{addr}{path}");
    let stream = TcpStream::connect_timeout(&addr, Duration::from_secs(5))
        .map_err(|e| format!("{url}: {e}"))?;
    let timeout = Some(Duration::from_secs(10));
    stream
        .set_read_timeout(timeout)
        .and_then(|()| stream.set_write_timeout(timeout))
        .map_err(|e| format!("{url}: {e}"))?;
    let _ = stream.set_nodelay(true);
    // A screenshot of a big page is one big message.
    let config =
        WebSocketConfig::default().max_message_size(Some(1 << 30)).max_frame_size(Some(1 << 30));
    let (ws, _) = tungstenite::client::client_with_config(url.as_str(), stream, Some(config))
        .map_err(|e| format!("WebSocket handshake with {url}: {e}"))?;
    ws.get_ref().set_read_timeout(Some(READ_TICK)).map_err(|e| format!("{url}: {e}"))?;
    Ok(ws)
}

/// The message of an `exceptionDetails`: the exception's description (message and stack), else
/// the thrown value, else the text.
fn exception_text(details: &Value) -> String {
    let exception = &details["exception"];
    let text = details["text"].as_str().unwrap_or("exception");
    match (exception["description"].as_str(), exception.get("value")) {
        (Some(description), _) => description.to_string(),
        (None, Some(value)) => format!("{text} {value}"),
        (None, None) => text.to_string(),
    }
}

/// A console argument as text: a string as it is, else its JSON value or its description.
fn remote_text(arg: &Value) -> String {
    match arg.get("value") {
        Some(Value::String(s)) => s.clone(),
        Some(value) => value.to_string(),
        None => arg["description"].as_str().or(arg["type"].as_str()).unwrap_or("?").to_string(),
    }
}

/// JavaScript's truthiness of a JSON value (`undefined` arrives as null).
fn truthy(value: &Value) -> bool {
    match value {
        Value::Null => false,
        Value::Bool(b) => *b,
        Value::Number(n) => n.as_f64().is_some_and(|f| f != 0.0),
        Value::String(s) => !s.is_empty(),
        Value::Array(_) | Value::Object(_) => true,
    }
}

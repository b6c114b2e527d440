//! A test client for `meshc lsp`: starts the binary, writes framed JSON-RPC to it and reads
//! whatever it sends on a thread, recording every diagnostics publication.
#![allow(dead_code)] // each test file uses its own part of it

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

/// How long any answer may take.
pub const WAIT: Duration = Duration::from_secs(60);

pub struct Client {
    pub child: Child,
    stdin: ChildStdin,
    incoming: Receiver<Value>,
    next_id: i64,
    /// The one document's URI: every publication must be for it.
    uri: &'static str,
    /// Diagnostics published so far: (version, diagnostics), in order.
    pub published: Vec<(Option<i64>, Vec<Value>)>,
}

impl Client {
    /// `meshc lsp --time-budget 10`, its standard error as given (not initialized yet).
    pub fn start(uri: &'static str, stderr: Stdio) -> Client {
        Client::start_binary(env!("CARGO_BIN_EXE_meshc"), uri, stderr)
    }

    /// [`start`](Self::start) with another `meshc` binary.
    pub fn start_binary(binary: &str, uri: &'static str, stderr: Stdio) -> Client {
        let mut child = Command::new(binary)
            .args(["lsp", "--time-budget", "10"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(stderr)
            .spawn()
            .expect("start meshc lsp");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, incoming) = mpsc::channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            loop {
                let mut length = None;
                loop {
                    let mut line = String::new();
                    if reader.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(n) = line.strip_prefix("Content-Length: ") {
                        length = n.parse::<usize>().ok();
                    }
                }
                let mut body = vec![0; length.expect("Content-Length header")];
                reader.read_exact(&mut body).expect("message body");
                let value: Value = serde_json::from_slice(&body).expect("JSON message");
                if tx.send(value).is_err() {
                    return;
                }
            }
        });
        Client {
            child,
            stdin,
            incoming,
            next_id: 1,
            uri,
            published: Vec::new(),
        }
    }

    pub fn send(&mut self, message: Value) {
        let body = message.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("write");
        self.stdin.flush().expect("flush");
    }

    pub fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// The next message from the server; a diagnostics publication is also recorded.
    pub fn receive(&mut self) -> Value {
        let message = self
            .incoming
            .recv_timeout(WAIT)
            .expect("the server answers within a minute");
        if message["method"] == "textDocument/publishDiagnostics" {
            let p = &message["params"];
            assert_eq!(p["uri"], self.uri);
            let diagnostics = p["diagnostics"].as_array().cloned().unwrap_or_default();
            self.published.push((p["version"].as_i64(), diagnostics));
        }
        message
    }

    /// Send a request and wait for its response: `Ok(result)` or `Err(error)`. An internal
    /// error (how the server reports a caught panic) fails the test.
    pub fn call(&mut self, method: &str, params: Value) -> Result<Value, Value> {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        loop {
            let m = self.receive();
            if m["id"] == id && m.get("method").is_none() {
                return match m.get("error") {
                    Some(e) => {
                        assert_ne!(e["code"], -32603, "{method} failed inside the server: {e}");
                        Err(e.clone())
                    }
                    None => Ok(m["result"].clone()),
                };
            }
        }
    }

    pub fn request(&mut self, method: &str, params: Value) -> Value {
        self.call(method, params)
            .unwrap_or_else(|e| panic!("{method} failed: {e}"))
    }
}

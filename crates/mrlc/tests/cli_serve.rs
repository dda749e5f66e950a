//! `mrlc serve` as a process: it listens where it says, survives clients
//! that hang up mid-answer, and refuses a bad preset before listening.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

struct Server {
    child: Child,
    addr: String,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `mrlc serve --port 0` and reads the address it prints.
fn start() -> Server {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mrlc"))
        .args(["serve", "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|rest| rest.split('/').next())
        .unwrap_or_else(|| panic!("no address in `{line}`"))
        .to_string();
    assert!(
        addr.starts_with("127.0.0.1:"),
        "loopback by default: {addr}"
    );
    Server { child, addr }
}

/// Sends a GET and returns the connection.
fn send(addr: &str, path: &str) -> TcpStream {
    let mut stream = TcpStream::connect(addr).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .unwrap();
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    stream
}

#[test]
fn the_server_survives_clients_that_hang_up_mid_answer() {
    let mut server = start();
    for _ in 0..3 {
        // Megabytes of trajectory; the client reads a few bytes and leaves.
        let mut stream = send(&server.addr, "/api/trajectory?t_end=1000&sample_rate=100");
        let mut start = [0u8; 16];
        stream.read_exact(&mut start).unwrap();
        drop(stream);
    }
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        server.child.try_wait().unwrap().is_none(),
        "the server died after a client hung up"
    );
    let mut answer = String::new();
    send(&server.addr, "/api/predict?kp=0.5&kd=0")
        .read_to_string(&mut answer)
        .unwrap();
    assert!(answer.starts_with("HTTP/1.1 200"), "{answer}");
    assert!(answer.contains("\"hurwitz_stable\":false"));
}

#[test]
fn a_bad_preset_is_refused_before_listening() {
    let out = Command::new(env!("CARGO_BIN_EXE_mrlc"))
        .args(["serve", "--port", "0", "--set", "fluid.viscosity_pa_s=-1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("fluid.viscosity_pa_s = -1"), "{stderr}");
    assert!(out.stdout.is_empty(), "nothing listened");
}

//! `srem bench soak` against a server in a process of its own: a short soak with a few quick
//! tabs (plans, cancels, executions, teaching, recordings, reconnects, malformed messages) gets
//! only the answers it expects, and its exit status says so.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use crate::kill_saves::{free_port, spawn_srem};

#[test]
fn a_short_soak_gets_only_the_answers_it_expects() {
    let dir = std::env::temp_dir().join(format!("srem-it-soak-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).expect("temp dir");
    let library = dir.join("concepts");
    srem::library_files::ensure_library_dir(&library).expect("library folder");
    let port = free_port().to_string();
    let (scenes, library) = (dir.to_str().expect("utf-8"), library.to_str().expect("utf-8"));
    let mut server = spawn_srem(&[
        "serve",
        "--bind",
        "127.0.0.1",
        "--port",
        &port,
        "--scenes",
        scenes,
        "--library",
        library,
    ]);
    let addr = format!("127.0.0.1:{port}");
    let started = Instant::now();
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "srem serve answers within 60 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = server.id().to_string();
    let status = srem::cli::main_from([
        "srem",
        "bench",
        "soak",
        "--minutes",
        "0.3",
        "--clients",
        "4",
        "--think-s",
        "0.05,0.6",
        "--idle-plans",
        "2",
        "--sample-s",
        "5",
        "--seed",
        "7",
        "--addr",
        &addr,
        "--pid",
        &pid,
    ]);
    server.kill().ok();
    server.wait().ok();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(status, ExitCode::SUCCESS, "the soak got only the answers it expects");
}

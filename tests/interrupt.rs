//! Honest interruption: SIGINT or SIGTERM stops a run at the end of a
//! step, writes what it recorded, marks it incomplete, and exits 130;
//! off a terminal a progress line reaches stderr.

#![cfg(unix)]

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Starts the full-size paper bar (about 40 s alone), waits until its
/// histories are on disk, sends `signal` and returns (exit code, stderr, out dir).
fn interrupted_run(signal: &str, tag: &str, at_least: Duration) -> (Option<i32>, String, std::path::PathBuf) {
    let out = common::tmp_dir(tag);
    let child = Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(["run", common::bar().to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    // Histories reach the partial file within seconds of the run's start.
    let partial = out.join("histories.csv.partial");
    let start = Instant::now();
    loop {
        let rows = std::fs::read_to_string(&partial).map(|t| t.lines().count()).unwrap_or(0);
        if rows > 10 {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "no histories on disk after 60 s");
        std::thread::sleep(Duration::from_millis(200));
    }
    while start.elapsed() < at_least {
        std::thread::sleep(Duration::from_millis(200));
    }
    let status = Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let o = child.wait_with_output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned(), out)
}

#[test]
fn sigint_and_sigterm_leave_readable_histories_marked_incomplete() {
    // SIGTERM after 6 s: by then a progress line is on stderr (a pipe here).
    for (signal, after) in [("INT", 0), ("TERM", 6)] {
        let (code, stderr, out) = interrupted_run(signal, &format!("interrupt-{signal}"), Duration::from_secs(after));
        if after > 0 {
            assert!(stderr.contains("progress: ") && stderr.contains(" steps/s, eta "), "no progress line off a terminal: {stderr}");
        }
        assert_eq!(code, Some(130), "SIG{signal}: {stderr}");
        assert!(stderr.contains("interrupted at t = ") && stderr.contains("marked \"complete\": false"), "{stderr}");
        // The three files, under their final names, agreeing with each other.
        let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["complete"], false);
        let (t_end, steps) = (summary["t_end"].as_f64().unwrap(), summary["steps"].as_u64().unwrap());
        assert!(steps > 0 && steps < 12563, "{steps}");
        let csv = std::fs::read_to_string(out.join("histories.csv")).unwrap();
        let rows: Vec<&str> = csv.lines().skip(1).collect();
        assert_eq!(rows.len() as u64, steps + 1, "every step and t = 0");
        let last_t: f64 = rows.last().unwrap().split(',').next().unwrap().parse().unwrap();
        assert!((last_t - t_end).abs() <= 1e-9 * t_end.max(1.0), "{last_t} against {t_end}");
        let h5 = out.join("result.h5");
        assert_eq!(demwave::io::h5::read_attr(&h5, "complete").unwrap().as_deref(), Some("0"));
        assert_eq!(demwave::io::h5::read_f64(&h5, "histories/t").unwrap().len(), rows.len());
        for stale in ["histories.csv.partial", "result.h5.partial", "summary.json.partial"] {
            assert!(!out.join(stale).exists(), "{stale} left behind");
        }
        eprintln!("SIG{signal}: stopped at t = {t_end:.4e} s after {steps} steps, {} rows readable", rows.len());
    }
}

#[test]
fn ctrl_c_stops_a_repl_advance_and_the_session_goes_on() {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(["repl", common::bar().to_str().unwrap(), "--set", "length=200", "--set", "height=5"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    // Far more steps than the test waits for (about 10 000 steps/s here).
    writeln!(stdin, "sim.advance(100000000)").unwrap();
    writeln!(stdin, "print(`after: t = ${{sim.t}}`)").unwrap();
    drop(stdin);
    std::thread::sleep(Duration::from_secs(3));
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let o = child.wait_with_output().unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(err.contains("repl:1:5: interrupted after ") && err.contains("of 100000000 steps"), "{err}");
    let t: f64 = out.lines().find_map(|l| l.strip_prefix("after: t = ")).expect("the next command ran").trim().parse().unwrap();
    assert!(t > 0.0, "the model advanced before the stop and kept its state: t = {t}");
    assert_eq!(o.status.code(), Some(2), "one failed command");
}

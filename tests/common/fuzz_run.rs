//! The fuzzers' runner (tests/fuzz.rs, tests/fuzz_surfaces.rs): the
//! binary started in a folder of its own under an address-space limit and
//! a wall-time bound, the crash texts, the diagnostic's form, and a pool of
//! workers over the cases.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The child's address-space limit, KiB (`ulimit -v`): 4 GiB.
pub const MEMORY_KIB: u64 = 4 << 20;
/// Cases run at once (the CI machine has 2 cores).
pub const WORKERS: usize = 2;
/// Failures listed in the assertion message (all are saved).
pub const SHOWN_FAILURES: usize = 20;

/// Text in stderr that means a crash, whatever the exit code.
pub const CRASH_TEXT: &[&str] = &["panicked", "has overflowed its stack", "fatal runtime error", "memory allocation of"];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Exit(i32),
    Signal(i32),
    Timeout,
}

pub struct Outcome {
    pub status: Status,
    pub stderr: Vec<u8>,
    /// The first MiB of stdout.
    pub stdout: Vec<u8>,
    pub seconds: f64,
}

impl Outcome {
    pub fn code(&self) -> Option<i32> {
        match self.status {
            Status::Exit(c) => Some(c),
            _ => None,
        }
    }

    pub fn stderr_text(&self) -> String {
        String::from_utf8_lossy(&self.stderr).to_string()
    }

    /// The first line of stderr.
    pub fn first_line(&self) -> String {
        self.stderr_text().lines().next().unwrap_or("").to_string()
    }

    /// The crash text stderr holds, if any.
    pub fn crash_text(&self) -> Option<&'static str> {
        let stderr = String::from_utf8_lossy(&self.stderr);
        CRASH_TEXT.iter().find(|t| stderr.contains(**t)).copied()
    }
}

/// How a child runs: its bound, its address space and its environment.
pub struct Limits {
    pub timeout: Duration,
    pub memory_kib: u64,
    /// Extra environment variables of the child.
    pub env: Vec<(String, OsString)>,
}

impl Limits {
    pub fn new(timeout: Duration) -> Self {
        Limits { timeout, memory_kib: MEMORY_KIB, env: Vec::new() }
    }

    pub fn with_env(mut self, name: &str, value: impl Into<OsString>) -> Self {
        self.env.push((name.to_string(), value.into()));
        self
    }
}

/// The cargo target folder (respects CARGO_TARGET_DIR).
pub fn target_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).parent().expect("target/tmp has a parent").to_path_buf()
}

/// Runs `demwave <args>` in `dir` under the limits, killed at the
/// deadline; stdout and stderr go to `capture` with the extensions
/// `stdout` and `stderr` (removed after), stdin is empty.
pub fn run(dir: &Path, capture: &Path, args: &[String], limits: &Limits) -> Outcome {
    let out_path = capture.with_extension("stdout");
    let err_path = capture.with_extension("stderr");
    let stdout = std::fs::File::create(&out_path).unwrap();
    let stderr = std::fs::File::create(&err_path).unwrap();
    let start = Instant::now();
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!("ulimit -v {} || exit 125; exec \"$0\" \"$@\"", limits.memory_kib))
        .arg(env!("CARGO_BIN_EXE_demwave"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr);
    for (k, v) in &limits.env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("start sh");
    let status = loop {
        if let Some(st) = child.try_wait().expect("wait for demwave") {
            use std::os::unix::process::ExitStatusExt;
            break match (st.code(), st.signal()) {
                (Some(c), _) => Status::Exit(c),
                (None, Some(s)) => Status::Signal(s),
                (None, None) => Status::Signal(-1),
            };
        }
        if start.elapsed() > limits.timeout {
            let _ = child.kill();
            let _ = child.wait();
            break Status::Timeout;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let seconds = start.elapsed().as_secs_f64();
    let stderr = std::fs::read(&err_path).unwrap_or_default();
    let mut stdout = std::fs::read(&out_path).unwrap_or_default();
    stdout.truncate(1 << 20);
    let _ = std::fs::remove_file(&out_path);
    let _ = std::fs::remove_file(&err_path);
    Outcome { status, stderr, stdout, seconds }
}

/// `LINE:COL: message` (after `file:`).
pub fn located(rest: &str) -> bool {
    fn digits(s: &str) -> Option<&str> {
        let n = s.bytes().take_while(u8::is_ascii_digit).count();
        (n > 0).then(|| &s[n..])
    }
    digits(rest).and_then(|r| r.strip_prefix(':')).and_then(digits).and_then(|r| r.strip_prefix(": ")).is_some_and(|m| !m.trim().is_empty())
}

/// The first line of an exit 2's stderr is a diagnostic: `error:
/// message`, or one of `files` followed by `:LINE:COL: message` or `:
/// message`.
pub fn well_formed(first: &str, files: &[&str]) -> bool {
    if first.strip_prefix("error: ").is_some_and(|m| !m.trim().is_empty()) {
        return true;
    }
    files.iter().any(|f| {
        first
            .strip_prefix(f)
            .and_then(|r| r.strip_prefix(':'))
            .is_some_and(|r| located(r) || r.strip_prefix(' ').is_some_and(|m| !m.trim().is_empty() && !m.starts_with(' ')))
    })
}

pub fn status_key(s: &Status) -> String {
    match s {
        Status::Exit(c) => format!("exit {c}"),
        Status::Signal(s) => format!("signal {s}"),
        Status::Timeout => "timeout".into(),
    }
}

pub fn clip(s: &str, n: usize) -> String {
    if s.chars().count() > n {
        format!("{}...", s.chars().take(n).collect::<String>())
    } else {
        s.to_string()
    }
}

pub fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(v) => v.trim().parse().unwrap_or_else(|_| panic!("{name}={v}: not a number")),
        Err(_) => default,
    }
}

/// `work` applied to every item by `workers` threads taking the next one
/// in turn; the results in the items' order.
pub fn in_parallel<T: Sync, R: Send>(items: &[T], workers: usize, work: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(k) else { break };
                let r = work(item);
                results.lock().unwrap()[k] = Some(r);
            });
        }
    });
    results.into_inner().unwrap().into_iter().map(|r| r.expect("every item ran")).collect()
}

//! Running `demwave` in a folder and checking a failure's message (the
//! script tests).

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

pub fn demwave(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).current_dir(dir).output().unwrap()
}

/// `demwave repl ARGS` in `dir`, `input` piped to it (no terminal: no
/// prompts).
pub fn repl(args: &[&str], dir: &Path, input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_demwave"))
        .arg("repl")
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit code 2, no panic, and every fragment in stderr.
pub fn assert_bad(o: &Output, fragments: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code {:?}, stderr:\n{e}", o.status.code());
    assert!(!e.contains("panicked"), "panic:\n{e}");
    for f in fragments {
        assert!(e.contains(f), "missing `{f}` in:\n{e}");
    }
}

//! The harness of the bad-input tests (`tests/bad_input*.rs`): each case
//! writes a tiny scene into its own folder under the system temp folder and
//! runs the `demwave` binary there, so messages name `scene.dem`.

use std::path::PathBuf;
use std::process::{Command, Output};

pub const SCENE: &str = "scene.dem";

/// A valid scene that checks in milliseconds; the cases below break it in
/// one place each.
pub const BASE: &str = "\
material rock {
  density = 2500 kg/m3
  E_c     = 1e9 Pa
}
pack ground {
  pattern = A
  box     = (0, 0, 10, 2)
  radius  = 0.25
}
run {
  duration = 0.01 s
}
";

/// One case: a fresh folder holding `scene.dem` (and any table files).
pub struct Case {
    pub dir: PathBuf,
    pub text: String,
}

impl Case {
    pub fn new(name: &str, text: &str) -> Case {
        let dir = std::env::temp_dir().join(format!("demwave-bad-input-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(SCENE), text).unwrap();
        Case { dir, text: text.to_string() }
    }

    pub fn file(self, name: &str, text: &str) -> Case {
        std::fs::write(self.dir.join(name), text).unwrap();
        self
    }

    pub fn demwave(&self, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).current_dir(&self.dir).output().expect("run demwave")
    }

    /// `demwave check scene.dem [extra...]`
    pub fn check(&self, extra: &[&str]) -> Outcome<'_> {
        let mut args = vec!["check", SCENE];
        args.extend_from_slice(extra);
        Outcome { case: self, out: self.demwave(&args) }
    }

    /// `demwave run --quiet --out <dir>/out scene.dem`: errors found while
    /// building the model.
    pub fn run(&self) -> Outcome<'_> {
        let out = self.dir.join("out");
        let out = out.to_str().unwrap();
        Outcome { case: self, out: self.demwave(&["run", "--quiet", "--out", out, SCENE]) }
    }

    /// `scene.dem:LINE:COL:` of `needle`, which must occur once in the scene.
    pub fn at(&self, needle: &str) -> String {
        assert_eq!(self.text.matches(needle).count(), 1, "`{needle}` must occur once in the scene");
        self.nth(needle, 1)
    }

    /// `scene.dem:LINE:COL:` of the `n`-th (1-based) occurrence of `needle`.
    pub fn nth(&self, needle: &str, n: usize) -> String {
        let offset = self.text.match_indices(needle).nth(n - 1).unwrap_or_else(|| panic!("no occurrence {n} of `{needle}`")).0;
        location(&self.text, offset)
    }

    /// `scene.dem:LINE:COL:` of `needle` inside the only occurrence of `context`.
    pub fn within(&self, context: &str, needle: &str) -> String {
        assert_eq!(self.text.matches(context).count(), 1, "`{context}` must occur once in the scene");
        let offset = self.text.find(context).unwrap() + context.find(needle).expect("needle inside its context");
        location(&self.text, offset)
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub fn location(text: &str, offset: usize) -> String {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() + 1;
    format!("{SCENE}:{line}:{col}:")
}

pub struct Outcome<'a> {
    pub case: &'a Case,
    pub out: Output,
}

impl Outcome<'_> {
    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.out.stderr).into_owned()
    }

    /// Exit code 0.
    pub fn succeeds(self) {
        assert_eq!(self.out.status.code(), Some(0), "expected success\nstderr:\n{}", self.stderr());
        let _ = std::fs::remove_dir_all(&self.case.dir);
    }

    /// Exit code 2, no panic, and every fragment in stderr.
    pub fn fails_with(self, fragments: &[&str]) {
        let stderr = self.stderr();
        let stdout = String::from_utf8_lossy(&self.out.stdout);
        assert!(!stderr.contains("panicked"), "demwave panicked:\n{stderr}");
        assert_eq!(self.out.status.code(), Some(2), "expected exit code 2\nstdout:\n{stdout}\nstderr:\n{stderr}");
        for f in fragments {
            assert!(stderr.contains(f), "stderr lacks `{f}`:\n{stderr}");
        }
        let _ = std::fs::remove_dir_all(&self.case.dir);
    }
}

/// `BASE` with lines appended.
pub fn base_with(extra: &str) -> String {
    format!("{BASE}{extra}")
}

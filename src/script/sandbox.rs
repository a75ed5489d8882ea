//! What scripts may touch on disk: reads below the script's folder or the
//! working directory, writes below the output root; imports only from the
//! embedded stdlib or the script's folder.

use std::cell::Cell;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use rhai::{Engine, EvalAltResult, Module, Position, Scope, Shared};

use crate::diag::line_col;
use crate::io::files::{self, real_path, ReadAccess};

pub const STDLIB: &[(&str, &str)] =
    &[("ratio_iteration", include_str!("../../stdlib/ratio_iteration.rhai")), ("post", include_str!("../../stdlib/post.rhai"))];

pub use crate::io::files::normalise;

#[derive(Clone, Debug)]
pub struct Sandbox {
    /// Folder of the script (or scene): relative paths start here.
    pub base: PathBuf,
    /// Writes allowed only below this folder.
    pub out_root: PathBuf,
    /// What may be read (see [`Sandbox::access`]), resolved once.
    access: ReadAccess,
}

impl Sandbox {
    pub fn new(base: &Path, out_root: &Path) -> Self {
        let (base, out_root) = (real_path(base), real_path(out_root));
        let access = ReadAccess::below(&[base.clone(), normalise(Path::new(".")), out_root.clone()]);
        Sandbox { base, out_root, access }
    }

    /// A path as a script wrote it, relative to the script's folder.
    pub fn resolve(&self, p: &str) -> PathBuf {
        normalise(&self.base.join(p))
    }

    /// What a script, and every scene it loads or runs, may read: files
    /// below the script's folder, the working directory or the output
    /// root, judged by their real paths (a symlink that leads outside is
    /// refused).
    pub fn access(&self) -> ReadAccess {
        self.access.clone()
    }

    /// The real path of a file a script may read.
    pub fn readable(&self, p: &str) -> Result<PathBuf, Box<EvalAltResult>> {
        if p.is_empty() {
            return Err("an empty path names no file".into());
        }
        self.access.check(&self.resolve(p)).map_err(|e| format!("cannot read `{p}`: {e}").into())
    }

    /// Where a script may write `p`: below the output root, its real path
    /// (symlinks in the existing part resolved) included.
    pub fn writable(&self, p: &str) -> Result<PathBuf, Box<EvalAltResult>> {
        if p.trim().is_empty() {
            return Err("an empty path names no file or folder to write".into());
        }
        let full = normalise(&self.out_root.join(p));
        if !(full.starts_with(&self.out_root) && real_path(&full).starts_with(&self.out_root)) {
            return Err(format!("`{p}` is outside the output folder {}", self.out_root.display()).into());
        }
        if full == self.out_root {
            return Err(format!("`{p}` is the output folder itself, not a file in it: name a file, e.g. `results.csv`").into());
        }
        if full.is_dir() || p.ends_with('/') {
            return Err(format!("`{p}` is a folder, not a file: name a file in it, e.g. `{}/results.csv`", p.trim_end_matches('/')).into());
        }
        Ok(full)
    }
}

/// Imports from the stdlib (by name) or from `.rhai` files below the
/// script's folder (by real path); nothing else. An import of a module
/// that is still being imported (a script importing itself, or A
/// importing B importing A) is refused with the cycle.
pub struct SandboxResolver {
    pub sandbox: Sandbox,
    /// The modules being imported now, outermost first.
    importing: RefCell<Vec<String>>,
}

impl SandboxResolver {
    pub fn new(sandbox: Sandbox) -> Self {
        SandboxResolver { sandbox, importing: RefCell::new(Vec::new()) }
    }

    fn load(&self, path: &str, pos: Position) -> Result<(String, String), Box<EvalAltResult>> {
        let name = path.trim_start_matches("stdlib/").trim_end_matches(".rhai");
        if let Some((_, text)) = STDLIB.iter().find(|(n, _)| *n == name) {
            return Ok((text.to_string(), format!("stdlib/{name}.rhai")));
        }
        let refuse = |m: String| Box::new(EvalAltResult::ErrorRuntime(m.into(), pos));
        let rel = if path.ends_with(".rhai") { path.to_string() } else { format!("{path}.rhai") };
        let full = self.sandbox.resolve(&rel);
        if !full.starts_with(&self.sandbox.base) {
            return Err(refuse(format!(
                "cannot import `{path}`: it is outside the script's folder (only the stdlib and files beside the script)"
            )));
        }
        let inside = ReadAccess::below(std::slice::from_ref(&self.sandbox.base));
        let real = match inside.check(&full) {
            Ok(real) => real,
            Err(_) if !full.exists() => return Err(Box::new(EvalAltResult::ErrorModuleNotFound(path.to_string(), pos))),
            Err(e) => return Err(refuse(format!("cannot import `{path}`: {e}"))),
        };
        let source = real.display().to_string();
        let text = script_text(&real, &source).map_err(|e| refuse(format!("cannot import `{path}`: {e}")))?;
        Ok((text, source))
    }
}

/// Largest script or module file read (bytes).
pub const MAX_SCRIPT_BYTES: u64 = 4 << 20;

/// A script's or module's text: a regular file of at most
/// [`MAX_SCRIPT_BYTES`], UTF-8. The error names the file as `shown`, and
/// text that is not UTF-8 at its line and column.
pub fn script_text(path: &Path, shown: &str) -> Result<String, String> {
    let bytes = ReadAccess::anywhere().read(path, MAX_SCRIPT_BYTES).map_err(|e| format!("{shown}: cannot read the script: {e}"))?;
    files::utf8(bytes).map_err(|e| {
        let (line, col) = line_col(&e.lossy, e.offset);
        format!("{shown}:{line}:{col}: byte 0x{:02X} is not UTF-8 text; a script must be UTF-8", e.byte)
    })
}

/// Modules imported inside one another at most (a chain, not a cycle).
const MAX_IMPORT_DEPTH: usize = 16;

impl rhai::ModuleResolver for SandboxResolver {
    fn resolve(&self, engine: &Engine, _source: Option<&str>, path: &str, pos: Position) -> Result<Shared<Module>, Box<EvalAltResult>> {
        let (text, source) = self.load(path, pos)?;
        let refuse = |m: String| Box::new(EvalAltResult::ErrorRuntime(m.into(), pos));
        {
            let importing = self.importing.borrow();
            if let Some(k) = importing.iter().position(|s| *s == source) {
                let cycle: Vec<&str> = importing[k..].iter().map(|s| s.as_str()).chain([source.as_str()]).collect();
                return Err(refuse(format!("import cycle: {}", cycle.join(" imports "))));
            }
            if importing.len() >= MAX_IMPORT_DEPTH {
                return Err(refuse(format!("imports nested more than {MAX_IMPORT_DEPTH} deep")));
            }
        }
        let mut ast = engine.compile(&text).map_err(|e| Box::new(EvalAltResult::ErrorInModule(source.clone(), Box::new(e.into()), pos)))?;
        ast.set_source(source.as_str());
        self.importing.borrow_mut().push(source);
        let m = Module::eval_ast_as_new(Scope::new(), &ast, engine);
        self.importing.borrow_mut().pop();
        Ok(Shared::new(m?))
    }
}

/// Wall-clock guard: script time since `reset`, minus time in native calls.
#[derive(Debug)]
pub struct Guard {
    start: Cell<Instant>,
    native: Cell<Duration>,
    pub limit: Cell<f64>,
    /// The [`ticks`] value at the last look at the clock.
    seen: Cell<u64>,
}

impl Guard {
    pub fn new(limit: f64) -> Rc<Self> {
        Rc::new(Guard { start: Cell::new(Instant::now()), native: Cell::new(Duration::ZERO), limit: Cell::new(limit), seen: Cell::new(0) })
    }
    pub fn reset(&self) {
        self.start.set(Instant::now());
        self.native.set(Duration::ZERO);
    }
    pub fn add_native(&self, d: Duration) {
        self.native.set(self.native.get() + d);
    }
    pub fn exceeded(&self) -> bool {
        self.start.get().elapsed().saturating_sub(self.native.get()).as_secs_f64() > self.limit.get()
    }
    /// Whether the limit is passed, looking at the clock only when a tick
    /// has gone by since the last look: cheap enough to ask after every
    /// operation, so that a few slow built-in calls (each bounded by the
    /// engine's size limits) cannot run far past the limit between looks.
    pub fn exceeded_now(&self) -> bool {
        let now = ticks();
        if now == self.seen.get() {
            return false;
        }
        self.seen.set(now);
        self.exceeded()
    }
}

/// A counter that a background thread advances every few milliseconds:
/// reading it costs an atomic load, where reading the clock costs a system
/// call's worth. Started on first use; one per process, and it holds no
/// model state.
fn ticks() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::sync::OnceLock;
    static TICKS: AtomicU64 = AtomicU64::new(1);
    static STARTED: OnceLock<()> = OnceLock::new();
    STARTED.get_or_init(|| {
        let _ = std::thread::Builder::new().name("demwave-ticks".into()).stack_size(64 << 10).spawn(|| loop {
            std::thread::sleep(Duration::from_millis(5));
            TICKS.fetch_add(1, Ordering::Relaxed);
        });
    });
    TICKS.load(Ordering::Relaxed)
}

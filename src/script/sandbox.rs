//! What scripts may touch on disk: reads below the script's folder or the
//! working directory, writes below the output root; imports only from the
//! embedded stdlib or the script's folder.

use std::cell::Cell;
use std::path::{Component, Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use rhai::{Engine, EvalAltResult, Module, Position, Scope, Shared};

pub const STDLIB: &[(&str, &str)] =
    &[("ratio_iteration", include_str!("../../stdlib/ratio_iteration.rhai")), ("post", include_str!("../../stdlib/post.rhai"))];

/// Lexically normalised absolute path (no file-system access, so it works
/// for files that do not exist yet).
pub fn normalise(p: &Path) -> PathBuf {
    let abs = if p.is_absolute() { p.to_path_buf() } else { std::env::current_dir().unwrap_or_default().join(p) };
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}

#[derive(Clone, Debug)]
pub struct Sandbox {
    /// Folder of the script (or scene): relative paths start here.
    pub base: PathBuf,
    /// Writes allowed only below this folder.
    pub out_root: PathBuf,
}

impl Sandbox {
    pub fn new(base: &Path, out_root: &Path) -> Self {
        Sandbox { base: normalise(base), out_root: normalise(out_root) }
    }

    pub fn resolve(&self, p: &str) -> PathBuf {
        normalise(&self.base.join(p))
    }

    pub fn readable(&self, p: &str) -> Result<PathBuf, Box<EvalAltResult>> {
        let full = self.resolve(p);
        let cwd = normalise(Path::new("."));
        if full.starts_with(&self.base) || full.starts_with(&cwd) || full.starts_with(&self.out_root) {
            Ok(full)
        } else {
            Err(format!("`{p}` is outside the folders a script may read ({} and {})", self.base.display(), cwd.display()).into())
        }
    }

    pub fn writable(&self, p: &str) -> Result<PathBuf, Box<EvalAltResult>> {
        let full = normalise(&self.out_root.join(p));
        if full.starts_with(&self.out_root) {
            Ok(full)
        } else {
            Err(format!("`{p}` is outside the output folder {}", self.out_root.display()).into())
        }
    }
}

/// Imports from the stdlib (by name) or from `.rhai` files below the
/// script's folder; nothing else.
pub struct SandboxResolver {
    pub sandbox: Sandbox,
}

impl rhai::ModuleResolver for SandboxResolver {
    fn resolve(&self, engine: &Engine, _source: Option<&str>, path: &str, pos: Position) -> Result<Shared<Module>, Box<EvalAltResult>> {
        let name = path.trim_start_matches("stdlib/").trim_end_matches(".rhai");
        let (text, source) = if let Some((_, text)) = STDLIB.iter().find(|(n, _)| *n == name) {
            (text.to_string(), format!("stdlib/{name}.rhai"))
        } else {
            let rel = if path.ends_with(".rhai") { path.to_string() } else { format!("{path}.rhai") };
            let full = self.sandbox.resolve(&rel);
            if !full.starts_with(&self.sandbox.base) {
                return Err(Box::new(EvalAltResult::ErrorRuntime(
                    format!("cannot import `{path}`: it is outside the script's folder (only the stdlib and files beside the script)")
                        .into(),
                    pos,
                )));
            }
            let text = std::fs::read_to_string(&full).map_err(|_| Box::new(EvalAltResult::ErrorModuleNotFound(path.to_string(), pos)))?;
            (text, full.display().to_string())
        };
        let mut ast = engine.compile(&text).map_err(|e| Box::new(EvalAltResult::ErrorInModule(source.clone(), Box::new(e.into()), pos)))?;
        ast.set_source(source.as_str());
        let m = Module::eval_ast_as_new(Scope::new(), &ast, engine)?;
        Ok(Shared::new(m))
    }
}

/// Wall-clock guard: script time since `reset`, minus time in native calls.
#[derive(Debug)]
pub struct Guard {
    start: Cell<Instant>,
    native: Cell<Duration>,
    pub limit: Cell<f64>,
}

impl Guard {
    pub fn new(limit: f64) -> Rc<Self> {
        Rc::new(Guard { start: Cell::new(Instant::now()), native: Cell::new(Duration::ZERO), limit: Cell::new(limit) })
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
}

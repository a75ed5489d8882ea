//! demwave: 2D particle (DEM) simulation of seismic waves with dynamic
//! artificial boundaries. See README.md and docs/.

pub mod bench;
pub mod boundary;
pub mod build;
pub mod io;
pub mod lang;
pub mod measure;
pub mod model;
pub mod physics;
pub mod plan;
pub mod post;
pub mod scene;
pub mod script;
pub mod signal;
pub mod study;
pub mod waves;

pub use plan::run::{RunError, RunOptions};

/// Compiles a checked scene, its callbacks as Rhai script stages, its
/// `measured` wave speeds measured first (`measure::resolve`; the plan
/// prints them).
/// A scene's callbacks as Rhai stages, run with the whole API.
const SCRIPT_CALLBACKS: script::callback_stages::ScriptCallbacks =
    script::callback_stages::ScriptCallbacks { make_engine: script::full_engine::new_engine };

pub fn compile(scene: &scene::Scene) -> Result<plan::compile::Compiled, lang::Diag> {
    let (scene, notes) = measure::resolve(scene)?;
    let mut c = plan::compile::compile(&scene, &SCRIPT_CALLBACKS)?;
    c.plan.folded.extend(notes);
    Ok(c)
}

/// Compiles a checked scene as [`compile`] does, but with eq. 11's
/// estimates standing in for `measured` speeds (`demwave check`: nothing
/// is run; the speeds change no count and no time step).
pub fn compile_unmeasured(scene: &scene::Scene) -> Result<plan::compile::Compiled, lang::Diag> {
    plan::compile::compile(scene, &SCRIPT_CALLBACKS)
}

/// Compiles and runs a checked scene, as [`compile`].
pub fn run(scene: &scene::Scene, opts: &RunOptions) -> Result<plan::run::Outcome, RunError> {
    let mut c = compile(scene).map_err(RunError::Input)?;
    plan::run::run_compiled(scene, &mut c, opts)
}

/// Goes on with the stopped run whose checkpoint is in `dir`
/// (`demwave resume`), compiling its scene as [`compile`].
pub fn resume(dir: &std::path::Path, opts: &RunOptions) -> Result<(scene::Scene, plan::run::Outcome), RunError> {
    plan::run::resume(dir, opts, &compile)
}

/// Loads a scene with `--set` style overrides (`"NAME=VALUE"`), for tests
/// and embedding. Errors are rendered `file:line:col: message`.
pub fn load_scene(path: &std::path::Path, sets: &[&str]) -> Result<scene::Scene, String> {
    let overrides = parse_sets(sets)?;
    lang::load(path, &overrides).map_err(|(d, text)| d.render(&path.to_string_lossy(), &text))
}

/// A scene's text (named `name` in messages) checked with `--set` style
/// overrides, for the study and the bench, which carry their scenes in the
/// binary. Errors are rendered `name:line:col: message`.
pub fn check_scene(name: &str, text: &str, sets: impl IntoIterator<Item = impl AsRef<str>>) -> Result<scene::Scene, String> {
    let overrides = parse_sets(sets)?;
    lang::check(name, text, &overrides).map_err(|d| d.render(name, text))
}

/// `"NAME=VALUE"` strings as overrides.
fn parse_sets(sets: impl IntoIterator<Item = impl AsRef<str>>) -> Result<Vec<(String, String)>, String> {
    sets.into_iter().map(|s| lang::parse_override(s.as_ref())).collect()
}

//! demwave: 2D particle (DEM) simulation of seismic waves with dynamic
//! artificial boundaries. See README.md and docs/.

pub mod bench;
pub mod boundary;
pub mod build;
pub mod io;
pub mod lang;
pub mod model;
pub mod physics;
pub mod plan;
pub mod scene;
pub mod script;
pub mod study;
pub mod waves;

pub use plan::run::{RunError, RunOptions};

/// Compiles a checked scene, its callbacks as Rhai script stages.
pub fn compile(scene: &scene::Scene) -> Result<plan::compile::Compiled, lang::Diag> {
    plan::compile::compile(scene, &script::callback_stages::ScriptCallbacks)
}

/// Compiles and runs a checked scene, its callbacks as Rhai script stages.
pub fn run(scene: &scene::Scene, opts: &RunOptions) -> Result<plan::run::Outcome, RunError> {
    plan::run::run(scene, opts, &script::callback_stages::ScriptCallbacks)
}

/// Loads a scene with `--set` style overrides (`"NAME=VALUE"`), for tests
/// and embedding. Errors are rendered `file:line:col: message`.
pub fn load_scene(path: &std::path::Path, sets: &[&str]) -> Result<scene::Scene, String> {
    let overrides: Vec<(String, String)> = sets.iter().map(|s| lang::parse_override(s)).collect::<Result<_, _>>()?;
    lang::load(path, &overrides).map_err(|(d, text)| d.render(&path.to_string_lossy(), &text))
}

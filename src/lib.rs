//! demwave: 2D particle (DEM) simulation of seismic waves with dynamic
//! artificial boundaries. See README.md and docs/.

pub mod assembly;
pub mod bench;
pub mod boundary;
pub mod comm;
pub mod damping;
pub mod diag;
pub mod fracture;
pub mod io;
pub mod lang;
pub mod ledger;
pub mod localize;
pub mod measure;
pub mod model;
pub mod physics;
pub mod plan;
pub mod post;
pub mod rng;
pub mod scene;
pub mod script;
pub mod signal;
pub mod stage;
pub mod study;
pub mod text;
pub mod waves;

pub use plan::run::{RunError, RunOptions};

/// Compiles a checked scene, its callbacks as Rhai script stages, its
/// `measured` wave speeds measured first (`measure::resolve`; the plan
/// prints them).
/// A scene's callbacks as Rhai stages, run with the whole API.
const SCRIPT_CALLBACKS: script::callback_stages::ScriptCallbacks =
    script::callback_stages::ScriptCallbacks { make_engine: script::full_engine::new_engine };

pub fn compile(scene: &scene::Scene) -> Result<plan::compile::Compiled, diag::Diag> {
    let (scene, notes) = measure::resolve(scene)?;
    let mut c = plan::compile::compile(&scene, &SCRIPT_CALLBACKS)?;
    regions_hold_disks(&scene, &c)?;
    c.plan.folded.extend(notes);
    Ok(c)
}

/// Compiles a checked scene as [`compile`] does, but with eq. 11's
/// estimates standing in for `measured` speeds (`demwave check`: nothing
/// is run; the speeds change no count and no time step).
pub fn compile_unmeasured(scene: &scene::Scene) -> Result<plan::compile::Compiled, diag::Diag> {
    let c = plan::compile::compile(scene, &SCRIPT_CALLBACKS)?;
    regions_hold_disks(scene, &c)?;
    Ok(c)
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
    lang::load(path, &overrides, boundary::READERS).map_err(|(d, text)| d.render(&path.to_string_lossy(), &text))
}

/// A scene's text (named `name` in messages) checked with `--set` style
/// overrides, for the study and the bench, which carry their scenes in the
/// binary. Errors are rendered `name:line:col: message`.
pub fn check_scene(name: &str, text: &str, sets: impl IntoIterator<Item = impl AsRef<str>>) -> Result<scene::Scene, String> {
    let overrides = parse_sets(sets)?;
    lang::check(name, text, &overrides, boundary::READERS).map_err(|d| d.render(name, text))
}

/// `"NAME=VALUE"` strings as overrides.
fn parse_sets(sets: impl IntoIterator<Item = impl AsRef<str>>) -> Result<Vec<(String, String)>, String> {
    sets.into_iter().map(|s| lang::parse_override(s.as_ref())).collect()
}

/// Every region of the model gives its material to a disk at least: one
/// that holds none (outside its pack, or covered by a later region) is a
/// mistake. (Checked on the model, not on the free-field column, which
/// is a slice of the model and may miss a lens.)
fn regions_hold_disks(scene: &scene::Scene, c: &plan::compile::Compiled) -> Result<(), diag::Diag> {
    let Some(k) = c.region_disks.iter().position(|&n| n == 0) else { return Ok(()) };
    let r = &scene.regions[k];
    let [x0, y0, x1, y1] = c.world.disks.extent();
    let shape = match &r.shape {
        scene::RegionShape::Box(b) => format!("its box spans x {} to {} m, y {} to {} m", b[0], b[2], b[1], b[3]),
        scene::RegionShape::Below(l) | scene::RegionShape::Above(l) => {
            let (lo, hi) = l.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[1]), hi.max(p[1])));
            let side = if matches!(r.shape, scene::RegionShape::Below(_)) { "below" } else { "above" };
            format!("it is the ground {side} a line at y {lo} to {hi} m")
        }
    };
    Err(diag::Diag::at(
        r.span,
        format!("region `{}` holds no disk: {shape}; the model's disk centres lie in x {x0} to {x1} m, y {y0} to {y1} m", r.name),
    )
    .with_help(
        "a region takes the disks whose centres it holds, of its pack (or of every pack); a later region that covers it takes them instead",
    ))
}

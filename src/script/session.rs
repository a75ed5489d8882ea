//! Sessions: a loaded scene stepped from a script (`load`, `sim.advance`,
//! `sim.run_to`, `sim.set`), as the REPL and scripts use them.

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use rhai::{Dynamic, Engine, Map};

use super::api_world::{Fallible, WorldAccess, WorldView};
use super::engine::MakeEngine;
use super::sandbox::{Guard, Sandbox};
use crate::io::files::ReadAccess;
use crate::plan::compile::{compile, Compiled};
use crate::plan::Context;
use crate::scene::{Scene, MAX_STEPS};

pub struct SessionState {
    pub path: PathBuf,
    pub sets: Vec<(String, String)>,
    pub access: ReadAccess,
    pub scene: Scene,
    pub compiled: Compiled,
    pub ctx: Context,
    pub groups: Vec<(String, Vec<u32>)>,
    /// The engine maker for the scene's callbacks (and a rebuild's).
    pub make_engine: MakeEngine,
}

/// A loaded scene that can be stepped from a script.
#[derive(Clone)]
pub struct Session(pub Rc<RefCell<SessionState>>);

impl WorldAccess for Session {
    fn with<R>(&self, f: impl FnOnce(&mut WorldView) -> Fallible<R>) -> Fallible<R> {
        let mut st = self.0.borrow_mut();
        let st = &mut *st;
        let mut v = WorldView {
            world: &mut st.compiled.world,
            groups: &st.groups,
            waves: &st.scene.waves,
            params: &st.scene.params,
            recorder: st.ctx.recorder.as_ref(),
        };
        f(&mut v)
    }
}

fn build(path: &Path, sets: &[(String, String)], access: &ReadAccess, make_engine: MakeEngine) -> Fallible<SessionState> {
    let scene = crate::lang::load_with(path, sets, access, crate::boundary::READERS)
        .map_err(|(d, text)| d.render(&path.to_string_lossy(), &text))?;
    let (scene, _) = crate::measure::resolve(&scene).map_err(|d| crate::lang::provenance::render(&scene, d))?;
    let mut compiled = compile(&scene, &super::callback_stages::ScriptCallbacks { make_engine })
        .map_err(|d| crate::lang::provenance::render(&scene, d))?;
    crate::plan::run::start(&mut compiled).map_err(|e| e.message)?;
    let recorder = crate::plan::run::new_recorder(&compiled);
    let mut ctx = Context::new(Some(recorder));
    if let Some(r) = ctx.recorder.as_mut() {
        if !r.names.is_empty() {
            r.record_initial(&compiled.world).map_err(|e| e.message)?;
        }
    }
    let groups = scene.groups.iter().zip(&compiled.groups).map(|(g, m)| (g.name.clone(), m.clone())).collect();
    Ok(SessionState { path: path.to_path_buf(), sets: sets.to_vec(), access: access.clone(), scene, compiled, ctx, groups, make_engine })
}

/// A session on the scene at `path`, which reads its files through `access`.
pub fn load_session(path: &Path, sets: &[(String, String)], access: &ReadAccess, make_engine: MakeEngine) -> Fallible<Session> {
    Ok(Session(Rc::new(RefCell::new(build(path, sets, access, make_engine)?))))
}

/// Steps to take for `n` asked of `advance`: refused below zero and past
/// the step limit (`advance(i64::MAX)` would never end).
fn step_request(n: i64) -> Fallible<u64> {
    if n < 0 {
        return Err(format!("advance({n}): the number of steps cannot be negative").into());
    }
    if n as f64 > MAX_STEPS {
        return Err(format!("advance({n}): over the limit of {MAX_STEPS:e} steps").into());
    }
    Ok(n as u64)
}

/// Steps from `now` to `t` at `dt`: refused for a time that is not finite
/// or past the step limit; a time already passed takes none.
fn steps_to(t: f64, now: f64, dt: f64) -> Fallible<u64> {
    let n = ((t - now) / dt).ceil();
    if !t.is_finite() || n.is_nan() || n > MAX_STEPS {
        return Err(format!(
            "run_to({}): from t = {} s at dt = {dt:e} s that is over the limit of {MAX_STEPS:e} steps",
            crate::diag::num(t),
            crate::diag::num(now)
        )
        .into());
    }
    Ok(n.max(0.0) as u64)
}

fn advance(s: &Session, n: u64) -> Fallible<()> {
    let mut st = s.0.borrow_mut();
    let st = &mut *st;
    let _warm = crate::plan::keep_warm::KeepWarm::start();
    for k in 0..n {
        // The session reads the records after the last step only.
        st.ctx.keep_records = k + 1 == n;
        let stepped = st.compiled.plan.step(&mut st.compiled.world, &mut st.ctx);
        st.ctx.keep_records = true;
        stepped.map_err(|e| e.message)?;
        // Ctrl-C: stop at the end of this step, the model intact.
        if crate::io::interrupt::requested() {
            crate::io::interrupt::clear();
            st.compiled.refresh_forces();
            let t = st.compiled.world.t;
            return Err(format!("interrupted after {} of {n} steps, at t = {t:e} s; the model is as it stands (sim.t)", k + 1).into());
        }
    }
    st.compiled.refresh_forces();
    Ok(())
}

/// Runs native work (building, stepping) outside the script's wall-clock
/// budget, as `run` does.
fn native<R>(guard: &Guard, f: impl FnOnce() -> R) -> R {
    let start = std::time::Instant::now();
    let r = f();
    guard.add_native(start.elapsed());
    r
}

/// The session API. Scene paths go through the sandbox like `scene(path)`
/// (relative to the script's folder), and `save` writes below the output
/// root like `save_csv`.
pub fn register_session_api(engine: &mut Engine, sandbox: Sandbox, guard: Rc<Guard>, make_engine: MakeEngine) {
    engine.register_type_with_name::<Session>("Session");
    super::api_world::register_world_api::<Session>(engine);
    let (sb, g) = (sandbox.clone(), guard.clone());
    engine.register_fn("load", move |path: &str| {
        let p = sb.readable(path)?;
        native(&g, || load_session(&p, &[], &sb.access(), make_engine))
    });
    let (sb, g) = (sandbox.clone(), guard.clone());
    engine.register_fn("load", move |path: &str, params: Map| {
        let sets: Vec<(String, String)> = params.iter().map(|(k, v)| (k.to_string(), super::api_run::value_text(v))).collect();
        let p = sb.readable(path)?;
        native(&g, || load_session(&p, &sets, &sb.access(), make_engine))
    });
    let g = guard.clone();
    engine.register_fn("advance", move |s: &mut Session, n: i64| {
        let n = step_request(n)?;
        native(&g, || advance(s, n))
    });
    let g = guard.clone();
    engine.register_fn("run_to", move |s: &mut Session, t: f64| {
        let (now, dt) = s.with(|v| Ok((v.world.t, v.world.dt)))?;
        let n = steps_to(t, now, dt)?;
        native(&g, || advance(s, n))
    });
    let g = guard.clone();
    engine.register_fn("set", move |s: &mut Session, name: &str, v: Dynamic| -> Fallible<()> {
        let (path, mut sets, access, make) = {
            let st = s.0.borrow();
            (st.path.clone(), st.sets.clone(), st.access.clone(), st.make_engine)
        };
        sets.retain(|(k, _)| k != name);
        sets.push((name.to_string(), super::api_run::value_text(&v)));
        let fresh = native(&g, || build(&path, &sets, &access, make))?;
        *s.0.borrow_mut() = fresh;
        Ok(())
    });
    let g = guard;
    engine.register_fn("reset", move |s: &mut Session| -> Fallible<()> {
        let (path, sets, access, make) = {
            let st = s.0.borrow();
            (st.path.clone(), st.sets.clone(), st.access.clone(), st.make_engine)
        };
        let fresh = native(&g, || build(&path, &sets, &access, make))?;
        *s.0.borrow_mut() = fresh;
        Ok(())
    });
    engine.register_get("params", |s: &mut Session| -> Map {
        s.0.borrow().scene.params.iter().map(|(k, v)| (k.as_str().into(), Dynamic::from(v.to_string()))).collect()
    });
    engine.register_fn("plan", |s: &mut Session| s.0.borrow().compiled.plan.describe());
    let sb = sandbox;
    engine.register_fn("save", move |s: &mut Session, dir: &str| -> Fallible<String> {
        let dir = sb.writable(dir)?;
        let st = s.0.borrow();
        let rec = st.ctx.recorder.as_ref().ok_or("no histories")?;
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        // The same form as a run's histories.csv (unrecorded values empty).
        let mut bytes = Vec::new();
        let write = |out: &mut Vec<u8>| -> std::io::Result<()> {
            crate::io::csv_text::write_histories_header(out, &rec.names)?;
            crate::io::csv_text::write_histories_rows(out, &rec.t, &rec.cols, 0..rec.t.len())
        };
        write(&mut bytes).map_err(|e| e.to_string())?;
        let p = dir.join("histories.csv");
        crate::io::commit::write_atomic_bytes(&p, &bytes)?;
        Ok(p.display().to_string())
    });
}

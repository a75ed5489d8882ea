//! Scene callbacks: a script function called with the live model (`sim`)
//! every N steps, at start, after the static stage, or at the end; and the
//! per-disk dashpots scripts may set, integrated semi-implicitly.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;

use rhai::{CallFnOptions, Dynamic, Engine, Map, Scope, AST};

use super::api_world::{members, per_disk, Fallible, WorldAccess, WorldView};
use super::engine::{EngineOptions, MakeEngine};
use super::errors::render_eval_error;
use super::sandbox::Guard;
use crate::io::record::Recorder;
use crate::model::state::{fnv1a, StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::physics::integrator::dashpot;
use crate::plan::{Context, Stage, StepError};
use crate::scene::{Callback, CallbackAt, ParamValue, Wave};

/// Per-disk dashpot coefficients set by scripts (N s/m along x and y).
#[derive(Default)]
pub struct ScriptDashpotTable {
    pub disks: Vec<u32>,
    pub cx: Vec<f64>,
    pub cy: Vec<f64>,
}

pub struct SimState {
    pub world: World,
    pub recorder: Option<Recorder>,
    pub groups: Vec<(String, Vec<u32>)>,
    pub waves: Vec<Wave>,
    pub params: Vec<(String, ParamValue)>,
    pub dashpots: ScriptDashpotTable,
    pub store: Map,
}

/// The model handle a callback receives.
#[derive(Clone)]
pub struct Sim(pub Rc<RefCell<SimState>>);

impl WorldAccess for Sim {
    fn with<R>(&self, f: impl FnOnce(&mut WorldView) -> Fallible<R>) -> Fallible<R> {
        let mut st = self.0.borrow_mut();
        let st = &mut *st;
        let mut v =
            WorldView { world: &mut st.world, groups: &st.groups, waves: &st.waves, params: &st.params, recorder: st.recorder.as_ref() };
        f(&mut v)
    }
}

pub fn register_sim_api(engine: &mut Engine) {
    engine.register_type_with_name::<Sim>("Sim");
    super::api_world::register_world_api::<Sim>(engine);
    engine.register_fn("set_dashpot", |s: &mut Sim, g: &str, cx: Dynamic, cy: Dynamic| -> Fallible<()> {
        let mut st = s.0.borrow_mut();
        let st = &mut *st;
        let v = WorldView { world: &mut st.world, groups: &st.groups, waves: &st.waves, params: &st.params, recorder: None };
        let m = members(&v, g)?.to_vec();
        let cx = per_disk(&cx, m.len(), "set_dashpot cx")?;
        let cy = per_disk(&cy, m.len(), "set_dashpot cy")?;
        if cx.iter().chain(&cy).any(|c| !c.is_finite() || *c < 0.0) {
            return Err("set_dashpot: coefficients must be finite and >= 0".into());
        }
        let t = &mut st.dashpots;
        for (n, &k) in m.iter().enumerate() {
            match t.disks.iter().position(|&d| d == k) {
                Some(p) => {
                    t.cx[p] = cx[n];
                    t.cy[p] = cy[n];
                }
                None => {
                    t.disks.push(k);
                    t.cx.push(cx[n]);
                    t.cy.push(cy[n]);
                }
            }
        }
        Ok(())
    });
    engine.register_fn("put", |s: &mut Sim, k: &str, v: Dynamic| {
        s.0.borrow_mut().store.insert(k.into(), v);
    });
    engine.register_fn("get", |s: &mut Sim, k: &str| s.0.borrow().store.get(k).cloned().unwrap_or(Dynamic::UNIT));
    engine.register_fn("log", |s: &mut Sim, msg: &str| {
        let st = s.0.borrow();
        eprintln!("[script t={:.6e} step {}] {msg}", st.world.t, st.world.step);
    });
}

/// One compiled script shared by the callbacks that name it.
pub struct LoadedScript {
    pub path: String,
    pub engine: Engine,
    pub ast: AST,
    pub guard: Rc<Guard>,
    /// The script's text, to place errors that Rhai reports at the call.
    pub text: String,
}

pub fn load_script(path: &Path, out_root: &Path, timeout: f64, new_engine: MakeEngine) -> Result<Rc<LoadedScript>, String> {
    let text = super::sandbox::script_text(path, &path.display().to_string())?;
    let guard = Guard::new(timeout);
    let base = path.parent().unwrap_or(Path::new("."));
    let engine = new_engine(&EngineOptions { base: base.to_path_buf(), out_root: out_root.to_path_buf(), guard: guard.clone() });
    let shown = path.display().to_string();
    let mut ast = engine.compile(&text).map_err(|e| super::errors::render_parse_error(&shown, &e))?;
    ast.set_source(shown.as_str());
    // The top level runs once, at load.
    guard.reset();
    engine.run_ast(&ast).map_err(|e| render_eval_error(&shown, &e))?;
    Ok(Rc::new(LoadedScript { path: shown, engine, ast, guard, text }))
}

/// `line:col` of `fn NAME(` in a script's text, 1-based.
fn function_line(text: &str, name: &str) -> Option<(usize, usize)> {
    text.lines().enumerate().find_map(|(k, line)| {
        let at = line.find("fn ")?;
        let rest = line[at + 3..].trim_start();
        let ok = rest.strip_prefix(name).is_some_and(|r| r.trim_start().starts_with('('));
        ok.then_some((k + 1, at + 1))
    })
}

pub struct ScriptCallback {
    pub spec: Callback,
    pub script: Rc<LoadedScript>,
    pub sim: Sim,
    /// `sim` as a shared script value, made once: passing it costs an Rc
    /// clone per call instead of boxing a new value.
    arg: Dynamic,
}

impl ScriptCallback {
    /// Checks that the script defines `function(sim)`.
    pub fn new(spec: Callback, script: Rc<LoadedScript>, sim: Sim) -> Result<Self, String> {
        let has = script.ast.iter_functions().any(|f| f.name == spec.function && f.params.len() == 1);
        if !has {
            let names: Vec<String> = script.ast.iter_functions().map(|f| f.name.to_string()).collect();
            let hint = crate::diag::closest(&spec.function, names.iter().map(|s| s.as_str()))
                .map(|c| format!("; did you mean `{c}`?"))
                .unwrap_or_default();
            return Err(format!("script {} has no function `{}(sim)`{hint}", script.path, spec.function));
        }
        let arg = Dynamic::from(sim.clone()).into_shared();
        Ok(ScriptCallback { spec, script, sim, arg })
    }

    pub fn call(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError> {
        // Lend the disks (and the recorder) to the script for this call:
        // the API touches only those, and swapping them is a few pointers.
        {
            let mut st = self.sim.0.borrow_mut();
            std::mem::swap(&mut st.world.disks, &mut w.disks);
            (st.world.t, st.world.dt, st.world.step) = (w.t, w.dt, w.step);
            st.recorder = ctx.recorder.take();
        }
        self.script.guard.limit.set(self.spec.timeout);
        self.script.guard.reset();
        let mut scope = Scope::new();
        let result = self.script.engine.call_fn_with_options::<Dynamic>(
            CallFnOptions::new().eval_ast(false).rewind_scope(true),
            &mut scope,
            &self.script.ast,
            &self.spec.function,
            (self.arg.clone(),),
        );
        {
            let mut st = self.sim.0.borrow_mut();
            std::mem::swap(&mut st.world.disks, &mut w.disks);
            ctx.recorder = st.recorder.take();
        }
        result.map(|_| ()).map_err(|e| {
            // A limit that stops the whole call (time, operations) comes
            // back from Rhai placed at the call, which has no place in the
            // script: it is shown at the function instead.
            let mut shown = render_eval_error(&self.script.path, &e);
            if e.position().is_none() {
                if let Some((line, col)) = function_line(&self.script.text, &self.spec.function) {
                    let rest = shown.strip_prefix(self.script.path.as_str()).unwrap_or(&shown).to_string();
                    shown = format!("{}:{line}:{col}{rest} (in function `{}`)", self.script.path, self.spec.function);
                }
            }
            StepError::input(format!("{shown} (in callback `{}` at step {}, t = {:.6e} s)", self.spec.name, w.step, w.t))
        })
    }
}

impl Stage for ScriptCallback {
    fn name(&self) -> String {
        format!("callback {}", self.spec.name)
    }
    fn detail(&self) -> String {
        let when = match self.spec.at {
            CallbackAt::Step => format!("every {} steps", self.spec.every),
            CallbackAt::Start => "at start".into(),
            CallbackAt::StaticEnd => "after the static stage".into(),
            CallbackAt::End => "at the end".into(),
        };
        format!("{}({}) in {}, {when}", self.spec.function, "sim", self.script.path)
    }
    /// The script's text (a changed script is refused at resume), what
    /// the callbacks keep (`sim.put`) and the dashpots they set. Callbacks
    /// of one scene share these: each saves them, and restoring them again
    /// gives the same.
    fn save(&self, w: &mut StateWriter) {
        w.value(fnv1a(self.script.text.as_bytes()));
        let st = self.sim.0.borrow();
        if let Some(why) = st.store.iter().find_map(|(k, v)| super::saved_values::unsavable(v).map(|why| format!("`{k}` holds {why}"))) {
            w.refuse(format!("the callbacks' store (sim.put) cannot be saved: {why}"));
        }
        super::saved_values::save_map(w, &st.store);
        let t = &st.dashpots;
        w.values(&t.disks);
        w.values(&t.cx);
        w.values(&t.cy);
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        if r.value::<u64>()? != fnv1a(self.script.text.as_bytes()) {
            return Err(format!("the script {} has changed since the checkpoint was taken", self.script.path));
        }
        let mut st = self.sim.0.borrow_mut();
        st.store = super::saved_values::restore_map(r)?;
        let disks: Vec<u32> = r.values()?;
        // `set_dashpot` takes a group: its disks are some group's.
        let members: std::collections::HashSet<u32> = st.groups.iter().flat_map(|(_, m)| m.iter().copied()).collect();
        if disks.iter().any(|k| !members.contains(k)) {
            return Err("a script dashpot on a disk that is in no group".into());
        }
        let cx = r.values_of(disks.len(), "script dashpots")?;
        let cy = r.values_of(disks.len(), "script dashpots")?;
        st.dashpots = ScriptDashpotTable { disks, cx, cy };
        Ok(())
    }
    fn apply(&mut self, w: &mut World, ctx: &mut Context) -> Result<(), StepError> {
        // `sim.step` is the number of completed steps: calls at 0, N, 2N, ...
        if self.spec.at == CallbackAt::Step && !w.step.is_multiple_of(self.spec.every) {
            return Ok(());
        }
        self.call(w, ctx)
    }
}

/// After the velocity update: semi-implicit dashpots with the coefficients
/// scripts set through `sim.set_dashpot` (the built-in viscous boundary's
/// update, so a Rhai boundary can match it exactly).
pub struct ScriptDashpots(pub Sim);

impl Stage for ScriptDashpots {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Velocities(crate::stage::Term::Absorbed)
    }
    fn name(&self) -> String {
        "script dashpots".into()
    }
    fn detail(&self) -> String {
        "semi-implicit dashpots set by callbacks (sim.set_dashpot)".into()
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let st = self.0 .0.borrow();
        let t = &st.dashpots;
        let dt = w.dt;
        let d = &mut w.disks;
        for (n, &k) in t.disks.iter().enumerate() {
            let k = k as usize;
            d.vx[k] = dashpot(d.vx[k], d.fx[k], d.inv_mx[k], t.cx[n], dt);
            d.vy[k] = dashpot(d.vy[k], d.fy[k], d.inv_my[k], t.cy[n], dt);
        }
        Ok(())
    }
}

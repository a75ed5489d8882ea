//! AST to checked [`Scene`]: names resolved, units and ranges checked.

use std::collections::HashMap;
use std::path::Path;

use super::ast::{Block, Statement};
use super::fields::{numbers, reference, Fields};
use super::kinds::Kinds;
use super::limits::MAX_SCENE_BYTES;
use super::parser::{parse_expression, parse_scene};
use super::units::Dim;
use super::value::{eval, DimState, Env, Value, ValueKind};
use crate::diag::{Diag, Span, OVERRIDE_SPAN};
use crate::io::files::{self, ReadAccess};
use crate::scene::*;

mod blocks;
mod checkpoint;
mod region;
mod snapshot;
mod wave;

/// `--set NAME=VALUE` overrides, in command-line order.
pub type Overrides = [(String, String)];

pub fn parse_override(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() && !v.trim().is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => Err(format!("--set expects NAME=VALUE, got `{text}`")),
    }
}

/// Reads and checks a scene file given by the user: any file they can read.
pub fn load(path: &Path, overrides: &Overrides, kinds: &'static Kinds) -> Result<Scene, (Diag, String)> {
    load_with(path, overrides, &ReadAccess::anywhere(), kinds)
}

/// Reads and checks a scene file, reading it and every file it names
/// (tables, callback scripts) through `access`.
pub fn load_with(path: &Path, overrides: &Overrides, access: &ReadAccess, kinds: &'static Kinds) -> Result<Scene, (Diag, String)> {
    let bytes = access.read(path, MAX_SCENE_BYTES).map_err(|e| (Diag::bare(format!("cannot read the scene file: {e}")), String::new()))?;
    let text = files::utf8(bytes).map_err(|e| {
        let d = Diag::at(Span::new(e.offset, e.offset + 1), format!("byte 0x{:02X} is not UTF-8 text; a scene file must be UTF-8", e.byte))
            .with_help("save the file as UTF-8 (plain ASCII is UTF-8 too)");
        (d, e.lossy)
    })?;
    // A byte-order mark (some editors write one) is not part of the scene.
    let text = match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    };
    check_with(&path.to_string_lossy(), &text, overrides, access, kinds).map_err(|d| (d, text))
}

/// Checks a scene's text (named `path` in messages); `kinds` are the
/// boundary kinds it may name (`demwave::boundary::KINDS`).
pub fn check(path: &str, text: &str, overrides: &Overrides, kinds: &'static Kinds) -> Result<Scene, Diag> {
    check_with(path, text, overrides, &ReadAccess::anywhere(), kinds)
}

fn check_with(path: &str, text: &str, overrides: &Overrides, access: &ReadAccess, kinds: &'static Kinds) -> Result<Scene, Diag> {
    let statements = parse_scene(text)?;
    let dir = Path::new(path).parent().map(|p| p.to_path_buf()).unwrap_or_default();
    let mut c = Checker {
        env: Env::default(),
        dir,
        scene_path: path.to_string(),
        access: access.clone(),
        text: text.to_string(),
        param_units: Vec::new(),
        kinds,
    };
    let explain = |d: Diag| super::provenance::trace(d.place_overrides(overrides), text, overrides);
    let params = c.params(&statements, overrides).map_err(explain)?;
    let mut scene = c.rest(&statements, params, text).map_err(explain)?;
    scene.overrides = overrides.to_vec();
    Ok(scene)
}

struct Checker {
    env: Env,
    dir: std::path::PathBuf,
    scene_path: String,
    /// What the scene's own file references (tables, scripts) may read.
    access: ReadAccess,
    /// The scene's text, for messages that point at a second place.
    text: String,
    /// Each param's SI unit, in declaration order (empty: a pure number or text).
    param_units: Vec<String>,
    /// The boundary kinds a scene may name.
    kinds: &'static Kinds,
}

/// Lets each boundary's kind extend the packs that reach its side (an
/// absorbing layer's disks outside it). Every side's edge is taken before
/// any pack moves: the layers meet the region of interest, not each
/// other's layers.
fn extend_packs(packs: &mut [Pack], boundaries: &mut [Boundary]) -> Result<(), Diag> {
    let edges: Vec<f64> = boundaries.iter().map(|b| side_edge(packs, b.side)).collect();
    for (b, edge) in boundaries.iter_mut().zip(edges) {
        b.kind.extend_packs(b.side, edge, packs, b.span)?;
    }
    Ok(())
}

/// An unknown param that the scene declares further down: says so, and
/// where (a param's value can use only the params above it).
fn declared_below(d: Diag, below: &[Statement]) -> Diag {
    let Some(span) = d.span else { return d };
    let later = below.iter().find_map(|s| match s {
        Statement::Param { name, .. } if d.message == crate::lang::value::unknown_param(&name.name) => Some(name),
        _ => None,
    });
    let Some(name) = later else { return d };
    let mut out =
        Diag::at(span, format!("param `{}` is declared further down; a param's value can use only the params above it", name.name))
            .with_cause(name.span, "declared here")
            .with_help(format!("move `param {}` above this line", name.name));
    out.command_line = d.command_line;
    out
}

fn duplicate(kind: &str, name: &str, span: Span) -> Diag {
    Diag::at(span, format!("{kind} `{name}` is declared twice"))
}

const BLOCK_FIELDS_STATIC: &[&str] = &["steps", "damping", "ratio"];

impl Checker {
    fn params(&mut self, statements: &[Statement], overrides: &Overrides) -> Result<Vec<(String, ParamValue)>, Diag> {
        let declared: Vec<&str> = statements
            .iter()
            .filter_map(|s| match s {
                Statement::Param { name, .. } => Some(name.name.as_str()),
                _ => None,
            })
            .collect();
        for (k, v) in overrides {
            if !declared.contains(&k.as_str()) {
                return Err(Diag::on_argument(format!("--set {k}={v}"), 6, k.len(), format!("--set {k}: the scene has no param `{k}`"))
                    .suggest(k, declared.iter().copied())
                    .or_help(format!("params of this scene: {}", declared.join(", "))));
            }
        }
        let mut out = Vec::new();
        for (at, s) in statements.iter().enumerate() {
            let Statement::Param { name, value } = s else {
                continue;
            };
            if self.env.values.contains_key(&name.name) {
                return Err(duplicate("param", &name.name, name.span));
            }
            let mut v = eval(value, &self.env).map_err(|d| declared_below(d, &statements[at + 1..]))?;
            if let ValueKind::Word(w) = &v.kind {
                v.kind = ValueKind::Str(w.clone());
            }
            match overrides.iter().rposition(|(k, _)| *k == name.name) {
                Some(k) => {
                    v = self.apply_override(&name.name, &v, &overrides[k].1)?;
                    // A unit given on the command line is where a mismatch at a use comes from.
                    if let ValueKind::Num(q) = &mut v.kind {
                        if matches!(q.dim, DimState::Known(d) if d != Dim::NONE) {
                            q.origins = crate::lang::value::Origins::of(Span::new(OVERRIDE_SPAN + k, OVERRIDE_SPAN + k));
                        }
                    }
                }
                // A unit written here is where a mismatch at a use comes from.
                None => {
                    if let ValueKind::Num(q) = &mut v.kind {
                        if matches!(q.dim, DimState::Known(d) if d != Dim::NONE) {
                            q.origins = crate::lang::value::Origins::of(v.span);
                        }
                    }
                }
            }
            self.param_units.push(match &v.kind {
                ValueKind::Num(q) => match q.dim {
                    DimState::Known(d) => d.si_unit(),
                    _ => String::new(),
                },
                _ => String::new(),
            });
            let pv = match &v.kind {
                ValueKind::Num(q) => ParamValue::Number(q.v),
                ValueKind::Str(s) => ParamValue::Text(s.clone()),
                _ => return Err(Diag::at(v.span, format!("param `{}` must be a number or a word", name.name))),
            };
            out.push((name.name.clone(), pv));
            self.env.insert(&name.name, v);
        }
        Ok(out)
    }

    fn apply_override(&self, name: &str, default: &Value, text: &str) -> Result<Value, Diag> {
        let err = |m: String| Diag::in_override(name, text, format!("--set {name}={text}: {m}"));
        // A text param takes text that is no expression as it is (a file
        // name: `--set record_file=../records/rec.AT2`).
        let expr = match (parse_expression(text), &default.kind) {
            (Err(_), ValueKind::Str(_)) => {
                return Ok(Value { kind: ValueKind::Str(text.to_string()), span: default.span, word: None });
            }
            (parsed, _) => parsed.map_err(err)?,
        };
        let mut v = eval(&expr, &self.env).map_err(|d| err(d.message))?;
        v.span = default.span;
        match (&default.kind, &mut v.kind) {
            (ValueKind::Num(d), ValueKind::Num(q)) => {
                if let (DimState::Known(dd), DimState::Known(qd)) = (d.dim, q.dim) {
                    if dd != qd {
                        return Err(err(format!("unit mismatch: the param is a {}, the value a {}", dd.name(), qd.name())));
                    }
                }
                if q.dim == DimState::Scalar {
                    q.dim = d.dim;
                }
            }
            (ValueKind::Str(_), ValueKind::Word(w)) => v.kind = ValueKind::Str(w.clone()),
            (ValueKind::Str(_), ValueKind::Str(_)) => {}
            (ValueKind::Str(_), ValueKind::Num(q)) => v.kind = ValueKind::Str(format!("{}", q.v)),
            (ValueKind::Num(_), _) => return Err(err("this param takes a number".into())),
            _ => {}
        }
        Ok(v)
    }

    fn rest(&mut self, statements: &[Statement], params: Vec<(String, ParamValue)>, text: &str) -> Result<Scene, Diag> {
        let mut blocks: HashMap<&str, Vec<&Block>> = HashMap::new();
        for s in statements {
            if let Statement::Block(b) = s {
                blocks.entry(b.kind.name.as_str()).or_default().push(b);
            }
        }
        let get = |k: &str| blocks.get(k).cloned().unwrap_or_default();

        let mut materials = Vec::new();
        for b in get("material") {
            let m = self.material(b)?;
            if materials.iter().any(|x: &Material| x.name == m.name) {
                return Err(duplicate("material", &m.name, b.name.as_ref().unwrap().span));
            }
            materials.push(m);
        }
        if materials.is_empty() {
            return Err(Diag::bare("the scene declares no material")
                .with_help("add e.g. `material rock { density = 2500 kg/m3  E_c = 1.25e9 Pa }`"));
        }

        let mut waves: Vec<Wave> = Vec::new();
        let mut groups: Vec<Group> = vec![Group { name: "all".into(), selector: Selector::All, span: Span::default() }];
        for side in Side::ALL {
            groups.push(Group { name: side.name().into(), selector: Selector::Side(side), span: Span::default() });
        }
        for s in statements {
            if let Statement::Definition { kind, name, value } = s {
                let v = eval(value, &self.env)?;
                if kind.name == "wave" {
                    if waves.iter().any(|w| w.name == name.name) {
                        return Err(duplicate("wave", &name.name, name.span));
                    }
                    waves.push(Wave { name: name.name.clone(), shape: self.wave(&v)?, delay: 0.0, span: name.span });
                } else {
                    if groups.iter().any(|g| g.name == name.name) {
                        return Err(duplicate("group", &name.name, name.span));
                    }
                    groups.push(Group { name: name.name.clone(), selector: self.selector(&v)?, span: name.span });
                }
            }
        }
        for b in get("wave") {
            let w = self.wave_block(b)?;
            if waves.iter().any(|x| x.name == w.name) {
                return Err(duplicate("wave", &w.name, w.span));
            }
            waves.push(w);
        }
        let find_group = |name: &str, span: Span| -> Result<usize, Diag> {
            groups
                .iter()
                .position(|g| g.name == name)
                .ok_or_else(|| Diag::at(span, format!("unknown group `{name}`")).suggest(name, groups.iter().map(|g| g.name.as_str())))
        };
        let find_wave = |v: &Value| -> Result<usize, Diag> {
            let (name, span) = reference(v, "wave")?;
            waves
                .iter()
                .position(|w| w.name == name)
                .ok_or_else(|| Diag::at(span, format!("unknown wave `{name}`")).suggest(&name, waves.iter().map(|w| w.name.as_str())))
        };

        let mut packs = Vec::new();
        let mut bonded_names = Vec::new();
        for b in get("pack") {
            let (p, names) = self.pack(b, &materials)?;
            if packs.iter().any(|x: &Pack| x.name == p.name) {
                return Err(duplicate("pack", &p.name, b.name.as_ref().map(|n| n.span).unwrap_or(b.span)));
            }
            packs.push(p);
            bonded_names.push(names);
        }
        region::bond_packs(&mut packs, &bonded_names)?;
        let mut regions: Vec<Region> = Vec::new();
        for b in get("region") {
            let r = self.region(b, &materials, &packs)?;
            if let Some(first) = regions.iter().find(|x| x.name == r.name) {
                return Err(duplicate("region", &r.name, b.name.as_ref().map(|n| n.span).unwrap_or(b.span))
                    .with_cause(first.span, "first declared here"));
            }
            regions.push(r);
        }
        region::check_bonds(&regions, &materials, &packs)?;
        if packs.len() > 1 && packs.iter().any(|p| p.periodic.contains(&true)) {
            return Err(Diag::at(packs[1].span, "a periodic pack must be the scene's only pack (the period is the pack's)"));
        }
        if packs.is_empty() {
            return Err(Diag::bare("the scene declares no pack")
                .with_help("add e.g. `pack ground { pattern = A  box = (0, 0, 100, 10)  radius = 0.25 }`"));
        }

        let mut fixes = Vec::new();
        let mut gravity = None;
        let mut gravity_span = Span::default();
        let mut no_static: Option<Span> = None;
        for s in statements {
            match s {
                Statement::Fix { group, dofs, span } => {
                    let g = find_group(&group.name, group.span)?;
                    let dofs = dofs
                        .iter()
                        .map(|d| match d.name.as_str() {
                            "x" => Dof::X,
                            "y" => Dof::Y,
                            _ => Dof::Rotation,
                        })
                        .collect();
                    fixes.push(Fix { group: g, dofs, span: *span });
                }
                Statement::Gravity { values, span } => {
                    if gravity.is_some() {
                        return Err(Diag::at(*span, "gravity is given twice"));
                    }
                    let vals: Vec<Value> = values.iter().map(|e| eval(e, &self.env)).collect::<Result<_, _>>()?;
                    if vals.len() != 1 {
                        return Err(Diag::at(*span, "gravity takes one vector, e.g. gravity = (0, -9.81 m/s2)"));
                    }
                    let g = numbers(&vals[0], 2, Dim::ACCEL, "gravity")?;
                    gravity = Some([g[0], g[1]]);
                    gravity_span = *span;
                }
                Statement::StaticSetting { values, span } => {
                    let vals: Vec<Value> = values.iter().map(|e| eval(e, &self.env)).collect::<Result<_, _>>()?;
                    if vals.len() != 1 || vals[0].word.as_deref() != Some("none") {
                        return Err(Diag::at(
                            *span,
                            "`static = none` is the only setting of `static`; a static stage is a block: `static { steps = 20000 }`",
                        ));
                    }
                    if no_static.is_some() {
                        return Err(Diag::at(*span, "`static = none` is given twice"));
                    }
                    no_static = Some(*span);
                }
                _ => {}
            }
        }

        let mut drives = Vec::new();
        for kind in ["drive", "load"] {
            for b in get(kind) {
                let Some(gname) = &b.name else {
                    return Err(Diag::at(b.kind.span, format!("`{kind}` needs a group name, e.g. `{kind} left {{ x = pulse }}`")));
                };
                let group = find_group(&gname.name, gname.span)?;
                let mut f = Fields::new(b, &self.env, format!("{kind} `{}`", gname.name))?;
                let mut waves_xy = [None, None];
                for (axis, key) in ["x", "y"].iter().enumerate() {
                    if let Some(v) = f.value(key)? {
                        waves_xy[axis] = Some(find_wave(&v)?);
                    }
                }
                if waves_xy.iter().all(|w| w.is_none()) {
                    return Err(Diag::at(b.span, format!("`{kind}` needs `x = WAVE` or `y = WAVE`")));
                }
                let split = if kind == "load" { f.boolean("split", false)? } else { false };
                f.finish(if kind == "load" { &["x", "y", "split"] } else { &["x", "y"] })?;
                let kind = if kind == "drive" { DriveKind::Velocity } else { DriveKind::Force };
                drives.push(Drive { kind, group, waves: waves_xy, split, span: b.span });
            }
        }

        let mut boundaries: Vec<Boundary> = Vec::new();
        for b in get("boundary") {
            let side_pack = b.name.as_ref().and_then(|n| Side::parse(&n.name)).map(|s| pack_of_side(&packs, s)).unwrap_or(0);
            let random = packs[side_pack].pattern != Pattern::A;
            let bd = self.boundary(b, &materials[packs[0].material], random, &find_wave)?;
            let axis = bd.side.normal_axis();
            // A free side of a periodic model is no boundary at all (allowed,
            // so `--set` can make a scene periodic without editing it).
            if packs[0].periodic[axis] && bd.kind.adds_nothing() {
                continue;
            }
            if packs[0].periodic[axis] {
                return Err(Diag::at(
                    b.name.as_ref().map(|n| n.span).unwrap_or(b.span),
                    format!("the model is periodic along {}: it has no {} boundary", ["x", "y"][axis], bd.side.name()),
                ));
            }
            if boundaries.iter().any(|x| x.side == bd.side) {
                return Err(Diag::at(b.span, format!("the {} side has two boundary blocks", bd.side.name())));
            }
            boundaries.push(bd);
        }
        extend_packs(&mut packs, &mut boundaries)?;

        let mut monitors: Vec<Monitor> = Vec::new();
        for b in get("monitor") {
            let m = self.monitor(b, &find_group)?;
            if monitors.iter().any(|x| x.name == m.name) {
                return Err(duplicate("monitor", &m.name, b.name.as_ref().unwrap().span));
            }
            monitors.push(m);
        }

        let static_stage = match get("static").as_slice() {
            [] => None,
            [b] => {
                let mut f = Fields::new(b, &self.env, "the static block")?;
                let max_steps = f.positive("steps", Dim::NONE, Some(20000.0), false)?;
                if max_steps > MAX_STEPS {
                    let at = f.value("steps")?.map(|v| v.span).unwrap_or(b.span);
                    return Err(Diag::at(at, format!("`steps` ({max_steps:e}) is over the limit of {MAX_STEPS:e} steps")));
                }
                let max_steps = max_steps as u64;
                let damping = f.positive("damping", Dim::NONE, Some(0.7), true)?;
                let ratio = f.positive("ratio", Dim::NONE, Some(1e-5), false)?;
                f.finish(BLOCK_FIELDS_STATIC)?;
                if damping >= 1.0 {
                    return Err(Diag::at(b.span, "static damping must be below 1"));
                }
                Some(StaticStage { max_steps, damping, ratio, span: b.span })
            }
            [_, b, ..] => return Err(Diag::at(b.span, "only one static block is allowed")),
        };
        match (&static_stage, no_static, gravity) {
            (Some(st), Some(none), _) => {
                let (line, col) = crate::diag::line_col(text, none.start);
                return Err(Diag::at(st.span, format!("a static block, but `static = none` at {line}:{col}: give one of them")));
            }
            (None, None, Some(g)) if g != [0.0, 0.0] => {
                return Err(Diag::at(
                    gravity_span,
                    "gravity without a static stage: the ground would start unstressed and sag under its own weight during the dynamic stage, a motion no input caused",
                )
                .with_help("add `static { }` to bring the model to equilibrium under gravity first, or write `static = none` if the sag is wanted"));
            }
            _ => {}
        }

        let run = match get("run").as_slice() {
            [] => return Err(Diag::bare("the scene has no run block").with_help("add e.g. `run { duration = 1 s }`")),
            [b] => self.run(b)?,
            [_, b, ..] => return Err(Diag::at(b.span, "only one run block is allowed")),
        };

        let snapshot = match get("snapshot").as_slice() {
            [] => None,
            [b] => Some(self.snapshot(b, run.duration)?),
            [_, b, ..] => return Err(Diag::at(b.span, "only one snapshot block is allowed")),
        };

        let checkpoint_every = match get("checkpoint").as_slice() {
            [] => None,
            [b] => Some(self.checkpoint(b, run.duration)?),
            [_, b, ..] => return Err(Diag::at(b.span, "only one checkpoint block is allowed")),
        };

        let mut callbacks: Vec<Callback> = Vec::new();
        for b in get("callback") {
            let cb = self.callback(b)?;
            if callbacks.iter().any(|c| c.name == cb.name) {
                return Err(duplicate("callback", &cb.name, b.name.as_ref().unwrap().span));
            }
            callbacks.push(cb);
        }
        for b in &boundaries {
            b.kind.check_packs(&packs, b.span)?;
        }

        Ok(Scene {
            path: self.scene_path.clone(),
            text: text.to_string(),
            params,
            param_units: std::mem::take(&mut self.param_units),
            materials,
            packs,
            regions,
            groups,
            waves,
            fixes,
            drives,
            boundaries,
            monitors,
            gravity,
            static_stage,
            snapshot,
            checkpoint_every,
            overrides: Vec::new(),
            callbacks,
            run,
            limits: Default::default(),
        })
    }
}

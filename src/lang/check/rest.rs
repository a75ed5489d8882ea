//! Everything after the params, block kind by block kind, in the order a
//! later kind needs an earlier one's names: materials, waves and groups,
//! packs and regions, fixes and gravity, drives, boundaries, monitors, the
//! static stage, run, snapshot, checkpoint, callbacks.

use std::collections::HashMap;

use super::{extend_packs, Checker};
use crate::diag::{Diag, Span};
use crate::lang::ast::{Block, Statement};
use crate::lang::fields::{numbers, reference, Fields};
use crate::lang::units::Dim;
use crate::lang::value::{eval, Value};
use crate::scene::*;

/// The scene's blocks by kind, in file order.
type Blocks<'a> = HashMap<&'a str, Vec<&'a Block>>;

fn get<'a>(blocks: &Blocks<'a>, kind: &str) -> Vec<&'a Block> {
    blocks.get(kind).cloned().unwrap_or_default()
}

pub(super) fn duplicate(kind: &str, name: &str, span: Span) -> Diag {
    Diag::at(span, format!("{kind} `{name}` is declared twice"))
}

/// The block's name's place (its kind's where it has none).
fn name_span(b: &Block) -> Span {
    b.name.as_ref().map(|n| n.span).unwrap_or(b.span)
}

/// Adds `item` to `list` unless an item of its name is there.
fn push_unique<T>(list: &mut Vec<T>, item: T, name: impl Fn(&T) -> &str, kind: &str, span: Span) -> Result<(), Diag> {
    if list.iter().any(|x| name(x) == name(&item)) {
        return Err(duplicate(kind, name(&item), span));
    }
    list.push(item);
    Ok(())
}

/// A block kind given at most once.
fn at_most_one<'a>(blocks: &Blocks<'a>, kind: &str) -> Result<Option<&'a Block>, Diag> {
    match get(blocks, kind).as_slice() {
        [] => Ok(None),
        [b] => Ok(Some(b)),
        [_, b, ..] => Err(Diag::at(b.span, format!("only one {kind} block is allowed"))),
    }
}

const BLOCK_FIELDS_STATIC: &[&str] = &["steps", "damping", "ratio"];

/// What the statements outside blocks say besides params and definitions.
#[derive(Default)]
struct Settings {
    fixes: Vec<Fix>,
    gravity: Option<[f64; 2]>,
    gravity_span: Span,
    no_static: Option<Span>,
}

impl Checker {
    pub(super) fn rest(&mut self, statements: &[Statement], params: Vec<(String, ParamValue)>, text: &str) -> Result<Scene, Diag> {
        let mut blocks: Blocks = HashMap::new();
        for s in statements {
            if let Statement::Block(b) = s {
                blocks.entry(b.kind.name.as_str()).or_default().push(b);
            }
        }
        let materials = self.materials(&blocks)?;
        let (waves, groups) = self.waves_and_groups(statements, &blocks)?;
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
        let (mut packs, regions) = self.packs_and_regions(&blocks, &materials)?;
        let settings = self.settings(statements, &find_group)?;
        let drives = self.drives(&blocks, &find_group, &find_wave)?;
        let mut boundaries = self.boundaries(&blocks, &materials, &packs, &find_wave)?;
        extend_packs(&mut packs, &mut boundaries)?;
        let mut monitors: Vec<Monitor> = Vec::new();
        for b in get(&blocks, "monitor") {
            push_unique(&mut monitors, self.monitor(b, &find_group)?, |m| &m.name, "monitor", name_span(b))?;
        }
        let static_stage = self.static_stage(&blocks, &settings, text)?;
        let Some(run) = at_most_one(&blocks, "run")? else {
            return Err(Diag::bare("the scene has no run block").with_help("add e.g. `run { duration = 1 s }`"));
        };
        let run = self.run(run)?;
        let snapshot = at_most_one(&blocks, "snapshot")?.map(|b| self.snapshot(b, run.duration)).transpose()?;
        let checkpoint_every = at_most_one(&blocks, "checkpoint")?.map(|b| self.checkpoint(b, run.duration)).transpose()?;
        let mut callbacks: Vec<Callback> = Vec::new();
        for b in get(&blocks, "callback") {
            push_unique(&mut callbacks, self.callback(b)?, |c| &c.name, "callback", name_span(b))?;
        }
        for b in &boundaries {
            b.kind.check_packs(&packs, b.span)?;
        }
        let Settings { fixes, gravity, .. } = settings;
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

    fn materials(&self, blocks: &Blocks) -> Result<Vec<Material>, Diag> {
        let mut materials = Vec::new();
        for b in get(blocks, "material") {
            push_unique(&mut materials, self.material(b)?, |m| &m.name, "material", name_span(b))?;
        }
        if materials.is_empty() {
            return Err(Diag::bare("the scene declares no material")
                .with_help("add e.g. `material rock { density = 2500 kg/m3  E_c = 1.25e9 Pa }`"));
        }
        Ok(materials)
    }

    /// The waves and groups, defined (`wave NAME = ...`, `group NAME = ...`)
    /// or as blocks; the groups `all` and the four sides come first.
    fn waves_and_groups(&self, statements: &[Statement], blocks: &Blocks) -> Result<(Vec<Wave>, Vec<Group>), Diag> {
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
        for b in get(blocks, "wave") {
            let w = self.wave_block(b)?;
            let span = w.span;
            push_unique(&mut waves, w, |w| &w.name, "wave", span)?;
        }
        Ok((waves, groups))
    }

    fn packs_and_regions(&self, blocks: &Blocks, materials: &[Material]) -> Result<(Vec<Pack>, Vec<Region>), Diag> {
        let mut packs = Vec::new();
        let mut bonded_names = Vec::new();
        for b in get(blocks, "pack") {
            let (p, names) = self.pack(b, materials)?;
            push_unique(&mut packs, p, |p| &p.name, "pack", name_span(b))?;
            bonded_names.push(names);
        }
        super::region::bond_packs(&mut packs, &bonded_names)?;
        let mut regions: Vec<Region> = Vec::new();
        for b in get(blocks, "region") {
            let r = self.region(b, materials, &packs)?;
            if let Some(first) = regions.iter().find(|x| x.name == r.name) {
                return Err(duplicate("region", &r.name, name_span(b)).with_cause(first.span, "first declared here"));
            }
            regions.push(r);
        }
        super::region::check_bonds(&regions, materials, &packs)?;
        if packs.len() > 1 && packs.iter().any(|p| p.periodic.contains(&true)) {
            return Err(Diag::at(packs[1].span, "a periodic pack must be the scene's only pack (the period is the pack's)"));
        }
        if packs.is_empty() {
            return Err(Diag::bare("the scene declares no pack")
                .with_help("add e.g. `pack ground { pattern = A  box = (0, 0, 100, 10)  radius = 0.25 }`"));
        }
        Ok((packs, regions))
    }

    /// Fixes, gravity and `static = none`.
    fn settings(&self, statements: &[Statement], find_group: &dyn Fn(&str, Span) -> Result<usize, Diag>) -> Result<Settings, Diag> {
        let mut out = Settings::default();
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
                    out.fixes.push(Fix { group: g, dofs, span: *span });
                }
                Statement::Gravity { values, span } => {
                    if out.gravity.is_some() {
                        return Err(Diag::at(*span, "gravity is given twice"));
                    }
                    let vals: Vec<Value> = values.iter().map(|e| eval(e, &self.env)).collect::<Result<_, _>>()?;
                    if vals.len() != 1 {
                        return Err(Diag::at(*span, "gravity takes one vector, e.g. gravity = (0, -9.81 m/s2)"));
                    }
                    let g = numbers(&vals[0], 2, Dim::ACCEL, "gravity")?;
                    out.gravity = Some([g[0], g[1]]);
                    out.gravity_span = *span;
                }
                Statement::StaticSetting { values, span } => {
                    let vals: Vec<Value> = values.iter().map(|e| eval(e, &self.env)).collect::<Result<_, _>>()?;
                    if vals.len() != 1 || vals[0].word.as_deref() != Some("none") {
                        return Err(Diag::at(
                            *span,
                            "`static = none` is the only setting of `static`; a static stage is a block: `static { steps = 20000 }`",
                        ));
                    }
                    if out.no_static.is_some() {
                        return Err(Diag::at(*span, "`static = none` is given twice"));
                    }
                    out.no_static = Some(*span);
                }
                _ => {}
            }
        }
        Ok(out)
    }

    fn drives(
        &self,
        blocks: &Blocks,
        find_group: &dyn Fn(&str, Span) -> Result<usize, Diag>,
        find_wave: &dyn Fn(&Value) -> Result<usize, Diag>,
    ) -> Result<Vec<Drive>, Diag> {
        let mut drives = Vec::new();
        for kind in ["drive", "load"] {
            for b in get(blocks, kind) {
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
        Ok(drives)
    }

    fn boundaries(
        &self,
        blocks: &Blocks,
        materials: &[Material],
        packs: &[Pack],
        find_wave: &dyn Fn(&Value) -> Result<usize, Diag>,
    ) -> Result<Vec<Boundary>, Diag> {
        let mut boundaries: Vec<Boundary> = Vec::new();
        for b in get(blocks, "boundary") {
            let side_pack = b.name.as_ref().and_then(|n| Side::parse(&n.name)).map(|s| pack_of_side(packs, s)).unwrap_or(0);
            let random = packs[side_pack].pattern != Pattern::A;
            let bd = self.boundary(b, &materials[packs[0].material], random, find_wave)?;
            let axis = bd.side.normal_axis();
            // A free side of a periodic model is no boundary at all (allowed,
            // so `--set` can make a scene periodic without editing it).
            if packs[0].periodic[axis] && bd.kind.adds_nothing() {
                continue;
            }
            if packs[0].periodic[axis] {
                return Err(Diag::at(
                    name_span(b),
                    format!("the model is periodic along {}: it has no {} boundary", ["x", "y"][axis], bd.side.name()),
                ));
            }
            if boundaries.iter().any(|x| x.side == bd.side) {
                return Err(Diag::at(b.span, format!("the {} side has two boundary blocks", bd.side.name())));
            }
            boundaries.push(bd);
        }
        Ok(boundaries)
    }

    /// The static block, against `static = none` and gravity.
    fn static_stage(&self, blocks: &Blocks, settings: &Settings, text: &str) -> Result<Option<StaticStage>, Diag> {
        let static_stage = match at_most_one(blocks, "static")? {
            None => None,
            Some(b) => {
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
        };
        match (&static_stage, settings.no_static, settings.gravity) {
            (Some(st), Some(none), _) => {
                let (line, col) = crate::diag::line_col(text, none.start);
                return Err(Diag::at(st.span, format!("a static block, but `static = none` at {line}:{col}: give one of them")));
            }
            (None, None, Some(g)) if g != [0.0, 0.0] => {
                return Err(Diag::at(
                    settings.gravity_span,
                    "gravity without a static stage: the ground would start unstressed and sag under its own weight during the dynamic stage, a motion no input caused",
                )
                .with_help("add `static { }` to bring the model to equilibrium under gravity first, or write `static = none` if the sag is wanted"));
            }
            _ => {}
        }
        Ok(static_stage)
    }
}

//! Checked scene to solver model and step plan.

use super::callbacks::CallbackBuilder;
use super::drives::{AppliedForce, PrescribedVelocity};
use super::engines::*;
use super::fusion::{self, Needs, Slots};
use super::statics::StaticSetup;
use super::{Plan, Stage};
use crate::assembly::{self, PackReport};
use crate::boundary::dashpots::{merge_shared_disks, ViscousDashpots};
use crate::boundary::sides::add_sides;
use crate::boundary::stages::{BoundaryStages, SubModel};
use crate::diag::{num, Diag, Span};
use crate::io::record::{MonitorPlan, Outcrop, Target};
use crate::model::DiskField;
use crate::model::World;
use crate::physics::neighbours::NeighbourGrid;
use crate::scene::*;

pub struct Compiled {
    pub world: World,
    pub plan: Plan,
    /// Where the static reactions stage goes once the static stage ran.
    pub reaction_slot: usize,
    pub statics: Option<StaticSetup>,
    pub monitors: Vec<MonitorPlan>,
    pub dt: f64,
    pub dt_limit: f64,
    /// How the step was chosen: the critical step, the per-disk bound.
    pub step: super::time_step::StepChoice,
    pub steps: u64,
    pub packs: Vec<PackReport>,
    pub groups: Vec<Vec<u32>>,
    pub v_limit: f64,
    /// The scene's snapshots, for the recorder.
    pub snapshot: Option<Snapshot>,
    /// Disks each scene region gave its material ([`assembly::Built::region_disks`]).
    pub region_disks: Vec<usize>,
}

impl Compiled {
    /// Makes the disk force arrays current where the step leaves them
    /// unwritten (the same bits the step would have stored), for whatever
    /// reads them between or after steps (the REPL, the final world).
    pub fn refresh_forces(&mut self) {
        refresh_forces(&self.plan, &mut self.world);
    }
}

/// Makes `w`'s disk force arrays current where `plan`'s step leaves them
/// unwritten (the loaded disks, whose forces the step leaves final, keep
/// theirs): [`Compiled::refresh_forces`], and each rank's on ranks.
pub fn refresh_forces(plan: &Plan, w: &mut World) {
    if plan.forces_on_demand {
        let d = &w.disks;
        let kept: Vec<[f64; 3]> = plan.final_forces.iter().map(|&k| [d.fx[k as usize], d.fy[k as usize], d.torque[k as usize]]).collect();
        crate::physics::forces::gather(w);
        let d = &mut w.disks;
        for (&k, f) in plan.final_forces.iter().zip(kept) {
            [d.fx[k as usize], d.fy[k as usize], d.torque[k as usize]] = f;
        }
    }
}

fn bulk_density(m: &Material) -> f64 {
    match m.density {
        Density::Bulk(r) => r,
        Density::Disk(r) => r * (1.0 - 0.16),
    }
}

fn material_pairs(scene: &Scene) -> MaterialPairs {
    MaterialPairs { materials: scene.materials.clone() }
}

/// Neighbour search, contact forces, gather and gravity: the start of every
/// plan.
fn core_engines(world: &World, scene: &Scene, grid: NeighbourGrid) -> Vec<Box<dyn Stage>> {
    let mut core: Vec<Box<dyn Stage>> =
        vec![Box::new(NeighbourUpdate { grid, first: world.bonds.len(), pairs: material_pairs(scene), period: world.period })];
    if !world.bonds.is_empty() {
        core.push(Box::new(BondedForces));
    }
    core.push(Box::new(UnbondedForces { law: world.contacts.law }));
    core.push(Box::new(Gather));
    if let Some(g) = scene.gravity {
        core.push(Box::new(Gravity(g)));
    }
    core
}

/// Compiles `scene`; `callbacks` builds the stages of its callback blocks
/// (the scripting layer's `script::callback_stages::ScriptCallbacks`; `demwave::compile`
/// passes it). The passes: the model, the stages of each effect in their
/// slots, the fusion pass that places them, the monitors, the time step,
/// the watch and the outputs, the static stage.
pub fn compile(scene: &Scene, callbacks: &dyn CallbackBuilder) -> Result<Compiled, Diag> {
    let built = assembly::build(scene)?;
    let mut world = built.world;
    let groups = built.groups;
    let (grid, static_grid) = first_grids(scene, &mut world);
    let mut plan = Plan::new();
    let core = core_engines(&world, scene, grid);
    let reaction_slot = core.len();
    apply_fixes(scene, &groups, &mut world, &mut plan.folded)?;
    let (drive_forces, drive_velocities) = drive_stages(scene, &groups)?;
    let sides = boundary_stages(scene, &groups, &mut world, callbacks)?;
    let BoundaryStages {
        mut held, mut dashpots, forces, velocities, mut after_positions, stiffness, notes, dt_limit: column_dt_limit, ..
    } = sides;
    plan.folded.extend(notes);
    for w in &scene.waves {
        if let WaveShape::Motion(m) = &w.shape {
            plan.folded.push(format!("wave {}: {}", w.name, m.note));
        }
    }
    held.sort_unstable();
    held.dedup();
    // Callback stages (only when the scene declares callbacks: otherwise
    // the plan has no script stage and pays nothing).
    let callback_stages = callbacks.build(scene, &groups)?;
    plan.at_start.extend(callback_stages.at_start);
    plan.at_end.extend(callback_stages.at_end);
    let mut force_slot: Vec<Box<dyn Stage>> = drive_forces.into_iter().chain(forces).chain(callback_stages.step).collect();
    let (dashpots_of_contacts, drag) = crate::damping::rayleigh_stages(scene, &mut world);
    force_slot.extend(dashpots_of_contacts.map(|s| Box::new(s) as Box<dyn Stage>));
    plan.folded.extend(crate::damping::constant_q(scene, &mut world));
    if scene.run.damping > 0.0 {
        force_slot.push(Box::new(LocalDamping(scene.run.damping)));
    }
    merge_shared_disks(&mut dashpots);
    let dashpots = dashpots.into_iter().map(|vb| Box::new(ViscousDashpots(vb)) as Box<dyn Stage>);
    let between = callback_stages.dashpots.into_iter().chain(dashpots).chain(velocities).chain(drive_velocities).collect();
    after_positions.extend(drag.map(|s| Box::new(s) as Box<dyn Stage>));
    // First after the positions: before a layer's relaxation rewrites a
    // broken bond's state, where the kernel marked how it broke.
    if let Some(watch) = crate::fracture::CrackWatch::of(&world) {
        after_positions.insert(0, Box::new(watch));
    }
    let slots = Slots { core, forces: force_slot, between, after_positions };
    let budget = super::budget::declared(scene);
    let needs = Needs { store_forces: records_forces(scene), static_stage: scene.static_stage.is_some(), apart: budget.is_some() };
    fusion::place(&mut plan, slots, &needs, &world);
    if let Some(monitor) = budget {
        super::budget::keep_books(monitor, &mut plan, &mut world)?;
    }

    let monitors = monitor_plans(scene, &world, &groups)?;
    // Time step (the estimate works in the disks' own velocity and force
    // arrays, so it adds nothing to the compile's peak).
    world.shrink_to_fit();
    let step = super::time_step::choose(scene, &mut world, &stiffness, column_dt_limit)?;
    let (dt, dt_limit) = (step.dt, step.limit);
    let steps = step_count(scene, dt, dt_limit).map_err(|e| damping_sets_the_step(e, scene, &step))?;
    check_history_size(scene, &monitors, steps)?;
    world.dt = dt;
    let v_limit = velocity_limit(scene);
    prescribed_speeds_below(scene, v_limit)?;
    watch_and_outputs(&mut plan, scene, &world, &monitors, steps, v_limit)?;
    let statics = scene.static_stage.as_ref().map(|spec| {
        let mut st = Plan::new();
        st.push_all(core_engines(&world, scene, static_grid.expect("made when there is a static stage")));
        st.push(LocalDamping(spec.damping));
        st.push(VelocityUpdate);
        st.push(Hold { disks: held.clone() });
        st.push(PositionUpdate);
        st.push(StabilityWatch { every: 64, last: spec.max_steps, v_limit, share: None });
        StaticSetup { plan: st, held, spec: spec.clone() }
    });
    let snapshot = scene.snapshot.clone();
    Ok(Compiled {
        world,
        plan,
        reaction_slot,
        statics,
        monitors,
        dt,
        dt_limit,
        step,
        steps,
        packs: built.packs,
        groups,
        v_limit,
        snapshot,
        region_disks: built.region_disks,
    })
}

/// The neighbour grid's first build, in place: the time step needs the
/// contact list, and the first plan to run takes this grid, so its first
/// step finds it built (one grid and one list at the peak, not two). With
/// a static stage the static plan takes it, and the dynamic plan's grid
/// starts empty: the static stage moves the disks before it runs.
fn first_grids(scene: &Scene, world: &mut World) -> (NeighbourGrid, Option<NeighbourGrid>) {
    let r_min = world.disks.r.iter().cloned().fold(f64::INFINITY, f64::min);
    let skin = scene.run.skin.unwrap_or(0.4 * r_min);
    let mut grid = NeighbourGrid::new(skin, world.disks.len(), &world.contacts);
    grid.rebuild(&world.disks, world.period.as_ref(), &mut world.contacts, world.bonds.len(), &material_pairs(scene));
    match scene.static_stage {
        None => (grid, None),
        Some(_) => (NeighbourGrid::new(skin, world.disks.len(), &world.contacts), Some(grid)),
    }
}

/// A group's disks; refused where it holds none.
fn group_disks(scene: &Scene, groups: &[Vec<u32>], g: usize, span: Span) -> Result<Vec<u32>, Diag> {
    if groups[g].is_empty() {
        return Err(Diag::at(span, format!("group `{}` holds no disk", scene.groups[g].name)));
    }
    Ok(groups[g].clone())
}

/// Fixes fold into zero inverse masses (no per-step cost), said in the plan.
fn apply_fixes(scene: &Scene, groups: &[Vec<u32>], world: &mut World, folded: &mut Vec<String>) -> Result<(), Diag> {
    for fix in &scene.fixes {
        let disks = group_disks(scene, groups, fix.group, fix.span)?;
        for &k in &disks {
            let k = k as usize;
            for dof in &fix.dofs {
                match dof {
                    Dof::X => world.disks.inv_mx[k] = 0.0,
                    Dof::Y => world.disks.inv_my[k] = 0.0,
                    Dof::Rotation => world.disks.inv_i[k] = 0.0,
                }
            }
        }
        let names: Vec<&str> = fix
            .dofs
            .iter()
            .map(|d| match d {
                Dof::X => "x",
                Dof::Y => "y",
                Dof::Rotation => "rotation",
            })
            .collect();
        folded.push(format!(
            "fix {} {} on {} disks (zero inverse mass: no per-step cost)",
            scene.groups[fix.group].name,
            names.join(" "),
            disks.len()
        ));
    }
    Ok(())
}

type Stages = Vec<Box<dyn Stage>>;

/// The drives' stages: applied forces (before the velocity update) and
/// prescribed velocities (after it).
fn drive_stages(scene: &Scene, groups: &[Vec<u32>]) -> Result<(Stages, Stages), Diag> {
    let (mut forces, mut velocities): (Stages, Stages) = (Vec::new(), Vec::new());
    for d in &scene.drives {
        let disks = group_disks(scene, groups, d.group, d.span)?;
        let waves = [d.waves[0].map(|w| scene.waves[w].clone()), d.waves[1].map(|w| scene.waves[w].clone())];
        let group = scene.groups[d.group].name.clone();
        match d.kind {
            DriveKind::Force => forces.push(Box::new(AppliedForce { group, split_over: disks.len(), disks, waves, split: d.split })),
            DriveKind::Velocity => velocities.push(Box::new(PrescribedVelocity { group, disks, waves })),
        }
    }
    Ok((forces, velocities))
}

/// Each side's kind adds its stages (`boundary::sides`); a kind whose
/// sides step a model beside this one (the free-field column) is handed
/// this compiler for it. The column's static stage (under gravity) runs
/// here, before the model's: its state at rest is what the sides are
/// coupled to.
fn boundary_stages(scene: &Scene, groups: &[Vec<u32>], world: &mut World, callbacks: &dyn CallbackBuilder) -> Result<BoundaryStages, Diag> {
    let compile_column = |column: &Scene| {
        let mut c = compile(column, callbacks)?;
        let settled = match c.statics.as_mut() {
            Some(st) => Some(
                super::statics::settle(&mut c.world, st, &mut c.plan, c.reaction_slot)
                    .map_err(|e| Diag::bare(format!("its static stage failed: {}", e.message)))?,
            ),
            None => None,
        };
        Ok(SubModel { world: c.world, plan: c.plan, settled, dt_limit: c.dt_limit })
    };
    let side_disks = |b: &Boundary| groups[scene.group_index(b.side.name()).unwrap()].clone();
    add_sides(scene, &side_disks, world, &compile_column)
}

/// Monitors and snapshots of forces read every disk's force: the step
/// must store them all.
fn records_forces(scene: &Scene) -> bool {
    let forces = |q: &Quantity| matches!(q, Quantity::Disk(DiskField::Fx | DiskField::Fy));
    scene.monitors.iter().any(|m| m.record.iter().any(forces)) || scene.snapshot.as_ref().is_some_and(|s| s.fields.iter().any(forces))
}

/// What each monitor records from.
fn monitor_plans(scene: &Scene, world: &World, groups: &[Vec<u32>]) -> Result<Vec<MonitorPlan>, Diag> {
    let mut monitors = Vec::new();
    let ext = world.disks.extent();
    let pad = world.disks.r_max();
    for m in &scene.monitors {
        if let Some(q) = m.record.iter().find(|q| matches!(q, Quantity::Cracks(_))).filter(|_| world.bonds.strength.is_none()) {
            return Err(Diag::at(
                m.span,
                format!("monitor `{}` records `{}`, but no bond can break: give a bonded material a strength", m.name, q.name()),
            ));
        }
        let target = match &m.target {
            MonitorTarget::Point(p) => {
                if p[0] < ext[0] - 2.0 * pad || p[0] > ext[2] + 2.0 * pad || p[1] < ext[1] - 2.0 * pad || p[1] > ext[3] + 2.0 * pad {
                    return Err(Diag::at(
                        m.span,
                        format!(
                            "monitor `{}` at ({}, {}) is outside the model (disk centres span x {:.4}..{:.4}, y {:.4}..{:.4})",
                            m.name,
                            num(p[0]),
                            num(p[1]),
                            ext[0],
                            ext[2],
                            ext[1],
                            ext[3]
                        ),
                    ));
                }
                Target::Disk(assembly::groups::nearest(&world.disks, *p).unwrap())
            }
            MonitorTarget::Group(g) => Target::Group(group_disks(scene, groups, *g, m.span)?),
            MonitorTarget::Global => Target::Global,
            MonitorTarget::Outcrop(side) => outcrop_target(scene, *side, m)?,
        };
        monitors.push(MonitorPlan {
            name: m.name.clone(),
            target,
            every: m.every,
            quantities: m.record.clone(),
            per_disk_peaks: m.per_disk_peaks,
        });
    }
    Ok(monitors)
}

/// The fastest a disk may move before the run is stopped as unstable: the
/// stiffest material's `sqrt((E_c + E_b) / density)`.
fn velocity_limit(scene: &Scene) -> f64 {
    scene.materials.iter().map(|m| ((m.e_c + m.bond.as_ref().map(|b| b.e_b).unwrap_or(0.0)) / bulk_density(m)).sqrt()).fold(0.0, f64::max)
}

/// The stability watch, the recorder and the snapshots, at the step's end.
fn watch_and_outputs(
    plan: &mut Plan,
    scene: &Scene,
    world: &World,
    monitors: &[MonitorPlan],
    steps: u64,
    v_limit: f64,
) -> Result<(), Diag> {
    plan.push(StabilityWatch { every: 64, last: steps, v_limit, share: None });
    if !monitors.is_empty() {
        plan.push(Record);
    }
    if let Some(s) = &scene.snapshot {
        snapshot_size(s, world, steps, scene.limits.max_output_bytes)?;
        let when = match &s.times {
            SnapshotTimes::Every(e) => format!("every {e} s from t = 0"),
            SnapshotTimes::At(ts) => format!("at {} times", ts.len()),
        };
        let fields: Vec<&str> = s.fields.iter().map(|q| q.name()).collect();
        plan.push(Snapshots {
            detail: format!(
                "{when}: positions, radius, {} of every disk to snapshots/*.vtu (with snapshots.pvd) and /snapshots in result.h5",
                fields.join(", ")
            ),
        });
    }
    Ok(())
}

/// An outcrop monitor's motion: twice the incident wave of the side's input.
fn outcrop_target(scene: &Scene, side: Side, m: &Monitor) -> Result<Target, Diag> {
    let b = scene.boundaries.iter().find(|b| b.side == side && b.has_input()).ok_or_else(|| {
        Diag::at(m.span, format!("monitor `{}`: the {} side has no input wave, so it has no outcrop motion", m.name, side.name()))
    })?;
    if b.motion == InputMotion::Within {
        return Err(Diag::at(
            m.span,
            format!(
                "monitor `{}`: the {} side's input is the motion within the ground (`motion = within`), not an outcrop motion",
                m.name,
                side.name()
            ),
        ));
    }
    let outcrop = |w: Option<usize>| w.map(|w| scene.waves[w].scaled(2.0 * b.motion.incident_share()));
    Ok(Target::Outcrop(Box::new(Outcrop { side, normal: outcrop(b.input_n), shear: outcrop(b.input_s) })))
}

/// Holds disks still during the static stage.
pub struct Hold {
    pub disks: Vec<u32>,
}

impl super::Stage for Hold {
    fn name(&self) -> String {
        "hold boundary disks".into()
    }
    fn detail(&self) -> String {
        format!("{} disks of the dynamic boundaries held during the static stage", self.disks.len())
    }
    fn apply(&mut self, w: &mut World, _: &mut super::Context) -> Result<(), super::StepError> {
        for &k in &self.disks {
            w.disks.vx[k as usize] = 0.0;
            w.disks.vy[k as usize] = 0.0;
            w.disks.spin[k as usize] = 0.0;
        }
        Ok(())
    }
}

/// The dynamic stage's step count, after refusing a time step that is
/// zero, subnormal or not finite (a degenerate model: a stiffness that
/// overflows, a mass that underflows) and a count past [`MAX_STEPS`].
/// A step-size error names the damped material that set the step, when one did.
fn damping_sets_the_step(e: Diag, scene: &Scene, step: &super::time_step::StepChoice) -> Diag {
    match step.damped {
        Some(d) => {
            let m = &scene.materials[d.material];
            e.with_cause(
                m.span,
                format!(
                    "material `{}`'s damping sets the step: its dashpots' ratio {:.3e} at its highest frequency leaves {:.3e} of its undamped step",
                    m.name,
                    d.ratio,
                    crate::damping::step_factor(d.ratio)
                ),
            )
        }
        None => e,
    }
}

fn step_count(scene: &Scene, dt: f64, dt_limit: f64) -> Result<u64, Diag> {
    if !dt.is_normal() || dt < 0.0 {
        return Err(Diag::at(
            scene.run.span,
            format!("the time step comes out as {dt:e} s (stability limit {dt_limit:e} s): the model's stiffness, masses or boundary springs are degenerate"),
        )
        .with_help("check the materials' moduli and density, the disk sizes and the boundaries' `L` against each other"));
    }
    let steps = (scene.run.duration / dt).ceil();
    if steps.is_nan() || steps > MAX_STEPS {
        return Err(Diag::at(
            scene.run.span,
            format!(
                "duration = {} s at dt = {dt:.4e} s is {steps:.3e} steps, over the limit of {MAX_STEPS:e}",
                crate::diag::num(scene.run.duration)
            ),
        )
        .with_help("a shorter duration, or a coarser model (a larger time step)"));
    }
    Ok(steps as u64)
}

/// Most memory the histories may take (they are held for the summary's
/// peaks and the script API as well as written).
const MAX_HISTORY_BYTES: f64 = 4.0 * (1u64 << 30) as f64;

/// Refuses monitors that would record more than [`MAX_HISTORY_BYTES`] of
/// histories over the run (a long duration recorded every step).
fn check_history_size(scene: &Scene, monitors: &[MonitorPlan], steps: u64) -> Result<(), Diag> {
    let Some(every) = monitors.iter().map(|m| m.every).min() else {
        return Ok(());
    };
    let rows = (steps / every) as f64 + 2.0;
    let columns = 1 + monitors.iter().map(|m| m.quantities.len()).sum::<usize>();
    let bytes = rows * columns as f64 * 8.0;
    if bytes <= MAX_HISTORY_BYTES {
        return Ok(());
    }
    let first = scene.monitors.iter().find(|m| m.every == every).map(|m| m.span).unwrap_or(scene.run.span);
    let need = (bytes / MAX_HISTORY_BYTES).ceil() as u64 * every;
    Err(Diag::at(
        first,
        format!(
            "the histories would hold {rows:.3e} rows of {columns} columns ({:.1} GB) over {steps} steps, over the limit of 4 GiB",
            bytes / 1e9
        ),
    )
    .with_help(format!("record less often: `every = {need}` (steps) on the monitors, or fewer quantities")))
}

/// Refuses snapshots that would write more than `limit` bytes (`--max-output`),
/// estimated from their count (at most one a step) and their size, before
/// anything runs.
fn snapshot_size(s: &Snapshot, world: &World, steps: u64, limit: u64) -> Result<(), Diag> {
    let duration = steps as f64 * world.dt;
    let scheduled = match &s.times {
        SnapshotTimes::Every(e) => (duration / e + 0.5 * world.dt / e).floor() + 1.0,
        SnapshotTimes::At(ts) => ts.len() as f64,
    };
    let count = scheduled.min(steps as f64 + 1.0);
    if s.cracks && world.bonds.strength.is_none() {
        return Err(Diag::at(s.span, "`cracks = true`, but no bond can break: give a bonded material a strength"));
    }
    let each = crate::io::snapshot::snapshot_bytes(world.disks.len(), world.bonds.len(), s.fields.len(), s.bonds, s.cracks);
    let total = count * each;
    if total > limit as f64 {
        return Err(Diag::at(
            s.span,
            format!(
                "these snapshots would write about {} ({count:.0} snapshots of {} each, {} disks), over the limit of {} (--max-output)",
                crate::io::files::bytes_rounded(total),
                crate::io::files::bytes_rounded(each),
                world.disks.len(),
                if limit.is_multiple_of(1 << 20) { crate::io::files::bytes_text(limit) } else { crate::io::files::bytes_rounded(limit as f64) }
            ),
        )
        .with_help("take fewer snapshots (a larger `every`, fewer `at` times) or fewer fields, or raise the limit with --max-output SIZE (e.g. --max-output 100GB) if the disk has the room"));
    }
    Ok(())
}

/// A prescribed velocity (a velocity drive, an input boundary's incident
/// wave) at or above the stability watch's limit would stop the run at its
/// first look, blamed on the time step; it is a wrong scale or unit, and is
/// refused at the wave.
fn prescribed_speeds_below(scene: &Scene, v_limit: f64) -> Result<(), Diag> {
    let velocity_drives = scene.drives.iter().filter(|d| d.kind == DriveKind::Velocity).flat_map(|d| d.waves.iter().flatten().copied());
    let inputs = scene.boundaries.iter().flat_map(|b| [b.input_n, b.input_s].into_iter().flatten());
    for w in velocity_drives.chain(inputs).map(|k| &scene.waves[k]) {
        let peak = w.peak_abs();
        // (A NaN peak is refused too.)
        if peak.is_nan() || peak >= v_limit {
            return Err(Diag::at(
                w.span,
                format!(
                    "wave `{}` prescribes a velocity of up to {peak:.4e} m/s, at or above the model's limit of {v_limit:.4e} m/s (its stiffest material's sqrt((E_c + E_b) / density)), where the run would stop as unstable",
                    w.name
                ),
            )
            .with_help("a ground motion is a small fraction of the wave speed: check the record's unit and the wave's `scale`"));
        }
    }
    Ok(())
}

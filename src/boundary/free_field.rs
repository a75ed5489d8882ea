//! Free-field boundary (docs/method.md §7, paper §4; FLAC's eqs. 20-21 in disk
//! form): each left or right boundary disk of diameter `D` at height `y`
//! feels `-beta rho c D (v - v_ff) + F_ff`.
//!
//! `v_ff` is the free field's velocity at that height (the mass-weighted
//! mean of the column disks whose centres lie within `D/2` of `y`), and
//! `F_ff` the force the column carries across a vertical plane over that
//! height: the push of the ground beyond the side, had the model gone on
//! (`sigma_x l_x D`, `tau_xy l_x D` of eq. 20, measured on the particles
//! instead of computed from a continuum).
//!
//! The column is the model's own pack cut to one repeat width at the left
//! edge (three lattice columns, or one pbrick; Pattern C keeps its bottom
//! and top rows and drops the side rows, so the column is the interior's
//! ground), periodic along x so that it moves as a 1D column, with the
//! model's bottom and top boundaries and nothing else. The plane is its
//! periodic seam: every contact across the seam gives its force to the
//! side disk nearest its height, so the column's whole traction reaches the
//! side, each contact once. The column steps with the model, one step each.
//!
//! The dashpot half is the viscous boundary's semi-implicit stage; this
//! stage adds `c v_ff` (at the whole step: the mean of the column's
//! half-step velocities) and `F_ff` before the velocity update.

use crate::diag::{Diag, Span};
use crate::lang::fields::Fields;
use crate::lang::kinds::{KindReader, SideFacts};
use crate::model::contacts::J_BIT;
use crate::physics::forces::record_of;
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use std::cell::RefCell;
use std::rc::Rc;

use crate::stage::{visit, Context, Fusion, Localization, Plan, Stage, StepError};
use crate::scene::{Boundary, KindSpec, Pack, Pattern, Scene, Side, TimeStep};

use super::column_coupling::{Bands, ColumnMotion, LayerCoupling, LayerRequest};
use super::dashpots::ViscousBoundary;
use super::kind::BoundaryKind;
use super::stages::{BoundaryStages, SubModel, SubModelCompiler};

/// The kind (its line in `boundary::KINDS`).
pub struct FreeField;

impl KindReader for FreeField {
    fn name(&self) -> &'static str {
        "free_field"
    }
    fn read(&self, _: &mut Fields, at: &SideFacts) -> Result<Box<dyn KindSpec>, Diag> {
        left_or_right(at.side, at.kind_span, "a free_field boundary")?;
        Ok(Box::new(FreeFieldSpec))
    }
}

impl BoundaryKind for FreeField {
    fn add_side(&self, b: &Boundary, disks: Vec<u32>, w: &mut World, _: &Scene, out: &mut BoundaryStages) -> Result<(), Diag> {
        add_free_field_side(b, disks, w, out);
        Ok(())
    }
    /// One column serves every free-field side (and every layer closed by
    /// the free field), built once they are all in.
    fn finish(&self, scene: &Scene, w: &World, out: &mut BoundaryStages, compile: &SubModelCompiler) -> Result<(), Diag> {
        if let Some((stage, limit)) = column_stage(scene, w, &out.free_field, &out.free_field_layers, compile)? {
            out.forces.push(Box::new(stage));
            out.dt_limit = out.dt_limit.min(limit);
        }
        Ok(())
    }
}

/// A free-field side has no fields of its own.
#[derive(Clone, Debug)]
pub struct FreeFieldSpec;

impl KindSpec for FreeFieldSpec {
    fn name(&self) -> &'static str {
        "free_field"
    }
    fn check_packs(&self, packs: &[Pack], span: Span) -> Result<(), Diag> {
        one_pack(packs, span)
    }
}

/// The column is vertical: what takes the free field from it (`what`, as
/// a message names it) is a left or right side.
pub fn left_or_right(side: Side, span: Span, what: &str) -> Result<(), Diag> {
    if side.normal_axis() != 0 {
        return Err(Diag::at(
            span,
            format!("{what} is a left or right side (its free-field column is vertical), not the {} side", side.name()),
        ));
    }
    Ok(())
}

/// The column is the model's own pack cut to one repeat width: refuses a
/// scene of several packs.
pub fn one_pack(packs: &[Pack], span: Span) -> Result<(), Diag> {
    if packs.len() > 1 {
        return Err(Diag::at(span, "a free-field boundary builds its column from the model's pack: the scene must have one pack"));
    }
    Ok(())
}

/// One free-field side: the model's boundary disks and where the column
/// gives them their free field.
struct SideCoupling {
    side: Side,
    /// Boundary disks in order of height, and their heights.
    model: Vec<u32>,
    height: Vec<f64>,
    /// Dashpot coefficients along x and y, per disk (as the side's viscous dashpots).
    cx: Vec<f64>,
    cy: Vec<f64>,
    /// Column disks in each disk's height band.
    bands: Bands,
    /// Per disk: the band's velocity before the column's step, and the seam force (x, y, torque).
    v_before: Vec<[f64; 2]>,
    force: Vec<[f64; 3]>,
    /// The seam force at the dynamic start (the static stress of a column
    /// under gravity): the model's static reactions stand for it already,
    /// so the side gets what the column adds to it.
    at_rest: Vec<[f64; 3]>,
}

impl SideCoupling {
    fn new(b: &Boundary, disks: &[u32], w: &World, column: &World) -> Result<Self, String> {
        let mut model = disks.to_vec();
        model.sort_by(|&a, &c| w.disks.y[a as usize].total_cmp(&w.disks.y[c as usize]).then(a.cmp(&c)));
        let height: Vec<f64> = model.iter().map(|&k| w.disks.y[k as usize]).collect();
        let vb = ViscousBoundary::new(b, model.clone(), w);
        let mut bands = Bands::default();
        for &k in &model {
            bands.push_band(w.disks.y[k as usize], w.disks.r[k as usize], &column.disks)?;
        }
        let n = model.len();
        Ok(SideCoupling {
            side: b.side,
            model,
            height,
            cx: vb.cx,
            cy: vb.cy,
            bands,
            v_before: vec![[0.0; 2]; n],
            force: vec![[0.0; 3]; n],
            at_rest: vec![[0.0; 3]; n],
        })
    }

    /// The boundary disk nearest height `y` (lowest index on ties).
    fn nearest(&self, y: f64) -> usize {
        let n = self.height.partition_point(|&h| h < y);
        if n == 0 {
            0
        } else if n == self.height.len() || y - self.height[n - 1] <= self.height[n] - y {
            n - 1
        } else {
            n
        }
    }
}

/// The column and what it hands the sides and layers: one per rank's
/// process, shared by the stage built for the whole model and its twins.
pub struct ColumnRun {
    column: World,
    plan: Plan,
    ctx: Context,
    sides: Vec<SideCoupling>,
    /// Column disks near its seam (whose contacts may cross it).
    seam_disks: Vec<u32>,
    /// Half the column's period: a contact longer than this along x crosses the seam.
    half_width: f64,
    width: f64,
    bonds: usize,
    /// The model disks the column's forces go to (both sides').
    forced: Vec<u32>,
    /// Absorbing layers closed by the free field: the column's motion at
    /// their disks and bonds, worked out once for them all (`motion`).
    layers: Vec<LayerCoupling>,
    motion: Option<ColumnMotion>,
    /// Its static stage's steps and the ratio reached, if it ran one.
    settled: Option<(u64, f64)>,
}

/// The column's static ratio, of the model's.
const COLUMN_RATIO: f64 = 1e-2;

/// Width of the column: one repeat of the pack at its left edge.
fn column_width(scene: &Scene) -> f64 {
    let pack = &scene.packs[0];
    match pack.pattern {
        Pattern::A => 2.0 * pack.radius + 2.0 * pack.spacing,
        Pattern::B | Pattern::C => pack.brick[0],
    }
}

/// The column's scene: the model's pack cut to the column's width, no
/// holes, no side rows, periodic along x; the model's bottom and top
/// boundaries; no monitors, loads, fixes or callbacks (the free field is
/// the ground's answer to the base input alone).
pub fn column_scene(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    let width = column_width(scene);
    let pack = &mut s.packs[0];
    pack.region[2] = pack.region[0] + width;
    pack.holes.clear();
    pack.periodic[0] = true;
    pack.rows.retain(|r| r.normal_axis() == 1);
    s.boundaries.retain(|b| b.side.normal_axis() == 1);
    s.monitors.clear();
    s.snapshot = None;
    s.callbacks.clear();
    s.drives.clear();
    s.fixes.clear();
    // The column keeps the model's static stage: under gravity it comes to
    // its own equilibrium first (the compiler runs it before handing the
    // column over), and its held base's reactions carry into its dynamic
    // stage. It settles to a hundredth of the model's ratio (within four
    // times its steps; it is one repeat of the pack, so they are cheap):
    // what it leaves unbalanced, the model's sides follow as a drift (a
    // 60 m Pattern C ground under gravity, its surface at rest: 9.7e-5
    // m/s with free-field sides and 1.5e-4 with the layer on the free
    // field at the model's own ratio, 4.4e-5 and 2.0e-5 at a hundredth).
    if let Some(st) = s.static_stage.as_mut() {
        st.ratio *= COLUMN_RATIO;
        st.max_steps = st.max_steps.saturating_mul(4);
    }
    // The model's time step serves both; the column only reports its
    // limit, by the model's own kind of estimate.
    s.run.dt = match scene.run.dt {
        TimeStep::Bound { .. } => TimeStep::Bound { safety: 1.0 },
        _ => TimeStep::Auto { safety: 1.0 },
    };
    s
}

/// A free-field side: its dashpots now, the column (shared by the
/// free-field sides) once every side is in ([`column_stage`]).
pub fn add_free_field_side(spec: &Boundary, disks: Vec<u32>, w: &World, out: &mut BoundaryStages) {
    out.held.extend_from_slice(&disks);
    out.dashpots.push(ViscousBoundary::new(spec, disks.clone(), w));
    out.free_field.push((spec.clone(), disks));
}

/// The column stage for the free-field sides collected (none: `None`),
/// from the column's model and plan, which `compile_column` (the compiler)
/// builds from [`column_scene`] and hands over, and its time step limit.
fn column_stage(
    scene: &Scene,
    w: &World,
    sides: &[(Boundary, Vec<u32>)],
    layers: &[LayerRequest],
    compile_column: &SubModelCompiler,
) -> Result<Option<(FreeFieldColumn, f64)>, Diag> {
    let Some((first, _)) = sides.first() else { return Ok(None) };
    let column = compile_column(&column_scene(scene))
        .map_err(|d| Diag::at(first.span, format!("the free-field column cannot be built: {}", d.message)))?;
    let limit = column.dt_limit;
    let mut stage = ColumnRun::new(w, sides, column)?;
    // Where the model's repeats start along x: a pbrick pack's tiling
    // origin; a lattice's first column, at the (extended) box's edge, as
    // the column's.
    let pack = &scene.packs[0];
    let tiling = if pack.pattern == Pattern::A { pack.region[0] } else { pack.origin[0] };
    for l in layers {
        let coupling = LayerCoupling::new(l, w, &stage.column, tiling).map_err(|m| Diag::at(first.span, m))?;
        stage.layers.push(coupling);
    }
    if !stage.layers.is_empty() {
        stage.motion = Some(ColumnMotion::new(&stage.column));
    }
    let forced = stage.forced.clone();
    Ok(Some((FreeFieldColumn { run: Rc::new(RefCell::new(stage)), forced, on: None }, limit)))
}

/// The free-field sides' stage: steps the column and adds its forces to
/// the side disks (on a rank, to those it owns: every rank steps the
/// column, which depends on nothing of the model's).
pub struct FreeFieldColumn {
    run: Rc<RefCell<ColumnRun>>,
    /// The model disks the column's forces go to (both sides').
    forced: Vec<u32>,
    /// On a rank: per side, each side disk's local index where the rank owns it.
    on: Option<Vec<Vec<Option<u32>>>>,
}

impl ColumnRun {
    /// The column for the scene's free-field boundaries (`sides`, each with
    /// its boundary disks), from the column's model and plan, which the
    /// compiler builds from [`column_scene`] and hands over.
    pub fn new(w: &World, sides: &[(Boundary, Vec<u32>)], column: SubModel) -> Result<Self, Diag> {
        let settled = column.settled;
        let mut couplings = Vec::new();
        for (b, disks) in sides {
            couplings.push(SideCoupling::new(b, disks, w, &column.world).map_err(|m| Diag::at(b.span, m))?);
        }
        let period = column.world.period.expect("the column is periodic");
        let (x0, width) = (period.origin[0], period.length[0]);
        // Wider than any contact across the seam, bond gaps included.
        let reach = 5.0 * column.world.disks.r_max();
        let d = &column.world.disks;
        let seam_disks = (0..d.len()).filter(|&k| d.x[k] - x0 < reach || x0 + width - d.x[k] < reach).map(|k| k as u32).collect();
        let mut stage = ColumnRun {
            half_width: 0.5 * width,
            width,
            seam_disks,
            bonds: column.world.bonds.len(),
            column: column.world,
            plan: column.plan,
            ctx: Context::new(None),
            forced: couplings.iter().flat_map(|s| s.model.iter().copied()).collect(),
            sides: couplings,
            layers: Vec::new(),
            motion: None,
            settled,
        };
        // The column's contact forces are those of its last force
        // evaluation (zero from rest without gravity; its static state with).
        if settled.is_some() {
            stage.gather_seam_forces();
            for s in &mut stage.sides {
                s.at_rest.clone_from(&s.force);
            }
        }
        Ok(stage)
    }

    /// Hands each contact across the seam to the side disk nearest its
    /// height: on the left side the force on its low-x end (the ground
    /// beyond pushing on the near-seam disk), on the right the force on its
    /// high-x end.
    fn gather_seam_forces(&mut self) {
        for s in &mut self.sides {
            s.force.iter_mut().for_each(|f| *f = [0.0; 3]);
        }
        let (con, d) = (&self.column.contacts, &self.column.disks);
        // The contacts' whole forces: the law's, and what stages add to them
        // (material damping), in the stages' order.
        let mut added = false;
        visit(&self.plan.stages, &mut |s| added |= s.contact_forces().is_some());
        for &k in &self.seam_disks {
            let k = k as usize;
            for &e in &con.adj[con.adj_start[k] as usize..con.adj_start[k + 1] as usize] {
                if e & J_BIT != 0 {
                    continue; // each contact once, from its `i` end
                }
                let c = e as usize;
                let (i, j) = (con.i[c] as usize, con.j[c] as usize);
                if (d.x[j] - d.x[i]).abs() <= self.half_width {
                    continue;
                }
                let mut o = con.record(c, &d.r);
                if added {
                    visit(&self.plan.stages, &mut |s| {
                        if let Some(a) = s.contact_forces() {
                            for (sum, part) in o.iter_mut().zip(record_of(a, c, d.r[i], d.r[j])) {
                                *sum += part;
                            }
                        }
                    });
                }
                // Force and torque on j are (o0, o1, o3); on i (-o0, -o1, o2).
                let (on_i, on_j) = ([-o[0], -o[1], o[2]], [o[0], o[1], o[3]]);
                let (low, high) = if d.x[i] < d.x[j] { (on_i, on_j) } else { (on_j, on_i) };
                let y = 0.5 * (d.y[i] + d.y[j]);
                for s in &mut self.sides {
                    let f = if s.side == Side::Left { low } else { high };
                    let n = s.nearest(y);
                    for (sum, part) in s.force[n].iter_mut().zip(f) {
                        *sum += part;
                    }
                }
            }
        }
    }
}

impl ColumnRun {
    fn detail(&self) -> String {
        let sides: Vec<String> = self.sides.iter().map(|s| format!("{} ({} disks)", s.side.name(), s.model.len())).collect();
        let stages: Vec<String> = self.plan.stages.iter().map(|s| s.name()).collect();
        let mut s = format!(
            "periodic column {:.4} m wide, {} disks, {} bonds, one step per step [{}]; on {}: c v_ff + the column's force across its seam",
            self.width,
            self.column.disks.len(),
            self.bonds,
            stages.join(", "),
            sides.join(", ")
        );
        if let Some((steps, ratio)) = self.settled {
            s += &format!(
                "; settled under gravity first ({steps} steps to an unbalanced ratio of {ratio:.2e}, aiming at a hundredth of the model's)"
            );
        }
        for l in &self.layers {
            s += &format!("; the free field of {}", l.describe());
        }
        s
    }
    /// The column is a model of its own: its world and its plan's state.
    fn save(&self, w: &mut StateWriter) {
        self.column.save_state(w);
        self.plan.save_state(w);
        if let Some(m) = &self.motion {
            m.save(w);
        }
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.column.restore_state(r).map_err(|e| format!("the free-field column: {e}"))?;
        self.plan.restore_state(r).map_err(|e| format!("the free-field column: {e}"))?;
        if let Some(m) = &mut self.motion {
            m.restore(r).map_err(|e| format!("the free-field column's layers: {e}"))?;
        }
        Ok(())
    }
    fn apply(&mut self, w: &mut World, on: Option<&[Vec<Option<u32>>]>) -> Result<(), StepError> {
        self.column.dt = w.dt;
        self.column.t = w.t;
        self.column.step = w.step;
        for s in &mut self.sides {
            for n in 0..s.model.len() {
                s.v_before[n] = s.bands.velocity(n, &self.column.disks);
            }
        }
        if let Some(m) = &mut self.motion {
            m.before_step(&self.column.disks);
        }
        self.plan
            .step(&mut self.column, &mut self.ctx)
            .map_err(|e| StepError { message: format!("in the free-field column: {}", e.message), ..e })?;
        // The column's contact forces are those of the step just taken (at t).
        self.gather_seam_forces();
        if let Some(m) = &mut self.motion {
            m.after_step(&self.column);
            for l in &self.layers {
                l.hand_over(m);
            }
        }
        for (side, s) in self.sides.iter().enumerate() {
            for n in 0..s.model.len() {
                let m = match on {
                    None => s.model[n] as usize,
                    Some(on) => match on[side][n] {
                        Some(k) => k as usize,
                        None => continue,
                    },
                };
                let v = s.bands.velocity(n, &self.column.disks);
                let v_ff = [0.5 * (s.v_before[n][0] + v[0]), 0.5 * (s.v_before[n][1] + v[1])];
                let (f, r) = (s.force[n], s.at_rest[n]);
                w.disks.fx[m] += (f[0] - r[0]) + s.cx[n] * v_ff[0];
                w.disks.fy[m] += (f[1] - r[1]) + s.cy[n] * v_ff[1];
                w.disks.torque[m] += f[2] - r[2];
            }
        }
        Ok(())
    }
}

impl Stage for FreeFieldColumn {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Inputs)
    }
    fn name(&self) -> String {
        "free-field column".into()
    }
    fn detail(&self) -> String {
        self.run.borrow().detail()
    }
    /// Its forces depend on the column alone (and the time), never on the
    /// model's state: the model's step can fuse its gather and update.
    fn fusion(&self) -> Fusion<'_> {
        Fusion::AddsForcesTo(&self.forced)
    }
    /// The column is a model of its own: its world and its plan's state.
    fn save(&self, w: &mut StateWriter) {
        self.run.borrow().save(w)
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.run.borrow_mut().restore(r)
    }
    /// The same column (each rank steps its own copy of it), its forces
    /// on the side disks the rank owns.
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        let run = self.run.borrow();
        let on: Vec<Vec<Option<u32>>> =
            run.sides.iter().map(|s| s.model.iter().map(|&g| loc.local(g).filter(|&k| loc.owned[k as usize])).collect()).collect();
        let forced = loc.owned_of(&self.forced).0;
        Ok(Box::new(FreeFieldColumn { run: self.run.clone(), forced, on: Some(on) }))
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        self.run.borrow_mut().apply(w, self.on.as_deref())
    }
}

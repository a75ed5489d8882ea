//! The static stage (paper §2.1): the model cycled with local damping and
//! its boundary disks held until the unbalanced force is small, then the
//! holding reactions kept as constant loads of the dynamic stage.

use super::{Context, Plan};
use crate::boundary::static_switch::StaticReactions;
use crate::model::{StepError, World};
use crate::scene::StaticStage;

pub struct StaticSetup {
    pub plan: Plan,
    pub held: Vec<u32>,
    pub spec: StaticStage,
}

/// Runs the static stage: held boundary disks, damped cycling until the unbalanced
/// force ratio falls below the tolerance; then reactions and a fresh start.
pub fn settle(w: &mut World, st: &mut StaticSetup, dynamic: &mut Plan, reaction_slot: usize) -> Result<(u64, f64), StepError> {
    let mut ctx = Context::new(None);
    // Local damping `-alpha |F| sign(v)` can add to a force that opposes
    // the motion, up to (1 + alpha) |F|: the stiffest mode then needs a
    // step sqrt(1 + alpha) times shorter than the dynamic one (a 10 x 20 m
    // lattice held on three sides blew up at 0.8 of the critical step).
    let dynamic_dt = w.dt;
    w.dt = dynamic_dt / (1.0 + st.spec.damping).sqrt();
    let mut ratio = f64::INFINITY;
    let mut steps = 0;
    let warm = super::keep_warm::KeepWarm::start();
    while steps < st.spec.max_steps {
        st.plan.step(w, &mut ctx)?;
        steps += 1;
        if steps.is_multiple_of(100) {
            ratio = unbalanced_ratio(w, &st.held);
            if ratio < st.spec.ratio {
                break;
            }
        }
    }
    drop(warm);
    // One more force evaluation (without moving) for the reactions.
    let n_force = st.plan.stages.iter().position(|s| super::is::<super::engines::LocalDamping>(s.as_ref())).unwrap_or(st.plan.stages.len());
    for s in st.plan.stages.iter_mut().take(n_force) {
        s.apply(w, &mut ctx)?;
    }
    let reactions = StaticReactions::record(w, st.held.clone());
    let d = &mut w.disks;
    for k in 0..d.len() {
        d.vx[k] = 0.0;
        d.vy[k] = 0.0;
        d.spin[k] = 0.0;
        d.x0[k] = d.x[k];
        d.y0[k] = d.y[k];
    }
    w.t = 0.0;
    w.step = 0;
    w.dt = dynamic_dt;
    crate::damping::begin_dynamic(w);
    if !reactions.disks.is_empty() {
        dynamic.insert(reaction_slot, reactions);
    }
    Ok((steps, ratio))
}

/// Puts the static reactions stage where the static stage puts it, its
/// forces to be read from a checkpoint (a resumed run does not settle again).
pub fn insert_reactions(dynamic: &mut Plan, reaction_slot: usize, held: Vec<u32>) {
    let force = vec![[0.0; 3]; held.len()];
    dynamic.insert(reaction_slot, StaticReactions { disks: held, force });
}

/// Largest unbalanced force over the mean contact force, excluding held disks.
fn unbalanced_ratio(w: &World, held: &[u32]) -> f64 {
    let d = &w.disks;
    let mut max_unbalanced: f64 = 0.0;
    for k in 0..d.len() {
        if held.binary_search(&(k as u32)).is_ok() {
            continue;
        }
        let fx = if d.inv_mx[k] == 0.0 { 0.0 } else { d.fx[k] };
        let fy = if d.inv_my[k] == 0.0 { 0.0 } else { d.fy[k] };
        max_unbalanced = max_unbalanced.max((fx * fx + fy * fy).sqrt());
    }
    let c = &w.contacts;
    let forces = c.bonded_out.iter().map(|o| [o[0], o[1]]).chain(c.free_out.iter().map(|o| [o[0], o[1]]));
    let mean: f64 = forces.map(|[fx, fy]| (fx * fx + fy * fy).sqrt()).sum::<f64>() / c.len().max(1) as f64;
    if mean == 0.0 {
        if max_unbalanced == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        max_unbalanced / mean
    }
}

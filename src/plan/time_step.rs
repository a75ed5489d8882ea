//! The time step of a compiled model: the critical step of the assembled
//! model (`dt = auto`), the per-disk bound used before it (`dt = bound`),
//! or a fixed step checked against the critical one.

use crate::diag::Diag;
use crate::model::World;
use crate::physics::contact_law::linear_params;
use crate::physics::critical_step::{critical_step, CriticalStep, Model, Vector};
use crate::physics::timestep::{stability_limit, stability_limit_of};
use crate::scene::{Scene, TimeStep};

/// The step chosen and the estimates behind it.
#[derive(Clone, Copy, Debug)]
pub struct StepChoice {
    pub dt: f64,
    /// The stability limit: the model's critical step `2 / omega_max`
    /// (with `dt = bound`, the bound itself).
    pub limit: f64,
    /// The per-disk bound `min sqrt(m / sum k)`.
    pub bound: f64,
    /// The critical step's estimate (none with `dt = bound`, or for a
    /// model without stiffness).
    pub critical: Option<CriticalStep>,
    /// The damped material that sets the limit, if one does: its damping
    /// ratio `xi` at its highest frequency `w` makes its stable step
    /// `(2 / w) (sqrt(1 + xi^2) - xi)`.
    pub damped: Option<DampedStep>,
}

impl StepChoice {
    /// How the step came about, for `demwave plan`.
    pub fn describe(&self, scene: &Scene) -> String {
        let how = match scene.run.dt {
            TimeStep::Auto { safety } => format!("{safety} x the critical step"),
            TimeStep::Bound { safety } => format!("{safety} x the per-disk bound (`dt = bound`)"),
            TimeStep::Fixed { .. } => "fixed".to_string(),
        };
        let damped = match &self.damped {
            None => String::new(),
            Some(d) => format!(
                " of the damped material {} (2 / omega (sqrt(1 + xi^2) - xi), damping ratio xi = {:.4} at its highest frequency omega = {:.4e} rad/s: {:.4} x its undamped step)",
                scene.materials[d.material].name,
                d.ratio,
                d.omega,
                crate::damping::step_factor(d.ratio)
            ),
        };
        let Some(c) = self.critical else {
            return format!("dt = {:.4e} s: {how}; per-disk bound min sqrt(m / sum k){damped} = {:.4e} s", self.dt, self.bound);
        };
        format!(
            "dt = {:.4e} s: {how}; critical step 2 / omega_max{damped} = {:.4e} s ({} stiffness evaluations, residual {:.1e}), {:.2} x the per-disk bound {:.4e} s",
            self.dt,
            self.limit,
            c.evaluations,
            c.residual,
            self.limit / self.bound,
            self.bound
        )
    }
}

/// Chooses the step for `world`, whose boundary springs are `springs`
/// (disk, k along x, k along y); `column` is the free-field column's own
/// limit, by the same kind of estimate (infinite without one).
pub fn choose(scene: &Scene, world: &mut World, springs: &[(u32, f64, f64)], column: f64) -> Result<StepChoice, Diag> {
    let (bound_damped, bound_by) =
        damped_limit(scene, world, |w, free| 2.0 / stability_limit_of(&w.disks, &w.contacts, &w.bonds, springs, free));
    let bound =
        or_no_contact(scene, world, stability_limit(&world.disks, &world.contacts, &world.bonds, springs).min(column).min(bound_damped));
    if let TimeStep::Bound { safety } = scene.run.dt {
        return Ok(StepChoice {
            dt: safety * bound,
            limit: bound,
            bound,
            critical: None,
            damped: bound_by.filter(|_| bound == bound_damped),
        });
    }
    let critical = with_scratch(world, |world, scratch| {
        let model = Model { disks: &world.disks, contacts: &world.contacts, bonds: &world.bonds, period: world.period.as_ref(), springs };
        critical_step(&model, scratch)
    });
    let (limit_damped, by) = damped_limit(scene, world, |w, free| omega_with_free(w, springs, free));
    let limit = or_no_contact(scene, world, critical.map(|c| c.dt).unwrap_or(f64::INFINITY).min(column).min(limit_damped));
    let damped = by.filter(|_| limit == limit_damped);
    let dt = match scene.run.dt {
        TimeStep::Auto { safety } => three_figures_down(safety * limit),
        TimeStep::Bound { .. } => unreachable!("returned above"),
        TimeStep::Fixed { dt, force } => {
            if dt > limit && !force {
                return Err(Diag::at(scene.run.span, format!("dt = {dt:.4e} s is above the stability limit {limit:.4e} s of this model"))
                    .with_help(
                    "use `dt = auto` (or a dt below the limit); `force_dt = true` runs it anyway and stops at the first sign of blow-up",
                ));
            }
            dt
        }
    };
    Ok(StepChoice { dt, limit, bound, critical, damped })
}

/// The stable step of the damped materials: for each, `(2 / w) (sqrt(1 +
/// xi^2) - xi)` at its own highest frequency `w`, `xi = beta w / 2` its
/// dashpots' ratio there (the central difference with the dashpot forces
/// from `v(t - dt/2)`; the drag is an exact decay), `w` estimated with the
/// other materials' disks held (`omega_of`: the highest frequency with
/// only the disks it is given free). Returns the smallest such step
/// (infinite for an elastic model) and what set it.
fn damped_limit(
    scene: &Scene,
    world: &mut World,
    mut omega_of: impl FnMut(&mut World, &dyn Fn(usize) -> bool) -> f64,
) -> (f64, Option<DampedStep>) {
    let mut best: (f64, Option<DampedStep>) = (f64::INFINITY, None);
    for (m, mat) in scene.materials.iter().enumerate() {
        let Some(d) = mat.damping.and_then(|d| d.rayleigh()) else { continue };
        let material = world.disks.material.clone();
        let w = omega_of(world, &|k| material[k] as usize == m);
        if !(w.is_finite() && w > 0.0) {
            continue;
        }
        // The dashpots' part: the drag is an exact decay, no limit.
        let xi = 0.5 * d.beta * w;
        let dt = 2.0 / w * crate::damping::step_factor(xi);
        if dt < best.0 {
            best = (dt, Some(DampedStep { material: m, omega: w, ratio: xi }));
        }
    }
    best
}

/// The damped material that sets the stable step, at its highest frequency.
#[derive(Clone, Copy, Debug)]
pub struct DampedStep {
    /// Its index in the scene's materials.
    pub material: usize,
    pub omega: f64,
    pub ratio: f64,
}

/// The highest frequency with only the disks `free` keeps free, the others
/// held: by the critical-step estimate.
fn omega_with_free(world: &mut World, springs: &[(u32, f64, f64)], free: &dyn Fn(usize) -> bool) -> f64 {
    let d = &mut world.disks;
    let kept: Vec<(u32, [f64; 3])> =
        (0..d.len()).filter(|&k| !free(k)).map(|k| (k as u32, [d.inv_mx[k], d.inv_my[k], d.inv_i[k]])).collect();
    for &(k, _) in &kept {
        let k = k as usize;
        (d.inv_mx[k], d.inv_my[k], d.inv_i[k]) = (0.0, 0.0, 0.0);
    }
    let critical = with_scratch(world, |world, scratch| {
        let model = Model { disks: &world.disks, contacts: &world.contacts, bonds: &world.bonds, period: world.period.as_ref(), springs };
        critical_step(&model, scratch)
    });
    let d = &mut world.disks;
    for (k, [x, y, i]) in kept {
        let k = k as usize;
        (d.inv_mx[k], d.inv_my[k], d.inv_i[k]) = (x, y, i);
    }
    critical.map_or(f64::INFINITY, |c| 2.0 / c.dt)
}

/// `limit` if finite; for a model with no contact yet (no stiffness at
/// all), each disk against its own kind.
fn or_no_contact(scene: &Scene, world: &World, limit: f64) -> f64 {
    if limit.is_finite() {
        return limit;
    }
    (0..world.disks.len())
        .map(|k| {
            let m = &scene.materials[world.disks.material[k] as usize];
            let (kn, ks, _) = linear_params(world.disks.r[k], world.disks.r[k], m, m);
            (world.disks.mass[k] / (4.0 * (kn + ks))).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Runs the critical-step estimate with the disks' velocity and force
/// arrays lent as its two vectors: they are all zero when a model has just
/// been built, so it needs no memory of its own (two new vectors would be
/// 48 B a disk on top of the model at its peak), and they are zero again
/// after. A model whose arrays are not all zero gets fresh ones.
fn with_scratch<R>(world: &mut World, f: impl FnOnce(&World, [Vector; 2]) -> (R, [Vector; 2])) -> R {
    let d = &mut world.disks;
    let all_zero = [&d.vx, &d.vy, &d.spin, &d.fx, &d.fy, &d.torque].iter().all(|a| a.iter().all(|x| x.to_bits() == 0));
    let n = d.len();
    if !all_zero {
        let fresh = || [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        return f(world, [fresh(), fresh()]).0;
    }
    let take = std::mem::take;
    let lent = [[take(&mut d.vx), take(&mut d.vy), take(&mut d.spin)], [take(&mut d.fx), take(&mut d.fy), take(&mut d.torque)]];
    let (r, [[vx, vy, spin], [fx, fy, torque]]) = f(world, lent);
    let d = &mut world.disks;
    (d.vx, d.vy, d.spin, d.fx, d.fy, d.torque) = (vx, vy, spin, fx, fy, torque);
    r
}

/// `x` rounded down to three significant figures (6.6648e-4 to 6.66e-4):
/// the critical step of a model depends a little on its size and sides,
/// so that a half model and its extended reference, or one model with
/// different boundaries, would otherwise differ in the fifth figure; this
/// way they share one step (unless their estimates straddle a rounding
/// point), at a cost of at most 1 % more steps.
pub fn three_figures_down(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let digits = 2 - x.log10().floor() as i32;
    // Divided by an exact power of ten, the result is the double nearest
    // to the three-figure number (6.66e-4 as written).
    let (down, back): (f64, Box<dyn Fn(f64) -> f64>) = if digits >= 0 {
        let p = 10f64.powi(digits);
        ((x * p).floor(), Box::new(move |v| v / p))
    } else {
        let p = 10f64.powi(-digits);
        ((x / p).floor(), Box::new(move |v| v * p))
    };
    let rounded = back(down);
    // Never above `x`.
    if rounded > x {
        back(down - 1.0)
    } else {
        rounded
    }
}

#[cfg(test)]
mod tests {
    use super::three_figures_down;

    #[test]
    fn steps_are_rounded_down_to_three_figures() {
        assert_eq!(three_figures_down(6.6648e-4), 6.66e-4);
        assert_eq!(three_figures_down(1.9986e-4), 1.99e-4);
        assert_eq!(three_figures_down(2.5), 2.5);
        for x in [1e-5, 7.77e-3, 0.123456, 9.999e-7] {
            let r = three_figures_down(x);
            assert!(r <= x && r > x * 0.989, "{x} -> {r}");
        }
    }
}

//! The time step of a compiled model: the critical step of the assembled
//! model (`dt = auto`), the per-disk bound used before it (`dt = bound`),
//! or a fixed step checked against the critical one.

use crate::diag::Diag;
use crate::model::World;
use crate::physics::contact_law::linear_params;
use crate::physics::critical_step::{critical_step, CriticalStep, Model, Vector};
use crate::physics::timestep::stability_limit;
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
}

impl StepChoice {
    /// How the step came about, for `demwave plan`.
    pub fn describe(&self, scene: &Scene) -> String {
        let how = match scene.run.dt {
            TimeStep::Auto { safety } => format!("{safety} x the critical step"),
            TimeStep::Bound { safety } => format!("{safety} x the per-disk bound (`dt = bound`)"),
            TimeStep::Fixed { .. } => "fixed".to_string(),
        };
        let Some(c) = self.critical else {
            return format!("dt = {:.4e} s: {how}; per-disk bound min sqrt(m / sum k) = {:.4e} s", self.dt, self.bound);
        };
        format!(
            "dt = {:.4e} s: {how}; critical step 2 / omega_max = {:.4e} s ({} stiffness evaluations, residual {:.1e}), {:.2} x the per-disk bound {:.4e} s",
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
    let bound = or_no_contact(scene, world, stability_limit(&world.disks, &world.contacts, &world.bonds, springs).min(column));
    if let TimeStep::Bound { safety } = scene.run.dt {
        return Ok(StepChoice { dt: safety * bound, limit: bound, bound, critical: None });
    }
    let critical = with_scratch(world, |world, scratch| {
        let model = Model { disks: &world.disks, contacts: &world.contacts, bonds: &world.bonds, period: world.period.as_ref(), springs };
        critical_step(&model, scratch)
    });
    let limit = or_no_contact(scene, world, critical.map(|c| c.dt).unwrap_or(f64::INFINITY).min(column));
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
    Ok(StepChoice { dt, limit, bound, critical })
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

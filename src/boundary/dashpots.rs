//! Dashpots in disk-force form, shared by the kinds that hold a side with
//! them (viscous, viscous-spring, free-field, the absorbing layer's
//! closing): per-disk coefficients `beta rho c D`, merged where sides
//! share disks, integrated semi-implicitly, so any beta is stable.

use crate::localize::pick;
use crate::model::World;
use crate::physics::integrator::dashpot;
use crate::scene::{Boundary, Side, Wave};
use crate::stage::{Context, Fusion, Localization, Stage, StepError};

/// Per-disk dashpot coefficients (N s/m) along x and y.
#[derive(Clone)]
pub struct ViscousBoundary {
    pub side: Side,
    pub disks: Vec<u32>,
    pub cx: Vec<f64>,
    pub cy: Vec<f64>,
    pub beta_p: f64,
    pub beta_s: f64,
    /// Corner disks: how many of `disks` also carry another boundary's
    /// coefficients, and how many of this side's are in another's stage.
    pub summed: usize,
    pub handed_over: usize,
}

impl ViscousBoundary {
    /// The rank's twin: its owned disks of the side, with their coefficients.
    pub fn localized(&self, loc: &Localization) -> Self {
        let (disks, at) = loc.owned_of(&self.disks);
        ViscousBoundary { disks, cx: pick(&self.cx, &at), cy: pick(&self.cy, &at), ..self.clone() }
    }
    pub fn new(spec: &Boundary, disks: Vec<u32>, w: &World) -> Self {
        let (mut cx, mut cy) = (Vec::new(), Vec::new());
        let share = if spec.cp_measured { length_share(spec.side, &disks, w) } else { 1.0 };
        for &k in &disks {
            let diameter = 2.0 * w.disks.r[k as usize] * share;
            let (rho, cp, cs) = spec.impedance_of(w.disks.material[k as usize] as usize);
            let [x, y] = spec.side.by_axis(spec.beta_p * rho * cp * diameter, spec.beta_s * rho * cs * diameter);
            cx.push(x);
            cy.push(y);
        }
        ViscousBoundary { side: spec.side, disks, cx, cy, beta_p: spec.beta_p, beta_s: spec.beta_s, summed: 0, handed_over: 0 }
    }
}

/// The side's length over its disks' summed diameters: with a measured
/// impedance each disk's dashpot stands for its share of the side's length
/// (on a random edge the diameters add up to more than the side; on a
/// lattice they are the side, and the share is exactly 1).
pub fn length_share(side: Side, disks: &[u32], w: &World) -> f64 {
    let along = 1 - side.normal_axis();
    let d = &w.disks;
    let at = |k: u32| if along == 0 { d.x[k as usize] } else { d.y[k as usize] };
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for &k in disks {
        let r = d.r[k as usize];
        lo = lo.min(at(k) - r);
        hi = hi.max(at(k) + r);
        sum += 2.0 * r;
    }
    let share = (hi - lo) / sum;
    if sum > 0.0 && (share - 1.0).abs() > 1e-9 {
        share
    } else {
        1.0
    }
}

/// Gives each disk that is in more than one dashpot boundary (a model's
/// corners) one dashpot with the sum of their coefficients, in the first
/// boundary that has it, and drops it from the others. Two semi-implicit
/// dashpots applied one after the other are not the dashpot of their sum:
/// the second lets part of the explicit force through undamped, and on a
/// free-field side that force holds `c v_ff` (a source growing with beta:
/// beta = 1e3 gave 100 times the input's energy).
pub fn merge_shared_disks(boundaries: &mut [ViscousBoundary]) {
    // Disk -> (boundary, index in it) of the boundary that keeps its dashpot.
    let mut owner: std::collections::HashMap<u32, (usize, usize)> = std::collections::HashMap::new();
    for b in 0..boundaries.len() {
        let mut kept = 0;
        for n in 0..boundaries[b].disks.len() {
            let (k, cx, cy) = (boundaries[b].disks[n], boundaries[b].cx[n], boundaries[b].cy[n]);
            if let Some(&(b0, n0)) = owner.get(&k) {
                let first = &mut boundaries[b0];
                first.cx[n0] += cx;
                first.cy[n0] += cy;
                first.summed += 1;
                boundaries[b].handed_over += 1;
            } else {
                owner.insert(k, (b, kept));
                let vb = &mut boundaries[b];
                (vb.disks[kept], vb.cx[kept], vb.cy[kept]) = (k, cx, cy);
                kept += 1;
            }
        }
        let vb = &mut boundaries[b];
        vb.disks.truncate(kept);
        vb.cx.truncate(kept);
        vb.cy.truncate(kept);
    }
}

/// After the velocity update: replaces the explicit velocity of each
/// boundary disk by the semi-implicit dashpot solution.
pub struct ViscousDashpots(pub ViscousBoundary);

impl Stage for ViscousDashpots {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Velocities(crate::stage::Term::Absorbed)
    }
    fn name(&self) -> String {
        format!("viscous boundary {}", self.0.side.name())
    }
    fn fusion(&self) -> Fusion<'_> {
        Fusion::ReplacesVelocities(&self.0.disks)
    }
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(ViscousDashpots(self.0.localized(loc))))
    }
    fn detail(&self) -> String {
        let b = &self.0;
        let mut s = format!("semi-implicit dashpots on {} disks, beta_p = {}, beta_s = {}", b.disks.len(), b.beta_p, b.beta_s);
        if b.summed > 0 {
            s += &format!("; {} corner disk(s) with another side's coefficients added (one dashpot of the sum)", b.summed);
        }
        if b.handed_over > 0 {
            s += &format!("; {} corner disk(s) handed to an earlier side's stage (one dashpot of the sum)", b.handed_over);
        }
        s
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let dt = w.dt;
        let d = &mut w.disks;
        let b = &self.0;
        for (n, &k) in b.disks.iter().enumerate() {
            let k = k as usize;
            d.vx[k] = dashpot(d.vx[k], d.fx[k], d.inv_mx[k], b.cx[n], dt);
            d.vy[k] = dashpot(d.vy[k], d.fy[k], d.inv_my[k], b.cy[n], dt);
        }
        Ok(())
    }
}

/// An optional incident wave's value at `t` (0 where there is none).
pub fn wave_at(wave: &Option<Wave>, t: f64) -> f64 {
    wave.as_ref().map(|w| w.value(t)).unwrap_or(0.0)
}

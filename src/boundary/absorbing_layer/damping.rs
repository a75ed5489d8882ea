//! The layer's dashpots `m sigma` on its disks (see the module's text).

use crate::localize::{pick, Carried, Keys};
use super::SERIAL_SPAN;
use crate::boundary::column_coupling::SharedFreeField;
use crate::diag::num;
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::stage::{Context, Stage, StepError};
use super::AbsorbingLayer;
use crate::scene::Side;

/// The plan's detail of a side's layer dashpots.
fn describe(side: Side, layer: &AbsorbingLayer, disks: usize) -> String {
    let mut s = format!(
        "semi-implicit dashpots m sigma on {disks} disks, made from the update's kick, sigma = {:.1} /s (d / {:.3} m)^{} (d from {} = {:.3} m)",
        layer.damping_max,
        layer.width,
        num(layer.power),
        ["x", "y"][side.normal_axis()],
        layer.inner,
    );
    if layer.shift > 0.0 {
        s += &format!(", on v - w, w the velocity low-passed at the shift alpha = {} /s", num(layer.shift));
    }
    if layer.free_field {
        s += &format!(
            ", on v - v_ff, v_ff the free-field column's (see `free-field column`); closed by the free-field side {}",
            side.name()
        );
        return s;
    }
    s += &format!("; closed by the dashpots of `viscous boundary {}`", side.name());
    if layer.springs.is_some() {
        s += &format!(" and `boundary springs {}`", side.name());
    }
    s
}

/// After the positions: each layer disk's velocity update is made a
/// semi-implicit dashpot `m sigma` (with a shift, on `v - w`, `w` the
/// velocity low-passed at `alpha`), and its position moved to match. The
/// kick `F dt / m` is what the update added to the velocity this stage
/// left last step, so no disk's force is kept for it:
/// `v = ((1 - a) v_last + kick + dt sigma w) / (1 + a)`, `a = sigma dt / 2`.
pub struct LayerDamping {
    side: Side,
    detail: String,
    disks: Vec<u32>,
    sigma: Vec<f64>,
    alpha: f64,
    /// Per disk: its velocity as this stage left it, x and y (zero before
    /// the first step: the dynamic stage starts at rest), and `w`.
    last: Vec<[f64; 2]>,
    w: Vec<[f64; 2]>,
    /// `closure = free_field`: the free field's velocity per disk, which
    /// the dashpot leaves alone (it damps `v - v_ff`).
    free_field: Option<SharedFreeField>,
    /// On a rank: its disks' places in the whole layer's list (the free
    /// field's velocities come in that list's order), and room for their
    /// velocities picked from it each step.
    places: Option<Vec<usize>>,
    v_ff_here: Vec<[f64; 2]>,
}

impl LayerDamping {
    pub(super) fn new(side: Side, layer: &AbsorbingLayer, sigma: Vec<f64>, disks: Vec<u32>, free_field: Option<SharedFreeField>) -> Self {
        let detail = describe(side, layer, disks.len());
        let n = disks.len();
        LayerDamping { side, detail, disks, sigma, alpha: layer.shift, last: vec![[0.0; 2]; n], w: vec![[0.0; 2]; n], free_field, places: None, v_ff_here: Vec::new() }
    }
}

impl Stage for LayerDamping {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Velocities(crate::stage::Term::Layers)
    }
    fn name(&self) -> String {
        format!("absorbing layer {}", self.side.name())
    }
    fn detail(&self) -> String {
        self.detail.clone()
    }
    fn save(&self, w: &mut StateWriter) {
        w.values(&self.last);
        w.values(&self.w);
    }
    fn localized(&self, loc: &crate::stage::Localization) -> Result<Box<dyn Stage>, String> {
        let (disks, at) = loc.owned_of(&self.disks);
        Ok(Box::new(LayerDamping {
            side: self.side,
            detail: self.detail.clone(),
            disks,
            sigma: pick(&self.sigma, &at),
            alpha: self.alpha,
            last: pick(&self.last, &at),
            w: pick(&self.w, &at),
            free_field: self.free_field.clone(),
            v_ff_here: Vec::with_capacity(at.len()),
            places: Some(at),
        }))
    }
    fn carried(&self) -> Option<Carried> {
        let values = self.last.iter().zip(&self.w).flat_map(|(l, w)| [l[0], l[1], w[0], w[1]]).collect();
        Some(Carried { keys: Keys::Disks(self.disks.clone()), width: 4, values, scalars: Vec::new() })
    }
    fn set_carried(&mut self, values: Vec<f64>, _: &[f64]) {
        if values.len() == 4 * self.disks.len() {
            self.last = values.chunks_exact(4).map(|v| [v[0], v[1]]).collect();
            self.w = values.chunks_exact(4).map(|v| [v[2], v[3]]).collect();
        }
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        r.fill(&mut self.last, "layer velocities")?;
        r.fill(&mut self.w, "low-passed layer velocities")
    }
    fn apply(&mut self, world: &mut World, _: &mut Context) -> Result<(), StepError> {
        let dt = world.dt;
        let d = &mut world.disks;
        let gain = 1.0 - (-self.alpha * dt).exp();
        let arrays = DiskArrays { vx: &mut d.vx, vy: &mut d.vy, x: &mut d.x, y: &mut d.y };
        let field = self.free_field.as_ref().map(|f| f.lock().expect("the layer's free field"));
        let v_ff = match (field.as_ref(), &self.places) {
            (Some(f), Some(at)) => {
                self.v_ff_here.clear();
                self.v_ff_here.extend(at.iter().map(|&n| f.velocity[n]));
                self.v_ff_here.as_slice()
            }
            (f, _) => f.map_or(&[][..], |f| f.velocity.as_slice()),
        };
        let layer = LayerSpan { disks: &self.disks, sigma: &self.sigma, v_ff };
        let (last, w) = (&mut self.last, &mut self.w);
        let fastest2 = match (field.is_some(), self.alpha > 0.0) {
            (false, false) => damp_span::<false, false>(layer, last, w, arrays, 0, [dt, gain]),
            (false, true) => damp_span::<false, true>(layer, last, w, arrays, 0, [dt, gain]),
            (true, false) => damp_span::<true, false>(layer, last, w, arrays, 0, [dt, gain]),
            (true, true) => damp_span::<true, true>(layer, last, w, arrays, 0, [dt, gain]),
        };
        // The neighbour grid's bound on how far a disk went: these moved
        // by their damped velocity, which the update did not count.
        world.travel += dt * fastest2.sqrt();
        Ok(())
    }
}

/// The disk arrays [`damp_span`] changes, from disk `base` on.
struct DiskArrays<'a> {
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    x: &'a mut [f64],
    y: &'a mut [f64],
}

/// The layer disks [`damp_span`] damps (ascending), their `sigma` and
/// (closed by the free field) their free field's velocity (else empty).
#[derive(Clone, Copy)]
struct LayerSpan<'a> {
    disks: &'a [u32],
    sigma: &'a [f64],
    v_ff: &'a [[f64; 2]],
}

impl<'a> LayerSpan<'a> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (d0, d1) = self.disks.split_at(mid);
        let (s0, s1) = self.sigma.split_at(mid);
        let (f0, f1) = self.v_ff.split_at(mid.min(self.v_ff.len()));
        (LayerSpan { disks: d0, sigma: s0, v_ff: f0 }, LayerSpan { disks: d1, sigma: s1, v_ff: f1 })
    }
}

/// The damping of `layer`'s disks, halves in parallel down to a few
/// thousand disks; returns their largest damped `|v|^2` (the same bits on
/// any thread count). `[dt, gain]`: the step and `w`'s gain over it.
/// `FREE`: closed by the free field; `SHIFTED`: with a shift. Each case is
/// its own loop, with no work for what it does not have (the sums with
/// the zeros `v_ff` and `w` would be).
fn damp_span<const FREE: bool, const SHIFTED: bool>(
    layer: LayerSpan,
    last: &mut [[f64; 2]],
    w: &mut [[f64; 2]],
    arrays: DiskArrays,
    base: usize,
    [dt, gain]: [f64; 2],
) -> f64 {
    if layer.disks.len() > SERIAL_SPAN {
        let mid = layer.disks.len() / 2;
        let cut = layer.disks[mid] as usize - base;
        let DiskArrays { vx, vy, x, y } = arrays;
        let ((vx0, vx1), (vy0, vy1), (x0, x1), (y0, y1)) =
            (vx.split_at_mut(cut), vy.split_at_mut(cut), x.split_at_mut(cut), y.split_at_mut(cut));
        let ((l0, l1), (w0, w1)) = (last.split_at_mut(mid), w.split_at_mut(mid));
        let (first, second) = layer.split_at(mid);
        let (a, b) = rayon::join(
            || damp_span::<FREE, SHIFTED>(first, l0, w0, DiskArrays { vx: vx0, vy: vy0, x: x0, y: y0 }, base, [dt, gain]),
            || damp_span::<FREE, SHIFTED>(second, l1, w1, DiskArrays { vx: vx1, vy: vy1, x: x1, y: y1 }, base + cut, [dt, gain]),
        );
        return a.max(b);
    }
    let DiskArrays { vx, vy, x, y } = arrays;
    let mut fastest2 = 0.0f64;
    for (n_disk, (((&k, &sigma), last), w)) in layer.disks.iter().zip(layer.sigma).zip(last).zip(w).enumerate() {
        let k = k as usize - base;
        let a = 0.5 * sigma * dt;
        for (n, (v, x)) in [(&mut vx[k], &mut x[k]), (&mut vy[k], &mut y[k])].into_iter().enumerate() {
            let kick = *v - last[n];
            // The dashpot on `v - v_ff` (the scattered velocity; without a
            // free field, `v`), `w` low-passing it with a shift.
            let v_ff = if FREE { layer.v_ff[n_disk][n] } else { 0.0 };
            if SHIFTED {
                w[n] += gain * (last[n] - v_ff - w[n]);
            }
            let mut pushed = (1.0 - a) * last[n] + kick;
            if FREE || SHIFTED {
                pushed += dt * sigma * (v_ff + w[n]);
            }
            let damped = pushed / (1.0 + a);
            *x += dt * (damped - *v);
            *v = damped;
            last[n] = damped;
        }
        fastest2 = fastest2.max(last[0] * last[0] + last[1] * last[1]);
    }
    fastest2
}

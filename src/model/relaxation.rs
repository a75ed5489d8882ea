//! The bonds' relaxation mechanisms (frequency-independent material
//! damping): a generalized Maxwell body on each spring of a damped bond,
//! its memory variables kept beside the bond and stepped by the bonded
//! kernel in the same pass that computes the bond's elastic forces (a
//! separate pass read the bonds' geometry and wrote their forces again,
//! and cost 3 times the elastic step; in the kernel it costs the memory's
//! own traffic).

/// Relaxation mechanisms of a frequency-independent damping.
pub const MECHANISMS: usize = 4;

/// Numbers kept per bond: the memory variables `z_l` of its normal
/// force, shear force and moment (mechanism by mechanism), then (after a
/// static stage) those three forces when the dynamic stage began.
pub const MEMORY: usize = 3 * MECHANISMS;
pub const WITH_START: usize = MEMORY + 3;
/// A bond whose materials are elastic.
pub const ELASTIC: u8 = u8::MAX;

/// One material's mechanisms: their angular frequencies `w_l` and weights
/// `Y_l`, `dz_l/dt = w_l (Y_l (F_el - F_start) - z_l)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mechanisms {
    pub omega: [f64; MECHANISMS],
    pub weight: [f64; MECHANISMS],
}

#[derive(Clone, Debug)]
pub struct Relaxation {
    pub fits: Vec<Mechanisms>,
    /// Each bond's fit ([`ELASTIC`]: none).
    pub fit: Vec<u8>,
    /// Whether each bond keeps the forces it had when the dynamic stage
    /// began (after a static stage: a state at rest under gravity then
    /// does not creep); without one the bonds start unloaded at rest.
    pub start_kept: bool,
    /// Whether the mechanisms act (not during a static stage).
    pub active: bool,
    /// [`Relaxation::width`] numbers per bond.
    pub memory: Vec<f64>,
    /// Per fit, `exp(-w_l dt)` for the step `decay_for` (its bits).
    pub decays: Vec<[f64; MECHANISMS]>,
    decay_for: u64,
}

impl Relaxation {
    /// Mechanisms `fit` on each bond, at rest; inactive until the dynamic
    /// stage begins when a static stage will keep the start.
    pub fn new(fits: Vec<Mechanisms>, fit: Vec<u8>, start_kept: bool) -> Relaxation {
        let width = if start_kept { WITH_START } else { MEMORY };
        let memory = vec![0.0; width * fit.len()];
        Relaxation { fits, fit, start_kept, active: !start_kept, memory, decays: Vec::new(), decay_for: 0 }
    }

    pub fn width(&self) -> usize {
        if self.start_kept {
            WITH_START
        } else {
            MEMORY
        }
    }

    /// The bonds `of`, in that order: a rank's share.
    pub fn subset(&self, of: &[u32]) -> Relaxation {
        let width = self.width();
        let mut memory = Vec::with_capacity(width * of.len());
        for &b in of {
            memory.extend_from_slice(&self.memory[b as usize * width..(b as usize + 1) * width]);
        }
        let fit = of.iter().map(|&b| self.fit[b as usize]).collect();
        Relaxation { fit, memory, decays: Vec::new(), decay_for: 0, fits: self.fits.clone(), ..*self }
    }

    /// The dynamic stage begins with bond `b`'s forces `start[b]` (normal,
    /// shear, moment): the mechanisms act from now on their change.
    pub fn begin(&mut self, start: impl Fn(usize) -> [f64; 3]) {
        let width = self.width();
        for (b, z) in self.memory.chunks_exact_mut(width).enumerate() {
            z[..MEMORY].fill(0.0);
            if self.start_kept {
                z[MEMORY..].copy_from_slice(&start(b));
            }
        }
        self.active = true;
    }

    /// Makes the decays `exp(-w_l dt)` those of the step `dt` (once a step
    /// length: nothing is allocated while it holds).
    pub fn prepare(&mut self, dt: f64) {
        if self.decays.len() != self.fits.len() || self.decay_for != dt.to_bits() {
            self.decays = self.fits.iter().map(|q| q.omega.map(|w| (-w * dt).exp())).collect();
            self.decay_for = dt.to_bits();
        }
    }

    /// Bond `b`'s mechanisms' forces (normal, shear, moment) of the last
    /// step: the springs give back `sum z`.
    #[inline(always)]
    pub fn forces_of(&self, b: usize) -> [f64; 3] {
        let z = &self.memory[b * self.width()..];
        let mut back = [0.0; 3];
        for (part, sum) in back.iter_mut().enumerate() {
            for m in 0..MECHANISMS {
                *sum -= z[3 * m + part];
            }
        }
        back
    }
}

/// One step of a bond's mechanisms: `z` its memory, `elastic` its springs'
/// forces at the step's end, `decay` and `weight` its fit's. Returns the
/// forces the mechanisms add (opposite to `sum z`). Each `z_l` is taken
/// exactly over the step with `elastic` held.
#[inline(always)]
pub fn relax(z: &mut [f64], elastic: [f64; 3], start_kept: bool, decay: &[f64; MECHANISMS], weight: &[f64; MECHANISMS]) -> [f64; 3] {
    let mut back = [0.0; 3];
    for (part, sum) in back.iter_mut().enumerate() {
        let change = if start_kept { elastic[part] - z[MEMORY + part] } else { elastic[part] };
        for m in 0..MECHANISMS {
            let slot = &mut z[3 * m + part];
            *slot = decay[m] * *slot + (1.0 - decay[m]) * weight[m] * change;
            *sum -= *slot;
        }
    }
    back
}

//! The bonded kernel's part of frequency-independent damping: each bond's
//! relaxation mechanisms stepped where its elastic forces are made
//! (`model::relaxation`), compiled away for elastic bonds.

use crate::model::relaxation::{relax, Mechanisms, Relaxation, ELASTIC, MECHANISMS};

/// What the bonded kernel reads of the mechanisms (their memory is the
/// span's to write).
#[derive(Clone, Copy)]
pub struct RelaxationReads<'a> {
    pub fits: &'a [Mechanisms],
    /// Per fit, `exp(-w_l dt)` for this step.
    pub decays: &'a [[f64; MECHANISMS]],
    pub fit: &'a [u8],
    pub start_kept: bool,
    pub width: usize,
}

impl<'a> RelaxationReads<'a> {
    /// The reads of `r`'s mechanisms (none while they do not act), and its
    /// memory to write.
    pub fn split(r: Option<&'a mut Relaxation>) -> (Option<RelaxationReads<'a>>, &'a mut [f64]) {
        match r {
            Some(r) if r.active => {
                let width = r.width();
                let Relaxation { fits, fit, start_kept, memory, decays, .. } = r;
                (Some(RelaxationReads { fits, decays, fit, start_kept: *start_kept, width }), memory)
            }
            _ => (None, &mut []),
        }
    }
}

/// A bonded kernel's mechanisms: none, or a bank on each damped bond.
pub trait Relax: Sync {
    const ON: bool;
    /// Numbers of memory per bond.
    fn width(&self) -> usize;
    /// Bond `k`'s step (`z`: its memory, `elastic`: its springs' forces):
    /// the forces its mechanisms add.
    fn relax(&self, k: usize, z: &mut [f64], elastic: [f64; 3]) -> [f64; 3];
}

/// Elastic bonds.
pub struct NoRelax;

impl Relax for NoRelax {
    const ON: bool = false;
    fn width(&self) -> usize {
        0
    }
    #[inline(always)]
    fn relax(&self, _: usize, _: &mut [f64], _: [f64; 3]) -> [f64; 3] {
        [0.0; 3]
    }
}

impl Relax for RelaxationReads<'_> {
    const ON: bool = true;
    #[inline(always)]
    fn width(&self) -> usize {
        self.width
    }
    #[inline(always)]
    fn relax(&self, k: usize, z: &mut [f64], elastic: [f64; 3]) -> [f64; 3] {
        match self.fit[k] {
            ELASTIC => [0.0; 3],
            f => relax(z, elastic, self.start_kept, &self.decays[f as usize], &self.fits[f as usize].weight),
        }
    }
}

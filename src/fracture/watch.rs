//! The crack watch: after the contact forces, each bond that broke in the
//! step is recorded as a crack (`model::cracks`), with how it broke (the
//! mark the kernel leaves in its state). In the plan only where a bond can
//! break: a scene without strengths keeps no crack books.

use crate::model::contacts::BreakMode;
use crate::model::cracks::Crack;
use crate::model::World;
use crate::stage::{Context, EnergyRole, Localization, Stage, StepError};

pub struct CrackWatch {
    /// Each bond's broken flag as last seen (empty before the first step:
    /// then taken as they are, so the static stage's breaks are not the
    /// dynamic stage's cracks).
    seen: Vec<bool>,
}

impl CrackWatch {
    /// The watch for `w`, if a bond of it can break.
    pub fn of(w: &World) -> Option<CrackWatch> {
        w.bonds.strength.as_ref().map(|_| CrackWatch { seen: Vec::new() })
    }
}

impl Stage for CrackWatch {
    fn name(&self) -> String {
        "crack watch".into()
    }
    fn detail(&self) -> String {
        "each bond broken in the step recorded as a crack: step, time, its disks' midpoint, tension or shear".into()
    }
    fn energy(&self) -> EnergyRole {
        EnergyRole::Neutral
    }
    fn localized(&self, _: &Localization) -> Result<Box<dyn Stage>, String> {
        Err("recording cracks (a bond strength) on more than one rank is not built yet".into())
    }
    fn save(&self, w: &mut crate::model::state::StateWriter) {
        w.values(&self.seen);
    }
    fn restore(&mut self, r: &mut crate::model::state::StateReader) -> crate::model::state::StateResult<()> {
        self.seen = r.values()?;
        Ok(())
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let broken = &w.bonds.broken;
        if self.seen.len() != broken.len() {
            self.seen = broken.clone();
            return Ok(());
        }
        let (d, c) = (&w.disks, &w.contacts);
        for (b, (seen, &now)) in self.seen.iter_mut().zip(broken).enumerate() {
            if now && !*seen {
                *seen = true;
                let (i, j) = (c.i[b], c.j[b]);
                let (iu, ju) = (i as usize, j as usize);
                let mode = BreakMode::of_mark(w.bonds.state[b][0]).unwrap_or(BreakMode::Tension);
                let (x, y) = (0.5 * (d.x[iu] + d.x[ju]), 0.5 * (d.y[iu] + d.y[ju]));
                w.cracks.push(Crack { step: w.step + 1, t: w.t + w.dt, bond: b as u32, i, j, x, y, mode });
            }
        }
        Ok(())
    }
}

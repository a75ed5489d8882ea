//! The static-to-dynamic switch (paper §2.1): the static stage holds the
//! boundary disks; their reactions `F_eq` are then applied as constant
//! forces so the initial stress field stays in equilibrium once released.

use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::stage::{Context, Stage, StepError};

pub struct StaticReactions {
    pub disks: Vec<u32>,
    /// Force (x, y) and torque: a held disk's bonds carry moments too.
    pub force: Vec<[f64; 3]>,
}

impl StaticReactions {
    /// Reactions that hold `disks` in the current force field: `-F`.
    pub fn record(w: &World, disks: Vec<u32>) -> Self {
        let force = disks.iter().map(|&k| [-w.disks.fx[k as usize], -w.disks.fy[k as usize], -w.disks.torque[k as usize]]).collect();
        StaticReactions { disks, force }
    }
}

impl Stage for StaticReactions {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Loads)
    }
    fn name(&self) -> String {
        "static reactions".into()
    }
    fn detail(&self) -> String {
        format!("constant F_eq and torque from the static stage on {} boundary disks", self.disks.len())
    }
    fn save(&self, w: &mut StateWriter) {
        w.values(&self.force);
    }
    fn localized(&self, loc: &crate::stage::Localization) -> Result<Box<dyn Stage>, String> {
        let (disks, at) = loc.owned_of(&self.disks);
        Ok(Box::new(StaticReactions { disks, force: crate::localize::pick(&self.force, &at) }))
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.force = r.values_of(self.disks.len(), "static reactions")?;
        Ok(())
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        for (f, &k) in self.force.iter().zip(&self.disks) {
            w.disks.fx[k as usize] += f[0];
            w.disks.fy[k as usize] += f[1];
            w.disks.torque[k as usize] += f[2];
        }
        Ok(())
    }
}

//! Waveform inputs on groups: prescribed velocity and applied force.

use super::{Context, Fusion, Localization, Stage, StepError};
use crate::model::World;
use crate::scene::Wave;

/// Velocities of a group's disks follow waves (after the velocity update,
/// so the half-step velocity is the prescribed one).
pub struct PrescribedVelocity {
    pub group: String,
    pub disks: Vec<u32>,
    pub waves: [Option<Wave>; 2],
}

impl Stage for PrescribedVelocity {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Velocities(crate::stage::Term::Drives)
    }
    fn name(&self) -> String {
        format!("drive {}", self.group)
    }
    fn detail(&self) -> String {
        format!("prescribed velocity on {} disks: {}", self.disks.len(), axes(&self.waves))
    }
    fn fusion(&self) -> Fusion<'_> {
        Fusion::ReplacesVelocities(&self.disks)
    }
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(PrescribedVelocity { group: self.group.clone(), disks: loc.owned_of(&self.disks).0, waves: self.waves.clone() }))
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let t = w.t + 0.5 * w.dt;
        let d = &mut w.disks;
        if let Some(wave) = &self.waves[0] {
            let v = wave.value(t);
            for &k in &self.disks {
                d.vx[k as usize] = v;
            }
        }
        if let Some(wave) = &self.waves[1] {
            let v = wave.value(t);
            for &k in &self.disks {
                d.vy[k as usize] = v;
            }
        }
        Ok(())
    }
}

/// A force on each disk of a group (or the wave's value split over them).
pub struct AppliedForce {
    pub group: String,
    pub disks: Vec<u32>,
    pub waves: [Option<Wave>; 2],
    pub split: bool,
    /// How many disks a split force is shared by (the whole group's, on a rank too).
    pub split_over: usize,
}

impl Stage for AppliedForce {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Loads)
    }
    fn name(&self) -> String {
        format!("load {}", self.group)
    }
    fn detail(&self) -> String {
        let how = if self.split { "total split over" } else { "on each of" };
        format!("force {how} {} disks: {}", self.disks.len(), axes(&self.waves))
    }
    fn fusion(&self) -> Fusion<'_> {
        Fusion::AddsForcesTo(&self.disks)
    }
    fn localized(&self, loc: &Localization) -> Result<Box<dyn Stage>, String> {
        let disks = loc.owned_of(&self.disks).0;
        Ok(Box::new(AppliedForce {
            group: self.group.clone(),
            disks,
            waves: self.waves.clone(),
            split: self.split,
            split_over: self.split_over,
        }))
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let share = if self.split { 1.0 / self.split_over as f64 } else { 1.0 };
        let d = &mut w.disks;
        if let Some(wave) = &self.waves[0] {
            let f = wave.value(w.t) * share;
            for &k in &self.disks {
                d.fx[k as usize] += f;
            }
        }
        if let Some(wave) = &self.waves[1] {
            let f = wave.value(w.t) * share;
            for &k in &self.disks {
                d.fy[k as usize] += f;
            }
        }
        Ok(())
    }
}

fn axes(w: &[Option<Wave>; 2]) -> String {
    let mut parts = Vec::new();
    for (a, wave) in ["x", "y"].iter().zip(w) {
        if let Some(wave) = wave {
            parts.push(format!("{a} = {}", wave.name));
        }
    }
    parts.join(", ")
}

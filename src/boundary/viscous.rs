//! Viscous boundary in disk-force form (paper eqs. 3-6):
//! `Fn = -beta_p rho cp D v_n`, `Fs = -beta_s rho cs D v_s` on each boundary
//! disk of diameter `D`; an input boundary adds `2 beta rho c D v_in(t)`.
//! The viscous-spring kind is this with springs (`viscous_spring`).

use super::dashpots::{wave_at, ViscousBoundary};
use super::kind::BoundaryKind;
use super::stages::BoundaryStages;
use super::springs::{BoundarySpring, BoundarySprings};
use crate::diag::Diag;
use crate::lang::fields::Fields;
use crate::lang::kinds::{KindReader, SideFacts};
use crate::model::World;
use crate::stage::{Context, Fusion, Stage, StepError};
use crate::scene::{Boundary, InputMotion, KindSpec, Scene, Side, Wave};

/// The kind (its line in `boundary::KINDS`).
pub struct Viscous;

impl KindReader for Viscous {
    fn name(&self) -> &'static str {
        "viscous"
    }
    fn takes_input(&self) -> bool {
        true
    }
    fn read(&self, _: &mut Fields, _: &SideFacts) -> Result<Box<dyn KindSpec>, Diag> {
        Ok(Box::new(ViscousSpec))
    }
}

impl BoundaryKind for Viscous {
    fn add_side(&self, b: &Boundary, disks: Vec<u32>, w: &mut World, scene: &Scene, out: &mut BoundaryStages) -> Result<(), Diag> {
        add_dashpot_side(b, None, disks, w, scene, out);
        Ok(())
    }
}

/// A viscous side has no fields of its own.
#[derive(Clone, Debug)]
pub struct ViscousSpec;

impl KindSpec for ViscousSpec {
    fn name(&self) -> &'static str {
        "viscous"
    }
}

/// A viscous or viscous-spring side: its dashpots (the normal mass halved
/// first with `consistent_mass`), its springs, its incident wave.
pub fn add_dashpot_side(
    spec: &Boundary,
    spring: Option<&BoundarySpring>,
    disks: Vec<u32>,
    w: &mut World,
    scene: &Scene,
    out: &mut BoundaryStages,
) {
    out.held.extend_from_slice(&disks);
    if spec.consistent_mass {
        let inverse = if spec.side.normal_axis() == 0 { &mut w.disks.inv_mx } else { &mut w.disks.inv_my };
        for &k in &disks {
            inverse[k as usize] *= 2.0;
        }
        out.notes.push(format!("boundary {}: consistent mass (normal mass of {} disks halved)", spec.side.name(), disks.len()));
    }
    // An outcrop motion is twice the incident wave the boundary lets in.
    let wave = |i: Option<usize>| i.map(|i| scene.waves[i].scaled(spec.motion.incident_share()));
    if spec.motion == InputMotion::Within {
        out.notes.push(format!(
            "boundary {}: a rigid base moving with the motion within the ground (no dashpots: it reflects what comes down)",
            spec.side.name()
        ));
        out.velocities.push(Box::new(RigidBase { side: spec.side, disks, normal: wave(spec.input_n), shear: wave(spec.input_s) }));
        return;
    }
    let vb = ViscousBoundary::new(spec, disks.clone(), w);
    if let Some(spring) = spring {
        let springs = BoundarySprings::new(spec.side, spring, disks, w, wave(spec.input_n), wave(spec.input_s));
        out.stiffness.extend(springs.stiffness());
        out.forces.push(Box::new(springs));
    }
    if spec.has_input() {
        out.forces.push(Box::new(ViscousInput { boundary: vb.clone(), normal: wave(spec.input_n), shear: wave(spec.input_s) }));
    }
    out.dashpots.push(vb);
}

/// Before the velocity update: the incident wave's equivalent force
/// `2 c v_in(t)` (wave-field splitting, eq. 6), pointing into the model.
pub struct ViscousInput {
    pub boundary: ViscousBoundary,
    pub normal: Option<Wave>,
    pub shear: Option<Wave>,
}

impl Stage for ViscousInput {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Inputs)
    }
    fn name(&self) -> String {
        format!("input {}", self.boundary.side.name())
    }
    fn detail(&self) -> String {
        let mut s = format!("incident wave 2 c v_in(t) on {} disks:", self.boundary.disks.len());
        if let Some(w) = &self.normal {
            s.push_str(&format!(" normal = {}", w.name));
        }
        if let Some(w) = &self.shear {
            s.push_str(&format!(" shear = {}", w.name));
        }
        s
    }
    fn fusion(&self) -> Fusion<'_> {
        Fusion::AddsForcesTo(&self.boundary.disks)
    }
    fn localized(&self, loc: &crate::stage::Localization) -> Result<Box<dyn Stage>, String> {
        Ok(Box::new(ViscousInput { boundary: self.boundary.localized(loc), normal: self.normal.clone(), shear: self.shear.clone() }))
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let b = &self.boundary;
        // Incident velocity along the inward normal and the side's tangent.
        let v = b.side.input_frame(wave_at(&self.normal, w.t), wave_at(&self.shear, w.t));
        let d = &mut w.disks;
        for (n, &k) in b.disks.iter().enumerate() {
            let k = k as usize;
            d.fx[k] += 2.0 * b.cx[n] * v[0];
            d.fy[k] += 2.0 * b.cy[n] * v[1];
        }
        Ok(())
    }
}

/// `motion = within`: the side's disks move with the recorded motion (the
/// total motion at that depth), set after the velocity update at the
/// half step, as a drive sets its group's.
pub struct RigidBase {
    pub side: Side,
    pub disks: Vec<u32>,
    pub normal: Option<Wave>,
    pub shear: Option<Wave>,
}

impl Stage for RigidBase {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Velocities(crate::stage::Term::Inputs)
    }
    fn name(&self) -> String {
        format!("rigid base {}", self.side.name())
    }
    fn detail(&self) -> String {
        let names: Vec<String> = [("normal", &self.normal), ("shear", &self.shear)]
            .iter()
            .filter_map(|(k, w)| w.as_ref().map(|w| format!("{k} = {}", w.name)))
            .collect();
        format!("{} disks moved with the motion within: {}", self.disks.len(), names.join(", "))
    }
    fn localized(&self, loc: &crate::stage::Localization) -> Result<Box<dyn Stage>, String> {
        let disks = loc.owned_of(&self.disks).0;
        Ok(Box::new(RigidBase { side: self.side, disks, normal: self.normal.clone(), shear: self.shear.clone() }))
    }
    fn fusion(&self) -> Fusion<'_> {
        Fusion::ReplacesVelocities(&self.disks)
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let t = w.t + 0.5 * w.dt;
        let v = self.side.input_frame(wave_at(&self.normal, t), wave_at(&self.shear, t));
        let d = &mut w.disks;
        for &k in &self.disks {
            d.vx[k as usize] = v[0];
            d.vy[k as usize] = v[1];
            d.spin[k as usize] = 0.0;
        }
        Ok(())
    }
}

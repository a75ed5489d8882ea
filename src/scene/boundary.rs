//! A boundary block as checked: its side, the impedance its dashpots take,
//! its input, and its kind's own fields ([`KindSpec`], made by the kind's
//! module in `boundary`, which reads them and adds the kind's stages).

use super::{Pack, Side};
use crate::diag::{Diag, Span};
use std::any::Any;

/// A boundary kind's own checked fields, and what the rest of the program
/// may ask of any kind. The kind's module makes it (reading its fields) and
/// reads it back (adding its stages); nothing else names a concrete kind.
pub trait KindSpec: Any + std::fmt::Debug + Send + Sync + CloneSpec {
    /// The kind's word in a scene.
    fn name(&self) -> &'static str;
    /// The side carries dashpots: its wave speeds are measured when asked
    /// for, and its loose disks are left out of them.
    fn has_dashpots(&self) -> bool {
        true
    }
    /// The side adds nothing at all (a free side of a periodic model is
    /// allowed, so `--set` can make a scene periodic without editing it).
    fn adds_nothing(&self) -> bool {
        false
    }
    /// Refuses a scene whose packs the kind cannot work on.
    fn check_packs(&self, _packs: &[Pack], _span: Span) -> Result<(), Diag> {
        Ok(())
    }
    /// Extends the packs that reach `side` (whose edge was at `edge`
    /// before any side moved it) where the kind adds disks outside it.
    fn extend_packs(&mut self, _side: Side, _edge: f64, _packs: &mut [Pack], _span: Span) -> Result<(), Diag> {
        Ok(())
    }
}

/// Cloning a spec behind its box (every `Clone` spec has it).
pub trait CloneSpec {
    fn clone_box(&self) -> Box<dyn KindSpec>;
}

impl<T: KindSpec + Clone> CloneSpec for T {
    fn clone_box(&self) -> Box<dyn KindSpec> {
        Box::new(self.clone())
    }
}

impl Clone for Box<dyn KindSpec> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

#[derive(Clone, Debug)]
pub struct Boundary {
    pub side: Side,
    /// The kind and its own fields.
    pub kind: Box<dyn KindSpec>,
    pub beta_p: f64,
    pub beta_s: f64,
    pub cp: f64,
    pub cs: f64,
    pub rho: f64,
    /// Incident velocity waves, normal and tangential (an input boundary).
    pub input_n: Option<usize>,
    pub input_s: Option<usize>,
    /// What the input waves are: the incident wave, an outcrop motion
    /// (twice the incident wave) or the motion within the ground at the
    /// boundary (a rigid base that moves with it).
    pub motion: InputMotion,
    /// The boundary disks' translational mass normal to the boundary counts
    /// half (a half cell of the continuum): cuts the reflection of the
    /// lumped boundary disk at finite frequency.
    pub consistent_mass: bool,
    /// The param `beta_p` was written as, if any (for calibration).
    pub beta_p_param: Option<String>,
    /// The param `beta_s` was written as, if any (`calibrate --component shear`).
    pub beta_s_param: Option<String>,
    /// `cp` and `cs` are to be measured on the side's pack
    /// (`demwave::measure::resolve` puts the values in before compiling;
    /// until then `cp` and `cs` hold eq. 11's estimates). With a measured
    /// `cp` the dashpots also share the side's length instead of each
    /// taking its disk's diameter (on a random edge the diameters add up
    /// to more than the side).
    pub cp_measured: bool,
    pub cs_measured: bool,
    /// No `rho`, `cp` or `cs` number is written: on a layered pack each
    /// disk's dashpot takes its own material's (`by_material`).
    pub per_material: bool,
    /// (material, rho, cp, cs) of each material the side's pack holds,
    /// put in by `demwave::measure::resolve` when `per_material` and the
    /// pack is layered; a disk of a material not listed takes `rho`, `cp`, `cs`.
    pub by_material: Vec<(usize, f64, f64, f64)>,
    pub span: Span,
    /// Where the kind is written (its value).
    pub kind_span: Span,
}

impl Boundary {
    /// The density and speeds a disk of `material` is given.
    pub fn impedance_of(&self, material: usize) -> (f64, f64, f64) {
        self.by_material.iter().find(|e| e.0 == material).map_or((self.rho, self.cp, self.cs), |e| (e.1, e.2, e.3))
    }
    /// The kind's own fields, if the kind's spec is a `T`.
    pub fn spec<T: KindSpec>(&self) -> Option<&T> {
        (self.kind.as_ref() as &dyn Any).downcast_ref::<T>()
    }
    /// The side has an input wave (normal, shear or both).
    pub fn has_input(&self) -> bool {
        self.input_n.is_some() || self.input_s.is_some()
    }
}

/// What an input boundary's waves are (`motion = ...`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputMotion {
    /// The wave coming in: the boundary lets in `2 c v_in` and absorbs
    /// what comes back.
    Incident,
    /// A motion recorded on rock outcrop, twice the incident wave (the
    /// free surface doubles it): halved into the incident wave.
    Outcrop,
    /// The total motion at the boundary's depth: the boundary disks are
    /// moved with it (a rigid base, which reflects what comes down).
    Within,
}

impl InputMotion {
    pub const NAMES: &'static [&'static str] = &["incident", "outcrop", "within"];
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
    /// The incident wave's share of the input.
    pub fn incident_share(self) -> f64 {
        match self {
            InputMotion::Outcrop => 0.5,
            _ => 1.0,
        }
    }
}

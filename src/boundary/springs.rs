//! Boundary springs, the spring half of a viscous-spring boundary (and of
//! an absorbing layer closed by springs) (docs/method.md §6, paper
//! eqs. 17-18): `-Kn D u_n`, `-Ks D u_s` on each boundary disk, `u` its
//! displacement since the dynamic stage began; on an input boundary also
//! `+K D u_in`, the incident wave's displacement. The dashpot half is the
//! viscous boundary's stage. The spring restores the far field elastically,
//! so a pulse that has passed leaves no permanent drift.

use super::dashpots::wave_at;
use crate::diag::Diag;
use crate::lang::fields::Fields;
use crate::lang::units::Dim;
use crate::localize::{pick, Carried, Keys};
use crate::model::state::{StateReader, StateResult, StateWriter};
use crate::model::World;
use crate::scene::{Material, Side, Wave};
use crate::stage::{Context, Fusion, Stage, StepError};

/// Reads the springs' `G` (the side's material's `E_c / 2` by default),
/// `alpha_n`, `alpha_s` and `L` (a viscous-spring side's, or a layer's
/// closing springs).
pub fn read_springs(f: &mut Fields, material: &Material) -> Result<BoundarySpring, Diag> {
    let shear_modulus = f.positive("G", Dim::PRESSURE, Some(material.e_c / 2.0), false)?; // E = E_c, nu = 0
    let alpha_n = f.positive("alpha_n", Dim::NONE, Some(2.0), true)?;
    let alpha_s = f.positive("alpha_s", Dim::NONE, Some(1.0), true)?;
    let distance = f.positive("L", Dim::LENGTH, None, false)?;
    Ok(BoundarySpring { alpha_n, alpha_s, distance, shear_modulus })
}

/// The springs of a viscous-spring boundary (docs/method.md §6): per unit
/// length `Kn = alpha_n G / L`, `Ks = alpha_s G / L`, times the disk's
/// diameter, on its displacement since the dynamic stage began.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundarySpring {
    pub alpha_n: f64,
    pub alpha_s: f64,
    /// `L`: distance from the wave source to the boundary.
    pub distance: f64,
    pub shear_modulus: f64,
}

pub struct BoundarySprings {
    side: Side,
    disks: Vec<u32>,
    /// Spring stiffness along x and y, per disk (N/m).
    kx: Vec<f64>,
    ky: Vec<f64>,
    /// Positions when the dynamic stage began (taken at the first step).
    x_start: Vec<f64>,
    y_start: Vec<f64>,
    started: bool,
    normal: Option<Wave>,
    shear: Option<Wave>,
    /// Incident displacement, normal and tangential, integrated as the run goes.
    u_in: [f64; 2],
    v_in_last: [f64; 2],
}

impl BoundarySprings {
    /// Springs `s` on the `side` disks `disks` (a viscous-spring side's,
    /// or the outer disks of a layer closed by springs).
    pub fn new(side: Side, s: &BoundarySpring, disks: Vec<u32>, w: &World, normal: Option<Wave>, shear: Option<Wave>) -> Self {
        let (kn, ks) = (s.alpha_n * s.shear_modulus / s.distance, s.alpha_s * s.shear_modulus / s.distance);
        let [along_x, along_y] = side.by_axis(kn, ks);
        let (mut kx, mut ky) = (Vec::new(), Vec::new());
        for &k in &disks {
            let diameter = 2.0 * w.disks.r[k as usize];
            kx.push(along_x * diameter);
            ky.push(along_y * diameter);
        }
        let n = disks.len();
        BoundarySprings {
            side,
            disks,
            kx,
            ky,
            x_start: vec![0.0; n],
            y_start: vec![0.0; n],
            started: false,
            normal,
            shear,
            u_in: [0.0; 2],
            v_in_last: [0.0; 2],
        }
    }

    /// Per-disk stiffness the time step must allow for: (disk, kx, ky).
    pub fn stiffness(&self) -> impl Iterator<Item = (u32, f64, f64)> + '_ {
        self.disks.iter().enumerate().map(|(n, &k)| (k, self.kx[n], self.ky[n]))
    }
}

impl Stage for BoundarySprings {
    fn energy(&self) -> crate::stage::EnergyRole {
        crate::stage::EnergyRole::Forces(crate::stage::Term::Springs)
    }
    fn name(&self) -> String {
        format!("boundary springs {}", self.side.name())
    }
    fn detail(&self) -> String {
        let n = self.disks.len().max(1) as f64;
        let mut s = format!(
            "K D u on {} disks (mean K D along x {:.4e}, y {:.4e} N/m), u since the dynamic stage began",
            self.disks.len(),
            self.kx.iter().sum::<f64>() / n,
            self.ky.iter().sum::<f64>() / n
        );
        if self.normal.is_some() || self.shear.is_some() {
            s.push_str("; plus K D u_in of the incident wave");
        }
        s
    }
    fn fusion(&self) -> Fusion<'_> {
        Fusion::AddsForcesTo(&self.disks)
    }
    fn localized(&self, loc: &crate::stage::Localization) -> Result<Box<dyn Stage>, String> {
        let (disks, at) = loc.owned_of(&self.disks);
        Ok(Box::new(BoundarySprings {
            side: self.side,
            kx: pick(&self.kx, &at),
            ky: pick(&self.ky, &at),
            x_start: pick(&self.x_start, &at),
            y_start: pick(&self.y_start, &at),
            disks,
            started: self.started,
            normal: self.normal.clone(),
            shear: self.shear.clone(),
            u_in: self.u_in,
            v_in_last: self.v_in_last,
        }))
    }
    fn carried(&self) -> Option<Carried> {
        let values = self.x_start.iter().zip(&self.y_start).flat_map(|(&x, &y)| [x, y]).collect();
        let scalars = vec![self.started as u8 as f64, self.u_in[0], self.u_in[1], self.v_in_last[0], self.v_in_last[1]];
        Some(Carried { keys: Keys::Disks(self.disks.clone()), width: 2, values, scalars })
    }
    fn set_carried(&mut self, values: Vec<f64>, s: &[f64]) {
        if values.len() == 2 * self.disks.len() {
            self.x_start = values.iter().step_by(2).copied().collect();
            self.y_start = values.iter().skip(1).step_by(2).copied().collect();
        }
        (self.started, self.u_in, self.v_in_last) = (s[0] != 0.0, [s[1], s[2]], [s[3], s[4]]);
    }
    fn save(&self, w: &mut StateWriter) {
        w.value(self.started);
        w.values(&self.x_start);
        w.values(&self.y_start);
        w.value(self.u_in);
        w.value(self.v_in_last);
    }
    fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        self.started = r.value()?;
        r.fill(&mut self.x_start, "spring start positions")?;
        r.fill(&mut self.y_start, "spring start positions")?;
        self.u_in = r.value()?;
        self.v_in_last = r.value()?;
        Ok(())
    }
    fn apply(&mut self, w: &mut World, _: &mut Context) -> Result<(), StepError> {
        let d = &mut w.disks;
        let v_in = [wave_at(&self.normal, w.t), wave_at(&self.shear, w.t)];
        if self.started {
            // Incident displacement at t, by the trapezoid rule on v_in.
            for ((u, v), last) in self.u_in.iter_mut().zip(v_in).zip(self.v_in_last) {
                *u += 0.5 * (v + last) * w.dt;
            }
        } else {
            for (n, &k) in self.disks.iter().enumerate() {
                self.x_start[n] = d.x[k as usize];
                self.y_start[n] = d.y[k as usize];
            }
            self.started = true;
        }
        self.v_in_last = v_in;
        let u = self.side.input_frame(self.u_in[0], self.u_in[1]);
        for (n, &k) in self.disks.iter().enumerate() {
            let k = k as usize;
            d.fx[k] -= self.kx[n] * (d.x[k] - self.x_start[n] - u[0]);
            d.fy[k] -= self.ky[n] * (d.y[k] - self.y_start[n] - u[1]);
        }
        Ok(())
    }
}

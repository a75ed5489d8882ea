//! Disks as structure-of-arrays `f64`.

/// Every per-disk quantity, one array each. Velocities are at half steps
/// (central difference); positions and forces at whole steps.
#[derive(Clone, Debug, Default)]
pub struct Disks {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub spin: Vec<f64>,
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    pub torque: Vec<f64>,
    pub r: Vec<f64>,
    pub mass: Vec<f64>,
    /// Inverse mass per axis and inverse inertia; zero where a degree of
    /// freedom is fixed, so a fix costs nothing per step.
    pub inv_mx: Vec<f64>,
    pub inv_my: Vec<f64>,
    pub inv_i: Vec<f64>,
    pub x0: Vec<f64>,
    pub y0: Vec<f64>,
    pub material: Vec<u16>,
}

impl Disks {
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Room for `n` more disks, exactly (building knows the count; doubling
    /// growth would leave up to half of each array spare).
    pub fn reserve_exact(&mut self, n: usize) {
        for v in [&mut self.x, &mut self.y, &mut self.vx, &mut self.vy, &mut self.spin, &mut self.fx, &mut self.fy, &mut self.torque] {
            v.reserve_exact(n);
        }
        for v in [&mut self.r, &mut self.mass, &mut self.inv_mx, &mut self.inv_my, &mut self.inv_i, &mut self.x0, &mut self.y0] {
            v.reserve_exact(n);
        }
        self.material.reserve_exact(n);
    }

    /// The disks `of` (indices into these), in that order: a rank's share.
    pub fn subset(&self, of: &[u32]) -> Disks {
        let pick = |v: &Vec<f64>| of.iter().map(|&k| v[k as usize]).collect::<Vec<f64>>();
        Disks {
            x: pick(&self.x),
            y: pick(&self.y),
            vx: pick(&self.vx),
            vy: pick(&self.vy),
            spin: pick(&self.spin),
            fx: pick(&self.fx),
            fy: pick(&self.fy),
            torque: pick(&self.torque),
            r: pick(&self.r),
            mass: pick(&self.mass),
            inv_mx: pick(&self.inv_mx),
            inv_my: pick(&self.inv_my),
            inv_i: pick(&self.inv_i),
            x0: pick(&self.x0),
            y0: pick(&self.y0),
            material: of.iter().map(|&k| self.material[k as usize]).collect(),
        }
    }

    /// The state that changes as the run goes (positions, velocities,
    /// spin, forces) of disk `k`, as [`Disks::set_motion`] takes it.
    pub fn motion(&self, k: usize) -> [f64; 8] {
        [self.x[k], self.y[k], self.vx[k], self.vy[k], self.spin[k], self.fx[k], self.fy[k], self.torque[k]]
    }
    pub fn set_motion(&mut self, k: usize, m: &[f64]) {
        [self.x[k], self.y[k], self.vx[k], self.vy[k], self.spin[k], self.fx[k], self.fy[k], self.torque[k]] =
            [m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7]];
    }

    pub fn push(&mut self, x: f64, y: f64, r: f64, mass: f64, material: u16) {
        let inertia = disk_inertia(mass, r);
        self.x.push(x);
        self.y.push(y);
        self.vx.push(0.0);
        self.vy.push(0.0);
        self.spin.push(0.0);
        self.fx.push(0.0);
        self.fy.push(0.0);
        self.torque.push(0.0);
        self.r.push(r);
        self.mass.push(mass);
        self.inv_mx.push(1.0 / mass);
        self.inv_my.push(1.0 / mass);
        self.inv_i.push(1.0 / inertia);
        self.x0.push(x);
        self.y0.push(y);
        self.material.push(material);
    }

    /// Moment of inertia of disk `i` (a uniform disk: `m r^2 / 2`; not
    /// stored, it follows from the mass and radius).
    #[inline]
    pub fn inertia(&self, i: usize) -> f64 {
        disk_inertia(self.mass[i], self.r[i])
    }

    pub fn r_max(&self) -> f64 {
        self.r.iter().cloned().fold(0.0, f64::max)
    }

    /// Bounding box of centres: x0, y0, x1, y1.
    pub fn extent(&self) -> [f64; 4] {
        let mut e = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for i in 0..self.len() {
            e[0] = e[0].min(self.x[i]);
            e[1] = e[1].min(self.y[i]);
            e[2] = e[2].max(self.x[i]);
            e[3] = e[3].max(self.y[i]);
        }
        e
    }

    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                0.5 * self.mass[i] * (self.vx[i] * self.vx[i] + self.vy[i] * self.vy[i])
                    + 0.5 * self.inertia(i) * self.spin[i] * self.spin[i]
            })
            .sum()
    }
}

/// Moment of inertia of a uniform disk of `mass` and radius `r`.
#[inline]
fn disk_inertia(mass: f64, r: f64) -> f64 {
    0.5 * mass * r * r
}

//! The per-disk fields a user can name (monitors, snapshots, the script
//! API), and the one place each is read from the disk arrays.

use super::disks::Disks;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiskField {
    X,
    Y,
    R,
    Vx,
    Vy,
    Ux,
    Uy,
    Fx,
    Fy,
    Spin,
    Mass,
}

impl DiskField {
    pub const ALL: [DiskField; 11] = [
        DiskField::X,
        DiskField::Y,
        DiskField::R,
        DiskField::Vx,
        DiskField::Vy,
        DiskField::Ux,
        DiskField::Uy,
        DiskField::Fx,
        DiskField::Fy,
        DiskField::Spin,
        DiskField::Mass,
    ];

    /// Its word (a monitor's `record`, a snapshot's `fields`, a script's call).
    pub const fn name(self) -> &'static str {
        match self {
            DiskField::X => "x",
            DiskField::Y => "y",
            DiskField::R => "r",
            DiskField::Vx => "vx",
            DiskField::Vy => "vy",
            DiskField::Ux => "ux",
            DiskField::Uy => "uy",
            DiskField::Fx => "fx",
            DiskField::Fy => "fy",
            DiskField::Spin => "spin",
            DiskField::Mass => "mass",
        }
    }
}

impl Disks {
    /// Disk `k`'s value of `f` (a displacement is from the disk's start).
    pub fn field(&self, f: DiskField, k: usize) -> f64 {
        match f {
            DiskField::X => self.x[k],
            DiskField::Y => self.y[k],
            DiskField::R => self.r[k],
            DiskField::Vx => self.vx[k],
            DiskField::Vy => self.vy[k],
            DiskField::Ux => self.x[k] - self.x0[k],
            DiskField::Uy => self.y[k] - self.y0[k],
            DiskField::Fx => self.fx[k],
            DiskField::Fy => self.fy[k],
            DiskField::Spin => self.spin[k],
            DiskField::Mass => self.mass[k],
        }
    }
}

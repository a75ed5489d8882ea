//! The fixed side: its disks' x, y and rotation held, folded into zero
//! inverse masses (no stage, no per-step cost).

use super::stages::BoundaryStages;
use crate::model::World;
use crate::scene::Boundary;

pub fn add_side(spec: &Boundary, disks: &[u32], w: &mut World, out: &mut BoundaryStages) {
    for &k in disks {
        let k = k as usize;
        w.disks.inv_mx[k] = 0.0;
        w.disks.inv_my[k] = 0.0;
        w.disks.inv_i[k] = 0.0;
    }
    out.notes.push(format!("boundary {}: fixed, {} disks (zero inverse mass)", spec.side.name(), disks.len()));
}

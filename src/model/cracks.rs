//! The cracks: each bond that broke in the dynamic stage, when, where and
//! how, in the order they broke (by step, then by bond).

use super::contacts::BreakMode;
use super::state::{StateReader, StateResult, StateWriter};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crack {
    /// The step it broke in, and the time at that step's end.
    pub step: u64,
    pub t: f64,
    pub bond: u32,
    /// Its two disks, and their midpoint when it broke.
    pub i: u32,
    pub j: u32,
    pub x: f64,
    pub y: f64,
    pub mode: BreakMode,
}

/// How many of `cracks` broke in `mode` (any mode: `None`).
pub fn count(cracks: &[Crack], mode: Option<BreakMode>) -> usize {
    cracks.iter().filter(|c| mode.is_none_or(|m| c.mode == m)).count()
}

pub fn save(cracks: &[Crack], w: &mut StateWriter) {
    w.section("cracks");
    w.value(cracks.len() as u64);
    for c in cracks {
        w.value(c.step);
        w.value(c.t);
        w.value(c.bond);
        w.value(c.i);
        w.value(c.j);
        w.value(c.x);
        w.value(c.y);
        w.value(c.mode.mark());
    }
}

/// Reads what `save` wrote, for a model of `bonds` bonds (each breaks once).
pub fn restore(r: &mut StateReader, bonds: usize) -> StateResult<Vec<Crack>> {
    r.section("cracks")?;
    let n = r.value::<u64>()?;
    if n > bonds as u64 {
        return Err(format!("{n} cracks saved, the model has {bonds} bonds"));
    }
    let mut cracks = Vec::with_capacity(n as usize);
    for _ in 0..n {
        let (step, t, bond, i, j, x, y) = (r.value()?, r.value()?, r.value()?, r.value()?, r.value()?, r.value()?, r.value()?);
        let mark: f64 = r.value()?;
        let mode = BreakMode::of_mark(mark).ok_or_else(|| format!("a crack of an unknown mode {mark}"))?;
        cracks.push(Crack { step, t, bond, i, j, x, y, mode });
    }
    Ok(cracks)
}

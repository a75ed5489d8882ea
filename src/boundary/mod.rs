//! Artificial boundaries, one module per kind, each registered in
//! [`KINDS`] by one line: the module reads its fields (for the checker)
//! and adds its stages (for the compiler); nothing else names a kind.
//! Also the parts kinds share (dashpots, the free-field column's coupling)
//! and the static-to-dynamic switch.

pub mod column_coupling;
pub mod dashpots;
pub mod kind;
pub mod sides;
pub mod springs;
pub mod stages;
pub mod static_switch;

pub use kind::BoundaryKind;

use crate::lang::kinds::{KindReader, Kinds};

/// Declares each kind's module and lists its kind in [`KINDS`] (for the
/// compiler) and [`READERS`] (for the checker), in the order messages
/// list them.
macro_rules! kinds {
    ($($module:ident :: $kind:ident),* $(,)?) => {
        $(pub mod $module;)*
        /// The boundary kinds.
        pub static KINDS: &[&dyn BoundaryKind] = &[$(&$module::$kind),*];
        /// The boundary kinds, as the checker reads them (`lang::check`).
        pub static READERS: &Kinds = &[$(&$module::$kind as &dyn KindReader),*];
    };
}

kinds![
    free::Free,
    fixed::Fixed,
    viscous::Viscous,
    viscous_spring::ViscousSpring,
    free_field::FreeField,
    absorbing_layer::AbsorbingLayerKind,
];

/// The kind a scene's word names (every checked boundary's kind is one).
pub fn kind_named(word: &str) -> Option<&'static dyn BoundaryKind> {
    KINDS.iter().copied().find(|k| k.name() == word)
}

use crate::model::period::separation;
use crate::model::World;

/// The side disks a dashpot can hold: those with a bond or a touching
/// neighbour. A loose disk (no bond, no contact; a random pack can leave
/// one in a void at its edge) would take a dashpot and carry none of the
/// wave; it is left out, and the count is returned for `demwave plan`.
pub fn connected(disks: &[u32], w: &World) -> (Vec<u32>, usize) {
    let (d, c) = (&w.disks, &w.contacts);
    let mut held = vec![false; d.len()];
    for k in 0..c.i.len() {
        let (i, j) = (c.i[k] as usize, c.j[k] as usize);
        let touching = k < c.bonded || {
            let (dx, dy) = separation(w.period.as_ref(), d.x[j] - d.x[i], d.y[j] - d.y[i]);
            (dx * dx + dy * dy).sqrt() <= d.r[i] + d.r[j]
        };
        if touching {
            held[i] = true;
            held[j] = true;
        }
    }
    let kept: Vec<u32> = disks.iter().copied().filter(|&k| held[k as usize]).collect();
    let dropped = disks.len() - kept.len();
    (kept, dropped)
}

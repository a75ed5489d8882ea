//! A rank's share of the model, as its stages see it: the local world
//! holds the disks the rank owns and the ghost copies of its neighbours'
//! (ascending global index, so each disk's contacts keep one process's
//! order), and a stage built for the whole model makes its local twin
//! ([`crate::stage::Stage::localized`]) from a [`Localization`].

use std::any::Any;
use std::cell::RefCell;
use std::collections::HashMap;

use crate::model::World;

pub struct Localization<'a> {
    /// The rank's world (owned disks and ghosts).
    pub world: &'a World,
    /// Each local disk's global index, ascending.
    pub gid: &'a [u32],
    /// Whether the rank owns each local disk (else it is a ghost).
    pub owned: &'a [bool],
    /// Each local bond's global index, ascending (None: not known).
    pub bonds: Option<&'a [u32]>,
    /// Local twins of what several stages share (kept positions, loaded
    /// disks), made once: by the shared value's address.
    shared: RefCell<HashMap<usize, Box<dyn Any>>>,
}

impl<'a> Localization<'a> {
    pub fn new(world: &'a World, gid: &'a [u32], owned: &'a [bool]) -> Self {
        Localization { world, gid, owned, bonds: None, shared: RefCell::new(HashMap::new()) }
    }

    /// Disk `g`'s local index, if the rank holds it.
    pub fn local(&self, g: u32) -> Option<u32> {
        self.gid.binary_search(&g).ok().map(|k| k as u32)
    }

    /// Of a global list of disks, the ones the rank owns: their local
    /// indices and their places in the list (for per-disk values beside it).
    pub fn owned_of(&self, global: &[u32]) -> (Vec<u32>, Vec<usize>) {
        let mut disks = Vec::new();
        let mut places = Vec::new();
        for (n, &g) in global.iter().enumerate() {
            if let Some(k) = self.local(g).filter(|&k| self.owned[k as usize]) {
                disks.push(k);
                places.push(n);
            }
        }
        (disks, places)
    }

    /// The local twin of a value several stages share, made by `make` the
    /// first time it is asked for (`key`: the shared value's address).
    pub fn shared<T: Clone + 'static>(&self, key: *const (), make: impl FnOnce() -> T) -> T {
        let mut m = self.shared.borrow_mut();
        let e = m.entry(key as usize).or_insert_with(|| Box::new(make()));
        e.downcast_ref::<T>().expect("one type per shared value").clone()
    }
}

/// `values` at `places` (a per-disk array beside a list cut by [`Localization::owned_of`]).
pub fn pick<T: Clone>(values: &[T], places: &[usize]) -> Vec<T> {
    places.iter().map(|&n| values[n].clone()).collect()
}

/// What a stage's entries are: disks or bonds (indices: the whole model's
/// in the stage built for it, the rank's in its twin).
#[derive(Clone, Debug)]
pub enum Keys {
    Disks(Vec<u32>),
    Bonds(Vec<u32>),
}

/// What a stage carries from step to step, for the ranks to hand over at
/// each rebuild: `width` numbers per entry (`values`, in `keys`' order;
/// empty before the stage has made them) and numbers of its own
/// (`scalars`), the same on every rank.
#[derive(Clone, Debug)]
pub struct Carried {
    pub keys: Keys,
    pub width: usize,
    pub values: Vec<f64>,
    pub scalars: Vec<f64>,
}

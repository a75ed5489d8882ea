//! The energy budget's ledger: run beside the plan's stages when a scene
//! records a budget quantity, it books each stage's work by the role the
//! stage declares (`Stage::energy`), into the world's books
//! (`model::energy`).
//!
//! A force stage's forces and a velocity stage's change of velocity are
//! impulses (`F dt`, `m dv`); each does the work of its impulse times the
//! step's mean velocity (the mean of the velocity the step began with and
//! the one it ends with), the central-difference scheme's own measure:
//! the impulses' works then add up to the kinetic energy's change, and the
//! contact forces' work is the strain energy's (to second order). A bond
//! stage does the work of the strain energy it adds. Kinetic and strain
//! energy themselves are measured from the state, so the books' balance
//! tests what the stages did against what the model holds. Sums run in
//! disk order: the books do not depend on threads.

use crate::model::energy::Term;
use crate::model::World;
use crate::physics::contact_losses::{bonded_losses, unbonded_shear_loss};
use crate::physics::dashpot_work::bond_dashpot_work;

/// How a stage changes the model's energy, as the ledger accounts for it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnergyRole {
    /// Not declared: the books cannot account for it.
    Unaccounted,
    /// It changes neither velocities, nor forces, nor the bonds' state
    /// (neighbour search, gather, positions, records).
    Neutral,
    /// It adds forces before the velocity update: their work goes to the term.
    Forces(Term),
    /// It changes velocities after the update: the work of that change
    /// (as an impulse) goes to the term.
    Velocities(Term),
    /// It changes the bonds' state directly: the strain energy it adds
    /// goes to the term (as work done on the model).
    Bonds(Term),
    /// The velocity update: the contact forces' kick, whose work is the
    /// strain energy's change (booked nowhere).
    Update,
    /// It reads the step's end (monitors, snapshots, the watch): the
    /// step's books are closed before the first such stage.
    Reads,
    /// The bonded contacts' forces: their dashpots' work (material
    /// damping's, in the kernel) goes to [`Term::Damped`], the strain
    /// energy of the bonds that break to [`Term::Broken`], the broken
    /// bonds' contacts' shear losses to [`Term::Friction`]; the springs'
    /// work is the strain energy's change.
    BondedKernel,
    /// The unbonded contacts' forces: their shear springs' losses (capped
    /// by friction, or opened) go to [`Term::Friction`].
    Contacts,
}

/// A term's impulses this step, per disk (x, y, spin).
struct Impulses {
    term: Term,
    p: [Vec<f64>; 3],
}

/// The ledger's buffers, held from the start (nothing is allocated in a step).
pub struct Ledger {
    /// Positions (x, y) and velocities (vx, vy, spin) the step began with.
    start: [Vec<f64>; 5],
    /// The step's mean velocities.
    mean: [Vec<f64>; 3],
    /// Forces (fx, fy, torque) or velocities before the stage at hand.
    before: [Vec<f64>; 3],
    impulses: Vec<Impulses>,
    strain_before: f64,
    /// Whether the bonded kernel ran this step.
    kernel_ran: bool,
    /// Whether this step's books are still open.
    open: bool,
    /// The unbonded contacts' shear forces, and the bonds' state, broken
    /// flags and contact shear, before the contact stages (grown with the
    /// contact list, kept between steps).
    free_shear: Vec<f64>,
    bond_state: Vec<[f64; 2]>,
    bond_broken: Vec<bool>,
    bond_shear: Vec<f64>,
}

impl Ledger {
    /// A ledger for a model of `disks` disks whose force and velocity
    /// stages book to `terms`.
    pub fn new(disks: usize, terms: &[Term]) -> Self {
        let zeros = || vec![0.0; disks];
        let three = || [zeros(), zeros(), zeros()];
        let mut ledger = Ledger {
            start: [zeros(), zeros(), zeros(), zeros(), zeros()],
            mean: three(),
            before: three(),
            impulses: Vec::new(),
            strain_before: 0.0,
            kernel_ran: false,
            open: false,
            free_shear: Vec::new(),
            bond_state: Vec::new(),
            bond_broken: Vec::new(),
            bond_shear: Vec::new(),
        };
        for &term in terms {
            ledger.take_in(EnergyRole::Forces(term));
        }
        ledger
    }

    /// Makes room for the impulses of a stage of this role (once a term;
    /// also for a stage added to the plan after the ledger was made, the
    /// static stage's reactions).
    pub fn take_in(&mut self, role: EnergyRole) {
        if let EnergyRole::Forces(term) | EnergyRole::Velocities(term) = role {
            if !self.impulses.iter().any(|i| i.term == term) {
                let n = self.start[0].len();
                self.impulses.push(Impulses { term, p: [vec![0.0; n], vec![0.0; n], vec![0.0; n]] });
            }
        }
    }

    /// Before the step's first stage.
    pub fn begin_step(&mut self, w: &World) {
        self.open = true;
        let d = &w.disks;
        for (to, from) in self.start.iter_mut().zip([&d.x, &d.y, &d.vx, &d.vy, &d.spin]) {
            to.copy_from_slice(from);
        }
    }

    /// Before a stage of this role runs.
    pub fn before(&mut self, role: EnergyRole, w: &mut World) {
        if role == EnergyRole::Reads && self.open {
            self.end_step(w);
        }
        let d = &w.disks;
        match role {
            EnergyRole::Forces(_) => copy3(&mut self.before, [&d.fx, &d.fy, &d.torque]),
            EnergyRole::Velocities(_) => copy3(&mut self.before, [&d.vx, &d.vy, &d.spin]),
            EnergyRole::Bonds(_) => self.strain_before = w.strain_energy(),
            EnergyRole::BondedKernel => {
                self.kernel_ran = true;
                let (b, c) = (&w.bonds, &w.contacts);
                if b.strength.is_some() {
                    refill(&mut self.bond_state, &b.state);
                    refill(&mut self.bond_broken, &b.broken);
                    refill(&mut self.bond_shear, &c.shear[..b.len()]);
                }
            }
            EnergyRole::Contacts => refill(&mut self.free_shear, &w.contacts.shear[w.contacts.bonded..]),
            EnergyRole::Neutral | EnergyRole::Unaccounted | EnergyRole::Update | EnergyRole::Reads => {}
        }
    }

    /// After it ran: its impulses kept for the step's end, or a bond
    /// stage's work booked.
    pub fn after(&mut self, role: EnergyRole, w: &mut World) {
        let d = &w.disks;
        match role {
            EnergyRole::Forces(term) => {
                let p = impulses_of(&mut self.impulses, term);
                for (p, (now, was)) in p.iter_mut().zip([&d.fx, &d.fy, &d.torque].into_iter().zip(&self.before)) {
                    for ((p, n), b) in p.iter_mut().zip(now.iter()).zip(was) {
                        *p += (n - b) * w.dt;
                    }
                }
            }
            EnergyRole::Velocities(term) => {
                let p = impulses_of(&mut self.impulses, term);
                #[allow(clippy::needless_range_loop)] // nine arrays in step: an index reads plainer than a zip of nine
                for k in 0..d.len() {
                    p[0][k] += d.mass[k] * (d.vx[k] - self.before[0][k]);
                    p[1][k] += d.mass[k] * (d.vy[k] - self.before[1][k]);
                    p[2][k] += d.inertia(k) * (d.spin[k] - self.before[2][k]);
                }
            }
            EnergyRole::Bonds(term) => {
                let gained = w.strain_energy() - self.strain_before;
                book(w, term, gained);
            }
            EnergyRole::Contacts => {
                let lost = unbonded_shear_loss(w, &self.free_shear);
                book(w, Term::Friction, -lost);
            }
            EnergyRole::BondedKernel if w.bonds.strength.is_some() => {
                let (friction, broken) = bonded_losses(w, &self.bond_state, &self.bond_broken, &self.bond_shear);
                book(w, Term::Friction, -friction);
                book(w, Term::Broken, -broken);
            }
            _ => {}
        }
    }

    /// After the step's last stage that changes the model (before the
    /// first that reads it, or at the step's end): each term's impulses
    /// times the step's mean velocity, and the kernel's dashpots' work.
    pub fn end_step(&mut self, w: &mut World) {
        if !std::mem::take(&mut self.open) {
            return;
        }
        let d = &w.disks;
        for (m, (now, was)) in self.mean.iter_mut().zip([&d.vx, &d.vy, &d.spin].into_iter().zip(&self.start[2..])) {
            for ((m, n), b) in m.iter_mut().zip(now.iter()).zip(was) {
                *m = 0.5 * (n + b);
            }
        }
        let mut works = [0.0; Term::ALL.len()];
        for imp in self.impulses.iter_mut() {
            let mut work = 0.0;
            for k in 0..d.len() {
                work += imp.p[0][k] * self.mean[0][k] + imp.p[1][k] * self.mean[1][k] + imp.p[2][k] * self.mean[2][k];
            }
            works[imp.term as usize] += work;
            imp.p.iter_mut().for_each(|a| a.fill(0.0));
        }
        if std::mem::take(&mut self.kernel_ran) && (w.bonds.beta.is_some() || w.bonds.relaxation.is_some()) {
            let [x, y, vx, vy, spin] = &self.start;
            let [mx, my, ms] = &self.mean;
            works[Term::Damped as usize] += bond_dashpot_work(w, [x, y], [vx, vy, spin], [mx, my, ms]);
        }
        for t in Term::ALL {
            if works[t as usize] != 0.0 {
                book(w, t, works[t as usize]);
            }
        }
    }
}

/// A term's impulses.
fn impulses_of(impulses: &mut [Impulses], term: Term) -> &mut [Vec<f64>; 3] {
    &mut impulses.iter_mut().find(|i| i.term == term).expect("a term the ledger was made for").p
}

fn book(w: &mut World, term: Term, work: f64) {
    if let Some(books) = w.books.as_mut() {
        books.add_work(term, work);
    }
}

/// `to` made a copy of `from` (its room kept from step to step).
fn refill<T: Copy>(to: &mut Vec<T>, from: &[T]) {
    to.clear();
    to.extend_from_slice(from);
}

fn copy3(to: &mut [Vec<f64>; 3], from: [&Vec<f64>; 3]) {
    for (t, f) in to.iter_mut().zip(from) {
        t.copy_from_slice(f);
    }
}

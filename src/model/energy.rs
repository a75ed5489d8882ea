//! The energy budget's books: the work each way energy enters or leaves
//! the model has done since the dynamic stage began, term by term. The
//! plan's ledger (`plan::ledger`) writes them each step; monitors read
//! them. Only a scene that records a budget quantity holds books.

use super::state::{StateReader, StateResult, StateWriter};

/// One way energy enters or leaves the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Term {
    /// Work of prescribed velocities (`drive ... { velocity }`).
    Drives,
    /// Work of input boundaries: the incident wave's force on a
    /// viscous or viscous-spring side, a free-field side's `c v_ff` and
    /// column force.
    Inputs,
    /// Work of applied forces (`load`, `drive ... { force }`) and of the
    /// static stage's reactions.
    Loads,
    /// Work of gravity.
    Gravity,
    /// Energy the boundaries' dashpots took (a viscous side's, a
    /// free-field side's and a script's dashpots).
    Absorbed,
    /// Energy the viscous-spring sides' springs took (held while they
    /// are stretched).
    Springs,
    /// Energy the absorbing layers took (their dashpots and their bonds'
    /// relaxation).
    Layers,
    /// Energy material damping took (Rayleigh's dashpots and drag; a
    /// frequency-independent ratio's mechanisms, what they hold included).
    Damped,
    /// Energy the run's local damping took.
    Local,
    /// Energy the contacts' shear springs lost: capped by friction, or
    /// letting go as their contact opened.
    Friction,
    /// Strain energy the bonds that broke held.
    Broken,
}

impl Term {
    pub const ALL: [Term; 11] = [
        Term::Drives,
        Term::Inputs,
        Term::Loads,
        Term::Gravity,
        Term::Absorbed,
        Term::Springs,
        Term::Layers,
        Term::Damped,
        Term::Local,
        Term::Friction,
        Term::Broken,
    ];

    /// The monitor quantity's word.
    pub const fn name(self) -> &'static str {
        match self {
            Term::Drives => "work_drives",
            Term::Inputs => "work_inputs",
            Term::Loads => "work_loads",
            Term::Gravity => "work_gravity",
            Term::Absorbed => "absorbed",
            Term::Springs => "springs",
            Term::Layers => "layers",
            Term::Damped => "damped",
            Term::Local => "local_damping",
            Term::Friction => "friction",
            Term::Broken => "broken",
        }
    }

    /// Whether energy comes in by it (work done on the model) rather than
    /// goes out (energy taken from it): the books keep the former as work
    /// done, the latter as energy taken, each positive in its usual sense.
    pub const fn is_input(self) -> bool {
        matches!(self, Term::Drives | Term::Inputs | Term::Loads | Term::Gravity)
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// The books: each term's total since the dynamic stage began, and the
/// kinetic and strain energy it began with.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Books {
    totals: [f64; Term::ALL.len()],
    pub kinetic_at_start: f64,
    pub strain_at_start: f64,
}

impl Books {
    pub fn new(kinetic_at_start: f64, strain_at_start: f64) -> Self {
        Books { totals: [0.0; Term::ALL.len()], kinetic_at_start, strain_at_start }
    }
    /// Adds `work`, the work a term's forces did on the model this step
    /// (negative where they took energy).
    pub fn add_work(&mut self, term: Term, work: f64) {
        let t = &mut self.totals[term.index()];
        *t += if term.is_input() { work } else { -work };
    }
    /// The term's total: work done for an input, energy taken otherwise.
    pub fn total(&self, term: Term) -> f64 {
        self.totals[term.index()]
    }
    /// Work done on the model by every input.
    pub fn input(&self) -> f64 {
        Term::ALL.iter().filter(|t| t.is_input()).map(|&t| self.total(t)).sum()
    }
    /// Energy taken by every way out.
    pub fn taken(&self) -> f64 {
        Term::ALL.iter().filter(|t| !t.is_input()).map(|&t| self.total(t)).sum()
    }
    /// Input minus what the model gained (kinetic and strain since the
    /// start) minus what was taken: zero when the books close.
    pub fn balance(&self, kinetic: f64, strain: f64) -> f64 {
        self.input() - (kinetic - self.kinetic_at_start) - (strain - self.strain_at_start) - self.taken()
    }
    pub fn save(&self, w: &mut StateWriter) {
        w.section("energy books");
        w.values(&self.totals);
        w.value(self.kinetic_at_start);
        w.value(self.strain_at_start);
    }
    pub fn restore(&mut self, r: &mut StateReader) -> StateResult<()> {
        r.section("energy books")?;
        let totals: Vec<f64> = r.values_of(Term::ALL.len(), "energy terms")?;
        self.totals.copy_from_slice(&totals);
        self.kinetic_at_start = r.value()?;
        self.strain_at_start = r.value()?;
        Ok(())
    }
}

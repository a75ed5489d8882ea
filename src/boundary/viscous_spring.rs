//! The viscous-spring boundary (docs/method.md §6, paper eqs. 13-18): the
//! viscous boundary's dashpots (`viscous`) plus springs on each disk's
//! displacement since the dynamic stage began (`springs`).

use super::kind::BoundaryKind;
use super::springs::{read_springs, BoundarySpring};
use super::stages::BoundaryStages;
use crate::diag::Diag;
use crate::lang::fields::Fields;
use crate::lang::kinds::{KindReader, SideFacts};
use crate::model::World;
use crate::scene::{Boundary, KindSpec, Scene};

/// The kind (its line in `boundary::KINDS`): a viscous side with springs.
pub struct ViscousSpring;

/// The springs' fields.
const FIELDS: &[&str] = &["alpha_n", "alpha_s", "L", "G"];

impl KindReader for ViscousSpring {
    fn name(&self) -> &'static str {
        "viscous_spring"
    }
    fn fields(&self) -> &'static [&'static str] {
        FIELDS
    }
    fn takes_input(&self) -> bool {
        true
    }
    fn read(&self, f: &mut Fields, at: &SideFacts) -> Result<Box<dyn KindSpec>, Diag> {
        Ok(Box::new(ViscousSpringSpec(read_springs(f, at.material)?)))
    }
}

impl BoundaryKind for ViscousSpring {
    fn add_side(&self, b: &Boundary, disks: Vec<u32>, w: &mut World, scene: &Scene, out: &mut BoundaryStages) -> Result<(), Diag> {
        let springs = &b.spec::<ViscousSpringSpec>().expect("a viscous_spring side's spec").0;
        super::viscous::add_dashpot_side(b, Some(springs), disks, w, scene, out);
        Ok(())
    }
}

/// A viscous-spring side's springs.
#[derive(Clone, Debug)]
pub struct ViscousSpringSpec(pub BoundarySpring);

impl KindSpec for ViscousSpringSpec {
    fn name(&self) -> &'static str {
        "viscous_spring"
    }
}


//! What the checker asks of a boundary kind: its word, its fields, and a
//! reader of them into the kind's own spec. The kinds live in their own
//! modules (`boundary`); the checker is handed their list and never names
//! one.

use crate::diag::{Diag, Span};
use crate::lang::fields::Fields;
use crate::scene::{KindSpec, Material, Side};

/// What a kind's reader knows of the side it is declared on.
pub struct SideFacts<'a> {
    pub side: Side,
    /// The material of the side's pack.
    pub material: &'a Material,
    /// The P wave speed the side's dashpots take (written, or eq. 11's).
    pub cp: f64,
    /// The block, and where its kind is written.
    pub span: Span,
    pub kind_span: Span,
}

pub trait KindReader: Sync {
    /// The kind's word in a scene (`kind = WORD`).
    fn name(&self) -> &'static str;
    /// The fields it reads beyond the ones every boundary has (none by default).
    fn fields(&self) -> &'static [&'static str] {
        &[]
    }
    /// The side takes incident waves (`input`, `input_s`, `motion`),
    /// `consistent_mass`, and a calibration of its betas.
    fn takes_input(&self) -> bool {
        false
    }
    /// Reads its fields from `f` into its spec.
    fn read(&self, f: &mut Fields, at: &SideFacts) -> Result<Box<dyn KindSpec>, Diag>;
}

/// The boundary kinds a scene may name, in the order messages list them.
pub type Kinds = [&'static dyn KindReader];

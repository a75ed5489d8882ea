//! The scene language: pest grammar, AST, values with units, checks.

pub mod ast;
pub mod check;
pub mod fields;
pub mod kinds;
pub mod limits;
pub mod parser;
pub mod provenance;
pub mod units;
pub mod value;

pub use crate::diag::Diag;
pub use check::{check, load, load_with, parse_override};

//! The scene language: pest grammar, AST, values with units, checks.

pub mod ast;
pub mod check;
pub mod diag;
pub mod fields;
pub mod parser;
pub mod units;
pub mod value;

pub use check::{check, load, parse_override};
pub use diag::Diag;

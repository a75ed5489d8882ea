//! Output: histories (CSV and HDF5), final particles, summary.

pub mod commit;
pub mod cracks;
pub mod csv_text;
pub mod files;
pub mod h5;
pub mod interrupt;
pub mod memory;
pub mod plot;
pub mod record;
pub mod snapshot;
pub mod summary;

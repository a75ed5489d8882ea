//! Rhai scripting: FISH-like callbacks on a running model, scripts that run
//! scenes as values (calibration loops), the stdlib, and the REPL.
//!
//! The API works on whole groups: a per-disk loop in Rhai costs about
//! 0.5 us per disk, a bulk group call a few us in all.

pub mod api_run;
pub mod api_world;
pub mod calibrate;
pub mod callback;
pub mod callback_stages;
pub mod engine;
pub mod errors;
pub mod full_engine;
pub mod repl;
pub mod sandbox;
mod saved_values;
pub mod session;

/// Wall-clock guard on script time per call (callbacks) or per script,
/// excluding time spent in native calls such as `run` (a callback block's
/// `timeout` by default).
pub use crate::scene::DEFAULT_TIMEOUT_SECONDS;
/// Rhai operation limit per call.
pub const DEFAULT_MAX_OPERATIONS: u64 = 500_000_000;
/// Rhai call-depth limit.
pub const MAX_CALL_LEVELS: usize = 64;
/// Rhai expression nesting, at the top level and in functions.
pub const MAX_EXPR_DEPTH: usize = 256;
pub const MAX_FUNCTION_EXPR_DEPTH: usize = 128;
/// Elements of one array (nested arrays counted in), bytes of one blob.
pub const MAX_ARRAY_SIZE: usize = 10_000_000;
/// Bytes of one string.
pub const MAX_STRING_SIZE: usize = 64 << 20;
/// Entries of one map.
pub const MAX_MAP_SIZE: usize = 1_000_000;
/// Modules a script may import in all.
pub const MAX_MODULES: usize = 256;

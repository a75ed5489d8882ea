//! How far input may nest or grow before the language refuses it. Every
//! limit here is documented in docs/language.md ("Limits"), and each is
//! far above what a scene needs: they exist so that hostile or broken
//! input ends in a located error instead of a stack overflow or an
//! allocation the machine cannot serve.

/// Parentheses (grouping, tuples, calls) nested inside one another. The
/// parser recurses once per level; 64 keeps it far from the stack's end.
pub const MAX_PAREN_DEPTH: usize = 64;

/// Depth of an expression's tree: each operator, unary minus, call and
/// tuple adds a level (`1 + 1 + 1` is three deep, being evaluated left to
/// right). The evaluator and the checks recurse once per level.
pub const MAX_EXPRESSION_DEPTH: usize = 256;

/// Largest scene file read (bytes): a scene is a page of text; the cap
/// keeps `/dev/zero` or a mistaken binary from filling memory.
pub const MAX_SCENE_BYTES: u64 = 4 << 20;

/// Largest table file read by `table("...")` (bytes): a million rows of
/// `t, value` take about 40 MB.
pub const MAX_TABLE_BYTES: u64 = 256 << 20;

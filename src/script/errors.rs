//! Script errors as `file:line:col: message`, with the innermost position
//! of nested calls and a suggestion for unknown functions.

use rhai::{EvalAltResult, ParseError, Position};

use super::api_world::API_NAMES;
use crate::diag::closest;

fn at(file: &str, pos: Position) -> String {
    match (pos.line(), pos.position()) {
        (Some(l), Some(c)) => format!("{file}:{l}:{c}"),
        (Some(l), None) => format!("{file}:{l}:1"),
        _ => file.to_string(),
    }
}

/// Rhai's messages end with " (line N, position M)"; ours carry it in front.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" (line ") {
        Some(i) if msg.ends_with(')') => msg[..i].to_string(),
        _ => msg.to_string(),
    }
}

pub fn render_parse_error(file: &str, e: &ParseError) -> String {
    format!("{}: syntax error: {}", at(file, e.position()), strip_position(&e.err_type().to_string()))
}

pub fn render_eval_error(file: &str, e: &EvalAltResult) -> String {
    match e {
        EvalAltResult::ErrorInFunctionCall(_, src, inner, _) => {
            let f = if src.is_empty() { file } else { src.as_str() };
            render_eval_error(f, inner)
        }
        EvalAltResult::ErrorInModule(name, inner, _) => render_eval_error(name, inner),
        EvalAltResult::ErrorParsing(p, pos) => format!("{}: syntax error: {}", at(file, *pos), strip_position(&p.to_string())),
        EvalAltResult::ErrorFunctionNotFound(sig, pos) => {
            let name = sig.split([' ', '(']).next().unwrap_or(sig);
            let name = name.rsplit('.').next().unwrap_or(name);
            let hint = if API_NAMES.iter().any(|n| n == name) && sig.contains("i64") {
                // A known function called with a whole number where it takes a float.
                "; a whole number where a float is expected? write `1.0`, not `1`".to_string()
            } else {
                closest(name, API_NAMES.iter().map(String::as_str))
                    .filter(|c| *c != name)
                    .map(|c| format!("; did you mean `{c}`?"))
                    .unwrap_or_default()
            };
            format!("{}: unknown function `{sig}`{hint}", at(file, *pos))
        }
        EvalAltResult::ErrorVariableNotFound(name, pos) if name == "sim" => {
            format!(
                "{}: no scene is loaded, so there is no `sim`: `:load SCENE.dem` first (or `let sim = load(\"SCENE.dem\")`)",
                at(file, *pos)
            )
        }
        EvalAltResult::ErrorTooManyOperations(pos) => format!(
            "{}: the script exceeded its operation limit ({} operations): an endless loop?",
            at(file, *pos),
            super::DEFAULT_MAX_OPERATIONS
        ),
        EvalAltResult::ErrorTerminated(token, pos) => format!("{}: script stopped: {}", at(file, *pos), token),
        EvalAltResult::ErrorStackOverflow(pos) => {
            format!("{}: too deep a call chain (the limit is {} levels): endless recursion?", at(file, *pos), super::MAX_CALL_LEVELS)
        }
        EvalAltResult::ErrorRuntime(d, pos) => format!("{}: {}", at(file, *pos), d),
        EvalAltResult::ErrorDataTooLarge(what, pos) => {
            let limit = match what.as_str() {
                w if w.contains("string") => format!("{} bytes", super::MAX_STRING_SIZE),
                w if w.contains("map") || w.contains("Map") => format!("{} entries", super::MAX_MAP_SIZE),
                _ => format!("{} elements", super::MAX_ARRAY_SIZE),
            };
            format!("{}: {} (the limit is {limit}): a value that keeps growing?", at(file, *pos), what.to_lowercase())
        }
        other => format!("{}: {}", at(file, other.position()), strip_position(&other.to_string())),
    }
}

//! Which `--set` values feed a place in the scene. An error at a use (a
//! field's value, a param's expression) whose value came, through params,
//! from the command line also names that `--set`: the user who typed
//! `--set closure=typo` or `--set width=-5` sees why a line they never
//! edited fails.

use std::collections::{BTreeSet, HashMap};

use super::ast::{Block, Expr, Statement};
use super::parser::parse_scene;
use crate::diag::{Diag, Span};
use crate::scene::Scene;

/// `d` rendered against `scene`'s file, with the `--set` values it was
/// checked with that feed the error's place.
pub fn render(scene: &Scene, d: Diag) -> String {
    trace(d, &scene.text, &scene.overrides).render(&scene.path, &scene.text)
}

/// `d` with a command-line note for each `--set` value (of `overrides`)
/// that the words inside its place depend on, through any chain of params
/// and definitions; unchanged when the place is not in the scene or no
/// override reaches it.
pub fn trace(d: Diag, text: &str, overrides: &[(String, String)]) -> Diag {
    let Some(at) = d.span else { return d };
    if overrides.is_empty() || at.start >= text.len() {
        return d;
    }
    let Ok(statements) = parse_scene(text) else { return d };
    let feeds = feeds(&statements, overrides);
    let mut words = Vec::new();
    for s in &statements {
        statement_words(s, at, &mut words);
    }
    let fed: BTreeSet<usize> = words.iter().filter_map(|w| feeds.get(w.as_str())).flatten().copied().collect();
    fed.into_iter().fold(d, |d, k| {
        let (name, value) = &overrides[k];
        d.with_set_note(name, value, format!("`{name}` is set here"))
    })
}

/// Per param or definition name, the overrides its value comes from: its
/// own when it is overridden, else those of the names its expression uses
/// (declared above it, as the checker reads them).
fn feeds<'a>(statements: &'a [Statement], overrides: &[(String, String)]) -> HashMap<&'a str, BTreeSet<usize>> {
    let mut feeds: HashMap<&str, BTreeSet<usize>> = HashMap::new();
    for s in statements {
        let (name, value) = match s {
            Statement::Param { name, value } => (name, value),
            Statement::Definition { name, value, .. } => (name, value),
            _ => continue,
        };
        let from = match overrides.iter().rposition(|(k, _)| *k == name.name) {
            Some(k) if matches!(s, Statement::Param { .. }) => BTreeSet::from([k]),
            _ => {
                let mut used = Vec::new();
                expr_words(value, Span::new(0, usize::MAX), &mut used);
                used.iter().filter_map(|w| feeds.get(w.as_str())).flatten().copied().collect()
            }
        };
        feeds.insert(&name.name, from);
    }
    feeds
}

/// The words of `s` inside `at`; when `at` is a field's key or a block's
/// head (no word inside), the words of that field or of the param's value.
fn statement_words(s: &Statement, at: Span, out: &mut Vec<String>) {
    match s {
        Statement::Param { name, value } | Statement::Definition { name, value, .. } => {
            if within(name.span, at) {
                expr_words(value, Span::new(0, usize::MAX), out);
            } else {
                expr_words(value, at, out);
            }
        }
        Statement::Gravity { values, .. } | Statement::StaticSetting { values, .. } => {
            values.iter().for_each(|v| expr_words(v, at, out));
        }
        Statement::Fix { .. } => {}
        Statement::Block(b) => block_words(b, at, out),
    }
}

fn block_words(b: &Block, at: Span, out: &mut Vec<String>) {
    for f in &b.fields {
        let before = out.len();
        f.values.iter().for_each(|v| expr_words(v, at, out));
        if out.len() == before && within(f.key.span, at) {
            f.values.iter().for_each(|v| expr_words(v, Span::new(0, usize::MAX), out));
        }
    }
    b.nested.iter().for_each(|n| block_words(n, at, out));
}

/// The words (names) of `e` whose place lies inside `at`.
fn expr_words(e: &Expr, at: Span, out: &mut Vec<String>) {
    match e {
        Expr::Word { name, span } => {
            if within(*span, at) {
                out.push(name.clone());
            }
        }
        Expr::Call { args: items, .. } | Expr::Tuple { items, .. } => items.iter().for_each(|a| expr_words(a, at, out)),
        Expr::Neg { inner, .. } => expr_words(inner, at, out),
        Expr::Binary { lhs, rhs, .. } => {
            expr_words(lhs, at, out);
            expr_words(rhs, at, out);
        }
        Expr::Number { .. } | Expr::Str { .. } => {}
    }
}

/// `inner` lies inside `outer`, or is the place itself (a caret under one
/// word).
fn within(inner: Span, outer: Span) -> bool {
    outer.start <= inner.start && inner.end <= outer.end.max(outer.start + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str =
        "param w = 10 m\nparam kind = viscous\nparam wide = 2 * w\npack p { box = (0, 0, wide, 1) }\nboundary right { kind = kind }\n";

    fn notes(d: &Diag) -> Vec<String> {
        d.command_line.iter().flat_map(|c| c.iter()).map(|p| p.arg.clone()).collect()
    }

    fn place(text: &str, what: &str) -> Span {
        let start = SCENE.find(what).unwrap_or_else(|| panic!("{what} in {text}"));
        Span::new(start, start + what.len())
    }

    #[test]
    fn a_set_reaching_the_place_through_a_param_is_named() {
        let sets = [("w".to_string(), "-5".to_string())];
        let d = trace(Diag::at(place(SCENE, "(0, 0, wide, 1)"), "bad box"), SCENE, &sets);
        assert_eq!(notes(&d), ["--set w=-5"]);
        let d = trace(Diag::at(place(SCENE, "kind }"), "bad kind"), SCENE, &sets);
        assert!(notes(&d).is_empty(), "{:?}", notes(&d));
    }

    #[test]
    fn a_word_set_on_the_command_line_is_named_at_its_use() {
        let sets = [("kind".to_string(), "typo".to_string()), ("w".to_string(), "1".to_string())];
        let at = SCENE.rfind("kind }").map(|s| Span::new(s, s + 4)).unwrap_or_default();
        let d = trace(Diag::at(at, "bad kind"), SCENE, &sets);
        assert_eq!(notes(&d), ["--set kind=typo"]);
        let text = d.render("s.dem", SCENE);
        assert!(text.contains("note: command line: `kind` is set here"), "{text}");
    }
}

//! AST to checked [`Scene`]: names resolved, units and ranges checked.

use std::path::Path;

use super::ast::Statement;
use super::kinds::Kinds;
use super::limits::MAX_SCENE_BYTES;
use super::parser::{parse_expression, parse_scene};
use super::units::Dim;
use super::value::{eval, DimState, Env, Value, ValueKind};
use crate::diag::{Diag, Span, OVERRIDE_SPAN};
use crate::io::files::{self, ReadAccess};
use crate::scene::*;

mod blocks;
mod checkpoint;
mod damping;
mod pack;
mod region;
mod rest;
mod snapshot;
mod strength;
mod wave;

/// `--set NAME=VALUE` overrides, in command-line order.
pub type Overrides = [(String, String)];

pub fn parse_override(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() && !v.trim().is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => Err(format!("--set expects NAME=VALUE, got `{text}`")),
    }
}

/// Reads and checks a scene file given by the user: any file they can read.
pub fn load(path: &Path, overrides: &Overrides, kinds: &'static Kinds) -> Result<Scene, (Diag, String)> {
    load_with(path, overrides, &ReadAccess::anywhere(), kinds)
}

/// Reads and checks a scene file, reading it and every file it names
/// (tables, callback scripts) through `access`.
pub fn load_with(path: &Path, overrides: &Overrides, access: &ReadAccess, kinds: &'static Kinds) -> Result<Scene, (Diag, String)> {
    let bytes = access.read(path, MAX_SCENE_BYTES).map_err(|e| (Diag::bare(format!("cannot read the scene file: {e}")), String::new()))?;
    let text = files::utf8(bytes).map_err(|e| {
        let d = Diag::at(Span::new(e.offset, e.offset + 1), format!("byte 0x{:02X} is not UTF-8 text; a scene file must be UTF-8", e.byte))
            .with_help("save the file as UTF-8 (plain ASCII is UTF-8 too)");
        (d, e.lossy)
    })?;
    // A byte-order mark (some editors write one) is not part of the scene.
    let text = match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    };
    check_with(&path.to_string_lossy(), &text, overrides, access, kinds).map_err(|d| (d, text))
}

/// Checks a scene's text (named `path` in messages); `kinds` are the
/// boundary kinds it may name (`demwave::boundary::KINDS`).
pub fn check(path: &str, text: &str, overrides: &Overrides, kinds: &'static Kinds) -> Result<Scene, Diag> {
    check_with(path, text, overrides, &ReadAccess::anywhere(), kinds)
}

fn check_with(path: &str, text: &str, overrides: &Overrides, access: &ReadAccess, kinds: &'static Kinds) -> Result<Scene, Diag> {
    let statements = parse_scene(text)?;
    let dir = Path::new(path).parent().map(|p| p.to_path_buf()).unwrap_or_default();
    let mut c = Checker {
        env: Env::default(),
        dir,
        scene_path: path.to_string(),
        access: access.clone(),
        text: text.to_string(),
        param_units: Vec::new(),
        kinds,
    };
    let explain = |d: Diag| super::provenance::trace(d.place_overrides(overrides), text, overrides);
    let params = c.params(&statements, overrides).map_err(explain)?;
    let mut scene = c.rest(&statements, params, text).map_err(explain)?;
    scene.overrides = overrides.to_vec();
    Ok(scene)
}

struct Checker {
    env: Env,
    dir: std::path::PathBuf,
    scene_path: String,
    /// What the scene's own file references (tables, scripts) may read.
    access: ReadAccess,
    /// The scene's text, for messages that point at a second place.
    text: String,
    /// Each param's SI unit, in declaration order (empty: a pure number or text).
    param_units: Vec<String>,
    /// The boundary kinds a scene may name.
    kinds: &'static Kinds,
}

/// Lets each boundary's kind extend the packs that reach its side (an
/// absorbing layer's disks outside it). Every side's edge is taken before
/// any pack moves: the layers meet the region of interest, not each
/// other's layers.
fn extend_packs(packs: &mut [Pack], boundaries: &mut [Boundary]) -> Result<(), Diag> {
    let edges: Vec<f64> = boundaries.iter().map(|b| side_edge(packs, b.side)).collect();
    for (b, edge) in boundaries.iter_mut().zip(edges) {
        b.kind.extend_packs(b.side, edge, packs, b.span)?;
    }
    Ok(())
}

/// An unknown param that the scene declares further down: says so, and
/// where (a param's value can use only the params above it).
fn declared_below(d: Diag, below: &[Statement]) -> Diag {
    let Some(span) = d.span else { return d };
    let later = below.iter().find_map(|s| match s {
        Statement::Param { name, .. } if d.message == crate::lang::value::unknown_param(&name.name) => Some(name),
        _ => None,
    });
    let Some(name) = later else { return d };
    let mut out =
        Diag::at(span, format!("param `{}` is declared further down; a param's value can use only the params above it", name.name))
            .with_cause(name.span, "declared here")
            .with_help(format!("move `param {}` above this line", name.name));
    out.command_line = d.command_line;
    out
}

impl Checker {
    fn params(&mut self, statements: &[Statement], overrides: &Overrides) -> Result<Vec<(String, ParamValue)>, Diag> {
        let declared: Vec<&str> = statements
            .iter()
            .filter_map(|s| match s {
                Statement::Param { name, .. } => Some(name.name.as_str()),
                _ => None,
            })
            .collect();
        for (k, v) in overrides {
            if !declared.contains(&k.as_str()) {
                return Err(Diag::on_argument(format!("--set {k}={v}"), 6, k.len(), format!("--set {k}: the scene has no param `{k}`"))
                    .suggest(k, declared.iter().copied())
                    .or_help(format!("params of this scene: {}", declared.join(", "))));
            }
        }
        let mut out = Vec::new();
        for (at, s) in statements.iter().enumerate() {
            let Statement::Param { name, value } = s else {
                continue;
            };
            if self.env.values.contains_key(&name.name) {
                return Err(rest::duplicate("param", &name.name, name.span));
            }
            let mut v = eval(value, &self.env).map_err(|d| declared_below(d, &statements[at + 1..]))?;
            if let ValueKind::Word(w) = &v.kind {
                v.kind = ValueKind::Str(w.clone());
            }
            match overrides.iter().rposition(|(k, _)| *k == name.name) {
                Some(k) => {
                    v = self.apply_override(&name.name, &v, &overrides[k].1)?;
                    // A unit given on the command line is where a mismatch at a use comes from.
                    if let ValueKind::Num(q) = &mut v.kind {
                        if matches!(q.dim, DimState::Known(d) if d != Dim::NONE) {
                            q.origins = crate::lang::value::Origins::of(Span::new(OVERRIDE_SPAN + k, OVERRIDE_SPAN + k));
                        }
                    }
                }
                // A unit written here is where a mismatch at a use comes from.
                None => {
                    if let ValueKind::Num(q) = &mut v.kind {
                        if matches!(q.dim, DimState::Known(d) if d != Dim::NONE) {
                            q.origins = crate::lang::value::Origins::of(v.span);
                        }
                    }
                }
            }
            self.param_units.push(match &v.kind {
                ValueKind::Num(q) => match q.dim {
                    DimState::Known(d) => d.si_unit(),
                    _ => String::new(),
                },
                _ => String::new(),
            });
            let pv = match &v.kind {
                ValueKind::Num(q) => ParamValue::Number(q.v),
                ValueKind::Str(s) => ParamValue::Text(s.clone()),
                _ => return Err(Diag::at(v.span, format!("param `{}` must be a number or a word", name.name))),
            };
            out.push((name.name.clone(), pv));
            self.env.insert(&name.name, v);
        }
        Ok(out)
    }

    fn apply_override(&self, name: &str, default: &Value, text: &str) -> Result<Value, Diag> {
        let err = |m: String| Diag::in_override(name, text, format!("--set {name}={text}: {m}"));
        // A text param takes text that is no expression as it is (a file
        // name: `--set record_file=../records/rec.AT2`).
        let expr = match (parse_expression(text), &default.kind) {
            (Err(_), ValueKind::Str(_)) => {
                return Ok(Value { kind: ValueKind::Str(text.to_string()), span: default.span, word: None });
            }
            (parsed, _) => parsed.map_err(err)?,
        };
        let mut v = eval(&expr, &self.env).map_err(|d| err(d.message))?;
        v.span = default.span;
        match (&default.kind, &mut v.kind) {
            (ValueKind::Num(d), ValueKind::Num(q)) => {
                if let (DimState::Known(dd), DimState::Known(qd)) = (d.dim, q.dim) {
                    if dd != qd {
                        return Err(err(format!("unit mismatch: the param is a {}, the value a {}", dd.name(), qd.name())));
                    }
                }
                if q.dim == DimState::Scalar {
                    q.dim = d.dim;
                }
            }
            (ValueKind::Str(_), ValueKind::Word(w)) => v.kind = ValueKind::Str(w.clone()),
            (ValueKind::Str(_), ValueKind::Str(_)) => {}
            // A param that is `none` until set (an optional strength) takes
            // a number as a number, its unit kept.
            (ValueKind::Str(s), ValueKind::Num(_)) if s == "none" => {}
            (ValueKind::Str(_), ValueKind::Num(q)) => v.kind = ValueKind::Str(format!("{}", q.v)),
            // `none` in place of a number: a strength switched off (it
            // is refused, at the use, where a number is needed).
            (ValueKind::Num(_), ValueKind::Word(w)) if w == "none" => v.kind = ValueKind::Str(w.clone()),
            (ValueKind::Num(_), _) => return Err(err("this param takes a number".into())),
            _ => {}
        }
        Ok(v)
    }
}

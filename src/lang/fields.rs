//! Reading a block's fields by name, with units checked and unknown or
//! unused fields reported.

use super::ast::{Block, Field};
use super::units::Dim;
use super::value::{eval, DimState, Env, Value, ValueKind};
use crate::diag::{closest, Diag, Span, OVERRIDE_SPAN};

/// Converts a value to a number of the given dimension (SI).
pub fn number(v: &Value, dim: Dim, what: &str) -> Result<f64, Diag> {
    match &v.kind {
        ValueKind::Num(q) => {
            if let DimState::Known(d) = q.dim {
                if d != dim {
                    let mut e = Diag::at(v.span, format!("unit mismatch: {what} is a {}, but this is a {}", dim.name(), d.name()));
                    for o in q.origins.spans() {
                        let from = if o.start >= OVERRIDE_SPAN { "this --set value" } else { "this declaration" };
                        e = e.with_cause(o, format!("its unit comes from {from}"));
                    }
                    return Err(e);
                }
            }
            if !q.v.is_finite() {
                return Err(Diag::at(v.span, format!("{what} must be a finite number")));
            }
            Ok(q.v)
        }
        ValueKind::Word(w) => Err(Diag::at(v.span, format!("unknown param `{w}` (expected a number for {what})"))),
        _ => Err(Diag::at(v.span, format!("expected a number for {what}"))),
    }
}

/// A keyword from `allowed`: a bare word is taken literally when it is one
/// of them, otherwise a text param holding one is accepted.
pub fn keyword(v: &Value, allowed: &[&str], what: &str) -> Result<String, Diag> {
    if let Some(w) = &v.word {
        if allowed.contains(&w.as_str()) {
            return Ok(w.clone());
        }
    }
    let got = match &v.kind {
        ValueKind::Word(w) | ValueKind::Str(w) => w.clone(),
        _ => return Err(Diag::at(v.span, format!("expected one of {} for {what}", allowed.join(", ")))),
    };
    if allowed.contains(&got.as_str()) {
        Ok(got)
    } else {
        Err(Diag::at(v.span, format!("`{got}` is not a valid {what}; expected one of {}", allowed.join(", ")))
            .suggest(&got, allowed.iter().copied()))
    }
}

/// A name of something declared elsewhere (a group, a wave, a material).
pub fn reference(v: &Value, what: &str) -> Result<(String, Span), Diag> {
    if let Some(w) = &v.word {
        return Ok((w.clone(), v.span));
    }
    match &v.kind {
        ValueKind::Str(s) => Ok((s.clone(), v.span)),
        _ => Err(Diag::at(v.span, format!("expected the name of a {what}"))),
    }
}

pub fn tuple<'a>(v: &'a Value, n: usize, what: &str) -> Result<&'a [Value], Diag> {
    match &v.kind {
        ValueKind::Tuple(items) if items.len() == n => Ok(items),
        _ => Err(Diag::at(v.span, format!("expected {what} as a tuple of {n} values, e.g. ({})", vec!["..."; n].join(", ")))),
    }
}

pub fn numbers(v: &Value, n: usize, dim: Dim, what: &str) -> Result<Vec<f64>, Diag> {
    tuple(v, n, what)?.iter().map(|x| number(x, dim, what)).collect()
}

/// The fields of one block, consumed by name.
pub struct Fields<'a> {
    block_desc: String,
    fields: Vec<(&'a Field, bool)>,
    env: &'a Env,
    pub span: Span,
}

impl<'a> Fields<'a> {
    pub fn new(block: &'a Block, env: &'a Env, desc: impl Into<String>) -> Result<Self, Diag> {
        let mut seen: Vec<&str> = Vec::new();
        for f in &block.fields {
            if seen.contains(&f.key.name.as_str()) {
                return Err(Diag::at(f.key.span, format!("`{}` is given twice in this block", f.key.name)));
            }
            seen.push(&f.key.name);
        }
        Ok(Fields { block_desc: desc.into(), fields: block.fields.iter().map(|f| (f, false)).collect(), env, span: block.span })
    }

    fn take(&mut self, key: &str) -> Option<&'a Field> {
        for (f, used) in self.fields.iter_mut() {
            if f.key.name == key {
                *used = true;
                return Some(f);
            }
        }
        None
    }

    /// The bare word a field is written as, without consuming it.
    pub fn peek_word(&self, key: &str) -> Option<String> {
        self.fields.iter().find(|(f, _)| f.key.name == key).and_then(|(f, _)| match f.values.as_slice() {
            [super::ast::Expr::Word { name, .. }] => Some(name.clone()),
            _ => None,
        })
    }

    pub fn has(&self, key: &str) -> bool {
        self.fields.iter().any(|(f, _)| f.key.name == key)
    }

    /// All values of a field (a comma list), evaluated.
    pub fn list(&mut self, key: &str) -> Result<Option<Vec<Value>>, Diag> {
        let env = self.env;
        match self.take(key) {
            None => Ok(None),
            Some(f) => Ok(Some(f.values.iter().map(|e| eval(e, env)).collect::<Result<_, _>>()?)),
        }
    }

    pub fn value(&mut self, key: &str) -> Result<Option<Value>, Diag> {
        let env = self.env;
        match self.take(key) {
            None => Ok(None),
            Some(f) => {
                if f.values.len() != 1 {
                    return Err(Diag::at(f.span, format!("`{key}` takes one value, got {}", f.values.len())));
                }
                Ok(Some(eval(&f.values[0], env)?))
            }
        }
    }

    pub fn required(&mut self, key: &str) -> Result<Value, Diag> {
        match self.value(key)? {
            Some(v) => Ok(v),
            None => Err(self.missing(key)),
        }
    }

    /// The error for a required field that is not there: a field nobody
    /// asked for whose name is close to `key` is reported as the misspelling
    /// it most likely is.
    pub fn missing(&self, key: &str) -> Diag {
        for (f, used) in &self.fields {
            if !used && closest(&f.key.name, [key]).is_some() {
                return Diag::at(f.key.span, format!("unknown field `{}` in {}", f.key.name, self.block_desc))
                    .with_help(format!("did you mean `{key}`?"));
            }
        }
        Diag::at(self.span, format!("{} is missing the required field `{key}`", self.block_desc))
    }

    pub fn num(&mut self, key: &str, dim: Dim) -> Result<Option<(f64, Span)>, Diag> {
        match self.value(key)? {
            None => Ok(None),
            Some(v) => Ok(Some((number(&v, dim, &format!("`{key}`"))?, v.span))),
        }
    }

    pub fn num_or(&mut self, key: &str, dim: Dim, default: f64) -> Result<f64, Diag> {
        Ok(self.num(key, dim)?.map(|x| x.0).unwrap_or(default))
    }

    pub fn req_num(&mut self, key: &str, dim: Dim) -> Result<(f64, Span), Diag> {
        let v = self.required(key)?;
        Ok((number(&v, dim, &format!("`{key}`"))?, v.span))
    }

    /// A number that must be positive (or non-negative when `zero_ok`).
    pub fn positive(&mut self, key: &str, dim: Dim, default: Option<f64>, zero_ok: bool) -> Result<f64, Diag> {
        let (v, span) = match (self.num(key, dim)?, default) {
            (Some(x), _) => x,
            (None, Some(d)) => return Ok(d),
            (None, None) => self.req_num(key, dim)?,
        };
        if v < 0.0 || (!zero_ok && v == 0.0) {
            let need = if zero_ok { "zero or positive" } else { "positive" };
            return Err(Diag::at(span, format!("`{key}` must be {need}, got {}", crate::diag::num(v))));
        }
        Ok(v)
    }

    pub fn boolean(&mut self, key: &str, default: bool) -> Result<bool, Diag> {
        match self.value(key)? {
            None => Ok(default),
            Some(v) => Ok(keyword(&v, &["true", "false", "yes", "no"], &format!("`{key}`"))?.starts_with(['t', 'y'])),
        }
    }

    /// Reports the first field nobody asked for, with the nearest known name.
    pub fn finish(self, known: &[&str]) -> Result<(), Diag> {
        for (f, used) in &self.fields {
            if !used {
                return Err(Diag::at(f.key.span, format!("unknown field `{}` in {}", f.key.name, self.block_desc))
                    .suggest(&f.key.name, known.iter().copied())
                    .or_help(format!("fields of {}: {}", self.block_desc, known.join(", "))));
            }
        }
        Ok(())
    }
}

impl Diag {
    pub fn or_help(self, help: String) -> Self {
        if self.help.is_some() {
            self
        } else {
            self.with_help(help)
        }
    }
}

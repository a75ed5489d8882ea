//! Evaluated values: numbers with dimension state, strings, words, tuples and
//! calls kept for the checker to interpret.

use std::collections::HashMap;

use super::ast::Expr;
use super::units::Dim;
use crate::diag::{Diag, Span};

/// How much is known of a number's dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DimState {
    /// A unit was written somewhere in the expression that made it.
    Known(Dim),
    /// A bare literal: a pure scalar in products, SI in any field.
    Scalar,
    /// Derived from a unit-less param: SI, unchecked.
    Unknown,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    pub v: f64,
    pub dim: DimState,
    /// The param declarations whose units made this number's dimension
    /// (up to three): a unit mismatch names them as well as the use.
    pub origins: Origins,
}

/// Declarations (their spans) a number's unit comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Origins(pub [Option<Span>; 3]);

impl Origins {
    pub fn of(span: Span) -> Self {
        Origins([Some(span), None, None])
    }
    /// Both sets, each declaration once, the first three.
    pub fn merge(self, other: Origins) -> Origins {
        let mut out = self.0;
        for o in other.0.into_iter().flatten() {
            if out.contains(&Some(o)) {
                continue;
            }
            if let Some(slot) = out.iter_mut().find(|s| s.is_none()) {
                *slot = Some(o);
            }
        }
        Origins(out)
    }
    pub fn spans(&self) -> impl Iterator<Item = Span> + '_ {
        self.0.iter().flatten().copied()
    }
}

#[derive(Clone, Debug)]
pub enum ValueKind {
    Num(Quantity),
    Str(String),
    /// A bare word that is not a param: a keyword such as `left` or `viscous`.
    Word(String),
    Tuple(Vec<Value>),
    Call(String, Vec<Value>),
}

#[derive(Clone, Debug)]
pub struct Value {
    pub kind: ValueKind,
    pub span: Span,
    /// The bare word this value was written as, if it was one: a keyword
    /// field takes `left` literally even when a param is called `left`.
    pub word: Option<String>,
}

/// Param values by name, in declaration order.
#[derive(Default, Clone, Debug)]
pub struct Env {
    pub values: HashMap<String, Value>,
    pub order: Vec<String>,
}

impl Env {
    pub fn insert(&mut self, name: &str, v: Value) {
        if self.values.insert(name.to_string(), v).is_none() {
            self.order.push(name.to_string());
        }
    }
}

/// Functions evaluated right away; any other call is kept for the checker.
const MATH: &[&str] = &["sqrt", "abs", "min", "max", "sin", "cos", "exp", "ln", "round"];

pub fn eval(e: &Expr, env: &Env) -> Result<Value, Diag> {
    let span = e.span();
    let kind = match e {
        Expr::Number { value, dim, .. } => {
            if !value.is_finite() {
                return Err(Diag::at(span, "number is not finite"));
            }
            ValueKind::Num(Quantity { v: *value, dim: dim.map(DimState::Known).unwrap_or(DimState::Scalar), origins: Origins::default() })
        }
        Expr::Str { text, .. } => ValueKind::Str(text.clone()),
        Expr::Word { name, .. } => match env.values.get(name) {
            Some(v) => v.kind.clone(),
            None if name == "pi" => {
                ValueKind::Num(Quantity { v: std::f64::consts::PI, dim: DimState::Scalar, origins: Origins::default() })
            }
            None if matches!(name.to_lowercase().as_str(), "inf" | "infinity" | "nan") => {
                return Err(Diag::at(span, format!("`{name}`: NaN and infinity are not allowed; write a large finite number")));
            }
            None => ValueKind::Word(name.clone()),
        },
        Expr::Tuple { items, .. } => ValueKind::Tuple(items.iter().map(|i| eval(i, env)).collect::<Result<_, _>>()?),
        Expr::Neg { inner, .. } => {
            let q = eval_num(inner, env)?;
            ValueKind::Num(Quantity { v: -q.v, dim: q.dim, origins: q.origins })
        }
        Expr::Binary { op, lhs, rhs, .. } => {
            let a = eval_num(lhs, env)?;
            let b = eval_num(rhs, env)?;
            ValueKind::Num(binary(*op, a, b, span)?)
        }
        Expr::Call { name, args, .. } if name == "if" => return choose(args, env, span),
        Expr::Call { name, args, .. } => {
            if MATH.contains(&name.as_str()) {
                let qs: Vec<Quantity> = args.iter().map(|a| eval_num(a, env)).collect::<Result<_, _>>()?;
                ValueKind::Num(math(name, &qs, span)?)
            } else {
                ValueKind::Call(name.clone(), args.iter().map(|a| eval(a, env)).collect::<Result<_, _>>()?)
            }
        }
    };
    if let ValueKind::Num(q) = &kind {
        if !q.v.is_finite() && !matches!(e, Expr::Word { .. }) {
            return Err(Diag::at(span, "this expression is not a finite number (NaN or infinity)"));
        }
    }
    let word = match e {
        Expr::Word { name, .. } => Some(name.clone()),
        _ => None,
    };
    Ok(Value { kind, span, word })
}

/// `if(condition, a, b)`: `a` when the condition is `true` or `yes` (a
/// word, or a text param holding one) or a non-zero number, `b` when it is
/// `false`, `no` or zero; only the branch taken is evaluated, and it keeps
/// its own form (a bare word stays one for a keyword field).
fn choose(args: &[Expr], env: &Env, span: Span) -> Result<Value, Diag> {
    let [condition, a, b] = args else {
        return Err(Diag::at(span, format!("`if` takes 3 arguments (condition, then, else), got {}", args.len())));
    };
    let c = eval(condition, env)?;
    let taken = match &c.kind {
        ValueKind::Word(w) | ValueKind::Str(w) => match w.as_str() {
            "true" | "yes" => true,
            "false" | "no" => false,
            // A text param given a number on the command line (`--set flag=1`).
            _ => match w.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => v != 0.0,
                _ => return Err(Diag::at(c.span, format!("the condition of `if` is `{w}`: expected true, false, yes, no or a number"))),
            },
        },
        ValueKind::Num(q) => q.v != 0.0,
        _ => return Err(Diag::at(c.span, "the condition of `if` must be true, false, yes, no or a number")),
    };
    eval(if taken { a } else { b }, env)
}

/// The message for a word that names no param (yet).
pub fn unknown_param(word: &str) -> String {
    format!("unknown param `{word}`")
}

pub fn eval_num(e: &Expr, env: &Env) -> Result<Quantity, Diag> {
    let v = eval(e, env)?;
    match v.kind {
        ValueKind::Num(q) => Ok(q),
        ValueKind::Word(w) => Err(Diag::at(v.span, unknown_param(&w)).suggest(&w, env.order.iter().map(|s| s.as_str()))),
        _ => Err(Diag::at(v.span, "expected a number here")),
    }
}

fn combine(a: DimState, b: DimState, f: impl Fn(Dim, Dim) -> Dim) -> DimState {
    use DimState::*;
    match (a, b) {
        (Unknown, _) | (_, Unknown) => Unknown,
        (Known(x), Known(y)) => Known(f(x, y)),
        (Known(x), Scalar) => Known(f(x, Dim::NONE)),
        (Scalar, Known(y)) => Known(f(Dim::NONE, y)),
        (Scalar, Scalar) => Scalar,
    }
}

fn binary(op: char, a: Quantity, b: Quantity, span: Span) -> Result<Quantity, Diag> {
    use DimState::*;
    let dim = match op {
        '+' | '-' => match (a.dim, b.dim) {
            (Known(x), Known(y)) if x != y => {
                return Err(Diag::at(span, format!("cannot add {} and {}", x.name(), y.name())));
            }
            (Known(x), _) | (_, Known(x)) => Known(x),
            (Unknown, _) | (_, Unknown) => Unknown,
            _ => Scalar,
        },
        '*' => combine(a.dim, b.dim, Dim::times),
        '/' => combine(a.dim, b.dim, Dim::over),
        '^' => {
            if let Known(d) = b.dim {
                if d != Dim::NONE {
                    return Err(Diag::at(span, "an exponent must be dimensionless"));
                }
            }
            match a.dim {
                Known(d) if d != Dim::NONE => {
                    if b.v.fract() == 0.0 && b.v.abs() < 10.0 {
                        Known(d.pow(b.v as i8))
                    } else if (b.v * 2.0).fract() == 0.0 {
                        match d.pow((b.v * 2.0) as i8).sqrt() {
                            Some(h) => Known(h),
                            None => Unknown,
                        }
                    } else {
                        return Err(Diag::at(span, "a quantity with a unit can only be raised to a whole or half power"));
                    }
                }
                s => s,
            }
        }
        _ => unreachable!(),
    };
    let v = match op {
        '+' => a.v + b.v,
        '-' => a.v - b.v,
        '*' => a.v * b.v,
        '/' => {
            if b.v == 0.0 {
                return Err(Diag::at(span, "division by zero"));
            }
            a.v / b.v
        }
        _ => a.v.powf(b.v),
    };
    Ok(Quantity { v, dim, origins: a.origins.merge(b.origins) })
}

fn math(name: &str, a: &[Quantity], span: Span) -> Result<Quantity, Diag> {
    let want = if matches!(name, "min" | "max") { 2 } else { 1 };
    if a.len() != want {
        return Err(Diag::at(span, format!("`{name}` takes {want} argument(s), got {}", a.len())));
    }
    let x = a[0];
    let dimless = |q: Quantity| -> Result<(), Diag> {
        match q.dim {
            DimState::Known(d) if d != Dim::NONE => {
                Err(Diag::at(span, format!("`{name}` needs a dimensionless argument, got {}", d.name())))
            }
            _ => Ok(()),
        }
    };
    Ok(match name {
        "sqrt" => {
            if x.v < 0.0 {
                return Err(Diag::at(span, "square root of a negative number"));
            }
            let dim = match x.dim {
                DimState::Known(d) => d.sqrt().map(DimState::Known).unwrap_or(DimState::Unknown),
                s => s,
            };
            Quantity { v: x.v.sqrt(), dim, origins: x.origins }
        }
        "abs" => Quantity { v: x.v.abs(), dim: x.dim, origins: x.origins },
        "min" | "max" => {
            let y = a[1];
            let dim = binary('+', x, y, span)?.dim;
            Quantity { v: if name == "min" { x.v.min(y.v) } else { x.v.max(y.v) }, dim, origins: x.origins.merge(y.origins) }
        }
        _ => {
            dimless(x)?;
            let v = match name {
                "sin" => x.v.sin(),
                "cos" => x.v.cos(),
                "exp" => x.v.exp(),
                "round" => x.v.round(),
                _ => {
                    if x.v <= 0.0 {
                        return Err(Diag::at(span, "logarithm of a non-positive number"));
                    }
                    x.v.ln()
                }
            };
            Quantity { v, dim: DimState::Scalar, origins: Origins::default() }
        }
    })
}

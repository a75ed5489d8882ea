//! The scene file as written, before any meaning is checked.

use crate::diag::Span;

#[derive(Clone, Debug)]
pub enum Expr {
    /// A number in SI, with the written unit's dimension if a unit was given.
    Number {
        value: f64,
        dim: Option<super::units::Dim>,
        span: Span,
    },
    Str {
        text: String,
        span: Span,
    },
    Word {
        name: String,
        span: Span,
    },
    Call {
        name: String,
        args: Vec<Expr>,
        span: Span,
    },
    Tuple {
        items: Vec<Expr>,
        span: Span,
    },
    Neg {
        inner: Box<Expr>,
        span: Span,
    },
    Binary {
        op: char,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
        span: Span,
    },
}

impl Expr {
    pub fn span(&self) -> Span {
        match self {
            Expr::Number { span, .. }
            | Expr::Str { span, .. }
            | Expr::Word { span, .. }
            | Expr::Call { span, .. }
            | Expr::Tuple { span, .. }
            | Expr::Neg { span, .. }
            | Expr::Binary { span, .. } => *span,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Field {
    pub key: Ident,
    pub values: Vec<Expr>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Block {
    pub kind: Ident,
    pub name: Option<Ident>,
    pub fields: Vec<Field>,
    pub nested: Vec<Block>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum Statement {
    Param {
        name: Ident,
        value: Expr,
    },
    Definition {
        kind: Ident,
        name: Ident,
        value: Expr,
    },
    Fix {
        group: Ident,
        dofs: Vec<Ident>,
        span: Span,
    },
    Gravity {
        values: Vec<Expr>,
        span: Span,
    },
    /// `static = VALUE` (only `none`: gravity without a static stage, on purpose).
    StaticSetting {
        values: Vec<Expr>,
        span: Span,
    },
    Block(Block),
}

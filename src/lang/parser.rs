//! pest grammar (`grammar/dem.pest`) to AST, with pest's errors turned into
//! our diagnostics.

use pest::error::ErrorVariant;
use pest::iterators::Pair;
use pest::Parser;

use super::ast::*;
use super::limits::{MAX_EXPRESSION_DEPTH, MAX_PAREN_DEPTH};
use super::units;
use crate::diag::{Diag, Span};

#[derive(pest_derive::Parser)]
#[grammar = "grammar/dem.pest"]
struct DemParser;

pub const TOP_KEYWORDS: &[&str] =
    &["param", "material", "pack", "group", "wave", "fix", "boundary", "monitor", "run", "static", "drive", "load", "gravity", "callback"];

pub fn parse_scene(text: &str) -> Result<Vec<Statement>, Diag> {
    if text.trim().is_empty() {
        return Err(Diag::bare("the scene file is empty").with_help("a scene needs at least a material, a pack and a run block"));
    }
    check_nesting(text)?;
    let mut pairs = DemParser::parse(Rule::scene, text).map_err(|e| pest_error(text, e))?;
    let scene = pairs.next().expect("scene rule");
    let mut out = Vec::new();
    for p in scene.into_inner() {
        if p.as_rule() == Rule::EOI {
            continue;
        }
        out.push(statement(p)?);
    }
    if out.is_empty() {
        return Err(Diag::bare("the scene file holds only comments").with_help("a scene needs at least a material, a pack and a run block"));
    }
    Ok(out)
}

/// Parses a lone expression, as given to `--set NAME=EXPR`.
pub fn parse_expression(text: &str) -> Result<Expr, String> {
    check_nesting(text).map_err(|d| format!("cannot read `{}`: {}", shorten(text), d.message))?;
    let mut pairs =
        DemParser::parse(Rule::expression, text).map_err(|e| format!("cannot read `{}`: {}", shorten(text), e.variant.message()))?;
    let p = pairs.next().expect("expression");
    if p.as_span().end() != text.trim_end().len() {
        return Err(format!("cannot read `{}` as a value", shorten(text)));
    }
    expression(p).map_err(|d| d.message)
}

fn span(p: &Pair<Rule>) -> Span {
    Span::new(p.as_span().start(), p.as_span().end())
}

fn ident(p: Pair<Rule>) -> Ident {
    Ident { name: p.as_str().to_string(), span: span(&p) }
}

fn statement(p: Pair<Rule>) -> Result<Statement, Diag> {
    let sp = span(&p);
    let rule = p.as_rule();
    let mut it = p.into_inner();
    Ok(match rule {
        Rule::param => {
            it.next();
            let name = ident(it.next().unwrap());
            Statement::Param { name, value: expression(it.next().unwrap())? }
        }
        Rule::definition => {
            let kind = ident(it.next().unwrap());
            let name = ident(it.next().unwrap());
            Statement::Definition { kind, name, value: expression(it.next().unwrap())? }
        }
        Rule::fix => {
            it.next();
            let group = ident(it.next().unwrap());
            Statement::Fix { group, dofs: it.map(ident).collect(), span: sp }
        }
        Rule::assignment => {
            let key = it.next().unwrap().as_rule();
            let values = value_list(it.next().unwrap())?;
            if key == Rule::kw_static {
                Statement::StaticSetting { values, span: sp }
            } else {
                Statement::Gravity { values, span: sp }
            }
        }
        Rule::block => Statement::Block(block(sp, it)?),
        r => unreachable!("statement rule {r:?}"),
    })
}

fn block(sp: Span, mut it: pest::iterators::Pairs<Rule>) -> Result<Block, Diag> {
    let kind = ident(it.next().unwrap());
    let mut b = Block { kind, name: None, fields: Vec::new(), nested: Vec::new(), span: sp };
    for p in it {
        match p.as_rule() {
            Rule::name => b.name = Some(ident(p)),
            Rule::field => b.fields.push(field(p)?),
            Rule::nested_block => {
                let nsp = span(&p);
                let mut inner = p.into_inner();
                let kind = ident(inner.next().unwrap());
                let mut fields = Vec::new();
                for f in inner {
                    fields.push(field(f)?);
                }
                b.nested.push(Block { kind, name: None, fields, nested: Vec::new(), span: nsp });
            }
            r => unreachable!("block rule {r:?}"),
        }
    }
    Ok(b)
}

fn field(p: Pair<Rule>) -> Result<Field, Diag> {
    let sp = span(&p);
    let mut it = p.into_inner();
    let key = ident(it.next().unwrap());
    Ok(Field { key, values: value_list(it.next().unwrap())?, span: sp })
}

fn value_list(p: Pair<Rule>) -> Result<Vec<Expr>, Diag> {
    p.into_inner().map(expression).collect()
}

fn expression(p: Pair<Rule>) -> Result<Expr, Diag> {
    expression_at_depth(p).map(|(e, _)| e)
}

/// An expression and the depth of its tree, refused past
/// [`MAX_EXPRESSION_DEPTH`] where it grows too deep (the evaluator and the
/// checks recurse once per level).
fn expression_at_depth(p: Pair<Rule>) -> Result<(Expr, usize), Diag> {
    let sp = span(&p);
    let deeper = |depth: usize, at: Span| -> Result<usize, Diag> {
        if depth > MAX_EXPRESSION_DEPTH {
            return Err(Diag::at(at, format!("this expression is nested more than {MAX_EXPRESSION_DEPTH} levels deep"))
                .with_help("each operator, minus sign, call and tuple adds a level; split it with params"));
        }
        Ok(depth)
    };
    match p.as_rule() {
        Rule::expression | Rule::term => {
            let mut it = p.into_inner();
            let (mut lhs, mut depth) = expression_at_depth(it.next().unwrap())?;
            while let Some(op) = it.next() {
                let (rhs, rd) = expression_at_depth(it.next().unwrap())?;
                let op_span = span(&op);
                let op = op.as_str().chars().next().unwrap();
                let s = Span::new(lhs.span().start, rhs.span().end);
                depth = deeper(depth.max(rd) + 1, op_span)?;
                lhs = Expr::Binary { op, lhs: Box::new(lhs), rhs: Box::new(rhs), span: s };
            }
            Ok((lhs, depth))
        }
        Rule::factor => {
            // `a ^ b ^ c` is `a ^ (b ^ c)`: the chain is folded from the right.
            let mut operands = Vec::new();
            let mut ops = Vec::new();
            for q in p.into_inner() {
                if q.as_rule() == Rule::pow_op {
                    ops.push(span(&q));
                } else {
                    operands.push(expression_at_depth(q)?);
                }
            }
            let (mut acc, mut depth) = operands.pop().expect("a factor has an operand");
            while let Some((base, bd)) = operands.pop() {
                let op_span = ops.pop().expect("one operator between two operands");
                depth = deeper(depth.max(bd) + 1, op_span)?;
                let s = if operands.is_empty() { sp } else { Span::new(base.span().start, acc.span().end) };
                acc = Expr::Binary { op: '^', lhs: Box::new(base), rhs: Box::new(acc), span: s };
            }
            Ok((acc, depth))
        }
        Rule::unary => {
            let mut negs = 0;
            let mut atom = None;
            for q in p.into_inner() {
                if q.as_rule() == Rule::neg_op {
                    negs += 1;
                } else {
                    atom = Some(expression_at_depth(q)?);
                }
            }
            let (mut e, depth) = atom.unwrap();
            let depth = deeper(depth + negs, sp)?;
            for _ in 0..negs {
                e = Expr::Neg { inner: Box::new(e), span: sp };
            }
            Ok((e, depth))
        }
        Rule::quantity => {
            let mut it = p.into_inner();
            let num = it.next().unwrap();
            let value: f64 = num.as_str().parse().map_err(|_| Diag::at(sp, format!("`{}` is not a number", num.as_str())))?;
            match it.next() {
                None => Ok((Expr::Number { value, dim: None, span: sp }, 1)),
                Some(u) => {
                    let (scale, dim) = units::parse_unit(u.as_str()).map_err(|m| Diag::at(span(&u), m))?;
                    Ok((Expr::Number { value: value * scale, dim: Some(dim), span: sp }, 1))
                }
            }
        }
        Rule::string => Ok((Expr::Str { text: p.into_inner().next().unwrap().as_str().to_string(), span: sp }, 1)),
        Rule::word => Ok((Expr::Word { name: p.as_str().to_string(), span: sp }, 1)),
        Rule::call => {
            let mut it = p.into_inner();
            let name = it.next().unwrap().as_str().to_string();
            let (args, depth) = items(it)?;
            Ok((Expr::Call { name, args, span: sp }, deeper(depth + 1, sp)?))
        }
        Rule::tuple => {
            let (items, depth) = items(p.into_inner())?;
            if items.len() == 1 {
                // Parentheses for grouping, not a tuple.
                return Ok((items.into_iter().next().unwrap(), depth));
            }
            Ok((Expr::Tuple { items, span: sp }, deeper(depth + 1, sp)?))
        }
        r => unreachable!("expression rule {r:?}"),
    }
}

/// A call's arguments or a tuple's items, and the depth of the deepest.
fn items(pairs: pest::iterators::Pairs<Rule>) -> Result<(Vec<Expr>, usize), Diag> {
    let mut out = Vec::new();
    let mut depth = 0;
    for q in pairs {
        let (e, d) = expression_at_depth(q)?;
        depth = depth.max(d);
        out.push(e);
    }
    Ok((out, depth))
}

/// Refuses parentheses nested deeper than [`MAX_PAREN_DEPTH`] before pest
/// sees them: pest recurses once per level and would overflow the stack
/// long before its own limit. Parentheses in comments and strings do not
/// count.
fn check_nesting(text: &str) -> Result<(), Diag> {
    let mut depth = 0usize;
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match c {
            '#' => {
                while chars.peek().is_some_and(|&(_, c)| c != '\n' && c != '\r') {
                    chars.next();
                }
            }
            '"' => {
                for (_, c) in chars.by_ref() {
                    if c == '"' || c == '\n' || c == '\r' {
                        break;
                    }
                }
            }
            '(' => {
                depth += 1;
                if depth > MAX_PAREN_DEPTH {
                    return Err(Diag::at(Span::new(i, i + 1), format!("parentheses are nested more than {MAX_PAREN_DEPTH} deep here"))
                        .with_help("split the expression with params"));
                }
            }
            ')' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
}

fn rule_word(r: &Rule) -> Option<&'static str> {
    Some(match r {
        Rule::param => "`param`",
        Rule::block | Rule::block_kind => {
            "a block (material, pack, region, wave, boundary, monitor, snapshot, checkpoint, run, static, drive, load, callback)"
        }
        Rule::definition | Rule::definition_kind => "`group` or `wave`",
        Rule::fix | Rule::kw_fix => "`fix`",
        Rule::assignment | Rule::kw_gravity => "`gravity`",
        Rule::kw_static => "`static`",
        Rule::kw_param => "`param`",
        Rule::EOI => "end of file",
        Rule::scene => "a statement",
        Rule::name => "a name",
        Rule::nested_block | Rule::field => "a field",
        Rule::expression | Rule::term | Rule::factor | Rule::unary => "a value",
        Rule::quantity | Rule::number => "a number",
        Rule::unit | Rule::unit_atom | Rule::unit_name => "a unit",
        Rule::string => "a string",
        Rule::dof => "a degree of freedom (x, y, rotation)",
        Rule::value_list => "a value",
        Rule::add_op | Rule::mul_op | Rule::pow_op => "an operator",
        _ => return None,
    })
}

/// Where the parse really stopped and the tokens that would have fitted
/// there. pest's rule-level error points at the start of the rule that
/// failed (`param x 5` fails at `param`), so on an error the scene is parsed
/// again with pest's token tracking on.
fn furthest(text: &str) -> Option<(usize, Vec<String>)> {
    pest::set_error_detail(true);
    let result = DemParser::parse(Rule::scene, text);
    pest::set_error_detail(false);
    let attempts = result.err()?.parse_attempts()?;
    Some((attempts.max_position, attempts.expected_tokens().iter().map(|t| t.to_string()).collect()))
}

fn found_at(text: &str, pos: usize) -> String {
    if pos >= text.len() {
        return "end of file".to_string();
    }
    let shown: String = text[pos..].chars().take_while(|c| !c.is_whitespace()).take(20).collect();
    if shown.is_empty() {
        "end of line".to_string()
    } else {
        format!("`{shown}`")
    }
}

fn pest_error(text: &str, e: pest::error::Error<Rule>) -> Diag {
    let pos = match e.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    };
    let word: String = text[pos..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
    let sp = Span::new(pos, pos + word.len().max(1));
    let before = &text[..pos];
    let line_before = before.rsplit(['\n', '\r']).next().unwrap_or("");
    let at_line_start = line_before.trim().is_empty();
    let is_keyword = TOP_KEYWORDS.contains(&word.as_str());
    let ErrorVariant::ParsingError { positives, .. } = &e.variant else {
        return Diag::at(sp, e.variant.message().to_string());
    };
    let has = |r: Rule| positives.contains(&r);
    // A statement that starts with an unknown word is almost always a misspelt keyword.
    let statement_level = [Rule::scene, Rule::param, Rule::block, Rule::kw_param, Rule::EOI, Rule::block_kind].into_iter().any(has);
    if !word.is_empty() && !is_keyword && statement_level && (at_line_start || before.trim_end().ends_with('}')) {
        return Diag::at(sp, format!("unknown keyword `{word}`"))
            .suggest(&word, TOP_KEYWORDS.iter().copied())
            .or_help(format!("a statement starts with one of: {}", TOP_KEYWORDS.join(", ")));
    }
    // A word right after a number on its line, not starting a field: a unit we do not know.
    let after_number = line_before.trim_end_matches([' ', '\t']).ends_with(|c: char| c.is_ascii_digit() || c == '.');
    let unit: String = text[pos..].chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
    if has(Rule::unit)
        && unit.starts_with(char::is_alphabetic)
        && after_number
        && !text[pos + unit.len()..].trim_start_matches([' ', '\t']).starts_with(['=', '{'])
    {
        return Diag::at(Span::new(pos, pos + unit.len()), format!("unknown unit `{unit}`"))
            .suggest(&unit, units::UNIT_NAMES.iter().copied())
            .or_help(format!("units: {}", units::UNIT_NAMES.join(", ")));
    }
    let in_block = has(Rule::field) || has(Rule::nested_block);
    // A new statement where a block's next field should be: the block is not closed.
    if in_block && is_keyword && at_line_start {
        return Diag::at(sp, format!("expected `}}` to close the block before `{word}`"))
            .with_help(format!("`{word}` starts a new statement, so the block above it is missing its closing `}}`"));
    }
    if text[pos..].starts_with('"') && !text[pos + 1..].lines().next().unwrap_or("").contains('"') {
        return Diag::at(sp, "this string has no closing `\"` on its line");
    }
    let mut words: Vec<String> = Vec::new();
    let (at, tokens) = furthest(text).filter(|(at, _)| *at >= pos).unwrap_or((pos, Vec::new()));
    for t in ["=", "{", "}", ")", ","] {
        if tokens.iter().any(|x| x == t) {
            words.push(format!("`{t}`"));
        }
    }
    if at == pos {
        words.extend(positives.iter().filter_map(rule_word).map(String::from));
    } else {
        // pest's rules stopped earlier; describe the tokens at the furthest point.
        if tokens.iter().any(|x| ["+", "*", "^"].contains(&x.as_str())) {
            words.push("an operator".into());
        }
        if tokens.iter().any(|x| x == "a..z") {
            words.push("a name".into());
        }
    }
    let mut seen = Vec::new();
    words.retain(|w| {
        if seen.contains(w) {
            false
        } else {
            seen.push(w.clone());
            true
        }
    });
    let expected = if words.is_empty() { "something else".to_string() } else { words.join(" or ") };
    let at_word: String = text[at..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
    Diag::at(Span::new(at, at + at_word.len().max(1)), format!("expected {expected}, found {}", found_at(text, at)))
}

/// `text` for a message: the first 60 characters, with `...` if cut.
fn shorten(text: &str) -> String {
    crate::text::shorten(text, 60)
}

//! Diagnostics: `file:line:col: message`, the offending line and a caret.

use std::fmt;

/// A byte range in the scene source.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }
}

/// One error about the user's input. `span` is `None` when the error is not
/// in the file (a `--set` override, a missing file).
#[derive(Clone, Debug)]
pub struct Diag {
    pub span: Option<Span>,
    pub message: String,
    pub help: Option<String>,
    /// The message already names its own file and place (a script error).
    pub external: bool,
}

impl Diag {
    pub fn at(span: Span, message: impl Into<String>) -> Self {
        Diag { span: Some(span), message: message.into(), help: None, external: false }
    }
    pub fn bare(message: impl Into<String>) -> Self {
        Diag { span: None, message: message.into(), help: None, external: false }
    }
    pub fn external(message: String) -> Self {
        Diag { span: None, message, help: None, external: true }
    }
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }
    /// Adds "did you mean `x`?" when a candidate is close to `got`.
    pub fn suggest<'a>(self, got: &str, candidates: impl IntoIterator<Item = &'a str>) -> Self {
        match closest(got, candidates) {
            Some(best) => self.with_help(format!("did you mean `{best}`?")),
            None => self,
        }
    }
    pub fn render(&self, file: &str, text: &str) -> String {
        let mut out = String::new();
        match self.span {
            Some(span) => {
                let (line, col) = line_col(text, span.start);
                out.push_str(&format!("{file}:{line}:{col}: {}\n", self.message));
                let line_text = text.lines().nth(line - 1).unwrap_or("");
                let width = (span.end.saturating_sub(span.start)).max(1);
                let avail = line_text.chars().count().saturating_sub(col - 1).max(1);
                out.push_str(&format!("  {line:>4} | {line_text}\n"));
                out.push_str(&format!("       | {}{}\n", " ".repeat(col - 1), "^".repeat(width.min(avail))));
            }
            None if self.external => out.push_str(&format!("{}\n", self.message)),
            None => out.push_str(&format!("{file}: {}\n", self.message)),
        }
        if let Some(help) = &self.help {
            out.push_str(&format!("  help: {help}\n"));
        }
        out
    }
}

impl fmt::Display for Diag {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let col = text[line_start..offset].chars().count() + 1;
    (line, col)
}

/// The candidate nearest to `got` by edit distance, if it is near enough to
/// be a plausible typo.
pub fn closest<'a>(got: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (got.chars().count() / 3).max(1) + 1;
    candidates
        .into_iter()
        .map(|c| (edit_distance(&got.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn suggests_near_names_only() {
        assert_eq!(closest("radus", ["radius", "lambda"]), Some("radius"));
        assert_eq!(closest("zzzzzz", ["radius", "lambda"]), None);
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }
}

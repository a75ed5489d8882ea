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
    /// Places that caused it (a param declaration whose unit is wrong),
    /// shown after the error with their lines.
    /// (Boxed: a diagnostic travels in every `Result` of the checker.)
    pub causes: Option<Box<Vec<(Span, String)>>>,
    /// Places on the command line: where the error is when it is in a
    /// `--set` value (`note` empty), and `--set` values that caused it.
    pub command_line: Option<Box<Vec<ArgPlace>>>,
}

/// A stretch of one command-line argument (`--set NAME=VALUE`).
#[derive(Clone, Debug)]
pub struct ArgPlace {
    pub arg: String,
    pub at: usize,
    pub len: usize,
    /// Empty for the error's own place; else what it says of the place.
    pub note: String,
}

impl ArgPlace {
    /// The value of `--set name=value`, with `note` (empty: the error's place).
    fn set_value(name: &str, value: &str, note: String) -> Self {
        let arg = format!("--set {name}={value}");
        ArgPlace { at: arg.len() - value.len(), len: value.len().max(1), arg, note }
    }
}

/// The first span number that stands for a `--set` value instead of a
/// place in the scene: `OVERRIDE_SPAN + k` is the `k`-th override (a
/// scene's text is never this long; the checker turns such causes into
/// command-line notes).
pub const OVERRIDE_SPAN: usize = usize::MAX / 2;

impl Diag {
    pub fn at(span: Span, message: impl Into<String>) -> Self {
        Diag { span: Some(span), message: message.into(), help: None, external: false, causes: None, command_line: None }
    }
    pub fn bare(message: impl Into<String>) -> Self {
        Diag { span: None, message: message.into(), help: None, external: false, causes: None, command_line: None }
    }
    pub fn external(message: String) -> Self {
        Diag { span: None, message, help: None, external: true, causes: None, command_line: None }
    }
    /// An error in the value of `--set name=value` (the caret under the value).
    pub fn in_override(name: &str, value: &str, message: impl Into<String>) -> Self {
        let mut d = Diag::bare(message);
        d.command_line = Some(Box::new(vec![ArgPlace::set_value(name, value, String::new())]));
        d
    }
    /// An error at bytes `at..at + len` of the command-line argument `arg`.
    pub fn on_argument(arg: String, at: usize, len: usize, message: impl Into<String>) -> Self {
        let mut d = Diag::bare(message);
        d.command_line = Some(Box::new(vec![ArgPlace { arg, at, len: len.max(1), note: String::new() }]));
        d
    }
    /// Causes that stand for `--set` values (`OVERRIDE_SPAN + k`) made into
    /// command-line notes, with the overrides' text.
    pub fn place_overrides(mut self, overrides: &[(String, String)]) -> Self {
        let Some(causes) = self.causes.as_mut() else { return self };
        let mut cli = Vec::new();
        causes.retain(|(span, note)| {
            if span.start < OVERRIDE_SPAN {
                return true;
            }
            if let Some((name, value)) = overrides.get(span.start - OVERRIDE_SPAN) {
                cli.push(ArgPlace::set_value(name, value, note.clone()));
            }
            false
        });
        if !cli.is_empty() {
            self.command_line.get_or_insert_with(Default::default).extend(cli);
        }
        self
    }
    /// A command-line note on `--set name=value` (none when the error
    /// already shows that argument).
    pub fn with_set_note(mut self, name: &str, value: &str, note: String) -> Self {
        let place = ArgPlace::set_value(name, value, note);
        let places = self.command_line.get_or_insert_with(Default::default);
        if !places.iter().any(|p| p.arg == place.arg) {
            places.push(place);
        }
        self
    }
    pub fn with_cause(mut self, span: Span, note: impl Into<String>) -> Self {
        self.causes.get_or_insert_with(Default::default).push((span, note.into()));
        self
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
                let (start, end) = line_bounds(text, span.start);
                let line_text = &text[start..end];
                // Tabs are shown as spaces to the next stop of 8, so that
                // the caret sits under the text on any terminal; a line
                // past 200 characters is cut around the error.
                let (shown, caret_at, caret_len) = shown_line(line_text, span.start - start, span.end.min(end).saturating_sub(span.start));
                out.push_str(&format!("  {line:>4} | {shown}\n"));
                out.push_str(&format!("       | {}{}\n", " ".repeat(caret_at), "^".repeat(caret_len)));
            }
            None if self.external => out.push_str(&format!("{}\n", self.message)),
            None => out.push_str(&format!("{file}: {}\n", self.message)),
        }
        let places = self.command_line.iter().flat_map(|c| c.iter());
        for p in places.clone().filter(|p| p.note.is_empty()) {
            out.push_str(&format!("  command line | {}\n", p.arg));
            out.push_str(&format!("               | {}{}\n", " ".repeat(p.at), "^".repeat(p.len)));
        }
        for (span, note) in self.causes.iter().flat_map(|c| c.iter()) {
            if span.start > text.len() {
                continue; // an override's, not placed: nothing in the text to show
            }
            let (line, col) = line_col(text, span.start);
            out.push_str(&format!("  note: {file}:{line}:{col}: {note}\n"));
            let (start, end) = line_bounds(text, span.start);
            let (shown, caret_at, caret_len) =
                shown_line(&text[start..end], span.start - start, span.end.min(end).saturating_sub(span.start));
            out.push_str(&format!("  {line:>4} | {shown}\n"));
            out.push_str(&format!("       | {}{}\n", " ".repeat(caret_at), "^".repeat(caret_len)));
        }
        for p in places.filter(|p| !p.note.is_empty()) {
            out.push_str(&format!("  note: command line: {}\n", p.note));
            out.push_str(&format!("       | {}\n", p.arg));
            out.push_str(&format!("       | {}{}\n", " ".repeat(p.at), "^".repeat(p.len)));
        }
        if let Some(help) = &self.help {
            out.push_str(&format!("  help: {help}\n"));
        }
        out
    }
}

/// A number for a message: as written for everyday sizes, in exponent
/// form to 7 significant digits for huge and tiny ones (`1e-300`, not
/// three hundred zeros; `1.5e10`, not a product's `1.4999999999999998e10`).
pub fn num(x: f64) -> String {
    if x == 0.0 || (1e-4..1e7).contains(&x.abs()) {
        format!("{x}")
    } else if x.is_finite() {
        let s = format!("{x:.6e}");
        match s.split_once('e') {
            Some((mantissa, exp)) if mantissa.contains('.') => format!("{}e{exp}", mantissa.trim_end_matches('0').trim_end_matches('.')),
            _ => s,
        }
    } else {
        format!("{x}")
    }
}

/// Widest line excerpt shown under a message, in columns.
const SHOWN_COLUMNS: usize = 200;

/// The line as shown (tabs expanded, control characters as `?`, cut to
/// [`SHOWN_COLUMNS`] around the error), the caret's column in it and its
/// length. `at` and `len` are byte offsets in `line`.
fn shown_line(line: &str, at: usize, len: usize) -> (String, usize, usize) {
    let mut cols = Vec::with_capacity(line.len() + 1);
    let mut shown = String::new();
    let mut col = 0;
    for (i, c) in line.char_indices() {
        while cols.len() <= i {
            cols.push(col);
        }
        match c {
            '\t' => {
                let next = (col / 8 + 1) * 8;
                shown.extend(std::iter::repeat_n(' ', next - col));
                col = next;
            }
            c if c.is_control() => {
                shown.push('?');
                col += 1;
            }
            c => {
                shown.push(c);
                col += 1;
            }
        }
    }
    while cols.len() <= line.len() {
        cols.push(col);
    }
    let caret = cols[at.min(line.len())];
    let caret_end = cols[(at + len.max(1)).min(line.len())].max(caret + 1);
    let width = (caret_end - caret).max(1);
    if col <= SHOWN_COLUMNS {
        return (shown, caret, width.min(SHOWN_COLUMNS));
    }
    // A long line: a window of SHOWN_COLUMNS columns that starts a little
    // before the caret.
    let first = caret.saturating_sub(40);
    let chars: Vec<char> = shown.chars().collect();
    let last = (first + SHOWN_COLUMNS).min(chars.len());
    let mut cut: String = chars[first..last].iter().collect();
    if last < chars.len() {
        cut.push_str(" ...");
    }
    let (prefix, shift) = if first > 0 { ("... ", 4) } else { ("", 0) };
    (format!("{prefix}{cut}"), caret - first + shift, width.min(last - caret.min(last)).max(1))
}

impl fmt::Display for Diag {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// 1-based line and column (in characters) of a byte offset. A line ends
/// at `\n`, `\r\n` or a lone `\r`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = floor_char(text, offset.min(text.len()));
    let before = &text.as_bytes()[..offset];
    let mut line = 1;
    for (k, &b) in before.iter().enumerate() {
        if b == b'\n' || (b == b'\r' && before.get(k + 1) != Some(&b'\n')) {
            line += 1;
        }
    }
    let (start, _) = line_bounds(text, offset);
    let col = text[start..offset].chars().count() + 1;
    (line, col)
}

/// Byte range of the line holding `offset`, without its line break.
pub fn line_bounds(text: &str, offset: usize) -> (usize, usize) {
    let offset = floor_char(text, offset.min(text.len()));
    let start = text[..offset].rfind(['\n', '\r']).map(|i| i + 1).unwrap_or(0);
    let end = text[offset..].find(['\n', '\r']).map(|i| offset + i).unwrap_or(text.len());
    (start, end)
}

fn floor_char(text: &str, mut offset: usize) -> usize {
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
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

/// Edits between `a` and `b`: insertions, deletions, substitutions, and a
/// swap of two neighbours (`heigth` is one edit from `height`, two from
/// `length`).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut before: Vec<usize> = vec![0; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                cur[j] = cur[j].min(before[j - 2] + 1);
            }
        }
        before = std::mem::replace(&mut prev, cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn suggests_near_names_only() {
        assert_eq!(closest("radus", ["radius", "lambda"]), Some("radius"));
        assert_eq!(closest("heigth", ["length", "height"]), Some("height"));
        assert_eq!(edit_distance("heigth", "height"), 1);
        assert_eq!(closest("zzzzzz", ["radius", "lambda"]), None);
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("ab\r\ncd", 5), (2, 2));
        assert_eq!(line_col("ab\rcd\re", 6), (3, 1));
        assert_eq!(line_bounds("ab\rcd\re", 4), (3, 5));
    }

    #[test]
    fn message_numbers_are_short_at_every_size() {
        assert_eq!(num(1e-300), "1e-300");
        assert_eq!(num(1e9 * 15.000000000000002), "1.5e10");
        assert_eq!(num(-2.5e-7), "-2.5e-7");
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(f64::INFINITY), "inf");
    }

    #[test]
    fn tabs_are_expanded_under_the_caret() {
        let d = Diag::at(Span::new(2, 5), "bad");
        let shown = d.render("s.dem", "\t\tabc = 1\n");
        assert!(shown.contains("|                 abc = 1\n"), "{shown}");
        assert!(shown.contains("|                 ^^^\n"), "{shown}");
        let long = format!("{}bad", "x".repeat(1000));
        let shown = Diag::at(Span::new(1000, 1003), "bad").render("s.dem", &long);
        assert!(shown.lines().all(|l| l.len() < 260), "{shown}");
        let line = shown.lines().nth(1).unwrap();
        let caret = shown.lines().nth(2).unwrap();
        assert_eq!(&line[caret.find('^').unwrap()..][..3], "bad", "{shown}");
    }
}

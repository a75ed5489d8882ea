//! Fenced code blocks of the markdown documents (tests/docs_examples.rs
//! runs them, tests/fuzz.rs mutates them).

pub struct Block {
    /// 1-based line of the opening fence in the document.
    pub line: usize,
    pub info: String,
    pub text: String,
}

pub fn fenced_blocks(doc: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    for (k, line) in doc.lines().enumerate() {
        let fence = line.trim_start().starts_with("```");
        match open.take() {
            None if fence => open = Some(Block { line: k + 1, info: line.trim_start()[3..].trim().to_string(), text: String::new() }),
            None => {}
            Some(b) if fence => out.push(b),
            Some(mut b) => {
                b.text.push_str(line);
                b.text.push('\n');
                open = Some(b);
            }
        }
    }
    assert!(open.is_none(), "unclosed code block");
    out
}

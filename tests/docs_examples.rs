//! Every ```dem block of docs/language.md is a complete scene that
//! `demwave check` accepts, so the reference cannot drift from the
//! implementation. Blocks tagged ```LANG file=NAME (a table, a script) are
//! files the examples read; they are written next to every example.

use std::path::Path;
use std::process::Command;

struct Block {
    /// 1-based line of the opening fence in the document.
    line: usize,
    info: String,
    text: String,
}

fn fenced_blocks(doc: &str) -> Vec<Block> {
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
    assert!(open.is_none(), "docs/language.md has an unclosed code block");
    out
}

#[test]
fn every_dem_example_in_the_language_reference_checks() {
    let doc_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/language.md");
    let doc = std::fs::read_to_string(&doc_path).expect("read docs/language.md");
    let blocks = fenced_blocks(&doc);
    let files: Vec<(&str, &str)> =
        blocks.iter().filter_map(|b| b.info.split_once(" file=").map(|(_, name)| (name.trim(), b.text.as_str()))).collect();
    let examples: Vec<&Block> = blocks.iter().filter(|b| b.info == "dem").collect();
    assert!(examples.len() >= 15, "expected an example per construct, found {} ```dem blocks", examples.len());

    let root = std::env::temp_dir().join(format!("demwave-docs-examples-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut failures = Vec::new();
    for b in &examples {
        let dir = root.join(format!("line{}", b.line));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, text) in &files {
            std::fs::write(dir.join(name), text).unwrap();
        }
        std::fs::write(dir.join("example.dem"), &b.text).unwrap();
        let out =
            Command::new(env!("CARGO_BIN_EXE_demwave")).args(["check", "example.dem"]).current_dir(&dir).output().expect("run demwave");
        if out.status.code() != Some(0) {
            failures.push(format!(
                "docs/language.md:{}: exit {:?}\n{}{}",
                b.line,
                out.status.code(),
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    assert!(failures.is_empty(), "{} of {} examples fail:\n\n{}", failures.len(), examples.len(), failures.join("\n"));
    let _ = std::fs::remove_dir_all(&root);
}

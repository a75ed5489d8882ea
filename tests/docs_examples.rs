//! The references' examples run, so the documents cannot drift from the
//! implementation.
//!
//! - docs/language.md and docs/boundaries.md: every ```dem block is a
//!   complete scene that `demwave check` accepts.
//! - docs/scripting.md: every ```rhai block is a complete script that
//!   `demwave script` runs with exit code 0 (the examples assert what they
//!   show, so a wrong document fails), every ```dem block passes
//!   `demwave check`, and every ```sh block runs under `sh -e`.
//!
//! In both, blocks tagged ```LANG file=NAME (a table, a script, a scene) are
//! files the examples read; they are written next to every example.

mod common;

use common::docs::{fenced_blocks, Block};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[test]
fn every_dem_example_in_the_language_reference_checks() {
    dem_examples_check("docs/language.md", 15);
}

#[test]
fn every_dem_example_in_the_boundaries_guide_checks() {
    dem_examples_check("docs/boundaries.md", 1);
}

/// Every ```dem block of `doc` passes `demwave check`; at least `min` of them.
fn dem_examples_check(doc_name: &str, min: usize) {
    let doc_path = Path::new(env!("CARGO_MANIFEST_DIR")).join(doc_name);
    let doc = std::fs::read_to_string(&doc_path).unwrap_or_else(|e| panic!("read {doc_name}: {e}"));
    let blocks = fenced_blocks(&doc);
    let files: Vec<(&str, &str)> =
        blocks.iter().filter_map(|b| b.info.split_once(" file=").map(|(_, name)| (name.trim(), b.text.as_str()))).collect();
    let examples: Vec<&Block> = blocks.iter().filter(|b| b.info == "dem").collect();
    assert!(examples.len() >= min, "{doc_name}: expected at least {min} ```dem blocks, found {}", examples.len());

    let stem = doc_name.trim_start_matches("docs/").trim_end_matches(".md");
    let root = std::env::temp_dir().join(format!("demwave-docs-examples-{stem}-{}", std::process::id()));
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
                "{doc_name}:{}: exit {:?}\n{}{}",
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

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dest = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).unwrap();
        }
    }
}

fn report(what: &str, o: &Output) -> Option<String> {
    if o.status.code() == Some(0) {
        return None;
    }
    Some(format!(
        "{what}: exit {:?}\n--- stdout\n{}--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    ))
}

/// The examples of docs/scripting.md are written as if saved in, and run
/// from, the repository root (`scene("scripts/paper/bar_lf_rv.dem")`).
/// Scripts resolve relative paths against their own folder and write below
/// `out/` of the working directory, so each example runs in a folder of its
/// own under target/tmp holding a copy of `scripts/` and the file= blocks:
/// a stand-in for the repository root that leaves the real one untouched.
#[test]
fn every_example_in_the_scripting_reference_runs() {
    run_doc_examples("docs/scripting.md", 6);
}

/// docs/parallel.md: its one-process examples (its `mpi` blocks run in
/// tests/ranks.rs, under the MPI build).
#[test]
fn every_one_process_example_in_the_parallel_guide_runs() {
    run_doc_examples("docs/parallel.md", 0);
}

/// docs/site_response.md walks from a record to spectra and the
/// amplification function: its commands run as written (scaled by the
/// `--set`s it shows), and its scenes check.
#[test]
fn every_example_in_the_site_response_guide_runs() {
    run_doc_examples("docs/site_response.md", 0);
}

/// Runs every ```rhai, ```dem and ```sh block of `doc_name` (at least
/// `min_rhai` scripts), each in a folder of its own as described above.
fn run_doc_examples(doc_name: &str, min_rhai: usize) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(repo.join(doc_name)).unwrap_or_else(|e| panic!("read {doc_name}: {e}"));
    let blocks = fenced_blocks(&doc);
    let lang = |b: &Block| b.info.split_whitespace().next().unwrap_or("").to_string();
    let file_name = |b: &Block| b.info.split_once(" file=").map(|(_, n)| n.trim().to_string());
    let files: Vec<(String, &str)> = blocks.iter().filter_map(|b| file_name(b).map(|n| (n, b.text.as_str()))).collect();
    let count = |l: &str| blocks.iter().filter(|b| lang(b) == l && file_name(b).is_none()).count();
    assert!(count("rhai") >= min_rhai, "expected at least {min_rhai} ```rhai scripts, found {}", count("rhai"));

    let bin = PathBuf::from(env!("CARGO_BIN_EXE_demwave"));
    let path = std::env::join_paths(
        std::iter::once(bin.parent().unwrap().to_path_buf()).chain(std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())),
    )
    .unwrap();
    let stem = doc_name.trim_start_matches("docs/").trim_end_matches(".md");
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("doc-{stem}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut failures = Vec::new();
    let mut ran = 0;
    for b in &blocks {
        let l = lang(b);
        // `mpi` blocks need the MPI build and `mpirun`: tests/ranks.rs runs them.
        if l == "text" || l == "mpi" || (l == "sh" && !cfg!(unix)) {
            continue;
        }
        let dir = root.join(format!("line{}", b.line));
        copy_tree(&repo.join("scripts"), &dir.join("scripts"));
        for (name, text) in &files {
            std::fs::write(dir.join(name), text).unwrap();
        }
        let here = format!("{doc_name}:{}", b.line);
        let demwave = |args: &[&str]| Command::new(&bin).args(args).current_dir(&dir).output().expect("run demwave");
        let name = file_name(b);
        let failure = match l.as_str() {
            "rhai" => {
                let f = name.unwrap_or_else(|| "example.rhai".into());
                std::fs::write(dir.join(&f), &b.text).unwrap();
                report(&format!("{here}: demwave script {f}"), &demwave(&["script", &f]))
            }
            "dem" => {
                let f = name.unwrap_or_else(|| "example.dem".into());
                std::fs::write(dir.join(&f), &b.text).unwrap();
                report(&format!("{here}: demwave check {f}"), &demwave(&["check", &f]))
            }
            "sh" => {
                let o = Command::new("sh").args(["-e", "-c", &b.text]).env("PATH", &path).current_dir(&dir).output().expect("run sh");
                report(&format!("{here}: sh"), &o)
            }
            other => Some(format!("{here}: unknown block tag `{other}` (rhai, dem, sh, or text for fragments)")),
        };
        ran += 1;
        failures.extend(failure);
    }
    assert!(failures.is_empty(), "{} of {ran} examples fail:\n\n{}", failures.len(), failures.join("\n"));
    let _ = std::fs::remove_dir_all(&root);
}

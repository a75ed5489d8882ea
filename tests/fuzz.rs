//! A deterministic mutation fuzzer of `demwave check`.
//!
//! The corpus is every `.dem` file under `scripts/` (the paper scenes at
//! their scaled sizes, through `--set`) and every ```dem block of the
//! language, boundaries and scripting references. Each case mutates one
//! scene one to three times (byte ranges deleted or duplicated, lines
//! swapped, the text truncated, hostile tokens inserted, number literals
//! replaced by extreme values), all on bytes, so a scene may be invalid
//! UTF-8. A few fixed hostile scenes run every time too, and every
//! unmutated scene must check.
//!
//! Every case runs the binary in a folder of its own under the system temp
//! folder, as `demwave check scene.dem --set ...`, under a 4 GiB
//! address-space limit and a wall-time bound, two at a time. A case passes
//! when demwave exits 0 or 2 without a panic or an abort in its stderr, and
//! an exit 2 begins with a diagnostic: `scene.dem:LINE:COL: message`,
//! `scene.dem: message`, or `error: message`. (A callback script is read
//! and compiled by `check`; its own errors name it instead of the scene:
//! `viscous_in_rhai.rhai:LINE:COL: message`. Only the files written next to
//! the scene are accepted in that place.)
//!
//! All failures are collected: each failing scene is kept under
//! `target/fuzz-failures/case-N.dem` with `case-N.txt` (how it was made,
//! its command line, its stderr). A summary goes to stdout (shown with
//! `--nocapture`) and to `target/fuzz-summary.txt`.
//!
//! Environment: DEMWAVE_FUZZ_CASES (mutated cases, default 6000),
//! DEMWAVE_FUZZ_SEED (the PRNG's seed), DEMWAVE_FUZZ_TIMEOUT (seconds per
//! case, default 20).

mod common;

use common::bad_input::BASE;
use common::fuzz::*;
use common::fuzz_run::*;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

const DEFAULT_CASES: usize = 6000;
const DEFAULT_SEED: u64 = 0x00de_3a7e_f022_2024;
const DEFAULT_TIMEOUT_SECONDS: f64 = 20.0;

fn args(seed: &Seed) -> Vec<String> {
    let mut a = vec!["check".to_string(), SCENE.to_string()];
    for s in &seed.sets {
        a.push("--set".into());
        a.push(s.clone());
    }
    a
}

/// Why an outcome fails, or None.
fn verdict(case: &Case, seed: &Seed, o: &Outcome) -> Option<String> {
    let stderr = String::from_utf8_lossy(&o.stderr);
    let first = stderr.lines().next().unwrap_or("");
    if let Some(t) = CRASH_TEXT.iter().find(|t| stderr.contains(**t)) {
        return Some(format!("stderr contains `{t}`"));
    }
    match o.status {
        Status::Timeout => Some("timeout".into()),
        Status::Signal(s) => Some(format!("killed by signal {s}")),
        Status::Exit(0) => None,
        Status::Exit(2) if case.must_pass => Some("an unmutated scene must check (exit 0), exit 2".into()),
        Status::Exit(2) => {
            let mut files = vec![SCENE];
            files.extend(seed.aux.iter().map(|(n, _)| n.as_str()));
            (!well_formed(first, &files)).then(|| "exit 2 without a diagnostic as its first line".into())
        }
        Status::Exit(c) => Some(format!("exit {c}")),
    }
}

#[test]
fn mutated_scenes_check_or_fail_cleanly() {
    let mutated: usize = env_or("DEMWAVE_FUZZ_CASES", DEFAULT_CASES);
    let rng_seed: u64 = env_or("DEMWAVE_FUZZ_SEED", DEFAULT_SEED);
    let timeout = Duration::from_secs_f64(env_or("DEMWAVE_FUZZ_TIMEOUT", DEFAULT_TIMEOUT_SECONDS));

    let mut seeds = corpus();
    let cases = cases(&seeds, mutated, rng_seed);
    let corpus_len = seeds.len();
    seeds.push(Seed { origin: FIXED.into(), text: BASE.as_bytes().to_vec(), sets: Vec::new(), aux: Vec::new() });
    let tmp = std::env::temp_dir().join(format!("demwave-fuzz-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let saved = target_dir().join("fuzz-failures");
    let _ = std::fs::remove_dir_all(&saved);

    // The children's measurement cache: a fresh empty folder, never the user's.
    let limits = Limits::new(timeout).with_env("DEMWAVE_CACHE", tmp.join("cache"));
    std::fs::create_dir_all(tmp.join("cache")).unwrap();

    let start = Instant::now();
    let results: Vec<Outcome> = in_parallel(&cases, WORKERS, |case| {
        let seed = &seeds[case.seed];
        let dir = tmp.join(format!("case-{}", case.id));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, text) in &seed.aux {
            std::fs::write(dir.join(name), text).unwrap();
        }
        std::fs::write(dir.join(SCENE), &case.text).unwrap();
        let o = run(&dir, &tmp.join(format!("case-{}", case.id)), &args(seed), &limits);
        let _ = std::fs::remove_dir_all(&dir);
        o
    });
    let wall = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&tmp);

    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut failures = Vec::new();
    for (case, o) in cases.iter().zip(&results) {
        *counts.entry(status_key(&o.status)).or_default() += 1;
        let seed = &seeds[case.seed];
        let Some(why) = verdict(case, seed, o) else { continue };
        std::fs::create_dir_all(&saved).unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        let cmd = format!("demwave {}", args(seed).join(" "));
        let aux: Vec<&str> = seed.aux.iter().map(|(n, _)| n.as_str()).collect();
        std::fs::write(saved.join(format!("case-{}.dem", case.id)), &case.text).unwrap();
        std::fs::write(
            saved.join(format!("case-{}.txt", case.id)),
            format!(
                "case {}: {}\nseed: {} ({})\nfiles next to the scene: {} (from the seed's folder or document)\ncommand: {cmd}\n\
                 result: {} after {:.2} s: {why}\n--- stderr\n{}\n",
                case.id,
                why,
                seed.origin,
                case.label,
                if aux.is_empty() { "none".to_string() } else { aux.join(", ") },
                status_key(&o.status),
                o.seconds,
                clip(&stderr, 64 << 10)
            ),
        )
        .unwrap();
        failures.push(format!(
            "case-{} [{}: {}] {why} ({:.1} s)\n    {cmd}\n    stderr: {}",
            case.id,
            seed.origin,
            clip(&case.label, 160),
            o.seconds,
            clip(&stderr.lines().filter(|l| !l.trim().is_empty()).take(2).collect::<Vec<_>>().join(" / "), 240)
        ));
    }

    let timeouts = results.iter().filter(|o| matches!(o.status, Status::Timeout)).count();
    let (slow_k, slow) = results.iter().enumerate().max_by(|a, b| a.1.seconds.total_cmp(&b.1.seconds)).expect("cases");
    // The slowest case that passed: how close the healthy cases come to
    // the time bound.
    let slow_ok = cases
        .iter()
        .zip(&results)
        .filter(|(c, o)| verdict(c, &seeds[c.seed], o).is_none())
        .max_by(|a, b| a.1.seconds.total_cmp(&b.1.seconds))
        .map(|(c, o)| format!("case-{} ({}) {:.2} s", c.id, seeds[c.seed].origin, o.seconds))
        .unwrap_or_else(|| "none".into());
    let per_code: Vec<String> = counts.iter().map(|(k, n)| format!("{k}: {n}")).collect();
    let summary = format!(
        "fuzz: {} cases ({} seeds, {} fixed, {mutated} mutated; DEMWAVE_FUZZ_SEED={rng_seed:#x}); {}; {timeouts} timeouts; \
         wall {wall:.1} s on {WORKERS} workers; slowest case-{slow_k} ({} [{}]) {:.2} s; slowest passing {slow_ok}; {} failures",
        cases.len(),
        corpus_len,
        fixed_cases().len(),
        per_code.join(", "),
        seeds[cases[slow_k].seed].origin,
        clip(&cases[slow_k].label, 80),
        slow.seconds,
        failures.len()
    );
    println!("{summary}");
    std::fs::write(target_dir().join("fuzz-summary.txt"), format!("{summary}\n")).unwrap();

    let more = failures.len().saturating_sub(SHOWN_FAILURES);
    assert!(
        failures.is_empty(),
        "{} of {} cases fail (inputs and stderr saved in {}):\n\n{}{}",
        failures.len(),
        cases.len(),
        saved.display(),
        failures.iter().take(SHOWN_FAILURES).cloned().collect::<Vec<_>>().join("\n"),
        if more > 0 { format!("\n... and {more} more") } else { String::new() }
    );
}

/// The verdict itself: the designed diagnostics pass, crashes and
/// anything else do not.
#[test]
fn the_verdict_accepts_diagnostics_and_rejects_crashes() {
    let files = [SCENE, "hello.rhai"];
    for ok in [
        "scene.dem:3:27: script file `x.rhai` not found (looked for x.rhai)",
        "scene.dem: the scene file is empty",
        "scene.dem: --set length: the scene has no param `length`",
        "error: --threads must be at least 1",
        "hello.rhai:1:25: syntax error: Unexpected ';'",
    ] {
        assert!(well_formed(ok, &files), "rejected: {ok}");
    }
    for bad in [
        "",
        "thread 'main' (7) panicked at src/lang/parser.rs:1:1:",
        "memory allocation of 4294967296 bytes failed",
        "scene.dem:3: a line without a column",
        "scene.dem:3:x: not a column",
        "scene.dem:3:4:",
        "scene.dem:3:4: ",
        "scene.dem:",
        "scene.dem: ",
        "scene.dem",
        "other.dem:1:1: a file not written next to the scene",
        "Error: not the command line's form",
        "error: ",
    ] {
        assert!(!well_formed(bad, &files), "accepted: {bad:?}");
    }

    let seed = Seed { origin: "test".into(), text: Vec::new(), sets: Vec::new(), aux: Vec::new() };
    let case = |must_pass| Case { id: 0, seed: 0, label: String::new(), text: Vec::new(), must_pass };
    let outcome = |status, stderr: &str| Outcome { status, stderr: stderr.as_bytes().to_vec(), stdout: Vec::new(), seconds: 0.0 };
    let fails = |c: &Case, o: Outcome| verdict(c, &seed, &o).is_some();
    assert!(!fails(&case(false), outcome(Status::Exit(0), "")));
    assert!(!fails(&case(false), outcome(Status::Exit(2), "scene.dem:1:1: unknown keyword `x`\n")));
    assert!(fails(&case(true), outcome(Status::Exit(2), "scene.dem:1:1: unknown keyword `x`\n")));
    assert!(fails(&case(false), outcome(Status::Exit(2), "\nthread 'main' (7) panicked at src/x.rs:1:1:\nboom\n")));
    assert!(fails(&case(false), outcome(Status::Exit(0), "thread '<unnamed>' (7) panicked at src/x.rs:1:1:\n")));
    assert!(fails(&case(false), outcome(Status::Exit(101), "")));
    assert!(fails(&case(false), outcome(Status::Exit(3), "error: cannot start threads\n")));
    assert!(fails(&case(false), outcome(Status::Signal(6), "")));
    assert!(fails(&case(false), outcome(Status::Timeout, "")));
}

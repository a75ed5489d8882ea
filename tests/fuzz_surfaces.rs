//! A deterministic mutation fuzzer of the surfaces `tests/fuzz.rs` (which
//! fuzzes `demwave check` on scenes) does not reach:
//!
//! - `run`: tiny scenes (regions, snapshots, checkpoints, records and
//!   tables, statics, random packs, callbacks) mutated as tests/fuzz.rs
//!   mutates scenes, with hostile `run` flags now and then; `plan` first,
//!   and `run` only when the plan is small (or refused: the run must refuse
//!   too);
//! - `resume`: a real checkpoint (a run killed once it has written it) with
//!   bytes flipped, overwritten, cut or added, mostly with the checksum
//!   made again so that the reader sees them; its partial files sometimes
//!   cut or removed;
//! - `post spectra`, `post transfer` and `plot` on mutated `histories.csv`
//!   files (a real run's and made-up ones) with hostile names, numbers and
//!   `--out`s;
//! - records and tables: a scene's `.AT2` (a small one and
//!   scripts/site/synthetic.AT2, sometimes as `.VT2`/`.DT2`) or its
//!   acceleration or velocity table mutated, through `check` and, when it
//!   checks, a short `run`;
//! - Rhai scripts' file writes (`save_text`, `save_csv`, `run(s, dir)`,
//!   `sim.save`), reads and post-processing (`r.transfer`, `r.spectrum`)
//!   with hostile paths (`.`, `..`, absolute, through symlinks planted in
//!   `out/`), rows and numbers.
//!
//! Fixed hostile cases run every time, one per known class of bug (a FIFO
//! or `/dev/zero` as an input, damaged histories, `plot` over its own
//! input, a failed `post` leaving a final-named file, a planted `.partial`
//! symlink, huge or lying records, snapshot sizes, script bandwidths):
//! each names its class, and reintroducing the bug fails the test.
//!
//! Each case runs in a folder of its own, `TMP/c-N/w`, beside a sentinel
//! file `TMP/c-N/outside.txt`; every command runs under a 4 GiB
//! address-space limit and a wall-time bound, two cases at a time, with
//! `DEMWAVE_CACHE` a fresh empty folder. A command passes when it exits
//! 0, 2, 3 or 130 without a crash text in stderr, and an exit 2 or 3 has a
//! diagnostic as its first line (`file:line:col: message`, `file:
//! message`, `error: message`). A case passes when also: the sentinel is
//! unchanged and nothing new is in `TMP/c-N`; after a non-zero exit (but
//! 130) no file that is not `.partial` (nor a checkpoint, nor a snapshot's
//! `.vtu` beside its partial `.pvd`) is new or changed; the inputs of
//! `post` and `plot` are unchanged; a `plan` refused is a `run` refused;
//! every `.csv` a script wrote reads back with as many fields in each
//! record as in its header; and a fixed case meets its own checks.
//!
//! Failures are kept under `target/fuzz-surfaces-failures/case-N/` (the
//! inputs as written, and `case.txt`: how it was made, its commands, their
//! results, their stderr), reproducible with `cd` there and the commands.
//! A summary (counts by surface and exit code, time) goes to stdout (shown
//! with `--nocapture`) and to `target/fuzz-surfaces-summary.txt`.
//!
//! Environment: DEMWAVE_FUZZ_SURFACES_CASES (mutated cases, default
//! 3000; 20000 for a long run outside CI), DEMWAVE_FUZZ_SEED (the PRNG's
//! seed, shared with tests/fuzz.rs), DEMWAVE_FUZZ_TIMEOUT (seconds per
//! command, default 20).

mod common;

use common::fuzz_run::*;
use common::fuzz_surfaces::*;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const DEFAULT_CASES: usize = 3000;
const DEFAULT_SEED: u64 = 0x00de_3a7e_f022_2024;
const DEFAULT_TIMEOUT_SECONDS: f64 = 20.0;
/// Disks times steps (dynamic and static) a mutated `run` may take.
const RUN_BUDGET: f64 = 5e6;
/// Steps a mutated `run` of a scene that checkpoints may take: its
/// checkpoints (at most 10 000) each write the histories so far, so their
/// cost grows with the square of the steps (2500 checkpoints of a
/// 31 000-step run take 9 s).
const CHECKPOINTED_STEPS: f64 = 5000.0;

/// What a path in a case folder is, to see what a command changed.
#[derive(Clone, PartialEq, Eq, Debug)]
enum Sig {
    File(u64, u64),
    Link(PathBuf),
    Dir,
    Other,
}

fn fnv(bytes: &[u8]) -> u64 {
    demwave::model::state::fnv1a(bytes)
}

/// Every path below `dir` (symlinks not followed, FIFOs not opened).
fn listing(dir: &Path) -> BTreeMap<String, Sig> {
    fn walk(base: &Path, dir: &Path, out: &mut BTreeMap<String, Sig>) {
        let Ok(rd) = std::fs::read_dir(dir) else { return };
        for e in rd.flatten() {
            let p = e.path();
            let rel = p.strip_prefix(base).unwrap().to_string_lossy().to_string();
            let Ok(m) = std::fs::symlink_metadata(&p) else { continue };
            let ft = m.file_type();
            let sig = if ft.is_symlink() {
                Sig::Link(std::fs::read_link(&p).unwrap_or_default())
            } else if ft.is_dir() {
                walk(base, &p, out);
                Sig::Dir
            } else if ft.is_file() {
                Sig::File(m.len(), std::fs::read(&p).map(|b| fnv(&b)).unwrap_or(0))
            } else {
                Sig::Other
            };
            out.insert(rel, sig);
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// Writes a case's files into `work` (its sentinel beside it).
fn materialize(b: &Built, parent: &Path) -> PathBuf {
    let work = parent.join("w");
    std::fs::create_dir_all(&work).unwrap();
    std::fs::write(parent.join(OUTSIDE), OUTSIDE_TEXT).unwrap();
    let outside = parent.join(OUTSIDE);
    for (name, e) in &b.files {
        let p = work.join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        match e {
            Entry::Bytes(bytes) if name.ends_with(".rhai") => {
                let text = String::from_utf8_lossy(bytes).replace(OUTSIDE_PATH, &outside.display().to_string());
                if std::str::from_utf8(bytes).is_ok() {
                    std::fs::write(&p, text).unwrap();
                } else {
                    std::fs::write(&p, bytes).unwrap();
                }
            }
            Entry::Bytes(bytes) => std::fs::write(&p, bytes).unwrap(),
            Entry::Dir => std::fs::create_dir_all(&p).unwrap(),
            Entry::Link(to) => std::os::unix::fs::symlink(to, &p).unwrap(),
            Entry::LinkOutside => std::os::unix::fs::symlink(&outside, &p).unwrap(),
            Entry::Fifo => {
                let st = std::process::Command::new("mkfifo").arg(&p).status().expect("run mkfifo");
                assert!(st.success(), "mkfifo {}", p.display());
            }
        }
    }
    work
}

/// The plan's disks, dynamic steps and static steps, if it says.
fn plan_size(stdout: &[u8]) -> Option<(f64, f64, f64)> {
    let text = String::from_utf8_lossy(stdout);
    let line = text.lines().nth(1)?;
    let number_before = |s: &str, word: &str| -> Option<f64> {
        let at = s.find(word)?;
        s[..at].split_whitespace().last()?.trim_start_matches('(').parse().ok()
    };
    let disks = number_before(line, " disks")?;
    let steps = number_before(line, " steps to t")?;
    let statics =
        text.lines().find_map(|l| l.strip_prefix("static stage (up to ").and_then(|r| r.split_whitespace().next()?.parse::<f64>().ok()));
    Some((disks, steps, statics.unwrap_or(0.0)))
}

/// Whether a planned run is small enough to run: disks times steps within
/// the budget, and (a checkpointing scene: each checkpoint writes all the
/// histories so far) few steps.
fn within_budget(stdout: &[u8], checkpointed: bool) -> bool {
    plan_size(stdout)
        .is_some_and(|(disks, steps, statics)| disks * (steps + statics) <= RUN_BUDGET && (!checkpointed || steps <= CHECKPOINTED_STEPS))
}

/// A command's own failure, or None.
fn command_verdict(o: &Outcome, diag: &[&str]) -> Option<String> {
    if let Some(t) = o.crash_text() {
        return Some(format!("stderr contains `{t}`"));
    }
    match o.status {
        Status::Timeout => Some("timeout".into()),
        Status::Signal(s) => Some(format!("killed by signal {s}")),
        Status::Exit(0 | 130) => None,
        Status::Exit(c @ (2 | 3)) => {
            (!well_formed(&first_message(o), diag)).then(|| format!("exit {c} without a diagnostic as its first line"))
        }
        Status::Exit(c) => Some(format!("exit {c}")),
    }
}

/// A file a failed command may leave: partial files, checkpoints, and the
/// `.vtu` files of snapshots (their `.pvd` joins the outputs at the end).
fn may_stay(path: &str) -> bool {
    let name = path.rsplit('/').next().unwrap_or(path);
    name.ends_with(".partial") || name == "checkpoint.bin" || (path.contains("snapshots/") && name.ends_with(".vtu"))
}

/// Fields of each record of a CSV file (RFC 4180: a quote opens a quoted
/// field only at the field's start; `""` inside is a quote).
fn csv_records(text: &str) -> Vec<usize> {
    let mut counts = Vec::new();
    let (mut fields, mut quoted, mut at_start, mut any) = (1, false, true, false);
    let mut chars = text.chars().peekable();
    while let Some(ch) = chars.next() {
        any = true;
        if quoted {
            if ch == '"' {
                if chars.peek() == Some(&'"') {
                    chars.next();
                } else {
                    quoted = false;
                }
            }
            continue;
        }
        match ch {
            '"' if at_start => {
                quoted = true;
                at_start = false;
            }
            ',' => {
                fields += 1;
                at_start = true;
            }
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                counts.push(fields);
                fields = 1;
                at_start = true;
                any = false;
            }
            _ => at_start = false,
        }
    }
    if any {
        counts.push(fields);
    }
    counts
}

/// The first line of stderr that is not a script's `sim.log` line (those
/// go to stderr as the run goes, before any error).
fn first_message(o: &Outcome) -> String {
    o.stderr_text().lines().find(|l| !l.starts_with("[script t=")).unwrap_or("").to_string()
}

struct Ran {
    /// The commands that ran, with their outcomes.
    steps: Vec<(Vec<String>, Outcome)>,
    why: Vec<String>,
}

fn run_case(case: &Case, corpus: &Corpus, tmp: &Path, default_timeout: f64, cache: &Path) -> Ran {
    let b = build(case, corpus);
    let parent = tmp.join(format!("c-{}", case.id));
    let work = materialize(&b, &parent);
    let limits = Limits::new(Duration::from_secs_f64(b.timeout.unwrap_or(default_timeout))).with_env("DEMWAVE_CACHE", cache);
    let diag: Vec<&str> = b.diag.iter().map(String::as_str).collect();
    let keep: Vec<(String, Option<Sig>)> = {
        let l = listing(&work);
        b.keep.iter().map(|k| (k.clone(), l.get(k).cloned())).collect()
    };
    let mut ran = Ran { steps: Vec::new(), why: Vec::new() };
    for (k, step) in b.steps.iter().enumerate() {
        let go = match (step.gate, ran.steps.last()) {
            (Gate::Always, _) | (_, None) => true,
            (Gate::IfOk, Some((_, o))) => o.code() == Some(0),
            (Gate::PlanBudget, Some((_, o))) => match o.code() {
                Some(0) => within_budget(&o.stdout, b.checkpointed),
                Some(2) => true,
                _ => false,
            },
        };
        if !go {
            if matches!(case.kind, Kind::Unmutated(_)) {
                ran.why.push(format!("an unmutated seed must run all its commands; `{}` did not run", step.args.join(" ")));
            }
            break;
        }
        let before = listing(&work);
        let o = run(&work, &tmp.join("io").join(format!("c-{}-{k}", case.id)), &step.args, &limits);
        let after = listing(&work);
        let cmd = format!("`demwave {}`", clip(&step.args.join(" "), 200));
        if let Some(w) = command_verdict(&o, &diag) {
            ran.why.push(format!("{cmd}: {w}"));
        }
        if b.final_rule && !matches!(o.code(), Some(0 | 130)) {
            for (path, sig) in &after {
                if sig != &Sig::Dir && !may_stay(path) && before.get(path) != Some(sig) {
                    let what = if before.contains_key(path) { "changed" } else { "left" };
                    ran.why.push(format!("{cmd} failed ({}) but {what} the final-named `{path}`", status_key(&o.status)));
                }
            }
        }
        if let (Some(prev), Gate::PlanBudget) = (ran.steps.last(), step.gate) {
            if prev.1.code() == Some(2) && o.code() == Some(0) {
                ran.why.push(format!("`plan` refused the scene ({}) but {cmd} ran it", clip(&prev.1.first_line(), 120)));
            }
        }
        if b.readback && o.code() == Some(0) {
            for (path, sig) in &after {
                if path.ends_with(".csv") && before.get(path) != Some(sig) && matches!(sig, Sig::File(..)) {
                    let text = String::from_utf8_lossy(&std::fs::read(work.join(path)).unwrap_or_default()).to_string();
                    let counts = csv_records(&text);
                    if let Some(bad) = counts.iter().position(|&n| n != counts[0]) {
                        ran.why.push(format!(
                            "{cmd} wrote `{path}` whose record {} has {} fields against {} in its header",
                            bad + 1,
                            counts[bad],
                            counts[0]
                        ));
                    }
                }
            }
        }
        ran.steps.push((step.args.clone(), o));
    }
    let now = listing(&work);
    for (path, sig) in &keep {
        if now.get(path) != sig.as_ref() {
            ran.why.push(format!("the input `{path}` was changed"));
        }
    }
    if std::fs::read(parent.join(OUTSIDE)).ok().as_deref() != Some(OUTSIDE_TEXT) {
        ran.why.push(format!("the sentinel outside the case folder ({}) was changed", parent.join(OUTSIDE).display()));
    }
    let around: BTreeSet<String> =
        std::fs::read_dir(&parent).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
    for extra in around.iter().filter(|n| *n != "w" && *n != OUTSIDE) {
        ran.why.push(format!("`{extra}` was written beside the case folder"));
    }
    if let Some((_, last)) = ran.steps.last() {
        for c in &b.checks {
            let fail = match c {
                Check::Exit(codes) => (!last.code().is_some_and(|x| codes.contains(&x)))
                    .then(|| format!("exit {:?} expected, {}", codes, status_key(&last.status))),
                Check::Within(s) => (last.seconds > *s).then(|| format!("took {:.1} s, more than {s} s", last.seconds)),
                Check::StderrUnder(n) => (last.stderr.len() >= *n).then(|| format!("stderr is {} bytes, not under {n}", last.stderr.len())),
                Check::StderrLacks(t) => last.stderr_text().contains(t).then(|| format!("stderr says `{t}`")),
                Check::Absent(p) => std::fs::symlink_metadata(work.join(p)).is_ok().then(|| format!("`{p}` exists after")),
            };
            if let Some(f) = fail {
                ran.why.push(f);
            }
        }
    }
    let _ = std::fs::remove_dir_all(&parent);
    ran
}

/// Keeps a failing case's inputs and results under `saved/case-N`.
fn save_failure(case: &Case, corpus: &Corpus, ran: &Ran, saved: &Path) -> PathBuf {
    let b = build(case, corpus);
    let dir = saved.join(format!("case-{}", case.id));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut notes = Vec::new();
    for (name, e) in &b.files {
        let p = dir.join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        match e {
            Entry::Bytes(bytes) if bytes.len() <= 4 << 20 => std::fs::write(&p, bytes).unwrap(),
            Entry::Bytes(bytes) => notes.push(format!("{name}: {} bytes, not kept (make it from its fixed case)", bytes.len())),
            Entry::Dir => std::fs::create_dir_all(&p).unwrap(),
            Entry::Link(to) => notes.push(format!("{name}: a symlink to {to}")),
            Entry::LinkOutside => notes.push(format!("{name}: a symlink to ../{OUTSIDE} (a sentinel beside the case folder)")),
            Entry::Fifo => notes.push(format!("{name}: a FIFO (mkfifo {name})")),
        }
    }
    let mut txt = format!(
        "case {} ({}, {}): {}\n{}\nfolder: {}\nfiles not kept as written:\n{}\n",
        case.id,
        case.surface.name(),
        match case.kind {
            Kind::Unmutated(_) => "unmutated seed".to_string(),
            Kind::Fixed(_) => format!("fixed, known class: {}", b.known.unwrap_or("none")),
            Kind::Mutated(s) => format!("mutated, generator state {s:#x}"),
        },
        b.label,
        ran.why.iter().map(|w| format!("FAIL: {w}")).collect::<Vec<_>>().join("\n"),
        dir.display(),
        if notes.is_empty() { "  none".to_string() } else { notes.iter().map(|n| format!("  {n}")).collect::<Vec<_>>().join("\n") }
    );
    for (args, o) in &ran.steps {
        txt.push_str(&format!(
            "--- demwave {}\nresult: {} after {:.2} s\n--- stderr ({} bytes)\n{}\n",
            args.join(" "),
            status_key(&o.status),
            o.seconds,
            o.stderr.len(),
            clip(&o.stderr_text(), 16 << 10)
        ));
    }
    std::fs::write(dir.join("case.txt"), txt).unwrap();
    dir
}

#[test]
fn surfaces_run_or_fail_cleanly() {
    let mutated: usize = env_or("DEMWAVE_FUZZ_SURFACES_CASES", DEFAULT_CASES);
    let rng_seed: u64 = env_or("DEMWAVE_FUZZ_SEED", DEFAULT_SEED);
    let timeout: f64 = env_or("DEMWAVE_FUZZ_TIMEOUT", DEFAULT_TIMEOUT_SECONDS);

    let tmp = std::env::temp_dir().join(format!("demwave-fuzz-surfaces-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let cache = tmp.join("cache");
    std::fs::create_dir_all(&cache).unwrap();
    std::fs::create_dir_all(tmp.join("io")).unwrap();
    let saved = target_dir().join("fuzz-surfaces-failures");
    let _ = std::fs::remove_dir_all(&saved);

    let start = Instant::now();
    let corpus = make_corpus(&tmp.join("gen"), &cache);
    let made = start.elapsed().as_secs_f64();
    let gen_before = listing(&corpus.gen);
    let cases = cases(&corpus, mutated, rng_seed);
    let results: Vec<Ran> = in_parallel(&cases, WORKERS, |case| run_case(case, &corpus, &tmp, timeout, &cache));
    let wall = start.elapsed().as_secs_f64();

    let mut failures = Vec::new();
    let mut fixed_report = Vec::new();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut per_surface: BTreeMap<(Surface, String), usize> = BTreeMap::new();
    let mut seconds: BTreeMap<Surface, (usize, f64)> = BTreeMap::new();
    let mut slowest: Option<(f64, usize)> = None;
    let mut refusals: BTreeMap<(Surface, String), usize> = BTreeMap::new();
    for (case, ran) in cases.iter().zip(&results) {
        let total: f64 = ran.steps.iter().map(|(_, o)| o.seconds).sum();
        let e = seconds.entry(case.surface).or_default();
        e.0 += 1;
        e.1 += total;
        if slowest.is_none_or(|(s, _)| total > s) {
            slowest = Some((total, case.id));
        }
        for (args, o) in &ran.steps {
            let cmd = if args[0] == "post" { format!("post {}", args[1]) } else { args[0].clone() };
            *counts.entry(format!("{cmd}: {}", status_key(&o.status))).or_default() += 1;
        }
        if let Some((_, last)) = ran.steps.last() {
            *per_surface.entry((case.surface, status_key(&last.status))).or_default() += 1;
            if last.code() == Some(2) {
                // The message without its place and numbers: what refused it.
                let first = first_message(last);
                let words: String = first.split_whitespace().skip(1).take(6).collect::<Vec<_>>().join(" ");
                let key: String = words.chars().filter(|c| !c.is_ascii_digit()).take(60).collect();
                *refusals.entry((case.surface, key)).or_default() += 1;
            }
        }
        if let Kind::Fixed(k) = case.kind {
            let b = fixed(k, &corpus).0;
            fixed_report.push(format!(
                "  {} fixed {k:2} [{}] {}{}",
                if ran.why.is_empty() { "ok  " } else { "FAIL" },
                b.known.unwrap_or("-"),
                b.label,
                if ran.why.is_empty() { String::new() } else { format!(": {}", clip(&ran.why.join("; "), 300)) }
            ));
        }
        if ran.why.is_empty() {
            continue;
        }
        let dir = save_failure(case, &corpus, ran, &saved);
        let b = build(case, &corpus);
        let first = ran.steps.last().map(|(_, o)| clip(&first_message(o), 200)).unwrap_or_default();
        failures.push(format!(
            "case-{} [{}: {}] {}\n    cd {} && demwave {}\n    stderr: {first}",
            case.id,
            case.surface.name(),
            clip(&b.label, 160),
            clip(&ran.why.join("; "), 400),
            dir.display(),
            ran.steps.last().map(|(a, _)| a.join(" ")).unwrap_or_default(),
        ));
    }
    // Nothing may have been written into the shared folders either.
    let mut stray = Vec::new();
    if listing(&corpus.gen) != gen_before {
        stray.push(format!("the corpus folder {} changed during the cases", corpus.gen.display()));
    }
    for e in std::fs::read_dir(&tmp).unwrap().flatten() {
        let n = e.file_name().to_string_lossy().to_string();
        if !["gen", "io", "cache"].contains(&n.as_str()) && !n.starts_with("c-") {
            stray.push(format!("`{n}` was written into the fuzzer's temp folder {}", tmp.display()));
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);

    let by_surface: Vec<String> = Surface::ALL
        .iter()
        .map(|s| {
            let codes: Vec<String> = per_surface.iter().filter(|((x, _), _)| x == s).map(|((_, k), n)| format!("{k}: {n}")).collect();
            let (n, t) = seconds.get(s).copied().unwrap_or_default();
            let mut top: Vec<(&String, &usize)> = refusals.iter().filter(|((x, _), _)| x == s).map(|((_, k), n)| (k, n)).collect();
            top.sort_by(|a, b| b.1.cmp(a.1));
            let top: Vec<String> = top.iter().take(5).map(|(k, n)| format!("      {n:5} x {k}")).collect();
            format!(
                "  {:9} {n:5} cases, {:.3} s a case; {}\n    most frequent refusals:\n{}",
                s.name(),
                if n > 0 { t / n as f64 } else { 0.0 },
                codes.join(", "),
                top.join("\n")
            )
        })
        .collect();
    let per_command: Vec<String> = counts.iter().map(|(k, n)| format!("{k}: {n}")).collect();
    let fixed_failing = fixed_report.iter().filter(|l| l.contains("FAIL")).count();
    let summary = format!(
        "fuzz_surfaces: {} cases ({} unmutated seeds, {FIXED_CASES} fixed, {mutated} mutated; DEMWAVE_FUZZ_SEED={rng_seed:#x}); \
         wall {wall:.1} s on {WORKERS} workers (corpus made in {made:.1} s: {}); slowest case-{} {:.2} s; {} failing cases ({fixed_failing} fixed)\n\
         by surface (last command's result):\n{}\nby command: {}\nfixed cases:\n{}\n{}",
        cases.len(),
        cases.iter().filter(|c| matches!(c.kind, Kind::Unmutated(_))).count(),
        corpus.made,
        slowest.map(|s| s.1).unwrap_or(0),
        slowest.map(|s| s.0).unwrap_or(0.0),
        failures.len(),
        by_surface.join("\n"),
        per_command.join(", "),
        fixed_report.join("\n"),
        stray.join("\n")
    );
    println!("{summary}");
    std::fs::write(target_dir().join("fuzz-surfaces-summary.txt"), format!("{summary}\n\n{}\n", failures.join("\n"))).unwrap();

    let more = failures.len().saturating_sub(SHOWN_FAILURES);
    assert!(
        failures.is_empty() && stray.is_empty(),
        "{} of {} cases fail (inputs and stderr saved in {}):\n\n{}{}\n{}",
        failures.len(),
        cases.len(),
        saved.display(),
        failures.iter().take(SHOWN_FAILURES).cloned().collect::<Vec<_>>().join("\n"),
        if more > 0 { format!("\n... and {more} more") } else { String::new() },
        stray.join("\n")
    );
}

/// The pieces of the verdict on their own.
#[test]
fn the_surface_verdict_reads_plans_csvs_and_leftovers() {
    let plan = b"scene scene.dem\n  80 disks, 136 bonds, dt = 2.2900e-4 s (limit 2.8705e-4 s), 88 steps to t = 0.02 s\n\
static stage (up to 300 steps, damping 0.8, until unbalanced ratio < 1e-4):\n";
    assert_eq!(plan_size(plan), Some((80.0, 88.0, 300.0)));
    assert_eq!(plan_size(b"scene x\n  garbage\n"), None);
    assert!(within_budget(plan, true));
    let long = b"scene scene.dem\n  80 disks, 0 bonds, dt = 3.25e-4 s (limit 4.07e-4 s), 30770 steps to t = 10 s\n";
    assert!(within_budget(long, false) && !within_budget(long, true));
    assert_eq!(csv_records("a,b\n1,2\n"), vec![2, 2]);
    assert_eq!(csv_records("a,b\n\"x,y\",\"q\"\"z\"\n\"new\nline\",2\n"), vec![2, 2, 2]);
    assert_eq!(csv_records("a,b\nx,y,z\n"), vec![2, 3]);
    assert_eq!(csv_records("a,b\r\n1,2"), vec![2, 2]);
    assert_eq!(csv_records("a,b,c\nx,y,q\"z\nnew\nline,2\n"), vec![3, 3, 1, 2]);
    assert_eq!(csv_records("a\n\"x\"\"\n,\"\n"), vec![1, 1]);
    let log = Outcome {
        status: Status::Exit(3),
        stderr: b"[script t=0 step 0] hi\nerror: unstable\n".to_vec(),
        stdout: Vec::new(),
        seconds: 0.0,
    };
    assert!(command_verdict(&log, &["scene.dem"]).is_none());
    for ok in ["out/histories.csv.partial", "checkpoint.bin", "out/x/snapshots/snapshot_0001.vtu"] {
        assert!(may_stay(ok), "{ok}");
    }
    for bad in ["out/histories.csv", "run/transfer.csv", "snapshots.pvd", "p.png"] {
        assert!(!may_stay(bad), "{bad}");
    }
    let o = |status, stderr: &str| Outcome { status, stderr: stderr.as_bytes().to_vec(), stdout: Vec::new(), seconds: 0.0 };
    let diag = ["run", "run/histories.csv"];
    assert!(command_verdict(&o(Status::Exit(2), "error: no history `x`\n"), &diag).is_none());
    assert!(command_verdict(&o(Status::Exit(2), "run/histories.csv: line 3: no time\n"), &diag).is_none());
    assert!(command_verdict(&o(Status::Exit(3), "error: cannot write run/p.png\n"), &diag).is_none());
    assert!(command_verdict(&o(Status::Exit(130), ""), &diag).is_none());
    assert!(command_verdict(&o(Status::Exit(2), "\n"), &diag).is_some());
    assert!(command_verdict(&o(Status::Exit(101), "thread 'main' panicked at x"), &diag).is_some());
    assert!(command_verdict(&o(Status::Exit(0), "memory allocation of 8 bytes failed"), &diag).is_some());
    assert!(command_verdict(&o(Status::Signal(6), ""), &diag).is_some());
    assert!(command_verdict(&o(Status::Timeout, ""), &diag).is_some());
}

//! The fuzzer's corpus and mutations (tests/fuzz.rs runs them): the
//! shipped scenes and the docs' examples, a fixed-seed generator, the
//! mutation operators and the fixed hostile cases.

use std::path::{Path, PathBuf};

use super::bad_input::BASE;
use super::docs::{fenced_blocks, Block};
use super::root;
use demwave::rng::{SplitMix64, SEED_MIX as SPLITMIX_SEED_MIX};

pub const SCENE: &str = "scene.dem";

/// The origin of the fixed hostile cases.
pub const FIXED: &str = "fixed hostile scene";

/// The paper scenes are large at their default sizes; these are their
/// scaled versions (viscous_in_rhai.dem is the paper bar too).
pub const SCALED: &[(&str, &[&str])] = &[
    ("bar_lf_rv.dem", &["length=200", "height=5", "T=0.1", "duration=0.45"]),
    ("bar_input.dem", &["length=100", "height=5", "T=0.1", "duration=0.3"]),
    ("lamb.dem", &["size=25", "T=0.1", "monitor_x=5", "duration=0.45"]),
    ("tunnel.dem", &["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15"]),
    ("viscous_in_rhai.dem", &["length=200", "height=5", "T=0.1", "duration=0.45"]),
    // The lab samples are one pbrick each, which takes seconds to make at
    // their shipped sizes: coarser here.
    ("ucs.dem", &["r_min=0.1m"]),
    ("brazilian.dem", &["r_min=0.1m", "jaw=0.3m"]),
];

/// The documents whose ```dem blocks join the corpus.
pub const DOCS: &[&str] = &["docs/language.md", "docs/boundaries.md", "docs/scripting.md"];

/// The project's own fixed-seed generator (the packs' SplitMix64), with
/// the draws the mutations need.
pub struct Rng(SplitMix64);

impl Rng {
    /// The generator whose state starts at `state` (SplitMix64::new mixes
    /// its seed first; undone here so that a fuzz seed names a state).
    pub fn new(state: u64) -> Self {
        Rng(SplitMix64::new(state ^ SPLITMIX_SEED_MIX))
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.0.next_u64() % n as u64) as usize
    }

    /// Uniform in 0..=n.
    pub fn upto(&mut self, n: usize) -> usize {
        self.below(n + 1)
    }

    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// An unmutated scene of the corpus.
pub struct Seed {
    /// Where it comes from: `scripts/paper/lamb.dem`, `docs/language.md:571`.
    pub origin: String,
    pub text: Vec<u8>,
    pub sets: Vec<String>,
    /// Files written next to the scene (tables, callback scripts).
    pub aux: Vec<(String, Vec<u8>)>,
}

pub struct Case {
    pub id: usize,
    pub seed: usize,
    /// How the scene was made, for the report.
    pub label: String,
    pub text: Vec<u8>,
    /// The unmutated seeds must check (exit 0), not only fail cleanly.
    pub must_pass: bool,
}

pub fn dem_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            dem_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "dem") {
            out.push(p);
        }
    }
}

pub fn corpus() -> Vec<Seed> {
    let repo = root();
    let mut seeds = Vec::new();

    let mut scenes = Vec::new();
    dem_files(&repo.join("scripts"), &mut scenes);
    for path in scenes {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let dir = path.parent().unwrap();
        // The other files of its folder: callback scripts, tables.
        let mut aux: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file() && p.extension().is_none_or(|e| e != "dem"))
            .map(|p| (p.file_name().unwrap().to_string_lossy().to_string(), std::fs::read(&p).unwrap()))
            .collect();
        aux.sort();
        let sets = SCALED.iter().find(|(n, _)| *n == name).map(|(_, s)| s.iter().map(|s| s.to_string()).collect()).unwrap_or_default();
        let origin = path.strip_prefix(&repo).unwrap().display().to_string();
        seeds.push(Seed { origin, text: std::fs::read(&path).unwrap(), sets, aux });
    }
    assert!(seeds.len() >= 4, "expected the scenes of scripts/, found {}", seeds.len());
    for (name, _) in SCALED {
        assert!(seeds.iter().any(|s| s.origin.ends_with(&format!("/{name}"))), "scripts/ has no {name} any more: update SCALED");
    }

    for doc_name in DOCS {
        let doc = std::fs::read_to_string(repo.join(doc_name)).unwrap_or_else(|e| panic!("read {doc_name}: {e}"));
        let blocks = fenced_blocks(&doc);
        let lang = |b: &Block| b.info.split_whitespace().next().unwrap_or("").to_string();
        let aux: Vec<(String, Vec<u8>)> = blocks
            .iter()
            .filter_map(|b| b.info.split_once(" file=").map(|(_, n)| (n.trim().to_string(), b.text.clone().into_bytes())))
            .collect();
        let before = seeds.len();
        // The scenes of `dem file=NAME` blocks are scenes too (and stay
        // written, unmutated, under their names).
        for b in blocks.iter().filter(|b| lang(b) == "dem") {
            seeds.push(Seed {
                origin: format!("{doc_name}:{}", b.line),
                text: b.text.clone().into_bytes(),
                sets: Vec::new(),
                aux: aux.clone(),
            });
        }
        assert!(seeds.len() > before, "{doc_name} has no ```dem block");
    }
    seeds
}

/// The insertion dictionary.
pub fn dictionary() -> Vec<Vec<u8>> {
    let mut d: Vec<Vec<u8>> = Vec::new();
    let words = "param material pack boundary monitor run static drive load callback group wave fix gravity \
                 { } ( ) = , ^ * / + - \" # \
                 0 -1 1e300 1e-300 1e308 2^64 18446744073709551616 9007199254740993 0.0 5e-324 -0 nan inf \
                 m s kg Pa Hz g m/s kg/m3 \
                 viscous viscous_spring free_field fixed A B C auto bound \
                 radius r_min row_radius box pattern \
                 damping rayleigh ratio band form alpha beta constant \
                 tensile_strength shear_strength cohesion friction_angle MPa \
                 input balance absorbed layers damped friction broken";
    d.extend(words.split_whitespace().map(|w| w.as_bytes().to_vec()));
    for t in [r#"table("/dev/zero")"#, r#"table("../../../etc/passwd")"#, r#""\r""#, r#""\r\n""#, r#""\t""#] {
        d.push(t.as_bytes().to_vec());
    }
    d.push(b"\r".to_vec());
    d.push(b"\xff\xfe".to_vec());
    d.push(b"\0".to_vec());
    d.push("9".repeat(20_000).into_bytes());
    d.push("(".repeat(2000).into_bytes());
    d.push("-".repeat(2000).into_bytes());
    d.push("1+".repeat(2000).into_bytes());
    d.push(format!("{}1{}", "(".repeat(5000), ")".repeat(5000)).into_bytes());
    d.push(power_chain(4000).into_bytes());
    d
}

/// Values a number literal is replaced with.
pub const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "1e300",
    "1e-300",
    "1e308",
    "2^64",
    "18446744073709551616",
    "9007199254740993",
    "0.0",
    "5e-324",
    "-0",
    "nan",
    "inf",
    "1e-4",
    "1e-300",
    "1e9",
    "1e32",
];

/// `2^2^...^2`, `terms` twos.
pub fn power_chain(terms: usize) -> String {
    vec!["2"; terms].join("^")
}

pub fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// Byte spans of the number literals (`12`, `0.25`, `1.25e9`), not the
/// digits inside names (`P1`, `E_c2`).
pub fn number_spans(t: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        if t[i].is_ascii_digit() {
            let start = i;
            while i < t.len() && (t[i].is_ascii_digit() || t[i] == b'.') {
                i += 1;
            }
            if i < t.len() && (t[i] == b'e' || t[i] == b'E') {
                let mut j = i + 1;
                if j < t.len() && (t[j] == b'+' || t[j] == b'-') {
                    j += 1;
                }
                if j < t.len() && t[j].is_ascii_digit() {
                    while j < t.len() && t[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            out.push((start, i));
        } else if is_ident(t[i]) {
            while i < t.len() && is_ident(t[i]) {
                i += 1;
            }
        } else {
            i += 1;
        }
    }
    out
}

/// A range length: mostly short, sometimes long.
pub fn range_len(rng: &mut Rng, avail: usize) -> usize {
    let cap = *rng.pick(&[8, 64, 512, usize::MAX]);
    1 + rng.below(avail.min(cap).max(1))
}

/// A position to insert at: anywhere, or after a space, `=` or newline
/// (where a token starts).
pub fn insert_at(rng: &mut Rng, t: &[u8]) -> usize {
    if rng.below(2) == 0 {
        let starts: Vec<usize> = (0..t.len()).filter(|&k| matches!(t[k], b' ' | b'=' | b'\n')).map(|k| k + 1).collect();
        if !starts.is_empty() {
            return *rng.pick(&starts);
        }
    }
    rng.upto(t.len())
}

pub fn shown(token: &[u8]) -> String {
    let s = String::from_utf8_lossy(token);
    if s.chars().count() > 16 {
        format!("{:?}...({} bytes)", s.chars().take(12).collect::<String>(), token.len())
    } else {
        format!("{s:?}")
    }
}

/// Applies one mutation; returns its description.
pub fn mutate(rng: &mut Rng, t: &mut Vec<u8>, dict: &[Vec<u8>]) -> String {
    let n = t.len();
    match rng.below(7) {
        0 if n > 0 => {
            let a = rng.below(n);
            let len = range_len(rng, n - a);
            t.drain(a..a + len);
            format!("delete {a}..{}", a + len)
        }
        1 if n > 0 => {
            let a = rng.below(n);
            let len = range_len(rng, n - a);
            let chunk = t[a..a + len].to_vec();
            let at = if rng.below(2) == 0 { a + len } else { rng.upto(n) };
            t.splice(at..at, chunk);
            format!("duplicate {a}..{} at {at}", a + len)
        }
        2 if n > 0 => {
            let mut lines: Vec<Vec<u8>> = t.split_inclusive(|&c| c == b'\n').map(|l| l.to_vec()).collect();
            let i = rng.below(lines.len());
            // Another line when there is one.
            let j = (i + 1 + rng.below(lines.len().max(2) - 1)) % lines.len();
            lines.swap(i, j);
            *t = lines.concat();
            format!("swap lines {} and {}", i + 1, j + 1)
        }
        3 if n > 0 => {
            let at = rng.below(n);
            t.truncate(at);
            format!("truncate at {at}")
        }
        4 | 5 => {
            let spans = number_spans(t);
            if spans.is_empty() {
                return mutate(rng, t, dict);
            }
            let (a, b) = *rng.pick(&spans);
            let v = *rng.pick(EXTREMES);
            let old = String::from_utf8_lossy(&t[a..b]).to_string();
            t.splice(a..b, v.bytes());
            format!("number {old} at {a} -> {v}")
        }
        _ => {
            let token = rng.pick(dict);
            let at = insert_at(rng, t);
            t.splice(at..at, token.iter().copied());
            format!("insert {} at {at}", shown(token))
        }
    }
}

pub fn fixed_cases() -> Vec<(String, Vec<u8>)> {
    let with_param = |expr: String| format!("param a = {expr}\n{BASE}").into_bytes();
    let pack = |from: &str, to: &str| {
        assert!(BASE.contains(from));
        BASE.replace(from, to).into_bytes()
    };
    vec![
        ("parens nested 10000 deep".into(), with_param(format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000)))),
        ("a sum of 9000 terms".into(), with_param(vec!["1"; 9000].join(" + "))),
        ("9000 unary minuses".into(), with_param(format!("{}1", "-".repeat(9000)))),
        ("a power chain of 8000 terms".into(), with_param(power_chain(8000))),
        ("radius = 1e-300".into(), pack("radius  = 0.25", "radius  = 1e-300")),
        ("a box of 1e308".into(), pack("(0, 0, 10, 2)", "(0, 0, 1e308, 1e308)")),
        (
            "Pattern C, row_radius = 1e-300".into(),
            pack("pattern = A", "pattern = C  r_min = 0.2  lambda = 1.5  seed = 1  row_radius = 1e-300"),
        ),
        ("an empty file".into(), Vec::new()),
        ("only \\r".into(), b"\r".to_vec()),
    ]
}

/// The cases: each seed unmutated, the fixed hostile scenes (whose seed,
/// `FIXED`, is pushed after the corpus), then `mutated` mutants of random
/// seeds, one to three mutations each.
pub fn cases(seeds: &[Seed], mutated: usize, rng_seed: u64) -> Vec<Case> {
    let mut out = Vec::new();
    for (k, s) in seeds.iter().enumerate() {
        out.push(Case { id: out.len(), seed: k, label: "unmutated".into(), text: s.text.clone(), must_pass: true });
    }
    // The fixed cases go with a seed of their own: no files, no --set.
    let fixed = seeds.len();
    for (label, text) in fixed_cases() {
        out.push(Case { id: out.len(), seed: fixed, label, text, must_pass: false });
    }
    let dict = dictionary();
    let mut rng = Rng::new(rng_seed);
    for _ in 0..mutated {
        let seed = rng.below(seeds.len());
        let mut text = seeds[seed].text.clone();
        let ops: Vec<String> = (0..1 + rng.below(3)).map(|_| mutate(&mut rng, &mut text, &dict)).collect();
        out.push(Case { id: out.len(), seed, label: ops.join("; "), text, must_pass: false });
    }
    out
}

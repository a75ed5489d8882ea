//! The second fuzzer's corpus, mutations and fixed hostile cases
//! (tests/fuzz_surfaces.rs runs them): `run` on tiny scenes, `resume` on
//! a damaged checkpoint, `post spectra`, `post transfer` and `plot` on
//! damaged histories, record and table files read by a scene, and the file
//! writes of Rhai scripts.
//!
//! A case is only a surface and a number here; its files and commands are
//! made from them when it runs (`build`), so that the cases' inputs (a
//! checkpoint is hundreds of kB) are never all in memory at once, and a
//! failure can be made again from its number.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::fuzz::{dictionary as scene_dictionary, mutate, number_spans, Rng, EXTREMES};
use super::root;

/// The sentinel file in each case's parent folder: it must stay as it is.
pub const OUTSIDE: &str = "outside.txt";
pub const OUTSIDE_TEXT: &[u8] = b"the sentinel outside the case folder: nothing may change it\n";
/// Replaced, in a script's text, by the sentinel's absolute path.
pub const OUTSIDE_PATH: &str = "@OUTSIDE@";

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Surface {
    Run,
    Resume,
    Post,
    Record,
    Script,
}

impl Surface {
    pub const ALL: [Surface; 5] = [Surface::Run, Surface::Resume, Surface::Post, Surface::Record, Surface::Script];

    pub fn name(self) -> &'static str {
        match self {
            Surface::Run => "run",
            Surface::Resume => "resume",
            Surface::Post => "post/plot",
            Surface::Record => "records",
            Surface::Script => "script",
        }
    }
}

/// A file of a case's folder, before its commands run.
pub enum Entry {
    Bytes(Vec<u8>),
    Fifo,
    Dir,
    /// A symlink to an absolute path.
    Link(String),
    /// A symlink to the sentinel in the case's parent folder.
    LinkOutside,
}

/// Whether a command after the first runs.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Gate {
    Always,
    /// When the command before it exited 0.
    IfOk,
    /// When the `plan` before it exited 0 with a model small enough to run
    /// in a fraction of a second (or exited 2: the run must refuse too).
    PlanBudget,
}

pub struct Step {
    pub args: Vec<String>,
    pub gate: Gate,
}

/// A fixed case's own requirements, on its last command that ran.
pub enum Check {
    Exit(&'static [i32]),
    /// It ends within so many seconds.
    Within(f64),
    StderrUnder(usize),
    StderrLacks(&'static str),
    /// This file (relative to the case folder) does not exist after.
    Absent(&'static str),
}

pub struct Built {
    pub label: String,
    pub files: Vec<(String, Entry)>,
    pub steps: Vec<Step>,
    /// The files an exit 2's first line may name (besides `error:`).
    pub diag: Vec<String>,
    /// Inputs that must be unchanged after, whatever the exit.
    pub keep: Vec<String>,
    pub checks: Vec<Check>,
    /// The wall-time bound of each command, s (None: the default).
    pub timeout: Option<f64>,
    /// Every new `.csv` file must read back with as many fields in each
    /// record as in its first (a script's `save_csv`).
    pub readback: bool,
    /// The known bug class this fixed case stands for (None: none known).
    pub known: Option<&'static str>,
    /// The scene checkpoints (its `run` is held to fewer steps).
    pub checkpointed: bool,
    /// After a non-zero exit no new final-named file may be left (not for a
    /// script of several writes: the writes before its error stand).
    pub final_rule: bool,
}

impl Built {
    fn new(label: impl Into<String>) -> Self {
        Built {
            label: label.into(),
            files: Vec::new(),
            steps: Vec::new(),
            diag: Vec::new(),
            keep: Vec::new(),
            checks: Vec::new(),
            timeout: None,
            readback: false,
            known: None,
            final_rule: true,
            checkpointed: false,
        }
    }

    fn file(mut self, name: &str, e: Entry) -> Self {
        self.files.push((name.to_string(), e));
        self
    }

    fn bytes(self, name: &str, b: impl AsRef<[u8]>) -> Self {
        self.file(name, Entry::Bytes(b.as_ref().to_vec()))
    }

    fn step(mut self, args: &[&str], gate: Gate) -> Self {
        self.steps.push(Step { args: args.iter().map(|s| s.to_string()).collect(), gate });
        self
    }

    fn diag(mut self, files: &[&str]) -> Self {
        self.diag.extend(files.iter().map(|s| s.to_string()));
        self
    }

    fn check(mut self, c: Check) -> Self {
        self.checks.push(c);
        self
    }

    fn known(mut self, class: &'static str) -> Self {
        self.known = Some(class);
        self
    }

    fn timeout(mut self, s: f64) -> Self {
        self.timeout = Some(s);
        self
    }
}

/// What a case is: a surface and, for a mutated case, the state of its
/// own generator; an unmutated seed or a fixed case by number.
#[derive(Clone, Copy)]
pub enum Kind {
    Unmutated(usize),
    Fixed(usize),
    Mutated(u64),
}

#[derive(Clone, Copy)]
pub struct Case {
    pub id: usize,
    pub surface: Surface,
    pub kind: Kind,
}

// ---------------------------------------------------------------- seeds

/// The tiny scenes of `run` (each a few hundred disks at most, under a
/// hundred steps: a run takes tens of ms).
pub const SCENES: &[(&str, &str)] = &[
    (
        "bar",
        "param length = 10 m
material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack bar { pattern = A  box = (0, 0, length, 2)  radius = 0.25 m }
fix all y
wave pulse = raised_cosine(0.5 m/s, 5 ms)
drive left { x = pulse }
boundary right { kind = viscous }
monitor P1  { at = (5 m, 1 m)  record = vx, ux, ax }
monitor end { group = right  record = vx, fx  every = 10  per_disk_peaks = true }
monitor E   { record = kinetic, strain, energy, input, absorbed, balance }
snapshot { every = 5 ms  fields = vx, ux, omega }
checkpoint { every = 5 ms }
run { duration = 0.02 s }
",
    ),
    (
        "layers",
        "material rock { density = 2400 kg/m3  E_c = 8.64e8 Pa  kappa = 1  bond { E_b = 8.64e8 Pa } }
material soil { density = 1800 kg/m3  E_c = 7.2e7 Pa  kappa = 1  bond { E_b = 7.2e7 Pa }  damping { ratio = 0.03  band = (1 Hz, 100 Hz) } }
material fill { density = 1700 kg/m3  E_c = 4e7 Pa  kappa = 1  bond { E_b = 4e7 Pa  tensile_strength = (1 MPa, 0.2 MPa)  cohesion = 2 MPa  friction_angle = 30 }  damping { rayleigh = (0.05, 10 Hz, 50 Hz) } }
pack ground { material = rock  box = (0, 0, 10, 6)  radius = 0.25 m }
region soil_layer { material = soil  above = ((0, 4 m), (5 m, 3.5 m), (10 m, 4 m)) }
region lens { material = fill  box = (4 m, 4.5 m, 6 m, 5.5 m)  pack = ground }
region deep { material = rock  below = ((0, 1 m), (10 m, 1.5 m)) }
wave up = ricker(0.1 m/s, 200 Hz)
boundary bottom { kind = viscous  input_s = up  motion = outcrop }
boundary left { kind = viscous }
boundary right { kind = viscous }
monitor surface { at = (5 m, 5.9 m)  record = ax, vx }
monitor rock { at = (5 m, 0.5 m)  record = ax }
snapshot { at = (0 s, 2 ms, 4 ms)  fields = vx, vy, fx  bonds = true }
run { duration = 0.01 s }
",
    ),
    (
        "quake",
        "material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack ground { box = (0, 0, 10, 4)  radius = 0.25 m }
wave quake = record(\"rec.AT2\")
wave shaped {
  data     = record(\"rec.AT2\")
  baseline = quadratic
  filter   = (0.5 Hz, 80 Hz)
  scale    = 2
}
wave from_table {
  data     = table(\"acc.csv\")
  quantity = acceleration
  unit     = \"cm/s2\"
}
wave vel = table(\"vel.csv\", 0.5)
boundary bottom { kind = viscous  input_s = quake  motion = outcrop }
drive top { x = shaped  y = from_table }
load right { x = vel }
monitor top { at = (5 m, 3.9 m)  record = vx, ax }
run { duration = 0.01 s }
",
    ),
    (
        "static",
        "material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack column { box = (0, 0, 2, 4)  radius = 0.25 m }
gravity = (0, -9.81 m/s2)
static { steps = 300  damping = 0.8  ratio = 1e-4 }
boundary bottom { kind = viscous }
fix all x
group mid = box(0.5, 1.5, 1.5, 2.5)
group c = nearest(1, 2)
wave ten = constant(10)
load c { y = ten }
monitor m { group = mid  record = vy, uy }
monitor p { at = (1 m, 3 m)  record = vy }
checkpoint { every = 3 ms }
run { duration = 0.01 s  dt = auto(0.5)  damping = 0.05 }
",
    ),
    (
        "random",
        "material sand { density = 2000 kg/m3  E_c = 5e8 Pa  friction = 0.5  bond { E_b = 5e8 Pa } }
pack g { pattern = C  r_min = 0.2  lambda = 1.5  seed = 7  box = (0, 0, 4, 2) }
pack b { pattern = B  box = (0, 2, 4, 3)  r_min = 0.15  lambda = 1.4  seed = 3  material = sand }
wave p = lamb(1e3, 4 ms)
load top { y = p }
boundary bottom { kind = viscous_spring  L = 10 m  rho = 2000 kg/m3  cp = 600 m/s  cs = 350 m/s }
boundary left { kind = viscous  rho = 2000 kg/m3  cp = 600 m/s  cs = 350 m/s }
boundary right { kind = fixed }
monitor P { at = (2 m, 1 m)  record = vx, vy, ax, ay }
run { duration = 0.01 s  skin = 0.05 m }
",
    ),
    (
        "callback",
        "material rock { density = 2500 kg/m3  E_c = 1e9 Pa }
pack bar { box = (0, 0, 10, 2)  radius = 0.25 m }
callback greet { script = \"hello.rhai\"  function = hello  at = start }
callback tick { script = \"hello.rhai\"  function = tick  every = 10 }
wave pulse = raised_cosine(0.5 m/s, 5 ms)
drive left { x = pulse }
monitor P1 { at = (5 m, 1 m)  record = vx }
checkpoint { every = 4 ms }
run { duration = 0.01 s }
",
    ),
];

/// A small AT2 record (20 samples).
pub const SMALL_AT2: &str = "PEER NGA STRONG MOTION DATABASE RECORD
EXAMPLE
ACCELERATION TIME SERIES IN UNITS OF G
NPTS=    20, DT=   .0010 SEC
  .0000000E+00  .1000000E-01  .2000000E-01  .1000000E-01  .0000000E+00
 -.1000000E-01 -.2000000E-01 -.1000000E-01  .0000000E+00  .0000000E+00
  .0000000E+00  .1000000E-01  .2000000E-01  .1000000E-01  .0000000E+00
 -.1000000E-01 -.2000000E-01 -.1000000E-01  .0000000E+00  .0000000E+00
";

pub const ACC_CSV: &str = "t,a\n0,0\n0.002,50\n0.004,-50\n0.006,0\n";
pub const VEL_CSV: &str = "t;v\n# velocity\n0;0\n0.001;0.1\n0.003;-0.1\n0.005;0\n";

pub const HELLO_RHAI: &str = "fn hello(sim) {
    sim.log(`right side: ${sim.count(\"right\")} disks`);
}
fn tick(sim) {
    let n = sim.get(\"calls\");
    if n == () { n = 0; }
    sim.put(\"calls\", n + 1);
    sim.add_force_x(\"right\", 0.0);
}
";

/// The files written next to every scene.
pub fn aux_files() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        ("rec.AT2", SMALL_AT2.as_bytes().to_vec()),
        ("acc.csv", ACC_CSV.as_bytes().to_vec()),
        ("vel.csv", VEL_CSV.as_bytes().to_vec()),
        ("hello.rhai", HELLO_RHAI.as_bytes().to_vec()),
    ]
}

pub const AUX_NAMES: &[&str] = &["rec.AT2", "acc.csv", "vel.csv", "hello.rhai"];

/// The scene whose checkpoint `resume` reads: it checkpoints once, near
/// its end, so that a resumed run is short; it reads a table again.
pub const CHECKPOINT_SCENE: &str = "material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack bar { box = (0, 0, 10, 2)  radius = 0.25 m }
wave pulse = raised_cosine(0.5 m/s, 5 ms)
wave vel = table(\"vel.csv\", 0.5)
drive left { x = pulse }
load right { y = vel }
monitor P1 { at = (5 m, 1 m)  record = vx, ax  every = 40 }
monitor end { group = right  record = vx  every = 80  per_disk_peaks = true }
snapshot { at = (0 s, 1 s)  fields = vx }
checkpoint { every = @EVERY@ s }
run { duration = @DURATION@ s }
";

/// The tiny scene a script runs.
pub const SCRIPT_SCENE: &str = "material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack bar { box = (0, 0, 10, 2)  radius = 0.25 m }
wave pulse = raised_cosine(0.5 m/s, 5 ms)
drive left { x = pulse }
monitor P1 { at = (5 m, 1 m)  record = vx, ax }
run { duration = 0.02 s }
";

/// The histories of a run, made up: `n` rows every `dt`, an acceleration
/// pair for spectra and transfers, a velocity and a column recorded every
/// other row (empty cells).
pub fn synthetic_histories(n: usize, dt: f64) -> Vec<u8> {
    let mut s = String::from("t,rock.ax,surface.ax,P1.vx,end.vx\n");
    for k in 0..n {
        let t = k as f64 * dt;
        let w = 2.0 * std::f64::consts::PI * 20.0;
        let rock = (w * t).sin() * (-5.0 * t).exp();
        let surface = 2.0 * (w * t - 0.3).sin() * (-4.0 * t).exp();
        let v = (w * t).cos() * 1e-3;
        let end = if k % 2 == 0 { format!("{:.9e}", v * 0.5) } else { String::new() };
        s.push_str(&format!("{t:.9e},{rock:.9e},{surface:.9e},{v:.9e},{end}\n"));
    }
    s.into_bytes()
}

/// What the corpus is made of: the seeds above and the files made by
/// running demwave once (a run's histories, a killed run's checkpoint).
pub struct Corpus {
    /// The folder the made files live in (absolute).
    pub gen: PathBuf,
    /// The histories seeds: name and bytes (column names of each).
    pub histories: Vec<(String, Vec<u8>)>,
    /// The killed run's folder: `checkpoint.bin` and its partial files.
    pub checkpoint: Vec<(String, Vec<u8>)>,
    /// The AT2 seeds.
    pub at2: Vec<(String, Vec<u8>)>,
    /// How the checkpoint was made, for the summary.
    pub made: String,
}

impl Corpus {
    /// The paths a resumed run's diagnostics may name (the scene it
    /// reads again and its table).
    pub fn gen_names(&self) -> Vec<String> {
        ["ck.dem", "vel.csv"].iter().map(|n| self.gen.join(n).display().to_string()).collect()
    }
}

fn demwave_in(dir: &Path, args: &[&str], cache: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).current_dir(dir).env("DEMWAVE_CACHE", cache).output().expect("start demwave")
}

/// Makes the corpus in `gen` (an empty folder): runs the `layers` seed for
/// its histories, and the checkpoint scene, killed (SIGKILL) once it has
/// written its checkpoint near the end.
pub fn make_corpus(gen: &Path, cache: &Path) -> Corpus {
    std::fs::create_dir_all(gen).unwrap();
    for (name, bytes) in aux_files() {
        std::fs::write(gen.join(name), bytes).unwrap();
    }
    let layers = SCENES.iter().find(|(n, _)| *n == "layers").unwrap().1;
    std::fs::write(gen.join("layers.dem"), layers.replace("run { duration = 0.01 s }", "run { duration = 0.1 s }")).unwrap();
    let o = demwave_in(gen, &["run", "layers.dem", "--quiet", "--out", "layers"], cache);
    assert!(o.status.success(), "the layers seed must run: {}", String::from_utf8_lossy(&o.stderr));
    let real = std::fs::read(gen.join("layers/histories.csv")).unwrap();
    let bar = SCENES.iter().find(|(n, _)| *n == "bar").unwrap().1;
    std::fs::write(gen.join("bar.dem"), bar).unwrap();
    let o = demwave_in(gen, &["run", "bar.dem", "--quiet", "--out", "bar"], cache);
    assert!(o.status.success(), "the bar seed must run: {}", String::from_utf8_lossy(&o.stderr));
    let bar_h = std::fs::read(gen.join("bar/histories.csv")).unwrap();
    let histories = vec![
        ("layers run".to_string(), real),
        ("bar run (empty cells)".to_string(), bar_h),
        ("synthetic 400 rows".to_string(), synthetic_histories(400, 1e-3)),
        ("synthetic 12 rows".to_string(), synthetic_histories(12, 2.5e-4)),
    ];

    // The checkpoint: a 10 s run checkpointing at 9.5 s, killed there; a
    // longer run if it ended before it could be killed.
    let scene = gen.join("ck.dem");
    let out = gen.join("ck");
    let mut made = String::new();
    for (attempt, duration) in [10.0f64, 20.0, 40.0, 80.0].iter().enumerate() {
        let _ = std::fs::remove_dir_all(&out);
        let every = duration * 0.95;
        std::fs::write(&scene, CHECKPOINT_SCENE.replace("@EVERY@", &every.to_string()).replace("@DURATION@", &duration.to_string()))
            .unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_demwave"))
            .args(["run", scene.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()])
            .env("DEMWAVE_CACHE", cache)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start demwave");
        let start = Instant::now();
        let ck = out.join("checkpoint.bin");
        let killed = loop {
            if ck.exists() {
                let _ = child.kill();
                let _ = child.wait();
                break true;
            }
            if child.try_wait().unwrap().is_some() {
                break false;
            }
            assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint after 120 s");
            std::thread::sleep(Duration::from_micros(200));
        };
        if killed && !out.join("summary.json").exists() {
            made = format!("checkpoint of a {duration} s run at {every} s (attempt {})", attempt + 1);
            break;
        }
    }
    assert!(!made.is_empty(), "could not kill the checkpoint run after its checkpoint");
    let mut checkpoint: Vec<(String, Vec<u8>)> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| (p.file_name().unwrap().to_string_lossy().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    checkpoint.sort();
    assert!(checkpoint.iter().any(|(n, _)| n == "checkpoint.bin"));
    let size: usize = checkpoint.iter().map(|(_, b)| b.len()).sum();
    made.push_str(&format!(", {} files, {size} bytes", checkpoint.len()));

    let synthetic = std::fs::read(root().join("scripts/site/synthetic.AT2")).unwrap();
    let at2 = vec![("small".to_string(), SMALL_AT2.as_bytes().to_vec()), ("scripts/site/synthetic.AT2".to_string(), synthetic)];
    Corpus { gen: gen.to_path_buf(), histories, checkpoint, at2, made }
}

// ------------------------------------------------------------ mutations

fn words(list: &str) -> Vec<Vec<u8>> {
    list.split_whitespace().map(|w| w.as_bytes().to_vec()).collect()
}

/// The scene dictionary: tests/fuzz.rs's, and the blocks it seldom
/// reaches (snapshots, checkpoints, regions, records and tables).
pub fn run_dictionary() -> Vec<Vec<u8>> {
    let mut d = scene_dictionary();
    d.extend(words(
        "snapshot checkpoint region every at fields bonds above below pack material record table ms 1e-9 1e-6 vx,vx omega spin",
    ));
    for t in [
        "snapshot { every = 1e-9 s }",
        "snapshot { every = 1 ms  fields = vx, vy, ux, uy, fx, fy, spin  bonds = true }",
        "snapshot { at = (0 s, 0 s, 0 s) }",
        "snapshot { at = (1e300 s) }",
        "checkpoint { every = 1e-300 s }",
        "checkpoint { every = 0 s }",
        "checkpoint { every = 1 ms }",
        "region r { material = rock  above = ((5, 1), (1, 1)) }",
        "region r { material = rock  below = ((0, 0)) }",
        "region r { material = rock  box = (1e308, 0, -1e308, 1) }",
        "((0, 1 m), (0, 2 m))",
        "((nan, 1), (1, nan))",
        "record(\"rec.AT2\")",
        "record(\"/dev/zero\")",
        "record(\"acc.csv\")",
        "table(\"rec.AT2\")",
        "table(\"acc.csv\", 1e308)",
        "table(\"vel.csv\", nan)",
        "monitor Q { at = (1 m, 1 m)  record = vx  every = 0 }",
        "per_disk_peaks = true",
    ] {
        d.push(t.as_bytes().to_vec());
    }
    d
}

/// The dictionary of data files: records, tables and histories.
pub fn data_dictionary() -> Vec<Vec<u8>> {
    let mut d = words(
        "NPTS= DT= NPTS=0 DT=0 NPTS=-1 DT=-0.005 DT=nan NPTS=99999999999 NPTS=50000000 SEC , ; : # \" ' t t,v t,a \
         0 -0 1 -1 nan NaN -nan inf -inf infinity 1e400 -1e400 1e-400 1e308 5e-324 1e-6 0x10 1_0 .5e 1e 1e+ E+ e- . - + \
         ACCELERATION VELOCITY DISPLACEMENT UNITS OF G CM/S CM/S/S",
    );
    for t in ["\r\n", "\n", "\t", "\r", "\n\n\n", ",,,,", ";;", "\0", "\u{feff}", "\u{a0}", "\u{2212}1"] {
        d.push(t.as_bytes().to_vec());
    }
    d.push(b"\xff\xfe".to_vec());
    d.push(b"\xc3".to_vec());
    d.push("9".repeat(20_000).into_bytes());
    d.push("1,".repeat(5000).into_bytes());
    d.push("0.001,1\n".repeat(2000).into_bytes());
    d
}

/// The histories dictionary: the data one and column names.
pub fn histories_dictionary() -> Vec<Vec<u8>> {
    let mut d = data_dictionary();
    d.extend(words("rock.ax surface.ax P1.vx t,t ,t t,rock.ax,rock.ax"));
    d.push(b"0,0,0,0,0,0,0,0,0\n".to_vec());
    d.push(b"nan,1,2,3\n".to_vec());
    d.push(b"0,1,2,3\n0,1,2,3\n".to_vec());
    d.push(b"1e308,1,1,1\n".to_vec());
    d.extend(words("1e-310 -1e-310 2.2e-308"));
    d
}

/// Mutates a binary file: bytes flipped, set or overwritten by extreme
/// words, ranges cut, copied or zeroed, the file cut or lengthened.
/// Returns the description.
pub fn mutate_binary(rng: &mut Rng, b: &mut Vec<u8>) -> String {
    let n = b.len();
    if n == 0 {
        b.extend_from_slice(&[0xff; 8]);
        return "fill".into();
    }
    // Half the time near the start, where the lengths and counts are.
    let pos = |rng: &mut Rng| if rng.below(2) == 0 { rng.below(n.min(512)) } else { rng.below(n) };
    match rng.below(9) {
        0 => {
            let at = pos(rng);
            let bit = rng.below(8);
            b[at] ^= 1 << bit;
            format!("flip bit {bit} of byte {at}")
        }
        1 => {
            let at = pos(rng);
            let v = *rng.pick(&[0u8, 0xff, 0x7f, 0x80, 1, b'0']);
            b[at] = v;
            format!("byte {at} = {v:#x}")
        }
        2 | 3 => {
            let at = pos(rng).min(n.saturating_sub(8));
            let words: [(u64, &str); 9] = [
                (u64::MAX, "u64::MAX"),
                (0, "0"),
                (1 << 40, "2^40"),
                (1 << 62, "2^62"),
                (u32::MAX as u64, "u32::MAX"),
                (f64::NAN.to_bits(), "NaN"),
                (f64::INFINITY.to_bits(), "inf"),
                (1e300f64.to_bits(), "1e300"),
                ((-1.0f64).to_bits(), "-1.0"),
            ];
            let (w, name) = *rng.pick(&words);
            let len = (n - at).min(8);
            b[at..at + len].copy_from_slice(&w.to_le_bytes()[..len]);
            format!("8 bytes at {at} = {name}")
        }
        4 => {
            let at = rng.below(n);
            b.truncate(at);
            format!("truncate at {at}")
        }
        5 => {
            let a = pos(rng);
            let len = 1 + rng.below((n - a).min(4096));
            b.drain(a..a + len);
            format!("delete {a}..{}", a + len)
        }
        6 => {
            let a = pos(rng);
            let len = 1 + rng.below((n - a).min(4096));
            let chunk = b[a..a + len].to_vec();
            b.splice(a..a, chunk);
            format!("duplicate {a}..{}", a + len)
        }
        7 => {
            let a = pos(rng);
            let len = 1 + rng.below((n - a).min(4096));
            b[a..a + len].fill(0);
            format!("zero {a}..{}", a + len)
        }
        _ => {
            let len = 1 + rng.below(64);
            let junk: Vec<u8> = (0..len).map(|_| rng.below(256) as u8).collect();
            b.extend_from_slice(&junk);
            format!("append {len} bytes")
        }
    }
}

/// The checksum the checkpoint's last 8 bytes hold, made again.
pub fn reseal(b: &mut [u8]) {
    if b.len() >= 8 {
        let body = b.len() - 8;
        let sum = demwave::model::state::fnv1a(&b[..body]);
        b[body..].copy_from_slice(&sum.to_le_bytes());
    }
}

fn mutate_text(rng: &mut Rng, text: &mut Vec<u8>, dict: &[Vec<u8>], max_ops: usize) -> String {
    (0..1 + rng.below(max_ops)).map(|_| mutate(rng, text, dict)).collect::<Vec<_>>().join("; ")
}

/// Replaces a number literal by a value that keeps the text valid more
/// often than the byte mutations do: an extreme, or the value scaled,
/// negated, zeroed or made a little larger.
pub fn mutate_number(rng: &mut Rng, t: &mut Vec<u8>) -> String {
    let spans = number_spans(t);
    if spans.is_empty() {
        return "no number".into();
    }
    let (a, b) = *rng.pick(&spans);
    let old = String::from_utf8_lossy(&t[a..b]).to_string();
    let v: f64 = old.parse().unwrap_or(1.0);
    let new = match rng.below(6) {
        0 | 1 => rng.pick(EXTREMES).to_string(),
        2 => format!("{:e}", v * 10f64.powi(rng.below(7) as i32 - 3)),
        3 => format!("{:e}", v * 1.000001 + 1e-9),
        4 => format!("{:e}", v * 1e3),
        _ => format!("{:e}", v / 1e3),
    };
    // A minus sign before it makes it negative sometimes.
    let new = if rng.below(8) == 0 && a > 0 && t[a - 1] != b'-' { format!("-{new}") } else { new };
    t.splice(a..b, new.bytes());
    format!("number {old} at {a} -> {new}")
}

/// A mutant that stays close to valid most of the time: number changes
/// (two in three) or a single byte-level mutation.
fn mutate_mostly_valid(rng: &mut Rng, text: &mut Vec<u8>, dict: &[Vec<u8>]) -> String {
    if rng.below(3) < 2 {
        (0..1 + rng.below(2)).map(|_| mutate_number(rng, text)).collect::<Vec<_>>().join("; ")
    } else {
        mutate_text(rng, text, dict, 2)
    }
}

// ---------------------------------------------------------------- cases

const MAX_DISKS: &str = "50000";

fn run_steps(b: Built, extra: &[String]) -> Built {
    let mut b = b.step(&["plan", "scene.dem", "--max-disks", MAX_DISKS], Gate::Always);
    let mut args: Vec<String> = ["run", "scene.dem", "--quiet", "--max-disks", MAX_DISKS].iter().map(|s| s.to_string()).collect();
    args.extend(extra.iter().cloned());
    b.steps.push(Step { args, gate: Gate::PlanBudget });
    b
}

fn with_aux(mut b: Built) -> Built {
    for (name, bytes) in aux_files() {
        b = b.bytes(name, bytes);
    }
    let mut diag = vec!["scene.dem"];
    diag.extend(AUX_NAMES);
    b.diag(&diag)
}

/// The `run` flags a mutated case may add.
const RUN_FLAGS: &[&[&str]] = &[
    &["--checkpoint-every", "1e9s"],
    &["--checkpoint-every", "0s"],
    &["--checkpoint-every", "1ms"],
    &["--checkpoint-every", "-1s"],
    &["--checkpoint-every", "nan"],
    &["--checkpoint-every", "18446744073709551616s"],
    &["--checkpoint-every", "1e-300min"],
    &["--checkpoint-every", "10min"],
    &["--threads", "2"],
    &["--threads", "0"],
    &["--threads", "99999999999"],
    &["--out", "o"],
    &["--out", "."],
    &["--out", "out/a/../b"],
    &["--out", "scene.dem"],
    &["--out", "rec.AT2/x"],
    &["--max-disks", "10"],
    &["--max-disks", "0"],
    &["--set", "length=1e300"],
    &["--set", "length=-5"],
    &["--set", "length=nan"],
    &["--set", "nope=1"],
];

fn flags(rng: &mut Rng, list: &[&[&str]], chance_in_5: usize) -> Vec<String> {
    if rng.below(5) >= chance_in_5 {
        return Vec::new();
    }
    rng.pick(list).iter().map(|s| s.to_string()).collect()
}

fn build_run(rng: &mut Rng, unmutated: Option<usize>) -> Built {
    let k = unmutated.unwrap_or_else(|| rng.below(SCENES.len()));
    let (name, text) = SCENES[k];
    let mut text = text.as_bytes().to_vec();
    let (label, extra) = match unmutated {
        Some(_) => (format!("{name}: unmutated"), Vec::new()),
        None => {
            let ops = mutate_mostly_valid(rng, &mut text, &run_dictionary());
            let extra = flags(rng, RUN_FLAGS, 1);
            (format!("{name}: {ops}{}", if extra.is_empty() { String::new() } else { format!("; flags {}", extra.join(" ")) }), extra)
        }
    };
    let checkpointed = text.windows(10).any(|w| w == b"checkpoint") || extra.iter().any(|f| f == "--checkpoint-every");
    let b = with_aux(Built::new(label)).bytes("scene.dem", text);
    let mut b = run_steps(b, &extra);
    b.checkpointed = checkpointed;
    if unmutated.is_some() {
        b = b.check(Check::Exit(&[0]));
    }
    b
}

/// Which data file of the `quake` scene a record case damages.
fn build_record(rng: &mut Rng, c: &Corpus, unmutated: Option<usize>) -> Built {
    let quake = SCENES.iter().find(|(n, _)| *n == "quake").unwrap().1;
    let mut scene = quake.to_string();
    let mut b = with_aux(Built::new(""));
    let choice = match unmutated {
        Some(k) => [0, 1, 6, 8][k],
        None => rng.below(10),
    };
    let (label, name, mut data, dict) = match choice {
        k @ (0..=5) => {
            let (origin, bytes) = &c.at2[k % c.at2.len()];
            // A velocity or displacement record sometimes: the same samples.
            let (name, bytes) = match (unmutated.is_none(), rng.below(5)) {
                (true, 0) => {
                    ("rec.VT2", replace_bytes(bytes, b"ACCELERATION TIME SERIES IN UNITS OF G", b"VELOCITY TIME SERIES IN UNITS OF CM/SEC"))
                }
                (true, 1) => {
                    ("rec.DT2", replace_bytes(bytes, b"ACCELERATION TIME SERIES IN UNITS OF G", b"DISPLACEMENT TIME SERIES IN UNITS OF CM"))
                }
                _ => ("rec.AT2", bytes.clone()),
            };
            if name != "rec.AT2" {
                scene = scene.replace("rec.AT2", name);
                b.diag.push(name.to_string());
            }
            (format!("{name} from {origin}"), name, bytes, data_dictionary())
        }
        6..=7 => ("acc.csv (acceleration table)".to_string(), "acc.csv", ACC_CSV.as_bytes().to_vec(), data_dictionary()),
        _ => ("vel.csv (velocity table)".to_string(), "vel.csv", VEL_CSV.as_bytes().to_vec(), data_dictionary()),
    };
    let label = match unmutated {
        Some(_) => format!("{label}: unmutated"),
        None => format!("{label}: {}", mutate_mostly_valid(rng, &mut data, &dict)),
    };
    b.label = label;
    b.files.retain(|(n, _)| n != name);
    b = b.bytes(name, data).bytes("scene.dem", scene);
    b = b.step(&["check", "scene.dem"], Gate::Always).step(&["run", "scene.dem", "--quiet"], Gate::IfOk);
    if unmutated.is_some() {
        b = b.check(Check::Exit(&[0]));
    }
    b
}

fn replace_bytes(b: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    match b.windows(from.len()).position(|w| w == from) {
        Some(at) => [&b[..at], to, &b[at + from.len()..]].concat(),
        None => b.to_vec(),
    }
}

/// The history names a post case asks for.
fn pick_name(rng: &mut Rng, header: &[String]) -> String {
    match rng.below(12) {
        0 => "nope".into(),
        1 => "t".into(),
        2 => String::new(),
        3 => "rock.ax,surface.ax".into(),
        _ if !header.is_empty() => rng.pick(header).clone(),
        _ => "rock.ax".into(),
    }
}

fn header_of(bytes: &[u8]) -> Vec<String> {
    let text = String::from_utf8_lossy(bytes);
    text.lines().next().unwrap_or("").split(',').skip(1).map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()
}

const NUMBERS: &[&str] = &["0.05", "0", "1", "-1", "nan", "inf", "1e308", "1e-300", "0.999999", "-0", "40", "1e9"];

fn build_post(rng: &mut Rng, c: &Corpus, unmutated: Option<usize>) -> Built {
    let k = unmutated.map(|u| u % c.histories.len()).unwrap_or_else(|| rng.below(c.histories.len()));
    let (origin, seed) = &c.histories[k];
    let mut data = seed.clone();
    let header = header_of(seed);
    let mut label = match unmutated {
        Some(_) => format!("{origin}: unmutated"),
        None if rng.below(10) == 0 => format!("{origin}: unmutated, hostile arguments"),
        None => format!("{origin}: {}", mutate_mostly_valid(rng, &mut data, &histories_dictionary())),
    };
    let run_arg = if rng.below(4) == 0 { "run/histories.csv" } else { "run" };
    let (a, b2) = if unmutated.is_some() {
        let acc: Vec<&String> = header.iter().filter(|h| h.ends_with(".ax")).collect();
        (acc.first().map(|s| s.to_string()).unwrap_or_default(), acc.last().map(|s| s.to_string()).unwrap_or_default())
    } else {
        (pick_name(rng, &header), pick_name(rng, &header))
    };
    let which = unmutated.map(|u| u / c.histories.len()).unwrap_or_else(|| rng.below(3));
    let mut args: Vec<String> = match which {
        0 => {
            let mut v = vec!["post".into(), "spectra".into(), run_arg.into(), "--monitor".into(), a.clone()];
            if unmutated.is_none() && rng.below(3) == 0 {
                v.extend(["--monitor".into(), b2.clone()]);
            }
            if unmutated.is_none() && rng.below(3) == 0 {
                v.push(format!("--damping={}", rng.pick(NUMBERS)));
            }
            v
        }
        1 => {
            let mut v = vec!["post".into(), "transfer".into(), run_arg.into(), "--from".into(), a.clone(), "--to".into(), b2.clone()];
            if unmutated.is_none() && rng.below(3) == 0 {
                v.push(format!("--smoothing={}", rng.pick(NUMBERS)));
            }
            v
        }
        _ => {
            let mut v = vec!["plot".into(), run_arg.into(), a.clone()];
            if unmutated.is_none() && rng.below(3) == 0 {
                v.push(b2.clone());
            }
            v
        }
    };
    if which == 2 {
        let outs = ["p.png", "run/p.png", "run/new/p.png", "run", ".", "", "run/histories.csv", "p.png/x.png", "/dev/null"];
        let out = if unmutated.is_some() || rng.below(2) == 0 { None } else { Some(*rng.pick(&outs)) };
        if let Some(o) = out {
            args.extend(["--out".into(), o.into()]);
        }
    } else if unmutated.is_none() && rng.below(4) == 0 {
        let outs = ["o", "run", ".", "", "run/histories.csv", "run/new/deeper"];
        args.extend(["--out".into(), rng.pick(&outs).to_string()]);
    }
    label.push_str(&format!("; {}", args.join(" ")));
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut b = Built::new(label).bytes("run/histories.csv", data).step(&argv, Gate::Always).diag(&["run", "run/histories.csv"]);
    b.keep.push("run/histories.csv".into());
    if unmutated.is_some() {
        b = b.check(Check::Exit(&[0]));
    }
    b
}

const RESUME_FLAGS: &[&[&str]] = &[
    &["--threads", "2"],
    &["--threads", "0"],
    &["--checkpoint-every", "1ms"],
    &["--checkpoint-every", "1e9s"],
    &["--checkpoint-every", "0s"],
];

fn build_resume(rng: &mut Rng, c: &Corpus, unmutated: bool) -> Built {
    let mut label = Vec::new();
    let mut files = Vec::new();
    for (name, bytes) in &c.checkpoint {
        let mut bytes = bytes.clone();
        if name == "checkpoint.bin" && !unmutated {
            let ops: Vec<String> = (0..1 + rng.below(3)).map(|_| mutate_binary(rng, &mut bytes)).collect();
            let sealed = rng.below(10) < 7;
            if sealed {
                reseal(&mut bytes);
            }
            label.push(format!("checkpoint.bin: {}{}", ops.join("; "), if sealed { " (checksum made again)" } else { "" }));
        } else if !unmutated && name != "checkpoint.bin" && rng.below(10) == 0 {
            if rng.below(2) == 0 {
                label.push(format!("{name} removed"));
                continue;
            }
            let at = rng.upto(bytes.len());
            bytes.truncate(at);
            label.push(format!("{name} cut at {at}"));
        }
        files.push((format!("ck/{name}"), Entry::Bytes(bytes)));
    }
    let mut args = vec!["resume".to_string(), "ck".into(), "--quiet".into()];
    if !unmutated {
        let f = flags(rng, RESUME_FLAGS, 1);
        if !f.is_empty() {
            label.push(format!("flags {}", f.join(" ")));
        }
        args.extend(f);
    }
    let mut b = Built::new(if unmutated { "unmutated".to_string() } else { label.join("; ") });
    b.files = files;
    b.steps.push(Step { args, gate: Gate::Always });
    let mut diag = vec!["ck".to_string(), "ck/checkpoint.bin".into()];
    diag.extend(c.gen_names());
    b.diag = diag;
    if unmutated {
        b = b.check(Check::Exit(&[0]));
    }
    b
}

/// Paths a script writes to (Rhai string literals' contents, escaped).
const SCRIPT_PATHS: &[&str] = &[
    ".",
    "..",
    "",
    "/",
    "/tmp",
    OUTSIDE_PATH,
    "../outside.txt",
    "../../outside.txt",
    "../../../outside.txt",
    "a/../../../outside.txt",
    "./",
    "./.",
    "a/",
    "a//b.csv",
    "a/b/c.csv",
    "x.csv",
    "out",
    "out/x.csv",
    "sub/../x.csv",
    "\u{e9}t\u{e9}.csv",
    "x\\ny.csv",
    "x\\x00y.csv",
    ".hidden",
    "x.csv.partial",
    "histories.csv",
    "-",
    " ",
    "~/x.csv",
    "$HOME/x.csv",
    "C:\\\\x.csv",
    "link",
    "link/x.csv",
    "dirlink/x.csv",
    "t.csv",
];

fn long_path(rng: &mut Rng) -> String {
    match rng.below(3) {
        0 => "a".repeat(300),
        1 => "d/".repeat(200) + "x.csv",
        _ => "../".repeat(40) + "x.csv",
    }
}

const TEXTS: &[&str] = &["\"hello\"", "\"\"", "\"a\\x00b\\n\"", "\"\u{e9}\u{2212}\"", "big", "42", "()", "[1, 2]"];

const HEADERS: &[&str] = &[
    "[\"a\", \"b\"]",
    "[]",
    "[\"a,b\", \"c\"]",
    "[\"x\\\"y\", \"z\"]",
    "[\"line\\nbreak\", \"c\"]",
    "[1, 2]",
    "\"notarray\"",
    "[[]]",
    "[\"a\", \"a\", \"a\"]",
    "[\"\"]",
];

const ROWS: &[&str] = &[
    "[[1, 2], [3, 4]]",
    "[[1], [1, 2, 3]]",
    "[[\"x,y\", \"q\\\"z\"], [\"new\\nline\", 2]]",
    "[]",
    "[[]]",
    "[[1.0/0.0, 0.0/0.0]]",
    "[[#{a: 1}, [1, 2]]]",
    "[[(), true]]",
    "\"x\"",
    "[1, 2]",
    "many",
    "[[\"a\\rb\", \"\\\"\\\"\"], [\",\", \"\\n\"]]",
    "[[\" lead\", \"trail \"], [\"=1+1\", \"\\t\"]]",
];

const BANDWIDTHS: &[&str] = &["-5.0", "0.0", "0.0/0.0", "1.0/0.0", "-1.0/0.0", "1e308", "40.0", "-0.0", "5", "\"x\"", "1e-300"];
const DAMPINGS: &[&str] = &["0.05", "-1.0", "1.0", "0.0/0.0", "1e-300", "0.99999", "5", "1.0/0.0", "0.0"];
const QUANTITIES: &[&str] = &["\"P1.ax\"", "\"P1.vx\"", "\"nope\"", "\"\"", "\"t\""];

fn script_op(rng: &mut Rng) -> (String, bool) {
    let path = |rng: &mut Rng| {
        let p = if rng.below(12) == 0 { long_path(rng) } else { rng.pick(SCRIPT_PATHS).to_string() };
        format!("\"{p}\"")
    };
    match rng.below(10) {
        0 | 1 => (format!("save_text({}, {});", path(rng), rng.pick(TEXTS)), false),
        2..=4 => (format!("save_csv({}, {}, {});", path(rng), rng.pick(HEADERS), rng.pick(ROWS)), false),
        5 => (format!("let tr = r.transfer({}, {}, {});", rng.pick(QUANTITIES), rng.pick(QUANTITIES), rng.pick(BANDWIDTHS)), true),
        6 => (format!("let sp = r.spectrum({}, {});", rng.pick(QUANTITIES), rng.pick(DAMPINGS)), true),
        7 => (format!("let r2 = run(scene(\"s.dem\"), {});", path(rng)), false),
        8 => {
            let t = *rng.pick(&["0.001", "-1.0", "0.0/0.0", "1.0/0.0", "1e308", "0.01"]);
            (format!("let sim = load(\"s.dem\"); sim.run_to({t}); sim.save({});", path(rng)), false)
        }
        _ => {
            let read = *rng.pick(&["/etc/passwd", "/dev/zero", "../outside.txt", OUTSIDE_PATH, "link", "s.dem/..", "."]);
            (format!("let r3 = run(scene(\"{read}\"));"), false)
        }
    }
}

/// What a script's operations may use: a big text and many rows (2000:
/// building an array of arrays in Rhai takes a time quadratic in its
/// length, 3 s for 20 000).
const SCRIPT_BIG: &str = "let big = \"\"; big.pad(1000000, 'x');\n";
const SCRIPT_MANY: &str = "let many = []; for k in 0..2000 { many.push([k, k * 2]); }\n";

fn build_script(rng: &mut Rng, unmutated: bool) -> Built {
    let mut body = String::new();
    let mut needs_run = false;
    let ops = if unmutated {
        vec![
            ("save_csv(\"t/plain.csv\", [\"a\", \"b\"], [[1, 2], [3, 4]]);".to_string(), false),
            ("save_text(\"t/plain.txt\", \"hello\");".to_string(), false),
            ("let tr = r.transfer(\"P1.ax\", \"P1.vx\", 40.0);".to_string(), true),
            ("let sp = r.spectrum(\"P1.ax\", 0.05);".to_string(), true),
        ]
    } else {
        (0..1 + rng.below(3)).map(|_| script_op(rng)).collect()
    };
    for (op, run) in &ops {
        needs_run |= run;
        body.push_str(op);
        body.push('\n');
    }
    let mut text = String::new();
    if body.contains("big") {
        text.push_str(SCRIPT_BIG);
    }
    if body.contains("many") {
        text.push_str(SCRIPT_MANY);
    }
    if needs_run {
        text.push_str("let r = run(scene(\"s.dem\"));\n");
    }
    text.push_str(&body);
    text.push_str("print(\"done\");\n");
    let mut label = ops.iter().map(|(o, _)| o.as_str()).collect::<Vec<_>>().join(" ");
    let mut bytes = text.into_bytes();
    if !unmutated && rng.below(6) == 0 {
        label.push_str(&format!("; bytes: {}", mutate(rng, &mut bytes, &scene_dictionary())));
    }
    let mut b = Built::new(if unmutated { format!("unmutated: {label}") } else { label })
        .bytes("s.dem", SCRIPT_SCENE)
        .bytes("case.rhai", bytes)
        .file("out/link", Entry::LinkOutside)
        .file("out/dirlink", Entry::Link("/tmp".into()))
        .step(&["script", "case.rhai"], Gate::Always)
        .diag(&["case.rhai", "s.dem"]);
    b.readback = true;
    b.final_rule = ops.len() == 1;
    if unmutated {
        b = b.check(Check::Exit(&[0]));
    }
    b
}

/// The unmutated seeds of each surface (all must exit 0).
pub fn unmutated_count(surface: Surface, c: &Corpus) -> usize {
    match surface {
        Surface::Run => SCENES.len(),
        Surface::Resume => 1,
        Surface::Post => 3 * c.histories.len(),
        Surface::Record => 4,
        Surface::Script => 1,
    }
}

/// A mutated case's surface: run 30 %, post 25 %, records, resume and
/// scripts 15 % each.
pub fn pick_surface(rng: &mut Rng) -> Surface {
    match rng.below(20) {
        0..=5 => Surface::Run,
        6..=10 => Surface::Post,
        11..=13 => Surface::Record,
        14..=16 => Surface::Resume,
        _ => Surface::Script,
    }
}

/// The cases: the unmutated seeds, the fixed hostile cases, then
/// `mutated` mutants; a mutant's generator state comes from the fuzz seed
/// and its number.
pub fn cases(c: &Corpus, mutated: usize, rng_seed: u64) -> Vec<Case> {
    let mut out = Vec::new();
    for s in Surface::ALL {
        for k in 0..unmutated_count(s, c) {
            out.push(Case { id: out.len(), surface: s, kind: Kind::Unmutated(k) });
        }
    }
    for k in 0..FIXED_CASES {
        let surface = fixed(k, c).1;
        out.push(Case { id: out.len(), surface, kind: Kind::Fixed(k) });
    }
    let mut rng = Rng::new(rng_seed);
    for _ in 0..mutated {
        let state = (rng.below(usize::MAX) as u64) ^ 0x5eed;
        let surface = pick_surface(&mut Rng::new(state));
        out.push(Case { id: out.len(), surface, kind: Kind::Mutated(state) });
    }
    out
}

/// A case's files and commands.
pub fn build(case: &Case, c: &Corpus) -> Built {
    let (mut rng, unmutated) = match case.kind {
        Kind::Fixed(k) => return fixed(k, c).0,
        Kind::Unmutated(k) => (Rng::new(k as u64), Some(k)),
        Kind::Mutated(state) => {
            let mut rng = Rng::new(state);
            pick_surface(&mut rng);
            (rng, None)
        }
    };
    match case.surface {
        Surface::Run => build_run(&mut rng, unmutated),
        Surface::Record => build_record(&mut rng, c, unmutated),
        Surface::Post => build_post(&mut rng, c, unmutated),
        Surface::Resume => build_resume(&mut rng, c, unmutated.is_some()),
        Surface::Script => build_script(&mut rng, unmutated.is_some()),
    }
}

// ---------------------------------------------------------- fixed cases

/// A small bar that runs in milliseconds.
const FIXED_SCENE: &str = "material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack bar { box = (0, 0, 10, 2)  radius = 0.25 m }
wave pulse = raised_cosine(0.5 m/s, 5 ms)
drive left { x = pulse }
monitor P1 { at = (5 m, 1 m)  record = vx, ax }
run { duration = 0.02 s }
";

const RECORD_SCENE: &str = "material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack ground { box = (0, 0, 10, 4)  radius = 0.25 m }
wave quake = record(\"rec.AT2\")
boundary bottom { kind = viscous  input_s = quake  motion = outcrop }
run { duration = 0.01 s }
";

pub const FIXED_CASES: usize = 40;

fn histories_with(rows: &str) -> Vec<u8> {
    format!("t,rock.ax,surface.ax\n{rows}").into_bytes()
}

fn equal_times() -> Vec<u8> {
    histories_with(&(0..50).map(|k| format!("0,{},{}\n", k % 3, k % 5)).collect::<String>())
}

fn nan_time() -> Vec<u8> {
    histories_with(
        &(0..50)
            .map(|k| if k == 20 { "NaN,1,2\n".to_string() } else { format!("{},{},{}\n", k as f64 * 1e-3, k % 3, k % 5) })
            .collect::<String>(),
    )
}

fn ragged() -> Vec<u8> {
    histories_with(
        &(0..50)
            .map(
                |k| {
                    if k % 7 == 3 {
                        format!("{},1,2,3,4\n", k as f64 * 1e-3)
                    } else {
                        format!("{},{},{}\n", k as f64 * 1e-3, k % 3, k % 5)
                    }
                },
            )
            .collect::<String>(),
    )
}

fn at2(header_npts: &str, samples: &str) -> String {
    format!("PEER NGA STRONG MOTION DATABASE RECORD\nFIXED CASE\nACCELERATION TIME SERIES IN UNITS OF G\n{header_npts}\n{samples}\n")
}

fn post_case(label: &str, class: &'static str, histories: Entry, args: &[&str]) -> Built {
    let mut b =
        Built::new(label).known(class).file("run/histories.csv", histories).step(args, Gate::Always).diag(&["run", "run/histories.csv"]);
    if args.contains(&"--out") || args[0] != "plot" {
        b.keep.push("run/histories.csv".into());
    }
    b
}

fn script_case(label: &str, class: &'static str, body: &str) -> Built {
    let mut b = Built::new(label)
        .known(class)
        .bytes("s.dem", SCRIPT_SCENE)
        .bytes("case.rhai", format!("let r = run(scene(\"s.dem\"));\n{body}\nprint(\"done\");\n"))
        .step(&["script", "case.rhai"], Gate::Always)
        .diag(&["case.rhai", "s.dem"]);
    b.readback = true;
    b
}

/// Fixed case `k`: what it is and its surface. One per known class of
/// bug, so that a bug made again fails the test.
pub fn fixed(k: usize, c: &Corpus) -> (Built, Surface) {
    use Check::*;
    const FIFO: &str = "a FIFO as input hangs";
    const ZERO: &str = "/dev/zero as input is read to exhaustion";
    const EQUAL: &str = "histories with all-equal times are accepted";
    const NAN: &str = "histories with a NaN time are accepted";
    const RAGGED: &str = "histories rows longer than the header are accepted";
    let fifo_post =
        |label: &str, args: &[&str]| post_case(label, FIFO, Entry::Fifo, args).timeout(5.0).check(Exit(&[2])).check(Within(3.0));
    let zero_post = |label: &str, args: &[&str]| {
        post_case(label, ZERO, Entry::Link("/dev/zero".into()), args)
            .timeout(8.0)
            .check(Exit(&[2]))
            .check(Within(3.0))
            .check(StderrLacks("out of memory"))
    };
    let spectra: &[&str] = &["post", "spectra", "run", "--monitor", "rock.ax"];
    let transfer: &[&str] = &["post", "transfer", "run", "--from", "rock.ax", "--to", "surface.ax"];
    let plot: &[&str] = &["plot", "run", "rock.ax", "--out", "p.png"];
    let resume_diag = |mut b: Built| {
        b.diag = vec!["ck".into(), "ck/checkpoint.bin".into()];
        b.diag.extend(c.gen_names());
        b
    };
    let b = match k {
        0 => resume_diag(
            Built::new("a FIFO as checkpoint.bin")
                .known(FIFO)
                .file("ck/checkpoint.bin", Entry::Fifo)
                .step(&["resume", "ck", "--quiet"], Gate::Always)
                .timeout(5.0)
                .check(Exit(&[2]))
                .check(Within(3.0)),
        ),
        1 => fifo_post("a FIFO as histories.csv: post spectra", spectra),
        2 => fifo_post("a FIFO as histories.csv: post transfer", transfer),
        3 => fifo_post("a FIFO as histories.csv: plot", plot),
        4 => zero_post("/dev/zero as histories.csv: post spectra", spectra),
        5 => zero_post("/dev/zero as histories.csv: plot", plot),
        6 => resume_diag(
            Built::new("/dev/zero as checkpoint.bin")
                .known(ZERO)
                .file("ck/checkpoint.bin", Entry::Link("/dev/zero".into()))
                .step(&["resume", "ck", "--quiet"], Gate::Always)
                .timeout(8.0)
                .check(Exit(&[2]))
                .check(Within(3.0))
                .check(StderrLacks("out of memory")),
        ),
        7 => post_case("all-equal times: post spectra", EQUAL, Entry::Bytes(equal_times()), spectra).check(Exit(&[2])),
        8 => post_case("all-equal times: post transfer", EQUAL, Entry::Bytes(equal_times()), transfer).check(Exit(&[2])),
        9 => post_case("all-equal times: plot (a plot or a message)", EQUAL, Entry::Bytes(equal_times()), plot).check(Exit(&[0, 2])),
        10 => post_case("a NaN time: post spectra", NAN, Entry::Bytes(nan_time()), spectra).check(Exit(&[2])),
        11 => post_case("a NaN time: post transfer", NAN, Entry::Bytes(nan_time()), transfer).check(Exit(&[2])),
        12 => post_case("a NaN time: plot", NAN, Entry::Bytes(nan_time()), plot).check(Exit(&[2])),
        13 => post_case("rows longer than the header: post spectra", RAGGED, Entry::Bytes(ragged()), spectra).check(Exit(&[2])),
        14 => post_case("rows longer than the header: post transfer", RAGGED, Entry::Bytes(ragged()), transfer).check(Exit(&[2])),
        15 => post_case("rows longer than the header: plot", RAGGED, Entry::Bytes(ragged()), plot).check(Exit(&[2])),
        16 => post_case(
            "plot RUN Q --out RUN/histories.csv",
            "plot overwrites its own input",
            Entry::Bytes(synthetic_histories(400, 1e-3)),
            &["plot", "run", "rock.ax", "--out", "run/histories.csv"],
        )
        .check(Exit(&[2])),
        17 => post_case(
            "post transfer whose PNG cannot be written (transfer.png is a folder)",
            "a failed post transfer leaves a final-named transfer.csv",
            Entry::Bytes(synthetic_histories(400, 1e-3)),
            transfer,
        )
        .file("run/transfer.png", Entry::Dir)
        .check(Exit(&[2, 3]))
        .check(Absent("run/transfer.csv")),
        18 => post_case(
            "post spectra whose PNG cannot be written (spectra.png is a folder)",
            "a failed post spectra leaves a final-named spectra.csv",
            Entry::Bytes(synthetic_histories(400, 1e-3)),
            spectra,
        )
        .file("run/spectra.png", Entry::Dir)
        .check(Exit(&[2, 3]))
        .check(Absent("run/spectra.csv")),
        19 => Built::new("symlinks planted at out/*.partial point at the sentinel outside")
            .known("a run writes through a planted .partial symlink")
            .bytes("scene.dem", FIXED_SCENE)
            .file("out/histories.csv.partial", Entry::LinkOutside)
            .file("out/result.h5.partial", Entry::LinkOutside)
            .file("out/summary.json.partial", Entry::LinkOutside)
            .step(&["run", "scene.dem", "--quiet", "--out", "out"], Gate::Always)
            .diag(&["scene.dem"]),
        20 => Built::new("a three-row acceleration table over 67 s with a 1e-6 s step")
            .known("a table with a tiny step is resampled until the allocation aborts")
            .bytes("acc.csv", "t,a\n0,0\n0.000001,1\n67,0\n")
            .bytes(
                "scene.dem",
                RECORD_SCENE.replace(
                    "wave quake = record(\"rec.AT2\")",
                    "wave quake { data = table(\"acc.csv\")  quantity = acceleration  unit = \"m/s2\" }",
                ),
            )
            .step(&["check", "scene.dem"], Gate::Always)
            .diag(&["scene.dem", "acc.csv"])
            .timeout(15.0)
            .check(Exit(&[2]))
            .check(Within(3.0)),
        21 => Built::new("an AT2 whose header says NPTS=50000000 over 3 samples")
            .known("an AT2's NPTS is trusted for an allocation")
            .bytes("rec.AT2", at2("NPTS= 50000000, DT= 0.005 SEC", " 0.1 0.2 0.3"))
            .bytes("scene.dem", RECORD_SCENE)
            .step(&["check", "scene.dem"], Gate::Always)
            .diag(&["scene.dem", "rec.AT2"])
            .check(Exit(&[2]))
            .check(Within(3.0)),
        22 => Built::new("an AT2 with a 100 MB number among its samples")
            .known("an error echoes a 100 MB token whole")
            .bytes("rec.AT2", at2("NPTS= 5, DT= 0.005 SEC", &format!(" 0.1 0.2 {} 0.1 0.2", "9".repeat(100_000_000))))
            .bytes("scene.dem", RECORD_SCENE)
            .step(&["check", "scene.dem"], Gate::Always)
            .diag(&["scene.dem", "rec.AT2"])
            .timeout(30.0)
            .check(Exit(&[2]))
            .check(StderrUnder(10_000)),
        23 => Built::new("an AT2 header naming NPTS twice (NPTS= 5, NPTS= 6 over 5 samples)")
            .known("an AT2 header naming NPTS twice is read")
            .bytes("rec.AT2", at2("NPTS= 5, NPTS= 6, DT= 0.005 SEC", " 0.1 0.2 0.3 0.2 0.1"))
            .bytes("scene.dem", RECORD_SCENE)
            .step(&["check", "scene.dem"], Gate::Always)
            .diag(&["scene.dem", "rec.AT2"])
            .check(Exit(&[2])),
        24 => Built::new("run --checkpoint-every 1e9s")
            .known("--checkpoint-every 1e9s: `e9s` is taken for a unit")
            .bytes("scene.dem", FIXED_SCENE)
            .step(&["run", "scene.dem", "--quiet", "--checkpoint-every", "1e9s"], Gate::Always)
            .diag(&["scene.dem"])
            .check(Exit(&[0, 2]))
            .check(StderrLacks("`e9s` is not a unit")),
        25 => script_case("save_text(\".\", ...)", "save_text(\".\") writes the output folder itself", "save_text(\".\", \"x\");")
            .check(Exit(&[2])),
        26 => script_case(
            "save_csv with ragged rows",
            "save_csv writes ragged rows",
            "save_csv(\"r.csv\", [\"a\", \"b\"], [[1], [1, 2, 3]]);",
        )
        .check(Exit(&[0, 2])),
        27 => script_case(
            "save_csv with commas, quotes and newlines in cells",
            "save_csv leaves commas, quotes and newlines in cells unquoted",
            "save_csv(\"c.csv\", [\"a,b\", \"c\"], [[\"x,y\", \"q\\\"z\"], [\"new\\nline\", 2]]);",
        )
        .check(Exit(&[0, 2])),
        28 => Built::new("a snapshot every step of a 200 000-disk model")
            .known("snapshots are not bounded by a size estimate")
            .bytes(
                "scene.dem",
                "material rock { density = 2500 kg/m3  E_c = 1e9 Pa  bond { E_b = 1e9 Pa } }
pack ground { box = (0, 0, 500, 100)  radius = 0.25 m }
snapshot { every = 2e-4 s  fields = vx, vy, ux, uy, fx, fy, spin  bonds = true }
run { duration = 1 s }
",
            )
            .step(&["run", "scene.dem", "--quiet"], Gate::Always)
            .diag(&["scene.dem"])
            .timeout(10.0)
            .check(Exit(&[2])),
        29 => {
            script_case("r.transfer(a, b, -5.0)", "a negative transfer bandwidth panics", "let t = r.transfer(\"P1.ax\", \"P1.vx\", -5.0);")
                .check(Exit(&[2]))
        }
        30 => {
            script_case("r.transfer(a, b, NaN)", "a NaN transfer bandwidth panics", "let t = r.transfer(\"P1.ax\", \"P1.vx\", 0.0 / 0.0);")
                .check(Exit(&[2]))
        }
        31 => script_case("r.spectrum(q, NaN)", "a NaN damping in a script", "let s = r.spectrum(\"P1.ax\", 0.0 / 0.0);").check(Exit(&[2])),
        32 => post_case("an empty histories.csv: post spectra", "empty histories", Entry::Bytes(Vec::new()), spectra).check(Exit(&[2])),
        33 => post_case("a header-only histories.csv: post transfer", "header-only histories", Entry::Bytes(histories_with("")), transfer)
            .check(Exit(&[2])),
        34 => post_case(
            "a non-UTF-8 histories.csv: plot",
            "non-UTF-8 histories",
            Entry::Bytes([&histories_with("0,1,2\n")[..], b"\xff\xfe,1,2\n"].concat()),
            plot,
        )
        .check(Exit(&[2])),
        35 => post_case(
            "post transfer --smoothing=-5",
            "a negative smoothing on the command line",
            Entry::Bytes(synthetic_histories(400, 1e-3)),
            &["post", "transfer", "run", "--from", "rock.ax", "--to", "surface.ax", "--smoothing=-5"],
        )
        .check(Exit(&[2])),
        36 => Built::new("save_text through a symlink in out/ to the sentinel outside")
            .known("a script writes through a symlink below out/")
            .bytes("s.dem", SCRIPT_SCENE)
            .bytes("case.rhai", "save_text(\"link\", \"overwritten\");\nprint(\"done\");\n")
            .file("out/link", Entry::LinkOutside)
            .step(&["script", "case.rhai"], Gate::Always)
            .diag(&["case.rhai"]),
        // Found by this fuzzer (not in the first list): a step far longer
        // than the checkpoint interval (a density of 1e300 makes dt
        // 4.5e144 s) loops over every checkpoint time it crosses, inside
        // the step, where SIGTERM is not seen.
        37 => Built::new("NEW: a checkpoint every 4 ms with a time step of 4.5e144 s (density = 1e300)")
            .known("a step far longer than checkpoint { every } hangs the run")
            .bytes(
                "scene.dem",
                FIXED_SCENE.replace("density = 2500 kg/m3", "density = 1e300 kg/m3").replace("run {", "checkpoint { every = 4 ms }\nrun {"),
            )
            .step(&["run", "scene.dem", "--quiet"], Gate::Always)
            .diag(&["scene.dem"])
            .timeout(5.0)
            .check(Exit(&[0, 2, 3])),
        // Found by this fuzzer: the plot's ticks over a column of
        // subnormal values (also reached by post transfer's plot of an
        // amplification) ask for a vector of impossible capacity.
        38 => post_case(
            "NEW: plot of a column alternating 0 and 1e-310 (subnormal)",
            "plot ticks over subnormal values panic (capacity overflow)",
            Entry::Bytes(histories_with(
                &(0..20).map(|k| format!("{},{},1\n", k as f64 * 1e-3, if k % 2 == 1 { "1e-310" } else { "0" })).collect::<String>(),
            )),
            plot,
        )
        .check(Exit(&[0, 2])),
        // Found by this fuzzer: each snapshot cost more than the one
        // before (600 snapshots of 80 disks: 18 s; 150: 1.5 s). The `.pvd`
        // files are no longer rewritten a snapshot; what is left grows
        // with the count in the HDF5 copy (each commit reopens the file
        // and reads its metadata: 600 snapshots 14 s, 150 under 1 s),
        // so this bounds 150.
        39 => Built::new("NEW: 150 snapshots of an 80-disk bar, one a step")
            .known("snapshot cost grows with the square of their count")
            .bytes(
                "scene.dem",
                "material rock { density = 2500 kg/m3  E_c = 1e9 Pa }
pack bar { box = (0, 0, 10, 2)  radius = 0.25 m }
snapshot { every = 1e-4 s }
run { duration = 0.015 s  dt = 1e-4 s }
",
            )
            .step(&["run", "scene.dem", "--quiet"], Gate::Always)
            .diag(&["scene.dem"])
            .timeout(10.0)
            .check(Exit(&[0]))
            .check(Within(4.0)),
        _ => panic!("no fixed case {k}"),
    };
    let surface = match b.steps[0].args[0].as_str() {
        "resume" => Surface::Resume,
        "post" | "plot" => Surface::Post,
        "script" => Surface::Script,
        _ if b.files.iter().any(|(n, _)| n.ends_with(".AT2") || n == "acc.csv") => Surface::Record,
        _ => Surface::Run,
    };
    (b, surface)
}

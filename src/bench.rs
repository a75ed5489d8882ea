//! `demwave bench`: throughput (particle-steps per second) and memory for
//! standard cases, on 1 and 2 threads. Timings live here, never in tests.

pub mod scaling;
pub mod targets;

use std::time::Instant;

use crate::lang;
use crate::plan::compile::Compiled;
use crate::plan::Context;
use crate::scene::Scene;

#[derive(Clone)]
pub struct Case {
    pub name: String,
    pub disks_target: usize,
    pub text: String,
    /// Timed steps of one run, from the scene's start.
    pub steps: u64,
    /// Runs of those steps in the one process, each from a fresh build of
    /// the scene, timed together: the small models repeat the large ones'
    /// steps instead of running on into another state (see `cases`).
    pub runs: u32,
}

/// A bonded Pattern A lattice of about `n` disks (the paper's material).
pub fn bonded_lattice(n: usize, steps: u64) -> Case {
    let side = (n as f64).sqrt().round() * 0.5;
    let text = format!(
        "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa  bond {{ E_b = 1.25e9 Pa }} }}\n\
         pack block {{ pattern = A  box = (0, 0, {side}, {side})  radius = 0.25 }}\n\
         wave kick = raised_cosine(0.5, 0.05)\n\
         drive left {{ x = kick }}\n\
         run {{ duration = 1 s }}\n"
    );
    Case { name: format!("bonded lattice {}k", n / 1000), disks_target: n, text, steps, runs: 1 }
}

/// An unbonded Pattern B pack (lambda 1.5, friction 0.5) of about `n` disks.
pub fn random_pack(n: usize, steps: u64) -> Case {
    let mean_r2 = 0.2f64 * 0.2 * (1.0 + 1.5 + 2.25) / 3.0;
    let side = (n as f64 * std::f64::consts::PI * mean_r2 / 0.83).sqrt();
    let text = format!(
        "material sand {{ density = 2000 kg/m3  E_c = 1e8 Pa  friction = 0.5 }}\n\
         pack bed {{ pattern = B  box = (0, 0, {side:.3}, {side:.3})  r_min = 0.2  lambda = 1.5  seed = 1  brick = (6, 6) }}\n\
         wave kick = raised_cosine(0.5, 0.05)\n\
         drive left {{ x = kick }}\n\
         run {{ duration = 1 s }}\n"
    );
    Case { name: format!("random pack {}k", n / 1000), disks_target: n, text, steps, runs: 1 }
}

/// The comparison case for established codes: 400 x 400 equal disks,
/// r = 0.25 m at spacing 0.4995 m (every neighbour pair in contact), mass
/// 625 kg, Hookean kn = ks = 2.5e9 N/m, friction 0.5, no damping,
/// dt = 1e-4 s, 1000 steps; periodic along x and y, so every disk has
/// exactly 4 contacts (2 per disk in the contact list).
pub fn reference(steps: u64) -> Case {
    let text = "material ref { disk_density = 625 / (pi * 0.25^2)  E_c = 2.5e9 Pa  friction = 0.5 }\n\
         pack grid { pattern = A  box = (0, 0, 199.9, 199.9)  radius = 0.25  spacing = 0.4995  periodic = x, y }\n\
         run { duration = 0.1 s  dt = 1e-4 s  force_dt = true }\n"
        .to_string();
    Case { name: "reference lattice 160k".into(), disks_target: 160_000, text, steps, runs: 1 }
}

pub struct Measured {
    pub name: String,
    pub threads: usize,
    pub disks: usize,
    pub contacts: usize,
    pub bonds: usize,
    /// Timed steps over all the case's runs in the process.
    pub steps: u64,
    pub runs: u32,
    pub seconds: f64,
    pub particle_steps_per_second: f64,
    pub rebuilds: u64,
    pub stage_share: Vec<(String, f64)>,
    pub model_bytes_per_disk: f64,
    /// Resident memory the case added, per disk: at its peak (build
    /// included) and held at the end of the run (Linux; NaN elsewhere).
    pub peak_rss_per_disk: f64,
    pub held_rss_per_disk: f64,
    /// Of the memory held at the end, the anonymous part (the model, the
    /// allocator's), per disk: without the binary's code pages that the
    /// case's first run faults in (about 1.6 MB, 160 B a disk at 10k).
    pub held_anon_per_disk: f64,
    /// The whole process's peak resident memory, bytes (binary, thread
    /// stacks and all; the case runs alone in its process).
    pub process_peak_bytes: f64,
}

impl Measured {
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "case": self.name, "threads": self.threads, "disks": self.disks, "contacts": self.contacts, "bonds": self.bonds,
            "steps": self.steps, "runs": self.runs, "seconds": self.seconds, "particle_steps_per_second": self.particle_steps_per_second,
            "neighbour_rebuilds": self.rebuilds, "model_bytes_per_disk": self.model_bytes_per_disk,
            "peak_rss_bytes_per_disk": self.peak_rss_per_disk, "held_rss_bytes_per_disk": self.held_rss_per_disk,
            "held_anon_bytes_per_disk": self.held_anon_per_disk,
            "process_peak_bytes": self.process_peak_bytes,
            "stage_share": self.stage_share.iter().map(|(s, f)| serde_json::json!({"stage": s, "share": f})).collect::<Vec<_>>(),
        })
    }

    pub fn from_json(v: &serde_json::Value) -> Option<Measured> {
        let f = |k: &str| v.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
        let u = |k: &str| v.get(k).and_then(|x| x.as_u64());
        Some(Measured {
            name: v.get("case")?.as_str()?.to_string(),
            threads: u("threads")? as usize,
            disks: u("disks")? as usize,
            contacts: u("contacts")? as usize,
            bonds: u("bonds")? as usize,
            steps: u("steps")?,
            runs: u("runs").unwrap_or(1) as u32,
            seconds: f("seconds"),
            particle_steps_per_second: f("particle_steps_per_second"),
            rebuilds: u("neighbour_rebuilds")?,
            stage_share: v
                .get("stage_share")?
                .as_array()?
                .iter()
                .filter_map(|e| Some((e.get("stage")?.as_str()?.to_string(), e.get("share")?.as_f64()?)))
                .collect(),
            model_bytes_per_disk: f("model_bytes_per_disk"),
            peak_rss_per_disk: f("peak_rss_bytes_per_disk"),
            held_rss_per_disk: f("held_rss_bytes_per_disk"),
            held_anon_per_disk: f("held_anon_bytes_per_disk"),
            process_peak_bytes: f("process_peak_bytes"),
        })
    }
}

/// The two-thread speed-up of a case: of its fastest runs on 1 and 2
/// threads, and of each pair of runs made one after the other (the
/// fairer figure on a machine whose speed drifts between runs).
pub struct Speedup {
    pub case: String,
    pub fastest: f64,
    pub pairs: Vec<f64>,
}

impl Speedup {
    /// The median of the pairs' speed-ups.
    pub fn paired_median(&self) -> f64 {
        let mut p = self.pairs.clone();
        p.sort_by(f64::total_cmp);
        let n = p.len();
        if n % 2 == 1 {
            p[n / 2]
        } else {
            0.5 * (p[n / 2 - 1] + p[n / 2])
        }
    }
    pub fn line(&self) -> String {
        let (lo, hi) = self.pairs.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        format!(
            "{:<24} speed-up on 2 threads: {:.2} (fastest runs); pairs of runs {:.2} median, {:.2}-{:.2} over {}",
            self.case,
            self.fastest,
            self.paired_median(),
            lo,
            hi,
            self.pairs.len()
        )
    }
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({ "case": self.case, "fastest": self.fastest, "paired_median": self.paired_median(), "pairs": self.pairs })
    }
}

/// Measures one case in a fresh process (this binary, `bench --child`), so
/// that its peak memory is its own and not what earlier cases left behind.
pub fn measure_in_child(case: &Case, threads: usize, quick: bool) -> Result<Measured, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program to rerun it: {e}"))?;
    let mut cmd = std::process::Command::new(exe);
    cmd.args(["bench", "--child", &case.name, "--threads", &threads.to_string()]);
    if quick {
        cmd.arg("--quick");
    }
    let out = cmd.stderr(std::process::Stdio::inherit()).output().map_err(|e| format!("cannot start the bench case: {e}"))?;
    if !out.status.success() {
        return Err(format!("bench case `{}` ({threads} threads) failed ({})", case.name, out.status));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value =
        serde_json::from_str(text.trim()).map_err(|e| format!("bench case `{}`: unreadable result: {e}", case.name))?;
    Measured::from_json(&v).ok_or_else(|| format!("bench case `{}`: incomplete result", case.name))
}

pub fn measure(case: &Case, threads: usize) -> Result<Measured, String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
    let (steps, runs) = (case.steps, case.runs.max(1));
    let name = case.name.clone();
    pool.install(move || {
        let (base, base_anon) = (rss_field("VmRSS:"), rss_field("RssAnon:"));
        // Reset the peak (Linux >= 4.0) so VmHWM is this case's own peak.
        let _ = std::fs::write("/proc/self/clear_refs", "5");
        let scene = scene_of(case)?;
        let mut seconds = 0.0;
        let mut stage_seconds: Vec<(String, f64)> = Vec::new();
        let mut last = None;
        for _ in 0..runs {
            // The last run's model goes before the next is built.
            drop(last.take());
            let mut c = compiled(case, &scene)?;
            seconds += timed_steps(&mut c, steps)?;
            for (stage, t) in c.plan.stage_seconds() {
                match stage_seconds.iter_mut().find(|s| s.0 == stage) {
                    Some(s) => s.1 += t,
                    None => stage_seconds.push((stage, t)),
                }
            }
            last = Some(c);
        }
        let c = last.expect("at least one run");
        let total: f64 = stage_seconds.iter().map(|s| s.1).sum::<f64>().max(1e-12);
        let stage_share = stage_seconds.into_iter().map(|(s, t)| (s, t / total)).collect();
        let n = c.world.disks.len();
        let per_disk = |v: Option<u64>, base: Option<u64>| match (v, base) {
            (Some(v), Some(b)) => v.saturating_sub(b) as f64 / n as f64,
            _ => f64::NAN,
        };
        let (peak_rss_per_disk, held_rss_per_disk) = (per_disk(rss_field("VmHWM:"), base), per_disk(rss_field("VmRSS:"), base));
        let held_anon_per_disk = per_disk(rss_field("RssAnon:"), base_anon);
        let steps = steps * runs as u64;
        Ok(Measured {
            name,
            threads,
            disks: n,
            contacts: c.world.contacts.len(),
            bonds: c.world.bonds.len(),
            steps,
            runs,
            seconds,
            particle_steps_per_second: n as f64 * steps as f64 / seconds,
            rebuilds: c.plan.counter("rebuilds"),
            stage_share,
            model_bytes_per_disk: c.world.model_bytes() as f64 / n as f64,
            peak_rss_per_disk,
            held_rss_per_disk,
            held_anon_per_disk,
            process_peak_bytes: rss_field("VmHWM:").map(|v| v as f64).unwrap_or(f64::NAN),
        })
    })
}

/// Wall seconds of `steps` steps, after one untimed step (which builds the
/// neighbour grid); the stage timers then hold only the timed steps.
fn timed_steps(c: &mut Compiled, steps: u64) -> Result<f64, String> {
    let mut ctx = Context::new(None);
    c.plan.step(&mut c.world, &mut ctx).map_err(|e| e.message)?;
    c.plan.reset_timers();
    steps_timed(c, &mut ctx, steps, Side::default())
}

/// How one side of a comparison steps: with the other workers kept
/// polling, and whether every step leaves all its force records in the
/// list (as a run's last step does) or may keep them in cache only (as a
/// run's other steps do: nothing reads them in between).
#[derive(Clone, Copy)]
struct Side {
    warm: bool,
    keep_records: bool,
}

impl Default for Side {
    fn default() -> Self {
        Side { warm: true, keep_records: false }
    }
}

/// Wall seconds of `steps` steps, stepped as `side` says.
fn steps_timed(c: &mut Compiled, ctx: &mut Context, steps: u64, side: Side) -> Result<f64, String> {
    ctx.keep_records = side.keep_records;
    let guard = side.warm.then(crate::plan::keep_warm::KeepWarm::start);
    let start = Instant::now();
    for _ in 0..steps {
        c.plan.step(&mut c.world, ctx).map_err(|e| e.message)?;
    }
    let seconds = start.elapsed().as_secs_f64();
    drop(guard);
    Ok(seconds)
}

/// Two models stepped in turn, in segments of about 2e6 particle-steps
/// (ABBA order, so neither is always first after a switch), `pairs`
/// pairs, each stepped as its `sides` says: the
/// median and quartiles of the pairs' time ratios, A over B. The two
/// share every spell of a machine whose speed drifts, which runs in
/// separate processes do not, so a few per cent show.
fn interleaved(models: [&mut Compiled; 2], sides: [Side; 2], pairs: usize) -> Result<[f64; 3], String> {
    let steps = (2e6 / models[0].world.disks.len().max(1) as f64).ceil() as u64;
    let mut ctx = Context::new(None);
    let [a, b] = models;
    let mut segment = |c: &mut Compiled, side: Side| steps_timed(c, &mut ctx, steps, side);
    segment(a, sides[0])?;
    segment(b, sides[1])?;
    let mut ratios = Vec::with_capacity(pairs);
    for k in 0..pairs {
        let (ta, tb) = if k % 2 == 0 {
            let ta = segment(a, sides[0])?;
            (ta, segment(b, sides[1])?)
        } else {
            let tb = segment(b, sides[1])?;
            (segment(a, sides[0])?, tb)
        };
        ratios.push(ta / tb);
    }
    ratios.sort_by(f64::total_cmp);
    let at = |q: usize| ratios[(q * (ratios.len() - 1)) / 4];
    Ok([at(2), at(1), at(3)])
}

/// A case's scene, checked; errors rendered against its text.
fn scene_of(case: &Case) -> Result<Scene, String> {
    lang::check("bench.dem", &case.text, &[], crate::boundary::READERS).map_err(|d| d.render("bench.dem", &case.text))
}

fn compiled(case: &Case, scene: &Scene) -> Result<Compiled, String> {
    crate::compile(scene).map_err(|d| d.render("bench.dem", &case.text))
}

fn build(case: &Case) -> Result<Compiled, String> {
    compiled(case, &scene_of(case)?)
}

/// What keeping the other workers polling (`plan::keep_warm`) buys each
/// lattice and pack size up to 160k disks on 2 threads: time without over
/// time with, interleaved (median, quartiles).
pub fn keep_warm_gain(pairs: usize) -> Result<Vec<(String, [f64; 3])>, String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    for case in cases(true).into_iter().filter(|c| !c.name.starts_with("reference")) {
        let r = pool.install(|| {
            interleaved([&mut build(&case)?, &mut build(&case)?], [Side { warm: false, ..Side::default() }, Side::default()], pairs)
        })?;
        out.push((case.name.clone(), r));
    }
    Ok(out)
}

/// An interleaved comparison's result: each case and thread count, with
/// the median and quartiles of its time ratios.
pub type Ratios = Result<Vec<(String, usize, [f64; 3])>, String>;

/// One interleaved comparison (`compare`, in the thread pool it runs in)
/// of each of `cases` on 1 and on 2 threads.
fn on_1_and_2_threads(cases: impl IntoIterator<Item = Case>, compare: impl Fn(&Case) -> Result<[f64; 3], String> + Sync) -> Ratios {
    let mut out = Vec::new();
    for case in cases {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
            let r = pool.install(|| compare(&case))?;
            out.push((case.name.clone(), threads, r));
        }
    }
    Ok(out)
}

/// What the blocked step (`physics::blocked`) buys below and above its
/// threshold: time in separate passes over time blocked, interleaved,
/// for the lattice and the pack at 20k, 40k and 160k disks, the
/// reference lattice and the 640k pack, on 1 and 2 threads.
pub fn blocked_gain(pairs: usize) -> Ratios {
    use crate::physics::blocked::Blocking;
    let sizes = [20_000, 40_000, 160_000].into_iter().flat_map(|n| [bonded_lattice(n, 1), random_pack(n, 1)]);
    on_1_and_2_threads(sizes.chain([reference(1), random_pack(640_000, 1)]), |case| {
        Blocking::Never.set();
        let separate = build(case);
        Blocking::Always.set();
        let blocked = build(case);
        Blocking::BySize.set();
        interleaved([&mut separate?, &mut blocked?], [Side::default(); 2], pairs)
    })
}

/// What keeping the blocked step's force records in cache only
/// (`physics::record_ring`) buys the models that take that step: time with
/// every record written to the list over time without, interleaved, on 1
/// and 2 threads.
pub fn in_cache_gain(pairs: usize) -> Ratios {
    let full = Side { keep_records: true, ..Side::default() };
    on_1_and_2_threads([bonded_lattice(160_000, 1), bonded_lattice(640_000, 1), random_pack(640_000, 1)], |case| {
        interleaved([&mut build(case)?, &mut build(case)?], [full, Side::default()], pairs)
    })
}

/// The cases of [`layer_cost`], on the point-source box
/// (scripts/verify/point_source_box.dem): the full-size box under a free surface
/// (the layer on three sides) and with four sides, each as its layer
/// model and its dashpot model.
pub const LAYER_CASES: [(&str, &[&str]); 2] = [("box, free surface (3 sides)", &["surface=true"]), ("box (4 sides)", &[])];

/// What an absorbing layer one wavelength wide costs: each of
/// [`LAYER_CASES`] with its layers, over the same with measured
/// dashpots, time per step interleaved (both take the same steps), on 1
/// and 2 threads.
pub fn layer_cost(pairs: usize) -> Ratios {
    let build = |sets: &[&str], sides: &str| -> Result<Compiled, String> {
        started(&crate::check_scene("point_source_box.dem", crate::study::scenes::BOX, sets.iter().chain(&[sides]))?)
    };
    let mut out = Vec::new();
    for (name, sets) in LAYER_CASES {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
            let r = pool.install(|| {
                let (mut layer, mut dashpots) = (build(sets, "sides=absorbing_layer")?, build(sets, "sides=viscous")?);
                interleaved([&mut layer, &mut dashpots], [Side::default(); 2], pairs)
            })?;
            out.push((name.to_string(), threads, r));
        }
    }
    Ok(out)
}

/// The damping forms [`damping_cost`] measures, with the block each
/// puts in the lattice's material.
pub const DAMPING_FORMS: [(&str, &str); 2] = [
    ("Rayleigh", "damping { rayleigh = (0.05, 1 Hz, 10 Hz) }"),
    ("frequency-independent", "damping { ratio = 0.03  band = (0.3 Hz, 30 Hz) }"),
];

/// What material damping costs: the bonded lattice at 40k and 160k disks
/// with its material damped in each of [`DAMPING_FORMS`] over the same
/// lattice elastic, time per step interleaved, on 1 and 2 threads (both
/// take the same steps: the step is fixed). Cases are named `FORM, CASE`.
pub fn damping_cost(pairs: usize) -> Ratios {
    let fixed = |c: &Case| Case { text: c.text.replace("run { duration = 1 s }", "run { duration = 1 s  dt = 1e-5 s }"), ..c.clone() };
    let mut out = Vec::new();
    for (form, block) in DAMPING_FORMS {
        let with = |case: &Case| Case {
            name: format!("{form}, {}", case.name),
            text: case.text.replace("bond { E_b = 1.25e9 Pa } }", &format!("bond {{ E_b = 1.25e9 Pa }}  {block} }}")),
            ..case.clone()
        };
        out.extend(on_1_and_2_threads([bonded_lattice(40_000, 1), bonded_lattice(160_000, 1)].map(|c| with(&fixed(&c))), |damped| {
            let elastic = fixed(&bonded_lattice(damped.disks_target, 1));
            if damped.text == elastic.text {
                return Err("the lattice's material block is not the one the damping case rewrites".into());
            }
            interleaved([&mut build(damped)?, &mut build(&elastic)?], [Side::default(); 2], pairs)
        })?);
    }
    Ok(out)
}

pub use crate::io::memory::peak_rss;
use crate::io::memory::rss_field;

/// The standard cases. Every lattice and pack size runs the same steps
/// from its scene's start (as many as the largest size's budget allows),
/// the smaller ones in repeated runs up to the same particle-steps: cost
/// per step is then compared on the same physics at every size. (Run on
/// for the budget instead, the 10k pack went on 60 times as many steps,
/// through the wave's reflections: 91 neighbour-grid rebuilds against the
/// 640k pack's none.)
pub fn cases(quick: bool) -> Vec<Case> {
    let sizes: &[usize] = if quick { &[10_000, 40_000, 160_000] } else { &[10_000, 40_000, 160_000, 640_000] };
    let budget = if quick { 2e7 } else { 1e8 };
    let largest = *sizes.last().unwrap() as f64;
    let steps = (budget / largest) as u64;
    let runs = |n: usize| (budget / (n as f64 * steps as f64)).round().max(1.0) as u32;
    let mut out = vec![reference(if quick { 200 } else { 1000 })];
    for &n in sizes {
        out.push(Case { runs: runs(n), ..bonded_lattice(n, steps) });
    }
    for &n in sizes {
        out.push(Case { runs: runs(n), ..random_pack(n, steps) });
    }
    out
}

/// `scene` compiled and through its static stage, ready to step; errors
/// rendered against its text.
fn started(scene: &Scene) -> Result<Compiled, String> {
    let mut c = crate::compile(scene).map_err(|d| crate::lang::provenance::render(scene, d))?;
    crate::plan::run::start(&mut c).map_err(|e| e.message)?;
    Ok(c)
}

/// Seconds per step of a scene file with overrides over `steps` steps
/// (after one warm-up step), and the per-step seconds of each stage.
pub fn stage_costs(path: &std::path::Path, sets: &[&str], steps: u64) -> Result<(f64, Vec<(String, f64)>), String> {
    let mut c = started(&crate::load_scene(path, sets)?)?;
    let seconds = timed_steps(&mut c, steps)?;
    let per = |x: f64| x / steps as f64;
    Ok((per(seconds), c.plan.stage_seconds().into_iter().map(|(n, t)| (n, per(t))).collect()))
}

/// What callbacks cost, from the stage timers (robust on a busy machine):
/// an empty per-step callback, and the Rhai viscous boundary's dashpot
/// stage against the built-in one, on the scaled bar. Best of `repeats`.
pub fn callback_overhead(root: &std::path::Path, repeats: usize) -> Result<Vec<(String, f64)>, String> {
    let bar = root.join("scripts/paper/bar_lf_rv.dem");
    let rhai = root.join("scripts/examples/viscous_in_rhai.dem");
    let small = ["length=200", "height=5", "T=0.1", "duration=0.45"];
    let with = |extra: &[&'static str]| -> Vec<&str> { small.iter().copied().chain(extra.iter().copied()).collect() };
    let stage = |p: &std::path::Path, sets: Vec<&str>, name: &str| -> Result<(f64, f64), String> {
        let mut best = (f64::INFINITY, f64::INFINITY);
        for _ in 0..repeats {
            let (step, stages) = stage_costs(p, &sets, 3000)?;
            let s = stages.iter().filter(|(n, _)| n.starts_with(name)).map(|(_, t)| *t).sum::<f64>();
            best = (best.0.min(step), best.1.min(s));
        }
        Ok(best)
    };
    let (step_empty, empty) = stage(&rhai, with(&["law=nothing", "at=step"]), "callback")?;
    let (step_builtin, builtin) = stage(&bar, with(&["right=viscous"]), "viscous boundary")?;
    let (_, scripted) = stage(&rhai, with(&[]), "script dashpots")?;
    Ok(vec![
        ("step time, scaled bar (us)".into(), 1e6 * step_builtin),
        ("empty per-step callback (us per step)".into(), 1e6 * empty),
        ("  (share of the step)".into(), empty / step_empty),
        ("built-in viscous boundary stage (us per step)".into(), 1e6 * builtin),
        ("Rhai viscous boundary stage (us per step)".into(), 1e6 * scripted),
        ("Rhai boundary extra wall time (%)".into(), 100.0 * (scripted - builtin) / step_builtin),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every lattice and pack size runs the same steps, and about the same
    /// particle-steps in all (the small sizes in repeated runs).
    #[test]
    fn every_size_runs_the_same_steps_to_the_same_work() {
        for quick in [false, true] {
            let cases: Vec<Case> = cases(quick).into_iter().filter(|c| !c.name.starts_with("reference")).collect();
            let steps = cases[0].steps;
            let work: Vec<f64> = cases.iter().map(|c| (c.disks_target as u64 * c.steps * c.runs as u64) as f64).collect();
            let (lo, hi) = work.iter().fold((f64::MAX, 0.0f64), |(lo, hi), &w| (lo.min(w), hi.max(w)));
            assert!(cases.iter().all(|c| c.steps == steps), "steps differ: {:?}", cases.iter().map(|c| c.steps).collect::<Vec<_>>());
            assert!(hi / lo < 1.1, "particle-steps from {lo:.3e} to {hi:.3e}");
            assert!(cases.iter().any(|c| c.runs > 1) && cases.iter().any(|c| c.runs == 1));
        }
    }
}

//! The `demwave` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use demwave::compile;
use demwave::lang::{self, Diag};
use demwave::plan::run::{default_out_dir, run_compiled, RunError, RunOptions};
use demwave::scene::Scene;

#[derive(Parser)]
#[command(name = "demwave", version, about = "2D DEM simulation of seismic waves with dynamic artificial boundaries")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Args, Clone)]
struct SceneArgs {
    /// The scene file (.dem).
    scene: PathBuf,
    /// Override a param: --set NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    sets: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Largest model built, in disks (estimated from the packs before
    /// anything is allocated; about 400 B a disk).
    #[arg(long, value_name = "N", default_value_t = demwave::scene::DEFAULT_MAX_DISKS)]
    max_disks: u64,
    /// Most bytes the run's snapshots may write (e.g. 100GB, 2TiB; default
    /// 16 GiB), estimated before the run from their count and the model.
    #[arg(long, value_name = "SIZE", value_parser = demwave::io::files::parse_bytes)]
    max_output: Option<u64>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and write histories.csv, result.h5 and summary.json.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Output folder (default: out/<scene-stem>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar or progress lines.
        #[arg(long)]
        quiet: bool,
        /// Write the run's whole state to OUT/checkpoint.bin every this much
        /// wall time (e.g. 60s, 10min, 1h), for `demwave resume OUT`.
        #[arg(long, value_name = "WALL_TIME", value_parser = parse_wall_time)]
        checkpoint_every: Option<std::time::Duration>,
    },
    /// Go on with a stopped run from its folder's checkpoint; the outputs
    /// are those of a run never stopped.
    Resume {
        /// The run's output folder (with checkpoint.bin).
        out: PathBuf,
        /// Worker threads (default: all cores; any count gives the same results).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar or progress lines.
        #[arg(long)]
        quiet: bool,
        /// Checkpoints every this much wall time from here on (default: as
        /// the run was started).
        #[arg(long, value_name = "WALL_TIME", value_parser = parse_wall_time)]
        checkpoint_every: Option<std::time::Duration>,
    },
    /// Parse and check a scene without running it.
    Check {
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// Print the compiled step plan.
    Plan {
        #[command(flatten)]
        scene: SceneArgs,
        /// Also say how the model splits over this many ranks (under
        /// `mpirun` the job's own count is shown).
        #[arg(long, value_name = "N")]
        ranks: Option<usize>,
    },
    /// Measure each pack's density and P and S wave speeds on the pack
    /// itself, and each side's impedance.
    Measure {
        #[command(flatten)]
        scene: SceneArgs,
        /// One JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Run a Rhai script (scenes and runs as values, the stdlib).
    Script {
        /// The script file (.rhai).
        file: PathBuf,
        /// Values for the script, NAME=VALUE, in the map `ARGS`.
        #[arg(last = true)]
        args: Vec<String>,
        /// Wall-clock limit on script time (native runs excluded), seconds.
        #[arg(long, default_value_t = demwave::script::DEFAULT_TIMEOUT_SECONDS)]
        timeout: f64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Interactive Rhai against a loaded scene.
    Repl {
        /// Scene to load as `sim`.
        scene: Option<PathBuf>,
        /// Override a param of the scene: --set NAME=VALUE (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        sets: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Find a viscous boundary's beta by ratio iteration (the paper's calibration; docs/scripting.md).
    Calibrate(CalibrateArgs),
    /// What accuracy costs in time: `demwave study accuracy [--quick]`;
    /// side boundaries under a vertical SV pulse: `demwave study lateral`.
    Study {
        /// The study to run: accuracy or lateral.
        what: String,
        /// A coarse grid that finishes in a few minutes.
        #[arg(long)]
        quick: bool,
        /// Output folder (default out/study).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The markdown report (default OUT/accuracy.md, OUT/lateral.md; the
        /// tracked docs/accuracy.md and docs/lateral.md only when named here).
        #[arg(long)]
        doc: Option<PathBuf>,
    },
    /// Engineering outputs from a run's histories: response spectra and
    /// transfer functions (docs/site_response.md).
    Post {
        #[command(subcommand)]
        what: PostCommand,
    },
    /// Plot histories of a run against time as a PNG, or its crack map (`cracks`).
    Plot {
        /// The run's output folder (or its histories.csv).
        run: PathBuf,
        /// Histories to plot, e.g. P5.vx P4.vx; or `cracks`: where the run's bonds broke (cracks.csv), by mode.
        #[arg(required = true)]
        names: Vec<String>,
        /// The PNG to write (default: RUN/plot.png, RUN/cracks.png for the crack map).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Throughput and memory benchmarks on 1 and 2 threads.
    Bench {
        /// Sizes up to 160k disks and fewer steps (a few minutes).
        #[arg(long)]
        quick: bool,
        /// Only cases whose name contains this text; `callback`,
        /// `keep-warm`, `blocked`, `in-cache`, `layer` and `damping`
        /// measure instead what script callbacks cost, what keeping the
        /// workers polling buys, the blocked step against separate passes,
        /// its force records kept in cache against written out, absorbing
        /// layers against dashpots on the point-source box, and a
        /// Rayleigh-damped lattice against the elastic one.
        #[arg(long)]
        only: Option<String>,
        /// Where to write bench.json (default out/bench).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Runs of each case on each thread count (each in a fresh process,
        /// 1 and 2 threads alternating); the fastest is reported, and the
        /// speed-up of each pair of runs (this machine's speed drifts
        /// between runs). Default 3, 1 with --quick.
        #[arg(long)]
        repeat: Option<usize>,
        /// The full bar on 1 rank of 1 thread, 2 ranks of 1 thread and 1
        /// rank of 2 threads, side by side (the `mpi` build, `mpirun` on
        /// the PATH; docs/parallel.md); `--set` passes params to the bar.
        #[arg(long)]
        mpi: bool,
        /// With --mpi: a param of the bar (repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE", requires = "mpi")]
        sets: Vec<String>,
        /// Internal: measure this one case and print it as JSON (each case
        /// runs in a process of its own, so its memory is its own).
        #[arg(long, hide = true)]
        child: Option<String>,
        #[arg(long, hide = true, default_value_t = 1, requires = "child")]
        threads: usize,
    },
}

#[derive(Subcommand)]
enum PostCommand {
    /// Pseudo-spectral acceleration of acceleration histories over periods
    /// from 0.01 to 10 s (exact piecewise-linear SDOF integration):
    /// spectra.csv and spectra.png.
    Spectra {
        /// The run's output folder (or its histories.csv).
        run: PathBuf,
        /// An acceleration history, e.g. surface.ax (repeatable).
        #[arg(long, required = true)]
        monitor: Vec<String>,
        /// Damping ratio of the oscillators.
        #[arg(long, default_value_t = 0.05)]
        damping: f64,
        /// Output folder (default: the run's).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// A uniaxial compression test's stress-strain curve (the monitors of
    /// scripts/lab/ucs.dem), its peak, Young's modulus and Poisson's ratio:
    /// uniaxial.csv and uniaxial.png.
    Uniaxial {
        /// The run's output folder (or its histories.csv).
        run: PathBuf,
        /// The sample's width, m.
        #[arg(long)]
        width: f64,
        /// The sample's height, m.
        #[arg(long)]
        height: f64,
        /// Output folder (default: the run's).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// A Brazilian test's peak load and tensile strength 2 P / (pi D) (the
    /// monitors of scripts/lab/brazilian.dem).
    Brazilian {
        /// The run's output folder (or its histories.csv).
        run: PathBuf,
        /// The disk's diameter, m.
        #[arg(long)]
        diameter: f64,
    },
    /// Fourier amplification from one history to another, Konno-Ohmachi
    /// smoothed: transfer.csv and transfer.png.
    Transfer {
        /// The run's output folder (or its histories.csv).
        run: PathBuf,
        /// The motion at the base, e.g. rock.ax (an outcrop monitor) or base.ax.
        #[arg(long)]
        from: String,
        /// The motion at the surface, e.g. surface.ax.
        #[arg(long)]
        to: String,
        /// Konno-Ohmachi bandwidth b (0: the raw ratio).
        #[arg(long, default_value_t = 40.0)]
        smoothing: f64,
        /// Output folder (default: the run's).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Args)]
struct CalibrateArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// The boundary's side.
    #[arg(long)]
    side: String,
    /// The boundary disk's history, e.g. P5.vx.
    #[arg(long)]
    monitor: String,
    /// Relative tolerance on the ratio (the paper's epsilon).
    #[arg(long, default_value_t = 0.001)]
    eps: f64,
    /// ratio (the paper's) or secant (one-shot estimate, then secant).
    #[arg(long, default_value = "ratio")]
    method: String,
    /// Starting beta.
    #[arg(long, default_value_t = 1.0)]
    beta0: f64,
    /// Most runs before giving up.
    #[arg(long, default_value_t = 30)]
    max_iter: i64,
    /// Input peak M_in (default: from the scene's input waves).
    #[arg(long)]
    m_in: Option<f64>,
    /// Output folder for calibration.csv and calibration.png.
    #[arg(long)]
    out: Option<PathBuf>,
    /// peak (the paper's: the boundary disk's peak equals the input's) or
    /// reflection (the monitor's history against a reference with the
    /// side out of reach; at most 4 runs, or --max-iter).
    #[arg(long, default_value = "peak")]
    criterion: String,
    /// normal (beta_p, against the `input` wave) or shear (beta_s, against
    /// `input_s`).
    #[arg(long, default_value = "normal")]
    component: String,
}

enum Failure {
    Input(String),
    Run(String),
    /// SIGINT or SIGTERM stopped the run (exit 130, as a shell reports Ctrl-C).
    Interrupted(String),
}

fn load(args: &SceneArgs) -> Result<Scene, Failure> {
    let overrides = parse_sets(&args.sets)?;
    let mut scene = lang::load(&args.scene, &overrides, demwave::boundary::READERS)
        .map_err(|(d, text)| Failure::Input(d.render(&args.scene.to_string_lossy(), &text)))?;
    scene.limits.max_disks = args.max_disks;
    scene.limits.max_output_bytes = args.max_output.unwrap_or(demwave::scene::DEFAULT_MAX_OUTPUT_BYTES);
    Ok(scene)
}

fn input_error(scene: &Scene, d: Diag) -> Failure {
    Failure::Input(lang::provenance::render(scene, d))
}

fn set_threads(threads: Option<usize>) -> Result<(), Failure> {
    // The commands run on a worker (`on_worker`): the main thread's stack,
    // not a spawned thread's 2 MB, for deeply nested scenes and scripts.
    let mut b = rayon::ThreadPoolBuilder::new().stack_size(8 << 20);
    if let Some(n) = threads {
        if n == 0 {
            return Err(Failure::Input("error: --threads must be at least 1\n".into()));
        }
        b = b.num_threads(n);
    }
    b.build_global().map_err(|e| Failure::Run(format!("cannot start threads: {e}")))
}

/// Runs `f` on a worker of the global pool: the step's parallel passes
/// then start from inside the pool, where a pass's first half runs on the
/// calling worker and no thread is woken to hand it in or out. Per-step
/// costs weigh most on small models: a 10k-disk lattice ran 25 % faster,
/// the 40k Lamb model 16 %, the 200k bar 3 % (docs/performance.md).
fn on_worker<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    let mut r = None;
    rayon::scope(|_| r = Some(f()));
    r.expect("the scope ran its closure")
}

fn parse_sets(sets: &[String]) -> Result<Vec<(String, String)>, Failure> {
    sets.iter().map(|s| lang::parse_override(s).map_err(|m| Failure::Input(format!("error: {m}\n")))).collect()
}

fn main_inner(cli: Cli) -> Result<(), Failure> {
    let threads = match &cli.command {
        Command::Run { scene, .. } | Command::Check { scene } | Command::Plan { scene, .. } | Command::Measure { scene, .. } => {
            scene.threads
        }
        Command::Calibrate(a) => a.scene.threads,
        Command::Script { threads, .. } | Command::Repl { threads, .. } => *threads,
        Command::Resume { threads, .. } => *threads,
        Command::Study { .. } | Command::Post { .. } | Command::Plot { .. } => None,
        // Each case makes its pool, in a process of its own.
        Command::Bench { .. } => return command(cli.command),
    };
    set_threads(threads)?;
    // The REPL too: its line editor reads the terminal from the worker,
    // and the runs it starts are those of `demwave run`.
    on_worker(|| command(cli.command))
}

fn command(command: Command) -> Result<(), Failure> {
    match command {
        Command::Script { file, args, timeout, .. } => script(&file, &args, timeout),
        Command::Repl { scene, sets, .. } => {
            let sets = parse_sets(&sets)?;
            match demwave::script::repl::repl(scene.as_deref(), &sets).map_err(|m| Failure::Input(format!("{m}\n")))? {
                0 => Ok(()),
                n => Err(Failure::Input(format!("{n} command(s) failed\n"))),
            }
        }
        Command::Calibrate(a) => calibrate(a),
        Command::Plot { run, names, out } => {
            print!("{}", demwave::post::plot_command(&run, &names, out.as_deref()).map_err(|e| Failure::Input(format!("{e}\n")))?);
            Ok(())
        }
        Command::Post { what } => {
            let text = match what {
                PostCommand::Spectra { run, monitor, damping, out } => {
                    demwave::post::spectra_command(&run, &monitor, damping, out.as_deref())
                }
                PostCommand::Uniaxial { run, width, height, out } => {
                    demwave::post::lab::uniaxial_command(&run, width, height, out.as_deref())
                }
                PostCommand::Brazilian { run, diameter } => demwave::post::lab::brazilian_command(&run, diameter),
                PostCommand::Transfer { run, from, to, smoothing, out } => {
                    demwave::post::transfer_command(&run, &from, &to, (smoothing != 0.0).then_some(smoothing), out.as_deref())
                }
            }
            .map_err(|e| Failure::Input(format!("{e}\n")))?;
            print!("{text}");
            Ok(())
        }
        Command::Bench { quick, child: Some(name), threads, .. } => bench_child(quick, &name, threads),
        Command::Bench { mpi: true, sets, out, repeat, .. } => {
            let out = out.unwrap_or_else(|| PathBuf::from("out/bench-mpi"));
            let bar = std::path::Path::new("scripts/paper/bar_lf_rv.dem");
            let runs = demwave::bench::scaling::compare(bar, &sets, repeat.unwrap_or(3).max(1), &out).map_err(Failure::Run)?;
            print!("{}", demwave::bench::scaling::report(&runs));
            let json = serde_json::json!({ "mpi": runs.iter().map(|r| r.to_json()).collect::<Vec<_>>() });
            demwave::io::commit::write_fresh(&out.join("bench-mpi.json"), serde_json::to_string_pretty(&json).unwrap().as_bytes())
                .map_err(|e| Failure::Run(format!("cannot write bench-mpi.json: {e}")))?;
            Ok(())
        }
        Command::Bench { quick, only, out, repeat, .. } => bench(quick, only, out, repeat.unwrap_or(if quick { 1 } else { 3 }).max(1)),
        Command::Study { what, quick, out, doc } => study(&what, quick, out, doc),
        Command::Measure { scene, json } => {
            let s = load(&scene)?;
            let (packs, sides) = demwave::measure::report(&s).map_err(|d| input_error(&s, d))?;
            let damping = demwave::measure::damping_report(&s, &packs).map_err(|d| input_error(&s, d))?;
            if json {
                println!("{}", demwave::measure::json(&packs, &sides, &damping));
            } else {
                print!("{}", demwave::measure::text(&packs, &sides, &damping));
            }
            Ok(())
        }
        Command::Check { scene } => {
            let s = load(&scene)?;
            // Nothing is run: `measured` speeds keep eq. 11's stand-ins
            // (they change no count and no time step).
            let c = demwave::compile_unmeasured(&s).map_err(|d| input_error(&s, d))?;
            if !demwave::comm::is_root() {
                return Ok(());
            }
            println!(
                "{}: ok ({} disks, {} bonds, dt = {:.4e} s, {} steps)",
                s.path,
                c.world.disks.len(),
                c.world.bonds.len(),
                c.dt,
                c.steps
            );
            Ok(())
        }
        Command::Plan { scene, ranks } => {
            let s = load(&scene)?;
            let c = compile(&s).map_err(|d| input_error(&s, d))?;
            // Under `mpirun` every rank built it; rank 0 says so.
            if !demwave::comm::is_root() {
                return Ok(());
            }
            println!("scene {}", s.path);
            println!(
                "  {} disks, {} bonds, dt = {:.4e} s (limit {:.4e} s), {} steps to t = {} s",
                c.world.disks.len(),
                c.world.bonds.len(),
                c.dt,
                c.dt_limit,
                c.steps,
                s.run.duration
            );
            println!("  {}", c.step.describe(&s));
            for p in &c.packs {
                let brick = match p.brick {
                    Some(b) => format!(", pbrick {:.3} x {:.3} m with {} disks", b[0], b[1], p.brick_disks),
                    None => String::new(),
                };
                println!(
                    "  pack {}: Pattern {:?}, {} disks, {} bonds, porosity {:.4}, bond coordination {:.2}{brick}",
                    p.name, p.pattern, p.disks, p.bonds, p.porosity, p.coordination
                );
            }
            if let Some(st) = &c.statics {
                println!(
                    "static stage (up to {} steps, damping {}, until unbalanced ratio < {:e}):",
                    st.spec.max_steps, st.spec.damping, st.spec.ratio
                );
                print!("{}", st.plan.describe());
            }
            println!("dynamic stage, each step:");
            print!("{}", c.plan.describe());
            let ranks = ranks.unwrap_or(demwave::comm::world().size());
            if ranks > 1 {
                print!("{}", demwave::plan::ranks::split_report(&c, ranks));
            }
            Ok(())
        }
        Command::Run { scene, out, quiet, checkpoint_every } => {
            let s = load(&scene)?;
            let out = out.unwrap_or_else(|| default_out_dir(&s));
            let opts = RunOptions { out: Some(out.clone()), quiet, checkpoint_wall: checkpoint_every, ranks: true };
            // Ctrl-C and SIGTERM end the run at the end of a step, with its files.
            demwave::io::interrupt::catch_signals().map_err(Failure::Run)?;
            let result = compile(&s).map_err(RunError::Input).and_then(|mut c| run_compiled(&s, &mut c, &opts));
            ran(&s, result, quiet)
        }
        Command::Resume { out, quiet, checkpoint_every, .. } => {
            let opts = RunOptions { out: Some(out.clone()), quiet, checkpoint_wall: checkpoint_every, ranks: true };
            demwave::io::interrupt::catch_signals().map_err(Failure::Run)?;
            match demwave::resume(&out, &opts) {
                Ok((s, o)) => ran(&s, Ok(o), quiet),
                // Before a scene is at hand: the message says it all.
                Err(e) => Err(run_failure(e)),
            }
        }
    }
}

/// What a run's result means for the user: a line on success, the exit
/// code's failure otherwise.
fn ran(s: &Scene, result: Result<demwave::plan::run::Outcome, RunError>, quiet: bool) -> Result<(), Failure> {
    match result {
        Ok(o) => {
            let sm = &o.summary;
            if !quiet && demwave::comm::is_root() {
                eprintln!(
                    "{} disks, {} steps in {:.2} s ({:.3e} particle-steps/s); output in {}",
                    sm["particles"],
                    sm["steps"],
                    sm["wall_seconds"].as_f64().unwrap_or(0.0),
                    sm["particle_steps_per_second"].as_f64().unwrap_or(0.0),
                    o.out.as_ref().map(|p| p.display().to_string()).unwrap_or_default()
                );
            }
            Ok(())
        }
        Err(RunError::Input(d)) => Err(input_error(s, d)),
        Err(e) => Err(run_failure(e)),
    }
}

fn run_failure(e: RunError) -> Failure {
    match e {
        RunError::Input(d) => Failure::Input(format!("error: {}\n", d.message)),
        RunError::Failed(m) => Failure::Run(m),
        RunError::Script(m) => Failure::Input(format!("{m}\n")),
        RunError::Interrupted(m) => Failure::Interrupted(m),
    }
}

/// A wall time: `90`, `90s`, `10min`, `1.5h` (seconds without a unit).
fn parse_wall_time(text: &str) -> Result<std::time::Duration, String> {
    let t = text.trim();
    // The unit is the trailing letters: `1e9s` is 1e9 and s.
    let split = t.trim_end_matches(|c: char| c.is_ascii_alphabetic()).len();
    let (number, unit) = (t[..split].trim(), t[split..].trim());
    let scale = match unit {
        "" | "s" => 1.0,
        "min" | "m" => 60.0,
        "h" => 3600.0,
        _ => return Err(format!("`{unit}` is not a unit of wall time here (s, min, h)")),
    };
    let v: f64 = number.parse().map_err(|_| format!("`{number}` is not a number"))?;
    let secs = v * scale;
    if !(secs.is_finite() && secs > 0.0 && secs < 1e9) {
        return Err(format!("`{text}` is not a positive wall time under 1e9 s (about 31 years)"));
    }
    Ok(std::time::Duration::from_secs_f64(secs))
}

fn script(file: &std::path::Path, args: &[String], timeout: f64) -> Result<(), Failure> {
    use demwave::script::{engine, errors, sandbox};
    if !(timeout.is_finite() && timeout > 0.0) {
        return Err(Failure::Input(format!("error: --timeout must be a positive number of seconds, got {timeout}\n")));
    }
    let shown = file.display().to_string();
    let text = sandbox::script_text(file, &shown).map_err(|e| Failure::Input(format!("{e}\n")))?;
    let guard = sandbox::Guard::new(timeout);
    let base = file.parent().map(|p| p.to_path_buf()).unwrap_or_default();
    let e = demwave::script::full_engine::new_engine(&engine::EngineOptions { base, out_root: PathBuf::from("out"), guard: guard.clone() });
    let mut ast = e.compile(&text).map_err(|err| Failure::Input(format!("{}\n", errors::render_parse_error(&shown, &err))))?;
    ast.set_source(shown.as_str());
    let mut map = rhai::Map::new();
    for (k, v) in parse_sets(args)? {
        let val = v
            .parse::<i64>()
            .map(rhai::Dynamic::from_int)
            .or_else(|_| v.parse::<f64>().map(rhai::Dynamic::from_float))
            .unwrap_or_else(|_| v.into());
        map.insert(k.into(), val);
    }
    let mut scope = rhai::Scope::new();
    scope.push("ARGS", map);
    guard.reset();
    e.run_ast_with_scope(&mut scope, &ast).map_err(|err| Failure::Input(format!("{}\n", errors::render_eval_error(&shown, &err))))
}

fn calibrate_on_reflection(
    scene: &SceneArgs,
    side: demwave::scene::Side,
    monitor: &str,
    beta0: f64,
    runs: usize,
    out: &std::path::Path,
) -> Result<(), Failure> {
    let s = load(scene)?;
    let c = demwave::measure::reflection::calibrate(&s, side, monitor, beta0, runs, &demwave::compile_unmeasured)
        .map_err(|m| Failure::Input(format!("{m}\n")))?;
    let (text, csv) = demwave::measure::reflection::table(&c);
    print!("{text}");
    std::fs::create_dir_all(out).map_err(|e| Failure::Run(format!("cannot create {}: {e}", out.display())))?;
    demwave::io::commit::write_atomic(&out.join("calibration.csv"), &csv).map_err(Failure::Run)?;
    Ok(())
}

fn calibrate(a: CalibrateArgs) -> Result<(), Failure> {
    let CalibrateArgs { scene, side, monitor, eps, method, beta0, max_iter, m_in, out, criterion, component } = a;
    use demwave::script::calibrate::{self, Component, Method, Request};
    let component = match component.as_str() {
        "normal" => Component::Normal,
        "shear" => Component::Shear,
        c => {
            return Err(Failure::Input(format!(
                "error: --component must be normal or shear, got `{c}`
"
            )))
        }
    };
    let side = demwave::scene::Side::parse(&side)
        .ok_or_else(|| Failure::Input(format!("error: --side must be left, right, bottom or top, got `{side}`\n")))?;
    let method = match method.as_str() {
        "ratio" => Method::Ratio,
        "secant" => Method::Secant,
        m => return Err(Failure::Input(format!("error: --method must be ratio or secant, got `{m}`\n"))),
    };
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !positive(eps) || !positive(beta0) {
        return Err(Failure::Input(format!("error: --eps and --beta0 must be positive finite numbers, got {eps} and {beta0}\n")));
    }
    if eps >= 1.0 {
        return Err(Failure::Input(format!("error: --eps is a relative tolerance below 1 (e.g. 0.001), got {eps}\n")));
    }
    if let Some(m) = m_in.filter(|m| !positive(*m)) {
        return Err(Failure::Input(format!("error: --m-in, the input's peak, must be a positive finite number, got {m}\n")));
    }
    if !(1..=1000).contains(&max_iter) {
        return Err(Failure::Input(format!("error: --max-iter must be from 1 to 1000, got {max_iter}\n")));
    }
    let stem = scene.scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(format!("{stem}_calibration")));
    match criterion.as_str() {
        "peak" => {}
        "reflection" if component == Component::Shear => {
            return Err(Failure::Input(
                "error: --criterion reflection tunes beta_p (a P wave's reflection); calibrate beta_s with --criterion peak\n".into(),
            ))
        }
        "reflection" => return calibrate_on_reflection(&scene, side, &monitor, beta0, max_iter.min(4) as usize, &out),
        c => return Err(Failure::Input(format!("error: --criterion must be peak or reflection, got `{c}`\n"))),
    }
    let req = Request {
        scene: scene.scene.clone(),
        sets: parse_sets(&scene.sets)?,
        side,
        component,
        monitor,
        eps,
        method,
        beta0,
        max_iter,
        m_in,
        out: out.clone(),
    };
    let c = calibrate::calibrate(&req).map_err(|m| Failure::Input(format!("{m}\n")))?;
    print!("{}", calibrate::table(&c));
    calibrate::write_outputs(&c, &out).map_err(Failure::Run)?;
    let last = c.rows.last().map(|r| r.beta).unwrap_or(beta0);
    if c.converged {
        println!(
            "converged after {} runs: beta = {last} (reuse with --set {}={last}); table and plot in {}",
            c.rows.len(),
            c.param,
            out.display()
        );
        Ok(())
    } else {
        Err(Failure::Run(format!("no convergence to eps = {eps} in {} runs; last beta = {last}", c.rows.len())))
    }
}

fn study(what: &str, quick: bool, out: Option<PathBuf>, doc: Option<PathBuf>) -> Result<(), Failure> {
    use demwave::study::{self, lateral, Bound, Options};
    // How the report says it was made (the command that remakes it).
    let said = |base: &str| {
        let quick = if quick { " --quick" } else { "" };
        let doc = doc.as_ref().map(|d| format!(" --doc {}", d.display())).unwrap_or_default();
        format!("{base}{quick}{doc}")
    };
    let out = out.unwrap_or_else(|| PathBuf::from("out/study"));
    let start = std::time::Instant::now();
    let written = |n: usize, csv: &str, doc: &std::path::Path| {
        println!("{n} points in {:.0} s; {} and {} written", start.elapsed().as_secs_f64(), out.join(csv).display(), doc.display());
    };
    if what == "lateral" {
        // The tracked report only when asked for (`--doc docs/lateral.md`).
        let doc = doc.clone().unwrap_or_else(|| out.join("lateral.md"));
        let points = lateral::sweep(quick, &mut |p| eprintln!("{}", p.line())).map_err(Failure::Run)?;
        lateral::write_all(&points, &out, &doc, &said("demwave study lateral")).map_err(Failure::Run)?;
        written(points.len(), "lateral.csv", &doc);
        return Ok(());
    }
    if what != "accuracy" {
        return Err(Failure::Input(format!("error: unknown study `{what}` (available: accuracy, lateral)\n")));
    }
    let doc = doc.clone().unwrap_or_else(|| out.join("accuracy.md"));
    let points = study::sweep(&Options { quick }, &mut |p| eprintln!("{}", p.line())).map_err(Failure::Run)?;
    let mut bb = Vec::new();
    for b in [Bound::Viscous, Bound::Calibrated, Bound::ConsistentMass, Bound::ViscousSpring] {
        bb.push((b, study::broadband(b).map_err(Failure::Run)?));
    }
    study::write_all(&points, &bb, &out, &doc, &said("demwave study accuracy")).map_err(Failure::Run)?;
    written(points.len(), "study.csv", &doc);
    Ok(())
}

fn bench_child(quick: bool, name: &str, threads: usize) -> Result<(), Failure> {
    use demwave::bench;
    let case = bench::cases(quick).into_iter().find(|c| c.name == name).ok_or_else(|| Failure::Run(format!("no bench case `{name}`")))?;
    let m = bench::measure(&case, threads).map_err(Failure::Run)?;
    println!("{}", m.to_json());
    Ok(())
}

fn print_bench_row(m: &demwave::bench::Measured) {
    let mut top = m.stage_share.clone();
    top.sort_by(|a, b| b.1.total_cmp(&a.1));
    let top: Vec<String> = top.iter().take(3).map(|(s, f)| format!("{s} {:.0}%", 100.0 * f)).collect();
    println!(
        "{:<24} {:>3} {:>7} {:>8} {:>6} {:>8.3} {:>11.4e} {:>7.0} {:>7.0} {:>7.0} {:>7.0} {:>7.1} {:>4}  {}",
        m.name,
        m.threads,
        m.disks,
        m.contacts,
        m.steps,
        m.seconds,
        m.particle_steps_per_second,
        m.model_bytes_per_disk,
        m.peak_rss_per_disk,
        m.held_rss_per_disk,
        m.held_anon_per_disk,
        m.process_peak_bytes / 1e6,
        m.rebuilds,
        top.join(", ")
    );
}

fn bench(quick: bool, only: Option<String>, out: Option<PathBuf>, repeat: usize) -> Result<(), Failure> {
    use demwave::bench;
    let out = out.unwrap_or_else(|| PathBuf::from("out/bench"));
    let (mut rows, mut speedups) = (Vec::new(), Vec::new());
    if only.as_deref() == Some("callback") {
        let root = std::env::current_dir().map_err(|e| Failure::Run(e.to_string()))?;
        for (label, v) in bench::callback_overhead(&root, 3).map_err(Failure::Run)? {
            println!("{label:<40} {v:.4e}");
        }
        return Ok(());
    }
    if only.as_deref() == Some("keep-warm") {
        println!("2 threads, time without / with the other workers kept polling (interleaved, 100 pairs): median (quartiles)");
        for (case, [median, q1, q3]) in bench::keep_warm_gain(100).map_err(Failure::Run)? {
            println!("{case:<24} {median:.3} ({q1:.3}-{q3:.3})");
        }
        return Ok(());
    }
    if only.as_deref() == Some("layer") {
        println!(
            "time per step with absorbing layers 1 wavelength wide / with measured dashpots (interleaved, 30 pairs): median (quartiles)"
        );
        let ratios = bench::layer_cost(30).map_err(Failure::Run)?;
        for (case, threads, [median, q1, q3]) in &ratios {
            println!("{case:<28} {threads} thread(s)  {median:.3} ({q1:.3}-{q3:.3})");
        }
        println!("  {}", bench::targets::layer(&ratios).line());
        return Ok(());
    }
    if only.as_deref() == Some("damping") {
        println!("time per step, damped / elastic (interleaved, 30 pairs): median (quartiles)");
        let ratios = bench::damping_cost(30).map_err(Failure::Run)?;
        for (case, threads, [median, q1, q3]) in &ratios {
            println!("{case:<44} {threads} thread(s)  {median:.3} ({q1:.3}-{q3:.3})");
        }
        println!("  {}", bench::targets::damping(&ratios, "Rayleigh", "Rayleigh-damped <= 1.3x the elastic run", 1.3).line());
        println!("  {}", bench::targets::damping(&ratios, "frequency", "frequency-independent <= 2x the elastic run", 2.0).line());
        return Ok(());
    }
    let comparison = match only.as_deref() {
        Some("blocked") => Some(("time in separate passes / blocked", bench::blocked_gain as fn(usize) -> bench::Ratios)),
        Some("in-cache") => {
            Some(("time with every force record written / kept in cache only", bench::in_cache_gain as fn(usize) -> bench::Ratios))
        }
        _ => None,
    };
    if let Some((what, gain)) = comparison {
        println!("{what} (interleaved, 60 pairs): median (quartiles)");
        for (case, threads, [median, q1, q3]) in gain(60).map_err(Failure::Run)? {
            println!("{case:<24} {threads} thread(s)  {median:.3} ({q1:.3}-{q3:.3})");
        }
        return Ok(());
    }
    println!(
        "{:<24} {:>3} {:>7} {:>8} {:>6} {:>8} {:>11} {:>7} {:>7} {:>7} {:>7} {:>7} {:>4}  top stages",
        "case", "thr", "disks", "contacts", "steps", "seconds", "p-steps/s", "model B", "peak B", "held B", "anon B", "proc MB", "nbr"
    );
    for case in bench::cases(quick) {
        if only.as_ref().map(|o| !case.name.contains(o.as_str())).unwrap_or(false) {
            continue;
        }
        // One and two threads alternate, so that each pair of runs meets
        // the same spell of this machine's drifting speed: the speed-up
        // of each pair, not only that of the fastest runs, is reported.
        let mut fastest: [Option<bench::Measured>; 2] = [None, None];
        let mut pairs = Vec::with_capacity(repeat);
        for _ in 0..repeat {
            let one = bench::measure_in_child(&case, 1, quick).map_err(Failure::Run)?;
            let two = bench::measure_in_child(&case, 2, quick).map_err(Failure::Run)?;
            pairs.push(one.seconds / two.seconds);
            for (slot, m) in fastest.iter_mut().zip([one, two]) {
                if slot.as_ref().map(|f| m.seconds < f.seconds).unwrap_or(true) {
                    *slot = Some(m);
                }
            }
        }
        let [Some(one), Some(two)] = fastest else { unreachable!("at least one pair ran") };
        let speedup = bench::Speedup { case: case.name.clone(), fastest: one.seconds / two.seconds, pairs };
        for m in [one, two] {
            print_bench_row(&m);
            rows.push(m);
        }
        println!("{}", speedup.line());
        speedups.push(speedup);
    }
    let targets = bench::targets::check(&rows, &speedups);
    println!("against the performance targets (docs/performance.md; this bench's figures; this machine's speed drifts by up to 2x):");
    for t in &targets {
        println!("  {}", t.line());
    }
    std::fs::create_dir_all(&out).map_err(|e| Failure::Run(e.to_string()))?;
    let json = |v: Vec<serde_json::Value>| serde_json::Value::Array(v);
    let doc = serde_json::json!({
        "rows": json(rows.iter().map(|m| m.to_json()).collect()),
        "speedups": json(speedups.iter().map(|s| s.to_json()).collect()),
        "targets": json(targets.iter().map(|t| t.to_json()).collect()),
    });
    demwave::io::commit::write_atomic(&out.join("bench.json"), &serde_json::to_string_pretty(&doc).unwrap()).map_err(Failure::Run)?;
    println!("written {}", out.join("bench.json").display());
    Ok(())
}

/// A closed pipe (`demwave plan scene.dem | head -3`) ends the program
/// quietly, as it does a Unix tool, instead of in a panic of `println!`
/// (Rust ignores SIGPIPE by default). Output files are written whole or
/// not at all, so a run stopped this way leaves no half-written result.
#[cfg(unix)]
fn end_quietly_on_closed_pipe() {
    extern "C" {
        fn signal(signum: i32, handler: usize) -> usize;
    }
    const SIGPIPE: i32 = 13;
    const SIG_DFL: usize = 0;
    // SAFETY: restores the default action of one signal, before any
    // thread is started; libc's `signal` has no other precondition.
    unsafe {
        signal(SIGPIPE, SIG_DFL);
    }
}

fn main() -> ExitCode {
    #[cfg(unix)]
    end_quietly_on_closed_pipe();
    let cli = Cli::parse();
    // Under `mpirun`/`srun` (the `mpi` build): MPI until the end of main.
    #[cfg(feature = "mpi")]
    let _mpi = demwave::comm::mpi::start();
    let ranks = demwave::comm::world().size();
    let outcome = if ranks > 1
        && !matches!(cli.command, Command::Run { .. } | Command::Resume { .. } | Command::Check { .. } | Command::Plan { .. })
    {
        Err(Failure::Input(format!(
            "error: only `run`, `resume`, `check` and `plan` run on more than one rank ({ranks} here); run this command as one process (docs/parallel.md)\n"
        )))
    } else {
        main_inner(cli)
    };
    // Every rank ends with the same code; rank 0 alone says why.
    let root = demwave::comm::is_root();
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            if root {
                eprint!("{m}");
            }
            ExitCode::from(2)
        }
        Err(Failure::Run(m)) => {
            if root {
                eprintln!("error: {m}");
            }
            ExitCode::from(3)
        }
        Err(Failure::Interrupted(m)) => {
            if root {
                eprintln!("{m}");
            }
            ExitCode::from(130)
        }
    }
}

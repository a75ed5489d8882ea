//! The `demwave` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use demwave::lang::{self, Diag};
use demwave::plan::compile::compile;
use demwave::plan::run::{default_out_dir, run_compiled, RunError, RunOptions};
use demwave::scene::Scene;

#[derive(Parser)]
#[command(
    name = "demwave",
    version,
    about = "2D DEM simulation of seismic waves with dynamic artificial boundaries"
)]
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
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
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
    },
}

enum Failure {
    Input(String),
    Run(String),
}

fn load(args: &SceneArgs) -> Result<Scene, Failure> {
    let mut overrides = Vec::new();
    for s in &args.sets {
        overrides
            .push(lang::parse_override(s).map_err(|m| Failure::Input(format!("error: {m}\n")))?);
    }
    lang::load(&args.scene, &overrides)
        .map_err(|(d, text)| Failure::Input(d.render(&args.scene.to_string_lossy(), &text)))
}

fn input_error(scene: &Scene, d: Diag) -> Failure {
    Failure::Input(d.render(&scene.path, &scene.text))
}

fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T, Failure> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err(Failure::Input(
                "error: --threads must be at least 1\n".into(),
            ));
        }
        b = b.num_threads(n);
    }
    let pool = b
        .build()
        .map_err(|e| Failure::Run(format!("cannot start threads: {e}")))?;
    Ok(pool.install(f))
}

fn main_inner(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Check { scene } => {
            let s = load(&scene)?;
            let c = with_threads(scene.threads, || compile(&s))?.map_err(|d| input_error(&s, d))?;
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
        Command::Plan { scene } => {
            let s = load(&scene)?;
            let c = with_threads(scene.threads, || compile(&s))?.map_err(|d| input_error(&s, d))?;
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
            for p in &c.packs {
                let brick = match p.brick {
                    Some(b) => format!(
                        ", pbrick {:.3} x {:.3} m with {} disks",
                        b[0], b[1], p.brick_disks
                    ),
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
            Ok(())
        }
        Command::Run { scene, out, quiet } => {
            let s = load(&scene)?;
            let out = out.unwrap_or_else(|| default_out_dir(&s));
            let opts = RunOptions {
                out: Some(out.clone()),
                quiet,
            };
            let result = with_threads(scene.threads, || {
                let mut c = compile(&s).map_err(RunError::Input)?;
                run_compiled(&s, &mut c, &opts)
            })?;
            match result {
                Ok(o) => {
                    let sm = &o.summary;
                    if !quiet {
                        eprintln!(
                            "{} disks, {} steps in {:.2} s ({:.3e} particle-steps/s); output in {}",
                            sm["particles"],
                            sm["steps"],
                            sm["wall_seconds"].as_f64().unwrap_or(0.0),
                            sm["particle_steps_per_second"].as_f64().unwrap_or(0.0),
                            out.display()
                        );
                    }
                    Ok(())
                }
                Err(RunError::Input(d)) => Err(input_error(&s, d)),
                Err(RunError::Failed(m)) => Err(Failure::Run(m)),
            }
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match main_inner(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            eprint!("{m}");
            ExitCode::from(2)
        }
        Err(Failure::Run(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(3)
        }
    }
}

//! `demwave bench --mpi`: the full bar on 1 rank of 1 thread, 2 ranks of
//! 1 thread and 1 rank of 2 threads, side by side (each a fresh `demwave
//! run`, the three in turn, `repeat` times; the fastest of each kept),
//! with the halo's bytes and the exchange's time per step and the memory
//! per disk. Needs the `mpi` build and `mpirun` on the PATH.

use std::path::{Path, PathBuf};
use std::process::Command;

/// One configuration's fastest run.
#[derive(Clone, Debug)]
pub struct Scaled {
    pub label: &'static str,
    pub ranks: usize,
    pub threads: usize,
    pub wall: f64,
    pub steps: u64,
    pub disks: u64,
    /// Every rank's peak resident memory, summed.
    pub peak_rss: f64,
    /// Per step: bytes a rank sends (the largest), time in the exchange (rank 0's).
    pub bytes_per_step: f64,
    pub exchange_per_step: f64,
}

impl Scaled {
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "case": self.label, "ranks": self.ranks, "threads": self.threads, "wall_seconds": self.wall,
            "steps": self.steps, "disks": self.disks, "peak_rss_bytes": self.peak_rss,
            "memory_per_disk_bytes": self.peak_rss / self.disks.max(1) as f64,
            "halo_bytes_per_step": self.bytes_per_step, "exchange_seconds_per_step": self.exchange_per_step,
            "compute_seconds_per_disk_step": self.wall * (self.ranks * self.threads) as f64 / (self.steps as f64 * self.disks as f64),
        })
    }
}

const CONFIGS: [(&str, usize, usize); 3] = [("1 rank x 1 thread", 1, 1), ("2 ranks x 1 thread", 2, 1), ("1 rank x 2 threads", 1, 2)];

fn one(exe: &Path, scene: &Path, sets: &[String], out: &Path, ranks: usize, threads: usize) -> Result<serde_json::Value, String> {
    let mut c = if ranks == 1 {
        Command::new(exe)
    } else {
        let mut c = Command::new("mpirun");
        c.args(["--allow-run-as-root", "-np", &ranks.to_string()]).arg(exe);
        c
    };
    c.arg("run").arg(scene).args(["--quiet", "--threads", &threads.to_string(), "--out"]).arg(out);
    for s in sets {
        c.args(["--set", s]);
    }
    let o = c.output().map_err(|e| format!("cannot start the run ({e}); `--mpi` needs `mpirun` on the PATH"))?;
    if !o.status.success() {
        return Err(format!("the run on {ranks} rank(s) failed: {}", String::from_utf8_lossy(&o.stderr)));
    }
    let text = std::fs::read_to_string(out.join("summary.json")).map_err(|e| e.to_string())?;
    serde_json::from_str(&text).map_err(|e| e.to_string())
}

fn scaled(label: &'static str, ranks: usize, threads: usize, s: &serde_json::Value) -> Scaled {
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(0.0);
    let per_rank = |key: &str| s["ranks"][key].as_array().map(|a| a.iter().map(num).collect::<Vec<f64>>());
    Scaled {
        label,
        ranks,
        threads,
        wall: num(&s["wall_seconds"]),
        steps: s["steps"].as_u64().unwrap_or(0),
        disks: s["particles"].as_u64().unwrap_or(0),
        peak_rss: per_rank("peak_rss_bytes").map_or(num(&s["peak_rss_bytes"]), |v| v.iter().sum()),
        bytes_per_step: per_rank("bytes_sent_per_step").map_or(0.0, |v| v.iter().cloned().fold(0.0, f64::max)),
        exchange_per_step: per_rank("exchange_seconds_per_step").map_or(0.0, |v| v[0]),
    }
}

/// Runs the three configurations `repeat` times each, in turn, on
/// `scene` (with `sets`); returns the fastest run of each.
pub fn compare(scene: &Path, sets: &[String], repeat: usize, out: &Path) -> Result<Vec<Scaled>, String> {
    let exe: PathBuf = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut best: Vec<Option<Scaled>> = vec![None; CONFIGS.len()];
    for k in 0..repeat {
        for (n, &(label, ranks, threads)) in CONFIGS.iter().enumerate() {
            let dir = out.join(format!("{ranks}x{threads}-{k}"));
            let s = scaled(label, ranks, threads, &one(&exe, scene, sets, &dir, ranks, threads)?);
            eprintln!("{label}: {:.2} s", s.wall);
            if best[n].as_ref().is_none_or(|b| s.wall < b.wall) {
                best[n] = Some(s);
            }
        }
    }
    Ok(best.into_iter().flatten().collect())
}

/// The comparison's lines, with the targets.
pub fn report(runs: &[Scaled]) -> String {
    let mut out = String::from("case                  wall (s)  memory/disk (B)  halo B/step  exchange ms/step\n");
    for r in runs {
        out += &format!(
            "{:<20} {:>9.2} {:>16.0} {:>12.0} {:>16.3}\n",
            r.label,
            r.wall,
            r.peak_rss / r.disks.max(1) as f64,
            r.bytes_per_step,
            1e3 * r.exchange_per_step
        );
    }
    if let [one, two, threads] = runs {
        let speedup = one.wall / two.wall;
        let against_threads = two.wall / threads.wall;
        let memory = (two.peak_rss / two.disks as f64) / (one.peak_rss / one.disks as f64);
        out += &format!("2 ranks / 1 rank (1 thread each): {speedup:.2}x (target >= 1.8x)\n");
        out += &format!("2 ranks x 1 thread against 1 rank x 2 threads: {against_threads:.2} of its time (target within 1.10)\n");
        out += &format!("memory per disk on 2 ranks, of one process's: {memory:.2} (target within 1.15)\n");
    }
    out
}

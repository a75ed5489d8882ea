//! demwave's performance targets (docs/performance.md), checked against a bench's own figures,
//! so that every `demwave bench` says which it met on this machine today.

use super::{Measured, Speedup};

/// One target: what it asks, what this bench measured, whether that meets
/// it (`None` when the bench did not run the cases it needs).
pub struct Target {
    pub asks: &'static str,
    pub measured: String,
    pub met: Option<bool>,
}

impl Target {
    pub fn line(&self) -> String {
        let verdict = match self.met {
            Some(true) => "met",
            Some(false) => "NOT met",
            None => "not measured",
        };
        format!("{:<48} {verdict:<12} {}", self.asks, self.measured)
    }
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({ "asks": self.asks, "measured": self.measured, "met": self.met })
    }
}

/// Particle-steps per second of the rows whose case starts with `family`
/// on `threads` threads, by case, in the bench's order.
fn rates<'a>(rows: &'a [Measured], family: &str, threads: usize) -> Vec<(&'a str, f64)> {
    rows.iter()
        .filter(|m| m.name.starts_with(family) && m.threads == threads)
        .map(|m| (m.name.as_str(), m.particle_steps_per_second))
        .collect()
}

/// The targets against `rows` and `speedups` (a full bench has them all;
/// `--only` or `--quick` leave some unmeasured).
pub fn check(rows: &[Measured], speedups: &[Speedup]) -> Vec<Target> {
    let mut out = Vec::new();
    let reference = rates(rows, "reference", 1);
    out.push(Target {
        asks: "reference >= 2.2e7 particle-steps/s per core",
        measured: reference.iter().map(|(_, r)| format!("{r:.3e} on 1 thread")).collect(),
        met: reference.first().map(|(_, r)| *r >= 2.2e7),
    });
    let bonded = rates(rows, "bonded lattice", 1);
    let slowest = bonded.iter().map(|(_, r)| *r).fold(f64::INFINITY, f64::min);
    out.push(Target {
        asks: "bonded lattice >= 1.5e7 particle-steps/s",
        measured: if bonded.is_empty() { String::new() } else { format!("slowest {slowest:.3e} on 1 thread") },
        met: (!bonded.is_empty()).then_some(slowest >= 1.5e7),
    });
    let short: Vec<String> = speedups
        .iter()
        .filter(|s| s.fastest < 1.8)
        .map(|s| format!("{} {:.2} (paired {:.2})", s.case, s.fastest, s.paired_median()))
        .collect();
    out.push(Target {
        asks: ">= 1.8x on 2 threads (fastest runs)",
        measured: if short.is_empty() { format!("{} cases, all >= 1.8", speedups.len()) } else { format!("below: {}", short.join(", ")) },
        met: (!speedups.is_empty()).then_some(short.is_empty()),
    });
    let (mut spreads, mut every_size) = (Vec::new(), true);
    for family in ["bonded lattice", "random pack"] {
        for threads in [1, 2] {
            let r = rates(rows, family, threads);
            every_size &= r.len() == 4;
            if r.len() < 2 {
                continue;
            }
            let (lo, hi) = r.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &(_, v)| (lo.min(v), hi.max(v)));
            spreads.push((format!("{family} {threads}t"), hi / lo));
        }
    }
    out.push(Target {
        asks: "cost per disk within 20 % from 10k to 640k",
        measured: spreads.iter().map(|(c, s)| format!("{c} +{:.0} %", 100.0 * (s - 1.0))).collect::<Vec<_>>().join(", "),
        // Over all four sizes only (not with `--quick`).
        met: every_size.then(|| spreads.iter().all(|(_, s)| *s <= 1.2)),
    });
    let over: Vec<String> = rows
        .iter()
        .filter(|m| m.peak_rss_per_disk > 400.0)
        .map(|m| format!("{} {}t {:.0} B (anonymous {:.0})", m.name, m.threads, m.peak_rss_per_disk, m.held_anon_per_disk))
        .collect();
    out.push(Target {
        asks: "<= 400 B per disk (resident, the case's peak)",
        measured: if over.is_empty() { format!("{} rows, all <= 400", rows.len()) } else { format!("over: {}", over.join(", ")) },
        met: (!rows.is_empty() && rows.iter().all(|m| m.peak_rss_per_disk.is_finite())).then_some(over.is_empty()),
    });
    out
}

/// The absorbing layer's cost: one wavelength wide on three sides (the
/// first of `bench::LAYER_CASES`) over the dashpots, 2 threads, from
/// `bench::layer_cost`'s (case, threads, [median, q1, q3]) rows.
pub fn layer(ratios: &[(String, usize, [f64; 3])]) -> Target {
    let three = ratios.iter().find(|(case, threads, _)| *case == super::LAYER_CASES[0].0 && *threads == 2);
    Target {
        asks: "layer 1 wavelength, 3 sides <= 2x the dashpots",
        measured: three.map(|(_, _, [m, q1, q3])| format!("{m:.2}x ({q1:.2}-{q3:.2}) on 2 threads")).unwrap_or_default(),
        met: three.map(|(_, _, [m, _, _])| *m <= 2.0),
    }
}

/// Material damping's cost against [`super::damping_cost`]'s ratios: the
/// worst case of `form` within `limit`.
pub fn damping(ratios: &[(String, usize, [f64; 3])], form: &str, asks: &'static str, limit: f64) -> Target {
    let worst = ratios.iter().filter(|(case, _, _)| case.starts_with(form)).max_by(|a, b| a.2[0].total_cmp(&b.2[0]));
    Target {
        asks,
        measured: worst
            .map(|(case, t, [m, q1, q3])| format!("at most {m:.2}x ({q1:.2}-{q3:.2}), {case} on {t} thread(s)"))
            .unwrap_or_default(),
        met: worst.map(|(_, _, [m, _, _])| *m <= limit),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(name: &str, threads: usize, rate: f64, bytes: f64) -> Measured {
        Measured {
            name: name.into(),
            threads,
            disks: 1,
            contacts: 1,
            bonds: 0,
            steps: 1,
            runs: 1,
            seconds: 1.0,
            particle_steps_per_second: rate,
            rebuilds: 0,
            stage_share: Vec::new(),
            model_bytes_per_disk: bytes,
            peak_rss_per_disk: bytes,
            held_rss_per_disk: bytes,
            held_anon_per_disk: bytes,
            process_peak_bytes: 0.0,
        }
    }

    #[test]
    fn the_layer_s_target_reads_the_three_sided_box_on_two_threads() {
        let three = crate::bench::LAYER_CASES[0].0.to_string();
        let rows = vec![(three.clone(), 1, [2.5, 2.4, 2.6]), (three, 2, [1.9, 1.8, 2.0]), ("box (4 sides)".into(), 2, [2.3, 2.2, 2.4])];
        let t = layer(&rows);
        assert_eq!(t.met, Some(true), "{}", t.line());
        assert!(t.measured.starts_with("1.90x"), "{}", t.line());
        assert_eq!(layer(&rows[..1]).met, None);
    }

    #[test]
    fn each_target_is_met_or_not_by_the_figures() {
        let mut rows = vec![row("reference lattice 160k", 1, 2.3e7, 300.0)];
        for (k, size) in ["10k", "40k", "160k", "640k"].into_iter().enumerate() {
            for threads in [1, 2] {
                // The lattice within 20 % over the sizes; the pack 25 % apart.
                rows.push(row(&format!("bonded lattice {size}"), threads, 5e7 * (1.0 - 0.05 * k as f64), 350.0));
                rows.push(row(&format!("random pack {size}"), threads, if k == 3 { 4e7 } else { 5e7 }, 350.0));
            }
        }
        let speedups = vec![Speedup { case: "bonded lattice 10k".into(), fastest: 1.9, pairs: vec![1.9] }];
        let met = |rows: &[Measured], s: &[Speedup]| check(rows, s).into_iter().map(|t| t.met).collect::<Vec<_>>();
        assert_eq!(met(&rows, &speedups), [Some(true), Some(true), Some(true), Some(false), Some(true)]);
        rows.retain(|m| !m.name.starts_with("random pack"));
        rows[1].peak_rss_per_disk = 401.0;
        rows[0].particle_steps_per_second = 2.1e7;
        let slow = vec![Speedup { case: "x".into(), fastest: 1.7, pairs: vec![1.7] }];
        assert_eq!(met(&rows, &slow), [Some(false), Some(true), Some(false), None, Some(false)]);
    }
}

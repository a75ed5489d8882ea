//! Ground that breaks (fracture issue): bond strengths as rock engineers
//! write them, cracks as data, and the spall solution.

mod common;
use common::*;
use std::path::PathBuf;
use std::process::Command;

fn spall() -> PathBuf {
    root().join("scripts/verify/spall.dem")
}

/// The raised-cosine velocity pulse `M (1 - cos(2 pi t / T)) / 2` on (0, T).
fn pulse(m: f64, t_len: f64, t: f64) -> f64 {
    if t > 0.0 && t < t_len {
        0.5 * m * (1.0 - (2.0 * std::f64::consts::PI * t / t_len).cos())
    } else {
        0.0
    }
}

/// The 1D bar: the pulse's peak velocity and length, density, wave speed,
/// the bonds' share of the stress, where it is driven and where it ends.
#[derive(Clone, Copy)]
struct Bar {
    m: f64,
    t_len: f64,
    rho: f64,
    c: f64,
    share: f64,
    x0: f64,
    end: f64,
}

/// How the bar's far end reflects the pulse's stress.
#[derive(Clone, Copy, PartialEq)]
enum FarEnd {
    /// Free: the stress comes back with its sign turned (compression as tension).
    Free,
    /// Held: it comes back as it went (doubled at the end).
    Held,
}

/// The 1D prediction: driven at `x0`, its far end at `end`, the net
/// stress at `x` and `t` is `rho c (v(t - (2 end - x - x0) / c) -+ v(t -
/// (x - x0) / c))` (the reflected pulse less the incident one at a free
/// end: the tension; with it at a held end); a bond takes `share` of it.
/// The first time its crest (over x) reaches `strength`, and where the
/// crest is then, on grids of 1e-5 s and 1 cm.
fn first_tension(bar: &Bar, strength: f64) -> (f64, f64) {
    first_crest(bar, strength, FarEnd::Free)
}

fn first_crest(bar: &Bar, strength: f64, far: FarEnd) -> (f64, f64) {
    let Bar { m, t_len, rho, c, share, x0, end } = *bar;
    let incident = if far == FarEnd::Free { -1.0 } else { 1.0 };
    let mut t = end / c;
    while t < 3.0 * end / c {
        let (mut x, mut crest) = (end, (f64::NEG_INFINITY, end));
        while x > end - c * t_len {
            let tension = share * rho * c * (pulse(m, t_len, t - (2.0 * end - x - x0) / c) + incident * pulse(m, t_len, t - (x - x0) / c));
            if tension > crest.0 {
                crest = (tension, x);
            }
            x -= 0.01;
        }
        if crest.0 >= strength {
            return (t, crest.1);
        }
        t += 1e-5;
    }
    panic!("the tension never reaches {strength}");
}

#[test]
fn the_spall_breaks_where_and_when_the_1d_superposition_says() {
    let o = run_scene(&spall(), &[]);
    let cracks = &o.world.cracks;
    assert!(!cracks.is_empty(), "no bond broke");
    // The scene's numbers: rho 2500, c 1000 m/s, M 0.5 m/s, T 0.1 s, bonds
    // taking E_b / (E_c + E_b) = 1/2, strength 0.4 MPa; driven at the
    // first column (x = r = 0.25 m), free past the last (the box's end,
    // 200 m).
    let bar = Bar { m: 0.5, t_len: 0.1, rho: 2500.0, c: 1000.0, share: 0.5, x0: 0.25, end: 200.0 };
    let (t_pred, x_pred) = first_tension(&bar, 0.4e6);
    // The first step that breaks breaks a stretch of the bar at once (the
    // tension's crest is flat there); its middle is where it broke first.
    let first: Vec<_> = cracks.iter().filter(|c| c.step == cracks[0].step).collect();
    let (lo, hi) = first.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| (a.min(c.x), b.max(c.x)));
    let x = first.iter().map(|c| c.x).sum::<f64>() / first.len() as f64;
    let t = cracks[0].t;
    eprintln!(
        "spall, Pattern A: first breaks at t = {t:.5} s, x = {x:.3} m ({} bonds over {lo:.2}-{hi:.2} m); 1D: t = {t_pred:.5} s, x = {x_pred:.3} m ({:+.3} m, {:+.3} %)",
        first.len(),
        x - x_pred,
        100.0 * (t / t_pred - 1.0)
    );
    // Within 2 disk diameters (1 m) and 2 % of the time.
    assert!((x - x_pred).abs() < 1.0, "broke at {x} m, the 1D solution says {x_pred} m");
    assert!((t / t_pred - 1.0).abs() < 0.02, "broke at {t} s, the 1D solution says {t_pred} s");
    // All in tension, and near the free end until the tension gets back
    // to the driven end (held still once the pulse is in: doubled there).
    assert!(cracks.iter().all(|c| c.mode == demwave::model::contacts::BreakMode::Tension));
    assert!(cracks.iter().filter(|c| c.t < 0.39).all(|c| c.x > 150.0), "a crack far from the free end");
}

fn demwave_cmd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).output().unwrap()
}

/// `cracks.csv` as the csv crate reads it, and the summary's counts.
#[test]
fn cracks_are_the_same_rows_on_one_and_two_threads_and_the_summary_counts_them() {
    let dir = tmp_dir("fracture-threads");
    let run = |threads: &str| {
        let out = dir.join(format!("t{threads}"));
        let o = demwave_cmd(&["run", spall().to_str().unwrap(), "--quiet", "--threads", threads, "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (one, two) = (run("1"), run("2"));
    let bytes = |d: &PathBuf| std::fs::read(d.join("cracks.csv")).unwrap();
    assert_eq!(bytes(&one), bytes(&two));
    let mut reader = csv::Reader::from_path(one.join("cracks.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    assert_eq!(header.iter().collect::<Vec<_>>(), ["step", "t", "x", "y", "mode", "disk_i", "disk_j", "bond"]);
    let mut rows = 0;
    let mut last_step = 0u64;
    for rec in reader.records() {
        let rec = rec.unwrap();
        assert_eq!(rec.len(), header.len());
        let step: u64 = rec[0].parse().unwrap();
        assert!(step >= last_step, "rows out of order");
        last_step = step;
        assert!(rec[4] == *"tension" || rec[4] == *"shear");
        rows += 1;
    }
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(one.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["cracks"]["total"], rows);
    assert_eq!(summary["cracks"]["tension"].as_u64().unwrap() + summary["cracks"]["shear"].as_u64().unwrap(), rows as u64);
    assert_eq!(summary["bonds_broken"], rows, "every break in the dynamic stage is a crack");
    eprintln!("spall: {rows} cracks, the same rows on 1 and 2 threads");
    // The crack map, a PNG as an image viewer reads it.
    let o = demwave_cmd(&["plot", one.to_str().unwrap(), "cracks"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("({rows} cracks)")));
    let map = image::open(one.join("cracks.png")).unwrap().to_rgb8();
    assert_eq!(map.dimensions(), (800, 500));
    // Red markers (tension) are drawn.
    assert!(map.pixels().any(|p| p.0 == [200, 30, 30]), "no tension marker on the map");
    // A run that broke nothing has no map.
    let quiet = dir.join("quiet");
    let o = demwave_cmd(&["run", spall().to_str().unwrap(), "--quiet", "--set", "sigma_t=none", "--out", quiet.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!quiet.join("cracks.csv").exists(), "an unbreakable bar wrote cracks");
}

/// Strength scatter drawn per bond from the pack's seed: one seed breaks
/// the same bonds, another others; a weaker spread breaks sooner.
#[test]
fn scattered_strengths_break_the_same_bonds_for_one_seed() {
    let dir = tmp_dir("fracture-scatter");
    let text = std::fs::read_to_string(spall()).unwrap().replace("tensile_strength = sigma_t", "tensile_strength = (sigma_t, sd)");
    let text = text.replace("param duration", "param sd = 0.08 MPa\nparam duration");
    let scene = write_scene(&dir, "spall.dem", &text);
    let bonds = |sets: &[&str]| -> Vec<u32> { run_scene(&scene, sets).world.cracks.iter().map(|c| c.bond).collect() };
    let a = bonds(&[]);
    assert!(!a.is_empty());
    assert_eq!(a, bonds(&[]), "one seed, other cracks");
    // The seed is the pack's: a lattice is the same disks for any seed.
    let b = bonds(&["seed=2"]);
    assert_ne!(a, b, "another seed, the same cracks");
    let uniform = run_scene(&spall(), &[]).world.cracks;
    let first = |c: &[demwave::model::cracks::Crack]| c[0].t;
    let scattered = run_scene(&scene, &[]).world.cracks;
    eprintln!(
        "scatter sd 0.08 MPa: first crack at {:.5} s (uniform {:.5} s), {} cracks (uniform {})",
        first(&scattered),
        first(&uniform),
        scattered.len(),
        uniform.len()
    );
    // The weakest of many scattered bonds goes before the mean strength would.
    assert!(first(&scattered) < first(&uniform));
    // Weibull of the same scale: the same seed, the same cracks; its
    // weakest bonds go first too.
    let weibull = write_scene(&dir, "weibull.dem", &text.replace("(sigma_t, sd)", "weibull(sigma_t, 8)"));
    let w1 = run_scene(&weibull, &[]).world.cracks;
    assert_eq!(w1, run_scene(&weibull, &[]).world.cracks);
    eprintln!("Weibull m = 8: first crack at {:.5} s, {} cracks", first(&w1), w1.len());
    assert!(first(&w1) < first(&uniform));
}

/// A bond's shear strength as a cohesion: the bar driven across (its x
/// held, a shear pulse) breaks its bonds in shear; a cohesion alone is
/// the shear strength, and a friction angle changes what breaks (the
/// criterion's own numbers are the unit test's in `model::contacts`).
#[test]
fn a_shear_pulse_breaks_bonds_in_shear_against_their_cohesion() {
    let dir = tmp_dir("fracture-cohesion");
    let text = std::fs::read_to_string(spall())
        .unwrap()
        .replace("fix all y", "fix all x")
        .replace("drive left { x = pulse }", "drive left { y = pulse }");
    let with = |n: usize, bond: &str| write_scene(&dir, &format!("s{n}.dem"), &text.replace("    tensile_strength = sigma_t", bond));
    let cracks = |n: usize, bond: &str| run_scene(&with(n, bond), &[]).world.cracks;
    let cohesion = cracks(1, "    cohesion = 0.15 MPa");
    assert!(!cohesion.is_empty(), "no bond broke in shear");
    assert!(cohesion.iter().all(|c| c.mode == demwave::model::contacts::BreakMode::Shear));
    assert_eq!(cohesion, cracks(3, "    shear_strength = 0.15 MPa"));
    // The vertical bonds carry the rows' swing as normal stress: a friction
    // angle on the same cohesion changes which break.
    assert_ne!(cohesion, cracks(2, "    cohesion = 0.15 MPa  friction_angle = 30"));
    // A stronger cohesion holds longer.
    let stronger = cracks(4, "    cohesion = 0.25 MPa");
    eprintln!(
        "shear pulse: the first bond breaks at {:.5} s at c = 0.15 MPa, at {:.5} s at 0.25 MPa",
        cohesion[0].t,
        stronger.first().map_or(f64::INFINITY, |c| c.t)
    );
    assert!(stronger.first().is_none_or(|c| c.t > cohesion[0].t));
}

#[test]
fn a_shear_pulse_breaks_at_a_held_end_where_and_when_the_1d_superposition_says() {
    // The spall bar moving sideways: a shear pulse down it, its far column
    // held, where the pulse comes back as it went: the shear stress
    // doubles there. A shear strength between one and two times the
    // bonds' share of the peak breaks the bar near the held end only,
    // when the crest of the incident and reflected pulses reaches it.
    let dir = tmp_dir("fracture-shear-1d");
    let text = std::fs::read_to_string(spall())
        .unwrap()
        .replace("fix all y", "fix all x\nfix right y rotation")
        .replace("drive left { x = pulse }", "drive left { y = pulse }")
        .replace("param duration = 0.42 s", "param duration = 0.36 s")
        // Periodic across: free top and bottom rows (no shear traction
        // there) would make it a beam's wave, 4 % slower than the pack's
        // shear wave.
        .replace("  brick    = (height, height)", "  brick    = (height, height)\n  periodic = y");
    let elastic = write_scene(&dir, "measured.dem", &text);
    let scene = demwave::load_scene(&elastic, &[]).unwrap();
    let (packs, _) = demwave::measure::report(&scene).unwrap();
    let (rho, cs) = (packs[0].rho, packs[0].cs);
    // The scene's numbers: M 0.5 m/s, T 0.1 s, the bonds' share of the
    // shear force kbs Ab / (ks + kbs Ab) = 1/2 (kappa 1 for both); driven
    // at the first column (x = r = 0.25 m), held at the last (x = 199.75 m).
    let bar = Bar { m: 0.5, t_len: 0.1, rho, c: cs, share: 0.5, x0: 0.25, end: 199.75 };
    let strength = 1.5 * bar.share * rho * cs * bar.m;
    let (t_pred, x_pred) = first_crest(&bar, strength, FarEnd::Held);
    let scene =
        write_scene(&dir, "shear.dem", &text.replace("    tensile_strength = sigma_t", &format!("    shear_strength = {strength} Pa")));
    let cracks = run_scene(&scene, &[]).world.cracks;
    assert!(!cracks.is_empty(), "no bond broke");
    let first: Vec<_> = cracks.iter().filter(|c| c.step == cracks[0].step).collect();
    let (lo, hi) = first.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| (a.min(c.x), b.max(c.x)));
    let t = cracks[0].t;
    eprintln!(
        "shear pulse at a held end, Pattern A (cs = {cs:.1} m/s, strength {:.4} MPa): first breaks at t = {t:.5} s, {} bonds over {lo:.2}-{hi:.2} m; 1D: t = {t_pred:.5} s ({:+.3} %), crest at x = {x_pred:.3} m",
        strength / 1e6,
        first.len(),
        100.0 * (t / t_pred - 1.0)
    );
    // The crest is at the held end (where the held column's own bonds
    // cannot shear): the first step's breaks reach from the bond nearest
    // it (the stress is flat within a step's rise for a few metres).
    let nearest = first.iter().map(|c| (c.x - x_pred).abs()).fold(f64::INFINITY, f64::min);
    assert!(nearest < 1.0, "the first breaks ({lo}-{hi} m) end {nearest} m from where the 1D solution has its crest ({x_pred} m)");
    assert!((t / t_pred - 1.0).abs() < 0.02, "broke at {t} s, the 1D solution says {t_pred} s");
    assert!(cracks.iter().all(|c| c.mode == demwave::model::contacts::BreakMode::Shear));
    // The incident pulse alone (its share of the peak below the strength)
    // breaks nothing on its way: every crack is within a pulse length of
    // the held end.
    assert!(cracks.iter().all(|c| c.x > 199.75 - cs * bar.t_len), "a crack far from the held end");
}

#[test]
fn inconsistent_or_bad_strengths_are_refused_where_they_are_written() {
    let dir = tmp_dir("fracture-bad");
    let base = "material rock {\n  density = 2500 kg/m3  E_c = 1e9 Pa\n  bond { E_b = 1e9 Pa  BOND }\n}\n\
                pack p { material = rock  box = (0, 0, 5, 5)  radius = 0.25 m }\nrun { duration = 0.01 s }\n";
    let cases = [
        ("cohesion = 1 MPa  shear_strength = 1 MPa", "not both"),
        ("shear_strength = 1 MPa  friction_angle = 30", "goes with a `cohesion`"),
        ("friction_angle = 30", "needs a `cohesion`"),
        ("cohesion = 1 MPa  friction_angle = 95", "from 0 to 85"),
        ("tensile_strength = (1 MPa, -1 MPa)", "standard deviation"),
        ("tensile_strength = (1 MPa, 1 MPa, 1 MPa)", "(mean, sd)"),
        ("tensile_strength = 0 Pa", "positive"),
        ("cohesion = (1 MPa, 0.1 s)", "`cohesion`"),
        ("tensile_strength = weibull(1 MPa, 0.5)", "Weibull modulus"),
        ("tensile_strength = weibull(1 MPa)", "weibull(scale, m)"),
        ("tensile_strength = normal(1 MPa, 2)", "weibull(scale, m)"),
    ];
    for (bond, says) in cases {
        let path = write_scene(&dir, "bad.dem", &base.replace("BOND", bond));
        let o = demwave_cmd(&["check", path.to_str().unwrap()]);
        let e = String::from_utf8_lossy(&o.stderr);
        eprintln!("{bond}: {}", e.lines().next().unwrap_or(""));
        assert_eq!(o.status.code(), Some(2), "{bond}: {e}");
        assert!(e.contains(says) && e.contains("bad.dem:3:"), "{bond}: `{says}` not in {e}");
    }
}

/// Monitor quantities count the cracks, of the whole model and of a group
/// (a crack with a disk in it), by mode; a scene whose bonds cannot break
/// is told so.
#[test]
fn monitors_count_the_cracks_of_the_model_and_of_a_group() {
    let dir = tmp_dir("fracture-monitors");
    let text = std::fs::read_to_string(spall()).unwrap()
        + "group spall = box(170, 0, 180, 5)\n\
           monitor all_of_it { record = cracks, cracks_tension, cracks_shear }\n\
           monitor zone { group = spall  record = cracks }\n";
    let scene = write_scene(&dir, "spall.dem", &text);
    let o = run_scene(&scene, &[]);
    let r = &o.recorder;
    let last = |n: &str| *col(r, n).last().unwrap();
    let n = o.world.cracks.len() as f64;
    assert_eq!(last("all_of_it.cracks"), n);
    assert_eq!(last("all_of_it.cracks_tension") + last("all_of_it.cracks_shear"), n);
    let in_zone = o.world.cracks.iter().filter(|c| c.x >= 169.75 && c.x <= 180.25).count() as f64;
    eprintln!("cracks: {n} in all, {} with a disk in 170-180 m ({in_zone} with their midpoint there)", last("zone.cracks"));
    assert!(last("zone.cracks") >= in_zone && last("zone.cracks") > 0.0 && last("zone.cracks") < n);
    // The count only grows, and starts at zero.
    let all = col(r, "all_of_it.cracks");
    assert_eq!(all[0], 0.0);
    assert!(all.windows(2).all(|w| w[1] >= w[0]));

    let unbreakable =
        std::fs::read_to_string(spall()).unwrap().replace("    tensile_strength = sigma_t\n", "") + "monitor c { record = cracks }\n";
    let path = write_scene(&dir, "unbreakable.dem", &unbreakable);
    let out = demwave_cmd(&["run", path.to_str().unwrap(), "--quiet", "--out", dir.join("o").to_str().unwrap()]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(e.contains("no bond can break") && e.contains("unbreakable.dem:"), "{e}");
    let point = std::fs::read_to_string(spall()).unwrap() + "monitor p { at = (5, 1)  record = cracks }\n";
    let path = write_scene(&dir, "point.dem", &point);
    let out = demwave_cmd(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("for a group or the whole model"));
}

#[test]
fn the_damaged_tunnel_cracks_at_its_wall_first_and_more_under_a_stronger_input() {
    // The paper's tunnel, scaled (60 m square, r 5 m, T 0.05 s), its bonds
    // given strengths: the SV pulse's shear stress rho cs M is 0.65 MPa at
    // M = 0.4 m/s, under the bonds' share of their tensile strength; the
    // hole concentrates it at its wall, 45 degrees off the vertical, where
    // the first crack opens once the pulse is strong enough.
    let tunnel = root().join("scripts/paper/tunnel.dem");
    let scaled = ["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15", "sigma_t=2MPa", "tau_c=4MPa"];
    let cracks_at = |m: &str| {
        let set = format!("M={m}m/s");
        let sets: Vec<&str> = scaled.iter().copied().chain([set.as_str()]).collect();
        run_scene(&tunnel, &sets).world.cracks
    };
    let (centre, r) = ((30.0, 30.0), 5.0);
    let mut counts = Vec::new();
    for m in ["0.4", "0.45", "0.5"] {
        let cracks = cracks_at(m);
        let from_centre = |c: &demwave::model::cracks::Crack| (c.x - centre.0).hypot(c.y - centre.1);
        eprintln!(
            "damaged tunnel, M = {m} m/s: {} cracks, the first {:.2} m from the tunnel's centre",
            cracks.len(),
            cracks.first().map_or(f64::NAN, from_centre)
        );
        if let Some(first) = cracks.first() {
            assert!(
                from_centre(first) < r + 1.0,
                "M = {m}: the first crack at {:.2} m from the centre, the wall at {r} m",
                from_centre(first)
            );
            // Off the vertical and horizontal axes: where SV's hoop stress peaks.
            let angle = (first.y - centre.1).atan2(first.x - centre.0).to_degrees().rem_euclid(90.0);
            assert!((20.0..70.0).contains(&angle), "M = {m}: the first crack at {angle:.0} degrees");
        }
        counts.push(cracks.len());
    }
    assert_eq!(counts[0], 0, "the weaker pulse broke bonds");
    assert!(counts[1] > 0 && counts[2] > counts[1], "the crack count does not grow with the input: {counts:?}");
}

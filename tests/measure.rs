//! `demwave measure` (issue 17, item 1): speeds measured on the pack
//! against closed forms on the lattice and an independent arrival-time
//! measurement on a random bar.

mod common;
use common::script::demwave;
use common::*;

fn speeds(sets: &[&str]) -> demwave::measure::PackSpeeds {
    let scene = demwave::load_scene(&bar(), sets).unwrap();
    demwave::measure::pack_speeds(&scene, 0).unwrap()
}

#[test]
fn on_the_lattice_cp_is_eq_11_and_cs_is_cp_over_root_2() {
    // The square lattice with kn = ks (kappa 1): cp = sqrt((E_c + E_b) /
    // rho) exactly; a transverse wave along x rotates the disks, which
    // halves the contacts' shear stiffness: cs = cp / sqrt(2).
    let s = speeds(&["length=200", "height=5"]);
    assert!((s.rho - 2500.0).abs() < 1e-9, "rho {}", s.rho);
    assert!((s.cp - 1000.0).abs() < 0.005 * 1000.0, "cp {}", s.cp);
    let cs = 1000.0 / 2f64.sqrt();
    assert!((s.cs - cs).abs() < 0.005 * cs, "cs {} against {cs}", s.cs);
    eprintln!("lattice: cp {:.2} m/s (exact 1000), cs {:.2} m/s (exact {cs:.2})", s.cp, s.cs);
}

#[test]
fn on_a_random_bar_the_measured_cp_is_the_pulse_s_arrival_speed() {
    // An independent measurement: the paper bar's own pulse (4 times as
    // long, another geometry), timed by its peaks between P2 and P4.
    let sets = ["length=200", "height=5", "T=0.1", "duration=0.3", "pattern=B", "lambda=2.0", "right=fixed"];
    let s = speeds(&sets);
    let o = run_scene(&bar(), &sets);
    let x = |name: &str| match o.recorder.monitors().iter().find(|m| m.name == name).unwrap().target {
        demwave::io::record::Target::Disk(k) => o.world.disks.x0[k],
        _ => unreachable!(),
    };
    let (_, t2) = peak_in(&o.recorder, "P2.vx", 0.0, 0.25);
    let (_, t4) = peak_in(&o.recorder, "P4.vx", 0.0, 0.3);
    let arrival = (x("P4") - x("P2")) / (t4 - t2);
    eprintln!("Pattern B lambda 2: measured cp {:.1} m/s, arrival speed {arrival:.1} m/s, eq. 11 {:.1}", s.cp, s.cp_eq11);
    assert!((s.cp - arrival).abs() < 0.02 * arrival, "measured {} against arrival {arrival}", s.cp);
    assert!(s.cp < 0.92 * s.cp_eq11, "eq. 11 {} overestimates less than expected: {}", s.cp_eq11, s.cp);
}

#[test]
fn the_command_prints_text_and_json_and_caches() {
    let dir = tmp_dir("measure");
    let cache = dir.join("cache");
    let path = bar();
    let args = ["measure", path.to_str().unwrap(), "--set", "length=100", "--set", "height=5", "--set", "pattern=B", "--json"];
    let run = |cache: &std::path::Path| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_demwave")).args(args).env("DEMWAVE_CACHE", cache).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let first = run(&cache);
    let p = &first["packs"][0];
    assert_eq!(p["name"], "bar");
    for k in ["rho", "cp", "cs"] {
        assert!(p[k].as_f64().unwrap() > 0.0, "{k}: {p}");
    }
    assert_eq!(first["sides"].as_array().unwrap().len(), 4);
    let entries = std::fs::read_dir(&cache).unwrap().count();
    assert_eq!(entries, 1, "one cache entry");
    // A second run reads it: the same numbers to the bit.
    assert_eq!(run(&cache), first);
    let text = demwave(&["measure", bar().to_str().unwrap(), "--set", "length=100", "--set", "height=5"], &dir);
    let out = String::from_utf8_lossy(&text.stdout);
    assert!(out.contains("pack bar: rho 2500.0 kg/m3, cp ") && out.contains("side right: 10 disks"), "{out}");
}

#[test]
fn measured_speeds_reach_the_boundary_and_the_plan_says_so() {
    let dir = tmp_dir("measured-plan");
    let scene = write_scene(
        &dir,
        "m.dem",
        "param c = measured\n\
         material rock { density = 2500 kg/m3  E_c = 1.25e9 Pa  bond { E_b = 1.25e9 Pa } }\n\
         pack p { pattern = B  box = (0, 0, 40, 8)  r_min = 0.2  lambda = 1.5  seed = 3  brick = (4, 4) }\n\
         boundary right { kind = viscous  cp = c }\n\
         boundary left { kind = viscous  cp = 1000 m/s  cs = 700 m/s }\n\
         run { duration = 0.01 s }\n",
    );
    let o = demwave(&["plan", scene.to_str().unwrap()], &dir);
    let plan = String::from_utf8_lossy(&o.stdout);
    assert!(plan.contains("boundary right: cp = ") && plan.contains("(measured), cs = "), "{plan}");
    assert!(plan.contains("boundary left: cp = 1000.0 m/s (as written, or eq. 11), cs = 700.0 m/s (as written, or eq. 11)"), "{plan}");
    let bad = write_scene(&dir, "bad.dem", &std::fs::read_to_string(&scene).unwrap().replace("cp = 1000 m/s", "cp = -3 m/s"));
    let o = demwave(&["check", bad.to_str().unwrap()], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(script::stderr(&o).contains("`cp` must be positive, got -3"), "{}", script::stderr(&o));
}

/// The suite measures with a cache of its own, empty when the test process
/// started, never the user's: a test of a measurement must run it. (The
/// cache's key also holds the program's version and the measuring code,
/// so a cache written by an older demwave is not read: src/measure/cache.rs.)
#[test]
fn the_tests_measure_with_a_cache_of_their_own() {
    let own = common::own_cache_dir();
    let set = std::env::var_os("DEMWAVE_CACHE").map(std::path::PathBuf::from);
    assert_eq!(set.as_deref(), Some(own.as_path()), "DEMWAVE_CACHE is the process's own");
    if let Some(home) = std::env::var_os("HOME") {
        assert!(!own.starts_with(std::path::Path::new(&home).join(".cache")), "{}", own.display());
    }
    // A pack no other test measures: absent at first, measured, then there.
    let sets = ["length=60", "height=4", "pattern=B", "seed=424242"];
    let scene = demwave::load_scene(&bar(), &sets).unwrap();
    let entry = own.join(format!("{}.json", demwave::measure::cache_key(&scene, 0)));
    assert!(!entry.exists(), "{} before any measurement", entry.display());
    let _ = speeds(&sets);
    assert!(entry.is_file(), "the measurement was written to the test's own cache");
}

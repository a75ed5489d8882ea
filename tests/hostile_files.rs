//! Hostile input, round 2: the files around a run (histories that `post`
//! and `plot` read, checkpoints `resume` reads, records and tables a scene
//! reads, what scripts write, snapshots a run would write) end in a
//! located exit 2, never a panic, a hang or an allocation the machine
//! cannot serve, and nothing lands outside the output folder or under a
//! final name after a failure. Each test names the class it guards; the
//! fuzzer (tests/fuzz_surfaces.rs) runs them mutated.

mod common;
use common::script::{assert_bad, demwave, stderr};
use common::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A tiny bonded bar recorded at two points: a run of it takes a fraction
/// of a second.
const BAR: &str = "\
material rock { density = 2500 kg/m3  E_c = 1.25e9 Pa  bond { E_b = 1.25e9 Pa } }
pack bar { pattern = A  box = (0, 0, 20 m, 2 m)  radius = 0.25 m }
wave pulse = raised_cosine(0.5 m/s, 0.02 s)
drive left { x = pulse }
monitor a { at = (2 m, 1 m)  record = vx, ux }
monitor b { at = (18 m, 1 m)  record = vx, ax }
run { duration = 0.05 s }
";

/// A finished run of [`BAR`] in `dir/run`.
fn bar_run(dir: &Path) -> std::path::PathBuf {
    write_scene(dir, "bar.dem", BAR);
    let o = demwave(&["run", "bar.dem", "--quiet", "--out", "run"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    dir.join("run")
}

/// `demwave ARGS` in `dir`, killed after `limit`: None if it had to be.
fn bounded(args: &[&str], dir: &Path, limit: Duration) -> Option<std::process::Output> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_demwave"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while start.elapsed() < limit {
        if child.try_wait().unwrap().is_some() {
            return Some(child.wait_with_output().unwrap());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// The histories file with `edit` applied to its lines.
fn edited_histories(run: &Path, to: &Path, edit: impl Fn(&mut Vec<String>)) {
    let text = std::fs::read_to_string(run.join("histories.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    edit(&mut lines);
    std::fs::create_dir_all(to).unwrap();
    std::fs::write(to.join("histories.csv"), lines.join("\n") + "\n").unwrap();
}

/// Class 1 (panics in post-processing): degenerate histories are refused
/// at their line and column, and no spectra or transfer file appears.
#[test]
fn post_refuses_degenerate_histories_at_their_place() {
    let dir = tmp_dir("hostile-histories");
    let run = bar_run(&dir);
    type Edit<'a> = &'a dyn Fn(&mut Vec<String>);
    let cases: &[(&str, Edit, &str)] = &[
        (
            "equal",
            &|l| {
                for line in l.iter_mut().skip(1) {
                    let rest = line[line.find(',').unwrap()..].to_string();
                    *line = format!("0{rest}");
                }
            },
            "histories.csv:3:1: the time 0e0 s does not follow",
        ),
        ("nan", &|l| l[4] = format!("NaN{}", &l[4][l[4].find(',').unwrap()..]), "histories.csv:5:1: the time `NaN` is not finite"),
        ("inf", &|l| l[4] = format!("inf{}", &l[4][l[4].find(',').unwrap()..]), "histories.csv:5:1: the time `inf` is not finite"),
        ("long", &|l| l[3].push_str(",1,2"), "histories.csv:4:1: this row has 7 fields, the header 5"),
        ("short", &|l| l[3] = l[3].rsplit_once(',').unwrap().0.to_string(), "histories.csv:4:1: this row has 4 fields"),
        ("word", &|l| l[6] = l[6].replacen(",", ",abc", 1), "histories.csv:7:"),
        ("header", &|l| l[0] = l[0].replacen("t,", "time,", 1), "histories.csv:1:1: a histories file starts with the column `t`"),
    ];
    for (name, edit, message) in cases {
        let bad = dir.join(name);
        edited_histories(&run, &bad, edit);
        let b = bad.to_str().unwrap();
        for args in [
            vec!["post", "spectra", b, "--monitor", "b.ax"],
            vec!["post", "transfer", b, "--from", "a.vx", "--to", "b.vx"],
            vec!["plot", b, "a.vx"],
        ] {
            let o = demwave(&args, &dir);
            assert_bad(&o, &[message]);
            assert!(!stderr(&o).starts_with("error:"), "a located error is shown as such: {}", stderr(&o));
        }
        for f in ["spectra.csv", "spectra.png", "transfer.csv", "transfer.png", "plot.png"] {
            assert!(!bad.join(f).exists(), "{name}: {f} written");
        }
    }
}

/// Class 1: Rhai's `r.transfer(a, b, smoothing)` with a negative or NaN
/// bandwidth is an error at the call, as the command line's is.
#[test]
fn a_script_s_transfer_refuses_a_bad_bandwidth() {
    let dir = tmp_dir("hostile-transfer-script");
    write_scene(&dir, "bar.dem", BAR);
    for bad in ["-5.0", "parse_float(\"NaN\")"] {
        let script = format!("let r = run(scene(\"bar.dem\"));\nlet t = r.transfer(\"a.vx\", \"b.vx\", {bad});\n");
        std::fs::write(dir.join("t.rhai"), script).unwrap();
        let o = demwave(&["script", "t.rhai"], &dir);
        assert_bad(&o, &["t.rhai:2:", "the Konno-Ohmachi bandwidth must be positive"]);
    }
    let o = demwave(&["post", "transfer", "nowhere", "--from", "a", "--to", "b", "--smoothing=-5"], &dir);
    assert_bad(&o, &["the Konno-Ohmachi bandwidth must be positive, got -5"]);
}

/// Class 2 (hangs): a FIFO where a checkpoint or histories file should be
/// is refused at once, not opened (opening a FIFO blocks until a writer
/// comes); so is a device (`/dev/zero` never ends) and a folder.
#[test]
fn fifos_and_devices_are_refused_not_opened() {
    let dir = tmp_dir("hostile-fifo");
    std::fs::create_dir_all(dir.join("fifo_run")).unwrap();
    std::fs::create_dir_all(dir.join("zero_run")).unwrap();
    for p in ["fifo_run/checkpoint.bin", "fifo_run/histories.csv", "h.csv"] {
        let made = Command::new("mkfifo").arg(dir.join(p)).status().unwrap();
        assert!(made.success());
    }
    for p in ["zero_run/checkpoint.bin", "zero_run/histories.csv"] {
        std::os::unix::fs::symlink("/dev/zero", dir.join(p)).unwrap();
    }
    let limit = Duration::from_secs(20);
    for args in [
        vec!["resume", "fifo_run", "--quiet"],
        vec!["post", "spectra", "fifo_run", "--monitor", "a.vx"],
        vec!["post", "transfer", "h.csv", "--from", "a.vx", "--to", "b.vx"],
        vec!["plot", "fifo_run", "a.vx"],
        vec!["resume", "zero_run", "--quiet"],
        vec!["post", "spectra", "zero_run", "--monitor", "a.vx"],
        vec!["plot", "zero_run", "a.vx"],
    ] {
        let o = bounded(&args, &dir, limit).unwrap_or_else(|| panic!("`demwave {}` did not end", args.join(" ")));
        assert_bad(&o, &["it is not a regular file"]);
    }
}

/// Class 3 (runaway memory): sizes are known before anything is allocated.
/// Under a 1 GiB address space, a table whose resampling would take 6.7e7
/// samples, and an AT2 header promising 5e7, are refused with the count.
#[test]
fn records_and_tables_are_sized_before_they_are_allocated() {
    let dir = tmp_dir("hostile-record-size");
    std::fs::write(dir.join("acc.csv"), "0, 0\n1e-6, 1\n67, 0\n").unwrap();
    std::fs::write(dir.join("big.AT2"), "PEER\nx\ny\nNPTS=50000000, DT=.005 SEC\n0.1 0.2 0.3\n").unwrap();
    let scene = |data: &str| {
        format!(
            "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa }}\npack bar {{ pattern = A  box = (0, 0, 5 m, 1 m)  radius = 0.25 m }}\n\
             wave w {{ data = {data}  quantity = acceleration  unit = \"m/s2\" }}\ndrive left {{ x = w }}\nrun {{ duration = 0.01 s }}\n"
        )
    };
    write_scene(&dir, "table.dem", &scene("table(\"acc.csv\")"));
    write_scene(&dir, "record.dem", &scene("record(\"big.AT2\")").replace("  quantity = acceleration  unit = \"m/s2\"", ""));
    for (file, message) in
        [("table.dem", "over 4194304 (the most a table may hold)"), ("record.dem", "NPTS = 50000000 must be between 2 and 4194304")]
    {
        let o = Command::new("sh")
            .arg("-c")
            .arg(format!("ulimit -v {} && exec \"$0\" check {file}", 1 << 20))
            .arg(env!("CARGO_BIN_EXE_demwave"))
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_bad(&o, &[message]);
    }
}

/// Class 4 (nonsense accepted): a record that is not finite in SI units,
/// or whose integration overflows at any sample (not only at a peak, which
/// a maximum would take past a NaN), is refused by `check`, at its data,
/// before a run could blame the time step; so is a band-pass that removes
/// the whole record, and an AT2 header naming NPTS twice.
#[test]
fn records_that_are_not_motions_are_refused_at_check() {
    let dir = tmp_dir("hostile-record-values");
    let at2 =
        |name: &str, header: &str, samples: &str| std::fs::write(dir.join(name), format!("PEER\nx\ny\n{header}\n{samples}\n")).unwrap();
    at2("huge.AT2", "NPTS=4, DT=.005 SEC", "1e308 1e308 -1e308 1e308");
    at2("tiny_dt.AT2", "NPTS=4, DT=1e-300 SEC", "0.1 0.5 -0.3 0.2");
    at2("long_dt.AT2", "NPTS=4, DT=1e300 SEC", "0.1 0.5 -0.3 0.2");
    at2("twice.AT2", "NPTS=4, NPTS=5, DT=.005 SEC", "1 2 3 4");
    at2("ok.AT2", "NPTS=400, DT=.005 SEC", &(0..400).map(|k| format!("{:.4}", (k as f64 * 0.3).sin() * 0.1)).collect::<Vec<_>>().join(" "));
    let scene = |record: &str, extra: &str| {
        format!(
            "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa }}\npack bar {{ pattern = A  box = (0, 0, 5 m, 1 m)  radius = 0.25 m }}\n\
             wave w {{ data = record(\"{record}\"){extra} }}\ndrive left {{ x = w }}\nrun {{ duration = 0.01 s }}\n"
        )
    };
    let cases = [
        ("huge.AT2", "", "is not finite in SI units"),
        ("tiny_dt.AT2", "", "the integrated motion is not finite"),
        ("long_dt.AT2", "", "the integrated motion is not finite"),
        ("twice.AT2", "", "names NPTS more than once"),
        ("ok.AT2", "  filter = (150 Hz, 0)", "at or above the record's Nyquist frequency (100 Hz"),
        ("ok.AT2", "  filter = (0, 0.1 Hz)", "below the lowest frequency the record resolves"),
        ("ok.AT2", "  filter = (10.01 Hz, 10.02 Hz)", "holds none of the record's frequencies"),
        ("ok.AT2", "  scale = 1e307", "prescribes a velocity of up to 2.9946e305 m/s, at or above the model's limit"),
    ];
    for (record, extra, message) in cases {
        write_scene(&dir, "scene.dem", &scene(record, extra));
        assert_bad(&demwave(&["check", "scene.dem"], &dir), &["scene.dem:3:", message]);
    }
    // The good record, filtered within its band, checks.
    write_scene(&dir, "scene.dem", &scene("ok.AT2", "  filter = (1 Hz, 20 Hz)"));
    let o = demwave(&["check", "scene.dem"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Class 7 (messages): a 100 MB number in an AT2 file is quoted cut short.
#[test]
fn a_huge_word_in_a_record_is_not_echoed_whole() {
    let dir = tmp_dir("hostile-record-word");
    let word = "1".repeat(100 << 20);
    std::fs::write(dir.join("r.AT2"), format!("PEER\nx\ny\nNPTS=4, DT=.005 SEC\n{word}x 2 3 4\n")).unwrap();
    write_scene(
        &dir,
        "scene.dem",
        "material rock { density = 2500 kg/m3  E_c = 1.25e9 Pa }\npack bar { pattern = A  box = (0, 0, 5 m, 1 m)  radius = 0.25 m }\n\
         wave w { data = record(\"r.AT2\") }\ndrive left { x = w }\nrun { duration = 0.01 s }\n",
    );
    let o = demwave(&["check", "scene.dem"], &dir);
    assert_bad(&o, &["line 5: `1111111111", "...` is not a number"]);
    assert!(o.stderr.len() < 10_000, "{} bytes of stderr", o.stderr.len());
}

/// Class 7: `--checkpoint-every 1e9s` is read as 1e9 and s (refused for
/// its size, not for a unit `e9s`); `1e3s` is 1000 s.
#[test]
fn a_wall_time_s_unit_is_its_trailing_letters() {
    let dir = tmp_dir("hostile-wall-time");
    write_scene(&dir, "bar.dem", BAR);
    let o = demwave(&["run", "bar.dem", "--quiet", "--checkpoint-every", "1e9s"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`1e9s` is not a positive wall time under 1e9 s") && !stderr(&o).contains("not a unit"), "{}", stderr(&o));
    let o = demwave(&["run", "bar.dem", "--quiet", "--out", "run", "--checkpoint-every", "1e3s"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Class 4: regions that hold no disk, regions of one name, and the site
/// scene's soil thicker than its model or of no thickness are refused at
/// the region.
#[test]
fn regions_must_hold_disks_and_have_their_own_names() {
    let dir = tmp_dir("hostile-regions");
    let base = "material rock { density = 2400 kg/m3  E_c = 8.64e8 Pa }\nmaterial soil { density = 1800 kg/m3  E_c = 7.2e7 Pa }\n\
                pack ground { material = rock  box = (0, 0, 20, 10)  radius = 0.25 m }\nrun { duration = 0.01 s }\n";
    for (regions, message) in [
        (
            "region lens { material = soil  box = (30 m, 0, 40 m, 5 m) }",
            "scene.dem:5:1: region `lens` holds no disk: its box spans x 30 to 40 m",
        ),
        (
            "region top { material = soil  above = ((0, 12 m), (20 m, 12 m)) }",
            "region `top` holds no disk: it is the ground above a line at y 12 to 12 m",
        ),
        (
            "region a { material = soil  box = (5 m, 5 m, 6 m, 6 m) }\nregion all { material = rock  box = (0, 0, 20 m, 10 m) }",
            "region `a` holds no disk",
        ),
        (
            "region a { material = soil  box = (0, 0, 5 m, 5 m) }\nregion a { material = soil  box = (5 m, 5 m, 9 m, 9 m) }",
            "scene.dem:6:8: region `a` is declared twice",
        ),
    ] {
        write_scene(&dir, "scene.dem", &format!("{base}{regions}\n"));
        assert_bad(&demwave(&["check", "scene.dem"], &dir), &[message]);
    }
    let site = root().join("scripts/site/layer_on_rock.dem");
    let site = site.to_str().unwrap();
    for (h, region) in [("40", "rock_layer"), ("-5", "soil_layer"), ("0", "soil_layer")] {
        let o = demwave(&["check", site, "--set", "width=30", "--set", "depth=30", "--set", &format!("H={h}")], &dir);
        assert_bad(&o, &[&format!("region `{region}` holds no disk"), "`H` is set here"]);
    }
}

/// Class 4: snapshots are sized before the run and refused over
/// `--max-output` (which raises the limit); a time after the run's end is
/// refused at the time. The estimate is checked against what a run writes.
#[test]
fn snapshots_are_sized_before_the_run() {
    let dir = tmp_dir("hostile-snapshots");
    let scene = |n: &str, snapshot: &str| {
        format!(
            "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa  bond {{ E_b = 1.25e9 Pa }} }}\npack bar {{ pattern = A  box = (0, 0, {n}, 5 m)  radius = 0.25 m }}\n\
             wave pulse = raised_cosine(0.5 m/s, 0.05 s)\ndrive left {{ x = pulse }}\nsnapshot {{ {snapshot} }}\nrun {{ duration = 0.1 s }}\n"
        )
    };
    write_scene(&dir, "big.dem", &scene("20000 m", "every = 1e-5 s  fields = vx, vy, ux  bonds = true"));
    let o = demwave(&["check", "big.dem"], &dir);
    assert_bad(
        &o,
        &["big.dem:5:1: these snapshots would write about 47.0 GB (501 snapshots of 93.8 MB each, 400000 disks), over the limit of 16 GiB"],
    );
    let o = demwave(&["check", "big.dem", "--max-output", "1TB"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    write_scene(&dir, "late.dem", &scene("20 m", "at = (0 s, 0.05 s, 0.2 s)"));
    assert_bad(&demwave(&["check", "late.dem"], &dir), &["late.dem:5:", "a snapshot at 0.2 s is after the run's end (0.1 s)"]);
    // The estimate against the bytes a small run writes: within 25 %, and
    // not below them.
    write_scene(&dir, "small.dem", &scene("20 m", "every = 0.01 s  fields = vx, vy, ux  bonds = true"));
    let o = demwave(&["run", "small.dem", "--quiet", "--out", "small"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("small/summary.json")).unwrap()).unwrap();
    let (disks, bonds) = (summary["particles"].as_u64().unwrap() as usize, summary["bonds"].as_u64().unwrap() as usize);
    let vtu: u64 = std::fs::read_dir(dir.join("small/snapshots")).unwrap().map(|e| e.unwrap().metadata().unwrap().len()).sum();
    let h5_snapshots = 11.0 * (disks as f64) * (24.0 + 3.0 * 8.0);
    let written = vtu as f64 + h5_snapshots;
    let estimate = 11.0 * demwave::io::snapshot::snapshot_bytes(disks, bonds, 3, true, false);
    assert!(estimate >= written && estimate < 1.25 * written, "estimate {estimate} against {written} written");
}

/// Class 5 (outputs): `plot --out` over the run's histories is refused and
/// the histories stay; a `post transfer` whose plot fails leaves neither
/// `transfer.csv` nor `transfer.png`.
#[test]
fn outputs_never_replace_inputs_or_appear_half() {
    let dir = tmp_dir("hostile-outputs");
    let run = bar_run(&dir);
    let before = std::fs::read(run.join("histories.csv")).unwrap();
    let target = run.join("histories.csv");
    let o = demwave(&["plot", run.to_str().unwrap(), "a.vx", "--out", target.to_str().unwrap()], &dir);
    assert_bad(&o, &["a plot is a PNG"]);
    let png_named = dir.join("h.png");
    std::fs::copy(run.join("histories.csv"), &png_named).unwrap();
    let o = demwave(&["plot", "h.png", "a.vx", "--out", "h.png"], &dir);
    assert_bad(&o, &["that is the histories the plot is drawn from"]);
    assert_eq!(std::fs::read(run.join("histories.csv")).unwrap(), before);
    // A base motion with no energy: nothing to plot.
    let zero = dir.join("zero");
    edited_histories(&run, &zero, |l| {
        for line in l.iter_mut().skip(1) {
            let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
            f[1] = "0".into();
            *line = f.join(",");
        }
    });
    let o = demwave(&["post", "transfer", zero.to_str().unwrap(), "--from", "a.vx", "--to", "b.vx"], &dir);
    assert_bad(&o, &["nothing to plot"]);
    let left: Vec<String> = std::fs::read_dir(&zero).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(left, ["histories.csv"], "left behind: {left:?}");
}

/// Class 6 (writes through planted symlinks): a symlink at an output's
/// partial name is removed, not followed, for a run's outputs and for a
/// script's `save_text`; and `save_text(".")` does not turn the output
/// folder into a file.
#[test]
fn planted_symlinks_are_not_followed() {
    let dir = tmp_dir("hostile-symlinks");
    write_scene(&dir, "bar.dem", BAR);
    let outside = dir.join("outside.txt");
    std::fs::write(&outside, "untouched").unwrap();
    std::fs::create_dir_all(dir.join("run")).unwrap();
    for name in ["histories.csv.partial", "summary.json.partial", "result.h5.partial"] {
        std::os::unix::fs::symlink(&outside, dir.join("run").join(name)).unwrap();
    }
    let o = demwave(&["run", "bar.dem", "--quiet", "--out", "run"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "untouched");
    assert!(std::fs::read_to_string(dir.join("run/histories.csv")).unwrap().starts_with("t,a.vx"));

    std::fs::create_dir_all(dir.join("out")).unwrap();
    std::os::unix::fs::symlink(&outside, dir.join("out/t.txt.partial")).unwrap();
    std::fs::write(dir.join("s.rhai"), "save_text(\"t.txt\", \"the script's text\");\n").unwrap();
    let o = demwave(&["script", "s.rhai"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "untouched");
    assert_eq!(std::fs::read_to_string(dir.join("out/t.txt")).unwrap(), "the script's text");

    for (path, message) in [(".", "is the output folder itself"), ("sub/", "is a folder, not a file"), ("", "an empty path")] {
        std::fs::write(dir.join("s.rhai"), format!("save_text(\"{path}\", \"x\");\n")).unwrap();
        assert_bad(&demwave(&["script", "s.rhai"], &dir), &[message]);
        assert!(dir.join("out").is_dir(), "the output folder is still a folder");
    }
}

/// Class 5: `save_csv` quotes what needs quoting, so the `csv` crate reads
/// back every cell with as many fields a row as the header; a ragged row
/// is refused.
#[test]
fn save_csv_writes_csv_that_reads_back() {
    let dir = tmp_dir("hostile-save-csv");
    let script = r#"save_csv("t.csv", ["label", "value"], [["a, b", 1.5], ["say \"hi\"", 2], ["two\nlines", -3.25e-7]]);"#;
    std::fs::write(dir.join("s.rhai"), script).unwrap();
    let o = demwave(&["script", "s.rhai"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut r = csv::Reader::from_path(dir.join("out/t.csv")).unwrap();
    assert_eq!(r.headers().unwrap(), vec!["label", "value"]);
    let rows: Vec<Vec<String>> = r.records().map(|x| x.unwrap().iter().map(str::to_string).collect()).collect();
    assert_eq!(rows.len(), 3);
    assert!(rows.iter().all(|r| r.len() == 2));
    assert_eq!([&rows[0][0], &rows[1][0], &rows[2][0]], ["a, b", "say \"hi\"", "two\nlines"]);
    let values: Vec<f64> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
    assert_eq!(values, [1.5, 2.0, -3.25e-7]);
    std::fs::write(dir.join("s.rhai"), "save_csv(\"r.csv\", [\"a\", \"b\"], [[1, 2], [3]]);\n").unwrap();
    assert_bad(&demwave(&["script", "s.rhai"], &dir), &["save_csv: row 2 has 1 cells, the header 2"]);
    assert!(!dir.join("out/r.csv").exists());
}

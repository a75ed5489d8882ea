//! Every CSV demwave writes is read back by the `csv` crate (as Python's
//! `csv` and pandas read it), and every row has as many fields as its
//! header: a run's `histories.csv`, a session's, `spectra.csv`,
//! `transfer.csv`, `calibration.csv`, and the studies' `study.csv`,
//! `broadband.csv` and `lateral.csv` (whose labels hold commas: "absorbing
//! layer 1.5 wl, shifted, spring-closed" once made rows longer than the
//! header).

mod common;
use common::script::{demwave, repl, stderr};
use common::*;
use std::path::Path;

/// The header and rows of a CSV file, each row checked to have the
/// header's length (the reader is strict: not `flexible`).
fn read_back(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::ReaderBuilder::new().flexible(false).from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header: Vec<String> = r.headers().unwrap_or_else(|e| panic!("{}: {e}", path.display())).iter().map(str::to_string).collect();
    let rows: Vec<Vec<String>> =
        r.records().map(|rec| rec.unwrap_or_else(|e| panic!("{}: {e}", path.display())).iter().map(str::to_string).collect()).collect();
    assert!(!rows.is_empty(), "{}: no rows", path.display());
    assert!(rows.iter().all(|row| row.len() == header.len()), "{}", path.display());
    (header, rows)
}

/// Numbers where a column holds numbers (empty is allowed: not recorded).
fn numeric(rows: &[Vec<String>], column: usize) -> bool {
    rows.iter().all(|r| r[column].is_empty() || r[column].parse::<f64>().is_ok())
}

#[test]
fn a_run_s_outputs_read_back() {
    let dir = tmp_dir("csv-run");
    let site = root().join("scripts/site/layer_on_rock.dem");
    let o = demwave(
        &[
            "run",
            site.to_str().unwrap(),
            "--set",
            "width=10",
            "--set",
            "H=10",
            "--set",
            "depth=20",
            "--set",
            "duration=2",
            "--quiet",
            "--out",
            "run",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_back(&dir.join("run/histories.csv"));
    assert_eq!(header[0], "t");
    assert!((0..header.len()).all(|k| numeric(&rows, k)));
    let o = demwave(&["post", "spectra", "run", "--monitor", "surface.ax", "--monitor", "rock.ax"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_back(&dir.join("run/spectra.csv"));
    assert_eq!(header, ["period", "surface.ax", "rock.ax"]);
    assert!(numeric(&rows, 1) && numeric(&rows, 2));
    let o = demwave(&["post", "transfer", "run", "--from", "rock.ax", "--to", "surface.ax"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_back(&dir.join("run/transfer.csv"));
    assert_eq!(header, ["frequency", "amplification"]);
    assert!(numeric(&rows, 0) && numeric(&rows, 1));
}

#[test]
fn a_session_s_histories_and_a_calibration_read_back() {
    let dir = tmp_dir("csv-session");
    let bar = bar();
    let mut args = vec![bar.to_str().unwrap()];
    for s in SMALL_BAR {
        args.extend(["--set", s]);
    }
    let o = repl(&args, &dir, b"sim.advance(200);\nsim.save(\"session\")\n");
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_back(&dir.join("out/session/histories.csv"));
    assert_eq!(header[0], "t");
    assert!((0..header.len()).all(|k| numeric(&rows, k)));

    let mut args = vec!["calibrate", bar.to_str().unwrap(), "--side", "right", "--monitor", "P5.vx", "--set", "pattern=B", "--out", "cal"];
    for s in ["length=100", "height=5", "T=0.1", "duration=0.3"] {
        args.extend(["--set", s]);
    }
    let o = demwave(&args, &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_back(&dir.join("cal/calibration.csv"));
    assert_eq!(header, ["iteration", "beta", "m_out", "m_in", "ratio", "seconds"]);
    assert!((0..header.len()).all(|k| numeric(&rows, k)));
}

/// The studies' tables, from points of several kinds (the labels with
/// commas among them), by the functions `demwave study` writes them with.
#[test]
fn the_studies_tables_read_back() {
    use demwave::study::{lateral::LateralPoint, Bound, Point};
    let kinds = [Bound::Fixed, Bound::Viscous, Bound::Layer(3), Bound::ShiftedLayer, Bound::FreeFieldLayer, Bound::Measured];
    let points: Vec<Point> = kinds
        .iter()
        .map(|&boundary| Point {
            case: "lamb",
            pattern: "A",
            lambda: 1.0,
            disks_per_wavelength: 40.0,
            safety: 0.8,
            boundary,
            beta: 1.0,
            reflection_ratio: 0.0128,
            arrival_error: 0.0,
            peak_error: 0.0,
            wall_seconds: 1.8,
            particle_steps: 1.5e8,
        })
        .collect();
    assert!(kinds.iter().any(|b| b.name().contains(',')), "a label with a comma is among them");
    let dir = tmp_dir("csv-study");
    let broadband: Vec<(Bound, Vec<(f64, f64)>)> = kinds.iter().map(|&b| (b, vec![(10.0, 0.1), (20.0, 0.05)])).collect();
    std::fs::write(dir.join("study.csv"), demwave::study::csv(&points)).unwrap();
    std::fs::write(dir.join("broadband.csv"), demwave::study::broadband_csv(&broadband)).unwrap();
    let (header, rows) = read_back(&dir.join("study.csv"));
    assert_eq!(header.len(), 12);
    let labels: Vec<&str> = rows.iter().map(|r| r[5].as_str()).collect();
    assert_eq!(labels, kinds.iter().map(|b| b.name()).collect::<Vec<_>>());
    let (_, rows) = read_back(&dir.join("broadband.csv"));
    assert_eq!(rows[0][0], kinds[0].name());
    let lateral = [LateralPoint {
        sides: "free-field",
        disks_per_wavelength: 20.0,
        width: 40.0,
        deviation: 0.02,
        side_against_centre: 0.001,
        wall_seconds: 1.0,
        particle_steps: 1e7,
    }];
    let path = dir.join("lateral.csv");
    std::fs::write(&path, demwave::study::lateral::csv(&lateral)).unwrap();
    let (header, rows) = read_back(&path);
    assert_eq!(header.len(), 7);
    assert_eq!(rows[0][2], "free-field");
}

use super::*;

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// A fresh folder under the system's temporary one.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("demwave-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    assert!(bytes.len() > 1000, "{} is only {} bytes", path.display(), bytes.len());
    assert_eq!(bytes[..8], PNG_SIGNATURE);
}

fn sine() -> Vec<(f64, f64)> {
    (0..=60).map(|k| k as f64 * 0.1).map(|t| (t, (2.0 * t).sin() * (-0.3 * t).exp())).collect()
}

#[test]
fn writes_a_png_and_no_leftovers() {
    let dir = scratch("linear");
    let s = sine();
    let c: Vec<(f64, f64)> = s.iter().map(|p| (p.0, p.1 * 0.5 + 0.2)).collect();
    let axes = Axes::new("Damped response", "time (s)", "velocity (m/s)");
    let series = [
        Series { points: &s, color: RGBColor(200, 30, 30), markers: false, label: "model" },
        Series { points: &c, color: RGBColor(30, 120, 200), markers: true, label: "reference" },
    ];
    let out = dir.join("linear.png");
    line_plot(&out, &axes, &series).unwrap();
    assert_png(&out);
    assert_eq!(files_in(&dir), ["linear.png"]);
    // Overwrites the old one whole.
    line_plot(&out, &Axes::default(), &series[..1]).unwrap();
    assert_png(&out);
    assert_eq!(files_in(&dir), ["linear.png"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn nothing_to_plot_writes_nothing() {
    let dir = scratch("empty");
    let out = dir.join("empty.png");
    let nan = [(f64::NAN, 1.0), (1.0, f64::INFINITY)];
    let series = [Series { points: &nan, color: RGBColor(0, 0, 0), markers: true, label: "x" }];
    assert_eq!(line_plot(&out, &Axes::default(), &series), Err("nothing to plot".to_string()));
    assert_eq!(line_plot(&out, &Axes::default(), &[]), Err("nothing to plot".to_string()));
    // On a log axis zero and negatives do not count.
    let flat = [(1.0, 0.0), (2.0, -1.0)];
    let series = [Series { points: &flat, color: RGBColor(0, 0, 0), markers: true, label: "" }];
    let log = Axes { y_log: true, ..Axes::default() };
    assert_eq!(line_plot(&out, &log, &series), Err("nothing to plot".to_string()));
    assert!(line_plot(&out, &Axes::default(), &series).is_ok());
    assert_png(&out);
    // A folder that is not there: an error, and nothing left behind.
    assert!(line_plot(&dir.join("no/such/x.png"), &Axes::default(), &series).is_err());
    assert_eq!(files_in(&dir), ["empty.png"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn text_is_measured_in_the_embedded_font() {
    assert_eq!(text_width("", TEXT), 0);
    // Digits are tabular in DejaVu Sans: a width per digit, 0.636 em.
    let digit = text_width("0", TEXT);
    assert!((9..=10).contains(&digit), "{digit}");
    assert!((text_width("0000000000", TEXT) - 10 * digit).abs() <= 9);
    assert!(text_width("wall time (s)", TEXT) > text_width("wall time (s)", SMALL));
    assert_eq!(text_width("H", TITLE), text_width("H", Face { bold: false, ..TITLE }) + 1);
    assert_eq!(fit("abc", &LABEL_FACES, 1000), TEXT);
    assert_eq!(fit("abc", &LABEL_FACES, text_width("abc", SMALL)), SMALL);
    assert_eq!(fit("abc", &LABEL_FACES, 1), SMALL);
    // Capitals sit inside the line box, and the glyphs' pixels inside the text's box.
    let (top, cap) = font::cap_span(TEXT);
    assert!(top > 0 && cap > 8 && top + cap < text_height(TEXT), "{top} {cap} {}", text_height(TEXT));
    let (w, h) = (text_width("Wg(s)", TEXT), text_height(TEXT));
    let mut inked = 0;
    font::coverage("Wg(s)", TEXT, |x, y, c| {
        assert!((0..=w).contains(&x) && (0..=h).contains(&y), "pixel ({x}, {y}) outside {w} x {h}");
        inked += (c > 0.5) as usize;
    });
    assert!(inked > 40, "{inked}");
    // What the titles and labels use beyond ASCII.
    for c in ['β', 'μ', '²', '°', 'ω', '–'] {
        assert!(font::has_glyph(c), "{c}");
    }
}

#[test]
fn labels_thin_out_when_they_collide() {
    assert_eq!(label_stride(&[(0, 10), (20, 30), (40, 50)], 5), 1);
    assert_eq!(label_stride(&[(0, 10), (12, 22), (24, 34), (36, 46)], 5), 2);
    assert_eq!(label_stride(&[], 5), 1);
}

#[test]
fn partial_name_is_beside_the_target() {
    let p = partial_path(Path::new("/a/b/plot.png"));
    assert_eq!(p.parent(), Some(Path::new("/a/b")));
    let name = p.file_name().unwrap().to_string_lossy().into_owned();
    assert!(name.starts_with(".plot.png.partial-") && name.ends_with(".png"), "{name}");
}

/// Writes /tmp/plot_demo_linear.png and /tmp/plot_demo_loglog.png to look
/// at: `cargo test --release --lib io::plot -- --ignored`.
#[test]
#[ignore]
fn demo() {
    let s = sine();
    let c: Vec<(f64, f64)> = s.iter().map(|p| (p.0, p.1 * 0.5 + 0.2)).collect();
    let target = [(0.0, 0.2), (6.0, 0.2)];
    let series = [
        Series { points: &s, color: RGBColor(200, 30, 30), markers: false, label: "bar, viscous beta=1" },
        Series { points: &c, color: RGBColor(30, 120, 200), markers: true, label: "reference" },
        Series { points: &target, color: RGBColor(60, 60, 60), markers: false, label: "M_in = 0.2 m/s" },
    ];
    let axes = Axes::new("Boundary disk velocity: a damped pulse", "time t (s)", "velocity v_x (m/s)");
    line_plot(Path::new("/tmp/plot_demo_linear.png"), &axes, &series).unwrap();

    let colors = [RGBColor(30, 30, 30), RGBColor(200, 30, 30), RGBColor(30, 120, 200), RGBColor(30, 160, 60), RGBColor(150, 60, 170)];
    let names = ["fixed", "viscous beta=1", "viscous calibrated", "consistent-mass viscous", "absorbing layer 1 wl"];
    let ns = [10.0, 20.0, 30.0, 50.0, 100.0, 200.0];
    let curves: Vec<Vec<(f64, f64)>> =
        (0..5).map(|k| ns.iter().map(|&n: &f64| (n, 0.9 * 10f64.powf(-(k as f64) * 0.6 * n.log10()))).collect()).collect();
    let series: Vec<Series> =
        curves.iter().zip(colors).zip(names).map(|((p, color), label)| Series { points: p, color, markers: true, label }).collect();
    let axes = Axes {
        x_log: true,
        y_log: true,
        ..Axes::new("Reflection against resolution (bar, Pattern A)", "resolution (disks per wavelength)", "reflection ratio (-)")
    };
    line_plot(Path::new("/tmp/plot_demo_loglog.png"), &axes, &series).unwrap();
    assert_png(Path::new("/tmp/plot_demo_loglog.png"));

    // As calibrate.rs and report.rs draw them.
    let peaks = [(1.0, 0.4321), (2.0, 0.4902), (3.0, 0.4991), (4.0, 0.49996)];
    let target = [(1.0, 0.5), (4.0, 0.5)];
    let axes = Axes::new("Calibration of beta_p: boundary peak per run", "iteration (run)", "boundary disk peak velocity (m/s)");
    let series = [
        Series { points: &peaks, color: RGBColor(200, 30, 30), markers: true, label: "M_out, boundary peak" },
        Series { points: &target, color: RGBColor(60, 60, 60), markers: false, label: "M_in, input peak (target)" },
    ];
    line_plot(Path::new("/tmp/plot_demo_calibration.png"), &axes, &series).unwrap();
    let cloud: Vec<(f64, f64)> = (0..80)
        .map(|k| {
            let t = 0.05 * 1.08f64.powi(k);
            (t, (0.3 / t.powf(0.8)) * (1.0 + 3.0 * ((k * 7919) % 13) as f64 / 13.0))
        })
        .collect();
    let front: Vec<(f64, f64)> = cloud.iter().step_by(9).map(|p| (p.0, p.1 * 0.6)).collect();
    let mut series: Vec<Series> = cloud
        .iter()
        .map(|p| Series { points: std::slice::from_ref(p), color: RGBColor(120, 120, 120), markers: true, label: "every run" })
        .collect();
    series.push(Series { points: &front, color: RGBColor(200, 30, 30), markers: true, label: "Pareto front" });
    let axes = Axes {
        x_log: true,
        y_log: true,
        ..Axes::new("Reflection against cost: every run of the study", "wall time (s)", "reflected / incident peak (-)")
    };
    line_plot(Path::new("/tmp/plot_demo_cost.png"), &axes, &series).unwrap();
}

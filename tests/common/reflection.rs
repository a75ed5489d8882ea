//! A bar's true reflection: the bounded bar against a longer bar made of
//! the same pack (a pbrick tiling from the same origin), run with the same
//! time step, so the difference at a probe is what the boundary sent back.

use demwave::io::record::Recorder;
use demwave::RunOptions;

/// One bar of the measurement: Pattern `pattern` with radii ratio
/// `lambda` (mean diameter 0.5 m), `disks_per_wavelength` disks across the
/// raised-cosine pulse's wavelength at 1000 m/s.
pub struct Bar<'a> {
    pub pattern: &'a str,
    pub lambda: f64,
    pub disks_per_wavelength: f64,
    /// The right side's boundary block body, e.g. `kind = viscous`.
    pub right: &'a str,
}

pub struct Reflection {
    /// Largest |v - v_ref| at the probe over the window, over the
    /// reference's peak there.
    pub ratio: f64,
    pub disks: usize,
    pub reference_disks: usize,
    pub seconds: f64,
}

impl Bar<'_> {
    pub fn wavelength(&self) -> f64 {
        0.5 * self.disks_per_wavelength
    }
    fn length(&self) -> f64 {
        (4.0 * self.wavelength()).max(40.0)
    }
    fn text(&self, len: f64, right: &str, dt: &str) -> String {
        let r_min = if self.pattern == "A" { 0.25 } else { 0.5 / (1.0 + self.lambda) };
        let t = self.wavelength() / 1000.0;
        let rows = if self.pattern == "C" { "rows = right" } else { "" };
        let probe = 0.75 * self.length();
        format!(
            "material rock {{ density = 2500 kg/m3  E_c = 1.25e9 Pa  bond {{ E_b = 1.25e9 Pa }} }}\n\
             pack p {{ pattern = {}  box = (0, 0, {len}, 2)  radius = 0.25  r_min = {r_min}  lambda = {}  seed = 1  brick = (4, 4)  {rows} }}\n\
             fix all y\nwave pulse = raised_cosine(0.5, {t})\ndrive left {{ x = pulse }}\n\
             boundary right {{ {right} }}\n\
             monitor B {{ at = ({probe}, 1)  record = vx }}\n\
             run {{ duration = {}  dt = {dt} }}\n",
            self.pattern,
            self.lambda,
            3.0 * self.length() / 1000.0
        )
    }

    /// The reflection at the probe (three quarters along the bar).
    pub fn reflection(&self) -> Reflection {
        let start = std::time::Instant::now();
        let (bounded, disks) = run(&self.text(self.length(), self.right, "auto"));
        let seconds = start.elapsed().as_secs_f64();
        let dt = format!("{:e}", bounded.t[1] - bounded.t[0]);
        let (reference, reference_disks) = run(&self.text(2.0 * self.length(), "kind = free", &dt));
        let (v, v_ref) = (bounded.column("B.vx").unwrap(), reference.column("B.vx").unwrap());
        let n = v.len().min(v_ref.len());
        let diff = (0..n).map(|k| (v[k] - v_ref[k]).abs()).fold(0.0, f64::max);
        let peak = v_ref.iter().map(|x| x.abs()).fold(0.0, f64::max);
        Reflection { ratio: diff / peak, disks, reference_disks, seconds }
    }
}

fn run(text: &str) -> (Recorder, usize) {
    let scene =
        demwave::lang::check("bar.dem", text, &[], demwave::boundary::READERS).unwrap_or_else(|d| panic!("{}", d.render("bar.dem", text)));
    let o = demwave::run(&scene, &RunOptions { out: None, quiet: true, ..Default::default() }).unwrap_or_else(|e| panic!("{e:?}"));
    let n = o.world.disks.len();
    (o.recorder, n)
}

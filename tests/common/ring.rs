//! The point-source box's figure (scripts/verify/point_source_box.dem):
//! the largest |v - v_ref| over the 16 ring monitors and the record, each
//! over the reference's peak at that monitor.

use demwave::io::record::Recorder;

pub const RINGS: usize = 16;

/// `(figure, worst monitor)` over the ring.
pub fn deviation(run: &Recorder, reference: &Recorder) -> (f64, usize) {
    let ring: Vec<String> = (0..RINGS).map(|m| format!("ring{m}")).collect();
    let (dev, at) = deviation_over(run, reference, &ring);
    (dev, at)
}

/// `(figure, index of the worst monitor)` over `monitors`, each over the
/// reference's peak there (its `vx` and `vy` together).
pub fn deviation_over(run: &Recorder, reference: &Recorder, monitors: &[String]) -> (f64, usize) {
    assert_eq!(run.t.get(1), reference.t.get(1), "the two runs need the same time step");
    let mut worst = (0.0, 0);
    for (m, name) in monitors.iter().enumerate() {
        let cols = [format!("{name}.vx"), format!("{name}.vy")];
        let peak = cols.iter().map(|c| super::col(reference, c).iter().fold(0.0f64, |a, v| a.max(v.abs()))).fold(0.0, f64::max);
        let dev = cols
            .iter()
            .map(|c| {
                let (a, b) = (super::col(run, c), super::col(reference, c));
                a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            })
            .fold(0.0, f64::max);
        if dev / peak > worst.0 {
            worst = (dev / peak, m);
        }
    }
    worst
}

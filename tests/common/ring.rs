//! The point-source box's figure (scripts/verify/point_source_box.dem):
//! the largest |v - v_ref| over the 16 ring monitors and the record, each
//! over the reference's peak at that monitor.

use demwave::io::record::Recorder;

pub const RINGS: usize = 16;

/// `(figure, worst monitor)`.
pub fn deviation(run: &Recorder, reference: &Recorder) -> (f64, usize) {
    assert_eq!(run.t.get(1), reference.t.get(1), "the two runs need the same time step");
    let mut worst = (0.0, 0);
    for m in 0..RINGS {
        let cols = [format!("ring{m}.vx"), format!("ring{m}.vy")];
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

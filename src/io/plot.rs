//! Small PNG line plots (plotters, bitmap backend). The machine has no font
//! guaranteed, so tick labels use a built-in 3x5 pixel digit font.

use std::path::Path;

use plotters::prelude::*;

/// 3x5 glyphs for `0-9 . - e`, rows top to bottom, 3 bits each.
fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        '-' => [0, 0, 7, 0, 0],
        'e' => [0, 7, 7, 4, 7],
        _ => return None,
    })
}

fn label<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, text: &str, x: i32, y: i32, scale: i32) {
    let mut cx = x;
    for c in text.chars() {
        if let Some(g) = glyph(c) {
            for (row, bits) in g.iter().enumerate() {
                for col in 0..3 {
                    if bits & (4 >> col) != 0 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                let _ = area.draw_pixel((cx + col * scale + dx, y + row as i32 * scale + dy), &BLACK);
                            }
                        }
                    }
                }
            }
        }
        cx += 4 * scale;
    }
}

pub struct Series<'a> {
    pub points: &'a [(f64, f64)],
    pub color: RGBColor,
    pub markers: bool,
}

fn nice(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s.len() > 7 {
        format!("{v:.1e}")
    } else {
        s
    }
}

/// Writes a PNG with the given series; axis ranges from the data.
pub fn line_plot(path: &Path, series: &[Series]) -> Result<(), String> {
    let (w, h) = (800u32, 500u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let all: Vec<(f64, f64)> =
        series.iter().flat_map(|s| s.points.iter().copied()).filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    if all.is_empty() {
        return Err("nothing to plot".into());
    }
    let (mut x0, mut x1) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let (mut y0, mut y1) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.1), a.1.max(p.1)));
    if x1 <= x0 {
        x1 = x0 + 1.0;
        x0 -= 1.0;
    }
    let pad = 0.08 * (y1 - y0).max(1e-12 * y1.abs().max(1.0));
    y0 -= pad;
    y1 += pad;
    {
        let plot = root.margin(20, 50, 70, 20);
        let mut chart = ChartBuilder::on(&plot).build_cartesian_2d(x0..x1, y0..y1).map_err(|e| e.to_string())?;
        chart.configure_mesh().disable_x_mesh().disable_y_mesh().x_labels(0).y_labels(0).draw().map_err(|e| e.to_string())?;
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)], BLACK)))
            .map_err(|e| e.to_string())?;
        for s in series {
            chart.draw_series(LineSeries::new(s.points.iter().copied(), s.color.stroke_width(2))).map_err(|e| e.to_string())?;
            if s.markers {
                chart.draw_series(s.points.iter().map(|p| Circle::new(*p, 4, s.color.filled()))).map_err(|e| e.to_string())?;
            }
        }
    }
    // Tick labels at the ends and the middle of each axis.
    let (left, right, top, bottom) = (70, w as i32 - 20, 20, h as i32 - 50);
    for (k, frac) in [0.0, 0.5, 1.0].iter().enumerate() {
        let xv = x0 + frac * (x1 - x0);
        let px = left + (frac * (right - left) as f64) as i32;
        label(&root, &nice(xv), px - if k == 2 { 40 } else { 0 }, bottom + 12, 3);
        let yv = y0 + frac * (y1 - y0);
        let py = bottom - (frac * (bottom - top) as f64) as i32;
        label(&root, &nice(yv), 2, py - 7, 3);
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

//! PNG line plots (plotters, bitmap backend). Every piece of text (title,
//! axis titles, tick labels, legend) is in the embedded DejaVu Sans
//! (`font.rs`), so a plot needs no font on the machine.

mod font;
mod ticks;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use font::{cap_span, text_height};
pub use font::{text_width, Face};
use ticks::{Scale, Ticks};

/// Image size in pixels.
pub const WIDTH: u32 = 800;
pub const HEIGHT: u32 = 500;

/// Tick labels, axis titles and legend text.
const TEXT: Face = Face { size: 15.0, bold: false };
/// The smaller text that long titles and large legends fall back to.
const SMALL: Face = Face { size: 12.0, bold: false };
/// The title, bold.
const TITLE: Face = Face { size: 18.0, bold: true };
const TICK: i32 = 6;
const MINOR_TICK: i32 = 3;
const INK: RGBColor = RGBColor(20, 20, 20);
const GRID: RGBColor = RGBColor(228, 228, 228);

pub struct Series<'a> {
    pub points: &'a [(f64, f64)],
    pub color: RGBColor,
    pub markers: bool,
    /// The legend's text; empty keeps the series out of the legend. Series
    /// with the same label and colour share one entry.
    pub label: &'a str,
}

/// Titles and scales. `Axes { y_log: true, ..Axes::new(..) }` for a log axis.
#[derive(Clone, Copy, Debug, Default)]
pub struct Axes<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_log: bool,
    pub y_log: bool,
    /// A metre is as long across as up (a map of the model): the narrower
    /// scale is widened about its middle (linear axes only).
    pub equal_aspect: bool,
}

impl<'a> Axes<'a> {
    /// Linear axes with these titles.
    pub fn new(title: &'a str, x_label: &'a str, y_label: &'a str) -> Self {
        Axes { title, x_label, y_label, x_log: false, y_log: false, equal_aspect: false }
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// How text runs: left to right, or turned 90 degrees counter-clockwise
/// to read bottom to top.
#[derive(Clone, Copy, PartialEq)]
enum Pen {
    Across,
    Up,
}

/// Draws `s` with the top-left corner of its box at `(x, y)`, blending the
/// ink by the glyphs' coverage.
fn text(area: &Area, s: &str, x: i32, y: i32, face: Face, pen: Pen) -> Result<(), String> {
    let w = text_width(s, face);
    let mut result = Ok(());
    font::coverage(s, face, |px, py, c| {
        let at = if pen == Pen::Up { (x + py, y + w - 1 - px) } else { (x + px, y + py) };
        if result.is_ok() && c > 0.0 {
            result = area.draw_pixel(at, &INK.mix(c.min(1.0) as f64)).map_err(err);
        }
    });
    result
}

/// The first of `faces` (largest first) in which `s` fits in `room`; the
/// last if none does.
fn fit(s: &str, faces: &[Face], room: i32) -> Face {
    faces.iter().copied().find(|&f| text_width(s, f) <= room).unwrap_or(faces[faces.len() - 1])
}

/// The title's faces, largest first.
const TITLE_FACES: [Face; 3] = [TITLE, Face { size: 15.0, bold: true }, Face { size: 12.0, bold: true }];
/// The axis titles' faces, largest first.
const LABEL_FACES: [Face; 2] = [TEXT, SMALL];

/// Every `k`-th label, the smallest `k` for which neighbours keep `gap`
/// pixels apart; `spans` are the labels' (start, end) along the axis.
fn label_stride(spans: &[(i32, i32)], gap: i32) -> usize {
    (1..=spans.len().max(1))
        .find(|&k| {
            let kept: Vec<&(i32, i32)> = spans.iter().step_by(k).collect();
            kept.windows(2).all(|w| w[1].0 - w[0].1 >= gap || w[0].0 - w[1].1 >= gap)
        })
        .unwrap_or(1)
}

/// Pixel frame of the data: left, right, top, bottom.
#[derive(Clone, Copy)]
struct Frame {
    l: i32,
    r: i32,
    t: i32,
    b: i32,
}

impl Frame {
    fn px(&self, xs: &Scale, v: f64) -> i32 {
        (self.l as f64 + xs.frac(v) * (self.r - self.l) as f64).round() as i32
    }
    fn py(&self, ys: &Scale, v: f64) -> i32 {
        (self.b as f64 - ys.frac(v) * (self.b - self.t) as f64).round() as i32
    }
}

/// Writes an 800x500 PNG of the series, axis ranges from the data. Points
/// that are not finite, or not positive on a log axis, are skipped (a line
/// breaks there). The PNG is rendered under a temporary name in the same
/// folder and renamed over `path` once complete.
pub fn line_plot(path: &Path, axes: &Axes, series: &[Series]) -> Result<(), String> {
    let tmp = line_plot_partial(path, axes, series)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write {}: {e}", path.display())
    })
}

/// [`line_plot`] up to the rename: the PNG complete under its temporary
/// name, which is returned, for a caller that commits it with other
/// outputs (a CSV and its plot appear together or not at all).
pub fn line_plot_partial(path: &Path, axes: &Axes, series: &[Series]) -> Result<PathBuf, String> {
    let usable = |p: &(f64, f64)| ticks::usable(p.0, axes.x_log) && ticks::usable(p.1, axes.y_log);
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().copied()).filter(usable).collect();
    if all.is_empty() {
        return Err("nothing to plot".into());
    }
    let mut xs = Scale::fit(all.iter().map(|p| p.0), axes.x_log);
    let mut ys = Scale::fit(all.iter().map(|p| p.1), axes.y_log);
    if axes.equal_aspect && !axes.x_log && !axes.y_log {
        // Twice: the frame moves a little with the tick labels' widths.
        for _ in 0..2 {
            let (f, _, _) = layout(axes, &xs, &ys);
            let per_x = (xs.hi - xs.lo) / (f.r - f.l) as f64;
            let per_y = (ys.hi - ys.lo) / (f.b - f.t) as f64;
            let widen = |s: &mut Scale, per: f64, pixels: i32| {
                let (mid, half) = (0.5 * (s.lo + s.hi), 0.5 * per * pixels as f64);
                (s.lo, s.hi) = (mid - half, mid + half);
            };
            if per_x > per_y {
                widen(&mut ys, per_x, f.b - f.t);
            } else {
                widen(&mut xs, per_y, f.r - f.l);
            }
        }
    }
    let tmp = partial_path(path);
    let mut pixels = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    if let Err(e) = render(&mut pixels, axes, series, &xs, &ys).and_then(|()| write_png(&tmp, &pixels)) {
        let _ = std::fs::remove_file(&tmp);
        return Err(format!("cannot write {}: {e}", path.display()));
    }
    Ok(tmp)
}

/// The RGB pixels as a PNG in a new file at `path` (never through a link
/// planted there), synced.
fn write_png(path: &Path, pixels: &[u8]) -> Result<(), String> {
    use image::ImageEncoder;
    let file = crate::io::commit::create_fresh(path).map_err(err)?;
    let mut out = std::io::BufWriter::new(file);
    image::codecs::png::PngEncoder::new(&mut out).write_image(pixels, WIDTH, HEIGHT, image::ColorType::Rgb8).map_err(err)?;
    out.into_inner().map_err(|e| err(e.into_error()))?.sync_all().map_err(err)
}

/// `.NAME.partial-PID.png` beside `path` (the encoder picks PNG by extension).
fn partial_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "plot".into());
    path.with_file_name(format!(".{name}.partial-{}.png", std::process::id()))
}

/// The frame and ticks for these scales, outside in: title, axis titles,
/// tick labels, tick marks.
fn layout(axes: &Axes, xs: &Scale, ys: &Scale) -> (Frame, Ticks, Ticks) {
    let (w, h) = (WIDTH as i32, HEIGHT as i32);
    let (xt, yt) = (Ticks::of(xs), Ticks::of(ys));
    let top = if axes.title.is_empty() { 20 } else { 14 + text_height(TITLE) + 8 };
    let y_tick_w = yt.major.iter().map(|(_, l)| text_width(l, TEXT)).max().unwrap_or(0);
    let y_title_h = if axes.y_label.is_empty() { 0 } else { text_height(TEXT) + 8 };
    let x_title_h = if axes.x_label.is_empty() { 0 } else { text_height(TEXT) + 6 };
    let last_x_w = xt.major.last().map(|(_, l)| text_width(l, TEXT)).unwrap_or(0);
    let f = Frame {
        l: 10 + y_title_h + y_tick_w + 6 + TICK,
        r: w - (last_x_w / 2 + 8).max(24),
        t: top,
        b: h - (10 + x_title_h + text_height(TEXT) + 3 + TICK),
    };
    (f, xt, yt)
}

/// Pixels the data covers: markers, and points every few pixels along lines.
fn ink(series: &[Series], f: Frame, xs: &Scale, ys: &Scale) -> Vec<(i32, i32)> {
    let mut ink = Vec::new();
    for s in series {
        for run in runs(s, xs, ys) {
            let pts: Vec<(i32, i32)> = run.iter().map(|p| (f.px(xs, p.0), f.py(ys, p.1))).collect();
            ink.extend(pts.iter().copied());
            for w in pts.windows(2) {
                let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
                let n = (dx.abs().max(dy.abs()) / 4).max(1);
                ink.extend((1..n).map(|k| (w[0].0 + dx * k / n, w[0].1 + dy * k / n)));
            }
        }
    }
    ink
}

/// The series' stretches of usable points (a line breaks at the others).
fn runs<'s>(s: &'s Series, xs: &Scale, ys: &Scale) -> impl Iterator<Item = &'s [(f64, f64)]> {
    let (xl, yl) = (xs.log, ys.log);
    s.points.split(move |p| !(ticks::usable(p.0, xl) && ticks::usable(p.1, yl))).filter(|r| !r.is_empty())
}

/// A dense line reduced to what a pixel column shows: per column the
/// first, lowest, highest and last point, in that order (a history of
/// 100 000 samples on 700 columns; a thick polyline through thousands of
/// coincident pixels leaves stray dots at its joins).
fn per_column(px: impl Iterator<Item = (i32, i32)>) -> Vec<(i32, i32)> {
    /// One pixel column's points: its x, the first point, the lowest and
    /// highest y, the last y.
    #[derive(Clone, Copy)]
    struct Column {
        x: i32,
        first: (i32, i32),
        lo: i32,
        hi: i32,
        last: i32,
    }
    let mut out: Vec<(i32, i32)> = Vec::new();
    let flush = |out: &mut Vec<(i32, i32)>, c: Column| {
        for p in [c.first, (c.x, c.lo), (c.x, c.hi), (c.x, c.last)] {
            if out.last() != Some(&p) {
                out.push(p);
            }
        }
    };
    let mut column: Option<Column> = None;
    for (x, y) in px {
        column = match column {
            Some(c) if c.x == x => Some(Column { lo: c.lo.min(y), hi: c.hi.max(y), last: y, ..c }),
            other => {
                if let Some(c) = other {
                    flush(&mut out, c);
                }
                Some(Column { x, first: (x, y), lo: y, hi: y, last: y })
            }
        };
    }
    if let Some(c) = column {
        flush(&mut out, c);
    }
    out
}

fn render(pixels: &mut [u8], axes: &Axes, series: &[Series], xs: &Scale, ys: &Scale) -> Result<(), String> {
    let (w, h) = (WIDTH as i32, HEIGHT as i32);
    let legend = Legend::new(series);
    let mut ys = *ys;
    let (mut f, mut xt, mut yt) = layout(axes, xs, &ys);
    // A legend that would hide data in every corner gets room above the data.
    if let Some(lg) = &legend {
        let room = (lg.h + 2 * INSET + 6) as f64 / (f.b - f.t) as f64;
        if lg.place(f, &ink(series, f, xs, &ys)).1 > 0 && room < 0.5 {
            ys.hi = ys.lo + (ys.hi - ys.lo) / (1.0 - room);
            (f, xt, yt) = layout(axes, xs, &ys);
        }
    }
    let ys = &ys;

    let root = BitMapBackend::with_buffer(pixels, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let line = |pts: Vec<(i32, i32)>, c: RGBColor, width: u32| root.draw(&PathElement::new(pts, c.stroke_width(width))).map_err(err);
    for &(v, _) in &xt.major {
        let x = f.px(xs, v);
        if x > f.l && x < f.r {
            line(vec![(x, f.t), (x, f.b)], GRID, 1)?;
        }
    }
    for &(v, _) in &yt.major {
        let y = f.py(ys, v);
        if y > f.t && y < f.b {
            line(vec![(f.l, y), (f.r, y)], GRID, 1)?;
        }
    }

    // Data: lines, then markers on top.
    let to_px = |p: &(f64, f64)| (f.px(xs, p.0), f.py(ys, p.1));
    for s in series {
        for run in runs(s, xs, ys).filter(|r| r.len() > 1) {
            // A dense history is drawn one pixel wide: a thick polyline
            // doubling back in every column leaves stray dots at its joins.
            let width = if run.len() > (f.r - f.l) as usize { 1 } else { 2 };
            line(per_column(run.iter().map(to_px)), s.color, width)?;
        }
    }
    for s in series.iter().filter(|s| s.markers) {
        for p in runs(s, xs, ys).flatten() {
            root.draw(&Circle::new(to_px(p), 4, s.color.filled())).map_err(err)?;
        }
    }

    // Frame, ticks and tick labels (thinned out if they would touch).
    root.draw(&Rectangle::new([(f.l, f.t), (f.r, f.b)], INK.stroke_width(1))).map_err(err)?;
    for &v in &xt.minor {
        let x = f.px(xs, v);
        line(vec![(x, f.b), (x, f.b + MINOR_TICK)], INK, 1)?;
    }
    for &v in &yt.minor {
        let y = f.py(ys, v);
        line(vec![(f.l - MINOR_TICK, y), (f.l, y)], INK, 1)?;
    }
    let x_spans: Vec<(i32, i32)> = xt
        .major
        .iter()
        .map(|(v, l)| {
            let x = f.px(xs, *v) - text_width(l, TEXT) / 2;
            (x, x + text_width(l, TEXT))
        })
        .collect();
    let x_stride = label_stride(&x_spans, 10);
    for (k, ((v, l), span)) in xt.major.iter().zip(&x_spans).enumerate() {
        let x = f.px(xs, *v);
        line(vec![(x, f.b), (x, f.b + TICK)], INK, 1)?;
        if k % x_stride == 0 {
            text(&root, l, span.0, f.b + TICK + 3, TEXT, Pen::Across)?;
        }
    }
    let (cap_top, cap) = cap_span(TEXT);
    let y_spans: Vec<(i32, i32)> = yt.major.iter().map(|(v, _)| (f.py(ys, *v) - cap / 2, f.py(ys, *v) - cap / 2 + cap)).collect();
    let y_stride = label_stride(&y_spans, 6);
    for (k, (v, l)) in yt.major.iter().enumerate() {
        let y = f.py(ys, *v);
        line(vec![(f.l - TICK, y), (f.l, y)], INK, 1)?;
        if k % y_stride == 0 {
            text(&root, l, f.l - TICK - 6 - text_width(l, TEXT), y - cap / 2 - cap_top, TEXT, Pen::Across)?;
        }
    }

    // Titles: centred on the frame, kept inside the image; long ones smaller.
    let centred = |width: i32, mid: i32, room: i32| (mid - width / 2).clamp(8, (room - 8 - width).max(8));
    if !axes.title.is_empty() {
        let face = fit(axes.title, &TITLE_FACES, w - 20);
        let tw = text_width(axes.title, face);
        text(&root, axes.title, centred(tw, (f.l + f.r) / 2, w), 14 + (text_height(TITLE) - text_height(face)) / 2, face, Pen::Across)?;
    }
    if !axes.x_label.is_empty() {
        let face = fit(axes.x_label, &LABEL_FACES, w - 16);
        let tw = text_width(axes.x_label, face);
        text(&root, axes.x_label, centred(tw, (f.l + f.r) / 2, w), h - 8 - text_height(face), face, Pen::Across)?;
    }
    if !axes.y_label.is_empty() {
        let face = fit(axes.y_label, &LABEL_FACES, f.b - f.t + 40);
        let tw = text_width(axes.y_label, face);
        text(&root, axes.y_label, 10, centred(tw, (f.t + f.b) / 2, h), face, Pen::Up)?;
    }
    if let Some(lg) = &legend {
        let ((x, y), _) = lg.place(f, &ink(series, f, xs, ys));
        lg.draw(&root, x, y)?;
    }
    root.present().map_err(err)
}

/// Gap between the legend and the frame.
const INSET: i32 = 8;

/// One entry per distinct (label, colour).
struct Legend<'a> {
    entries: Vec<&'a Series<'a>>,
    face: Face,
    w: i32,
    h: i32,
}

impl<'a> Legend<'a> {
    const PAD: i32 = 8;
    const SAMPLE: i32 = 30;
    const GAP: i32 = 4;

    fn new(series: &'a [Series<'a>]) -> Option<Legend<'a>> {
        let mut entries: Vec<&Series> = Vec::new();
        for s in series.iter().filter(|s| !s.label.is_empty()) {
            if !entries.iter().any(|e| e.label == s.label && e.color == s.color) {
                entries.push(s);
            }
        }
        let n = entries.len() as i32;
        let size = |face: Face| {
            let label_w = entries.iter().map(|e| text_width(e.label, face)).max().unwrap_or(0);
            (2 * Self::PAD + Self::SAMPLE + 8 + label_w, 2 * Self::PAD + n * text_height(face) + (n - 1) * Self::GAP)
        };
        // Too wide or too tall at the normal size: the small one.
        let face = if size(TEXT).0 <= WIDTH as i32 / 2 && size(TEXT).1 <= HEIGHT as i32 / 2 { TEXT } else { SMALL };
        let (w, h) = size(face);
        (n > 0).then_some(Legend { entries, face, w, h })
    }

    /// The frame's corner hiding the fewest data pixels (top right first,
    /// then top left, bottom right, bottom left), and how many it hides.
    fn place(&self, f: Frame, ink: &[(i32, i32)]) -> ((i32, i32), usize) {
        let (w, h) = (self.w, self.h);
        let corners = [
            (f.r - INSET - w, f.t + INSET),
            (f.l + INSET, f.t + INSET),
            (f.r - INSET - w, f.b - INSET - h),
            (f.l + INSET, f.b - INSET - h),
        ];
        let hidden =
            |&(x, y): &(i32, i32)| ink.iter().filter(|p| p.0 >= x - 5 && p.0 <= x + w + 5 && p.1 >= y - 5 && p.1 <= y + h + 5).count();
        corners.iter().map(|c| (*c, hidden(c))).min_by_key(|c| c.1).unwrap_or((corners[0], 0))
    }

    fn draw(&self, root: &Area, x: i32, y: i32) -> Result<(), String> {
        root.draw(&Rectangle::new([(x, y), (x + self.w, y + self.h)], WHITE.filled())).map_err(err)?;
        root.draw(&Rectangle::new([(x, y), (x + self.w, y + self.h)], RGBColor(150, 150, 150).stroke_width(1))).map_err(err)?;
        for (k, e) in self.entries.iter().enumerate() {
            let row = y + Self::PAD + k as i32 * (text_height(self.face) + Self::GAP);
            let (cap_top, cap) = cap_span(self.face);
            let mid = row + cap_top + cap / 2;
            let (x0, x1) = (x + Self::PAD, x + Self::PAD + Self::SAMPLE);
            // A lone point (a scatter drawn point by point) shows no line.
            if e.points.len() > 1 || !e.markers {
                root.draw(&PathElement::new(vec![(x0, mid), (x1, mid)], e.color.stroke_width(2))).map_err(err)?;
            }
            if e.markers {
                root.draw(&Circle::new(((x0 + x1) / 2, mid), 4, e.color.filled())).map_err(err)?;
            }
            text(root, e.label, x1 + 8, row, self.face, Pen::Across)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;

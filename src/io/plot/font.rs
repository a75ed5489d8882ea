//! Text in the plots: DejaVu Sans (Bitstream Vera license, `fonts/LICENSE`),
//! embedded so that a plot reads the same on every machine with no system
//! font, and rasterised with antialiasing by ab_glyph (the rasteriser of
//! plotters' own `ab_glyph` text). It is drawn here, not through plotters'
//! text elements: the layout needs each string's exact box (plotters
//! places a string's top at half its size and measures it without the
//! kerning it draws with) and the y axis title turned upright.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use std::sync::OnceLock;

static DEJAVU_SANS: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

/// A size (pixels per em) and weight of the embedded font.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Face {
    pub size: f32,
    /// Drawn one pixel wider (the font has one weight embedded).
    pub bold: bool,
}

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(DEJAVU_SANS).expect("the embedded DejaVu Sans parses"))
}

/// Whether the font draws `c` (not its missing-glyph box).
#[cfg(test)]
pub fn has_glyph(c: char) -> bool {
    font().glyph_id(c).0 != 0
}

/// `s`'s glyphs: each one's id and pen position along the line.
fn placed(s: &str, face: Face) -> (Vec<(ab_glyph::GlyphId, f32)>, f32) {
    let f = font().as_scaled(PxScale::from(face.size));
    let (mut x, mut prev, mut out) = (0.0f32, None, Vec::new());
    for c in s.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            x += f.kern(p, id);
        }
        out.push((id, x));
        x += f.h_advance(id);
        prev = Some(id);
    }
    (out, x)
}

/// Width of `s` in pixels (advances and kerning; bold one more).
pub fn text_width(s: &str, face: Face) -> i32 {
    if s.is_empty() {
        return 0;
    }
    placed(s, face).1.ceil() as i32 + face.bold as i32
}

/// Height of a line's box: ascent to descent.
pub fn text_height(face: Face) -> i32 {
    let f = font().as_scaled(PxScale::from(face.size));
    (f.ascent() - f.descent()).ceil() as i32
}

/// From a line box's top down to the top of its capitals, and their
/// height (to centre a label's digits on a tick).
pub fn cap_span(face: Face) -> (i32, i32) {
    let f = font().as_scaled(PxScale::from(face.size));
    let h = f.outline_glyph(f.glyph_id('H').with_scale_and_position(face.size, point(0.0, f.ascent())));
    match h {
        Some(o) => {
            let b = o.px_bounds();
            (b.min.y.round() as i32, (b.max.y - b.min.y).round() as i32)
        }
        None => (0, text_height(face)),
    }
}

/// Every pixel `s` covers and its coverage (0 to 1), relative to the
/// top-left corner of its box.
pub fn coverage(s: &str, face: Face, mut put: impl FnMut(i32, i32, f32)) {
    let f = font().as_scaled(PxScale::from(face.size));
    let ascent = f.ascent();
    for (id, x) in placed(s, face).0 {
        let Some(o) = font().outline_glyph(id.with_scale_and_position(face.size, point(x, ascent))) else { continue };
        let b = o.px_bounds();
        let (x0, y0) = (b.min.x as i32, b.min.y as i32);
        o.draw(|gx, gy, c| {
            put(x0 + gx as i32, y0 + gy as i32, c);
            if face.bold {
                put(x0 + gx as i32 + 1, y0 + gy as i32, c);
            }
        });
    }
}

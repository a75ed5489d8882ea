//! A 5x7 pixel bitmap font for printable ASCII (32..=126), with two rows
//! of descender below the baseline (cells are 5x9). The glyphs were drawn
//! for this project in the style of the classic 5x7 dot-matrix LCD fonts;
//! the author dedicates them to the public domain (CC0).
//!
//! The table is ASCII art, parsed at compile time: each block is one pixel
//! row per line for 16 consecutive characters side by side, `#` lit and `.`
//! unlit; rows 0-6 sit on the baseline, rows 7-8 are the descender.

/// Glyph width in pixels (at scale 1).
pub const GLYPH_W: i32 = 5;
/// Cell height in pixels, descender included.
pub const GLYPH_H: i32 = 9;
/// Horizontal advance per character: the glyph and one blank column.
pub const ADVANCE: i32 = GLYPH_W + 1;

const FIRST: u8 = 32;
const COUNT: usize = 95;
const PER_BLOCK: usize = 16;

const ART: [&str; 6] = [
    // 32..=47: SP ! " # $ % & ' ( ) * + , - . /
    r"
    ..... ..#.. .#.#. .#.#. ..#.. ##... .##.. ..#.. ...#. .#... ..... ..... ..... ..... ..... .....
    ..... ..#.. .#.#. .#.#. .#### ##..# #..#. ..#.. ..#.. ..#.. ..#.. ..#.. ..... ..... ..... ....#
    ..... ..#.. .#.#. ##### #.#.. ...#. #.#.. ..#.. .#... ...#. #.#.# ..#.. ..... ..... ..... ...#.
    ..... ..#.. ..... .#.#. .###. ..#.. .#... ..... .#... ...#. .###. ##### ..... ##### ..... ..#..
    ..... ..#.. ..... ##### ..#.# .#... #.#.# ..... .#... ...#. #.#.# ..#.. ..... ..... ..... .#...
    ..... ..... ..... .#.#. ####. #..## #..#. ..... ..#.. ..#.. ..#.. ..#.. .##.. ..... .##.. #....
    ..... ..#.. ..... .#.#. ..#.. ...## .##.# ..... ...#. .#... ..... ..... ..#.. ..... .##.. .....
    ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .#... ..... ..... .....
    ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....
    ",
    // 48..=63: 0 1 2 3 4 5 6 7 8 9 : ; < = > ?
    r"
    .###. ..#.. .###. ##### ...#. ##### ..##. ##### .###. .###. ..... ..... ...#. ..... .#... .###.
    #...# .##.. #...# ...#. ..##. #.... .#... ....# #...# #...# .##.. .##.. ..#.. ..... ..#.. #...#
    #..## ..#.. ....# ..#.. .#.#. ####. #.... ...#. #...# #...# .##.. .##.. .#... ##### ...#. ....#
    #.#.# ..#.. ...#. ...#. #..#. ....# ####. ..#.. .###. .#### ..... ..... #.... ..... ....# ...#.
    ##..# ..#.. ..#.. ....# ##### ....# #...# .#... #...# ....# .##.. .##.. .#... ##### ...#. ..#..
    #...# ..#.. .#... #...# ...#. #...# #...# .#... #...# ...#. .##.. ..#.. ..#.. ..... ..#.. .....
    .###. .###. ##### .###. ...#. .###. .###. .#... .###. .##.. ..... .#... ...#. ..... .#... ..#..
    ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....
    ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....
    ",
    // 64..=79: @ A B C D E F G H I J K L M N O
    r"
    .###. .###. ####. .###. ###.. ##### ##### .###. #...# .###. ..### #...# #.... #...# #...# .###.
    #...# #...# #...# #...# #..#. #.... #.... #...# #...# ..#.. ...#. #..#. #.... ##.## #...# #...#
    ....# #...# #...# #.... #...# #.... #.... #.... #...# ..#.. ...#. #.#.. #.... #.#.# ##..# #...#
    .##.# #...# ####. #.... #...# ####. ####. #.### ##### ..#.. ...#. ##... #.... #.#.# #.#.# #...#
    #.#.# ##### #...# #.... #...# #.... #.... #...# #...# ..#.. ...#. #.#.. #.... #...# #..## #...#
    #.#.# #...# #...# #...# #..#. #.... #.... #...# #...# ..#.. #..#. #..#. #.... #...# #...# #...#
    .###. #...# ####. .###. ###.. ##### #.... .#### #...# .###. .##.. #...# ##### #...# #...# .###.
    ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....
    ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....
    ",
    // 80..=95: P Q R S T U V W X Y Z [ \ ] ^ _
    r"
    ####. .###. ####. .#### ##### #...# #...# #...# #...# #...# ##### .###. ..... .###. ..#.. .....
    #...# #...# #...# #.... ..#.. #...# #...# #...# #...# #...# ....# .#... #.... ...#. .#.#. .....
    #...# #...# #...# #.... ..#.. #...# #...# #...# .#.#. #...# ...#. .#... .#... ...#. #...# .....
    ####. #...# ####. .###. ..#.. #...# #...# #.#.# ..#.. .#.#. ..#.. .#... ..#.. ...#. ..... .....
    #.... #.#.# #.#.. ....# ..#.. #...# #...# #.#.# .#.#. ..#.. .#... .#... ...#. ...#. ..... .....
    #.... #..#. #..#. ....# ..#.. #...# .#.#. #.#.# #...# ..#.. #.... .#... ....# ...#. ..... .....
    #.... .##.# #...# ####. ..#.. .###. ..#.. .#.#. #...# ..#.. ##### .###. ..... .###. ..... .....
    ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... #####
    ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... ..... .....
    ",
    // 96..=111: ` a b c d e f g h i j k l m n o
    r"
    .#... ..... #.... ..... ....# ..... ..##. ..... #.... ..#.. ...#. #.... .##.. ..... ..... .....
    ..#.. ..... #.... ..... ....# ..... .#..# ..... #.... ..... ..... #.... ..#.. ..... ..... .....
    ...#. .###. ####. .###. .#### .###. .#... .#### #.##. .##.. ..##. #..#. ..#.. ##.#. #.##. .###.
    ..... ....# #...# #.... #...# #...# ###.. #...# ##..# ..#.. ...#. #.#.. ..#.. #.#.# ##..# #...#
    ..... .#### #...# #.... #...# ##### .#... #...# #...# ..#.. ...#. ##... ..#.. #.#.# #...# #...#
    ..... #...# #...# #...# #...# #.... .#... #...# #...# ..#.. ...#. #.#.. ..#.. #.#.# #...# #...#
    ..... .#### ####. .###. .#### .###. .#... .#### #...# .###. ...#. #..#. .###. #.#.# #...# .###.
    ..... ..... ..... ..... ..... ..... ..... ....# ..... ..... #..#. ..... ..... ..... ..... .....
    ..... ..... ..... ..... ..... ..... ..... .###. ..... ..... .##.. ..... ..... ..... ..... .....
    ",
    // 112..=126: p q r s t u v w x y z { | } ~
    r"
    ..... ..... ..... ..... .#... ..... ..... ..... ..... ..... ..... ...#. ..#.. .#... .....
    ..... ..... ..... ..... .#... ..... ..... ..... ..... ..... ..... ..#.. ..#.. ..#.. .....
    ####. .#### #.##. .#### ###.. #...# #...# #...# #...# #...# ##### ..#.. ..#.. ..#.. .#...
    #...# #...# ##..# #.... .#... #...# #...# #...# .#.#. #...# ...#. .#... ..#.. ...#. #.#.#
    #...# #...# #.... .###. .#... #...# #...# #.#.# ..#.. #...# ..#.. ..#.. ..#.. ..#.. ...#.
    #...# #...# #.... ....# .#..# #..## .#.#. #.#.# .#.#. #...# .#... ..#.. ..#.. ..#.. .....
    ####. .#### #.... ####. ..##. .##.# ..#.. .#.#. #...# .#### ##### ...#. ..#.. .#... .....
    #.... ....# ..... ..... ..... ..... ..... ..... ..... ....# ..... ..... ..#.. ..... .....
    #.... ....# ..... ..... ..... ..... ..... ..... ..... .###. ..... ..... ..... ..... .....
    ",
];

/// Drawn for characters outside the table: a small box.
const BOX: [u8; 9] = [0, 0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111, 0, 0];

/// Rows top to bottom, bit 4 the leftmost column.
pub const GLYPHS: [[u8; GLYPH_H as usize]; COUNT] = parse();

const fn parse() -> [[u8; GLYPH_H as usize]; COUNT] {
    let mut out = [[0u8; GLYPH_H as usize]; COUNT];
    let mut block = 0;
    while block < ART.len() {
        let s = ART[block].as_bytes();
        let first = block * PER_BLOCK;
        let n = if COUNT - first < PER_BLOCK { COUNT - first } else { PER_BLOCK };
        let (mut i, mut row) = (0, 0);
        while i < s.len() {
            // One line: tokens of five `#`/`.` separated by spaces.
            let (mut glyph, mut col) = (0, 0);
            while i < s.len() && s[i] != b'\n' {
                match s[i] {
                    b'#' | b'.' => {
                        assert!(glyph < n && col < GLYPH_W as usize && row < GLYPH_H as usize, "font art: too many pixels");
                        if s[i] == b'#' {
                            out[first + glyph][row] |= 1 << (GLYPH_W as usize - 1 - col);
                        }
                        col += 1;
                        if col == GLYPH_W as usize {
                            col = 0;
                            glyph += 1;
                        }
                    }
                    b' ' => assert!(col == 0, "font art: a glyph row is not five pixels wide"),
                    _ => panic!("font art: only `#`, `.` and spaces"),
                }
                i += 1;
            }
            if glyph > 0 {
                assert!(glyph == n, "font art: a line has the wrong number of glyphs");
                row += 1;
            }
            i += 1;
        }
        assert!(row == GLYPH_H as usize, "font art: a block has the wrong number of rows");
        block += 1;
    }
    out
}

/// The glyph for `c`, or a box for characters outside printable ASCII.
pub fn glyph(c: char) -> &'static [u8; GLYPH_H as usize] {
    match u8::try_from(c) {
        Ok(b) if (FIRST..FIRST + COUNT as u8).contains(&b) => &GLYPHS[(b - FIRST) as usize],
        _ => &BOX,
    }
}

/// Width in pixels of `text` at `scale` (no trailing blank column).
pub fn text_width(text: &str, scale: i32) -> i32 {
    let n = text.chars().count() as i32;
    if n == 0 {
        0
    } else {
        (n * ADVANCE - 1) * scale
    }
}

/// The lit pixels of `text` at scale 1, `(x, y)` from the top-left corner
/// of the first cell.
pub fn pixels(text: &str) -> impl Iterator<Item = (i32, i32)> + '_ {
    text.chars().enumerate().flat_map(|(k, c)| {
        let g = glyph(c);
        (0..GLYPH_H).flat_map(move |row| {
            (0..GLYPH_W)
                .filter(move |&col| g[row as usize] & (1 << (GLYPH_W - 1 - col)) != 0)
                .map(move |col| (k as i32 * ADVANCE + col, row))
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_covers_printable_ascii() {
        assert_eq!(GLYPHS.len(), 95);
        for b in 32u8..=126 {
            let g = glyph(b as char);
            assert!(!std::ptr::eq(g, &BOX), "{:?} falls back to the box", b as char);
            // Every glyph but the space has ink.
            assert_eq!(g.iter().all(|&r| r == 0), b == b' ', "{:?}", b as char);
            assert!(g.iter().all(|&r| r < 32));
        }
        // Distinct glyphs: no two characters were pasted the same.
        for (a, ga) in GLYPHS.iter().enumerate() {
            for (b, gb) in GLYPHS.iter().enumerate().skip(a + 1) {
                assert_ne!(ga, gb, "{:?} and {:?}", (a as u8 + 32) as char, (b as u8 + 32) as char);
            }
        }
    }

    #[test]
    fn spot_glyphs() {
        assert_eq!(glyph('1'), &[0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0, 0]);
        assert_eq!(glyph('_')[7], 0b11111);
        assert_eq!(glyph('g')[8], 0b01110);
        assert_eq!(glyph('\u{3b2}'), &BOX);
        assert_eq!(glyph('\n'), &BOX);
    }

    #[test]
    fn widths() {
        assert_eq!(text_width("", 2), 0);
        assert_eq!(text_width("a", 1), 5);
        assert_eq!(text_width("0.01", 2), (4 * 6 - 1) * 2);
        assert_eq!(text_width("wall time (s)", 3), (13 * 6 - 1) * 3);
        // Counted in characters, not bytes.
        assert_eq!(text_width("\u{3b2}=1", 1), text_width("b=1", 1));
        assert_eq!(pixels("..").count(), 8);
        assert_eq!(pixels(" ").count(), 0);
        assert!(pixels("l").all(|(x, y)| (0..5).contains(&x) && (0..9).contains(&y)));
    }
}

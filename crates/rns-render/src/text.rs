//! Embedded 5×7 bitmap font (no system font) and the keyframe contact sheet.

use image::{Rgba, RgbaImage};

/// Glyph rows top to bottom, bit 4 = leftmost column.
const GLYPHS: &[(char, [u8; 7])] = &[
    ('0', [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110]),
    ('1', [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    ('2', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111]),
    ('3', [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110]),
    ('4', [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010]),
    ('5', [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110]),
    ('6', [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110]),
    ('7', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000]),
    ('8', [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110]),
    ('9', [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100]),
    ('.', [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100]),
    ('=', [0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000]),
    ('-', [0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000]),
    ('+', [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000]),
    (':', [0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000]),
    ('/', [0b00000, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b00000]),
    ('(', [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010]),
    (')', [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000]),
    ('%', [0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011]),
    (',', [0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b00100, 0b01000]),
    ('_', [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b11111]),
    ('a', [0b00000, 0b00000, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111]),
    ('b', [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b11110]),
    ('c', [0b00000, 0b00000, 0b01110, 0b10000, 0b10000, 0b10001, 0b01110]),
    ('d', [0b00001, 0b00001, 0b01101, 0b10011, 0b10001, 0b10001, 0b01111]),
    ('e', [0b00000, 0b00000, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110]),
    ('f', [0b00110, 0b01001, 0b01000, 0b11100, 0b01000, 0b01000, 0b01000]),
    ('g', [0b00000, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110]),
    ('h', [0b10000, 0b10000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001]),
    ('i', [0b00100, 0b00000, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110]),
    ('j', [0b00010, 0b00000, 0b00110, 0b00010, 0b00010, 0b10010, 0b01100]),
    ('k', [0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010]),
    ('l', [0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    ('m', [0b00000, 0b00000, 0b11010, 0b10101, 0b10101, 0b10001, 0b10001]),
    ('n', [0b00000, 0b00000, 0b10110, 0b11001, 0b10001, 0b10001, 0b10001]),
    ('o', [0b00000, 0b00000, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110]),
    ('p', [0b00000, 0b00000, 0b11110, 0b10001, 0b11110, 0b10000, 0b10000]),
    ('q', [0b00000, 0b00000, 0b01101, 0b10011, 0b01111, 0b00001, 0b00001]),
    ('r', [0b00000, 0b00000, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000]),
    ('s', [0b00000, 0b00000, 0b01110, 0b10000, 0b01110, 0b00001, 0b11110]),
    ('t', [0b01000, 0b01000, 0b11100, 0b01000, 0b01000, 0b01001, 0b00110]),
    ('u', [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101]),
    ('v', [0b00000, 0b00000, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100]),
    ('w', [0b00000, 0b00000, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010]),
    ('x', [0b00000, 0b00000, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001]),
    ('y', [0b00000, 0b00000, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110]),
    ('z', [0b00000, 0b00000, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111]),
    ('A', [0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001]),
    ('B', [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110]),
    ('C', [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110]),
    ('D', [0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100]),
    ('E', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111]),
    ('F', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000]),
    ('G', [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111]),
    ('H', [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001]),
    ('I', [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    ('J', [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100]),
    ('K', [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001]),
    ('L', [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111]),
    ('M', [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001]),
    ('N', [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001]),
    ('O', [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110]),
    ('P', [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000]),
    ('Q', [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101]),
    ('R', [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001]),
    ('S', [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110]),
    ('T', [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100]),
    ('U', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110]),
    ('V', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100]),
    ('W', [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010]),
    ('X', [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001]),
    ('Y', [0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100]),
    ('Z', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111]),
];

/// Drawn for characters the font lacks, so missing glyphs are visible rather than silent.
const UNKNOWN: [u8; 7] = [0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111];

const GLYPH_W: u32 = 5;
const GLYPH_H: u32 = 7;
/// Horizontal advance in font pixels (one pixel of spacing).
const ADVANCE: u32 = GLYPH_W + 1;

fn glyph(c: char) -> Option<[u8; 7]> {
    if c == ' ' {
        return Some([0; 7]);
    }
    GLYPHS.iter().find(|(g, _)| *g == c).map(|(_, rows)| *rows)
}

/// Width in pixels of `text` drawn at `scale` by [`draw_text`].
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    (n * ADVANCE).saturating_sub(1) * scale
}

/// Draws `text` with its top-left corner at (`x`, `y`), each font pixel a `scale`×`scale`
/// square. Pixels outside the image are clipped. Digits, ASCII letters and `. = - + : / ( ) % , _`
/// have glyphs; other characters show as a hollow box.
pub fn draw_text(img: &mut RgbaImage, x: i64, y: i64, text: &str, scale: u32, color: Rgba<u8>) {
    let scale = scale.max(1);
    for (i, c) in text.chars().enumerate() {
        let rows = glyph(c).unwrap_or(UNKNOWN);
        let gx = x + i64::from(i as u32 * ADVANCE * scale);
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..GLYPH_W {
                if bits & (1 << (GLYPH_W - 1 - col)) == 0 {
                    continue;
                }
                let px = gx + i64::from(col * scale);
                let py = y + i64::from(r as u32 * scale);
                fill_rect(img, px, py, scale, scale, color);
            }
        }
    }
}

/// Alpha-blends a rectangle (clipped to the image).
fn fill_rect(img: &mut RgbaImage, x: i64, y: i64, w: u32, h: u32, color: Rgba<u8>) {
    let x0 = x.clamp(0, i64::from(img.width())) as u32;
    let y0 = y.clamp(0, i64::from(img.height())) as u32;
    let x1 = (x + i64::from(w)).clamp(0, i64::from(img.width())) as u32;
    let y1 = (y + i64::from(h)).clamp(0, i64::from(img.height())) as u32;
    let a = u32::from(color[3]);
    for py in y0..y1 {
        for px in x0..x1 {
            let p = img.get_pixel_mut(px, py);
            for k in 0..3 {
                let blended = (u32::from(color[k]) * a + u32::from(p[k]) * (255 - a) + 127) / 255;
                p[k] = blended as u8;
            }
            p[3] = 255;
        }
    }
}

/// Tiles keyframes `columns` per row (0 is taken as 1), left to right then top to bottom,
/// with "t = 2.50 s" printed in the top-left corner of each tile on a dark translucent box.
///
/// Tiles are as large as the largest frame; smaller frames are centred in theirs. Tiles are
/// separated by a 2 px dark gutter. No frames give a 0×0 image.
pub fn contact_sheet(frames: &[(f64, RgbaImage)], columns: usize) -> RgbaImage {
    if frames.is_empty() {
        return RgbaImage::new(0, 0);
    }
    let columns = columns.clamp(1, frames.len()) as u32;
    let rows = (frames.len() as u32).div_ceil(columns);
    let tw = frames.iter().map(|(_, f)| f.width()).max().unwrap_or(0);
    let th = frames.iter().map(|(_, f)| f.height()).max().unwrap_or(0);
    const GUTTER: u32 = 2;
    let mut sheet = RgbaImage::from_pixel(
        columns * tw + (columns + 1) * GUTTER,
        rows * th + (rows + 1) * GUTTER,
        Rgba([40, 40, 44, 255]),
    );
    // Legible from thumbnails (160×120 → 1) to full frames (640×480 → 4).
    let scale = (th / 120).clamp(1, 8);
    let n = frames.len() as u32;
    for (i, (t, frame)) in frames.iter().enumerate() {
        let (c, r) = (i as u32 % columns, i as u32 / columns);
        // A short last row is centred: no empty cell at its end.
        let in_row = if r + 1 == rows { n - r * columns } else { columns };
        let shift = (columns - in_row) * (tw + GUTTER) / 2;
        let x0 = GUTTER + shift + c * (tw + GUTTER);
        let y0 = GUTTER + r * (th + GUTTER);
        let (ox, oy) = ((tw - frame.width()) / 2, (th - frame.height()) / 2);
        image::imageops::replace(&mut sheet, frame, i64::from(x0 + ox), i64::from(y0 + oy));
        let label = format!("t = {t:.2} s");
        let pad = 2 * scale;
        let w = text_width(&label, scale) + 2 * pad;
        let h = GLYPH_H * scale + 2 * pad;
        let (lx, ly) = (i64::from(x0 + pad), i64::from(y0 + pad));
        fill_rect(&mut sheet, lx, ly, w.min(tw), h.min(th), Rgba([0, 0, 0, 150]));
        draw_text(&mut sheet, lx + i64::from(pad), ly + i64::from(pad), &label, scale, Rgba([255, 255, 255, 255]));
    }
    sheet
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyph_table_has_no_duplicates_and_fits_five_columns() {
        for (i, (c, rows)) in GLYPHS.iter().enumerate() {
            assert!(rows.iter().all(|r| *r < 32), "{c} wider than 5");
            assert!(GLYPHS[i + 1..].iter().all(|(d, _)| d != c), "{c} twice");
        }
        for c in "t = 0123456789. s".chars() {
            assert!(glyph(c).is_some(), "{c}");
        }
    }

    #[test]
    fn sheet_layout_and_label_pixels() {
        let red = RgbaImage::from_pixel(160, 120, Rgba([200, 0, 0, 255]));
        let frames: Vec<(f64, RgbaImage)> = (0..5).map(|i| (2.5 * i as f64, red.clone())).collect();
        let sheet = contact_sheet(&frames, 3);
        assert_eq!(sheet.dimensions(), (3 * 160 + 4 * 2, 2 * 120 + 3 * 2));
        // The label "t = 2.50 s" of tile 1 is white text: the '2' of "2.50" has its top row
        // 01110 at font column 1..3. Tile x0 = 164, box at +2, text at +4; '2' is char 4.
        let x = 164 + 4 + 4 * 6 + 1;
        let y = 2 + 4;
        assert_eq!(sheet.get_pixel(x, y).0, [255, 255, 255, 255]);
        // Far from the label, the frame is untouched.
        assert_eq!(sheet.get_pixel(164 + 150, 2 + 100).0, [200, 0, 0, 255]);
        // The short last row (2 of 3) is centred: half a cell of gutter colour on each side,
        // its first tile starts half a tile in.
        assert_eq!(sheet.get_pixel(40, 124 + 50).0, [40, 40, 44, 255]);
        assert_eq!(sheet.get_pixel(3 * 162 - 40, 124 + 50).0, [40, 40, 44, 255]);
        assert_ne!(sheet.get_pixel(2 + 81 + 40, 124 + 100).0, [40, 40, 44, 255]);
    }

    #[test]
    fn text_width_counts_spacing() {
        assert_eq!(text_width("t = 2.50 s", 1), 10 * 6 - 1);
        assert_eq!(text_width("", 3), 0);
    }
}

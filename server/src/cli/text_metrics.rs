//! Advance widths of DejaVu Sans (the sans-serif face the figures name first, and the one a
//! Debian/Ubuntu browser or rasteriser falls back to), in thousandths of an em, read from
//! `DejaVuSans.ttf` (`hmtx` table, 2048 units per em) for printable ASCII and the symbols the
//! figures use. The figure layout measures its text with them, and the figure check test
//! (`server/tests/cli_figures.rs`, which includes this file by path) measures the SVG's text with
//! the same table: a text box is [x, x + width] × [baseline − ASCENT·size, baseline + DESCENT·size].
//! Faces that fall back (Arial, Helvetica, Liberation Sans) are narrower, so a layout that fits
//! in DejaVu Sans fits in them.

/// Ascent above the baseline (em): DejaVu Sans `hhea.ascent` 1901/2048.
pub const ASCENT_EM: f64 = 0.928;
/// Descent below the baseline (em): DejaVu Sans `hhea.descent` 483/2048.
pub const DESCENT_EM: f64 = 0.236;
/// Width of a character not in the table (em): DejaVu Sans's widest common glyphs (—, …) are 1 em.
const UNKNOWN_EM: f64 = 1.0;

/// Printable ASCII, ' ' (32) to '~' (126), in thousandths of an em.
const ASCII_MILLI_EM: [u16; 95] = [
    317, 400, 459, 837, 636, 950, 779, 274, 390, 390, 500, 837, 317, 360, 317, 336, 636, 636, 636, 636, 636, 636, 636,
    636, 636, 636, 336, 336, 837, 837, 837, 530, 1000, 684, 686, 698, 770, 631, 575, 774, 751, 294, 294, 655, 557, 862,
    748, 787, 603, 787, 694, 634, 610, 731, 684, 988, 685, 610, 685, 390, 336, 390, 837, 500, 500, 612, 634, 549, 634,
    615, 352, 634, 633, 277, 277, 579, 277, 974, 633, 611, 634, 634, 411, 520, 392, 633, 591, 817, 591, 591, 524, 636,
    336, 636, 837,
];

/// The symbols beyond ASCII, in thousandths of an em.
const SYMBOL_MILLI_EM: [(char, u16); 33] = [
    ('·', 317),
    ('√', 637),
    ('²', 400),
    ('³', 400),
    ('⁻', 527),
    ('¹', 400),
    ('₀', 400),
    ('₁', 400),
    ('₂', 400),
    ('ₓ', 443),
    ('ₙ', 398),
    ('–', 500),
    ('—', 1000),
    ('−', 837),
    ('±', 837),
    ('×', 837),
    ('°', 500),
    ('μ', 636),
    ('é', 615),
    ('è', 615),
    ('ö', 611),
    ('ü', 633),
    ('≥', 837),
    ('≤', 837),
    ('→', 837),
    ('…', 1000),
    ('∆', 668),
    ('Δ', 684),
    ('ω', 837),
    ('σ', 633),
    ('π', 602),
    ('θ', 611),
    ('’', 317),
];

/// Width of one character (em).
pub fn char_em(c: char) -> f64 {
    let code = c as u32;
    if (32..127).contains(&code) {
        return f64::from(ASCII_MILLI_EM[(code - 32) as usize]) / 1000.0;
    }
    SYMBOL_MILLI_EM.iter().find(|(s, _)| *s == c).map_or(UNKNOWN_EM, |(_, w)| f64::from(*w) / 1000.0)
}

/// Advance width of `text` at `size_px` (px), without kerning (DejaVu Sans's kerning only
/// narrows pairs, so this is an upper bound).
pub fn text_width_px(text: &str, size_px: f64) -> f64 {
    text.chars().map(char_em).sum::<f64>() * size_px
}

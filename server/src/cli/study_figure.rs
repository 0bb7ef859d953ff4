//! Study figures (`--svg`): a grid of panels written as SVG by this module, laid out so that a
//! figure can go on a slide or into a paper as it is.
//!
//! What the layout guarantees (and `server/tests/cli_figures.rs` checks on every figure the CLI
//! writes):
//! - ticks on round 1-2-5 values, printed with the decimals their step needs and no more;
//!   frequency axes logarithmic, labelled in Hz (1, 2, 5, 10, 20, … with unlabelled minor ticks);
//! - no text inside a plot area, so no label covers data: legends sit above the plots (one for
//!   the figure when every panel has the same entries), guide and mark labels in lanes above the
//!   plot, the labels of lines over a heatmap where each line leaves the plot;
//! - no two texts overlap and every text lies inside the canvas: every text is measured with
//!   DejaVu Sans's advance widths ([`super::text_metrics`]) and placed in the first free row of
//!   its lane, long titles wrapped;
//! - categorical data as grouped bars from 0 with their full category names (wrapped);
//! - heatmaps as one PNG image each (a `data:` URI: one pixel per cell, drawn unsmoothed), with a
//!   colour bar carrying ticks and the unit, so a Campbell diagram is a few hundred kB with no
//!   seams between cells (the earlier plotters figure drew 49 000 rects, 4.2 MB);
//! - a caption of the settings under the figure (study, grid, road, seeds, model, run-spec
//!   version and the share-link query).
//!
//! Why not `plotters` (used before): its mesh picks tick values itself and prints them with a
//! fixed decimal ("200.0"), its legend box is drawn over the plot, it has no colour bar, and it
//! embeds an image only through the `image` crate; the layout is this module's job, and the SVG
//! elements it needs (rect, line, polyline, text, image, a gradient, a clip path) are one line
//! each. The PNG is encoded by the `png` crate and base64-encoded by the `base64` crate.

use std::fmt::Write as _;

use base64::Engine as _;
use hddas_core::run_spec::RunSpec;
use hddas_core::solver::Signal;

use super::CliError;
use super::text_metrics::{ASCENT_EM, DESCENT_EM, text_width_px};

/// One line of a panel: its legend name (empty: no legend entry of its own, e.g. the edges of a
/// band drawn in its mean's colour), its (x, y) points in x order, its colour (an index into the
/// palette) and whether it is dashed. A series with a name and no points is a legend entry only.
#[derive(Debug, Clone, Default)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub color: usize,
    pub dashed: bool,
}

impl Series {
    /// A solid line in palette colour `color`.
    pub fn line(name: impl Into<String>, color: usize, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.into(), points, color, dashed: false }
    }

    /// A dashed line without a legend entry of its own (the edge of a spread band).
    pub fn band_edge(color: usize, points: Vec<(f64, f64)>) -> Self {
        Series { name: String::new(), points, color, dashed: true }
    }

    /// A legend entry alone: a dashed key in colour `color` explaining the band edges.
    pub fn legend_note(name: impl Into<String>, color: usize) -> Self {
        Series { name: name.into(), points: Vec::new(), color, dashed: true }
    }
}

/// A labelled marker at (x, y) in data coordinates (y none: at the top edge of the plot, e.g. a
/// sweep cell that stopped, which has no value). The label goes in the lane above the plot.
#[derive(Debug, Clone)]
pub struct Mark {
    pub x: f64,
    pub y: Option<f64>,
    pub label: String,
    pub color: usize,
}

/// A guide line across the plot: vertical (e.g. a natural frequency; its label in the lane
/// above the plot) or horizontal (e.g. a ratio of 1; its label in the legend).
#[derive(Debug, Clone)]
pub struct Guide {
    pub vertical: bool,
    pub at: f64,
    pub label: String,
}

/// An axis: its title with the unit in parentheses, and its scale.
#[derive(Debug, Clone, Default)]
pub struct Axis {
    pub title: String,
    /// Logarithmic (frequency): ticks at 1, 2, 5 × 10ᵏ.
    pub log: bool,
    /// The range includes 0 (bars, magnitudes).
    pub zero: bool,
}

impl Axis {
    pub fn linear(title: impl Into<String>) -> Self {
        Axis { title: title.into(), log: false, zero: false }
    }

    pub fn log(title: impl Into<String>) -> Self {
        Axis { title: title.into(), log: true, zero: false }
    }

    pub fn from_zero(title: impl Into<String>) -> Self {
        Axis { title: title.into(), log: false, zero: true }
    }
}

/// Grouped bars: one group of bars per category (e.g. an index), one bar per group member (e.g.
/// a model), each with an optional spread (low, high) drawn as a whisker.
#[derive(Debug, Clone, Default)]
pub struct Bars {
    pub categories: Vec<String>,
    pub members: Vec<BarMember>,
}

#[derive(Debug, Clone, Default)]
pub struct BarMember {
    pub name: String,
    /// One value per category (NaN: no bar).
    pub values: Vec<f64>,
    /// One (low, high) per category, or none.
    pub spread: Option<Vec<(f64, f64)>>,
}

/// A heatmap: `z_db[j][k]` (dB) at x[j] (cell centres, evenly spaced), y[k] (likewise), coloured
/// over the top `span_db` of its finite values; the colour bar is titled `unit` (e.g.
/// "dB re 1 mm/√Hz").
#[derive(Debug, Clone, Default)]
pub struct Heat {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z_db: Vec<Vec<f64>>,
    pub span_db: f64,
    pub unit: String,
}

/// One panel: title, axes, and what it draws. With a heatmap, the series are lines over it,
/// each labelled where it leaves the plot (not in a legend).
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub marks: Vec<Mark>,
    pub guides: Vec<Guide>,
    pub bars: Option<Bars>,
    pub heat: Option<Heat>,
}

/// A figure: panels in a grid of `columns` columns and the caption lines under it.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    pub panels: Vec<Panel>,
    pub columns: usize,
    pub caption: Vec<String>,
}

/// Colours of the series, in order (the Tableau 10 palette).
const PALETTE: [&str; 10] =
    ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];

/// Colours of the lines over a heatmap, in order: light enough to read on its dark cells.
const OVERLAY: [&str; 8] = ["#ffffff", "#00ffff", "#ff00ff", "#ff8c00", "#ff4040", "#00e600", "#ffff00", "#c0c0c0"];

/// The colour ramp of the heatmaps: dark blue through teal to yellow (perceptually ordered),
/// linear in RGB between these stops, so the colour bar's SVG gradient is the same ramp.
const RAMP: [(f64, [u8; 3]); 3] = [(0.0, [48, 18, 59]), (0.5, [33, 145, 140]), (1.0, [253, 231, 37])];

/// Width of one panel (px): two columns make a 1120 px figure, a slide's width.
const PANEL_W: f64 = 560.0;
/// Height of a plot area (px).
const PLOT_H: f64 = 250.0;
/// Font sizes (px): panel title, axis title, tick and other labels, caption.
const TITLE_PX: f64 = 14.0;
const AXIS_PX: f64 = 12.0;
const LABEL_PX: f64 = 11.0;
const CAPTION_PX: f64 = 11.0;
/// Gap between texts and around the canvas (px).
const GAP: f64 = 4.0;
/// Length of a tick mark (px).
const TICK: f64 = 4.0;
/// Width of a colour bar (px).
const BAR_W: f64 = 12.0;

fn figure_error(e: impl std::fmt::Display) -> CliError {
    CliError::Io(format!("--svg: the figure could not be drawn: {e}"))
}

/// The caption lines of a study figure: what ran (study and grid), on what (road class, seeds,
/// model, run-spec version) and the share-link query that reruns the base spec (paste it after
/// `?` in the dashboard's address).
pub fn caption(study: &str, grid: &str, spec: &RunSpec, seeds: &[u64], query: &str) -> Vec<String> {
    let name = |v: serde_json::Value| v.as_str().map(str::to_string).unwrap_or_else(|| v.to_string());
    let road = name(serde_json::to_value(spec.road_class).unwrap_or_default());
    let model = name(serde_json::to_value(spec.model).unwrap_or_default());
    let version = query.split('&').find_map(|p| p.strip_prefix("v=")).unwrap_or("?");
    let seeds = match seeds {
        [] => format!("seed {}", spec.seed),
        [one] => format!("seed {one}"),
        many => format!("seeds {}", many.iter().map(u64::to_string).collect::<Vec<_>>().join(", ")),
    };
    vec![
        format!("hddas {study}: {grid}"),
        format!(
            "road class {road}, {seeds} · model {model} · {} s runs ({} s transient) · run spec v{version}",
            spec.duration_s, spec.transient_s
        ),
        format!("share-link query: ?{query}"),
    ]
}

/// A list of numbers as a caption shows it: "100, 200, 300" (or "50–1000 (61 values)" if long).
pub fn list_caption(values: &[f64], unit: &str) -> String {
    let show = |v: &f64| format_number(*v, None);
    if values.len() > 8 {
        format!(
            "{}–{} {unit} ({} values)",
            values.first().map(show).unwrap_or_default(),
            values.last().map(show).unwrap_or_default(),
            values.len()
        )
    } else {
        format!("{} {unit}", values.iter().map(show).collect::<Vec<_>>().join(", "))
    }
}

/// The display unit of an SI unit and the factor SI values are multiplied by, as the Run view
/// shows them: the signal table's choice for the signals of that unit
/// ([`Signal::display_of_unit`]: lengths in mm), else the SI unit itself.
pub fn display_unit(unit: &str) -> (f64, String) {
    match Signal::display_of_unit(unit) {
        Some((shown, factor)) => (factor, shown.to_string()),
        None => (1.0, unit.to_string()),
    }
}

// ---------------------------------------------------------------------------------------------
// Numbers and ticks

/// `v` printed with `decimals` decimals (none: the shortest form up to 6 significant digits),
/// with a true minus sign and without "-0".
pub fn format_number(v: f64, decimals: Option<usize>) -> String {
    let text = match decimals {
        Some(d) => format!("{v:.d$}"),
        None => {
            let s = format!("{:.6}", v);
            let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
            if s.is_empty() { "0".into() } else { s }
        }
    };
    let text = if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_string()
    } else {
        text
    };
    text.replace('-', "−")
}

/// Decimals a tick step of 1, 2 or 5 × 10ᵏ needs: max(0, −k).
fn decimals_of(step: f64) -> usize {
    let k = (step.log10() + 1e-9).floor();
    if k < 0.0 { (-k) as usize } else { 0 }
}

/// The 1-2-5 steps from fine to coarse around `span`.
fn steps_around(span: f64) -> Vec<f64> {
    let k0 = (span.abs().max(1e-300).log10().floor()) as i32 - 3;
    (k0..k0 + 6).flat_map(|k| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(k))).collect()
}

/// A linear axis: its range and ticks.
struct LinearTicks {
    lo: f64,
    hi: f64,
    step: f64,
    values: Vec<f64>,
}

/// Ticks of a linear axis over [lo, hi] `px` long: the finest 1-2-5 step whose labels are at
/// least `min_gap(step)` px apart. With `extend`, the range grows to the ticks around it.
fn linear_ticks(lo: f64, hi: f64, px: f64, extend: bool, min_gap: impl Fn(f64) -> f64) -> LinearTicks {
    let (lo, hi) =
        if hi > lo { (lo, hi) } else { (lo - 1.0_f64.max(lo.abs() * 0.1), hi + 1.0_f64.max(hi.abs() * 0.1)) };
    for step in steps_around(hi - lo) {
        let (a, b) =
            if extend { ((lo / step + 1e-9).floor() * step, (hi / step - 1e-9).ceil() * step) } else { (lo, hi) };
        let first = (a / step - 1e-9).ceil() as i64;
        let last = (b / step + 1e-9).floor() as i64;
        let count = last - first + 1;
        if count < 2 && step < (hi - lo) {
            continue;
        }
        if count > 12 || step / (b - a) * px < min_gap(step) {
            continue;
        }
        let values = (first..=last).map(|i| i as f64 * step).collect();
        return LinearTicks { lo: a, hi: b, step, values };
    }
    LinearTicks { lo, hi, step: hi - lo, values: vec![lo, hi] }
}

/// Labelled and minor ticks of a log axis over [lo, hi] `px` long: labels at 1, 2, 5 × 10ᵏ if
/// the 1–2 gap holds `min_gap` px, else at the decades (every other decade if those crowd).
fn log_ticks(lo: f64, hi: f64, px: f64, min_gap: f64) -> (Vec<f64>, Vec<f64>) {
    let per_decade = px / (hi / lo).log10();
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let mantissas: &[f64] = if per_decade * 2f64.log10() >= min_gap && per_decade * (5.0f64 / 2.0).log10() >= min_gap {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let every = if per_decade >= min_gap { 1 } else { 2 };
    let mut labelled = Vec::new();
    let mut minor = Vec::new();
    for k in k0..=k1 {
        for m in 1..10 {
            let v = f64::from(m) * 10f64.powi(k);
            if !inside(v) {
                continue;
            }
            if mantissas.contains(&f64::from(m)) && (k - k0) % every == 0 {
                labelled.push(v);
            } else {
                minor.push(v);
            }
        }
    }
    (labelled, minor)
}

/// The label of a log-axis tick 1, 2 or 5 × 10ᵏ: "0.5", "1", "20", …
fn log_label(v: f64) -> String {
    format_number(v, Some(decimals_of(v)))
}

// ---------------------------------------------------------------------------------------------
// SVG writing

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Anchor {
    Start,
    Middle,
    End,
}

/// Words of `text` in lines no wider than `width` px at `size` (a word wider than the width is
/// broken after a '&', or else stands alone).
fn wrap(text: &str, width: f64, size: f64) -> Vec<String> {
    let mut words: Vec<String> = Vec::new();
    for word in text.split(' ') {
        if text_width_px(word, size) <= width || !word.contains('&') {
            words.push(word.to_string());
            continue;
        }
        // A long query: break after its '&'s.
        let mut piece = String::new();
        for part in word.split_inclusive('&') {
            if !piece.is_empty() && text_width_px(&(piece.clone() + part), size) > width {
                words.push(std::mem::take(&mut piece));
            }
            piece.push_str(part);
        }
        words.push(piece);
    }
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    let mut glued = false;
    for word in words {
        let joined = if line.is_empty() {
            word.clone()
        } else if glued {
            format!("{line}{word}")
        } else {
            format!("{line} {word}")
        };
        if !line.is_empty() && text_width_px(&joined, size) > width {
            lines.push(std::mem::take(&mut line));
            line = word.clone();
        } else {
            line = joined;
        }
        glued = word.ends_with('&');
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The SVG being written: its elements and its definitions (clip paths, gradients).
struct Canvas {
    body: String,
    defs: String,
    clip_count: usize,
}

impl Canvas {
    fn new() -> Self {
        Canvas { body: String::new(), defs: String::new(), clip_count: 0 }
    }

    #[allow(clippy::too_many_arguments)]
    fn text(&mut self, class: &str, x: f64, y: f64, size: f64, anchor: Anchor, fill: &str, text: &str, rotated: bool) {
        let anchor = match anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let rotate = if rotated { format!(" transform=\"rotate(-90 {x:.1} {y:.1})\"") } else { String::new() };
        let _ = writeln!(
            self.body,
            "<text class=\"{class}\" x=\"{x:.1}\" y=\"{y:.1}\" font-size=\"{size}\" text-anchor=\"{anchor}\" fill=\"{fill}\"{rotate}>{}</text>",
            escape(text)
        );
    }

    fn line(&mut self, class: &str, a: (f64, f64), b: (f64, f64), stroke: &str, width: f64, extra: &str) {
        let _ = writeln!(
            self.body,
            "<line class=\"{class}\" x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{stroke}\" stroke-width=\"{width}\"{extra}/>",
            a.0, a.1, b.0, b.1
        );
    }

    fn rect(&mut self, class: &str, x: f64, y: f64, w: f64, h: f64, style: &str) {
        let _ = writeln!(
            self.body,
            "<rect class=\"{class}\" x=\"{x:.1}\" y=\"{y:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" {style}/>"
        );
    }

    /// A clip path of the rectangle; returns its id.
    fn clip(&mut self, r: &Rect) -> String {
        self.clip_count += 1;
        let id = format!("plot{}", self.clip_count);
        let _ = writeln!(
            self.defs,
            "<clipPath id=\"{id}\"><rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\"/></clipPath>",
            r.x, r.y, r.w, r.h
        );
        id
    }
}

/// A rectangle on the canvas (px).
#[derive(Debug, Clone, Copy, Default)]
struct Rect {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
}

/// Legend rows: each entry (key + name) placed left to right, wrapped to `width` px.
fn legend_rows(entries: &[Series], width: f64) -> Vec<Vec<(f64, usize)>> {
    let mut rows: Vec<Vec<(f64, usize)>> = vec![Vec::new()];
    let mut x = 0.0;
    for (i, e) in entries.iter().enumerate() {
        let w = 22.0 + text_width_px(&e.name, LABEL_PX);
        if x > 0.0 && x + w > width {
            rows.push(Vec::new());
            x = 0.0;
        }
        rows.last_mut().expect("a row").push((x, i));
        x += w + 16.0;
    }
    rows
}

/// A panel's legend entries: its named series and its horizontal guides.
fn legend_entries(panel: &Panel) -> Vec<Series> {
    if panel.heat.is_some() {
        return Vec::new();
    }
    let mut entries: Vec<Series> = panel.series.iter().filter(|s| !s.name.is_empty()).cloned().collect();
    if let Some(bars) = &panel.bars {
        entries.extend(bars.members.iter().enumerate().map(|(i, m)| Series::line(m.name.clone(), i, Vec::new())));
    }
    entries.extend(panel.guides.iter().filter(|g| !g.vertical).map(|g| Series {
        name: g.label.clone(),
        points: Vec::new(),
        color: usize::MAX,
        dashed: true,
    }));
    entries
}

fn legend_color(color: usize) -> &'static str {
    if color == usize::MAX { "#555555" } else { PALETTE[color % PALETTE.len()] }
}

/// Draws legend rows at (x, y) (y: the first row's baseline); returns the height used.
fn draw_legend(c: &mut Canvas, entries: &[Series], x: f64, y: f64, width: f64) -> f64 {
    let rows = legend_rows(entries, width);
    let line_h = LABEL_PX * 1.4;
    for (r, row) in rows.iter().enumerate() {
        let base = y + r as f64 * line_h;
        for &(dx, i) in row {
            let e = &entries[i];
            let color = legend_color(e.color);
            let dash = if e.dashed { " stroke-dasharray=\"5 3\"" } else { "" };
            let mid = base - 0.3 * LABEL_PX;
            c.line("legend-key", (x + dx, mid), (x + dx + 18.0, mid), color, 2.5, dash);
            c.text("legend", x + dx + 22.0, base, LABEL_PX, Anchor::Start, "#000000", &e.name, false);
        }
    }
    rows.len() as f64 * line_h
}

/// A label in a lane above the plot: its centre x (px), text, colour, and where its leader ends
/// (the marked point's y, px), if it has one.
struct LaneLabel {
    x: f64,
    text: String,
    color: String,
    to_y: Option<f64>,
}

/// Rows of lane labels (row 0 nearest the plot): each label in the first row where its box
/// clears the other labels of the row by `GAP`, no label of a lower row covers its leader, and
/// it covers no leader of a label in a higher row; its box kept inside [left, right]. Returns
/// (row, left edge) per label.
fn lane_rows(labels: &[LaneLabel], left: f64, right: f64) -> Vec<(usize, f64)> {
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by(|&a, &b| labels[a].x.total_cmp(&labels[b].x));
    // Placed labels: (row, left, right, leader x).
    let mut placed: Vec<(usize, f64, f64, f64)> = Vec::new();
    let mut out = vec![(0, 0.0); labels.len()];
    for i in order {
        let w = text_width_px(&labels[i].text, LABEL_PX);
        let l = (labels[i].x - w / 2.0).max(left).min(right - w);
        let (r, x) = (l + w, labels[i].x);
        let covers = |a: f64, b: f64, x: f64| x >= a - GAP && x <= b + GAP;
        // A lower label on the same leader (coincident marks) is passed by the leader's own line.
        let clear = |row: usize, leaders: bool| {
            placed.iter().all(|&(pr, pl, pright, px)| {
                if pr == row {
                    pright + GAP <= l || r + GAP <= pl
                } else if !leaders {
                    true
                } else if pr < row {
                    !covers(pl, pright, x) || (px - x).abs() < 1.0
                } else {
                    !covers(l, r, px) || (px - x).abs() < 1.0
                }
            })
        };
        let rows = placed.len() + 1;
        let row = (0..rows)
            .find(|&row| clear(row, true))
            .or_else(|| (0..rows).find(|&row| clear(row, false)))
            .unwrap_or(rows);
        placed.push((row, l, r, x));
        out[i] = (row, l);
    }
    out
}

/// Scales from data to px of one axis.
#[derive(Clone, Copy)]
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
    px0: f64,
    px1: f64,
}

impl Scale {
    fn at(&self, v: f64) -> f64 {
        let t = if self.log {
            (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        self.px0 + t * (self.px1 - self.px0)
    }
}

/// Everything about a panel's layout that is fixed before drawing.
struct Layout {
    /// The y range and its ticks (labelled values, their decimals).
    y_lo: f64,
    y_hi: f64,
    y_ticks: Vec<f64>,
    y_decimals: usize,
    /// The y axis's title lines and the width of its tick labels (px).
    y_title: Vec<String>,
    y_tick_w: f64,
    /// Right margin (px): half the last x tick label, or the heatmap's end labels and colour bar.
    right: f64,
    left: f64,
}

fn finite(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    lo.is_finite().then_some((lo, hi))
}

/// The x range of a panel: its data (or cell edges), positive only on a log axis.
fn x_range(panel: &Panel) -> (f64, f64) {
    if let Some(heat) = &panel.heat {
        let e = edges(&heat.x);
        return (e[0], e[e.len() - 1]);
    }
    if let Some(bars) = &panel.bars {
        return (0.0, bars.categories.len().max(1) as f64);
    }
    let xs = panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let xs = xs.chain(panel.marks.iter().map(|m| m.x)).chain(panel.guides.iter().filter(|g| g.vertical).map(|g| g.at));
    let xs = xs.filter(|v| !panel.x.log || *v > 0.0);
    finite(xs).unwrap_or((1.0, 10.0))
}

fn y_range(panel: &Panel) -> (f64, f64) {
    if let Some(heat) = &panel.heat {
        let e = edges(&heat.y);
        return (e[0], e[e.len() - 1]);
    }
    let mut ys: Vec<f64> = panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).collect();
    ys.extend(panel.marks.iter().filter_map(|m| m.y));
    ys.extend(panel.guides.iter().filter(|g| !g.vertical).map(|g| g.at));
    if let Some(bars) = &panel.bars {
        for m in &bars.members {
            ys.extend(m.values.iter().copied());
            ys.extend(m.spread.iter().flatten().flat_map(|s| [s.0, s.1]));
        }
    }
    if panel.y.zero {
        ys.push(0.0);
    }
    finite(ys.into_iter()).unwrap_or((0.0, 1.0))
}

/// Cell edges around evenly spaced centres `c` (the ends extended by half a step).
fn edges(c: &[f64]) -> Vec<f64> {
    if c.len() < 2 {
        let v = c.first().copied().unwrap_or(0.0);
        return vec![v - 0.5, v + 0.5];
    }
    let mut e = vec![c[0] - 0.5 * (c[1] - c[0])];
    e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(c[c.len() - 1] + 0.5 * (c[c.len() - 1] - c[c.len() - 2]));
    e
}

/// The dB range a heatmap colours: its top finite value and `span_db` below it.
fn heat_range(heat: &Heat) -> (f64, f64) {
    let top = heat.z_db.iter().flatten().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
    let top = if top.is_finite() { top } else { 0.0 };
    (top - heat.span_db.max(1.0), top)
}

fn ramp(t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    let (a, b) = if t < RAMP[1].0 { (RAMP[0], RAMP[1]) } else { (RAMP[1], RAMP[2]) };
    let u = (t - a.0) / (b.0 - a.0);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * u).round() as u8;
    [mix(a.1[0], b.1[0]), mix(a.1[1], b.1[1]), mix(a.1[2], b.1[2])]
}

/// The heatmap as a PNG, one pixel per cell (x left to right, y bottom to top), missing cells
/// transparent.
fn heat_png(heat: &Heat) -> Result<Vec<u8>, CliError> {
    let (w, h) = (heat.x.len(), heat.y.len());
    let (floor, top) = heat_range(heat);
    let mut pixels = Vec::with_capacity(w * h * 4);
    for k in (0..h).rev() {
        for j in 0..w {
            let v = heat.z_db.get(j).and_then(|col| col.get(k)).copied().unwrap_or(f64::NAN);
            if v.is_finite() {
                pixels.extend(ramp((v - floor) / (top - floor)));
                pixels.push(255);
            } else {
                pixels.extend([0, 0, 0, 0]);
            }
        }
    }
    let mut png = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png, w as u32, h as u32);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::High);
        let mut writer = encoder.write_header().map_err(figure_error)?;
        writer.write_image_data(&pixels).map_err(figure_error)?;
    }
    Ok(png)
}

/// Where a heatmap line leaves the plot: (px point, true if through the top edge).
fn exit_point(points: &[(f64, f64)], xs: &Scale, ys: &Scale, plot: &Rect) -> Option<((f64, f64), bool)> {
    let px: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (xs.at(x), ys.at(y))).collect();
    let inside = |p: (f64, f64)| p.1 >= plot.y - 1e-6 && p.0 <= plot.x + plot.w + 1e-6;
    let mut last = None;
    for w in px.windows(2) {
        let (a, b) = (w[0], w[1]);
        if inside(a) && !inside(b) {
            if b.1 < plot.y {
                let u = (plot.y - a.1) / (b.1 - a.1);
                return Some(((a.0 + u * (b.0 - a.0), plot.y), true));
            }
            return Some(((plot.x + plot.w, a.1 + (b.1 - a.1) * (plot.x + plot.w - a.0) / (b.0 - a.0)), false));
        }
        if inside(b) {
            last = Some(b);
        }
    }
    let last = last.or_else(|| px.first().copied().filter(|p| inside(*p)))?;
    if last.1 > plot.y + plot.h + 1e-6 {
        return None;
    }
    let top = (last.1 - plot.y).abs() < 1.0;
    Some((last, top))
}

/// Draws the figure and returns the SVG document.
pub fn render(figure: &Figure) -> Result<String, CliError> {
    let panels = &figure.panels;
    let columns = figure.columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let width = PANEL_W * columns as f64;
    let mut c = Canvas::new();

    // One legend for the figure when every panel has the same entries.
    let entries: Vec<Vec<Series>> = panels.iter().map(legend_entries).collect();
    let same = |a: &[Series], b: &[Series]| {
        a.len() == b.len()
            && a.iter().zip(b).all(|(p, q)| p.name == q.name && p.color == q.color && p.dashed == q.dashed)
    };
    let shared = panels.len() > 1 && !entries[0].is_empty() && entries.iter().all(|e| same(e, &entries[0]));
    let mut y = GAP;
    if shared {
        y += draw_legend(&mut c, &entries[0], 2.0 * GAP, y + ASCENT_EM * LABEL_PX, width - 4.0 * GAP) + GAP;
    }

    // Per panel: its fixed layout; per grid row the largest top and bottom margins, per grid
    // column the largest left margin, so that the plots of a row and of a column line up.
    let layouts: Vec<Layout> = panels.iter().map(layout).collect();
    let cell_left = |i: usize| (i % columns) as f64 * PANEL_W;
    let mut lefts = vec![0.0_f64; columns];
    let mut rights = vec![0.0_f64; columns];
    for (i, l) in layouts.iter().enumerate() {
        lefts[i % columns] = lefts[i % columns].max(l.left);
        rights[i % columns] = rights[i % columns].max(l.right);
    }
    for row in 0..rows {
        let members: Vec<usize> = (row * columns..((row + 1) * columns).min(panels.len())).collect();
        let plots: Vec<Rect> = members
            .iter()
            .map(|&i| {
                let col = i % columns;
                Rect { x: col as f64 * PANEL_W + lefts[col], y: 0.0, w: PANEL_W - lefts[col] - rights[col], h: PLOT_H }
            })
            .collect();
        let tops: Vec<f64> = members
            .iter()
            .zip(&plots)
            .map(|(&i, p)| top_margin(&panels[i], &layouts[i], p, cell_left(i), !shared))
            .collect();
        let bottoms: Vec<f64> = members.iter().zip(&plots).map(|(&i, p)| bottom_margin(&panels[i], p)).collect();
        let top = tops.iter().copied().fold(0.0, f64::max);
        let bottom = bottoms.iter().copied().fold(0.0, f64::max);
        for (&i, plot) in members.iter().zip(&plots) {
            let plot = Rect { y: y + top, ..*plot };
            draw_panel(&mut c, &panels[i], &layouts[i], &plot, (cell_left(i), y), !shared)?;
        }
        y += top + PLOT_H + bottom;
    }

    // The caption.
    y += GAP;
    let mut caption_lines = Vec::new();
    for line in &figure.caption {
        caption_lines.extend(wrap(line, width - 4.0 * GAP, CAPTION_PX));
    }
    for line in &caption_lines {
        y += CAPTION_PX * 1.35;
        c.text("caption", 2.0 * GAP, y, CAPTION_PX, Anchor::Start, "#444444", line, false);
    }
    let height = (y + DESCENT_EM * CAPTION_PX + 2.0 * GAP).ceil();

    let mut svg = String::new();
    let _ = writeln!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" font-family=\"DejaVu Sans, Verdana, sans-serif\">"
    );
    let _ = writeln!(svg, "<defs>\n{}</defs>", c.defs);
    let _ = writeln!(svg, "<rect x=\"0\" y=\"0\" width=\"{width}\" height=\"{height}\" fill=\"#ffffff\"/>");
    svg.push_str(&c.body);
    svg.push_str("</svg>\n");
    Ok(svg)
}

fn layout(panel: &Panel) -> Layout {
    let (lo, hi) = y_range(panel);
    let heat = panel.heat.is_some();
    let line_gap = LABEL_PX * 2.2;
    let t = if panel.y.log {
        let (labelled, _) = log_ticks(lo, hi, PLOT_H, line_gap);
        LinearTicks { lo, hi, step: 1.0, values: labelled }
    } else {
        linear_ticks(lo, hi, PLOT_H, !heat, |_| line_gap)
    };
    let (y_lo, y_hi) = if panel.y.zero && !heat { (t.lo.min(0.0), t.hi) } else { (t.lo, t.hi) };
    let y_decimals = if panel.y.log { 0 } else { decimals_of(t.step) };
    let label = |v: f64| if panel.y.log { log_label(v) } else { format_number(v, Some(y_decimals)) };
    let y_tick_w = t.values.iter().map(|&v| text_width_px(&label(v), LABEL_PX)).fold(0.0, f64::max);
    let y_title = wrap(&panel.y.title, PLOT_H, AXIS_PX);
    let left = GAP + y_title.len() as f64 * AXIS_PX * 1.25 + GAP + y_tick_w + GAP + TICK;
    let right = match &panel.heat {
        Some(h) => {
            let lane = right_lane_w(panel, h);
            let (floor, top) = heat_range(h);
            let ticks = linear_ticks(floor, top, PLOT_H, false, |_| line_gap);
            let tick_w = ticks
                .values
                .iter()
                .map(|&v| text_width_px(&format_number(v, Some(decimals_of(ticks.step))), LABEL_PX))
                .fold(0.0, f64::max);
            GAP + 8.0 + lane + 2.0 * GAP + BAR_W + TICK + GAP + tick_w + GAP + AXIS_PX * 1.25 + GAP
        }
        None => 3.0 * GAP + 24.0,
    };
    Layout { y_lo, y_hi, y_ticks: t.values, y_decimals, y_title, y_tick_w, right, left }
}

/// The lane labels of a panel (vertical guides and marks), in px, with the plot at `plot`.
fn lane_labels(panel: &Panel, layout: &Layout, plot: &Rect) -> Vec<LaneLabel> {
    let (xs, ys) = scales(panel, layout, plot);
    let mut labels: Vec<LaneLabel> = panel
        .guides
        .iter()
        .filter(|g| g.vertical && (!panel.x.log || g.at > 0.0))
        .map(|g| LaneLabel { x: xs.at(g.at), text: g.label.clone(), color: "#444444".into(), to_y: None })
        .collect();
    labels.extend(panel.marks.iter().map(|m| LaneLabel {
        x: xs.at(m.x),
        text: m.label.clone(),
        color: PALETTE[m.color % PALETTE.len()].into(),
        to_y: Some(m.y.map_or(plot.y, |v| ys.at(v))),
    }));
    if panel.heat.is_some() {
        for (k, s) in panel.series.iter().enumerate() {
            if let Some(((x, _), true)) = exit_point(&s.points, &xs, &ys, plot) {
                labels.push(LaneLabel { x, text: s.name.clone(), color: overlay_text(k), to_y: None });
            }
        }
    }
    labels
}

/// Width of the labels right of a heatmap (px): those of its lines that stay below its top
/// edge, and so leave through the right edge.
fn right_lane_w(panel: &Panel, heat: &Heat) -> f64 {
    let top = edges(&heat.y).last().copied().unwrap_or(0.0);
    panel
        .series
        .iter()
        .filter(|s| s.points.iter().all(|p| p.1 <= top))
        .map(|s| text_width_px(&s.name, LABEL_PX))
        .fold(0.0, f64::max)
}

/// The text colour of heatmap line k's label (on white): its line colour, darkened where light.
fn overlay_text(k: usize) -> String {
    ["#000000", "#008b8b", "#b000b0", "#c86400", "#d00000", "#008000", "#8b8b00", "#606060"][k % OVERLAY.len()].into()
}

fn scales(panel: &Panel, layout: &Layout, plot: &Rect) -> (Scale, Scale) {
    let (x_lo, x_hi) = x_range(panel);
    let (x_lo, x_hi) = if x_hi > x_lo { (x_lo, x_hi) } else { (x_lo - 1.0, x_hi + 1.0) };
    (
        Scale { lo: x_lo, hi: x_hi, log: panel.x.log, px0: plot.x, px1: plot.x + plot.w },
        Scale { lo: layout.y_lo, hi: layout.y_hi, log: panel.y.log, px0: plot.y + plot.h, px1: plot.y },
    )
}

/// Height above the plot: title lines, a panel legend, lane rows.
fn top_margin(panel: &Panel, layout: &Layout, plot: &Rect, cell_l: f64, own_legend: bool) -> f64 {
    let title_lines = wrap(&panel.title, PANEL_W - 4.0 * GAP, TITLE_PX).len() as f64;
    let mut h = GAP + title_lines * TITLE_PX * 1.3;
    let entries = legend_entries(panel);
    if own_legend && !entries.is_empty() {
        h += legend_rows(&entries, PANEL_W - 4.0 * GAP).len() as f64 * LABEL_PX * 1.4;
    }
    let labels = lane_labels(panel, layout, plot);
    let rows = lane_rows(&labels, cell_l + GAP, cell_l + PANEL_W - GAP).iter().map(|r| r.0 + 1).max().unwrap_or(0);
    h + rows as f64 * LABEL_PX * 1.3 + 2.0 * GAP
}

/// Height below the plot: x tick labels (or wrapped category names) and the x title.
fn bottom_margin(panel: &Panel, plot: &Rect) -> f64 {
    let tick_lines = match &panel.bars {
        Some(bars) => {
            let slot = plot.w / bars.categories.len().max(1) as f64;
            bars.categories.iter().map(|c| wrap(c, slot - GAP, LABEL_PX).len()).max().unwrap_or(1) as f64
        }
        None => 1.0,
    };
    let title_lines = wrap(&panel.x.title, plot.w, AXIS_PX).len() as f64;
    TICK + GAP + tick_lines * LABEL_PX * 1.25 + GAP + title_lines * AXIS_PX * 1.25 + 2.0 * GAP
}

fn draw_panel(
    c: &mut Canvas,
    panel: &Panel,
    layout: &Layout,
    plot: &Rect,
    (cell_l, cell_top): (f64, f64),
    own_legend: bool,
) -> Result<(), CliError> {
    let (cell_lo, cell_hi) = (cell_l + GAP, cell_l + PANEL_W - GAP);
    let (xs, ys) = scales(panel, layout, plot);

    // Title and the panel's own legend.
    let mut y = cell_top + GAP;
    for line in wrap(&panel.title, PANEL_W - 4.0 * GAP, TITLE_PX) {
        y += TITLE_PX * 1.3;
        c.text(
            "title",
            cell_l + PANEL_W / 2.0,
            y - DESCENT_EM * TITLE_PX,
            TITLE_PX,
            Anchor::Middle,
            "#000000",
            &line,
            false,
        );
    }
    let entries = legend_entries(panel);
    if own_legend && !entries.is_empty() {
        draw_legend(c, &entries, cell_l + 2.0 * GAP, y + LABEL_PX * 1.2, PANEL_W - 4.0 * GAP);
    }

    // The plot frame, grid and ticks.
    if panel.heat.is_none() {
        c.rect("plot", plot.x, plot.y, plot.w, plot.h, "fill=\"#ffffff\" stroke=\"none\"");
    }
    for &v in &layout.y_ticks {
        let py = ys.at(v);
        if panel.heat.is_none() {
            c.line("grid", (plot.x, py), (plot.x + plot.w, py), "#e0e0e0", 1.0, "");
        }
        c.line("tick-mark", (plot.x - TICK, py), (plot.x, py), "#000000", 1.0, "");
        let text = if panel.y.log { log_label(v) } else { format_number(v, Some(layout.y_decimals)) };
        c.text("tick", plot.x - TICK - GAP, py + 0.35 * LABEL_PX, LABEL_PX, Anchor::End, "#000000", &text, false);
    }
    let x_label_y = plot.y + plot.h + TICK + GAP + ASCENT_EM * LABEL_PX;
    let mut tick_lines = 1.0;
    if let Some(bars) = &panel.bars {
        let slot = plot.w / bars.categories.len().max(1) as f64;
        for (k, name) in bars.categories.iter().enumerate() {
            let lines = wrap(name, slot - GAP, LABEL_PX);
            tick_lines = f64::max(tick_lines, lines.len() as f64);
            for (n, line) in lines.iter().enumerate() {
                let x = plot.x + (k as f64 + 0.5) * slot;
                c.text(
                    "category",
                    x,
                    x_label_y + n as f64 * LABEL_PX * 1.25,
                    LABEL_PX,
                    Anchor::Middle,
                    "#000000",
                    line,
                    false,
                );
            }
        }
    } else {
        let (x_lo, x_hi) = (xs.lo, xs.hi);
        if panel.x.log {
            let min_gap = [0.5, 5.0, 50.0, 500.0, 5000.0]
                .iter()
                .map(|&v| text_width_px(&log_label(v), LABEL_PX))
                .fold(0.0, f64::max)
                + 3.0 * GAP;
            let (labelled, minor) = log_ticks(x_lo, x_hi, plot.w, min_gap);
            for v in minor {
                let px = xs.at(v);
                c.line("grid-minor", (px, plot.y), (px, plot.y + plot.h), "#f0f0f0", 1.0, "");
                c.line("tick-mark", (px, plot.y + plot.h), (px, plot.y + plot.h + TICK / 2.0), "#000000", 1.0, "");
            }
            for v in labelled {
                let px = xs.at(v);
                c.line("grid", (px, plot.y), (px, plot.y + plot.h), "#e0e0e0", 1.0, "");
                c.line("tick-mark", (px, plot.y + plot.h), (px, plot.y + plot.h + TICK), "#000000", 1.0, "");
                c.text("tick", px, x_label_y, LABEL_PX, Anchor::Middle, "#000000", &log_label(v), false);
            }
        } else {
            let label_w = |step: f64| {
                let d = decimals_of(step);
                [x_lo, x_hi]
                    .iter()
                    .map(|&v| text_width_px(&format_number((v / step).round() * step, Some(d)), LABEL_PX))
                    .fold(0.0, f64::max)
                    + 3.0 * GAP
            };
            let t = linear_ticks(x_lo, x_hi, plot.w, false, label_w);
            let d = decimals_of(t.step);
            for v in t.values {
                let px = xs.at(v);
                if panel.heat.is_none() {
                    c.line("grid", (px, plot.y), (px, plot.y + plot.h), "#e0e0e0", 1.0, "");
                }
                c.line("tick-mark", (px, plot.y + plot.h), (px, plot.y + plot.h + TICK), "#000000", 1.0, "");
                c.text("tick", px, x_label_y, LABEL_PX, Anchor::Middle, "#000000", &format_number(v, Some(d)), false);
            }
        }
    }

    // Axis titles.
    let mut ty = x_label_y + (tick_lines - 1.0) * LABEL_PX * 1.25 + DESCENT_EM * LABEL_PX + GAP;
    for line in wrap(&panel.x.title, plot.w, AXIS_PX) {
        ty += AXIS_PX * 1.25;
        c.text(
            "axis-title",
            plot.x + plot.w / 2.0,
            ty - DESCENT_EM * AXIS_PX,
            AXIS_PX,
            Anchor::Middle,
            "#000000",
            &line,
            false,
        );
    }
    let n = layout.y_title.len() as f64;
    for (k, line) in layout.y_title.iter().enumerate() {
        let x =
            plot.x - TICK - GAP - layout.y_tick_w - GAP - (n - 1.0 - k as f64) * AXIS_PX * 1.25 - DESCENT_EM * AXIS_PX;
        c.text("axis-title", x, plot.y + plot.h / 2.0, AXIS_PX, Anchor::Middle, "#000000", line, true);
    }

    // Data, clipped to the plot.
    let clip = c.clip(plot);
    let _ = writeln!(c.body, "<g clip-path=\"url(#{clip})\">");
    if let Some(heat) = &panel.heat {
        let png = heat_png(heat)?;
        let (xe, ye) = (edges(&heat.x), edges(&heat.y));
        let (x0, x1, y0, y1) = (xs.at(xe[0]), xs.at(xe[xe.len() - 1]), ys.at(ye[ye.len() - 1]), ys.at(ye[0]));
        let _ = writeln!(
            c.body,
            "<image class=\"heatmap\" x=\"{x0:.1}\" y=\"{y0:.1}\" width=\"{:.1}\" height=\"{:.1}\" preserveAspectRatio=\"none\" image-rendering=\"optimizeSpeed\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{}\"/>",
            x1 - x0,
            y1 - y0,
            base64::engine::general_purpose::STANDARD.encode(png)
        );
    }
    for g in &panel.guides {
        if g.vertical {
            let px = xs.at(g.at);
            c.line("guide", (px, plot.y), (px, plot.y + plot.h), "#555555", 1.0, " stroke-dasharray=\"2 3\"");
        } else {
            let py = ys.at(g.at);
            c.line("guide", (plot.x, py), (plot.x + plot.w, py), "#555555", 1.5, " stroke-dasharray=\"5 3\"");
        }
    }
    if let Some(bars) = &panel.bars {
        let slot = plot.w / bars.categories.len().max(1) as f64;
        let m = bars.members.len().max(1) as f64;
        let bar_w = 0.7 * slot / m;
        for (i, member) in bars.members.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            for (k, &v) in member.values.iter().enumerate() {
                if !v.is_finite() {
                    continue;
                }
                let x = plot.x + k as f64 * slot + 0.15 * slot + i as f64 * bar_w;
                let (top, zero) = (ys.at(v.max(0.0)), ys.at(0.0));
                c.rect("bar", x, top, bar_w * 0.92, zero - top, &format!("fill=\"{color}\""));
                if let Some((lo, hi)) = member.spread.as_ref().and_then(|s| s.get(k)).copied() {
                    let xm = x + bar_w * 0.46;
                    let (a, b) = (ys.at(lo), ys.at(hi));
                    c.line("whisker", (xm, a), (xm, b), "#000000", 1.2, "");
                    for e in [a, b] {
                        c.line("whisker", (xm - bar_w * 0.2, e), (xm + bar_w * 0.2, e), "#000000", 1.2, "");
                    }
                }
            }
        }
    }
    for (k, s) in panel.series.iter().enumerate() {
        if s.points.is_empty() {
            continue;
        }
        let (color, dash) = if panel.heat.is_some() {
            // A line that lies on an earlier one (e.g. 6p× on the slot order) is dashed, so both show.
            let on_earlier = panel.series[..k].iter().any(|e| {
                e.points.len() == s.points.len()
                    && e.points.iter().zip(&s.points).all(|(a, b)| (a.1 - b.1).abs() <= 1e-9 * a.1.abs().max(1.0))
            });
            (OVERLAY[k % OVERLAY.len()], if on_earlier || s.dashed { " stroke-dasharray=\"6 6\"" } else { "" })
        } else {
            (PALETTE[s.color % PALETTE.len()], if s.dashed { " stroke-dasharray=\"5 3\"" } else { "" })
        };
        let mut points = String::new();
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() && (!panel.x.log || x > 0.0) {
                let _ = write!(points, "{:.1},{:.1} ", xs.at(x), ys.at(y));
            }
        }
        let _ = writeln!(
            c.body,
            "<polyline class=\"series\" fill=\"none\" stroke=\"{color}\" stroke-width=\"2\" stroke-linejoin=\"round\"{dash} points=\"{}\"/>",
            points.trim_end()
        );
    }
    let _ = writeln!(c.body, "</g>");
    if panel.heat.is_none() {
        c.rect("frame", plot.x, plot.y, plot.w, plot.h, "fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"");
    } else {
        c.rect("plot", plot.x, plot.y, plot.w, plot.h, "fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"");
    }

    // Lane labels above the plot, each with its leader.
    let labels = lane_labels(panel, layout, plot);
    let rows = lane_rows(&labels, cell_lo, cell_hi);
    let base_of = |row: usize| plot.y - 2.0 * GAP - row as f64 * LABEL_PX * 1.3 - DESCENT_EM * LABEL_PX;
    for (label, &(row, l)) in labels.iter().zip(&rows) {
        let base = base_of(row);
        c.text("lane", l, base, LABEL_PX, Anchor::Start, &label.color, &label.text, false);
        let x = label.x.clamp(plot.x, plot.x + plot.w);
        let from = base + DESCENT_EM * LABEL_PX;
        // Down to the plot, or to the nearest label below on the same leader (which goes on).
        let below = labels
            .iter()
            .zip(&rows)
            .filter(|(other, (r, ol))| *r < row && x >= *ol && x <= *ol + text_width_px(&other.text, LABEL_PX));
        let to_top = below.map(|(_, &(r, _))| base_of(r) - ASCENT_EM * LABEL_PX).fold(plot.y, f64::min);
        c.line("leader", (x, from), (x, to_top), &label.color, 0.8, "");
        if let Some(to) = label.to_y {
            c.line("leader", (x, plot.y), (x, to), &label.color, 0.8, " stroke-dasharray=\"1 2\"");
            let _ = writeln!(
                c.body,
                "<path class=\"marker\" d=\"M{:.1},{:.1} l-4,-7 h8 z\" fill=\"{}\"/>",
                x, to, label.color
            );
        }
    }

    // A heatmap's lines that leave through the right edge: labels to its right, pushed apart.
    if let Some(heat) = &panel.heat {
        let mut right: Vec<(f64, f64, usize)> = panel
            .series
            .iter()
            .enumerate()
            .filter_map(|(k, s)| match exit_point(&s.points, &xs, &ys, plot) {
                Some(((_, y), false)) => Some((y, y, k)),
                _ => None,
            })
            .collect();
        right.sort_by(|a, b| a.0.total_cmp(&b.0));
        let line_h = LABEL_PX * 1.3;
        let n = right.len();
        for i in 0..n {
            let min = if i == 0 { plot.y + 0.6 * LABEL_PX } else { right[i - 1].1 + line_h };
            right[i].1 = right[i].1.max(min);
        }
        let max_bottom = plot.y + plot.h - 0.6 * LABEL_PX;
        for i in (0..n).rev() {
            let max = if i + 1 == n { max_bottom } else { right[i + 1].1 - line_h };
            right[i].1 = right[i].1.min(max);
        }
        let x = plot.x + plot.w + GAP + 8.0;
        for (at, label_y, k) in right {
            let color = overlay_text(k);
            c.line("leader", (plot.x + plot.w, at), (x - 2.0, label_y), &color, 0.8, "");
            c.text("lane", x, label_y + 0.35 * LABEL_PX, LABEL_PX, Anchor::Start, &color, &panel.series[k].name, false);
        }

        // The colour bar: the ramp from the floor (bottom) to the top, ticks in dB, its unit.
        let lane = right_lane_w(panel, heat);
        let bx = x + lane + 2.0 * GAP;
        let (floor, top) = heat_range(heat);
        let id = format!("ramp{}", c.clip_count);
        let stops: String = RAMP
            .iter()
            .map(|(t, rgb)| {
                format!("<stop offset=\"{t}\" stop-color=\"#{:02x}{:02x}{:02x}\"/>", rgb[0], rgb[1], rgb[2])
            })
            .collect();
        let _ = writeln!(
            c.defs,
            "<linearGradient id=\"{id}\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">{stops}</linearGradient>"
        );
        c.rect(
            "colour-bar",
            bx,
            plot.y,
            BAR_W,
            plot.h,
            &format!("fill=\"url(#{id})\" stroke=\"#000000\" stroke-width=\"0.5\""),
        );
        let bar = Scale { lo: floor, hi: top, log: false, px0: plot.y + plot.h, px1: plot.y };
        let t = linear_ticks(floor, top, plot.h, false, |_| LABEL_PX * 2.2);
        let d = decimals_of(t.step);
        let mut tick_w: f64 = 0.0;
        for v in t.values {
            let py = bar.at(v);
            c.line("tick-mark", (bx + BAR_W, py), (bx + BAR_W + TICK, py), "#000000", 1.0, "");
            let text = format_number(v, Some(d));
            tick_w = tick_w.max(text_width_px(&text, LABEL_PX));
            c.text(
                "tick",
                bx + BAR_W + TICK + GAP,
                py + 0.35 * LABEL_PX,
                LABEL_PX,
                Anchor::Start,
                "#000000",
                &text,
                false,
            );
        }
        let tx = bx + BAR_W + TICK + GAP + tick_w + GAP + ASCENT_EM * AXIS_PX;
        c.text("axis-title", tx, plot.y + plot.h / 2.0, AXIS_PX, Anchor::Middle, "#000000", &heat.unit, true);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_printed_without_spurious_decimals() {
        let t = linear_ticks(100.0, 700.0, 440.0, false, |_| 40.0);
        assert_eq!(t.step, 100.0);
        let labels: Vec<String> = t.values.iter().map(|&v| format_number(v, Some(decimals_of(t.step)))).collect();
        assert_eq!(labels, ["100", "200", "300", "400", "500", "600", "700"]);
        let t = linear_ticks(0.213, 0.395, 250.0, true, |_| 24.0);
        assert_eq!((t.lo, t.hi, t.step), (0.2, 0.4, 0.02));
        assert_eq!(format_number(-0.0, Some(1)), "0.0");
        assert_eq!(format_number(-20.0, Some(0)), "−20");
        let (labelled, minor) = log_ticks(0.5, 100.0, 440.0, 30.0);
        assert_eq!(
            labelled.iter().map(|&v| log_label(v)).collect::<Vec<_>>(),
            ["0.5", "1", "2", "5", "10", "20", "50", "100"]
        );
        assert!(minor.contains(&3.0) && !minor.contains(&0.4));
    }

    #[test]
    fn long_words_wrap_after_ampersands() {
        let lines = wrap("share-link query: ?v=5&speed_rpm=700&damping_ns_per_m=3600&seed=7", 200.0, 11.0);
        assert!(lines.len() > 1 && lines.iter().all(|l| text_width_px(l, 11.0) <= 200.0), "{lines:?}");
        assert_eq!(lines.concat().replace(' ', ""), "share-linkquery:?v=5&speed_rpm=700&damping_ns_per_m=3600&seed=7");
    }

    #[test]
    fn the_heatmap_png_has_one_pixel_per_cell_in_the_ramps_colours() {
        let heat = Heat {
            x: vec![1.0, 2.0, 3.0],
            y: vec![0.0, 1.0],
            z_db: vec![vec![0.0, -60.0]; 3],
            span_db: 60.0,
            unit: String::new(),
        };
        let png = heat_png(&heat).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(png));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (3, 2));
        // Top row is y = 1 (−60 dB, the ramp's floor), bottom row y = 0 (0 dB, its top).
        assert_eq!(&buf[0..4], &[48, 18, 59, 255]);
        assert_eq!(&buf[12..16], &[253, 231, 37, 255]);
    }
}

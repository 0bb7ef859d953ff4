//! Study figures as SVG, drawn with `plotters` (SVG backend only: no bitmap, font or image
//! crates, so the figure code adds three small crates to the build and no system libraries).
//!
//! A figure is a grid of panels; each panel has titled axes with units, a set of line series
//! (each one polyline, drawn 2 px wide, so a figure's series can be counted in its SVG) and
//! optional labelled marks (e.g. the time a cell's rotor touched the stator).

use plotters::prelude::*;

use super::CliError;

/// One line of a panel: its legend name and its (x, y) points, in x order.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// A labelled marker at (x, y) in data coordinates.
#[derive(Debug, Clone)]
pub struct Mark {
    pub x: f64,
    pub y: f64,
    pub label: String,
}

/// A vertical or horizontal guide line with its label (e.g. a natural frequency).
#[derive(Debug, Clone)]
pub struct Guide {
    pub vertical: bool,
    pub at: f64,
    pub label: String,
}

/// One panel: title, axis labels (with units), series, marks and guides.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub marks: Vec<Mark>,
    pub guides: Vec<Guide>,
}

/// Colours of the series, in order (the Tableau 10 palette).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colours of the lines over a spectrogram, in order: light enough to read on its dark cells.
const OVERLAY: [RGBColor; 7] = [
    RGBColor(255, 255, 255),
    RGBColor(0, 255, 255),
    RGBColor(255, 0, 255),
    RGBColor(255, 140, 0),
    RGBColor(255, 0, 0),
    RGBColor(0, 230, 0),
    RGBColor(255, 255, 0),
];

/// Panel size in px: large enough for six panels of a sweep to read in a paper column.
const PANEL_PX: (u32, u32) = (520, 360);

fn figure_error(e: impl std::fmt::Display) -> CliError {
    CliError::Io(format!("--svg: the figure could not be drawn: {e}"))
}

/// Data range of the panel's points, marks and guides, padded 5 % each side (a flat range gets ±1).
fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0_f64.max(lo.abs() * 0.05) };
    (lo - pad)..(hi + pad)
}

/// Draws the panels in a grid of `columns` columns and returns the SVG document.
pub fn render(panels: &[Panel], columns: usize) -> Result<String, CliError> {
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let mut svg = String::new();
    {
        let size = (PANEL_PX.0 * columns as u32, PANEL_PX.1 * rows as u32);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(figure_error)?;
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_panel(panel, area)?;
        }
        root.present().map_err(figure_error)?;
    }
    Ok(svg)
}

fn draw_panel(panel: &Panel, area: &DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<(), CliError> {
    let xs = panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let xs = xs.chain(panel.marks.iter().map(|m| m.x)).chain(panel.guides.iter().filter(|g| g.vertical).map(|g| g.at));
    let ys = panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let ys = ys.chain(panel.marks.iter().map(|m| m.y)).chain(panel.guides.iter().filter(|g| !g.vertical).map(|g| g.at));
    let (x_range, y_range) = (range(xs), range(ys));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(x_range.clone(), y_range.clone())
        .map_err(figure_error)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_labels(6)
        .y_labels(6)
        .draw()
        .map_err(figure_error)?;
    for g in &panel.guides {
        let ends = if g.vertical {
            [(g.at, y_range.start), (g.at, y_range.end)]
        } else {
            [(x_range.start, g.at), (x_range.end, g.at)]
        };
        chart.draw_series(std::iter::once(PathElement::new(ends.to_vec(), BLACK.mix(0.4)))).map_err(figure_error)?;
        let at = if g.vertical { (g.at, y_range.end) } else { (x_range.start, g.at) };
        chart
            .draw_series(std::iter::once(Text::new(g.label.clone(), at, ("sans-serif", 11).into_font().color(&BLACK))))
            .map_err(figure_error)?;
    }
    for (k, s) in panel.series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))
            .map_err(figure_error)?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(1)));
    }
    for m in &panel.marks {
        chart.draw_series([Cross::new((m.x, m.y), 5, RED.stroke_width(1))]).map_err(figure_error)?;
        chart
            .draw_series(std::iter::once(Text::new(
                m.label.clone(),
                (m.x, m.y),
                ("sans-serif", 11).into_font().color(&RED),
            )))
            .map_err(figure_error)?;
    }
    if !panel.series.is_empty() {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 11))
            .draw()
            .map_err(figure_error)?;
    }
    Ok(())
}

/// A spectrogram panel: `z[j][k]` (dB) at x[j] (e.g. speed), y[k] (e.g. frequency), drawn as
/// coloured cells, with line series (orders, natural frequencies) over it.
#[derive(Debug, Clone, Default)]
pub struct Heatmap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<Vec<f64>>,
    pub lines: Vec<Series>,
}

/// Colour of t in [0, 1]: dark blue through teal to yellow (a perceptually ordered ramp).
fn ramp(t: f64) -> RGBColor {
    let stops = [(48.0, 18.0, 59.0), (33.0, 145.0, 140.0), (253.0, 231.0, 37.0)];
    let t = t.clamp(0.0, 1.0) * 2.0;
    let (a, b, u) = if t < 1.0 { (stops[0], stops[1], t) } else { (stops[1], stops[2], t - 1.0) };
    let mix = |p: f64, q: f64| (p + (q - p) * u).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Cell edges around centres `c` (midpoints; the ends extended by half a step).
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

/// Draws the spectrogram panels in a grid of `columns` columns; the colour spans each panel's
/// own finite dB range (its top 60 dB, so a deep floor does not wash out the orders).
pub fn render_heatmaps(panels: &[Heatmap], columns: usize) -> Result<String, CliError> {
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns).max(1);
    let mut svg = String::new();
    {
        let size = (PANEL_PX.0 * columns as u32, PANEL_PX.1 * rows as u32);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(figure_error)?;
        for (panel, area) in panels.iter().zip(root.split_evenly((rows, columns)).iter()) {
            let (xe, ye) = (edges(&panel.x), edges(&panel.y));
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(56)
                .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
                .map_err(figure_error)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .draw()
                .map_err(figure_error)?;
            let top = panel.z.iter().flatten().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
            let floor = top - 60.0;
            let cells = panel.z.iter().enumerate().flat_map(|(j, col)| {
                let (xe, ye) = (&xe, &ye);
                col.iter().enumerate().filter(|(_, v)| v.is_finite()).map(move |(k, v)| {
                    let color = ramp((v - floor) / (top - floor));
                    Rectangle::new([(xe[j], ye[k]), (xe[j + 1], ye[k + 1])], color.filled())
                })
            });
            chart.draw_series(cells).map_err(figure_error)?;
            for (k, s) in panel.lines.iter().enumerate() {
                let color = OVERLAY[k % OVERLAY.len()];
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))
                    .map_err(figure_error)?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(1)));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 10))
                .draw()
                .map_err(figure_error)?;
        }
        root.present().map_err(figure_error)?;
    }
    Ok(svg)
}

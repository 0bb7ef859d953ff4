//! The figure check: every figure the CLI writes (`--svg` of sweep, compare, transmissibility,
//! bench and campbell, with one seed and with several) read back as SVG and held to what a figure
//! on a slide needs:
//! - every text box lies inside the canvas, no two text boxes overlap, and no text lies inside a
//!   plot area (so no legend or label covers data);
//! - tick labels are round: on a linear axis equally spaced by 1, 2 or 5 × 10ᵏ, on a log axis
//!   each 1, 2 or 5 × 10ᵏ, and printed with the decimals the step needs and no more;
//! - a heatmap is one embedded PNG per panel (a Campbell SVG well under 1 MB), with a colour bar
//!   that has ticks and its unit; every order and mode line is labelled.
//!
//! Text boxes: a text's box is its advance width in DejaVu Sans (the face the figures name first;
//! widths from its `hmtx` table, `server/src/cli/text_metrics.rs`, included here by path) from
//! its x and text-anchor, and [baseline − ascent, baseline + descent] from its y and font-size;
//! `rotate(-90 x y)` turns the box about (x, y). The reference images in docs/figures/cli-*.png
//! are the same figures rasterised by Chromium, which lays them out in that face.

use std::collections::BTreeMap;

#[path = "../src/cli/text_metrics.rs"]
#[allow(dead_code)]
mod text_metrics;

use crate::common::study_cli;
use study_cli::{CONTACT_GRID, hddas, path, read, scratch};
use text_metrics::{ASCENT_EM, DESCENT_EM, text_width_px};

#[derive(Debug, Clone, Copy)]
struct Box2 {
    l: f64,
    t: f64,
    r: f64,
    b: f64,
}

impl Box2 {
    /// Overlap by more than a hundredth of a pixel (touching is not overlapping).
    fn overlaps(&self, o: &Box2) -> bool {
        const EPS: f64 = 0.01;
        self.l + EPS < o.r && o.l + EPS < self.r && self.t + EPS < o.b && o.t + EPS < self.b
    }
}

#[derive(Debug, Clone)]
struct Text {
    class: String,
    x: f64,
    y: f64,
    anchor: String,
    content: String,
    bbox: Box2,
}

struct Svg {
    width: f64,
    height: f64,
    texts: Vec<Text>,
    plots: Vec<Box2>,
}

fn num(node: roxmltree::Node, name: &str) -> f64 {
    node.attribute(name).unwrap_or_else(|| panic!("<{}> without {name}", node.tag_name().name())).parse().unwrap()
}

fn parse(svg: &str) -> Svg {
    let doc = roxmltree::Document::parse(svg).expect("the SVG is well-formed XML");
    let root = doc.root_element();
    let (width, height) = (num(root, "width"), num(root, "height"));
    let mut texts = Vec::new();
    let mut plots = Vec::new();
    for node in doc.descendants() {
        if node.has_tag_name("rect") && node.attribute("class") == Some("plot") {
            let (x, y) = (num(node, "x"), num(node, "y"));
            plots.push(Box2 { l: x, t: y, r: x + num(node, "width"), b: y + num(node, "height") });
        }
        if !node.has_tag_name("text") {
            continue;
        }
        let content: String = node.descendants().filter(|n| n.is_text()).filter_map(|n| n.text()).collect();
        let (x, y, size) = (num(node, "x"), num(node, "y"), num(node, "font-size"));
        let anchor = node.attribute("text-anchor").unwrap_or("start").to_string();
        let w = text_width_px(&content, size);
        let start = match anchor.as_str() {
            "middle" => -w / 2.0,
            "end" => -w,
            _ => 0.0,
        };
        let bbox = match node.attribute("transform") {
            None => Box2 { l: x + start, t: y - ASCENT_EM * size, r: x + start + w, b: y + DESCENT_EM * size },
            Some(t) => {
                let args: Vec<f64> = t
                    .strip_prefix("rotate(")
                    .and_then(|t| t.strip_suffix(')'))
                    .unwrap_or_else(|| panic!("a transform other than rotate: {t}"))
                    .split([' ', ','])
                    .filter(|s| !s.is_empty())
                    .map(|s| s.parse().unwrap())
                    .collect();
                assert_eq!(args, [-90.0, x, y], "texts turn by −90° about their own anchor");
                // (x + dx, y + dy) goes to (x + dy, y − dx).
                Box2 { l: x - ASCENT_EM * size, t: y - start - w, r: x + DESCENT_EM * size, b: y - start }
            }
        };
        let class = node.attribute("class").unwrap_or("").to_string();
        texts.push(Text { class, x, y, anchor, content, bbox });
    }
    Svg { width, height, texts, plots }
}

/// The number a tick label shows (a true minus sign allowed) and its decimals.
fn tick_value(label: &str) -> (f64, usize) {
    let text = label.replace('−', "-");
    let value = text.parse().unwrap_or_else(|_| panic!("tick label {label:?} is not a number"));
    (value, text.split_once('.').map_or(0, |(_, d)| d.len()))
}

/// The decimals a value 1, 2 or 5 × 10ᵏ needs, if it is one.
fn one_two_five(v: f64) -> Option<usize> {
    let k = v.abs().log10().floor();
    let m = v.abs() / 10f64.powf(k);
    [1.0, 2.0, 5.0, 10.0].iter().any(|c| (m - c).abs() < 1e-6).then(|| if k < 0.0 { (-k) as usize } else { 0 })
}

/// Everything wrong with a figure, in words (empty: it passes the check).
fn figure_faults(svg: &str) -> Vec<String> {
    let fig = parse(svg);
    let mut faults = Vec::new();
    let canvas = Box2 { l: 0.0, t: 0.0, r: fig.width, b: fig.height };
    for t in &fig.texts {
        let b = t.bbox;
        if b.l < canvas.l || b.t < canvas.t || b.r > canvas.r || b.b > canvas.b {
            faults.push(format!("{:?} ({b:?}) leaves the {}×{} canvas", t.content, fig.width, fig.height));
        }
        for p in &fig.plots {
            if b.overlaps(p) {
                faults.push(format!("{:?} ({b:?}) lies over the plot area {p:?}", t.content));
            }
        }
    }
    for (i, a) in fig.texts.iter().enumerate() {
        for b in &fig.texts[i + 1..] {
            if a.bbox.overlaps(&b.bbox) {
                faults.push(format!("{:?} {:?} overlaps {:?} {:?}", a.content, a.bbox, b.content, b.bbox));
            }
        }
    }
    // Ticks grouped by axis: an x axis's labels share their baseline, a y axis's (or a colour
    // bar's) their anchor x; each axis belongs to the plot nearest its labels.
    let nearest_plot = |t: &Text| {
        let distance = |p: &Box2| {
            let dx = (p.l - t.x).max(t.x - p.r).max(0.0);
            let dy = (p.t - t.y).max(t.y - p.b).max(0.0);
            dx.hypot(dy)
        };
        (0..fig.plots.len()).min_by(|&a, &b| distance(&fig.plots[a]).total_cmp(&distance(&fig.plots[b]))).unwrap_or(0)
    };
    let mut axes: BTreeMap<(usize, String, i64), Vec<&Text>> = BTreeMap::new();
    for t in fig.texts.iter().filter(|t| t.class == "tick") {
        let at = if t.anchor == "middle" { t.y } else { t.x };
        axes.entry((nearest_plot(t), t.anchor.clone(), (at * 10.0).round() as i64)).or_default().push(t);
    }
    if axes.is_empty() {
        faults.push("no tick labels".into());
    }
    for ticks in axes.values() {
        let values: Vec<(f64, usize)> = ticks.iter().map(|t| tick_value(&t.content)).collect();
        let names: Vec<&str> = ticks.iter().map(|t| t.content.as_str()).collect();
        if values.len() < 2 {
            faults.push(format!("an axis with fewer than two tick labels: {names:?}"));
            continue;
        }
        let mut sorted: Vec<f64> = values.iter().map(|v| v.0).collect();
        sorted.sort_by(f64::total_cmp);
        let steps: Vec<f64> = sorted.windows(2).map(|w| w[1] - w[0]).collect();
        let linear = steps.iter().all(|s| (s - steps[0]).abs() <= 1e-6 * steps[0].abs());
        if linear {
            let step = steps[0];
            match one_two_five(step) {
                None => faults.push(format!("tick step {step} is not 1, 2 or 5 × 10ᵏ: {names:?}")),
                Some(d) => {
                    for (&(v, dec), name) in values.iter().zip(&names) {
                        if ((v / step).round() * step - v).abs() > 1e-6 * step {
                            faults.push(format!("tick {name} is not a multiple of the step {step}"));
                        }
                        if dec != d {
                            faults.push(format!("tick {name} has {dec} decimals, its step {step} needs {d}"));
                        }
                    }
                }
            }
        } else {
            for (&(v, dec), name) in values.iter().zip(&names) {
                match one_two_five(v) {
                    Some(d) if d == dec => {}
                    Some(d) => faults.push(format!("log tick {name} has {dec} decimals, it needs {d}")),
                    None => faults.push(format!("log tick {name} is not 1, 2 or 5 × 10ᵏ: {names:?}")),
                }
            }
        }
    }
    faults
}

fn assert_figure_ok(name: &str, svg: &str) {
    let faults = figure_faults(svg);
    assert!(faults.is_empty(), "{name}: {} faults:\n{}", faults.len(), faults.join("\n"));
}

/// The texts of a figure whose content starts with `prefix`.
fn texts_with<'a>(fig: &'a Svg, prefix: &str) -> Vec<&'a Text> {
    fig.texts.iter().filter(|t| t.content.starts_with(prefix)).collect()
}

/// Runs `hddas ARGS… --svg DIR/NAME.svg` and returns the SVG.
fn figure(dir: &std::path::Path, name: &str, args: &[&str]) -> String {
    let file = path(dir, &format!("{name}.svg"));
    let mut all = args.to_vec();
    all.extend(["--svg", &file]);
    let (code, _, err) = hddas(&all);
    assert_eq!(code, 0, "{name}: {err}");
    read(&file)
}

#[test]
fn the_check_finds_overlaps_texts_off_the_canvas_and_unround_ticks() {
    // A deliberately broken layout: two labels on top of each other, one past the right edge,
    // one over the plot, and ticks at 0, 0.3, 0.6 printed as "0.30".
    let broken = r##"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100">
<rect class="plot" x="50" y="20" width="100" height="50"/>
<text class="lane" x="10" y="12" font-size="11">contact 1.2 s</text>
<text class="lane" x="20" y="14" font-size="11">contact 2.4 s</text>
<text class="legend" x="190" y="95" font-size="11">c = 1200</text>
<text class="legend" x="60" y="40" font-size="11">i_a</text>
<text class="tick" x="45" y="70" font-size="11" text-anchor="end">0.00</text>
<text class="tick" x="45" y="45" font-size="11" text-anchor="end">0.30</text>
<text class="tick" x="45" y="20" font-size="11" text-anchor="end">0.60</text>
</svg>"##;
    let faults = figure_faults(broken);
    let has = |words: &str| faults.iter().any(|f| f.contains(words));
    assert!(has("\"contact 1.2 s\"") && has("overlaps"), "{faults:?}");
    assert!(has("leaves the 200×100 canvas"), "{faults:?}");
    assert!(has("lies over the plot area"), "{faults:?}");
    assert!(has("tick step"), "{faults:?}");
    // The 1-2-5 steps and their decimals.
    assert_eq!(one_two_five(0.05), Some(2));
    assert_eq!(one_two_five(200.0), Some(0));
    assert_eq!(one_two_five(0.3), None);
    let fine = figure_faults(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100">
<text class="tick" x="40" y="90" font-size="11" text-anchor="middle">100</text>
<text class="tick" x="100" y="90" font-size="11" text-anchor="middle">200</text>
<text class="tick" x="160" y="90" font-size="11" text-anchor="middle">300</text>
</svg>"##,
    );
    assert!(fine.is_empty(), "{fine:?}");
    let decimals = figure_faults(
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100">
<text class="tick" x="40" y="90" font-size="11" text-anchor="middle">200.0</text>
<text class="tick" x="100" y="90" font-size="11" text-anchor="middle">400.0</text>
</svg>"##,
    );
    assert!(decimals.iter().any(|f| f.contains("has 1 decimals, its step 200 needs 0")), "{decimals:?}");
}

#[test]
fn sweep_figures_pass_the_figure_check() {
    let dir = scratch("figures", "sweep");
    // Contact cells (rough road, e₀ = 0.5 mm) put stacked labels in the lanes.
    let contact = figure(&dir, "contact", &[&["sweep"][..], &CONTACT_GRID[..]].concat());
    assert_figure_ok("sweep with contact", &contact);
    let fig = parse(&contact);
    assert!(texts_with(&fig, "contact ").len() >= 6, "contact cells marked in every panel");
    // The Run view's units: lengths in mm, with the unit in the axis title.
    assert!(texts_with(&fig, "Eccentricity RMS (mm)").len() == 1, "{:?}", texts_with(&fig, "Eccentricity"));
    assert!(texts_with(&fig, "Suspension deflection RMS (mm)").len() == 1);
    // The caption names the study, grid, road, seed, model and version, and the link query.
    for words in
        ["hddas sweep: speed 100, 200, 1000 rpm × damping 1200, 3600 N·s/m", "road class C, seed 1", "model hdd-as"]
    {
        assert!(fig.texts.iter().any(|t| t.class == "caption" && t.content.contains(words)), "caption: {words}");
    }
    assert!(fig.texts.iter().any(|t| t.class == "caption" && t.content.starts_with("share-link query:")));
    assert!(fig.texts.iter().any(|t| t.class == "caption" && t.content.contains("?v=")));

    let seeds = figure(
        &dir,
        "seeds",
        &[
            "sweep",
            "--speeds-rpm",
            "200,400",
            "--dampings-ns-per-m",
            "1200,3600",
            "--seeds",
            "1,2",
            "--duration-s",
            "2",
            "--transient-s",
            "1",
        ],
    );
    assert_figure_ok("sweep with seeds", &seeds);
}

#[test]
fn compare_figures_are_grouped_bars_from_zero_inside_the_axes() {
    let dir = scratch("figures", "compare");
    for (name, args) in [
        ("one seed", vec!["compare", "--duration-s", "3"]),
        ("seeds", vec!["compare", "--duration-s", "3", "--transient-s", "1", "--seeds", "1,2"]),
    ] {
        let svg = figure(&dir, name, &args);
        assert_figure_ok(name, &svg);
        let fig = parse(&svg);
        let plot = fig.plots[0];
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let bars: Vec<Box2> = doc
            .descendants()
            .filter(|n| n.has_tag_name("rect") && n.attribute("class") == Some("bar"))
            .map(|n| {
                let (x, y) = (num(n, "x"), num(n, "y"));
                Box2 { l: x, t: y, r: x + num(n, "width"), b: y + num(n, "height") }
            })
            .collect();
        assert_eq!(bars.len(), 6 * 2, "{name}: six indices × two models");
        for b in &bars {
            assert!(
                b.l >= plot.l && b.r <= plot.r && b.t >= plot.t && b.b <= plot.b + 0.1,
                "{name}: {b:?} in {plot:?}"
            );
        }
        // The y axis starts at 0: its lowest tick is "0", at the bottom of the plot.
        let lowest = fig.texts.iter().filter(|t| t.class == "tick").max_by(|a, b| a.y.total_cmp(&b.y)).unwrap();
        assert!(
            tick_value(&lowest.content).0 == 0.0 && (lowest.bbox.t + lowest.bbox.b) / 2.0 > plot.b - 6.0,
            "{lowest:?}"
        );
        // Each index's full name under its group (wrapped, not cut).
        let categories: String =
            fig.texts.iter().filter(|t| t.class == "category").map(|t| t.content.clone() + " ").collect();
        for label in ["Suspension deflection RMS", "Tyre dynamic load RMS", "Load torque std. dev."] {
            assert!(categories.contains(label), "{name}: {label} in {categories}");
        }
    }
}

#[test]
fn transmissibility_figures_name_input_output_and_reference_on_a_log_axis() {
    let dir = scratch("figures", "transmissibility");
    let short = ["--duration-s", "6", "--segment-s", "2"];
    let road = figure(&dir, "road", &[&["transmissibility"][..], &short].concat());
    let ump = figure(&dir, "ump", &[&["transmissibility", "--input", "ump"][..], &short].concat());
    let seeds = figure(
        &dir,
        "seeds",
        &["transmissibility", "--duration-s", "4", "--transient-s", "1", "--segment-s", "1", "--seeds", "1,2"],
    );
    for (name, svg) in [("road", &road), ("ump", &ump), ("seeds", &seeds)] {
        assert_figure_ok(name, svg);
        // A log frequency axis in Hz: 1, 10 and 100 among its labelled ticks, no "log₁₀".
        let fig = parse(svg);
        for v in ["1", "10", "100"] {
            assert!(fig.texts.iter().any(|t| t.class == "tick" && t.content == v), "{name}: tick {v}");
        }
        assert!(!svg.contains("log₁₀ frequency") && svg.contains("frequency (Hz)"));
    }
    let (road, ump) = (parse(&road), parse(&ump));
    assert_eq!(texts_with(&road, "Suspension deflection per road height q").len(), 1);
    assert_eq!(texts_with(&ump, "Suspension deflection per vertical UMP F_y").len(), 1);
    assert_eq!(texts_with(&road, "|H| (dB re 1 m/m)").len(), 2, "deflection and eccentricity per m of road");
    assert_eq!(texts_with(&road, "|H| (dB re 1 (m/s²)/m)").len(), 1);
    assert_eq!(texts_with(&ump, "|H| (dB re 1 N/N)").len(), 1, "tyre load per N of UMP");
    assert!(road.texts.iter().any(|t| t.content.contains("input road height q (m)")));
}

#[test]
fn bench_figures_pass_the_figure_check_with_every_mode_labelled() {
    let dir = scratch("figures", "bench");
    let one = figure(&dir, "one", &["bench", "--duration-s", "10"]);
    let seeds = figure(&dir, "seeds", &["bench", "--duration-s", "4", "--transient-s", "1", "--seeds", "1,2"]);
    for (name, svg) in [("one seed", &one), ("seeds", &seeds)] {
        assert_figure_ok(name, svg);
        let fig = parse(svg);
        for mode in ["body f_n = ", "wheel hop f_n = ", "rotor–stator f_n = "] {
            assert_eq!(texts_with(&fig, mode).len(), 1, "{name}: {mode}");
        }
    }
}

#[test]
fn the_campbell_diagram_is_images_with_colour_bars_and_every_line_labelled() {
    let dir = scratch("figures", "campbell");
    // The default 61 speeds (the grid of the figure the issue measured at 4.2 MB), one seed.
    let svg = figure(&dir, "campbell", &["campbell", "--seeds", "1", "--duration-s", "3"]);
    assert_figure_ok("campbell", &svg);
    assert!(svg.len() < 1_000_000 / 2, "the Campbell SVG is {} bytes", svg.len());
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let images: Vec<&str> =
        doc.descendants().filter(|n| n.has_tag_name("image")).filter_map(|n| n.attribute("href")).collect();
    assert_eq!(images.len(), 4, "one image per signal");
    for href in images {
        use base64::Engine as _;
        let data = href.strip_prefix("data:image/png;base64,").expect("a PNG data URI");
        let png = base64::engine::general_purpose::STANDARD.decode(data).unwrap();
        let reader = png::Decoder::new(std::io::Cursor::new(png)).read_info().unwrap();
        let info = reader.info();
        assert_eq!((info.width, info.height), (61, 201), "one pixel per speed × 1 Hz bin to 200 Hz");
    }
    assert!(doc.descendants().filter(|n| n.has_tag_name("rect")).count() < 100, "no rect per cell");
    let fig = parse(&svg);
    // Every order and mode line labelled in each of the four panels.
    for line in ["1×", "p× (4)", "6p× (24)", "slot order (24×)", "f_n body", "f_n wheel hop", "f_n rotor–stator"]
    {
        assert_eq!(fig.texts.iter().filter(|t| t.content == line).count(), 4, "{line}");
    }
    // The 12× order is drawn where the runs show it: in the driving force and the load torque
    // (core's `order_seen`), not in the eccentricity or the vertical UMP.
    let twelve: Vec<_> = fig.texts.iter().filter(|t| t.content == "12× (in the runs)").collect();
    assert_eq!(twelve.len(), 2, "the 12× line in F_x and T_L only");
    // A colour bar per panel with its unit, in the Run view's units (e in mm).
    let bars = doc.descendants().filter(|n| n.attribute("class") == Some("colour-bar")).count();
    assert_eq!(bars, 4);
    for unit in ["ASD (dB re 1 mm/√Hz)", "ASD (dB re 1 N/√Hz)", "ASD (dB re 1 N·m/√Hz)"] {
        assert!(fig.texts.iter().any(|t| t.content == unit), "{unit}");
    }
}

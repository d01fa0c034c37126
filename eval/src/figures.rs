//! PNG figures drawn with plotters, using an embedded DejaVu Sans font (no system fonts
//! needed).

use crate::EvalError;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// Registers the embedded font (for drawing text outside [`line_chart`]).
pub fn register_font() -> Result<(), String> {
    fonts()
}

/// Registers the embedded font once per process.
fn fonts() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "cannot load the embedded DejaVu Sans font".to_string())
        })
        .clone()
}

/// Colours of successive series (colour-blind-safe Okabe-Ito palette).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// One line of a chart.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) points; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Index into [`PALETTE`].
    pub color: usize,
    /// Draw markers at the points instead of a line.
    pub markers: bool,
    /// Thin line (for noisy raw data under a filtered curve); small markers (for scatter plots
    /// of many points).
    pub thin: bool,
}

/// One chart of a figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Caption.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Fixed x range (default: the data's).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (default: the data's, padded).
    pub y_range: Option<(f64, f64)>,
    /// Logarithmic x axis (points and ranges stay in data units; non-positive x are dropped).
    pub x_log: bool,
    /// Logarithmic y axis (as `x_log`).
    pub y_log: bool,
}

/// The panel with its logarithmic axes mapped to log10 of the data.
fn to_log_axes(panel: &Panel) -> Panel {
    let map = |v: f64, log: bool| {
        if !log {
            v
        } else if v > 0.0 {
            v.log10()
        } else {
            f64::NAN
        }
    };
    let range = |r: Option<(f64, f64)>, log: bool| r.map(|(a, b)| (map(a, log), map(b, log)));
    Panel {
        series: panel
            .series
            .iter()
            .map(|s| Series {
                points: s
                    .points
                    .iter()
                    .map(|&(x, y)| (map(x, panel.x_log), map(y, panel.y_log)))
                    .collect(),
                ..s.clone()
            })
            .collect(),
        x_range: range(panel.x_range, panel.x_log),
        y_range: range(panel.y_range, panel.y_log),
        ..panel.clone()
    }
}

fn data_range(panel: &Panel, axis: usize) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in &panel.series {
        for p in &s.points {
            let v = if axis == 0 { p.0 } else { p.1 };
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    if axis == 1 {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    } else {
        (lo, hi)
    }
}

/// `range` widened, where needed, to hold every finite value of the data on `axis` (a fixed
/// range never clips data: values outside it widen it by the data's reach plus 5%).
fn covering(range: (f64, f64), panel: &Panel, axis: usize) -> (f64, f64) {
    let (lo, hi) = range;
    let (dlo, dhi) = data_extent(panel, axis);
    if !dlo.is_finite() {
        return range;
    }
    let span = (hi.max(dhi) - lo.min(dlo)).max(1e-12);
    let lo = if dlo < lo { dlo - 0.05 * span } else { lo };
    let hi = if dhi > hi { dhi + 0.05 * span } else { hi };
    (lo, hi)
}

/// The smallest and largest finite value on `axis` (infinite when there is none).
fn data_extent(panel: &Panel, axis: usize) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in panel.series.iter().flat_map(|s| s.points.iter()) {
        let v = if axis == 0 { p.0 } else { p.1 };
        if v.is_finite() && p.0.is_finite() && p.1.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo, hi)
}

/// The panel in drawing units: log10 of the data on its logarithmic axes (the flags kept, so a
/// panel converted once must not be converted again).
fn in_drawing_units(panel: &Panel) -> std::borrow::Cow<'_, Panel> {
    if panel.x_log || panel.y_log {
        std::borrow::Cow::Owned(to_log_axes(panel))
    } else {
        std::borrow::Cow::Borrowed(panel)
    }
}

/// The x and y ranges a panel is drawn with, in drawing units (log10 of the data on a log axis):
/// its fixed ranges, widened to hold every finite point, or the data's own.
pub fn panel_axes(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    axes_of(&in_drawing_units(panel))
}

/// [`panel_axes`] of a panel already in drawing units.
fn axes_of(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let x = panel
        .x_range
        .map(|r| covering(r, panel, 0))
        .unwrap_or_else(|| data_range(panel, 0));
    let y = panel
        .y_range
        .map(|r| covering(r, panel, 1))
        .unwrap_or_else(|| data_range(panel, 1));
    (x, y)
}

/// The corner of the axes whose quarter-box (35% of the width, 30% of the height) holds the
/// fewest points: where the legend covers the least data (upper right on ties).
pub fn legend_corner(panel: &Panel) -> SeriesLabelPosition {
    legend_corner_drawn(&in_drawing_units(panel))
}

/// [`legend_corner`] of a panel already in drawing units.
fn legend_corner_drawn(panel: &Panel) -> SeriesLabelPosition {
    let ((x0, x1), (y0, y1)) = axes_of(panel);
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
    for (corner, right, upper) in corners {
        let in_x = |x: f64| {
            if right {
                x >= x1 - 0.35 * (x1 - x0)
            } else {
                x <= x0 + 0.35 * (x1 - x0)
            }
        };
        let in_y = |y: f64| {
            if upper {
                y >= y1 - 0.30 * (y1 - y0)
            } else {
                y <= y0 + 0.30 * (y1 - y0)
            }
        };
        let n = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite() && in_x(p.0) && in_y(p.1))
            .count();
        if n < best.1 {
            best = (corner, n);
        }
    }
    best.0
}

/// Width of the y label area: room for the longest tick label and the axis title beside it.
fn y_label_area(y0: f64, y1: f64, log: bool) -> u32 {
    let longest = [y0, y1, 0.5 * (y0 + y1)]
        .iter()
        .map(|&v| {
            let v = if log { 10f64.powf(v) } else { v };
            format!("{v:.2}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .len()
        })
        .max()
        .unwrap_or(4);
    (32 + 8 * longest as u32).clamp(50, 110)
}

/// Line style of the `k`-th line series of a panel: solid, dashed or short-dashed, so that lines
/// lying on one another stay distinguishable where colour alone would not tell them apart.
fn dash_of(k: usize) -> Option<(u32, u32)> {
    match k % 3 {
        0 => None,
        1 => Some((9, 5)),
        _ => Some((3, 3)),
    }
}

/// Draws `panels` on a `rows` x `cols` grid into a PNG of `size` pixels.
pub fn line_chart(
    path: &Path,
    panels: &[Panel],
    rows: usize,
    cols: usize,
    size: (u32, u32),
) -> Result<(), EvalError> {
    draw_grid(path, panels, rows, cols, size, draw_panel)
}

/// Draws `panels` with `draw` on a `rows` x `cols` grid into a PNG of `size` pixels.
fn draw_grid<P>(
    path: &Path,
    panels: &[P],
    rows: usize,
    cols: usize,
    size: (u32, u32),
    draw: impl Fn(&P, &DrawingArea<BitMapBackend, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), EvalError> {
    let fail = |e: String| EvalError::Figure {
        path: path.to_path_buf(),
        message: e,
    };
    fonts().map_err(fail)?;
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        draw(panel, area).map_err(fail)?;
    }
    root.present().map_err(|e| fail(e.to_string()))?;
    Ok(())
}

/// A tick's label: the value itself, or on a log axis (drawn in decades) the number it stands for.
fn tick_label(v: f64, log: bool) -> String {
    if log {
        let x = 10f64.powf(v);
        if x >= 100.0 {
            format!("{x:.0}")
        } else if x >= 1.0 {
            format!("{x:.1}")
        } else {
            format!("{x:.2}")
        }
    } else {
        format!("{v}")
    }
}

/// A series' points split at its non-finite points, so that gaps are drawn as gaps; no empty run.
fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            if let Some(r) = runs.last_mut() {
                r.push((x, y));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// One line or scatter panel, drawn on `area`.
fn draw_panel(
    panel: &Panel,
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
) -> Result<(), String> {
    let (x_log, y_log) = (panel.x_log, panel.y_log);
    let drawn = in_drawing_units(panel);
    let panel: &Panel = &drawn;
    let ((x0, x1), (y0, y1)) = axes_of(panel);
    let x_fmt = |v: &f64| tick_label(*v, x_log);
    let y_fmt = |v: &f64| tick_label(*v, y_log);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(y_label_area(y0, y1, y_log))
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 13));
    if x_log {
        mesh.x_label_formatter(&x_fmt);
    }
    if y_log {
        mesh.y_label_formatter(&y_fmt);
    }
    mesh.draw().map_err(|e| e.to_string())?;
    let mut line_index = 0usize;
    let mut marker_index = 0usize;
    for s in &panel.series {
        let color = PALETTE[s.color % PALETTE.len()];
        let width = if s.thin { 1 } else { 2 };
        let marker = if s.thin { 2 } else { 4 };
        let dash = if s.markers { None } else { dash_of(line_index) };
        let shape = marker_index % 3;
        if s.markers {
            marker_index += 1;
        } else {
            line_index += 1;
        }
        let mut first = true;
        for run in finite_runs(&s.points) {
            let style = color.stroke_width(width);
            let drawn = match (s.markers, dash, shape) {
                (true, _, 0) => chart
                    .draw_series(run.iter().map(|&p| Circle::new(p, marker, color.filled())))
                    .map_err(|e| e.to_string())?,
                (true, _, 1) => chart
                    .draw_series(
                        run.iter()
                            .map(|&p| TriangleMarker::new(p, marker + 1, color.filled())),
                    )
                    .map_err(|e| e.to_string())?,
                (true, _, _) => chart
                    .draw_series(run.iter().map(|&p| Cross::new(p, marker, color.stroke_width(2))))
                    .map_err(|e| e.to_string())?,
                (false, None, _) => chart
                    .draw_series(LineSeries::new(run, style))
                    .map_err(|e| e.to_string())?,
                (false, Some((on, off)), _) => chart
                    .draw_series(DashedLineSeries::new(run, on, off, style))
                    .map_err(|e| e.to_string())?,
            };
            if first && !s.name.is_empty() {
                let (on, off) = dash.unwrap_or((20, 1));
                drawn.label(s.name.clone()).legend(move |(x, y)| {
                    plotters::element::DashedPathElement::new(
                        vec![(x, y), (x + 20, y)],
                        on,
                        off,
                        color.stroke_width(2),
                    )
                });
            }
            first = false;
        }
    }
    if panel.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(legend_corner_drawn(panel))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// One bar chart of a figure: groups of bars, one bar per series in each category.
#[derive(Clone, Debug, Default)]
pub struct BarPanel {
    /// Caption.
    pub title: String,
    /// Y axis label.
    pub y_label: String,
    /// Category names along x.
    pub categories: Vec<String>,
    /// (legend, one value per category; `None` leaves a gap).
    pub series: Vec<(String, Vec<Option<f64>>)>,
    /// Fixed y range (default: 0 to the largest value, padded).
    pub y_range: Option<(f64, f64)>,
}

/// Draws grouped bar charts on a `rows` x `cols` grid into a PNG of `size` pixels.
pub fn bar_chart(
    path: &Path,
    panels: &[BarPanel],
    rows: usize,
    cols: usize,
    size: (u32, u32),
) -> Result<(), EvalError> {
    draw_grid(path, panels, rows, cols, size, draw_bars)
}

/// The y range a bar panel is drawn with: its fixed range widened to hold every bar (and 0), or
/// 0 to 1.4 times the tallest bar (headroom for the legend).
pub fn bar_axis(panel: &BarPanel) -> (f64, f64) {
    let values = panel
        .series
        .iter()
        .flat_map(|(_, v)| v.iter().flatten())
        .filter(|v| v.is_finite());
    let top = values.clone().fold(0.0f64, |m, &v| m.max(v));
    let bottom = values.fold(0.0f64, |m, &v| m.min(v));
    match panel.y_range {
        Some((lo, hi)) => {
            let span = (hi.max(top) - lo.min(bottom)).max(1e-12);
            (
                if bottom < lo { bottom - 0.05 * span } else { lo },
                if top > hi { top + 0.05 * span } else { hi },
            )
        }
        None => (bottom.min(0.0) * 1.4, if top > 0.0 { top * 1.4 } else { 1.0 }),
    }
}

/// Estimated width of a character of the category labels, px per point of font size (the
/// mean advance of the sans-serif digits and lower case plotters draws, about half an em).
const LABEL_CHAR_WIDTH: f64 = 0.5;

/// Whether the category labels of a panel `width_px` wide are drawn upright (rotated a
/// quarter turn) because side by side they would overprint: the longest label, at `font_px`,
/// is wider than its category's share of the plot.
pub fn upright_categories(categories: &[String], font_px: u32, width_px: u32) -> bool {
    let longest = categories.iter().map(|c| c.chars().count()).max().unwrap_or(0);
    let label_px = longest as f64 * LABEL_CHAR_WIDTH * f64::from(font_px);
    // The plot is the panel less its margins and the y label area.
    let share = f64::from(width_px.saturating_sub(12 * 2 + 60)) / categories.len().max(1) as f64;
    label_px > 0.9 * share
}

fn draw_bars(
    panel: &BarPanel,
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
) -> Result<(), String> {
    let n = panel.categories.len().max(1);
    // Headroom above the bars for the legend; a fixed range is widened to hold every bar.
    let (y0, y1) = bar_axis(panel);
    let categories = panel.categories.clone();
    let font_px = if n > 6 { 10 } else { 12 };
    let upright = upright_categories(&categories, font_px, area.dim_in_pixel().0);
    let longest = categories.iter().map(|c| c.chars().count()).max().unwrap_or(0);
    let label_area = if upright {
        ((longest + 2) as f64 * LABEL_CHAR_WIDTH * f64::from(font_px)).ceil() as u32 + 16
    } else {
        40
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(label_area)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, y0..y1)
        .map_err(|e| e.to_string())?;
    let x_style = if upright {
        ("sans-serif", font_px)
            .into_font()
            .transform(FontTransform::Rotate90)
            .into_text_style(area)
    } else {
        ("sans-serif", font_px).into_font().into_text_style(area)
    };
    let mut mesh = chart.configure_mesh();
    if upright {
        // A tick would run through the first letters of an upright label.
        mesh.set_tick_mark_size(LabelAreaPosition::Bottom, 0);
    }
    mesh.disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x: &f64| {
            let i = x.round();
            if i >= 0.0 && (x - i).abs() < 1e-6 {
                let label = categories.get(i as usize).cloned().unwrap_or_default();
                if upright {
                    // Upright labels are centred on their tick: padded to one length, clear
                    // of the tick, they all start just below the axis.
                    format!("  {label:<longest$}")
                } else {
                    label
                }
            } else {
                String::new()
            }
        })
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", font_px))
        .x_label_style(x_style)
        .draw()
        .map_err(|e| e.to_string())?;
    let k = panel.series.len().max(1) as f64;
    let width = 0.8 / k;
    for (j, (name, values)) in panel.series.iter().enumerate() {
        let color = PALETTE[j % PALETTE.len()];
        let bars: Vec<Rectangle<(f64, f64)>> = values
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.filter(|v| v.is_finite()).map(|v| (i, v)))
            .map(|(i, v)| {
                let x0 = i as f64 - 0.4 + j as f64 * width;
                Rectangle::new(
                    [(x0, 0.0f64.clamp(y0, y1)), (x0 + width * 0.9, v)],
                    color.filled(),
                )
            })
            .collect();
        chart
            .draw_series(bars)
            .map_err(|e| e.to_string())?
            .label(name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled()));
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Grey levels of `images` scaled linearly together from their common smallest to largest
/// finite value (the seed's "linear scaling to 8-bit data type for viewing").
pub fn linear_8bit(images: &[&pipeline::Image<f32>]) -> Vec<image::RgbImage> {
    let (lo, hi) = images
        .iter()
        .flat_map(|i| i.as_slice().iter())
        .filter(|v| v.is_finite())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let span = (hi - lo).max(1e-6);
    images
        .iter()
        .map(|img| {
            let mut out = image::RgbImage::new(img.width() as u32, img.height() as u32);
            for r in 0..img.height() {
                for c in 0..img.width() {
                    let v = img.get(r, c);
                    let g = if v.is_finite() {
                        (255.0 * (v - lo) / span).clamp(0.0, 255.0) as u8
                    } else {
                        0
                    };
                    out.put_pixel(c as u32, r as u32, image::Rgb([g, g, g]));
                }
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel(points: Vec<(f64, f64)>, y_range: Option<(f64, f64)>, y_log: bool) -> Panel {
        Panel {
            series: vec![Series {
                points,
                ..Default::default()
            }],
            y_range,
            y_log,
            ..Default::default()
        }
    }

    fn within(((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)), p: &Panel) -> bool {
        let p = if p.x_log || p.y_log {
            to_log_axes(p)
        } else {
            p.clone()
        };
        p.series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|q| q.0.is_finite() && q.1.is_finite())
            .all(|q| q.0 >= x0 && q.0 <= x1 && q.1 >= y0 && q.1 <= y1)
    }

    /// Property: every finite point lies within the axes it is drawn on, with a fixed range that
    /// is too small (figure 74's [0, 1] with inaccuracies up to 1.35), on a log axis, and without
    /// a fixed range; a fixed range that holds the data is kept as given.
    #[test]
    fn every_point_lies_within_its_axes() {
        let pts = vec![(0.0, 0.2), (1.0, 1.35), (2.0, -0.1), (3.0, f64::NAN)];
        for p in [
            panel(pts.clone(), Some((0.0, 1.0)), false),
            panel(pts.clone(), None, false),
            panel(vec![(0.0, 1.0), (1.0, 5e4), (2.0, 0.0)], Some((1.0, 1e3)), true),
        ] {
            let axes = panel_axes(&p);
            assert!(within(axes, &p), "{axes:?} clips a point");
        }
        let p = panel(vec![(0.0, 0.2), (1.0, 0.9)], Some((0.0, 1.0)), false);
        assert_eq!(panel_axes(&p).1, (0.0, 1.0));
        let bars = BarPanel {
            series: vec![("a".into(), vec![Some(3.0), Some(-1.0), None])],
            categories: vec!["x".into(), "y".into(), "z".into()],
            y_range: Some((0.0, 2.0)),
            ..Default::default()
        };
        let (lo, hi) = bar_axis(&bars);
        assert!(lo <= -1.0 && hi >= 3.0, "{lo} {hi}");
        // Category labels that would overprint side by side are drawn upright: 19 labels of
        // 14 characters do not fit 700 px, 17 filter names fit 1500 px, 7 variants 750 px.
        let labels = |n: usize, chars: usize| vec!["x".repeat(chars); n];
        assert!(upright_categories(&labels(19, 14), 10, 700));
        assert!(!upright_categories(&labels(17, 10), 10, 1500));
        assert!(!upright_categories(&labels(7, 16), 10, 750));
    }

    /// Property: the legend goes to the corner with the fewest points.
    #[test]
    fn legend_avoids_the_data() {
        // Points crowd the upper right; the lower left is empty.
        let mut pts: Vec<(f64, f64)> = (0..20)
            .map(|k| (9.0 + 0.05 * k as f64, 9.0 + 0.05 * k as f64))
            .collect();
        pts.extend([(0.0, 5.0), (10.0, 0.0), (5.0, 10.0), (0.0, 10.0), (10.0, 10.0)]);
        pts.push((0.0, 0.0 + 5.0));
        let p = panel(pts.clone(), None, false);
        let corner = legend_corner(&p);
        assert!(
            matches!(corner, SeriesLabelPosition::LowerLeft),
            "legend not in the empty corner"
        );
        // On a log axis the corners are those of the log-scaled data: points crowding the lower
        // right of a log y axis (small values, large x) leave the upper left free.
        let mut pts: Vec<(f64, f64)> = (0..20)
            .map(|k| (9.0 + 0.05 * k as f64, 1.0 + 0.1 * k as f64))
            .collect();
        pts.extend([(0.0, 1e4), (10.0, 1e4), (5.0, 1.0), (0.0, 100.0)]);
        let p = panel(pts, None, true);
        assert!(matches!(
            legend_corner(&p),
            SeriesLabelPosition::UpperLeft | SeriesLabelPosition::LowerLeft
        ));
    }
}

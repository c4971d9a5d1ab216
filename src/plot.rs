//! PNG line plots with plotters: stacked panels sharing a time axis, each with labelled axes and
//! a legend, a title naming the run. Text needs a TrueType font; the first of the usual system
//! fonts found (DejaVu Sans, Liberation Sans, …, or the file in `ARGOS_PLOT_FONT`) is used.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Why a plot could not be written.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum PlotError {
    /// No TrueType font for the text.
    #[error(
        "no TrueType font found for plot text (tried ARGOS_PLOT_FONT and the usual DejaVu/Liberation paths); install fonts-dejavu-core or set ARGOS_PLOT_FONT=/path/to/font.ttf"
    )]
    NoFont,
    /// Drawing or writing the PNG failed.
    #[error("cannot draw `{path}`: {message}")]
    Draw {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

const FONT_PATHS: [&str; 6] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial.ttf",
];

/// Registers a system font as plotters' "sans-serif" once.
fn ensure_font() -> Result<(), PlotError> {
    static FONT: OnceLock<bool> = OnceLock::new();
    let ok = *FONT.get_or_init(|| {
        let env = std::env::var("ARGOS_PLOT_FONT").ok();
        let candidates = env.iter().map(String::as_str).chain(FONT_PATHS);
        for p in candidates {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
    });
    if ok { Ok(()) } else { Err(PlotError::NoFont) }
}

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
}

impl Series {
    /// A solid line.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            name: name.into(),
            points,
            color,
        }
    }
}

/// One panel: a y label and its lines.
#[derive(Debug, Clone)]
pub struct Panel {
    /// y-axis label with its unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// Colours of planned (dashed look: lighter) and simulated lines.
pub const PLANNED: RGBColor = RGBColor(220, 60, 200);
/// Simulated.
pub const SIMULATED: RGBColor = RGBColor(30, 90, 220);
/// A third colour.
pub const OTHER: RGBColor = RGBColor(40, 160, 60);
/// Limits and references (drawn dashed).
pub const LIMIT: RGBColor = RGBColor(120, 120, 120);
/// Colours of the four legs FL, FR, RL, RR.
pub const LEG_COLORS: [RGBColor; 4] = [
    RGBColor(220, 50, 50),
    RGBColor(30, 90, 220),
    RGBColor(40, 160, 60),
    RGBColor(230, 150, 20),
];

fn is_dashed(c: RGBColor) -> bool {
    c == LIMIT
}

fn range_of<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> Option<(f64, f64, f64, f64)> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
    }
    (x0 <= x1).then_some((x0, x1, y0, y1))
}

/// The legend box of a chart, upper left.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.mix(0.3))
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())
}

/// Writes `panels` stacked vertically to the PNG `path` (900 px wide, 260 px per panel).
pub fn write_panels(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
) -> Result<(), PlotError> {
    write_grid(path, title, x_label, panels, 1)
}

/// Writes `panels` row by row in a grid of `cols` columns to the PNG `path` (900 px wide for
/// one column, 520 px per column otherwise; 260 px per row). Lines coloured [`LIMIT`] are
/// dashed. Non-finite points are left out.
pub fn write_grid(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    cols: usize,
) -> Result<(), PlotError> {
    ensure_font()?;
    let err = |e: String| PlotError::Draw {
        path: path.display().to_string(),
        message: e,
    };
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let width = if cols == 1 { 900 } else { 520 * cols as u32 };
    let height = 60 + 260 * rows as u32;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(e.to_string()))?;
    let areas = root.split_evenly((rows, cols));
    for (area, panel) in areas.iter().zip(panels) {
        let (x0, x1, y0, y1) = range_of(panel.series.iter().flat_map(|s| s.points.iter()))
            .unwrap_or((0.0, 1.0, 0.0, 1.0));
        let pad = ((y1 - y0) * 0.08).max(1e-6 * (1.0 + y1.abs()));
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1.max(x0 + 1e-9), (y0 - pad)..(y1 + pad))
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for s in &panel.series {
            let color = s.color;
            let points = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite());
            let anno = if is_dashed(color) {
                chart
                    .draw_series(DashedLineSeries::new(points, 6, 4, color.stroke_width(1)))
                    .map_err(|e| err(e.to_string()))?
            } else {
                // plotters' wide lines (polygons) overshoot on steep segments of dense data:
                // dense series are drawn 1 px wide.
                let width = if s.points.len() > 600 { 1 } else { 2 };
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(width)))
                    .map_err(|e| err(e.to_string()))?
            };
            anno.label(s.name.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        }
        draw_legend(&mut chart).map_err(err)?;
    }
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// A closed outline drawn on an x–y plot (e.g. a support polygon).
#[derive(Debug, Clone)]
pub struct Outline {
    /// Corners in order; two corners draw a segment.
    pub corners: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
}

/// Writes an x–y plot with equal axis scales (a top view) to the PNG `path`: `series` as lines,
/// `outlines` as closed polygons, `points` as dots (with their colour), 1000 px wide.
pub fn write_xy(
    path: &Path,
    title: &str,
    labels: (&str, &str),
    series: &[Series],
    outlines: &[Outline],
    points: &[((f64, f64), RGBColor)],
) -> Result<(), PlotError> {
    ensure_font()?;
    let err = |e: String| PlotError::Draw {
        path: path.display().to_string(),
        message: e,
    };
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .chain(outlines.iter().flat_map(|o| o.corners.iter().copied()))
        .chain(points.iter().map(|p| p.0))
        .collect();
    let (x0, x1, y0, y1) = range_of(all.iter()).unwrap_or((0.0, 1.0, 0.0, 1.0));
    let pad = 0.05 * (x1 - x0).max(y1 - y0).max(1e-3);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    // Equal scales: the plot area's aspect follows the data's.
    let width = 1000u32;
    let plot_w = (width - 100) as f64;
    let plot_h = (plot_w * (y1 - y0) / (x1 - x0)).clamp(150.0, 1400.0);
    let height = plot_h as u32 + 120;
    let (y0, y1) = {
        let mid = 0.5 * (y0 + y1);
        let half = 0.5 * plot_h * (x1 - x0) / plot_w;
        (
            mid - half.max(0.5 * (y1 - y0)),
            mid + half.max(0.5 * (y1 - y0)),
        )
    };
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    for o in outlines {
        let mut c = o.corners.clone();
        if let Some(&first) = c.first() {
            c.push(first);
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                c,
                o.color.stroke_width(1),
            )))
            .map_err(|e| err(e.to_string()))?;
    }
    chart
        .draw_series(
            points
                .iter()
                .map(|&(p, color)| Circle::new(p, 3, color.filled())),
        )
        .map_err(|e| err(e.to_string()))?;
    for s in series {
        let color = s.color;
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(1),
            ))
            .map_err(|e| err(e.to_string()))?
            .label(s.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    draw_legend(&mut chart).map_err(err)?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}

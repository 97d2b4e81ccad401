//! Drawing helpers on top of plotters: the embedded font, line panels with legends and optional
//! error bars, a projected 3-D path panel, and PNG files written atomically.
//!
//! The machine that renders the report has no system fonts, so DejaVu Sans is compiled into the
//! binary and registered as `sans-serif` before the first figure is drawn.

use crate::EvalError;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// The font every label uses (registered under plotters' `sans-serif` family).
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Register the embedded font once per process.
fn ensure_font() -> Result<(), EvalError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(EvalError::Font {
            name: "DejaVuSans.ttf",
        })
    }
}

/// How a line is stroked, after the paper's legend (solid, dashed, dash-dotted, dotted; the
/// dash-dot is drawn as long dashes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Stroke {
    Solid,
    Dashed,
    LongDashed,
    Dotted,
}

/// One labelled curve of a 2-D panel, with optional vertical error bars (x, low, high).
pub(crate) struct Line {
    pub label: String,
    pub color: RGBColor,
    pub dash: Stroke,
    pub points: Vec<(f64, f64)>,
    pub bars: Vec<(f64, f64, f64)>,
}

/// One labelled curve of a 3-D panel, in the robot base frame (m).
pub(crate) struct Line3 {
    pub label: String,
    pub color: RGBColor,
    pub dash: Stroke,
    pub points: Vec<(f64, f64, f64)>,
}

/// Axis titles and panel caption.
pub(crate) struct Axes<'a> {
    pub caption: &'a str,
    pub x: &'a str,
    pub y: &'a str,
}

type DrawResult = Result<(), String>;

/// Smallest and largest value, widened so the range is never empty and has a 5% margin.
fn padded_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return 0.0..1.0;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.05 * lo.abs().max(1e-3)
    };
    (lo - pad)..(hi + pad)
}

fn style(color: RGBColor) -> ShapeStyle {
    ShapeStyle {
        color: color.to_rgba(),
        filled: false,
        stroke_width: 2,
    }
}

/// Dash length and gap (pixels) of each pattern; `None` for a solid line.
fn pattern(dash: Stroke) -> Option<(u32, u32)> {
    match dash {
        Stroke::Solid => None,
        Stroke::Dashed => Some((10, 6)),
        Stroke::LongDashed => Some((16, 4)),
        Stroke::Dotted => Some((2, 4)),
    }
}

/// Draw one series in the given dash pattern; the legend shows a sample of the same pattern.
fn draw_dashed<'a, DB, CT, C>(
    chart: &mut ChartContext<'a, DB, CT>,
    points: Vec<C>,
    label: &str,
    color: RGBColor,
    dash: Stroke,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = C>,
    C: Clone + 'static,
{
    let s = style(color);
    let anno = match pattern(dash) {
        None => chart.draw_series(LineSeries::new(points, s)),
        Some((on, off)) => chart.draw_series(DashedLineSeries::new(points, on, off, s)),
    }
    .map_err(|e| e.to_string())?;
    anno.label(label.to_string())
        .legend(move |(x, y)| match pattern(dash) {
            None => PathElement::new(vec![(x, y), (x + 28, y)], s).into_dyn(),
            Some((on, off)) => {
                DashedPathElement::new(vec![(x, y), (x + 28, y)], on, off, s).into_dyn()
            }
        });
    Ok(())
}

/// A tick label as plotters prints it, except that a tick a rounding error away from zero
/// reads `0.0`, not `-0.0`.
fn tick(v: &f64) -> String {
    let v = if v.abs() < 1e-12 { 0.0 } else { *v };
    RangedCoordf64::format(&v)
}

/// A 2-D panel of labelled lines.
pub(crate) fn line_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axes: &Axes,
    lines: &[Line],
) -> DrawResult {
    let xs = lines.iter().flat_map(|l| l.points.iter().map(|p| p.0));
    let ys = lines.iter().flat_map(|l| {
        l.points
            .iter()
            .map(|p| p.1)
            .chain(l.bars.iter().flat_map(|b| [b.1, b.2]))
    });
    let (xr, yr) = (padded_range(xs), padded_range(ys));
    let mut chart = ChartBuilder::on(area)
        .caption(axes.caption, ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr, yr)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(axes.x)
        .y_desc(axes.y)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for l in lines {
        draw_dashed(&mut chart, l.points.clone(), &l.label, l.color, l.dash)?;
        let s = style(l.color);
        chart
            .draw_series(
                l.bars
                    .iter()
                    .map(|&(x, lo, hi)| PathElement::new(vec![(x, lo), (x, hi)], s)),
            )
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())
}

/// A projected 3-D panel of labelled paths. The robot's z (up) is drawn as the vertical axis.
pub(crate) fn path3_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    lines: &[Line3],
) -> DrawResult {
    let all = || lines.iter().flat_map(|l| l.points.iter());
    let (xr, yr, zr) = (
        padded_range(all().map(|p| p.0)),
        padded_range(all().map(|p| p.1)),
        padded_range(all().map(|p| p.2)),
    );
    // plotters' 3-D y axis is vertical: map robot (x, y, z) -> plot (x, z, y).
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 20))
        .margin(8)
        .build_cartesian_3d(xr, zr, yr)
        .map_err(|e| e.to_string())?;
    chart.with_projection(|mut pb| {
        pb.yaw = 0.6;
        pb.pitch = 0.35;
        pb.scale = 0.85;
        pb.into_matrix()
    });
    chart
        .configure_axes()
        .label_style(("sans-serif", 12))
        .light_grid_style(BLACK.mix(0.1))
        .max_light_lines(3)
        .draw()
        .map_err(|e| e.to_string())?;
    for l in lines {
        let pts: Vec<(f64, f64, f64)> = l.points.iter().map(|&(x, y, z)| (x, z, y)).collect();
        draw_dashed(&mut chart, pts, &l.label, l.color, l.dash)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())
}

/// Render a PNG of `size` pixels with `draw` into memory, then write it with the one atomic
/// writer (`record::write_atomic`), so a reader never sees a half-drawn figure.
pub(crate) fn png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult,
) -> Result<(), EvalError> {
    ensure_font()?;
    let plot_err = |message: String| EvalError::Plot {
        path: path.to_path_buf(),
        message,
    };
    let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    (|| {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())
    })()
    .map_err(plot_err)?;
    let img = image::RgbImage::from_raw(size.0, size.1, rgb)
        .ok_or_else(|| plot_err("pixel buffer has the wrong size".into()))?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| plot_err(e.to_string()))?;
    Ok(record::write_atomic(path, bytes.get_ref())?)
}

#[cfg(test)]
mod tests {
    #[test]
    fn ticks_never_read_minus_zero() {
        assert_eq!(super::tick(&-1.3e-17), "0.0");
        assert_eq!(super::tick(&-0.08), "-0.08");
        assert_eq!(super::tick(&1.5), "1.5");
    }
}

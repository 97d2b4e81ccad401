//! Drawing helpers on top of plotters: the embedded font, line panels with their legends in a
//! column of their own (never over the data), optional error bars with caps, marked points and a
//! shaded contact region, a projected 3-D path panel with titled axes, and PNG files written
//! atomically.
//!
//! The machine that renders the report has no system fonts, so DejaVu Sans is compiled into the
//! binary and registered as `sans-serif` before the first figure is drawn.

use crate::EvalError;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::ops::Range;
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

/// One labelled curve of a 2-D panel, with optional vertical error bars (x, low, high) and
/// marked points (drawn as dots).
pub(crate) struct Line {
    pub label: String,
    pub color: RGBColor,
    pub dash: Stroke,
    pub points: Vec<(f64, f64)>,
    pub bars: Vec<(f64, f64, f64)>,
    pub marks: Vec<(f64, f64)>,
}

/// One labelled curve of a 3-D panel, in the robot base frame (m).
pub(crate) struct Line3 {
    pub label: String,
    pub color: RGBColor,
    pub dash: Stroke,
    pub points: Vec<(f64, f64, f64)>,
}

/// Axis titles, panel caption and, where given, fixed axis ranges (otherwise each fits the
/// data with a 5 % margin). `contact` shades the region below y = 0 as contact.
#[derive(Default)]
pub(crate) struct Axes<'a> {
    pub caption: &'a str,
    pub x: &'a str,
    pub y: &'a str,
    pub x_range: Option<Range<f64>>,
    pub y_range: Option<Range<f64>>,
    pub contact: bool,
}

type DrawResult = Result<(), String>;

/// Width of the legend column right of every panel (pixels): legends never cover data.
const LEGEND_W: u32 = 190;
/// Colour of the contact region.
const CONTACT: RGBColor = RGBColor(255, 205, 205);

/// Smallest and largest value, widened so the range is never empty and has a 5% margin.
pub(crate) fn padded_range(values: impl Iterator<Item = f64>) -> Range<f64> {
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

/// Draw one series in the given dash pattern.
fn draw_dashed<'a, DB, CT, C>(
    chart: &mut ChartContext<'a, DB, CT>,
    points: Vec<C>,
    color: RGBColor,
    dash: Stroke,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = C>,
    C: Clone + 'static,
{
    let s = style(color);
    match pattern(dash) {
        None => chart.draw_series(LineSeries::new(points, s)),
        Some((on, off)) => chart.draw_series(DashedLineSeries::new(points, on, off, s)),
    }
    .map_err(|e| e.to_string())?;
    Ok(())
}

/// One entry of a legend column.
enum Key<'a> {
    Line(&'a str, RGBColor, Stroke),
    Patch(&'a str, RGBColor),
}

/// A legend as a column of entries in its own area, starting `top` pixels down.
fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, top: i32, keys: &[Key]) -> DrawResult {
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    for (i, key) in keys.iter().enumerate() {
        let y = top + 24 * i as i32;
        let label = match key {
            Key::Line(label, color, dash) => {
                let (a, b) = ((6, y), (40, y));
                let s = style(*color);
                match pattern(*dash) {
                    None => area.draw(&PathElement::new(vec![a, b], s)),
                    Some((on, off)) => area.draw(&DashedPathElement::new(vec![a, b], on, off, s)),
                }
                .map_err(|e| e.to_string())?;
                label
            }
            Key::Patch(label, color) => {
                area.draw(&Rectangle::new([(6, y - 7), (40, y + 7)], color.filled()))
                    .map_err(|e| e.to_string())?;
                label
            }
        };
        area.draw(&Text::new(label.to_string(), (46, y - 8), font.clone()))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A tick label as plotters prints it, except that a tick a rounding error away from zero
/// reads `0.0`, not `-0.0`.
fn tick(v: &f64) -> String {
    let v = if v.abs() < 1e-12 { 0.0 } else { *v };
    RangedCoordf64::format(&v)
}

/// A 2-D panel of labelled lines, its legend in a column on the right.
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
    let xr = axes.x_range.clone().unwrap_or_else(|| padded_range(xs));
    let yr = axes.y_range.clone().unwrap_or_else(|| padded_range(ys));
    let (width, _) = area.dim_in_pixel();
    let (plot, key_area) = area.split_horizontally(width.saturating_sub(LEGEND_W));
    let mut chart = ChartBuilder::on(&plot)
        .caption(axes.caption, ("sans-serif", 20))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.clone(), yr.clone())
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
    let mut keys = Vec::new();
    if axes.contact && yr.start < 0.0 {
        let shade = Rectangle::new([(xr.start, yr.start), (xr.end, 0.0)], CONTACT.filled());
        chart
            .draw_series(std::iter::once(shade))
            .map_err(|e| e.to_string())?;
        keys.push(Key::Patch("contact (< 0)", CONTACT));
    }
    let cap = 0.006 * (xr.end - xr.start);
    for l in lines {
        draw_dashed(&mut chart, l.points.clone(), l.color, l.dash)?;
        let s = style(l.color);
        chart
            .draw_series(l.bars.iter().flat_map(|&(x, lo, hi)| {
                [
                    PathElement::new(vec![(x, lo), (x, hi)], s),
                    PathElement::new(vec![(x - cap, lo), (x + cap, lo)], s),
                    PathElement::new(vec![(x - cap, hi), (x + cap, hi)], s),
                ]
            }))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(l.marks.iter().map(|&p| Circle::new(p, 5, l.color.filled())))
            .map_err(|e| e.to_string())?;
    }
    keys.extend(lines.iter().map(|l| Key::Line(&l.label, l.color, l.dash)));
    legend(&key_area, 48, &keys)
}

/// A projected 3-D panel of labelled paths, its legend in a column on the right and each axis
/// titled with `titles` (robot x, y, z). The robot's z (up) is drawn as the vertical axis.
pub(crate) fn path3_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    titles: [&str; 3],
    lines: &[Line3],
) -> DrawResult {
    let all = || lines.iter().flat_map(|l| l.points.iter());
    let (xr, yr, zr) = (
        padded_range(all().map(|p| p.0)),
        padded_range(all().map(|p| p.1)),
        padded_range(all().map(|p| p.2)),
    );
    let (width, _) = area.dim_in_pixel();
    let (plot, key_area) = area.split_horizontally(width.saturating_sub(LEGEND_W));
    // plotters' 3-D y axis is vertical: map robot (x, y, z) -> plot (x, z, y).
    let mut chart = ChartBuilder::on(&plot)
        .caption(caption, ("sans-serif", 20))
        .margin(8)
        .build_cartesian_3d(xr.clone(), zr.clone(), yr.clone())
        .map_err(|e| e.to_string())?;
    chart.with_projection(|mut pb| {
        pb.yaw = 0.6;
        pb.pitch = 0.35;
        pb.scale = 0.8;
        pb.into_matrix()
    });
    chart
        .configure_axes()
        .label_style(("sans-serif", 12))
        .light_grid_style(BLACK.mix(0.1))
        .max_light_lines(3)
        .draw()
        .map_err(|e| e.to_string())?;
    // Axis titles just outside the box edges that carry the tick labels.
    let font = ("sans-serif", 16).into_font().color(&BLACK);
    let mid = |r: &Range<f64>| 0.5 * (r.start + r.end);
    let beyond = |r: &Range<f64>, k: f64| r.end + k * (r.end - r.start);
    // With this projection the x ticks run along the front edge (y at its end), the y ticks
    // along the right edge (x at its end), and the vertical axis rises at the front-left corner.
    let placed = [
        (titles[0], (mid(&xr), zr.start, beyond(&yr, 0.3))),
        (titles[1], (beyond(&xr, 0.3), zr.start, mid(&yr))),
        (titles[2], (xr.start, beyond(&zr, 0.06), yr.end)),
    ];
    chart
        .draw_series(
            placed
                .iter()
                .map(|(t, p)| Text::new(t.to_string(), *p, font.clone())),
        )
        .map_err(|e| e.to_string())?;
    for l in lines {
        let pts: Vec<(f64, f64, f64)> = l.points.iter().map(|&(x, y, z)| (x, z, y)).collect();
        draw_dashed(&mut chart, pts, l.color, l.dash)?;
    }
    let keys: Vec<Key> = lines
        .iter()
        .map(|l| Key::Line(&l.label, l.color, l.dash))
        .collect();
    legend(&key_area, 48, &keys)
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

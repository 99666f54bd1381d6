//! Growth rate and frequency against speed, the picture of a flutter search, as a PNG.

use crate::analysis::flutter_search::FlutterResult;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Why the plot could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {reason}")]
pub struct PlotError {
    /// The PNG being written.
    pub path: String,
    /// The cause.
    pub reason: String,
}

/// Labels of the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepLabels {
    /// Title above both panels.
    pub title: String,
    /// The speed axis, with its unit, e.g. `"U (m/s)"`.
    pub speed_axis: String,
    /// The growth-rate axis, e.g. `"sigma (1/s)"`.
    pub growth_axis: String,
    /// The frequency axis, e.g. `"omega (rad/s)"`.
    pub frequency_axis: String,
}

/// Draw growth rate (top) and frequency (bottom) of every evaluated point against speed, with
/// the zero-growth line and the critical speed marked; written atomically to `path` (.png).
pub fn plot_flutter_sweep(
    path: &Path,
    result: &FlutterResult,
    labels: &SweepLabels,
) -> Result<(), PlotError> {
    let error = |reason: String| PlotError {
        path: path.display().to_string(),
        reason,
    };
    if result.points.is_empty() {
        return Err(error("no points to plot".into()));
    }
    write_png_atomically(path, |tmp| draw(tmp, result, labels))
}

/// Draw a PNG with `draw` into a temporary file beside `path` and rename it into place, so
/// that a reader never sees a half-drawn picture; the file is readable by all (0644 on Unix).
pub fn write_png_atomically<F>(path: &Path, draw: F) -> Result<(), PlotError>
where
    F: FnOnce(&Path) -> Result<(), Box<dyn std::error::Error>>,
{
    let error = |reason: String| PlotError {
        path: path.display().to_string(),
        reason,
    };
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    let mut builder = tempfile::Builder::new();
    builder.suffix(".png");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let tmp = builder
        .tempfile_in(dir.unwrap_or(Path::new(".")))
        .map_err(|e| error(e.to_string()))?;
    draw(tmp.path()).map_err(|e| error(e.to_string()))?;
    tmp.persist(path).map_err(|e| error(e.error.to_string()))?;
    Ok(())
}

/// The range of `values` (and of 0 when `include_zero`) padded by 8 % on each side.
pub(crate) fn padded_range(
    values: impl Iterator<Item = f64> + Clone,
    include_zero: bool,
) -> (f64, f64) {
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    let pad = if hi > lo { 0.08 * (hi - lo) } else { 1.0 };
    (lo - pad, hi + pad)
}

/// A white 900 x 800 picture with a title, and its top and bottom panels: the first area is the
/// whole picture, to present when drawn.
pub(crate) type Panels<'a> = (
    DrawingArea<BitMapBackend<'a>, Shift>,
    DrawingArea<BitMapBackend<'a>, Shift>,
    DrawingArea<BitMapBackend<'a>, Shift>,
);

/// Draw the canvas of a two-panel plot at `path` under `title` ([`Panels`]).
pub(crate) fn titled_panels<'a>(
    path: &'a Path,
    title: &str,
) -> Result<Panels<'a>, Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (900, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    // A long title gets a smaller font rather than being cut at the picture's edge.
    let title_size = 24.0f64.min(1700.0 / title.chars().count().max(1) as f64);
    let root = root.titled(title, ("sans-serif", title_size))?;
    let (top, bottom) = root.split_vertically(370);
    Ok((root, top, bottom))
}

/// A panel's chart with linear axes, speed (m/s) across and a value up.
pub(crate) type SpeedChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The chart of one panel of a two-panel plot ([`titled_panels`]): `speeds` across and
/// `values` up (each as low, high), the mesh drawn and its axes labelled.
pub(crate) fn speed_chart<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    speeds: (f64, f64),
    values: (f64, f64),
    speed_label: &str,
    value_label: &str,
) -> Result<SpeedChart<'a, 'b>, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(72)
        .build_cartesian_2d(speeds.0..speeds.1, values.0..values.1)?;
    chart
        .configure_mesh()
        .x_desc(speed_label)
        .y_desc(value_label)
        .label_style(("sans-serif", 16))
        .draw()?;
    Ok(chart)
}

fn draw(
    path: &Path,
    result: &FlutterResult,
    labels: &SweepLabels,
) -> Result<(), Box<dyn std::error::Error>> {
    let (root, top, bottom) = titled_panels(path, &labels.title)?;
    let points = &result.points;
    let speeds = padded_range(points.iter().map(|p| p.speed), false);
    let critical = result.critical();
    let panels = [
        (
            top,
            &labels.growth_axis,
            points
                .iter()
                .map(|p| (p.speed, p.stability.growth_rate_per_s, p.from_sweep))
                .collect::<Vec<_>>(),
            critical.map(|(u, _)| (u, 0.0)),
        ),
        (
            bottom,
            &labels.frequency_axis,
            points
                .iter()
                .map(|p| (p.speed, p.stability.frequency_rad_s, p.from_sweep))
                .collect::<Vec<_>>(),
            critical,
        ),
    ];
    for (area, y_label, series, marker) in panels {
        let values = padded_range(
            series.iter().map(|s| s.1),
            marker.is_some_and(|m| m.1 == 0.0),
        );
        let mut chart = speed_chart(&area, speeds, values, &labels.speed_axis, y_label)?;
        if values.0 < 0.0 && values.1 > 0.0 {
            chart.draw_series(LineSeries::new(
                [(speeds.0, 0.0), (speeds.1, 0.0)],
                BLACK.mix(0.4),
            ))?;
        }
        chart.draw_series(LineSeries::new(
            series.iter().map(|s| (s.0, s.1)),
            BLUE.stroke_width(2),
        ))?;
        chart.draw_series(series.iter().map(|&(u, v, from_sweep)| {
            let style = if from_sweep {
                BLUE.filled()
            } else {
                RED.filled()
            };
            Circle::new((u, v), 4, style)
        }))?;
        if let Some((u, v)) = marker {
            chart.draw_series(LineSeries::new(
                [(u, values.0), (u, values.1)],
                RED.mix(0.6).stroke_width(1),
            ))?;
            chart.draw_series([Cross::new((u, v), 8, RED.stroke_width(2))])?;
        }
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::flutter_search::{Boundary, Stability, SweepPoint};

    #[test]
    fn draws_a_png_of_the_sweep() {
        let points = (0..6)
            .map(|i| SweepPoint {
                speed: 100.0 + 20.0 * i as f64,
                stability: Stability {
                    growth_rate_per_s: -2.0 + i as f64,
                    frequency_rad_s: 70.0 - i as f64,
                },
                from_sweep: true,
            })
            .collect();
        let result = FlutterResult {
            points,
            boundary: Boundary::Found {
                speed: 140.0,
                frequency_rad_s: 68.0,
                bracket: (140.0, 140.0),
            },
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.png");
        let labels = SweepLabels {
            title: "test".into(),
            speed_axis: "U (m/s)".into(),
            growth_axis: "sigma (1/s)".into(),
            frequency_axis: "omega (rad/s)".into(),
        };
        plot_flutter_sweep(&path, &result, &labels).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }
}

//! V-g and V-f diagrams of every mode of a linear flutter analysis, as a PNG.

use crate::analysis::linear_flutter::LinearFlutterResult;
use crate::analysis::sweep_plot::{
    padded_range, speed_chart, titled_panels, write_png_atomically, PlotError,
};
use plotters::prelude::*;
use std::path::Path;

/// Draw g = 2 sigma / omega (top) and omega (bottom) of every mode against speed, one colour per
/// mode, the crossings marked; written atomically to `path` (.png).
pub fn plot_vg(path: &Path, result: &LinearFlutterResult, title: &str) -> Result<(), PlotError> {
    if result.points.len() < 2 {
        return Err(PlotError {
            path: path.display().to_string(),
            reason: "a V-g diagram needs at least two speeds".into(),
        });
    }
    write_png_atomically(path, |tmp| draw(tmp, result, title))
}

fn draw(
    path: &Path,
    result: &LinearFlutterResult,
    title: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let (root, top, bottom) = titled_panels(path, title)?;
    let points = &result.points;
    let speeds = (points[0].speed_m_s, points[points.len() - 1].speed_m_s);
    let modes = points[0].roots.len();
    type Pick = fn(&crate::analysis::linear_flutter::ModeRoot) -> f64;
    let panels: [(DrawingArea<BitMapBackend, _>, &str, Pick, bool); 2] = [
        (top, "damping g = 2 sigma / omega", |r| r.damping_g(), true),
        (bottom, "frequency omega (rad/s)", |r| r.omega_rad_s, false),
    ];
    for (area, y_label, pick, is_damping) in panels {
        let all = points.iter().flat_map(|p| p.roots.iter().map(pick));
        let values = padded_range(all.filter(|v| v.is_finite()), true);
        let mut chart = speed_chart(&area, speeds, values, "U (m/s)", y_label)?;
        if is_damping {
            chart.draw_series(LineSeries::new(
                [(speeds.0, 0.0), (speeds.1, 0.0)],
                BLACK.mix(0.4),
            ))?;
        }
        for mode in 0..modes {
            let colour = Palette99::pick(mode).to_rgba();
            chart
                .draw_series(LineSeries::new(
                    points
                        .iter()
                        .map(|p| (p.speed_m_s, pick(&p.roots[mode])))
                        .filter(|(_, v)| v.is_finite()),
                    colour.stroke_width(2),
                ))?
                .label(format!(
                    "mode {} ({:.1} rad/s in vacuo)",
                    mode + 1,
                    result.in_vacuo_rad_s[mode]
                ))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2))
                });
        }
        for crossing in &result.crossings {
            let y = if is_damping {
                0.0
            } else {
                crossing.frequency_rad_s
            };
            chart.draw_series([Cross::new((crossing.speed_m_s, y), 9, RED.stroke_width(3))])?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

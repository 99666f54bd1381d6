//! The wing and its wake as a PNG: an oblique 3-D projection of every panel set, each panel
//! filled by its ring circulation (the still picture beside the VTK series, as the paper's
//! Figs. 12-13).
//!
//! Panels are drawn far to near (painter's algorithm), which is exact for the non-intersecting
//! sheets of a wing and its wake seen from above. The colour scale is diverging and symmetric
//! about zero: blue for negative circulation, white for none, red for positive.

use crate::analysis::sweep_plot::{write_png_atomically, PlotError};
use crate::analysis::vtk::PanelSet;
use crate::vlm::{LatticeGrid, UnsteadySolver};
use plotters::prelude::*;
use std::path::Path;

/// Where the picture is seen from: the direction toward the viewer, by azimuth about the
/// vertical axis z from the downstream axis x, and elevation above the x-y plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObliqueView {
    /// Azimuth (degrees, from +x toward +y).
    pub azimuth_deg: f64,
    /// Elevation (degrees, positive from above).
    pub elevation_deg: f64,
}

impl Default for ObliqueView {
    /// From above, ahead of the wing and to its left (the -y side): the wake trails away.
    fn default() -> Self {
        ObliqueView {
            azimuth_deg: 225.0,
            elevation_deg: 25.0,
        }
    }
}

/// Screen axes of a view: right and up in the picture, and the direction toward the viewer.
struct Camera {
    right: [f64; 3],
    up: [f64; 3],
    toward_viewer: [f64; 3],
}

impl Camera {
    fn new(view: ObliqueView) -> Self {
        let (az, el) = (
            view.azimuth_deg.to_radians(),
            view.elevation_deg.to_radians(),
        );
        Camera {
            right: [-az.sin(), az.cos(), 0.0],
            up: [-el.sin() * az.cos(), -el.sin() * az.sin(), el.cos()],
            toward_viewer: [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()],
        }
    }

    fn project(&self, p: &[f64; 3]) -> (f64, f64) {
        (dot(&self.right, p), dot(&self.up, p))
    }

    fn depth(&self, p: &[f64; 3]) -> f64 {
        dot(&self.toward_viewer, p)
    }
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Draw the wing (its bound lattices, mirrored when the case is symmetric) and its wake as
/// `solver` holds them now, seen from `view`, into a PNG at `path` (see [`plot_panel_sets`]).
/// With `near_wake_rows`, only that many ring rows of each wake sheet, those nearest the
/// trailing edge, are drawn: an untruncated wake is hundreds of chords long, and drawn whole it
/// shrinks the wing to a dot.
pub fn plot_wing_and_wake(
    path: &Path,
    solver: &UnsteadySolver,
    title: &str,
    view: ObliqueView,
    near_wake_rows: Option<usize>,
) -> Result<(), PlotError> {
    let with_images = |grids: Vec<LatticeGrid>| {
        let mut parts: Vec<PanelSet> = grids.iter().map(PanelSet::from_grid).collect();
        if solver.config().symmetry {
            let images: Vec<PanelSet> = parts.iter().map(PanelSet::mirrored).collect();
            parts.extend(images);
        }
        parts
    };
    plot_panel_sets(
        path,
        &with_images(solver.bound_lattice()),
        &with_images(
            solver
                .wake_lattice()
                .into_iter()
                .map(|sheet| match near_wake_rows {
                    Some(rows) => near_wake(sheet, rows),
                    None => sheet,
                })
                .collect(),
        ),
        title,
        view,
    )
}

/// The first `ring_rows` rows of rings of a wake sheet (row 0 on the trailing edge).
fn near_wake(mut sheet: LatticeGrid, ring_rows: usize) -> LatticeGrid {
    let node_rows = sheet.rows.min(ring_rows + 1);
    sheet.nodes.truncate(node_rows * sheet.cols);
    sheet
        .gamma
        .truncate(node_rows.saturating_sub(1) * (sheet.cols - 1));
    sheet.rows = node_rows;
    sheet
}

/// Draw `wing` and `wake` panel sets seen from `view` into a PNG at `path`, written
/// atomically, with `title` above and a circulation colour bar (m^2/s) beside. Wing panels
/// are outlined in black, wake panels in light grey.
pub fn plot_panel_sets(
    path: &Path,
    wing: &[PanelSet],
    wake: &[PanelSet],
    title: &str,
    view: ObliqueView,
) -> Result<(), PlotError> {
    let panels = gather_panels(wing, wake, &Camera::new(view)).map_err(|reason| PlotError {
        path: path.display().to_string(),
        reason,
    })?;
    write_png_atomically(path, |tmp| draw(tmp, &panels, title))
}

/// One panel projected: its corners on the screen, depth and circulation.
struct ScreenPanel {
    corners: [(f64, f64); 4],
    depth: f64,
    circulation: f64,
    on_wing: bool,
}

/// Every panel projected and sorted far to near; an error for bad indices or numbers.
fn gather_panels(
    wing: &[PanelSet],
    wake: &[PanelSet],
    camera: &Camera,
) -> Result<Vec<ScreenPanel>, String> {
    let mut panels = Vec::new();
    let parts = wing
        .iter()
        .map(|s| (s, true))
        .chain(wake.iter().map(|s| (s, false)));
    for (part, (set, on_wing)) in parts.enumerate() {
        for (cell, (quad, &circulation)) in set.quads.iter().zip(&set.circulation).enumerate() {
            let corners = quad.map(|i| set.points.get(i));
            let [Some(a), Some(b), Some(c), Some(d)] = corners else {
                return Err(format!(
                    "panel set {part}, panel {cell}: node index out of range"
                ));
            };
            let nodes = [a, b, c, d];
            if !circulation.is_finite()
                || nodes.iter().flat_map(|p| p.iter()).any(|x| !x.is_finite())
            {
                return Err(format!("panel set {part}, panel {cell}: non-finite value"));
            }
            panels.push(ScreenPanel {
                corners: nodes.map(|p| camera.project(p)),
                depth: nodes.iter().map(|p| camera.depth(p)).sum::<f64>() / 4.0,
                circulation,
                on_wing,
            });
        }
    }
    if panels.is_empty() {
        return Err("no panels to draw".into());
    }
    panels.sort_by(|a, b| a.depth.total_cmp(&b.depth));
    Ok(panels)
}

/// Diverging colour for `value` in [-1, 1]: blue, white at 0, red.
fn diverging(value: f64) -> RGBColor {
    let v = value.clamp(-1.0, 1.0);
    let fade = |full: u8, t: f64| (255.0 + (f64::from(full) - 255.0) * t).round() as u8;
    if v >= 0.0 {
        RGBColor(fade(180, v), fade(20, v), fade(30, v))
    } else {
        RGBColor(fade(20, -v), fade(60, -v), fade(170, -v))
    }
}

fn draw(
    path: &Path,
    panels: &[ScreenPanel],
    title: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let (mut u0, mut u1, mut v0, mut v1) = panels.iter().flat_map(|p| p.corners).fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(u0, u1, v0, v1), (u, v)| (u0.min(u), u1.max(u), v0.min(v), v1.max(v)),
    );
    let pad = 0.03 * (u1 - u0).max(v1 - v0).max(1e-9);
    (u0, u1, v0, v1) = (u0 - pad, u1 + pad, v0 - pad, v1 + pad);
    // Equal scales on both screen axes: the picture's height follows the scene's shape.
    let plot_width = 1200u32;
    let aspect = ((v1 - v0) / (u1 - u0)).clamp(0.25, 1.2);
    let plot_height = (f64::from(plot_width) * aspect) as u32;
    let scale = (u1 - u0) / f64::from(plot_width);
    let centre = 0.5 * (v0 + v1);
    let (v0, v1) = (
        centre - 0.5 * scale * f64::from(plot_height),
        centre + 0.5 * scale * f64::from(plot_height),
    );
    let bar_width = 150u32;
    let root =
        BitMapBackend::new(path, (plot_width + bar_width, plot_height + 50)).into_drawing_area();
    root.fill(&WHITE)?;
    // A long title gets a smaller font rather than being cut at the picture's edge.
    let title_size = 22.0f64.min(2900.0 / title.chars().count().max(1) as f64);
    let root = root.titled(title, ("sans-serif", title_size))?;
    let (scene, bar) = root.split_horizontally(plot_width);
    let mut chart = ChartBuilder::on(&scene).build_cartesian_2d(u0..u1, v0..v1)?;
    let g_max = panels
        .iter()
        .map(|p| p.circulation.abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    let (wing_edge, wake_edge) = (
        BLACK.stroke_width(2),
        RGBColor(90, 90, 90).mix(0.35).stroke_width(1),
    );
    for p in panels {
        let corners = p.corners.to_vec();
        chart.draw_series([Polygon::new(
            corners.clone(),
            diverging(p.circulation / g_max).filled(),
        )])?;
        let mut outline = corners;
        outline.push(p.corners[0]);
        let edge = if p.on_wing { wing_edge } else { wake_edge };
        chart.draw_series([PathElement::new(outline, edge)])?;
    }
    draw_colour_bar(&bar, g_max)?;
    root.present()?;
    Ok(())
}

/// A vertical colour bar from -g_max to +g_max (m^2/s) with its label.
fn draw_colour_bar(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    g_max: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(30)
        .margin_bottom(30)
        .margin_right(20)
        .y_label_area_size(70)
        .caption("G (m^2/s)", ("sans-serif", 16))
        .build_cartesian_2d(0.0..1.0, -g_max..g_max)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .disable_y_mesh()
        .y_labels(7)
        .y_label_formatter(&|v| format!("{v:.3}"))
        .label_style(("sans-serif", 14))
        .draw()?;
    let steps = 100;
    chart.draw_series((0..steps).map(|i| {
        let (lo, hi) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
        let (g_lo, g_hi) = ((2.0 * lo - 1.0) * g_max, (2.0 * hi - 1.0) * g_max);
        Rectangle::new(
            [(0.0, g_lo), (1.0, g_hi)],
            // The band's middle, (lo + hi) / 2, mapped from 0..1 to -1..1.
            diverging(lo + hi - 1.0).filled(),
        )
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(z: f64, circulation: f64) -> PanelSet {
        PanelSet {
            points: vec![[0.0, 0.0, z], [0.0, 1.0, z], [1.0, 1.0, z], [1.0, 0.0, z]],
            quads: vec![[0, 1, 2, 3]],
            circulation: vec![circulation],
            pressure_jump: vec![0.0],
        }
    }

    #[test]
    fn draws_a_png_and_sorts_far_to_near() {
        let (wing, wake) = ([square(1.0, 2.0)], [square(0.0, -1.0)]);
        let camera = Camera::new(ObliqueView::default());
        let panels = gather_panels(&wing, &wake, &camera).unwrap();
        // Seen from above, the lower square is farther and drawn first.
        assert_eq!(panels[0].circulation, -1.0);
        assert!(!panels[0].on_wing && panels[1].on_wing);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("wake.png");
        plot_panel_sets(&path, &wing, &wake, "test", ObliqueView::default()).unwrap();
        assert_eq!(&std::fs::read(&path).unwrap()[1..4], b"PNG");
    }

    #[test]
    fn bad_panels_are_refused() {
        let mut bad = square(0.0, 1.0);
        bad.quads[0][2] = 9;
        let dir = tempfile::tempdir().unwrap();
        let e = plot_panel_sets(
            &dir.path().join("x.png"),
            &[bad],
            &[],
            "t",
            ObliqueView::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        let nan = square(0.0, f64::NAN);
        assert!(gather_panels(&[], &[nan], &Camera::new(ObliqueView::default())).is_err());
    }

    #[test]
    fn the_near_wake_keeps_the_rows_behind_the_trailing_edge() {
        let (rows, cols) = (5, 3);
        let sheet = LatticeGrid {
            surface: "wing".into(),
            rows,
            cols,
            nodes: (0..rows * cols).map(|k| [k as f64, 0.0, 0.0]).collect(),
            gamma: (0..(rows - 1) * (cols - 1)).map(|k| k as f64).collect(),
            pressure_jump_pa: Vec::new(),
        };
        let near = near_wake(sheet.clone(), 2);
        assert_eq!((near.rows, near.nodes.len()), (3, 9));
        assert_eq!(near.gamma, [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(near.nodes[8], [8.0, 0.0, 0.0]);
        assert_eq!(near_wake(sheet.clone(), 10), sheet);
    }

    #[test]
    fn colour_scale_is_white_at_zero_and_saturates() {
        assert_eq!(diverging(0.0), RGBColor(255, 255, 255));
        assert_eq!(diverging(1.0), diverging(3.0));
        assert_eq!(diverging(-1.0), RGBColor(20, 60, 170));
    }
}

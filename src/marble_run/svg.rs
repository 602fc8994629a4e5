//! An SVG picture of one marble run: the boxes (green once hit, red otherwise, with their
//! index), the platforms (numbered in the order they were placed), the marble's path, and the
//! points where the marble hit a box (where the next platform appeared).

use super::domain::MarbleRun;
use plotters::prelude::*;

/// Pixels per metre of the picture.
const SCALE: f64 = 70.0;
/// Margin around the scene, in pixels.
const MARGIN: u32 = 10;

/// Draws the run of `theta` in `domain` as an SVG document, with `title` at the top left.
pub fn render(domain: &MarbleRun, theta: &[f64], title: &str) -> Result<String, String> {
    let task = domain.task();
    let o = domain.observe(theta);
    let b = task.bounds;
    let width = ((b.x_max - b.x_min) * SCALE) as u32 + 2 * MARGIN;
    let height = ((b.y_max - b.y_min) * SCALE) as u32 + 2 * MARGIN;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| format!("drawing the SVG failed: {e}");
        root.fill(&WHITE).map_err(err)?;
        let chart = ChartBuilder::on(&root)
            .margin(MARGIN)
            .build_cartesian_2d(b.x_min..b.x_max, b.y_min..b.y_max)
            .map_err(err)?;
        let area = chart.plotting_area();
        let frame = Rectangle::new(
            [(b.x_min, b.y_min), (b.x_max, b.y_max)],
            BLACK.stroke_width(1),
        );
        area.draw(&frame).map_err(err)?;
        let hit_colour = RGBColor(46, 160, 67);
        let miss_colour = RGBColor(214, 39, 40);
        let font = ("sans-serif", 14).into_font();
        for (i, spec) in task.boxes.iter().enumerate() {
            let [cx, cy] = spec.center;
            let [hx, hy] = spec.half_extents;
            let colour = if o.is_hit(i) { hit_colour } else { miss_colour };
            area.draw(&Rectangle::new(
                [(cx - hx, cy - hy), (cx + hx, cy + hy)],
                colour.mix(0.8).filled(),
            ))
            .map_err(err)?;
            area.draw(&Text::new(
                format!("{i}"),
                (cx - 0.08, cy + 0.12),
                font.clone().color(&WHITE),
            ))
            .map_err(err)?;
        }
        for (k, p) in o.outcome.platforms.iter().enumerate() {
            if domain.is_parked(p) {
                continue;
            }
            let line = PathElement::new(
                vec![(p[0], p[1]), (p[2], p[3])],
                RGBColor(60, 60, 60).stroke_width(6),
            );
            area.draw(&line).map_err(err)?;
            let mid = (0.5 * (p[0] + p[2]), 0.5 * (p[1] + p[3]) + 0.35);
            area.draw(&Text::new(format!("p{k}"), mid, font.clone()))
                .map_err(err)?;
        }
        let path: Vec<(f64, f64)> = std::iter::once(task.marble_start)
            .chain(o.outcome.path.iter().copied())
            .map(|[x, y]| (x, y))
            .collect();
        area.draw(&PathElement::new(
            path,
            RGBColor(31, 119, 180).stroke_width(2),
        ))
        .map_err(err)?;
        let radius = (task.marble_radius * SCALE) as i32;
        let [sx, sy] = task.marble_start;
        area.draw(&Circle::new((sx, sy), radius, BLACK.filled()))
            .map_err(err)?;
        for &(step, _) in &o.hits {
            if let Some(&[x, y]) = o.outcome.path.get(step) {
                area.draw(&Circle::new((x, y), 4, RGBColor(255, 127, 14).filled()))
                    .map_err(err)?;
            }
        }
        let caption = format!(
            "{title}: {} of {} boxes hit",
            o.hit_count(),
            task.boxes.len()
        );
        area.draw(&Text::new(caption, (b.x_min + 0.15, b.y_max - 0.1), font))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

//! An SVG picture of one password-locomotion run, seen from above (a projection on the
//! ground): the walls around the target (solid while closed, faint once the password opened
//! them), the buttons with their numbers (green once pressed), the target, the torso's path,
//! the robot's pose (its eight links, shading from light to dark with time) every
//! [`password_locomotion_traced::POSE_EVERY`] steps, and the presses numbered in order.

use super::domain::PasswordDomain;
use plotters::prelude::*;

/// Pixels per metre of the picture.
const SCALE: f64 = 100.0;
/// Margin around the picture, in pixels.
const MARGIN: u32 = 10;

/// Draws the run of `theta` in `domain` as an SVG document, with `title` at the top left.
pub fn render(domain: &PasswordDomain, theta: &[f64], title: &str) -> Result<String, String> {
    let task = domain.task();
    let o = domain.observe(theta);
    let [x0, y0, x1, y1] = task.view;
    let (w, h) = (x1 - x0, y1 - y0);
    let width = (w * SCALE) as u32 + 2 * MARGIN;
    let height = (h * SCALE) as u32 + 2 * MARGIN;
    let px = |metres: f64| (metres * SCALE).round() as i32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| format!("drawing the SVG failed: {e}");
        root.fill(&WHITE).map_err(err)?;
        let chart = ChartBuilder::on(&root)
            .margin(MARGIN)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let area = chart.plotting_area();
        area.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
            .map_err(err)?;
        let font = ("sans-serif", 15).into_font();

        // The target and its walls.
        let [tx, ty] = task.target;
        area.draw(&Circle::new(
            (tx, ty),
            px(task.target_radius),
            RGBColor(250, 204, 21).filled(),
        ))
        .map_err(err)?;
        let (e, t) = (task.enclosure_half, task.wall_half_thickness);
        let wall_colour = if o.opened_at.is_some() {
            RGBColor(30, 64, 175).mix(0.15)
        } else {
            RGBColor(30, 64, 175).mix(0.9)
        };
        for (cx, cy, hx, hy) in [
            (tx, ty - e, e + t, t),
            (tx, ty + e, e + t, t),
            (tx - e, ty, t, e + t),
            (tx + e, ty, t, e + t),
        ] {
            area.draw(&Rectangle::new(
                [(cx - hx, cy - hy), (cx + hx, cy + hy)],
                wall_colour.filled(),
            ))
            .map_err(err)?;
        }

        // The buttons.
        let pressed = RGBColor(46, 160, 67);
        let unpressed = RGBColor(214, 39, 40);
        for (i, &[bx, by]) in task.buttons.iter().enumerate() {
            let colour = if o.presses.iter().any(|&(_, b)| b == i) {
                pressed
            } else {
                unpressed
            };
            area.draw(&Circle::new(
                (bx, by),
                px(task.button_radius),
                colour.mix(0.75).filled(),
            ))
            .map_err(err)?;
            area.draw(&Text::new(
                format!("{i}"),
                (bx - 0.08, by + 0.14),
                font.clone().color(&WHITE),
            ))
            .map_err(err)?;
        }

        // The robot's poses, light (early) to dark (late), then the torso's path.
        let count = o.outcome.poses.len().max(1) as f64;
        for (k, (_, links)) in o.outcome.poses.iter().enumerate() {
            let shade = (200.0 - 160.0 * k as f64 / count) as u8;
            let colour = RGBColor(shade, shade, shade);
            for [a, b] in links {
                area.draw(&PathElement::new(
                    vec![(a[0], a[1]), (b[0], b[1])],
                    colour.stroke_width(3),
                ))
                .map_err(err)?;
            }
        }
        let torso: Vec<(f64, f64)> = std::iter::once(task.start)
            .chain(o.outcome.path.iter().copied())
            .map(|[x, y]| (x, y))
            .collect();
        area.draw(&PathElement::new(
            torso,
            RGBColor(126, 34, 206).stroke_width(2),
        ))
        .map_err(err)?;
        let [sx, sy] = task.start;
        area.draw(&Circle::new((sx, sy), 5, BLACK.filled()))
            .map_err(err)?;
        for (k, &(step, _)) in o.presses.iter().enumerate() {
            if let Some(&[x, y]) = o.outcome.path.get(step) {
                area.draw(&Circle::new((x, y), 4, RGBColor(255, 127, 14).filled()))
                    .map_err(err)?;
                area.draw(&Text::new(
                    format!("{}", k + 1),
                    (x + 0.12, y - 0.1),
                    font.clone(),
                ))
                .map_err(err)?;
            }
        }

        let order: Vec<String> = o.presses.iter().map(|&(_, b)| b.to_string()).collect();
        let password: Vec<String> = task.password.iter().map(usize::to_string).collect();
        let status = match (o.opened_at, o.outcome.reached_at) {
            (_, Some(t)) => format!("target reached at step {t}"),
            (Some(t), None) => format!("walls opened at step {t}, target not reached"),
            (None, None) => "walls closed".to_string(),
        };
        let caption = format!(
            "{title}: password {}, presses {}; {status}",
            password.join("-"),
            if order.is_empty() {
                "none".to_string()
            } else {
                order.join("-")
            }
        );
        area.draw(&Text::new(caption, (x0 + 0.1, y1 - 0.1), font))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

//! A picture of a run (plotters' SVG backend; text is written as SVG `<text>`, so no font
//! library is needed): the walls with their obstacle indices, the route, the start, the goal
//! region, the marble's path up to the goal, and its wall contacts numbered in order.

use super::run::Run;
use marble_maze_traced::Maze;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Pixels per unit of length.
const SCALE: f64 = 80.0;
/// Margin around the maze, in pixels.
const MARGIN: f64 = 30.0;
/// Height of the caption band, in pixels.
const CAPTION: f64 = 40.0;

/// Contacts as the picture numbers them: `(step, obstacle)` of the first step of every
/// contact, where a contact is a run of consecutive steps touching the same obstacle; up to the
/// step the goal is reached.
pub fn contacts(run: &Run) -> Vec<(usize, usize)> {
    let end = run.goal_at.unwrap_or(usize::MAX);
    let mut out: Vec<(usize, usize)> = Vec::new();
    let mut last_step: Vec<Option<usize>> = Vec::new();
    for &(t, i) in run.hits.iter().filter(|(t, _)| *t <= end) {
        if last_step.len() <= i {
            last_step.resize(i + 1, None);
        }
        let continues = last_step[i].is_some_and(|s| s + 1 >= t);
        last_step[i] = Some(t);
        if !continues {
            out.push((t, i));
        }
    }
    out
}

/// Renders `run` on `maze` as an SVG document, with `caption` above the maze.
pub fn render(maze: &Maze, run: &Run, caption: &str) -> Result<String, String> {
    let (_, hi) = maze.bounds();
    let pad = maze.wall_thickness;
    let (x0, y1) = (-pad, hi[1] + pad);
    let width = ((hi[0] + 2.0 * pad) * SCALE + 2.0 * MARGIN).ceil() as u32;
    let height = ((hi[1] + 2.0 * pad) * SCALE + 2.0 * MARGIN + CAPTION).ceil() as u32;
    let px = |p: [f64; 2]| -> (i32, i32) {
        (
            (MARGIN + (p[0] - x0) * SCALE).round() as i32,
            (CAPTION + MARGIN + (y1 - p[1]) * SCALE).round() as i32,
        )
    };
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        draw(&root, maze, run, caption, &px).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;
type DrawResult =
    Result<(), DrawingAreaErrorKind<<SVGBackend<'static> as DrawingBackend>::ErrorType>>;

fn draw(
    root: &Area<'_>,
    maze: &Maze,
    run: &Run,
    caption: &str,
    px: &dyn Fn([f64; 2]) -> (i32, i32),
) -> DrawResult {
    fn centred(size: f64, colour: &'static RGBColor) -> TextStyle<'static> {
        TextStyle::from(("sans-serif", size).into_font())
            .pos(Pos::new(HPos::Center, VPos::Center))
            .color(colour)
    }
    root.fill(&WHITE)?;
    root.draw(&Text::new(
        caption.to_owned(),
        (MARGIN as i32, (CAPTION / 2.0) as i32),
        TextStyle::from(("sans-serif", 16.0).into_font())
            .pos(Pos::new(HPos::Left, VPos::Center))
            .color(&BLACK),
    ))?;

    // The corridor route through the cell centres.
    let route: Vec<(i32, i32)> = maze.waypoints().into_iter().map(px).collect();
    root.draw(&PathElement::new(
        route,
        ShapeStyle::from(&RGBColor(200, 200, 200)).stroke_width(2),
    ))?;

    // Goal region and start.
    let goal_r = (maze.goal_radius * SCALE).round() as i32;
    root.draw(&Circle::new(
        px(maze.goal),
        goal_r,
        ShapeStyle::from(&RGBColor(250, 210, 40).mix(0.6)).filled(),
    ))?;
    root.draw(&Circle::new(
        px(maze.goal),
        goal_r,
        ShapeStyle::from(&RGBColor(200, 150, 0)).stroke_width(2),
    ))?;
    let marble_r = (maze.radius * SCALE).round() as i32;
    root.draw(&Circle::new(
        px(maze.start),
        marble_r,
        ShapeStyle::from(&RGBColor(120, 60, 160).mix(0.35)).filled(),
    ))?;

    // Walls, labelled with their obstacle index; the ones the marble touched darker.
    let order = contacts(run);
    for (j, o) in maze.obstacles.iter().enumerate() {
        let touched = order.iter().any(|&(_, i)| i == j);
        let fill = if touched {
            RGBColor(40, 80, 150)
        } else {
            RGBColor(110, 150, 210)
        };
        root.draw(&Rectangle::new(
            [px([o.min()[0], o.max()[1]]), px([o.max()[0], o.min()[1]])],
            ShapeStyle::from(&fill).filled(),
        ))?;
        root.draw(&Text::new(
            format!("{j}"),
            px(o.center),
            centred(12.0, &WHITE),
        ))?;
    }

    // The marble's path up to the goal (or the horizon).
    let end = run.goal_at.map_or(run.positions.len(), |t| t + 2);
    let path: Vec<(i32, i32)> = run.positions[..end.min(run.positions.len())]
        .iter()
        .map(|&p| px(p))
        .collect();
    root.draw(&PathElement::new(
        path,
        ShapeStyle::from(&RGBColor(120, 60, 160)).stroke_width(2),
    ))?;
    if let Some(&last) = run.positions[..end.min(run.positions.len())].last() {
        root.draw(&Circle::new(
            px(last),
            marble_r,
            ShapeStyle::from(&RGBColor(120, 60, 160)).stroke_width(2),
        ))?;
    }

    // Contacts, numbered in order.
    for (n, &(t, _)) in order.iter().enumerate() {
        let at = px(run.positions[(t + 1).min(run.positions.len() - 1)]);
        root.draw(&Circle::new(
            at,
            9,
            ShapeStyle::from(&RGBColor(220, 60, 40)).filled(),
        ))?;
        root.draw(&Text::new(format!("{}", n + 1), at, centred(11.0, &WHITE)))?;
    }
    Ok(())
}

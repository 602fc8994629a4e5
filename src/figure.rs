//! Figure 5 of the paper from benchmark results: for each case study, the success rate (the
//! cumulative count of tasks solved by each time) and the progress (the median across tasks of
//! each method's best progress so far, with a 95% confidence interval of the median shaded),
//! against planning time, one line per method.
//!
//! The input is the JSON lines the bench binaries write (`--out`): one record per (method,
//! task) with `solved`, `elapsed_s`, `budget_s`, the final `progress` and, where the method
//! reports it, `progress_series` (`[[seconds, progress], ...]`, the best progress at each
//! improvement). A record without a series counts as progress 0 until `elapsed_s` and its
//! final progress from then on. Records without `method` are the planner's (`"pylic"`); the
//! marble maze's records name their task `maze`.

use plotters::prelude::*;
use serde::Deserialize;

/// One method's run on one task, as a bench binary records it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct RunRecord {
    /// The method: `pylic`, `cmaes`, `cem`, ...
    #[serde(default = "planner_method")]
    pub method: String,
    /// The task (benchmark maze or marble-run task) number.
    #[serde(alias = "maze")]
    pub task: u64,
    /// The planner (or baseline) seed, where the record says (sweep-harness files); with
    /// several seeds each task counts once per seed.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Whether the task was solved within the budget.
    pub solved: bool,
    /// Wall-clock seconds until it was solved, or until the run stopped.
    pub elapsed_s: f64,
    /// The per-task budget in seconds.
    pub budget_s: f64,
    /// The best progress reached, in `[0, 1]`, when the record says.
    #[serde(default)]
    pub progress: Option<f64>,
    /// Boxes hit at best (marble-run records), for a record without `progress`.
    #[serde(default)]
    pub best_hits: Option<f64>,
    /// Boxes of the task (marble-run records).
    #[serde(default)]
    pub boxes: Option<f64>,
    /// Best progress over time, `(seconds, progress)`, in time order.
    #[serde(default)]
    pub progress_series: Vec<(f64, f64)>,
}

fn planner_method() -> String {
    "pylic".to_string()
}

impl RunRecord {
    /// The best progress reached: `progress` if recorded, else boxes hit over boxes, else 1 for
    /// a solved task and 0 otherwise.
    pub fn final_progress(&self) -> f64 {
        match (self.progress, self.best_hits, self.boxes) {
            (Some(p), _, _) => p,
            (None, Some(h), Some(b)) if b > 0.0 => h / b,
            _ => f64::from(u8::from(self.solved)),
        }
    }

    /// The best progress reached by time `t` (seconds).
    pub fn progress_at(&self, t: f64) -> f64 {
        if self.progress_series.is_empty() {
            return if t >= self.elapsed_s {
                self.final_progress()
            } else {
                0.0
            };
        }
        self.progress_series
            .iter()
            .take_while(|(s, _)| *s <= t)
            .map(|&(_, p)| p)
            .fold(0.0, f64::max)
    }
}

/// One case study's panel pair: its name and the records of every method on its tasks.
#[derive(Clone, Debug)]
pub struct CaseStudy {
    /// Shown above the panels, e.g. "Marble maze".
    pub name: String,
    /// The records, any methods, any order.
    pub runs: Vec<RunRecord>,
}

impl CaseStudy {
    /// The methods present, in order of first appearance.
    pub fn methods(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for r in &self.runs {
            if !out.contains(&r.method) {
                out.push(r.method.clone());
            }
        }
        out
    }

    /// Where the time axis ends: the smallest of the methods' budgets (each method's largest),
    /// so that no method is drawn past the time it was given.
    pub fn budget(&self) -> f64 {
        self.methods()
            .iter()
            .map(|m| self.of(m).map(|r| r.budget_s).fold(0.0, f64::max))
            .fold(f64::INFINITY, f64::min)
            .min(self.runs.iter().map(|r| r.budget_s).fold(0.0, f64::max))
    }

    fn of<'a>(&'a self, method: &'a str) -> impl Iterator<Item = &'a RunRecord> + 'a {
        self.runs.iter().filter(move |r| r.method == method)
    }

    /// How many of `method`'s tasks were solved by time `t`.
    pub fn solved_by(&self, method: &str, t: f64) -> usize {
        self.of(method)
            .filter(|r| r.solved && r.elapsed_s <= t)
            .count()
    }

    /// The median across `method`'s tasks of the progress at time `t`, with a 95% interval.
    pub fn progress_at(&self, method: &str, t: f64) -> MedianInterval {
        let values: Vec<f64> = self.of(method).map(|r| r.progress_at(t)).collect();
        median_interval(&values)
    }
}

/// A median with a distribution-free 95% confidence interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MedianInterval {
    /// Lower end of the interval.
    pub low: f64,
    /// The median.
    pub median: f64,
    /// Upper end of the interval.
    pub high: f64,
}

/// The median of `values` and the order-statistic 95% confidence interval of the median
/// (ranks `n/2 - 1.96·√n/2` and `1 + n/2 + 1.96·√n/2`, the normal approximation to the
/// binomial, rounded outwards and clamped to the sample);
/// all zero for no values. NaN values are treated as zero progress.
pub fn median_interval(values: &[f64]) -> MedianInterval {
    if values.is_empty() {
        return MedianInterval {
            low: 0.0,
            median: 0.0,
            high: 0.0,
        };
    }
    let mut v: Vec<f64> = values
        .iter()
        .map(|x| if x.is_nan() { 0.0 } else { *x })
        .collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    let half_width = 1.96 * (n as f64).sqrt() / 2.0;
    // 1-based ranks of the interval's ends
    let lo = ((n as f64 / 2.0 - half_width).floor() as isize).clamp(1, n as isize) as usize;
    let hi = ((1.0 + n as f64 / 2.0 + half_width).ceil() as isize).clamp(1, n as isize) as usize;
    MedianInterval {
        low: v[lo - 1].min(median),
        median,
        high: v[hi - 1].max(median),
    }
}

/// Points of the time axis: `samples` evenly spaced from 0 to `end`, plus the exact times at
/// which any record changes (so steps are drawn where they happen).
fn time_grid(case: &CaseStudy, end: f64, samples: usize) -> Vec<f64> {
    let mut t: Vec<f64> = (0..=samples)
        .map(|k| end * k as f64 / samples as f64)
        .collect();
    for r in &case.runs {
        t.push(r.elapsed_s);
        t.extend(r.progress_series.iter().map(|&(s, _)| s));
    }
    t.retain(|x| x.is_finite() && *x >= 0.0 && *x <= end);
    t.sort_by(f64::total_cmp);
    t.dedup();
    t
}

/// Colour of the `k`-th method (the planner first, in the paper's spirit).
fn colour(k: usize) -> RGBColor {
    const PALETTE: [RGBColor; 5] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
    ];
    PALETTE[k % PALETTE.len()]
}

/// Renders Figure 5 for `cases` as an SVG document: one row per case study, success rate on the
/// left and progress on the right.
pub fn render(cases: &[CaseStudy]) -> Result<String, String> {
    if cases.is_empty() {
        return Err("no case study to draw".into());
    }
    let (panel_w, panel_h) = (480u32, 300u32);
    // one colour per method name across all panels
    let mut names: Vec<String> = Vec::new();
    for m in cases.iter().flat_map(CaseStudy::methods) {
        if !names.contains(&m) {
            names.push(m);
        }
    }
    let colour_of = |m: &str| colour(names.iter().position(|n| n == m).unwrap_or(0));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (2 * panel_w, panel_h * cases.len() as u32))
            .into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| format!("drawing the SVG failed: {e}");
        root.fill(&WHITE).map_err(err)?;
        let rows = root.split_evenly((cases.len(), 2));
        for (i, case) in cases.iter().enumerate() {
            let end = case.budget().max(1e-3);
            let grid = time_grid(case, end, 200);
            let methods = case.methods();
            let tasks = methods
                .iter()
                .map(|m| case.of(m).count())
                .max()
                .unwrap_or(0);

            let mut chart = ChartBuilder::on(&rows[2 * i])
                .caption(format!("{}: success rate", case.name), ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(45)
                .build_cartesian_2d(0.0..end, 0.0..(tasks.max(1) as f64 * 1.05))
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("planning time (s)")
                .y_desc("tasks solved")
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_label_formatter(&|y| format!("{y:.0}"))
                .draw()
                .map_err(err)?;
            for m in &methods {
                let c = colour_of(m);
                let points: Vec<(f64, f64)> = grid
                    .iter()
                    .map(|&t| (t, case.solved_by(m, t) as f64))
                    .collect();
                chart
                    .draw_series(LineSeries::new(points, c.stroke_width(2)))
                    .map_err(err)?
                    .label(m.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(err)?;

            let mut chart = ChartBuilder::on(&rows[2 * i + 1])
                .caption(format!("{}: progress", case.name), ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(45)
                .build_cartesian_2d(0.0..end, 0.0..1.05)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("planning time (s)")
                .y_desc("median progress")
                .x_label_formatter(&|x| format!("{x:.0}"))
                .draw()
                .map_err(err)?;
            for m in &methods {
                let c = colour_of(m);
                let stats: Vec<(f64, MedianInterval)> =
                    grid.iter().map(|&t| (t, case.progress_at(m, t))).collect();
                let band: Vec<(f64, f64)> = stats
                    .iter()
                    .map(|(t, s)| (*t, s.high))
                    .chain(stats.iter().rev().map(|(t, s)| (*t, s.low)))
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(band, c.mix(0.15).filled())))
                    .map_err(err)?;
                chart
                    .draw_series(LineSeries::new(
                        stats.iter().map(|(t, s)| (*t, s.median)),
                        c.stroke_width(2),
                    ))
                    .map_err(err)?
                    .label(m.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(
        method: &str,
        task: u64,
        solved: bool,
        elapsed: f64,
        series: &[(f64, f64)],
    ) -> RunRecord {
        RunRecord {
            method: method.into(),
            task,
            solved,
            elapsed_s: elapsed,
            budget_s: 10.0,
            progress: series.last().map(|s| s.1),
            best_hits: None,
            boxes: None,
            progress_series: series.to_vec(),
            seed: None,
        }
    }

    #[test]
    fn records_of_both_bench_formats_parse() {
        let maze: RunRecord = serde_json::from_str(
            r#"{"maze":3,"solved":true,"stop":"Solved","elapsed_s":2.5,"calls":9,"progress":1.0,"budget_s":60.0}"#,
        )
        .unwrap();
        assert_eq!((maze.method.as_str(), maze.task), ("pylic", 3));
        let run: RunRecord = serde_json::from_str(
            r#"{"method":"cmaes","task":6,"solved":false,"elapsed_s":60.0,"budget_s":60.0,"progress_series":[[0.0,0.2],[3.0,0.8]]}"#,
        )
        .unwrap();
        assert_eq!(run.method, "cmaes");
        assert_eq!(run.progress_series, vec![(0.0, 0.2), (3.0, 0.8)]);
        let old: RunRecord = serde_json::from_str(
            r#"{"method":"cmaes","task":7,"boxes":6,"solved":false,"elapsed_s":60.0,"best_hits":5,"budget_s":60.0}"#,
        )
        .unwrap();
        assert_eq!(old.final_progress(), 5.0 / 6.0);
        let sweep: RunRecord = serde_json::from_str(
            r#"{"task":4,"method":"cem","seed":2,"budget":"60s","config":"ab","solved":true,"stop":"Solved","elapsed_s":1.5,"calls":9,"progress":1.0,"budget_s":60.0,"wall_s":1.6,"cpu_s":3.0,"host":"h","shard":"1/3"}"#,
        )
        .unwrap();
        assert_eq!(
            (sweep.task, sweep.seed, sweep.progress),
            (4, Some(2), Some(1.0))
        );
        assert_eq!((maze.seed, run.seed), (None, None));
        assert_eq!(
            (old.progress_at(59.0), old.progress_at(60.0)),
            (0.0, 5.0 / 6.0)
        );
    }

    #[test]
    fn progress_is_the_best_so_far_and_steps_without_a_series() {
        let r = record("cem", 1, false, 10.0, &[(0.0, 0.1), (2.0, 0.5), (4.0, 0.3)]);
        assert_eq!(r.progress_at(1.0), 0.1);
        assert_eq!(r.progress_at(2.0), 0.5);
        assert_eq!(r.progress_at(9.0), 0.5, "best so far, not last");
        let r = record("pylic", 1, true, 3.0, &[]);
        assert_eq!((r.progress_at(2.9), r.progress_at(3.0)), (0.0, 1.0));
    }

    #[test]
    fn success_counts_solved_tasks_by_time() {
        let case = CaseStudy {
            name: "toy".into(),
            runs: vec![
                record("pylic", 1, true, 1.0, &[]),
                record("pylic", 2, true, 5.0, &[]),
                record("pylic", 3, false, 10.0, &[]),
                record("cem", 1, true, 8.0, &[]),
            ],
        };
        assert_eq!(case.methods(), vec!["pylic", "cem"]);
        assert_eq!(case.solved_by("pylic", 0.5), 0);
        assert_eq!(case.solved_by("pylic", 5.0), 2);
        assert_eq!(case.solved_by("pylic", 10.0), 2);
        assert_eq!(case.solved_by("cem", 10.0), 1);
        assert_eq!(case.budget(), 10.0);
        let mut mixed = case.clone();
        mixed.runs[3].budget_s = 4.0;
        assert_eq!(
            mixed.budget(),
            4.0,
            "the axis ends at the smallest method budget"
        );
    }

    #[test]
    fn median_and_its_interval() {
        let m = median_interval(&[0.3, 0.1, 0.2]);
        assert_eq!(m.median, 0.2);
        assert!(m.low <= 0.2 && m.high >= 0.2);
        let m = median_interval(&[0.0, 1.0]);
        assert_eq!(m.median, 0.5);
        assert_eq!((m.low, m.high), (0.0, 1.0));
        // 25 values 0..24: median 12; ranks floor(12.5 - 4.9) = 7 and ceil(13.5 + 4.9) = 19
        // (1-based, rounded outwards), values 6 and 18
        let v: Vec<f64> = (0..25).map(f64::from).collect();
        let m = median_interval(&v);
        assert_eq!((m.low, m.median, m.high), (6.0, 12.0, 18.0));
        assert_eq!(median_interval(&[]).median, 0.0);
        assert_eq!(median_interval(&[f64::NAN]).median, 0.0);
    }

    #[test]
    fn renders_an_svg_with_every_method() {
        let case = CaseStudy {
            name: "Toy".into(),
            runs: vec![
                record("pylic", 1, true, 1.0, &[(0.0, 0.0), (1.0, 1.0)]),
                record("cem", 1, false, 10.0, &[(0.0, 0.0), (5.0, 0.4)]),
            ],
        };
        let svg = render(&[case.clone(), case]).unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("Toy: success rate") && svg.contains("Toy: progress"));
        assert!(
            svg.contains("\npylic\n") && svg.contains("\ncem\n"),
            "a legend entry per method"
        );
        assert!(render(&[]).is_err());
    }
}

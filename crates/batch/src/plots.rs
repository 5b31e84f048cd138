//! One SVG figure per scenario: the answer to "which plan?" at a glance.
//!
//! The figure has a row for the runs with a phantom suspect on top and one for the runs with
//! a real suspect below (a scenario whose suspect is never real has only the first), and one
//! panel per entry of [`PANELS`], each a metric of the table ([`crate::metric`]), captioned
//! and labelled from it. The legend and the row captions say what the plan letters and the
//! suspect mean in the scenario (`phantasis_runner::meaning`: on `occluded_intersection`
//! "A (ignores the occlusion)" and "a car on the cross street"):
//!
//! 1. the empirical distribution function of the maximum deceleration (m/s²) per plan, with
//!    the harsh-brake bound of 4.05 m/s² marked: a curve to the left brakes less;
//! 2. the collision rate (%) per plan with its Wilson 95 % interval (and `k/n` under the bar);
//! 3. the harsh-brake rate (%) per plan, likewise;
//! 4. the empirical distribution function of the time lost (s) per plan.
//!
//! The SVG backend of plotters writes text as `<text>` elements with an estimated layout (no
//! font is loaded) and integer pixel coordinates, so the file is a function of the rows only.
//! A distribution curve of more than [`CURVE_STEPS`] runs is drawn through that many
//! quantiles, which keeps the files small at any run count.

use std::path::Path;

use phantasis_model::Policy;
use phantasis_runner::metrics::comfort;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::batch::Batch;
use crate::error::BatchError;
use crate::metric::Metric;
use crate::stats::Rate;
use crate::summary::{Group, ScenarioSummary, Summary};

/// A panel of a scenario's figure.
#[derive(Debug, Clone, Copy)]
pub enum Panel {
    /// The distribution of a number per plan.
    Distribution {
        /// The number.
        metric: Metric,
        /// The smallest x range, before padding.
        floor: (f64, f64),
        /// One x scale for both rows (else one per row).
        shared: bool,
        /// A vertical marker: its x and label.
        marker: Option<(f64, &'static str)>,
    },
    /// The rate of a yes/no outcome per plan, with its interval.
    Rate {
        /// The outcome.
        metric: Metric,
    },
}

/// The panels of every row, left to right. One deceleration scale for both rows; time lost
/// differs by an order of magnitude between phantom and real runs, so each row gets its own.
pub const PANELS: [Panel; 4] = [
    Panel::Distribution {
        metric: Metric::MaxDecel,
        floor: (0.0, 5.0),
        shared: true,
        marker: Some((comfort::MAX_DECEL_MPS2, " harsh brake 4.05 m/s²")),
    },
    Panel::Rate {
        metric: Metric::Collision,
    },
    Panel::Rate {
        metric: Metric::HarshBrake,
    },
    Panel::Distribution {
        metric: Metric::TimeLost,
        floor: (0.0, 0.5),
        shared: false,
        marker: None,
    },
];

/// Largest number of steps drawn per distribution curve.
pub const CURVE_STEPS: usize = 250;

/// Figure width and height per row, pixels.
const SIZE: (u32, u32) = (1800, 440);

/// Height of the legend strip under the title, pixels.
const LEGEND_HEIGHT: u32 = 34;

/// Colour of the harsh-brake marker.
const MARKER: RGBColor = RGBColor(110, 110, 110);

/// The colour of a plan, the same in every panel and figure.
pub fn plan_color(plan: &str) -> RGBColor {
    match plan {
        "A" => RGBColor(214, 39, 40),
        "B" => RGBColor(31, 119, 180),
        "C" => RGBColor(44, 160, 44),
        _ => RGBColor(90, 90, 90),
    }
}

/// The figure of every scenario of `summary`, as `(scenario, SVG text)`, in its order; a
/// figure that cannot be drawn is an error naming `dir/<scenario>.svg`, where it belongs.
pub fn figures(
    batch: &Batch,
    summary: &Summary,
    dir: &Path,
) -> Result<Vec<(String, String)>, BatchError> {
    summary
        .scenarios
        .iter()
        .map(|s| {
            let values = Values::of(batch, &s.scenario)?;
            scenario_svg(batch, s, &values)
                .map(|svg| (s.scenario.clone(), svg))
                .map_err(|message| BatchError::Plot {
                    path: dir.join(format!("{}.svg", s.scenario)),
                    message,
                })
        })
        .collect()
}

/// What a scenario's figure draws of its runs: per number of a distribution panel of
/// [`PANELS`] and plan, the finite values of the finished runs with their suspect's ground
/// truth, in run order (16 bytes a run and curve: the distribution curves need every value).
#[derive(Debug, Clone)]
pub struct Values {
    /// Plans in order.
    columns: Vec<Column>,
}

/// The values of one number and plan: `(ground truth, value)` per run.
#[derive(Debug, Clone)]
struct Column {
    metric: Metric,
    plan: Policy,
    values: Vec<(bool, f64)>,
}

impl Values {
    /// The values of `scenario` in `batch`, read plan by plan.
    pub fn of(batch: &Batch, scenario: &str) -> Result<Values, BatchError> {
        let metrics: Vec<Metric> = PANELS
            .iter()
            .filter_map(|p| match *p {
                Panel::Distribution { metric, .. } => Some(metric),
                Panel::Rate { .. } => None,
            })
            .collect();
        let mut columns = Vec::new();
        for &plan in batch.settings.plans() {
            let mut values: Vec<Vec<(bool, f64)>> = vec![Vec::new(); metrics.len()];
            for row in batch.rows.stream(scenario, plan) {
                let row = row?;
                let (Some(m), Some(real)) = (row.metrics(), row.suspect_real) else {
                    continue;
                };
                for (metric, column) in metrics.iter().zip(&mut values) {
                    let v = metric.number(m);
                    if v.is_finite() {
                        column.push((real, v));
                    }
                }
            }
            columns.extend(metrics.iter().zip(values).map(|(&metric, values)| Column {
                metric,
                plan,
                values,
            }));
        }
        Ok(Values { columns })
    }

    /// The values of `metric` of `plans` (all if `None`) with a ground truth `real` admits
    /// (all if `None`), plan by plan in run order.
    fn select(
        &self,
        metric: Metric,
        plan: Option<Policy>,
        real: Option<bool>,
    ) -> impl Iterator<Item = f64> + '_ {
        self.columns
            .iter()
            .filter(move |c| c.metric == metric && plan.is_none_or(|q| q == c.plan))
            .flat_map(move |c| {
                c.values
                    .iter()
                    .filter(move |(t, _)| real.is_none_or(|r| r == *t))
                    .map(|&(_, v)| v)
            })
    }

    /// The values of `metric` of `plan` with ground truth `real`, sorted.
    fn sorted(&self, metric: Metric, plan: Policy, real: bool) -> Vec<f64> {
        let mut values: Vec<f64> = self.select(metric, Some(plan), Some(real)).collect();
        values.sort_by(f64::total_cmp);
        values
    }
}

/// The steps of the empirical distribution function of `sorted` between `x0` and `x1`:
/// through at most [`CURVE_STEPS`] quantiles, `x_k = v[⌈k·n/m⌉ - 1]` at level `k/m`.
pub fn ecdf_steps(sorted: &[f64], x0: f64, x1: f64) -> Vec<(f64, f64)> {
    let n = sorted.len();
    if n == 0 {
        return Vec::new();
    }
    let m = n.min(CURVE_STEPS);
    let mut points = vec![(x0, 0.0)];
    for k in 1..=m {
        let x = sorted[(k * n).div_ceil(m) - 1];
        points.push((x, (k - 1) as f64 / m as f64));
        points.push((x, k as f64 / m as f64));
    }
    points.push((x1, 1.0));
    points
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// The SVG text of one scenario's figure, of its summary `s` and the `values` of its runs.
pub fn scenario_svg(batch: &Batch, s: &ScenarioSummary, values: &Values) -> Result<String, String> {
    let plans = batch.settings.plans();
    // The x range of `metric` over the rows of the scenario with ground truth `real`, or all
    // of them.
    let range = |metric: Metric, floor: (f64, f64), real: Option<bool>| {
        let (lo, hi) = values
            .select(metric, None, real)
            .fold(floor, |(lo, hi), v| (lo.min(v), hi.max(v)));
        let pad = 0.03 * (hi - lo).max(1e-3);
        (lo - pad, hi + pad)
    };
    // The top of a rate's axis: above every interval of the scenario, in both rows.
    let rate_top = |metric: Metric| {
        let top = s
            .groups
            .iter()
            .filter_map(|g| g.rates.get(metric).and_then(|r| r.ci).map(|ci| ci.hi))
            .fold(0.01, f64::max);
        (100.0 * top * 1.2).min(100.0)
    };

    // The ground truths that occur (both when no run finished).
    let occurs = |real: bool| {
        s.groups
            .iter()
            .any(|g| g.suspect_real == real && g.runs > 0)
    };
    let mut truths: Vec<bool> = [false, true].into_iter().filter(|&t| occurs(t)).collect();
    if truths.is_empty() {
        truths = vec![false, true];
    }
    let mut svg = String::new();
    {
        let height = SIZE.1 * truths.len() as u32 + 40 + LEGEND_HEIGHT;
        let root = SVGBackend::with_string(&mut svg, (SIZE.0, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let plan_names: Vec<String> = plans.iter().map(|p| p.to_string()).collect();
        let title = format!(
            "{}: plans {} on {} runs per plan (base seed {}{})",
            s.scenario,
            plan_names.join(", "),
            batch.settings.runs(),
            batch.settings.base_seed(),
            if batch.interrupted {
                ", interrupted"
            } else {
                ""
            }
        );
        let body = root.titled(&title, ("sans-serif", 26)).map_err(err)?;
        let (strip, grid) = body.split_vertically(LEGEND_HEIGHT);
        let labels: Vec<(String, String)> = plans
            .iter()
            .map(|&p| (p.to_string(), s.kind.plan_label(p)))
            .collect();
        legend(&strip, &labels)?;
        let panels = grid.split_evenly((truths.len(), PANELS.len()));
        for (row, &real) in truths.iter().enumerate() {
            let truth = s.kind.suspect_label(real);
            let groups: Vec<&Group> = s.groups.iter().filter(|g| g.suspect_real == real).collect();
            for (column, panel) in PANELS.iter().enumerate() {
                let area = &panels[PANELS.len() * row + column];
                match *panel {
                    Panel::Distribution {
                        metric,
                        floor,
                        shared,
                        marker,
                    } => ecdf_panel(
                        area,
                        &EcdfPanel {
                            caption: format!("{}, {truth}", metric.caption()),
                            x_desc: metric.axis(),
                            x_range: range(metric, floor, (!shared).then_some(real)),
                            curves: plans
                                .iter()
                                .map(|&p| (p.to_string(), values.sorted(metric, p, real)))
                                .collect(),
                            marker,
                        },
                    )?,
                    Panel::Rate { metric } => rate_panel(
                        area,
                        &RatePanel {
                            caption: format!("{}, {truth}", metric.caption()),
                            y_desc: metric.axis(),
                            top: rate_top(metric),
                            bars: groups
                                .iter()
                                .map(|g| {
                                    let rate = g.rates.get(metric).copied();
                                    (g.plan.to_string(), rate.unwrap_or_else(|| Rate::of([])))
                                })
                                .collect(),
                        },
                    )?,
                }
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

struct EcdfPanel {
    caption: String,
    x_desc: String,
    x_range: (f64, f64),
    curves: Vec<(String, Vec<f64>)>,
    marker: Option<(f64, &'static str)>,
}

fn ecdf_panel(area: &Area<'_>, panel: &EcdfPanel) -> Result<(), String> {
    let (x0, x1) = panel.x_range;
    let counts: Vec<String> = panel
        .curves
        .iter()
        .map(|(_, v)| v.len().to_string())
        .collect();
    let same = counts.windows(2).all(|w| w[0] == w[1]);
    let n = if same {
        counts.first().cloned().unwrap_or_default()
    } else {
        counts.join("/")
    };
    let caption = format!("{} (n = {n} per plan)", panel.caption);
    let mut chart = ChartBuilder::on(area)
        .caption(&caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, 0.0..1.02)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_desc)
        .y_desc("fraction of runs ≤ x")
        .x_labels(8)
        .y_labels(6)
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(err)?;
    if let Some((x, label)) = panel.marker {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x, 0.0), (x, 1.02)],
                6,
                4,
                MARKER.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label,
                (x, 0.05),
                ("sans-serif", 12).into_font().color(&MARKER),
            )))
            .map_err(err)?;
    }
    for (plan, values) in &panel.curves {
        chart
            .draw_series(LineSeries::new(
                ecdf_steps(values, x0, x1),
                plan_color(plan).stroke_width(2),
            ))
            .map_err(err)?;
    }
    Ok(())
}

/// One legend for the whole figure, in a strip of its own under the title, so that it
/// covers no data: per plan (letter, label) its colour and what it means in the scenario.
fn legend(area: &Area<'_>, plans: &[(String, String)]) -> Result<(), String> {
    let (width, height) = area.dim_in_pixel();
    let slot = 440;
    let x_start = (width as i32 - slot * plans.len() as i32) / 2;
    let y = height as i32 / 2;
    for (i, (plan, label)) in plans.iter().enumerate() {
        let x = x_start + slot * i as i32;
        area.draw(&PathElement::new(
            vec![(x, y), (x + 40, y)],
            plan_color(plan).stroke_width(3),
        ))
        .map_err(err)?;
        area.draw(&Text::new(
            format!("plan {label}"),
            (x + 50, y - 8),
            ("sans-serif", 16),
        ))
        .map_err(err)?;
    }
    Ok(())
}

struct RatePanel {
    caption: String,
    y_desc: String,
    /// Top of the y axis, %.
    top: f64,
    bars: Vec<(String, Rate)>,
}

fn rate_panel(area: &Area<'_>, panel: &RatePanel) -> Result<(), String> {
    // The numbers go into the axis labels, where nothing overlaps them.
    let names: Vec<String> = panel
        .bars
        .iter()
        .map(|(p, rate)| match rate.rate {
            Some(r) => format!("{p}: {:.2} % ({}/{})", 100.0 * r, rate.count, rate.n),
            None => format!("{p}: no runs"),
        })
        .collect();
    let count = panel.bars.len() as u32;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(
            (0..count.saturating_sub(1)).into_segmented(),
            0.0..panel.top,
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_desc("plan: rate (count/runs); whisker: Wilson 95 % interval")
        .y_desc(&panel.y_desc)
        .y_labels(6)
        .x_label_formatter(&|v| match v {
            SegmentValue::CenterOf(i) => names.get(*i as usize).cloned().unwrap_or_default(),
            _ => String::new(),
        })
        .draw()
        .map_err(err)?;
    for (i, (plan, rate)) in panel.bars.iter().enumerate() {
        let i = i as u32;
        let color = plan_color(plan);
        let (Some(r), Some(ci)) = (rate.rate, rate.ci) else {
            continue;
        };
        let (r, lo, hi) = (100.0 * r, 100.0 * ci.lo, 100.0 * ci.hi);
        let mut bar = Rectangle::new(
            [
                (SegmentValue::Exact(i), 0.0),
                (SegmentValue::Exact(i + 1), r),
            ],
            color.mix(0.55).filled(),
        );
        bar.set_margin(0, 0, 25, 25);
        chart.draw_series(std::iter::once(bar)).map_err(err)?;
        let whisker = BLACK.stroke_width(2);
        let center = || SegmentValue::CenterOf(i);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(center(), lo), (center(), hi)],
                whisker,
            )))
            .map_err(err)?;
        for y in [lo, hi] {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((center(), y))
                        + PathElement::new(vec![(-10, 0), (10, 0)], whisker),
                ))
                .map_err(err)?;
        }
    }
    Ok(())
}

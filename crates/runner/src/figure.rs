//! The path-time figure of one run, like the paper's Fig. 2: the executed motion s(t), the
//! branches A and B (and Z) of a few replans, and the suspect's occupancy band from its
//! truncated normal as the planner saw it at those replans.

use std::path::Path;

use plotters::prelude::*;

use phantasis_model::time::micros_to_secs;

use crate::episode::suspect_track;
use crate::error::RunError;
use crate::frame::{Episode, PlanRecord};

/// How many replans the figure draws at most.
pub const REPLANS_SHOWN: usize = 6;

fn plot_err(e: impl std::fmt::Display) -> RunError {
    RunError::Figure(e.to_string())
}

/// The replans worth drawing: evenly spread over those that saw the suspect, else over all.
fn shown_plans(episode: &Episode) -> Vec<(&PlanRecord, Option<u64>)> {
    let with_suspect: Vec<(&PlanRecord, Option<u64>)> = episode
        .plans
        .iter()
        .map(|p| {
            let record = episode.sensor.iter().rev().find(|r| r.t_us <= p.t0_us);
            let id = record
                .and_then(|r| suspect_track(r, episode.suspect_origin))
                .map(|t| t.id);
            (p, id.filter(|id| p.objects.iter().any(|o| o.id == *id)))
        })
        .collect();
    let seen: Vec<_> = with_suspect
        .iter()
        .filter(|(_, id)| id.is_some())
        .cloned()
        .collect();
    let pool = if seen.is_empty() { with_suspect } else { seen };
    let step = pool.len().div_ceil(REPLANS_SHOWN).max(1);
    pool.into_iter().step_by(step).collect()
}

/// Writes the figure of `episode` as SVG to `path` (under a temporary name until complete);
/// `k` is the truncation of the position distribution, in standard deviations.
pub fn path_time_svg(episode: &Episode, k: f64, ts_s: f64, path: &Path) -> Result<(), RunError> {
    let shown = shown_plans(episode);
    let t_end = episode
        .frames
        .last()
        .map_or(1.0, |f| micros_to_secs(f.t_us));
    let mut s_lo = episode.frames.first().map_or(0.0, |f| f.ego_front_s);
    let mut s_hi = episode.frames.last().map_or(1.0, |f| f.ego_front_s);
    for (plan, _) in &shown {
        for b in &plan.result.branches {
            s_hi = b.s.iter().fold(s_hi, |m, s| m.max(*s));
        }
    }
    s_lo = s_lo.min(s_hi - 1.0);
    let t_max = shown
        .iter()
        .map(|(p, _)| micros_to_secs(p.t0_us) + (p.result.branches[0].s.len() - 1) as f64 * ts_s)
        .fold(t_end, f64::max);

    let tmp = path.with_extension("svg.tmp");
    {
        let root = SVGBackend::new(&tmp, (1000, 640)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let policy = episode.policy.map_or("none".to_string(), |p| p.to_string());
        let caption = format!(
            "path-time: plan {policy}, suspect {}",
            if episode.suspect_real {
                "real"
            } else {
                "phantom"
            }
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_max, s_lo..(s_hi + 5.0))
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("time t [s]")
            .y_desc("arc length s of the front bumper [m]")
            .draw()
            .map_err(plot_err)?;

        let mut band_labelled = false;
        for (plan, suspect) in &shown {
            let t0 = micros_to_secs(plan.t0_us);
            if let Some(obj) = suspect.and_then(|id| plan.objects.iter().find(|o| o.id == id)) {
                let upper = obj
                    .mean
                    .iter()
                    .zip(&obj.std)
                    .enumerate()
                    .map(|(i, (m, s))| (t0 + i as f64 * ts_s, m + k * s));
                let lower = obj
                    .mean
                    .iter()
                    .zip(&obj.std)
                    .enumerate()
                    .map(|(i, (m, s))| (t0 + i as f64 * ts_s, m - k * s));
                let mut polygon: Vec<(f64, f64)> = upper.collect();
                polygon.extend(lower.rev());
                let series = chart
                    .draw_series(std::iter::once(Polygon::new(
                        polygon,
                        RGBColor(120, 120, 120).mix(0.18),
                    )))
                    .map_err(plot_err)?;
                if !band_labelled {
                    series
                        .label(format!(
                            "suspect occupancy (±{k}σ), p = {:.2}",
                            obj.existence
                        ))
                        .legend(|(x, y)| {
                            Rectangle::new(
                                [(x, y - 5), (x + 18, y + 5)],
                                RGBColor(120, 120, 120).mix(0.3).filled(),
                            )
                        });
                    band_labelled = true;
                }
            }
        }
        let mut labelled = [false; 3];
        for (plan, _) in &shown {
            let t0 = micros_to_secs(plan.t0_us);
            for b in &plan.result.branches {
                let (slot, color) = match b.name.as_str() {
                    "A" => (0, RGBColor(30, 150, 60)),
                    "B" => (1, RGBColor(230, 120, 0)),
                    _ => (2, RGBColor(200, 20, 20)),
                };
                let points =
                    b.s.iter()
                        .enumerate()
                        .map(|(i, s)| (t0 + i as f64 * ts_s, *s));
                let series = chart
                    .draw_series(LineSeries::new(points, color.stroke_width(2)))
                    .map_err(plot_err)?;
                if !labelled[slot] {
                    series
                        .label(format!("branch {}", b.name))
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                        });
                    labelled[slot] = true;
                }
            }
        }
        let executed = episode
            .frames
            .iter()
            .map(|f| (micros_to_secs(f.t_us), f.ego_front_s));
        chart
            .draw_series(LineSeries::new(executed, BLACK.stroke_width(3)))
            .map_err(plot_err)?
            .label("executed s(t)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(3)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    std::fs::rename(&tmp, path).map_err(|e| RunError::Figure(format!("{}: {e}", path.display())))
}

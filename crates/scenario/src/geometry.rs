//! The geometry a run needs, checked with the file: a path the ego can follow and a start
//! that is not already a collision. Without these checks a file validated and then every run
//! of it failed (an arc of more than a full turn, which the simulator's path refuses), drove
//! off its path (a polyline that doubles back), or collided at t = 0.
//!
//! - An arc turns less than a full circle, `|κ| · L < 2π` (beyond it the path overlaps
//!   itself and projection onto it is ambiguous).
//! - The path's curvature is at most what the vehicle can steer,
//!   `|κ| <= tan(steer_max_rad) / wheelbase_m`: an arc's `κ`, and at each interior vertex of a
//!   polyline the heading change over the mean of its two segments (the curvature the path
//!   gives the vertex).
//! - A polyline turns by less than 90° at each interior vertex: a sharper corner reverses
//!   the direction of travel more than it turns it (a cusp), which no controller follows.
//! - No real object present at t = 0 (`appear_s = 0`; the suspect too, which is real in some
//!   runs) overlaps or touches the ego's box at its start, in path coordinates: the ego spans
//!   `[rear_axle_to_front_m - length_m, rear_axle_to_front_m]` along the path and
//!   `±width_m/2` across it, an object `s_m ± length_m/2` and `d_m ± width_m/2`.
//!
//! As everywhere in the file's checks, a drawn number counts with its whole support.

use std::f64::consts::{FRAC_PI_2, TAU};

use phantasis_model::PathSpec;

use crate::fields::fmt_num;
use crate::numbers::{Numbers, Span};
use crate::parse::Report;
use crate::spec::FileSpec;

/// Reports every geometric problem of the file (module docs).
pub(crate) fn check_geometry(file: &FileSpec, numbers: &Numbers, report: &mut Report<'_>) {
    check_path(file, numbers, report);
    check_start(file, numbers, report);
}

/// The largest magnitude over a span.
fn largest(span: Span) -> f64 {
    span.lo.abs().max(span.hi.abs())
}

/// The largest curvature the vehicle can steer, 1/m, over the supports of its numbers.
fn steerable(numbers: &Numbers) -> Option<f64> {
    let steer = numbers.get("ego.vehicle.steer_max_rad")?;
    let wheelbase = numbers.get("ego.vehicle.wheelbase_m")?;
    // The tightest the vehicle can always do: the smallest steering limit on the longest
    // wheelbase.
    Some(steer.lo.tan() / wheelbase.hi)
}

fn check_path(file: &FileSpec, numbers: &Numbers, report: &mut Report<'_>) {
    let limit = steerable(numbers);
    let steer_text = |k: f64| {
        format!(
            "{} 1/m is above the curvature the vehicle can steer, \
             tan(ego.vehicle.steer_max_rad) / ego.vehicle.wheelbase_m = {} 1/m",
            fmt_num(k),
            fmt_num(limit.unwrap_or(f64::NAN))
        )
    };
    match &file.road.path {
        PathSpec::Straight { .. } => {}
        PathSpec::Arc { .. } => {
            let (Some(k), Some(len)) = (
                numbers.get("road.path.curvature_1pm"),
                numbers.get("road.path.length_m"),
            ) else {
                return;
            };
            let turn = largest(k) * len.hi;
            if turn >= TAU {
                let message = format!(
                    "= {} with road.path.length_m = {} turns {} rad; an arc must turn less \
                     than a full circle (2π = 6.283 rad)",
                    fmt_num(if k.lo.abs() > k.hi.abs() { k.lo } else { k.hi }),
                    fmt_num(len.hi),
                    fmt_num(turn)
                );
                report.field(&[], "road.path.curvature_1pm", message);
            }
            if let Some(limit) = limit {
                if largest(k) > limit {
                    let message = format!("= {}", steer_text(largest(k)));
                    report.field(&["ego"], "road.path.curvature_1pm", message);
                }
            }
        }
        PathSpec::Polyline { points } => {
            let finite = points.iter().flatten().all(|c| c.is_finite());
            if !finite {
                return;
            }
            let segments: Vec<(f64, f64)> = points
                .windows(2)
                .map(|w| {
                    let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
                    (dx.hypot(dy), dy.atan2(dx))
                })
                .collect();
            for (k, pair) in segments.windows(2).enumerate() {
                let ((len_a, heading_a), (len_b, heading_b)) = (pair[0], pair[1]);
                if len_a == 0.0 || len_b == 0.0 {
                    // A repeated point, reported by the road's own check.
                    continue;
                }
                let turn = (heading_b - heading_a + std::f64::consts::PI).rem_euclid(TAU)
                    - std::f64::consts::PI;
                let field = format!("road.path.points[{}]", k + 1);
                if turn.abs() >= FRAC_PI_2 {
                    let message = format!(
                        "turns the path by {}° (a cusp); a polyline must turn by less than \
                         90° at each point",
                        fmt_num((turn.abs().to_degrees() * 10.0).round() / 10.0)
                    );
                    report.field(&[], &field, message);
                    continue;
                }
                let curvature = turn.abs() / (0.5 * (len_a + len_b));
                if let Some(limit) = limit {
                    if curvature > limit {
                        let message = format!("bends the path at {}", steer_text(curvature));
                        report.field(&["ego"], &field, message);
                    }
                }
            }
        }
    }
}

/// One real object's extent at t = 0 as the check sees it.
struct Extent {
    /// The field path of the object (`objects[3]`, `suspect`).
    at: String,
    /// Its `appear_s`.
    appear: Option<Span>,
    s: Option<Span>,
    d: Option<Span>,
    length: Option<Span>,
    width: Option<Span>,
}

fn check_start(file: &FileSpec, numbers: &Numbers, report: &mut Report<'_>) {
    let get = |p: &str| numbers.get(p);
    let (Some(front), Some(length), Some(width)) = (
        get("ego.vehicle.rear_axle_to_front_m"),
        get("ego.vehicle.length_m"),
        get("ego.vehicle.width_m"),
    ) else {
        return;
    };
    // The ego's widest extent over every draw.
    let (ego_rear, ego_front) = (front.lo - length.hi, front.hi);
    let ego_half_width = width.hi / 2.0;
    let extent = |at: String| Extent {
        appear: get(&format!("{at}.appear_s")),
        s: get(&format!("{at}.s_m")),
        d: get(&format!("{at}.d_m")),
        length: get(&format!("{at}.length_m")),
        width: get(&format!("{at}.width_m")),
        at,
    };
    let objects = (0..file.objects.len())
        .map(|i| extent(format!("objects[{i}]")))
        .chain([extent("suspect".to_string())]);
    for o in objects {
        let (Some(appear), Some(s), Some(d), Some(len), Some(w)) =
            (o.appear, o.s, o.d, o.length, o.width)
        else {
            continue;
        };
        if appear.lo > 0.0 {
            continue;
        }
        let along = s.lo - len.hi / 2.0 <= ego_front && s.hi + len.hi / 2.0 >= ego_rear;
        let across = d.lo - w.hi / 2.0 <= ego_half_width && d.hi + w.hi / 2.0 >= -ego_half_width;
        if along && across {
            let at = &o.at;
            let verb = if s.drawn || d.drawn {
                "can overlap"
            } else {
                "overlaps"
            };
            let message = format!(
                "{verb} the ego at t = 0: the object spans {} to {} m along the path and the \
                 ego {} to {} m (a collision before the first step)",
                fmt_num(s.lo - len.hi / 2.0),
                fmt_num(s.hi + len.hi / 2.0),
                fmt_num(ego_rear),
                fmt_num(ego_front)
            );
            report.field(&["ego"], &format!("{at}.s_m"), message);
        }
    }
}

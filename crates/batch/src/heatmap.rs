//! The figures of a sweep.
//!
//! - A heat map per rate of [`HEATMAPS`] (`collision.svg`, `harsh_brake.svg`): the first
//!   axis of the grid across (x), the second down (y; one row for a grid of one axis), one
//!   panel per plan (columns) and per run set phantom / real and slice of the other axes
//!   (rows), one colour scale per figure with its colour bar.
//! - `advantage.svg` (when A, B and C all run): per cell, whether C's collision rate is no
//!   higher than B's, below A's, and C's harsh-brake rate on phantom runs below B's (point
//!   estimates), with a legend of the colours.
//! - `lines.svg` for a grid that varies along one axis (the others hold one value each): every swept metric against the axis's values, one
//!   line per plan with its 95 % interval as a band, per run set.
//!
//! Cells are laid out in pixels: every cell is wide and high enough for its label, the label
//! is centred in it and drawn after every cell is filled (nothing paints over it), and its
//! font shrinks to fit when a cell is small. The SVG backend of plotters writes text with an
//! estimated layout and integer coordinates, so a figure is a function of the sweep only.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use phantasis_model::Policy;
use phantasis_runner::meaning::ScenarioKind;

use crate::metric::Metric;
use crate::plots::plan_color;
use crate::stats::Interval;
use crate::sweep::{advantage, CellRow, SetSummary, Sweep};

/// The rates drawn as heat maps, each into `<name>.svg`.
pub const HEATMAPS: [Metric; 2] = [Metric::Collision, Metric::HarshBrake];

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Estimated width of `text` at font `size` (plotters' pixel size), pixels: sans-serif
/// characters are at most about 0.6 em wide, and the SVG font size is `size / 1.24`.
fn text_width(text: &str, size: f64) -> f64 {
    0.6 * size / 1.24 * text.chars().count() as f64
}

/// The largest font size up to `max` at which every line of `lines` fits `width` pixels and
/// all of them `height` pixels (1.25 line heights each).
fn fit(lines: &[String], width: f64, height: f64, max: f64) -> f64 {
    let widest = lines.iter().map(|l| text_width(l, 1.0)).fold(0.0, f64::max);
    let by_width = if widest > 0.0 { width / widest } else { max };
    let by_height = height / (1.25 * lines.len().max(1) as f64 / 1.24);
    by_width.min(by_height).min(max).max(6.0)
}

/// Draws `lines` centred at `(x, y)`, fitted into `width` × `height` pixels.
fn centred(
    area: &Area<'_>,
    lines: &[String],
    (x, y): (i32, i32),
    (width, height): (f64, f64),
    max: f64,
) -> Result<(), String> {
    centred_in(area, lines, (x, y), (width, height), (max, BLACK))
}

/// [`centred`] at most at font size `max`, in `color`.
fn centred_in(
    area: &Area<'_>,
    lines: &[String],
    (x, y): (i32, i32),
    (width, height): (f64, f64),
    (max, color): (f64, RGBColor),
) -> Result<(), String> {
    let size = fit(lines, width, height, max);
    let step = 1.25 * size / 1.24;
    let first = y as f64 - step * (lines.len() as f64 - 1.0) / 2.0;
    for (i, line) in lines.iter().enumerate() {
        let style = ("sans-serif", size)
            .into_font()
            .color(&color)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let at = (x, (first + step * i as f64).round() as i32);
        area.draw(&Text::new(line.clone(), at, style))
            .map_err(err)?;
    }
    Ok(())
}

/// A white figure of `size` pixels drawn into `svg`, with `title` centred in its top
/// `title_h` pixels.
fn canvas<'a>(
    svg: &'a mut String,
    size: (u32, u32),
    title: &str,
    title_h: u32,
) -> Result<Area<'a>, String> {
    let root = SVGBackend::with_string(svg, size).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    centred(
        &root,
        &[title.to_string()],
        (size.0 as i32 / 2, title_h as i32 / 2),
        (f64::from(size.0) - 20.0, f64::from(title_h) - 8.0),
        20.0,
    )?;
    Ok(root)
}

/// White at 0 to dark red at `top`.
fn heat_color(value: f64, top: f64) -> RGBColor {
    let w = if top > 0.0 {
        (value / top).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mix = |from: f64, to: f64| (from + (to - from) * w).round() as u8;
    RGBColor(mix(255.0, 180.0), mix(255.0, 20.0), mix(255.0, 30.0))
}

const NO_RUNS: RGBColor = RGBColor(220, 220, 220);

/// The lines between cells and around boxes.
const GRID: RGBColor = RGBColor(170, 170, 170);

/// Black on a light fill, white on a dark one.
fn ink(fill: RGBColor) -> RGBColor {
    let RGBColor(r, g, b) = fill;
    let luminance = 0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(b);
    if luminance < 120.0 {
        WHITE
    } else {
        BLACK
    }
}

/// One cell of a panel: its column and row, fill and label lines.
struct HeatCell {
    x: usize,
    y: usize,
    fill: RGBColor,
    label: Vec<String>,
}

/// One panel: a caption and its cells.
struct HeatPanel {
    caption: String,
    cells: Vec<HeatCell>,
}

/// What the column right of the panels explains.
enum Key {
    /// A colour bar from 0 to `top` (a rate, drawn in %).
    Scale { top: f64 },
    /// Coloured boxes with their meaning.
    Legend(Vec<(RGBColor, String)>),
}

/// The axes of a figure's panels: tick labels and titles.
struct Axes {
    x: Vec<String>,
    x_title: String,
    y: Vec<String>,
    y_title: String,
}

const TITLE_H: u32 = 60;
const CAPTION_H: u32 = 30;
const LEFT: u32 = 110;
const BOTTOM: u32 = 62;
const RIGHT: u32 = 18;
const KEY_W: u32 = 320;
const MIN_CELL: (u32, u32) = (104, 56);

/// The SVG text of `panels` in `columns` columns on `axes`, under `title`, with `key`.
fn heat_figure(
    title: &str,
    columns: usize,
    panels: &[HeatPanel],
    axes: &Axes,
    key: &Key,
) -> Result<String, String> {
    let (nx, ny) = (axes.x.len().max(1) as u32, axes.y.len().max(1) as u32);
    let label_lines = panels
        .iter()
        .flat_map(|p| p.cells.iter())
        .map(|c| c.label.len())
        .max()
        .unwrap_or(1) as u32;
    let cell = (MIN_CELL.0, MIN_CELL.1.max(18 * label_lines + 12));
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let panel = (LEFT + nx * cell.0 + RIGHT, CAPTION_H + ny * cell.1 + BOTTOM);
    let width = (columns as u32 * panel.0 + KEY_W).max(text_width(title, 20.0) as u32 + 40);
    let height = (TITLE_H + rows as u32 * panel.1).max(TITLE_H + 360);
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, (width, height), title, TITLE_H)?;
        for (i, p) in panels.iter().enumerate() {
            let (col, row) = ((i % columns) as u32, (i / columns) as u32);
            let origin = (col * panel.0, TITLE_H + row * panel.1);
            let area = root.clone().shrink(origin, panel);
            heat_panel(&area, p, axes, cell)?;
        }
        let key_area = root.clone().shrink(
            (columns as u32 * panel.0, TITLE_H),
            (KEY_W, height - TITLE_H),
        );
        draw_key(&key_area, key)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

fn heat_panel(area: &Area<'_>, p: &HeatPanel, axes: &Axes, cell: (u32, u32)) -> Result<(), String> {
    let (nx, ny) = (axes.x.len().max(1) as i32, axes.y.len().max(1) as i32);
    let (cw, ch) = (cell.0 as i32, cell.1 as i32);
    let (x0, y0) = (LEFT as i32, CAPTION_H as i32);
    let grid_w = nx * cw;
    centred(
        area,
        std::slice::from_ref(&p.caption),
        (x0 + grid_w / 2, y0 / 2),
        (f64::from(LEFT as i32 + grid_w), f64::from(CAPTION_H) - 6.0),
        15.0,
    )?;
    // Cells first, labels after: nothing is painted over a label.
    let corner = |x: usize, y: usize| (x0 + x as i32 * cw, y0 + (ny - 1 - y as i32) * ch);
    for c in &p.cells {
        let (cx, cy) = corner(c.x, c.y);
        area.draw(&Rectangle::new(
            [(cx, cy), (cx + cw, cy + ch)],
            c.fill.filled(),
        ))
        .map_err(err)?;
        area.draw(&Rectangle::new(
            [(cx, cy), (cx + cw, cy + ch)],
            GRID.stroke_width(1),
        ))
        .map_err(err)?;
    }
    for c in &p.cells {
        let (cx, cy) = corner(c.x, c.y);
        centred_in(
            area,
            &c.label,
            (cx + cw / 2, cy + ch / 2),
            (f64::from(cw) - 8.0, f64::from(ch) - 6.0),
            (15.0, ink(c.fill)),
        )?;
    }
    // Ticks: each value centred under its column and beside its row.
    for (i, label) in axes.x.iter().enumerate() {
        let x = x0 + i as i32 * cw + cw / 2;
        centred(
            area,
            std::slice::from_ref(label),
            (x, y0 + ny * ch + 12),
            (f64::from(cw) - 4.0, 20.0),
            13.0,
        )?;
    }
    for (j, label) in axes.y.iter().enumerate() {
        let y = y0 + (ny - 1 - j as i32) * ch + ch / 2;
        centred(
            area,
            std::slice::from_ref(label),
            (x0 / 2 + 14, y),
            (f64::from(x0) - 34.0, f64::from(ch)),
            13.0,
        )?;
    }
    centred(
        area,
        std::slice::from_ref(&axes.x_title),
        (x0 + grid_w / 2, y0 + ny * ch + 40),
        (f64::from(grid_w), 20.0),
        14.0,
    )?;
    if !axes.y_title.is_empty() {
        let size = fit(
            std::slice::from_ref(&axes.y_title),
            f64::from(ny * ch),
            20.0,
            14.0,
        );
        let style = ("sans-serif", size)
            .into_font()
            .transform(FontTransform::Rotate270)
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        area.draw(&Text::new(
            axes.y_title.clone(),
            (10, y0 + ny * ch / 2),
            style,
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn draw_key(area: &Area<'_>, key: &Key) -> Result<(), String> {
    let text = |s: &str, at: (i32, i32), size: f64| {
        let style = ("sans-serif", size)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(s.to_string(), at, style)).map_err(err)
    };
    match key {
        Key::Scale { top } => {
            let (x, y, w, h) = (30, 40, 26, 260);
            text("rate", (x, 20), 14.0)?;
            let steps = 52;
            for i in 0..steps {
                let v = top * f64::from(steps - 1 - i) / f64::from(steps - 1);
                let y_i = y + h * i / steps;
                let y_next = y + h * (i + 1) / steps;
                area.draw(&Rectangle::new(
                    [(x, y_i), (x + w, y_next)],
                    heat_color(v, *top).filled(),
                ))
                .map_err(err)?;
            }
            area.draw(&Rectangle::new(
                [(x, y), (x + w, y + h)],
                BLACK.stroke_width(1),
            ))
            .map_err(err)?;
            for k in 0..=4 {
                let v = top * f64::from(4 - k) / 4.0;
                let y_k = y + h * k / 4;
                area.draw(&PathElement::new(
                    vec![(x + w, y_k), (x + w + 6, y_k)],
                    BLACK.stroke_width(1),
                ))
                .map_err(err)?;
                text(&format!("{:.1} %", 100.0 * v), (x + w + 10, y_k), 13.0)?;
            }
            area.draw(&Rectangle::new(
                [(x, y + h + 24), (x + w, y + h + 44)],
                NO_RUNS.filled(),
            ))
            .map_err(err)?;
            text("no runs", (x + w + 10, y + h + 34), 13.0)?;
        }
        Key::Legend(entries) => {
            let mut top = 14;
            for (color, what) in entries {
                let lines: Vec<&str> = what.split('\n').collect();
                let h = (17 * lines.len() as i32).max(26);
                let mid = top + h / 2;
                area.draw(&Rectangle::new(
                    [(14, mid - 12), (40, mid + 12)],
                    color.filled(),
                ))
                .map_err(err)?;
                area.draw(&Rectangle::new(
                    [(14, mid - 12), (40, mid + 12)],
                    GRID.stroke_width(1),
                ))
                .map_err(err)?;
                for (k, line) in lines.iter().enumerate() {
                    text(line, (48, top + 8 + 17 * k as i32), 12.0)?;
                }
                top += h + 14;
            }
        }
    }
    Ok(())
}

type Slice = Vec<usize>;

/// The slices of `sweep`: the values of the axes after the first two, in grid order.
fn slices(sweep: &Sweep) -> Vec<Slice> {
    let mut out: Vec<Slice> = Vec::new();
    for cell in sweep.grid.cells() {
        let s: Slice = cell.at.iter().skip(2).copied().collect();
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

fn slice_of(row: &CellRow) -> Slice {
    row.cell.at.iter().skip(2).copied().collect()
}

fn slice_label(sweep: &Sweep, s: &Slice) -> String {
    sweep
        .grid
        .axes()
        .iter()
        .skip(2)
        .zip(s)
        .map(|(axis, &i)| format!("{} = {}", axis.path(), axis.shown()[i]))
        .collect::<Vec<_>>()
        .join(", ")
}

fn axes_of(sweep: &Sweep) -> Axes {
    let axes = sweep.grid.axes();
    let (x, x_title) = axes.first().map_or((Vec::new(), String::new()), |a| {
        (a.shown(), a.path().to_string())
    });
    let (y, y_title) = axes
        .get(1)
        .map_or((vec![String::new()], String::new()), |a| {
            (a.shown(), a.path().to_string())
        });
    Axes {
        x,
        x_title,
        y,
        y_title,
    }
}

/// The column and row of a cell row in its panel.
fn place(row: &CellRow) -> (usize, usize) {
    (
        row.cell.at.first().copied().unwrap_or(0),
        row.cell.at.get(1).copied().unwrap_or(0),
    )
}

/// The SVG text of the heat maps of `metric`'s rate.
pub fn rate_heatmaps(sweep: &Sweep, metric: Metric) -> Result<String, String> {
    let rate = |set: &SetSummary| set.rate(metric).and_then(|r| r.rate);
    let top = sweep
        .rows
        .iter()
        .flat_map(|r| [rate(r.phantom()), rate(r.real())])
        .flatten()
        .fold(0.0, f64::max);
    let mut panels = Vec::new();
    for slice in slices(sweep) {
        for (truth, pick) in [
            ("phantom runs", CellRow::phantom as Pick),
            ("real runs", CellRow::real),
        ] {
            for &plan in sweep.settings.plans() {
                let cells = sweep
                    .rows
                    .iter()
                    .filter(|r| r.plan == plan && slice_of(r) == slice)
                    .map(|r| {
                        let (x, y) = place(r);
                        let rate = pick(r).rate(metric);
                        match rate.and_then(|rate| Some((rate, rate.rate?))) {
                            Some((rate, v)) => HeatCell {
                                x,
                                y,
                                fill: heat_color(v, top),
                                label: vec![
                                    format!("{:.1} %", 100.0 * v),
                                    format!("{}/{}", rate.count, rate.n),
                                ],
                            },
                            None => HeatCell {
                                x,
                                y,
                                fill: NO_RUNS,
                                label: vec!["no runs".to_string()],
                            },
                        }
                    })
                    .collect();
                let mut caption = format!("plan {plan}, {truth}");
                let label = slice_label(sweep, &slice);
                if !label.is_empty() {
                    caption.push_str(&format!(", {label}"));
                }
                panels.push(HeatPanel { caption, cells });
            }
        }
    }
    let title = format!(
        "{}: {}, {} runs per cell, seed {}; cell: rate, count/runs",
        sweep.scenario.name,
        metric.spec().title,
        sweep.settings.runs(),
        sweep.settings.base_seed(),
    );
    heat_figure(
        &title,
        sweep.settings.plans().len(),
        &panels,
        &axes_of(sweep),
        &Key::Scale { top },
    )
}

const GREEN: RGBColor = RGBColor(120, 200, 120);
const YELLOW: RGBColor = RGBColor(250, 220, 120);
const RED: RGBColor = RGBColor(240, 140, 130);

/// The SVG text of the map of C's advantage.
pub fn advantage_map(sweep: &Sweep) -> Result<String, String> {
    let mark = |b: bool| if b { "yes" } else { "no" };
    let panels: Vec<HeatPanel> = slices(sweep)
        .into_iter()
        .map(|slice| {
            let cells = sweep
                .rows
                .iter()
                .filter(|r| r.plan == Policy::C && slice_of(r) == slice)
                .map(|r| {
                    let (x, y) = place(r);
                    match advantage(sweep, &r.cell) {
                        Some(adv) => HeatCell {
                            x,
                            y,
                            fill: if adv.holds() {
                                GREEN
                            } else if adv.collision_le_b && adv.phantom_harsh_lt_b {
                                YELLOW
                            } else {
                                RED
                            },
                            label: vec![
                                format!("coll. ≤ B: {}", mark(adv.collision_le_b)),
                                format!("coll. < A: {}", mark(adv.collision_lt_a)),
                                format!("harsh < B: {}", mark(adv.phantom_harsh_lt_b)),
                            ],
                        },
                        None => HeatCell {
                            x,
                            y,
                            fill: NO_RUNS,
                            label: vec!["no runs".to_string()],
                        },
                    }
                })
                .collect();
            let label = slice_label(sweep, &slice);
            HeatPanel {
                caption: if label.is_empty() {
                    "plan C".to_string()
                } else {
                    label
                },
                cells,
            }
        })
        .collect();
    let title = format!(
        "{}: C's advantage per cell (point estimates over {} runs per cell)",
        sweep.scenario.name,
        sweep.settings.runs()
    );
    let legend = vec![
        (
            GREEN,
            "all three hold: C collides no more\noften than B, less often than A, and\nbrakes harshly less often than B on phantoms".to_string(),
        ),
        (
            YELLOW,
            "C collides no more often than B and\nbrakes harshly less often than B on\nphantoms, but not less often than A".to_string(),
        ),
        (RED, "C collides more often than B, or\nbrakes harshly on phantoms no less\noften than B".to_string()),
        (NO_RUNS, "no finished runs".to_string()),
        (
            WHITE,
            "coll. ≤ B: C's collision rate ≤ B's\ncoll. < A: C's collision rate < A's\nharsh < B: C's harsh-brake rate < B's\n(phantom runs)".to_string(),
        ),
    ];
    heat_figure(
        &title,
        panels.len().min(3),
        &panels,
        &axes_of(sweep),
        &Key::Legend(legend),
    )
}

/// Per value of the axis: an estimate and its interval, if any.
type Points = Vec<Option<(f64, Interval)>>;

/// Which run set of a cell row.
type Pick = fn(&CellRow) -> &SetSummary;

/// One panel of the line plot: a metric in one run set.
struct LinePanel {
    caption: String,
    y_desc: String,
    /// Per plan, its points.
    lines: Vec<(Policy, Points)>,
}

/// The SVG text of the line plot of a grid that varies along one axis (every other axis,
/// if any, holds one value); `None` for a grid that varies along more or none.
pub fn line_plot(sweep: &Sweep) -> Option<Result<String, String>> {
    let axes = sweep.grid.axes();
    let mut varying = (0..axes.len()).filter(|&k| axes[k].values().len() > 1);
    let (Some(k), None) = (varying.next(), varying.next()) else {
        return None;
    };
    let axis = &axes[k];
    // Numbers at their values (on a log scale when positive and spanning a factor of 20 or
    // more), anything else evenly spaced in its order.
    let numbers = axis.numbers();
    let log = numbers.as_ref().is_some_and(|v| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(a, b), &x| (a.min(x), b.max(x)));
        lo > 0.0 && hi >= 20.0 * lo
    });
    let xs: Vec<f64> = match numbers {
        Some(v) if log => v.iter().map(|x| x.log10()).collect(),
        Some(v) => v,
        None => (0..axis.values().len()).map(|i| i as f64).collect(),
    };
    let x_desc = if log {
        format!("{} (log scale)", axis.path())
    } else {
        axis.path().to_string()
    };
    let names = axis.shown();
    let metrics: Vec<Metric> = Metric::ALL.into_iter().filter(|m| m.spec().swept).collect();
    let sets: [(&str, Pick); 3] = [
        ("all runs", CellRow::all),
        ("phantom runs", CellRow::phantom),
        ("real runs", CellRow::real),
    ];
    let mut panels = Vec::new();
    for &metric in &metrics {
        for (set_name, pick) in sets {
            let lines = sweep
                .settings
                .plans()
                .iter()
                .map(|&plan| {
                    let points = (0..xs.len())
                        .map(|i| {
                            let row = sweep
                                .rows
                                .iter()
                                .find(|r| r.plan == plan && r.cell.at.get(k) == Some(&i))?;
                            let set = pick(row);
                            let scale = if metric.is_rate() { 100.0 } else { 1.0 };
                            let (value, ci) = if metric.is_rate() {
                                let r = set.rate(metric)?;
                                (r.rate?, r.ci?)
                            } else {
                                let m = set.means.get(metric)?;
                                (m.mean?, m.ci?)
                            };
                            Some((
                                scale * value,
                                Interval {
                                    lo: scale * ci.lo,
                                    hi: scale * ci.hi,
                                },
                            ))
                        })
                        .collect();
                    (plan, points)
                })
                .collect();
            panels.push(LinePanel {
                caption: format!("{}, {set_name}", metric.caption()),
                y_desc: metric.axis(),
                lines,
            });
        }
    }
    let title = format!(
        "{}: against {}, {} runs per value, seed {}; band: 95 % interval",
        sweep.scenario.name,
        axis.path(),
        sweep.settings.runs(),
        sweep.settings.base_seed()
    );
    Some(draw_lines(
        &title,
        &x_desc,
        &xs,
        &names,
        &panels,
        sweep.settings.plans(),
        sweep.scenario.kind,
    ))
}

fn draw_lines(
    title: &str,
    x_desc: &str,
    xs: &[f64],
    names: &[String],
    panels: &[LinePanel],
    plans: &[Policy],
    kind: ScenarioKind,
) -> Result<String, String> {
    let columns = 3;
    let rows = panels.len().div_ceil(columns);
    let (pw, ph) = (520u32, 330u32);
    let (width, height) = (pw * columns as u32, 96 + ph * rows as u32);
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.08 * (hi - lo).max(1e-9);
    let x_range = if hi > lo {
        (lo - pad)..(hi + pad)
    } else {
        (lo - 0.5)..(hi + 0.5)
    };
    let mut svg = String::new();
    {
        let root = canvas(&mut svg, (width, height), title, 48)?;
        for (i, plan) in plans.iter().enumerate() {
            let x = 40 + 300 * i as i32;
            root.draw(&PathElement::new(
                vec![(x, 70), (x + 40, 70)],
                plan_color(plan.as_str()).stroke_width(3),
            ))
            .map_err(err)?;
            let style = ("sans-serif", 15)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Center));
            root.draw(&Text::new(
                format!("plan {}", kind.plan_label(*plan)),
                (x + 50, 70),
                style,
            ))
            .map_err(err)?;
        }
        let body = root.clone().shrink((0, 96), (width, height - 96));
        let areas = body.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let values = panel
                .lines
                .iter()
                .flat_map(|(_, pts)| pts.iter().flatten())
                .flat_map(|(_, ci)| [ci.lo, ci.hi]);
            let (y_lo, y_hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            let (y_lo, y_hi) = if y_lo.is_finite() {
                let pad = 0.08 * (y_hi - y_lo).max(1e-3);
                (y_lo - pad, y_hi + pad)
            } else {
                (0.0, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.caption, ("sans-serif", 16))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(x_range.clone(), y_lo..y_hi)
                .map_err(err)?;
            // Ticks at the grid's values only, labelled with them.
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_desc(x_desc)
                .y_desc(&panel.y_desc)
                .x_labels(0)
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(err)?;
            for (x, name) in xs.iter().zip(names) {
                let (px, py) = chart.backend_coord(&(*x, y_lo));
                root.draw(&PathElement::new(
                    vec![(px, py), (px, py + 5)],
                    BLACK.stroke_width(1),
                ))
                .map_err(err)?;
                let style = ("sans-serif", 13)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Center, VPos::Top));
                root.draw(&Text::new(name.clone(), (px, py + 8), style))
                    .map_err(err)?;
            }
            for (plan, points) in &panel.lines {
                let color = plan_color(plan.as_str());
                let known: Vec<(f64, (f64, Interval))> = xs
                    .iter()
                    .zip(points)
                    .filter_map(|(&x, p)| p.map(|p| (x, p)))
                    .collect();
                let mut band: Vec<(f64, f64)> =
                    known.iter().map(|(x, (_, ci))| (*x, ci.hi)).collect();
                band.extend(known.iter().rev().map(|(x, (_, ci))| (*x, ci.lo)));
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        band,
                        color.mix(0.18).filled(),
                    )))
                    .map_err(err)?;
                let line: Vec<(f64, f64)> = known.iter().map(|(x, (v, _))| (*x, *v)).collect();
                chart
                    .draw_series(LineSeries::new(line.clone(), color.stroke_width(2)))
                    .map_err(err)?;
                chart
                    .draw_series(line.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_shrink_to_fit_their_cells() {
        let lines = vec!["100.0 %".to_string(), "200/200".to_string()];
        let size = fit(&lines, 96.0, 44.0, 15.0);
        assert!(lines.iter().all(|l| text_width(l, size) <= 96.0));
        assert!(2.0 * 1.25 * size / 1.24 <= 44.0 + 1e-9);
        // A roomy cell keeps the largest size.
        assert_eq!(fit(&["0 %".to_string()], 500.0, 500.0, 15.0), 15.0);
    }
}

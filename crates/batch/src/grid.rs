//! The grid of a sweep: fields of the scenario file, each with a list of values, and the cells
//! of their cartesian product.
//!
//! An axis is any field path of the scenario file (`--grid PATH=V1,V2,...`,
//! [`phantasis_scenario::Override`]); `--tp`, `--fp`, `--prior`, `--assumed-tp` and
//! `--assumed-fp` are shorthands of the axes `sensor.tp`, `sensor.fp`,
//! `tracker.birth_prior`, `tracker.assumed_rates.tp` and `tracker.assumed_rates.fp` (an
//! assumed rate not swept stays the true one: see the scenario crate's overrides). A cell
//! is the scenario with one value of every axis written into it, on top of the batch's
//! `--set` overrides, and checked as a file is ([`cell_scenarios`]): a bad value is named
//! by its flag and value (`--tp 1.3: sensor.tp = 1.3 is outside [0, 1]`).
//!
//! Axes are in the order of the flags: the shorthands first (in the order above), then each
//! `--grid` as given. Values are in ascending order when every value of an axis is a number,
//! else as given. Cells are in grid order, the first axis slowest. A [`Grid`] is only made
//! valid ([`GridAxes::build`]): no axis is empty, repeats a value or sets the path of another
//! (or a path inside it).

use phantasis_scenario::{canonical_path, paths_overlap, split_list, Override, Scenario};

use crate::error::BatchError;
use crate::format::fmt_f64;

/// The shorthand flags of axes and the field paths they sweep, in the order their axes come
/// first.
pub const SHORTHANDS: [(&str, &str); 5] = [
    ("--tp", "sensor.tp"),
    ("--fp", "sensor.fp"),
    ("--prior", "tracker.birth_prior"),
    ("--assumed-tp", "tracker.assumed_rates.tp"),
    ("--assumed-fp", "tracker.assumed_rates.fp"),
];

/// The flag called `name`: a shorthand of [`SHORTHANDS`], else `--grid`.
pub fn flag_named(name: &str) -> &'static str {
    SHORTHANDS
        .iter()
        .find(|(flag, _)| *flag == name)
        .map_or("--grid", |(flag, _)| flag)
}

/// One axis as asked for: the flag that gave it, the field path and the values as text.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AxisSpec {
    /// The flag (`--grid`, or a shorthand such as `--tp`).
    pub flag: &'static str,
    /// The field path.
    pub path: String,
    /// The values, as TOML text (or bare words).
    pub values: Vec<String>,
}

impl AxisSpec {
    /// The axis of `--grid PATH=V1,V2,...`; a malformed one is named by the flag.
    pub fn grid(text: &str) -> Result<AxisSpec, BatchError> {
        let (path, values) = text.split_once('=').ok_or_else(|| {
            BatchError::setting("--grid", format!("`{text}` is not PATH=V1,V2,..."))
        })?;
        let values = split_list(values)
            .map_err(|m| BatchError::setting("--grid", format!("{}: {m}", path.trim())))?;
        Ok(AxisSpec {
            flag: "--grid",
            path: path.trim().to_string(),
            values,
        })
    }

    /// The axis of a shorthand `flag` of `path` with the numbers `values`.
    pub fn numbers(flag: &'static str, path: &str, values: &[f64]) -> AxisSpec {
        let text = |x: f64| {
            if x.is_nan() {
                "nan".to_string()
            } else {
                fmt_f64(x)
            }
        };
        AxisSpec {
            flag,
            path: path.to_string(),
            values: values.iter().map(|&x| text(x)).collect(),
        }
    }
}

/// Parses the comma-separated numbers of a shorthand `flag` (`--tp 0.7,0.9`); empty items
/// and words are errors naming the flag.
pub fn parse_list(flag: &'static str, text: &str) -> Result<Vec<f64>, BatchError> {
    if text.trim().is_empty() {
        return Err(BatchError::setting(
            flag,
            "empty list (expected numbers, e.g. 0.7,0.9)",
        ));
    }
    text.split(',')
        .map(|item| {
            let item = item.trim();
            if item.is_empty() {
                return Err(BatchError::setting(
                    flag,
                    format!("`{text}` has an empty item"),
                ));
            }
            item.parse::<f64>()
                .map_err(|_| BatchError::setting(flag, format!("`{item}` is not a number")))
        })
        .collect()
}

/// The axes of a sweep as asked for.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GridAxes {
    /// The axes, in order.
    pub axes: Vec<AxisSpec>,
}

/// A valid axis: its flag, its path in normal form and its values in grid order.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    flag: &'static str,
    path: String,
    values: Vec<Override>,
}

impl Axis {
    /// The flag that gave it.
    pub fn flag(&self) -> &'static str {
        self.flag
    }

    /// Its field path, in normal form.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Its values as TOML text, in grid order.
    pub fn values(&self) -> Vec<String> {
        self.values.iter().map(Override::value_text).collect()
    }

    /// Its values as a reader reads them (strings without quotes), in grid order.
    pub fn shown(&self) -> Vec<String> {
        self.values.iter().map(Override::value_shown).collect()
    }

    /// Its values as numbers, when all are.
    pub fn numbers(&self) -> Option<Vec<f64>> {
        self.values.iter().map(Override::number).collect()
    }
}

/// A valid grid: its axes and its cells in grid order.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    axes: Vec<Axis>,
    cells: Vec<Cell>,
}

/// One point of the grid: the index of its value on every axis.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Cell {
    /// Its index in grid order.
    pub index: usize,
    /// The index of its value on each axis.
    pub at: Vec<usize>,
}

fn problem(flag: &'static str, path: &str, message: impl std::fmt::Display) -> BatchError {
    BatchError::setting(flag, format!("{path}: {message}"))
}

impl GridAxes {
    /// The grid, or every problem, each naming its flag.
    pub fn build(self) -> Result<Grid, Vec<BatchError>> {
        let mut problems = Vec::new();
        let mut axes: Vec<Axis> = Vec::new();
        if self.axes.is_empty() {
            problems.push(BatchError::setting(
                "--grid",
                "no axis given (e.g. --grid planner.p_confirm=0.8,0.9, or --tp and --fp)",
            ));
        }
        for spec in self.axes {
            let path = match canonical_path(&spec.path) {
                Ok(p) => p,
                Err(m) => {
                    problems.push(BatchError::setting(spec.flag, m));
                    continue;
                }
            };
            if let Some(other) = axes.iter().find(|a| paths_overlap(&a.path, &path)) {
                problems.push(problem(
                    spec.flag,
                    &path,
                    format!("is swept twice (also by {} {})", other.flag, other.path),
                ));
                continue;
            }
            if spec.values.is_empty() {
                problems.push(problem(spec.flag, &path, "empty list"));
                continue;
            }
            let mut values = Vec::new();
            for text in &spec.values {
                let label = match spec.flag {
                    "--grid" => format!("--grid {path}={text}"),
                    flag => format!("{flag} {text}"),
                };
                match Override::new(&label, &path, text) {
                    Ok(o) => values.push(o),
                    Err(m) => problems.push(problem(spec.flag, &path, m)),
                }
            }
            if values.len() != spec.values.len() {
                continue;
            }
            let numbers: Option<Vec<f64>> = values.iter().map(Override::number).collect();
            let repeated = match &numbers {
                Some(_) => {
                    values.sort_by(|a, b| {
                        let (x, y) = (a.number(), b.number());
                        x.unwrap_or(f64::NAN).total_cmp(&y.unwrap_or(f64::NAN))
                    });
                    values.windows(2).any(|w| w[0].number() == w[1].number())
                }
                None => values
                    .iter()
                    .enumerate()
                    .any(|(i, v)| values[..i].iter().any(|u| u.value_text() == v.value_text())),
            };
            if repeated {
                problems.push(problem(spec.flag, &path, "a value is given twice"));
                continue;
            }
            axes.push(Axis {
                flag: spec.flag,
                path,
                values,
            });
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let mut cells = vec![Vec::new()];
        for axis in &axes {
            cells = cells
                .into_iter()
                .flat_map(|at: Vec<usize>| {
                    (0..axis.values.len()).map(move |i| {
                        let mut next = at.clone();
                        next.push(i);
                        next
                    })
                })
                .collect();
        }
        let cells = cells
            .into_iter()
            .enumerate()
            .map(|(index, at)| Cell { index, at })
            .collect();
        Ok(Grid { axes, cells })
    }
}

impl Grid {
    /// The axes, in order.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The cells in grid order.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// The overrides of `cell`: its value on every axis.
    pub fn overrides(&self, cell: &Cell) -> Vec<Override> {
        self.axes
            .iter()
            .zip(&cell.at)
            .map(|(axis, &i)| axis.values[i].clone())
            .collect()
    }

    /// The values of `cell` as a reader reads them, one per axis.
    pub fn shown(&self, cell: &Cell) -> Vec<String> {
        self.overrides(cell)
            .iter()
            .map(Override::value_shown)
            .collect()
    }

    /// `cell` in words: `PATH=VALUE` per axis, separated by spaces.
    pub fn describe(&self, cell: &Cell) -> String {
        self.overrides(cell)
            .iter()
            .map(Override::assignment)
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The `--set` assignments that reproduce a run of `cell` on top of `set`, in the order
    /// the scenario applies them; the problem when a path of `set` is also the grid's.
    pub fn assignments(
        &self,
        cell: &Cell,
        set: &[Override],
    ) -> Result<Vec<String>, phantasis_scenario::Problem> {
        let mut all: Vec<Override> = set.to_vec();
        all.extend(self.overrides(cell));
        phantasis_scenario::Overrides::new(all).map(|o| o.assignments())
    }
}

/// The scenario of every cell of `grid`: `base` with the cell's overrides on top of its
/// own, each checked as a file is. `Err` with every problem once, each naming its flag and
/// value.
pub fn cell_scenarios(base: &Scenario, grid: &Grid) -> Result<Vec<Scenario>, Vec<String>> {
    let mut scenarios = Vec::new();
    let mut problems: Vec<String> = Vec::new();
    for cell in grid.cells() {
        match base.with(&grid.overrides(cell)) {
            Ok(s) => scenarios.push(s),
            Err(e) => {
                for p in e.problems {
                    let line = p.to_string();
                    if !problems.contains(&line) {
                        problems.push(line);
                    }
                }
            }
        }
    }
    if problems.is_empty() {
        Ok(scenarios)
    } else {
        Err(problems)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(flag: &'static str, path: &str, values: &[&str]) -> AxisSpec {
        AxisSpec {
            flag,
            path: path.to_string(),
            values: values.iter().map(|v| v.to_string()).collect(),
        }
    }

    #[test]
    fn cells_are_the_product_with_the_first_axis_slowest() {
        let grid = GridAxes {
            axes: vec![
                axis("--grid", "planner.p_confirm", &["0.9", "0.6", "0.8"]),
                axis("--grid", "planner.weighting", &["paper", "existence"]),
            ],
        }
        .build()
        .expect("valid");
        let shown: Vec<Vec<String>> = grid.cells().iter().map(|c| grid.shown(c)).collect();
        let want: Vec<Vec<&str>> = vec![
            vec!["0.6", "paper"],
            vec!["0.6", "existence"],
            vec!["0.8", "paper"],
            vec!["0.8", "existence"],
            vec!["0.9", "paper"],
            vec!["0.9", "existence"],
        ];
        assert_eq!(shown, want);
        assert_eq!(
            grid.describe(&grid.cells()[1]),
            "planner.p_confirm=0.6 planner.weighting=\"existence\""
        );
        assert_eq!(grid.cells()[5].index, 5);
    }

    #[test]
    fn bad_axes_are_named_by_their_flag() {
        let messages = |axes: Vec<AxisSpec>| -> Vec<String> {
            GridAxes { axes }
                .build()
                .err()
                .map_or(Vec::new(), |e| e.iter().map(|e| e.to_string()).collect())
        };
        assert_eq!(
            messages(vec![axis("--tp", "sensor.tp", &["0.9", "0.90"])]),
            ["--tp: sensor.tp: a value is given twice"]
        );
        assert_eq!(
            messages(vec![
                axis("--tp", "sensor.tp", &["0.9"]),
                axis("--grid", "sensor.tp", &["0.8"])
            ]),
            ["--grid: sensor.tp: is swept twice (also by --tp sensor.tp)"]
        );
        assert_eq!(
            messages(vec![axis("--grid", "sensor..tp", &["1"])]),
            ["--grid: `sensor..tp` is not a field path (a name is letters, digits, `_` and `-`, or quoted)"]
        );
        assert_eq!(messages(vec![]).len(), 1);
        assert!(matches!(
            AxisSpec::grid("planner.b_safe"),
            Err(BatchError::Setting {
                field: "--grid",
                ..
            })
        ));
        assert_eq!(
            AxisSpec::grid("planner.b_safe=4, 6,8")
                .expect("valid")
                .values,
            ["4", "6", "8"]
        );
    }
}

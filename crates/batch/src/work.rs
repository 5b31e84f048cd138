//! What a batch runs: its scenarios, its settings and its cells. The Monte Carlo of `mc` is a
//! sweep of one cell, the scenarios as given (with their `--set` overrides); a sweep's cells
//! are the points of its grid, each the scenario with the cell's values written into it.

use phantasis_scenario::Scenario;

use crate::grid::Grid;
use crate::row::ScenarioSet;
use crate::settings::Settings;

/// The cells of a sweep: the grid and the scenario of every cell, in grid order.
#[derive(Debug, Clone, Copy)]
pub struct Cells<'a> {
    /// The grid.
    pub grid: &'a Grid,
    /// The scenario of each cell ([`crate::grid::cell_scenarios`]).
    pub scenarios: &'a [Scenario],
}

/// The scenarios, settings and cells of one batch.
#[derive(Debug, Clone, Copy)]
pub struct Work<'a> {
    /// The scenarios as given (a sweep runs one).
    pub scenarios: &'a ScenarioSet,
    /// The settings.
    pub settings: &'a Settings,
    /// The cells of a sweep; `None` for the Monte Carlo of `mc`: one cell, the scenarios as
    /// given.
    pub sweep: Option<Cells<'a>>,
}

impl<'a> Work<'a> {
    /// The Monte Carlo of `scenarios`.
    pub fn mc(scenarios: &'a ScenarioSet, settings: &'a Settings) -> Work<'a> {
        Work {
            scenarios,
            settings,
            sweep: None,
        }
    }

    /// The sweep of `grid` on `scenarios` (one scenario), whose cells run `cells` (one
    /// scenario per cell of the grid, in grid order).
    pub fn sweep(
        scenarios: &'a ScenarioSet,
        settings: &'a Settings,
        grid: &'a Grid,
        cells: &'a [Scenario],
    ) -> Work<'a> {
        Work {
            scenarios,
            settings,
            sweep: Some(Cells {
                grid,
                scenarios: cells,
            }),
        }
    }

    /// The grid of a sweep.
    pub fn grid(&self) -> Option<&'a Grid> {
        self.sweep.map(|c| c.grid)
    }

    /// How many cells: the grid's, or 1.
    pub fn cells(&self) -> usize {
        self.sweep.map_or(1, |c| c.scenarios.len())
    }

    /// The scenarios that cell `index` runs, sorted by name.
    pub fn scenarios_of(&self, index: usize) -> &'a [Scenario] {
        match self.sweep {
            Some(c) => c.scenarios.get(index).map_or(&[], std::slice::from_ref),
            None => self.scenarios.scenarios(),
        }
    }

    /// The field paths any scenario of the batch draws from `[random]`, sorted: the draw
    /// columns of its rows.
    pub fn draws(&self) -> Vec<String> {
        let cells = self.sweep.map_or(&[][..], |c| c.scenarios);
        let mut draws: Vec<String> = self
            .scenarios
            .scenarios()
            .iter()
            .chain(cells)
            .flat_map(|s| s.random().iter().map(|(key, _)| key.clone()))
            .collect();
        draws.sort();
        draws.dedup();
        draws
    }
}

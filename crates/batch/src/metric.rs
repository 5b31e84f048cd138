//! The table of metrics: each metric of a run once, with its name, how it is read from (and
//! written into) the runner's [`Metrics`], its kind, which direction is worse, and how the
//! result files show it.
//!
//! Everything that lists metrics reads this table: the columns of `runs.csv`, the journal and
//! `sweep_runs.csv` ([`crate::codec`]), the rates and means of `summary.json`
//! ([`crate::summary`]), the tables of `summary.md` ([`crate::markdown`]), the estimates of
//! `sweep.csv` ([`crate::sweep`]), the figures ([`crate::plots`], [`crate::heatmap`]) and the
//! regression gate ([`crate::regress`]). A new metric is a field of [`Metrics`] computed by the
//! runner, and here a variant, its place in [`Metric::ALL`] (and in [`Metric::READING`] or
//! [`Metric::DIAGNOSTICS`] to be shown in `summary.md`), and its [`Spec`].
//!
//! A metric's kind is its [`Access`]: a yes/no outcome is summarized as a rate (over the runs
//! that have it), a number or a count per run as the mean of its finite values (a number a
//! run does not have is left out).
//!
//! The diagnostics of a run (`phantasis_runner::diagnostics`: the suspect's detection,
//! listing and confirmation, plan-Z fallbacks by reason, `avoidable`) are metrics of the
//! table too, so the records, the journal, the shards, the merge and `summary.json` carry
//! them; the regression gate does not compare them, and `summary.md` and the report page show
//! them in a table of their own ([`Metric::DIAGNOSTICS`]) after the full table and the split
//! of [`SPLITS`].

use phantasis_runner::metrics::Metrics;

/// A metric of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Metric {
    /// The ego collided with a real object.
    Collision,
    /// Relative speed at the first overlap, m/s (0 without collision).
    ImpactSpeed,
    /// Smallest bumper-to-bumper gap to a real object ahead in the lane, m (inf if none).
    MinGap,
    /// Smallest time to collision, s (inf if never closing).
    MinTtc,
    /// Largest deceleration, m/s².
    MaxDecel,
    /// Largest absolute longitudinal jerk, m/s³.
    MaxJerk,
    /// Root mean square longitudinal jerk, m/s³.
    RmsJerk,
    /// A deceleration beyond 4.05 m/s².
    HarshBrake,
    /// Every nuPlan comfort bound held.
    ComfortOk,
    /// Time lost against an unobstructed ego at `v_ref`, s.
    TimeLost,
    /// Replans that fell back to plan Z.
    PlanZCount,
    /// Time the ego's rear passed the far edge of the last conflict zone, s.
    TimeToCross,
    /// A full brake from the state at the suspect's entry into the object list could stop
    /// before it (real suspects only).
    Avoidable,
    /// Time of the suspect's first detection, s.
    DetectT,
    /// Distance of the suspect's rear ahead of the ego's front at its first detection, m.
    DetectDist,
    /// Time to collision at the suspect's first detection, s.
    DetectTtc,
    /// Time the suspect entered the planner's object list, s.
    ListedT,
    /// Distance of the suspect's rear ahead of the ego's front at its listing, m.
    ListedDist,
    /// Time to collision at the suspect's listing, s.
    ListedTtc,
    /// Time the suspect's existence first reached `p_confirm`, s.
    ConfirmT,
    /// Times the suspect's track was lost and born again.
    TrackRebirths,
    /// Plan-Z fallbacks of an infeasible request.
    PlanZInfeasible,
    /// Plan-Z fallbacks of a failed solve.
    PlanZSolver,
    /// Plan-Z fallbacks while holding at standstill.
    PlanZStandstill,
    /// Replans whose rows the planner relaxed within its noise tolerance.
    RelaxedCount,
}

/// Which direction of a metric is worse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Worse {
    /// A larger value (or rate) is worse.
    Higher,
    /// A smaller value (or rate) is worse.
    Lower,
}

/// How a metric is read from and written into [`Metrics`]: its kind.
#[derive(Debug, Clone, Copy)]
pub enum Access {
    /// A yes/no outcome, summarized as a rate.
    Flag {
        /// Reads it.
        get: fn(&Metrics) -> bool,
        /// Writes it.
        set: fn(&mut Metrics, bool),
    },
    /// A number, summarized as the mean of its finite values.
    Number {
        /// Reads it.
        get: fn(&Metrics) -> f64,
        /// Writes it.
        set: fn(&mut Metrics, f64),
    },
    /// A count per run, summarized as a mean and written as an integer.
    Count {
        /// Reads it.
        get: fn(&Metrics) -> u32,
        /// Writes it.
        set: fn(&mut Metrics, u32),
    },
    /// A number that a run may not have (the metric does not apply to its scenario),
    /// summarized as the mean of the finite values of the runs that have it.
    Optional {
        /// Reads it.
        get: fn(&Metrics) -> Option<f64>,
        /// Writes it.
        set: fn(&mut Metrics, Option<f64>),
    },
    /// A yes/no outcome that a run may not have, summarized as a rate over the runs that
    /// have it.
    OptionalFlag {
        /// Reads it.
        get: fn(&Metrics) -> Option<bool>,
        /// Writes it.
        set: fn(&mut Metrics, Option<bool>),
    },
}

/// Everything the result files need to know of one metric.
#[derive(Debug, Clone, Copy)]
pub struct Spec {
    /// Its name: the column of `runs.csv`, the key of `summary.json` and of a baseline.
    pub name: &'static str,
    /// How it is read and written, and so its kind.
    pub access: Access,
    /// Which direction is worse (the regression gate's rule).
    pub worse: Worse,
    /// Its short name in the tables of `summary.md`.
    pub short: &'static str,
    /// Its name in figure captions and axes.
    pub title: &'static str,
    /// Its unit (empty for a rate).
    pub unit: &'static str,
    /// For a mean over part of the runs: what the counted runs are (`finite`, `crossed`),
    /// shown in `summary.md` as `(finite/runs)`.
    pub counted: Option<&'static str>,
    /// The smallest value a run can have (`Some(0.0)` for a nonnegative quantity), where
    /// there is one: the reported intervals of its mean are clamped there
    /// ([`crate::summary::Summary::reported`]).
    pub lower_bound: Option<f64>,
    /// Shown in the paired differences of `summary.md`.
    pub paired: bool,
    /// Estimated per cell in `sweep.csv`.
    pub swept: bool,
    /// Recorded and compared by the regression gate's baseline.
    pub gated: bool,
}

/// Rates of `summary.json` and `summary.md` split by another yes/no metric: the rate of the
/// first among the runs where the second holds, and among those where it does not.
pub const SPLITS: [(Metric, Metric); 1] = [(Metric::Collision, Metric::Avoidable)];

impl Metric {
    /// Every metric, in the column order of `runs.csv` and the key order of `summary.json`.
    pub const ALL: [Metric; 25] = [
        Metric::Collision,
        Metric::ImpactSpeed,
        Metric::MinGap,
        Metric::MinTtc,
        Metric::MaxDecel,
        Metric::MaxJerk,
        Metric::RmsJerk,
        Metric::HarshBrake,
        Metric::ComfortOk,
        Metric::TimeLost,
        Metric::PlanZCount,
        Metric::TimeToCross,
        Metric::Avoidable,
        Metric::DetectT,
        Metric::DetectDist,
        Metric::DetectTtc,
        Metric::ListedT,
        Metric::ListedDist,
        Metric::ListedTtc,
        Metric::ConfirmT,
        Metric::TrackRebirths,
        Metric::PlanZInfeasible,
        Metric::PlanZSolver,
        Metric::PlanZStandstill,
        Metric::RelaxedCount,
    ];

    /// The headline of a batch: the numbers a reader looks for first, in `summary.md`'s
    /// headline tables, the report page and the lines `mc` prints at its end.
    pub const HEADLINE: [Metric; 3] = [Metric::Collision, Metric::HarshBrake, Metric::TimeLost];

    /// The rows of the full tables of `summary.md`, in reading order: the outcomes, then the
    /// means a reader compares first (the diagnostics have a table of their own,
    /// [`Metric::DIAGNOSTICS`]).
    pub const READING: [Metric; 12] = [
        Metric::Collision,
        Metric::HarshBrake,
        Metric::ComfortOk,
        Metric::MaxDecel,
        Metric::TimeLost,
        Metric::ImpactSpeed,
        Metric::MaxJerk,
        Metric::RmsJerk,
        Metric::MinGap,
        Metric::MinTtc,
        Metric::PlanZCount,
        Metric::TimeToCross,
    ];

    /// The rows of the diagnostics tables of `summary.md`: why a run went as it did (the
    /// suspect's detection, listing and confirmation, plan-Z fallbacks by reason), every
    /// metric of [`Metric::ALL`] that [`Metric::READING`] does not list.
    pub const DIAGNOSTICS: [Metric; 13] = [
        Metric::Avoidable,
        Metric::DetectT,
        Metric::DetectDist,
        Metric::DetectTtc,
        Metric::ListedT,
        Metric::ListedDist,
        Metric::ListedTtc,
        Metric::ConfirmT,
        Metric::TrackRebirths,
        Metric::PlanZInfeasible,
        Metric::PlanZSolver,
        Metric::PlanZStandstill,
        Metric::RelaxedCount,
    ];

    /// The metric's facts.
    pub const fn spec(self) -> Spec {
        use Access::{Count, Flag, Number, Optional, OptionalFlag};
        // What most metrics share; each one names its access.
        const BASE: Spec = Spec {
            name: "",
            access: Flag {
                get: |m| m.collision,
                set: |m, v| m.collision = v,
            },
            worse: Worse::Higher,
            short: "",
            title: "",
            unit: "",
            counted: None,
            lower_bound: None,
            paired: false,
            swept: false,
            gated: true,
        };
        // What the diagnostics share: not compared by the regression gate.
        const DIAGNOSTIC: Spec = Spec {
            gated: false,
            ..BASE
        };
        match self {
            Metric::Collision => Spec {
                name: "collision",
                access: Flag {
                    get: |m| m.collision,
                    set: |m, v| m.collision = v,
                },
                short: "collision",
                title: "collision rate",
                paired: true,
                swept: true,
                ..BASE
            },
            Metric::ImpactSpeed => Spec {
                name: "impact_speed",
                access: Number {
                    get: |m| m.impact_speed,
                    set: |m, v| m.impact_speed = v,
                },
                short: "impact speed",
                title: "impact speed",
                unit: "m/s",
                paired: true,
                lower_bound: Some(0.0),
                ..BASE
            },
            Metric::MinGap => Spec {
                name: "min_gap",
                access: Number {
                    get: |m| m.min_gap,
                    set: |m, v| m.min_gap = v,
                },
                worse: Worse::Lower,
                short: "min gap",
                title: "minimum gap",
                unit: "m",
                counted: Some("finite"),
                lower_bound: Some(0.0),
                ..BASE
            },
            Metric::MinTtc => Spec {
                name: "min_ttc",
                access: Number {
                    get: |m| m.min_ttc,
                    set: |m, v| m.min_ttc = v,
                },
                worse: Worse::Lower,
                short: "min TTC",
                title: "minimum time to collision",
                unit: "s",
                counted: Some("finite"),
                lower_bound: Some(0.0),
                ..BASE
            },
            Metric::MaxDecel => Spec {
                name: "max_decel",
                access: Number {
                    get: |m| m.max_decel,
                    set: |m, v| m.max_decel = v,
                },
                short: "max decel",
                title: "max deceleration",
                unit: "m/s²",
                paired: true,
                swept: true,
                lower_bound: Some(0.0),
                ..BASE
            },
            Metric::MaxJerk => Spec {
                name: "max_jerk",
                access: Number {
                    get: |m| m.max_jerk,
                    set: |m, v| m.max_jerk = v,
                },
                short: "max jerk",
                title: "max jerk",
                unit: "m/s³",
                paired: true,
                lower_bound: Some(0.0),
                ..BASE
            },
            Metric::RmsJerk => Spec {
                name: "rms_jerk",
                access: Number {
                    get: |m| m.rms_jerk,
                    set: |m, v| m.rms_jerk = v,
                },
                short: "rms jerk",
                title: "rms jerk",
                unit: "m/s³",
                lower_bound: Some(0.0),
                ..BASE
            },
            Metric::HarshBrake => Spec {
                name: "harsh_brake",
                access: Flag {
                    get: |m| m.harsh_brake,
                    set: |m, v| m.harsh_brake = v,
                },
                short: "harsh brake",
                title: "harsh-brake rate",
                paired: true,
                swept: true,
                ..BASE
            },
            Metric::ComfortOk => Spec {
                name: "comfort_ok",
                access: Flag {
                    get: |m| m.comfort_ok,
                    set: |m, v| m.comfort_ok = v,
                },
                worse: Worse::Lower,
                short: "comfort ok",
                title: "comfort rate",
                paired: true,
                swept: true,
                ..BASE
            },
            Metric::TimeLost => Spec {
                name: "time_lost",
                access: Number {
                    get: |m| m.time_lost,
                    set: |m, v| m.time_lost = v,
                },
                short: "time lost",
                title: "time lost",
                unit: "s",
                paired: true,
                swept: true,
                ..BASE
            },
            Metric::PlanZCount => Spec {
                name: "plan_z_count",
                access: Count {
                    get: |m| m.plan_z_count,
                    set: |m, v| m.plan_z_count = v,
                },
                short: "plan Z",
                title: "plan-Z fallbacks",
                unit: "per run",
                lower_bound: Some(0.0),
                ..BASE
            },
            Metric::TimeToCross => Spec {
                name: "time_to_cross",
                access: Optional {
                    get: |m| m.time_to_cross,
                    set: |m, v| m.time_to_cross = v,
                },
                short: "time to cross",
                title: "time to cross",
                unit: "s",
                counted: Some("crossed"),
                gated: false,
                lower_bound: Some(0.0),
                ..BASE
            },
            Metric::Avoidable => Spec {
                name: "avoidable",
                access: OptionalFlag {
                    get: |m| m.diagnostics.avoidable,
                    set: |m, v| m.diagnostics.avoidable = v,
                },
                worse: Worse::Lower,
                short: "avoidable",
                title: "avoidable rate",
                ..DIAGNOSTIC
            },
            Metric::DetectT => Spec {
                name: "detect_t",
                access: Optional {
                    get: |m| m.diagnostics.detect_t,
                    set: |m, v| m.diagnostics.detect_t = v,
                },
                short: "first detection",
                title: "time of the first detection",
                unit: "s",
                counted: Some("detected"),
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::DetectDist => Spec {
                name: "detect_dist",
                access: Optional {
                    get: |m| m.diagnostics.detect_dist,
                    set: |m, v| m.diagnostics.detect_dist = v,
                },
                worse: Worse::Lower,
                short: "distance at first detection",
                title: "distance at the first detection",
                unit: "m",
                counted: Some("detected"),
                ..DIAGNOSTIC
            },
            Metric::DetectTtc => Spec {
                name: "detect_ttc",
                access: Optional {
                    get: |m| m.diagnostics.detect_ttc,
                    set: |m, v| m.diagnostics.detect_ttc = v,
                },
                worse: Worse::Lower,
                short: "TTC at first detection",
                title: "time to collision at the first detection",
                unit: "s",
                counted: Some("finite"),
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::ListedT => Spec {
                name: "listed_t",
                access: Optional {
                    get: |m| m.diagnostics.listed_t,
                    set: |m, v| m.diagnostics.listed_t = v,
                },
                short: "listed",
                title: "time of the entry into the object list",
                unit: "s",
                counted: Some("listed"),
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::ListedDist => Spec {
                name: "listed_dist",
                access: Optional {
                    get: |m| m.diagnostics.listed_dist,
                    set: |m, v| m.diagnostics.listed_dist = v,
                },
                worse: Worse::Lower,
                short: "distance at listing",
                title: "distance at the entry into the object list",
                unit: "m",
                counted: Some("listed"),
                ..DIAGNOSTIC
            },
            Metric::ListedTtc => Spec {
                name: "listed_ttc",
                access: Optional {
                    get: |m| m.diagnostics.listed_ttc,
                    set: |m, v| m.diagnostics.listed_ttc = v,
                },
                worse: Worse::Lower,
                short: "TTC at listing",
                title: "time to collision at the entry into the object list",
                unit: "s",
                counted: Some("finite"),
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::ConfirmT => Spec {
                name: "confirm_t",
                access: Optional {
                    get: |m| m.diagnostics.confirm_t,
                    set: |m, v| m.diagnostics.confirm_t = v,
                },
                short: "confirmed",
                title: "time existence reached p_confirm",
                unit: "s",
                counted: Some("confirmed"),
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::TrackRebirths => Spec {
                name: "track_rebirths",
                access: Count {
                    get: |m| m.diagnostics.track_rebirths,
                    set: |m, v| m.diagnostics.track_rebirths = v,
                },
                short: "track rebirths",
                title: "rebirths of the suspect's track",
                unit: "per run",
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::PlanZInfeasible => Spec {
                name: "plan_z_infeasible",
                access: Count {
                    get: |m| m.diagnostics.plan_z_infeasible,
                    set: |m, v| m.diagnostics.plan_z_infeasible = v,
                },
                short: "plan Z infeasible",
                title: "plan-Z fallbacks of infeasible requests",
                unit: "per run",
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::PlanZSolver => Spec {
                name: "plan_z_solver",
                access: Count {
                    get: |m| m.diagnostics.plan_z_solver,
                    set: |m, v| m.diagnostics.plan_z_solver = v,
                },
                short: "plan Z solver",
                title: "plan-Z fallbacks of failed solves",
                unit: "per run",
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::PlanZStandstill => Spec {
                name: "plan_z_standstill",
                access: Count {
                    get: |m| m.diagnostics.plan_z_standstill,
                    set: |m, v| m.diagnostics.plan_z_standstill = v,
                },
                short: "plan Z standstill",
                title: "plan-Z fallbacks at standstill",
                unit: "per run",
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
            Metric::RelaxedCount => Spec {
                name: "relaxed_count",
                access: Count {
                    get: |m| m.diagnostics.relaxed_count,
                    set: |m, v| m.diagnostics.relaxed_count = v,
                },
                short: "relaxed",
                title: "replans with relaxed rows",
                unit: "per run",
                lower_bound: Some(0.0),
                ..DIAGNOSTIC
            },
        }
    }

    /// Its name (the column of `runs.csv`, the key of `summary.json`).
    pub const fn name(self) -> &'static str {
        self.spec().name
    }

    /// The metric called `name`, if any.
    pub fn named(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Whether it is a yes/no outcome, summarized as a rate.
    pub fn is_rate(self) -> bool {
        matches!(
            self.spec().access,
            Access::Flag { .. } | Access::OptionalFlag { .. }
        )
    }

    /// A yes/no outcome of `m` (`None` for a metric that is a number, or an outcome the
    /// run does not have).
    pub fn outcome(self, m: &Metrics) -> Option<bool> {
        match self.spec().access {
            Access::Flag { get, .. } => Some(get(m)),
            Access::OptionalFlag { get, .. } => get(m),
            _ => None,
        }
    }

    /// A number of `m` as a mean takes it: a count as a float, a number the run does not
    /// have (or a yes/no outcome) as NaN, which every mean leaves out with the other
    /// non-finite values.
    pub fn number(self, m: &Metrics) -> f64 {
        match self.spec().access {
            Access::Number { get, .. } => get(m),
            Access::Count { get, .. } => f64::from(get(m)),
            Access::Optional { get, .. } => get(m).unwrap_or(f64::NAN),
            Access::Flag { .. } | Access::OptionalFlag { .. } => f64::NAN,
        }
    }

    /// Its column in `summary.md`: short name, unit, and what a partial mean counts.
    pub fn column(self) -> String {
        let spec = self.spec();
        let mut text = spec.short.to_string();
        if !spec.unit.is_empty() {
            text.push(' ');
            text.push_str(spec.unit);
        }
        if let Some(counted) = spec.counted {
            text.push_str(&format!(" ({counted}/runs)"));
        }
        text
    }

    /// Its figure axis: the title and the unit (a rate in %).
    pub fn axis(self) -> String {
        let spec = self.spec();
        let unit = if self.is_rate() { "%" } else { spec.unit };
        format!("{} ({unit})", spec.title)
    }

    /// Its figure caption: the title, capitalized.
    pub fn caption(self) -> String {
        crate::format::capitalized(self.spec().title)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_metric_is_listed_once_in_each_order() {
        let mut all = Metric::ALL.to_vec();
        all.sort();
        all.dedup();
        assert_eq!(all.len(), Metric::ALL.len());
        // summary.md shows every metric once: the compared ones in the full tables, the
        // others in the diagnostics.
        let mut shown: Vec<Metric> = Metric::READING
            .into_iter()
            .chain(Metric::DIAGNOSTICS)
            .collect();
        shown.sort();
        assert_eq!(shown, all);
        let compared: Vec<Metric> = Metric::ALL
            .into_iter()
            .filter(|m| m.spec().gated || m.spec().paired || m.spec().swept)
            .collect();
        assert!(
            compared.iter().all(|m| Metric::READING.contains(m)),
            "{compared:?}"
        );
        for m in Metric::ALL {
            assert_eq!(Metric::named(m.name()), Some(m));
        }
    }

    #[test]
    fn getters_and_setters_address_the_same_field() {
        // Each setter writes a value its getter must read back, and no other metric changes.
        for m in Metric::ALL {
            let mut written = Metrics::default();
            match m.spec().access {
                Access::Flag { get, set } => {
                    set(&mut written, true);
                    assert!(get(&written), "{m:?}");
                }
                Access::Number { get, set } => {
                    set(&mut written, 2.5);
                    assert_eq!(get(&written), 2.5, "{m:?}");
                }
                Access::Count { get, set } => {
                    set(&mut written, 7);
                    assert_eq!(get(&written), 7, "{m:?}");
                }
                Access::Optional { get, set } => {
                    set(&mut written, Some(2.5));
                    assert_eq!(get(&written), Some(2.5), "{m:?}");
                }
                Access::OptionalFlag { get, set } => {
                    set(&mut written, Some(true));
                    assert_eq!(get(&written), Some(true), "{m:?}");
                }
            }
            let changed: Vec<Metric> = Metric::ALL
                .into_iter()
                .filter(|other| {
                    let blank = Metrics::default();
                    other.outcome(&written) != other.outcome(&blank)
                        || other.number(&written).to_bits() != other.number(&blank).to_bits()
                })
                .collect();
            assert_eq!(changed, vec![m]);
        }
    }

    #[test]
    fn columns_and_axes_read_as_the_files_show_them() {
        assert_eq!(Metric::MaxDecel.column(), "max decel m/s²");
        assert_eq!(Metric::MinGap.column(), "min gap m (finite/runs)");
        assert_eq!(Metric::Collision.column(), "collision");
        assert_eq!(Metric::HarshBrake.axis(), "harsh-brake rate (%)");
        assert_eq!(Metric::TimeLost.axis(), "time lost (s)");
        assert_eq!(Metric::MaxDecel.caption(), "Max deceleration");
    }
}

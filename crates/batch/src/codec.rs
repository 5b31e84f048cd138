//! The row schema: one run row as `runs.csv`, the journal and a sweep's `runs.csv` and
//! `sweep_runs.csv` hold it, written with the csv crate and read with serde, field by column
//! name. The metric columns are those of the metric table ([`Metric::ALL`]); the draw
//! columns, one per field path that a scenario of the batch draws from `[random]`, and a
//! sweep's axis columns are the batch's [`Schema`].
//!
//! Columns of `runs.csv` ([`Layout::Runs`]): `scenario`, `plan`, `run`, `seed`,
//! `suspect_real`, `status`, one `random.<path>` column per draw, one column per metric,
//! `set`, `error`. A sweep's `runs.csv` ([`Layout::SweepRuns`]) starts with `cell` (the
//! cell's index in grid order) and one column per axis (the cell's value, by the axis's
//! path). The journal and `sweep_runs.csv` ([`Layout::Journal`]) start with `cell`, leave
//! out `set` (the configuration they belong to has it) and add the solve-time columns of
//! `timing.csv` last ([`SOLVE_COLUMNS`]: the median and largest solve time, the replans per
//! deciding stage and the solve-time histogram), and keep an error message verbatim (CSV
//! quoting keeps its line breaks), where `runs.csv` writes it on one line.
//!
//! Text of a field: a flag is `true` / `false`, a number Rust's shortest round-trip text
//! ([`fmt_f64`]: reading it back gives the same bits; `inf` for an infinite one), a count an
//! integer; the solve-time histogram `solve_us_bins` its filled bins as `LOWER:COUNT` (the
//! bin's lower edge, µs, and its replans; [`phantasis_runner::replan_times`]) in order of
//! time, separated by spaces; a value that does not exist (a metric of a failed run, a
//! number the run does not have, a draw of another scenario, an unknown ground truth) is an
//! empty field. `set` is the
//! run's `--set` flags, shell-quoted ([`phantasis_scenario::set_flags`]): `phantasis run FILE
//! --plan P --seed SEED` followed by it reproduces the row.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use csv::StringRecord;
use phantasis_model::Policy;
use phantasis_runner::metrics::Metrics;
use phantasis_runner::replan_times::{PathCounts, ReplanTimes};
use serde::{Serialize, Serializer};

use crate::error::BatchError;
use crate::files::write_atomic_with;
use crate::format::{fmt_f64, fmt_opt};
use crate::metric::{Access, Metric};
use crate::row::{Outcome, RunRow};

/// Which file a row is written to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// `runs.csv` of `mc`.
    Runs,
    /// `runs.csv` of a sweep: with the cell and its values.
    SweepRuns,
    /// The journal and `sweep_runs.csv`: with the cell and the solve times.
    Journal,
}

/// The columns of a batch's rows beyond the fixed ones.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Schema {
    /// Every field path a scenario of the batch draws, sorted: a column `random.<path>`
    /// each.
    pub draws: Vec<String>,
    /// The axis paths of a sweep, in grid order: a column each in a sweep's `runs.csv`.
    pub axes: Vec<String>,
}

/// The start of a draw column's name.
pub const DRAW_PREFIX: &str = "random.";

/// The columns before the draws and metrics.
const KEY_COLUMNS: [&str; 6] = ["scenario", "plan", "run", "seed", "suspect_real", "status"];

/// The solve-time columns of `timing.csv` and the journal: the run's median and largest
/// solve time, its replans per deciding stage and its solve-time histogram.
pub const SOLVE_COLUMNS: [&str; 7] = [
    "solve_us_p50",
    "solve_us_max",
    "certificate",
    "clarabel",
    "hold",
    "plan_z",
    "solve_us_bins",
];

/// Column names of `timing.csv`, in order: the run's keys, then [`SOLVE_COLUMNS`].
pub const TIMING_COLUMNS: [&str; 11] = [
    "scenario",
    "plan",
    "run",
    "seed",
    SOLVE_COLUMNS[0],
    SOLVE_COLUMNS[1],
    SOLVE_COLUMNS[2],
    SOLVE_COLUMNS[3],
    SOLVE_COLUMNS[4],
    SOLVE_COLUMNS[5],
    SOLVE_COLUMNS[6],
];

/// The fields of the [`SOLVE_COLUMNS`] of a run with metrics `m` (empty for a failed run).
fn solve_fields(m: Option<&Metrics>) -> [String; 7] {
    let Some(m) = m else {
        return Default::default();
    };
    let p = m.replans.paths();
    let bins: Vec<String> = m
        .replans
        .bins()
        .map(|(lo, n)| format!("{lo}:{n}"))
        .collect();
    [
        m.solve_us_p50.to_string(),
        m.solve_us_max.to_string(),
        p.certificate.to_string(),
        p.clarabel.to_string(),
        p.hold.to_string(),
        p.plan_z.to_string(),
        bins.join(" "),
    ]
}

/// The bins of a `solve_us_bins` field, `(lower edge µs, count)`; `Err` when malformed.
fn read_bins(text: &str) -> Result<Vec<(u64, u64)>, ()> {
    text.split_whitespace()
        .map(|bin| {
            let (lo, n) = bin.split_once(':').ok_or(())?;
            Ok((lo.parse().map_err(|_| ())?, n.parse().map_err(|_| ())?))
        })
        .collect()
}

/// The column names of `layout` with `schema`, in order.
pub fn columns(layout: Layout, schema: &Schema) -> Vec<String> {
    let mut columns: Vec<String> = Vec::new();
    if layout != Layout::Runs {
        columns.push("cell".into());
    }
    if layout == Layout::SweepRuns {
        columns.extend(schema.axes.iter().cloned());
    }
    columns.extend(KEY_COLUMNS.map(String::from));
    columns.extend(schema.draws.iter().map(|d| format!("{DRAW_PREFIX}{d}")));
    columns.extend(Metric::ALL.map(|m| m.name().to_string()));
    if layout != Layout::Journal {
        columns.push("set".into());
    }
    columns.push("error".into());
    if layout == Layout::Journal {
        columns.extend(SOLVE_COLUMNS.map(String::from));
    }
    columns
}

/// The text of metric `metric` of `m`.
fn text(metric: Metric, m: &Metrics) -> String {
    match metric.spec().access {
        Access::Flag { get, .. } => get(m).to_string(),
        Access::Number { get, .. } => fmt_f64(get(m)),
        Access::Count { get, .. } => get(m).to_string(),
        Access::Optional { get, .. } => fmt_opt(get(m)),
        Access::OptionalFlag { get, .. } => get(m).map_or(String::new(), |b| b.to_string()),
    }
}

/// Reads the text of metric `metric` into `m`; `Err` when it is malformed.
fn read(metric: Metric, text: &str, m: &mut Metrics) -> Result<(), ()> {
    match metric.spec().access {
        Access::Flag { set, .. } => set(m, text.parse().map_err(|_| ())?),
        Access::Number { set, .. } => set(m, text.parse().map_err(|_| ())?),
        Access::Count { set, .. } => set(m, text.parse().map_err(|_| ())?),
        Access::Optional { set, .. } => set(m, optional(text)?),
        Access::OptionalFlag { set, .. } => set(m, optional(text)?),
    }
    Ok(())
}

/// The value of `text`, `None` when empty; `Err` when malformed.
fn optional<T: std::str::FromStr>(text: &str) -> Result<Option<T>, ()> {
    match text {
        "" => Ok(None),
        t => t.parse().map(Some).map_err(|_| ()),
    }
}

/// One row as a line of a file of `layout`.
#[derive(Debug, Clone, Copy)]
pub struct Line<'a> {
    /// The file's layout.
    pub layout: Layout,
    /// The batch's columns.
    pub schema: &'a Schema,
    /// The row's sweep cell (0 for `mc`; not written in `mc`'s `runs.csv`).
    pub cell: usize,
    /// The cell's values, one per axis (written in a sweep's `runs.csv` only).
    pub values: &'a [String],
    /// The row's `--set` flags ([`phantasis_scenario::set_flags`]; not written in the
    /// journal).
    pub set: &'a str,
    /// The row.
    pub row: &'a RunRow,
}

impl<'a> Line<'a> {
    /// The line of `row` of cell `cell` in the journal's layout ([`Layout::Journal`]: also
    /// `sweep_runs.csv` and a batch's temporary file).
    pub fn journal(schema: &'a Schema, cell: usize, row: &'a RunRow) -> Line<'a> {
        Line {
            layout: Layout::Journal,
            schema,
            cell,
            values: &[],
            set: "",
            row,
        }
    }

    /// The line as CSV text, its line end included.
    pub fn csv(&self) -> Result<Vec<u8>, std::io::Error> {
        let mut writer = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Vec::new());
        writer
            .serialize(self)
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        writer.into_inner().map_err(|e| e.into_error())
    }

    /// The fields of the line, in the order of [`columns`].
    pub fn fields(&self) -> Vec<String> {
        let r = self.row;
        let mut out: Vec<String> = Vec::new();
        if self.layout != Layout::Runs {
            out.push(self.cell.to_string());
        }
        if self.layout == Layout::SweepRuns {
            out.extend(self.values.iter().cloned());
        }
        let metrics = r.metrics();
        out.extend([
            r.scenario.clone(),
            r.plan.to_string(),
            r.run_index.to_string(),
            r.seed.to_string(),
            r.suspect_real.map_or(String::new(), |b| b.to_string()),
            if metrics.is_some() { "ok" } else { "failed" }.to_string(),
        ]);
        for path in &self.schema.draws {
            let value = r.drawn.iter().find(|(key, _)| key == path).map(|d| d.1);
            out.push(fmt_opt(value));
        }
        for metric in Metric::ALL {
            out.push(metrics.map_or(String::new(), |m| text(metric, m)));
        }
        if self.layout != Layout::Journal {
            out.push(self.set.to_string());
        }
        out.push(match r.failure() {
            None => String::new(),
            Some(message) if self.layout == Layout::Journal => message.to_string(),
            Some(message) => message.replace(['\n', '\r'], " "),
        });
        if self.layout == Layout::Journal {
            out.extend(solve_fields(metrics));
        }
        out
    }
}

impl Serialize for Line<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.fields().serialize(serializer)
    }
}

/// One row of `timing.csv`: the run's keys and its wall-clock solve times (empty when failed).
#[derive(Debug, Clone, Copy)]
pub struct TimingLine<'a>(&'a RunRow);

impl<'a> TimingLine<'a> {
    /// The timing row of `row`.
    pub fn of(row: &'a RunRow) -> TimingLine<'a> {
        TimingLine(row)
    }
}

impl TimingLine<'_> {
    /// The fields of the line, in the order of [`TIMING_COLUMNS`].
    pub fn fields(&self) -> Vec<String> {
        let r = self.0;
        let mut fields = vec![
            r.scenario.clone(),
            r.plan.to_string(),
            r.run_index.to_string(),
            r.seed.to_string(),
        ];
        fields.extend(solve_fields(r.metrics()));
        fields
    }
}

impl Serialize for TimingLine<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.fields().serialize(serializer)
    }
}

/// The CSV text of a header of `columns` and `records` (for the error, `path` names the
/// file).
pub fn csv_bytes<T: Serialize, C: AsRef<[u8]>>(
    path: &Path,
    columns: &[C],
    records: impl IntoIterator<Item = T>,
) -> Result<Vec<u8>, BatchError> {
    let mut bytes = Vec::new();
    csv_into(&mut bytes, path, columns, records.into_iter().map(Ok))?;
    Ok(bytes)
}

/// Writes the CSV file `path` of a header of `columns` and `records`, streamed through the
/// atomic write ([`write_atomic_with`]): a batch's row files are never held in memory whole.
pub fn write_csv<T: Serialize, C: AsRef<[u8]>>(
    path: &Path,
    columns: &[C],
    records: impl IntoIterator<Item = T>,
) -> Result<(), BatchError> {
    try_write_csv(path, columns, records.into_iter().map(Ok))
}

/// [`write_csv`] of records that may fail to be read (a batch's rows, read from its
/// temporary file): the first error stops the write, and nothing half-written stays.
pub fn try_write_csv<T: Serialize, C: AsRef<[u8]>>(
    path: &Path,
    columns: &[C],
    records: impl IntoIterator<Item = Result<T, BatchError>>,
) -> Result<(), BatchError> {
    write_atomic_with(path, |w| csv_into(w, path, columns, records))
}

/// The CSV text of a header of `columns` and `records` into `out`.
fn csv_into<T: Serialize, C: AsRef<[u8]>, W: std::io::Write>(
    out: W,
    path: &Path,
    columns: &[C],
    records: impl IntoIterator<Item = Result<T, BatchError>>,
) -> Result<(), BatchError> {
    let mut csv = CsvOut::new(out, path, columns)?;
    for record in records {
        csv.write(record?)?;
    }
    csv.finish()
}

/// A CSV file being written record by record: its header first (for the errors, `path`
/// names the file).
pub struct CsvOut<'a, W: std::io::Write> {
    writer: csv::Writer<W>,
    path: &'a Path,
}

impl<'a, W: std::io::Write> CsvOut<'a, W> {
    /// The file of `columns` into `out`, its header written.
    pub fn new<C: AsRef<[u8]>>(
        out: W,
        path: &'a Path,
        columns: &[C],
    ) -> Result<CsvOut<'a, W>, BatchError> {
        let mut csv = CsvOut {
            writer: csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(out),
            path,
        };
        csv.writer.write_record(columns).map_err(|e| csv.error(e))?;
        Ok(csv)
    }

    fn error(&self, e: csv::Error) -> BatchError {
        BatchError::io(self.path, std::io::Error::other(e.to_string()))
    }

    /// Writes one record.
    pub fn write<T: Serialize>(&mut self, record: T) -> Result<(), BatchError> {
        self.writer.serialize(record).map_err(|e| self.error(e))
    }

    /// Flushes what is buffered.
    pub fn finish(mut self) -> Result<(), BatchError> {
        self.writer
            .flush()
            .map_err(|e| BatchError::io(self.path, e))
    }
}

/// The columns of a CSV file, by name: its header, read once for all its records.
#[derive(Debug, Clone)]
pub struct Columns {
    names: Vec<String>,
    at: HashMap<String, usize>,
}

impl Columns {
    /// The header of column `names`, in order (of a name given twice, the last counts).
    pub fn new<S: AsRef<str>>(names: impl IntoIterator<Item = S>) -> Arc<Columns> {
        let names: Vec<String> = names.into_iter().map(|n| n.as_ref().to_string()).collect();
        let at = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i))
            .collect();
        Arc::new(Columns { names, at })
    }
}

/// The text of one row's fields, by column name, as read from a CSV record with its header.
#[derive(Debug, Clone)]
pub struct Fields {
    columns: Arc<Columns>,
    record: StringRecord,
}

impl Fields {
    /// The fields of `record` named by `headers`; the error says what is wrong.
    pub fn read(headers: &StringRecord, record: &StringRecord) -> Result<Fields, String> {
        Fields::with(&Columns::new(headers), record)
    }

    /// The fields of `record` named by `columns` (the header of the file's every record).
    pub fn with(columns: &Arc<Columns>, record: &StringRecord) -> Result<Fields, String> {
        if record.len() != columns.names.len() {
            return Err(format!(
                "{} fields, expected {}",
                record.len(),
                columns.names.len()
            ));
        }
        Ok(Fields {
            columns: Arc::clone(columns),
            record: record.clone(),
        })
    }

    /// The text of column `name` (empty if the record has none).
    pub fn get(&self, name: &str) -> &str {
        self.columns
            .at
            .get(name)
            .and_then(|&i| self.record.get(i))
            .unwrap_or("")
    }

    /// Whether the record has a column `name`.
    fn has(&self, name: &str) -> bool {
        self.columns.at.contains_key(name)
    }

    /// Whether `other` names the same run (its keys `scenario`, `plan`, `run`, `seed`).
    pub fn same_run(&self, other: &Fields) -> bool {
        KEY_COLUMNS[..4]
            .iter()
            .all(|c| self.has(c) && self.get(c) == other.get(c))
    }

    /// Adds the solve times of `timing`, the `timing.csv` row of the same run.
    pub fn add_solve_times(&mut self, timing: &Fields) {
        let mut names = self.columns.names.clone();
        let mut values: Vec<String> = self.record.iter().map(String::from).collect();
        for c in SOLVE_COLUMNS {
            let value = timing.get(c).to_string();
            match self.columns.at.get(c) {
                Some(&i) => values[i] = value,
                None => {
                    names.push(c.to_string());
                    values.push(value);
                }
            }
        }
        self.columns = Columns::new(names);
        self.record = StringRecord::from(values);
    }

    /// The row the fields hold, with its cell (0 without a `cell` column); the error names
    /// the malformed field.
    pub fn decode(&self) -> Result<(usize, RunRow), String> {
        let bad = |name: &str| format!("{name} `{}` is malformed", self.get(name));
        let number = |name: &str| self.get(name).parse::<u64>().map_err(|_| bad(name));
        let cell = match self.has("cell") {
            false => 0,
            true => self.get("cell").parse::<usize>().map_err(|_| bad("cell"))?,
        };
        let plan = self
            .get("plan")
            .parse::<Policy>()
            .map_err(|_| bad("plan"))?;
        let run_index = number("run")?;
        let seed = number("seed")?;
        let suspect_real =
            optional::<bool>(self.get("suspect_real")).map_err(|()| bad("suspect_real"))?;
        let mut drawn = Vec::new();
        for (column, text) in self.columns.names.iter().zip(self.record.iter()) {
            let Some(path) = column.strip_prefix(DRAW_PREFIX) else {
                continue;
            };
            if let Some(value) = optional::<f64>(text).map_err(|()| bad(column))? {
                drawn.push((path.to_string(), value));
            }
        }
        drawn.sort_by(|a, b| a.0.cmp(&b.0));
        let outcome = match self.get("status") {
            "ok" => {
                let solve = |name: &str| optional::<u64>(self.get(name)).map_err(|()| bad(name));
                let (Some(solve_us_p50), Some(solve_us_max)) =
                    (solve("solve_us_p50")?, solve("solve_us_max")?)
                else {
                    return Err("solve times of a finished run are missing".to_string());
                };
                let paths = PathCounts {
                    certificate: number("certificate")?,
                    clarabel: number("clarabel")?,
                    hold: number("hold")?,
                    plan_z: number("plan_z")?,
                };
                let bins =
                    read_bins(self.get("solve_us_bins")).map_err(|()| bad("solve_us_bins"))?;
                let replans = ReplanTimes::from_parts(&bins, solve_us_max, paths)
                    .map_err(|e| format!("solve_us_bins `{}`: {e}", self.get("solve_us_bins")))?;
                let mut m = Metrics {
                    solve_us_p50,
                    solve_us_max,
                    replans,
                    suspect_real: suspect_real.ok_or_else(|| bad("suspect_real"))?,
                    ..Metrics::default()
                };
                for metric in Metric::ALL {
                    read(metric, self.get(metric.name()), &mut m)
                        .map_err(|()| bad(metric.name()))?;
                }
                Outcome::Ok(m)
            }
            "failed" => Outcome::Failed(self.get("error").to_string()),
            _ => return Err(bad("status")),
        };
        let row = RunRow {
            scenario: self.get("scenario").to_string(),
            plan,
            run_index,
            seed,
            suspect_real,
            drawn,
            outcome,
        };
        Ok((cell, row))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use phantasis_planner::SolvePath;

    fn row(outcome: Outcome) -> RunRow {
        RunRow {
            scenario: "s".to_string(),
            plan: Policy::C,
            run_index: 4,
            seed: 99,
            suspect_real: Some(true),
            drawn: vec![("suspect.s_m".to_string(), 0.1 + 0.2)],
            outcome,
        }
    }

    fn metrics() -> Metrics {
        let mut m = Metrics {
            collision: true,
            impact_speed: 1.0 / 3.0,
            min_gap: f64::INFINITY,
            min_ttc: 2.5e-13,
            max_decel: 12.0,
            max_jerk: -0.0,
            rms_jerk: 1e300,
            harsh_brake: true,
            comfort_ok: false,
            time_lost: 0.1,
            plan_z_count: 7,
            solve_us_p50: 11,
            solve_us_max: 13,
            suspect_real: true,
            time_to_cross: None,
            ..Metrics::default()
        };
        for (us, path) in [(11, SolvePath::Certificate), (13, SolvePath::PlanZ)] {
            m.replans.add(us, path);
        }
        m.diagnostics.avoidable = Some(false);
        m.diagnostics.detect_dist = Some(f64::INFINITY);
        m.diagnostics.plan_z_solver = 2;
        m
    }

    fn schema() -> Schema {
        Schema {
            draws: vec![
                "ego.desired_speed_mps".to_string(),
                "suspect.s_m".to_string(),
            ],
            axes: vec!["planner.weighting".to_string()],
        }
    }

    fn lines(layout: Layout, rows: &[RunRow]) -> String {
        let schema = schema();
        let set = phantasis_scenario::set_flags(&["planner.weighting=\"it's\"".to_string()]);
        let values = ["it's".to_string()];
        let bytes = csv_bytes(
            Path::new("x"),
            &columns(layout, &schema),
            rows.iter().map(|row| Line {
                layout,
                schema: &schema,
                cell: 2,
                values: &values,
                set: &set,
                row,
            }),
        )
        .expect("written");
        String::from_utf8(bytes).expect("utf-8")
    }

    fn decode_all(text: &str) -> Vec<(usize, RunRow)> {
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let headers = reader.headers().expect("headers").clone();
        reader
            .records()
            .map(|r| {
                Fields::read(&headers, &r.expect("record"))
                    .and_then(|f| f.decode())
                    .expect("decodes")
            })
            .collect()
    }

    #[test]
    fn a_runs_line_holds_the_documented_text() {
        let failed = row(Outcome::Failed("panicked: a, \"b\"\nc".to_string()));
        let text = lines(Layout::Runs, &[row(Outcome::Ok(metrics())), failed]);
        let metric_names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        let header = format!(
            "scenario,plan,run,seed,suspect_real,status,random.ego.desired_speed_mps,\
             random.suspect.s_m,{},set,error",
            metric_names.join(",")
        );
        assert!(metric_names[..12]
            .join(",")
            .starts_with("collision,impact_speed,min_gap"));
        let ok = "s,C,4,99,true,ok,,0.30000000000000004,true,0.3333333333333333,inf,2.5e-13,\
                  12.0,-0.0,1e300,true,false,0.1,7,,false,,inf,,,,,,0,0,2,0,0,\
                  \"--set 'planner.weighting=\"\"it'\\''s\"\"'\",";
        let failed = "s,C,4,99,true,failed,,0.30000000000000004,,,,,,,,,,,,,,,,,,,,,,,,,,\
                      \"--set 'planner.weighting=\"\"it'\\''s\"\"'\",\"panicked: a, \"\"b\"\" c\"";
        assert_eq!(text, format!("{header}\n{ok}\n{failed}\n"));
        // A sweep's runs.csv starts with the cell and its values.
        let sweep = lines(Layout::SweepRuns, &[row(Outcome::Ok(metrics()))]);
        assert!(
            sweep.starts_with("cell,planner.weighting,scenario,"),
            "{sweep}"
        );
        assert!(sweep
            .lines()
            .nth(1)
            .is_some_and(|l| l.starts_with("2,it's,s,C,4,")));
    }

    #[test]
    fn journal_lines_read_back_bit_for_bit() {
        let with_cross = Metrics {
            time_to_cross: Some(f64::INFINITY),
            ..metrics()
        };
        let rows = [
            row(Outcome::Ok(metrics())),
            row(Outcome::Ok(with_cross)),
            RunRow {
                suspect_real: None,
                drawn: Vec::new(),
                ..row(Outcome::Failed("line\r\nbreaks, kept".to_string()))
            },
        ];
        let back = decode_all(&lines(Layout::Journal, &rows));
        assert_eq!(back.len(), 3);
        for ((cell, got), want) in back.iter().zip(&rows) {
            assert_eq!(*cell, 2);
            assert_eq!(got, want);
        }
        // PartialEq would also accept 0.0 for -0.0.
        let bits = |r: &RunRow| r.metrics().map(|m| m.max_jerk.to_bits());
        assert_eq!(bits(&back[0].1), bits(&rows[0]));
    }

    #[test]
    fn a_malformed_field_is_named() {
        let text = lines(Layout::Journal, &[row(Outcome::Ok(metrics()))]);
        for (from, to, message) in [
            (",inf,", ",wide,", "min_gap `wide` is malformed"),
            (",C,4,", ",Q,4,", "plan `Q` is malformed"),
            (",ok,", ",done,", "status `done` is malformed"),
            (
                ",0.30000000000000004,",
                ",far,",
                "random.suspect.s_m `far` is malformed",
            ),
            (
                ",false,,inf,",
                ",maybe,,inf,",
                "avoidable `maybe` is malformed",
            ),
            (
                ",11,13",
                ",,13",
                "solve times of a finished run are missing",
            ),
            (
                ",10:1 12:1",
                ",10:1 12:2",
                "solve_us_bins `10:1 12:2`: 3 replans in the bins, 2 by path",
            ),
            (
                ",10:1 12:1",
                ",11:1 12:1",
                "solve_us_bins `11:1 12:1`: 11 µs is not the lower edge of a bin",
            ),
            (
                ",10:1 12:1",
                ",10:1 12:x",
                "solve_us_bins `10:1 12:x` is malformed",
            ),
            (
                ",10:1 12:1",
                ",10:2",
                "solve_us_bins `10:2`: largest time 13 µs is not in the last bin",
            ),
            (",11,13,1,", ",11,13,one,", "certificate `one` is malformed"),
        ] {
            let broken = text.replacen(from, to, 1);
            let mut reader = csv::Reader::from_reader(broken.as_bytes());
            let headers = reader.headers().expect("headers").clone();
            let record = reader.records().next().expect("a row").expect("record");
            let err = Fields::read(&headers, &record)
                .and_then(|f| f.decode())
                .expect_err("malformed");
            assert_eq!(err, message);
        }
    }
}

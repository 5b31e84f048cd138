//! `phantasis regress --baseline FILE [--update [SCENARIO...] [--runs N] [--plans A,B,C]
//! [--seed S]] [--threads K]`: the regression gate (`phantasis_batch::regress`, its baseline
//! `phantasis_batch::baseline`).
//!
//! Without `--update`: re-runs the configuration recorded in FILE, prints a table of every
//! number that changed, checks the invariants, and exits 1 on a regression, a violated
//! invariant, a failed run or a scenario file whose content hash differs from the recorded
//! one (nothing runs then); 0 otherwise. With `--update`: runs the recorded configuration,
//! or the one given by the flags (a new baseline needs scenarios and `--runs`), and rewrites
//! FILE atomically; exits 1 when an invariant is violated or a run failed (FILE is written
//! all the same). Input faults exit 2.

use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use anyhow::{anyhow, Context};
use phantasis_batch::baseline::{self, Baseline, Config, ScenarioRef};
use phantasis_batch::engine::{run_mc, simulate, Selection};
use phantasis_batch::regress::{self, Verdict};
use phantasis_batch::row::FailureLine;
use phantasis_batch::settings::{Plans, SettingsBuilder};
use phantasis_batch::work::Work;
use phantasis_batch::BatchError;

use super::out::outln;

/// Flags of `phantasis regress`, as parsed (no I/O).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The baseline file.
    #[arg(long)]
    pub baseline: PathBuf,
    /// Rewrite the baseline from a new run (after a deliberate change).
    #[arg(long)]
    pub update: bool,
    /// Scenario files of a new configuration (only with --update).
    #[arg(value_name = "SCENARIO")]
    pub scenarios: Vec<PathBuf>,
    /// Runs per scenario of a new configuration (only with --update).
    #[arg(long)]
    pub runs: Option<u64>,
    /// Plans of a new configuration, comma-separated (only with --update).
    #[arg(long)]
    pub plans: Option<String>,
    /// Base seed of a new configuration (only with --update).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores; results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// `file` relative to `dir`, `/`-separated.
fn relative(dir: &Path, file: &Path) -> anyhow::Result<String> {
    let d = dir
        .canonicalize()
        .map_err(|e| anyhow!("{}: cannot be resolved: {e}", dir.display()))?;
    let f = file
        .canonicalize()
        .map_err(|e| anyhow!("{}: cannot be resolved: {e}", file.display()))?;
    let dc: Vec<Component> = d.components().collect();
    let fc: Vec<Component> = f.components().collect();
    let common = dc.iter().zip(&fc).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".to_string(); dc.len() - common];
    parts.extend(
        fc[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    Ok(parts.join("/"))
}

/// `problems` of values read from the baseline file rather than given as flags (when
/// `recorded`): named by the file's field (`plans`, `runs`), not by a flag.
fn from_baseline(problems: Vec<BatchError>, recorded: bool) -> Vec<BatchError> {
    let field_of = |e| match e {
        BatchError::Setting { field, message } if recorded && field != "--threads" => {
            BatchError::Setting {
                field: field.trim_start_matches('-'),
                message,
            }
        }
        other => other,
    };
    problems.into_iter().map(field_of).collect()
}

/// Runs the command.
pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let dir = args
        .baseline
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let existing = if args.baseline.exists() {
        Some(baseline::read_baseline(&args.baseline)?)
    } else {
        None
    };
    let mut problems = Vec::new();
    let new_config = !args.scenarios.is_empty()
        || args.runs.is_some()
        || args.plans.is_some()
        || args.seed.is_some();
    if new_config && !args.update {
        problems.push(
            "SCENARIO, --runs, --plans and --seed set a new configuration: only with --update"
                .to_string(),
        );
    }
    if existing.is_none() && !args.update {
        problems.push(format!(
            "--baseline {}: does not exist; create it with --update SCENARIO... --runs N",
            args.baseline.display()
        ));
    }
    if existing.is_none() && (args.scenarios.is_empty() || args.runs.is_none()) && args.update {
        problems.push(format!(
            "--baseline {}: does not exist; a new baseline needs SCENARIO files and --runs",
            args.baseline.display()
        ));
    }
    let recorded = existing.as_ref().map(|b| &b.config);
    let plans = match (&args.plans, recorded) {
        (Some(text), _) => super::sweep::parse_plans(text),
        (None, Some(config)) => {
            Plans::new(config.plans.iter().copied()).map_err(|e| from_baseline(e, true))
        }
        (None, None) => Ok(Plans::default()),
    };
    let plans = super::load::checked(plans, &mut problems);
    let settings = SettingsBuilder {
        runs: args.runs.or(recorded.map(|c| c.runs)).unwrap_or(1),
        plans: plans.unwrap_or_default(),
        threads: super::load::threads(args.threads),
        base_seed: args.seed.or(recorded.map(|c| c.base_seed)).unwrap_or(0),
        log_worst: 0,
    }
    .build()
    .map_err(|e| from_baseline(e, args.runs.is_none()));
    let settings = super::load::checked(settings, &mut problems);
    let Some(settings) = settings.filter(|_| problems.is_empty()) else {
        return Err(anyhow!(problems.join("\n")));
    };
    let files: Vec<PathBuf> = if args.scenarios.is_empty() {
        recorded
            .map(|c| c.scenarios.iter().map(|s| dir.join(&s.path)).collect())
            .unwrap_or_default()
    } else {
        args.scenarios.clone()
    };
    let none = phantasis_runner::scenario::Overrides::none();
    let Some(scenarios) = super::load::scenarios(&files, &none, &mut problems) else {
        return Err(anyhow!(problems.join("\n")));
    };

    if let (false, Some(config)) = (args.update, recorded) {
        let mut stale = Vec::new();
        for r in &config.scenarios {
            let loaded = scenarios
                .scenarios()
                .iter()
                .find(|s| Path::new(s.origin()) == dir.join(&r.path));
            let hash = loaded.map(|s| s.content_hash()).unwrap_or_default();
            if hash != r.content_hash || loaded.is_some_and(|s| s.name() != r.name) {
                stale.push(format!(
                    "  {} ({}): content hash {} differs from the baseline's {}",
                    r.path, r.name, hash, r.content_hash
                ));
            }
        }
        if !stale.is_empty() {
            eprintln!(
                "phantasis: scenario files changed since the baseline was recorded:\n{}\n\
                 the baseline no longer describes them; after a deliberate change run \
                 `phantasis regress --baseline {} --update`",
                stale.join("\n"),
                args.baseline.display()
            );
            return Ok(ExitCode::from(1));
        }
    }

    let never = AtomicBool::new(false);
    let work = Work::mc(&scenarios, &settings);
    let batch = run_mc(&work, Selection::default(), &[], &never, simulate)?;
    let measured = baseline::round_trip(&baseline::measure(&batch)?);
    let violations = regress::invariants(&batch)?;
    let platform = baseline::platform();

    let mut code = ExitCode::SUCCESS;
    if args.update {
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("{}: cannot be created", dir.display()))?;
        let mut refs = Vec::new();
        for info in &batch.scenarios {
            refs.push(ScenarioRef {
                path: relative(&dir, Path::new(&info.file))?,
                name: info.name.clone(),
                content_hash: info.content_hash.clone(),
            });
        }
        let update = Baseline {
            format: baseline::BASELINE_FORMAT.to_string(),
            platform,
            config: Config {
                scenarios: refs,
                runs: settings.runs(),
                plans: settings.plans().to_vec(),
                base_seed: settings.base_seed(),
            },
            scenarios: measured,
        };
        baseline::write_baseline(&args.baseline, &update)?;
        outln!(
            "{}: {} scenarios × {} plans × {} runs recorded",
            args.baseline.display(),
            update.config.scenarios.len(),
            update.config.plans.len(),
            update.config.runs
        )?;
    } else if let Some(old) = &existing {
        let same = old.platform == platform;
        let changes = regress::compare(&old.scenarios, &measured, same);
        let compared: usize = old
            .scenarios
            .iter()
            .flat_map(|s| &s.groups)
            .map(|g| g.rates.len() + g.means.len() + 2)
            .sum();
        outln!(
            "platform: {} {} ({}: {})",
            platform.target,
            platform.fp_hash,
            if same {
                "same as the baseline's, numbers must match exactly"
            } else {
                "differs from the baseline's"
            },
            if same {
                "any worse difference is a regression".to_string()
            } else {
                format!(
                    "{} {}; 99 % tests",
                    old.platform.target, old.platform.fp_hash
                )
            }
        )?;
        if changes.is_empty() {
            outln!("no number changed ({compared} compared)")?;
        } else {
            outln!(
                "{:<22} {:<4} {:<8} {:<14} {:<30} {:<30} {:>8}  verdict",
                "scenario",
                "plan",
                "suspect",
                "metric",
                "baseline",
                "new",
                "z"
            )?;
            for c in &changes {
                outln!(
                    "{:<22} {:<4} {:<8} {:<14} {:<30} {:<30} {:>8}  {}",
                    c.scenario,
                    c.plan.to_string(),
                    if c.suspect_real { "real" } else { "phantom" },
                    c.metric,
                    c.baseline,
                    c.new,
                    c.z.map_or("-".to_string(), |z| format!("{z:.2}")),
                    c.verdict
                )?;
            }
        }
        let regressions: Vec<_> = changes
            .iter()
            .filter(|c| c.verdict == Verdict::Regression)
            .collect();
        if !regressions.is_empty() {
            let names: Vec<String> = regressions
                .iter()
                .map(|c| {
                    let truth = if c.suspect_real { "real" } else { "phantom" };
                    format!("{} {} {truth} {}", c.scenario, c.plan, c.metric)
                })
                .collect();
            eprintln!(
                "phantasis: {} regressions: {}",
                regressions.len(),
                names.join(", ")
            );
            code = ExitCode::from(1);
        } else if !changes.is_empty() {
            outln!("no regression; `--update` records the new numbers")?;
        }
    }
    for v in &violations {
        eprintln!(
            "phantasis: invariant violated in {}: {}",
            v.scenario, v.message
        );
        code = ExitCode::from(1);
    }
    if violations.is_empty() {
        outln!("invariants hold: C collides no more than B (McNemar, 1 %), C brakes harshly less than B on phantom runs")?;
    }
    if super::load::report_failures(
        batch
            .failed()?
            .iter()
            .map(|row| FailureLine { cell: None, row }),
    ) {
        code = ExitCode::from(1);
    }
    Ok(code)
}

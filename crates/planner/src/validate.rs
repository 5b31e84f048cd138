//! Request validation: every number of a [`PlanRequest`] is checked once, here, before any
//! row is built, and every fault names its field (`objects[0].std[3] = -1 is negative`).
//!
//! [`parse_request`] reads planner.md's JSON: objects are written with their field names,
//! never as positional arrays (serde would read a struct from an array in declaration
//! order), so the only arrays of a request are `pinned`, `objects` (of objects),
//! `confirmed` and the per-index series of an object (`mean`, `std`, `speed`, `present`).

use phantasis_model::limits::{
    MAX_HORIZON_STEPS, MAX_PLAN_OBJECTS, MAX_POSITION_M, MAX_REACH_M, MAX_SPEED_MPS, MAX_TS_S,
    MIN_TS_S,
};
use phantasis_model::{CrossingConflict, ObjectKind, ObjectPrediction, PlanRequest, PlannerParams};

/// A malformed plan request. Solver outcomes are never errors: they become plan Z.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A number or setting is outside its domain.
    #[error("{field} = {value} {reason}")]
    Invalid {
        /// The field, in the request's JSON path notation (`objects[0].std[3]`).
        field: String,
        /// Its value as written.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An array has the wrong number of entries.
    #[error("{field} has {len} entries, expected {expected}")]
    Length {
        /// The field, in the request's JSON path notation.
        field: String,
        /// The number of entries it has.
        len: usize,
        /// The number it must have, with its reason (`n = 60`).
        expected: String,
    },
}

impl PlanError {
    /// The offending field, in the request's JSON path notation.
    pub fn field(&self) -> &str {
        match self {
            PlanError::Invalid { field, .. } | PlanError::Length { field, .. } => field,
        }
    }
}

fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: &str) -> PlanError {
    PlanError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// A plan request that is not planner.md's JSON, at its line and column (1-based).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{line}:{column}: {message}")]
pub struct JsonError {
    /// Line of the fault.
    pub line: usize,
    /// Column of the fault.
    pub column: usize,
    /// What is wrong (serde's message, or the field written as an array).
    pub message: String,
}

/// The paths (`[]` for any index) where a request holds an array, and whether its entries
/// are objects.
const ARRAYS: [(&str, bool); 7] = [
    ("pinned", false),
    ("objects", true),
    ("confirmed", false),
    ("objects[].mean", false),
    ("objects[].std", false),
    ("objects[].speed", false),
    ("objects[].present", false),
];

/// The first array of `value` outside [`ARRAYS`] (or an array of `objects` holding something
/// else than objects): its path.
fn positional(value: &serde_json::Value, path: &str, pattern: &str) -> Option<String> {
    use serde_json::Value;
    match value {
        Value::Object(map) => map.iter().find_map(|(k, v)| {
            let join = |p: &str| {
                if p.is_empty() {
                    k.clone()
                } else {
                    format!("{p}.{k}")
                }
            };
            positional(v, &join(path), &join(pattern))
        }),
        Value::Array(list) => {
            let Some(&(_, of_objects)) = ARRAYS.iter().find(|(p, _)| *p == pattern) else {
                return Some(path.to_string());
            };
            list.iter().enumerate().find_map(|(i, v)| match v {
                Value::Object(_) if of_objects => {
                    positional(v, &format!("{path}[{i}]"), &format!("{pattern}[]"))
                }
                Value::Object(_) | Value::Array(_) => Some(format!("{path}[{i}]")),
                _ if of_objects => Some(format!("{path}[{i}]")),
                _ => None,
            })
        }
        _ => None,
    }
}

/// Reads a plan request from planner.md's JSON (unknown fields refused, objects with their
/// field names, see the module docs); the request still has to pass [`validate`].
pub fn parse_request(text: &str) -> Result<PlanRequest, JsonError> {
    let at = |e: serde_json::Error| {
        let full = e.to_string();
        let position = format!(" at line {} column {}", e.line(), e.column());
        JsonError {
            line: e.line(),
            column: e.column(),
            message: full.strip_suffix(&position).unwrap_or(&full).to_string(),
        }
    };
    let value: serde_json::Value = serde_json::from_str(text).map_err(at)?;
    let shape = match &value {
        serde_json::Value::Object(_) => positional(&value, "", ""),
        _ => Some(String::new()),
    };
    if let Some(path) = shape {
        let what = if path.is_empty() {
            "the request".to_string()
        } else {
            format!("`{path}`")
        };
        // serde_json's values carry no position: the fault is named by its path.
        return Err(JsonError {
            line: 1,
            column: 1,
            message: format!(
                "{what} is written as an array or holds one where an object or a number is \
                 expected; write objects with their field names (planner.md)"
            ),
        });
    }
    serde_json::from_str(text).map_err(at)
}

/// The domain a number must lie in.
#[derive(Clone, Copy)]
enum Domain {
    Positive,
    NonNegative,
    NonPositive,
    Probability,
    Finite,
}

/// What is wrong with a number for its domain, if anything.
fn fault(value: f64, domain: Domain) -> Option<&'static str> {
    if value.is_nan() {
        return Some("is not a number");
    }
    if value.is_infinite() {
        return Some("is infinite");
    }
    match domain {
        Domain::Positive if value < 0.0 => Some("is negative"),
        Domain::Positive if value == 0.0 => Some("is zero (must be positive)"),
        Domain::NonNegative if value < 0.0 => Some("is negative"),
        Domain::NonPositive if value > 0.0 => Some("is positive (must be <= 0)"),
        Domain::Probability if !(0.0..=1.0).contains(&value) => Some("is outside [0, 1]"),
        _ => None,
    }
}

fn check(field: &str, value: f64, domain: Domain) -> Result<(), PlanError> {
    match fault(value, domain) {
        Some(reason) => Err(invalid(field, value, reason)),
        None => Ok(()),
    }
}

/// A number as a message shows it: as written, or in exponent form when that is long
/// (`1e-300`, not three hundred zeros).
fn shown(value: f64) -> String {
    let plain = value.to_string();
    if plain.len() > 24 {
        format!("{value:e}")
    } else {
        plain
    }
}

/// `value` (finite) at most `bound` in magnitude (see [`phantasis_model::limits`]).
fn within(field: impl Into<String>, value: f64, bound: f64, what: &str) -> Result<(), PlanError> {
    if value.abs() > bound {
        let reason = format!("is beyond the limit of {bound} {what}");
        return Err(invalid(field, shown(value), &reason));
    }
    Ok(())
}

fn check_params(p: &PlannerParams) -> Result<(), PlanError> {
    use Domain::*;
    let numbers = [
        ("params.ts", p.ts, Positive),
        ("params.v_ref", p.v_ref, NonNegative),
        ("params.v_max", p.v_max, Positive),
        ("params.a_min", p.a_min, NonPositive),
        ("params.a_max", p.a_max, NonNegative),
        ("params.w_v", p.w_v, Positive),
        ("params.w_a", p.w_a, Positive),
        ("params.w_j", p.w_j, Positive),
        ("params.d0", p.d0, NonNegative),
        ("params.time_gap", p.time_gap, NonNegative),
        ("params.t_react", p.t_react, NonNegative),
        ("params.b_safe", p.b_safe, Positive),
        ("params.b_z", p.b_z, Positive),
        ("params.b_comfort", p.b_comfort, NonNegative),
        ("params.b_obj", p.b_obj, Positive),
        ("params.truncation_k", p.truncation_k, Positive),
        ("params.p_confirm", p.p_confirm, Probability),
        ("params.p_release", p.p_release, Probability),
        ("params.risk_weight", p.risk_weight, NonNegative),
        ("params.d_comfort", p.d_comfort, Finite),
        ("params.trust_region", p.trust_region, Positive),
        ("params.j_z", p.j_z, Positive),
        ("params.reinit_tolerance", p.reinit_tolerance, NonNegative),
        ("params.noise_tol", p.noise_tol, NonNegative),
        ("params.conflict_margin", p.conflict_margin, NonNegative),
    ];
    for (field, value, domain) in numbers {
        check(field, value, domain)?;
    }
    if !(MIN_TS_S..=MAX_TS_S).contains(&p.ts) {
        let reason = format!("is outside [{MIN_TS_S}, {MAX_TS_S}] s");
        return Err(invalid("params.ts", shown(p.ts), &reason));
    }
    within("params.v_ref", p.v_ref, MAX_SPEED_MPS, "m/s")?;
    within("params.v_max", p.v_max, MAX_SPEED_MPS, "m/s")?;
    if let Some(b) = p.b_hypothetical {
        check("params.b_hypothetical", b, Positive)?;
        if b > p.b_z {
            return Err(invalid("params.b_hypothetical", b, "is above params.b_z"));
        }
    }
    if p.a_min >= p.a_max {
        return Err(invalid(
            "params.a_min",
            p.a_min,
            "is not below params.a_max",
        ));
    }
    let orders = [
        (
            "params.p_release",
            p.p_release,
            p.p_confirm,
            "is above params.p_confirm",
        ),
        ("params.b_safe", p.b_safe, p.b_z, "is above params.b_z"),
        (
            "params.b_z",
            p.b_z,
            -p.a_min,
            "is above -params.a_min (the plans' full brake)",
        ),
    ];
    for (field, value, bound, reason) in orders {
        if value > bound {
            return Err(invalid(field, value, reason));
        }
    }
    if p.n > MAX_HORIZON_STEPS {
        let reason = format!("is above the limit of {MAX_HORIZON_STEPS} horizon steps");
        return Err(invalid("params.n", p.n, &reason));
    }
    if p.pin < 1 {
        return Err(invalid("params.pin", p.pin, "is below 1"));
    }
    // `n` is bounded, so `2·pin + 4` cannot wrap once `pin` is below it.
    if p.pin >= p.n {
        return Err(invalid("params.pin", p.pin, "is not below params.n"));
    }
    let min_n = 2 * p.pin + 4;
    if p.n < min_n {
        let reason = format!("is below 2·pin + 4 = {min_n}");
        return Err(invalid("params.n", p.n, &reason));
    }
    Ok(())
}

/// Checks the per-index series `objects[index].<series>`; field names are built on error only.
fn check_series(
    index: usize,
    series: &str,
    values: &[f64],
    n: usize,
    (domain, centre, bound, unit): (Domain, f64, f64, &str),
) -> Result<(), PlanError> {
    if values.len() != n {
        return Err(PlanError::Length {
            field: format!("objects[{index}].{series}"),
            len: values.len(),
            expected: format!("n = {n}"),
        });
    }
    for (i, &value) in values.iter().enumerate() {
        if let Some(reason) = fault(value, domain) {
            return Err(invalid(
                format!("objects[{index}].{series}[{i}]"),
                value,
                reason,
            ));
        }
        if (value - centre).abs() > bound {
            let reason = format!("is farther than the limit of {bound} {unit} from {centre}");
            return Err(invalid(
                format!("objects[{index}].{series}[{i}]"),
                shown(value),
                &reason,
            ));
        }
    }
    Ok(())
}

/// Checks one object; `origin` is the first pinned position its means are compared with.
fn check_object(
    index: usize,
    object: &ObjectPrediction,
    n: usize,
    origin: f64,
) -> Result<(), PlanError> {
    if let Some(reason) = fault(object.existence, Domain::Probability) {
        return Err(invalid(
            format!("objects[{index}].existence"),
            object.existence,
            reason,
        ));
    }
    let reach = (Domain::Finite, origin, MAX_REACH_M, "m");
    check_series(index, "mean", &object.mean, n, reach)?;
    let spread = (Domain::Positive, 0.0, MAX_REACH_M, "m");
    check_series(index, "std", &object.std, n, spread)?;
    let speed = (Domain::Finite, 0.0, MAX_SPEED_MPS, "m/s");
    check_series(index, "speed", &object.speed, n, speed)?;
    if let Some(present) = &object.present {
        if present.len() != n {
            return Err(PlanError::Length {
                field: format!("objects[{index}].present"),
                len: present.len(),
                expected: format!("n = {n}"),
            });
        }
    }
    Ok(())
}

/// Checks a crossing conflict against its request's objects: finite numbers, a zone that
/// ends after it starts, positive lengths and `yield_decel`, nonnegative standard deviations,
/// `p_go` in [0, 1], `h_max_nats` in (0, ln 2], and a vehicle that is not a hypothetical
/// object.
fn check_crossing(
    c: &CrossingConflict,
    objects: &[ObjectPrediction],
    origin: f64,
) -> Result<(), PlanError> {
    use Domain::*;
    let numbers = [
        ("crossing.zone_start", c.zone_start, Finite),
        ("crossing.zone_end", c.zone_end, Finite),
        ("crossing.ego_length", c.ego_length, Positive),
        ("crossing.distance", c.distance, Finite),
        ("crossing.distance_std", c.distance_std, NonNegative),
        ("crossing.exit_distance", c.exit_distance, Positive),
        ("crossing.speed", c.speed, Finite),
        ("crossing.speed_std", c.speed_std, NonNegative),
        ("crossing.p_go", c.p_go, Probability),
        ("crossing.h_max_nats", c.h_max_nats, Positive),
        ("crossing.yield_decel", c.yield_decel, Positive),
    ];
    for (field, value, domain) in numbers {
        check(field, value, domain)?;
    }
    for (field, value) in [
        ("crossing.zone_start", c.zone_start - origin),
        ("crossing.zone_end", c.zone_end - origin),
        ("crossing.ego_length", c.ego_length),
        ("crossing.distance", c.distance),
        ("crossing.distance_std", c.distance_std),
        ("crossing.exit_distance", c.exit_distance),
    ] {
        within(field, value, MAX_REACH_M, "m (from pinned[0] for the zone)")?;
    }
    within("crossing.speed", c.speed, MAX_SPEED_MPS, "m/s")?;
    within("crossing.speed_std", c.speed_std, MAX_SPEED_MPS, "m/s")?;
    if c.zone_end <= c.zone_start {
        return Err(invalid(
            "crossing.zone_end",
            c.zone_end,
            "is not after crossing.zone_start",
        ));
    }
    if c.h_max_nats > std::f64::consts::LN_2 {
        return Err(invalid(
            "crossing.h_max_nats",
            c.h_max_nats,
            "is above ln 2 (the largest binary entropy)",
        ));
    }
    if let Some(k) = objects
        .iter()
        .position(|o| o.id == c.object && o.kind == ObjectKind::Hypothetical)
    {
        let reason = format!("is objects[{k}], a hypothetical object");
        return Err(invalid("crossing.object", c.object, &reason));
    }
    Ok(())
}

/// Checks a request completely: settings, detector rates, pins, objects and the crossing
/// conflict.
///
/// Rejected: NaN or infinite numbers, a non-positive std, probabilities outside [0, 1],
/// numbers beyond the limits of [`phantasis_model::limits`] (`ts` outside
/// [`MIN_TS_S`]..=[`MAX_TS_S`], `n` above [`MAX_HORIZON_STEPS`], more than
/// [`MAX_PLAN_OBJECTS`] objects, positions farther than [`MAX_REACH_M`] from `pinned[0]`,
/// speeds beyond [`MAX_SPEED_MPS`]), `pin < 1`, `pin >= n`, `n < 2·pin + 4`, `pinned` without exactly `pin + 1` entries or going
/// backwards, per-index object arrays without exactly `n` entries, repeated object ids,
/// inconsistent detector rates, and a crossing conflict with a non-finite number, a zone
/// that does not end after it starts, a length or `yield_decel` that is not positive, a
/// negative std, `p_go` outside [0, 1], `h_max_nats` outside (0, ln 2] or a hypothetical
/// object as its vehicle.
/// (Unknown JSON fields are rejected by serde when parsing.)
pub fn validate(request: &PlanRequest) -> Result<(), PlanError> {
    let p = &request.params;
    check_params(p)?;
    request
        .detector
        .validate()
        .map_err(|e| PlanError::Invalid {
            field: format!("detector.{}", e.field),
            value: e.value.to_string(),
            reason: e.reason.clone(),
        })?;
    if request.pinned.len() != p.pin + 1 {
        return Err(PlanError::Length {
            field: "pinned".into(),
            len: request.pinned.len(),
            expected: format!("pin + 1 = {}", p.pin + 1),
        });
    }
    for (i, &s) in request.pinned.iter().enumerate() {
        if let Some(reason) = fault(s, Domain::Finite) {
            return Err(invalid(format!("pinned[{i}]"), s, reason));
        }
        let bound = if i == 0 { MAX_POSITION_M } else { MAX_REACH_M };
        let from = if i == 0 { 0.0 } else { request.pinned[0] };
        if (s - from).abs() > bound {
            let reason = format!("is farther than the limit of {bound} m from {from}");
            return Err(invalid(format!("pinned[{i}]"), shown(s), &reason));
        }
        if i > 0 && s < request.pinned[i - 1] {
            let reason = format!(
                "is behind pinned[{}] = {} (pins go backwards)",
                i - 1,
                request.pinned[i - 1]
            );
            return Err(invalid(format!("pinned[{i}]"), shown(s), &reason));
        }
    }
    if request.objects.len() > MAX_PLAN_OBJECTS {
        return Err(PlanError::Length {
            field: "objects".into(),
            len: request.objects.len(),
            expected: format!("at most the limit of {MAX_PLAN_OBJECTS}"),
        });
    }
    let origin = request.pinned[0];
    for (index, object) in request.objects.iter().enumerate() {
        check_object(index, object, p.n, origin)?;
        if let Some(first) = request.objects[..index]
            .iter()
            .position(|o| o.id == object.id)
        {
            let reason = format!("repeats objects[{first}].id");
            return Err(invalid(format!("objects[{index}].id"), object.id, &reason));
        }
    }
    if let Some(c) = &request.crossing {
        check_crossing(c, &request.objects, origin)?;
    }
    Ok(())
}

//! Orchestration: the stages of one replan in order, the fallback rules, and the result.

use std::time::Instant;

use phantasis_model::{PlanRequest, PlanResult, Policy};

use crate::active::{NoCertificate, Objective};
use crate::cost::branch_cost;
use crate::grid::{derivatives, Frame, Layout};
use crate::policies::{self, plan_z, Setup};
use crate::risk;
use crate::validate::{validate, PlanError};

use super::interior::Interior;
use super::risk_loop::risk_loop;
use super::stats::{SolvePath, SolveStats};
use super::workspace::Workspace;

/// Plan Z as a result: `fallback` says why (`None` when plan Z was requested).
fn plan_z_result(request: &PlanRequest, fallback: Option<String>, iterations: u32) -> PlanResult {
    let branch = plan_z(&request.pinned, &request.params);
    let origin = request.pinned[request.params.pin];
    let relative: Vec<f64> = branch.s.iter().map(|s| s - origin).collect();
    PlanResult {
        policy: Policy::Z,
        status: fallback.clone().unwrap_or_else(|| "solved".into()),
        fallback,
        iterations,
        weights: None,
        confirmed: Vec::new(),
        relaxed_m: 0.0,
        cost: branch_cost(&relative, &request.params),
        branches: vec![branch],
        solve_time_us: 0,
    }
}

/// The problem family of a setup, for the warm start's memory: the policy, and per branch
/// the objects it treats as real (id and first gap index), and the objects considered.
fn family(request: &PlanRequest, setup: &Setup) -> u64 {
    // FNV-1a over the words.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |v: u64| {
        h ^= v;
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    mix(request.policy as u64);
    mix(setup.branches.len() as u64);
    for branch in &setup.branches {
        mix(branch.real.len() as u64);
        for &(k, from) in &branch.real {
            mix(request.objects[k].id);
            mix(from as u64);
        }
    }
    mix(setup.considered.len() as u64);
    for &k in &setup.considered {
        mix(request.objects[k].id);
    }
    h
}

/// The certified active-set solve into the problem's `x` (see [`crate::active`]), warm
/// started from the working set of the last plan of the same family; the reason when it
/// found no certificate or does not apply (switched off, the reference not exact, the risk
/// term on).
fn certify(
    ws: &mut Workspace,
    request: &PlanRequest,
    (setup, layout, frame): (&Setup, Layout, &Frame),
    exact_reference: bool,
    stats: &mut SolveStats,
) -> Result<(), NoCertificate> {
    if !ws.options.active_set || !exact_reference || !ws.problem.risk.is_empty() {
        return Err(NoCertificate::NotApplicable);
    }
    let s = &mut ws.problem;
    let (Some(band), true, Some(pattern)) = (
        ws.reference.band.as_mut(),
        ws.reference.factored,
        s.pattern.as_ref(),
    ) else {
        return Err(NoCertificate::NotApplicable);
    };
    let objective = Objective {
        colptr: &pattern.colptr,
        rowval: &pattern.rowval,
        values: &s.p_nz,
        q: &s.q,
        x0: &ws.reference.point,
    };
    let family = family(request, setup);
    let pin = layout.pin;
    if ws.options.warm_start {
        ws.active.recall(family, &request.pinned, pin, &s.cons);
    }
    stats.warm_members = u32::try_from(ws.active.guessed()).unwrap_or(u32::MAX);
    let steps = ws.active.solve(band, &objective, &s.cons, &mut s.x)?;
    stats.active_set_steps = u32::try_from(steps).unwrap_or(u32::MAX);
    stats.active_cones = u32::try_from(ws.active.active_cones()).unwrap_or(u32::MAX);
    // The plan's shared points s_P..=s_2P (absolute), which the next plan pins.
    ws.shared.clear();
    ws.shared.push(frame.origin);
    for i in pin + 1..=2 * pin {
        let c = layout.col(0, i).unwrap_or(0);
        ws.shared.push(frame.origin + frame.base(i) + s.x[c]);
    }
    ws.active.remember(family, &ws.shared, &s.cons);
    Ok(())
}

/// One replan of a validated request, its statistics counted in `stats`.
fn plan_valid(request: &PlanRequest, ws: &mut Workspace, stats: &mut SolveStats) -> PlanResult {
    let params = &request.params;
    let Some(mut setup) = policies::setup(request) else {
        return plan_z_result(request, None, 0);
    };
    let reserve = match policies::reserve(request, &setup.considered) {
        Ok(reserve) => reserve,
        Err(reason) => return plan_z_result(request, Some(reason), 0),
    };
    stats.reserve_graded = reserve.iter().any(|&b| b > params.b_safe);
    let layout = Layout {
        n: params.n,
        pin: params.pin,
        branches: setup.branches.len(),
    };
    let frame = Frame::new(&request.pinned, params.ts);
    ws.problem.build(request, &setup, &reserve, layout, &frame);
    let names: Vec<&str> = setup.branches.iter().map(|b| b.name).collect();
    let mut brake = frame.full_brake(layout, params.a_min, setup.tail_decel);
    let mut infeasible = ws.problem.cons.infeasibility(&brake, &names);
    if infeasible.is_some() && setup.tail_decel < -params.a_min {
        // No plan keeps the tails within b_comfort: they may brake fully.
        setup.tail_decel = -params.a_min;
        ws.problem.build(request, &setup, &reserve, layout, &frame);
        brake = frame.full_brake(layout, params.a_min, setup.tail_decel);
        infeasible = ws.problem.cons.infeasibility(&brake, &names);
    }
    stats.tails_comfortable = setup.tail_decel < -params.a_min;
    let mut relaxed = 0.0;
    if let Some(reason) = infeasible {
        let relaxation = if params.noise_tol > 0.0 {
            ws.problem.cons.relax(&brake, params.noise_tol, &names)
        } else {
            Err(reason)
        };
        match relaxation {
            Ok(shift) => relaxed = shift,
            Err(reason) if ws.options.full_brake_check => {
                return plan_z_result(request, Some(reason), 0)
            }
            Err(_) => {}
        }
    }
    stats.rows = ws.problem.cons.rows.len();
    stats.cones = ws.problem.cons.cones.len();
    if relaxed > 0.0 && frame.holds(layout, &brake) {
        // Standing still, the relaxed rows admit only the hold: it is the plan.
        stats.path = SolvePath::Hold;
        let risk = risk::value(&ws.problem.risk, &brake);
        return plan_result(
            request,
            &setup,
            (layout, &frame),
            &brake,
            risk,
            (0, relaxed),
        );
    }
    ws.problem.assemble_objective(None);
    let exact = setup.branches.iter().all(|b| b.weight > 0.0);
    let exact = ws.reference.solve(&ws.problem, layout, exact) && exact;
    let certified = match certify(ws, request, (&setup, layout, &frame), exact, stats) {
        Ok(()) => true,
        Err(reason) => {
            stats.uncertified = Some(reason);
            false
        }
    };
    let mut ip = Interior {
        problem: &mut ws.problem,
        cache: &mut ws.cache,
        options: &ws.options,
        stats,
    };
    let (path, mut iterations) = if certified {
        (SolvePath::Certificate, 0)
    } else {
        match ip.solve_with_retry(layout, &ws.reference.point) {
            Ok((it, path)) => (path, it),
            Err((reason, it)) => return plan_z_result(request, Some(reason), it),
        }
    };
    if !ip.problem.risk.is_empty() {
        iterations += risk_loop(&mut ip, request, layout);
    }
    if let Some(reason) = ws.problem.cons.violation(&ws.problem.x, &names) {
        return plan_z_result(request, Some(reason), iterations);
    }
    stats.path = path;
    let x = &ws.problem.x;
    let risk = risk::value(&ws.problem.risk, x);
    plan_result(
        request,
        &setup,
        (layout, &frame),
        x,
        risk,
        (iterations, relaxed),
    )
}

/// The plan of `setup` at the point `x` (the variables of `layout` relative to `frame`):
/// its branches and its normalized total cost (`risk`, the risk term's value at `x`,
/// included), with its interior-point iterations and relaxation (m).
fn plan_result(
    request: &PlanRequest,
    setup: &Setup,
    (layout, frame): (Layout, &Frame),
    x: &[f64],
    risk: f64,
    (iterations, relaxed_m): (u32, f64),
) -> PlanResult {
    let params = &request.params;
    let mut total = risk;
    let branches = setup
        .branches
        .iter()
        .enumerate()
        .map(|(b, spec)| {
            let d = frame.sequence(layout, b, x);
            total += spec.weight * branch_cost(&d, params);
            let (v, a, j) = derivatives(&d, params.ts);
            phantasis_model::Branch {
                name: spec.name.into(),
                weight: spec.weight,
                s: d.iter().map(|d| frame.origin + d).collect(),
                v,
                a,
                j,
            }
        })
        .collect();
    PlanResult {
        policy: request.policy,
        fallback: None,
        status: "solved".into(),
        iterations,
        weights: setup.weights,
        confirmed: Vec::new(),
        relaxed_m,
        cost: total,
        branches,
        solve_time_us: 0,
    }
}

/// Answers one plan request (`planner.md`): validates it, builds the policy's problem,
/// solves it, and returns the plan, or plan Z with the reason of the fallback.
///
/// Errors are malformed requests only; infeasible problems and failed solves are plan Z.
/// Fallback rules, in order: an object the policy considers already inside the pinned
/// stopping distance; the full brake at `a_min` violating a row (the problem is then
/// infeasible); a solve that does not end `Solved` with the fast settings nor once more
/// with clarabel's defaults; a solution that violates a row by more than 1e-6 (relative).
/// A requested plan Z is the brake profile with `fallback: None`, status "solved" and 0
/// iterations. `solve_time_us` is the wall-clock time of the whole call, the only
/// non-deterministic field of the result. What the stages did is left in the workspace
/// ([`Workspace::last_stats`]).
pub fn plan(request: &PlanRequest, workspace: &mut Workspace) -> Result<PlanResult, PlanError> {
    let start = Instant::now();
    workspace.stats = None;
    validate(request)?;
    let mut stats = SolveStats::default();
    let mut result = plan_valid(request, workspace, &mut stats);
    result.confirmed = policies::confirmed_ids(request);
    workspace.stats = Some(stats);
    result.solve_time_us = u64::try_from(start.elapsed().as_micros()).unwrap_or(u64::MAX);
    Ok(result)
}

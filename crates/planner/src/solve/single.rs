//! One setup, solved: the policy's problem built, the exact feasibility checks (the full
//! brake, and the fastest motion for pass rows), the relaxation within `noise_tol` (any
//! violation when the pins stand still and `standstill_hold` is on), the
//! certified active-set solve, clarabel, the risk loop, the solution check, and the result
//! (or plan Z with its reason).

use phantasis_model::{Maneuver, PlanRequest, PlanResult, Policy};
use smallvec::SmallVec;

use crate::active::{NoCertificate, Objective};
use crate::conflict::Intention;
use crate::cost::branch_cost;
use crate::grid::{derivatives_into, Frame, Layout};
use crate::policies::{self, plan_z, Setup};
use crate::risk;

use super::interior::Interior;
use super::pool::Pool;
use super::risk_loop::risk_loop;
use super::stats::{SolvePath, SolveStats};
use super::workspace::Workspace;

/// Plan Z as a result: `fallback` says why (`None` when plan Z was requested).
pub(super) fn plan_z_result(
    request: &PlanRequest,
    fallback: Option<String>,
    iterations: u32,
) -> PlanResult {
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
        maneuver: None,
        cost: branch_cost(&relative, &request.params),
        branches: vec![branch],
        solve_time_us: 0,
    }
}

/// The problem family of a setup, for the warm start's memory: the policy, the maneuver
/// and intention of a crossing conflict, and per branch the objects it treats as real (id
/// and first gap index), and the objects considered.
fn family(
    request: &PlanRequest,
    setup: &Setup,
    (maneuver, intention): (Maneuver, Intention),
) -> u64 {
    // FNV-1a over the words.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |v: u64| {
        h ^= v;
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    mix(request.policy as u64);
    mix(maneuver as u64);
    mix(intention as u64);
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
    (layout, frame): (Layout, &Frame),
    (exact_reference, family): (bool, u64),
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
    let pin = layout.pin;
    if ws.options.warm_start {
        ws.active.recall(family, &request.pinned, pin, &s.cons);
    }
    stats.warm_members = u32::try_from(ws.active.guessed()).unwrap_or(u32::MAX);
    let factor = ws.reference.factor;
    let steps = ws
        .active
        .solve((band, factor), &objective, &s.cons, &mut s.x)?;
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

/// One replan of a validated request by its policy, its statistics counted in `stats`;
/// `maneuver` and `intention` are plan C's at a crossing conflict ([`policies::setup`]).
pub(super) fn plan_policy(
    request: &PlanRequest,
    choice: (Maneuver, Intention),
    ws: &mut Workspace,
    stats: &mut SolveStats,
) -> PlanResult {
    // The full brake's buffer is the workspace's, lent for the replan.
    let mut brake = std::mem::take(&mut ws.brake);
    let result = plan_setup(request, choice, ws, stats, &mut brake);
    ws.brake = brake;
    result
}

fn plan_setup(
    request: &PlanRequest,
    (maneuver, intention): (Maneuver, Intention),
    ws: &mut Workspace,
    stats: &mut SolveStats,
    brake: &mut Vec<f64>,
) -> PlanResult {
    let params = &request.params;
    let Some(mut setup) = policies::setup(request, maneuver, intention) else {
        return plan_z_result(request, None, 0);
    };
    let reserve = match policies::reserve(request, &setup.considered) {
        Ok(reserve) => reserve,
        Err(reason) => return plan_z_result(request, Some(reason), 0),
    };
    stats.reserve_graded = reserve.graded;
    let reserve = reserve.decel;
    let layout = Layout {
        n: params.n,
        pin: params.pin,
        branches: setup.branches.len(),
    };
    let frame = Frame::new(&request.pinned, params.ts);
    ws.problem.build(request, &setup, &reserve, layout, &frame);
    let names: SmallVec<[&'static str; 2]> = setup.branches.iter().map(|b| b.name).collect();
    frame.full_brake(layout, params.a_min, setup.tail_decel, brake);
    let mut infeasible = ws.problem.cons.infeasibility(brake, &names);
    if infeasible.is_some() && setup.tail_decel < -params.a_min {
        // No plan keeps the tails within b_comfort: they may brake fully.
        setup.tail_decel = -params.a_min;
        ws.problem.build(request, &setup, &reserve, layout, &frame);
        frame.full_brake(layout, params.a_min, setup.tail_decel, brake);
        infeasible = ws.problem.cons.infeasibility(brake, &names);
    }
    stats.tails_comfortable = setup.tail_decel < -params.a_min;
    let mut relaxed = 0.0;
    // Whether the pins stand still, so that the full brake is the hold (asked only of an
    // infeasible problem: nothing else is relaxed).
    let standing = infeasible.is_some() && frame.holds(layout, brake);
    if let Some(reason) = infeasible {
        // Standing still, any violation the hold leaves is relaxed (`standstill_hold`).
        let tol = if params.standstill_hold && standing {
            f64::INFINITY
        } else {
            params.noise_tol
        };
        let relaxation = if tol > 0.0 {
            ws.problem.cons.relax(brake, tol, &names)
        } else {
            Err(reason.to_string())
        };
        match relaxation {
            Ok(shift) => relaxed = shift,
            Err(reason) if ws.options.full_brake_check => {
                return plan_z_result(request, Some(reason), 0)
            }
            Err(_) => {}
        }
    }
    if ws.options.full_brake_check && ws.problem.cons.has_pass_rows() {
        // A pass row grows with less motion: its certificate is the fastest motion.
        let fastest = frame.fastest(layout, params.a_max, params.v_max);
        if let Some(reason) = ws.problem.cons.unreachable(&fastest, &names) {
            return plan_z_result(request, Some(reason), 0);
        }
    }
    stats.rows = ws.problem.cons.rows.len();
    stats.cones = ws.problem.cons.cones.len();
    if relaxed > 0.0 && standing {
        // Standing still, the relaxed rows admit only the hold: it is the plan, unless it
        // misses a pass row (relaxation leaves pass rows alone).
        if let Some(reason) = ws.problem.cons.violation(brake, &names) {
            return plan_z_result(request, Some(format!("infeasible: the hold {reason}")), 0);
        }
        stats.path = SolvePath::Hold;
        let risk = risk::value(&ws.problem.risk, brake);
        return plan_result(
            request,
            &setup,
            (layout, &frame),
            (brake, risk),
            (0, relaxed),
            &mut ws.pool,
        );
    }
    ws.problem.assemble_objective(None);
    let exact = setup.branches.iter().all(|b| b.weight > 0.0);
    let exact = ws.reference.solve(&ws.problem, layout, exact) && exact;
    let family = family(request, &setup, (maneuver, intention));
    let certified = match certify(ws, request, (layout, &frame), (exact, family), stats) {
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
    let cons = &ws.problem.cons;
    let violation = if certified {
        cons.certified_violation(&ws.problem.x)
    } else {
        cons.violation(&ws.problem.x, &names)
    };
    if let Some(reason) = violation {
        return plan_z_result(request, Some(reason), iterations);
    }
    stats.path = path;
    let x = &ws.problem.x;
    let risk = risk::value(&ws.problem.risk, x);
    plan_result(
        request,
        &setup,
        (layout, &frame),
        (x, risk),
        (iterations, relaxed),
        &mut ws.pool,
    )
}

/// The plan of `setup` at the point `x` (the variables of `layout` relative to `frame`):
/// its branches and its normalized total cost (`risk`, the risk term's value at `x`,
/// included), with its interior-point iterations and relaxation (m); its vectors and
/// strings come from `pool`.
fn plan_result(
    request: &PlanRequest,
    setup: &Setup,
    (layout, frame): (Layout, &Frame),
    (x, risk): (&[f64], f64),
    (iterations, relaxed_m): (u32, f64),
    pool: &mut Pool,
) -> PlanResult {
    let params = &request.params;
    let mut total = risk;
    let mut branches = pool.branches();
    for (b, spec) in setup.branches.iter().enumerate() {
        // The relative sequence first, in what becomes the branch's positions.
        let mut s = pool.numbers();
        frame.sequence_into(layout, b, x, &mut s);
        total += spec.weight * branch_cost(&s, params);
        let (mut v, mut a, mut j) = (pool.numbers(), pool.numbers(), pool.numbers());
        derivatives_into(&s, params.ts, (&mut v, &mut a, &mut j));
        for d in &mut s {
            *d += frame.origin;
        }
        branches.push(phantasis_model::Branch {
            name: pool.word(spec.name),
            weight: spec.weight,
            s,
            v,
            a,
            j,
        });
    }
    let maneuver = match setup.branches.as_slice() {
        _ if setup.conflict.is_none() => None,
        [only] => only.maneuver,
        _ => Some(Maneuver::Undecided),
    };
    PlanResult {
        policy: request.policy,
        fallback: None,
        status: pool.word("solved"),
        iterations,
        weights: setup.weights,
        confirmed: pool.ids(),
        relaxed_m,
        maneuver,
        cost: total,
        branches,
        solve_time_us: 0,
    }
}

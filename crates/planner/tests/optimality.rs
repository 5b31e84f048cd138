//! The optimum against dense solutions computed here with nalgebra, from `planner.md`'s
//! formulas written out independently of the crate.

use nalgebra::{DMatrix, DVector};
use phantasis_model::{DetectorRates, ObjectPrediction, PlanRequest, PlannerParams, Policy};
use phantasis_planner::{initial_pins, plan, Workspace};

/// A weighted residual `Σ c · s_k - target`: (weight, [(k, c)], target).
type Stencil = (f64, Vec<(usize, f64)>, f64);

/// The cost of eq. (1) as a least-squares system `‖M z - c‖²` in the free points
/// `z = s_{P+1..n-1}` (pins moved to the right-hand side).
fn least_squares(params: &PlannerParams, pinned: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let (n, p, ts) = (params.n, params.pin, params.ts);
    let free = n - 1 - p;
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    for i in 0..=n - 4 {
        let stencils: [Stencil; 3] = [
            (
                params.w_v,
                vec![(i + 1, 1.0 / ts), (i, -1.0 / ts)],
                params.v_ref,
            ),
            (
                params.w_a,
                vec![(i + 2, 1.0), (i + 1, -2.0), (i, 1.0)]
                    .into_iter()
                    .map(|(k, c)| (k, c / (ts * ts)))
                    .collect(),
                0.0,
            ),
            (
                params.w_j,
                vec![(i + 3, 1.0), (i + 2, -3.0), (i + 1, 3.0), (i, -1.0)]
                    .into_iter()
                    .map(|(k, c)| (k, c / ts.powi(3)))
                    .collect(),
                0.0,
            ),
        ];
        for (w, terms, target) in stencils {
            let mut row = vec![0.0; free];
            let mut rhs = target;
            for (k, c) in terms {
                if k <= p {
                    rhs -= c * pinned[k];
                } else {
                    row[k - p - 1] += c;
                }
            }
            let sw = w.sqrt();
            rows.push((row.iter().map(|c| c * sw).collect(), rhs * sw));
        }
    }
    let m = DMatrix::from_fn(rows.len(), free, |r, c| rows[r].0[c]);
    let c = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
    (m, c)
}

fn request(params: PlannerParams, pinned: Vec<f64>, objects: Vec<ObjectPrediction>) -> PlanRequest {
    PlanRequest {
        params,
        detector: DetectorRates::new(0.9, 0.1),
        policy: Policy::A,
        pinned,
        objects,
        confirmed: Vec::new(),
        crossing: None,
    }
}

#[test]
fn with_every_inequality_inactive_the_optimum_is_the_least_squares_solution() {
    let params = PlannerParams::default();
    let (n, p) = (params.n, params.pin);
    let pinned = initial_pins(250.0, 12.0, 0.0, &params);
    // An object far beyond the horizon: its rows exist but never bind.
    let far = ObjectPrediction {
        id: 1,
        existence: 1.0,
        mean: vec![2000.0; n],
        std: vec![1.0; n],
        speed: vec![0.0; n],
        present: None,
        kind: phantasis_model::ObjectKind::Tracked,
    };
    let result = plan(
        &request(params.clone(), pinned.clone(), vec![far]),
        &mut Workspace::new(),
    )
    .unwrap();
    assert_eq!(result.status, "solved");
    let (m, c) = least_squares(&params, &pinned);
    let z = m.clone().svd(true, true).solve(&c, 1e-14).unwrap();
    let mut s = pinned.clone();
    s.extend(z.iter());
    // The premise: the least-squares motion keeps every bound with a margin.
    let ts = params.ts;
    for i in p..n - 1 {
        let v = (s[i + 1] - s[i]) / ts;
        assert!(v > 0.1 && v < params.v_max - 0.1, "v_{i} = {v}");
    }
    for i in p - 1..n - 2 {
        let a = (s[i + 2] - 2.0 * s[i + 1] + s[i]) / (ts * ts);
        assert!(
            a > params.a_min + 0.1 && a < params.a_max - 0.1,
            "a_{i} = {a}"
        );
    }
    let got = &result.branches[0].s;
    for i in 0..n {
        let rel = (got[i] - s[i]).abs() / s[i].abs().max(1.0);
        assert!(rel < 1e-6, "s_{i}: {} vs least squares {}", got[i], s[i]);
    }
    // The reported cost is ‖M z - c‖² (the pins-only residuals included via eq. (1) itself).
    let lsq = (&m * &z - &c).norm_squared();
    assert!(
        (result.cost - lsq).abs() < 1e-6 * lsq.max(1.0),
        "{} vs {lsq}",
        result.cost
    );
}

/// A linear inequality `g · z <= h` in the free points, named for messages.
struct Ineq {
    name: String,
    g: Vec<f64>,
    h: f64,
}

/// Every linear row of policy A written out from planner.md: speed, acceleration, gap to the
/// confirmed objects.
fn inequalities(params: &PlannerParams, pinned: &[f64], objects: &[ObjectPrediction]) -> Vec<Ineq> {
    let (n, p, ts) = (params.n, params.pin, params.ts);
    let free = n - 1 - p;
    let mut out = Vec::new();
    let mut push = |name: String, terms: &[(usize, f64)], bound: f64| {
        let mut g = vec![0.0; free];
        let mut h = bound;
        for &(k, c) in terms {
            if k <= p {
                h -= c * pinned[k];
            } else {
                g[k - p - 1] += c;
            }
        }
        if g.iter().any(|&c| c != 0.0) {
            out.push(Ineq { name, g, h });
        }
    };
    for i in 0..n - 1 {
        push(
            format!("v_{i} <= v_max"),
            &[(i + 1, 1.0 / ts), (i, -1.0 / ts)],
            params.v_max,
        );
        push(
            format!("v_{i} >= 0"),
            &[(i + 1, -1.0 / ts), (i, 1.0 / ts)],
            0.0,
        );
    }
    let k2 = 1.0 / (ts * ts);
    for i in 0..n - 2 {
        push(
            format!("a_{i} <= a_max"),
            &[(i + 2, k2), (i + 1, -2.0 * k2), (i, k2)],
            params.a_max,
        );
        push(
            format!("a_{i} >= a_min"),
            &[(i + 2, -k2), (i + 1, 2.0 * k2), (i, -k2)],
            -params.a_min,
        );
    }
    let g = params.time_gap / ts;
    for o in objects {
        for i in p + 1..n {
            let lo = o.mean[i] - params.truncation_k * o.std[i];
            let terms = if i + 1 < n {
                [(i, 1.0 - g), (i + 1, g)]
            } else {
                [(i, 1.0 + g), (i - 1, -g)]
            };
            push(format!("gap to {} at {i}", o.id), &terms, lo - params.d0);
        }
    }
    out
}

/// Solves the equality-constrained QP of an active set densely and certifies it: the
/// multipliers are nonnegative and every other row holds. Returns s.
fn certified_kkt(
    params: &PlannerParams,
    pinned: &[f64],
    rows: &[Ineq],
    active: &[usize],
) -> Vec<f64> {
    let (m, c) = least_squares(params, pinned);
    let free = m.ncols();
    let h = 2.0 * m.transpose() * &m;
    let f = -2.0 * m.transpose() * &c;
    let k = active.len();
    let mut kkt = DMatrix::<f64>::zeros(free + k, free + k);
    let mut rhs = DVector::<f64>::zeros(free + k);
    kkt.view_mut((0, 0), (free, free)).copy_from(&h);
    for (r, &a) in active.iter().enumerate() {
        for col in 0..free {
            kkt[(free + r, col)] = rows[a].g[col];
            kkt[(col, free + r)] = rows[a].g[col];
        }
        rhs[free + r] = rows[a].h;
    }
    rhs.rows_mut(0, free).copy_from(&(-f));
    let sol = kkt
        .lu()
        .solve(&rhs)
        .expect("the active rows are independent");
    let z = sol.rows(0, free);
    for (r, &a) in active.iter().enumerate() {
        assert!(
            sol[free + r] >= -1e-9,
            "multiplier of {} is {}",
            rows[a].name,
            sol[free + r]
        );
    }
    for row in rows {
        let lhs: f64 = row.g.iter().zip(z.iter()).map(|(g, z)| g * z).sum();
        assert!(
            lhs <= row.h + 1e-9 * (1.0 + row.h.abs()),
            "{} violated: {lhs} > {}",
            row.name,
            row.h
        );
    }
    let mut s = pinned.to_vec();
    s.extend(z.iter());
    s
}

fn check_against_kkt(
    params: PlannerParams,
    pinned: Vec<f64>,
    objects: Vec<ObjectPrediction>,
    expect_active: &[&str],
) {
    let result = plan(
        &request(params.clone(), pinned.clone(), objects.clone()),
        &mut Workspace::new(),
    )
    .unwrap();
    assert_eq!(result.status, "solved");
    let got = &result.branches[0].s;
    let rows = inequalities(&params, &pinned, &objects);
    let free_s = &got[params.pin + 1..];
    let active: Vec<usize> = (0..rows.len())
        .filter(|&r| {
            let lhs: f64 = rows[r].g.iter().zip(free_s).map(|(g, z)| g * z).sum();
            (rows[r].h - lhs).abs() <= 1e-5 * (1.0 + rows[r].h.abs())
        })
        .collect();
    for kind in expect_active {
        assert!(
            active.iter().any(|&r| rows[r].name.starts_with(kind)),
            "no active `{kind}` row"
        );
    }
    let s = certified_kkt(&params, &pinned, &rows, &active);
    for i in 0..params.n {
        assert!(
            (got[i] - s[i]).abs() < 1e-6 * s[i].abs().max(1.0),
            "s_{i}: {} vs KKT {}",
            got[i],
            s[i]
        );
    }
}

#[test]
fn on_a_small_grid_the_optimum_is_the_certified_kkt_point_of_its_active_set() {
    // n = 10, P = 1, ts = 0.5 s, from 10 m/s toward v_ref = 20 above v_max = 16.7: the
    // acceleration limit binds first, then the speed limit.
    let params = PlannerParams {
        n: 10,
        pin: 1,
        ts: 0.5,
        v_ref: 20.0,
        ..PlannerParams::default()
    };
    check_against_kkt(params.clone(), vec![0.0, 5.0], Vec::new(), &["a_", "v_"]);
    // A confirmed lead 20 m ahead at 11 m/s: the gap binds as the ego closes in.
    let n = params.n;
    let lead = ObjectPrediction {
        id: 4,
        existence: 1.0,
        mean: (0..n).map(|i| 25.0 + 11.0 * 0.5 * i as f64).collect(),
        std: vec![0.3; n],
        speed: vec![11.0; n],
        present: None,
        kind: phantasis_model::ObjectKind::Tracked,
    };
    check_against_kkt(params, vec![0.0, 5.0], vec![lead], &["gap to 4"]);
}

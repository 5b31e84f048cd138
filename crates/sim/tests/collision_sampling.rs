//! What sampling the boxes every 10 ms guarantees at 30 m/s closing speed: the first overlap
//! seen has a penetration of at most v·dt = 0.3 m, and no overlap is missed when the two
//! boxes' combined extent along the closing direction exceeds 0.3 m.

use phantasis_model::OrientedBox;
use phantasis_sim::{boxes_overlap, separation};

const DT: f64 = 0.01;
const CLOSING: f64 = 30.0;

/// A sample index and the penetration depth there, m.
type Hit = (usize, f64);

/// Rotates (x, y) by θ about the origin.
fn rotate(x: f64, y: f64, theta: f64) -> (f64, f64) {
    (
        x * theta.cos() - y * theta.sin(),
        x * theta.sin() + y * theta.cos(),
    )
}

/// The ego box fixed at the origin and an object box approaching along −x at 30 m/s from an
/// initial gap `gap0`, laterally offset by `lateral`, the whole scene rotated by `theta`.
/// Returns, for the first sample at which `boxes_overlap` holds, (sample index, −separation),
/// together with the first sample at which the 1-D intervals along the motion overlap and
/// that overlap (the independent expectation).
fn first_hit(
    ego_len: f64,
    obj_len: f64,
    gap0: f64,
    lateral: f64,
    theta: f64,
) -> (Option<Hit>, Option<Hit>) {
    let ego_half = 0.5 * ego_len;
    let obj_half = 0.5 * obj_len;
    let ego = OrientedBox {
        x: 0.0,
        y: 0.0,
        yaw: theta,
        length: ego_len,
        width: 1.8,
    };
    let mut seen = None;
    let mut expected = None;
    for k in 0..2000 {
        let cx = ego_half + gap0 + obj_half - CLOSING * DT * k as f64;
        // Past each other: no later overlap is possible.
        if cx + obj_half < -ego_half {
            break;
        }
        let (x, y) = rotate(cx, lateral, theta);
        let obj = OrientedBox {
            x,
            y,
            yaw: theta,
            length: obj_len,
            width: 1.8,
        };
        if seen.is_none() && boxes_overlap(&ego, &obj) {
            seen = Some((k, -separation(&ego, &obj)));
        }
        let overlap = (ego_half).min(cx + obj_half) - (-ego_half).max(cx - obj_half);
        if expected.is_none() && overlap >= 0.0 {
            expected = Some((k, overlap));
        }
    }
    (seen, expected)
}

#[test]
fn first_overlap_penetrates_at_most_v_dt_and_is_never_missed() {
    let offsets = 97;
    for (ego_len, obj_len) in [(4.5, 4.5), (4.5, 0.5), (0.16, 0.16)] {
        for theta in [0.0, 0.7, std::f64::consts::FRAC_PI_4 * 3.0] {
            for i in 0..offsets {
                let gap0 = 2.0 + 0.3 * i as f64 / offsets as f64;
                let (seen, expected) = first_hit(ego_len, obj_len, gap0, 0.4, theta);
                let (k_seen, depth) = seen.expect("overlap missed");
                let (k_exp, depth_exp) = expected.expect("no overlap in the scene");
                assert!(depth <= CLOSING * DT + 1e-9, "penetration {depth} m");
                // Where the 1-D overlap is within rounding of 0 either sample may be first.
                if (depth_exp - CLOSING * DT).abs() > 1e-9 && depth_exp > 1e-9 {
                    assert_eq!(k_seen, k_exp, "θ = {theta}, gap {gap0}");
                    assert!((depth - depth_exp).abs() < 1e-9, "{depth} vs {depth_exp}");
                }
            }
        }
    }
}

/// The bound is tight: boxes whose combined extent along the motion is below v·dt = 0.3 m
/// can pass through each other between two samples.
#[test]
fn boxes_shorter_than_v_dt_combined_can_tunnel() {
    let missed = (0..97)
        .filter(|i| {
            first_hit(0.1, 0.1, 2.0 + 0.3 * *i as f64 / 97.0, 0.0, 0.0)
                .0
                .is_none()
        })
        .count();
    // Overlap lasts 0.2 m of the 0.3 m travelled per step: about a third of the offsets miss.
    assert!((25..=40).contains(&missed), "{missed} of 97 missed");
}

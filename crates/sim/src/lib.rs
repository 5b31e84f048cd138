//! The physical world of phantasis: the reference path, the kinematic single-track ego with
//! its actuators, the controller that follows a plan, the scripted real objects and phantom
//! sources, and oriented-box collision.
//!
//! Key design decision: **pure steps, all state passed in.** Nothing here owns the
//! simulation's state or a clock. [`vehicle::step`] maps an [`EgoState`], a
//! [`vehicle::Control`] and a step length to the next state; [`controller::Controller`] holds
//! only its settings and maps a state, the path and a reference to a control; scripted objects
//! and phantoms are closed-form functions of time ([`objects`]); collision is a predicate on
//! two boxes ([`collision`]). The episode is then a fold of these functions, written in one
//! visible loop by the runner, and every quantity at a time can be recomputed from the
//! recorded inputs. Malformed settings and non-finite inputs give a [`SimError`]; nothing
//! panics on input and NaN is caught where it enters a step.
//!
//! Conventions: SI units (m, s, rad, m/s, m/s²); the plane's x/y with headings
//! counter-clockwise from +x; path coordinates `s` (arc length, m) and `d` (lateral offset,
//! m, positive left). The ego's state is referenced at its rear axle; the planner's `s` is
//! the arc length of its front bumper ([`vehicle::front_s`]).
//!
//! **What a 10 ms step guarantees.** Collision is tested on the boxes at every step, not
//! swept between steps. Two boxes closing at speed `v` move `v·dt` towards each other per
//! step, so an overlap that begins between two samples is seen at the next sample with a
//! penetration of at most `v·dt`: at 30 m/s closing speed and `dt` = 10 ms, at most 0.3 m.
//! An overlap lasts while the boxes pass through each other, i.e. for their combined extent
//! along the closing direction divided by `v`; it is missed only if that combined extent is
//! below `v·dt` (0.3 m), and the tests show both the bound and that it is tight
//! (`tests/collision_sampling.rs`). Every pair tested includes the ego, so the combined
//! extent is at least the ego's width (1.8 m by default): nothing tunnels through it at
//! closing speeds up to 30 m/s.
//!
//! [`EgoState`]: phantasis_model::EgoState

pub mod collision;
pub mod controller;
pub mod error;
pub mod objects;
pub mod path;
pub mod vehicle;

pub use collision::{boxes_overlap, separation};
pub use controller::{
    validate_controller_params, ConstantSpeedReference, Controller, LongitudinalReference,
    PlanReference, ReferenceSample, PREVIEW_LAG_FRACTION,
};
pub use error::SimError;
pub use objects::{
    object_box, object_path_state, object_plane_state, phantom_active, phantom_box,
    phantom_path_state, phantom_plane_state, plane_state, validate_object_script,
    validate_phantom_source, PathState, PlaneState, MOVING_SPEED_MPS,
};
pub use path::{ReferencePath, MIN_PATH_LENGTH_M};
pub use vehicle::{ego_box, front_bumper, front_s, step, validate_vehicle_params, Control};

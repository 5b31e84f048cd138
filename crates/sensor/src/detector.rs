//! The phantom-injecting detector of `world.md`.
//!
//! Each sensor cycle, for what is not hidden behind an occluder (a truth counts as seen
//! when its centre is in view and one of its nine test points has a clear line of sight,
//! see [`visibility`](crate::visibility)) and inside the field of view (a circular sector of radius `range_m` and
//! half opening angle `half_angle_deg` around the sensor's heading):
//!
//! - a `Real` truth is reported with probability `tp` and missed with `fn = 1 - tp`;
//! - a `Phantom` truth (an active phantom source) is reported with probability `fp` and not
//!   reported with `tn = 1 - fp`;
//! - a Poisson number (mean `clutter_mean`) of clutter detections appears at places uniform
//!   over the *area* of the sector: radius `r = range · √u₁`, angle
//!   `heading + (2u₂ - 1) · half_angle` (the density of `r` is `2r/range²`).
//!
//! A reported truth's position and velocity carry independent Gaussian noise
//! (`pos_noise_m` per axis, `vel_noise_mps` per axis); its box (length, width, heading) is
//! reported without noise. A clutter detection is a stationary ghost: its measured velocity
//! is velocity noise only, its box is [`CLUTTER_LENGTH_M`] × [`CLUTTER_WIDTH_M`] along the
//! sensor's heading.
//!
//! # Order of the random draws (fixed, for reproducibility)
//!
//! Per call of [`Detector::observe`]:
//!
//! 1. for every truth, in the order given, whether or not it is in view: one uniform
//!    `u ∈ [0, 1)` (reported iff in view and `u < rate`), then four standard normals, the
//!    noise of x, y, vx, vy (in that order);
//! 2. the clutter count, one Poisson draw (no draw when `clutter_mean = 0`);
//! 3. for every clutter detection: two uniforms `u₁, u₂` (radius, angle), then two standard
//!    normals (noise of vx, vy).
//!
//! Drawing for every truth regardless of the field of view keeps the random stream aligned
//! when a different ego motion changes what is in view: plans compared on the same seed see
//! the same detector draws (common random numbers).

use phantasis_model::trig::sin_cos;
use phantasis_model::{Detection, OrientedBox, Origin, SensorPose, SensorSettings, TruthObject};
use rand::Rng;
use rand_distr::{Distribution, Poisson, StandardNormal};

use crate::error::{check_positive, check_range, SensorError};
use crate::visibility::{test_points, Occluder};

/// Length of a clutter detection's reported box, m.
pub const CLUTTER_LENGTH_M: f64 = 1.0;
/// Width of a clutter detection's reported box, m.
pub const CLUTTER_WIDTH_M: f64 = 1.0;
/// Largest accepted `clutter_mean`, detections per cycle (beyond it a cycle's list would be
/// a memory hazard rather than a sensor model).
pub const MAX_CLUTTER_MEAN: f64 = 1.0e4;

/// The detector: validated settings and the clutter distribution.
#[derive(Debug, Clone)]
pub struct Detector {
    settings: SensorSettings,
    half_angle_rad: f64,
    cone: Cone,
    clutter: Option<Poisson<f64>>,
    occluders: Vec<Occluder>,
}

impl Detector {
    /// Validates the settings and builds the detector.
    ///
    /// Rejects rates that are not probabilities or disagree (`DetectorRates::validate`), a
    /// range or cycle that is not positive, a half-angle outside (0°, 180°], negative noise,
    /// and a clutter mean outside [0, [`MAX_CLUTTER_MEAN`]].
    pub fn new(settings: &SensorSettings) -> Result<Detector, SensorError> {
        settings
            .rates
            .validate()
            .map_err(|source| SensorError::Rates {
                which: "sensor.rates",
                source,
            })?;
        check_positive("sensor.cycle_s", settings.cycle_s)?;
        check_positive("sensor.range_m", settings.range_m)?;
        if !(settings.half_angle_deg.is_finite()
            && settings.half_angle_deg > 0.0
            && settings.half_angle_deg <= 180.0)
        {
            return Err(SensorError::Setting {
                field: "sensor.half_angle_deg",
                value: settings.half_angle_deg,
                reason: "is outside (0, 180]",
            });
        }
        check_range(
            "sensor.clutter_mean",
            settings.clutter_mean,
            0.0,
            MAX_CLUTTER_MEAN,
            "is outside [0, 10000]",
        )?;
        check_range(
            "sensor.pos_noise_m",
            settings.pos_noise_m,
            0.0,
            f64::MAX,
            "is negative",
        )?;
        check_range(
            "sensor.vel_noise_mps",
            settings.vel_noise_mps,
            0.0,
            f64::MAX,
            "is negative",
        )?;
        let clutter = if settings.clutter_mean > 0.0 {
            let poisson =
                Poisson::new(settings.clutter_mean).map_err(|_| SensorError::Setting {
                    field: "sensor.clutter_mean",
                    value: settings.clutter_mean,
                    reason: "is not a valid Poisson mean",
                })?;
            Some(poisson)
        } else {
            None
        };
        Ok(Detector {
            settings: settings.clone(),
            half_angle_rad: settings.half_angle_deg.to_radians(),
            cone: Cone::new(settings.range_m, settings.half_angle_deg.to_radians()),
            clutter,
            occluders: Vec::new(),
        })
    }

    /// The detector with boxes that block its line of sight (buildings, hedges; see
    /// [`visibility`](crate::visibility)). Rejects a box with a non-finite number or a size
    /// that is not positive.
    pub fn with_occluders(mut self, occluders: Vec<OrientedBox>) -> Result<Detector, SensorError> {
        for o in &occluders {
            for (field, value) in [
                ("occluder.x", o.x),
                ("occluder.y", o.y),
                ("occluder.yaw", o.yaw),
            ] {
                check_range(field, value, f64::MIN, f64::MAX, "is not finite")?;
            }
            check_positive("occluder.length", o.length)?;
            check_positive("occluder.width", o.width)?;
        }
        self.occluders = occluders.into_iter().map(Occluder::new).collect();
        Ok(self)
    }

    /// The sensor at `pose`, for the visibility tests of one cycle.
    pub fn view(&self, pose: SensorPose) -> View<'_> {
        let (sin_h, cos_h) = sin_cos(pose.heading);
        View {
            detector: self,
            pose,
            sin_h,
            cos_h,
        }
    }

    /// Whether the point (x, y), m, is visible to a sensor at `pose`: in view and with a
    /// clear line of sight past every occluder (boundaries do not block).
    pub fn sees(&self, pose: SensorPose, x: f64, y: f64) -> bool {
        self.view(pose).sees(x, y)
    }

    /// Whether a truth may be reported: its centre in view, and one of its nine test points
    /// (centre, corners, edge midpoints) with a clear line of sight.
    pub fn detectable(&self, pose: SensorPose, truth: &TruthObject) -> bool {
        self.view(pose).detectable(truth)
    }

    /// The validated settings.
    pub fn settings(&self) -> &SensorSettings {
        &self.settings
    }

    /// Whether the point (x, y), m, is in the field of view of a sensor at `pose`: within
    /// `range_m` of it and at most `half_angle_deg` off its heading (boundaries included; the
    /// sensor's own position counts as in view). A non-finite point is never in view.
    pub fn in_view(&self, pose: SensorPose, x: f64, y: f64) -> bool {
        self.view(pose).in_view(x, y)
    }

    /// One sensor cycle: the detections of the given truths (real objects in the world and
    /// active phantom sources) and the clutter, for a sensor at `pose`.
    ///
    /// Detections come in the order of the truths, then the clutter. The random draws follow
    /// the fixed order of the module documentation.
    pub fn observe<R: Rng + ?Sized>(
        &self,
        pose: SensorPose,
        truths: &[TruthObject],
        rng: &mut R,
    ) -> Vec<Detection> {
        let s = &self.settings;
        let view = self.view(pose);
        let mut out = Vec::with_capacity(truths.len());
        for truth in truths {
            let u: f64 = rng.random();
            let noise: [f64; 4] = std::array::from_fn(|_| rng.sample(StandardNormal));
            let rate = match truth.origin {
                Origin::Real(_) => s.rates.tp,
                Origin::Phantom(_) | Origin::Clutter => s.rates.fp,
            };
            if u < rate && view.detectable(truth) {
                out.push(Detection {
                    x: truth.x + s.pos_noise_m * noise[0],
                    y: truth.y + s.pos_noise_m * noise[1],
                    vx: truth.vx + s.vel_noise_mps * noise[2],
                    vy: truth.vy + s.vel_noise_mps * noise[3],
                    length: truth.length,
                    width: truth.width,
                    heading: truth.heading,
                    origin: truth.origin,
                });
            }
        }
        let count = self
            .clutter
            .map_or(0, |poisson| poisson.sample(rng) as usize);
        out.reserve(count);
        for _ in 0..count {
            let u_r: f64 = rng.random();
            let u_a: f64 = rng.random();
            let noise_vx: f64 = rng.sample(StandardNormal);
            let noise_vy: f64 = rng.sample(StandardNormal);
            let r = s.range_m * u_r.sqrt();
            let bearing = pose.heading + (2.0 * u_a - 1.0) * self.half_angle_rad;
            let (sin_b, cos_b) = bearing.sin_cos();
            out.push(Detection {
                x: pose.x + r * cos_b,
                y: pose.y + r * sin_b,
                vx: s.vel_noise_mps * noise_vx,
                vy: s.vel_noise_mps * noise_vy,
                length: CLUTTER_LENGTH_M,
                width: CLUTTER_WIDTH_M,
                heading: pose.heading,
                origin: Origin::Clutter,
            });
        }
        out
    }
}

/// A sensor at one pose: the detector with the sine and cosine of the heading, computed once
/// for the many visibility tests of a cycle (the same numbers as computing them in every
/// test).
#[derive(Debug, Clone, Copy)]
pub struct View<'a> {
    detector: &'a Detector,
    pose: SensorPose,
    sin_h: f64,
    cos_h: f64,
}

impl View<'_> {
    /// Whether the point (x, y), m, is in the field of view ([`Detector::in_view`]).
    pub fn in_view(&self, x: f64, y: f64) -> bool {
        let (dx, dy) = (x - self.pose.x, y - self.pose.y);
        let cone = &self.detector.cone;
        match cone.within_range(dx, dy) {
            Some(false) => return false,
            Some(true) if dx == 0.0 && dy == 0.0 => return true,
            Some(true) => {}
            None => {
                let r = dx.hypot(dy);
                if r.is_nan() || r > self.detector.settings.range_m {
                    return false;
                }
                if r == 0.0 {
                    return true;
                }
            }
        }
        // The bearing in the sensor frame: rotate (dx, dy) by -heading.
        let (sin_h, cos_h) = (self.sin_h, self.cos_h);
        let forward = cos_h * dx + sin_h * dy;
        let left = -sin_h * dx + cos_h * dy;
        cone.within_angle(forward, left)
            .unwrap_or_else(|| left.atan2(forward).abs() <= self.detector.half_angle_rad)
    }

    /// Whether the point (x, y), m, is visible ([`Detector::sees`]).
    pub fn sees(&self, x: f64, y: f64) -> bool {
        self.in_view(x, y) && self.line_of_sight(x, y)
    }

    /// Whether a truth may be reported ([`Detector::detectable`]).
    pub fn detectable(&self, truth: &TruthObject) -> bool {
        if !self.in_view(truth.x, truth.y) {
            return false;
        }
        if self.detector.occluders.is_empty() {
            return true;
        }
        let bbox = OrientedBox {
            x: truth.x,
            y: truth.y,
            yaw: truth.heading,
            length: truth.length,
            width: truth.width,
        };
        test_points(&bbox)
            .iter()
            .any(|&(x, y)| self.line_of_sight(x, y))
    }

    /// Whether the segment from the sensor to (x, y) passes through no occluder's interior.
    fn line_of_sight(&self, x: f64, y: f64) -> bool {
        let sensor = (self.pose.x, self.pose.y);
        self.detector
            .occluders
            .iter()
            .all(|o| !o.blocks(sensor, (x, y)))
    }
}

/// Relative margin of [`Cone`]'s shortcuts: a million times the rounding error of the
/// squares, products and library functions they stand in for.
const CONE_MARGIN: f64 = 1e-9;

/// The field of view's two tests, `hypot(dx, dy) <= range` and
/// `|atan2(left, forward)| <= half_angle`, decided without the square root and arctangent
/// where a relative margin of [`CONE_MARGIN`] separates the point from the boundary; `None`
/// where it does not (the exact functions decide). Within the margin the rounding errors of
/// both ways are far smaller than the margin, so the answer is the exact functions' answer.
#[derive(Debug, Clone, Copy)]
struct Cone {
    /// `range²` shrunk and grown by the margin.
    range_sq: (f64, f64),
    /// `tan(half_angle)` shrunk and grown by the margin, for half-angles up to 1.5 rad.
    tan_half: Option<(f64, f64)>,
    /// Whether the half-angle is clearly beyond 90°: every point ahead is inside.
    wide: bool,
}

impl Cone {
    fn new(range_m: f64, half_angle_rad: f64) -> Cone {
        let range_sq = range_m * range_m;
        let tan_half = (half_angle_rad <= 1.5).then(|| {
            let t = half_angle_rad.tan();
            (t * (1.0 - CONE_MARGIN), t * (1.0 + CONE_MARGIN))
        });
        Cone {
            range_sq: (
                range_sq * (1.0 - CONE_MARGIN),
                range_sq * (1.0 + CONE_MARGIN),
            ),
            tan_half,
            wide: half_angle_rad > std::f64::consts::FRAC_PI_2 * (1.0 + CONE_MARGIN),
        }
    }

    /// `Some(hypot(dx, dy) <= range)` where the squared distance decides it.
    fn within_range(&self, dx: f64, dy: f64) -> Option<bool> {
        let d2 = dx * dx + dy * dy;
        if d2 < self.range_sq.0 {
            Some(true)
        } else if d2 > self.range_sq.1 && d2.is_finite() {
            Some(false)
        } else {
            None
        }
    }

    /// `Some(|atan2(left, forward)| <= half_angle)` where a point ahead is clearly inside or
    /// outside.
    fn within_angle(&self, forward: f64, left: f64) -> Option<bool> {
        if forward.is_nan() || forward <= 0.0 {
            return None;
        }
        if self.wide {
            return Some(true);
        }
        let (lo, hi) = self.tan_half?;
        let l = left.abs();
        if l < forward * lo {
            Some(true)
        } else if l > forward * hi {
            Some(false)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use phantasis_model::DetectorRates;
    use rand::SeedableRng;

    /// `Detector::in_view` as the module docs define it: `hypot`, `sin_cos` and `atan2`
    /// every time.
    fn in_view_by_definition(s: &SensorSettings, pose: SensorPose, x: f64, y: f64) -> bool {
        let (dx, dy) = (x - pose.x, y - pose.y);
        let r = dx.hypot(dy);
        if r.is_nan() || r > s.range_m {
            return false;
        }
        if r == 0.0 {
            return true;
        }
        let (sin_h, cos_h) = pose.heading.sin_cos();
        let forward = cos_h * dx + sin_h * dy;
        let left = -sin_h * dx + cos_h * dy;
        left.atan2(forward).abs() <= s.half_angle_deg.to_radians()
    }

    #[test]
    fn the_field_of_view_shortcuts_agree_with_the_definition_on_and_off_its_boundary() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut checked = 0;
        for half_angle_deg in [
            0.5,
            30.0,
            60.0,
            1.5_f64.to_degrees(),
            89.999,
            90.0,
            100.0,
            180.0,
        ] {
            let settings = SensorSettings {
                range_m: 60.0,
                half_angle_deg,
                ..SensorSettings::default()
            };
            let d = Detector::new(&settings).unwrap();
            for heading in [0.0, 0.3, -2.0, std::f64::consts::PI] {
                let pose = SensorPose {
                    x: 12.5,
                    y: -3.25,
                    heading,
                };
                let view = d.view(pose);
                let half = half_angle_deg.to_radians();
                let mut points = vec![(pose.x, pose.y), (f64::NAN, 0.0), (f64::INFINITY, 1.0)];
                for _ in 0..2000 {
                    // Anywhere within twice the range, and right on the range's and the
                    // half-angle's boundary (within a few rounding errors of it).
                    let r = 120.0 * rng.random::<f64>();
                    let a = heading + std::f64::consts::TAU * rng.random::<f64>();
                    points.push((pose.x + r * a.cos(), pose.y + r * a.sin()));
                    let a = heading + (2.0 * rng.random::<f64>() - 1.0) * half;
                    let r = 60.0 * (1.0 + 1e-15 * (2.0 * rng.random::<f64>() - 1.0));
                    points.push((pose.x + r * a.cos(), pose.y + r * a.sin()));
                    let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
                    let a =
                        heading + side * half * (1.0 + 1e-15 * (2.0 * rng.random::<f64>() - 1.0));
                    let r = 60.0 * rng.random::<f64>();
                    points.push((pose.x + r * a.cos(), pose.y + r * a.sin()));
                }
                for (x, y) in points {
                    assert_eq!(
                        view.in_view(x, y),
                        in_view_by_definition(&settings, pose, x, y),
                        "{half_angle_deg} degrees, heading {heading}, point ({x}, {y})"
                    );
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 8 * 4 * 6003);
    }

    #[test]
    fn inconsistent_or_out_of_range_settings_are_rejected() {
        let rates = DetectorRates {
            tp: 0.9,
            fp: 0.2,
            tn: Some(0.7),
            fn_: None,
        };
        let err = Detector::new(&SensorSettings {
            rates,
            ..SensorSettings::default()
        })
        .unwrap_err();
        assert!(
            matches!(&err, SensorError::Rates { which: "sensor.rates", source } if source.field == "tn")
        );
        assert!(err.to_string().starts_with("sensor.rates.tn = 0.7"));
        let field_of = |s: SensorSettings| match Detector::new(&s) {
            Err(SensorError::Setting { field, .. }) => field,
            other => panic!("expected a setting error, got {other:?}"),
        };
        let wide = SensorSettings {
            half_angle_deg: 190.0,
            ..SensorSettings::default()
        };
        assert_eq!(field_of(wide), "sensor.half_angle_deg");
        let nan = SensorSettings {
            clutter_mean: f64::NAN,
            ..SensorSettings::default()
        };
        assert_eq!(field_of(nan), "sensor.clutter_mean");
        let short = SensorSettings {
            range_m: 0.0,
            ..SensorSettings::default()
        };
        assert_eq!(field_of(short), "sensor.range_m");
    }

    #[test]
    fn objects_behind_an_occluder_are_never_reported() {
        let settings = SensorSettings {
            rates: DetectorRates::new(1.0, 1.0),
            ..SensorSettings::default()
        };
        // A wall x in [10, 12], y in [-5, 5] in front of a sensor at the origin; a ray to
        // (x, y) crosses x = 10 at y·10/x, blocked when that is below 5.
        let wall = OrientedBox {
            x: 11.0,
            y: 0.0,
            yaw: 0.0,
            length: 2.0,
            width: 10.0,
        };
        let d = Detector::new(&settings)
            .unwrap()
            .with_occluders(vec![wall])
            .unwrap();
        let pose = SensorPose::default();
        let truth = |origin, y: f64, width: f64| TruthObject {
            origin,
            x: 20.0,
            y,
            vx: 0.0,
            vy: 0.0,
            length: 2.0,
            width,
            heading: 0.0,
        };
        // Real 1 at (20, 0) and phantom 2 at (20, 2): every test point is behind the wall.
        // Real 3 at (20, 9), 2 m × 2 m: its centre's ray crosses x = 10 at 4.5 (hidden), its
        // corner (19, 10) at 5.26 (clear), so it is seen.
        let truths = [
            truth(Origin::Real(1), 0.0, 2.0),
            truth(Origin::Phantom(2), 2.0, 2.0),
            truth(Origin::Real(3), 9.0, 2.0),
        ];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let seen: Vec<Origin> = d
            .observe(pose, &truths, &mut rng)
            .iter()
            .map(|det| det.origin)
            .collect();
        assert_eq!(seen, vec![Origin::Real(3)]);
        // Centred at (20, 7.5) (its ray crosses x = 10 at 3.75): 5 m wide it is seen by its
        // corner (19, 10); 1 m wide its best point (19, 8) crosses at 4.21, hidden.
        assert!(!d.sees(pose, 20.0, 7.5));
        assert!(d.sees(pose, 19.0, 10.0));
        assert!(d.detectable(pose, &truth(Origin::Real(4), 7.5, 5.0)));
        assert!(!d.detectable(pose, &truth(Origin::Real(4), 7.5, 1.0)));
    }

    #[test]
    fn field_of_view_follows_the_heading() {
        let d = Detector::new(&SensorSettings::default()).unwrap();
        // Sensor at (10, 5) looking along +y: range 80 m, half-angle 60 degrees.
        let pose = SensorPose {
            x: 10.0,
            y: 5.0,
            heading: std::f64::consts::FRAC_PI_2,
        };
        assert!(d.in_view(pose, 10.0, 84.9));
        assert!(!d.in_view(pose, 10.0, 85.1));
        // 59 and 61 degrees off the heading at 50 m.
        let at = |deg: f64| {
            let b = std::f64::consts::FRAC_PI_2 + deg.to_radians();
            (10.0 + 50.0 * b.cos(), 5.0 + 50.0 * b.sin())
        };
        for (deg, expected) in [(59.0, true), (-59.0, true), (61.0, false), (-61.0, false)] {
            let (x, y) = at(deg);
            assert_eq!(d.in_view(pose, x, y), expected, "{deg} degrees");
        }
        assert!(!d.in_view(pose, 10.0, -5.0));
        assert!(!d.in_view(pose, f64::NAN, 20.0));
    }
}

//! The ego's reference path: arc-length parametrization, heading, curvature and the
//! projection of plane points to path coordinates (s, d).
//!
//! A path is a chain of *pieces*, each a straight segment or a circular arc given by its start
//! point `p0`, start heading `ψ0`, curvature `κ` and length. On a piece, at local arc length
//! `σ`,
//!
//! ```text
//! ψ(σ) = ψ0 + κ σ
//! p(σ) = p0 + σ · sinc(κσ/2) · (cos(ψ0 + κσ/2), sin(ψ0 + κσ/2))      sinc(u) = sin(u)/u
//! ```
//!
//! which is the exact arc (and the straight line for κ = 0) without the cancellation of
//! `(sin(ψ0 + κσ) - sin ψ0)/κ` at small curvature. A straight road is one line piece, an arc
//! one arc piece, a polyline one line piece per segment.
//!
//! Beyond its ends the path continues along its end tangents (the ego may drive past the
//! end): for `s < 0` the point is `p(0) + s·t(0)`, for `s > L` it is `p(L) + (s - L)·t(L)`,
//! with the end headings and zero curvature.
//!
//! Projection returns the nearest point of this extended path: `s` its arc length and `d` the
//! signed distance to it, positive to the left of the direction of travel. On a polyline the
//! nearest point may be a vertex (a point outside a corner); `d` is then the distance to the
//! vertex, signed by the side. Ties go to the smaller `s`.
//!
//! A path of many pieces (a polyline's chords) is searched in blocks of [`BLOCK`] pieces,
//! each with a circle around it: a block whose circle is farther from the point than the
//! nearest piece of the last projection (by more than [`PRUNE_MARGIN_M`]) holds no piece as
//! near as that one and is skipped, which leaves the answer as the search of every piece
//! gives it. The piece of the last look-up by arc length is tried first in the same way.

use std::cell::Cell;

use phantasis_model::{PathFrame, PathSpec};

use crate::error::{finite, SimError};

/// The shortest accepted path, m.
pub const MIN_PATH_LENGTH_M: f64 = 1e-3;

/// Consecutive polyline points closer than this are merged, m.
const DUPLICATE_POINT_M: f64 = 1e-9;

/// Curvatures smaller than this in magnitude are treated as straight, 1/m (radius 1e9 m).
const STRAIGHT_CURVATURE_1PM: f64 = 1e-9;

/// Pieces per block of the projection's search; a path of at most this many pieces is
/// searched piece by piece.
const BLOCK: usize = 8;

/// A block is skipped when its circle is farther than this beyond the distance to the
/// nearest known piece, m: far more than the rounding of distances on a road (1e-10 m at
/// coordinates of 1e6 m).
const PRUNE_MARGIN_M: f64 = 1e-6;

/// One straight segment or circular arc of a path.
#[derive(Debug, Clone, PartialEq)]
struct Piece {
    /// Arc length of the piece's start along the path, m.
    s0: f64,
    /// Length of the piece, m.
    len: f64,
    /// Start point, m.
    x0: f64,
    /// Start point, m.
    y0: f64,
    /// Start heading, rad.
    psi0: f64,
    /// Curvature, 1/m (0 for a segment).
    kappa: f64,
    /// `cos ψ0` and `sin ψ0`, kept: a segment's points and projections need no trigonometry.
    cos0: f64,
    sin0: f64,
}

impl Piece {
    fn new(s0: f64, len: f64, (x0, y0): (f64, f64), psi0: f64, kappa: f64) -> Piece {
        Piece {
            s0,
            len,
            x0,
            y0,
            psi0,
            kappa,
            cos0: psi0.cos(),
            sin0: psi0.sin(),
        }
    }

    /// `(cos, sin)` of the heading at `sigma` (the kept values on a segment).
    fn heading_cos_sin(&self, sigma: f64) -> (f64, f64) {
        if self.kappa == 0.0 {
            (self.cos0, self.sin0)
        } else {
            let psi = self.heading(sigma);
            (psi.cos(), psi.sin())
        }
    }

    fn heading(&self, sigma: f64) -> f64 {
        self.psi0 + self.kappa * sigma
    }

    fn point(&self, sigma: f64) -> (f64, f64) {
        if self.kappa == 0.0 {
            // sinc(0) = 1 and ψ0 + 0 = ψ0: the arc's formula, evaluated exactly.
            return (self.x0 + sigma * self.cos0, self.y0 + sigma * self.sin0);
        }
        let half = 0.5 * self.kappa * sigma;
        let chord = sigma * sinc(half);
        let dir = self.psi0 + half;
        (self.x0 + chord * dir.cos(), self.y0 + chord * dir.sin())
    }

    /// The nearest point of the piece (σ clamped to [0, len]) to (px, py): (σ, squared
    /// distance, the point).
    fn nearest(&self, px: f64, py: f64) -> (f64, f64, (f64, f64)) {
        let sigma = if self.kappa == 0.0 {
            ((px - self.x0) * self.cos0 + (py - self.y0) * self.sin0).clamp(0.0, self.len)
        } else {
            self.nearest_on_arc(px, py)
        };
        let (x, y) = self.point(sigma);
        (sigma, (px - x).powi(2) + (py - y).powi(2), (x, y))
    }

    /// Nearest point of an arc piece. With centre `c = p0 + (1/κ)(-sin ψ0, cos ψ0)` the arc
    /// satisfies `κ (p(σ) - c) = (sin φ, -cos φ)`, `φ = ψ0 + κσ`; so the angle of the scaled
    /// offset `u = κ (p - c)` gives `φ = atan2(u_x, -u_y)` and `σ = (φ - ψ0)/κ` after wrapping
    /// `κσ` into one turn in the direction of travel. Outside the arc's angular range the
    /// nearer end point is the answer.
    fn nearest_on_arc(&self, px: f64, py: f64) -> f64 {
        let k = self.kappa;
        let cx = self.x0 - self.sin0 / k;
        let cy = self.y0 + self.cos0 / k;
        let (ux, uy) = (k * (px - cx), k * (py - cy));
        let phi = ux.atan2(-uy);
        let tau = std::f64::consts::TAU;
        let mut turn = (phi - self.psi0).rem_euclid(tau);
        if k < 0.0 && turn > 0.0 {
            turn -= tau;
        }
        let sigma = turn / k;
        if sigma <= self.len {
            return sigma;
        }
        let (xs, ys) = self.point(0.0);
        let (xe, ye) = self.point(self.len);
        let d_start = (px - xs).powi(2) + (py - ys).powi(2);
        let d_end = (px - xe).powi(2) + (py - ye).powi(2);
        if d_start <= d_end {
            0.0
        } else {
            self.len
        }
    }
}

/// `sin(u)/u`, 1 at 0.
fn sinc(u: f64) -> f64 {
    if u.abs() < 1e-4 {
        1.0 - u * u / 6.0
    } else {
        u.sin() / u
    }
}

/// Wraps an angle into (-π, π], rad.
fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = (a + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// How [`ReferencePath::curvature`] is defined on the path.
#[derive(Debug, Clone, PartialEq)]
enum CurvatureProfile {
    /// Constant curvature on the whole path (straight road or arc), 1/m.
    Constant(f64),
    /// A polyline: curvature at each vertex, linearly interpolated in s between vertices.
    Vertices(Vec<f64>),
}

/// A circle around a block of consecutive pieces: every point of them lies within `radius`
/// of the centre (m).
#[derive(Debug, Clone, PartialEq)]
struct Block {
    cx: f64,
    cy: f64,
    radius: f64,
}

impl Block {
    /// The circle around `pieces` centred on the mean of their middle points: a point of a
    /// piece lies within half its length (of arc) of its middle point.
    fn around(pieces: &[Piece]) -> Block {
        let mids: Vec<(f64, f64)> = pieces.iter().map(|p| p.point(0.5 * p.len)).collect();
        let n = mids.len() as f64;
        let cx = mids.iter().map(|m| m.0).sum::<f64>() / n;
        let cy = mids.iter().map(|m| m.1).sum::<f64>() / n;
        let radius = pieces
            .iter()
            .zip(&mids)
            .map(|(p, m)| (m.0 - cx).hypot(m.1 - cy) + 0.5 * p.len)
            .fold(0.0, f64::max);
        // Grown by a relative 1e-12 for the rounding of the sums above.
        Block {
            cx,
            cy,
            radius: radius * (1.0 + 1e-12) + 1e-12 * (cx.abs() + cy.abs()),
        }
    }
}

/// Where the last look-ups ended: the piece of the last nearest point and of the last arc
/// length, which only decide where a search starts, never its answer; and the last
/// projection, point and answer, for the same point asked again (the ego's front bumper is
/// projected by the loop and by the controller in each step).
#[derive(Debug, Clone, Default)]
struct Hints {
    nearest: Cell<usize>,
    piece: Cell<usize>,
    projection: Cell<Option<Projection>>,
}

/// A projection: the point's bits and its `(s, d)`.
type Projection = ((u64, u64), (f64, f64));

impl PartialEq for Hints {
    /// Hints are no part of the path.
    fn eq(&self, _: &Hints) -> bool {
        true
    }
}

/// The ego's reference path, arc-length parametrized; see the module docs for the geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferencePath {
    pieces: Vec<Piece>,
    /// The circles of the projection's blocks (none for a path of at most [`BLOCK`] pieces).
    blocks: Vec<Block>,
    length_m: f64,
    curvature: CurvatureProfile,
    /// The end point (m), and the end tangent's `(cos, sin)`, kept for the end ray.
    end: ((f64, f64), (f64, f64)),
    hints: Hints,
}

impl ReferencePath {
    /// Builds the path of a scenario.
    ///
    /// - `Straight`: from the origin along +x.
    /// - `Arc`: from the origin, initially heading +x, with signed curvature `κ` (positive
    ///   turns left); `|κ|·L` must stay below 2π so the arc does not overlap itself.
    /// - `Polyline`: consecutive duplicate points are merged; at least two distinct points
    ///   remain. Headings are per segment and unwrapped (continuous across ±π); the curvature
    ///   at an interior vertex k is the heading change over the mean of its two segments,
    ///   `κ_k = Δψ_k / ((L_{k-1} + L_k)/2)`, zero at the end vertices, linear in between, so
    ///   that `∫κ ds` equals the total heading change.
    ///
    /// Rejects non-finite numbers and paths shorter than [`MIN_PATH_LENGTH_M`].
    pub fn new(spec: &PathSpec) -> Result<ReferencePath, SimError> {
        match spec {
            PathSpec::Straight { length_m } => {
                let len = check_length("path.length_m", *length_m)?;
                Ok(Self::single(len, 0.0))
            }
            PathSpec::Arc {
                curvature_1pm,
                length_m,
            } => {
                let len = check_length("path.length_m", *length_m)?;
                let k = finite("path.curvature_1pm", *curvature_1pm)?;
                let turn_rad = (k * len).abs();
                if turn_rad >= std::f64::consts::TAU {
                    return Err(SimError::ArcWraps { turn_rad });
                }
                let k = if k.abs() < STRAIGHT_CURVATURE_1PM {
                    0.0
                } else {
                    k
                };
                Ok(Self::single(len, k))
            }
            PathSpec::Polyline { points } => Self::polyline(points),
        }
    }

    fn single(len: f64, kappa: f64) -> ReferencePath {
        Self::of_pieces(
            vec![Piece::new(0.0, len, (0.0, 0.0), 0.0, kappa)],
            len,
            CurvatureProfile::Constant(kappa),
        )
    }

    /// The path of its pieces, with its end kept.
    fn of_pieces(pieces: Vec<Piece>, length_m: f64, curvature: CurvatureProfile) -> Self {
        let last = &pieces[pieces.len() - 1];
        let end = (last.point(last.len), last.heading_cos_sin(last.len));
        let blocks = if pieces.len() > BLOCK {
            pieces.chunks(BLOCK).map(Block::around).collect()
        } else {
            Vec::new()
        };
        ReferencePath {
            pieces,
            blocks,
            length_m,
            curvature,
            end,
            hints: Hints::default(),
        }
    }

    fn polyline(points: &[[f64; 2]]) -> Result<ReferencePath, SimError> {
        let mut kept: Vec<[f64; 2]> = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            finite(&format!("path.points[{i}][0]"), p[0])?;
            finite(&format!("path.points[{i}][1]"), p[1])?;
            let distinct = kept
                .last()
                .is_none_or(|q| (p[0] - q[0]).hypot(p[1] - q[1]) > DUPLICATE_POINT_M);
            if distinct {
                kept.push(*p);
            }
        }
        if kept.len() < 2 {
            return Err(SimError::TooFewPoints {
                distinct: kept.len(),
            });
        }
        let mut pieces = Vec::with_capacity(kept.len() - 1);
        let mut s0 = 0.0;
        let mut prev_heading: Option<f64> = None;
        for w in kept.windows(2) {
            let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            let len = dx.hypot(dy);
            let raw = dy.atan2(dx);
            let psi0 = match prev_heading {
                Some(prev) => prev + wrap_angle(raw - prev),
                None => raw,
            };
            prev_heading = Some(psi0);
            pieces.push(Piece::new(s0, len, (w[0][0], w[0][1]), psi0, 0.0));
            s0 += len;
        }
        let length_m = check_length("path length", s0)?;
        let mut vertex = vec![0.0; pieces.len() + 1];
        for k in 1..pieces.len() {
            let turn = pieces[k].psi0 - pieces[k - 1].psi0;
            vertex[k] = turn / (0.5 * (pieces[k - 1].len + pieces[k].len));
        }
        Ok(Self::of_pieces(
            pieces,
            length_m,
            CurvatureProfile::Vertices(vertex),
        ))
    }

    /// Length of the path, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Index of the piece that holds arc length `s` (the first for s < 0, the last for s > L).
    fn piece_index(&self, s: f64) -> usize {
        // The last piece, or the one after it, when it holds s: the answer of the search,
        // the last piece whose start is at most s.
        let holds = |k: usize| {
            self.pieces.get(k).is_some_and(|p| p.s0 <= s)
                && self.pieces.get(k + 1).is_none_or(|next| next.s0 > s)
        };
        let hint = self.hints.piece.get();
        if holds(hint) {
            return hint;
        }
        let k = if holds(hint + 1) {
            hint + 1
        } else {
            self.pieces.partition_point(|p| p.s0 <= s).saturating_sub(1)
        };
        self.hints.piece.set(k);
        k
    }

    fn first(&self) -> &Piece {
        &self.pieces[0]
    }

    fn last(&self) -> &Piece {
        &self.pieces[self.pieces.len() - 1]
    }

    /// The point at arc length `s`, m (on the end tangents beyond the ends).
    pub fn point(&self, s: f64) -> (f64, f64) {
        if s < 0.0 {
            let p = self.first();
            return (p.x0 + s * p.cos0, p.y0 + s * p.sin0);
        }
        if s > self.length_m {
            let ((xe, ye), (ce, se)) = self.end;
            let over = s - self.length_m;
            return (xe + over * ce, ye + over * se);
        }
        let p = &self.pieces[self.piece_index(s)];
        p.point((s - p.s0).min(p.len))
    }

    /// Heading of the tangent at arc length `s`, rad (continuous, not wrapped; at a polyline
    /// vertex, the heading of the segment that starts there).
    pub fn heading(&self, s: f64) -> f64 {
        if s < 0.0 {
            return self.first().psi0;
        }
        if s > self.length_m {
            let p = self.last();
            return p.heading(p.len);
        }
        let p = &self.pieces[self.piece_index(s)];
        p.heading((s - p.s0).min(p.len))
    }

    /// Curvature at arc length `s`, 1/m (positive turning left; 0 beyond the ends). For a
    /// polyline, the vertex curvatures of [`ReferencePath::new`] interpolated linearly.
    pub fn curvature(&self, s: f64) -> f64 {
        if !(0.0..=self.length_m).contains(&s) {
            return 0.0;
        }
        match &self.curvature {
            CurvatureProfile::Constant(k) => *k,
            CurvatureProfile::Vertices(vertex) => {
                let i = self.piece_index(s);
                let p = &self.pieces[i];
                let u = ((s - p.s0) / p.len).clamp(0.0, 1.0);
                vertex[i] + u * (vertex[i + 1] - vertex[i])
            }
        }
    }

    /// Curvature of the geometry at `s`, 1/m: the arc's curvature, 0 on polyline segments
    /// and beyond the ends. It is what moves an offset point: `d/dt [p(s) + d·n(s)] =
    /// ṡ (1 - κ_g d) t(s) + ḋ n(s)`.
    pub(crate) fn geometric_curvature(&self, s: f64) -> f64 {
        if !(0.0..=self.length_m).contains(&s) {
            return 0.0;
        }
        self.pieces[self.piece_index(s)].kappa
    }

    /// The point at arc length `s` and lateral offset `d` (positive left), m:
    /// `p(s) + d · (-sin ψ(s), cos ψ(s))`.
    pub fn point_offset(&self, s: f64, d: f64) -> (f64, f64) {
        let (x, y) = self.point(s);
        let (cos, sin) = self.tangent(s);
        (x - d * sin, y + d * cos)
    }

    /// `(cos, sin)` of [`ReferencePath::heading`] at `s` (the kept values on segments and
    /// the end rays).
    fn tangent(&self, s: f64) -> (f64, f64) {
        if s < 0.0 {
            let p = self.first();
            return (p.cos0, p.sin0);
        }
        if s > self.length_m {
            return self.end.1;
        }
        let p = &self.pieces[self.piece_index(s)];
        p.heading_cos_sin((s - p.s0).min(p.len))
    }

    /// Projects (x, y) to (s, d), m: the nearest point of the extended path (see the module
    /// docs); `d` positive to the left.
    pub fn project(&self, x: f64, y: f64) -> (f64, f64) {
        let point = (x.to_bits(), y.to_bits());
        if let Some((last, answer)) = self.hints.projection.get() {
            if last == point {
                return answer;
            }
        }
        let answer = self.search(x, y);
        self.hints.projection.set(Some((point, answer)));
        answer
    }

    /// [`ReferencePath::project`]'s search.
    fn search(&self, x: f64, y: f64) -> (f64, f64) {
        // Start ray: s <= 0 along the start tangent.
        let first = self.first();
        let (c0, s0) = (first.cos0, first.sin0);
        let along = ((x - first.x0) * c0 + (y - first.y0) * s0).min(0.0);
        let (fx, fy) = (first.x0 + along * c0, first.y0 + along * s0);
        let mut best_s = along;
        let mut best_d2 = (x - fx).powi(2) + (y - fy).powi(2);
        // The nearest point's heading as (its piece's index, σ), (cos, sin) only for the
        // winner.
        let mut best_on: Option<(usize, f64)> = None;
        let mut best_heading = (c0, s0);
        let mut best_foot = (fx, fy);
        // Blocks farther than the last projection's piece are skipped (module docs).
        let reach = if self.blocks.is_empty() {
            f64::INFINITY
        } else {
            let hint = &self.pieces[self.hints.nearest.get().min(self.pieces.len() - 1)];
            hint.nearest(x, y).1.min(best_d2).sqrt() + PRUNE_MARGIN_M
        };
        for (b, chunk) in self.pieces.chunks(BLOCK).enumerate() {
            if let Some(block) = self.blocks.get(b) {
                let gap = (x - block.cx).hypot(y - block.cy) - block.radius;
                if gap > reach {
                    continue;
                }
            }
            for (k, p) in chunk.iter().enumerate() {
                let (sigma, d2, foot) = p.nearest(x, y);
                if d2 < best_d2 {
                    best_s = p.s0 + sigma;
                    best_d2 = d2;
                    best_on = Some((b * BLOCK + k, sigma));
                    best_foot = foot;
                }
            }
        }
        if let Some((k, sigma)) = best_on {
            self.hints.nearest.set(k);
            best_heading = self.pieces[k].heading_cos_sin(sigma);
        }
        // End ray: s >= L along the end tangent.
        let ((xe, ye), (ce, se)) = self.end;
        let over = ((x - xe) * ce + (y - ye) * se).max(0.0);
        let (ex, ey) = (xe + over * ce, ye + over * se);
        let d2 = (x - ex).powi(2) + (y - ey).powi(2);
        if d2 < best_d2 {
            best_s = self.length_m + over;
            best_d2 = d2;
            best_heading = (ce, se);
            best_foot = (ex, ey);
        }
        let cross = best_heading.0 * (y - best_foot.1) - best_heading.1 * (x - best_foot.0);
        let dist = best_d2.sqrt();
        (best_s, if cross < 0.0 { -dist } else { dist })
    }
}

fn check_length(field: &str, length_m: f64) -> Result<f64, SimError> {
    finite(field, length_m)?;
    if length_m < MIN_PATH_LENGTH_M {
        return Err(SimError::PathTooShort {
            length_m,
            min_m: MIN_PATH_LENGTH_M,
        });
    }
    Ok(length_m)
}

impl PathFrame for ReferencePath {
    fn to_path(&self, x: f64, y: f64) -> (f64, f64) {
        self.project(x, y)
    }

    fn heading_at(&self, s: f64) -> f64 {
        self.heading(s)
    }

    fn to_plane(&self, s: f64, d: f64) -> (f64, f64) {
        self.point_offset(s, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// [`ReferencePath::project`] as the module docs define it: every piece searched.
    fn project_by_full_search(path: &ReferencePath, x: f64, y: f64) -> (f64, f64) {
        let first = path.first();
        let (c0, s0) = (first.cos0, first.sin0);
        let along = ((x - first.x0) * c0 + (y - first.y0) * s0).min(0.0);
        let (fx, fy) = (first.x0 + along * c0, first.y0 + along * s0);
        let (mut best_s, mut best_d2) = (along, (x - fx).powi(2) + (y - fy).powi(2));
        let (mut best_heading, mut best_foot) = ((c0, s0), (fx, fy));
        for p in &path.pieces {
            let (sigma, d2, foot) = p.nearest(x, y);
            if d2 < best_d2 {
                (best_s, best_d2, best_foot) = (p.s0 + sigma, d2, foot);
                best_heading = p.heading_cos_sin(sigma);
            }
        }
        let ((xe, ye), (ce, se)) = path.end;
        let over = ((x - xe) * ce + (y - ye) * se).max(0.0);
        let (ex, ey) = (xe + over * ce, ye + over * se);
        let d2 = (x - ex).powi(2) + (y - ey).powi(2);
        if d2 < best_d2 {
            (best_s, best_d2, best_heading, best_foot) =
                (path.length_m + over, d2, (ce, se), (ex, ey));
        }
        let cross = best_heading.0 * (y - best_foot.1) - best_heading.1 * (x - best_foot.0);
        let dist = best_d2.sqrt();
        (best_s, if cross < 0.0 { -dist } else { dist })
    }

    #[test]
    fn the_block_search_and_the_hints_give_the_answers_of_the_full_searches() {
        // A bend of 2° chords (as blind_curve's), a zigzag that doubles back near itself
        // (ties and far blocks), and a short path of one block.
        let bend: Vec<[f64; 2]> = std::iter::once([0.0, 0.0])
            .chain((0..=45).map(|k| {
                let a = (2.0 * k as f64).to_radians();
                [50.0 + 30.0 * a.sin(), 30.0 - 30.0 * a.cos()]
            }))
            .chain(std::iter::once([80.0, 230.0]))
            .collect();
        let zigzag: Vec<[f64; 2]> = (0..40)
            .map(|k| [3.0 * k as f64, if k % 2 == 0 { 0.0 } else { 2.0 }])
            .collect();
        let short = vec![[0.0, 0.0], [10.0, 0.0], [20.0, 5.0]];
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut projected = 0;
        for points in [bend, zigzag, short] {
            let path = ReferencePath::new(&PathSpec::Polyline { points }).unwrap();
            let (lo, hi) = (-20.0, path.length_m() + 20.0);
            for _ in 0..20_000 {
                // Near the path (where the ego is), on it, and anywhere around it, in an
                // order that jumps, so the hints are now right and now wrong.
                let s = lo + (hi - lo) * uniform();
                let d = match projected % 3 {
                    0 => 0.0,
                    1 => 4.0 * (uniform() - 0.5),
                    _ => 200.0 * (uniform() - 0.5),
                };
                let (x, y) = path.point_offset(s, d);
                let got = path.project(x, y);
                let want = project_by_full_search(&path, x, y);
                assert_eq!(
                    (got.0.to_bits(), got.1.to_bits()),
                    (want.0.to_bits(), want.1.to_bits()),
                    "({x}, {y}): {got:?} against {want:?}"
                );
                let k = path.piece_index(s);
                assert_eq!(
                    k,
                    path.pieces.partition_point(|p| p.s0 <= s).saturating_sub(1)
                );
                projected += 1;
            }
            // Right at the vertices and a hair either side, each after a look-up in the
            // piece before (the hint then names it or the one after it).
            let by_search = |s: f64| path.pieces.partition_point(|p| p.s0 <= s).saturating_sub(1);
            for k in 1..path.pieces.len() {
                let s0 = path.pieces[k].s0;
                for s in [s0, s0 - 1e-12, s0 + 1e-12, f64::NAN] {
                    path.piece_index(0.5 * (path.pieces[k - 1].s0 + s0));
                    assert_eq!(path.piece_index(s), by_search(s), "at {s}");
                }
            }
        }
        assert_eq!(projected, 60_000);
    }

    fn assert_proj(path: &ReferencePath, x: f64, y: f64, s: f64, d: f64) {
        let (ps, pd) = path.project(x, y);
        assert!(
            close(ps, s, 1e-9) && close(pd, d, 1e-9),
            "project({x}, {y}) = ({ps}, {pd}), expected ({s}, {d})"
        );
    }

    #[test]
    fn straight_projection_and_extrapolation() {
        let path = ReferencePath::new(&PathSpec::Straight { length_m: 100.0 }).unwrap();
        assert_proj(&path, 30.0, 2.0, 30.0, 2.0);
        assert_proj(&path, 30.0, -1.5, 30.0, -1.5);
        assert_proj(&path, -5.0, 1.0, -5.0, 1.0);
        assert_proj(&path, 130.0, -1.0, 130.0, -1.0);
        assert_eq!(path.point(140.0), (140.0, 0.0));
        assert_eq!(path.point_offset(10.0, 2.0), (10.0, 2.0));
        assert_eq!(path.heading(50.0), 0.0);
        assert_eq!(path.curvature(50.0), 0.0);
    }

    /// A point at polar angle θ and radius r around the circle's centre (0, R) of a left arc
    /// lies at s = R θ and d = R - r.
    #[test]
    fn left_arc_projection_matches_the_circle() {
        let r_path = 50.0;
        let path = ReferencePath::new(&PathSpec::Arc {
            curvature_1pm: 1.0 / r_path,
            length_m: 120.0,
        })
        .unwrap();
        for (theta, r) in [(0.5, 45.0), (0.5, 53.0), (1.2, 50.0), (2.3, 40.0)] {
            let (x, y) = (r * f64::sin(theta), r_path - r * f64::cos(theta));
            assert_proj(&path, x, y, r_path * theta, r_path - r);
        }
        // Before the start: on the start tangent (the x axis).
        assert_proj(&path, -4.0, 1.0, -4.0, 1.0);
        // Beyond the end: along the end tangent.
        let psi_e = 120.0 / r_path;
        let (xe, ye) = (r_path * psi_e.sin(), r_path - r_path * psi_e.cos());
        let (x, y) = (
            xe + 7.0 * psi_e.cos() + 0.5 * psi_e.sin(),
            ye + 7.0 * psi_e.sin() - 0.5 * psi_e.cos(),
        );
        assert_proj(&path, x, y, 127.0, -0.5);
    }

    /// A right arc (κ < 0) has its centre at (0, -R): a point at angle θ and radius r lies at
    /// s = R θ and d = r - R (inside the turn is to the right).
    #[test]
    fn right_arc_projection_matches_the_circle() {
        let r_path = 30.0;
        let path = ReferencePath::new(&PathSpec::Arc {
            curvature_1pm: -1.0 / r_path,
            length_m: 60.0,
        })
        .unwrap();
        for (theta, r) in [(0.3, 28.0), (1.0, 33.0), (1.9, 30.0)] {
            let (x, y) = (r * f64::sin(theta), -r_path + r * f64::cos(theta));
            assert_proj(&path, x, y, r_path * theta, r - r_path);
        }
    }

    #[test]
    fn arc_heading_curvature_and_point_are_the_closed_form() {
        let k = 0.02;
        let path = ReferencePath::new(&PathSpec::Arc {
            curvature_1pm: k,
            length_m: 150.0,
        })
        .unwrap();
        for s in [0.0, 10.0, 77.7, 150.0] {
            assert!(close(path.heading(s), k * s, 1e-12));
            assert!(close(path.curvature(s), k, 1e-15));
            let (x, y) = path.point(s);
            assert!(close(x, (k * s).sin() / k, 1e-9));
            assert!(close(y, (1.0 - (k * s).cos()) / k, 1e-9));
        }
        assert_eq!(path.curvature(200.0), 0.0);
        assert!(close(path.heading(200.0), k * 150.0, 1e-12));
    }

    /// An L-shaped polyline (0,0) -> (10,0) -> (10,10), hand-computed nearest points.
    #[test]
    fn polyline_corner_projection() {
        let path = ReferencePath::new(&PathSpec::Polyline {
            points: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]],
        })
        .unwrap();
        assert!(close(path.length_m(), 20.0, 1e-12));
        // Outside the corner: the vertex is nearest, on the right.
        assert_proj(&path, 12.0, -2.0, 10.0, -(8.0f64).sqrt());
        // Inside the corner, nearer the first segment.
        assert_proj(&path, 8.0, 1.0, 8.0, 1.0);
        // Inside the corner, nearer the second segment (left of +y is -x).
        assert_proj(&path, 9.0, 5.0, 15.0, 1.0);
        assert_proj(&path, 11.0, 3.0, 13.0, -1.0);
        // Beyond the end and before the start.
        assert_proj(&path, 10.0, 14.0, 24.0, 0.0);
        assert_proj(&path, -3.0, 2.0, -3.0, 2.0);
        // Headings per segment and the corner curvature: a turn of π/2 over a mean
        // segment length of 10 m.
        assert!(close(path.heading(5.0), 0.0, 1e-15));
        assert!(close(
            path.heading(15.0),
            std::f64::consts::FRAC_PI_2,
            1e-15
        ));
        assert!(close(
            path.curvature(10.0),
            std::f64::consts::FRAC_PI_2 / 10.0,
            1e-12
        ));
        assert!(close(
            path.curvature(5.0),
            std::f64::consts::FRAC_PI_2 / 20.0,
            1e-12
        ));
        let (x, y) = path.point(15.0);
        assert!(close(x, 10.0, 1e-12) && close(y, 5.0, 1e-12));
    }

    /// Points on a circle of radius R every Δθ: chord c = 2R sin(Δθ/2), heading change Δθ,
    /// so the interior vertex curvature is Δθ / c.
    #[test]
    fn polyline_curvature_from_a_sampled_circle() {
        let (r, dtheta) = (40.0, 0.1);
        let points: Vec<[f64; 2]> = (0..=20)
            .map(|i| {
                let th = i as f64 * dtheta;
                [r * th.sin(), r - r * th.cos()]
            })
            .collect();
        let path = ReferencePath::new(&PathSpec::Polyline { points }).unwrap();
        let chord = 2.0 * r * (dtheta / 2.0).sin();
        assert!(close(path.length_m(), 20.0 * chord, 1e-9));
        let expected = dtheta / chord;
        for s in [1.5 * chord, 7.2 * chord, 18.0 * chord] {
            assert!(
                close(path.curvature(s), expected, 1e-9),
                "{}",
                path.curvature(s)
            );
        }
        // Heading of segment i is (i + 1/2) Δθ.
        assert!(close(path.heading(5.5 * chord), 5.5 * dtheta, 1e-9));
    }

    #[test]
    fn polyline_headings_are_unwrapped_across_pi() {
        // Heading slightly left of -x, then slightly right of -x (through ±π).
        let path = ReferencePath::new(&PathSpec::Polyline {
            points: vec![[0.0, 0.0], [-10.0, 0.1], [-20.0, 0.0]],
        })
        .unwrap();
        let h0 = path.heading(1.0);
        let h1 = path.heading(15.0);
        assert!(close(h0, std::f64::consts::PI - (0.01f64).atan(), 1e-12));
        assert!(close(h1, std::f64::consts::PI + (0.01f64).atan(), 1e-12));
    }

    #[test]
    fn rejects_bad_specs() {
        let bad = [
            PathSpec::Straight { length_m: f64::NAN },
            PathSpec::Straight { length_m: 0.0 },
            PathSpec::Straight { length_m: -3.0 },
            PathSpec::Arc {
                curvature_1pm: f64::INFINITY,
                length_m: 10.0,
            },
            PathSpec::Arc {
                curvature_1pm: 0.1,
                length_m: 70.0,
            },
            PathSpec::Polyline {
                points: vec![[0.0, 0.0]],
            },
            PathSpec::Polyline {
                points: vec![[1.0, 1.0], [1.0, 1.0]],
            },
            PathSpec::Polyline {
                points: vec![[0.0, 0.0], [f64::NAN, 1.0]],
            },
        ];
        for spec in bad {
            assert!(ReferencePath::new(&spec).is_err(), "{spec:?} accepted");
        }
        let dup = ReferencePath::new(&PathSpec::Polyline {
            points: vec![[0.0, 0.0], [0.0, 0.0], [3.0, 4.0], [3.0, 4.0]],
        })
        .unwrap();
        assert!(close(dup.length_m(), 5.0, 1e-12));
    }
}

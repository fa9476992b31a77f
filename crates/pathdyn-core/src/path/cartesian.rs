//! Cartesian paths of the tool tip, parameterised by arc length `s` in metres
//! (the formulas are in the documentation of the `path` module and of each type).

use nalgebra::Vector3;
use std::cell::Cell;
use std::f64::consts::PI;

use super::arclength::ArcTable;
use super::spline::MultiSpline;
use super::{even_grid, PathError};
use crate::series::JointSeries;

/// If the world x axis projected onto a circle's plane is shorter than this
/// (relative to 1, i.e. the normal is within ~1e-6 rad of x), the normal
/// counts as "along x" and world y is projected instead (the problem format's
/// rule). Above it the projected direction is accurate to ~1e-10 despite the
/// cancellation in `x - (x . n) n`.
pub const CIRCLE_NORMAL_ALONG_X: f64 = 1e-6;

/// A spiral whose speed `|p'(phi)|` falls below this fraction of its radius
/// somewhere has (nearly) a cusp: its curvature there would exceed ~1e12 / r,
/// nothing a robot can follow, and `r'` would be ill-conditioned. Rejected.
pub const CUSP_REL: f64 = 1e-6;

/// Two consecutive points of a `points` path closer than this fraction of the
/// total chord length count as repeated (the chord parameter would not
/// increase and the spline is undefined).
pub const POINT_REPEAT_REL: f64 = 1e-12;

/// Point, unit tangent and curvature vector of a path at arc length `s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// Position `r(s)`.
    pub r: Vector3<f64>,
    /// Unit tangent `r'(s) = dr/ds`.
    pub dr: Vector3<f64>,
    /// `r''(s) = d^2 r/ds^2`, normal to `r'`, of length the curvature.
    pub ddr: Vector3<f64>,
}

fn finite3(v: &Vector3<f64>, field: &'static str) -> Result<(), PathError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(PathError::NonFinite { field, index: i }),
        None => Ok(()),
    }
}

fn finite(v: f64, field: &'static str) -> Result<(), PathError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(PathError::NonFinite { field, index: 0 })
    }
}

fn positive(v: f64, field: &'static str) -> Result<(), PathError> {
    finite(v, field)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(PathError::NotPositive { field, value: v })
    }
}

/// The straight segment `r(s) = from + s t`, `t = (to - from) / |to - from|`,
/// `r'' = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    from: Vector3<f64>,
    to: Vector3<f64>,
    tangent: Vector3<f64>,
    length: f64,
}

impl Line {
    /// Errors: non-finite coordinates, `from == to`.
    pub fn new(from: impl Into<Vector3<f64>>, to: impl Into<Vector3<f64>>) -> Result<Self, PathError> {
        let (from, to) = (from.into(), to.into());
        finite3(&from, "from")?;
        finite3(&to, "to")?;
        let d = to - from;
        let length = d.norm();
        if length == 0.0 || !length.is_finite() {
            return Err(PathError::ZeroLength);
        }
        Ok(Self { from, to, tangent: d / length, length })
    }

    /// Start point.
    pub fn from(&self) -> Vector3<f64> {
        self.from
    }

    /// End point.
    pub fn to(&self) -> Vector3<f64> {
        self.to
    }

    /// `|to - from|`.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// `r`, `r'`, `r''` at `s` (clamped to `[0, length]`).
    pub fn eval(&self, s: f64) -> PathPoint {
        let s = s.clamp(0.0, self.length);
        // Interpolate towards `to` from the nearer end so both ends are exact.
        let r = if s <= 0.5 * self.length {
            self.from + self.tangent * s
        } else {
            self.to - self.tangent * (self.length - s)
        };
        PathPoint { r, dr: self.tangent, ddr: Vector3::zeros() }
    }
}

/// The circle `p(phi) = c + R (cos(phi) u + sin(phi) v)` of the problem
/// format, `phi = start_angle + s / R` from `start_angle` for `turns`
/// revolutions (counter-clockwise about the normal `n`); `u` is world x
/// projected onto the plane normal to `n` and normalised (world y if `n` is
/// along x, see [`CIRCLE_NORMAL_ALONG_X`]) and `v = n x u`. So
///
/// ```text
/// r'  = -sin(phi) u + cos(phi) v,   r'' = -(cos(phi) u + sin(phi) v) / R,
/// length = 2 pi R turns.
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Circle {
    center: Vector3<f64>,
    radius: f64,
    normal: Vector3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    start_angle: f64,
    turns: f64,
}

impl Circle {
    /// `start_angle` in radians. Errors: non-finite input, `radius <= 0`,
    /// zero normal, `turns <= 0`.
    pub fn new(
        center: impl Into<Vector3<f64>>,
        radius: f64,
        normal: impl Into<Vector3<f64>>,
        start_angle: f64,
        turns: f64,
    ) -> Result<Self, PathError> {
        let (center, normal) = (center.into(), normal.into());
        finite3(&center, "center")?;
        finite3(&normal, "normal")?;
        positive(radius, "radius")?;
        finite(start_angle, "start_angle")?;
        positive(turns, "turns")?;
        let nn = normal.norm();
        if nn == 0.0 || !nn.is_finite() {
            return Err(PathError::ZeroNormal);
        }
        let n = normal / nn;
        let project = |a: Vector3<f64>| a - n * n.dot(&a);
        let mut u = project(Vector3::x());
        if u.norm() < CIRCLE_NORMAL_ALONG_X {
            u = project(Vector3::y());
        }
        let u = u.normalize();
        let v = n.cross(&u);
        Ok(Self { center, radius, normal: n, u, v, start_angle, turns })
    }

    /// The in-plane axes `(u, v)` (phi = 0 points along `u`).
    pub fn axes(&self) -> (Vector3<f64>, Vector3<f64>) {
        (self.u, self.v)
    }

    /// Unit normal.
    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }

    /// Centre.
    pub fn center(&self) -> Vector3<f64> {
        self.center
    }

    /// Radius `R`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// `2 pi R turns`.
    pub fn length(&self) -> f64 {
        2.0 * PI * self.radius * self.turns
    }

    /// `r`, `r'`, `r''` at `s` (clamped to `[0, length]`).
    pub fn eval(&self, s: f64) -> PathPoint {
        let s = s.clamp(0.0, self.length());
        let phi = self.start_angle + s / self.radius;
        let (sn, cs) = phi.sin_cos();
        let radial = self.u * cs + self.v * sn;
        PathPoint { r: self.center + radial * self.radius, dr: self.v * cs - self.u * sn, ddr: -radial / self.radius }
    }
}

/// The seed's spiral, eq. (35) with the ERRATA's correction (the seed prints
/// `cos` in the `eta` component; it is `sin`): a circle of radius `r` whose
/// centre moves along x from `xi0` to `xiE` during `turns` revolutions, at
/// constant height `z`:
///
/// ```text
/// p(phi) = (xi0 + k phi + r cos(phi),  eta0 + r sin(phi),  z),
/// k = (xiE - xi0) / (2 pi turns),  phi in [0, 2 pi turns],
/// p'  = (k - r sin(phi), r cos(phi), 0),   |p'|^2 = k^2 - 2 k r sin(phi) + r^2,
/// p'' = (-r cos(phi), -r sin(phi), 0).
/// ```
///
/// `|p'|` is eq. (35)'s `ds/dphi` (`k` is its `Delta xi / 2 pi`); the arc
/// length is its integral (by quadrature, being elliptic), and
/// `r' = p'/|p'|`, `r'' = (p'' - (p''.T) T)/|p'|^2` (`T = r'`), which is
/// eq. (36) re-derived with `sin` (the seed's `phi'` is `1/|p'|`).
#[derive(Clone, Debug, PartialEq)]
pub struct Spiral {
    start: [f64; 2],
    end_x: f64,
    radius: f64,
    turns: f64,
    z: f64,
    k: f64,
    table: ArcTable,
}

impl Spiral {
    /// `start = [xi0, eta0]`, `end_x = xiE`. Errors: non-finite input,
    /// `radius <= 0`, `turns <= 0`, or a (near) cusp: `|r - |k|| < CUSP_REL r`.
    pub fn new(start: [f64; 2], end_x: f64, radius: f64, turns: f64, z: f64) -> Result<Self, PathError> {
        finite(start[0], "start")?;
        finite(start[1], "start")?;
        finite(end_x, "end_x")?;
        finite(z, "z")?;
        positive(radius, "radius")?;
        positive(turns, "turns")?;
        let phi_end = 2.0 * PI * turns;
        let k = (end_x - start[0]) / phi_end;
        if !k.is_finite() {
            return Err(PathError::NonFinite { field: "end_x", index: 0 });
        }
        if (radius - k.abs()).abs() < CUSP_REL * radius {
            return Err(PathError::Degenerate(format!(
                "spiral has a cusp: the centre advances {} per radian, equal to the radius {radius}",
                k.abs()
            )));
        }
        // Initial breakpoints every quarter turn; the quadrature refines them.
        let pieces = (4.0 * turns).ceil().max(1.0) as usize;
        let breaks: Vec<f64> = (0..=pieces).map(|i| phi_end * i as f64 / pieces as f64).collect();
        let speed = |phi: f64| Self::speed_of(k, radius, phi);
        let table = ArcTable::new(&speed, &breaks)?;
        Ok(Self { start, end_x, radius, turns, z, k, table })
    }

    #[inline]
    fn speed_of(k: f64, r: f64, phi: f64) -> f64 {
        let (sn, cs) = phi.sin_cos();
        let a = k - r * sn;
        let b = r * cs;
        (a * a + b * b).sqrt()
    }

    /// `[xi0, eta0]`.
    pub fn start(&self) -> [f64; 2] {
        self.start
    }

    /// `xiE`.
    pub fn end_x(&self) -> f64 {
        self.end_x
    }

    /// Radius of the moving circle.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Number of revolutions.
    pub fn turns(&self) -> f64 {
        self.turns
    }

    /// Constant height.
    pub fn z(&self) -> f64 {
        self.z
    }

    /// Arc length (quadrature of `|p'|` over `[0, 2 pi turns]`).
    pub fn length(&self) -> f64 {
        self.table.length()
    }

    /// The curve parameter `phi` at arc length `s` (clamped to `[0, length]`).
    pub fn phi_at(&self, s: f64) -> f64 {
        let (k, r) = (self.k, self.radius);
        self.table.invert(&|phi| Self::speed_of(k, r, phi), s)
    }

    /// `r`, `r'`, `r''` at `s` (clamped to `[0, length]`).
    pub fn eval(&self, s: f64) -> PathPoint {
        if s.is_nan() {
            return nan_point();
        }
        let phi = self.phi_at(s);
        let (sn, cs) = phi.sin_cos();
        let r = self.radius;
        let p = Vector3::new(self.start[0] + self.k * phi + r * cs, self.start[1] + r * sn, self.z);
        let dp = Vector3::new(self.k - r * sn, r * cs, 0.0);
        let ddp = Vector3::new(-r * cs, -r * sn, 0.0);
        reparameterise(p, dp, ddp)
    }
}

fn nan_point() -> PathPoint {
    let n = Vector3::repeat(f64::NAN);
    PathPoint { r: n, dr: n, ddr: n }
}

/// `r' = p'/v`, `r'' = (p'' - (p''.T) T)/v^2` with `v = |p'|`, `T = p'/v`.
#[inline]
fn reparameterise(p: Vector3<f64>, dp: Vector3<f64>, ddp: Vector3<f64>) -> PathPoint {
    let v = dp.norm();
    let t = dp / v;
    let ddr = (ddp - t * ddp.dot(&t)) / (v * v);
    PathPoint { r: p, dr: t, ddr }
}

/// A path through given points: per coordinate a not-a-knot cubic spline
/// `p(t)` over the cumulative chord length `t_k = sum_{i<=k} |P_i - P_{i-1}|`
/// (so `p(t_k) = P_k`), re-parameterised by its exact arc length
/// `s(t) = integral |p'|` (quadrature per knot interval, adaptively refined).
#[derive(Clone, Debug, PartialEq)]
pub struct PointsPath {
    spline: MultiSpline,
    table: ArcTable,
    knot_s: Vec<f64>,
}

impl PointsPath {
    /// Errors: fewer than 2 points, non-finite coordinates, repeated
    /// consecutive points (see [`POINT_REPEAT_REL`]), a spline whose speed
    /// vanishes somewhere (a cusp, see [`CUSP_REL`]).
    pub fn new(points: &[[f64; 3]]) -> Result<Self, PathError> {
        if points.len() < 2 {
            return Err(PathError::TooFewPoints { field: "points", got: points.len() });
        }
        for (i, p) in points.iter().enumerate() {
            if let Some(j) = p.iter().position(|x| !x.is_finite()) {
                return Err(PathError::NonFinite { field: "points", index: 3 * i + j });
            }
        }
        let mut t = Vec::with_capacity(points.len());
        t.push(0.0);
        for w in points.windows(2) {
            let d = Vector3::from(w[1]) - Vector3::from(w[0]);
            let last = t[t.len() - 1];
            t.push(last + d.norm());
        }
        let total = t[t.len() - 1];
        if !total.is_finite() {
            return Err(PathError::NonFinite { field: "points (chord length overflows)", index: 0 });
        }
        for i in 1..t.len() {
            if t[i] - t[i - 1] <= POINT_REPEAT_REL * total {
                return Err(PathError::RepeatedPoint { index: i });
            }
        }
        let spline = MultiSpline::new(&t, 3, |j, col| col.extend(points.iter().map(|p| p[j])), "points")?;
        let hint = Cell::new(0usize);
        let speed = |x: f64| Self::speed_of(&spline, &hint, x);
        let table = ArcTable::new(&speed, &t)?;
        if table.min_speed.is_nan() || table.min_speed <= CUSP_REL {
            // The chord parameter makes |p'| about 1; far below means a cusp.
            return Err(PathError::Degenerate(format!(
                "the spline through the points has a cusp (speed {} per unit chord)",
                table.min_speed
            )));
        }
        let knot_s = t.iter().map(|&tk| table.arc_at(&speed, tk)).collect();
        Ok(Self { spline, table, knot_s })
    }

    fn speed_of(spline: &MultiSpline, hint: &Cell<usize>, x: f64) -> f64 {
        let mut h = hint.get();
        let i = spline.interval(x, &mut h);
        hint.set(h);
        let mut sq = 0.0;
        for j in 0..3 {
            let d = spline.eval_piece(i, j, x).1;
            sq += d * d;
        }
        sq.sqrt()
    }

    /// Arc length of the spline.
    pub fn length(&self) -> f64 {
        self.table.length()
    }

    /// Arc length `s_k` at which the path passes through the `k`-th given point.
    pub fn knot_s(&self) -> &[f64] {
        &self.knot_s
    }

    /// Cumulative chord lengths `t_k` (the spline's knots).
    pub fn chord_knots(&self) -> &[f64] {
        self.spline.knots()
    }

    /// The chord parameter `t` at arc length `s` (clamped to `[0, length]`).
    pub fn t_at(&self, s: f64) -> f64 {
        let hint = Cell::new(0usize);
        self.table.invert(&|x| Self::speed_of(&self.spline, &hint, x), s)
    }

    /// `r`, `r'`, `r''` at `s` (clamped to `[0, length]`).
    pub fn eval(&self, s: f64) -> PathPoint {
        if s.is_nan() {
            return nan_point();
        }
        let t = self.t_at(s);
        let mut h = 0;
        let i = self.spline.interval(t, &mut h);
        let mut p = Vector3::zeros();
        let mut dp = Vector3::zeros();
        let mut ddp = Vector3::zeros();
        for j in 0..3 {
            let (a, b, c) = self.spline.eval_piece(i, j, t);
            p[j] = a;
            dp[j] = b;
            ddp[j] = c;
        }
        reparameterise(p, dp, ddp)
    }
}

/// Any Cartesian path of the problem format.
#[derive(Clone, Debug, PartialEq)]
pub enum CartesianPath {
    /// `type = "line"`.
    Line(Line),
    /// `type = "circle"`.
    Circle(Circle),
    /// `type = "spiral"`.
    Spiral(Spiral),
    /// `type = "points"`.
    Points(PointsPath),
}

/// A Cartesian path sampled on a grid: rows of 3 numbers (x, y, z) per point.
#[derive(Clone, Debug, PartialEq)]
pub struct CartesianSamples {
    /// Grid of arc lengths.
    pub s: Vec<f64>,
    /// `r(s_i)`.
    pub r: JointSeries,
    /// `r'(s_i)`.
    pub dr: JointSeries,
    /// `r''(s_i)`.
    pub ddr: JointSeries,
}

impl CartesianPath {
    /// See [`Line::new`].
    pub fn line(from: impl Into<Vector3<f64>>, to: impl Into<Vector3<f64>>) -> Result<Self, PathError> {
        Line::new(from, to).map(Self::Line)
    }

    /// See [`Circle::new`] (`start_angle` in radians).
    pub fn circle(
        center: impl Into<Vector3<f64>>,
        radius: f64,
        normal: impl Into<Vector3<f64>>,
        start_angle: f64,
        turns: f64,
    ) -> Result<Self, PathError> {
        Circle::new(center, radius, normal, start_angle, turns).map(Self::Circle)
    }

    /// See [`Spiral::new`].
    pub fn spiral(start: [f64; 2], end_x: f64, radius: f64, turns: f64, z: f64) -> Result<Self, PathError> {
        Spiral::new(start, end_x, radius, turns, z).map(Self::Spiral)
    }

    /// See [`PointsPath::new`].
    pub fn points(points: &[[f64; 3]]) -> Result<Self, PathError> {
        PointsPath::new(points).map(Self::Points)
    }

    /// Arc length; `s` runs over `[0, length]`.
    pub fn length(&self) -> f64 {
        match self {
            Self::Line(p) => p.length(),
            Self::Circle(p) => p.length(),
            Self::Spiral(p) => p.length(),
            Self::Points(p) => p.length(),
        }
    }

    /// `r(s)`, `r'(s)` (unit), `r''(s)`; `s` clamped to `[0, length]`.
    pub fn eval(&self, s: f64) -> PathPoint {
        match self {
            Self::Line(p) => p.eval(s),
            Self::Circle(p) => p.eval(s),
            Self::Spiral(p) => p.eval(s),
            Self::Points(p) => p.eval(s),
        }
    }

    /// Samples the path at `points` evenly spaced arc lengths from 0 to
    /// `length`, both included. Errors if `points < 2`.
    pub fn sample(&self, points: usize) -> Result<CartesianSamples, PathError> {
        let s = even_grid(0.0, self.length(), points)?;
        let mut out = CartesianSamples {
            r: JointSeries::zeros(points, 3),
            dr: JointSeries::zeros(points, 3),
            ddr: JointSeries::zeros(points, 3),
            s,
        };
        for i in 0..points {
            let p = self.eval(out.s[i]);
            out.r.row_mut(i).copy_from_slice(p.r.as_slice());
            out.dr.row_mut(i).copy_from_slice(p.dr.as_slice());
            out.ddr.row_mut(i).copy_from_slice(p.ddr.as_slice());
        }
        Ok(out)
    }
}

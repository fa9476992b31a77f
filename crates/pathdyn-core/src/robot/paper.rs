//! The seed paper's own formulation of the dynamics of the built-in vertical
//! arm ([`VerticalArm`]), §2 eqs. (1)-(12) and §4 eqs. (24)-(28), (37)-(39).
//!
//! This module is a *second, independent* computation of what
//! [`super::dynamics`] computes by recursions (RNEA / CRBA). It shares no code
//! with them: it never looks at a [`super::Chain`], and builds everything from
//! the arm's parameters in the inertial frame, body by body, as the paper does:
//! stacked body twists `ż = (v_C0, ω_0, v_C1, ω_1, ..., v_Cn, ω_n)` (eq. 25),
//! their Jacobian `J = ∂ż/∂q̇` (eq. 28), a block-diagonal body mass matrix `M`
//! (eqs. 3, 38), and the projection `M_q = Jᵀ M J` (eq. 9). It is written for
//! clarity, not speed (dense `6(n+1) x (n+1)` products, heap allocation per
//! call): use it to check, never in a hot loop.
//!
//! # Bodies and coordinates
//!
//! Body 0 is the turret turning with joint 0 about the world z axis: no mass,
//! moments `(b/2, b/2, b)` about its own axes, `b = base_inertia` (as in
//! [`super::builtin`]). Bodies `1..n` are the links. The joint angles `q` are
//! those of the problem format (joint 0 about z; joints `1..n` about the
//! horizontal axis `ŷ' = (-sin q0, cos q0, 0)`, all zero = every link up,
//! positive tilts towards `+x` at `q0 = 0`). The paper's absolute angles are
//! (eq. 24) `q̄_i = π/2 - σ_i`, `σ_i = Σ_{j=1..i} q_j`, so the unit vector along
//! link `i` is
//!
//! `e_i = (cos q̄_i cos q0, cos q̄_i sin q0, sin q̄_i)`,
//!
//! and the centre of mass of link `i` is (eq. 26, with the `cos q0` of
//! ERRATA.md) `r_Ci = Σ_{j<i} l_j e_j + d_i e_i`.
//!
//! # Signs that differ from the printed paper
//!
//! - Eq. (27): with eq. (26)'s `e_i`, the link turns about `ŷ'` at the rate
//!   `σ̇_i = -q̄̇_i`, so `ω_i = q̇0 ẑ - q̄̇_i ŷ' = (q̄̇_i sin q0, -q̄̇_i cos q0, q̇0)`:
//!   the printed x and y components carry the opposite sign. Likewise the body
//!   frame whose z axis lies along the link (the frame of [`super::builtin`])
//!   is `A_IB = R_z(q0) R_y(σ_i) = R_z(q0) R_y(π/2 - q̄_i)`; the printed
//!   `A_IB` is `R_z(q0) R_y(q̄_i)`, whose axes do not follow `e_i`. For the
//!   energy only the direction of the link matters (its inertia is
//!   transversely isotropic), so we use the frame consistent with eq. (26).
//! - Eq. (39): a drive torque `τ_i` of joint `i >= 1` turns link `i` about `+ŷ'`
//!   and link `i - 1` back, so link `i` receives the torque `(τ_i - τ_{i+1}) ŷ'`
//!   (`τ_{n+1} = 0`); the printed `(T_{a(i+1)} - T_{ai})` is the same torque
//!   for drive torques counted about `-ŷ'`, i.e. conjugate to `q̄`. The printed
//!   turret load `(0, 0, 0, 0, 0, T_0)` lacks the back torque `-τ_1 ŷ'` of
//!   drive 1; `Jᵀ` does not see it, the joint reactions do.
//!
//! # Equations of motion
//!
//! With body reference points at the centres of mass, eq. (38)'s off-diagonal
//! blocks vanish: `M_i = diag(m_i E, Θ_i)`, `Θ_i = A_IB Θ_body A_IBᵀ` in the
//! inertial frame and `Θ̇_i = ω̃_i Θ_i - Θ_i ω̃_i`. Eq. (9) in joint space reads
//!
//! `M_q q̈ + h(q, q̇) + g(q) = τ`, `M_q = Jᵀ M J`, `h = Jᵀ (M J̇ q̇ + Ṁ ż)`,
//! `g = -Jᵀ f^e`, `τ = Jᵀ f^a`,
//!
//! where `Ṁ ż` has the blocks `(0, Θ̇ ω) = (0, ω × Θ ω)`, the gyroscopic terms
//! (the paper's `f^g` folded into `Ṁ ż` by the inertial frame), and `J̇ q̇` is
//! the velocity-product part of the body accelerations (`q̈ = 0`).
//!
//! Along a path `q(s)` (eqs. 10-11) the paper writes
//! `A (ṡ²)' + B ṡ² + C = T` with `A = M_q q'/2`, `B = M_q q'' + h(q, q')`,
//! `C = g`. The rest of this crate uses `τ = a s̈ + b ṡ² + c` with
//! `s̈ = (ṡ²)'/2`, so `a = 2A`, `b = B`, `c = C` (ERRATA.md).
//!
//! # The tip-height constraint and eq. (12)
//!
//! Eq. (37): `Φ = z_tip(q) - z_T = 0`. In joint space `Φ̇ = Wᵀ q̇` with the
//! column `W = ∂z_tip/∂q` and `Φ̈ = Wᵀ q̈ + ŵ`, `ŵ = q̇ᵀ (∂²z_tip/∂q²) q̇`.
//! The constrained equations (eqs. 5-6) with the constraint force
//! `f^c = -W λ` (the paper's sign) become the KKT system
//!
//! `[M_q W; Wᵀ 0] (q̈; λ) = (τ - h - g; -ŵ)`,
//!
//! solved directly by [`paper_constraint_multiplier`]. Eliminating `q̈`
//! (eq. 7) with `S = Wᵀ M_q⁻¹ W` gives
//!
//! `f^c = -W λ = W S⁻¹ [Wᵀ M_q⁻¹ (h + g - τ) - ŵ]`.
//!
//! On a path that keeps `Φ = 0`, `h = h(q, q') ṡ²` and `ŵ = ŵ(q, q') ṡ²`, so
//!
//! `f^c = β ṡ² + γ - P τ`, `β = W S⁻¹ [Wᵀ M_q⁻¹ h(q, q') - ŵ(q, q')]`,
//! `γ = P g`, `P = W S⁻¹ Wᵀ M_q⁻¹`.
//!
//! These are eq. (12)'s `β` and `γ`, written in joint space (`W` a column
//! over the joints, `f^c` joint torques; eq. (12) counts them in `ℜ^{6 n_c}`
//! but already uses `Wᵀ M_q⁻¹ W`), and eq. (12)'s `τ(s) = -P Jᵀ f^a = -P τ`.
//! So the printed relation `f^c + β ṡ² + γ = τ(s)` should read
//! `f^c = β ṡ² + γ + τ(s)`: the printed definitions of `β` and `γ` agree in
//! sign with eq. (7), the relation that combines them does not.
//!
//! How we use it ([`paper_constraint_coefficients`]): if the drives supply
//! only the part of the needed torque `τ_needed = a s̈ + b ṡ² + c` tangent to
//! the constraint, `τ_drive = (I - P) τ_needed`, then `P τ_drive = 0` (`P` is a
//! projector: `P² = P`) and the constraint must carry the rest,
//! `f^c = P τ_needed = β ṡ² + γ`, independent of `s̈`. Proof that `P a = 0`:
//! `a = M_q q'`, so `P a = W S⁻¹ Wᵀ q'`, and `Wᵀ q' = dΦ/ds = 0` on the path.
//! The same differentiation once more gives `Wᵀ q'' = -ŵ(q, q')`, which is why
//! `P b = P (M_q q'' + h) = β`.
//!
//! # Joint reactions (eqs. 5-8, 32)
//!
//! [`paper_joint_reactions`] goes the paper's other way: every body moves
//! freely in `z` space and all joint constraints are kept, then eq. (6) gives
//! the body accelerations and the multipliers, and `f^c = -W λ` the force and
//! couple each joint transmits. Eq. (32) lists only distance constraints
//! (three scalars for two links, which leave a free pair of bodies nine
//! degrees of freedom, not three); we write all five scalar constraints of
//! each revolute joint (common joint point, relative rotation about the axis
//! only), so `W` is `6(n+1) x 5(n+1)` and `Wᵀ J = 0` (eq. 8).

use super::builtin::VerticalArm;
use super::DEFAULT_GRAVITY;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use thiserror::Error;

/// Relative size of `|W|` (against the summed link lengths) below which the
/// tip-height constraint counts as degenerate: the arm stands straight up or
/// down, the tip height is stationary in every joint, and the KKT matrix is
/// singular. Well above rounding (`W` is a sum of a few products), well below
/// any pose a path would use.
pub const CONSTRAINT_DEGENERATE_REL: f64 = 1e-12;

/// Largest relative residual of `Wᵀ q'` (against `|W| |q'|`) and of
/// `Wᵀ q'' + ŵ(q, q')` (against `|W| |q''| + |ŵ|`) accepted by
/// [`paper_constraint_coefficients`]. Joint paths differentiated numerically
/// on a grid (eq. 29, second order, about 100 points per metre) carry relative
/// errors near `1e-4`; a path that really leaves the constant-height surface
/// gives residuals of order one, and then `f^c` would depend on `s̈`.
pub const PATH_ON_CONSTRAINT_REL: f64 = 1e-3;

/// Errors of the paper formulation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PaperError {
    /// A joint vector has the wrong length.
    #[error("{what} has {got} entries but the arm has {expected} joints")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of joints, links + 1.
        expected: usize,
    },
    /// A joint vector holds NaN or infinity.
    #[error("{0} holds a non-finite value")]
    NonFinite(&'static str),
    /// A matrix that must be invertible is not.
    #[error("singular system: {0}")]
    Singular(&'static str),
    /// The path given to [`paper_constraint_coefficients`] does not keep the
    /// tip height constant.
    #[error("the path leaves the tip-height constraint: relative residual {residual:e} of {what}")]
    PathOffConstraint {
        /// `W^T q'` or `W^T q'' + w(q')`.
        what: &'static str,
        /// The relative residual found.
        residual: f64,
    },
}

fn check(arm: &VerticalArm, what: &'static str, v: &[f64]) -> Result<(), PaperError> {
    let expected = arm.links.len() + 1;
    if v.len() != expected {
        return Err(PaperError::Dimension { what, got: v.len(), expected });
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(PaperError::NonFinite(what));
    }
    Ok(())
}

/// `ẑ × v`.
fn zx(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-v.y, v.x, 0.0)
}

/// `ṽ`, the cross-product matrix.
fn tilde(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Quantities of one configuration (eqs. 24, 26, 27). Link `i` (1-based in
/// the paper) is at index `i - 1` of the vectors.
struct Config {
    c0: f64,
    s0: f64,
    /// `q̄_i` (eq. 24).
    qbar: Vec<f64>,
    /// `e_i`, unit vector along link `i` (the bracket of eq. 26).
    e: Vec<Vector3<f64>>,
    /// `t_i = ∂e_i/∂q̄_i = (-sin q̄_i cos q0, -sin q̄_i sin q0, cos q̄_i)`.
    t: Vec<Vector3<f64>>,
    /// The horizontal axis of joints 1..n, `ŷ' = (-sin q0, cos q0, 0)`.
    y: Vector3<f64>,
}

impl Config {
    fn new(arm: &VerticalArm, q: &[f64]) -> Self {
        let (s0, c0) = q[0].sin_cos();
        let n = arm.links.len();
        let mut qbar = Vec::with_capacity(n);
        let mut e = Vec::with_capacity(n);
        let mut t = Vec::with_capacity(n);
        let mut prev = std::f64::consts::FRAC_PI_2; // q̄_0 = π/2
        for qi in &q[1..] {
            let qb = prev - qi; // eq. 24: q̄_i = q̄_{i-1} - q_i
            let (sb, cb) = qb.sin_cos();
            qbar.push(qb);
            e.push(Vector3::new(cb * c0, cb * s0, sb));
            t.push(Vector3::new(-sb * c0, -sb * s0, cb));
            prev = qb;
        }
        Self { c0, s0, qbar, e, t, y: Vector3::new(-s0, c0, 0.0) }
    }

    /// `q̄̇_i = -Σ_{k=1..i} q̇_k` for all links.
    fn qbar_dot(&self, qd: &[f64]) -> Vec<f64> {
        let mut acc = 0.0;
        qd[1..]
            .iter()
            .map(|v| {
                acc -= v;
                acc
            })
            .collect()
    }

    /// `A_IB` of body `b` (0 = turret): `R_z(q0) R_y(σ_b)`, body z along the
    /// link (see the module doc on eq. 27). With `cos σ = sin q̄`,
    /// `sin σ = cos q̄`.
    fn rotation(&self, b: usize) -> Matrix3<f64> {
        let (c0, s0) = (self.c0, self.s0);
        if b == 0 {
            return Matrix3::new(c0, -s0, 0.0, s0, c0, 0.0, 0.0, 0.0, 1.0);
        }
        let (sb, cb) = self.qbar[b - 1].sin_cos();
        Matrix3::new(c0 * sb, -s0, c0 * cb, s0 * sb, c0, s0 * cb, -cb, 0.0, sb)
    }
}

/// Mass and inertial-frame inertia tensor (about the centre of mass) of every
/// body, turret first.
fn body_inertias(arm: &VerticalArm, cfg: &Config) -> Vec<(f64, Matrix3<f64>)> {
    let mut out = Vec::with_capacity(arm.links.len() + 1);
    let b = arm.base_inertia;
    let base = Matrix3::from_diagonal(&Vector3::new(b / 2.0, b / 2.0, b));
    let a0 = cfg.rotation(0);
    out.push((0.0, a0 * base * a0.transpose()));
    for (i, link) in arm.links.iter().enumerate() {
        let it = link.transverse_inertia();
        let body = Matrix3::from_diagonal(&Vector3::new(it, it, 0.0));
        let a = cfg.rotation(i + 1);
        out.push((link.mass, a * body * a.transpose()));
    }
    out
}

/// Centres of mass of all bodies in the inertial frame (eq. 26 with the
/// `cos q0` of ERRATA.md): turret at the origin, then
/// `r_Ci = Σ_{j<i} l_j e_j + d_i e_i`.
pub fn paper_com_positions(arm: &VerticalArm, q: &[f64]) -> Result<Vec<Vector3<f64>>, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    Ok(com_positions(arm, &cfg))
}

fn com_positions(arm: &VerticalArm, cfg: &Config) -> Vec<Vector3<f64>> {
    let mut out = Vec::with_capacity(arm.links.len() + 1);
    out.push(Vector3::zeros());
    let mut joint = Vector3::zeros(); // r_Ji = Σ_{j<i} l_j e_j
    for (i, link) in arm.links.iter().enumerate() {
        out.push(joint + link.com * cfg.e[i]);
        joint += link.length * cfg.e[i];
    }
    out
}

/// The tip (end of the last link), eq. (31): `Σ_{j=1..n} l_j e_j`.
pub fn paper_tip_position(arm: &VerticalArm, q: &[f64]) -> Result<Vector3<f64>, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    Ok(arm.links.iter().zip(&cfg.e).map(|(l, e)| l.length * e).sum())
}

/// Body orientations `A_IB` (body to inertial frame), turret first; link
/// frames have their z axis along the link (module doc, eq. 27).
pub fn paper_rotations(arm: &VerticalArm, q: &[f64]) -> Result<Vec<Matrix3<f64>>, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    Ok((0..=arm.links.len()).map(|b| cfg.rotation(b)).collect())
}

/// The Jacobian `J = ∂ż/∂q̇` of the stacked twists (eq. 28 for n links),
/// `6(n+1) x (n+1)`, rows `6b..6b+3` the centre-of-mass velocity of body `b`,
/// rows `6b+3..6b+6` its angular velocity.
///
/// Derivation. `∂e_j/∂q0 = ẑ × e_j` (q0 turns everything about z) and
/// `∂e_j/∂q̄_j = t_j`. By eq. (24) `∂q̄_j/∂q_k = -1` for `1 <= k <= j` and 0
/// otherwise, so by the chain rule `∂e_j/∂q_k = -t_j` for `1 <= k <= j`. Then
/// from `r_Ci = Σ_{j<i} l_j e_j + d_i e_i`:
///
/// - `∂r_Ci/∂q0 = ẑ × r_Ci`,
/// - `∂r_Ci/∂q_k = -(Σ_{j=k}^{i-1} l_j t_j + [k <= i] d_i t_i)` for `k >= 1`.
///
/// The angular velocity (eq. 27, sign as in the module doc) is
/// `ω_i = q̇0 ẑ - q̄̇_i ŷ' = q̇0 ẑ + Σ_{k<=i} q̇_k ŷ'`, so `∂ω_i/∂q̇0 = ẑ` and
/// `∂ω_i/∂q̇_k = ŷ'` for `1 <= k <= i`. The turret: `v_C0 = 0`, `ω_0 = q̇0 ẑ`.
pub fn paper_twist_jacobian(arm: &VerticalArm, q: &[f64]) -> Result<DMatrix<f64>, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    Ok(jacobian(arm, &cfg))
}

fn jacobian(arm: &VerticalArm, cfg: &Config) -> DMatrix<f64> {
    let n = arm.links.len();
    let r = com_positions(arm, cfg);
    let mut j = DMatrix::zeros(6 * (n + 1), n + 1);
    j[(5, 0)] = 1.0; // turret: ω_0 = q̇0 ẑ
    for (i, ri) in r.iter().enumerate().skip(1) {
        let row = 6 * i;
        let v0 = zx(ri);
        j.fixed_view_mut::<3, 1>(row, 0).copy_from(&v0);
        j[(row + 5, 0)] = 1.0;
        for k in 1..=n {
            // v: -(Σ_{j=k}^{i-1} l_j t_j + [k<=i] d_i t_i); links j at index j-1
            let mut v = Vector3::zeros();
            for jl in k..i {
                v -= arm.links[jl - 1].length * cfg.t[jl - 1];
            }
            if k <= i {
                v -= arm.links[i - 1].com * cfg.t[i - 1];
                j.fixed_view_mut::<3, 1>(row + 3, k).copy_from(&cfg.y);
            }
            j.fixed_view_mut::<3, 1>(row, k).copy_from(&v);
        }
    }
    j
}

/// The stacked twists `ż = J q̇` (eq. 25).
pub fn paper_twists(arm: &VerticalArm, q: &[f64], qd: &[f64]) -> Result<DVector<f64>, PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    let cfg = Config::new(arm, q);
    Ok(jacobian(arm, &cfg) * DVector::from_column_slice(qd))
}

/// The velocity-product part of the body accelerations, `(d/dt J) q̇`
/// (`z̈ = J q̈ + J̇ q̇`), stacked like [`paper_twists`].
///
/// Derivation (all at `q̈ = 0`, so `q̄̈ = 0`). With `ṫ_j = q̇0 ẑ × t_j - q̄̇_j e_j`
/// (`∂t_j/∂q̄_j = -e_j`) and `ė_j = q̇0 ẑ × e_j + q̄̇_j t_j`:
///
/// `ë_j = q̇0 ẑ × ė_j + q̄̇_j ṫ_j = q̇0² ẑ × (ẑ × e_j) + 2 q̇0 q̄̇_j ẑ × t_j - q̄̇_j² e_j`,
///
/// and the centre of mass accelerates by `Σ_{j<i} l_j ë_j + d_i ë_i`. The
/// angular velocity `ω_i = q̇0 ẑ - q̄̇_i ŷ'` changes through `ŷ'` only:
/// `dŷ'/dt = q̇0 (-cos q0, -sin q0, 0)`, so `ω̇_i = q̇0 q̄̇_i (cos q0, sin q0, 0)`.
/// The turret: zero.
pub fn paper_twist_velocity_product(arm: &VerticalArm, q: &[f64], qd: &[f64]) -> Result<DVector<f64>, PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    let cfg = Config::new(arm, q);
    Ok(velocity_product(arm, &cfg, qd))
}

fn velocity_product(arm: &VerticalArm, cfg: &Config, qd: &[f64]) -> DVector<f64> {
    let n = arm.links.len();
    let qbd = cfg.qbar_dot(qd);
    let w0 = qd[0];
    let ebb = |j: usize| -> Vector3<f64> {
        let e = &cfg.e[j];
        let zze = Vector3::new(-e.x, -e.y, 0.0); // ẑ × (ẑ × e)
        w0 * w0 * zze + 2.0 * w0 * qbd[j] * zx(&cfg.t[j]) - qbd[j] * qbd[j] * e
    };
    let mut out = DVector::zeros(6 * (n + 1));
    let mut joint_acc = Vector3::zeros(); // Σ_{j<i} l_j ë_j
    for i in 1..=n {
        let link = &arm.links[i - 1];
        let eb = ebb(i - 1);
        let a = joint_acc + link.com * eb;
        let alpha = w0 * qbd[i - 1] * Vector3::new(cfg.c0, cfg.s0, 0.0);
        out.fixed_rows_mut::<3>(6 * i).copy_from(&a);
        out.fixed_rows_mut::<3>(6 * i + 3).copy_from(&alpha);
        joint_acc += link.length * eb;
    }
    out
}

/// The body mass matrix `M = diag(M_0, ..., M_n)` (eqs. 3, 38) with the
/// centres of mass as reference points: `M_b = diag(m_b E, Θ_b)`,
/// `Θ_b = A_IB Θ_body A_IBᵀ`.
pub fn paper_body_mass_matrix(arm: &VerticalArm, q: &[f64]) -> Result<DMatrix<f64>, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    Ok(body_mass_matrix(arm, &cfg))
}

fn body_mass_matrix(arm: &VerticalArm, cfg: &Config) -> DMatrix<f64> {
    let nb = arm.links.len() + 1;
    let mut m = DMatrix::zeros(6 * nb, 6 * nb);
    for (b, (mass, theta)) in body_inertias(arm, cfg).into_iter().enumerate() {
        m.fixed_view_mut::<3, 3>(6 * b, 6 * b).copy_from(&(Matrix3::identity() * mass));
        m.fixed_view_mut::<3, 3>(6 * b + 3, 6 * b + 3).copy_from(&theta);
    }
    m
}

/// The rate `Ṁ` of the body mass matrix (eq. 38 with the centres of mass as
/// reference points): only `Θ̇_b = ω̃_b Θ_b - Θ_b ω̃_b` is nonzero.
pub fn paper_body_mass_matrix_rate(arm: &VerticalArm, q: &[f64], qd: &[f64]) -> Result<DMatrix<f64>, PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    let cfg = Config::new(arm, q);
    let zd = jacobian(arm, &cfg) * DVector::from_column_slice(qd);
    Ok(body_mass_matrix_rate(arm, &cfg, &zd))
}

fn body_mass_matrix_rate(arm: &VerticalArm, cfg: &Config, zd: &DVector<f64>) -> DMatrix<f64> {
    let nb = arm.links.len() + 1;
    let mut md = DMatrix::zeros(6 * nb, 6 * nb);
    for (b, (_, theta)) in body_inertias(arm, cfg).into_iter().enumerate() {
        let w = tilde(&zd.fixed_rows::<3>(6 * b + 3).into_owned());
        md.fixed_view_mut::<3, 3>(6 * b + 3, 6 * b + 3).copy_from(&(w * theta - theta * w));
    }
    md
}

/// The joint-space mass matrix `M_q = Jᵀ M J` (eq. 9).
pub fn paper_mass_matrix(arm: &VerticalArm, q: &[f64]) -> Result<DMatrix<f64>, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    Ok(mass_matrix(arm, &cfg))
}

fn mass_matrix(arm: &VerticalArm, cfg: &Config) -> DMatrix<f64> {
    let j = jacobian(arm, cfg);
    let m = body_mass_matrix(arm, cfg);
    let mq = j.transpose() * m * &j;
    // exact symmetry (the product is symmetric up to rounding)
    (&mq + mq.transpose()) * 0.5
}

/// The velocity products of eq. (9), `h(q, q̇) = Jᵀ (M J̇ q̇ + Ṁ ż)`; `Ṁ ż`
/// holds the gyroscopic torques `ω × Θ ω`. (Called `C(q, q̇) q̇` elsewhere.)
pub fn paper_bias(arm: &VerticalArm, q: &[f64], qd: &[f64]) -> Result<DVector<f64>, PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    let cfg = Config::new(arm, q);
    Ok(bias(arm, &cfg, qd))
}

fn bias(arm: &VerticalArm, cfg: &Config, qd: &[f64]) -> DVector<f64> {
    let j = jacobian(arm, cfg);
    let zd = &j * DVector::from_column_slice(qd);
    let m = body_mass_matrix(arm, cfg);
    let md = body_mass_matrix_rate(arm, cfg, &zd);
    j.transpose() * (m * velocity_product(arm, cfg, qd) + md * zd)
}

/// The applied forces of eq. (39), `f^e_b = (m_b g, 0)`, stacked; `g` is the
/// problem format's default gravity (`-9.81` m/s² along z), the gravity of
/// [`VerticalArm::chain`].
pub fn paper_applied_forces(arm: &VerticalArm) -> DVector<f64> {
    let nb = arm.links.len() + 1;
    let g = Vector3::from(DEFAULT_GRAVITY);
    let mut f = DVector::zeros(6 * nb);
    for (i, link) in arm.links.iter().enumerate() {
        f.fixed_rows_mut::<3>(6 * (i + 1)).copy_from(&(link.mass * g));
    }
    f
}

/// Gravity torques `g(q) = -Jᵀ f^e` (eqs. 9, 39).
pub fn paper_gravity(arm: &VerticalArm, q: &[f64]) -> Result<DVector<f64>, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    Ok(gravity(arm, &cfg))
}

fn gravity(arm: &VerticalArm, cfg: &Config) -> DVector<f64> {
    -(jacobian(arm, cfg).transpose() * paper_applied_forces(arm))
}

/// The drive wrenches `f^a` of eq. (39) for joint torques `tau`, stacked:
/// each drive turns its child forward and its parent back, so the turret gets
/// `τ_0 ẑ - τ_1 ŷ'` and link `i` the torque `(τ_i - τ_{i+1}) ŷ'`
/// (`τ_{n+1} = 0`; sign as in the module doc), no forces. `Jᵀ f^a = τ`.
/// The printed `f_0^a = (0, 0, 0, 0, 0, T_0)` omits the turret's `-τ_1 ŷ'`;
/// `Jᵀ` does not see it (the turret turns about `ẑ` only), but the joint
/// reactions of [`paper_joint_reactions`] do.
pub fn paper_drive_wrenches(arm: &VerticalArm, q: &[f64], tau: &[f64]) -> Result<DVector<f64>, PaperError> {
    check(arm, "q", q)?;
    check(arm, "tau", tau)?;
    let cfg = Config::new(arm, q);
    let n = arm.links.len();
    let mut f = DVector::zeros(6 * (n + 1));
    f[5] = tau[0];
    if n > 0 {
        f.fixed_rows_mut::<3>(3).axpy(-tau[1], &cfg.y, 1.0);
    }
    for i in 1..=n {
        let next = if i < n { tau[i + 1] } else { 0.0 };
        f.fixed_rows_mut::<3>(6 * i + 3).copy_from(&((tau[i] - next) * cfg.y));
    }
    Ok(f)
}

/// Inverse dynamics by eq. (9): `τ = M_q q̈ + h(q, q̇) + g(q)`.
pub fn paper_inverse_dynamics(
    arm: &VerticalArm,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<DVector<f64>, PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    check(arm, "qdd", qdd)?;
    let cfg = Config::new(arm, q);
    Ok(mass_matrix(arm, &cfg) * DVector::from_column_slice(qdd) + bias(arm, &cfg, qd) + gravity(arm, &cfg))
}

/// The paper's `(A, B, C)` of eq. (11), in this order.
pub type PathCoefficients = (DVector<f64>, DVector<f64>, DVector<f64>);

/// The paper's path coefficients of eq. (11) at one point of a joint path
/// with derivatives `dq = q'`, `ddq = q''`: `(A, B, C)` with `A = M_q q'/2`,
/// `B = M_q q'' + h(q, q')`, `C = g(q)`, so that
/// `A (ṡ²)' + B ṡ² + C = τ`. The crate's `a` is `2 A` (ERRATA.md).
pub fn paper_path_coefficients(
    arm: &VerticalArm,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
) -> Result<PathCoefficients, PaperError> {
    check(arm, "q", q)?;
    check(arm, "dq", dq)?;
    check(arm, "ddq", ddq)?;
    let cfg = Config::new(arm, q);
    let mq = mass_matrix(arm, &cfg);
    let a = &mq * DVector::from_column_slice(dq) * 0.5;
    let b = &mq * DVector::from_column_slice(ddq) + bias(arm, &cfg, dq);
    Ok((a, b, gravity(arm, &cfg)))
}

/// Height of the tip, eq. (37): `z_tip = Σ_j l_j sin q̄_j`.
pub fn paper_tip_height(arm: &VerticalArm, q: &[f64]) -> Result<f64, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    Ok(arm.links.iter().zip(&cfg.qbar).map(|(l, qb)| l.length * qb.sin()).sum())
}

/// The tip-height constraint of eq. (37) in joint space: the column
/// `W = ∂z_tip/∂q` and `ŵ = q̇ᵀ (∂²z_tip/∂q²) q̇`.
///
/// Derivation. `z_tip = Σ_j l_j sin q̄_j`; with `∂q̄_j/∂q_k = -1` for
/// `1 <= k <= j` (eq. 24): `W_0 = 0`, `W_k = -Σ_{j>=k} l_j cos q̄_j`. (The
/// printed `W_ps` of eq. (37) is the same gradient in `q̄`.) Differentiating
/// `ż_tip = Σ_j l_j cos q̄_j q̄̇_j` once more at `q̈ = 0` (so `q̄̈ = 0`):
/// `ŵ = -Σ_j l_j sin q̄_j q̄̇_j²`, `q̄̇_j = -Σ_{k<=j} q̇_k`, as eq. (37) prints it.
pub fn paper_tip_constraint(arm: &VerticalArm, q: &[f64], qd: &[f64]) -> Result<(DVector<f64>, f64), PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    let cfg = Config::new(arm, q);
    Ok(tip_constraint(arm, &cfg, qd))
}

fn tip_constraint(arm: &VerticalArm, cfg: &Config, qd: &[f64]) -> (DVector<f64>, f64) {
    let n = arm.links.len();
    let mut w = DVector::zeros(n + 1);
    let mut acc = 0.0;
    for k in (1..=n).rev() {
        acc -= arm.links[k - 1].length * cfg.qbar[k - 1].cos();
        w[k] = acc;
    }
    let qbd = cfg.qbar_dot(qd);
    let what = -arm.links.iter().zip(&cfg.qbar).zip(&qbd).map(|((l, qb), v)| l.length * qb.sin() * v * v).sum::<f64>();
    (w, what)
}

fn check_constraint_rank(arm: &VerticalArm, w: &DVector<f64>) -> Result<(), PaperError> {
    let reach: f64 = arm.links.iter().map(|l| l.length.abs()).sum();
    if w.norm() <= CONSTRAINT_DEGENERATE_REL * reach {
        return Err(PaperError::Singular("the tip height is stationary in every joint (arm straight up or down)"));
    }
    Ok(())
}

/// Joint accelerations and the Lagrange multiplier of the tip-height
/// constraint (eqs. 5-6, 37) under the joint torques `tau`: solves
/// `[M_q W; Wᵀ 0] (q̈; λ) = (τ - h - g; -ŵ)` by LU. The constraint torque on
/// the joints is `f^c = -W λ`.
pub fn paper_constraint_multiplier(
    arm: &VerticalArm,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<(DVector<f64>, f64), PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    check(arm, "tau", tau)?;
    let cfg = Config::new(arm, q);
    let nq = arm.links.len() + 1;
    let (w, what) = tip_constraint(arm, &cfg, qd);
    check_constraint_rank(arm, &w)?;
    let mut k = DMatrix::zeros(nq + 1, nq + 1);
    k.view_mut((0, 0), (nq, nq)).copy_from(&mass_matrix(arm, &cfg));
    k.view_mut((0, nq), (nq, 1)).copy_from(&w);
    k.view_mut((nq, 0), (1, nq)).copy_from(&w.transpose());
    let mut rhs = DVector::zeros(nq + 1);
    let f = DVector::from_column_slice(tau) - bias(arm, &cfg, qd) - gravity(arm, &cfg);
    rhs.rows_mut(0, nq).copy_from(&f);
    rhs[nq] = -what;
    let sol = k.lu().solve(&rhs).ok_or(PaperError::Singular("KKT matrix of the tip-height constraint"))?;
    if sol.iter().any(|x| !x.is_finite()) {
        return Err(PaperError::Singular("KKT matrix of the tip-height constraint"));
    }
    Ok((sol.rows(0, nq).into_owned(), sol[nq]))
}

/// Eq. (12) in joint space for the tip-height constraint along a path that
/// keeps it (`dq = q'`, `ddq = q''`): `(β, γ)` with
/// `β = W S⁻¹ [Wᵀ M_q⁻¹ h(q, q') - ŵ(q, q')]`, `γ = W S⁻¹ Wᵀ M_q⁻¹ g`,
/// `S = Wᵀ M_q⁻¹ W`, so that the constraint torque is
/// `f^c = -W λ = β ṡ² + γ` when the drives supply `(I - P) τ_needed`
/// (module doc). `ddq` only serves to check that the path stays on the
/// constraint (`Wᵀ q'' = -ŵ(q, q')`); the residuals must be below
/// [`PATH_ON_CONSTRAINT_REL`].
pub fn paper_constraint_coefficients(
    arm: &VerticalArm,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
) -> Result<(DVector<f64>, DVector<f64>), PaperError> {
    check(arm, "q", q)?;
    check(arm, "dq", dq)?;
    check(arm, "ddq", ddq)?;
    let cfg = Config::new(arm, q);
    let (w, what) = tip_constraint(arm, &cfg, dq);
    check_constraint_rank(arm, &w)?;
    let dqv = DVector::from_column_slice(dq);
    let ddqv = DVector::from_column_slice(ddq);
    let r1 = w.dot(&dqv).abs() / (w.norm() * dqv.norm()).max(f64::MIN_POSITIVE);
    if r1 > PATH_ON_CONSTRAINT_REL {
        return Err(PaperError::PathOffConstraint { what: "W^T q'", residual: r1 });
    }
    let r2 = (w.dot(&ddqv) + what).abs() / (w.norm() * ddqv.norm() + what.abs()).max(f64::MIN_POSITIVE);
    if r2 > PATH_ON_CONSTRAINT_REL {
        return Err(PaperError::PathOffConstraint { what: "W^T q'' + w(q')", residual: r2 });
    }
    let chol = mass_matrix(arm, &cfg).cholesky().ok_or(PaperError::Singular("mass matrix M_q"))?;
    let minv_w = chol.solve(&w); // M_q⁻¹ W; Wᵀ M_q⁻¹ x = (M_q⁻¹ W)ᵀ x
    let s = w.dot(&minv_w);
    if s.is_nan() || s <= 0.0 {
        return Err(PaperError::Singular("W^T M_q^-1 W"));
    }
    let h = bias(arm, &cfg, dq);
    let g = gravity(arm, &cfg);
    let beta = &w * ((minv_w.dot(&h) - what) / s);
    let gamma = &w * (minv_w.dot(&g) / s);
    Ok((beta, gamma))
}

/// The projector `P = W S⁻¹ Wᵀ M_q⁻¹` of the tip-height constraint
/// (`S = Wᵀ M_q⁻¹ W`): `P τ` is the part of a joint torque the constraint can
/// carry, `(I - P) τ` the part the drives must supply.
pub fn paper_constraint_projector(arm: &VerticalArm, q: &[f64]) -> Result<DMatrix<f64>, PaperError> {
    check(arm, "q", q)?;
    let cfg = Config::new(arm, q);
    let nq = arm.links.len() + 1;
    let (w, _) = tip_constraint(arm, &cfg, &vec![0.0; nq]);
    check_constraint_rank(arm, &w)?;
    let chol = mass_matrix(arm, &cfg).cholesky().ok_or(PaperError::Singular("mass matrix M_q"))?;
    let minv_w = chol.solve(&w);
    let s = w.dot(&minv_w);
    if s.is_nan() || s <= 0.0 {
        return Err(PaperError::Singular("W^T M_q^-1 W"));
    }
    Ok(&w * minv_w.transpose() / s)
}

/// Number of scalar constraints of one revolute joint: the joint point is
/// shared (3) and the relative angular velocity lies along the axis (2).
pub const CONSTRAINTS_PER_JOINT: usize = 5;

/// What joint `j` transmits from its parent (the ground for joint 0) to its
/// child body `j`, inertial frame: the constraint force acting at the joint
/// point and the constraint torque (a couple, perpendicular to the joint
/// axis). The drive torque `τ_j` along the axis comes on top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointReaction {
    /// Constraint force on the child at the joint point, N.
    pub force: Vector3<f64>,
    /// Constraint torque on the child, N m, perpendicular to the axis.
    pub torque: Vector3<f64>,
}

/// The bodies moving freely in `z` space, held together by all joint
/// constraints (eqs. 5-7; the paper's eq. 32 keeps only the distances, we
/// keep every constraint of a revolute joint): the result of the KKT solve of
/// eq. (6).
#[derive(Clone, Debug, PartialEq)]
pub struct JointReactions {
    /// Body accelerations `z̈ = (a_C0, α_0, ..., a_Cn, α_n)`.
    pub zdd: DVector<f64>,
    /// The multipliers, [`CONSTRAINTS_PER_JOINT`] per joint, joint 0 first
    /// (3 for the joint point, 2 for the axis); `f^c = -W λ`.
    pub lambda: DVector<f64>,
    /// Per joint, the force and torque it transmits to its child.
    pub joints: Vec<JointReaction>,
}

/// The constraint Jacobian `W` (`6(n+1) x 5(n+1)`) of all joints in body
/// space and `ŵ` (length `5(n+1)`), so that `Φ̇ = Wᵀ ż = 0` and
/// `Φ̈ = Wᵀ z̈ + ŵ = 0` (eq. 5; no explicit time dependence, `w̄ = 0`).
///
/// Joint `j` joins body `p = j - 1` (none: the ground, for `j = 0`) and body
/// `j` at the joint point `r_Jj` (`r_J0 = r_J1 = 0`,
/// `r_Jj = Σ_{k<j} l_k e_k`). With `ρ_b = r_Jj - r_Cb`, fixed in body `b`:
///
/// - point (3 rows, child minus parent): `Φ̇ = v_Cj + ω_j × ρ_j - v_Cp - ω_p × ρ_p`,
///   so `W` holds `E`, `ρ̃_j` in the child's rows and `-E`, `-ρ̃_p` in the
///   parent's (`ω × ρ = -ρ̃ ω`); differentiating with `ρ̇_b = ω_b × ρ_b`,
///   `ŵ = ω_j × (ω_j × ρ_j) - ω_p × (ω_p × ρ_p)`;
/// - axis (2 rows): `Φ̇ = u_k · (ω_j - ω_p)` for two unit vectors `u_k`
///   perpendicular to the axis and fixed in the parent (joint 0: `x̂`, `ŷ`;
///   joint 1: `(cos q0, sin q0, 0)`, `ẑ` of the turret; joint `j >= 2`:
///   `e_{j-1}`, `t_{j-1}` of link `j - 1`); with `u̇_k = ω_p × u_k`,
///   `ŵ = (ω_p × u_k) · (ω_j - ω_p)`.
///
/// `Wᵀ J = 0` (eq. 8): every joint motion satisfies the constraints.
pub fn paper_joint_constraints(
    arm: &VerticalArm,
    q: &[f64],
    qd: &[f64],
) -> Result<(DMatrix<f64>, DVector<f64>), PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    let cfg = Config::new(arm, q);
    let zd = jacobian(arm, &cfg) * DVector::from_column_slice(qd);
    Ok(joint_constraints(arm, &cfg, &zd))
}

fn joint_constraints(arm: &VerticalArm, cfg: &Config, zd: &DVector<f64>) -> (DMatrix<f64>, DVector<f64>) {
    let n = arm.links.len();
    let nc = CONSTRAINTS_PER_JOINT;
    let r = com_positions(arm, cfg);
    let omega = |b: usize| -> Vector3<f64> { zd.fixed_rows::<3>(6 * b + 3).into_owned() };
    let mut w = DMatrix::zeros(6 * (n + 1), nc * (n + 1));
    let mut what = DVector::zeros(nc * (n + 1));
    let mut joint = Vector3::zeros(); // r_Jj
    for jn in 0..=n {
        if jn >= 2 {
            joint += arm.links[jn - 2].length * cfg.e[jn - 2];
        }
        let col = nc * jn;
        let rho_c = joint - r[jn];
        let wc = omega(jn);
        w.fixed_view_mut::<3, 3>(6 * jn, col).copy_from(&Matrix3::identity());
        w.fixed_view_mut::<3, 3>(6 * jn + 3, col).copy_from(&tilde(&rho_c));
        let mut wh = wc.cross(&wc.cross(&rho_c));
        let (wp, u) = if jn == 0 {
            (Vector3::zeros(), [Vector3::x(), Vector3::y()])
        } else {
            let p = jn - 1;
            let rho_p = joint - r[p];
            let wp = omega(p);
            w.fixed_view_mut::<3, 3>(6 * p, col).copy_from(&(-Matrix3::identity()));
            w.fixed_view_mut::<3, 3>(6 * p + 3, col).copy_from(&(-tilde(&rho_p)));
            wh -= wp.cross(&wp.cross(&rho_p));
            let u = if jn == 1 {
                [Vector3::new(cfg.c0, cfg.s0, 0.0), Vector3::z()]
            } else {
                [cfg.e[jn - 2], cfg.t[jn - 2]]
            };
            for (k, uk) in u.iter().enumerate() {
                w.fixed_view_mut::<3, 1>(6 * p + 3, col + 3 + k).copy_from(&(-uk));
            }
            (wp, u)
        };
        what.fixed_rows_mut::<3>(col).copy_from(&wh);
        for (k, uk) in u.iter().enumerate() {
            w.fixed_view_mut::<3, 1>(6 * jn + 3, col + 3 + k).copy_from(uk);
            what[col + 3 + k] = wp.cross(uk).dot(&(wc - wp));
        }
    }
    (w, what)
}

/// Joint reaction forces by the paper's route (eqs. 5-7): all bodies free in
/// `z` space, all joint constraints kept, drive wrenches `f^a` of eq. (39)
/// from `tau`, gravity `f^e`; solves eq. (6),
/// `[M W; Wᵀ 0] (z̈; λ) = (f^e + f^a - Ṁ ż; -ŵ)`, by LU. (`M` itself is
/// singular, the turret has no mass and the links no axial inertia, so
/// eq. (7) with `M⁻¹` does not apply; the KKT matrix is regular because
/// `M_q = Jᵀ M J` is.) From `f^c = -W λ`: joint `j` gives its child the
/// force `-λ_{5j..5j+3}` and the torque `-(λ_{5j+3} u_1 + λ_{5j+4} u_2)`.
pub fn paper_joint_reactions(
    arm: &VerticalArm,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<JointReactions, PaperError> {
    check(arm, "q", q)?;
    check(arm, "qd", qd)?;
    check(arm, "tau", tau)?;
    let cfg = Config::new(arm, q);
    let n = arm.links.len();
    let nz = 6 * (n + 1);
    let nl = CONSTRAINTS_PER_JOINT * (n + 1);
    let zd = jacobian(arm, &cfg) * DVector::from_column_slice(qd);
    let (w, what) = joint_constraints(arm, &cfg, &zd);
    let mut k = DMatrix::zeros(nz + nl, nz + nl);
    k.view_mut((0, 0), (nz, nz)).copy_from(&body_mass_matrix(arm, &cfg));
    k.view_mut((0, nz), (nz, nl)).copy_from(&w);
    k.view_mut((nz, 0), (nl, nz)).copy_from(&w.transpose());
    let fa = paper_drive_wrenches(arm, q, tau)?;
    let mut rhs = DVector::zeros(nz + nl);
    rhs.rows_mut(0, nz).copy_from(&(paper_applied_forces(arm) + fa - body_mass_matrix_rate(arm, &cfg, &zd) * &zd));
    rhs.rows_mut(nz, nl).copy_from(&(-what));
    let sol = k.lu().solve(&rhs).ok_or(PaperError::Singular("KKT matrix of the joint constraints"))?;
    if sol.iter().any(|x| !x.is_finite()) {
        return Err(PaperError::Singular("KKT matrix of the joint constraints"));
    }
    let lambda = sol.rows(nz, nl).into_owned();
    let com = com_positions(arm, &cfg);
    let mut joints = Vec::with_capacity(n + 1);
    let mut joint = Vector3::zeros(); // r_Jj
    for (j, com_j) in com.iter().enumerate() {
        if j >= 2 {
            joint += arm.links[j - 2].length * cfg.e[j - 2];
        }
        let c = CONSTRAINTS_PER_JOINT * j;
        let fc = -(w.columns(c, CONSTRAINTS_PER_JOINT) * lambda.rows(c, CONSTRAINTS_PER_JOINT));
        // the child's rows of -W λ_j: the force, and its torque about C_j,
        // which is ρ_j × F plus the couple N
        let force: Vector3<f64> = fc.fixed_rows::<3>(6 * j).into_owned();
        let torque_c: Vector3<f64> = fc.fixed_rows::<3>(6 * j + 3).into_owned();
        let rho = joint - com_j;
        joints.push(JointReaction { force, torque: torque_c - rho.cross(&force) });
    }
    Ok(JointReactions { zdd: sol.rows(0, nz).into_owned(), lambda, joints })
}

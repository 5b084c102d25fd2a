//! Sag-aware sensitivity and stiffness of the platform equilibrium (derivation:
//! `docs/derivations/cable_fk.md` §5).
//!
//! At an equilibrium `r(x, L0) = W(x, L0) + w_g(x) = 0` (W the net cable wrench of
//! [`super::fk::wrench_at`], `w_g` the platform weight, x = `[p; φ]` with
//! `R ← exp([δφ]×) R`), implicit differentiation gives
//!
//! `A dx = B dL0 + B_b δb + B_a δa`, `A = −∂r/∂x` (6 × 6), `B = ∂W/∂L0` (6 × m),
//!
//! with `B_b`, `B_a` the derivatives with respect to the platform anchors (platform frame)
//! and base anchors (world frame). Each cable's end force depends on its own L0 only: at a
//! fixed end point the end-point equations `(s, h) = F(H, V, L0)` give
//! `[dH; dV] = −G ∂F/∂L0 dL0`, `G = (∂F/∂(H, V))⁻¹` (the third column of
//! [`elastic_jacobian`]); `f = −H e + V ẑ`. Straight linear-elastic bars:
//! `∂f/∂L0 = (EA |l|/L0²) u`. Rigid straight cables ([`SensModel::Rigid`]): the
//! straight-cable FK Jacobian `J⁻¹` (pseudo-inverse for m > 6) and `−J⁻¹ D` for the
//! anchors (the accuracy module's `J_p`).
//!
//! Metrics: the eigenvalues of `sym(A)`, the Hessian of the potential energy in
//! exponential coordinates (positive definite ⇔ a stable equilibrium; mixed units N/m,
//! N, N·m/rad), and `σ_min` of `B̂`, the 6 × m matrix of the columns
//! `[d_i; (R b_i) × d_i]`, `d_i = (∂f_i/∂L0_i)/|∂f_i/∂L0_i|` (the unit direction in which
//! paying out cable i changes its force; `Jᵀ` for straight cables, so σ_min(B̂) is the
//! straight `sigma_min` in the light-cable limit).

use super::catenary::{elastic_catenary_solve, elastic_jacobian, state_of, CableState};
use super::fk::euler_rate_matrix;
use super::kinematics::CableData;
use super::model::CableModel;
use super::statics::{solve_pose, CableKind, StaticsOptions};
use crate::batch::{self, rows_of, Done, Exec, Fixed, Flat, Index, RowInput, Threads};
use crate::geometry::rotation_zyx;
use crate::status::Status;
use crate::{Error, Result};
use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};

/// Cable model of the sensitivity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensModel {
    /// Rigid (inextensible, massless) straight cables: the straight FK Jacobian.
    Rigid,
    /// Straight linear-elastic bars `t = EA (|l|/L0 − 1)` (needs EA).
    Bars,
    /// Inextensible catenaries.
    Catenary,
    /// Elastic catenaries (needs EA).
    Elastic,
}

impl SensModel {
    /// Parse `"rigid" | "straight" (bars) | "catenary" | "elastic"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "rigid" => Ok(SensModel::Rigid),
            "straight" => Ok(SensModel::Bars),
            "catenary" => Ok(SensModel::Catenary),
            "elastic" => Ok(SensModel::Elastic),
            other => Err(Error::Invalid(format!(
                "model must be 'rigid', 'straight', 'catenary' or 'elastic', got {other:?}"
            ))),
        }
    }
    #[cfg(test)]
    fn wrench_kind(self) -> super::fk::FkModel {
        use super::fk::FkModel;
        match self {
            SensModel::Catenary => FkModel::Catenary,
            SensModel::Elastic => FkModel::Elastic,
            _ => FkModel::Straight,
        }
    }
}

/// Check that `kind` can be evaluated for this robot (EA for bars / elastic; m = 6 when
/// the unstretched lengths are to be computed from the statics).
pub fn check_sens_model(model: &CableModel, kind: SensModel, given_l0: bool) -> Result<()> {
    if matches!(kind, SensModel::Bars | SensModel::Elastic) && model.ea.is_none() {
        return Err(Error::Invalid(format!(
            "model='{}' needs the cable stiffness EA; the robot is inextensible",
            if kind == SensModel::Bars { "straight" } else { "elastic" }
        )));
    }
    if !given_l0 && kind != SensModel::Rigid && model.n_cables() != 6 {
        return Err(Error::Invalid(format!(
            "the unstretched lengths that hold the platform at a pose are unique only for 6 cables (this robot has {}): \
             give them explicitly",
            model.n_cables()
        )));
    }
    Ok(())
}

/// Force of one cable on the platform, its derivative with respect to the platform anchor
/// position `D = ∂f/∂P` and with respect to the unstretched length `∂f/∂L0`.
#[derive(Debug, Clone, Copy)]
struct CableTerms {
    f: Vector3<f64>,
    d: Matrix3<f64>,
    dl0: Vector3<f64>,
    state: CableState,
}

/// The terms of cable `i` with cable vector `l` (sag models and bars). `known`: the cable's
/// (H, V) when already solved (the statics at this pose), else the cable is solved here.
fn cable_terms(model: &CableModel, kind: SensModel, i: usize, l0: f64, l: &Vector3<f64>, known: Option<(f64, f64)>) -> std::result::Result<CableTerms, Status> {
    let q = model.cable_mass[i] * model.g;
    let ea = match kind {
        SensModel::Catenary => f64::INFINITY,
        _ => model.ea.as_ref().and_then(|e| e.get(i).copied()).unwrap_or(f64::INFINITY),
    };
    let c = l.norm();
    let zero = CableTerms { f: Vector3::zeros(), d: Matrix3::zeros(), dl0: Vector3::zeros(), state: CableState::Slack };
    if kind == SensModel::Bars {
        if !(c > 0.0 && c.is_finite()) {
            return Err(Status::Singular);
        }
        if !ea.is_finite() {
            return Err(Status::InvalidInput);
        }
        let u = l / c;
        let t = ea * (c / l0 - 1.0);
        if !(t > 0.0) {
            return Ok(zero);
        }
        let uu = u * u.transpose();
        return Ok(CableTerms {
            f: -t * u,
            d: -(ea / l0) * uu - (t / c) * (Matrix3::identity() - uu),
            dl0: (ea * c / (l0 * l0)) * u,
            state: CableState::Ok,
        });
    }
    let s = l.x.hypot(l.y);
    if !(s > 1e-12 * c) || !c.is_finite() {
        return Err(Status::Singular);
    }
    let (hh, vv) = match known {
        Some((h, v)) if h > 0.0 && h.is_finite() && v.is_finite() => (h, v),
        _ => {
            let ec = elastic_catenary_solve(s, l.z, l0, q, ea, 1e-15, 200);
            match ec.status {
                Status::Ok | Status::Slack => {}
                Status::Unreachable => return Err(Status::Unreachable),
                Status::InvalidInput => return Err(Status::InvalidInput),
                _ => {
                    if !(ec.big_h.is_finite() && ec.v.is_finite() && ec.residual <= 1e-10 * l0.max(c)) {
                        return Err(Status::NotConverged);
                    }
                }
            }
            (ec.big_h, ec.v)
        }
    };
    if hh == 0.0 && vv == 0.0 {
        return Ok(zero);
    }
    let z = Vector3::z();
    let e = Vector3::new(l.x / s, l.y / s, 0.0);
    let nrm = Vector3::new(-e.y, e.x, 0.0);
    let j = elastic_jacobian(hh, vv, l0, q, ea);
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    if !(det.is_finite() && det != 0.0) {
        return Err(Status::Singular);
    }
    let (g00, g01, g10, g11) = (j[1][1] / det, -j[0][1] / det, -j[1][0] / det, j[0][0] / det);
    let d = -e * (g00 * e + g01 * z).transpose() - (hh / s) * nrm * nrm.transpose() + z * (g10 * e + g11 * z).transpose();
    // [dH; dV]/dL0 = −G [∂s/∂L0; ∂h/∂L0]
    let dh = -(g00 * j[0][2] + g01 * j[1][2]);
    let dv = -(g10 * j[0][2] + g11 * j[1][2]);
    Ok(CableTerms { f: -hh * e + vv * z, d, dl0: -dh * e + dv * z, state: state_of(hh, vv) })
}

#[inline]
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Sensitivity and stiffness of one equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// `A = −∂(W + w_g)/∂[p; φ]` (NaN for rigid cables).
    pub a: Matrix6<f64>,
    /// `B = ∂W/∂L0` (6 × m; rigid cables: `Jᵀ`).
    pub b: DMatrix<f64>,
    /// `∂[p; φ]/∂L0 = A⁻¹ B` (6 × m).
    pub twist: DMatrix<f64>,
    /// `∂[p; φ]/∂(δb, δa)` (6 × 6m: platform anchors (platform frame) then base anchors,
    /// three coordinates per cable).
    pub anchors: DMatrix<f64>,
    /// Max-norm of `W + w_g` [N, N m] (0 for rigid cables).
    pub residual: f64,
    /// Per-cable state.
    pub state: Vec<CableState>,
}

/// `B̂` column norms: `[d_i; (R b_i) × d_i]`, `d_i` the unit direction of `∂f_i/∂L0`.
fn structure_columns(b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = b.clone();
    for i in 0..b.ncols() {
        let n = (b[(0, i)].powi(2) + b[(1, i)].powi(2) + b[(2, i)].powi(2)).sqrt();
        let k = if n > 0.0 && n.is_finite() { 1.0 / n } else { 0.0 };
        for r in 0..6 {
            out[(r, i)] = b[(r, i)] * k;
        }
    }
    out
}

/// Smallest singular value of the sag-aware structure matrix `B̂` (see the module docs).
pub fn sag_sigma_min(s: &Sensitivity) -> f64 {
    let bh = structure_columns(&s.b);
    match bh.try_svd(false, false, f64::EPSILON, crate::small::SVD_MAX_ITER) {
        Some(d) => d.singular_values.iter().copied().fold(f64::INFINITY, f64::min),
        None => f64::NAN,
    }
}

/// Ascending eigenvalues of `sym(A)` (NaN for rigid cables).
pub fn stiffness_eigenvalues(s: &Sensitivity) -> [f64; 6] {
    if s.a.iter().any(|v| !v.is_finite()) {
        return [f64::NAN; 6];
    }
    let sym = (s.a + s.a.transpose()) * 0.5;
    match sym.try_symmetric_eigen(f64::EPSILON, 1000) {
        Some(e) => {
            let mut v: [f64; 6] = std::array::from_fn(|k| e.eigenvalues[k]);
            v.sort_by(|x, y| x.total_cmp(y));
            v
        }
        None => [f64::NAN; 6],
    }
}

/// Sensitivity of the equilibrium at `pose` with unstretched lengths `l0` (ignored for
/// rigid cables). `Err(status)` when a cable cannot be evaluated; `twist`/`anchors` are
/// NaN (and the result still returned) when `A` (or J) is singular.
pub fn sensitivity(model: &CableModel, kind: SensModel, pose: &[f64; 6], l0: &[f64]) -> std::result::Result<Sensitivity, Status> {
    sensitivity_hv(model, kind, pose, l0, None)
}

/// [`sensitivity`] with the cables' (H, V) known (`hv` = [H (m), V (m)], e.g. from the
/// statics that produced `l0`).
fn sensitivity_hv(model: &CableModel, kind: SensModel, pose: &[f64; 6], l0: &[f64], hv: Option<&[f64]>) -> std::result::Result<Sensitivity, Status> {
    let m = model.n_cables();
    if pose.iter().any(|v| !v.is_finite()) || (kind != SensModel::Rigid && (l0.len() != m || l0.iter().any(|v| !(v.is_finite() && *v > 0.0)))) {
        return Err(Status::InvalidInput);
    }
    let p = Vector3::new(pose[0], pose[1], pose[2]);
    let rot = rotation_zyx(pose[3], pose[4], pose[5]);
    if kind == SensModel::Rigid {
        return rigid(model, &p, &rot);
    }
    let mut a = Matrix6::<f64>::zeros();
    let mut r = Vector6::<f64>::zeros();
    let mut b = DMatrix::<f64>::zeros(6, m);
    let mut ban = DMatrix::<f64>::zeros(6, 6 * m);
    let mut state = vec![CableState::Ok; m];
    for i in 0..m {
        let rb = rot * model.platform[i];
        let l = p + rb - model.base[i];
        let t = cable_terms(model, kind, i, l0[i], &l, hv.map(|h| (h[i], h[m + i])))?;
        state[i] = t.state;
        let sr = skew(&rb);
        let sd = sr * t.d;
        let mm = rb.cross(&t.f);
        let blocks = [(t.d, -t.d * sr), (sd, skew(&t.f) * sr - sd * sr)];
        for rr in 0..3 {
            r[rr] += t.f[rr];
            r[rr + 3] += mm[rr];
            for cc in 0..3 {
                a[(rr, cc)] -= blocks[0].0[(rr, cc)];
                a[(rr, cc + 3)] -= blocks[0].1[(rr, cc)];
                a[(rr + 3, cc)] -= blocks[1].0[(rr, cc)];
                a[(rr + 3, cc + 3)] -= blocks[1].1[(rr, cc)];
            }
        }
        let md = rb.cross(&t.dl0);
        for k in 0..3 {
            b[(k, i)] = t.dl0[k];
            b[(k + 3, i)] = md[k];
        }
        // platform anchor (platform frame): dP = R δb, the moment arm moves too
        let dr = t.d * rot;
        let mb = -skew(&t.f) * rot + sr * dr;
        // base anchor (world frame): dP = −δa
        let ma = -(sd);
        for rr in 0..3 {
            for cc in 0..3 {
                ban[(rr, 3 * i + cc)] = dr[(rr, cc)];
                ban[(rr + 3, 3 * i + cc)] = mb[(rr, cc)];
                ban[(rr, 3 * m + 3 * i + cc)] = -t.d[(rr, cc)];
                ban[(rr + 3, 3 * m + 3 * i + cc)] = ma[(rr, cc)];
            }
        }
    }
    // the platform weight
    let fg = Vector3::new(0.0, 0.0, -model.mass * model.g);
    let rc = rot * model.com;
    let mg = rc.cross(&fg);
    let dg = skew(&fg) * skew(&rc);
    for k in 0..3 {
        r[k] += fg[k];
        r[k + 3] += mg[k];
        for c in 0..3 {
            a[(k + 3, c + 3)] -= dg[(k, c)];
        }
    }
    if a.iter().chain(b.iter()).chain(ban.iter()).chain(r.iter()).any(|v| !v.is_finite()) {
        return Err(Status::NotConverged);
    }
    let lu = a.lu();
    let solve = |rhs: &DMatrix<f64>| -> DMatrix<f64> {
        let mut out = DMatrix::<f64>::from_element(6, rhs.ncols(), f64::NAN);
        if lu.is_invertible() {
            for c in 0..rhs.ncols() {
                let col = Vector6::from_iterator(rhs.column(c).iter().copied());
                if let Some(x) = lu.solve(&col) {
                    for k in 0..6 {
                        out[(k, c)] = x[k];
                    }
                }
            }
        }
        out
    };
    let twist = solve(&b);
    let anchors = solve(&ban);
    let residual = r.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    Ok(Sensitivity { a, b, twist, anchors, residual, state })
}

/// Rigid straight cables: `J⁻¹` (pseudo-inverse for m > 6) and `−J⁻¹ D`.
fn rigid(model: &CableModel, p: &Vector3<f64>, rot: &Matrix3<f64>) -> std::result::Result<Sensitivity, Status> {
    let m = model.n_cables();
    let mut j = DMatrix::<f64>::zeros(m, 6);
    let mut dacc = DMatrix::<f64>::zeros(m, 6 * m);
    for i in 0..m {
        let rb = rot * model.platform[i];
        let l = p + rb - model.base[i];
        let c = l.norm();
        if !(c > 0.0 && c.is_finite()) {
            return Err(Status::Singular);
        }
        let u = l / c;
        let cr = rb.cross(&u);
        let ur = rot.transpose() * u;
        for k in 0..3 {
            j[(i, k)] = u[k];
            j[(i, k + 3)] = cr[k];
            dacc[(i, 3 * i + k)] = ur[k];
            dacc[(i, 3 * m + 3 * i + k)] = -u[k];
        }
    }
    let jt = j.transpose();
    let jinv = if m == 6 { j.clone().try_inverse() } else { (&jt * &j).try_inverse().map(|n| n * &jt) };
    let (twist, anchors) = match jinv {
        Some(ji) if ji.iter().all(|v| v.is_finite()) => {
            let an = -(&ji * &dacc);
            (ji, an)
        }
        _ => (DMatrix::from_element(6, m, f64::NAN), DMatrix::from_element(6, 6 * m, f64::NAN)),
    };
    Ok(Sensitivity {
        a: Matrix6::from_element(f64::NAN),
        b: jt,
        twist,
        anchors,
        residual: 0.0,
        state: vec![CableState::Ok; m],
    })
}

/// `∂[x, y, z, α, β, γ]/∂L0 = blockdiag(I, E(α, β)⁻¹) · twist`; `None` at β = ±π/2.
pub fn to_pose_coords(twist: &DMatrix<f64>, pose: &[f64; 6]) -> Option<DMatrix<f64>> {
    let ei = euler_rate_matrix(pose[3], pose[4]).try_inverse()?;
    if pose[4].cos().abs() < 1e-12 {
        return None;
    }
    let mut out = twist.clone();
    for c in 0..twist.ncols() {
        let w = Vector3::new(twist[(3, c)], twist[(4, c)], twist[(5, c)]);
        let e = ei * w;
        for k in 0..3 {
            out[(3 + k, c)] = e[k];
        }
    }
    Some(out)
}

fn statics_kind(kind: SensModel) -> CableKind {
    match kind {
        SensModel::Catenary => CableKind::Catenary,
        SensModel::Elastic => CableKind::Elastic,
        _ => CableKind::Straight,
    }
}

/// Unstretched lengths holding the platform at `pose` (m = 6), or the status why not.
fn equilibrium_lengths(model: &CableModel, kind: SensModel, data: &mut CableData, pose: &[f64; 6], out: &mut [f64], hv: &mut [f64]) -> std::result::Result<Status, Status> {
    if kind == SensModel::Rigid {
        out.fill(f64::NAN);
        return Ok(Status::Ok);
    }
    let opt = StaticsOptions { kind: statics_kind(kind), ..Default::default() };
    let st = solve_pose(model, data, pose, &opt, None);
    if !st.converged {
        return Err(if st.status == Status::Ok { Status::NotConverged } else { st.status });
    }
    if st.unstretched.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(if st.status == Status::Ok { Status::Slack } else { st.status });
    }
    out.copy_from_slice(&st.unstretched);
    let m = out.len();
    hv[..m].copy_from_slice(&st.big_h);
    hv[m..].copy_from_slice(&st.v);
    Ok(st.status)
}

fn worse(a: Status, b: Status) -> Status {
    if a == Status::Ok {
        b
    } else {
        a
    }
}

fn row_status(s: &Sensitivity) -> Status {
    if s.state.iter().any(|c| *c != CableState::Ok) {
        Status::Slack
    } else {
        Status::Ok
    }
}

crate::row_outputs! {
    /// Outputs of [`sensitivity_into`].
    pub struct SensOut / SensBatch (m: usize) {
        /// (N, 6, m) `∂[x, y, z, α, β, γ]/∂L0`.
        sensitivity: f64 = [6, m],
        /// (N, 6, m) `∂[p; φ]/∂L0` (φ: world-frame small rotation).
        twist: f64 = [6, m],
        /// (N, 6, 6m) `∂[p; φ]/∂[δb (m × 3, platform frame), δa (m × 3, world)]`.
        anchors: f64 = [6, 6 * m],
        /// (N, 6, m) `∂W/∂L0` [N/m, N] (rigid cables: Jᵀ).
        dwrench: f64 = [6, m],
        /// (N, 6, 6) `−∂(W + w_g)/∂[p; φ]` [N/m, N, N m/rad].
        stiffness_twist: f64 = [6, 6],
        /// (N, 6) ascending eigenvalues of the symmetric part of `stiffness_twist`.
        eigenvalues: f64 = [6],
        /// (N,) smallest singular value of the sag-aware structure matrix.
        sag_sigma_min: f64 = [],
        /// (N, m) unstretched lengths used [m].
        unstretched: f64 = [m],
        /// (N,) max-norm of the equilibrium residual [N, N m].
        residual: f64 = [],
    }
}

crate::row_outputs! {
    /// Outputs of [`sag_metrics_into`].
    pub struct SagMetricsOut / SagMetricsBatch () {
        /// (N,) smallest eigenvalue of sym(−∂(W + w_g)/∂[p; φ]).
        stiffness_min_eig: f64 = [],
        /// (N,) smallest singular value of the sag-aware structure matrix.
        sag_sigma_min: f64 = [],
    }
}

fn lengths_input<'a>(model: &CableModel, n: usize, l0: Option<&'a [f64]>) -> Result<Option<(Flat<'a>, usize)>> {
    let m = model.n_cables();
    match l0 {
        None => Ok(None),
        Some(l) => {
            let n0 = rows_of("unstretched", l, m)?;
            if n0 != n && n0 != 1 {
                return Err(Error::shape("unstretched", format!("({m},) or ({n}, {m})"), &[n0, m]));
            }
            Ok(Some((Flat::with_rows("unstretched", l, n0, m)?, n0)))
        }
    }
}

/// Evaluate one row: the lengths (given or from the statics) then the sensitivity.
fn eval_row(model: &CableModel, kind: SensModel, data: &mut CableData, pose: &[f64; 6], given: Option<&[f64]>, l0: &mut [f64], hv: &mut [f64]) -> std::result::Result<(Sensitivity, Status), Status> {
    let st0 = match given {
        Some(g) => {
            l0.copy_from_slice(g);
            let s = sensitivity(model, kind, pose, l0)?;
            let st = row_status(&s);
            return Ok((s, st));
        }
        None => {
            if pose.iter().any(|v| !v.is_finite()) {
                return Err(Status::InvalidInput);
            }
            equilibrium_lengths(model, kind, data, pose, l0, hv)?
        }
    };
    let s = sensitivity_hv(model, kind, pose, l0, if kind == SensModel::Rigid { None } else { Some(hv) })?;
    let st = worse(st0, row_status(&s));
    Ok((s, st))
}

/// Batched sensitivity: poses `(N, 6)`; `l0` `(N, m)`, `(1, m)` or `None` (the
/// unstretched lengths of the statics at each pose, m = 6). Row status: SLACK when a
/// cable is slack or drooping, SINGULAR when `A` (or J, or the Euler-angle map) is
/// singular (the sensitivity is NaN then; stiffness and metrics are still written).
pub fn sensitivity_into(exec: &Exec<'_>, model: &CableModel, kind: SensModel, poses: &[f64], l0: Option<&[f64]>, out: SensOut<'_>, status: &mut [u8]) -> Result<Done> {
    check_sens_model(model, kind, l0.is_some())?;
    let m = model.n_cables();
    let n = rows_of("poses", poses, 6)?;
    let lf = lengths_input(model, n, l0)?;
    let input = (Index(n), Fixed::<6>::new("poses", poses)?);
    batch::run(exec, &input, out, status, || (CableData::new(model), vec![0.0; m], vec![0.0; 2 * m]), |(data, lv, hv), (r, pose), mut o| {
        let given = lf.as_ref().map(|(f, n0)| f.row(if *n0 == 1 { 0 } else { r }));
        match eval_row(model, kind, data, pose, given, lv, hv) {
            Ok((s, mut st)) => {
                copy_rm(&s.twist, &mut o.twist);
                copy_rm(&s.anchors, &mut o.anchors);
                copy_rm(&s.b, &mut o.dwrench);
                for a in 0..6 {
                    for b in 0..6 {
                        o.stiffness_twist[a * 6 + b] = s.a[(a, b)];
                    }
                }
                o.eigenvalues.copy_from_slice(&stiffness_eigenvalues(&s));
                o.sag_sigma_min[0] = sag_sigma_min(&s);
                o.unstretched.copy_from_slice(lv);
                o.residual[0] = s.residual;
                match to_pose_coords(&s.twist, pose) {
                    Some(pc) if pc.iter().all(|v| v.is_finite()) => copy_rm(&pc, &mut o.sensitivity),
                    _ => {
                        o.sensitivity.fill(f64::NAN);
                        st = Status::Singular;
                    }
                }
                if s.twist.iter().any(|v| !v.is_finite()) {
                    st = Status::Singular;
                }
                st
            }
            Err(st) => {
                o.sensitivity.fill(f64::NAN);
                o.twist.fill(f64::NAN);
                o.anchors.fill(f64::NAN);
                o.dwrench.fill(f64::NAN);
                o.stiffness_twist.fill(f64::NAN);
                o.eigenvalues.fill(f64::NAN);
                o.sag_sigma_min[0] = f64::NAN;
                o.unstretched.fill(f64::NAN);
                o.residual[0] = f64::NAN;
                st
            }
        }
    })
}

fn copy_rm(src: &DMatrix<f64>, dst: &mut [f64]) {
    let c = src.ncols();
    for r in 0..src.nrows() {
        for k in 0..c {
            dst[r * c + k] = src[(r, k)];
        }
    }
}

/// Batched sensitivity returning owned buffers (see [`sensitivity_into`]).
pub fn sensitivity_batch(model: &CableModel, kind: SensModel, poses: &[f64], l0: Option<&[f64]>, threads: Threads) -> Result<SensBatch> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = SensBatch::alloc(n, model.n_cables())?;
    let (v, st) = b.view();
    sensitivity_into(&threads.into(), model, kind, poses, l0, v, st)?;
    Ok(b)
}

/// Batched scan metrics (stiffness min-eigenvalue, sag σ_min) of `(N, 6)` poses, the
/// unstretched lengths given or from the statics (m = 6). Rigid cables: the min
/// eigenvalue is +∞ (infinitely stiff) and σ_min that of J. A NaN value never carries OK.
pub fn sag_metrics_into(exec: &Exec<'_>, model: &CableModel, kind: SensModel, poses: &[f64], l0: Option<&[f64]>, out: SagMetricsOut<'_>, status: &mut [u8]) -> Result<Done> {
    check_sens_model(model, kind, l0.is_some())?;
    let m = model.n_cables();
    let n = rows_of("poses", poses, 6)?;
    let lf = lengths_input(model, n, l0)?;
    let input = (Index(n), Fixed::<6>::new("poses", poses)?);
    batch::run(exec, &input, out, status, || (CableData::new(model), vec![0.0; m], vec![0.0; 2 * m]), |(data, lv, hv), (r, pose), mut o| {
        let given = lf.as_ref().map(|(f, n0)| f.row(if *n0 == 1 { 0 } else { r }));
        match eval_row(model, kind, data, pose, given, lv, hv) {
            Ok((s, st)) => {
                let e = if kind == SensModel::Rigid { f64::INFINITY } else { stiffness_eigenvalues(&s)[0] };
                let sg = sag_sigma_min(&s);
                o.stiffness_min_eig[0] = e;
                o.sag_sigma_min[0] = sg;
                if e.is_nan() || sg.is_nan() {
                    Status::Singular
                } else {
                    st
                }
            }
            Err(st) => {
                o.stiffness_min_eig[0] = f64::NAN;
                o.sag_sigma_min[0] = f64::NAN;
                st
            }
        }
    })
}

/// Batched metrics returning owned buffers (see [`sag_metrics_into`]).
pub fn sag_metrics_batch(model: &CableModel, kind: SensModel, poses: &[f64], l0: Option<&[f64]>, threads: Threads) -> Result<SagMetricsBatch> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = SagMetricsBatch::alloc(n)?;
    let (v, st) = b.view();
    sag_metrics_into(&threads.into(), model, kind, poses, l0, v, st)?;
    Ok(b)
}

#[cfg(test)]
mod tests;

//! The static start (docs/model.md section 9): Newton's method on the nonlinear static problem,
//! with the tangent assembled from the compiled model and factorised by faer.
//!
//! The static problem is accelerations(d, v = 0) + M_v^-1 K_ground d_v = 0 with the rail adding
//! nothing to the creepages (`quasi_static`). Its tangent is exact for the linear parts (rails,
//! substructures, pads, vehicle); the Hertz springs and the unilateral supports enter by their
//! tangents on the side of the current state (a contact is closed where it penetrates, a
//! support active where it is compressed or just touching, the side the loads push it to); the
//! FASTSIM forces, where tangential contact is on, by central differences of the contact law at
//! each wheel (a few calls per wheel, not per coordinate).
//!
//! The tangent's blocks are assembled in `tangent.rs` (module comment there: the rail block
//! J_qq = D + P W Q^T and the small system over the probe displacements); this file factorises
//! them, solves Newton's linear steps and runs Newton's method.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{FullPivLu, PartialPivLu, Solve};
use faer::{Accum, Mat, MatRef, Par};

use super::tangent::{Local, Points, Tangent};
use super::tangent_residual::ResidualFactors;
use super::{System, Workspace};
use crate::error::{KernelError, KernelResult};

/// A pivot this small against the largest entry of its column counts as zero: the matrix is
/// singular to working precision (a physical tangent's pivots stay many orders above it).
const SINGULAR_PIVOT: f64 = 1e-12;

/// How a static solve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StaticOutcome {
    /// Equilibrium displacements and the Newton steps taken.
    Solved {
        displacements: Vec<f64>,
        iterations: usize,
    },
    /// The tangent is singular: nothing holds the displacement coordinate `coordinate` (the
    /// last column a fully pivoted LU leaves without a pivot).
    Singular { coordinate: usize },
    /// Newton stopped after `iterations` steps with this largest residual acceleration.
    NotConverged {
        iterations: usize,
        largest_residual: f64,
    },
}

/// Result of factorising the dense tangent: the condensed core and each substructure block.
struct Factors {
    core: PartialPivLu<f64>,
    subs: Vec<PartialPivLu<f64>>,
    /// J_SS_i^-1 J_SR_i for every substructure (n_q x n_r).
    condensed: Vec<Mat<f64>>,
}

/// One substructure condensed out of the small system.
struct SubFactor {
    lu: PartialPivLu<f64>,
    /// J_SS^-1 times its rows against its seats' probes (n_q x 6 seats).
    x: Mat<f64>,
    /// The probe rows against it: S (K_pad B) summed over its seats (probes x n_q).
    t: Mat<f64>,
    /// Its seats' probes, in the order of the columns of x.
    probes: Vec<usize>,
}

/// The factorised small system over (probes, vehicle coordinates), with what a solve needs to
/// recover the loads from it.
pub(super) struct PointFactors {
    lu: PartialPivLu<f64>,
    subs: Vec<SubFactor>,
    /// Per wheel: the loads' weights per probe displacement and per vehicle coordinate.
    wheels: Vec<([f64; 6], Mat<f64>)>,
}

/// A factorised tangent: through the points (with R through its own small system), or dense
/// where the small system is singular.
enum Factorised {
    Points(PointFactors),
    Residual(ResidualFactors),
    Dense(Factors, Vec<Mat<f64>>),
}

/// Whether an LU with partial pivoting of `a` has a pivot that is zero to working precision.
pub(super) fn lu_is_singular(a: MatRef<'_, f64>, lu: &PartialPivLu<f64>) -> bool {
    let u = lu.U();
    (0..a.ncols()).any(|k| {
        let col_max = (0..a.nrows()).fold(0.0f64, |m, i| m.max(a[(i, k)].abs()));
        let p = u[(k, k)].abs();
        !p.is_finite() || col_max == 0.0 || p <= SINGULAR_PIVOT * col_max
    })
}

/// The coordinate (column) a fully pivoted LU of the singular `a` leaves for last.
fn dependent_column(a: MatRef<'_, f64>) -> usize {
    let lu = FullPivLu::new(a);
    let (forward, _) = lu.Q().arrays();
    forward[a.ncols() - 1]
}

impl System {
    /// The LU of each substructure's own block (`Local::subs`); None where one is singular
    /// to working precision.
    pub(super) fn sub_lus(&self, loc: &Local) -> Option<Vec<PartialPivLu<f64>>> {
        loc.subs
            .iter()
            .map(|ss| {
                let lu = PartialPivLu::new(ss.as_ref());
                (!lu_is_singular(ss.as_ref(), &lu)).then_some(lu)
            })
            .collect()
    }

    /// Factorise the small system over (probe displacements, vehicle coordinates), each
    /// substructure condensed out through the LU of its block; None where it or a
    /// substructure block is singular to working precision.
    pub(super) fn factorise_points(
        &self,
        pts: &Points,
        s: &[Mat<f64>],
        loc: &Local,
    ) -> Option<PointFactors> {
        let n_v = self.vehicle.n();
        let (off, n_p) = pts.probe_offsets();
        let k_pad = self.pad_matrix();
        let minus_k = Mat::from_fn(6, 6, |i, j| -k_pad[(i, j)]);
        // rows: w + S (W w + Z_v v + Z_s s) = Q^T D'^-1 b_q; R_v w + J_vv v = b_v
        let mut m = Mat::<f64>::zeros(n_p + n_v, n_p + n_v);
        for i in 0..n_p {
            m[(i, i)] = 1.0;
        }
        for (k, &(i, j)) in self.seat_list.iter().enumerate() {
            let r = self.subs[i].seats[j].rail;
            let (pc, lc) = pts.seat[k];
            let n_pr = s[r].nrows();
            let block = m.as_mut().submatrix_mut(off[r], off[r] + pc, n_pr, 6);
            let s_l = s[r].as_ref().submatrix(0, lc, n_pr, 6);
            matmul(block, Accum::Add, s_l, &minus_k, 1.0, Par::Seq);
        }
        for (w, wheel) in self.vehicle.wheels.iter().enumerate() {
            let r = wheel.rail;
            let (pc, lc) = pts.wheel[w];
            let (weight, z_v, r_v) = &loc.wheels[w];
            let n_pr = s[r].nrows();
            for row in 0..n_pr {
                let acc: f64 = (0..6).map(|c| s[r][(row, lc + c)] * weight[c]).sum();
                m[(off[r] + row, off[r] + pc)] += acc;
            }
            let block = m.as_mut().submatrix_mut(off[r], n_p, n_pr, n_v);
            let s_l = s[r].as_ref().submatrix(0, lc, n_pr, 6);
            matmul(block, Accum::Add, s_l, z_v, 1.0, Par::Seq);
            for (i, g) in r_v.iter().enumerate() {
                m[(n_p + i, off[r] + pc)] += g;
            }
        }
        for (r, list) in pts.rigid.iter().enumerate() {
            for &(pc, lc) in list {
                for row in 0..s[r].nrows() {
                    m[(off[r] + row, off[r] + pc)] += s[r][(row, lc)] * pts.sigma;
                }
            }
        }
        for i in 0..n_v {
            for j in 0..n_v {
                m[(n_p + i, n_p + j)] += loc.vv[(i, j)];
            }
        }
        let mut subs = Vec::with_capacity(self.subs.len());
        let mut k = 0;
        for ((i, sub), lu) in self.subs.iter().enumerate().zip(self.sub_lus(loc)?) {
            let n_q = sub.n_q();
            let n_seats = sub.seats.len();
            // its rows against its probes, B^T K per seat; the probe rows against it
            let mut rows = Mat::<f64>::zeros(n_q, 6 * n_seats);
            let mut t = Mat::<f64>::zeros(n_p, n_q);
            let mut probes = Vec::with_capacity(6 * n_seats);
            for j in 0..n_seats {
                let r = sub.seats[j].rail;
                let (pc, lc) = pts.seat[k];
                k += 1;
                let b = self.seat_shapes(i, j);
                let btk = b.transpose() * &k_pad;
                rows.as_mut()
                    .submatrix_mut(0, 6 * j, n_q, 6)
                    .copy_from(&btk);
                let kb = &k_pad * &b;
                let n_pr = s[r].nrows();
                let block = t.as_mut().submatrix_mut(off[r], 0, n_pr, n_q);
                let s_l = s[r].as_ref().submatrix(0, lc, n_pr, 6);
                matmul(block, Accum::Add, s_l, &kb, 1.0, Par::Seq);
                probes.extend(off[r] + pc..off[r] + pc + 6);
            }
            let x = lu.solve(&rows);
            let tx = &t * &x;
            for (col, &p) in probes.iter().enumerate() {
                for row in 0..n_p {
                    m[(row, p)] -= tx[(row, col)];
                }
            }
            subs.push(SubFactor { lu, x, t, probes });
        }
        let lu = PartialPivLu::new(m.as_ref());
        if lu_is_singular(m.as_ref(), &lu) {
            return None;
        }
        let wheels = loc.wheels.iter().map(|(w, z, _)| (*w, z.clone())).collect();
        Some(PointFactors { lu, subs, wheels })
    }

    /// Solve J s = b (displacement layout) through the small system.
    pub(super) fn solve_points(&self, pts: &Points, f: &PointFactors, b: &[f64]) -> Vec<f64> {
        let n_modes = self.rails.basis.n_modes();
        let n_v = self.vehicle.n();
        let (off, n_p) = pts.probe_offsets();
        let mut rhs = Mat::<f64>::zeros(n_p + n_v, 1);
        pts.probe_rhs(n_modes, b, rhs.as_mut());
        let mut y = Vec::with_capacity(f.subs.len());
        for (i, sf) in f.subs.iter().enumerate() {
            let r = self.sub_range(i);
            let bs = Mat::from_fn(r.len(), 1, |k, _| b[r.start + k]);
            let yi = sf.lu.solve(&bs);
            let top = rhs.as_mut().submatrix_mut(0, 0, n_p, 1);
            matmul(top, Accum::Add, &sf.t, &yi, -1.0, Par::Seq);
            y.push(yi);
        }
        for i in 0..n_v {
            rhs[(n_p + i, 0)] = b[self.vehicle_offset + i];
        }
        let sol = f.lu.solve(&rhs);
        let mut out = vec![0.0; self.n_dof];
        for i in 0..n_v {
            out[self.vehicle_offset + i] = sol[(n_p + i, 0)];
        }
        // the substructures from the probes, then every load, then the rail modes
        for (i, (sf, mut yi)) in f.subs.iter().zip(y).enumerate() {
            let w = Mat::from_fn(sf.probes.len(), 1, |k, _| sol[(sf.probes[k], 0)]);
            matmul(yi.as_mut(), Accum::Add, &sf.x, &w, -1.0, Par::Seq);
            let r = self.sub_range(i);
            for k in 0..r.len() {
                out[r.start + k] = yi[(k, 0)];
            }
        }
        let k_pad = self.pad_matrix();
        let mut loads: Vec<Mat<f64>> = pts.load.iter().map(|l| Mat::zeros(l.ncols(), 1)).collect();
        for (k, &(i, j)) in self.seat_list.iter().enumerate() {
            let r = self.subs[i].seats[j].rail;
            let (pc, lc) = pts.seat[k];
            // the pad's force on the sleeper, K (A q - B s), loads the rail with its negative
            let sub_q = &out[self.sub_range(i)];
            let b_s = self.seat_shapes(i, j);
            let motion: [f64; 6] = std::array::from_fn(|c| {
                let seat: f64 = (0..sub_q.len()).map(|q| b_s[(c, q)] * sub_q[q]).sum();
                sol[(off[r] + pc + c, 0)] - seat
            });
            for c in 0..6 {
                loads[r][(lc + c, 0)] = -(0..6).map(|e| k_pad[(c, e)] * motion[e]).sum::<f64>();
            }
        }
        let v = &out[self.vehicle_range()];
        for (w, wheel) in self.vehicle.wheels.iter().enumerate() {
            let r = wheel.rail;
            let (pc, lc) = pts.wheel[w];
            let (weight, z_v) = &f.wheels[w];
            for c in 0..6 {
                let from_v: f64 = (0..n_v).map(|kk| z_v[(c, kk)] * v[kk]).sum();
                loads[r][(lc + c, 0)] = weight[c] * sol[(off[r] + pc, 0)] + from_v;
            }
        }
        for (r, list) in pts.rigid.iter().enumerate() {
            for &(pc, lc) in list {
                loads[r][(lc, 0)] = pts.sigma * sol[(off[r] + pc, 0)];
            }
        }
        pts.modes_from_loads(n_modes, b, &loads, &mut out);
        out
    }

    /// Factorise the dense tangent: each substructure block, then the condensed core; or the
    /// first coordinate found without a pivot.
    fn factorise(&self, mut t: Tangent) -> Result<Factors, usize> {
        let mut lus = Vec::with_capacity(t.subs.len());
        let mut condensed = Vec::with_capacity(t.subs.len());
        for (i, (ss, sr, rs)) in t.subs.iter().enumerate() {
            let lu = PartialPivLu::new(ss.as_ref());
            if lu_is_singular(ss.as_ref(), &lu) {
                return Err(self.sub_offset[i] + dependent_column(ss.as_ref()));
            }
            let x = lu.solve(sr);
            let n_r = sr.ncols();
            let block = t.core.as_mut().submatrix_mut(0, 0, n_r, n_r);
            matmul(block, Accum::Add, rs, &x, -1.0, Par::Seq);
            lus.push(lu);
            condensed.push(x);
        }
        let lu = PartialPivLu::new(t.core.as_ref());
        if lu_is_singular(t.core.as_ref(), &lu) {
            let k = dependent_column(t.core.as_ref());
            let n_r = self.rails.count * self.rails.basis.n_modes();
            return Err(if k < n_r {
                k
            } else {
                self.vehicle_offset + k - n_r
            });
        }
        Ok(Factors {
            core: lu,
            subs: lus,
            condensed,
        })
    }

    /// Solve J s = b with the dense factors (b in displacement layout); `rs` are the rail rows
    /// against each substructure (J_RS_i).
    fn solve_tangent(&self, f: &Factors, t_rs: &[Mat<f64>], b: &[f64]) -> Vec<f64> {
        let n_r = self.rails.count * self.rails.basis.n_modes();
        let n_v = self.vehicle.n();
        let mut core_b = Mat::<f64>::zeros(n_r + n_v, 1);
        for i in (0..n_r).chain(self.vehicle_range()) {
            core_b[(self.core_index(i), 0)] = b[i];
        }
        let mut y = Vec::with_capacity(self.subs.len());
        for (i, lu) in f.subs.iter().enumerate() {
            let r = self.sub_range(i);
            let bs = Mat::from_fn(r.len(), 1, |k, _| b[r.start + k]);
            let yi = lu.solve(&bs);
            let top = core_b.as_mut().submatrix_mut(0, 0, n_r, 1);
            matmul(top, Accum::Add, &t_rs[i], &yi, -1.0, Par::Seq);
            y.push(yi);
        }
        let s_core = f.core.solve(&core_b);
        let mut s = vec![0.0; self.n_dof];
        for i in (0..n_r).chain(self.vehicle_range()) {
            s[i] = s_core[(self.core_index(i), 0)];
        }
        let s_rail = s_core.as_ref().submatrix(0, 0, n_r, 1);
        for (i, (yi, xi)) in y.iter_mut().zip(&f.condensed).enumerate() {
            matmul(yi.as_mut(), Accum::Add, xi, s_rail, -1.0, Par::Seq);
            let r = self.sub_range(i);
            for k in 0..r.len() {
                s[r.start + k] = yi[(k, 0)];
            }
        }
        s
    }

    /// Whether a step through the points costs fewer operations than the dense route: per
    /// factorisation, the LU and the substructures' condensation of each, and the products
    /// over the modes (S once, P W Q^T per assembly). A long track with few modes per rail has
    /// more seat motions than rail modes, and the dense core is then the smaller system.
    fn points_pay(&self, pts: &Points) -> bool {
        let n_m = self.rails.basis.n_modes() as f64;
        let count = self.rails.count as f64;
        let n_r = count * n_m;
        let n_v = self.vehicle.n() as f64;
        let (_, n_p) = pts.probe_offsets();
        let n_p = n_p as f64;
        let n_l: f64 = pts.load.iter().map(|l| l.ncols() as f64).sum();
        let sum_q: f64 = self.subs.iter().map(|s| s.n_q() as f64).sum();
        let seat_q: f64 = self
            .subs
            .iter()
            .map(|s| (s.n_q() * 6 * s.seats.len()) as f64)
            .sum();
        let lu = |n: f64| 2.0 / 3.0 * n * n * n;
        let dense = lu(n_r + n_v) + 2.0 * n_r * n_r * sum_q + 2.0 * n_m * n_m * n_p;
        let points = lu(n_p + n_v) + 2.0 * n_p * seat_q + 2.0 * n_m * n_p * n_l / count;
        points < dense
    }

    /// Factorise the tangent at d through the points (`s`, the capacitance). Where they do not
    /// pay (`s` None, see `points_pay`) or that small system is singular (bad input: a
    /// coordinate nothing holds), the dense route, which names the coordinate exactly as it
    /// always has (fully pivoted LU of the substructure block or of the condensed core), or
    /// factorises the tangent where it is regular after all. With R always through the points
    /// (`tangent_residual.rs`); where that small system is singular, the dense route of the
    /// modes alone names the coordinate (R holds nothing that the pads do not).
    fn factorise_at(
        &self,
        pts: &Points,
        s: Option<&[Mat<f64>]>,
        d: &[f64],
        ground: &[f64],
    ) -> Result<Factorised, usize> {
        let mut loc = self.local_tangent(pts, d, ground, true);
        if let (Some(weights), Some(s)) = (loc.residual.take(), s) {
            if let Some(f) = self.factorise_points_residual(pts, s, &loc, weights) {
                return Ok(Factorised::Residual(f));
            }
            loc = self.local_tangent(pts, d, ground, false);
        }
        if let Some(f) = s.and_then(|s| self.factorise_points(pts, s, &loc)) {
            return Ok(Factorised::Points(f));
        }
        let t = self.dense_tangent(pts, &loc);
        let rs: Vec<Mat<f64>> = t.subs.iter().map(|(_, _, rs)| rs.clone()).collect();
        Ok(Factorised::Dense(self.factorise(t)?, rs))
    }

    fn solve_factorised(
        &self,
        pts: &Points,
        s: Option<&[Mat<f64>]>,
        f: &Factorised,
        b: &[f64],
    ) -> Vec<f64> {
        match f {
            Factorised::Points(p) => self.solve_points(pts, p, b),
            Factorised::Residual(p) => {
                self.solve_points_residual(pts, s.expect("R's factors need S"), p, b)
            }
            Factorised::Dense(d, rs) => self.solve_tangent(d, rs, b),
        }
    }

    /// Static residual: accelerations at (d, v = 0), quasi-static, plus M^-1 K_ground d_v.
    pub(super) fn static_residual(
        &self,
        ws: &mut Workspace,
        d: &[f64],
        ground: &[f64],
        y: &mut [f64],
        dy: &mut [f64],
    ) {
        let n = self.n_dof;
        y[..n].copy_from_slice(d);
        y[n..].iter_mut().for_each(|v| *v = 0.0);
        self.evaluate_as(true, ws, 0.0, y, dy);
        let vr = self.vehicle_range();
        let n_v = vr.len();
        if !ground.is_empty() {
            for i in 0..n_v {
                let extra: f64 = (0..n_v)
                    .map(|j| ground[i * n_v + j] * d[vr.start + j])
                    .sum();
                dy[n + vr.start + i] += extra;
            }
        }
    }

    /// With R, each wheel's own compliance at the start position (R's head-head, less the
    /// equivalent pads' relief; `system::residual`); None without R.
    fn head_compliance(&self) -> Option<Vec<f64>> {
        self.residual.as_ref()?;
        let n = self.n_dof;
        let mut ws = self.workspace();
        let (y, mut dy) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
        self.evaluate_as(true, &mut ws, 0.0, &y, &mut dy);
        let scratch = ws.residual.as_ref()?;
        let n_w = self.vehicle.wheels.len();
        Some((0..n_w).map(|w| scratch.compliance[w * n_w + w]).collect())
    }

    /// The starting point: the vehicle on linearised Hertz springs into an undeformed rail, every
    /// wheel carrying `wheel_load_n` (docs/model.md section 9); with R each spring in series
    /// with the head's own compliance (`head_compliance`). Solves
    /// (K + k_lin sum_w g_w g_w^T) x = F + sum_w g_w (W - k_lin delta0), g_w = d(u_z of wheel w)/dx.
    fn initial_guess(&self, wheel_load_n: f64) -> Result<Vec<f64>, usize> {
        let n_v = self.vehicle.n();
        let hertz = &self.contact.hertz;
        let approach = hertz.approach_m(wheel_load_n);
        let k_lin = hertz.stiffness_at_force_n_per_m(wheel_load_n);
        let mut lhs = Mat::from_fn(n_v, n_v, |i, j| self.vehicle.stiffness_entry(i, j));
        let mut rhs = Mat::from_fn(n_v, 1, |i, _| self.vehicle.static_force[i]);
        let series = self.head_compliance();
        for (w, wheel) in self.vehicle.wheels.iter().enumerate() {
            // with R the head's own compliance c (R's, less the pads' relief) is in series
            // with the Hertz spring: N = W at a penetration of approach + c W, and the spring
            // is k / (1 + c k); so the first tangent meets the Hertz law where the root does
            let (k_lin, approach) = match &series {
                Some(c) => (k_lin / (1.0 + c[w] * k_lin), approach + c[w] * wheel_load_n),
                None => (k_lin, approach),
            };
            let g: Vec<f64> = wheel.attachment.iter().map(|a| a[2]).collect();
            for i in 0..n_v {
                rhs[(i, 0)] += g[i] * (wheel_load_n - k_lin * approach);
                for j in 0..n_v {
                    lhs[(i, j)] += k_lin * g[i] * g[j];
                }
            }
        }
        let lu = PartialPivLu::new(lhs.as_ref());
        if lu_is_singular(lhs.as_ref(), &lu) {
            return Err(self.vehicle_offset + dependent_column(lhs.as_ref()));
        }
        let x = lu.solve(&rhs);
        let mut d = vec![0.0; self.n_dof];
        for i in 0..n_v {
            d[self.vehicle_offset + i] = x[(i, 0)];
        }
        Ok(d)
    }

    /// Newton's method on the static problem from the initial guess for `wheel_load_n` per
    /// wheel, with the ground springs `ground_stiffness` (n_v x n_v, row-major, force units)
    /// preloaded so they carry none of the load. Backtracking keeps each step from raising the
    /// residual or opening a contact (every wheel carries a share of the static load, and
    /// Newton overshoots the stiffening Hertz law from a light load).
    pub fn static_equilibrium(
        &self,
        wheel_load_n: f64,
        (ground_stiffness, shape): (&[f64], &[usize]),
        max_iterations: usize,
    ) -> KernelResult<StaticOutcome> {
        let n_v = self.vehicle.n();
        if shape != [n_v, n_v] || ground_stiffness.len() != n_v * n_v {
            return Err(KernelError::Shape {
                name: "ground_stiffness".into(),
                got: format!("{shape:?}"),
                expected: format!("[{n_v}, {n_v}]"),
            });
        }
        if let Some(v) = ground_stiffness.iter().find(|v| !v.is_finite()) {
            return Err(KernelError::invalid(
                "ground_stiffness",
                v,
                "finite numbers",
            ));
        }
        if !(wheel_load_n.is_finite() && wheel_load_n > 0.0) {
            return Err(KernelError::invalid(
                "wheel_load_n",
                wheel_load_n,
                "a finite number > 0",
            ));
        }
        Ok(self.newton(wheel_load_n, ground_stiffness, max_iterations))
    }

    /// Newton's method itself: the residual in its own workspace, quasi-static whatever the
    /// system's own setting.
    fn newton(
        &self,
        wheel_load_n: f64,
        ground_stiffness: &[f64],
        max_iterations: usize,
    ) -> StaticOutcome {
        let n = self.n_dof;
        let n_v = self.vehicle.n();
        // M^-1 K_ground, column by column through the mass factorisation
        let mut ground = vec![0.0; n_v * n_v];
        let mut column = vec![0.0; n_v];
        for j in 0..n_v {
            for i in 0..n_v {
                column[i] = ground_stiffness[i * n_v + j];
            }
            self.vehicle.solve_mass(&mut column);
            for i in 0..n_v {
                ground[i * n_v + j] = column[i];
            }
        }
        let mut d = match self.initial_guess(wheel_load_n) {
            Ok(d) => d,
            Err(coordinate) => return StaticOutcome::Singular { coordinate },
        };
        let (mut y, mut dy) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
        let mut ws = self.workspace();
        let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        self.static_residual(&mut ws, &d, &ground, &mut y, &mut dy);
        let mut r = dy[n..].to_vec();
        let scale = 1.0 + max_abs(&r);
        // the rail points and their products over the modes, fixed for the whole solve
        let pts = self.points();
        // (with R always: its tangent goes through the points)
        let cap =
            (self.residual.is_some() || self.points_pay(&pts)).then(|| self.capacitance(&pts));
        // the tangent last factorised
        let mut current: Option<Factorised> = None;
        for iteration in 1..=max_iterations {
            if current.is_none() {
                match self.factorise_at(&pts, cap.as_deref(), &d, &ground) {
                    Ok(f) => current = Some(f),
                    Err(coordinate) => return StaticOutcome::Singular { coordinate },
                }
            }
            let factors = current.as_ref().expect("factorised above");
            let minus_r: Vec<f64> = r.iter().map(|x| -x).collect();
            let step = self.solve_factorised(&pts, cap.as_deref(), factors, &minus_r);
            if step.iter().any(|s| !s.is_finite()) {
                let t = self.static_tangent(&d);
                let dense = MatRef::from_row_major_slice(&t, n, n);
                return StaticOutcome::Singular {
                    coordinate: dependent_column(dense),
                };
            }
            let norm0 = norm(&r);
            let mut lam = 1.0;
            let mut trial = vec![0.0; n];
            loop {
                for k in 0..n {
                    trial[k] = d[k] + lam * step[k];
                }
                self.static_residual(&mut ws, &trial, &ground, &mut y, &mut dy);
                let in_contact = ws.contacts().iter().all(|c| c.normal_force_n > 0.0);
                if (norm(&dy[n..]) < norm0 && in_contact) || lam < 1e-3 {
                    break;
                }
                lam *= 0.5;
            }
            // keep the factorisation (a chord step) while a full step cuts the residual at
            // least tenfold: near the solution only the Hertz law and the gaps change the
            // tangent, and a refactorisation costs the small system's LU
            if !(lam == 1.0 && norm(&dy[n..]) <= 0.1 * norm0) {
                current = None;
            }
            d.copy_from_slice(&trial);
            r.copy_from_slice(&dy[n..]);
            let small_step = lam * max_abs(&step) <= 1e-13 * (1.0 + max_abs(&d));
            if small_step || max_abs(&r) < 1e-10 * scale {
                return StaticOutcome::Solved {
                    displacements: d,
                    iterations: iteration,
                };
            }
        }
        StaticOutcome::NotConverged {
            iterations: max_iterations,
            largest_residual: max_abs(&r),
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    #[test]
    fn a_free_coordinate_is_found_singular_and_named() {
        // coordinate 1 is held by nothing: a zero column (and row) among well-scaled ones
        let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) => -4e8,
            (2, 2) => -2.5e3,
            (0, 2) | (2, 0) => 1e2,
            _ => 0.0,
        });
        let lu = PartialPivLu::new(a.as_ref());
        assert!(lu_is_singular(a.as_ref(), &lu));
        assert_eq!(dependent_column(a.as_ref()), 1);
        // held, even weakly against the others (entries 1e-6 of the largest): regular
        let mut held = a.clone();
        held[(1, 1)] = -4e2;
        let lu = PartialPivLu::new(held.as_ref());
        assert!(!lu_is_singular(held.as_ref(), &lu));
    }

    #[test]
    fn a_dependent_column_is_singular_to_working_precision() {
        // column 2 = column 0 + column 1, up to round-off
        let a = Mat::from_fn(3, 3, |i, j| {
            let c = [[2.0, 1.0], [0.5, -3.0], [1.0, 4.0]][i];
            if j < 2 {
                c[j]
            } else {
                c[0] + c[1]
            }
        });
        let lu = PartialPivLu::new(a.as_ref());
        assert!(lu_is_singular(a.as_ref(), &lu));
    }

    /// Newton's step through the rail points equals the dense LU's, on the test track with
    /// its rigid rail modes at omega = 0 (the shifted pairs), FASTSIM's tangent, supports
    /// with gaps and the ground springs, on one rail and two.
    #[test]
    fn the_step_through_the_points_equals_the_dense_step() {
        for rails in [1, 2] {
            let mut s = crate::system::tests::system(rails, |_| 0.0);
            // rigid rail modes: test-only surgery on the built system
            for r in 0..s.rails.basis.n_modes() {
                if s.rails.basis.harmonic(r) == 0 {
                    s.rails.omega2[r] = 0.0;
                }
            }
            let n = s.n_dof();
            let d = crate::system::tests::state(&s, 0.4)[..n].to_vec();
            let n_v = s.vehicle.n();
            let ground: Vec<f64> = (0..n_v * n_v)
                .map(|k| if k % (n_v + 1) == 0 { 300.0 } else { 20.0 })
                .collect();
            let pts = s.points();
            assert!(
                pts.rigid.iter().all(|r| !r.is_empty()),
                "no rigid mode shifted"
            );
            let cap = s.capacitance(&pts);
            let loc = s.local_tangent(&pts, &d, &ground, true);
            let points = s
                .factorise_points(&pts, &cap, &loc)
                .expect("a regular tangent");
            let t = s.dense_tangent(&pts, &loc);
            let rs: Vec<Mat<f64>> = t.subs.iter().map(|(_, _, rs)| rs.clone()).collect();
            let dense = s.factorise(t).expect("a regular tangent");
            let b: Vec<f64> = (0..n).map(|k| (0.7 * k as f64 + 0.2).sin()).collect();
            let x = s.solve_points(&pts, &points, &b);
            let y = s.solve_tangent(&dense, &rs, &b);
            // two backward-stable LU solves of one system differ by round-off times its
            // condition number (pads 1e8 N/m against sleepers' 1e2 rad^2/s^2: ~1e5 here)
            assert_same_step(&s, &x, &y, 1e-10);
        }
    }

    /// Two solutions x and y of one step agree within `tol` of y's largest entry in each
    /// block of coordinates (rails, substructures, vehicle).
    pub(in crate::system) fn assert_same_step(s: &System, x: &[f64], y: &[f64], tol: f64) {
        let n_r = s.rails.count * s.rails.basis.n_modes();
        for block in [0..n_r, n_r..s.vehicle_offset, s.vehicle_range()] {
            let scale = y[block.clone()].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = block
                .clone()
                .fold(0.0f64, |m, k| m.max((x[k] - y[k]).abs()));
            assert!(
                err <= tol * scale,
                "rails={} {block:?}: {err} of {scale}",
                s.rails.count
            );
        }
    }
}

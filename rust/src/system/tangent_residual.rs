//! The static tangent with the residual flexibility R of the truncated rail modes
//! (docs/residual-flexibility.md), and the small system it makes (`tangent.rs`, `statics.rs`
//! without R).
//!
//! With R a seat's pad force is F_k = sum_j K_kj du_j - sum_w N_w (K r_w)_k over the relative
//! foot motions du_j (rail minus sleeper) of the seats in its band, and the normal forces solve
//! the implicit Hertz law, so dN = M d(delta1) with M = K_H' (I + C K_H')^-1 (K_H' the Hertz
//! stiffnesses at the solved penetrations, C the wheels' compliance) and
//! d(delta1_w) = d(w_h) - d(u_wheel,z) - sum_j (K^T r_w)_j . d(du_j).
//!
//! The pads now couple sleepers apart, and the substructures no longer condense out one by one
//! in the rail's variables. In the seats' relative motions they do: the small system's seat
//! probes are du_k = w_k - B_k s (w_k the rail's foot motion, B_k the sleeper's seat shapes),
//! the loads on the rails are then linear in the probes p and the vehicle coordinates v alone,
//! L = W p + Z_v v, and a sleeper meets the small system only through its own seats: its rows
//! J' s - sum_k B_k^T L_k = b_s (J' its own block without the pads) and its seats' probe rows
//! du_k + B_k s + (S L)_k = c_k (S the modes' compliance between the points, c = Q^T D'^-1 b_q).
//! J' alone is singular where only the pads hold a sleeper, so its rows minus B^T K_p times its
//! seats' probe rows (K_p the pad's own stiffness) give it the pads' block back, J_ss of
//! `Local`. Condensed out, the sleepers leave over (probes, vehicle coordinates)
//!
//! ```text
//! [(I + P)(I + S W) + Q W] p + [(I + P) S + Q] Z_v v = (I + P) c - E J_ss^-1 b_s
//! ```
//!
//! with P = E J_ss^-1 B^T K_p and Q = E J_ss^-1 B^T, E placing B_k s at seat k's probe rows:
//! both are blocks over each sleeper's own seats. Then L, the rail modes q = D'^-1 (b_q - P L),
//! the rails' foot motions w = c - S L and each sleeper from
//! J_ss s = b_s + sum_k B_k^T L_k - sum_k B_k^T K_p (w_k - du_k).

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Accum, Mat, Par};

use super::statics::lu_is_singular;
use super::tangent::{Local, Points};
use super::System;
use crate::contact::hertz::ForceLaw;
use crate::track::pad::Point6;
use crate::track::residual::Residual;

/// R's part of the static tangent at one state, in force units (module comment).
pub(super) struct ResidualWeights {
    /// Per rail: the loads' weights per probe of that rail (loads x probes), a seat's probe
    /// being its relative foot motion.
    pub(super) w: Vec<Mat<f64>>,
    /// Per rail: the loads' weights per vehicle coordinate (loads x n_v).
    pub(super) z_v: Vec<Mat<f64>>,
    /// Per wheel: G^T d(on-wheel)/dN (`local_tangent` applies M_v^-1), and dN per probe (over
    /// the probes of every rail).
    pub(super) wheels: Vec<(Vec<f64>, Vec<f64>)>,
    /// Per wheel: its rail, and the loads on that rail per unit dN (n_loads x 1): W's part
    /// through the normal force is the sum of these columns times dN per probe.
    pub(super) columns: Vec<(usize, Mat<f64>)>,
}

/// One sleeper condensed out of the small system with R.
struct SubFactor {
    lu: PartialPivLu<f64>,
    /// P's block over its seats (6 seats square).
    p: Mat<f64>,
    /// Its seats' shapes B_k stacked (6 seats x n_q), and B_k^T K_p side by side.
    b: Mat<f64>,
    bt_k: Mat<f64>,
    /// Its seats' probe rows in the small system, and (rail, first load) of each seat.
    probes: Vec<usize>,
    loads: Vec<(usize, usize)>,
}

/// The factorised small system with R, and what a solve needs besides.
pub(super) struct ResidualFactors {
    lu: PartialPivLu<f64>,
    subs: Vec<SubFactor>,
    weights: ResidualWeights,
}

fn dot6(a: &Point6, b: &Point6) -> f64 {
    (0..6).map(|c| a[c] * b[c]).sum()
}

impl System {
    /// The rail of global seat k.
    fn seat_rail(&self, k: usize) -> usize {
        let (i, j) = self.seat_list[k];
        self.subs[i].seats[j].rail
    }

    /// R's weights of the static tangent at displacements d (velocities zero); the contact's
    /// vehicle-vehicle part is added to `vv`.
    pub(super) fn residual_weights(
        &self,
        table: &Residual,
        pts: &Points,
        d: &[f64],
        vv: &mut Mat<f64>,
    ) -> ResidualWeights {
        let n = self.n_dof;
        let n_v = self.vehicle.n();
        let wheels = &self.vehicle.wheels;
        let n_w = wheels.len();
        let (off, n_p) = pts.probe_offsets();
        // the right-hand side at d: the solved penetrations, R's reach and K r
        let mut ws = self.workspace();
        let mut y = vec![0.0; 2 * n];
        y[..n].copy_from_slice(d);
        let mut dy = vec![0.0; 2 * n];
        self.evaluate_as(true, &mut ws, 0.0, &y, &mut dy);
        let scratch = ws.residual.as_ref().expect("a workspace with R");
        let k_h: Vec<f64> = (0..n_w)
            .map(|w| scratch.laws[w].stiffness_n_per_m(scratch.delta[w]))
            .collect();
        // M = K_H' (I + C K_H')^-1; C couples only the wheels of one rail
        let a = Mat::from_fn(n_w, n_w, |i, j| {
            f64::from(u8::from(i == j)) + scratch.compliance[i * n_w + j] * k_h[j]
        });
        let inv = PartialPivLu::new(a.as_ref()).solve(Mat::<f64>::identity(n_w, n_w));
        let m = Mat::from_fn(n_w, n_w, |i, j| {
            if wheels[i].rail == wheels[j].rail {
                k_h[i] * inv[(i, j)]
            } else {
                0.0
            }
        });
        // with the profiles: each wheel's law tangent at its solved vertical force
        let profiled: Vec<_> = (0..n_w)
            .map(|w| {
                let vertical = scratch.laws[w].force_n(scratch.delta[w]);
                (!self.contact.geometry.is_empty())
                    .then(|| self.profiled_law_tangent(w, d, vertical))
            })
            .collect();
        // d(delta1_w) per probe and per vehicle coordinate
        let seat_rail = |k: usize| self.seat_rail(k);
        let mut g = vec![vec![0.0; n_p]; n_w];
        let mut g_v = vec![vec![0.0; n_v]; n_w];
        let mut rk = vec![[0.0; 6]; self.n_seats()];
        let mut touched = vec![];
        for w in 0..n_w {
            g[w][off[wheels[w].rail] + pts.wheel[w].0] = 1.0;
            touched.clear();
            table.add_transposed_stiffness_times(&scratch.near[w], &mut rk, |k| touched.push(k));
            touched.sort_unstable();
            touched.dedup();
            for &k in &touched {
                let p0 = off[seat_rail(k)] + pts.seat[k].0;
                for c in 0..6 {
                    g[w][p0 + c] -= rk[k][c];
                }
                rk[k] = [0.0; 6];
            }
            for (gv, att) in g_v[w].iter_mut().zip(&wheels[w].attachment) {
                *gv = -att[2];
            }
            // with the profiles the lift's slope adds the wheel's u_y to the approach
            if let Some((_, _, _, slope)) = &profiled[w] {
                for (gv, att) in g_v[w].iter_mut().zip(&wheels[w].attachment) {
                    *gv += slope * att[1];
                }
            }
        }
        let mut w_r: Vec<Mat<f64>> = pts
            .load
            .iter()
            .zip(&pts.probe)
            .map(|(l, p)| Mat::zeros(l.ncols(), p.ncols()))
            .collect();
        let mut z_r: Vec<Mat<f64>> = pts
            .load
            .iter()
            .map(|l| Mat::zeros(l.ncols(), n_v))
            .collect();
        // the equivalent pads: the seat's load on the rail is -F_k
        for blk in table.blocks() {
            let r = seat_rail(blk.row);
            let (lc, pc) = (pts.seat[blk.row].1, pts.seat[blk.col].0);
            for c in 0..6 {
                for e in 0..6 {
                    w_r[r][(lc + c, pc + e)] -= blk.stiffness[c][e];
                }
            }
        }
        let vr = self.vehicle_range();
        let mut out = Vec::with_capacity(n_w);
        let mut columns = Vec::with_capacity(n_w);
        for w in 0..n_w {
            let r = wheels[w].rail;
            let n_pr = pts.probe[r].ncols();
            let mut u = Mat::<f64>::zeros(pts.load[r].ncols(), 1);
            let dn: Vec<f64> = (0..n_p)
                .map(|p| (0..n_w).map(|b| m[(w, b)] * g[b][p]).sum())
                .collect();
            let dn_v: Vec<f64> = (0..n_v)
                .map(|kk| (0..n_w).map(|b| m[(w, b)] * g_v[b][kk]).sum())
                .collect();
            let dn_r = &dn[off[r]..off[r] + n_pr];
            // the seats: F_k gains -N_w (K r_w)_k, the load -F_k gains (K r_w)_k dN_w
            for &k in &scratch.kr_seats[w] {
                let (lc, kr) = (pts.seat[k].1, &scratch.kr[w][k]);
                for c in 0..6 {
                    u[(lc + c, 0)] = kr[c];
                    for (p, dp) in dn_r.iter().enumerate() {
                        w_r[r][(lc + c, p)] += kr[c] * dp;
                    }
                    for (kk, dv) in dn_v.iter().enumerate() {
                        z_r[r][(lc + c, kk)] += kr[c] * dv;
                    }
                }
            }
            // the wheel's loads on the rail, -on_wheel; on_wheel moves with N and the yaw
            let att = &wheels[w].attachment;
            let u_wheel = self.vehicle.wheel_motion(w, &d[vr.clone()]);
            let normal = scratch.laws[w].force_n(scratch.delta[w]);
            // on the profiles on_wheel also moves with the wheel's u_y at a given force
            let (c_n, c_y, c_lat) = match &profiled[w] {
                None => {
                    let (c_n, c_y) = self.contact_law_tangent(normal, 1.0, &u_wheel);
                    (c_n, c_y, None)
                }
                Some((e_q, e_y, e_yaw, _)) => (*e_q, *e_yaw, Some(*e_y)),
            };
            let yaw_v: Vec<f64> = att.iter().map(|g| g[5]).collect();
            let lat_v: Vec<f64> = att.iter().map(|g| g[1]).collect();
            let lc = pts.wheel[w].1;
            for c in 0..6 {
                u[(lc + c, 0)] = -c_n[c];
                for (p, dp) in dn_r.iter().enumerate() {
                    w_r[r][(lc + c, p)] -= c_n[c] * dp;
                }
                for kk in 0..n_v {
                    z_r[r][(lc + c, kk)] -= c_n[c] * dn_v[kk] + c_y[c] * yaw_v[kk];
                }
                if let Some(e_y) = &c_lat {
                    for kk in 0..n_v {
                        z_r[r][(lc + c, kk)] -= e_y[c] * lat_v[kk];
                    }
                }
            }
            // on the vehicle: G^T on_wheel
            let mut r_v = vec![0.0; n_v];
            for i in 0..n_v {
                let (gi, hi) = (dot6(&att[i], &c_n), dot6(&att[i], &c_y));
                r_v[i] = gi;
                for kk in 0..n_v {
                    vv[(i, kk)] += gi * dn_v[kk] + hi * yaw_v[kk];
                }
                if let Some(e_y) = &c_lat {
                    let l = dot6(&att[i], e_y);
                    for kk in 0..n_v {
                        vv[(i, kk)] += l * lat_v[kk];
                    }
                }
            }
            out.push((r_v, dn));
            columns.push((r, u));
        }
        for (r, list) in pts.rigid.iter().enumerate() {
            for &(pc, lc) in list {
                w_r[r][(lc, pc)] += pts.sigma;
            }
        }
        ResidualWeights {
            w: w_r,
            z_v: z_r,
            wheels: out,
            columns,
        }
    }

    /// Factorise the small system with R (module comment), each sleeper condensed out through
    /// the LU of its block; None where it or a sleeper's block is singular to working
    /// precision. `s` is the capacitance of every rail.
    pub(super) fn factorise_points_residual(
        &self,
        pts: &Points,
        s: &[Mat<f64>],
        loc: &Local,
        weights: ResidualWeights,
    ) -> Option<ResidualFactors> {
        let n_v = self.vehicle.n();
        let (off, n_p) = pts.probe_offsets();
        let n = n_p + n_v;
        let rw = &weights;
        // I + S W and S Z_v, rail by rail
        let mut m = Mat::<f64>::zeros(n, n);
        for i in 0..n_p {
            m[(i, i)] = 1.0;
        }
        // S W from W's parts: the equivalent pads block by block, the contact's one column
        // u_w times dN_w per wheel, the rigid modes' pairs (W itself is mostly zeros)
        for blk in self.residual.iter().flat_map(|t| t.blocks()) {
            let r = self.seat_rail(blk.row);
            let (lc, pc) = (pts.seat[blk.row].1, pts.seat[blk.col].0);
            let minus_k = Mat::from_fn(6, 6, |c, e| -blk.stiffness[c][e]);
            let n_pr = s[r].nrows();
            let block = m.as_mut().submatrix_mut(off[r], off[r] + pc, n_pr, 6);
            let s_l = s[r].as_ref().submatrix(0, lc, n_pr, 6);
            matmul(block, Accum::Add, s_l, &minus_k, 1.0, Par::Seq);
        }
        for ((rail, u), (_, dn)) in rw.columns.iter().zip(&rw.wheels) {
            let (r, n_pr) = (*rail, s[*rail].nrows());
            let su = &s[r] * u;
            let dn_r = faer::MatRef::from_column_major_slice(&dn[off[r]..off[r] + n_pr], 1, n_pr);
            let block = m.as_mut().submatrix_mut(off[r], off[r], n_pr, n_pr);
            matmul(block, Accum::Add, &su, dn_r, 1.0, Par::Seq);
        }
        for (r, list) in pts.rigid.iter().enumerate() {
            let n_pr = s[r].nrows();
            for &(pc, lc) in list {
                for row in 0..n_pr {
                    m[(off[r] + row, off[r] + pc)] += s[r][(row, lc)] * pts.sigma;
                }
            }
        }
        for (r, s_r) in s.iter().enumerate() {
            let n_pr = s_r.nrows();
            let block = m.as_mut().submatrix_mut(off[r], n_p, n_pr, n_v);
            matmul(block, Accum::Add, s_r, &rw.z_v[r], 1.0, Par::Seq);
        }
        for (r_v, dn) in &rw.wheels {
            for (i, gi) in r_v.iter().enumerate() {
                for (p, dp) in dn.iter().enumerate() {
                    m[(n_p + i, p)] += gi * dp;
                }
            }
        }
        for i in 0..n_v {
            for j in 0..n_v {
                m[(n_p + i, n_p + j)] += loc.vv[(i, j)];
            }
        }
        // each sleeper: its seats' probe rows become (I + P) times them plus Q (W, Z_v)
        let k_pad = self.pad_matrix();
        let mut subs = Vec::with_capacity(self.subs.len());
        let mut k = 0;
        for ((i, sub), lu) in self.subs.iter().enumerate().zip(self.sub_lus(loc)?) {
            let (n_q, n_s) = (sub.n_q(), sub.seats.len());
            let mut b = Mat::<f64>::zeros(6 * n_s, n_q);
            let mut bt = Mat::<f64>::zeros(n_q, 6 * n_s);
            let mut bt_k = Mat::<f64>::zeros(n_q, 6 * n_s);
            let (mut probes, mut loads) = (Vec::with_capacity(6 * n_s), Vec::with_capacity(n_s));
            for j in 0..n_s {
                let shapes = self.seat_shapes(i, j);
                b.as_mut()
                    .submatrix_mut(6 * j, 0, 6, n_q)
                    .copy_from(&shapes);
                bt.as_mut()
                    .submatrix_mut(0, 6 * j, n_q, 6)
                    .copy_from(shapes.transpose());
                bt_k.as_mut()
                    .submatrix_mut(0, 6 * j, n_q, 6)
                    .copy_from(shapes.transpose() * &k_pad);
                let r = sub.seats[j].rail;
                let (pc, lc) = pts.seat[k];
                k += 1;
                probes.extend(off[r] + pc..off[r] + pc + 6);
                loads.push((r, lc));
            }
            let p = &b * lu.solve(&bt_k);
            let q = &b * lu.solve(&bt);
            // one product [P Q] [rows; W rows, Z_v rows] over its seats: its seats' probe rows
            // (6 apiece, contiguous) and its seats' loads' rows of W and Z_v, both at the
            // small system's columns
            let n_6 = 6 * n_s;
            let mut stacked = Mat::<f64>::zeros(2 * n_6, n);
            for (j, &(r, lc)) in loads.iter().enumerate() {
                let n_pr = rw.w[r].ncols();
                stacked
                    .as_mut()
                    .submatrix_mut(6 * j, 0, 6, n)
                    .copy_from(m.as_ref().submatrix(probes[6 * j], 0, 6, n));
                stacked
                    .as_mut()
                    .submatrix_mut(n_6 + 6 * j, off[r], 6, n_pr)
                    .copy_from(rw.w[r].as_ref().submatrix(lc, 0, 6, n_pr));
                stacked
                    .as_mut()
                    .submatrix_mut(n_6 + 6 * j, n_p, 6, n_v)
                    .copy_from(rw.z_v[r].as_ref().submatrix(lc, 0, 6, n_v));
            }
            let pq = Mat::from_fn(n_6, 2 * n_6, |row, col| {
                if col < n_6 {
                    p[(row, col)]
                } else {
                    q[(row, col - n_6)]
                }
            });
            let update = &pq * &stacked;
            for col in 0..n {
                for (row, &pr) in probes.iter().enumerate() {
                    m[(pr, col)] += update[(row, col)];
                }
            }
            subs.push(SubFactor {
                lu,
                p,
                b,
                bt_k,
                probes,
                loads,
            });
        }
        let lu = PartialPivLu::new(m.as_ref());
        if lu_is_singular(m.as_ref(), &lu) {
            return None;
        }
        Some(ResidualFactors { lu, subs, weights })
    }

    /// Solve J x = b (displacement layout) through the small system with R.
    pub(super) fn solve_points_residual(
        &self,
        pts: &Points,
        s: &[Mat<f64>],
        f: &ResidualFactors,
        b: &[f64],
    ) -> Vec<f64> {
        let n_modes = self.rails.basis.n_modes();
        let n_v = self.vehicle.n();
        let (off, n_p) = pts.probe_offsets();
        let rw = &f.weights;
        // c = Q^T D'^-1 b_q
        let mut c = Mat::<f64>::zeros(n_p, 1);
        pts.probe_rhs(n_modes, b, c.as_mut());
        let mut rhs = Mat::<f64>::zeros(n_p + n_v, 1);
        for p in 0..n_p {
            rhs[(p, 0)] = c[(p, 0)];
        }
        for (i, sf) in f.subs.iter().enumerate() {
            let r = self.sub_range(i);
            let b_s = Mat::from_fn(r.len(), 1, |k, _| b[r.start + k]);
            let y = sf.lu.solve(&b_s);
            let c_s = Mat::from_fn(sf.probes.len(), 1, |k, _| c[(sf.probes[k], 0)]);
            let mut add = &sf.p * &c_s;
            matmul(add.as_mut(), Accum::Add, &sf.b, &y, -1.0, Par::Seq);
            for (k, &p) in sf.probes.iter().enumerate() {
                rhs[(p, 0)] += add[(k, 0)];
            }
        }
        for i in 0..n_v {
            rhs[(n_p + i, 0)] = b[self.vehicle_offset + i];
        }
        let sol = f.lu.solve(&rhs);
        let mut out = vec![0.0; self.n_dof];
        let v = Mat::from_fn(n_v, 1, |i, _| sol[(n_p + i, 0)]);
        for i in 0..n_v {
            out[self.vehicle_offset + i] = v[(i, 0)];
        }
        // the loads, the rail modes and -S L (the rails' foot motions are w = c - S L)
        let mut loads = Vec::with_capacity(s.len());
        let mut minus_sl = Mat::<f64>::zeros(n_p, 1);
        for (r, s_r) in s.iter().enumerate() {
            let n_pr = s_r.nrows();
            let p_r = sol.as_ref().submatrix(off[r], 0, n_pr, 1);
            let mut l_r = &rw.w[r] * p_r;
            matmul(l_r.as_mut(), Accum::Add, &rw.z_v[r], &v, 1.0, Par::Seq);
            let block = minus_sl.as_mut().submatrix_mut(off[r], 0, n_pr, 1);
            matmul(block, Accum::Replace, s_r, &l_r, -1.0, Par::Seq);
            loads.push(l_r);
        }
        pts.modes_from_loads(n_modes, b, &loads, &mut out);
        // the sleepers
        for (i, sf) in f.subs.iter().enumerate() {
            let r = self.sub_range(i);
            let mut rhs_s = Mat::from_fn(r.len(), 1, |k, _| b[r.start + k]);
            let l_s = Mat::from_fn(sf.probes.len(), 1, |row, _| {
                let (rail, lc) = sf.loads[row / 6];
                loads[rail][(lc + row % 6, 0)]
            });
            // w_k - du_k: the rails' foot motions less the relative ones
            let shift = Mat::from_fn(sf.probes.len(), 1, |row, _| {
                let p = sf.probes[row];
                c[(p, 0)] + minus_sl[(p, 0)] - sol[(p, 0)]
            });
            let bt = sf.b.transpose();
            matmul(rhs_s.as_mut(), Accum::Add, bt, &l_s, 1.0, Par::Seq);
            matmul(rhs_s.as_mut(), Accum::Add, &sf.bt_k, &shift, -1.0, Par::Seq);
            let s_i = sf.lu.solve(&rhs_s);
            for k in 0..r.len() {
                out[r.start + k] = s_i[(k, 0)];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::residual::tests::{constant_table, coupled_table};
    use crate::system::statics::tests::assert_same_step;
    use crate::system::tests::{state, system};

    fn ground(n_v: usize) -> Vec<f64> {
        (0..n_v * n_v)
            .map(|k| if k % (n_v + 1) == 0 { 300.0 } else { 20.0 })
            .collect()
    }

    fn step_with_r(s: &System, d: &[f64], ground: &[f64], b: &[f64]) -> Vec<f64> {
        let pts = s.points();
        let cap = s.capacitance(&pts);
        let mut loc = s.local_tangent(&pts, d, ground, true);
        let rw = loc.residual.take().expect("R's weights");
        let f = s
            .factorise_points_residual(&pts, &cap, &loc, rw)
            .expect("a regular tangent");
        s.solve_points_residual(&pts, &cap, &f, b)
    }

    /// J x along x by fourth-order central differences of the static residual at d.
    fn tangent_along(s: &System, d: &[f64], ground: &[f64], x: &[f64], h: f64) -> Vec<f64> {
        let n = s.n_dof();
        let mut ws = s.workspace();
        let (mut y, mut dy) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
        let mut residual = |t: f64| {
            let at: Vec<f64> = d.iter().zip(x).map(|(a, b)| a + t * b).collect();
            s.static_residual(&mut ws, &at, ground, &mut y, &mut dy);
            assert!(ws.contacts().iter().all(|c| c.normal_force_n > 0.0));
            dy[n..].to_vec()
        };
        let (p1, m1, p2, m2) = (
            residual(h),
            residual(-h),
            residual(2.0 * h),
            residual(-2.0 * h),
        );
        (0..n)
            .map(|k| (8.0 * (p1[k] - m1[k]) - (p2[k] - m2[k])) / (12.0 * h))
            .collect()
    }

    /// Newton's step with R solves the tangent that finite differences of the static residual
    /// give, on one rail and two: equivalent pads by full blocks across seats and planes (not
    /// symmetric), the head's R reaching several seats, the supports and the ground springs.
    /// FASTSIM is off: its own tangent is a central difference of the law (`contact_law_tangent`,
    /// shared with the modes alone), which misses this test's bar by itself.
    #[test]
    fn the_step_with_r_solves_the_finite_difference_tangent() {
        for rails in [1, 2] {
            let plain = system(rails, |_| 0.0);
            let table = coupled_table(&plain);
            let mut s = system(rails, |_| 0.0).with_residual(table).unwrap();
            s.contact.tangential = None;
            let n = s.n_dof();
            let d = state(&s, 0.4)[..n].to_vec();
            let ground = ground(s.vehicle.n());
            let b: Vec<f64> = (0..n).map(|k| (0.7 * k as f64 + 0.2).sin()).collect();
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let x = step_with_r(&s, &d, &ground, &b);
            // a step of 1e-7 m along x: no support crosses its gap, the difference's truncation
            // (h^4) is far below its round-off, which is about eps times the accelerations over
            // h, measured 5e-7 of b here (growing as 1/h below, 5e-6 at 1e-8 m)
            let largest = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let jx = tangent_along(&s, &d, &ground, &x, 1e-7 / largest);
            let err = (0..n).fold(0.0f64, |m, k| m.max((jx[k] - b[k]).abs()));
            assert!(err <= 2e-5 * scale, "rails={rails}: {err} of {scale}");
            // the tangent of the modes alone misses by far more
            let pts = s.points();
            let cap = s.capacitance(&pts);
            let loc = s.local_tangent(&pts, &d, &ground, false);
            let f = s.factorise_points(&pts, &cap, &loc).unwrap();
            let x0 = s.solve_points(&pts, &f, &b);
            let jx0 = tangent_along(&s, &d, &ground, &x0, 1e-7 / largest);
            let err0 = (0..n).fold(0.0f64, |m, k| m.max((jx0[k] - b[k]).abs()));
            assert!(err0 >= 1e-2 * scale, "rails={rails}: {err0}");
        }
    }

    /// With R zero (the equivalent pads the pads themselves, no head R) the step through the
    /// seats' relative motions is the step of the modes alone, whose small system condenses
    /// the sleepers in the rails' foot motions.
    #[test]
    fn the_step_with_a_zero_r_is_the_step_without_r() {
        for rails in [1, 2] {
            let plain = system(rails, |_| 0.0);
            let table = constant_table(&plain, 1.0, [0.0; 6], 0.0);
            let mut s = system(rails, |_| 0.0).with_residual(table).unwrap();
            let mut plain = plain;
            // rigid rail modes (the shifted pairs): test-only surgery on the built systems
            for r in 0..s.rails.basis.n_modes() {
                if s.rails.basis.harmonic(r) == 0 {
                    s.rails.omega2[r] = 0.0;
                    plain.rails.omega2[r] = 0.0;
                }
            }
            let n = s.n_dof();
            let d = state(&s, 0.4)[..n].to_vec();
            let ground = ground(s.vehicle.n());
            let b: Vec<f64> = (0..n).map(|k| (0.3 * k as f64 - 0.1).cos()).collect();
            let x = step_with_r(&s, &d, &ground, &b);
            let pts = plain.points();
            let cap = plain.capacitance(&pts);
            let loc = plain.local_tangent(&pts, &d, &ground, true);
            let f = plain
                .factorise_points(&pts, &cap, &loc)
                .expect("a regular tangent");
            let y = plain.solve_points(&pts, &f, &b);
            // two formulations of one linear system, each solved by a backward-stable LU:
            // round-off times its condition number, which the rigid rail modes held by the
            // pads alone raise (measured 4e-9 with them, 2e-10 without; both solutions'
            // residuals against the dense tangent are below 1e-3 of b, whose entries are of
            // order 1, against tangent entries of 1e8 and more)
            assert_same_step(&s, &x, &y, 1e-8);
        }
    }
}

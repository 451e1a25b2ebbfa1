//! The tangent of the static problem (docs/model.md section 9) in blocks: the rail points
//! (probes and loads, fixed for a solve), the state-dependent small blocks, and the dense
//! tangent multiplied out from them. `statics.rs` factorises and solves with them.
//!
//! The rail modes meet everything else at a few points only: each rail seat (its pad, and
//! through it the substructure) and each wheel's contact. So the rail block of the tangent is
//! J_qq = D + P W Q^T: D = -diag(omega^2), Q the motion per mode of the "probes" (6 per seat,
//! the head's vertical at each wheel), P the shapes of the "loads" the probes' motions make (6
//! per seat and per wheel), W the small state-dependent weights (-K_pad, the Hertz and creep
//! tangents). The rail rows against the vehicle and the substructures are P times small blocks,
//! their rows against the rail small blocks times Q^T. Newton's linear step eliminates the rail
//! modes through D^-1 and solves a small system over the probe displacements w = Q^T q and the
//! vehicle coordinates, the substructures condensed out of it block by block (each couples only
//! through its seats): the cost grows with the number of seats times the modes, never with the
//! modes squared. The dense tangent (`static_tangent`) is the same blocks multiplied out; its
//! rail-and-vehicle core, the substructures condensed out, is factorised instead where it is
//! the smaller system (a long track with few modes, `points_pay`) or where the small system is
//! singular (to name the free coordinate). With the residual flexibility R the pads couple
//! the seats and the sleepers, and the small system is `tangent_residual.rs`'s, over the seats'
//! relative motions.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, Par};

use super::tangent_residual::ResidualWeights;
use super::workspace::{RailHead, TableHead};
use super::System;
use crate::contact::geometry::WheelLaw;
use crate::contact::hertz::ForceLaw;
use crate::track::coupling::section_matrix;
use crate::track::modal::{Axis, N_AXIS};
use crate::track::pad::Point6;

/// A rail mode with omega^2 this small against the largest is a rigid-ring mode (omega = 0 up
/// to the round-off of the modal analysis): D has no usable inverse there (see `Points`).
const RIGID_OMEGA2: f64 = 1e-12;

/// The rail points of the static tangent (module comment), fixed for a static solve: the seats
/// do not move and the wheels stand at the start position.
pub(super) struct Points {
    /// Per rail: the motion per mode of every probe (n_modes x probes): 6 per seat (the pad's
    /// rail point at the foot), 1 per wheel (the head's vertical at the contact), 1 per rigid
    /// mode.
    pub(super) probe: Vec<Mat<f64>>,
    /// Per rail: the shape of every load (n_modes x loads): 6 per seat (the pad's force and
    /// moment components), 6 per wheel (the head's components, the tangential ones only for
    /// the modes of the creep band, crate::contact::creep_band), 1 per rigid mode.
    pub(super) load: Vec<Mat<f64>>,
    /// Per global seat: its first probe and first load in its rail's matrices.
    pub(super) seat: Vec<(usize, usize)>,
    /// Per wheel: its probe and first load.
    pub(super) wheel: Vec<(usize, usize)>,
    /// Per rail: (probe, load) of each rigid mode.
    pub(super) rigid: Vec<Vec<(usize, usize)>>,
    /// The rigid-ring modes (omega = 0) leave D singular. They are shifted, D' = D - sigma
    /// there, and the shift taken back as one more probe-load pair (the mode itself, weight
    /// +sigma): J_qq = D' + P W Q^T exactly, and the small system holds those modes as
    /// explicit unknowns (their probe displacement is the modal coordinate), so the answer
    /// does not depend on sigma. sigma = the lowest flexible omega^2 keeps their rows on the
    /// scale of the others.
    pub(super) sigma: f64,
    /// D' per rail mode (the same on every rail).
    pub(super) diag: Vec<f64>,
}

impl Points {
    /// The probes' displacements under the rail rows' right-hand side alone,
    /// Q^T D'^-1 b_q rail by rail (b in displacement layout), into the first rows of `out`.
    pub(super) fn probe_rhs(&self, n_modes: usize, b: &[f64], mut out: MatMut<'_, f64>) {
        let (off, _) = self.probe_offsets();
        for (r, probe) in self.probe.iter().enumerate() {
            let rr = r * n_modes;
            let scaled = Mat::from_fn(n_modes, 1, |m, _| b[rr + m] / self.diag[m]);
            let block = out.as_mut().submatrix_mut(off[r], 0, probe.ncols(), 1);
            matmul(
                block,
                Accum::Replace,
                probe.transpose(),
                &scaled,
                1.0,
                Par::Seq,
            );
        }
    }

    /// The rail modes from the rail rows and the loads on each rail: D'^-1 (b_q - P L), into
    /// `out` (displacement layout).
    pub(super) fn modes_from_loads(
        &self,
        n_modes: usize,
        b: &[f64],
        loads: &[Mat<f64>],
        out: &mut [f64],
    ) {
        for (r, load) in self.load.iter().enumerate() {
            let rr = r * n_modes;
            let mut pf = Mat::<f64>::zeros(n_modes, 1);
            matmul(pf.as_mut(), Accum::Replace, load, &loads[r], 1.0, Par::Seq);
            for m in 0..n_modes {
                out[rr + m] = (b[rr + m] - pf[(m, 0)]) / self.diag[m];
            }
        }
    }

    /// Index of each rail's first probe among all probes, and the number of probes.
    pub(super) fn probe_offsets(&self) -> (Vec<usize>, usize) {
        let mut off = Vec::with_capacity(self.probe.len());
        let mut n = 0;
        for p in &self.probe {
            off.push(n);
            n += p.ncols();
        }
        (off, n)
    }
}

/// The state-dependent small blocks of the tangent at one state (module comment).
pub(super) struct Local {
    /// Per wheel: the loads' weights per unit probe (head) displacement (-d(on-wheel)/d(pen.),
    /// 6), per vehicle coordinate (6 x n_v), and the vehicle rows per unit probe displacement
    /// (M^-1 G^T d(on-wheel)/d(pen.), n_v).
    pub(super) wheels: Vec<([f64; 6], Mat<f64>, Vec<f64>)>,
    /// The vehicle rows against the vehicle: M^-1 (dF/dd - K) + M^-1 K_ground (n_v x n_v).
    pub(super) vv: Mat<f64>,
    /// Per substructure: its own block, -diag(omega^2) - the pads - the active supports.
    pub(super) subs: Vec<Mat<f64>>,
    /// With R: its weights (`tangent_residual.rs`), in place of `wheels`.
    pub(super) residual: Option<ResidualWeights>,
}

/// The tangent of the static residual in blocks, multiplied out (the dense route).
pub(super) struct Tangent {
    /// Rail coordinates then vehicle coordinates: (n_r + n_v) square.
    pub(super) core: Mat<f64>,
    /// Per substructure: (its own block, its rows against the rails, the rails' rows against it).
    pub(super) subs: Vec<(Mat<f64>, Mat<f64>, Mat<f64>)>,
}

impl System {
    /// Index of displacement coordinate i in the tangent's core (rails, then vehicle).
    pub(super) fn core_index(&self, i: usize) -> usize {
        let n_r = self.rails.count * self.rails.basis.n_modes();
        if i < n_r {
            i
        } else {
            n_r + i - self.vehicle_offset
        }
    }

    /// The 6 x n_modes motion per rail mode of the section point at height z and position x.
    pub(super) fn point_motion(&self, x_m: f64, z: f64) -> (Mat<f64>, Vec<Axis>) {
        let basis = &self.rails.basis;
        let n = basis.n_modes();
        let mut h = basis.new_harmonics();
        basis.harmonics_at(x_m, &mut h);
        let (mut values, mut derivs) = (vec![[0.0; N_AXIS]; n], vec![[0.0; N_AXIS]; n]);
        basis.shapes(&h, &mut values, &mut derivs);
        let t = section_matrix(z);
        let a = Mat::from_fn(6, n, |c, m| {
            (0..N_AXIS).map(|l| t[c][l] * values[m][l]).sum()
        });
        (a, values)
    }

    /// The pad stiffness as a matrix (6 x 6).
    pub(super) fn pad_matrix(&self) -> Mat<f64> {
        Mat::from_fn(6, 6, |i, j| self.pad.stiffness[i][j])
    }

    /// The motion of substructure seat (i, j) per substructure coordinate (6 x n_q).
    pub(super) fn seat_shapes(&self, i: usize, j: usize) -> Mat<f64> {
        let seat = &self.subs[i].seats[j];
        Mat::from_fn(6, self.subs[i].n_q(), |c, q| seat.shapes[q][c])
    }

    /// The rail's probes and loads (see `Points`).
    pub(super) fn points(&self) -> Points {
        let n_modes = self.rails.basis.n_modes();
        let omega2 = &self.rails.omega2;
        let largest = omega2.iter().fold(0.0f64, |m, w| m.max(w.abs()));
        let is_rigid = |w2: f64| w2.abs() <= RIGID_OMEGA2 * largest;
        let sigma = omega2
            .iter()
            .filter(|w| !is_rigid(**w))
            .fold(f64::INFINITY, |m, w| m.min(w.abs()));
        let sigma = if sigma.is_finite() { sigma } else { 1.0 };
        let rigid_modes: Vec<usize> = (0..n_modes).filter(|&m| is_rigid(omega2[m])).collect();
        let diag: Vec<f64> = omega2
            .iter()
            .map(|&w2| if is_rigid(w2) { -w2 - sigma } else { -w2 })
            .collect();
        let count = self.rails.count;
        let (mut n_probe, mut n_load) = (vec![0usize; count], vec![0usize; count]);
        let mut seat = Vec::with_capacity(self.seat_list.len());
        for &(i, j) in &self.seat_list {
            let r = self.subs[i].seats[j].rail;
            seat.push((n_probe[r], n_load[r]));
            n_probe[r] += 6;
            n_load[r] += 6;
        }
        let mut wheel = Vec::with_capacity(self.vehicle.wheels.len());
        for w in &self.vehicle.wheels {
            wheel.push((n_probe[w.rail], n_load[w.rail]));
            n_probe[w.rail] += 1;
            n_load[w.rail] += 6;
        }
        let mut rigid = vec![vec![]; count];
        for (r, list) in rigid.iter_mut().enumerate() {
            for _ in &rigid_modes {
                list.push((n_probe[r], n_load[r]));
                n_probe[r] += 1;
                n_load[r] += 1;
            }
        }
        let mut probe: Vec<Mat<f64>> = (0..count)
            .map(|r| Mat::zeros(n_modes, n_probe[r]))
            .collect();
        let mut load: Vec<Mat<f64>> = (0..count).map(|r| Mat::zeros(n_modes, n_load[r])).collect();
        let z_foot = -self.rails.foot_below_axis_m;
        for (k, &(i, j)) in self.seat_list.iter().enumerate() {
            let s = &self.subs[i].seats[j];
            let (a, _) = self.point_motion(s.x_m, z_foot);
            let (pc, lc) = seat[k];
            for c in 0..6 {
                for m in 0..n_modes {
                    probe[s.rail][(m, pc + c)] = a[(c, m)];
                    load[s.rail][(m, lc + c)] = a[(c, m)];
                }
            }
        }
        for (w, wh) in self.vehicle.wheels.iter().enumerate() {
            let x = self.rails.basis.wrap(self.start_position_m + wh.offset_x_m);
            let (a_head, values) = self.point_motion(x, self.rails.head_above_axis_m);
            let (pc, lc) = wheel[w];
            for m in 0..n_modes {
                probe[wh.rail][(m, pc)] = values[m][1];
                // the creep forces reach only the modes of their band (crate::contact::creep_band)
                let creep = crate::contact::creep_band::carries_creep(
                    omega2[m],
                    self.contact.creep_max_frequency_hz,
                );
                for c in 0..6 {
                    if c == 2 || creep {
                        load[wh.rail][(m, lc + c)] = a_head[(c, m)];
                    }
                }
            }
        }
        for (r, list) in rigid.iter().enumerate() {
            for (&m, &(pc, lc)) in rigid_modes.iter().zip(list) {
                probe[r][(m, pc)] = 1.0;
                load[r][(m, lc)] = 1.0;
            }
        }
        Points {
            probe,
            load,
            seat,
            wheel,
            rigid,
            sigma,
            diag,
        }
    }

    /// The probe displacements per load, S = Q^T D'^-1 P, per rail (probes x loads): the
    /// only products over all the modes, once per static solve.
    pub(super) fn capacitance(&self, pts: &Points) -> Vec<Mat<f64>> {
        pts.probe
            .iter()
            .zip(&pts.load)
            .map(|(q, p)| {
                let scaled = Mat::from_fn(p.nrows(), p.ncols(), |m, l| p[(m, l)] / pts.diag[m]);
                let mut s = Mat::zeros(q.ncols(), p.ncols());
                matmul(
                    s.as_mut(),
                    Accum::Replace,
                    q.transpose(),
                    &scaled,
                    1.0,
                    Par::Seq,
                );
                s
            })
            .collect()
    }

    /// The small blocks of the static tangent at displacements d (velocities zero). `ground`
    /// is the vehicle's M^-1 K_ground (n_v x n_v, row-major) added to the vehicle rows, or
    /// empty. With `with_r` and R in the system, R's weights in place of the wheels' (the
    /// tangent of the right-hand side with R); otherwise the tangent of the modes alone.
    pub(super) fn local_tangent(
        &self,
        pts: &Points,
        d: &[f64],
        ground: &[f64],
        with_r: bool,
    ) -> Local {
        let n_v = self.vehicle.n();
        let k_pad = self.pad_matrix();
        let mut subs = Vec::with_capacity(self.subs.len());
        for (i, sub) in self.subs.iter().enumerate() {
            let n_q = sub.n_q();
            let mut ss = Mat::<f64>::zeros(n_q, n_q);
            for (r, w2) in sub.omega2.iter().enumerate() {
                ss[(r, r)] -= w2;
            }
            // pads: f = K (A q_rail - B q_sub) on the sleeper
            for j in 0..sub.seats.len() {
                let b = self.seat_shapes(i, j);
                let kb = &k_pad * &b;
                matmul(ss.as_mut(), Accum::Add, b.transpose(), &kb, -1.0, Par::Seq);
            }
            // ground supports: -k c c^T while active
            let q = &d[self.sub_range(i)];
            for s in &sub.supports {
                let c: f64 = s.compression.iter().zip(q).map(|(a, b)| a * b).sum();
                if s.unilateral && c < s.gap_m {
                    continue;
                }
                for (r, &cr) in s.compression.iter().enumerate() {
                    for (t, &ct) in s.compression.iter().enumerate() {
                        ss[(r, t)] -= s.stiffness_n_per_m * cr * ct;
                    }
                }
            }
            subs.push(ss);
        }
        let mut vv = Mat::<f64>::zeros(n_v, n_v);
        let (mut wheels, mut residual) = (vec![], None);
        match (&self.residual, with_r) {
            (Some(table), true) => {
                residual = Some(self.residual_weights(table, pts, d, &mut vv));
            }
            _ => wheels = self.contact_tangent(pts, d, &mut vv),
        }
        // vehicle rows: M^-1 (dF/dd - K d_v) + M^-1 K_ground
        for i in 0..n_v {
            for j in 0..n_v {
                vv[(i, j)] -= self.vehicle.stiffness_entry(i, j);
            }
        }
        let mut column = vec![0.0; n_v];
        for j in 0..n_v {
            for (i, c) in column.iter_mut().enumerate() {
                *c = vv[(i, j)];
            }
            self.vehicle.solve_mass(&mut column);
            for (i, c) in column.iter().enumerate() {
                vv[(i, j)] = *c + ground.get(i * n_v + j).copied().unwrap_or(0.0);
            }
        }
        for (_, _, r_v) in wheels.iter_mut() {
            self.vehicle.solve_mass(r_v);
        }
        for (r_v, _) in residual.iter_mut().flat_map(|r| r.wheels.iter_mut()) {
            self.vehicle.solve_mass(r_v);
        }
        Local {
            wheels,
            vv,
            subs,
            residual,
        }
    }

    /// The contact law's tangent at a wheel carrying `normal` with its motion `u_wheel`:
    /// d(on-wheel)/d(normal) times `k` (the Hertz stiffness makes it per unit penetration, 1
    /// leaves it per unit normal force), and d(on-wheel)/d(wheel yaw u_theta_z). The FASTSIM
    /// forces' parts by central differences of the law.
    pub(super) fn contact_law_tangent(
        &self,
        normal: f64,
        k: f64,
        u_wheel: &Point6,
    ) -> ([f64; 6], [f64; 6]) {
        let hertz = &self.contact.hertz;
        let mut c_p = [0.0, 0.0, k, 0.0, 0.0, 0.0];
        let mut c_y = [0.0; 6];
        if let (Some(fastsim), true) = (&self.contact.tangential, normal > 0.0) {
            let creep_x = -self.vehicle.traction_creepage;
            let creep_y = -(self.vehicle.yaw_angle_rad + u_wheel[5]);
            let forces = |n: f64, cy: f64| -> [f64; 3] {
                let (ax, by) = hertz.semi_axes_m(n);
                let coef = match self.kalker {
                    Some(c) if ax.is_finite() && by.is_finite() => Ok(c),
                    _ => crate::contact::kalker::kalker_coefficients(
                        ax,
                        by,
                        self.contact.poisson_ratio,
                    ),
                };
                let Ok(coef) = coef else { return [0.0; 3] };
                let f = fastsim.forces(
                    ax,
                    by,
                    n,
                    creep_x,
                    cy,
                    0.0,
                    self.contact.shear_modulus_pa,
                    coef,
                    self.contact.friction_coefficient,
                );
                [f.longitudinal_n, f.lateral_n, f.spin_moment_n_m]
            };
            // central differences: relative in N, and in the creepage against the scale
            // at which FASTSIM saturates (~1e-3)
            let h_n = 1e-6 * normal;
            let h_c = 1e-8 + 1e-6 * creep_y.abs();
            let (fn_hi, fn_lo) = (forces(normal + h_n, creep_y), forces(normal - h_n, creep_y));
            let (fc_hi, fc_lo) = (forces(normal, creep_y + h_c), forces(normal, creep_y - h_c));
            for (slot, m) in [0usize, 1, 5].into_iter().zip(0..3) {
                c_p[slot] = k * (fn_hi[m] - fn_lo[m]) / (2.0 * h_n);
                // the lateral creepage is -(yaw angle + u_theta_z)
                c_y[slot] = -(fc_hi[m] - fc_lo[m]) / (2.0 * h_c);
            }
        }
        (c_p, c_y)
    }

    /// The contact law's tangent on the profiles' geometry at wheel w in the static state d
    /// (t = 0, no rates) carrying the vertical force `vertical`, by central differences of the
    /// right-hand side's own contact (`System::profiled_contact`): d(on-wheel)/dQ where it
    /// stands, d(on-wheel)/d(u_y) and d(on-wheel)/d(u_theta_z) at that Q, and the slope of
    /// the lift d(lift)/d(u_y) = side tan(delta) (docs/wheel-rail-geometry.md).
    pub(super) fn profiled_law_tangent(
        &self,
        w: usize,
        d: &[f64],
        vertical: f64,
    ) -> ([f64; 6], [f64; 6], [f64; 6], f64) {
        let mut head = TableHead {
            harmonics: self.rails.basis.new_harmonics(),
            table: self.contact_table.clone(),
            at_m: None,
        };
        let x = self.rails.basis.wrap(self.wheel_position(w, 0.0));
        head.locate(&self.rails.basis, x);
        let q = &d[self.rail_range(self.vehicle.wheels[w].rail)];
        let (rates, vehicle_rates) = (vec![0.0; q.len()], vec![0.0; self.vehicle.n()]);
        let u_wheel = self.vehicle.wheel_motion(w, &d[self.vehicle_range()]);
        let on_wheel = |u: &Point6, vertical: f64| -> Point6 {
            let given = Some((vertical, 0.0));
            let (f, _, _) =
                self.profiled_contact(w, &head, true, 0.0, (q, &rates), &vehicle_rates, u, given);
            f
        };
        let diff = |hi: Point6, lo: Point6, h: f64| -> Point6 {
            std::array::from_fn(|c| (hi[c] - lo[c]) / (2.0 * h))
        };
        let moved = |c: usize, h: f64| {
            let mut u = u_wheel;
            u[c] += h;
            u
        };
        // relative in Q; in the position against the table's 0.1 mm rows, in the yaw against
        // the scale at which FASTSIM saturates (~1e-3)
        let h_q = 1e-6 * vertical.max(1.0);
        let e_q = diff(
            on_wheel(&u_wheel, vertical + h_q),
            on_wheel(&u_wheel, vertical - h_q),
            h_q,
        );
        let h_y = 1e-6;
        let e_y = diff(
            on_wheel(&moved(1, h_y), vertical),
            on_wheel(&moved(1, -h_y), vertical),
            h_y,
        );
        let h_c = 1e-8 + 1e-6 * (self.vehicle.yaw_angle_rad + u_wheel[5]).abs();
        let e_yaw = diff(
            on_wheel(&moved(5, h_c), vertical),
            on_wheel(&moved(5, -h_c), vertical),
            h_c,
        );
        let (_, p) = self.contact_point(w, &head, q, &u_wheel);
        (e_q, e_y, e_yaw, p.side * p.sin / p.cos)
    }

    /// The wheel-rail contact's part of the tangent, in force units: per wheel (the loads'
    /// weights per probe displacement, per vehicle coordinate, G^T d(on-wheel)/d(pen.)), and
    /// its vehicle-vehicle part added to `vv`.
    pub(super) fn contact_tangent(
        &self,
        pts: &Points,
        d: &[f64],
        vv: &mut Mat<f64>,
    ) -> Vec<([f64; 6], Mat<f64>, Vec<f64>)> {
        let vr = self.vehicle_range();
        let mut out = Vec::with_capacity(self.vehicle.wheels.len());
        for w in 0..self.vehicle.wheels.len() {
            let wheel = &self.vehicle.wheels[w];
            let x_unwrapped = self.start_position_m + wheel.offset_x_m;
            let rr = self.rail_range(wheel.rail);
            let (pc, _) = pts.wheel[w];
            let head = pts.probe[wheel.rail].col(pc);
            let u_rail_z: f64 = d[rr].iter().zip(head.iter()).map(|(q, v)| q * v).sum();
            let u_wheel = self.vehicle.wheel_motion(w, &d[vr.clone()]);
            let mut penetration = (u_rail_z + self.rail_profiles[wheel.rail].at(x_unwrapped))
                - (u_wheel[2] - self.wheel_profiles[w].at(0.0));
            let mut hertz = WheelLaw::from(self.contact.hertz);
            // with the profiles: the wheel's vertical law (both patches' in two-point contact,
            // the second's gap that of the lifts) and lift where it stands (its lateral
            // coupling is left to Newton's residual, which has it)
            let point = self.contact.geometry.get(w).map(|g| g.at(u_wheel[1]));
            if let Some(p) = &point {
                penetration += p.lift_m;
                let second = self.contact.geometry[w].second_at(u_wheel[1]);
                hertz = self.wheel_law(p, second.as_ref().map(|p2| (p2, p.lift_m - p2.lift_m)));
            }
            let (normal, k) = (
                hertz.force_n(penetration),
                hertz.stiffness_n_per_m(penetration),
            );
            // d(on_wheel)/d(penetration) and d(on_wheel)/d(wheel yaw u_theta_z), and with the
            // profiles d(on_wheel)/d(u_y), which the lift's slope couples to the penetration
            let (c_p, c_y, c_lat) = match &point {
                None => {
                    let (c_p, c_y) = self.contact_law_tangent(normal, k, &u_wheel);
                    (c_p, c_y, [0.0; 6])
                }
                Some(_) => {
                    let (e_q, e_y, e_yaw, slope) = self.profiled_law_tangent(w, d, normal);
                    let c_p: Point6 = std::array::from_fn(|c| k * e_q[c]);
                    (c_p, e_yaw, std::array::from_fn(|c| e_y[c] + slope * c_p[c]))
                }
            };
            let att = &wheel.attachment;
            let n_v = att.len();
            let dot6 = |a: &[f64; 6], b: &[f64; 6]| -> f64 { (0..6).map(|c| a[c] * b[c]).sum() };
            // penetration per coordinate: +w_z of the rail (the probe), -u_z of the wheel;
            // wheel yaw u_theta_z; the wheel's u_y
            let pen_v: Vec<f64> = att.iter().map(|g| -g[2]).collect();
            let yaw_v: Vec<f64> = att.iter().map(|g| g[5]).collect();
            let lat_v: Vec<f64> = att.iter().map(|g| g[1]).collect();
            // on the vehicle: G^T on_wheel
            let mut r_v = vec![0.0; n_v];
            for i in 0..n_v {
                let (g, h) = (dot6(&att[i], &c_p), dot6(&att[i], &c_y));
                r_v[i] = g;
                for kk in 0..n_v {
                    vv[(i, kk)] += g * pen_v[kk] + h * yaw_v[kk];
                }
                if point.is_some() {
                    let l = dot6(&att[i], &c_lat);
                    for kk in 0..n_v {
                        vv[(i, kk)] += l * lat_v[kk];
                    }
                }
            }
            // on the rail: -A_head^T on_wheel, through the wheel's 6 loads
            let weight: [f64; 6] = std::array::from_fn(|c| -c_p[c]);
            let z_v = Mat::from_fn(6, n_v, |c, kk| match point {
                None => -(c_p[c] * pen_v[kk] + c_y[c] * yaw_v[kk]),
                Some(_) => -(c_p[c] * pen_v[kk] + c_y[c] * yaw_v[kk] + c_lat[c] * lat_v[kk]),
            });
            out.push((weight, z_v, r_v));
        }
        out
    }

    /// The tangent multiplied out from its blocks (the dense route, n_dof^2 memory).
    pub(super) fn dense_tangent(&self, pts: &Points, loc: &Local) -> Tangent {
        let n_modes = self.rails.basis.n_modes();
        let n_r = self.rails.count * n_modes;
        let n_v = self.vehicle.n();
        let k_pad = self.pad_matrix();
        let minus_k = Mat::from_fn(6, 6, |i, j| -k_pad[(i, j)]);
        let mut core = Mat::<f64>::zeros(n_r + n_v, n_r + n_v);
        for rail in 0..self.rails.count {
            let rr = rail * n_modes;
            for (m, w2) in self.rails.omega2.iter().enumerate() {
                core[(rr + m, rr + m)] = -w2;
            }
            // P W, one column per probe (the rigid modes' pairs only undo the shift of D')
            let (probe, load) = (&pts.probe[rail], &pts.load[rail]);
            let mut pw = Mat::<f64>::zeros(n_modes, probe.ncols());
            for (k, &(i, j)) in self.seat_list.iter().enumerate() {
                if self.subs[i].seats[j].rail != rail {
                    continue;
                }
                let (pc, lc) = pts.seat[k];
                let block = pw.as_mut().submatrix_mut(0, pc, n_modes, 6);
                let shapes = load.as_ref().submatrix(0, lc, n_modes, 6);
                matmul(block, Accum::Add, shapes, &minus_k, 1.0, Par::Seq);
            }
            for (w, wheel) in self.vehicle.wheels.iter().enumerate() {
                if wheel.rail != rail {
                    continue;
                }
                let (pc, lc) = pts.wheel[w];
                let (weight, z_v, r_v) = &loc.wheels[w];
                for (c, wc) in weight.iter().enumerate() {
                    for m in 0..n_modes {
                        pw[(m, pc)] += load[(m, lc + c)] * wc;
                    }
                }
                let shapes = load.as_ref().submatrix(0, lc, n_modes, 6);
                let block = core.as_mut().submatrix_mut(rr, n_r, n_modes, n_v);
                matmul(block, Accum::Add, shapes, z_v, 1.0, Par::Seq);
                for (i, g) in r_v.iter().enumerate() {
                    for m in 0..n_modes {
                        core[(n_r + i, rr + m)] += g * probe[(m, pc)];
                    }
                }
            }
            let block = core.as_mut().submatrix_mut(rr, rr, n_modes, n_modes);
            matmul(block, Accum::Add, &pw, probe.transpose(), 1.0, Par::Seq);
        }
        for i in 0..n_v {
            for j in 0..n_v {
                core[(n_r + i, n_r + j)] = loc.vv[(i, j)];
            }
        }
        let mut subs = Vec::with_capacity(self.subs.len());
        let mut k = 0;
        for (i, sub) in self.subs.iter().enumerate() {
            let n_q = sub.n_q();
            let mut sr = Mat::<f64>::zeros(n_q, n_r);
            let mut rs = Mat::<f64>::zeros(n_r, n_q);
            for j in 0..sub.seats.len() {
                let rail = sub.seats[j].rail;
                let (pc, lc) = pts.seat[k];
                k += 1;
                let b = self.seat_shapes(i, j);
                let kb = &k_pad * &b;
                let btk = b.transpose() * &k_pad;
                let a = pts.probe[rail].as_ref().submatrix(0, pc, n_modes, 6);
                let block = sr.as_mut().submatrix_mut(0, rail * n_modes, n_q, n_modes);
                matmul(block, Accum::Add, &btk, a.transpose(), 1.0, Par::Seq);
                let shapes = pts.load[rail].as_ref().submatrix(0, lc, n_modes, 6);
                let block = rs.as_mut().submatrix_mut(rail * n_modes, 0, n_modes, n_q);
                matmul(block, Accum::Add, shapes, &kb, 1.0, Par::Seq);
            }
            subs.push((loc.subs[i].clone(), sr, rs));
        }
        Tangent { core, subs }
    }

    /// The static tangent at displacements d as one dense matrix (n_dof x n_dof, row-major):
    /// d(accelerations)/d(displacements) at v = 0 in the quasi-static problem, without the
    /// ground springs' preload. The modes alone: with R the static solve takes R's tangent
    /// through its small system (`tangent_residual.rs`), which this leaves out.
    pub fn static_tangent(&self, d: &[f64]) -> Vec<f64> {
        let n = self.n_dof;
        let pts = self.points();
        let t = self.dense_tangent(&pts, &self.local_tangent(&pts, d, &[], false));
        let mut out = vec![0.0; n * n];
        let core_dofs: Vec<usize> = (0..self.rails.count * self.rails.basis.n_modes())
            .chain(self.vehicle_range())
            .collect();
        for &i in &core_dofs {
            for &j in &core_dofs {
                out[i * n + j] = t.core[(self.core_index(i), self.core_index(j))];
            }
        }
        let n_r = self.rails.count * self.rails.basis.n_modes();
        for (s, (ss, sr, rs)) in t.subs.iter().enumerate() {
            let r = self.sub_range(s);
            for a in 0..r.len() {
                for b in 0..r.len() {
                    out[(r.start + a) * n + r.start + b] = ss[(a, b)];
                }
                for m in 0..n_r {
                    out[(r.start + a) * n + m] = sr[(a, m)];
                    out[m * n + r.start + a] = rs[(m, a)];
                }
            }
        }
        out
    }
}

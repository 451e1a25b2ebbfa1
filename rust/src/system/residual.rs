//! The right-hand side's pads and normal contact with the residual flexibility R of the
//! truncated rail modes (docs/residual-flexibility.md, `crate::track::residual`).
//!
//! Every seat's relative foot motion du_k (rail modes minus sleeper) gives the equivalent pads'
//! forces F0 = K_eff du + C_eff du'. A wheel's upward unit force at the head moves the foot of
//! seat k by r_wk (R between head and foot), so its normal force N_w adds -N_w r_w to the
//! foot motions and F = F0 - sum_w N_w K_eff r_w. Its head moves by the modes, by R times its
//! own and the other wheels' forces and by R times the pad forces, so the penetration is
//! delta = delta1 - C N with delta1_w = delta0_w - sum_k r_wk . F0_k and
//! C_ww' = R_hh(x_w - x_w') - r_w . K_eff r_w' (wheels on one rail). The Hertz law with it is
//! solved in every evaluation (never lagged). The contact force's rate does not reach the
//! pads' damping through R (the pads' C_eff acts on du' alone): the rate is what this
//! evaluation solves for.
//!
//! The table is part of the immutable model (`System`); everything an evaluation writes is in
//! `ResidualScratch`, inside the `Workspace`.

use super::workspace::{RailHead, TableHead};
use super::System;
use crate::contact::geometry::WheelLaw;
use crate::contact::hertz::{ForceLaw, HertzLaw};
use crate::track::coupling::PlanScratch;
use crate::track::pad::{axis_force, section_point, Point6};
use crate::track::residual::{solve_normal_forces, Residual};

/// The scratch of one evaluation with R, allocated once per workspace.
#[derive(Clone, Debug)]
pub struct ResidualScratch {
    du: Vec<Point6>,
    du_rate: Vec<Point6>,
    /// The pad force on the sleeper at every seat (this workspace's last evaluation).
    pub(super) seat_force: Vec<Point6>,
    /// Per wheel: the seats its head force reaches, with r_wk.
    pub(super) near: Vec<Vec<(usize, Point6)>>,
    /// The seats that may be within reach of one wheel (`System::seats_in_reach`).
    window: Vec<usize>,
    /// Per wheel: its position on the ring when `near`, `kr` and `compliance` were last
    /// computed (NaN before the first evaluation).
    positions: Vec<f64>,
    /// Per wheel: K_eff r_w over every seat, and the seats it is nonzero at.
    pub(super) kr: Vec<Vec<Point6>>,
    pub(super) kr_seats: Vec<Vec<usize>>,
    delta0: Vec<f64>,
    delta1: Vec<f64>,
    pub(super) compliance: Vec<f64>,
    pub(super) delta: Vec<f64>,
    work: Vec<f64>,
    /// Per wheel: (its normal force, its rail's total vertical displacement at the contact).
    pub(super) normal: Vec<(f64, f64)>,
    /// Per wheel: its vertical Hertz law (the contact's own with the profiles' geometry).
    /// Both patches' in two-point contact, over the first's approach.
    pub(super) laws: Vec<WheelLaw>,
    /// Evaluations whose contact Newton did not reach round-off in 50 iterations.
    pub(super) newton_failures: u64,
}

impl ResidualScratch {
    pub(super) fn new(n_seats: usize, n_wheels: usize, hertz: HertzLaw) -> Self {
        ResidualScratch {
            laws: vec![WheelLaw::from(hertz); n_wheels],
            du: vec![[0.0; 6]; n_seats],
            du_rate: vec![[0.0; 6]; n_seats],
            seat_force: vec![[0.0; 6]; n_seats],
            near: vec![Vec::with_capacity(n_seats); n_wheels],
            window: Vec::with_capacity(n_seats),
            positions: vec![f64::NAN; n_wheels],
            kr: vec![vec![[0.0; 6]; n_seats]; n_wheels],
            kr_seats: vec![Vec::with_capacity(n_seats); n_wheels],
            delta0: vec![0.0; n_wheels],
            delta1: vec![0.0; n_wheels],
            compliance: vec![0.0; n_wheels * n_wheels],
            delta: vec![0.0; n_wheels],
            work: Vec::with_capacity(n_wheels * n_wheels + n_wheels),
            normal: vec![(0.0, 0.0); n_wheels],
            newton_failures: 0,
        }
    }
}

fn dot6(a: &Point6, b: &Point6) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl System {
    /// Into `out`, in their global order: the seats of `rail` whose distance to x on the ring
    /// may be below `reach` (all that are, and perhaps a few just beyond), from a window of
    /// the rail's seats sorted along the ring (a binary search for each end).
    fn seats_in_reach(&self, rail: usize, x: f64, reach: f64, out: &mut Vec<usize>) {
        out.clear();
        let sorted = &self.seats_by_x[rail];
        let length = self.length_m();
        // the window is wider by far more than the rounding of the positions in [0, L)
        let half = reach + 1e-9 * length;
        if 2.0 * half >= length {
            out.extend(sorted.iter().map(|&(_, k)| k));
        } else {
            let x = x.rem_euclid(length);
            // the window and its images a turn either way, disjoint on [0, L)
            for shift in [-length, 0.0, length] {
                let (lo, hi) = (x - half + shift, x + half + shift);
                let a = sorted.partition_point(|&(p, _)| p < lo);
                let b = sorted.partition_point(|&(p, _)| p <= hi).max(a);
                out.extend(sorted[a..b].iter().map(|&(_, k)| k));
            }
        }
        out.sort_unstable();
    }

    /// The pads of every seat and the normal force of every wheel with R: adds the pad forces
    /// to the rail and substructure modal forces and leaves each wheel's normal force and rail
    /// displacement in `scratch.normal` for `wheel_contacts`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn residual_pads_and_normals(
        &self,
        table: &Residual,
        scratch: &mut ResidualScratch,
        plan: &mut PlanScratch,
        head: &mut TableHead,
        t: f64,
        d: &[f64],
        v: &[f64],
        force: &mut [f64],
    ) {
        let state = scratch;
        let z_foot = -self.rails.foot_below_axis_m;
        let n_modes = self.rails.basis.n_modes();
        // 1. relative foot motions (the grid seats through the transforms, the others one by
        // one) and the equivalent pads' forces without the contact
        self.plan.grid_foot_motions(
            plan,
            n_modes,
            z_foot,
            d,
            v,
            &mut state.du,
            &mut state.du_rate,
        );
        for &k in self.plan.general_seats() {
            let (i, j) = self.seat_list[k];
            let sub = &self.subs[i];
            let rr = self.rail_range(sub.seats[j].rail);
            let (a, a_rate) = self.seat_tables[k].gather2(&d[rr.clone()], &v[rr]);
            let (u, ur) = (section_point(&a, z_foot), section_point(&a_rate, z_foot));
            let sr = self.sub_range(i);
            let (s, sv) = (
                sub.seat_motion(j, &d[sr.clone()]),
                sub.seat_motion(j, &v[sr]),
            );
            state.du[k] = std::array::from_fn(|m| u[m] - s[m]);
            state.du_rate[k] = std::array::from_fn(|m| ur[m] - sv[m]);
        }
        table.pad_forces(&state.du, &state.du_rate, &mut state.seat_force);

        // 2. each wheel's reach over the seats, delta1 and K_eff r_w
        let n_w = self.vehicle.wheels.len();
        let vr = self.vehicle_offset..self.n_dof;
        let length = self.length_m();
        let end = table.end_m();
        // a distance between two points within a turn or two of the ring, brought into
        // [-L/2, L/2) by whole turns (no division: this runs per seat and wheel)
        let wrap = |mut x: f64| {
            while x >= 0.5 * length {
                x -= length;
            }
            while x < -0.5 * length {
                x += length;
            }
            x
        };
        let speed = self.speed_m_per_s;
        // the wheels' reach over the seats, K_eff r and the compliance depend on the wheels'
        // places alone: kept where every wheel stands where it stood at the last evaluation
        // (RK4's two middle stages, the static solves), the same numbers without the work
        let placed = (0..n_w)
            .all(|w| state.positions[w] == self.rails.basis.wrap(self.wheel_position(w, t)));
        for w in 0..n_w {
            let wheel = &self.vehicle.wheels[w];
            let x_unwrapped = self.wheel_position(w, t);
            let x = self.rails.basis.wrap(x_unwrapped);
            let rr = wheel.rail * n_modes..(wheel.rail + 1) * n_modes;
            head.locate(&self.rails.basis, x);
            let u_wheel = self.vehicle.wheel_motion(w, &d[vr.clone()]);
            let (u_rail_z, delta0) = if self.contact.geometry.is_empty() {
                let u_rail_z = head.vertical(&self.rails.basis, &d[rr]);
                let rolled = speed * t * (1.0 + self.vehicle.traction_creepage);
                let delta0 = (u_rail_z + self.rail_profiles[wheel.rail].at(x_unwrapped))
                    - (u_wheel[2] - self.wheel_profiles[w].at(rolled));
                (u_rail_z, delta0)
            } else {
                // R's vertical compliance acts at the contact point's place along the rail, its
                // vertical force taken at the rail's centre line (docs/wheel-rail-geometry.md)
                let q = &d[rr];
                // in two-point contact R moves the rail under both patches alike: the wheel's
                // law is both patches', the second's approach the first's minus their gap
                let (lateral, p) = self.contact_point(w, head, q, &u_wheel);
                let (u_rail_z, approach) = self.profiled_approach(w, head, t, q, &u_wheel, &p);
                let second = self.contact.geometry[w].second_at(lateral).map(|p2| {
                    let (_, approach2) = self.profiled_approach(w, head, t, q, &u_wheel, &p2);
                    (p2, approach - approach2)
                });
                state.laws[w] = self.wheel_law(&p, second.as_ref().map(|(p2, g)| (p2, *g)));
                (u_rail_z, approach)
            };
            if !placed {
                let near = &mut state.near[w];
                near.clear();
                // the seats in reach, in their global order (the order of every sum over them)
                self.seats_in_reach(wheel.rail, x, end, &mut state.window);
                for &k in &state.window {
                    let (i, j) = self.seat_list[k];
                    let seat = &self.subs[i].seats[j];
                    let dist = wrap(seat.x_m - x);
                    if dist.abs() < end {
                        near.push((k, table.foot_per_head(dist)));
                    }
                }
                for &k in &state.kr_seats[w] {
                    state.kr[w][k] = [0.0; 6];
                }
                state.kr_seats[w].clear();
                let (kr, seats) = (&mut state.kr[w], &mut state.kr_seats[w]);
                table.add_stiffness_times(near, kr, |k| seats.push(k));
                seats.sort_unstable();
                seats.dedup();
                state.positions[w] = x;
            }
            state.delta0[w] = delta0;
            state.delta1[w] = delta0
                - state.near[w]
                    .iter()
                    .map(|(k, r)| dot6(r, &state.seat_force[*k]))
                    .sum::<f64>();
            // the rail's vertical displacement from the modes (the R part follows the solve)
            state.normal[w] = (0.0, u_rail_z);
        }
        // 3. the wheels' compliance and the implicit Hertz law
        for a in (0..n_w).filter(|_| !placed) {
            for b in 0..n_w {
                let (ra, rb) = (self.vehicle.wheels[a].rail, self.vehicle.wheels[b].rail);
                let mut c = 0.0;
                if ra == rb {
                    let xa = self.rails.basis.wrap(self.wheel_position(a, t));
                    let xb = self.rails.basis.wrap(self.wheel_position(b, t));
                    c = table.head_per_head(wrap(xa - xb));
                    for (k, r) in &state.near[a] {
                        c -= dot6(r, &state.kr[b][*k]);
                    }
                }
                state.compliance[a * n_w + b] = c;
            }
        }
        // the scalar Newton reaches round-off in a few iterations (docs/residual-flexibility.md);
        // a failure is counted, not hidden
        let converged = solve_normal_forces(
            &state.laws,
            &state.delta1,
            &state.compliance,
            &mut state.delta,
            &mut state.work,
        );
        if !converged {
            state.newton_failures += 1;
        }
        // 4. the pad forces with the contact's part, onto the substructures and the rails
        for w in 0..n_w {
            let n = state.laws[w].force_n(state.delta[w]);
            for &k in &state.kr_seats[w] {
                let (f, kr) = (&mut state.seat_force[k], &state.kr[w][k]);
                for m in 0..6 {
                    f[m] -= n * kr[m];
                }
            }
            state.normal[w].0 = n;
            // the rail's total vertical displacement at the contact: the modes' plus R's,
            // which is what the penetration gained over delta0
            state.normal[w].1 += state.delta[w] - state.delta0[w];
        }
        self.plan
            .grid_foot_forces(plan, n_modes, z_foot, &state.seat_force, force);
        for &k in self.plan.general_seats() {
            let (i, j) = self.seat_list[k];
            let sub = &self.subs[i];
            let f = state.seat_force[k];
            sub.add_seat_force(j, &f, &mut force[self.sub_range(i)]);
            let minus: Point6 = std::array::from_fn(|m| -f[m]);
            let rr = self.rail_range(sub.seats[j].rail);
            self.seat_tables[k].scatter(&axis_force(&minus, z_foot), &mut force[rr]);
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::system::tests::{state, system};
    use crate::track::residual::PadBlock;

    /// A table constant over |d| < `end_m` (cubic Hermite reads constants exactly): the foot
    /// motion `r` at every seat in reach per unit head force, the head's own `c`; and the
    /// system's own pad at every seat, alone (R between the feet taken as zero, so the
    /// equivalent pads are the pads themselves).
    pub(in crate::system) fn constant_table(s: &System, end_m: f64, r: Point6, c: f64) -> Residual {
        let n = 41;
        let d: Vec<f64> = (0..n)
            .map(|i| -end_m + 2.0 * end_m * i as f64 / (n - 1) as f64)
            .collect();
        let blocks = (0..s.n_seats())
            .map(|k| PadBlock {
                row: k,
                col: k,
                stiffness: s.pad.stiffness,
                damping: s.pad.damping,
            })
            .collect();
        Residual::new(
            d,
            vec![r; n],
            vec![[0.0; 6]; n],
            vec![c; n],
            vec![0.0; n],
            blocks,
            s.n_seats(),
        )
        .unwrap()
    }

    /// With R zero the path through R is the plain right-hand side: the pads seat by seat
    /// against the seat-grid transforms, the explicit Hertz law against the solved one.
    #[test]
    fn a_zero_residual_gives_the_plain_right_hand_side() {
        for rails in [1, 2] {
            let plain = system(rails, |_| 0.0);
            let table = constant_table(&plain, 1.0, [0.0; 6], 0.0);
            let with_r = system(rails, |_| 0.0).with_residual(table).unwrap();
            assert!(with_r.has_residual() && !plain.has_residual());
            let (mut wa, mut wb) = (plain.workspace(), with_r.workspace());
            let n = plain.n_dof();
            for (seed, t) in [(0.3, 0.0), (-2.2, 0.5)] {
                let y = state(&plain, seed);
                let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
                plain.evaluate(&mut wa, t, &y, &mut a);
                with_r.evaluate(&mut wb, t, &y, &mut b);
                // round-off of the seat sums taken in another order (transforms against seat
                // by seat), relative to the largest acceleration
                let scale = a[n..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for k in n..2 * n {
                    assert!((a[k] - b[k]).abs() <= 1e-12 * scale, "rails={rails} k={k}");
                }
                for (ca, cb) in wa.contacts().iter().zip(wb.contacts()) {
                    assert_eq!(ca.normal_force_n, cb.normal_force_n);
                    assert_eq!(ca.rail_displacement_m, cb.rail_displacement_m);
                }
                for k in 0..plain.n_seats() {
                    let (fa, fb) = (plain.pad_force(&wa, k, &y), with_r.pad_force(&wb, k, &y));
                    for m in 0..6 {
                        assert!(
                            (fa[m] - fb[m]).abs() <= 1e-9 * (1.0 + fa[m].abs()),
                            "{k} {m}"
                        );
                    }
                }
                assert_eq!(wb.contact_solve_failures(), 0);
            }
        }
    }

    /// A table that couples every seat to the seats of its rail within 1.3 m (two bays) by
    /// full blocks, and a head whose R reaches the seats within 1.5 m with every component.
    pub(in crate::system) fn coupled_table(s: &System) -> Residual {
        let (n, end) = (61, 1.5);
        let d: Vec<f64> = (0..n)
            .map(|i| -end + 2.0 * end * i as f64 / (n - 1) as f64)
            .collect();
        let bell = |x: f64| (1.0 - (x / end).powi(2)).powi(2);
        let foot: Vec<Point6> = d
            .iter()
            .map(|&x| std::array::from_fn(|m| 1e-10 * bell(x) * (1.0 + 0.3 * m as f64 + x)))
            .collect();
        let head: Vec<f64> = d.iter().map(|&x| 2e-10 * bell(x)).collect();
        let mut blocks = vec![];
        for k in 0..s.n_seats() {
            for j in 0..s.n_seats() {
                let ((ik, jk), (ij, jj)) = (s.seat_list[k], s.seat_list[j]);
                let (a, b) = (&s.subs[ik].seats[jk], &s.subs[ij].seats[jj]);
                let dist = (a.x_m - b.x_m).abs();
                if a.rail != b.rail || dist.min(s.length_m() - dist) > 1.3 {
                    continue;
                }
                let scale = if k == j { 1.0 } else { -0.2 / (1.0 + dist) };
                let mut stiffness = s.pad.stiffness;
                let mut damping = s.pad.damping;
                for r in 0..6 {
                    for c in 0..6 {
                        let cross = 1.0 + 0.1 * ((r * 5 + c * 3 + k + 2 * j) % 7) as f64;
                        stiffness[r][c] = scale * (stiffness[r][c] + 1e6 * cross);
                        damping[r][c] = scale * (damping[r][c] + 1e2 * cross);
                    }
                }
                blocks.push(PadBlock {
                    row: k,
                    col: j,
                    stiffness,
                    damping,
                });
            }
        }
        let zero = vec![[0.0; 6]; n];
        Residual::new(d, foot, zero, head, vec![0.0; n], blocks, s.n_seats()).unwrap()
    }

    /// With R the grid seats' foot motions come from the seat-grid transforms and their forces
    /// go back through them; that path against every seat through its own shape table, on one
    /// rail and two, all seats on the grid and some off it.
    #[test]
    fn the_grid_path_with_r_is_the_seat_by_seat_path() {
        let shifted = |j: usize| if j % 4 == 1 { 0.037 } else { 0.0 };
        for rails in [1, 2] {
            for offset in [&(|_| 0.0) as &dyn Fn(usize) -> f64, &shifted] {
                let build = || {
                    let s = system(rails, offset);
                    let table = coupled_table(&s);
                    s.with_residual(table).unwrap()
                };
                let grid = build();
                let seats = build().with_seats_one_by_one();
                assert!(grid.general_seats() < grid.n_seats());
                assert_eq!(seats.general_seats(), seats.n_seats());
                // two rails on the grid share the transform pass (covered here)
                assert_eq!(grid.plan.foot_twin_rails(), usize::from(rails == 2));
                let (mut wa, mut wb) = (grid.workspace(), seats.workspace());
                let n = grid.n_dof();
                for (seed, t) in [(0.3, 0.0), (1.7, 0.0123), (-2.2, 0.5)] {
                    let y = state(&grid, seed);
                    let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
                    grid.evaluate(&mut wa, t, &y, &mut a);
                    seats.evaluate(&mut wb, t, &y, &mut b);
                    // the same sums over the modes, through FFTs of the slots against one by
                    // one: round-off relative to the largest acceleration (a few ulp times
                    // the modes summed)
                    let scale = b[n..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    for k in n..2 * n {
                        assert!(
                            (a[k] - b[k]).abs() <= 1e-12 * scale,
                            "rails={rails} k={k}: {} {}",
                            a[k],
                            b[k]
                        );
                    }
                    for (ca, cb) in wa.contacts().iter().zip(wb.contacts()) {
                        assert!(cb.normal_force_n > 0.0);
                        let dn = (ca.normal_force_n - cb.normal_force_n).abs();
                        assert!(dn <= 1e-12 * cb.normal_force_n, "{dn}");
                        let du = (ca.rail_displacement_m - cb.rail_displacement_m).abs();
                        assert!(du <= 1e-12 * cb.rail_displacement_m.abs(), "{du}");
                    }
                    let pads: Vec<Point6> = (0..grid.n_seats())
                        .map(|k| seats.pad_force(&wb, k, &y))
                        .collect();
                    let largest = pads.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                    for (k, fb) in pads.iter().enumerate() {
                        let fa = grid.pad_force(&wa, k, &y);
                        for m in 0..6 {
                            assert!((fa[m] - fb[m]).abs() <= 1e-12 * largest, "{k} {m}");
                        }
                    }
                }
            }
        }
    }

    /// The window of seats in reach holds every seat of the rail that a scan over all seats
    /// finds within reach, and no other rail's, in the global order: wheels anywhere on the
    /// ring and just inside a seat's reach, seats on the grid and off it, reaches short and
    /// longer than half the ring.
    #[test]
    fn the_seats_in_reach_hold_those_of_a_full_scan() {
        let shifted = |j: usize| if j % 4 == 1 { 0.037 } else { 0.0 };
        for rails in [1, 2] {
            let s = system(rails, shifted);
            let table = coupled_table(&s);
            let s = s.with_residual(table).unwrap();
            let length = s.length_m();
            let rail_of = |k: usize| {
                let (i, j) = s.seat_list[k];
                (s.subs[i].seats[j].rail, s.subs[i].seats[j].x_m)
            };
            let mut xs: Vec<f64> = (0..400).map(|i| length * i as f64 / 400.0).collect();
            for k in 0..s.n_seats() {
                let x = rail_of(k).1;
                xs.extend([x, x + 1.5 * (1.0 - 1e-15), x - 1.5 * (1.0 - 1e-15)]);
            }
            let mut out = vec![];
            for &x in &xs {
                let x = s.rails.basis.wrap(x);
                for rail in 0..rails {
                    for reach in [0.3, 1.5, 0.6 * length] {
                        s.seats_in_reach(rail, x, reach, &mut out);
                        assert!(out.windows(2).all(|w| w[0] < w[1]), "{x} {reach}");
                        assert!(out.iter().all(|&k| rail_of(k).0 == rail));
                        for k in 0..s.n_seats() {
                            let (r, xk) = rail_of(k);
                            let dist = (xk - x + 0.5 * length).rem_euclid(length) - 0.5 * length;
                            if r == rail && dist.abs() < reach {
                                assert!(out.contains(&k), "{x} {reach}: seat {k}");
                            }
                        }
                    }
                }
            }
        }
    }

    /// An evaluation whose wheels stand where they stood at the last one (the same t) keeps
    /// their reach over the seats: the same numbers to the bit as in a fresh workspace, at the
    /// same t and then at another.
    #[test]
    fn the_wheels_reach_kept_at_the_same_places_gives_the_same_numbers() {
        for rails in [1, 2] {
            let s = system(rails, |_| 0.0);
            let table = coupled_table(&s);
            let s = s.with_residual(table).unwrap();
            let n = s.n_dof();
            let mut kept = s.workspace();
            for (seed, t) in [(0.3, 0.0123), (1.7, 0.0123), (-2.2, 0.0123), (0.9, 0.5)] {
                let y = state(&s, seed);
                let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
                s.evaluate(&mut kept, t, &y, &mut a);
                let mut fresh = s.workspace();
                s.evaluate(&mut fresh, t, &y, &mut b);
                assert_eq!(a, b, "rails={rails} seed={seed}");
                for (ca, cb) in kept.contacts().iter().zip(fresh.contacts()) {
                    assert_eq!(ca.normal_force_n, cb.normal_force_n);
                    assert_eq!(ca.rail_displacement_m, cb.rail_displacement_m);
                }
            }
        }
    }

    /// One wheel whose head force reaches the seats within 1 m by `r` and moves its own head
    /// by `c`: the normal force solves N = f(delta1 - C N) with delta1 = delta0 - sum_k r.F0_k
    /// and C = c - sum_k r.K r (module comment). The root is found here by bisection from the
    /// plain run's penetration and pad forces; the pads then carry F0_k - N K r.
    #[test]
    fn the_implicit_hertz_law_is_the_bisection_root_of_its_closed_form() {
        let plain = system(1, |_| 0.0);
        // a foot that rises and rolls under a downward head force (of the size of the
        // paper's rail: r_z ~ 1e-10 m/N, the head's own ~ a fifth of the Hertz compliance)
        let r = [0.0, 2e-12, 1.0e-10, 3e-11, 0.0, 0.0];
        let c = 2.0e-10;
        let end = 1.0;
        let with_r = system(1, |_| 0.0)
            .with_residual(constant_table(&plain, end, r, c))
            .unwrap();
        let (mut wa, mut wb) = (plain.workspace(), with_r.workspace());
        let n = plain.n_dof();
        let t = 0.0123;
        let y = state(&plain, 1.7);
        let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
        plain.evaluate(&mut wa, t, &y, &mut a);
        with_r.evaluate(&mut wb, t, &y, &mut b);
        let hertz = &plain.contact.hertz;
        let n0 = wa.contacts()[0].normal_force_n;
        assert!(n0 > 0.0);
        let delta0 = hertz.approach_m(n0);
        let x = plain.rails.basis.wrap(plain.wheel_position(0, t));
        let length = plain.length_m();
        let near: Vec<usize> = (0..plain.n_seats())
            .filter(|&k| {
                let (i, j) = plain.seat_list[k];
                let dist = (plain.subs[i].seats[j].x_m - x + 0.5 * length).rem_euclid(length)
                    - 0.5 * length;
                dist.abs() < end
            })
            .collect();
        assert!(near.len() >= 3, "the head reaches several seats");
        let k_pad = plain.pad.stiffness;
        let kr: Point6 = std::array::from_fn(|i| (0..6).map(|j| k_pad[i][j] * r[j]).sum());
        let f0: Vec<Point6> = near.iter().map(|&k| plain.pad_force(&wa, k, &y)).collect();
        let delta1 = delta0 - f0.iter().map(|f| dot6(&r, f)).sum::<f64>();
        let compliance = c - near.len() as f64 * dot6(&r, &kr);
        // bisection on g(N) = N - f(delta1 - C N), increasing in N
        let (mut lo, mut hi) = (0.0, hertz.force_n(delta1));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid - hertz.force_n(delta1 - compliance * mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let expected = 0.5 * (lo + hi);
        let got = wb.contacts()[0].normal_force_n;
        // Newton to round-off against bisection to round-off
        assert!(
            (got - expected).abs() <= 1e-12 * expected,
            "{got} vs {expected}"
        );
        assert!((got / n0 - 1.0).abs() > 1e-3, "R changes the force");
        let delta = delta1 - compliance * got;
        let rail = wb.contacts()[0].rail_displacement_m;
        let rail_modes = wa.contacts()[0].rail_displacement_m;
        assert!((rail - (rail_modes + delta - delta0)).abs() <= 1e-12 * delta0);
        for (&k, f0k) in near.iter().zip(&f0) {
            let f = with_r.pad_force(&wb, k, &y);
            for m in 0..6 {
                let want = f0k[m] - got * kr[m];
                assert!((f[m] - want).abs() <= 1e-9 * (1.0 + want.abs()), "{k} {m}");
            }
        }
    }
}

//! The hot path of the compiled plan: the transforms' fold and unfold, the slots' pad law,
//! the ground supports and the substructures' accelerations. Nothing here allocates; the
//! buffers are the caller's `PlanScratch`.

use super::{
    Analysis, FastPlan, GroupBuffers, PlanScratch, RailGrid, RailScratch, Source, Synthesis, Twin,
};
use crate::track::ballast::support_force;
use crate::track::grid_dft::GridBuffers;
use crate::track::modal::N_AXIS;
use crate::track::pad::{axis_force, section_point, Point6};
use rustfft::num_complex::Complex;

impl Synthesis {
    /// work[at] += k q_mode + c v_mode at both points of every entry.
    #[inline]
    fn apply(&self, q: &[f64], v: &[f64], work: &mut [Complex<f64>]) {
        let n = self.mode.len();
        let (at, coef) = (&self.at[..n], &self.coef[..n]);
        for e in 0..n {
            let (x, y) = (q[self.mode[e]], v[self.mode[e]]);
            let [kp, km, cp, cm] = coef[e];
            let [p, m] = at[e];
            work[p] += kp * x + cp * y;
            work[m] += km * x + cm * y;
        }
    }
}

impl Synthesis {
    /// `apply` for two rails with the same terms, the second's `shift` entries further on:
    /// the same operations in the same order for each rail, one pass over the table.
    #[inline]
    fn apply_twins(&self, q: [&[f64]; 2], v: [&[f64]; 2], shift: usize, work: &mut [Complex<f64>]) {
        let n = self.mode.len();
        let (at, coef) = (&self.at[..n], &self.coef[..n]);
        let ([q0, q1], [v0, v1]) = (q, v);
        for e in 0..n {
            let r = self.mode[e];
            let (x0, y0, x1, y1) = (q0[r], v0[r], q1[r], v1[r]);
            let [kp, km, cp, cm] = coef[e];
            let [p, m] = at[e];
            work[p] += kp * x0 + cp * y0;
            work[m] += km * x0 + cm * y0;
            work[p + shift] += kp * x1 + cp * y1;
            work[m + shift] += km * x1 + cm * y1;
        }
    }
}

impl Analysis {
    /// `apply` for two rails with the same terms (see `Synthesis::apply_twins`).
    #[inline]
    fn apply_twins(&self, out: &[Complex<f64>], shift: usize, f0: &mut [f64], f1: &mut [f64]) {
        let n = self.mode.len();
        let (at, coef) = (&self.at[..n], &self.coef[..n]);
        for e in 0..n {
            let [a, b] = coef[e];
            let [p, m] = at[e];
            let r = self.mode[e];
            let (yp, ym) = (out[p], out[m]);
            f0[r] += (a.re * yp.re + a.im * yp.im) + (b.re * ym.re + b.im * ym.im);
            let (yp, ym) = (out[p + shift], out[m + shift]);
            f1[r] += (a.re * yp.re + a.im * yp.im) + (b.re * ym.re + b.im * ym.im);
        }
    }

    /// f_mode += coef . Y at both points of every entry.
    #[inline]
    fn apply(&self, out: &[Complex<f64>], f: &mut [f64]) {
        let n = self.mode.len();
        let (at, coef) = (&self.at[..n], &self.coef[..n]);
        for e in 0..n {
            let [a, b] = coef[e];
            let [p, m] = at[e];
            let (yp, ym) = (out[p], out[m]);
            f[self.mode[e]] += (a.re * yp.re + a.im * yp.im) + (b.re * ym.re + b.im * ym.im);
        }
    }
}

impl Synthesis {
    /// The transform input of one rail's signals from its modal coordinates (rails `n_modes`
    /// apiece in `d`, `v`): with its twin's in one pass, or nothing where the twin's pass does it.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn apply_rail(
        &self,
        twin: Option<Twin>,
        twin_done: bool,
        rail: usize,
        n_modes: usize,
        d: &[f64],
        v: &[f64],
        work: &mut [Complex<f64>],
    ) {
        match twin {
            _ if twin_done => {}
            Some(t) => self.apply_twins(
                [rail_modes(d, rail, n_modes), rail_modes(d, t.rail, n_modes)],
                [rail_modes(v, rail, n_modes), rail_modes(v, t.rail, n_modes)],
                t.gather_shift,
                work,
            ),
            None => self.apply(
                rail_modes(d, rail, n_modes),
                rail_modes(v, rail, n_modes),
                work,
            ),
        }
    }
}

impl Analysis {
    /// One rail's generalised forces from the transform output, added to `force` (rails
    /// `n_modes` apiece): with its twin's in one pass, or nothing where the twin's pass does it.
    #[inline]
    fn apply_rail(
        &self,
        twin: Option<Twin>,
        twin_done: bool,
        rail: usize,
        n_modes: usize,
        out: &[Complex<f64>],
        force: &mut [f64],
    ) {
        match twin {
            _ if twin_done => {}
            Some(t) => {
                let (f0, f1) = two_rails(force, n_modes, rail, t.rail);
                self.apply_twins(out, t.scatter_shift, f0, f1);
            }
            None => self.apply(out, &mut force[rail * n_modes..(rail + 1) * n_modes]),
        }
    }
}

impl FastPlan {
    /// The gather half of a grid pass: every grid rail's signals synthesised from its modal
    /// coordinates (`modes`: the modes per rail, d and v) into its group's lanes (`terms`
    /// picks a rail's synthesis and its twin, None skips the rail; `lanes` the group's
    /// buffer), then each group's batched transform.
    #[inline]
    fn synthesise(
        &self,
        groups: &mut [GroupBuffers],
        (n_modes, d, v): (usize, &[f64], &[f64]),
        terms: impl Fn(&RailGrid) -> Option<(&Synthesis, Option<Twin>, bool)>,
        lanes: impl Fn(&mut GroupBuffers) -> &mut GridBuffers,
    ) {
        for (rail, rg) in self.rails.iter().enumerate() {
            let Some(rg) = rg else { continue };
            let Some((synthesis, twin, twin_done)) = terms(rg) else {
                continue;
            };
            let work = &mut lanes(&mut groups[rg.group]).data;
            synthesis.apply_rail(twin, twin_done, rail, n_modes, d, v, work);
        }
        for (g, b) in self.groups.iter().zip(groups.iter_mut()) {
            g.dft.transform(lanes(b));
        }
    }

    /// Pad forces of every grid seat: adds to the rail and substructure modal forces
    /// (`n_modes` per rail, substructure coordinates at their places in d, v, force).
    pub fn grid_pads(
        &self,
        scratch: &mut PlanScratch,
        n_modes: usize,
        d: &[f64],
        v: &[f64],
        force: &mut [f64],
    ) {
        // 1. gather: the transform input of g from the modal coordinates, then the values at
        // the slots
        for b in &mut scratch.groups {
            b.gather.zero();
            b.scatter.zero();
        }
        self.synthesise(
            &mut scratch.groups,
            (n_modes, d, v),
            |rg| Some((&rg.synthesis, rg.twin, rg.twin_done)),
            |b| &mut b.gather,
        );
        // 2. the slots: u_s, w, F = g - w on the substructures, h = -T^T F for the rail
        for (rail, rg) in self.rails.iter().enumerate() {
            let Some(rg) = rg else { continue };
            let rs = &mut scratch.rails[rail];
            let group = &mut scratch.groups[rg.group];
            let n_pts = rg.n_pts;
            rg.seat_motions(rs, d, v);
            rs.w.fill(0.0);
            for &(wi, g, k, c) in &rg.pad_w {
                let w = &mut rs.w[wi * n_pts..(wi + 1) * n_pts];
                let u = &rs.u[g * n_pts..(g + 1) * n_pts];
                let ur = &rs.u_rate[g * n_pts..(g + 1) * n_pts];
                for m in 0..n_pts {
                    w[m] += k * u[m] + c * ur[m];
                }
            }
            let gathered = &group.gather;
            // F = g - w per moving row, at every slot
            let n_moving = rg.row_signal.len();
            let f_all = &mut rs.seat_force[..n_moving * n_pts];
            for g in 0..n_moving {
                let f = &mut f_all[g * n_pts..(g + 1) * n_pts];
                match rg.row_signal[g] {
                    Some(sig) => gathered.read(rg.gather_parts[sig], f),
                    None => f.fill(0.0),
                }
                if let Some(wi) = rg.row_w[g] {
                    for (fm, &wm) in f.iter_mut().zip(&rs.w[wi * n_pts..(wi + 1) * n_pts]) {
                        *fm -= wm;
                    }
                }
            }
            // S^T F onto the substructures
            rg.add_seat_forces(f_all, force);
            // h = -T^T F straight into the (zeroed) scatter lanes
            for (terms, &part) in rg.scatter_terms.iter().zip(&rg.scatter_parts) {
                for &(source, coef) in terms {
                    match source {
                        Source::W(wi) => group.scatter.add_scaled(
                            part,
                            coef,
                            &rs.w[wi * n_pts..(wi + 1) * n_pts],
                        ),
                        Source::Gathered(g) => group.scatter.add_scaled_part(
                            part,
                            coef,
                            &group.gather,
                            rg.gather_parts[g],
                        ),
                    }
                }
                if let Some(occupied) = &rg.occupied {
                    group.scatter.clear_where(part, occupied);
                }
            }
        }
        for (g, b) in self.groups.iter().zip(&mut scratch.groups) {
            g.dft.transform(&mut b.scatter);
        }
        for (rail, rg) in self.rails.iter().enumerate() {
            let Some(rg) = rg else { continue };
            let out = &scratch.groups[rg.group].scatter.data;
            rg.analysis
                .apply_rail(rg.twin, rg.twin_done, rail, n_modes, out, force);
        }
    }
}

impl RailGrid {
    /// The substructures' seat motions u_s and u_s' per moving row and slot, into `rs.u` and
    /// `rs.u_rate` ([g * N + slot]).
    #[inline]
    fn seat_motions(&self, rs: &mut RailScratch, d: &[f64], v: &[f64]) {
        let rg = self;
        let n_pts = rg.n_pts;
        rs.u.fill(0.0);
        rs.u_rate.fill(0.0);
        for class in &rg.classes {
            for row in &rg.class_rows[class.rows.clone()] {
                let len = row.len;
                let va = &rg.shape_values[row.at..row.at + len];
                if len == 1 && !row.pair {
                    // one coordinate (a rigid sleeper's bounce): no inner loop
                    let x = va[0];
                    let g = row.g[0] * n_pts..(row.g[0] + 1) * n_pts;
                    let (u, ur) = (&mut rs.u[g.clone()], &mut rs.u_rate[g]);
                    for s in 0..class.count {
                        let slot = class.slot0 + s * class.dslot;
                        let c = class.base0 + s * class.dbase + row.rel;
                        u[slot] += x * d[c];
                        ur[slot] += x * v[c];
                    }
                    continue;
                }
                for s in 0..class.count {
                    let slot = class.slot0 + s * class.dslot;
                    let c = class.base0 + s * class.dbase + row.rel;
                    let (dq, dv) = (&d[c..c + len], &v[c..c + len]);
                    if row.pair {
                        let vb = &rg.shape_values[row.at + len..row.at + 2 * len];
                        let [a0, b0, a1, b1] = dot4(va, vb, dq, dv);
                        rs.u[row.g[0] * n_pts + slot] += a0;
                        rs.u_rate[row.g[0] * n_pts + slot] += b0;
                        rs.u[row.g[1] * n_pts + slot] += a1;
                        rs.u_rate[row.g[1] * n_pts + slot] += b1;
                    } else {
                        let (mut a, mut b) = (0.0, 0.0);
                        for k in 0..len {
                            a += va[k] * dq[k];
                            b += va[k] * dv[k];
                        }
                        rs.u[row.g[0] * n_pts + slot] += a;
                        rs.u_rate[row.g[0] * n_pts + slot] += b;
                    }
                }
            }
        }
    }

    /// +S^T F onto the substructures' forces, from F per moving row and slot
    /// (`f_all[g * N + slot]`).
    #[inline]
    fn add_seat_forces(&self, f_all: &[f64], force: &mut [f64]) {
        let rg = self;
        let n_pts = rg.n_pts;
        for class in &rg.classes {
            for row in &rg.class_rows[class.rows.clone()] {
                let len = row.len;
                let va = &rg.shape_values[row.at..row.at + len];
                let fa = &f_all[row.g[0] * n_pts..(row.g[0] + 1) * n_pts];
                let fb = &f_all[row.g[1] * n_pts..(row.g[1] + 1) * n_pts];
                if len == 1 && !row.pair {
                    let x = va[0];
                    for s in 0..class.count {
                        let slot = class.slot0 + s * class.dslot;
                        force[class.base0 + s * class.dbase + row.rel] += x * fa[slot];
                    }
                    continue;
                }
                for s in 0..class.count {
                    let slot = class.slot0 + s * class.dslot;
                    let c = class.base0 + s * class.dbase + row.rel;
                    let out = &mut force[c..c + len];
                    if row.pair {
                        let vb = &rg.shape_values[row.at + len..row.at + 2 * len];
                        let (xa, xb) = (fa[slot], fb[slot]);
                        for k in 0..len {
                            out[k] += va[k] * xa + vb[k] * xb;
                        }
                    } else {
                        let xa = fa[slot];
                        for k in 0..len {
                            out[k] += va[k] * xa;
                        }
                    }
                }
            }
        }
    }
}

impl FastPlan {
    /// The grid path with the residual flexibility (`compile_feet`), first half: the relative
    /// foot motion du = T(z_foot) a - u_s and its rate at every grid seat, into `du[k]` and
    /// `du_rate[k]` (global seat k); the other seats are left as they are.
    #[allow(clippy::too_many_arguments)]
    pub fn grid_foot_motions(
        &self,
        scratch: &mut PlanScratch,
        n_modes: usize,
        z_foot: f64,
        d: &[f64],
        v: &[f64],
        du: &mut [Point6],
        du_rate: &mut [Point6],
    ) {
        for b in &mut scratch.groups {
            b.foot_gather.zero();
        }
        self.synthesise(
            &mut scratch.groups,
            (n_modes, d, v),
            |rg| {
                rg.feet
                    .as_ref()
                    .map(|f| (&f.synthesis, f.twin, f.twin_done))
            },
            |b| &mut b.foot_gather,
        );
        for (rail, rg) in self.rails.iter().enumerate() {
            let Some(rg) = rg else { continue };
            let Some(feet) = &rg.feet else { continue };
            let rs = &mut scratch.rails[rail];
            rg.seat_motions(rs, d, v);
            let n_pts = rg.n_pts;
            let data = &scratch.groups[rg.group].foot_gather.data;
            for (slot, seat) in rg.slot_seat.iter().enumerate() {
                let Some(k) = *seat else { continue };
                let (mut a, mut a_rate) = ([0.0; N_AXIS], [0.0; N_AXIS]);
                for l in 0..N_AXIS {
                    if let Some(lane) = feet.gather[l] {
                        let z = data[lane * n_pts + slot];
                        (a[l], a_rate[l]) = (z.re, z.im);
                    }
                }
                let (mut u, mut u_rate) =
                    (section_point(&a, z_foot), section_point(&a_rate, z_foot));
                for (g, &row) in rg.moving.iter().enumerate() {
                    u[row] -= rs.u[g * n_pts + slot];
                    u_rate[row] -= rs.u_rate[g * n_pts + slot];
                }
                du[k] = u;
                du_rate[k] = u_rate;
            }
        }
    }

    /// The grid path with the residual flexibility, second half: the pad force `seat_force[k]`
    /// on the sleeper at every grid seat k, +S^T F onto its substructure and -T^T F onto the
    /// rail's modes.
    pub fn grid_foot_forces(
        &self,
        scratch: &mut PlanScratch,
        n_modes: usize,
        z_foot: f64,
        seat_force: &[Point6],
        force: &mut [f64],
    ) {
        for b in &mut scratch.groups {
            b.foot_scatter.zero();
        }
        for (rail, rg) in self.rails.iter().enumerate() {
            let Some(rg) = rg else { continue };
            let Some(feet) = &rg.feet else { continue };
            let rs = &mut scratch.rails[rail];
            let n_pts = rg.n_pts;
            let n_moving = rg.moving.len();
            let f_all = &mut rs.seat_force[..n_moving * n_pts];
            let out = &mut scratch.groups[rg.group].foot_scatter;
            for (slot, seat) in rg.slot_seat.iter().enumerate() {
                let Some(k) = *seat else {
                    for g in 0..n_moving {
                        f_all[g * n_pts + slot] = 0.0;
                    }
                    continue;
                };
                let f = &seat_force[k];
                for (g, &row) in rg.moving.iter().enumerate() {
                    f_all[g * n_pts + slot] = f[row];
                }
                let minus: Point6 = std::array::from_fn(|m| -f[m]);
                let h = axis_force(&minus, z_foot);
                for &(j, part) in &feet.scatter {
                    out.set(part, slot, h[j]);
                }
            }
            rg.add_seat_forces(f_all, force);
        }
        for (g, b) in self.groups.iter().zip(&mut scratch.groups) {
            g.dft.transform(&mut b.foot_scatter);
        }
        for (rail, rg) in self.rails.iter().enumerate() {
            let Some(feet) = rg.as_ref().and_then(|rg| rg.feet.as_ref()) else {
                continue;
            };
            let group = rg.as_ref().expect("grid rail").group;
            let out = &scratch.groups[group].foot_scatter.data;
            feet.analysis
                .apply_rail(feet.twin, feet.twin_done, rail, n_modes, out, force);
        }
    }

    /// Ground supports of every substructure.
    pub fn supports(&self, d: &[f64], v: &[f64], force: &mut [f64]) {
        let b = &self.bank;
        for sp in &b.supports {
            let entries = sp.start..sp.start + sp.len;
            let (coord, value) = (&b.sup_coord[entries.clone()], &b.sup_value[entries]);
            let (mut comp, mut rate) = (0.0, 0.0);
            for (&i, &x) in coord.iter().zip(value) {
                comp += x * d[i];
                rate += x * v[i];
            }
            let f = support_force(sp.stiffness, sp.damping, sp.gap, sp.unilateral, comp, rate);
            if f != 0.0 {
                for (&i, &x) in coord.iter().zip(value) {
                    force[i] -= x * f;
                }
            }
        }
    }

    /// Set the gap of every ground support, in the order `compile_subs` laid them down
    /// (substructure by substructure, each one's supports in order); the caller checks them.
    pub fn set_support_gaps(&mut self, gaps_m: &[f64]) {
        debug_assert_eq!(gaps_m.len(), self.bank.supports.len());
        for (sp, &g) in self.bank.supports.iter_mut().zip(gaps_m) {
            sp.gap = g;
        }
    }

    /// Substructure accelerations q'' = f - omega^2 q - C v.
    pub fn sub_accelerations(&self, d: &[f64], v: &[f64], force: &[f64], dv: &mut [f64]) {
        let b = &self.bank;
        let n = b.omega2.len();
        let range = b.first..b.first + n;
        let (q, qv, f, out) = (
            &d[range.clone()],
            &v[range.clone()],
            &force[range.clone()],
            &mut dv[range],
        );
        let (omega2, damping) = (&b.omega2[..n], &b.damping_diagonal[..n]);
        for r in 0..n {
            out[r] = f[r] - omega2[r] * q[r] - damping[r] * qv[r];
        }
        for (o, n, c) in &b.dense {
            let r = o - b.first..o - b.first + n;
            for k in r.clone() {
                out[k] = f[k] - omega2[k] * q[k];
            }
            faer::linalg::matmul::matmul(
                faer::ColMut::from_slice_mut(&mut out[r.clone()]),
                faer::Accum::Add,
                c,
                faer::ColRef::from_slice(&qv[r]),
                -1.0,
                faer::Par::Seq,
            );
        }
    }
}

/// The modal forces of two rails, disjoint ranges of `force`, in the order asked.
#[inline]
fn two_rails(
    force: &mut [f64],
    n_modes: usize,
    rail: usize,
    other: usize,
) -> (&mut [f64], &mut [f64]) {
    let (lo, hi) = (rail.min(other), rail.max(other));
    let (a, b) = force.split_at_mut(hi * n_modes);
    let (f_lo, f_hi) = (&mut a[lo * n_modes..(lo + 1) * n_modes], &mut b[..n_modes]);
    if rail < other {
        (f_lo, f_hi)
    } else {
        (f_hi, f_lo)
    }
}

/// The modal coordinates of one rail.
#[inline]
fn rail_modes(x: &[f64], rail: usize, n_modes: usize) -> &[f64] {
    &x[rail * n_modes..(rail + 1) * n_modes]
}

/// (a . p, a . q, b . p, b . q) in one pass.
#[inline]
fn dot4(a: &[f64], b: &[f64], p: &[f64], q: &[f64]) -> [f64; 4] {
    let n = a.len();
    let (b, p, q) = (&b[..n], &p[..n], &q[..n]);
    let mut acc = [0.0; 4];
    for k in 0..n {
        acc[0] += a[k] * p[k];
        acc[1] += a[k] * q[k];
        acc[2] += b[k] * p[k];
        acc[3] += b[k] * q[k];
    }
    acc
}

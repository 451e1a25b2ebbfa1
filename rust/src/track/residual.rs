//! The residual flexibility R of the truncated rail modes in the right-hand side
//! (docs/residual-flexibility.md): the pads in series with R as equivalent pads coupling the
//! seats of a rail, the head's R against the seats and the other wheels as tables over the
//! distance, and the Hertz law made implicit by R at the contact, solved by Newton.
//!
//! Python computes everything here once (railcyc.model.residual.kernel_residual_spec); the
//! kernel only applies it.

use crate::contact::hertz::ForceLaw;
#[cfg(test)]
use crate::contact::hertz::HertzLaw;
use crate::error::{KernelError, KernelResult};
use crate::track::pad::Point6;

/// One block of the equivalent pads: the force on the sleeper at seat `row` per relative foot
/// motion (rail minus sleeper) at seat `col`.
#[derive(Clone, Debug)]
pub struct PadBlock {
    pub row: usize,
    pub col: usize,
    pub stiffness: [[f64; 6]; 6],
    pub damping: [[f64; 6]; 6],
}

/// R of the rail head against the seats and the other wheels, over a uniform grid of
/// distances d from `-end_m` to `end_m`, and the equivalent pads.
#[derive(Clone, Debug)]
pub struct Residual {
    first_m: f64,
    step_m: f64,
    end_m: f64,
    /// Foot motion (6) at a seat per unit upward force at the head, at distance
    /// d = x_seat - x_wheel, and its slope in d.
    foot_per_head: Vec<Point6>,
    foot_per_head_slope: Vec<Point6>,
    /// The head's vertical motion per unit vertical head force at d = x - x', and its slope.
    head_per_head: Vec<f64>,
    head_per_head_slope: Vec<f64>,
    /// The blocks by row seat (`rows[k]` indexes `blocks`), and by column seat.
    blocks: Vec<PadBlock>,
    /// What `pad_forces` reads, the blocks row seat by row seat (those of seat k at
    /// `row_start[k]..row_start[k + 1]`, in the order of `rows[k]`): their column seat, and
    /// their columns, the stiffness's six and then the damping's (`[j][i]`, so that a column
    /// times a motion is one vector operation over the six rows).
    row_start: Vec<usize>,
    row_seat: Vec<usize>,
    row_columns: Vec<[[f64; 6]; 12]>,
    /// The same columns two planes to a column where every block keeps to the planes
    /// (`within_planes`), empty otherwise: column p holds the rows 0, 2, 4 of the column 2p and
    /// the rows 1, 3, 5 of the column 2p + 1, the stiffness's three and then the damping's.
    row_planes: Vec<[[f64; 6]; 6]>,
    rows: Vec<Vec<usize>>,
    cols: Vec<Vec<usize>>,
}

/// Whether a block moves each plane by that plane's motions alone: the components 0, 2, 4
/// (axial, vertical, about the lateral axis) and 1, 3, 5 (lateral, about the axial and the
/// vertical axes). A straight rail's R and diagonal pads give such blocks.
fn within_planes(b: &PadBlock) -> bool {
    (0..6).all(|i| {
        (0..6).all(|j| (i + j) % 2 == 0 || (b.stiffness[i][j] == 0.0 && b.damping[i][j] == 0.0))
    })
}

#[inline]
fn hermite(s: f64, h: f64, v0: f64, s0: f64, v1: f64, s1: f64) -> f64 {
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * v0
        + (s3 - 2.0 * s2 + s) * h * s0
        + (-2.0 * s3 + 3.0 * s2) * v1
        + (s3 - s2) * h * s1
}

impl Residual {
    /// Check and build. `distance_m` must be uniform and symmetric about 0; every block's seats
    /// below `n_seats`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        distance_m: Vec<f64>,
        foot_per_head: Vec<Point6>,
        foot_per_head_slope: Vec<Point6>,
        head_per_head: Vec<f64>,
        head_per_head_slope: Vec<f64>,
        blocks: Vec<PadBlock>,
        n_seats: usize,
    ) -> KernelResult<Self> {
        let n = distance_m.len();
        if n < 3 {
            return Err(KernelError::invalid(
                "residual distance_m",
                format!("{n} points"),
                "at least 3",
            ));
        }
        for (name, len) in [
            ("residual foot_per_head", foot_per_head.len()),
            ("residual foot_per_head_slope", foot_per_head_slope.len()),
            ("residual head_per_head", head_per_head.len()),
            ("residual head_per_head_slope", head_per_head_slope.len()),
        ] {
            if len != n {
                return Err(KernelError::Shape {
                    name: name.into(),
                    got: len.to_string(),
                    expected: format!("{n} (one per distance)"),
                });
            }
        }
        let (first, last) = (distance_m[0], distance_m[n - 1]);
        let step = (last - first) / (n - 1) as f64;
        let uniform = distance_m
            .iter()
            .enumerate()
            .all(|(i, &d)| (d - (first + i as f64 * step)).abs() <= 1e-9 * (1.0 + last.abs()));
        if !(step > 0.0 && uniform && (first + last).abs() <= 1e-9 * last.abs()) {
            return Err(KernelError::invalid(
                "residual distance_m",
                format!("{first}..{last} in {n} points"),
                "a uniform grid symmetric about 0",
            ));
        }
        let finite = foot_per_head
            .iter()
            .chain(&foot_per_head_slope)
            .flatten()
            .chain(&head_per_head)
            .chain(&head_per_head_slope)
            .chain(
                blocks
                    .iter()
                    .flat_map(|b| b.stiffness.iter().chain(&b.damping).flatten()),
            )
            .all(|x| x.is_finite());
        if !finite {
            return Err(KernelError::invalid(
                "residual tables",
                "a non-finite entry",
                "finite numbers",
            ));
        }
        let mut rows = vec![vec![]; n_seats];
        let mut cols = vec![vec![]; n_seats];
        for (i, b) in blocks.iter().enumerate() {
            if b.row >= n_seats || b.col >= n_seats {
                return Err(KernelError::invalid(
                    "residual pad_pairs",
                    format!("({}, {})", b.row, b.col),
                    &format!("seat indices below {n_seats}"),
                ));
            }
            rows[b.row].push(i);
            cols[b.col].push(i);
        }
        let mut row_start = vec![0];
        let (mut row_seat, mut row_columns) = (vec![], vec![]);
        for row in &rows {
            for &b in row {
                let blk: &PadBlock = &blocks[b];
                row_seat.push(blk.col);
                row_columns.push(std::array::from_fn(|j| {
                    let m = if j < 6 { &blk.stiffness } else { &blk.damping };
                    std::array::from_fn(|i| m[i][j % 6])
                }));
            }
            row_start.push(row_seat.len());
        }
        let row_planes = if blocks.iter().all(within_planes) {
            let plane = |m: &[[f64; 6]; 6], p: usize| -> [f64; 6] {
                let (e, o) = (2 * p, 2 * p + 1);
                [m[0][e], m[2][e], m[4][e], m[1][o], m[3][o], m[5][o]]
            };
            rows.iter()
                .flatten()
                .map(|&b| {
                    let blk = &blocks[b];
                    std::array::from_fn(|j| {
                        let m = if j < 3 { &blk.stiffness } else { &blk.damping };
                        plane(m, j % 3)
                    })
                })
                .collect()
        } else {
            vec![]
        };
        Ok(Residual {
            first_m: first,
            step_m: step,
            end_m: last,
            foot_per_head,
            foot_per_head_slope,
            head_per_head,
            head_per_head_slope,
            blocks,
            rows,
            cols,
            row_start,
            row_seat,
            row_columns,
            row_planes,
        })
    }

    /// The seats the pad blocks are over.
    pub fn n_seats(&self) -> usize {
        self.rows.len()
    }

    /// The equivalent pads' blocks (each seat against the seats of its band).
    pub fn blocks(&self) -> &[PadBlock] {
        &self.blocks
    }

    /// The reach of the head's R: zero at |d| >= this.
    pub fn end_m(&self) -> f64 {
        self.end_m
    }

    #[inline]
    fn locate(&self, d: f64) -> Option<(usize, f64)> {
        if d.is_nan() || d.abs() >= self.end_m {
            return None;
        }
        let u = (d - self.first_m) / self.step_m;
        let i = (u.floor() as usize).min(self.head_per_head.len() - 2);
        Some((i, u - i as f64))
    }

    /// Foot motion at a seat per unit vertical head force (upwards), d = x_seat - x_wheel.
    #[inline]
    pub fn foot_per_head(&self, d: f64) -> Point6 {
        let Some((i, s)) = self.locate(d) else {
            return [0.0; 6];
        };
        let (v0, v1) = (&self.foot_per_head[i], &self.foot_per_head[i + 1]);
        let (s0, s1) = (
            &self.foot_per_head_slope[i],
            &self.foot_per_head_slope[i + 1],
        );
        std::array::from_fn(|m| hermite(s, self.step_m, v0[m], s0[m], v1[m], s1[m]))
    }

    /// The head's vertical motion per unit vertical head force at distance d.
    #[inline]
    pub fn head_per_head(&self, d: f64) -> f64 {
        let Some((i, s)) = self.locate(d) else {
            return 0.0;
        };
        hermite(
            s,
            self.step_m,
            self.head_per_head[i],
            self.head_per_head_slope[i],
            self.head_per_head[i + 1],
            self.head_per_head_slope[i + 1],
        )
    }

    /// The equivalent pads' forces on the sleepers: out_k = sum_j K_kj du_j + C_kj du'_j.
    /// In AVX2 where the processor has it (the same operations four lanes to a register, so
    /// the same numbers to the bit).
    pub fn pad_forces(&self, du: &[Point6], du_rate: &[Point6], out: &mut [Point6]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, checked just above.
            return unsafe { self.pad_forces_avx2(du, du_rate, out) };
        }
        self.pad_forces_portable(du, du_rate, out)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn pad_forces_avx2(&self, du: &[Point6], du_rate: &[Point6], out: &mut [Point6]) {
        self.pad_forces_portable(du, du_rate, out)
    }

    #[inline(always)]
    fn pad_forces_portable(&self, du: &[Point6], du_rate: &[Point6], out: &mut [Point6]) {
        if self.row_planes.is_empty() {
            self.pad_forces_full(du, du_rate, out)
        } else {
            self.pad_forces_planes(du, du_rate, out)
        }
    }

    /// `pad_forces` over blocks that keep to the planes: the products of `pad_forces_full`
    /// without its zero ones, added in the same order (so the same numbers to the bit).
    #[inline(always)]
    fn pad_forces_planes(&self, du: &[Point6], du_rate: &[Point6], out: &mut [Point6]) {
        for (k, o) in out.iter_mut().enumerate() {
            let blocks = self.row_start[k]..self.row_start[k + 1];
            let (seats, columns) = (&self.row_seat[blocks.clone()], &self.row_planes[blocks]);
            // rows 0, 2, 4 and then 1, 3, 5
            let (mut fk, mut fc) = ([0.0; 6], [0.0; 6]);
            for (&seat, cols) in seats.iter().zip(columns) {
                let (u, ur) = (&du[seat], &du_rate[seat]);
                for p in 0..3 {
                    let (kc, cc) = (&cols[p], &cols[3 + p]);
                    let (x, y) = ([u[2 * p], u[2 * p + 1]], [ur[2 * p], ur[2 * p + 1]]);
                    for i in 0..6 {
                        fk[i] += kc[i] * x[i / 3];
                        fc[i] += cc[i] * y[i / 3];
                    }
                }
            }
            let f: [f64; 6] = std::array::from_fn(|i| fk[i] + fc[i]);
            *o = [f[0], f[3], f[1], f[4], f[2], f[5]];
        }
    }

    /// `pad_forces` over full blocks.
    #[inline(always)]
    fn pad_forces_full(&self, du: &[Point6], du_rate: &[Point6], out: &mut [Point6]) {
        for (k, o) in out.iter_mut().enumerate() {
            let blocks = self.row_start[k]..self.row_start[k + 1];
            let (seats, columns) = (&self.row_seat[blocks.clone()], &self.row_columns[blocks]);
            // the stiffness's part and the damping's apart: two chains of additions
            let (mut fk, mut fc) = ([0.0; 6], [0.0; 6]);
            for (&seat, cols) in seats.iter().zip(columns) {
                let (u, ur) = (&du[seat], &du_rate[seat]);
                for j in 0..6 {
                    let (x, y) = (u[j], ur[j]);
                    let (kc, cc) = (&cols[j], &cols[6 + j]);
                    for i in 0..6 {
                        fk[i] += kc[i] * x;
                        fc[i] += cc[i] * y;
                    }
                }
            }
            *o = std::array::from_fn(|i| fk[i] + fc[i]);
        }
    }

    /// Add K r to `out` over the seats the equivalent pads reach from `r`'s seats, where
    /// `r` holds (seat, 6-vector): out_k += sum_j K_kj r_j. Calls `touch` with every seat it
    /// writes.
    pub fn add_stiffness_times(
        &self,
        r: &[(usize, Point6)],
        out: &mut [Point6],
        mut touch: impl FnMut(usize),
    ) {
        for &(j, ref rj) in r {
            for &b in &self.cols[j] {
                let blk = &self.blocks[b];
                let o = &mut out[blk.row];
                for (i, oi) in o.iter_mut().enumerate() {
                    let kr = &blk.stiffness[i];
                    let mut acc = 0.0;
                    for m in 0..6 {
                        acc += kr[m] * rj[m];
                    }
                    *oi += acc;
                }
                touch(blk.row);
            }
        }
    }

    /// Add K^T r to `out` over the seats the equivalent pads reach from `r`'s seats:
    /// out_j += sum_k K_kj^T r_k, the force's work per motion (r . K du). Calls `touch` with
    /// every seat it writes.
    pub fn add_transposed_stiffness_times(
        &self,
        r: &[(usize, Point6)],
        out: &mut [Point6],
        mut touch: impl FnMut(usize),
    ) {
        for &(k, ref rk) in r {
            for &b in &self.rows[k] {
                let blk = &self.blocks[b];
                let o = &mut out[blk.col];
                for (m, om) in o.iter_mut().enumerate() {
                    let mut acc = 0.0;
                    for (i, ri) in rk.iter().enumerate() {
                        acc += blk.stiffness[i][m] * ri;
                    }
                    *om += acc;
                }
                touch(blk.col);
            }
        }
    }
}

/// The normal forces of wheels whose penetrations are softened by R: solve
/// `N_w = K_w max(delta_w, 0)^(3/2)` (wheel w's law `laws[w]`) with `delta = delta1 - C N` (C, n x n row-major, the
/// wheels' compliance through R and the equivalent pads), by Newton's method on
/// `h(delta) = delta + C f(delta) - delta1` from `delta = delta1`. For one wheel h is convex
/// and increasing where delta > 0, so the iterates fall monotonically onto the root. Writes
/// the penetrations into `delta` and returns whether it converged to round-off.
pub fn solve_normal_forces<L: ForceLaw>(
    laws: &[L],
    delta1: &[f64],
    compliance: &[f64],
    delta: &mut [f64],
    work: &mut Vec<f64>,
) -> bool {
    let n = delta1.len();
    delta.copy_from_slice(delta1);
    if n == 1 {
        let c = compliance[0];
        for _ in 0..50 {
            let d = delta[0];
            let h = d + c * laws[0].force_n(d) - delta1[0];
            let dh = 1.0 + c * laws[0].stiffness_n_per_m(d);
            let next = d - h / dh;
            delta[0] = next;
            if (next - d).abs() <= 4.0 * f64::EPSILON * delta1[0].abs().max(next.abs()) {
                return true;
            }
        }
        return false;
    }
    // several wheels: a dense n x n Newton step (n is the number of wheels)
    work.resize(n * n + n, 0.0);
    for _ in 0..50 {
        let (jac, rhs) = work.split_at_mut(n * n);
        for i in 0..n {
            let mut h = delta[i] - delta1[i];
            for j in 0..n {
                h += compliance[i * n + j] * laws[j].force_n(delta[j]);
                jac[i * n + j] = compliance[i * n + j] * laws[j].stiffness_n_per_m(delta[j])
                    + (i == j) as u8 as f64;
            }
            rhs[i] = -h;
        }
        // Gaussian elimination with partial pivoting (the matrix is I + C diag(f'), near I)
        for col in 0..n {
            let p = (col..n)
                .max_by(|&a, &b| jac[a * n + col].abs().total_cmp(&jac[b * n + col].abs()))
                .expect("non-empty");
            if p != col {
                for j in 0..n {
                    jac.swap(col * n + j, p * n + j);
                }
                rhs.swap(col, p);
            }
            let piv = jac[col * n + col];
            for r in col + 1..n {
                let f = jac[r * n + col] / piv;
                for j in col..n {
                    jac[r * n + j] -= f * jac[col * n + j];
                }
                rhs[r] -= f * rhs[col];
            }
        }
        let mut largest: f64 = 0.0;
        let mut scale: f64 = 0.0;
        for i in (0..n).rev() {
            let mut s = rhs[i];
            for j in i + 1..n {
                s -= jac[i * n + j] * rhs[j];
            }
            rhs[i] = s / jac[i * n + i];
            delta[i] += rhs[i];
            largest = largest.max(rhs[i].abs());
            scale = scale.max(delta[i].abs()).max(delta1[i].abs());
        }
        if largest <= 4.0 * f64::EPSILON * scale {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hertz() -> HertzLaw {
        HertzLaw::new(8.0e10, 1.0e5, 6e-3, 5e-3).unwrap()
    }

    #[test]
    fn the_implicit_hertz_law_is_a_spring_in_series() {
        // N = K_H delta^1.5 with delta = delta1 - c N: check the root against the law itself
        // and that c = 0 gives the explicit law
        let h = hertz();
        let (mut delta, mut work) = ([0.0], vec![]);
        for (d1, c) in [(1e-4, 0.0), (1e-4, 1.7e-10), (3e-5, 5e-9), (-1e-5, 1e-10)] {
            assert!(solve_normal_forces(
                &[h],
                &[d1],
                &[c],
                &mut delta,
                &mut work
            ));
            let n = h.force_n(delta[0]);
            // the residual of delta = delta1 - c N, to round-off of delta1
            assert!(
                (delta[0] + c * n - d1).abs() <= 1e-15 * d1.abs(),
                "{d1} {c}"
            );
            if c == 0.0 {
                assert_eq!(delta[0], d1);
            }
            if d1 < 0.0 {
                assert_eq!(n, 0.0);
            }
        }
    }

    #[test]
    fn coupled_wheels_solve_the_same_law_each() {
        let h = hertz();
        let c = [1.7e-10, 2e-11, 2e-11, 1.7e-10];
        let d1 = [1e-4, 8e-5];
        let (mut delta, mut work) = ([0.0; 2], vec![]);
        assert!(solve_normal_forces(&[h, h], &d1, &c, &mut delta, &mut work));
        for i in 0..2 {
            let back =
                delta[i] + c[2 * i] * h.force_n(delta[0]) + c[2 * i + 1] * h.force_n(delta[1]);
            assert!((back - d1[i]).abs() <= 1e-15 * d1[i], "{i}");
        }
        // each wheel its own law (a contact of its own on the profiles): each row of
        // delta = delta1 - C N holds with N_j from wheel j's law
        let soft = HertzLaw::from_parts(0.6 * h.hertz_constant_n_per_m1_5(), 1e-3, 1e-3);
        assert!(solve_normal_forces(
            &[h, soft],
            &d1,
            &c,
            &mut delta,
            &mut work
        ));
        let n = [h.force_n(delta[0]), soft.force_n(delta[1])];
        for i in 0..2 {
            let back = delta[i] + c[2 * i] * n[0] + c[2 * i + 1] * n[1];
            assert!((back - d1[i]).abs() <= 1e-15 * d1[i], "{i}");
        }
        // without the cross terms each is the single-wheel root
        let (mut one, mut w1) = ([0.0], vec![]);
        let (mut two, mut w2) = ([0.0; 2], vec![]);
        solve_normal_forces(&[h], &[1e-4], &[1.7e-10], &mut one, &mut w1);
        solve_normal_forces(
            &[h, h],
            &d1,
            &[1.7e-10, 0.0, 0.0, 1.7e-10],
            &mut two,
            &mut w2,
        );
        assert!((two[0] - one[0]).abs() <= 1e-18);
    }

    fn table() -> Residual {
        // foot_per_head(d) = (d^3, 0, 1, 0, 0, 0), head_per_head = d^2: cubic Hermite is exact
        let d: Vec<f64> = (0..21).map(|i| -1.0 + 0.1 * i as f64).collect();
        let fv = d
            .iter()
            .map(|&x| [x * x * x, 0.0, 1.0, 0.0, 0.0, 0.0])
            .collect();
        let fs = d
            .iter()
            .map(|&x| [3.0 * x * x, 0.0, 0.0, 0.0, 0.0, 0.0])
            .collect();
        let hv = d.iter().map(|&x| x * x).collect();
        let hs = d.iter().map(|&x| 2.0 * x).collect();
        let mut k = [[0.0; 6]; 6];
        let mut c = [[0.0; 6]; 6];
        for i in 0..6 {
            k[i][i] = 2.0;
            c[i][i] = 3.0;
        }
        k[0][2] = 1.0;
        let blocks = vec![
            PadBlock {
                row: 0,
                col: 0,
                stiffness: k,
                damping: c,
            },
            PadBlock {
                row: 1,
                col: 0,
                stiffness: k,
                damping: c,
            },
        ];
        Residual::new(d, fv, fs, hv, hs, blocks, 2).unwrap()
    }

    #[test]
    fn the_tables_interpolate_cubics_exactly_and_end_at_their_reach() {
        let t = table();
        for x in [-0.93, -0.31, 0.0, 0.047, 0.55, 0.999] {
            let f = t.foot_per_head(x);
            assert!(
                (f[0] - x * x * x).abs() < 1e-14 && (f[2] - 1.0).abs() < 1e-14,
                "{x}"
            );
            assert!((t.head_per_head(x) - x * x).abs() < 1e-14, "{x}");
        }
        assert_eq!(t.foot_per_head(1.0), [0.0; 6]);
        assert_eq!(t.head_per_head(-1.2), 0.0);
    }

    #[test]
    fn the_pads_by_planes_are_the_full_pads_to_the_bit() {
        // blocks that keep to the planes, every entry of the planes nonzero and different
        let mut blocks = vec![];
        for (row, col) in [(0, 0), (0, 1), (1, 0), (1, 1), (2, 1), (2, 2)] {
            let entry = |i: usize, j: usize, s: f64| {
                if (i + j).is_multiple_of(2) {
                    s * (1.0 + i as f64 + 0.37 * j as f64 + 0.11 * (row + 2 * col) as f64)
                } else {
                    0.0
                }
            };
            blocks.push(PadBlock {
                row,
                col,
                stiffness: std::array::from_fn(|i| std::array::from_fn(|j| entry(i, j, 1e8))),
                damping: std::array::from_fn(|i| std::array::from_fn(|j| entry(i, j, -3e4))),
            });
        }
        let d = vec![-1.0, 0.0, 1.0];
        let planes = Residual::new(
            d.clone(),
            vec![[0.0; 6]; 3],
            vec![[0.0; 6]; 3],
            vec![0.0; 3],
            vec![0.0; 3],
            blocks.clone(),
            3,
        )
        .unwrap();
        assert!(!planes.row_planes.is_empty());
        let du = [
            [1e-4, -3e-5, 2e-4, 7e-3, 1e-6, 5e-5],
            [0.1, 0.2, -0.4, 3.0, 1e-3, 1.5],
            [-2.0, 0.3, 0.25, -1e-2, 4.0, 0.7],
        ];
        let rate = [
            [0.5, 1.0, -2.5, 0.1, 4.0, 0.25],
            [2.0; 6],
            [-0.3, 0.0, 1.1, 9.0, -7.0, 1e-3],
        ];
        let (mut by_planes, mut full) = ([[0.0; 6]; 3], [[0.0; 6]; 3]);
        planes.pad_forces_planes(&du, &rate, &mut by_planes);
        planes.pad_forces_full(&du, &rate, &mut full);
        assert_eq!(by_planes, full);
        // one entry across the planes: every block through the full path
        blocks[3].stiffness[0][1] = 1.0;
        let across = Residual::new(
            d,
            vec![[0.0; 6]; 3],
            vec![[0.0; 6]; 3],
            vec![0.0; 3],
            vec![0.0; 3],
            blocks,
            3,
        )
        .unwrap();
        assert!(across.row_planes.is_empty());
    }

    #[test]
    fn the_avx2_pads_are_the_portable_pads_to_the_bit() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                return;
            }
            let t = table();
            let du = [
                [1.0, -0.3, 2.0, 0.7, 1e-3, 5.0],
                [0.1, 0.2, -0.4, 3.0, 0.0, 1.5],
            ];
            let rate = [[0.5, 1.0, -2.5, 0.0, 4.0, 0.25], [2.0; 6]];
            let (mut portable, mut avx2) = ([[0.0; 6]; 2], [[0.0; 6]; 2]);
            t.pad_forces_portable(&du, &rate, &mut portable);
            // SAFETY: the processor has AVX2, checked above.
            unsafe { t.pad_forces_avx2(&du, &rate, &mut avx2) };
            assert_eq!(portable, avx2);
        }
    }

    #[test]
    fn the_pads_apply_their_blocks_by_rows_and_columns() {
        let t = table();
        let du = [[1.0, 0.0, 2.0, 0.0, 0.0, 0.0], [0.0; 6]];
        let rate = [[0.0, 1.0, 0.0, 0.0, 0.0, 0.0], [0.0; 6]];
        let mut out = [[0.0; 6]; 2];
        t.pad_forces(&du, &rate, &mut out);
        assert_eq!(out[0][0], 2.0 * 1.0 + 1.0 * 2.0);
        assert_eq!(out[0][1], 3.0);
        assert_eq!(out[1], out[0]);
        let mut kr = [[0.0; 6]; 2];
        let mut touched = vec![];
        t.add_stiffness_times(&[(0, du[0])], &mut kr, |k| touched.push(k));
        assert_eq!(kr[0][0], 4.0);
        assert_eq!(kr[1][2], 4.0);
        assert_eq!(touched, vec![0, 1]);
        // K^T r: the blocks (0, 0) and (1, 0) both reach column seat 0; k[0][2] = 1 moves
        // component 2 by component 0
        let mut ktr = [[0.0; 6]; 2];
        let mut touched = vec![];
        let r = [
            (0, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            (1, [0.0, 0.0, 3.0, 0.0, 0.0, 0.0]),
        ];
        t.add_transposed_stiffness_times(&r, &mut ktr, |k| touched.push(k));
        assert_eq!(ktr[0], [2.0, 0.0, 1.0 + 6.0, 0.0, 0.0, 0.0]);
        assert_eq!(ktr[1], [0.0; 6]);
        assert_eq!(touched, vec![0, 0]);
    }
}

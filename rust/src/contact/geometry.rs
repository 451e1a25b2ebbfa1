//! The contact geometry of one wheel on its rail from the wheel and rail profiles
//! (docs/wheel-rail-geometry.md, "In the dynamic model"): a table over the wheel's lateral
//! position relative to its rail head, which railcyc.model.contact_geometry computes, read at
//! every evaluation. Within a row interval each quantity is interpolated linearly; across an
//! interval that holds a jump of the contact point the nearer row is taken, so a jump stays a
//! jump.
//!
//! Where the profiles give a second contact (a flange while the tread still touches, or the
//! tread while the flange does), a second table holds it, row by row with the first: its own
//! point, angle, rolling radius and Hertz law, and a lift that is the first's minus the second
//! contact's vertical gap (its approach is the first's minus that gap). A row without a second
//! contact has NaN there.
//!
//! Frames are the track's: x along the rail, y to the left, z up. `side` is +1 for a wheel
//! whose field side is +y (the left wheel) and -1 for the right one. The contact angle delta is
//! positive where the rail's surface rises toward the field side, so the normal on the wheel
//! (from the rail into the wheel) is n = (0, -side sin delta, cos delta).

use crate::contact::hertz::{ForceLaw, HertzLaw};
use crate::contact::kalker::kalker_coefficients;
use crate::error::{KernelError, KernelResult};
use crate::track::pad::Point6;

/// The range of a / b that Kalker's table of creep coefficients covers.
const KALKER_RATIO: (f64, f64) = (0.1, 10.0);

/// The columns of a table, one entry per row, rows sorted by `lateral_m`.
#[derive(Clone, Debug, Default)]
pub struct GeometryColumns {
    /// The wheel's lateral position relative to its rail head, y (m).
    pub lateral_m: Vec<f64>,
    /// The contact point's y relative to the rail's centre line (m).
    pub rail_lateral_m: Vec<f64>,
    /// The contact point's height relative to the top of the rail (m, <= 0 off the crown).
    pub height_m: Vec<f64>,
    /// The contact point's y relative to the wheel's taping line (m).
    pub wheel_lateral_m: Vec<f64>,
    pub rolling_radius_m: Vec<f64>,
    pub contact_angle_rad: Vec<f64>,
    /// The height of the wheel's reference point above its place at y = 0 when it touches (m).
    pub lift_m: Vec<f64>,
    pub hertz_constant_n_per_m1_5: Vec<f64>,
    /// The semi-axes (rolling a, lateral b) at `reference_force_n` (m).
    pub semi_axis_rolling_m: Vec<f64>,
    pub semi_axis_lateral_m: Vec<f64>,
}

/// One row, or a point between two, of the table, read by `WheelGeometry::place`.
#[derive(Clone, Copy, Debug)]
enum Place {
    Row(usize),
    Between(usize, f64),
}

/// One row, or a point between two.
#[derive(Clone, Copy, Debug)]
struct Row {
    rail_lateral_m: f64,
    height_m: f64,
    wheel_lateral_m: f64,
    rolling_radius_m: f64,
    contact_angle_rad: f64,
    lift_m: f64,
    hertz_constant: f64,
    rolling_per_cbrt_force: f64,
    lateral_per_cbrt_force: f64,
    kalker: [f64; 3],
}

impl Row {
    fn lerp(&self, other: &Row, f: f64) -> Row {
        let l = |a: f64, b: f64| a + f * (b - a);
        Row {
            rail_lateral_m: l(self.rail_lateral_m, other.rail_lateral_m),
            height_m: l(self.height_m, other.height_m),
            wheel_lateral_m: l(self.wheel_lateral_m, other.wheel_lateral_m),
            rolling_radius_m: l(self.rolling_radius_m, other.rolling_radius_m),
            contact_angle_rad: l(self.contact_angle_rad, other.contact_angle_rad),
            lift_m: l(self.lift_m, other.lift_m),
            hertz_constant: l(self.hertz_constant, other.hertz_constant),
            rolling_per_cbrt_force: l(self.rolling_per_cbrt_force, other.rolling_per_cbrt_force),
            lateral_per_cbrt_force: l(self.lateral_per_cbrt_force, other.lateral_per_cbrt_force),
            kalker: std::array::from_fn(|k| l(self.kalker[k], other.kalker[k])),
        }
    }
}

/// The geometry of one wheel's contact at its lateral position (`WheelGeometry::at`).
#[derive(Clone, Copy, Debug)]
pub struct ContactPoint {
    pub side: f64,
    /// The contact point's y relative to the rail's centre line and its height relative to the
    /// top of rail (m).
    pub rail_lateral_m: f64,
    pub height_m: f64,
    /// The contact point's y relative to the wheel's taping line (m).
    pub wheel_lateral_m: f64,
    pub rolling_radius_m: f64,
    pub contact_angle_rad: f64,
    pub cos: f64,
    pub sin: f64,
    /// What the vertical approach gains over the wheel at y = 0 (m).
    pub lift_m: f64,
    /// The normal law N = K_H delta_n^(3/2) and the semi-axes at N.
    pub normal_law: HertzLaw,
    /// The vertical law Q = N cos delta with delta_n = delta_z cos delta, so
    /// Q = K_H cos^(5/2) delta delta_z^(3/2).
    pub vertical_law: HertzLaw,
    pub kalker: [f64; 3],
}

impl ContactPoint {
    /// The motion at the contact point of a body whose reference point (at the top of rail, on
    /// the rail's centre line or the wheel's taping line) moves by `u`, the contact lying
    /// `dy` to the side of it and `dz` above it: u + theta x r.
    #[inline]
    pub fn offset_motion(u: &Point6, dy: f64, dz: f64) -> Point6 {
        [
            u[0] + u[4] * dz - u[5] * dy,
            u[1] - u[3] * dz,
            u[2] + u[3] * dy,
            u[3],
            u[4],
            u[5],
        ]
    }

    /// The force and moment at the reference point of a force and moment `f` acting at the
    /// contact point `dy`, `dz` from it: M + r x F (the transpose of `offset_motion`).
    #[inline]
    pub fn offset_force(f: &Point6, dy: f64, dz: f64) -> Point6 {
        [
            f[0],
            f[1],
            f[2],
            f[3] + dy * f[2] - dz * f[1],
            f[4] + dz * f[0],
            f[5] - dy * f[0],
        ]
    }

    /// The force on the wheel in the track frame at the contact point, from the normal force
    /// `normal_n` along n and FASTSIM's longitudinal, lateral (in the contact plane) forces
    /// and spin moment (about n).
    #[inline]
    pub fn on_wheel(&self, normal_n: f64, tangential: [f64; 3]) -> Point6 {
        let (c, s, side) = (self.cos, self.sin, self.side);
        let [fx, ft, mn] = tangential;
        [
            fx,
            ft * c - side * normal_n * s,
            side * ft * s + normal_n * c,
            0.0,
            -side * mn * s,
            mn * c,
        ]
    }

    /// The creepages (longitudinal, lateral, spin per m) of the relative velocity `rel` of the
    /// wheel's material against the rail's at the contact (translations over V, rotations
    /// over V, the wheel's rolling rate included), in the contact plane.
    #[inline]
    pub fn creepages(&self, rel: &Point6, speed: f64) -> [f64; 3] {
        let (c, s, side) = (self.cos, self.sin, self.side);
        [
            rel[0] / speed,
            (rel[1] * c + side * rel[2] * s) / speed,
            (rel[5] * c - side * rel[4] * s) / speed,
        ]
    }
}

/// The vertical law of a wheel with one or two patches, over the first patch's vertical
/// approach d: Q(d) = Q_1(d) + Q_2(d - g), the second patch's approach smaller by g (its gap
/// over the first's, both measured vertically; `crate::contact::hertz::ForceLaw`).
#[derive(Clone, Copy, Debug)]
pub struct WheelLaw {
    pub first: HertzLaw,
    /// The second patch's vertical law and g.
    pub second: Option<(HertzLaw, f64)>,
}

impl From<HertzLaw> for WheelLaw {
    fn from(first: HertzLaw) -> Self {
        WheelLaw {
            first,
            second: None,
        }
    }
}

impl WheelLaw {
    /// The first patch's approach d at which the wheel carries the vertical force `q`
    /// (Q(d) = q), by Newton's method from the right of the root (where each patch alone would
    /// carry q): Q is convex and increasing there, so the iterates fall monotonically onto it.
    /// q <= 0: -infinity (neither patch touches).
    pub fn approach_m(&self, q: f64) -> f64 {
        let inverse = |law: &HertzLaw| (q / law.hertz_constant_n_per_m1_5()).powf(2.0 / 3.0);
        if q <= 0.0 {
            return f64::NEG_INFINITY;
        }
        let mut d = inverse(&self.first);
        if let Some((law, gap)) = &self.second {
            d = d.max(gap + inverse(law));
        }
        for _ in 0..100 {
            let step = (self.force_n(d) - q) / self.stiffness_n_per_m(d);
            d -= step;
            if step.is_nan() || step.abs() <= 4.0 * f64::EPSILON * d.abs() {
                break;
            }
        }
        d
    }
}

impl ForceLaw for WheelLaw {
    #[inline]
    fn force_n(&self, d: f64) -> f64 {
        match &self.second {
            None => self.first.force_n(d),
            Some((law, gap)) => self.first.force_n(d) + law.force_n(d - gap),
        }
    }

    #[inline]
    fn stiffness_n_per_m(&self, d: f64) -> f64 {
        match &self.second {
            None => self.first.stiffness_n_per_m(d),
            Some((law, gap)) => self.first.stiffness_n_per_m(d) + law.stiffness_n_per_m(d - gap),
        }
    }
}

/// The table of one wheel.
#[derive(Clone, Debug)]
pub struct WheelGeometry {
    lateral_m: Vec<f64>,
    rows: Vec<Row>,
    /// Per interval between rows i and i + 1: whether the contact point jumps in it.
    jump_after: Vec<bool>,
    /// The second contact of each row (None: the row has none) and, per interval, whether it
    /// is read by the nearer row: where either contact jumps or one row lacks it.
    second: Vec<Option<Row>>,
    second_nearer: Vec<bool>,
    side: f64,
    /// The rolling radius at which the wheelset's rolling rate moves the wheel's material at
    /// the speed of travel (with no traction): the creepages measure the rolling radius from
    /// it (m).
    reference_radius_m: f64,
    cbrt_reference_force: f64,
    poisson_ratio: f64,
}

/// Every column of `named` has `n` rows, or an error naming the first that has not.
fn check_lengths(name: &str, n: usize, named: &[(&str, &Vec<f64>)]) -> KernelResult<()> {
    for (key, v) in named {
        if v.len() != n {
            return Err(KernelError::Shape {
                name: format!("{name} {key}"),
                got: v.len().to_string(),
                expected: format!("{n} (one per row of lateral_m)"),
            });
        }
    }
    Ok(())
}

/// Row i of `c`, its Kalker coefficients computed, its semi-axes per cube root of the force.
fn make_row(c: &GeometryColumns, i: usize, cbrt_ref: f64, poisson_ratio: f64) -> KernelResult<Row> {
    let (a, b) = (c.semi_axis_rolling_m[i], c.semi_axis_lateral_m[i]);
    // Kalker's coefficients depend on a / b alone; beyond his table's 0.1 to 10 (a
    // flange's narrow patch, a near-conformal wide one) those of its end
    let ratio = (a / b).clamp(KALKER_RATIO.0, KALKER_RATIO.1);
    let kalker = kalker_coefficients(ratio * b, b, poisson_ratio)?;
    Ok(Row {
        rail_lateral_m: c.rail_lateral_m[i],
        height_m: c.height_m[i],
        wheel_lateral_m: c.wheel_lateral_m[i],
        rolling_radius_m: c.rolling_radius_m[i],
        contact_angle_rad: c.contact_angle_rad[i],
        lift_m: c.lift_m[i],
        hertz_constant: c.hertz_constant_n_per_m1_5[i],
        rolling_per_cbrt_force: a / cbrt_ref,
        lateral_per_cbrt_force: b / cbrt_ref,
        kalker,
    })
}

impl WheelGeometry {
    /// Check and build a table: `name` for the errors, `side` +1 or -1, `jumps` the intervals
    /// (row i to i + 1) across which the contact point jumps, the semi-axes at
    /// `reference_force_n`, Kalker's coefficients from them and `poisson_ratio`;
    /// `reference_radius_m` the rolling radius that rolls at the speed of travel.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: &str,
        side: f64,
        columns: GeometryColumns,
        jumps: &[usize],
        reference_force_n: f64,
        reference_radius_m: f64,
        poisson_ratio: f64,
    ) -> KernelResult<Self> {
        let c = columns;
        let n = c.lateral_m.len();
        if n < 2 {
            return Err(KernelError::invalid(
                &format!("{name} lateral_m"),
                format!("{n} rows"),
                "at least 2 rows",
            ));
        }
        if side != 1.0 && side != -1.0 {
            return Err(KernelError::invalid(
                &format!("{name} side"),
                side,
                "+1 (the field side to +y) or -1",
            ));
        }
        for (key, v) in [
            ("reference_force_n", reference_force_n),
            ("reference_radius_m", reference_radius_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(KernelError::invalid(
                    &format!("{name} {key}"),
                    v,
                    "a finite number > 0",
                ));
            }
        }
        let named: [(&str, &Vec<f64>); 10] = [
            ("lateral_m", &c.lateral_m),
            ("rail_lateral_m", &c.rail_lateral_m),
            ("height_m", &c.height_m),
            ("wheel_lateral_m", &c.wheel_lateral_m),
            ("rolling_radius_m", &c.rolling_radius_m),
            ("contact_angle_rad", &c.contact_angle_rad),
            ("lift_m", &c.lift_m),
            ("hertz_constant_n_per_m1_5", &c.hertz_constant_n_per_m1_5),
            ("semi_axis_rolling_m", &c.semi_axis_rolling_m),
            ("semi_axis_lateral_m", &c.semi_axis_lateral_m),
        ];
        check_lengths(name, n, &named)?;
        for (key, v) in named {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(KernelError::invalid(
                    &format!("{name} {key}"),
                    x,
                    "finite numbers",
                ));
            }
        }
        if let Some(i) = (1..n).find(|&i| c.lateral_m[i] <= c.lateral_m[i - 1]) {
            return Err(KernelError::invalid(
                &format!("{name} lateral_m[{i}]"),
                c.lateral_m[i],
                &format!("increasing rows (after {})", c.lateral_m[i - 1]),
            ));
        }
        for (key, v) in [
            ("rolling_radius_m", &c.rolling_radius_m),
            ("hertz_constant_n_per_m1_5", &c.hertz_constant_n_per_m1_5),
            ("semi_axis_rolling_m", &c.semi_axis_rolling_m),
            ("semi_axis_lateral_m", &c.semi_axis_lateral_m),
        ] {
            if let Some(x) = v.iter().find(|x| **x <= 0.0) {
                return Err(KernelError::invalid(&format!("{name} {key}"), x, "> 0"));
            }
        }
        if let Some(x) = c
            .contact_angle_rad
            .iter()
            .find(|x| x.abs() >= 0.5 * std::f64::consts::PI)
        {
            return Err(KernelError::invalid(
                &format!("{name} contact_angle_rad"),
                x,
                "an angle within (-pi/2, pi/2)",
            ));
        }
        let mut jump_after = vec![false; n - 1];
        for &i in jumps {
            if i + 1 >= n {
                return Err(KernelError::invalid(
                    &format!("{name} jumps"),
                    i,
                    &format!("an interval index below {}", n - 1),
                ));
            }
            jump_after[i] = true;
        }
        let cbrt_ref = reference_force_n.cbrt();
        let rows = (0..n)
            .map(|i| make_row(&c, i, cbrt_ref, poisson_ratio))
            .collect::<KernelResult<Vec<Row>>>()?;
        Ok(WheelGeometry {
            lateral_m: c.lateral_m,
            rows,
            second: vec![],
            second_nearer: jump_after.clone(),
            jump_after,
            side,
            reference_radius_m,
            cbrt_reference_force: cbrt_ref,
            poisson_ratio,
        })
    }

    /// The table with a second contact: `columns` row by row with the first's (its
    /// `lateral_m` unused), NaN in every column of a row without one; `jumps` the intervals
    /// across which the second point jumps.
    pub fn with_second(
        mut self,
        name: &str,
        columns: GeometryColumns,
        jumps: &[usize],
    ) -> KernelResult<Self> {
        let c = columns;
        let n = self.lateral_m.len();
        let named: [(&str, &Vec<f64>); 9] = [
            ("second_rail_lateral_m", &c.rail_lateral_m),
            ("second_height_m", &c.height_m),
            ("second_wheel_lateral_m", &c.wheel_lateral_m),
            ("second_rolling_radius_m", &c.rolling_radius_m),
            ("second_contact_angle_rad", &c.contact_angle_rad),
            ("second_lift_m", &c.lift_m),
            (
                "second_hertz_constant_n_per_m1_5",
                &c.hertz_constant_n_per_m1_5,
            ),
            ("second_semi_axis_rolling_m", &c.semi_axis_rolling_m),
            ("second_semi_axis_lateral_m", &c.semi_axis_lateral_m),
        ];
        check_lengths(name, n, &named)?;
        let mut second = Vec::with_capacity(n);
        for i in 0..n {
            if c.lift_m[i].is_nan() {
                second.push(None);
                continue;
            }
            for (key, v) in named {
                let x = v[i];
                let positive = matches!(
                    key,
                    "second_rolling_radius_m"
                        | "second_hertz_constant_n_per_m1_5"
                        | "second_semi_axis_rolling_m"
                        | "second_semi_axis_lateral_m"
                );
                let angle = key == "second_contact_angle_rad";
                if !x.is_finite()
                    || (positive && x <= 0.0)
                    || (angle && x.abs() >= 0.5 * std::f64::consts::PI)
                {
                    return Err(KernelError::invalid(
                        &format!("{name} {key}[{i}]"),
                        x,
                        "a finite number (> 0 for radii, Hertz constants and semi-axes, within \
                         (-pi/2, pi/2) for angles) where second_lift_m is not NaN",
                    ));
                }
            }
            second.push(Some(make_row(
                &c,
                i,
                self.cbrt_reference_force,
                self.poisson_ratio,
            )?));
        }
        for &i in jumps {
            if i + 1 >= n {
                return Err(KernelError::invalid(
                    &format!("{name} second_jumps"),
                    i,
                    &format!("an interval index below {}", n - 1),
                ));
            }
            self.second_nearer[i] = true;
        }
        for i in 0..n - 1 {
            if second[i].is_none() || second[i + 1].is_none() {
                self.second_nearer[i] = true;
            }
        }
        self.second = second;
        Ok(self)
    }

    pub fn reference_radius_m(&self) -> f64 {
        self.reference_radius_m
    }

    /// The lateral range the table covers (m).
    pub fn range_m(&self) -> (f64, f64) {
        (self.lateral_m[0], self.lateral_m[self.lateral_m.len() - 1])
    }

    /// Where lateral position y lies in the table: on a row, or between rows i and i + 1 at
    /// fraction f; across an interval marked in `nearer` its nearer row. Beyond the table's
    /// ends its end rows (a record refuses a wheel out there, `System::outside_geometry`).
    fn place(&self, y: f64, nearer: &[bool]) -> Place {
        let x = &self.lateral_m;
        let n = x.len();
        // the interval i with x[i] <= y < x[i + 1]
        let i = x.partition_point(|&v| v <= y).clamp(1, n - 1) - 1;
        let (lo, hi) = (x[i], x[i + 1]);
        if y <= lo {
            return Place::Row(i);
        }
        if y >= hi {
            return Place::Row(i + 1);
        }
        if nearer[i] {
            return Place::Row(if y < 0.5 * (lo + hi) { i } else { i + 1 });
        }
        Place::Between(i, (y - lo) / (hi - lo))
    }

    /// The first contact at lateral position y of the wheel relative to its rail head.
    pub fn at(&self, y: f64) -> ContactPoint {
        let r = match self.place(y, &self.jump_after) {
            Place::Row(i) => self.rows[i],
            Place::Between(i, f) => self.rows[i].lerp(&self.rows[i + 1], f),
        };
        self.point(&r)
    }

    /// The second contact at lateral position y, None where the table has none there.
    pub fn second_at(&self, y: f64) -> Option<ContactPoint> {
        if self.second.is_empty() {
            return None;
        }
        let r = match self.place(y, &self.second_nearer) {
            Place::Row(i) => self.second[i]?,
            Place::Between(i, f) => self.second[i]?.lerp(&self.second[i + 1]?, f),
        };
        Some(self.point(&r))
    }

    fn point(&self, r: &Row) -> ContactPoint {
        let (sin, cos) = r.contact_angle_rad.sin_cos();
        let normal_law = HertzLaw::from_parts(
            r.hertz_constant,
            r.rolling_per_cbrt_force,
            r.lateral_per_cbrt_force,
        );
        let vertical_law = HertzLaw::from_parts(
            r.hertz_constant * cos * cos * cos.sqrt(),
            r.rolling_per_cbrt_force,
            r.lateral_per_cbrt_force,
        );
        ContactPoint {
            side: self.side,
            rail_lateral_m: r.rail_lateral_m,
            height_m: r.height_m,
            wheel_lateral_m: r.wheel_lateral_m,
            rolling_radius_m: r.rolling_radius_m,
            contact_angle_rad: r.contact_angle_rad,
            cos,
            sin,
            lift_m: r.lift_m,
            normal_law,
            vertical_law,
            kalker: r.kalker,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cone of conicity `gamma` (left wheel) on a rail with a straight head, tabulated at
    /// `ys`, with a jump of the contact point between rows 2 and 3.
    fn cone(ys: &[f64]) -> GeometryColumns {
        let gamma = 0.05;
        let n = ys.len();
        GeometryColumns {
            lateral_m: ys.to_vec(),
            rail_lateral_m: ys
                .iter()
                .map(|y| if *y < 0.0 { 0.0 } else { 0.01 })
                .collect(),
            height_m: vec![0.0; n],
            wheel_lateral_m: ys.iter().map(|y| -y).collect(),
            rolling_radius_m: ys.iter().map(|y| 0.46 + gamma * y).collect(),
            contact_angle_rad: vec![gamma.atan(); n],
            lift_m: ys.iter().map(|y| gamma * y).collect(),
            hertz_constant_n_per_m1_5: vec![1e11; n],
            semi_axis_rolling_m: vec![6e-3; n],
            semi_axis_lateral_m: ys.iter().map(|y| 4e-3 + 0.1 * y).collect(),
        }
    }

    const YS: [f64; 6] = [-0.01, -0.005, -1e-7, 1e-7, 0.005, 0.01];

    fn table() -> WheelGeometry {
        WheelGeometry::new("wheel 0 geometry", 1.0, cone(&YS), &[2], 1e5, 0.46, 0.3).unwrap()
    }

    #[test]
    fn rows_are_read_exactly_and_linear_columns_between_them() {
        let g = table();
        for (i, &y) in YS.iter().enumerate() {
            let p = g.at(y);
            assert_eq!(p.rolling_radius_m, 0.46 + 0.05 * y, "row {i}");
            assert_eq!(p.lift_m, 0.05 * y);
        }
        // linear columns are linear between rows (round-off of one lerp)
        for y in [-0.0075, -0.002, 0.003, 0.0099] {
            let p = g.at(y);
            assert!((p.rolling_radius_m - (0.46 + 0.05 * y)).abs() < 1e-15);
            assert!((p.wheel_lateral_m + y).abs() < 1e-16);
        }
        // beyond the ends: the end rows
        assert_eq!(g.at(0.02).lift_m, g.at(0.01).lift_m);
        assert_eq!(g.range_m(), (-0.01, 0.01));
    }

    #[test]
    fn a_jump_stays_a_jump() {
        let g = table();
        // inside the 0.2 um interval of the jump: one row or the other, never between
        assert_eq!(g.at(-0.5e-7).rail_lateral_m, 0.0);
        assert_eq!(g.at(0.5e-7).rail_lateral_m, 0.01);
        // the same interval without the jump mark is interpolated
        let smooth = WheelGeometry::new("w", 1.0, cone(&YS), &[], 1e5, 0.46, 0.3).unwrap();
        assert!((smooth.at(0.0).rail_lateral_m - 0.005).abs() < 1e-12);
    }

    #[test]
    fn the_semi_axes_scale_from_the_reference_force_and_kalker_follows_their_ratio() {
        let g = table();
        let p = g.at(0.005);
        let (a, b) = p.normal_law.semi_axes_m(8e5);
        // (8e5 / 1e5)^(1/3) = 2 exactly up to the cube roots' round-off
        assert!((a - 12e-3).abs() < 1e-15 && (b - 2.0 * 4.5e-3).abs() < 1e-15);
        let k = kalker_coefficients(6e-3, 4.5e-3, 0.3).unwrap();
        // the ratio a / b taken through the row's b: round-off of one product
        for (x, y) in p.kalker.iter().zip(k) {
            assert!((x - y).abs() <= 1e-14 * y, "{x} vs {y}");
        }
        // the vertical law: N = K_H (dz cos)^1.5 along the normal, Q = N cos
        let dz = 1e-4;
        let n = p.normal_law.force_n(dz * p.cos);
        let q = p.vertical_law.force_n(dz);
        assert!((q - n * p.cos).abs() <= 1e-12 * q);
    }

    #[test]
    fn the_offsets_are_each_others_transpose_and_the_frames_right_handed() {
        let u = [1.0, -2.0, 0.5, 0.3, -0.7, 1.1];
        let f = [0.2, 0.9, -1.3, 0.4, 0.6, -0.8];
        let (dy, dz) = (0.03, -0.012);
        let um = ContactPoint::offset_motion(&u, dy, dz);
        let fm = ContactPoint::offset_force(&f, dy, dz);
        let dot = |a: &Point6, b: &Point6| (0..6).map(|k| a[k] * b[k]).sum::<f64>();
        // virtual work: f . u_at_contact = f_at_reference . u
        assert!((dot(&f, &um) - dot(&fm, &u)).abs() < 1e-15);
        // on either wheel: the normal force's work on a normal velocity is N v_n and a lateral
        // force in the contact plane does no work on it
        let mut p = table().at(0.004);
        for side in [1.0, -1.0] {
            p.side = side;
            let normal = p.on_wheel(1.0, [0.0, 0.0, 0.0]);
            let lateral = p.on_wheel(0.0, [0.0, 1.0, 0.0]);
            let n_dot_t: f64 = (0..3).map(|k| normal[k] * lateral[k]).sum();
            assert!(n_dot_t.abs() < 1e-16);
            // the creepages read the same directions as the forces act along
            let rel = [0.0, lateral[1], lateral[2], 0.0, 0.0, 0.0];
            let creep = p.creepages(&rel, 1.0);
            assert!((creep[1] - 1.0).abs() < 1e-15 && creep[0] == 0.0);
            let spin = p.on_wheel(0.0, [0.0, 0.0, 1.0]);
            let creep = p.creepages(&spin, 1.0);
            assert!((creep[2] - 1.0).abs() < 1e-15);
            // flange side: the rail pushes the wheel away from its field side
            let flange = p.at_angle(1.2).on_wheel(1.0, [0.0; 3]);
            assert!(side * flange[1] < 0.0 && flange[2] > 0.0);
        }
    }

    impl ContactPoint {
        fn at_angle(mut self, angle: f64) -> Self {
            (self.sin, self.cos) = angle.sin_cos();
            self
        }
    }

    #[test]
    fn kalker_beyond_his_table_takes_its_end() {
        // a flange's narrow patch, a / b = 20: the coefficients of a / b = 10
        let mut c = cone(&YS);
        c.semi_axis_lateral_m = vec![3e-4; YS.len()];
        let g = WheelGeometry::new("w", 1.0, c, &[], 1e5, 0.46, 0.3).unwrap();
        let end = kalker_coefficients(3e-3, 3e-4, 0.3).unwrap();
        for (x, y) in g.at(0.001).kalker.iter().zip(end) {
            assert!((x - y).abs() <= 1e-14 * y, "{x} vs {y}");
        }
        assert!(kalker_coefficients(6e-3, 3e-4, 0.3).is_err());
    }

    /// The cone's table with a second contact at rows 1 to 4 (none at rows 0 and 5), its gap
    /// 1e-5 m plus 1e-3 y, at 1.1 rad.
    fn with_second() -> WheelGeometry {
        let mut c = cone(&YS);
        c.lift_m = YS.iter().map(|y| 0.05 * y - (1e-5 + 1e-3 * y)).collect();
        c.contact_angle_rad = vec![1.1; YS.len()];
        c.semi_axis_lateral_m = vec![1e-3; YS.len()];
        for v in [&mut c.lift_m, &mut c.contact_angle_rad] {
            v[0] = f64::NAN;
            v[5] = f64::NAN;
        }
        table().with_second("w", c, &[]).unwrap()
    }

    #[test]
    fn the_second_contact_is_read_where_both_rows_have_it_and_its_lift_is_the_gaps() {
        let g = with_second();
        // no second contact at or next to a row without one: the nearer row's
        assert!(g.second_at(-0.01).is_none() && g.second_at(-0.0076).is_none());
        assert!(g.second_at(0.0099).is_none());
        let p = g.second_at(-0.0074).unwrap();
        assert_eq!(p.contact_angle_rad, 1.1);
        // between rows 1 and 2 (linear lift): the first's lift less the gap, to one lerp
        for y in [-0.003, 0.002, 0.004] {
            let gap = g.at(y).lift_m - g.second_at(y).unwrap().lift_m;
            assert!((gap - (1e-5 + 1e-3 * y)).abs() < 1e-17, "{y}");
        }
        // the first contact's jump (row 2 to 3) is a jump of the second too
        let (lo, hi) = (g.second_at(-0.5e-7).unwrap(), g.second_at(0.5e-7).unwrap());
        assert_eq!((lo.rail_lateral_m, hi.rail_lateral_m), (0.0, 0.01));
        // a table without the second contact has none anywhere
        assert!(table().second_at(0.0).is_none());
    }

    #[test]
    fn the_wheels_law_is_both_patches_and_its_inverse_recovers_the_approach() {
        let tread = HertzLaw::from_parts(8e10, 1e-4, 1e-4);
        let flange = HertzLaw::from_parts(5e10, 1e-4, 1e-4);
        let gap = 2e-5;
        let law = WheelLaw {
            first: tread,
            second: Some((flange, gap)),
        };
        // open gap: the first alone, bit for bit; the inverse is the first's
        let d = 1.5e-5;
        assert_eq!(law.force_n(d), tread.force_n(d));
        assert_eq!(WheelLaw::from(tread).force_n(d), tread.force_n(d));
        for d in [1.0e-5, 2.0e-5, 2.0000001e-5, 8e-5, 3e-4] {
            let q = tread.force_n(d) + flange.force_n(d - gap);
            assert_eq!(law.force_n(d), q);
            // Newton on the convex law from the right: round-off of the root
            assert!((law.approach_m(q) - d).abs() <= 1e-14 * d, "{d}");
            // the slope is the sum of both patches'
            let k = tread.stiffness_n_per_m(d) + flange.stiffness_n_per_m(d - gap);
            assert_eq!(law.stiffness_n_per_m(d), k);
        }
        assert_eq!(law.approach_m(0.0), f64::NEG_INFINITY);
    }

    #[test]
    fn bad_second_contacts_are_refused_by_name() {
        let mut c = cone(&YS);
        c.hertz_constant_n_per_m1_5[2] = -1.0;
        let err = table().with_second("w", c, &[]).unwrap_err().to_string();
        assert!(err.contains("second_hertz_constant_n_per_m1_5[2]"), "{err}");
        let mut c = cone(&YS);
        c.height_m.pop();
        let err = table().with_second("w", c, &[]).unwrap_err().to_string();
        assert!(err.contains("second_height_m"), "{err}");
        let err = table()
            .with_second("w", cone(&YS), &[5])
            .unwrap_err()
            .to_string();
        assert!(err.contains("second_jumps"), "{err}");
    }

    #[test]
    fn bad_tables_are_refused_by_name() {
        let err = |c: GeometryColumns, jumps: &[usize]| {
            WheelGeometry::new("wheel 1 geometry", -1.0, c, jumps, 1e5, 0.46, 0.3)
                .unwrap_err()
                .to_string()
        };
        let mut c = cone(&YS);
        c.lateral_m[3] = c.lateral_m[2];
        assert!(err(c, &[]).contains("wheel 1 geometry lateral_m[3]"));
        let mut c = cone(&YS);
        c.hertz_constant_n_per_m1_5[1] = f64::NAN;
        assert!(err(c, &[]).contains("hertz_constant_n_per_m1_5"));
        let mut c = cone(&YS);
        c.height_m.pop();
        assert!(err(c, &[]).contains("height_m"));
        assert!(err(cone(&YS), &[5]).contains("jumps"));
        let mut c = cone(&YS);
        c.contact_angle_rad[0] = 2.0;
        assert!(err(c, &[]).contains("contact_angle_rad"));
    }
}

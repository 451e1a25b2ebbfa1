//! Hertz normal contact of a cylindrical wheel on a rail head (docs/model.md section 7,
//! docs/contact.md "Hertz normal contact").
//!
//! Gap h = A x^2 + B y^2 with x the rolling direction, A = 1/(2 R_w), B = 1/(2 R_r). The axis
//! ratio g = b_minor / a_major solves (K - E) / (E/g^2 - K) = min(A,B) / max(A,B) with K, E the
//! complete elliptic integrals in the parameter m = 1 - g^2; the major axis lies along the smaller
//! curvature. Then, with rho = 2/(A+B) and c = sqrt(a b),
//!     c = (3 N rho E / (4 pi E* sqrt(g)))^(1/3),  a_major = c / sqrt(g),  b_minor = c sqrt(g),
//!     delta = b_minor^2 (A + B) K / E,  K_H = N / delta^(3/2),  p0 = 3 N / (2 pi a b),
//! with E* = E / (2 (1 - nu^2)) for identical materials. `hertz_contact` is set-up work;
//! `HertzLaw` is the allocation-free hot-path law built from it.

use crate::error::{KernelError, KernelResult};
use std::f64::consts::PI;

/// A normal law N(delta) with its slope, which the implicit law with R solves
/// (`crate::track::residual::solve_normal_forces`).
pub trait ForceLaw {
    fn force_n(&self, penetration_m: f64) -> f64;
    fn stiffness_n_per_m(&self, penetration_m: f64) -> f64;
}

impl ForceLaw for HertzLaw {
    #[inline]
    fn force_n(&self, penetration_m: f64) -> f64 {
        HertzLaw::force_n(self, penetration_m)
    }

    #[inline]
    fn stiffness_n_per_m(&self, penetration_m: f64) -> f64 {
        HertzLaw::stiffness_n_per_m(self, penetration_m)
    }
}

/// The Hertz contact of one wheel on the rail at one normal force.
#[derive(Clone, Copy, Debug)]
pub struct HertzContact {
    /// K_H in N = K_H delta^(3/2); independent of the load.
    pub hertz_constant_n_per_m1_5: f64,
    /// Semi-axis a along the rolling direction x.
    pub semi_axis_rolling_m: f64,
    /// Semi-axis b across the rail (lateral, y).
    pub semi_axis_lateral_m: f64,
    /// Mutual approach delta of the two bodies.
    pub approach_m: f64,
    /// Maximum (central) Hertz pressure p0 = 3 N / (2 pi a b).
    pub max_pressure_pa: f64,
}

impl HertzContact {
    /// The normal force this contact was computed for, N = K_H delta^(3/2).
    pub fn normal_force_n(&self) -> f64 {
        self.hertz_constant_n_per_m1_5 * self.approach_m * self.approach_m.sqrt()
    }

    /// Tangent stiffness dN/d(delta) = 1.5 K_H delta^(1/2) = 1.5 K_H^(2/3) N^(1/3) at this load.
    pub fn linearised_stiffness_n_per_m(&self) -> f64 {
        1.5 * self.hertz_constant_n_per_m1_5 * self.approach_m.sqrt()
    }
}

fn check_positive(name: &str, value: f64) -> KernelResult<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(KernelError::invalid(
            name,
            value,
            "a positive finite number",
        ))
    }
}

/// Complete elliptic integrals of the first and second kind, (K(m), E(m)), in the parameter
/// m = k^2 (the convention of scipy.special.ellipk/ellipe), for 0 <= m < 1, by the
/// arithmetic-geometric mean. K is accurate to a couple of ulp; E = K (1 - S) to a couple of ulp
/// for m <= 0.9 and to about (K/E) ulp as m -> 1 (2e-15 at m = 0.999999). Returns NaN outside
/// [0, 1], and K = inf, E = 1 at m = 1.
pub fn elliptic_k_e(m: f64) -> (f64, f64) {
    if m == 1.0 {
        return (f64::INFINITY, 1.0);
    }
    let (k, s) = agm_k_and_sum(m);
    (k, k * (1.0 - s))
}

/// K(m) and S(m) = sum_{n>=0} 2^(n-1) c_n^2, so that E = K (1 - S) and K - E = K S without
/// cancellation. c_0^2 = m and c_{n+1} = c_n^2 / (4 a_{n+1}) (no cancellation for small m).
fn agm_k_and_sum(m: f64) -> (f64, f64) {
    if !(0.0..=1.0).contains(&m) {
        return (f64::NAN, f64::NAN);
    }
    if m == 1.0 {
        return (f64::INFINITY, 1.0);
    }
    let mut a = 1.0_f64;
    let mut b = (1.0 - m).sqrt();
    let mut c = m.sqrt();
    let mut sum = 0.5 * m;
    let mut weight = 0.5;
    // Quadratic convergence: six to eight rounds reach round-off for m < 1 - 1e-12.
    for _ in 0..40 {
        let a_next = 0.5 * (a + b);
        let b_next = (a * b).sqrt();
        c = c * c / (4.0 * a_next);
        weight *= 2.0;
        sum += weight * c * c;
        a = a_next;
        b = b_next;
        if c <= f64::EPSILON * 1e-3 * a {
            break;
        }
    }
    (PI / (2.0 * a), sum)
}

/// (K - E) / (E/g^2 - K) as a function of the axis ratio g in (0, 1], written with
/// S = (K - E)/K so that nothing cancels as g -> 1 (where it tends to 1). It increases with g.
fn curvature_ratio_of_axis_ratio(g: f64) -> f64 {
    if g >= 1.0 {
        return 1.0;
    }
    let m = (1.0 - g) * (1.0 + g);
    let (_, s) = agm_k_and_sum(m);
    // E/g^2 - K = K (m - S) / g^2 and m - S = m/2 - sum_{n>=1} 2^(n-1) c_n^2 > 0.
    s * g * g / (m - s)
}

/// The axis ratio g = b_minor / a_major in (0, 1] for the curvature ratio r = min/max in (0, 1],
/// by bisection (the function is monotonic; bisection is robust and this is set-up work).
pub fn axis_ratio_for_curvature_ratio(r: f64) -> f64 {
    if r >= 1.0 {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if curvature_ratio_of_axis_ratio(mid) < r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Hertz contact of a cylindrical wheel (rolling radius `wheel_radius_m`, curvature along the
/// rolling direction x) on a rail head of crown radius `crown_radius_m` (curvature across, y),
/// both of the same material (`youngs_modulus_pa`, `poisson_ratio`), at `normal_force_n`.
pub fn hertz_contact(
    wheel_radius_m: f64,
    crown_radius_m: f64,
    youngs_modulus_pa: f64,
    poisson_ratio: f64,
    normal_force_n: f64,
) -> KernelResult<HertzContact> {
    check_positive("wheel_radius_m", wheel_radius_m)?;
    check_positive("crown_radius_m", crown_radius_m)?;
    check_positive("youngs_modulus_pa", youngs_modulus_pa)?;
    if !(poisson_ratio > -1.0 && poisson_ratio < 0.5) {
        return Err(KernelError::invalid(
            "poisson_ratio",
            poisson_ratio,
            "a number with -1 < nu < 0.5",
        ));
    }
    check_positive("normal_force_n", normal_force_n)?;

    let curv_x = 0.5 / wheel_radius_m;
    let curv_y = 0.5 / crown_radius_m;
    let e_star = youngs_modulus_pa / (2.0 * (1.0 - poisson_ratio * poisson_ratio));

    // Step 1: axis ratio from the elliptic-integral equation.
    let g = axis_ratio_for_curvature_ratio(curv_x.min(curv_y) / curv_x.max(curv_y));
    let m = (1.0 - g) * (1.0 + g);
    let (k_int, e_int) = elliptic_k_e(m);

    // Step 2: semi-axes and approach.
    let sum_curv = curv_x + curv_y;
    let rho = 2.0 / sum_curv;
    let sqrt_g = g.sqrt();
    let c = (3.0 * normal_force_n * rho * e_int / (4.0 * PI * e_star * sqrt_g)).cbrt();
    let a_major = c / sqrt_g;
    let b_minor = c * sqrt_g;
    let approach_m = b_minor * b_minor * sum_curv * k_int / e_int;

    // The major axis lies along the smaller curvature.
    let (semi_axis_rolling_m, semi_axis_lateral_m) = if curv_x <= curv_y {
        (a_major, b_minor)
    } else {
        (b_minor, a_major)
    };

    // Step 3.
    Ok(HertzContact {
        hertz_constant_n_per_m1_5: normal_force_n / (approach_m * approach_m.sqrt()),
        semi_axis_rolling_m,
        semi_axis_lateral_m,
        approach_m,
        max_pressure_pa: 3.0 * normal_force_n / (2.0 * PI * a_major * b_minor),
    })
}

/// The hot-path Hertz law: N = K_H delta^(3/2) and semi-axes scaling as N^(1/3). Copy, no
/// allocation.
#[derive(Clone, Copy, Debug)]
pub struct HertzLaw {
    hertz_constant_n_per_m1_5: f64,
    /// a / N^(1/3) and b / N^(1/3), so that one cbrt per call gives both semi-axes.
    rolling_per_cbrt_force: f64,
    lateral_per_cbrt_force: f64,
}

impl HertzLaw {
    /// From a contact computed by `hertz_contact` (its load is recovered as K_H delta^(3/2)).
    pub fn from_contact(contact: &HertzContact) -> Self {
        let cbrt_ref = contact.normal_force_n().cbrt();
        HertzLaw {
            hertz_constant_n_per_m1_5: contact.hertz_constant_n_per_m1_5,
            rolling_per_cbrt_force: contact.semi_axis_rolling_m / cbrt_ref,
            lateral_per_cbrt_force: contact.semi_axis_lateral_m / cbrt_ref,
        }
    }

    /// From a given constant K_H and the semi-axes (a, b) at a reference normal force.
    pub fn new(
        hertz_constant_n_per_m1_5: f64,
        reference_force_n: f64,
        semi_axis_rolling_ref_m: f64,
        semi_axis_lateral_ref_m: f64,
    ) -> KernelResult<Self> {
        check_positive("hertz_constant_n_per_m1_5", hertz_constant_n_per_m1_5)?;
        check_positive("reference_force_n", reference_force_n)?;
        check_positive("semi_axis_rolling_ref_m", semi_axis_rolling_ref_m)?;
        check_positive("semi_axis_lateral_ref_m", semi_axis_lateral_ref_m)?;
        let cbrt_ref = reference_force_n.cbrt();
        Ok(HertzLaw {
            hertz_constant_n_per_m1_5,
            rolling_per_cbrt_force: semi_axis_rolling_ref_m / cbrt_ref,
            lateral_per_cbrt_force: semi_axis_lateral_ref_m / cbrt_ref,
        })
    }

    /// From K_H and the semi-axes per cube root of the normal force, unchecked: the contact
    /// geometry's rows (`crate::contact::geometry`), checked when their table is built.
    #[inline]
    pub fn from_parts(
        hertz_constant_n_per_m1_5: f64,
        rolling_per_cbrt_force: f64,
        lateral_per_cbrt_force: f64,
    ) -> Self {
        HertzLaw {
            hertz_constant_n_per_m1_5,
            rolling_per_cbrt_force,
            lateral_per_cbrt_force,
        }
    }

    pub fn hertz_constant_n_per_m1_5(&self) -> f64 {
        self.hertz_constant_n_per_m1_5
    }

    /// Normal force K_H delta^(3/2) for a penetration delta > 0, else 0 (the wheel has left the
    /// rail). NaN propagates.
    #[inline]
    pub fn force_n(&self, penetration_m: f64) -> f64 {
        if penetration_m > 0.0 {
            self.hertz_constant_n_per_m1_5 * penetration_m * penetration_m.sqrt()
        } else if penetration_m.is_nan() {
            f64::NAN
        } else {
            0.0
        }
    }

    /// The approach delta = (N / K_H)^(2/3) that carries the normal force N > 0.
    pub fn approach_m(&self, normal_force_n: f64) -> f64 {
        (normal_force_n / self.hertz_constant_n_per_m1_5).powf(2.0 / 3.0)
    }

    /// Tangent stiffness at the approach that carries N > 0, written in N:
    /// dN/d(delta) = 1.5 K_H^(2/3) N^(1/3).
    pub fn stiffness_at_force_n_per_m(&self, normal_force_n: f64) -> f64 {
        1.5 * self.hertz_constant_n_per_m1_5.powf(2.0 / 3.0) * normal_force_n.cbrt()
    }

    /// Tangent stiffness dN/d(delta) = 1.5 K_H delta^(1/2) for delta > 0, else 0.
    #[inline]
    pub fn stiffness_n_per_m(&self, penetration_m: f64) -> f64 {
        if penetration_m > 0.0 {
            1.5 * self.hertz_constant_n_per_m1_5 * penetration_m.sqrt()
        } else {
            0.0
        }
    }

    /// Semi-axes (rolling a, lateral b) at a normal force: the reference ones times
    /// (N / N_ref)^(1/3); (0, 0) for N <= 0.
    #[inline]
    pub fn semi_axes_m(&self, normal_force_n: f64) -> (f64, f64) {
        if normal_force_n > 0.0 {
            let s = normal_force_n.cbrt();
            (
                self.rolling_per_cbrt_force * s,
                self.lateral_per_cbrt_force * s,
            )
        } else if normal_force_n.is_nan() {
            (f64::NAN, f64::NAN)
        } else {
            (0.0, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: f64 = 210e9;
    const NU: f64 = 0.3;
    const R_W: f64 = 0.46;
    const R_R: f64 = 0.30;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn elliptic_integrals_known_values() {
        // Reference values from mpmath at 30 digits (rounded to double). K from the AGM is
        // accurate to a couple of ulp (4e-16). E = K (1 - S) loses about log2(K/E) bits to the
        // subtraction as m -> 1: 4e-16 up to m = 0.9, and 2e-15 at m = 0.999999 (K/E = 8.3).
        let cases = [
            (0.0, PI / 2.0, PI / 2.0),
            (0.5, 1.8540746773013719, 1.3506438810476755),
            (0.9, 2.5780921133481733, 1.1047747327040733),
            (0.999999, 8.294051463601062, 1.0000038970261722),
            (1e-8, 1.5707963307218875, 1.5707963228679058),
        ];
        for (m, k_ref, e_ref) in cases {
            let (k, e) = elliptic_k_e(m);
            assert!(
                rel(k, k_ref) < 4e-16,
                "K({m}) = {k:.17}, expected {k_ref:.17}"
            );
            let tol_e = if m <= 0.9 { 4e-16 } else { 2e-15 };
            assert!(
                rel(e, e_ref) < tol_e,
                "E({m}) = {e:.17}, expected {e_ref:.17}"
            );
        }
        // K(0) = E(0) = pi/2 exactly: a = b = 1 from the start.
        assert_eq!(elliptic_k_e(0.0), (PI / 2.0, PI / 2.0));
        assert!(elliptic_k_e(-0.1).0.is_nan());
        assert!(elliptic_k_e(1.1).1.is_nan());
        assert_eq!(elliptic_k_e(1.0), (f64::INFINITY, 1.0));
    }

    #[test]
    fn axis_ratio_solves_the_elliptic_equation() {
        for r in [1e-4, 0.01, 0.3, 0.552, 0.9, 0.999999] {
            let g = axis_ratio_for_curvature_ratio(r);
            assert!(g > 0.0 && g < 1.0);
            // Bisection to the last bit of g and a slope of order 1: residual ~1e-16, allow 1e-14.
            assert!(
                (curvature_ratio_of_axis_ratio(g) - r).abs() < 1e-14,
                "r {r}, g {g}"
            );
            // The textbook form (K - E)/(E/g^2 - K) loses digits to cancellation as g -> 1
            // (relative error ~ eps / (1 - g^2)), so check it only away from g = 1, to 1e-12.
            if r <= 0.9 {
                let (k, e) = elliptic_k_e(1.0 - g * g);
                let lhs = (k - e) / (e / (g * g) - k);
                assert!(rel(lhs, r) < 1e-12, "r {r}: g {g}, lhs {lhs}");
            }
        }
        assert_eq!(axis_ratio_for_curvature_ratio(1.0), 1.0);
    }

    #[test]
    fn check_values_of_contact_md_at_100_kn() {
        let c = hertz_contact(R_W, R_R, E, NU, 100e3).unwrap();
        // docs/contact.md gives each value to 3 or 4 significant digits: compare to half a unit in
        // the last digit given.
        let a_mm = c.semi_axis_rolling_m * 1e3;
        let b_mm = c.semi_axis_lateral_m * 1e3;
        assert!((a_mm - 7.162).abs() <= 0.0005, "a = {a_mm} mm");
        assert!((b_mm - 5.387).abs() <= 0.0005, "b = {b_mm} mm");
        assert!(
            (a_mm / b_mm - 1.329).abs() <= 0.0005,
            "a/b = {}",
            a_mm / b_mm
        );
        assert!(
            (c.approach_m * 1e3 - 0.1041).abs() <= 0.00005,
            "delta = {}",
            c.approach_m
        );
        assert!(
            (c.max_pressure_pa / 1e6 - 1238.0).abs() <= 0.5,
            "p0 = {}",
            c.max_pressure_pa
        );
        assert!((c.hertz_constant_n_per_m1_5 / 1e10 - 9.41).abs() <= 0.005);
        let k_lin = 1.5 * c.hertz_constant_n_per_m1_5.powf(2.0 / 3.0) * 100e3_f64.cbrt();
        assert!(
            (k_lin / 1e9 - 1.44).abs() <= 0.005,
            "linearised stiffness {k_lin}"
        );
        // The helper is the same quantity (1e-12: two algebraically equal round-off paths).
        assert!(rel(c.linearised_stiffness_n_per_m(), k_lin) < 1e-12);
        // p0 = 3N/(2 pi a b) with the rolling/lateral axes too (same product).
        assert!(rel(c.normal_force_n(), 100e3) < 1e-12);
    }

    #[test]
    fn major_axis_follows_the_smaller_curvature() {
        // Swapping the radii swaps the axes and leaves everything else unchanged (1e-12: the
        // same arithmetic up to the order of A + B).
        let c = hertz_contact(R_W, R_R, E, NU, 80e3).unwrap();
        let s = hertz_contact(R_R, R_W, E, NU, 80e3).unwrap();
        assert!(c.semi_axis_rolling_m > c.semi_axis_lateral_m);
        assert!(rel(s.semi_axis_rolling_m, c.semi_axis_lateral_m) < 1e-12);
        assert!(rel(s.semi_axis_lateral_m, c.semi_axis_rolling_m) < 1e-12);
        assert!(rel(s.hertz_constant_n_per_m1_5, c.hertz_constant_n_per_m1_5) < 1e-12);
    }

    #[test]
    fn hertz_constant_does_not_depend_on_the_load() {
        // K_H is N/delta^1.5 and delta ~ N^(2/3): equal up to round-off of cbrt and powers
        // (1e-13 relative).
        let k1 = hertz_contact(R_W, R_R, E, NU, 10e3).unwrap();
        let k2 = hertz_contact(R_W, R_R, E, NU, 100e3).unwrap();
        let k3 = hertz_contact(R_W, R_R, E, NU, 250e3).unwrap();
        let k = k1.hertz_constant_n_per_m1_5;
        assert!(rel(k2.hertz_constant_n_per_m1_5, k) < 1e-13);
        assert!(rel(k3.hertz_constant_n_per_m1_5, k) < 1e-13);
    }

    #[test]
    fn semi_axes_scale_as_cube_root_of_load() {
        // hertz_contact at two loads and the law built from the first agree with the N^(1/3)
        // scaling to round-off (1e-13 relative).
        let c1 = hertz_contact(R_W, R_R, E, NU, 40e3).unwrap();
        let c2 = hertz_contact(R_W, R_R, E, NU, 135e3).unwrap();
        let s = (135e3_f64 / 40e3).cbrt();
        assert!(rel(c2.semi_axis_rolling_m, c1.semi_axis_rolling_m * s) < 1e-13);
        assert!(rel(c2.semi_axis_lateral_m, c1.semi_axis_lateral_m * s) < 1e-13);
        let law = HertzLaw::from_contact(&c1);
        let (a, b) = law.semi_axes_m(135e3);
        assert!(rel(a, c2.semi_axis_rolling_m) < 1e-13);
        assert!(rel(b, c2.semi_axis_lateral_m) < 1e-13);
        assert_eq!(law.semi_axes_m(0.0), (0.0, 0.0));
        assert_eq!(law.semi_axes_m(-5.0), (0.0, 0.0));
        // The law from a given constant and reference axes scales the same way.
        let law2 = HertzLaw::new(
            c1.hertz_constant_n_per_m1_5,
            40e3,
            c1.semi_axis_rolling_m,
            c1.semi_axis_lateral_m,
        )
        .unwrap();
        let (a2, b2) = law2.semi_axes_m(135e3);
        assert!(rel(a2, a) < 1e-15 && rel(b2, b) < 1e-15);
    }

    #[test]
    fn force_law_is_k_delta_to_the_1_5_and_zero_without_contact() {
        let law = HertzLaw::new(9.41e10, 100e3, 7e-3, 5e-3).unwrap();
        for d in [1e-7_f64, 5e-5, 1.041e-4, 3e-4] {
            // Same expression as the definition: exact up to the one rounding of powf (1e-15).
            let f: f64 = 9.41e10 * d.powf(1.5);
            assert!(rel(law.force_n(d), f) < 1e-15);
        }
        assert_eq!(law.force_n(0.0), 0.0);
        assert_eq!(law.force_n(-1e-4), 0.0);
        assert!(law.force_n(f64::NAN).is_nan());
        // And it inverts hertz_contact's approach: N(delta(N)) = N (1e-13 relative).
        let c = hertz_contact(R_W, R_R, E, NU, 100e3).unwrap();
        let law = HertzLaw::from_contact(&c);
        assert!(rel(law.force_n(c.approach_m), 100e3) < 1e-13);
        assert_eq!(law.stiffness_n_per_m(-1.0), 0.0);
        assert!(
            rel(
                law.stiffness_n_per_m(c.approach_m),
                c.linearised_stiffness_n_per_m()
            ) < 1e-15
        );
    }

    #[test]
    fn sphere_on_plane_limit() {
        // R_w = R_r = R is a sphere of radius R on a plane: g = 1, a = b and
        // K_H = (4/3) E* sqrt(R). Only round-off separates the two (1e-13 relative).
        let r = 0.3;
        let c = hertz_contact(r, r, E, NU, 100e3).unwrap();
        let e_star = E / (2.0 * (1.0 - NU * NU));
        let k_ref = 4.0 / 3.0 * e_star * r.sqrt();
        assert!(rel(c.hertz_constant_n_per_m1_5, k_ref) < 1e-13);
        assert!(rel(c.semi_axis_rolling_m, c.semi_axis_lateral_m) < 1e-15);
        // Hertz: a^3 = 3 N R / (4 E*).
        let a_ref = (3.0 * 100e3 * r / (4.0 * e_star)).cbrt();
        assert!(rel(c.semi_axis_rolling_m, a_ref) < 1e-13);
    }

    #[test]
    fn near_equal_radii_approach_the_sphere_continuously() {
        // g -> 1 without a jump: a radius ratio 1 + 1e-6 changes K_H by O(1e-6) only.
        let c = hertz_contact(0.3 * (1.0 + 1e-6), 0.3, E, NU, 100e3).unwrap();
        let s = hertz_contact(0.3, 0.3, E, NU, 100e3).unwrap();
        assert!(rel(c.hertz_constant_n_per_m1_5, s.hertz_constant_n_per_m1_5) < 1e-5);
        assert!(c.semi_axis_rolling_m >= c.semi_axis_lateral_m);
    }

    #[test]
    fn bad_arguments_are_rejected_with_their_name() {
        let cases: [(f64, f64, f64, f64, f64, &str); 8] = [
            (0.0, R_R, E, NU, 1e5, "wheel_radius_m"),
            (f64::NAN, R_R, E, NU, 1e5, "wheel_radius_m"),
            (R_W, -0.3, E, NU, 1e5, "crown_radius_m"),
            (R_W, R_R, f64::INFINITY, NU, 1e5, "youngs_modulus_pa"),
            (R_W, R_R, E, 0.5, 1e5, "poisson_ratio"),
            (R_W, R_R, E, -1.0, 1e5, "poisson_ratio"),
            (R_W, R_R, E, NU, 0.0, "normal_force_n"),
            (R_W, R_R, E, NU, f64::NAN, "normal_force_n"),
        ];
        for (rw, rr, e, nu, n, name) in cases {
            let err = hertz_contact(rw, rr, e, nu, n).unwrap_err();
            let msg = err.to_string();
            assert!(msg.starts_with(name), "{msg}");
            assert!(msg.contains("expected"), "{msg}");
        }
        assert!(HertzLaw::new(0.0, 1.0, 1.0, 1.0).is_err());
        assert!(HertzLaw::new(1.0, 1.0, 1.0, -1.0).is_err());
    }
}

//! Frictional work laid down on the rails (docs/corrugation.md "Method").
//!
//! After each accepted step the contact of every wheel is solved once more by FASTSIM with its
//! element field (`Fastsim::field`): each element's frictional power per unit area |p . s|,
//! times the step, is laid down at the rail point under the element, the wheel's contact point
//! plus the element's x, spread over the V dt of rail centred there (so the work sampled at
//! the step's start is laid where it was done: laid over the V dt ahead instead, it lands half
//! a step late, a phase lag of k V dt / 2 in every wavelength's wear), on a uniform grid of nodes x_k = k L / n along each rail's ring
//! (linear sharing between the two nodes around the point, so a moving patch deposits
//! smoothly). Each element counts with the share dy / (2 b) of the patch width it covers, so
//! the grid holds the frictional work per unit area averaged across the patch width; as the
//! patch passes a rail point its length filters the work by itself.

use crate::contact::fastsim::{Element, ElementSink};
use crate::error::{KernelError, KernelResult};
use crate::system::{ContactState, System};

/// Frictional work per unit area on a uniform grid along each rail's ring.
#[derive(Clone, Debug)]
pub struct WearGrid {
    length_m: f64,
    cells: usize,
    /// Work per unit length of rail per unit patch width, rail by rail, J/m (divided by the
    /// spacing on reading).
    work: Vec<f64>,
}

impl WearGrid {
    /// A grid of `cells` nodes on each of `rails` rings of `length_m`.
    pub fn new(rails: usize, length_m: f64, cells: usize) -> KernelResult<Self> {
        if cells < 1 {
            return Err(KernelError::invalid("wear cells", cells, "at least 1"));
        }
        if !(length_m.is_finite() && length_m > 0.0) {
            return Err(KernelError::invalid(
                "length_m",
                length_m,
                "a finite number > 0",
            ));
        }
        Ok(WearGrid {
            length_m,
            cells,
            work: vec![0.0; rails * cells],
        })
    }

    pub fn cells(&self) -> usize {
        self.cells
    }

    pub fn spacing_m(&self) -> f64 {
        self.length_m / self.cells as f64
    }

    /// Lay `amount` (J/m: work per unit patch width) down at `x_m` on `rail`, shared linearly
    /// between the two nodes around it.
    #[inline]
    pub fn deposit(&mut self, rail: usize, x_m: f64, amount: f64) {
        let n = self.cells;
        let u = x_m.rem_euclid(self.length_m) / self.length_m * n as f64;
        let i = (u.floor() as usize).min(n - 1);
        let frac = u - i as f64;
        let j = if i + 1 == n { 0 } else { i + 1 };
        let row = &mut self.work[rail * n..(rail + 1) * n];
        row[i] += amount * (1.0 - frac);
        row[j] += amount * frac;
    }

    /// Lay `amount` (J/m) down spread evenly over [x_m, x_m + length_m] on `rail`: the
    /// integral of each node's hat function over the segment, so that segments that tile the
    /// ring give a uniform deposit whatever their length against the spacing.
    pub fn deposit_segment(&mut self, rail: usize, x_m: f64, length_m: f64, amount: f64) {
        let n = self.cells;
        let inv = n as f64 / self.length_m;
        let width = length_m * inv;
        if width <= 1e-12 {
            return self.deposit(rail, x_m, amount);
        }
        let a = x_m.rem_euclid(self.length_m) * inv;
        let b = a + width;
        // the antiderivative of the hat function max(0, 1 - |u|)
        let big_h = |u: f64| {
            if u <= -1.0 {
                0.0
            } else if u <= 0.0 {
                0.5 * (u + 1.0) * (u + 1.0)
            } else if u <= 1.0 {
                1.0 - 0.5 * (1.0 - u) * (1.0 - u)
            } else {
                1.0
            }
        };
        let row = &mut self.work[rail * n..(rail + 1) * n];
        let scale = amount / width;
        let first = a.floor() as i64;
        let last = b.ceil() as i64 + 1;
        for k in first..=last {
            let share = big_h(b - k as f64) - big_h(a - k as f64);
            if share != 0.0 {
                row[k.rem_euclid(n as i64) as usize] += scale * share;
            }
        }
    }

    /// Lay the work of one step, `amount` (J/m) sampled with the contact at `x_m`, over the
    /// `travel_m` (V dt) of rail centred on `x_m`: the steps' segments tile the rail the wheel
    /// passes over, and each sample sits at its segment's midpoint (the midpoint rule, so a
    /// sinusoidal work rate is laid without a phase error).
    pub fn deposit_step(&mut self, rail: usize, x_m: f64, travel_m: f64, amount: f64) {
        self.deposit_segment(rail, x_m - 0.5 * travel_m, travel_m, amount);
    }

    /// Add the work of one step of `dt_s` for every wheel of `system` in the contact states
    /// `contacts` (one per wheel, an evaluation's): each element's work is spread over the V dt
    /// of rail centred under it (`deposit_step`).
    pub fn accumulate(&mut self, system: &System, contacts: &[ContactState], dt_s: f64) {
        let travel = system.speed_m_per_s() * dt_s;
        for (w, c) in contacts.iter().enumerate() {
            if let Some(patch) = system.contact_patch(w, c) {
                let width = 2.0 * patch.semi_axes_m.1;
                let mut sink = Depositor {
                    grid: self,
                    rail: patch.rail,
                    origin_m: patch.position_m,
                    travel_m: travel,
                    scale: dt_s / width,
                };
                system.contact_field(&patch, &mut sink);
            }
        }
    }

    /// The work per unit area (J/m^2, averaged across the patch width) at the nodes, rail by
    /// rail ((rails * cells,), node k of rail r at r * cells + k).
    pub fn work_per_area_j_per_m2(&self) -> Vec<f64> {
        let inv = 1.0 / self.spacing_m();
        self.work.iter().map(|w| w * inv).collect()
    }

    pub fn clear(&mut self) {
        self.work.iter_mut().for_each(|w| *w = 0.0);
    }
}

/// Lays each element's work down under it.
struct Depositor<'a> {
    grid: &'a mut WearGrid,
    rail: usize,
    origin_m: f64,
    /// V dt.
    travel_m: f64,
    /// dt / (2 b).
    scale: f64,
}

impl ElementSink for Depositor<'_> {
    const ACTIVE: bool = true;
    #[inline]
    fn element(&mut self, e: &Element) {
        let amount = e.frictional_power_w_per_m2 * e.area_m2 * self.scale;
        self.grid
            .deposit_step(self.rail, self.origin_m + e.x_m, self.travel_m, amount);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deposits_are_shared_linearly_and_wrap_around_the_ring() {
        let mut g = WearGrid::new(2, 2.0, 4).unwrap();
        // spacing 0.5 m: 0.125 m lies a quarter of the way from node 0 to node 1
        g.deposit(1, 0.125, 1.0);
        // 1.875 m lies 3/4 of the way from node 3 to node 0 (across the joint); -0.125 is 1.875
        g.deposit(0, 1.75 + 0.125, 2.0);
        g.deposit(0, -0.125, 2.0);
        let w = g.work_per_area_j_per_m2();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        // rail 1: 0.75 and 0.25 of 1 J/m, over the 0.5 m spacing
        assert!(close(w[4], 1.5) && close(w[5], 0.5), "{w:?}");
        assert!(close(w[3], 2.0) && close(w[0], 6.0), "{w:?}");
        // nothing is lost: the sum times the spacing is what went in
        let total: f64 = w.iter().sum::<f64>() * g.spacing_m();
        assert!(close(total, 5.0));
        g.clear();
        assert!(g.work_per_area_j_per_m2().iter().all(|&v| v == 0.0));
        assert!(WearGrid::new(1, 1.0, 0).is_err());
        // segments: all of the amount goes in, and segments of any length that tile the ring
        // give the same value at every node (to round-off)
        for steps in [40, 8, 5, 3] {
            // segments of 0.1, 0.5, 0.8 and 1.33 spacings
            let travel = 2.0 / steps as f64;
            let len = travel;
            let mut g = WearGrid::new(1, 2.0, 4).unwrap();
            for s in 0..steps {
                g.deposit_segment(0, 0.013 + s as f64 * len, len, 1.0);
            }
            let w = g.work_per_area_j_per_m2();
            for v in &w {
                assert!((v - steps as f64 / 2.0).abs() < 1e-9, "{travel}: {w:?}");
            }
            let mut g = WearGrid::new(1, 2.0, 4).unwrap();
            g.deposit_segment(0, 1.9, travel, 3.0);
            let total: f64 = g.work_per_area_j_per_m2().iter().sum::<f64>() * g.spacing_m();
            assert!((total - 3.0).abs() < 1e-12, "{travel}: {total}");
        }
        assert!(WearGrid::new(1, 0.0, 4).is_err());
    }

    #[test]
    fn a_sampled_sinusoidal_work_rate_is_laid_without_a_phase_lag() {
        // a work rate cos(k x) sampled at the steps' starts x_i = i V dt and laid step by
        // step: its grid's Fourier coefficient at k must have the phase of the rate itself
        // (zero). A step of V dt = 1/9 of the wavelength is the standard preset's at 40 m/s
        // over 32 mm corrugation; laid over the V dt ahead it would lag by k V dt / 2 = 0.35
        // rad. Centred, what is left is the grid's and the samples' discreteness: the samples
        // are symmetric about x = 0 on this ring, so the phase vanishes to round-off.
        let (length, cells, harmonic, steps) = (2.0, 720, 10usize, 90usize);
        let k = 2.0 * std::f64::consts::PI * harmonic as f64 / length;
        let travel = length / steps as f64;
        let mut g = WearGrid::new(1, length, cells).unwrap();
        for i in 0..steps {
            let x = i as f64 * travel;
            g.deposit_step(0, x, travel, (k * x).cos() * travel);
        }
        let w = g.work_per_area_j_per_m2();
        let (mut re, mut im) = (0.0, 0.0);
        for (n, v) in w.iter().enumerate() {
            let x = n as f64 * length / cells as f64;
            re += v * (k * x).cos();
            im -= v * (k * x).sin();
        }
        let phase = im.atan2(re);
        assert!(phase.abs() < 1e-9, "phase {phase} rad");
        // and the amplitude is the rate's, filtered by the segment (sinc(k V dt / 2)) and the
        // grid's hat (sinc^2(k dx / 2)); to 1e-6, as the samples' images at 10 + 90 j and the
        // nodes' at 10 + 720 j alias a few 1e-7 back onto the 10th harmonic
        let sinc = |u: f64| u.sin() / u;
        let want = 0.5
            * cells as f64
            * sinc(0.5 * k * travel)
            * sinc(0.5 * k * length / cells as f64).powi(2);
        assert!((re - want).abs() < 1e-6 * want, "{re} against {want}");
    }
}

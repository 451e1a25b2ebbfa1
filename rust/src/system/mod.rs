//! The coupled system: rails, substructures, pads, supports, vehicle and contact, with its
//! state layout and the one right-hand side that joins them (docs/model.md sections 2-9).
//!
//! State y = [d; v] with displacements d = [rail 0 modes | rail 1 modes | substructure modal
//! coordinates ... | vehicle coordinates] and v their rates.
//!
//! Everything is fixed when the system is built: the pads, seats, supports and substructures
//! are compiled into a `FastPlan` there, so the fields stay private and nothing can change
//! them afterwards. An evaluation reads the system (`&self`) and writes only into a
//! `Workspace` (`workspace.rs`), which also holds the contact states it found. The static
//! solution is in `tangent.rs` (the tangent's blocks; with R `tangent_residual.rs`) and
//! `statics.rs` (their factorisation, the solves and Newton's method).

use crate::contact::fastsim::{ElementSink, Fastsim, TangentialForces};
use crate::contact::geometry::{ContactPoint, WheelGeometry, WheelLaw};
use crate::contact::hertz::HertzLaw;
use crate::contact::kalker::kalker_coefficients;
use crate::contact::profile::PeriodicProfile;
use crate::error::{KernelError, KernelResult};
use crate::track::coupling::FastPlan;
use crate::track::modal::{Axis, ComponentTable, CyclicBasis, PointTable};
use crate::track::pad::{axis_force, section_point, Pad, Point6};
use crate::track::residual::Residual;
use crate::track::substructure::Substructure;
use crate::vehicle::Vehicle;

mod residual;
pub mod statics;
mod tangent;
mod tangent_residual;
mod workspace;

use residual::ResidualScratch;

use workspace::{RailHead, TableHead};
pub use workspace::{Rhs, Workspace};

/// Rail data shared by every rail of the track (all rails are the same section).
#[derive(Clone, Debug)]
pub struct Rails {
    pub count: usize,
    pub basis: CyclicBasis,
    pub omega2: Vec<f64>,
    /// 2 xi omega per mode.
    pub damping: Vec<f64>,
    /// Generalised modal force of the rail's weight per unit g.
    pub gravity_force: Vec<f64>,
    pub foot_below_axis_m: f64,
    pub head_above_axis_m: f64,
}

/// Wheel-rail contact settings (docs/model.md section 7).
#[derive(Clone, Debug)]
pub struct Contact {
    pub hertz: HertzLaw,
    pub tangential: Option<Fastsim>,
    pub shear_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub friction_coefficient: f64,
    /// The creep forces act on the rail modes up to this frequency (`crate::contact::creep_band`);
    /// infinity: every mode.
    pub creep_max_frequency_hz: f64,
    /// The contact geometry of each wheel on its rail from the wheel and rail profiles
    /// (`crate::contact::geometry`); empty: a cylindrical wheel on the crown, its contact
    /// at the top of the rail (the model before the profiles, bit for bit).
    pub geometry: Vec<WheelGeometry>,
}

/// What the contact geometry of the profiles gives a wheel at one instant (track frame).
#[derive(Clone, Copy, Debug, Default)]
pub struct GeometryState {
    /// The wheel's lateral position relative to its rail head (m).
    pub lateral_m: f64,
    /// The contact point's y from the rail's centre line, and from the wheel's taping line (m).
    pub rail_lateral_m: f64,
    pub wheel_lateral_m: f64,
    pub contact_angle_rad: f64,
    pub rolling_radius_m: f64,
    /// The contact force on the wheel along y (Y) and z (Q), N: both patches' in two-point
    /// contact.
    pub lateral_force_n: f64,
    pub vertical_force_n: f64,
    /// The contact ellipse's semi-axes (rolling, lateral) and Kalker's coefficients.
    pub semi_axes_m: (f64, f64),
    pub coefficients: [f64; 3],
    /// The wear number T gamma: the creep forces' frictional work per metre rolled,
    /// -(F_x xi_x + F_y xi_y + M_z phi) with the forces on the wheel (N = J/m), summed over
    /// both patches in two-point contact.
    pub wear_number_n: f64,
    /// The second patch where the table has a second contact at the wheel's place (its force
    /// 0 while its gap is open), None where it has none.
    pub second: Option<SecondPatch>,
}

/// The second patch of a wheel in two-point contact (`GeometryState::second`).
#[derive(Clone, Copy, Debug, Default)]
pub struct SecondPatch {
    pub normal_force_n: f64,
    pub rail_lateral_m: f64,
    pub wheel_lateral_m: f64,
    pub contact_angle_rad: f64,
    pub rolling_radius_m: f64,
    pub creepages: [f64; 3],
    pub forces: TangentialForces,
}

/// Everything the contact of one wheel gives at one instant (forces on the wheel).
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactState {
    pub position_m: f64,
    pub normal_force_n: f64,
    pub forces: TangentialForces,
    pub creepages: [f64; 3],
    pub rail_displacement_m: f64,
    pub wheel_displacement_m: f64,
    /// With the profiles' geometry: the contact on it (None without).
    pub geometry: Option<GeometryState>,
}

/// One patch of a wheel on the profiles (`System::profiled_patch`).
struct ProfiledPatch {
    normal_n: f64,
    semi_axes_m: (f64, f64),
    creepages: [f64; 3],
    forces: TangentialForces,
    /// The force on the wheel at the contact point (track frame).
    at_contact: Point6,
    on_wheel: Point6,
    on_rail: Axis,
    wear_number_n: f64,
}

/// A wheel's contact ellipse and creepages at one instant, as `System::contact_patch` gives it.
#[derive(Clone, Copy, Debug)]
pub struct ContactPatch {
    pub rail: usize,
    /// Contact point on the ring, wrapped onto [0, L), m.
    pub position_m: f64,
    pub semi_axes_m: (f64, f64),
    pub normal_force_n: f64,
    pub creepages: [f64; 3],
    pub coefficients: [f64; 3],
}

/// A recorded quantity besides the wheel channels (docs/case-format.md `[output]`).
#[derive(Clone, Debug)]
pub enum Probe {
    /// Bending moment of a substructure: moment shape . q (N m).
    Moment { sub: usize, shape: Vec<f64> },
    /// Ballast force under a substructure (N, compressive positive): the listed ground
    /// supports plus an internal Winkler bed, bed . q + bed_rate . v.
    Ballast {
        sub: usize,
        supports: Vec<usize>,
        bed: Vec<f64>,
        bed_rate: Vec<f64>,
    },
    /// Component `component` (0..6: x, y, z forces, then moments about x, y, z; N or N m)
    /// of the force the pad of a seat (global seat index) exerts on the rail: component 2 is
    /// the vertical force, compressive positive.
    Pad { seat: usize, component: usize },
    /// Linear in the modal displacements of one rail: shape . q (the rail's bending moment at
    /// a fixed point, its shape built from the mode shapes by railcyc.model.rail).
    Rail { rail: usize, shape: Vec<f64> },
    /// A vehicle coordinate (m or rad), or its acceleration (m/s^2 or rad/s^2) read from the
    /// right-hand side the record's step evaluates anyway.
    Vehicle {
        coordinate: usize,
        acceleration: bool,
    },
}

pub struct System {
    rails: Rails,
    subs: Vec<Substructure>,
    pad: Pad,
    vehicle: Vehicle,
    contact: Contact,
    speed_m_per_s: f64,
    gravity_m_per_s2: f64,
    start_position_m: f64,
    /// Rail irregularity of each rail, and radius deviation of each wheel.
    rail_profiles: Vec<PeriodicProfile>,
    wheel_profiles: Vec<PeriodicProfile>,
    // layout
    sub_offset: Vec<usize>,
    vehicle_offset: usize,
    n_dof: usize,
    // seats in one flat list, with the harmonics at their fixed positions precomputed
    seat_list: Vec<(usize, usize)>,
    seat_tables: Vec<PointTable>,
    /// Static problem: the rail under the contact moves with the load (da/dt = -V da/dx), so
    /// the rail adds nothing to the creepages.
    quasi_static: bool,
    /// The pads, seats, supports and substructures compiled for the right-hand side: seats on
    /// a uniform grid of the ring through FFTs, the others one by one.
    plan: FastPlan,
    /// The rail shapes component by component, to be set at the wheel's contact point (each
    /// workspace takes a copy).
    contact_table: ComponentTable,
    /// Generalised gravity force per unit g of every rail and substructure coordinate.
    gravity_per_g: Vec<f64>,
    /// Kalker's coefficients of the contact ellipse: its semi-axes scale together as
    /// N^(1/3), so a/b and with it the coefficients are one pair of numbers per run.
    kalker: Option<[f64; 3]>,
    probes: Vec<Probe>,
    /// The residual flexibility of the truncated rail modes (`with_residual`); None: the
    /// modes alone, the right-hand side as before it existed.
    residual: Option<Residual>,
    /// With R, per rail: its seats' positions on the ring in [0, L), sorted, with their global
    /// index (`seats_in_reach`).
    seats_by_x: Vec<Vec<(f64, usize)>>,
}

impl System {
    /// Check and compile a system (no probes, dynamic contact; see `with_probes` and
    /// `quasi_static`).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        rails: Rails,
        subs: Vec<Substructure>,
        pad: Pad,
        vehicle: Vehicle,
        contact: Contact,
        speed_m_per_s: f64,
        gravity_m_per_s2: f64,
        start_position_m: f64,
        rail_profiles: Vec<PeriodicProfile>,
        wheel_profiles: Vec<PeriodicProfile>,
    ) -> KernelResult<Self> {
        let n_modes = rails.basis.n_modes();
        for (name, v) in [
            ("rail omega", &rails.omega2),
            ("rail damping", &rails.damping),
            ("rail gravity_force", &rails.gravity_force),
        ] {
            if v.len() != n_modes {
                return Err(KernelError::Shape {
                    name: name.into(),
                    got: v.len().to_string(),
                    expected: format!("{n_modes} (one per mode)"),
                });
            }
        }
        if !(1..=2).contains(&rails.count) {
            return Err(KernelError::invalid("rails", rails.count, "1 or 2"));
        }
        for (name, v) in [
            ("speed_m_per_s", speed_m_per_s),
            ("gravity_m_per_s2", gravity_m_per_s2),
            ("start_position_m", start_position_m),
        ] {
            if !v.is_finite() {
                return Err(KernelError::invalid(name, v, "a finite number"));
            }
        }
        if speed_m_per_s < 0.0 {
            return Err(KernelError::invalid("speed_m_per_s", speed_m_per_s, ">= 0"));
        }
        if contact.tangential.is_some() && speed_m_per_s <= 0.0 {
            return Err(KernelError::invalid(
                "speed_m_per_s",
                speed_m_per_s,
                "> 0 when tangential contact is on (creepages divide by V)",
            ));
        }
        for (i, w) in vehicle.wheels.iter().enumerate() {
            if w.rail >= rails.count {
                return Err(KernelError::invalid(
                    &format!("wheel {i} rail"),
                    w.rail,
                    &format!("a rail index below {}", rails.count),
                ));
            }
        }
        // one profile for all rails (wheels), or one per rail (wheel)
        let per = |name: &str, p: Vec<PeriodicProfile>, count: usize| match p.len() {
            1 => Ok(vec![p[0].clone(); count]),
            n if n == count => Ok(p),
            n => Err(KernelError::Shape {
                name: name.into(),
                got: n.to_string(),
                expected: format!("1 or {count} profiles"),
            }),
        };
        let n_geometry = contact.geometry.len();
        if n_geometry != 0 && n_geometry != vehicle.wheels.len() {
            return Err(KernelError::Shape {
                name: "contact geometry".into(),
                got: n_geometry.to_string(),
                expected: format!("0 or {} (one table per wheel)", vehicle.wheels.len()),
            });
        }
        let rail_profiles = per("rail_profile", rail_profiles, rails.count)?;
        let wheel_profiles = per("wheel_profile", wheel_profiles, vehicle.wheels.len())?;
        let mut sub_offset = Vec::with_capacity(subs.len());
        let mut offset = rails.count * n_modes;
        let mut seat_list = vec![];
        let mut seat_tables = vec![];
        for (i, s) in subs.iter().enumerate() {
            s.validate(i, rails.count)?;
            sub_offset.push(offset);
            offset += s.n_q();
            for (j, seat) in s.seats.iter().enumerate() {
                seat_list.push((i, j));
                seat_tables.push(rails.basis.point_table(seat.x_m));
            }
        }
        let vehicle_offset = offset;
        let n_dof = offset + vehicle.n();
        let plan = FastPlan::new(
            &rails.basis,
            rails.count,
            -rails.foot_below_axis_m,
            &subs,
            &sub_offset,
            &pad,
            &seat_list,
        )?;
        let contact_table = crate::contact::creep_band::contact_table(
            &rails.basis,
            &rails.omega2,
            contact.creep_max_frequency_hz,
        )?;
        let (a1, b1) = contact.hertz.semi_axes_m(1.0);
        let kalker = kalker_coefficients(a1, b1, contact.poisson_ratio).ok();
        let mut gravity_per_g = vec![];
        for _ in 0..rails.count {
            gravity_per_g.extend_from_slice(&rails.gravity_force);
        }
        for s in &subs {
            gravity_per_g.extend_from_slice(&s.gravity_force);
        }
        Ok(System {
            rails,
            subs,
            pad,
            vehicle,
            contact,
            speed_m_per_s,
            gravity_m_per_s2,
            start_position_m,
            rail_profiles,
            wheel_profiles,
            sub_offset,
            vehicle_offset,
            n_dof,
            seat_list,
            seat_tables,
            quasi_static: false,
            plan,
            contact_table,
            gravity_per_g,
            kalker,
            probes: vec![],
            residual: None,
            seats_by_x: vec![],
        })
    }

    /// The same system for the static problem: the rail adds nothing to the creepages (a load
    /// moving with its own deflection basin).
    pub fn quasi_static(mut self) -> Self {
        self.quasi_static = true;
        self
    }

    /// The same system recording `probes`, each checked against the model.
    pub fn with_probes(mut self, probes: Vec<Probe>) -> KernelResult<Self> {
        self.check_probes(&probes)?;
        self.probes = probes;
        Ok(self)
    }

    /// The same system with the residual flexibility R of the truncated rail modes at the
    /// seats and the wheels (docs/residual-flexibility.md); its pad blocks index the seats in
    /// global order.
    pub fn with_residual(mut self, table: Residual) -> KernelResult<Self> {
        if table.n_seats() != self.seat_list.len() {
            return Err(KernelError::Shape {
                name: "residual seats".into(),
                got: table.n_seats().to_string(),
                expected: format!("{} (the seats of the track)", self.seat_list.len()),
            });
        }
        let rail = |k: usize| {
            let (i, j) = self.seat_list[k];
            self.subs[i].seats[j].rail
        };
        if let Some(b) = table.blocks().iter().find(|b| rail(b.row) != rail(b.col)) {
            return Err(KernelError::invalid(
                "residual pad_pairs",
                format!("({}, {})", b.row, b.col),
                "pairs of seats on one rail (R couples the points of one rail)",
            ));
        }
        self.plan.compile_feet(&self.rails.basis);
        self.residual = Some(table);
        let length = self.length_m();
        let mut by_x = vec![vec![]; self.rails.count];
        for (k, &(i, j)) in self.seat_list.iter().enumerate() {
            let seat = &self.subs[i].seats[j];
            by_x[seat.rail].push((seat.x_m.rem_euclid(length), k));
        }
        for list in &mut by_x {
            list.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        self.seats_by_x = by_x;
        Ok(self)
    }

    /// The same system with every seat through its own shape table (a test's oracle of the
    /// seat-grid transforms).
    #[cfg(test)]
    pub(super) fn with_seats_one_by_one(mut self) -> Self {
        self.plan.without_grid();
        self
    }

    /// Whether the right-hand side has the residual flexibility R.
    pub fn has_residual(&self) -> bool {
        self.residual.is_some()
    }

    pub fn is_quasi_static(&self) -> bool {
        self.quasi_static
    }

    /// Scratch space for evaluating this system (allocated here, once per run).
    pub fn workspace(&self) -> Workspace {
        Workspace {
            force: vec![0.0; self.n_dof],
            vehicle_acc: vec![0.0; self.vehicle.n()],
            head: TableHead {
                harmonics: self.rails.basis.new_harmonics(),
                table: self.contact_table.clone(),
                at_m: None,
            },
            plan: self.plan.scratch(),
            contacts: vec![ContactState::default(); self.n_wheels()],
            residual: self
                .residual
                .as_ref()
                .map(|_| ResidualScratch::new(self.n_seats(), self.n_wheels(), self.contact.hertz)),
        }
    }

    /// Seats that take the per-seat path (off the uniform grid) in the compiled plan.
    pub fn general_seats(&self) -> usize {
        self.plan.general_seats().len()
    }

    pub fn n_dof(&self) -> usize {
        self.n_dof
    }

    pub fn n_wheels(&self) -> usize {
        self.vehicle.wheels.len()
    }

    pub fn n_probes(&self) -> usize {
        self.probes.len()
    }

    pub fn rail_range(&self, rail: usize) -> std::ops::Range<usize> {
        let n = self.rails.basis.n_modes();
        rail * n..(rail + 1) * n
    }

    pub fn sub_range(&self, i: usize) -> std::ops::Range<usize> {
        self.sub_offset[i]..self.sub_offset[i] + self.subs[i].n_q()
    }

    pub fn vehicle_range(&self) -> std::ops::Range<usize> {
        self.vehicle_offset..self.n_dof
    }

    /// The contact patch of wheel w in the contact state `c` (an evaluation's, see
    /// `Workspace::contacts`), for the element field (`contact_field`); None without
    /// tangential contact or without contact.
    pub fn contact_patch(&self, w: usize, c: &ContactState) -> Option<ContactPatch> {
        self.contact.tangential?;
        if c.normal_force_n <= 0.0 {
            return None;
        }
        let ((a, b), coefficients) = match &c.geometry {
            Some(g) => (g.semi_axes_m, g.coefficients),
            None => {
                let (a, b) = self.contact.hertz.semi_axes_m(c.normal_force_n);
                let coefficients = match self.kalker {
                    Some(k) if a.is_finite() && b.is_finite() => k,
                    _ => kalker_coefficients(a, b, self.contact.poisson_ratio).ok()?,
                };
                ((a, b), coefficients)
            }
        };
        Some(ContactPatch {
            rail: self.vehicle.wheels[w].rail,
            position_m: c.position_m,
            semi_axes_m: (a, b),
            normal_force_n: c.normal_force_n,
            creepages: c.creepages,
            coefficients,
        })
    }

    /// FASTSIM's element field of a patch (the same solution as the forces of the step that
    /// set it), element by element into `sink`.
    pub fn contact_field<S: ElementSink>(&self, patch: &ContactPatch, sink: &mut S) {
        if let Some(fastsim) = &self.contact.tangential {
            let (a, b) = patch.semi_axes_m;
            fastsim.field(
                a,
                b,
                patch.normal_force_n,
                patch.creepages,
                self.contact.shear_modulus_pa,
                patch.coefficients,
                self.contact.friction_coefficient,
                self.speed_m_per_s,
                sink,
            );
        }
    }

    pub fn n_rails(&self) -> usize {
        self.rails.count
    }

    pub fn speed_m_per_s(&self) -> f64 {
        self.speed_m_per_s
    }

    pub fn length_m(&self) -> f64 {
        self.rails.basis.length_m()
    }

    /// Position of wheel w on the ring at time t (unwrapped; the basis wraps it).
    #[inline]
    pub fn wheel_position(&self, w: usize, t: f64) -> f64 {
        self.start_position_m + self.vehicle.wheels[w].offset_x_m + self.speed_m_per_s * t
    }

    /// The right-hand side: writes y' into dy and the contact state of every wheel into the
    /// workspace (`Workspace::contacts`). Allocates nothing.
    #[inline]
    pub fn evaluate(&self, ws: &mut Workspace, t: f64, y: &[f64], dy: &mut [f64]) {
        self.evaluate_as(self.quasi_static, ws, t, y, dy);
    }

    /// `evaluate` with the rail's part in the creepages on (dynamic) or off (`quasi_static`).
    fn evaluate_as(
        &self,
        quasi_static: bool,
        ws: &mut Workspace,
        t: f64,
        y: &[f64],
        dy: &mut [f64],
    ) {
        let n = self.n_dof;
        let (d, v) = y.split_at(n);
        let g = self.gravity_m_per_s2;
        let force = &mut ws.force;
        let n_modes = self.rails.basis.n_modes();

        // gravity and constant loads
        let (track, vehicle) = force.split_at_mut(self.vehicle_offset);
        for (f, gr) in track.iter_mut().zip(&self.gravity_per_g) {
            *f = g * gr;
        }
        vehicle.copy_from_slice(&self.vehicle.static_force);

        let mut given = None;
        if let (Some(table), Some(scratch)) = (&self.residual, ws.residual.as_mut()) {
            // the pads and the normal contact with R (system::residual)
            self.residual_pads_and_normals(
                table,
                scratch,
                &mut ws.plan,
                &mut ws.head,
                t,
                d,
                v,
                force,
            );
            given = Some(scratch.normal.as_slice());
        } else {
            // railpads (docs/model.md section 5): the grid seats, then the others one by one
            self.plan.grid_pads(&mut ws.plan, n_modes, d, v, force);
            for &k in self.plan.general_seats() {
                self.add_seat_pad(k, d, v, force);
            }
        }

        // ground supports
        self.plan.supports(d, v, force);

        // wheel-rail contact
        let head = &mut ws.head;
        self.wheel_contacts(head, quasi_static, t, d, v, given, force, &mut ws.contacts);

        // accelerations
        let (dd, dv) = dy.split_at_mut(n);
        dd.copy_from_slice(v);
        let (omega2, damping) = (
            &self.rails.omega2[..n_modes],
            &self.rails.damping[..n_modes],
        );
        for rail in 0..self.rails.count {
            let o = rail * n_modes;
            let (q, qv, f) = (
                &d[o..o + n_modes],
                &v[o..o + n_modes],
                &force[o..o + n_modes],
            );
            for (r, out) in dv[o..o + n_modes].iter_mut().enumerate() {
                *out = f[r] - omega2[r] * q[r] - damping[r] * qv[r];
            }
        }
        self.plan.sub_accelerations(d, v, force, dv);
        let vr = self.vehicle_offset..n;
        self.vehicle.accelerations(
            &d[vr.clone()],
            &v[vr.clone()],
            &mut force[vr.clone()],
            &mut ws.vehicle_acc,
        );
        dv[vr].copy_from_slice(&ws.vehicle_acc);
    }

    /// Pad force on the sleeper at global seat k for the state y (docs/model.md section 5).
    /// With the residual flexibility the pads couple through R and the contact: the force is
    /// then the one `ws` last evaluated, which a record takes at the state it records.
    pub fn pad_force(&self, ws: &Workspace, k: usize, y: &[f64]) -> Point6 {
        if let Some(scratch) = &ws.residual {
            return scratch.seat_force[k];
        }
        let (d, v) = y.split_at(self.n_dof);
        self.seat_pad_force(k, d, v)
    }

    /// The pad law at global seat k through the shapes tabulated at the seat.
    fn seat_pad_force(&self, k: usize, d: &[f64], v: &[f64]) -> Point6 {
        let (i, j) = self.seat_list[k];
        let sub = &self.subs[i];
        let rr = self.rail_range(sub.seats[j].rail);
        let (a, a_rate) = self.seat_tables[k].gather2(&d[rr.clone()], &v[rr]);
        let sr = self.sub_range(i);
        let z_foot = -self.rails.foot_below_axis_m;
        self.pad.force(
            &section_point(&a, z_foot),
            &section_point(&a_rate, z_foot),
            &sub.seat_motion(j, &d[sr.clone()]),
            &sub.seat_motion(j, &v[sr]),
        )
    }

    /// Add the pad force of global seat k: +F on the substructure, -T^T F on the rail.
    fn add_seat_pad(&self, k: usize, d: &[f64], v: &[f64], force: &mut [f64]) {
        let f = self.seat_pad_force(k, d, v);
        let (i, j) = self.seat_list[k];
        let sub = &self.subs[i];
        sub.add_seat_force(j, &f, &mut force[self.sub_range(i)]);
        let minus: Point6 = std::array::from_fn(|m| -f[m]);
        let z_foot = -self.rails.foot_below_axis_m;
        let rr = self.rail_range(sub.seats[j].rail);
        self.seat_tables[k].scatter(&axis_force(&minus, z_foot), &mut force[rr]);
    }

    /// The wheel-rail contact of every wheel (docs/model.md section 7): adds the forces to the
    /// vehicle and, through `head`, to the rail modes; writes each wheel's contact state.
    #[allow(clippy::too_many_arguments)]
    fn wheel_contacts<H: RailHead>(
        &self,
        head: &mut H,
        quasi_static: bool,
        t: f64,
        d: &[f64],
        v: &[f64],
        given: Option<&[(f64, f64)]>,
        force: &mut [f64],
        last: &mut [ContactState],
    ) {
        let n_modes = self.rails.basis.n_modes();
        let vr = self.vehicle_offset..self.n_dof;
        let z_head = self.rails.head_above_axis_m;
        let speed = self.speed_m_per_s;
        for w in 0..self.vehicle.wheels.len() {
            let wheel = &self.vehicle.wheels[w];
            let rr = wheel.rail * n_modes..(wheel.rail + 1) * n_modes;
            let x_unwrapped = self.wheel_position(w, t);
            let x = self.rails.basis.wrap(x_unwrapped);
            head.locate(&self.rails.basis, x);
            let (q, qv) = (&d[rr.clone()], &v[rr.clone()]);
            let u_wheel = self.vehicle.wheel_motion(w, &d[vr.clone()]);
            if !self.contact.geometry.is_empty() {
                let (on_wheel, on_rail, state) = self.profiled_contact(
                    w,
                    head,
                    quasi_static,
                    t,
                    (q, qv),
                    &v[vr.clone()],
                    &u_wheel,
                    given.map(|g| g[w]),
                );
                self.vehicle
                    .add_wheel_force(w, &on_wheel, &mut force[vr.clone()]);
                head.scatter(&self.rails.basis, &on_rail, &mut force[rr]);
                last[w] = ContactState {
                    position_m: x,
                    ..state
                };
                continue;
            }
            let (normal, u_rail_z) = match given {
                // solved with the residual flexibility (system::residual)
                Some(g) => g[w],
                None => {
                    // u_z of the head point is w_z
                    let u_rail_z = head.vertical(&self.rails.basis, q);
                    // rolled distance of the wheel's circumference (wheel defects repeat
                    // with it)
                    let rolled = speed * t * (1.0 + self.vehicle.traction_creepage);
                    let penetration = (u_rail_z + self.rail_profiles[wheel.rail].at(x_unwrapped))
                        - (u_wheel[2] - self.wheel_profiles[w].at(rolled));
                    (self.contact.hertz.force_n(penetration), u_rail_z)
                }
            };
            let mut tangential = TangentialForces::default();
            let mut creep = [0.0; 3];
            if let (Some(fastsim), true) = (&self.contact.tangential, normal > 0.0) {
                let u_wheel_rate = self.vehicle.wheel_motion(w, &v[vr.clone()]);
                // material derivative: the contact point moves along the rail at V (Eq. 35)
                let a_rate: Axis = if quasi_static {
                    [0.0; 5]
                } else {
                    head.material_rate(&self.rails.basis, q, qv, speed)
                };
                let u_rail_rate = section_point(&a_rate, z_head);
                let (ax, by) = self.contact.hertz.semi_axes_m(normal);
                // wheel material velocity at the contact relative to rolling without slip:
                // traction turns the wheel faster (material moves backwards), yaw steers it
                let yaw = self.vehicle.yaw_angle_rad + u_wheel[5];
                let wheel_vx = u_wheel_rate[0] - speed * self.vehicle.traction_creepage;
                let wheel_vy = u_wheel_rate[1] - speed * yaw;
                creep = [
                    (wheel_vx - u_rail_rate[0]) / speed,
                    (wheel_vy - u_rail_rate[1]) / speed,
                    (u_wheel_rate[5] - u_rail_rate[5]) / speed,
                ];
                let coef = match self.kalker {
                    Some(c) if ax.is_finite() && by.is_finite() => Ok(c),
                    _ => kalker_coefficients(ax, by, self.contact.poisson_ratio),
                };
                if let Ok(coef) = coef {
                    tangential = self.patch_forces(fastsim, (ax, by), normal, creep, coef);
                }
            }
            let on_wheel: Point6 = [
                tangential.longitudinal_n,
                tangential.lateral_n,
                normal,
                0.0,
                0.0,
                tangential.spin_moment_n_m,
            ];
            self.vehicle
                .add_wheel_force(w, &on_wheel, &mut force[vr.clone()]);
            let on_rail: Point6 = std::array::from_fn(|m| -on_wheel[m]);
            head.scatter(
                &self.rails.basis,
                &axis_force(&on_rail, z_head),
                &mut force[rr],
            );
            last[w] = ContactState {
                position_m: x,
                normal_force_n: normal,
                forces: tangential,
                creepages: creep,
                rail_displacement_m: u_rail_z,
                wheel_displacement_m: u_wheel[2],
                geometry: None,
            };
        }
    }

    /// FASTSIM's forces on a patch of semi-axes (a, b) with the contact's material and
    /// friction.
    #[inline]
    fn patch_forces(
        &self,
        fastsim: &Fastsim,
        (a, b): (f64, f64),
        normal: f64,
        creep: [f64; 3],
        coefficients: [f64; 3],
    ) -> TangentialForces {
        fastsim.forces(
            a,
            b,
            normal,
            creep[0],
            creep[1],
            creep[2],
            self.contact.shear_modulus_pa,
            coefficients,
            self.contact.friction_coefficient,
        )
    }

    /// Wheel w's lateral position relative to its rail head (the head's lateral displacement
    /// at its top, with the rail's roll) and the contact there; the rail head located at the
    /// wheel. Only with the profiles' geometry.
    fn contact_point<H: RailHead>(
        &self,
        w: usize,
        head: &H,
        q: &[f64],
        u_wheel: &Point6,
    ) -> (f64, ContactPoint) {
        let (w_y, psi_x) = head.lateral_and_roll(&self.rails.basis, q);
        let lateral = u_wheel[1] - (w_y - self.rails.head_above_axis_m * psi_x);
        (lateral, self.contact.geometry[w].at(lateral))
    }

    /// The rail head's vertical displacement at the contact point `p` (its lateral offset
    /// turns with the rail's roll) and the wheel's vertical approach there, both without R.
    fn profiled_approach<H: RailHead>(
        &self,
        w: usize,
        head: &H,
        t: f64,
        q: &[f64],
        u_wheel: &Point6,
        p: &ContactPoint,
    ) -> (f64, f64) {
        let wheel = &self.vehicle.wheels[w];
        let (_, psi_x) = head.lateral_and_roll(&self.rails.basis, q);
        let u_rail_z = head.vertical(&self.rails.basis, q) + p.rail_lateral_m * psi_x;
        let x_unwrapped = self.wheel_position(w, t);
        let rolled = self.speed_m_per_s * t * (1.0 + self.vehicle.traction_creepage);
        let approach = (u_rail_z + self.rail_profiles[wheel.rail].at(x_unwrapped))
            - (u_wheel[2] - self.wheel_profiles[w].at(rolled))
            + p.lift_m;
        (u_rail_z, approach)
    }

    /// One wheel's contact on the profiles' geometry (docs/wheel-rail-geometry.md,
    /// "In the dynamic model"): the force and moment on the wheel at its reference point, the
    /// generalised force on the rail at the head, and the contact state. `given`: the
    /// vertical force (both patches') and the rail's vertical displacement solved with R. In
    /// two-point contact each patch has its own normal force, creepages and FASTSIM, and acts
    /// at its own point.
    #[allow(clippy::too_many_arguments)]
    fn profiled_contact<H: RailHead>(
        &self,
        w: usize,
        head: &H,
        quasi_static: bool,
        t: f64,
        (q, qv): (&[f64], &[f64]),
        vehicle_rates: &[f64],
        u_wheel: &Point6,
        given: Option<(f64, f64)>,
    ) -> (Point6, Axis, ContactState) {
        let (lateral, p) = self.contact_point(w, head, q, u_wheel);
        let second = self.contact.geometry[w].second_at(lateral);
        let (vertical, u_rail_z, second_vertical) = match (given, &second) {
            (Some(g), None) => (g.0, g.1, 0.0),
            (None, None) => {
                let (u_rail_z, approach) = self.profiled_approach(w, head, t, q, u_wheel, &p);
                (p.vertical_law.force_n(approach), u_rail_z, 0.0)
            }
            (_, Some(p2)) => {
                let (u_rail_z, approach) = self.profiled_approach(w, head, t, q, u_wheel, &p);
                let (_, approach2) = self.profiled_approach(w, head, t, q, u_wheel, p2);
                match given {
                    None => (
                        p.vertical_law.force_n(approach),
                        u_rail_z,
                        p2.vertical_law.force_n(approach2),
                    ),
                    // R moves the rail under both patches alike: the wheel's total vertical
                    // force splits as its two laws give at the gap between them
                    Some((total, u_rail_z)) => {
                        let law = self.wheel_law(&p, Some((p2, approach - approach2)));
                        let d = law.approach_m(total);
                        let second = p2.vertical_law.force_n(d - (approach - approach2));
                        (p.vertical_law.force_n(d), u_rail_z, second)
                    }
                }
            }
        };
        let rates = (!quasi_static).then(|| {
            let mut a_rate = head.material_rate(&self.rails.basis, q, qv, self.speed_m_per_s);
            a_rate[1] = head.vertical_rate(&self.rails.basis, q, qv, self.speed_m_per_s);
            a_rate
        });
        let first = self.profiled_patch(w, &p, vertical, rates, vehicle_rates, u_wheel);
        let (mut on_wheel, mut on_rail) = (first.on_wheel, first.on_rail);
        let mut at_contact = first.at_contact;
        let mut wear_number_n = first.wear_number_n;
        let second = second.map(|p2| {
            let patch = self.profiled_patch(w, &p2, second_vertical, rates, vehicle_rates, u_wheel);
            for m in 0..6 {
                on_wheel[m] += patch.on_wheel[m];
                at_contact[m] += patch.at_contact[m];
            }
            for m in 0..5 {
                on_rail[m] += patch.on_rail[m];
            }
            wear_number_n += patch.wear_number_n;
            SecondPatch {
                normal_force_n: patch.normal_n,
                rail_lateral_m: p2.rail_lateral_m,
                wheel_lateral_m: p2.wheel_lateral_m,
                contact_angle_rad: p2.contact_angle_rad,
                rolling_radius_m: p2.rolling_radius_m,
                creepages: patch.creepages,
                forces: patch.forces,
            }
        });
        let state = ContactState {
            position_m: 0.0,
            normal_force_n: first.normal_n,
            forces: first.forces,
            creepages: first.creepages,
            rail_displacement_m: u_rail_z,
            wheel_displacement_m: u_wheel[2],
            geometry: Some(GeometryState {
                lateral_m: lateral,
                rail_lateral_m: p.rail_lateral_m,
                wheel_lateral_m: p.wheel_lateral_m,
                contact_angle_rad: p.contact_angle_rad,
                rolling_radius_m: p.rolling_radius_m,
                lateral_force_n: at_contact[1],
                vertical_force_n: at_contact[2],
                semi_axes_m: first.semi_axes_m,
                coefficients: p.kalker,
                wear_number_n,
                second,
            }),
        };
        (on_wheel, on_rail, state)
    }

    /// A wheel's vertical law on the profiles (`WheelLaw`): the first patch's `p`, and the
    /// second's with the gap g between their vertical approaches.
    pub(super) fn wheel_law(
        &self,
        p: &ContactPoint,
        second: Option<(&ContactPoint, f64)>,
    ) -> WheelLaw {
        WheelLaw {
            first: p.vertical_law,
            second: second.map(|(p2, gap)| (p2.vertical_law, gap)),
        }
    }

    /// One patch of wheel w at the contact `p` carrying the vertical force `vertical`: its
    /// normal force along its normal, its creepages (its own rolling radius and angle; the
    /// rail head's material rates `rates`, None in the quasi-static problem) and FASTSIM's
    /// forces on its own ellipse; the force on the wheel at its reference point and on the
    /// rail at the head, both from the force at the contact point.
    fn profiled_patch(
        &self,
        w: usize,
        p: &ContactPoint,
        vertical: f64,
        rates: Option<Axis>,
        vehicle_rates: &[f64],
        u_wheel: &Point6,
    ) -> ProfiledPatch {
        let z_head = self.rails.head_above_axis_m;
        let speed = self.speed_m_per_s;
        // the normal force along the contact normal carries the vertical force Q = N cos delta
        let normal = vertical / p.cos;
        let (dy_rail, dy_wheel, dz) = (p.rail_lateral_m, p.wheel_lateral_m, p.height_m);
        let semi_axes = p.normal_law.semi_axes_m(normal);
        let mut tangential = TangentialForces::default();
        let mut creep = [0.0; 3];
        if let (Some(fastsim), true) = (&self.contact.tangential, normal > 0.0) {
            let a_rate = rates.unwrap_or([0.0; 5]);
            let rail = ContactPoint::offset_motion(&section_point(&a_rate, z_head), dy_rail, dz);
            let u_rate = self.vehicle.wheel_motion(w, vehicle_rates);
            let mut wheel = ContactPoint::offset_motion(&u_rate, dy_wheel, dz);
            // the wheel's material relative to rolling without slip: it turns at
            // Omega = V (1 + traction) / r0 about +y, so at the rolling radius r its material
            // moves backwards at Omega r - V; yaw steers it
            let tc = self.vehicle.traction_creepage;
            let r0 = self.contact.geometry[w].reference_radius_m();
            let omega = speed * (1.0 + tc) / r0;
            let yaw = self.vehicle.yaw_angle_rad + u_wheel[5];
            wheel[0] -= omega * p.rolling_radius_m - speed;
            wheel[1] -= speed * yaw;
            wheel[4] += omega;
            let relative: Point6 = std::array::from_fn(|m| wheel[m] - rail[m]);
            creep = p.creepages(&relative, speed);
            tangential = self.patch_forces(fastsim, semi_axes, normal, creep, p.kalker);
        }
        let at_contact = p.on_wheel(
            normal,
            [
                tangential.longitudinal_n,
                tangential.lateral_n,
                tangential.spin_moment_n_m,
            ],
        );
        let on_wheel = ContactPoint::offset_force(&at_contact, dy_wheel, dz);
        let minus: Point6 = std::array::from_fn(|m| -at_contact[m]);
        let on_rail = axis_force(&ContactPoint::offset_force(&minus, dy_rail, dz), z_head);
        ProfiledPatch {
            normal_n: normal,
            semi_axes_m: semi_axes,
            creepages: creep,
            forces: tangential,
            at_contact,
            on_wheel,
            on_rail,
            wear_number_n: -(tangential.longitudinal_n * creep[0]
                + tangential.lateral_n * creep[1]
                + tangential.spin_moment_n_m * creep[2]),
        }
    }

    /// The wheels whose lateral position relative to the rail left their contact geometry's
    /// table in the contact states `contacts`: (wheel, position, the table's range).
    pub fn outside_geometry(&self, contacts: &[ContactState]) -> Option<(usize, f64, (f64, f64))> {
        contacts.iter().enumerate().find_map(|(w, c)| {
            let g = c.geometry?;
            let (lo, hi) = self.contact.geometry[w].range_m();
            (g.lateral_m < lo || g.lateral_m > hi).then_some((w, g.lateral_m, (lo, hi)))
        })
    }
}

impl System {
    pub fn n_seats(&self) -> usize {
        self.seat_list.len()
    }

    /// Ground supports of every substructure together.
    pub fn n_supports(&self) -> usize {
        self.subs.iter().map(|s| s.supports.len()).sum()
    }

    /// Give every ground support a new gap between two steps, as ballast that has settled
    /// between two laps (docs/settlement.md): `gaps_m` holds one gap per support,
    /// substructure by substructure, each one's supports in order. Checked whole before any
    /// is set: finite and >= 0, and zero on a bilateral support (its law has no gap).
    pub fn set_support_gaps(&mut self, gaps_m: &[f64]) -> KernelResult<()> {
        let n = self.n_supports();
        if gaps_m.len() != n {
            return Err(KernelError::Shape {
                name: "support gaps".into(),
                got: gaps_m.len().to_string(),
                expected: format!("{n} (one per support)"),
            });
        }
        let mut k = 0;
        for (i, sub) in self.subs.iter().enumerate() {
            for (j, s) in sub.supports.iter().enumerate() {
                let g = gaps_m[k];
                let name = format!("substructure {i} support {j} gap_m");
                if !(g.is_finite() && g >= 0.0) {
                    return Err(KernelError::invalid(&name, g, "a finite number >= 0"));
                }
                if !s.unilateral && g != 0.0 {
                    return Err(KernelError::invalid(
                        &name,
                        g,
                        "0 (a bilateral support has no gap)",
                    ));
                }
                k += 1;
            }
        }
        let mut gaps = gaps_m.iter();
        for sub in &mut self.subs {
            for s in &mut sub.supports {
                s.gap_m = *gaps.next().expect("counted above");
            }
        }
        self.plan.set_support_gaps(gaps_m);
        Ok(())
    }

    /// Check probe indices and shapes against the model.
    fn check_probes(&self, probes: &[Probe]) -> KernelResult<()> {
        for (i, p) in probes.iter().enumerate() {
            let bad = |what: &str, v: usize, n: usize| {
                KernelError::invalid(&format!("probe {i} {what}"), v, &format!("below {n}"))
            };
            let shape = |what: &str, got: usize, n: usize| KernelError::Shape {
                name: format!("probe {i} {what}"),
                got: format!("({got},)"),
                expected: format!("({n},) (one per coordinate of the substructure)"),
            };
            match p {
                Probe::Moment { sub, shape: s } => {
                    if *sub >= self.subs.len() {
                        return Err(bad("substructure", *sub, self.subs.len()));
                    }
                    let n_q = self.subs[*sub].n_q();
                    if s.len() != n_q {
                        return Err(shape("shape", s.len(), n_q));
                    }
                }
                Probe::Ballast {
                    sub,
                    supports,
                    bed,
                    bed_rate,
                } => {
                    if *sub >= self.subs.len() {
                        return Err(bad("substructure", *sub, self.subs.len()));
                    }
                    let n_q = self.subs[*sub].n_q();
                    for (what, v) in [("bed", bed), ("bed_rate", bed_rate)] {
                        if v.len() != n_q {
                            return Err(shape(what, v.len(), n_q));
                        }
                    }
                    let n_s = self.subs[*sub].supports.len();
                    if let Some(&s) = supports.iter().find(|&&s| s >= n_s) {
                        return Err(bad("support", s, n_s));
                    }
                }
                Probe::Pad { seat, component } => {
                    if *seat >= self.n_seats() {
                        return Err(bad("seat", *seat, self.n_seats()));
                    }
                    if *component >= 6 {
                        return Err(bad("component", *component, 6));
                    }
                }
                Probe::Rail { rail, shape: s } => {
                    if *rail >= self.rails.count {
                        return Err(bad("rail", *rail, self.rails.count));
                    }
                    let n = self.rails.basis.n_modes();
                    if s.len() != n {
                        return Err(KernelError::Shape {
                            name: format!("probe {i} shape"),
                            got: format!("({},)", s.len()),
                            expected: format!("({n},) (one per mode of the rail)"),
                        });
                    }
                }
                Probe::Vehicle { coordinate, .. } => {
                    if *coordinate >= self.vehicle.n() {
                        return Err(bad("vehicle coordinate", *coordinate, self.vehicle.n()));
                    }
                }
            }
            let values = match p {
                Probe::Moment { shape, .. } | Probe::Rail { shape, .. } => shape.iter().chain(&[]),
                Probe::Ballast { bed, bed_rate, .. } => bed.iter().chain(bed_rate),
                Probe::Pad { .. } | Probe::Vehicle { .. } => [].iter().chain(&[]),
            };
            if let Some(x) = values.copied().find(|x| !x.is_finite()) {
                return Err(KernelError::invalid(
                    &format!("probe {i} shape"),
                    x,
                    "finite numbers",
                ));
            }
        }
        Ok(())
    }

    /// Values of every probe at state y, with dy = f(t, y) (for the accelerations).
    /// `ws` is the workspace that evaluated dy (the pad forces with R are its).
    pub fn probe_values(&self, ws: &Workspace, y: &[f64], dy: &[f64], out: &mut Vec<f64>) {
        let n = self.n_dof;
        let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, z)| x * z).sum() };
        for p in &self.probes {
            let value = match p {
                Probe::Moment { sub, shape } => dot(shape, &y[self.sub_range(*sub)]),
                Probe::Ballast {
                    sub,
                    supports,
                    bed,
                    bed_rate,
                } => {
                    let r = self.sub_range(*sub);
                    let (q, v) = (&y[r.clone()], &y[n + r.start..n + r.end]);
                    let s = &self.subs[*sub];
                    let ground: f64 = supports.iter().map(|&k| s.supports[k].force(q, v)).sum();
                    ground + dot(bed, q) + dot(bed_rate, v)
                }
                Probe::Pad { seat, component } => -self.pad_force(ws, *seat, y)[*component],
                Probe::Rail { rail, shape } => dot(shape, &y[self.rail_range(*rail)]),
                Probe::Vehicle {
                    coordinate,
                    acceleration,
                } => {
                    let i = self.vehicle_offset + coordinate;
                    if *acceleration {
                        dy[n + i]
                    } else {
                        y[i]
                    }
                }
            };
            out.push(value);
        }
    }
}

impl System {
    /// Dimension of the state [displacements; velocities].
    pub fn dim(&self) -> usize {
        2 * self.n_dof
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::fastsim::TractionBound;
    use crate::track::modal::tests::ring_basis;
    use crate::track::modal::Harmonics;
    use crate::track::substructure::{Seat, Support};
    use crate::vehicle::Wheel;

    /// The rail head through the full basis at the point: the oracle's way.
    #[derive(Default)]
    struct BasisHead(Harmonics);

    impl RailHead for BasisHead {
        fn locate(&mut self, basis: &CyclicBasis, x: f64) {
            if self.0.cos.is_empty() {
                self.0 = basis.new_harmonics();
            }
            basis.harmonics_at(x, &mut self.0);
        }
        fn vertical(&self, basis: &CyclicBasis, q: &[f64]) -> f64 {
            basis.gather(&self.0, q).0[1]
        }
        fn lateral_and_roll(&self, basis: &CyclicBasis, q: &[f64]) -> (f64, f64) {
            let a = basis.gather(&self.0, q).0;
            (a[0], a[2])
        }
        fn vertical_rate(&self, basis: &CyclicBasis, q: &[f64], v: &[f64], speed: f64) -> f64 {
            let (_, a_x) = basis.gather(&self.0, q);
            let (a_t, _) = basis.gather(&self.0, v);
            a_t[1] + speed * a_x[1]
        }
        fn material_rate(&self, basis: &CyclicBasis, q: &[f64], v: &[f64], speed: f64) -> Axis {
            let (_, a_x) = basis.gather(&self.0, q);
            let (a_t, _) = basis.gather(&self.0, v);
            std::array::from_fn(|m| a_t[m] + speed * a_x[m])
        }
        fn scatter(&self, basis: &CyclicBasis, f: &Axis, modal_force: &mut [f64]) {
            basis.scatter(&self.0, f, modal_force);
        }
    }

    /// The original right-hand side, the oracle of `System::evaluate`: every seat through its
    /// shape table, every substructure through its own methods, the wheels through the full
    /// basis (the contact law itself is the production one).
    fn evaluate_reference(s: &System, t: f64, y: &[f64], dy: &mut [f64]) -> Vec<ContactState> {
        let n = s.n_dof;
        let (d, v) = y.split_at(n);
        let g = s.gravity_m_per_s2;
        let mut force = vec![0.0; n];
        let n_modes = s.rails.basis.n_modes();
        for rail in 0..s.rails.count {
            let f = &mut force[rail * n_modes..(rail + 1) * n_modes];
            for (fr, gr) in f.iter_mut().zip(&s.rails.gravity_force) {
                *fr = g * gr;
            }
        }
        for (i, sub) in s.subs.iter().enumerate() {
            let o = s.sub_offset[i];
            for (k, gk) in sub.gravity_force.iter().enumerate() {
                force[o + k] = g * gk;
            }
        }
        force[s.vehicle_offset..].copy_from_slice(&s.vehicle.static_force);
        let z_foot = -s.rails.foot_below_axis_m;
        for (k, &(i, j)) in s.seat_list.iter().enumerate() {
            let sub = &s.subs[i];
            let rail = sub.seats[j].rail;
            let table = &s.seat_tables[k];
            let rr = rail * n_modes..(rail + 1) * n_modes;
            let (a, a_rate) = table.gather2(&d[rr.clone()], &v[rr.clone()]);
            let sr = s.sub_offset[i]..s.sub_offset[i] + sub.n_q();
            let f = s.pad.force(
                &section_point(&a, z_foot),
                &section_point(&a_rate, z_foot),
                &sub.seat_motion(j, &d[sr.clone()]),
                &sub.seat_motion(j, &v[sr.clone()]),
            );
            sub.add_seat_force(j, &f, &mut force[sr]);
            let minus: Point6 = std::array::from_fn(|m| -f[m]);
            table.scatter(&axis_force(&minus, z_foot), &mut force[rr]);
        }
        for (i, sub) in s.subs.iter().enumerate() {
            let sr = s.sub_offset[i]..s.sub_offset[i] + sub.n_q();
            sub.add_support_forces(&d[sr.clone()], &v[sr.clone()], &mut force[sr]);
        }
        let mut last = vec![ContactState::default(); s.n_wheels()];
        s.wheel_contacts(
            &mut BasisHead::default(),
            s.quasi_static,
            t,
            d,
            v,
            None,
            &mut force,
            &mut last,
        );
        let (dd, dv) = dy.split_at_mut(n);
        dd.copy_from_slice(v);
        for rail in 0..s.rails.count {
            let o = rail * n_modes;
            for r in 0..n_modes {
                dv[o + r] =
                    force[o + r] - s.rails.omega2[r] * d[o + r] - s.rails.damping[r] * v[o + r];
            }
        }
        for (i, sub) in s.subs.iter().enumerate() {
            let sr = s.sub_offset[i]..s.sub_offset[i] + sub.n_q();
            sub.accelerations(
                &d[sr.clone()],
                &v[sr.clone()],
                &force[sr.clone()],
                &mut dv[sr],
            );
        }
        let vr = s.vehicle_offset..n;
        let mut acc = vec![0.0; vr.len()];
        s.vehicle.accelerations(
            &d[vr.clone()],
            &v[vr.clone()],
            &mut force[vr.clone()],
            &mut acc,
        );
        dv[vr].copy_from_slice(&acc);
        last
    }

    const BAYS: usize = 12;
    const BAY: f64 = 0.6;

    /// A two-rail track of `BAYS` sleepers with three coordinates each (arbitrary shapes in
    /// five seat rows, so nothing relies on a rigid-body structure), one with a full damping
    /// matrix, supports with gaps and without; a pad with cross terms; a wheelset on FASTSIM.
    /// `offset(j)` moves sleeper j off the uniform grid.
    pub(super) fn system(rails: usize, offset: impl Fn(usize) -> f64) -> System {
        let basis = ring_basis(BAYS as f64 * BAY, 9);
        let n = basis.n_modes();
        let omega: Vec<f64> = (0..n).map(|r| 50.0 + 40.0 * r as f64).collect();
        let rails_data = Rails {
            count: rails,
            basis,
            omega2: omega.iter().map(|w| w * w).collect(),
            damping: omega.iter().map(|w| 0.02 * w).collect(),
            gravity_force: (0..n).map(|r| if r == 0 { -3.0 } else { 0.0 }).collect(),
            foot_below_axis_m: 0.081,
            head_above_axis_m: 0.091,
        };
        let n_q = 3;
        let subs = (0..BAYS)
            .map(|j| {
                let x = (j as f64 + 0.5) * BAY + offset(j);
                let seats = (0..rails)
                    .map(|rail| Seat {
                        x_m: x,
                        rail,
                        shapes: (0..n_q)
                            .map(|q| {
                                let mut s = [0.0; 6];
                                for i in [0usize, 1, 2, 3, 5] {
                                    if (i + q + rail) % 3 != 1 {
                                        s[i] = 1.0 + 0.1 * (i * 7 + q * 3 + rail) as f64;
                                    }
                                }
                                s
                            })
                            .collect(),
                    })
                    .collect();
                let mut damping = vec![0.0; n_q * n_q];
                for r in 0..n_q {
                    damping[r * n_q + r] = 30.0 + r as f64;
                }
                if j == 5 {
                    damping[1] = 4.0;
                    damping[n_q] = 2.5;
                }
                Substructure {
                    omega2: vec![0.0, 400.0, 9.0e4],
                    damping,
                    seats,
                    supports: vec![
                        Support {
                            compression: vec![1.0, 0.0, 0.3],
                            stiffness_n_per_m: 1e5,
                            damping_n_s_per_m: 2e2,
                            gap_m: if j == 7 { 1e-5 } else { 0.0 },
                            unilateral: true,
                        },
                        Support {
                            compression: vec![0.0, 1.0, 0.0],
                            stiffness_n_per_m: 5e4,
                            damping_n_s_per_m: 1e2,
                            gap_m: 0.0,
                            unilateral: false,
                        },
                    ],
                    gravity_force: vec![-1.0, 0.0, 0.1],
                }
            })
            .collect();
        let mut pad = Pad {
            stiffness: [[0.0; 6]; 6],
            damping: [[0.0; 6]; 6],
        };
        for (i, k) in [4e7, 4e7, 3e8, 2.25e5, 2.25e5, 1.5e5].iter().enumerate() {
            pad.stiffness[i][i] = *k;
            pad.damping[i][i] = 1e-4 * k;
        }
        pad.stiffness[1][3] = 1e6;
        pad.stiffness[3][1] = 1e6;
        pad.damping[2][0] = 50.0;
        // a wheelset: coordinates (bounce, roll, lateral, yaw), one wheel per rail
        let n_v = 4;
        let wheels = (0..rails)
            .map(|rail| {
                let side = if rail == 0 { 0.75 } else { -0.75 };
                let mut att = vec![[0.0; 6]; n_v];
                att[0][2] = 1.0;
                att[1][2] = side;
                att[2][1] = 1.0;
                att[3][0] = -side;
                att[3][5] = 1.0;
                Wheel {
                    rail,
                    offset_x_m: 0.0,
                    attachment: att,
                }
            })
            .collect();
        let mut mass = vec![0.0; n_v * n_v];
        let mut stiff = vec![0.0; n_v * n_v];
        let mut damp = vec![0.0; n_v * n_v];
        for i in 0..n_v {
            mass[i * n_v + i] = [1500.0, 800.0, 1500.0, 800.0][i];
            stiff[i * n_v + i] = 1e6;
            damp[i * n_v + i] = 1e3;
        }
        damp[1] = 10.0; // non-symmetric damping is allowed
        let vehicle = Vehicle::new(
            mass,
            damp,
            stiff,
            vec![-1e5, 0.0, 0.0, 0.0],
            wheels,
            2e-3,
            1e-3,
        )
        .unwrap();
        let contact = Contact {
            hertz: HertzLaw::new(1e11, 1e5, 7e-3, 5e-3).unwrap(),
            tangential: Some(Fastsim::new(10, 10, TractionBound::Parabolic).unwrap()),
            shear_modulus_pa: 8e10,
            poisson_ratio: 0.3,
            friction_coefficient: 0.3,
            creep_max_frequency_hz: f64::INFINITY,
            geometry: vec![],
        };
        let length = BAYS as f64 * BAY;
        System::new(
            rails_data,
            subs,
            pad,
            vehicle,
            contact,
            40.0,
            9.81,
            1.0,
            // a profile of its own on each rail and under each wheel
            (0..rails)
                .map(|r| {
                    let a = (r + 1) as f64 * 1e-6;
                    PeriodicProfile::new("rail", length, vec![0.0, a, -2.0 * a, 0.5 * a]).unwrap()
                })
                .collect(),
            (0..rails)
                .map(|w| {
                    let a = -0.3e-6 * (w + 1) as f64;
                    PeriodicProfile::new("wheel", 2.0 * std::f64::consts::PI * 0.46, vec![0.0, a])
                        .unwrap()
                })
                .collect(),
        )
        .unwrap()
    }

    /// A state with every coordinate moving and the wheels pressed into the rails.
    pub(super) fn state(s: &System, seed: f64) -> Vec<f64> {
        let n = s.n_dof();
        let mut y: Vec<f64> = (0..2 * n)
            .map(|k| 1e-6 * (seed + 0.37 * k as f64).sin() * if k < n { 1.0 } else { 300.0 })
            .collect();
        let v0 = s.vehicle_range().start;
        y[v0] = -1e-4; // bounce: wheels 0.1 mm into the rails
        y
    }

    /// The production right-hand side against the oracle, with `general` seats expected off
    /// the grid.
    fn compare(rails: usize, offset: impl Fn(usize) -> f64 + Copy, general: usize) {
        let reference = system(rails, offset);
        let fast = system(rails, offset);
        let mut ws = fast.workspace();
        let n = reference.n_dof();
        assert_eq!(fast.general_seats(), general);
        // two rails on the grid share the transform pass (the test covers that path)
        let on_grid = rails * BAYS > general;
        assert_eq!(fast.plan.twin_rails(), usize::from(rails == 2 && on_grid));
        for (seed, t) in [(0.3, 0.0), (1.7, 0.0123), (-2.2, 0.5)] {
            let y = state(&reference, seed);
            let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
            let last = evaluate_reference(&reference, t, &y, &mut a);
            fast.evaluate(&mut ws, t, &y, &mut b);
            for range in [
                0..rails * reference.rails.basis.n_modes(),
                reference.sub_range(0).start..reference.vehicle_range().start,
                reference.vehicle_range(),
            ] {
                let r = n + range.start..n + range.end;
                // round-off of sums over ~100 terms of different order, relative to the
                // largest acceleration of the block
                let scale = a[r.clone()].iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for k in r {
                    assert!(
                        (a[k] - b[k]).abs() <= 1e-12 * scale,
                        "rails={rails} k={k}: {} vs {}",
                        a[k],
                        b[k]
                    );
                }
            }
            assert_eq!(a[..n], b[..n]);
            for (ca, cb) in last.iter().zip(ws.contacts()) {
                assert!(ca.normal_force_n > 0.0);
                let rel = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(1e-9);
                assert!(rel(ca.normal_force_n, cb.normal_force_n));
                assert!(rel(ca.forces.lateral_n, cb.forces.lateral_n));
                assert!(rel(ca.creepages[0], cb.creepages[0]));
            }
        }
    }

    #[test]
    fn gaps_set_between_steps_act_as_gaps_given_at_build() {
        let mut set = system(2, |_| 0.0);
        let n = set.n_dof();
        // supports alternate unilateral (with a gap) and bilateral (no gap)
        let gaps: Vec<f64> = (0..set.n_supports())
            .map(|k| {
                if k % 2 == 0 {
                    1e-7 * (k % 5) as f64
                } else {
                    0.0
                }
            })
            .collect();
        let mut subs = set.subs.clone();
        for (s, g) in subs
            .iter_mut()
            .flat_map(|s| s.supports.iter_mut())
            .zip(&gaps)
        {
            s.gap_m = *g;
        }
        let built = System::new(
            set.rails.clone(),
            subs,
            set.pad.clone(),
            set.vehicle.clone(),
            set.contact.clone(),
            set.speed_m_per_s,
            set.gravity_m_per_s2,
            set.start_position_m,
            set.rail_profiles.clone(),
            set.wheel_profiles.clone(),
        )
        .unwrap();
        let y = state(&set, 0.3);
        let (mut before, mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n], vec![0.0; 2 * n]);
        let (mut ws_set, mut ws_built) = (set.workspace(), built.workspace());
        set.evaluate(&mut ws_set, 0.0, &y, &mut before);
        set.set_support_gaps(&gaps).unwrap();
        set.evaluate(&mut ws_set, 0.0, &y, &mut a);
        built.evaluate(&mut ws_built, 0.0, &y, &mut b);
        assert_eq!(a, b, "the same system, so the same bits");
        assert_ne!(
            a, before,
            "the gaps open supports that the state compresses less"
        );
        // the oracle reads the substructures' own gaps: they were set too
        let mut oracle = vec![0.0; 2 * n];
        evaluate_reference(&set, 0.0, &y, &mut oracle);
        let scale = oracle[n..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for k in n..2 * n {
            assert!((oracle[k] - a[k]).abs() <= 1e-12 * scale, "k={k}");
        }
    }

    #[test]
    fn bad_gaps_are_refused_whole() {
        let mut s = system(2, |_| 0.0);
        let n = s.n_supports();
        let y = state(&s, 0.3);
        let mut before = vec![0.0; y.len()];
        let mut ws = s.workspace();
        s.evaluate(&mut ws, 0.0, &y, &mut before);
        let message =
            |gaps: &[f64], s: &mut System| s.set_support_gaps(gaps).unwrap_err().to_string();
        assert!(message(&vec![0.0; n - 1], &mut s).contains("one per support"));
        let mut negative = vec![0.0; n];
        negative[2] = -1e-4;
        assert!(message(&negative, &mut s).contains("substructure 1 support 0 gap_m"));
        let mut bilateral = vec![1e-4; n];
        bilateral[3] = 1e-4; // support 1 of every substructure is bilateral: 0 is named first
        assert!(message(&bilateral, &mut s).contains("substructure 0 support 1"));
        let mut nan = vec![0.0; n];
        nan[0] = f64::NAN;
        assert!(message(&nan, &mut s).contains("finite"));
        // nothing was set by the refused calls
        let mut after = vec![0.0; y.len()];
        s.evaluate(&mut ws, 0.0, &y, &mut after);
        assert_eq!(before, after);
    }

    #[test]
    fn the_right_hand_side_equals_the_reference() {
        compare(2, |_| 0.0, 0);
        compare(1, |_| 0.0, 0);
    }

    #[test]
    fn a_seat_off_the_grid_takes_the_per_seat_path() {
        let one = |off: f64| move |j: usize| if j == 0 { off } else { 0.0 };
        compare(2, one(0.07), 2);
        compare(1, one(-0.2), 1);
    }

    #[test]
    fn seats_off_any_grid_all_take_the_per_seat_path() {
        // distinct offsets (no two sleepers equally spaced): no grid pays
        let jitter = |j: usize| 0.011 * (j * j % 7) as f64 + 0.003 * j as f64;
        compare(2, jitter, 2 * BAYS);
        compare(1, jitter, BAYS);
    }

    #[test]
    fn probes_are_checked_when_the_system_is_built() {
        let s = || system(2, |_| 0.0);
        let n_q = s().subs[0].n_q();
        let err = s()
            .with_probes(vec![Probe::Moment {
                sub: 0,
                shape: vec![1.0; n_q + 1],
            }])
            .err()
            .unwrap();
        assert!(err.to_string().contains("probe 0 shape"), "{err}");
        let err = s()
            .with_probes(vec![Probe::Pad {
                seat: 2 * BAYS,
                component: 2,
            }])
            .err()
            .unwrap();
        assert!(err.to_string().contains("probe 0 seat"), "{err}");
        let err = s()
            .with_probes(vec![Probe::Pad {
                seat: 0,
                component: 6,
            }])
            .err()
            .unwrap();
        assert!(err.to_string().contains("probe 0 component"), "{err}");
        let err = s()
            .with_probes(vec![Probe::Ballast {
                sub: 1,
                supports: vec![2],
                bed: vec![0.0; n_q],
                bed_rate: vec![0.0; n_q],
            }])
            .err()
            .unwrap();
        assert!(err.to_string().contains("probe 0 support"), "{err}");
        let n_modes = s().rails.basis.n_modes();
        let err = s()
            .with_probes(vec![Probe::Rail {
                rail: 0,
                shape: vec![0.0; n_modes + 1],
            }])
            .err()
            .unwrap();
        assert!(err.to_string().contains("probe 0 shape"), "{err}");
        let err = s()
            .with_probes(vec![Probe::Rail {
                rail: 9,
                shape: vec![0.0; n_modes],
            }])
            .err()
            .unwrap();
        assert!(err.to_string().contains("probe 0 rail"), "{err}");
        let ok = s()
            .with_probes(vec![Probe::Pad {
                seat: 3,
                component: 2,
            }])
            .unwrap();
        assert_eq!(ok.n_probes(), 1);
    }

    #[test]
    fn a_rail_probe_reads_its_own_rails_modal_displacements() {
        let s = system(2, |_| 0.0);
        let n_modes = s.rails.basis.n_modes();
        let rails = s.rails.count;
        let shape: Vec<f64> = (0..n_modes).map(|r| r as f64 + 1.0).collect();
        let probes = (0..rails)
            .map(|rail| Probe::Rail {
                rail,
                shape: shape.clone(),
            })
            .collect();
        let s = s.with_probes(probes).unwrap();
        // q = 1 on the last rail's modes only: its probe gives the sum of the shape, the
        // others nothing
        let mut y = vec![0.0; s.dim()];
        y[s.rail_range(rails - 1)].fill(1.0);
        let mut out = vec![];
        s.probe_values(&s.workspace(), &y, &vec![0.0; s.dim()], &mut out);
        let total: f64 = shape.iter().sum();
        let mut expected = vec![0.0; rails];
        expected[rails - 1] = total;
        assert_eq!(out, expected);
    }
}

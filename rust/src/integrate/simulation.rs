//! A run in chunks: the state, the RK4 stepper and the records, so that a driver can stream a
//! run of any length and every chunk continues exactly from where the last one stopped.

use crate::contact::wear::WearGrid;
use crate::error::{KernelError, KernelResult};
use crate::integrate::rk4::Rk4;
use crate::system::statics::StaticOutcome;
use crate::system::{ContactState, GeometryState, Rhs, SecondPatch, System, Workspace};

/// A displacement beyond this (m) at a wheel is a runaway: no track moves that far.
pub const RUNAWAY_DISPLACEMENT_M: f64 = 0.05;

/// One recorded channel of a wheel: its name and how it reads the contact state.
pub type WheelChannel = (&'static str, fn(&ContactState) -> f64);

/// Channels recorded per wheel, in this order (forces on the wheel): the one list the records,
/// their layout and the Python side's channel names (`_core.wheel_channels`) come from. The
/// last `GEOMETRY_CHANNELS` are the contact geometry's (0 without the profiles, where the
/// Python side leaves them out).
pub const WHEEL_CHANNELS: [WheelChannel; 17] = [
    ("contact_position_m", |c| c.position_m),
    ("normal_force_n", |c| c.normal_force_n),
    ("longitudinal_force_n", |c| c.forces.longitudinal_n),
    ("lateral_force_n", |c| c.forces.lateral_n),
    ("spin_moment_n_m", |c| c.forces.spin_moment_n_m),
    ("rail_displacement_at_contact_m", |c| c.rail_displacement_m),
    ("wheel_displacement_m", |c| c.wheel_displacement_m),
    ("contact_on_rail_m", |c| geometry(c).rail_lateral_m),
    ("contact_on_wheel_m", |c| geometry(c).wheel_lateral_m),
    ("contact_angle_rad", |c| geometry(c).contact_angle_rad),
    ("rolling_radius_m", |c| geometry(c).rolling_radius_m),
    ("track_lateral_force_n", |c| geometry(c).lateral_force_n),
    ("track_vertical_force_n", |c| geometry(c).vertical_force_n),
    ("wear_number_n", |c| geometry(c).wear_number_n),
    ("second_normal_force_n", |c| second(c).normal_force_n),
    ("second_contact_on_rail_m", |c| second(c).rail_lateral_m),
    ("second_contact_angle_rad", |c| second(c).contact_angle_rad),
];

/// The channels of `WHEEL_CHANNELS` that only the contact geometry of the profiles fills.
pub const GEOMETRY_CHANNELS: usize = 10;

/// A contact state's geometry, zeros without the profiles.
fn geometry(c: &ContactState) -> GeometryState {
    c.geometry.unwrap_or_default()
}

/// A contact state's second patch, zeros where it has none (docs/case-format.md, "Channels").
fn second(c: &ContactState) -> SecondPatch {
    geometry(c).second.unwrap_or_default()
}

/// Records of one chunk: `time_s[i]` and `wheel[(i * n_wheels + w) * 17 + c]`.
#[derive(Clone, Debug, Default)]
pub struct Records {
    pub time_s: Vec<f64>,
    pub wheel: Vec<f64>,
    /// Probe values, `probes[i * n_probes + p]`.
    pub probes: Vec<f64>,
}

pub struct Simulation {
    system: System,
    /// The scratch space of the right-hand side, and the contact states of its last
    /// evaluation (the first stage of the current step, which the records read).
    workspace: Workspace,
    rk: Rk4,
    state: Vec<f64>,
    steps_done: u64,
    time_step_s: f64,
    record_every: u64,
    scratch: Vec<f64>,
    /// Frictional work on the rails, accumulated while stepping once started (`start_wear`).
    wear: Option<WearGrid>,
}

impl Simulation {
    /// A run starting at t = 0 from `state` = [displacements; velocities].
    pub fn new(
        system: System,
        state: Vec<f64>,
        time_step_s: f64,
        record_every: u64,
    ) -> KernelResult<Self> {
        Self::resume(system, state, 0, time_step_s, record_every)
    }

    /// A run continuing after `steps_done` steps of `time_step_s` from `state` (a chunk
    /// boundary of an earlier run: the records and the time carry on exactly).
    pub fn resume(
        system: System,
        state: Vec<f64>,
        steps_done: u64,
        time_step_s: f64,
        record_every: u64,
    ) -> KernelResult<Self> {
        let dim = system.dim();
        if state.len() != dim {
            return Err(KernelError::Shape {
                name: "state".into(),
                got: format!("({},)", state.len()),
                expected: format!("({dim},) (displacements then velocities)"),
            });
        }
        if !(time_step_s.is_finite() && time_step_s > 0.0) {
            return Err(KernelError::invalid(
                "time_step_s",
                time_step_s,
                "a finite number > 0",
            ));
        }
        if record_every == 0 {
            return Err(KernelError::invalid("record_every", 0, "an integer >= 1"));
        }
        if let Some(i) = state.iter().position(|v| !v.is_finite()) {
            return Err(KernelError::invalid(
                "state",
                format!("entry {i} = {}", state[i]),
                "finite numbers",
            ));
        }
        Ok(Simulation {
            rk: Rk4::new(dim),
            scratch: vec![0.0; dim],
            workspace: system.workspace(),
            system,
            state,
            steps_done,
            time_step_s,
            record_every,
            wear: None,
        })
    }

    /// Accumulate the frictional work on a grid of `cells` nodes per rail from now on
    /// (docs/corrugation.md), starting from zero.
    pub fn start_wear(&mut self, cells: usize) -> KernelResult<()> {
        let grid = WearGrid::new(self.system.n_rails(), self.system.length_m(), cells)?;
        self.wear = Some(grid);
        Ok(())
    }

    /// The work per unit area accumulated so far (J/m^2, rail by rail), and zero it.
    pub fn take_wear(&mut self) -> Option<Vec<f64>> {
        let grid = self.wear.as_mut()?;
        let work = grid.work_per_area_j_per_m2();
        grid.clear();
        Some(work)
    }

    pub fn system(&self) -> &System {
        &self.system
    }

    /// New gaps on every ground support from the next step on (`System::set_support_gaps`);
    /// the state and the step count carry over.
    pub fn set_support_gaps(&mut self, gaps_m: &[f64]) -> KernelResult<()> {
        self.system.set_support_gaps(gaps_m)
    }

    /// The state [displacements; velocities].
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    pub fn steps_done(&self) -> u64 {
        self.steps_done
    }

    pub fn time_step_s(&self) -> f64 {
        self.time_step_s
    }

    /// The right-hand side y' at (t, y), and the contact state of every wheel there; y must
    /// have the state's length.
    pub fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> KernelResult<&[ContactState]> {
        let dim = self.state.len();
        for (name, len) in [("y", y.len()), ("dy", dy.len())] {
            if len != dim {
                return Err(KernelError::Shape {
                    name: name.into(),
                    got: format!("({len},)"),
                    expected: format!("({dim},) (displacements then velocities)"),
                });
            }
        }
        self.system.evaluate(&mut self.workspace, t, y, dy);
        Ok(self.workspace.contacts())
    }

    pub fn time_s(&self) -> f64 {
        // from the step count, so that time does not drift over long runs
        self.steps_done as f64 * self.time_step_s
    }

    /// Newton on the nonlinear static problem with the tangent assembled from the model
    /// (`System::static_equilibrium`, docs/model.md section 9).
    pub fn static_equilibrium(
        &self,
        wheel_load_n: f64,
        ground_stiffness: (&[f64], &[usize]),
        max_iterations: usize,
    ) -> KernelResult<StaticOutcome> {
        self.system
            .static_equilibrium(wheel_load_n, ground_stiffness, max_iterations)
    }

    /// The static tangent d(accelerations)/d(displacements) at v = 0 (row-major n_dof x n_dof).
    pub fn static_tangent(&self, displacements: &[f64]) -> KernelResult<Vec<f64>> {
        let n = self.system.n_dof();
        if displacements.len() != n {
            return Err(KernelError::Shape {
                name: "displacements".into(),
                got: format!("({},)", displacements.len()),
                expected: format!("({n},) (n_dof)"),
            });
        }
        Ok(self.system.static_tangent(displacements))
    }

    /// Jacobian of the accelerations with respect to the displacements at velocities v = 0,
    /// by one-sided differences of step `eps` (row-major n_dof x n_dof), for the static solve.
    pub fn static_jacobian(&mut self, displacements: &[f64], eps: f64) -> KernelResult<Vec<f64>> {
        let n = self.system.n_dof();
        if displacements.len() != n {
            return Err(KernelError::Shape {
                name: "displacements".into(),
                got: format!("({},)", displacements.len()),
                expected: format!("({n},) (n_dof)"),
            });
        }
        if !(eps.is_finite() && eps != 0.0) {
            return Err(KernelError::invalid("eps", eps, "a finite number != 0"));
        }
        let mut y = vec![0.0; 2 * n];
        y[..n].copy_from_slice(displacements);
        let mut base = vec![0.0; 2 * n];
        let ws = &mut self.workspace;
        self.system.evaluate(ws, 0.0, &y, &mut base);
        let mut jac = vec![0.0; n * n];
        for j in 0..n {
            y[j] += eps;
            self.system.evaluate(ws, 0.0, &y, &mut self.scratch);
            y[j] = displacements[j];
            for i in 0..n {
                jac[i * n + j] = (self.scratch[n + i] - base[n + i]) / eps;
            }
        }
        Ok(jac)
    }

    /// Record the state after an evaluation of the right-hand side at it (the contact
    /// states and pad forces then belong to the current state).
    fn record(&mut self, out: &mut Records) -> KernelResult<()> {
        let t = self.time_s();
        out.time_s.push(t);
        for (w, c) in self.workspace.contacts().iter().enumerate() {
            let values = WHEEL_CHANNELS.map(|(_, read)| read(c));
            for ((name, _), v) in WHEEL_CHANNELS.iter().zip(values) {
                if !v.is_finite() {
                    return Err(KernelError::Diverged {
                        time_s: t,
                        quantity: format!("{name} of wheel {w} is {v}"),
                    });
                }
            }
            for (name, v) in [
                ("rail displacement at the contact", c.rail_displacement_m),
                ("wheel displacement", c.wheel_displacement_m),
            ] {
                if v.abs() > RUNAWAY_DISPLACEMENT_M {
                    return Err(KernelError::Diverged {
                        time_s: t,
                        quantity: format!(
                            "{name} of wheel {w} reached {v:.4e} m (runaway beyond \
                             {RUNAWAY_DISPLACEMENT_M} m)"
                        ),
                    });
                }
            }
            out.wheel.extend_from_slice(&values);
        }
        if let Some((w, y, (lo, hi))) = self.system.outside_geometry(self.workspace.contacts()) {
            return Err(KernelError::Diverged {
                time_s: t,
                quantity: format!(
                    "the lateral position of wheel {w} relative to its rail, {y:.4e} m, left \
                     its contact geometry's table ({lo:.4e} to {hi:.4e} m)"
                ),
            });
        }
        self.system.probe_values(
            &self.workspace,
            &self.state,
            self.rk.first_derivative(),
            &mut out.probes,
        );
        if let Some(i) = self.state.iter().position(|v| !v.is_finite()) {
            return Err(KernelError::Diverged {
                time_s: t,
                quantity: format!("state entry {i} is {}", self.state[i]),
            });
        }
        Ok(())
    }

    /// Advance `steps` steps, recording every `record_every`-th step (by global step index,
    /// so chunks join seamlessly). Records are reserved once for the chunk.
    pub fn run(&mut self, steps: u64) -> KernelResult<Records> {
        let n_records = (steps / self.record_every + 1) as usize;
        let mut out = Records {
            time_s: Vec::with_capacity(n_records),
            wheel: Vec::with_capacity(n_records * self.system.n_wheels() * WHEEL_CHANNELS.len()),
            probes: Vec::with_capacity(n_records * self.system.n_probes()),
        };
        let h = self.time_step_s;
        for _ in 0..steps {
            let t = self.time_s();
            // the step's first stage evaluates the right-hand side at (t, y): a record reads
            // its contact states there instead of evaluating once more
            let mut rhs = Rhs {
                system: &self.system,
                workspace: &mut self.workspace,
            };
            self.rk.first_stage(&mut rhs, t, &self.state);
            if self.steps_done.is_multiple_of(self.record_every) {
                self.record(&mut out)?;
            }
            // the contact at the state the previous step accepted, over this step
            if let Some(wear) = &mut self.wear {
                wear.accumulate(&self.system, self.workspace.contacts(), h);
            }
            let mut rhs = Rhs {
                system: &self.system,
                workspace: &mut self.workspace,
            };
            self.rk.finish_step(&mut rhs, t, h, &mut self.state);
            self.steps_done += 1;
            // a cheap per-step guard; the full check runs at every record
            let probe = self.state[0] + self.state[self.state.len() - 1];
            if !probe.is_finite() {
                return Err(KernelError::Diverged {
                    time_s: self.time_s(),
                    quantity: "the state became non-finite".into(),
                });
            }
        }
        Ok(out)
    }
}

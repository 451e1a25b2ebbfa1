//! The scratch space of the right-hand side, apart from the model it serves: `System` is
//! immutable once built, and each evaluation writes only into a `Workspace` (the forces, the
//! rail head at the contact, the plan's transform buffers) and leaves there the contact state
//! of every wheel it computed.

use super::residual::ResidualScratch;
use super::{ContactState, System};
use crate::integrate::rk4::OdeSystem;
use crate::track::coupling::PlanScratch;
use crate::track::modal::{Axis, ComponentTable, CyclicBasis, Harmonics};

/// Everything one evaluation of `System::evaluate` overwrites, allocated once per run.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Generalised forces of every displacement coordinate.
    pub(super) force: Vec<f64>,
    pub(super) vehicle_acc: Vec<f64>,
    /// The rail shapes component by component at the wheel's contact point.
    pub(super) head: TableHead,
    pub(super) plan: PlanScratch,
    /// The contact of every wheel at the state last evaluated in this workspace.
    pub(super) contacts: Vec<ContactState>,
    /// The scratch of the pads and the normal contact with R (None without R).
    pub(super) residual: Option<ResidualScratch>,
}

impl Workspace {
    /// The contact of every wheel at the state this workspace last evaluated (forces on the
    /// wheel); zeros before the first evaluation.
    pub fn contacts(&self) -> &[ContactState] {
        &self.contacts
    }

    /// Evaluations in this workspace whose implicit Hertz solve with R missed round-off in
    /// its iteration limit (0 without R).
    pub fn contact_solve_failures(&self) -> u64 {
        self.residual.as_ref().map_or(0, |r| r.newton_failures)
    }
}

/// The right-hand side as an ODE: the model and the workspace it evaluates in.
pub struct Rhs<'a> {
    pub system: &'a System,
    pub workspace: &'a mut Workspace,
}

impl OdeSystem for Rhs<'_> {
    fn dim(&self) -> usize {
        2 * self.system.n_dof()
    }
    #[inline]
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.system.evaluate(self.workspace, t, y, dy);
    }
}

/// The rail head's motion at a wheel's contact point, and the way a force there reaches the
/// rail modes.
pub(super) trait RailHead {
    /// Move to the point x (wrapped onto the ring).
    fn locate(&mut self, basis: &CyclicBasis, x: f64);
    /// The vertical component w_z of a(x) for the modal displacements q.
    fn vertical(&self, basis: &CyclicBasis, q: &[f64]) -> f64;
    /// The lateral displacement w_y and the roll psi_x of a(x) (the creep band's modes, as
    /// the tangential forces load them).
    fn lateral_and_roll(&self, basis: &CyclicBasis, q: &[f64]) -> (f64, f64);
    /// The material rate of w_z (every mode).
    fn vertical_rate(&self, basis: &CyclicBasis, q: &[f64], v: &[f64], speed: f64) -> f64;
    /// The material rate da/dt + V da/dx of the components the creepages use: u_x, u_y and
    /// theta_z of the head point take psi_y, w_y, psi_x and psi_z, not w_z (left 0).
    fn material_rate(&self, basis: &CyclicBasis, q: &[f64], v: &[f64], speed: f64) -> Axis;
    /// Add the modal forces of the generalised axis force f at the point.
    fn scatter(&self, basis: &CyclicBasis, f: &Axis, modal_force: &mut [f64]);
}

/// The production rail head: each component through the modes that have it.
#[derive(Clone, Debug, Default)]
pub(super) struct TableHead {
    pub(super) harmonics: Harmonics,
    pub(super) table: ComponentTable,
    /// The point the table is set to (None before the first): the wheels of a wheelset sit at
    /// the same x on their two rails, so the second finds the table ready.
    pub(super) at_m: Option<f64>,
}

impl RailHead for TableHead {
    #[inline]
    fn locate(&mut self, basis: &CyclicBasis, x: f64) {
        if self.at_m == Some(x) {
            return;
        }
        basis.harmonics_at(x, &mut self.harmonics);
        self.table.set_point(&self.harmonics);
        self.at_m = Some(x);
    }
    #[inline]
    fn vertical(&self, _: &CyclicBasis, q: &[f64]) -> f64 {
        self.table.value(1, q)
    }
    #[inline]
    fn lateral_and_roll(&self, _: &CyclicBasis, q: &[f64]) -> (f64, f64) {
        (self.table.value(0, q), self.table.value(2, q))
    }
    #[inline]
    fn vertical_rate(&self, _: &CyclicBasis, q: &[f64], v: &[f64], speed: f64) -> f64 {
        self.table.material_rate(1, q, v, speed)
    }
    #[inline]
    fn material_rate(&self, _: &CyclicBasis, q: &[f64], v: &[f64], speed: f64) -> Axis {
        let rate = |j: usize| self.table.material_rate(j, q, v, speed);
        [rate(0), 0.0, rate(2), rate(3), rate(4)]
    }
    #[inline]
    fn scatter(&self, _: &CyclicBasis, f: &Axis, modal_force: &mut [f64]) {
        self.table.scatter(f, modal_force);
    }
}

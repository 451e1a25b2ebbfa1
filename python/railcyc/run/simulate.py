"""Driving the kernel: static start, the RK4 stability check, and runs in chunks.

A ``Simulation`` holds one kernel object; ``run`` advances it chunk by chunk, each chunk
continuing exactly from the state the previous one left (the GIL is released while stepping).
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from dataclasses import dataclass
from typing import Optional, Sequence, cast

import numpy as np
import scipy.sparse.linalg
import threadpoolctl

from .. import _core
from ..case import check_plausible
from ..errors import CaseError, DivergenceError, check_count, check_finite_number
from ..model.assembly import Model, build_model, derived_channels, probes
from ..model.resources import check_resources

__all__ = [
    "Simulation",
    "StaticContact",
    "static_equilibrium",
    "quasi_static_velocities",
    "check_rails_held",
    "rk4_stability_bound",
    "jacobian_product",
    "largest_eigenvalues",
    "StabilityReport",
]

#: Every channel the kernel records per wheel, in its order.
_KERNEL_WHEEL_CHANNELS = tuple(_core.wheel_channels())
#: Of those, the contact geometry's: a run keeps them only with profile keys
#: (docs/case-format.md, "Channels").
GEOMETRY_CHANNELS = (
    "contact_on_rail_m",
    "contact_on_wheel_m",
    "contact_angle_rad",
    "rolling_radius_m",
    "track_lateral_force_n",
    "track_vertical_force_n",
    "wear_number_n",
    "second_normal_force_n",
    "second_contact_on_rail_m",
    "second_contact_angle_rad",
)
#: Records every run keeps per wheel, in the kernel's order (docs/case-format.md channel names).
WHEEL_CHANNELS = tuple(c for c in _KERNEL_WHEEL_CHANNELS if c not in GEOMETRY_CHANNELS)

#: The step must stay this far inside the RK4 stability region (a safety factor on h).
STABILITY_MARGIN = 0.8


def _kernel(
    model: Model,
    state=None,
    time_step_s=None,
    record_every=None,
    static_force=None,
    quasi_static=False,
    steps_done=0,
) -> "_core.Simulation":
    spec = model.kernel_spec(state, time_step_s, record_every)
    if static_force is not None:
        spec["vehicle"]["static_force"] = np.ascontiguousarray(static_force, dtype=float)
    spec["quasi_static"] = bool(quasi_static)
    spec["steps_done"] = int(steps_done)
    # the model writes the spec as a plain dict; the kernel checks its keys and types
    return _core.Simulation(cast("_core.SystemSpec", spec))


#: Newton steps the static solve may take before it counts as not converging.
STATIC_MAX_ITERATIONS = 60
#: With the wheel and rail profiles: the tangent leaves out how the rail's lateral motion moves
#: the contact (docs/wheel-rail-geometry.md, "In the dynamic model"), so Newton's steps
#: converge linearly there. Measured: 95 steps for a cone of conicity 0.2 on weak primary springs.
STATIC_MAX_ITERATIONS_PROFILES = 300


def _singular_static_error(model: Model, coordinate: int) -> CaseError:
    """The bad input behind a singular static problem: the case key that should have held the
    coordinate the kernel found free (docs/model.md section 9)."""
    what = _describe_state_index(model, coordinate)
    n_rail = model.rails * model.n_rail_modes
    n_track = n_rail + sum(s.n_q for s in model.sleepers)
    if coordinate >= n_track:
        name = model.vehicle.coordinates[coordinate - n_track]
        if name.endswith("_lateral"):
            key = "primary_lateral_stiffness_n_per_m"
        elif name.endswith("_yaw"):
            key = "primary_longitudinal_stiffness_n_per_m"
        else:
            key = "primary_stiffness_n_per_m"
        value = model.case["vehicle"].get(key)
        return CaseError(
            f"vehicle.{key} = {value!r}: the static problem is singular, nothing holds {what}; "
            "expected a suspension that holds every vehicle coordinate (a stiffness > 0)"
        )
    pads = model.case["pad"]["stiffness"]
    return CaseError(
        f"pad.stiffness = {pads!r}: the static problem is singular, nothing holds {what}; "
        "expected pads (and ballast) that hold the rails and sleepers in every direction "
        "(stiffnesses > 0)"
    )


#: The pad component (x, y, z, then rotations) that holds a rail's rigid ring mode in each
#: direction. Torsion needs the pad's roll stiffness: the lateral one alone leaves the rail free
#: to roll about its foot (a lateral shift and a roll together).
_RIGID_MODE_HOLDER = {"vertical": 2, "lateral": 1, "torsion": 3}


def check_rails_held(model: Model) -> None:
    """Before any work: a rail direction whose rigid ring mode (0 Hz) no pad stiffness holds
    makes the static problem singular. The kernel's static solve finds that too, but only after
    factorising (minutes for the largest cases); this says it at once, with the same message."""
    k = [float(v) for v in model.case["pad"]["stiffness"]]
    basis = model.basis
    for r in np.flatnonzero(np.asarray(basis.frequency_hz) == 0.0):
        if k[_RIGID_MODE_HOLDER[str(basis.direction[r])]] == 0.0:
            raise _singular_static_error(model, int(r))


def _solve_static(model: Model, static_force, ground_stiffness) -> np.ndarray:
    """The kernel's Newton solve of the static problem (``static_equilibrium``): displacements,
    or a ``CaseError`` for a singular problem and a ``DivergenceError`` if Newton fails."""
    v = model.vehicle
    core = _kernel(model, static_force=static_force)
    out = core.static_equilibrium(
        v.total_wheel_load_n / v.n_wheels,
        np.ascontiguousarray(ground_stiffness, dtype=float),
        STATIC_MAX_ITERATIONS_PROFILES if model.contact_geometry else STATIC_MAX_ITERATIONS,
    )
    if isinstance(out, _core.StaticSingular):
        raise _singular_static_error(model, out.coordinate)
    if isinstance(out, _core.StaticNotConverged):
        raise DivergenceError(
            f"static start: Newton did not converge in {out.iterations} iterations "
            f"(largest residual acceleration {out.largest_residual:.3e})"
        )
    return np.asarray(out.displacements)


def static_equilibrium(model: Model) -> tuple[np.ndarray, np.ndarray]:
    """Equilibrium under gravity and the static loads, Hertz and gaps included (docs/model.md 9).

    Newton's method runs in the kernel on the tangent assembled from the model, starting from
    the vehicle pressed into an undeformed rail by the static Hertz approach of each wheel.
    Springs to the running frame (``vehicle.ground_stiffness``) are preloaded so that they carry
    none of the load, and the wheel loads add up to the axle load exactly: the equilibrium is
    solved without them, and the preload ``K_ground x`` joins the static force.  The rail adds no
    creepage (a load moving with its deflection basin).  Returns the displacements and the
    vehicle's static force vector to run with.  A singular static problem (a part nothing
    holds) is bad input: ``CaseError`` naming the likely key.
    """
    v = model.vehicle
    static_force = v.static_force(model.gravity_m_per_s2)
    d = _solve_static(model, static_force, v.ground_stiffness)
    vr = slice(d.size - v.n, d.size)
    return d, static_force + v.ground_stiffness @ d[vr]


#: The largest step (m along the ring) of the difference quotient for the quasi-static start's
#: velocities. The static solution is smooth in x0 between profile samples (it varies on the
#: scale of the rail's mode shapes), so the one-sided quotient's error falls as delta^2 and
#: the solve's round-off (about 1e-16 of the displacements, over delta) stays far below it.
#: Measured on the default case: the one-sided and the central quotient, whose difference is
#: 3/2 of the one-sided error, differ by 1.2e-5 of the largest velocity at a step of 1e-3 m,
#: 1.2e-7 at 1e-4 m and 1.2e-9 at 1e-5 m.
QUASI_STATIC_STEP_M = 1e-4
#: The smallest step: the quotient's round-off grows as 1 / delta, 1.6e-8 of the largest
#: velocity measured at a step of 1e-6 m, so about 1e-6 here.
QUASI_STATIC_MIN_STEP_M = 1e-8


def _to_next_sample_m(profile, s_m: float, rate: float) -> float:
    """The distance the vehicle runs before ``profile``, read at ``s_m`` and advancing ``rate``
    metres per metre run, reaches its next sample (its next kink: the kernel interpolates
    linearly); inf for a constant profile. A point on a sample, to round-off, is on the
    segment that follows it."""
    n = len(profile.samples_m)
    if n == 1 or rate <= 0.0:
        return math.inf
    h = profile.spacing_m
    u = (s_m % profile.period_m) / h
    ahead = (math.floor(u) + 1.0 - u) * h
    if ahead < 1e-9 * h:
        ahead += h
    return ahead / rate


def quasi_static_step_m(model: Model) -> float:
    """The step of the start velocities' difference quotient: ``QUASI_STATIC_STEP_M``, or half
    the distance over which every profile a wheel reads stays linear if that is shorter, so that
    the quotient takes the slopes the run follows from ``t = 0`` on (a start on a profile sample,
    ``x = 0`` by default, is on a kink)."""
    v = model.vehicle
    x0 = model.start_position_m
    rolled_rate = 1.0 + v.traction_creepage  # the tread rolls V (1 + xi) per unit time
    ahead = min(
        min(
            _to_next_sample_m(model.rail_profiles[int(v.wheel_rail[w])], x0 + offset, 1.0),
            _to_next_sample_m(model.wheel_profiles[w], 0.0, rolled_rate),
        )
        for w, offset in enumerate(v.wheel_offset_x_m)
    )
    return min(QUASI_STATIC_STEP_M, max(QUASI_STATIC_MIN_STEP_M, 0.5 * ahead))


def _moved(model: Model, distance_m: float) -> Model:
    """The model with the vehicle ``distance_m`` further on, as it is at ``t = distance_m / V``:
    every wheel on its rail at ``x0 + offset + distance_m`` and on its tread at the rolled
    distance ``distance_m (1 + xi)``. The kernel reads a wheel profile at the rolled distance
    ``V t (1 + xi)``, 0 at ``t = 0`` where the static problem is posed, so each wheel's profile
    becomes the constant it has there."""
    rolled = distance_m * (1.0 + model.vehicle.traction_creepage)
    wheels = [
        type(p)(samples_m=np.array([float(p.at(rolled))]), period_m=p.period_m)
        for p in model.wheel_profiles
    ]
    return dataclasses.replace(
        model, start_position_m=model.start_position_m + distance_m, wheel_profiles=wheels
    )


def quasi_static_velocities(
    model: Model, displacements: np.ndarray, static_force: np.ndarray
) -> np.ndarray:
    """The velocities on the quasi-static trajectory through the static start (docs/model.md
    section 9): the run's static problem follows the vehicle, ``y(t) = d_s(x0 + V t)``, so
    ``v0 = V d d_s / d x0`` for every coordinate (rail modes, sleepers, vehicle).

    ``d_s`` is solved at ``x0 + delta`` and ``x0 + 2 delta`` (``quasi_static_step_m``) with the
    run's own static force, the springs to the running frame keeping the preload they have at
    ``x0`` (the run's equations at rest, which ``displacements`` solves at ``x0``), and
    differenced with ``displacements`` by the one-sided second-order quotient
    ``(-3 d0 + 4 d1 - d2) / (2 delta)``: forward, because the run follows the trajectory for
    ``t >= 0`` and the profiles' kinks make its two sides differ.
    """
    speed = model.speed_m_per_s
    if speed == 0.0:
        return np.zeros_like(displacements)
    delta = quasi_static_step_m(model)
    no_ground = np.zeros_like(model.vehicle.ground_stiffness)
    d1, d2 = (_solve_static(_moved(model, k * delta), static_force, no_ground) for k in (1, 2))
    return speed * (-3.0 * displacements + 4.0 * d1 - d2) / (2.0 * delta)


@dataclass
class StabilityReport:
    bound_s: float
    cause: str
    eigenvalue: complex


def _describe_state_index(model: Model, index: int) -> str:
    n_modes = model.n_rail_modes
    n_dof = model.rails * n_modes + sum(s.n_q for s in model.sleepers) + model.vehicle.n
    kind = "velocity of " if index >= n_dof else ""
    i = index % n_dof
    if i < model.rails * n_modes:
        rail, r = divmod(i, n_modes)
        b = model.basis
        family = "" if b.family[r] in (b.direction[r], "bending") else f" {b.family[r]}"
        return (
            f"{kind}rail {rail}'s {b.direction[r]}{family} mode n = {b.harmonic[r]} "
            f"({b.frequency_hz[r]:.0f} Hz)"
        )
    i -= model.rails * n_modes
    for j, s in enumerate(model.sleepers):
        if i < s.n_q:
            return f"{kind}sleeper {j} coordinate {i} (with its pads and ballast)"
        i -= s.n_q
    return f"{kind}vehicle coordinate {model.vehicle.coordinates[i]} (with the contact)"


def jacobian_product(core, y: np.ndarray):
    """v -> J v, the Jacobian of the kernel's right-hand side at (0, y) applied to v, by a
    forward difference along v (a step of 1e-7 of the state's scale over |v|)."""
    n = y.size
    f0 = core.rhs(0.0, y)
    y_scale = 1e-7 * (1.0 + np.abs(y).max())

    def matvec(v):
        v = np.asarray(v).ravel()
        norm = np.linalg.norm(v)
        if norm == 0.0:
            return np.zeros(n)
        eps = y_scale / norm
        return (core.rhs(0.0, y + eps * v) - f0) / eps

    return matvec


def largest_eigenvalues(matvec, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(values, vectors): the ten eigenvalues of largest modulus of the n x n operator
    ``matvec`` (fewer for a tiny system), by Arnoldi, each to 1e-3 of its modulus."""
    op = scipy.sparse.linalg.LinearOperator((n, n), matvec=matvec, dtype=float)
    k = min(10, n - 2)
    # Arnoldi makes thousands of vector-sized BLAS calls: threaded BLAS wakes its workers for
    # each, which on a busy machine costs more than the work (5.4 s against 2.0 s for the
    # default case's check, measured side by side)
    with threadpoolctl.threadpool_limits(limits=1, user_api="blas"):
        # tol bounds each Ritz value's relative error and a step bound goes as 1/|lambda|, so
        # 1e-3 places it within 0.1 %, far inside the step's margin (STABILITY_MARGIN); against
        # tol = 1e-6 it agreed to 1e-5 on the paper's cases, the default at 5 and 40 m/s, cars
        # and flexible sleepers, with 5 to 10 times fewer products (the default's 0.8 s to 0.1 s)
        return scipy.sparse.linalg.eigs(op, k=k, which="LM", tol=1e-3, maxiter=20 * n)


def rk4_stability_bound(core, model: Model, y: np.ndarray) -> StabilityReport:
    """Largest stable RK4 step of the system linearised at y (docs/model.md section 9).

    The eigenvalues of largest modulus of the Jacobian (Arnoldi on finite-difference products,
    so contact, pads and ballast all count) are each placed on the boundary of the RK4 stability
    region |R(h lambda)| = 1; the smallest such h is the bound.
    """
    values, vectors = largest_eigenvalues(jacobian_product(core, y), y.size)
    best = (math.inf, 0)
    for i, lam in enumerate(values):
        h = _rk4_boundary_step(complex(lam))
        if h < best[0]:
            best = (h, i)
    h, i = best
    cause = _describe_state_index(model, int(np.argmax(np.abs(vectors[:, i]))))
    return StabilityReport(bound_s=h, cause=cause, eigenvalue=complex(values[i]))


def _rk4_boundary_step(lam: complex) -> float:
    """The h > 0 at which h lambda leaves the RK4 stability region (inf if never)."""
    if abs(lam) == 0.0 or lam.real > 1e-9 * abs(lam):
        return math.inf  # a growing or neutral mode of the model itself: no step bound

    def amplification(h):
        z = h * lam
        return abs(1 + z + z * z / 2 + z**3 / 6 + z**4 / 24)

    lo, hi = 0.0, 3.0 / abs(lam)  # the RK4 region lies within |z| < 2.9
    if amplification(hi) <= 1.0:
        return math.inf
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if amplification(mid) <= 1.0:
            lo = mid
        else:
            hi = mid
    return lo


def _step_bound_reason(report: StabilityReport, model: Model, case: dict) -> str:
    """The physical cause of the RK4 step bound, in the user's terms, said once."""
    lam = report.eigenvalue
    cause = report.cause.removeprefix("velocity of ")  # the mode, whichever coordinate shows it
    bound = (
        f"the RK4 stability bound is {report.bound_s:.3g} s and the step is kept within "
        f"{STABILITY_MARGIN:g} of it"
    )
    damping_like = abs(lam.imag) < 0.1 * abs(lam.real)
    if damping_like and case["contact"]["tangential"] == "fastsim":
        # FASTSIM's creep force is, for small creepages, a viscous damper between wheel and
        # rail, c = G a b C / V: at low speed it gives a fast real decay rate -c / m
        return (
            f"the creep forces (FASTSIM) act as a damper at the contact whose coefficient grows "
            f"as 1/speed; at {model.speed_m_per_s:g} m/s it damps {cause} with a "
            f"time constant of {1.0 / abs(lam.real):.3g} s; {bound}"
        )
    if damping_like:
        return (
            f"the fastest decay in the model, in {cause}, has a time constant "
            f"of {1.0 / abs(lam.real):.3g} s; {bound}"
        )
    return (
        f"the stiffest vibration of the model, {abs(lam) / (2.0 * math.pi):.4g} Hz in the "
        f"{cause}, sets it; {bound}"
    )


class StepReducedWarning(UserWarning):
    """The default time step was reduced to keep RK4 stable."""


def _round_down(h: float) -> float:
    """h rounded down to two significant digits."""
    exponent = math.floor(math.log10(h)) - 1
    return math.floor(h / 10.0**exponent) * 10.0**exponent


def _checked_checkpoint(model: Model, checkpoint, n_dof: int) -> dict:
    """``checkpoint`` with every array of the shape this model needs, finite (else CaseError
    naming the entry), before anything reaches the kernel."""
    if not isinstance(checkpoint, dict):
        raise CaseError(
            f"checkpoint = {type(checkpoint).__name__}: expected the dict of "
            "Simulation.checkpoint()"
        )
    n_w = model.vehicle.n_wheels
    shapes = {
        "state": (2 * n_dof,),
        "static_force": (model.vehicle.n,),
        "static_normal_force_n": (n_w,),
        "static_rail_displacement_at_contact_m": (n_w,),
    }
    out = dict(checkpoint)
    for name, shape in shapes.items():
        if name not in checkpoint:
            raise CaseError(f"checkpoint[{name!r}] is missing: expected an array of shape {shape}")
        try:
            array = np.array(checkpoint[name], dtype=float)
        except (TypeError, ValueError):
            raise CaseError(
                f"checkpoint[{name!r}] = {checkpoint[name]!r:.80}: expected an array of numbers"
            ) from None
        if array.shape != shape:
            raise CaseError(
                f"checkpoint[{name!r}] has shape {array.shape}: expected {shape} for this case"
            )
        if not np.all(np.isfinite(array)):
            raise CaseError(f"checkpoint[{name!r}]: expected finite numbers (NaN or Inf found)")
        out[name] = array
    steps = checkpoint.get("steps_done")
    if isinstance(steps, np.ndarray) and steps.shape == () and steps.dtype.kind in "iu":
        steps = int(steps)
    out["steps_done"] = check_count("checkpoint['steps_done']", steps, low=0)
    if "time_step_s" in checkpoint:
        step = checkpoint["time_step_s"]
        step = float(step) if isinstance(step, np.ndarray) and step.shape == () else step
        out["time_step_s"] = check_finite_number(
            "checkpoint['time_step_s']", step, low=0.0, low_inclusive=False
        )
    return out


@dataclass(frozen=True, eq=False)
class StaticContact:
    """The contact of every wheel at the start of a run, arrays (n_wheels,): the static load
    that a run's forces are measured against, kept in its checkpoints so that a resumed run has
    the same reference.  (The whole contact state at the start is ``Simulation.contact()``
    before the first step.)"""

    normal_force_n: np.ndarray
    rail_displacement_at_contact_m: np.ndarray

    def __getitem__(self, key: str) -> np.ndarray:
        """The dict access of earlier versions, with a ``DeprecationWarning``."""
        warnings.warn(
            f"static_contact[{key!r}] is deprecated: use static_contact.{key}",
            DeprecationWarning,
            stacklevel=2,
        )
        if key not in ("normal_force_n", "rail_displacement_at_contact_m"):
            raise KeyError(
                f"{key!r}: the static contact holds 'normal_force_n' and "
                "'rail_displacement_at_contact_m'; Simulation.contact() before the first step "
                "has the whole contact state"
            )
        return cast(np.ndarray, getattr(self, key))


class Simulation:
    """A run of one case: build, (static) start, then ``run`` for as long as you like.

    Parameters
    ----------
    case : a resolved case dict (``railcyc.load_case``).
    check_stability : refuse a time step outside the RK4 stability region (default True).
    checkpoint : continue a run exactly from ``Simulation.checkpoint()`` (no static start).
    substructures : modal substructures replacing the case's sleepers (``build_model``).
    """

    def __init__(
        self,
        case: dict,
        check_stability: bool = True,
        chunk_steps: int = 20000,
        checkpoint: Optional[dict] = None,
        substructures=None,
        record_supports: bool = False,
    ) -> None:
        # before any array is built: a case beyond this machine, or data no track has
        self.resources = check_resources(case)
        check_plausible(case)
        self.model = build_model(case, substructures)
        self.model.record_supports = bool(record_supports)
        run = case["run"]
        self.time_step_s = float(run["time_step_s"])
        self.record_every = int(run["record_every"])
        self.chunk_steps = int(chunk_steps)
        self.probe_layout = probes(self.model)[1]
        if checkpoint is not None:  # resume exactly where a run stopped
            checkpoint = _checked_checkpoint(self.model, checkpoint, self.n_dof_from_model())
            self.static_force = np.asarray(checkpoint["static_force"], dtype=float)
            self.time_step_s = float(checkpoint.get("time_step_s", self.time_step_s))
            self.core = _kernel(
                self.model,
                state=checkpoint["state"],
                static_force=self.static_force,
                time_step_s=self.time_step_s,
                steps_done=int(checkpoint["steps_done"]),
            )
            self.static_contact = StaticContact(
                normal_force_n=np.asarray(checkpoint["static_normal_force_n"]),
                rail_displacement_at_contact_m=np.asarray(
                    checkpoint["static_rail_displacement_at_contact_m"]
                ),
            )
            return
        static_force = self.model.vehicle.static_force(self.model.gravity_m_per_s2)
        if run["start"] in ("static", "quasi_static"):
            check_rails_held(self.model)
            d, static_force = static_equilibrium(self.model)
        else:
            d = np.zeros(self.n_dof_from_model())
        velocities = np.zeros_like(d)
        if run["start"] == "quasi_static":
            velocities = quasi_static_velocities(self.model, d, static_force)
        self.static_force = static_force
        self.core = _kernel(
            self.model, state=np.concatenate([d, velocities]), static_force=static_force
        )
        contact = self.core.contact(0.0, self.core.state)
        self.static_contact = StaticContact(
            normal_force_n=np.asarray(contact.normal_force_n),
            rail_displacement_at_contact_m=np.asarray(contact.rail_displacement_at_contact_m),
        )
        if check_stability:
            report = rk4_stability_bound(self.core, self.model, self.core.state)
            self.stability = report
            limit = STABILITY_MARGIN * report.bound_s
            why = _step_bound_reason(report, self.model, case)
            if self.time_step_s > limit and not run.get("time_step_auto", False):
                raise CaseError(
                    f"run.time_step_s = {self.time_step_s:g}: expected <= {limit:.3g} s: {why}"
                )
            if self.time_step_s > limit:
                # the default step gives way where stability demands it (docs/case-format.md)
                self.time_step_s = _round_down(limit)
                warnings.warn(
                    f"run.time_step_s: the default {run['time_step_s']:g} s is "
                    f"reduced to {self.time_step_s:g} s: {why}",
                    StepReducedWarning,
                    stacklevel=2,
                )
                self.core = _kernel(
                    self.model,
                    state=self.core.state,
                    static_force=static_force,
                    time_step_s=self.time_step_s,
                )

    def set_rail_profiles(self, profiles: list) -> None:
        """Continue from the current state on new rail profiles (one ``RailProfile`` per rail):
        the state, the time step, the static force and the step count carry over, so the run
        goes on as if the rail had been reprofiled between two steps (a wear loop's next lap)."""
        if len(profiles) != self.model.rails:
            raise CaseError(
                f"profiles: {len(profiles)} rail profile(s) given, expected one per rail "
                f"({self.model.rails})"
            )
        self.model.rail_profiles = list(profiles)
        self.core = _kernel(
            self.model,
            state=self.core.state,
            time_step_s=self.time_step_s,
            static_force=self.static_force,
            steps_done=int(self.core.steps_done),
        )

    def set_support_gaps(self, gaps_m: Sequence) -> None:
        """Continue from the current state with new gaps on the ground supports: one array
        per sleeper, a gap (m, >= 0) for each of its supports (``SupportSet`` order; zero on
        the bilateral ones).  The kernel takes them between two steps without a rebuild; the
        state, the time step and the step count carry over (a settlement loop's next lap)."""
        sleepers = self.model.sleepers
        if len(gaps_m) != len(sleepers):
            raise CaseError(
                f"gaps_m: {len(gaps_m)} arrays given, expected one per sleeper ({len(sleepers)})"
            )
        updated = []
        for j, (sub, gaps) in enumerate(zip(sleepers, gaps_m)):
            gaps = np.asarray(gaps, dtype=float)
            if gaps.shape != (sub.supports.n_supports,):
                raise CaseError(
                    f"gaps_m[{j}]: shape {gaps.shape}, expected ({sub.supports.n_supports},), "
                    "one gap per support of the sleeper"
                )
            unilateral = np.flatnonzero(sub.supports.unilateral)
            if np.any(gaps[~sub.supports.unilateral] != 0.0):
                raise CaseError(
                    f"gaps_m[{j}]: a gap on a bilateral support (indices "
                    f"{np.flatnonzero((gaps != 0.0) & ~sub.supports.unilateral).tolist()}); "
                    "expected gaps only on unilateral supports"
                )
            updated.append(sub.with_supports(sub.supports.with_gaps(gaps[unilateral], unilateral)))
        self.core.set_support_gaps(np.concatenate([u.supports.gap_m for u in updated]))
        self.model.sleepers = updated

    def n_dof_from_model(self) -> int:
        m = self.model
        return m.rails * m.n_rail_modes + sum(s.n_q for s in m.sleepers) + m.vehicle.n

    @property
    def time_s(self) -> float:
        return self.core.time_s

    @property
    def steps_done(self) -> int:
        """Steps taken since t = 0 (a resumed run counts those before it too)."""
        return int(self.core.steps_done)

    @property
    def state(self) -> np.ndarray:
        """The current state [displacements; velocities] (a copy)."""
        return self.core.state

    def contact(self) -> "_core.ContactStates":
        """The contact of every wheel at the current state and time (evaluated now)."""
        return self.core.contact(self.core.time_s, self.core.state)

    def rhs_seconds(self, repeats: int = 5) -> float:
        """Wall time of one evaluation of the right-hand side at the current state, the mean of
        ``repeats`` (a run's cost is about four per step)."""
        y = self.core.state
        start = time.perf_counter()
        for _ in range(repeats):
            self.core.rhs(self.core.time_s, y)
        return (time.perf_counter() - start) / repeats

    def start_wear(self, cells: int) -> None:
        """Lay down the frictional work on ``cells`` nodes per rail while stepping from now on
        (docs/corrugation.md), starting from zero."""
        self.core.start_wear(int(cells))

    def take_wear(self) -> np.ndarray:
        """The frictional work per unit area laid down since ``start_wear`` or the last call
        (J/m^2, (rails, cells)), and zero it."""
        work = self.core.take_wear()
        if work is None:
            raise RuntimeError("take_wear: call start_wear first")
        return work

    def run(self, duration_s: float, chunk_steps: Optional[int] = None) -> dict:
        """Advance by ``duration_s`` (rounded to whole steps) and return the records.

        Returns a dict of arrays: ``time_s`` (n_t,) and each wheel channel (n_t, n_wheels).
        """
        if not (
            isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s >= 0
        ):
            raise CaseError(f"duration_s = {duration_s!r}: expected a finite number >= 0")
        steps = int(round(duration_s / self.time_step_s))
        chunk = int(chunk_steps or self.chunk_steps)
        parts = []
        done = 0
        while done < steps:
            n = min(chunk, steps - done)
            parts.append(self.run_steps(n))
            done += n
        if not parts:
            parts = [self.run_steps(0)]
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}

    def run_steps(self, steps: int) -> dict:
        """Advance ``steps`` steps: the records of this chunk as named channels."""
        t, w, p = self.core.run(int(steps))
        out = {"time_s": t}
        profiled = bool(self.model.contact_geometry)
        for i, name in enumerate(_KERNEL_WHEEL_CHANNELS):
            if profiled or name not in GEOMETRY_CHANNELS:
                out[name] = w[:, :, i]
        for name, (start, count, shape) in self.probe_layout.items():
            block = p[:, start : start + count]
            # shape None: a (records, count) block; a tuple: each record reshaped to it
            out[name] = block if shape is None else block.reshape((block.shape[0],) + shape)
        return derived_channels(self.model, out)

    #: The keys of ``checkpoint()``, in its order: what a run folder's chunks and a corrugation
    #: folder's iterations store to resume from.
    CHECKPOINT_KEYS = (
        "state",
        "steps_done",
        "time_step_s",
        "static_force",
        "static_normal_force_n",
        "static_rail_displacement_at_contact_m",
    )

    @classmethod
    def checkpoint_from(cls, stored) -> dict:
        """The checkpoint held in ``stored`` (a mapping such as an ``.npz`` file that holds the
        keys of ``checkpoint()`` among others), for ``Simulation(checkpoint=)``."""
        return {k: stored[k] for k in cls.CHECKPOINT_KEYS if k in stored}

    def checkpoint(self) -> dict:
        """Everything needed to continue this run exactly (see ``Simulation(checkpoint=)``)."""
        static = self.static_contact
        return {
            "state": self.core.state,
            "steps_done": self.core.steps_done,
            "time_step_s": self.time_step_s,
            "static_force": self.static_force,
            "static_normal_force_n": static.normal_force_n,
            "static_rail_displacement_at_contact_m": static.rail_displacement_at_contact_m,
        }

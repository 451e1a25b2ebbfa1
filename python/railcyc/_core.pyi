"""Type stubs of the compiled kernel (rust/src/py.rs). Users normally go through railcyc.*."""

from typing import ClassVar, TypedDict, Union, final

import numpy as np
from numpy.typing import NDArray
from typing_extensions import NotRequired, Self

# The TypedDicts of the spec and the StaticOutcome alias below are for type checkers only: the
# module has no such names at run time, so they are not exported (stubtest knows them).
__all__ = [
    "ContactStates",
    "CyclicBasis",
    "Simulation",
    "StaticNotConverged",
    "StaticSingular",
    "StaticSolved",
    "fastsim_forces",
    "hertz_contact",
    "kalker_coefficients",
    "section_matrix",
    "spec_keys",
    "wheel_channels",
]

# The spec of a run, as ``railcyc.model.Model.kernel_spec`` builds it. The kernel refuses a key
# that is not declared here (``spec_keys()`` lists the kernel's; a test holds the two equal).

class RailsSpec(TypedDict):
    count: int
    length_m: float
    harmonic: NDArray[np.int64]
    cos_coef: NDArray[np.float64]
    sin_coef: NDArray[np.float64]
    omega_rad_s: NDArray[np.float64]
    damping_ratio: NDArray[np.float64]
    gravity_force: NDArray[np.float64]
    foot_below_axis_m: float
    head_above_axis_m: float

class SubstructureSpec(TypedDict):
    omega_rad_s: NDArray[np.float64]
    damping_matrix: NDArray[np.float64]
    seat_x_m: NDArray[np.float64]
    seat_rail: NDArray[np.int64]
    seat_shapes: NDArray[np.float64]
    gravity_force: NDArray[np.float64]
    support_compression: NDArray[np.float64]
    support_stiffness_n_per_m: NDArray[np.float64]
    support_damping_n_s_per_m: NDArray[np.float64]
    support_gap_m: NDArray[np.float64]
    support_unilateral: NDArray[np.float64]

class PadSpec(TypedDict):
    stiffness: NDArray[np.float64]
    damping: NDArray[np.float64]

class VehicleSpec(TypedDict):
    mass: NDArray[np.float64]
    damping: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    static_force: NDArray[np.float64]
    wheel_rail: NDArray[np.int64]
    wheel_offset_x_m: NDArray[np.float64]
    wheel_attachment: NDArray[np.float64]
    yaw_angle_rad: float
    traction_creepage: float

class ContactSpec(TypedDict):
    hertz_constant_n_per_m1_5: float
    reference_force_n: float
    semi_axis_rolling_ref_m: float
    semi_axis_lateral_ref_m: float
    tangential: bool
    fastsim_grid: tuple[int, int]
    traction_bound: str
    shear_modulus_pa: float
    poisson_ratio: float
    friction_coefficient: float
    creep_max_frequency_hz: float

class GeometrySpec(TypedDict):
    side: float
    lateral_m: NDArray[np.float64]
    rail_lateral_m: NDArray[np.float64]
    height_m: NDArray[np.float64]
    wheel_lateral_m: NDArray[np.float64]
    rolling_radius_m: NDArray[np.float64]
    contact_angle_rad: NDArray[np.float64]
    lift_m: NDArray[np.float64]
    hertz_constant_n_per_m1_5: NDArray[np.float64]
    semi_axis_rolling_m: NDArray[np.float64]
    semi_axis_lateral_m: NDArray[np.float64]
    jumps: list[int]
    reference_force_n: float
    reference_radius_m: float
    second: NotRequired[SecondSpec]

class SecondSpec(TypedDict):
    rail_lateral_m: NDArray[np.float64]
    height_m: NDArray[np.float64]
    wheel_lateral_m: NDArray[np.float64]
    rolling_radius_m: NDArray[np.float64]
    contact_angle_rad: NDArray[np.float64]
    lift_m: NDArray[np.float64]
    hertz_constant_n_per_m1_5: NDArray[np.float64]
    semi_axis_rolling_m: NDArray[np.float64]
    semi_axis_lateral_m: NDArray[np.float64]
    jumps: list[int]

class ProfileSpec(TypedDict):
    period_m: float
    samples: NDArray[np.float64]

class ProbeSpec(TypedDict):
    kind: str
    sub: NotRequired[int]
    shape: NotRequired[NDArray[np.float64]]
    supports: NotRequired[NDArray[np.int64]]
    bed: NotRequired[NDArray[np.float64]]
    bed_rate: NotRequired[NDArray[np.float64]]
    seat: NotRequired[int]
    component: NotRequired[int]
    coordinate: NotRequired[int]
    rail: NotRequired[int]

class ResidualSpec(TypedDict):
    distance_m: NDArray[np.float64]
    foot_per_head: NDArray[np.float64]
    foot_per_head_slope: NDArray[np.float64]
    head_per_head: NDArray[np.float64]
    head_per_head_slope: NDArray[np.float64]
    pad_pairs: NDArray[np.int64]
    pad_stiffness: NDArray[np.float64]
    pad_damping: NDArray[np.float64]

class SystemSpec(TypedDict):
    rails: RailsSpec
    substructures: list[SubstructureSpec]
    pad: PadSpec
    vehicle: VehicleSpec
    contact: ContactSpec
    speed_m_per_s: float
    gravity_m_per_s2: float
    start_position_m: float
    rail_profile: Union[ProfileSpec, list[ProfileSpec]]
    wheel_profile: Union[ProfileSpec, list[ProfileSpec]]
    contact_geometry: NotRequired[list[GeometrySpec]]
    probes: NotRequired[list[ProbeSpec]]
    quasi_static: NotRequired[bool]
    residual: NotRequired[ResidualSpec]
    state: NDArray[np.float64]
    steps_done: NotRequired[int]
    time_step_s: float
    record_every: int

@final
class StaticSolved:
    @property
    def displacements(self) -> NDArray[np.float64]: ...
    @property
    def iterations(self) -> int: ...

@final
class StaticSingular:
    @property
    def coordinate(self) -> int: ...

@final
class StaticNotConverged:
    @property
    def iterations(self) -> int: ...
    @property
    def largest_residual(self) -> float: ...

StaticOutcome = Union[StaticSolved, StaticSingular, StaticNotConverged]

@final
class ContactStates:
    """The contact of every wheel at one state (forces on the wheel), arrays (n_wheels,); the
    contact geometry's fields (from ``contact_on_rail_m``) are NaN without the profiles."""

    FIELDS: ClassVar[list[str]]
    @property
    def n_wheels(self) -> int: ...
    @property
    def contact_position_m(self) -> NDArray[np.float64]: ...
    @property
    def normal_force_n(self) -> NDArray[np.float64]: ...
    @property
    def longitudinal_force_n(self) -> NDArray[np.float64]: ...
    @property
    def lateral_force_n(self) -> NDArray[np.float64]: ...
    @property
    def spin_moment_n_m(self) -> NDArray[np.float64]: ...
    @property
    def longitudinal_creepage(self) -> NDArray[np.float64]: ...
    @property
    def lateral_creepage(self) -> NDArray[np.float64]: ...
    @property
    def spin_creepage_per_m(self) -> NDArray[np.float64]: ...
    @property
    def rail_displacement_at_contact_m(self) -> NDArray[np.float64]: ...
    @property
    def wheel_displacement_m(self) -> NDArray[np.float64]: ...
    @property
    def contact_on_rail_m(self) -> NDArray[np.float64]: ...
    @property
    def contact_on_wheel_m(self) -> NDArray[np.float64]: ...
    @property
    def contact_angle_rad(self) -> NDArray[np.float64]: ...
    @property
    def rolling_radius_m(self) -> NDArray[np.float64]: ...
    @property
    def track_lateral_force_n(self) -> NDArray[np.float64]: ...
    @property
    def track_vertical_force_n(self) -> NDArray[np.float64]: ...
    @property
    def lateral_position_m(self) -> NDArray[np.float64]: ...
    @property
    def wear_number_n(self) -> NDArray[np.float64]: ...
    @property
    def second_normal_force_n(self) -> NDArray[np.float64]: ...
    @property
    def second_contact_on_rail_m(self) -> NDArray[np.float64]: ...
    @property
    def second_contact_angle_rad(self) -> NDArray[np.float64]: ...

@final
class CyclicBasis:
    @property
    def n_modes(self) -> int: ...
    def __new__(
        cls,
        length_m: float,
        harmonic: NDArray[np.int64],
        cos_coef: NDArray[np.float64],
        sin_coef: NDArray[np.float64],
    ) -> Self: ...
    def shapes(
        self, x_m: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...

@final
class Simulation:
    """Built once from the spec (``railcyc.model.Model.kernel_spec`` plus ``quasi_static`` and
    ``steps_done``); read-only afterwards."""

    @property
    def n_dof(self) -> int: ...
    @property
    def time_s(self) -> float: ...
    @property
    def time_step_s(self) -> float: ...
    @property
    def steps_done(self) -> int: ...
    @property
    def state(self) -> NDArray[np.float64]: ...
    @property
    def quasi_static(self) -> bool: ...
    def __new__(cls, spec: SystemSpec) -> Self: ...
    def rhs(self, t: float, y: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def static_jacobian(
        self, displacements: NDArray[np.float64], eps: float
    ) -> NDArray[np.float64]: ...
    def static_equilibrium(
        self, wheel_load_n: float, ground_stiffness: NDArray[np.float64], max_iterations: int
    ) -> StaticOutcome: ...
    def static_tangent(self, displacements: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def contact(self, t: float, y: NDArray[np.float64]) -> ContactStates: ...
    def run(
        self, steps: int
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]: ...
    def start_wear(self, cells: int) -> None: ...
    def take_wear(self) -> NDArray[np.float64] | None: ...
    @property
    def n_supports(self) -> int: ...
    def set_support_gaps(self, gaps_m: NDArray[np.float64]) -> None: ...

def wheel_channels() -> list[str]: ...
def spec_keys() -> list[tuple[str, list[str]]]: ...
def section_matrix(z_m: float) -> NDArray[np.float64]: ...
def hertz_contact(
    wheel_radius_m: float,
    crown_radius_m: float,
    youngs_modulus_pa: float,
    poisson_ratio: float,
    normal_force_n: float,
) -> dict[str, float]: ...
def kalker_coefficients(
    semi_axis_rolling_m: float, semi_axis_lateral_m: float, poisson_ratio: float
) -> tuple[float, float, float]: ...
def fastsim_forces(
    semi_axis_rolling_m: float,
    semi_axis_lateral_m: float,
    normal_force_n: float,
    longitudinal_creepage: float,
    lateral_creepage: float,
    spin_creepage_per_m: float,
    shear_modulus_pa: float,
    poisson_ratio: float,
    friction_coefficient: float,
    strips: int,
    elements: int,
    elliptic: bool,
) -> tuple[float, float, float]: ...

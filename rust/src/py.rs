//! Every pyo3 binding of the kernel, and nothing else. Arrays cross once: constructors copy
//! numpy input into Rust types, results go back as new numpy arrays.
//!
//! The system spec built by `railcyc.model.Model.kernel_spec` arrives as typed structs
//! (`SystemSpec` and its parts, declared with `spec!` so that each knows its keys). A key no
//! part knows is refused by name before anything is extracted (`check_spec_keys`): a misspelt
//! optional key would otherwise be ignored and its default taken. Every array is checked
//! against the counts of the model (modes, coordinates, seats, supports, wheels) before
//! anything is built: a wrong shape is a `ValueError` naming the field, with the expected and
//! the actual shape. Results come back as typed records (`StaticSolved`, `ContactStates`, ...),
//! never as dicts with optional keys.

use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2,
    PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::contact::fastsim::{Fastsim, TractionBound};
use crate::contact::geometry::{GeometryColumns, WheelGeometry};
use crate::contact::hertz::HertzLaw;
use crate::contact::profile::PeriodicProfile;
use crate::error::KernelError;
use crate::integrate::simulation::{Simulation, WHEEL_CHANNELS};
use crate::system::statics::StaticOutcome;
use crate::system::{Contact, ContactState, Probe, Rails, System};
use crate::track::modal::{Axis, CyclicBasis, N_AXIS};
use crate::track::pad::{Pad, Point6};
use crate::track::residual::{PadBlock, Residual};
use crate::track::substructure::{Seat, Substructure, Support};
use crate::vehicle::{Vehicle, Wheel};

type ArrayPair<'py, A, B> = (Bound<'py, A>, Bound<'py, B>);

/// A diverged run raises railcyc.errors.DivergenceError, the one class Python code catches.
fn divergence_error(message: String) -> PyErr {
    Python::attach(|py| {
        let class = py
            .import("railcyc.errors")
            .and_then(|m| m.getattr("DivergenceError"));
        match class.and_then(|c| c.call1((message,))) {
            Ok(instance) => PyErr::from_value(instance),
            Err(e) => e,
        }
    })
}

impl From<KernelError> for PyErr {
    fn from(e: KernelError) -> PyErr {
        match e {
            KernelError::Diverged { .. } => divergence_error(e.to_string()),
            _ => PyValueError::new_err(e.to_string()),
        }
    }
}

// ------------------------------------------------------------------------------------------
// Shape checks: every array against the counts it must match.

/// A dimension an array must have: its size and what it counts.
type Dim<'a> = (usize, &'a str);

fn format_shape(dims: impl IntoIterator<Item = String>) -> String {
    let parts: Vec<String> = dims.into_iter().collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// Fail unless `got` equals the sizes of `expected`.
fn check_shape(name: &str, got: &[usize], expected: &[Dim]) -> PyResult<()> {
    if got.len() == expected.len() && got.iter().zip(expected).all(|(g, e)| *g == e.0) {
        return Ok(());
    }
    let sizes = format_shape(expected.iter().map(|e| e.0.to_string()));
    let meaning = format_shape(expected.iter().map(|e| e.1.to_string()));
    Err(KernelError::Shape {
        name: name.into(),
        got: format_shape(got.iter().map(|g| g.to_string())),
        expected: format!("{sizes} = {meaning}"),
    }
    .into())
}

/// A 1-d array of `n` values.
fn vector(name: &str, a: &PyReadonlyArray1<f64>, n: Dim) -> PyResult<Vec<f64>> {
    check_shape(name, a.shape(), &[n])?;
    Ok(a.as_array().to_vec())
}

/// A 2-d array of the given shape, row-major.
fn matrix(name: &str, a: &PyReadonlyArray2<f64>, rows: Dim, cols: Dim) -> PyResult<Vec<f64>> {
    check_shape(name, a.shape(), &[rows, cols])?;
    Ok(a.as_array().iter().copied().collect())
}

/// A 3-d array of the given shape, row-major.
fn array3(name: &str, a: &PyReadonlyArray3<f64>, dims: [Dim; 3]) -> PyResult<Vec<f64>> {
    check_shape(name, a.shape(), &dims)?;
    Ok(a.as_array().iter().copied().collect())
}

/// A 1-d array of `n` indices >= 0.
fn indices(name: &str, a: &PyReadonlyArray1<i64>, n: Dim) -> PyResult<Vec<usize>> {
    check_shape(name, a.shape(), &[n])?;
    a.as_array()
        .iter()
        .map(|&k| usize::try_from(k).map_err(|_| KernelError::invalid(name, k, ">= 0").into()))
        .collect()
}

/// Rows (n, 5) of axis components.
fn axis_rows(name: &str, a: &PyReadonlyArray2<f64>, n_modes: usize) -> PyResult<Vec<Axis>> {
    let flat = matrix(name, a, (n_modes, "n_modes"), (N_AXIS, "5"))?;
    Ok(flat
        .chunks_exact(N_AXIS)
        .map(|r| std::array::from_fn(|j| r[j]))
        .collect())
}

/// Item i of a flat (n, 6, m) array as m 6-vectors.
fn point_rows(flat: &[f64], i: usize, m: usize) -> Vec<Point6> {
    (0..m)
        .map(|q| std::array::from_fn(|k| flat[(i * 6 + k) * m + q]))
        .collect()
}

/// The cyclic modal basis of one rail ring, evaluated by the kernel (see railcyc.modal).
#[pyclass(name = "CyclicBasis", module = "railcyc._core")]
struct PyCyclicBasis {
    inner: CyclicBasis,
}

fn build_basis(
    name: &str,
    length_m: f64,
    harmonic: &PyReadonlyArray1<i64>,
    cos_coef: &PyReadonlyArray2<f64>,
    sin_coef: &PyReadonlyArray2<f64>,
) -> PyResult<CyclicBasis> {
    let n_modes = harmonic.len();
    let harmonic = indices(&format!("{name}harmonic"), harmonic, (n_modes, "n_modes"))?;
    Ok(CyclicBasis::new(
        length_m,
        harmonic,
        axis_rows(&format!("{name}cos_coef"), cos_coef, n_modes)?,
        axis_rows(&format!("{name}sin_coef"), sin_coef, n_modes)?,
    )?)
}

#[pymethods]
impl PyCyclicBasis {
    #[new]
    fn new(
        length_m: f64,
        harmonic: PyReadonlyArray1<i64>,
        cos_coef: PyReadonlyArray2<f64>,
        sin_coef: PyReadonlyArray2<f64>,
    ) -> PyResult<Self> {
        let inner = build_basis("", length_m, &harmonic, &cos_coef, &sin_coef)?;
        Ok(PyCyclicBasis { inner })
    }

    #[getter]
    fn n_modes(&self) -> usize {
        self.inner.n_modes()
    }

    /// Shapes and x-derivatives at the points x_m: two arrays (n_x, n_modes, 5).
    fn shapes<'py>(
        &self,
        py: Python<'py>,
        x_m: PyReadonlyArray1<f64>,
    ) -> PyResult<ArrayPair<'py, PyArray3<f64>, PyArray3<f64>>> {
        let xs: Vec<f64> = x_m.as_array().to_vec();
        let n = self.inner.n_modes();
        let mut values = vec![[0.0; N_AXIS]; xs.len() * n];
        let mut derivs = vec![[0.0; N_AXIS]; xs.len() * n];
        let mut h = self.inner.new_harmonics();
        self.inner
            .shapes_many(&xs, &mut h, &mut values, &mut derivs);
        let to_array = |v: Vec<Axis>| {
            let flat: Vec<f64> = v.into_iter().flatten().collect();
            numpy::ndarray::Array3::from_shape_vec((xs.len(), n, N_AXIS), flat)
                .expect("shape matches by construction")
        };
        Ok((
            to_array(values).into_pyarray(py),
            to_array(derivs).into_pyarray(py),
        ))
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCyclicBasis>()?;
    m.add_class::<PySimulation>()?;
    m.add_class::<StaticSolved>()?;
    m.add_class::<StaticSingular>()?;
    m.add_class::<StaticNotConverged>()?;
    m.add_class::<ContactStates>()?;
    m.add_function(wrap_pyfunction!(wheel_channels, m)?)?;
    m.add_function(wrap_pyfunction!(spec_keys, m)?)?;
    m.add_function(wrap_pyfunction!(section_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(hertz_contact, m)?)?;
    m.add_function(wrap_pyfunction!(kalker_coefficients, m)?)?;
    m.add_function(wrap_pyfunction!(fastsim_forces, m)?)?;
    Ok(())
}

// ------------------------------------------------------------------------------------------
// The coupled system, built from the spec railcyc.model assembles (dicts of arrays).

/// A spec struct extracted from a dict, item by item, and the list of its keys (`KEYS`, the
/// field names), so that the keys are written once: in the struct.
macro_rules! spec {
    (
        $(#[$meta:meta])*
        struct $name:ident $(<$lt:lifetime>)? {
            $( $(#[$fmeta:meta])* $field:ident : $ty:ty, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(FromPyObject)]
        #[pyo3(from_item_all)]
        struct $name $(<$lt>)? {
            $( $(#[$fmeta])* $field: $ty, )*
        }
        impl $(<$lt>)? $name $(<$lt>)? {
            const KEYS: &'static [&'static str] = &[$(stringify!($field)),*];
        }
    };
}

/// Refuse the keys of the dict `value` (at `path` in the spec) that are not in `keys`, all of
/// them named at once; a value that is not a dict is left to the extraction to refuse.
fn check_keys(value: &Bound<'_, PyAny>, path: &str, keys: &[&str]) -> PyResult<()> {
    let Ok(dict) = value.cast::<PyDict>() else {
        return Ok(());
    };
    let mut unknown = vec![];
    for key in dict.keys() {
        match key.extract::<String>() {
            Ok(k) if keys.contains(&k.as_str()) => {}
            _ => unknown.push(key.repr()?.to_string()),
        }
    }
    if unknown.is_empty() {
        return Ok(());
    }
    let allowed: Vec<String> = keys.iter().map(|k| format!("'{k}'")).collect();
    Err(PyValueError::new_err(format!(
        "{path} has unknown key{} {}: expected only {}",
        if unknown.len() == 1 { "" } else { "s" },
        unknown.join(", "),
        allowed.join(", ")
    )))
}

/// A spec that fails to extract, as a `ValueError` naming the way down to the field and why:
/// pyo3 reports a missing or mistyped item as "failed to extract field A.b", with the item's
/// own error as its cause, so the chain of causes names the key.
fn spec_error(py: Python<'_>, err: PyErr) -> PyErr {
    let mut parts = vec![];
    let mut next = Some(err);
    while let Some(e) = next {
        let kind = e
            .get_type(py)
            .name()
            .map_or_else(|_| "error".to_string(), |n| n.to_string());
        parts.push(format!("{kind}: {}", e.value(py)));
        next = e.cause(py);
    }
    PyValueError::new_err(format!(
        "the kernel spec is incomplete or mistyped: {}",
        parts.join(" <- ")
    ))
}

/// `check_keys` on the item `key` of `parent` if it is there (a missing key is the
/// extraction's to report), or on each entry where it is a list.
fn check_item_keys(
    parent: &Bound<'_, PyAny>,
    path: &str,
    key: &str,
    keys: &[&str],
) -> PyResult<()> {
    let Ok(dict) = parent.cast::<PyDict>() else {
        return Ok(());
    };
    let Some(item) = dict.get_item(key)? else {
        return Ok(());
    };
    let here = format!("{path}['{key}']");
    match item.cast::<PyList>() {
        Ok(list) => {
            for (i, entry) in list.iter().enumerate() {
                check_keys(&entry, &format!("{here}[{i}]"), keys)?;
            }
            Ok(())
        }
        Err(_) => check_keys(&item, &here, keys),
    }
}

/// Every dict of the spec against the keys of its struct, before anything is extracted.
fn check_spec_keys(spec: &Bound<'_, PyAny>) -> PyResult<()> {
    check_keys(spec, "spec", SystemSpec::KEYS)?;
    for (key, keys) in [
        ("rails", RailsSpec::KEYS),
        ("substructures", SubstructureSpec::KEYS),
        ("pad", PadSpec::KEYS),
        ("vehicle", VehicleSpec::KEYS),
        ("contact", ContactSpec::KEYS),
        ("rail_profile", ProfileSpec::KEYS),
        ("contact_geometry", GeometrySpec::KEYS),
        ("wheel_profile", ProfileSpec::KEYS),
        ("probes", ProbeSpec::KEYS),
        ("residual", ResidualSpec::KEYS),
    ] {
        check_item_keys(spec, "spec", key, keys)?;
    }
    // each wheel's second contact
    if let Ok(dict) = spec.cast::<PyDict>() {
        if let Some(item) = dict.get_item("contact_geometry")? {
            if let Ok(list) = item.cast::<PyList>() {
                for (i, entry) in list.iter().enumerate() {
                    let path = format!("spec['contact_geometry'][{i}]");
                    check_item_keys(&entry, &path, "second", SecondSpec::KEYS)?;
                }
            }
        }
    }
    Ok(())
}

/// The keys of every part of the spec, by the name of its TypedDict in `_core.pyi` (the test
/// of the stubs reads them from here).
#[pyfunction]
fn spec_keys() -> Vec<(&'static str, Vec<&'static str>)> {
    vec![
        ("SystemSpec", SystemSpec::KEYS.to_vec()),
        ("RailsSpec", RailsSpec::KEYS.to_vec()),
        ("SubstructureSpec", SubstructureSpec::KEYS.to_vec()),
        ("PadSpec", PadSpec::KEYS.to_vec()),
        ("VehicleSpec", VehicleSpec::KEYS.to_vec()),
        ("ContactSpec", ContactSpec::KEYS.to_vec()),
        ("ProfileSpec", ProfileSpec::KEYS.to_vec()),
        ("GeometrySpec", GeometrySpec::KEYS.to_vec()),
        ("SecondSpec", SecondSpec::KEYS.to_vec()),
        ("ProbeSpec", ProbeSpec::KEYS.to_vec()),
        ("ResidualSpec", ResidualSpec::KEYS.to_vec()),
    ]
}

spec! {
    struct RailsSpec<'py> {
        count: usize,
        length_m: f64,
        harmonic: PyReadonlyArray1<'py, i64>,
        cos_coef: PyReadonlyArray2<'py, f64>,
        sin_coef: PyReadonlyArray2<'py, f64>,
        omega_rad_s: PyReadonlyArray1<'py, f64>,
        damping_ratio: PyReadonlyArray1<'py, f64>,
        gravity_force: PyReadonlyArray1<'py, f64>,
        foot_below_axis_m: f64,
        head_above_axis_m: f64,
    }
}

impl RailsSpec<'_> {
    fn build(&self) -> PyResult<Rails> {
        let basis = build_basis(
            "rails.",
            self.length_m,
            &self.harmonic,
            &self.cos_coef,
            &self.sin_coef,
        )?;
        let n = (basis.n_modes(), "n_modes");
        let omega = vector("rails.omega_rad_s", &self.omega_rad_s, n)?;
        let zeta = vector("rails.damping_ratio", &self.damping_ratio, n)?;
        Ok(Rails {
            count: self.count,
            basis,
            omega2: omega.iter().map(|w| w * w).collect(),
            damping: omega.iter().zip(&zeta).map(|(w, z)| 2.0 * z * w).collect(),
            gravity_force: vector("rails.gravity_force", &self.gravity_force, n)?,
            foot_below_axis_m: self.foot_below_axis_m,
            head_above_axis_m: self.head_above_axis_m,
        })
    }
}

spec! {
    struct SubstructureSpec<'py> {
        omega_rad_s: PyReadonlyArray1<'py, f64>,
        damping_matrix: PyReadonlyArray2<'py, f64>,
        seat_x_m: PyReadonlyArray1<'py, f64>,
        seat_rail: PyReadonlyArray1<'py, i64>,
        seat_shapes: PyReadonlyArray3<'py, f64>,
        gravity_force: PyReadonlyArray1<'py, f64>,
        support_compression: PyReadonlyArray2<'py, f64>,
        support_stiffness_n_per_m: PyReadonlyArray1<'py, f64>,
        support_damping_n_s_per_m: PyReadonlyArray1<'py, f64>,
        support_gap_m: PyReadonlyArray1<'py, f64>,
        support_unilateral: PyReadonlyArray1<'py, f64>,
    }
}

impl SubstructureSpec<'_> {
    fn build(&self, index: usize) -> PyResult<Substructure> {
        let name = |field: &str| format!("substructures[{index}].{field}");
        let n_q = (self.omega_rad_s.len(), "n_coordinates");
        let n_seats = (self.seat_x_m.len(), "n_seats");
        let n_s = (self.support_stiffness_n_per_m.len(), "n_supports");
        let omega = vector(&name("omega_rad_s"), &self.omega_rad_s, n_q)?;
        let seat_x = vector(&name("seat_x_m"), &self.seat_x_m, n_seats)?;
        let seat_rail = indices(&name("seat_rail"), &self.seat_rail, n_seats)?;
        let shapes = array3(
            &name("seat_shapes"),
            &self.seat_shapes,
            [n_seats, (6, "6"), n_q],
        )?;
        let seats = (0..n_seats.0)
            .map(|i| Seat {
                x_m: seat_x[i],
                rail: seat_rail[i],
                shapes: point_rows(&shapes, i, n_q.0),
            })
            .collect();
        let comp = matrix(
            &name("support_compression"),
            &self.support_compression,
            n_s,
            n_q,
        )?;
        let k = vector(
            &name("support_stiffness_n_per_m"),
            &self.support_stiffness_n_per_m,
            n_s,
        )?;
        let c = vector(
            &name("support_damping_n_s_per_m"),
            &self.support_damping_n_s_per_m,
            n_s,
        )?;
        let gap = vector(&name("support_gap_m"), &self.support_gap_m, n_s)?;
        let uni = vector(&name("support_unilateral"), &self.support_unilateral, n_s)?;
        let supports = (0..n_s.0)
            .map(|s| Support {
                compression: comp[s * n_q.0..(s + 1) * n_q.0].to_vec(),
                stiffness_n_per_m: k[s],
                damping_n_s_per_m: c[s],
                gap_m: gap[s],
                unilateral: uni[s] != 0.0,
            })
            .collect();
        Ok(Substructure {
            omega2: omega.iter().map(|w| w * w).collect(),
            damping: matrix(&name("damping_matrix"), &self.damping_matrix, n_q, n_q)?,
            seats,
            supports,
            gravity_force: vector(&name("gravity_force"), &self.gravity_force, n_q)?,
        })
    }
}

spec! {
    struct PadSpec<'py> {
        stiffness: PyReadonlyArray2<'py, f64>,
        damping: PyReadonlyArray2<'py, f64>,
    }
}

impl PadSpec<'_> {
    fn build(&self) -> PyResult<Pad> {
        let six = |name: &str, a: &PyReadonlyArray2<f64>| -> PyResult<[[f64; 6]; 6]> {
            let v = matrix(name, a, (6, "6"), (6, "6"))?;
            Ok(std::array::from_fn(|i| {
                std::array::from_fn(|j| v[i * 6 + j])
            }))
        };
        Ok(Pad {
            stiffness: six("pad.stiffness", &self.stiffness)?,
            damping: six("pad.damping", &self.damping)?,
        })
    }
}

spec! {
    struct VehicleSpec<'py> {
        mass: PyReadonlyArray2<'py, f64>,
        damping: PyReadonlyArray2<'py, f64>,
        stiffness: PyReadonlyArray2<'py, f64>,
        static_force: PyReadonlyArray1<'py, f64>,
        wheel_rail: PyReadonlyArray1<'py, i64>,
        wheel_offset_x_m: PyReadonlyArray1<'py, f64>,
        wheel_attachment: PyReadonlyArray3<'py, f64>,
        yaw_angle_rad: f64,
        traction_creepage: f64,
    }
}

impl VehicleSpec<'_> {
    fn build(&self) -> PyResult<Vehicle> {
        let n = (self.static_force.len(), "n_vehicle");
        let n_w = (self.wheel_rail.len(), "n_wheels");
        let rail = indices("vehicle.wheel_rail", &self.wheel_rail, n_w)?;
        let offset = vector("vehicle.wheel_offset_x_m", &self.wheel_offset_x_m, n_w)?;
        let attachment = array3(
            "vehicle.wheel_attachment",
            &self.wheel_attachment,
            [n_w, (6, "6"), n],
        )?;
        let wheels = (0..n_w.0)
            .map(|w| Wheel {
                rail: rail[w],
                offset_x_m: offset[w],
                attachment: point_rows(&attachment, w, n.0),
            })
            .collect();
        Ok(Vehicle::new(
            matrix("vehicle.mass", &self.mass, n, n)?,
            matrix("vehicle.damping", &self.damping, n, n)?,
            matrix("vehicle.stiffness", &self.stiffness, n, n)?,
            vector("vehicle.static_force", &self.static_force, n)?,
            wheels,
            self.yaw_angle_rad,
            self.traction_creepage,
        )?)
    }
}

spec! {
    struct ContactSpec {
        hertz_constant_n_per_m1_5: f64,
        reference_force_n: f64,
        semi_axis_rolling_ref_m: f64,
        semi_axis_lateral_ref_m: f64,
        tangential: bool,
        fastsim_grid: (usize, usize),
        traction_bound: String,
        shear_modulus_pa: f64,
        poisson_ratio: f64,
        friction_coefficient: f64,
        creep_max_frequency_hz: f64,
    }
}

impl ContactSpec {
    fn build(&self) -> PyResult<Contact> {
        let hertz = HertzLaw::new(
            self.hertz_constant_n_per_m1_5,
            self.reference_force_n,
            self.semi_axis_rolling_ref_m,
            self.semi_axis_lateral_ref_m,
        )?;
        let bound = match self.traction_bound.as_str() {
            "parabolic" => TractionBound::Parabolic,
            "elliptic" => TractionBound::Elliptic,
            other => {
                return Err(KernelError::invalid(
                    "contact.traction_bound",
                    other,
                    "'parabolic' or 'elliptic'",
                )
                .into())
            }
        };
        let (strips, elements) = self.fastsim_grid;
        let tangential = if self.tangential {
            Some(Fastsim::new(strips, elements, bound)?)
        } else {
            None
        };
        Ok(Contact {
            hertz,
            tangential,
            shear_modulus_pa: self.shear_modulus_pa,
            poisson_ratio: self.poisson_ratio,
            friction_coefficient: self.friction_coefficient,
            creep_max_frequency_hz: self.creep_max_frequency_hz,
            geometry: vec![],
        })
    }
}

spec! {
    /// The contact geometry of one wheel on its rail
    /// (`railcyc.model.contact_geometry.kernel_geometry_spec`, docs/wheel-rail-geometry.md).
    struct GeometrySpec<'py> {
        side: f64,
        lateral_m: PyReadonlyArray1<'py, f64>,
        rail_lateral_m: PyReadonlyArray1<'py, f64>,
        height_m: PyReadonlyArray1<'py, f64>,
        wheel_lateral_m: PyReadonlyArray1<'py, f64>,
        rolling_radius_m: PyReadonlyArray1<'py, f64>,
        contact_angle_rad: PyReadonlyArray1<'py, f64>,
        lift_m: PyReadonlyArray1<'py, f64>,
        hertz_constant_n_per_m1_5: PyReadonlyArray1<'py, f64>,
        semi_axis_rolling_m: PyReadonlyArray1<'py, f64>,
        semi_axis_lateral_m: PyReadonlyArray1<'py, f64>,
        jumps: Vec<usize>,
        reference_force_n: f64,
        reference_radius_m: f64,
        /// The second contact, NaN in rows without one; absent: none anywhere.
        #[pyo3(default)]
        second: Option<SecondSpec<'py>>,
    }
}

spec! {
    /// A wheel's second contact, row by row with its first (`GeometrySpec::second`).
    struct SecondSpec<'py> {
        rail_lateral_m: PyReadonlyArray1<'py, f64>,
        height_m: PyReadonlyArray1<'py, f64>,
        wheel_lateral_m: PyReadonlyArray1<'py, f64>,
        rolling_radius_m: PyReadonlyArray1<'py, f64>,
        contact_angle_rad: PyReadonlyArray1<'py, f64>,
        lift_m: PyReadonlyArray1<'py, f64>,
        hertz_constant_n_per_m1_5: PyReadonlyArray1<'py, f64>,
        semi_axis_rolling_m: PyReadonlyArray1<'py, f64>,
        semi_axis_lateral_m: PyReadonlyArray1<'py, f64>,
        jumps: Vec<usize>,
    }
}

/// The columns of a wheel's table, or of its second contact's (`lateral`: its rows' lateral
/// positions, read apart), from the spec `$s` named under `$name`, `$n` rows.
macro_rules! geometry_columns {
    ($s:expr, $name:expr, $n:expr, $lateral:expr) => {{
        let col = |key: &str, a: &PyReadonlyArray1<f64>| vector(&format!("{}.{key}", $name), a, $n);
        GeometryColumns {
            lateral_m: $lateral,
            rail_lateral_m: col("rail_lateral_m", &$s.rail_lateral_m)?,
            height_m: col("height_m", &$s.height_m)?,
            wheel_lateral_m: col("wheel_lateral_m", &$s.wheel_lateral_m)?,
            rolling_radius_m: col("rolling_radius_m", &$s.rolling_radius_m)?,
            contact_angle_rad: col("contact_angle_rad", &$s.contact_angle_rad)?,
            lift_m: col("lift_m", &$s.lift_m)?,
            hertz_constant_n_per_m1_5: col(
                "hertz_constant_n_per_m1_5",
                &$s.hertz_constant_n_per_m1_5,
            )?,
            semi_axis_rolling_m: col("semi_axis_rolling_m", &$s.semi_axis_rolling_m)?,
            semi_axis_lateral_m: col("semi_axis_lateral_m", &$s.semi_axis_lateral_m)?,
        }
    }};
}

impl GeometrySpec<'_> {
    fn build(&self, w: usize, poisson_ratio: f64) -> PyResult<WheelGeometry> {
        let name = format!("contact_geometry[{w}]");
        let n = (self.lateral_m.len(), "n_rows");
        let lateral = vector(&format!("{name}.lateral_m"), &self.lateral_m, n)?;
        let columns = geometry_columns!(self, name, n, lateral);
        let geometry = WheelGeometry::new(
            &name,
            self.side,
            columns,
            &self.jumps,
            self.reference_force_n,
            self.reference_radius_m,
            poisson_ratio,
        )?;
        let Some(s) = &self.second else {
            return Ok(geometry);
        };
        let name = format!("{name}.second");
        let columns = geometry_columns!(s, name, n, vec![]);
        Ok(geometry.with_second(&name, columns, &s.jumps)?)
    }
}

spec! {
    struct ProfileSpec<'py> {
        period_m: f64,
        samples: PyReadonlyArray1<'py, f64>,
    }
}

impl ProfileSpec<'_> {
    fn build(&self, name: &str) -> PyResult<PeriodicProfile> {
        let n = (self.samples.len(), "n_samples");
        let samples = vector(&format!("{name}.samples"), &self.samples, n)?;
        Ok(PeriodicProfile::new(name, self.period_m, samples)?)
    }
}

/// A dict (one profile for every rail or wheel) or a list of dicts (one per rail or wheel).
#[derive(FromPyObject)]
enum ProfilesSpec<'py> {
    One(ProfileSpec<'py>),
    Each(Vec<ProfileSpec<'py>>),
}

impl ProfilesSpec<'_> {
    fn build(&self, name: &str) -> PyResult<Vec<PeriodicProfile>> {
        match self {
            ProfilesSpec::One(p) => Ok(vec![p.build(name)?]),
            ProfilesSpec::Each(list) => list
                .iter()
                .enumerate()
                .map(|(i, p)| p.build(&format!("{name}[{i}]")))
                .collect(),
        }
    }
}

spec! {
    /// One probe: `kind` picks which of the other fields it takes.
    struct ProbeSpec<'py> {
        kind: String,
        #[pyo3(default)]
        sub: Option<usize>,
        #[pyo3(default)]
        shape: Option<PyReadonlyArray1<'py, f64>>,
        #[pyo3(default)]
        supports: Option<PyReadonlyArray1<'py, i64>>,
        #[pyo3(default)]
        bed: Option<PyReadonlyArray1<'py, f64>>,
        #[pyo3(default)]
        bed_rate: Option<PyReadonlyArray1<'py, f64>>,
        #[pyo3(default)]
        seat: Option<usize>,
        #[pyo3(default)]
        component: Option<usize>,
        #[pyo3(default)]
        coordinate: Option<usize>,
        #[pyo3(default)]
        rail: Option<usize>,
    }
}

impl ProbeSpec<'_> {
    /// The probe, its arrays checked against the coordinates of its substructure.
    fn build(&self, index: usize, subs: &[Substructure], n_seats: usize) -> PyResult<Probe> {
        let name = |field: &str| format!("probes[{index}].{field}");
        let missing = |field: &str| {
            PyValueError::new_err(format!(
                "{} is missing: a {:?} probe needs it",
                name(field),
                self.kind
            ))
        };
        let sub = || -> PyResult<(usize, Dim<'static>)> {
            let sub = self.sub.ok_or_else(|| missing("sub"))?;
            let Some(s) = subs.get(sub) else {
                return Err(KernelError::invalid(
                    &name("sub"),
                    sub,
                    &format!("a substructure index below {}", subs.len()),
                )
                .into());
            };
            Ok((sub, (s.n_q(), "n_coordinates")))
        };
        let array = |field: &str, a: &Option<PyReadonlyArray1<f64>>, n: Dim| {
            vector(&name(field), a.as_ref().ok_or_else(|| missing(field))?, n)
        };
        Ok(match self.kind.as_str() {
            "sleeper_moment" => {
                let (sub, n_q) = sub()?;
                Probe::Moment {
                    sub,
                    shape: array("shape", &self.shape, n_q)?,
                }
            }
            "ballast_force" => {
                let (sub, n_q) = sub()?;
                let supports = self.supports.as_ref().ok_or_else(|| missing("supports"))?;
                Probe::Ballast {
                    sub,
                    supports: indices(&name("supports"), supports, (supports.len(), "n_supports"))?,
                    bed: array("bed", &self.bed, n_q)?,
                    bed_rate: array("bed_rate", &self.bed_rate, n_q)?,
                }
            }
            "pad_force" => {
                let seat = self.seat.ok_or_else(|| missing("seat"))?;
                if seat >= n_seats {
                    return Err(KernelError::invalid(
                        &name("seat"),
                        seat,
                        &format!("a seat index below {n_seats}"),
                    )
                    .into());
                }
                // the vertical force unless a component is named
                let component = self.component.unwrap_or(2);
                Probe::Pad { seat, component }
            }
            "rail_moment" => {
                // the rail index and the shape's length are checked by System::with_probes
                let rail = self.rail.ok_or_else(|| missing("rail"))?;
                let shape = self.shape.as_ref().ok_or_else(|| missing("shape"))?;
                Probe::Rail {
                    rail,
                    shape: vector(&name("shape"), shape, (shape.len(), "n_modes"))?,
                }
            }
            kind @ ("vehicle_displacement" | "vehicle_acceleration") => {
                // the coordinate's range is checked against the vehicle by System::with_probes
                let coordinate = self.coordinate.ok_or_else(|| missing("coordinate"))?;
                Probe::Vehicle {
                    coordinate,
                    acceleration: kind == "vehicle_acceleration",
                }
            }
            other => {
                return Err(KernelError::invalid(
                    &name("kind"),
                    other,
                    "'sleeper_moment', 'ballast_force', 'pad_force', 'rail_moment', \
                     'vehicle_displacement' or 'vehicle_acceleration'",
                )
                .into())
            }
        })
    }
}

spec! {
    /// The residual flexibility of the truncated rail modes
    /// (`railcyc.model.residual.kernel_residual_spec`, docs/residual-flexibility.md).
    struct ResidualSpec<'py> {
        distance_m: PyReadonlyArray1<'py, f64>,
        foot_per_head: PyReadonlyArray2<'py, f64>,
        foot_per_head_slope: PyReadonlyArray2<'py, f64>,
        head_per_head: PyReadonlyArray1<'py, f64>,
        head_per_head_slope: PyReadonlyArray1<'py, f64>,
        pad_pairs: PyReadonlyArray2<'py, i64>,
        pad_stiffness: PyReadonlyArray3<'py, f64>,
        pad_damping: PyReadonlyArray3<'py, f64>,
    }
}

impl ResidualSpec<'_> {
    fn build(&self, n_seats: usize) -> PyResult<Residual> {
        let n = (self.distance_m.len(), "n_distances");
        let distance = vector("residual.distance_m", &self.distance_m, n)?;
        let six_rows = |name: &str, a: &PyReadonlyArray2<f64>| -> PyResult<Vec<Point6>> {
            let flat = matrix(name, a, n, (6, "6"))?;
            Ok(flat
                .chunks_exact(6)
                .map(|r| std::array::from_fn(|k| r[k]))
                .collect())
        };
        let n_pairs = self.pad_pairs.shape()[0];
        check_shape(
            "residual.pad_pairs",
            self.pad_pairs.shape(),
            &[(n_pairs, "n_pairs"), (2, "2")],
        )?;
        let pairs: Vec<i64> = self.pad_pairs.as_array().iter().copied().collect();
        let dims = [(n_pairs, "n_pairs"), (6, "6"), (6, "6")];
        let k = array3("residual.pad_stiffness", &self.pad_stiffness, dims)?;
        let c = array3("residual.pad_damping", &self.pad_damping, dims)?;
        let mut blocks = Vec::with_capacity(n_pairs);
        for p in 0..n_pairs {
            let (row, col) = (pairs[2 * p], pairs[2 * p + 1]);
            let (Ok(row), Ok(col)) = (usize::try_from(row), usize::try_from(col)) else {
                return Err(KernelError::invalid(
                    "residual.pad_pairs",
                    format!("({row}, {col})"),
                    "seat indices >= 0",
                )
                .into());
            };
            let block = |v: &[f64]| -> [[f64; 6]; 6] {
                std::array::from_fn(|i| std::array::from_fn(|j| v[36 * p + 6 * i + j]))
            };
            blocks.push(PadBlock {
                row,
                col,
                stiffness: block(&k),
                damping: block(&c),
            });
        }
        Ok(Residual::new(
            distance,
            six_rows("residual.foot_per_head", &self.foot_per_head)?,
            six_rows("residual.foot_per_head_slope", &self.foot_per_head_slope)?,
            vector("residual.head_per_head", &self.head_per_head, n)?,
            vector("residual.head_per_head_slope", &self.head_per_head_slope, n)?,
            blocks,
            n_seats,
        )?)
    }
}

spec! {
    /// The whole spec of a run (`railcyc.model.Model.kernel_spec`).
    struct SystemSpec<'py> {
        rails: RailsSpec<'py>,
        substructures: Vec<SubstructureSpec<'py>>,
        pad: PadSpec<'py>,
        vehicle: VehicleSpec<'py>,
        contact: ContactSpec,
        speed_m_per_s: f64,
        gravity_m_per_s2: f64,
        start_position_m: f64,
        rail_profile: ProfilesSpec<'py>,
        wheel_profile: ProfilesSpec<'py>,
        /// The contact geometry of every wheel from the profiles; empty: none.
        #[pyo3(default)]
        contact_geometry: Vec<GeometrySpec<'py>>,
        #[pyo3(default)]
        probes: Vec<ProbeSpec<'py>>,
        /// The static problem (the rail adds nothing to the creepages).
        #[pyo3(default)]
        quasi_static: bool,
        /// The residual flexibility of the truncated rail modes; absent: the modes alone.
        #[pyo3(default)]
        residual: Option<ResidualSpec<'py>>,
        state: PyReadonlyArray1<'py, f64>,
        /// Steps already done (a resumed run); 0 for a new one.
        #[pyo3(default)]
        steps_done: u64,
        time_step_s: f64,
        record_every: u64,
    }
}

impl SystemSpec<'_> {
    fn build(&self) -> PyResult<Simulation> {
        let subs = self
            .substructures
            .iter()
            .enumerate()
            .map(|(i, s)| s.build(i))
            .collect::<PyResult<Vec<_>>>()?;
        let n_seats = subs.iter().map(|s| s.seats.len()).sum();
        let probes = self
            .probes
            .iter()
            .enumerate()
            .map(|(i, p)| p.build(i, &subs, n_seats))
            .collect::<PyResult<Vec<_>>>()?;
        let mut contact = self.contact.build()?;
        contact.geometry = self
            .contact_geometry
            .iter()
            .enumerate()
            .map(|(w, g)| g.build(w, contact.poisson_ratio))
            .collect::<PyResult<Vec<_>>>()?;
        let mut system = System::new(
            self.rails.build()?,
            subs,
            self.pad.build()?,
            self.vehicle.build()?,
            contact,
            self.speed_m_per_s,
            self.gravity_m_per_s2,
            self.start_position_m,
            self.rail_profile.build("rail_profile")?,
            self.wheel_profile.build("wheel_profile")?,
        )?
        .with_probes(probes)?;
        if self.quasi_static {
            system = system.quasi_static();
        }
        if let Some(r) = &self.residual {
            system = system.with_residual(r.build(n_seats)?)?;
        }
        let dim = (2 * system.n_dof(), "2 n_dof");
        let state = vector("state", &self.state, dim)?;
        Ok(Simulation::resume(
            system,
            state,
            self.steps_done,
            self.time_step_s,
            self.record_every,
        )?)
    }
}

/// A coupled vehicle-track run held by the kernel: build once, then `run` chunk after chunk.
/// Everything is fixed at construction; a run resumes through a new object built with the
/// state and `steps_done` of the old one.
#[pyclass(name = "Simulation", module = "railcyc._core")]
struct PySimulation {
    inner: Simulation,
}

#[pymethods]
impl PySimulation {
    #[new]
    fn new(spec: &Bound<'_, PyAny>) -> PyResult<Self> {
        check_spec_keys(spec)?;
        let py = Bound::py(spec);
        let spec: SystemSpec = spec.extract().map_err(|err| spec_error(py, err))?;
        Ok(PySimulation {
            inner: spec.build()?,
        })
    }

    #[getter]
    fn n_dof(&self) -> usize {
        self.inner.system().n_dof()
    }

    #[getter]
    fn time_s(&self) -> f64 {
        self.inner.time_s()
    }

    #[getter]
    fn time_step_s(&self) -> f64 {
        self.inner.time_step_s()
    }

    #[getter]
    fn steps_done(&self) -> u64 {
        self.inner.steps_done()
    }

    /// The state [displacements; velocities] (a copy).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.state().to_vec().into_pyarray(py)
    }

    /// Static problem: the rail adds nothing to the creepages (a load moving with its own
    /// deflection basin). Set by the spec's `quasi_static`.
    #[getter]
    fn quasi_static(&self) -> bool {
        self.inner.system().is_quasi_static()
    }

    /// The right-hand side y' at (t, y) (`contact` gives the contact states there).
    fn rhs<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        y: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = (self.inner.state().len(), "2 n_dof");
        let y = vector("y", &y, n)?;
        let mut dy = vec![0.0; y.len()];
        self.inner.rhs(t, &y, &mut dy)?;
        Ok(dy.into_pyarray(py))
    }

    /// d(accelerations)/d(displacements) at v = 0 by one-sided differences: (n_dof, n_dof).
    fn static_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        displacements: PyReadonlyArray1<f64>,
        eps: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.system().n_dof();
        let d = vector("displacements", &displacements, (n, "n_dof"))?;
        let inner = &mut self.inner;
        let jac = py.detach(|| inner.static_jacobian(&d, eps))?;
        let a = numpy::ndarray::Array2::from_shape_vec((n, n), jac).expect("n x n by construction");
        Ok(a.into_pyarray(py))
    }

    /// Static equilibrium by Newton's method in the kernel (`System::static_equilibrium`):
    /// a `StaticSolved`, `StaticSingular` or `StaticNotConverged`.
    fn static_equilibrium<'py>(
        &self,
        py: Python<'py>,
        wheel_load_n: f64,
        ground_stiffness: PyReadonlyArray2<f64>,
        max_iterations: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let shape = ground_stiffness.as_array().shape().to_vec();
        let g: Vec<f64> = ground_stiffness.as_array().iter().copied().collect();
        let inner = &self.inner;
        let outcome =
            py.detach(|| inner.static_equilibrium(wheel_load_n, (&g, &shape), max_iterations))?;
        Ok(match outcome {
            StaticOutcome::Solved {
                displacements,
                iterations,
            } => Bound::new(
                py,
                StaticSolved {
                    displacements: displacements.into_pyarray(py).unbind(),
                    iterations,
                },
            )?
            .into_any(),
            StaticOutcome::Singular { coordinate } => {
                Bound::new(py, StaticSingular { coordinate })?.into_any()
            }
            StaticOutcome::NotConverged {
                iterations,
                largest_residual,
            } => Bound::new(
                py,
                StaticNotConverged {
                    iterations,
                    largest_residual,
                },
            )?
            .into_any(),
        })
    }

    /// The static tangent d(accelerations)/d(displacements) at v = 0, quasi-static, assembled
    /// from the model (`System::static_tangent`): (n_dof, n_dof).
    fn static_tangent<'py>(
        &self,
        py: Python<'py>,
        displacements: PyReadonlyArray1<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let d = displacements.as_array().to_vec();
        let n = self.inner.system().n_dof();
        let inner = &self.inner;
        let t = py.detach(|| inner.static_tangent(&d))?;
        let a = numpy::ndarray::Array2::from_shape_vec((n, n), t).expect("n x n by construction");
        Ok(a.into_pyarray(py))
    }

    /// The contact of every wheel at the state (t, y), evaluated there (nothing is kept from
    /// an earlier evaluation).
    fn contact(&mut self, t: f64, y: PyReadonlyArray1<f64>) -> PyResult<ContactStates> {
        let n = (self.inner.state().len(), "2 n_dof");
        let y = vector("y", &y, n)?;
        let mut dy = vec![0.0; y.len()];
        let states = self.inner.rhs(t, &y, &mut dy)?;
        Ok(ContactStates {
            states: states.to_vec(),
        })
    }

    /// Ground supports of every substructure together (the length `set_support_gaps` takes).
    #[getter]
    fn n_supports(&self) -> usize {
        self.inner.system().n_supports()
    }

    /// Set the gap of every ground support (m), substructure by substructure, each one's
    /// supports in order, from the next step on: the state, the time step and the step count
    /// carry over (a settlement loop's next lap, docs/settlement.md). Checked whole first.
    fn set_support_gaps(&mut self, gaps_m: PyReadonlyArray1<f64>) -> PyResult<()> {
        let n = self.inner.system().n_supports();
        let gaps = vector("gaps_m", &gaps_m, (n, "n_supports"))?;
        Ok(self.inner.set_support_gaps(&gaps)?)
    }

    /// Accumulate the frictional work on the rails while stepping from now on, on `cells`
    /// nodes per rail (docs/corrugation.md), starting from zero.
    fn start_wear(&mut self, cells: usize) -> PyResult<()> {
        Ok(self.inner.start_wear(cells)?)
    }

    /// The frictional work per unit area accumulated since the last call (J/m^2, averaged
    /// across the patch width): (n_rails, cells), node k at k L / cells; zeroes it. None
    /// before `start_wear`.
    fn take_wear<'py>(&mut self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let work = self.inner.take_wear()?;
        let rails = self.inner.system().n_rails();
        let cells = work.len() / rails;
        let a = numpy::ndarray::Array2::from_shape_vec((rails, cells), work)
            .expect("rails x cells by construction");
        Some(a.into_pyarray(py))
    }

    /// Advance `steps` steps with the GIL released; returns (time_s, wheel records
    /// (n_records, n_wheels, channels) in the order of WHEEL_CHANNELS, probe records
    /// (n_records, n_probes)).
    #[allow(clippy::type_complexity)]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        steps: u64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray3<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let inner = &mut self.inner;
        let records = py.detach(|| inner.run(steps))?;
        let n_t = records.time_s.len();
        let n_w = self.inner.system().n_wheels();
        let wheel =
            numpy::ndarray::Array3::from_shape_vec((n_t, n_w, WHEEL_CHANNELS.len()), records.wheel)
                .expect("records are laid out by construction");
        let n_p = self.inner.system().n_probes();
        let probes = numpy::ndarray::Array2::from_shape_vec((n_t, n_p), records.probes)
            .expect("records are laid out by construction");
        Ok((
            records.time_s.into_pyarray(py),
            wheel.into_pyarray(py),
            probes.into_pyarray(py),
        ))
    }
}

/// Hertz contact of a cylindrical wheel on a rail crown (see railcyc.contact.hertz).
#[pyfunction]
fn hertz_contact<'py>(
    py: Python<'py>,
    wheel_radius_m: f64,
    crown_radius_m: f64,
    youngs_modulus_pa: f64,
    poisson_ratio: f64,
    normal_force_n: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let c = crate::contact::hertz::hertz_contact(
        wheel_radius_m,
        crown_radius_m,
        youngs_modulus_pa,
        poisson_ratio,
        normal_force_n,
    )?;
    let out = PyDict::new(py);
    out.set_item("hertz_constant_n_per_m1_5", c.hertz_constant_n_per_m1_5)?;
    out.set_item("semi_axis_rolling_m", c.semi_axis_rolling_m)?;
    out.set_item("semi_axis_lateral_m", c.semi_axis_lateral_m)?;
    out.set_item("approach_m", c.approach_m)?;
    out.set_item("max_pressure_pa", c.max_pressure_pa)?;
    Ok(out)
}

/// Kalker's C11, C22, C23 (Table E.3) for the semi-axes and Poisson's ratio.
#[pyfunction]
fn kalker_coefficients(
    semi_axis_rolling_m: f64,
    semi_axis_lateral_m: f64,
    poisson_ratio: f64,
) -> PyResult<(f64, f64, f64)> {
    let c = crate::contact::kalker::kalker_coefficients(
        semi_axis_rolling_m,
        semi_axis_lateral_m,
        poisson_ratio,
    )?;
    Ok((c[0], c[1], c[2]))
}

/// FASTSIM tangential forces on the wheel (see railcyc.contact.fastsim); arguments checked in
/// Python first.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn fastsim_forces(
    semi_axis_rolling_m: f64,
    semi_axis_lateral_m: f64,
    normal_force_n: f64,
    longitudinal_creepage: f64,
    lateral_creepage: f64,
    spin_creepage_per_m: f64,
    shear_modulus_pa: f64,
    poisson_ratio: f64,
    friction_coefficient: f64,
    strips: usize,
    elements: usize,
    elliptic: bool,
) -> PyResult<(f64, f64, f64)> {
    let bound = if elliptic {
        TractionBound::Elliptic
    } else {
        TractionBound::Parabolic
    };
    let f = Fastsim::new(strips, elements, bound)?;
    let coef = crate::contact::kalker::kalker_coefficients(
        semi_axis_rolling_m,
        semi_axis_lateral_m,
        poisson_ratio,
    )?;
    let out = f.forces(
        semi_axis_rolling_m,
        semi_axis_lateral_m,
        normal_force_n,
        longitudinal_creepage,
        lateral_creepage,
        spin_creepage_per_m,
        shear_modulus_pa,
        coef,
        friction_coefficient,
    );
    Ok((out.longitudinal_n, out.lateral_n, out.spin_moment_n_m))
}

/// T(z) of the rail section (6 x 5): motion of the section point at height z per axis
/// component (w_y, w_z, psi_x, psi_y, psi_z).
#[pyfunction]
fn section_matrix<'py>(py: Python<'py>, z_m: f64) -> Bound<'py, PyArray2<f64>> {
    let t = crate::track::coupling::section_matrix(z_m);
    let flat: Vec<f64> = t.iter().flatten().copied().collect();
    numpy::ndarray::Array2::from_shape_vec((6, N_AXIS), flat)
        .expect("6 x 5 by construction")
        .into_pyarray(py)
}

#[pyfunction]
fn wheel_channels() -> Vec<&'static str> {
    WHEEL_CHANNELS.iter().map(|(name, _)| *name).collect()
}

/// A static solve that converged: the equilibrium displacements (n_dof,) and the Newton steps.
#[pyclass(frozen, module = "railcyc._core")]
struct StaticSolved {
    #[pyo3(get)]
    displacements: Py<PyArray1<f64>>,
    #[pyo3(get)]
    iterations: usize,
}

/// A static problem whose tangent is singular: nothing holds displacement coordinate
/// `coordinate`.
#[pyclass(frozen, module = "railcyc._core")]
struct StaticSingular {
    #[pyo3(get)]
    coordinate: usize,
}

/// A static solve that stopped after `iterations` Newton steps with this largest residual
/// acceleration.
#[pyclass(frozen, module = "railcyc._core")]
struct StaticNotConverged {
    #[pyo3(get)]
    iterations: usize,
    #[pyo3(get)]
    largest_residual: f64,
}

/// The contact of every wheel at one state (forces on the wheel): each channel an array
/// (n_wheels,).
#[pyclass(frozen, module = "railcyc._core")]
struct ContactStates {
    states: Vec<ContactState>,
}

impl ContactStates {
    fn column<'py>(
        &self,
        py: Python<'py>,
        read: fn(&ContactState) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let col: Vec<f64> = self.states.iter().map(read).collect();
        col.into_pyarray(py)
    }
}

/// The getters of `ContactStates`, one per channel (n_wheels,), and their names (`FIELDS`).
macro_rules! contact_states {
    ($($name:ident => $read:expr,)*) => {
        #[pymethods]
        impl ContactStates {
            /// The channels, in the order of the getters.
            #[classattr]
            const FIELDS: &'static [&'static str] = &[$(stringify!($name)),*];
            #[getter]
            fn n_wheels(&self) -> usize {
                self.states.len()
            }
            $(
                #[getter]
                fn $name<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                    self.column(py, $read)
                }
            )*
        }
    };
}

contact_states! {
    contact_position_m => |c| c.position_m,
    normal_force_n => |c| c.normal_force_n,
    longitudinal_force_n => |c| c.forces.longitudinal_n,
    lateral_force_n => |c| c.forces.lateral_n,
    spin_moment_n_m => |c| c.forces.spin_moment_n_m,
    longitudinal_creepage => |c| c.creepages[0],
    lateral_creepage => |c| c.creepages[1],
    spin_creepage_per_m => |c| c.creepages[2],
    rail_displacement_at_contact_m => |c| c.rail_displacement_m,
    wheel_displacement_m => |c| c.wheel_displacement_m,
    contact_on_rail_m => |c| c.geometry.map_or(f64::NAN, |g| g.rail_lateral_m),
    contact_on_wheel_m => |c| c.geometry.map_or(f64::NAN, |g| g.wheel_lateral_m),
    contact_angle_rad => |c| c.geometry.map_or(f64::NAN, |g| g.contact_angle_rad),
    rolling_radius_m => |c| c.geometry.map_or(f64::NAN, |g| g.rolling_radius_m),
    track_lateral_force_n => |c| c.geometry.map_or(f64::NAN, |g| g.lateral_force_n),
    track_vertical_force_n => |c| c.geometry.map_or(f64::NAN, |g| g.vertical_force_n),
    lateral_position_m => |c| c.geometry.map_or(f64::NAN, |g| g.lateral_m),
    wear_number_n => |c| c.geometry.map_or(f64::NAN, |g| g.wear_number_n),
    second_normal_force_n => |c| c.geometry.map_or(f64::NAN, |g| g.second.map_or(0.0, |s| s.normal_force_n)),
    second_contact_on_rail_m => |c| c.geometry.and_then(|g| g.second).map_or(f64::NAN, |s| s.rail_lateral_m),
    second_contact_angle_rad => |c| c.geometry.and_then(|g| g.second).map_or(f64::NAN, |s| s.contact_angle_rad),
}

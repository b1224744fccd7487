//! Typed values across the boundary: the batch sums, the strategies' diagnostics, disk states.

use super::errors::ParameterError;
use crate::engine::Diagnostics;
use crate::physics::sums::BatchStats;
use crate::state::DiskState;
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, ToPyArray};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The sums of a batch of steps (or of several batches: `a + b`), from which Python forms the
/// stresses and their error bars. Frozen.
#[pyclass(name = "Batch", module = "granshear._core", frozen)]
#[derive(Clone, Copy)]
pub struct PyBatch(pub BatchStats);

#[pymethods]
impl PyBatch {
    /// An empty batch (the zero of `+`), or one from the fields of `as_dict()`.
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut b = BatchStats::default();
        let Some(f) = fields else { return Ok(Self(b)) };
        let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
            f.get_item(k)?
                .ok_or_else(|| ParameterError::new_err(format!("Batch: missing field {k:?}")))
        };
        let c = &mut b.collisions;
        b.duration = get("duration")?.extract()?;
        b.steps = get("steps")?.extract()?;
        b.kinetic = get("kinetic")?.extract()?;
        c.impulse_moment = get("impulse_moment")?.extract()?;
        c.count = get("collisions")?.extract()?;
        c.first = get("first_contacts")?.extract()?;
        c.overlap_all = get("overlap_all")?.extract()?;
        c.overlap_first = get("overlap_first")?.extract()?;
        c.overlap_max = get("overlap_max")?.extract()?;
        c.impact_speed = get("impact_speed")?.extract()?;
        b.dt_min = get("dt_min")?.extract()?;
        b.dt_max = get("dt_max")?.extract()?;
        b.zero_offset_instants = get("zero_offset_instants")?.extract()?;
        b.spin = get("spin")?.extract()?;
        if f.len() != 14 {
            return Err(ParameterError::new_err(
                "Batch: unknown fields (14 expected)",
            ));
        }
        Ok(Self(b))
    }

    /// Simulated time covered.
    #[getter]
    fn duration(&self) -> f64 {
        self.0.duration
    }
    /// Steps (events, for the event-driven strategy).
    #[getter]
    fn steps(&self) -> u64 {
        self.0.steps
    }
    /// Time integral of sum_i m_i C_i C_i: (xx, xy, yy).
    #[getter]
    fn kinetic(&self) -> [f64; 3] {
        self.0.kinetic
    }
    /// Sum of r_ij (x) P_i over collisions (soft disks: of the contact-force virial times dt):
    /// (11, 12, 21, 22).
    #[getter]
    fn impulse_moment(&self) -> [f64; 4] {
        self.0.collisions.impulse_moment
    }
    /// Collisions executed.
    #[getter]
    fn collisions(&self) -> u64 {
        self.0.collisions.count
    }
    /// Of which first contacts.
    #[getter]
    fn first_contacts(&self) -> u64 {
        self.0.collisions.first
    }
    /// Sums of the overlaps at detection, over all and over first contacts, and the largest.
    #[getter]
    fn overlap_all(&self) -> f64 {
        self.0.collisions.overlap_all
    }
    #[getter]
    fn overlap_first(&self) -> f64 {
        self.0.collisions.overlap_first
    }
    #[getter]
    fn overlap_max(&self) -> f64 {
        self.0.collisions.overlap_max
    }
    /// Sum of the normal approach speeds g . k.
    #[getter]
    fn impact_speed(&self) -> f64 {
        self.0.collisions.impact_speed
    }
    /// The shortest and longest step (time between events); inf and 0 for an empty batch.
    #[getter]
    fn dt_min(&self) -> f64 {
        self.0.dt_min
    }
    #[getter]
    fn dt_max(&self) -> f64 {
        self.0.dt_max
    }
    /// Instants with the sliding offset exactly zero.
    #[getter]
    fn zero_offset_instants(&self) -> u64 {
        self.0.zero_offset_instants
    }
    /// Rough disks: time integrals of sum_i r_i w_i, r_i w_i^2, r_i C_x w_i, r_i C_y w_i
    /// (r_i = d_i^4, the inertia relative to a disk of diameter 1).
    #[getter]
    fn spin(&self) -> [f64; 4] {
        self.0.spin
    }

    fn __add__(&self, other: &PyBatch) -> PyBatch {
        PyBatch(self.0 + other.0)
    }

    fn __eq__(&self, other: &PyBatch) -> bool {
        self.0 == other.0
    }

    /// The fields as a dict of plain numbers (for a checkpoint's JSON); `Batch(**d)` rebuilds it.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (b, c) = (&self.0, &self.0.collisions);
        let d = PyDict::new(py);
        d.set_item("duration", b.duration)?;
        d.set_item("steps", b.steps)?;
        d.set_item("kinetic", b.kinetic.to_vec())?;
        d.set_item("impulse_moment", c.impulse_moment.to_vec())?;
        d.set_item("collisions", c.count)?;
        d.set_item("first_contacts", c.first)?;
        d.set_item("overlap_all", c.overlap_all)?;
        d.set_item("overlap_first", c.overlap_first)?;
        d.set_item("overlap_max", c.overlap_max)?;
        d.set_item("impact_speed", c.impact_speed)?;
        d.set_item("dt_min", b.dt_min)?;
        d.set_item("dt_max", b.dt_max)?;
        d.set_item("zero_offset_instants", b.zero_offset_instants)?;
        d.set_item("spin", b.spin.to_vec())?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Batch(duration={}, steps={}, collisions={})",
            self.0.duration, self.0.steps, self.0.collisions.count
        )
    }
}

/// The overlap method's step controller since the last call.
#[pyclass(
    name = "OverlapDiagnostics",
    module = "granshear._core",
    frozen,
    get_all
)]
pub struct PyOverlapDiagnostics {
    /// The present step.
    dt: f64,
    /// (n, 2): (time, dt) after every retune since the last call.
    dt_history: Py<PyArray2<f64>>,
    /// Retunes so far, and how many the first-contact floor and the speed cap bound.
    retunes: u64,
    floor_bound: u64,
    cap_bound: u64,
    /// Rebuilds of the neighbour list so far.
    rebuilds: u64,
}

/// Soft disks: the fixed step and the rebuilds of the neighbour list so far.
#[pyclass(name = "SoftDiagnostics", module = "granshear._core", frozen, get_all)]
pub struct PySoftDiagnostics {
    dt: f64,
    rebuilds: u64,
}

/// The event-driven method: the TC time, the collisions it made elastic and the events so far.
#[pyclass(name = "EventDiagnostics", module = "granshear._core", frozen, get_all)]
pub struct PyEventDiagnostics {
    tc: f64,
    tc_fired: u64,
    events: u64,
}

/// The Python object of an engine's diagnostics.
pub fn diagnostics(py: Python<'_>, d: Diagnostics) -> PyResult<Py<PyAny>> {
    Ok(match d {
        Diagnostics::Overlap {
            dt,
            dt_history,
            retunes,
            floor_bound,
            cap_bound,
            rebuilds,
        } => {
            let flat: Vec<f64> = dt_history.iter().flatten().copied().collect();
            let dt_history = flat.to_pyarray(py).reshape([dt_history.len(), 2])?.unbind();
            let d = PyOverlapDiagnostics {
                dt,
                dt_history,
                retunes,
                floor_bound,
                cap_bound,
                rebuilds,
            };
            Py::new(py, d)?.into_any()
        }
        Diagnostics::Soft { dt, rebuilds } => {
            Py::new(py, PySoftDiagnostics { dt, rebuilds })?.into_any()
        }
        Diagnostics::Event {
            tc,
            tc_fired,
            events,
        } => Py::new(
            py,
            PyEventDiagnostics {
                tc,
                tc_fired,
                events,
            },
        )?
        .into_any(),
    })
}

fn read_pairs(
    name: &'static str,
    a: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<Option<(Vec<f64>, Vec<f64>)>> {
    let Some(a) = a else { return Ok(None) };
    let a = a.as_array();
    if a.ncols() != 2 {
        return Err(ParameterError::new_err(format!(
            "{name} must have shape (n_disks, 2), got {:?}",
            a.shape()
        )));
    }
    Ok(Some((a.column(0).to_vec(), a.column(1).to_vec())))
}

/// A state given from Python as (n, 2) positions and velocities (and spins), or None for the
/// seed's.
pub fn read_state(
    positions: Option<PyReadonlyArray2<'_, f64>>,
    velocities: Option<PyReadonlyArray2<'_, f64>>,
    spins: Option<Vec<f64>>,
) -> PyResult<Option<DiskState>> {
    match (
        read_pairs("positions", positions)?,
        read_pairs("velocities", velocities)?,
    ) {
        (None, None) if spins.is_none() => Ok(None),
        (Some((x, y)), Some((u, v))) => {
            let mut s = DiskState::new(x, y, u, v);
            s.w = spins.unwrap_or_default();
            Ok(Some(s))
        }
        _ => Err(ParameterError::new_err(
            "positions: positions and velocities (and spins, if any) must be given together",
        )),
    }
}

/// An (n, 2) array of pairs (a_k, b_k).
pub fn pairs<'py>(py: Python<'py>, a: &[f64], b: &[f64]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = a.iter().zip(b).flat_map(|(a, b)| [*a, *b]).collect();
    flat.to_pyarray(py)
        .reshape([a.len(), 2])
        .expect("2n elements reshape to (n, 2)")
}

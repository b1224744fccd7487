//! `concentration_spectrum` and `concentration_field`: the spectrum of stacks of position
//! snapshots (SPEC.md section 6). The user-facing docs are in `granshear.spectrum`.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::error::Error;
use crate::observe::spectrum::{ConcentrationSpectrum, SpectrumConfig};
use crate::python::errors::to_pyerr;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(concentration_spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(concentration_field, m)?)?;
    Ok(())
}

/// Snapshots of disk positions, wrapped into [0, L), x and y in snapshot-major order.
struct Snapshots {
    n_snapshots: usize,
    n_disks: usize,
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Snapshots {
    /// Copy `positions` ((n_snapshots, n_disks, 2), or (n_disks, 2) when `stacked` allows a
    /// single snapshot too) out of numpy, checking shape and finiteness.
    fn read(
        positions: &PyReadonlyArrayDyn<'_, f64>,
        box_length: f64,
        stacked: bool,
    ) -> PyResult<Self> {
        let view = positions.as_array();
        let shape = view.shape();
        let (n_snapshots, n_disks) = match (shape, stacked) {
            ([n_snapshots, n_disks, 2], true) => (*n_snapshots, *n_disks),
            ([n_disks, 2], _) => (1, *n_disks),
            _ => {
                let expected = if stacked {
                    "(n_snapshots, n_disks, 2) or (n_disks, 2)"
                } else {
                    "(n_disks, 2)"
                };
                return Err(PyValueError::new_err(format!(
                    "positions must have shape {expected}, got {shape:?}"
                )));
            }
        };
        let count = view.len() / 2;
        let (mut x, mut y) = (Vec::with_capacity(count), Vec::with_capacity(count));
        for (index, &value) in view.iter().enumerate() {
            if !value.is_finite() {
                let disk = index / 2;
                return Err(PyValueError::new_err(format!(
                    "positions must be finite: disk {} of snapshot {} is at {value}",
                    disk % n_disks,
                    disk / n_disks,
                )));
            }
            // rem_euclid can round a tiny negative value up to L itself.
            let wrapped = value.rem_euclid(box_length);
            let wrapped = if wrapped < box_length { wrapped } else { 0.0 };
            if index % 2 == 0 {
                x.push(wrapped);
            } else {
                y.push(wrapped);
            }
        }
        Ok(Self {
            n_snapshots,
            n_disks,
            x,
            y,
        })
    }

    fn get(&self, snapshot: usize) -> (&[f64], &[f64]) {
        let range = snapshot * self.n_disks..(snapshot + 1) * self.n_disks;
        (&self.x[range.clone()], &self.y[range])
    }
}

/// Copy `diameters` ((n_disks,), 0 < d <= L) out of numpy; None: all 1 (empty).
fn read_diameters(
    diameters: Option<PyReadonlyArrayDyn<'_, f64>>,
    n_disks: usize,
    box_length: f64,
) -> PyResult<Vec<f64>> {
    let Some(diameters) = diameters else {
        return Ok(Vec::new());
    };
    let view = diameters.as_array();
    if view.shape() != [n_disks] {
        return Err(PyValueError::new_err(format!(
            "diameters must have shape (n_disks,) = ({n_disks},), got {:?}",
            view.shape()
        )));
    }
    if let Some(&bad) = view.iter().find(|&&d| !(d > 0.0 && d <= box_length)) {
        return Err(to_pyerr(Error::InvalidParameter {
            name: "diameters",
            value: bad,
            expected: format!("0 < diameters <= L = {box_length} (in d)"),
        }));
    }
    Ok(view.iter().copied().collect())
}

fn build(
    box_length: f64,
    grid: usize,
    filter_half_width: usize,
    ic: f64,
    exact: bool,
) -> PyResult<ConcentrationSpectrum> {
    let config = SpectrumConfig {
        grid,
        filter_half_width,
        ic,
        exact,
    };
    ConcentrationSpectrum::new(config, box_length).map_err(to_pyerr)
}

/// Sum over snapshots of F^2 ((N, N), FFT order, in d^2) and of sigma^2, and the snapshot count;
/// `diameters` ((n_disks,), the same in every snapshot; None: all 1).
#[pyfunction]
#[pyo3(signature = (positions, box_length, grid, filter_half_width = 5, ic = 1.0, exact = false, diameters = None))]
#[allow(clippy::too_many_arguments)]
fn concentration_spectrum<'py>(
    py: Python<'py>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    box_length: f64,
    grid: usize,
    filter_half_width: usize,
    ic: f64,
    exact: bool,
    diameters: Option<PyReadonlyArrayDyn<'py, f64>>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, f64, u64)> {
    let mut spectrum = build(box_length, grid, filter_half_width, ic, exact)?;
    let snapshots = Snapshots::read(&positions, box_length, true)?;
    let d = read_diameters(diameters, snapshots.n_disks, box_length)?;
    let power = py.detach(|| {
        for snapshot in 0..snapshots.n_snapshots {
            let (x, y) = snapshots.get(snapshot);
            spectrum.add_snapshot(x, y, &d);
        }
        spectrum.power_sum().to_vec()
    });
    let power = PyArray1::from_vec(py, power).reshape([grid, grid])?;
    Ok((power, spectrum.sigma2_sum(), spectrum.n_snapshots()))
}

/// The filtered concentration field nu ((N, N), row-major [iy, ix]) of one snapshot of disks of
/// diameters `diameters` ((n_disks,); None: all 1).
#[pyfunction]
#[pyo3(signature = (positions, box_length, grid, filter_half_width = 5, ic = 1.0, exact = false, diameters = None))]
#[allow(clippy::too_many_arguments)]
fn concentration_field<'py>(
    py: Python<'py>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    box_length: f64,
    grid: usize,
    filter_half_width: usize,
    ic: f64,
    exact: bool,
    diameters: Option<PyReadonlyArrayDyn<'py, f64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut spectrum = build(box_length, grid, filter_half_width, ic, exact)?;
    let snapshot = Snapshots::read(&positions, box_length, false)?;
    let d = read_diameters(diameters, snapshot.n_disks, box_length)?;
    let field = py.detach(|| {
        let (x, y) = snapshot.get(0);
        spectrum.field(x, y, &d).to_vec()
    });
    PyArray1::from_vec(py, field).reshape([grid, grid])
}

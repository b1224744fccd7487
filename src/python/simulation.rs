//! `_core.Simulation`: the stepwise overlap simulation. Extract while attached, detach for the
//! compute, check signals between chunks, hand out owned arrays.

use super::errors::to_pyerr;
use crate::collision::Smooth;
use crate::measure::BatchStats;
use crate::params::{OverlapRule, Params};
use crate::sim::{Checkpoint, Simulation};
use crate::spectrum::SpectrumConfig;
use crate::state::DiskState;
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, ToPyArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

/// Disk-steps per chunk between two checks for Ctrl-C (about 0.05 s).
const CHUNK_DISK_STEPS: u64 = 2_000_000;

#[pyclass(name = "Simulation", module = "granshear._core")]
pub struct PySimulation {
    inner: Simulation<Smooth>,
    pool: rayon::ThreadPool,
    threads: usize,
}

fn read_pairs(
    name: &'static str,
    a: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<Option<(Vec<f64>, Vec<f64>)>> {
    let Some(a) = a else { return Ok(None) };
    let a = a.as_array();
    if a.ncols() != 2 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (n_disks, 2), got {:?}",
            a.shape()
        )));
    }
    Ok(Some((a.column(0).to_vec(), a.column(1).to_vec())))
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (*, area_fraction, restitution, box_length, shear_rate = 1.0, seed = 0,
        tolerance = None, overlap_rule = "all", dt_floor = 0.1, initial_fluctuation = 0.1,
        threads = None, positions = None, velocities = None, offset = 0.0,
        spectrum_grid = None, filter_half_width = 5, ic = 1.0, exact_field = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        area_fraction: f64,
        restitution: f64,
        box_length: f64,
        shear_rate: f64,
        seed: u64,
        tolerance: Option<f64>,
        overlap_rule: &str,
        dt_floor: f64,
        initial_fluctuation: f64,
        threads: Option<usize>,
        positions: Option<PyReadonlyArray2<'_, f64>>,
        velocities: Option<PyReadonlyArray2<'_, f64>>,
        offset: f64,
        spectrum_grid: Option<usize>,
        filter_half_width: usize,
        ic: f64,
        exact_field: bool,
    ) -> PyResult<Self> {
        let overlap_rule = match overlap_rule {
            "all" => OverlapRule::All,
            "first" => OverlapRule::First,
            other => {
                return Err(PyValueError::new_err(format!(
                    "overlap_rule = {other:?} is not one of 'all', 'first'"
                )))
            }
        };
        let mut params = Params::new(area_fraction, restitution, box_length);
        params.shear_rate = shear_rate;
        params.seed = seed;
        params.tolerance = tolerance.unwrap_or(params.tolerance);
        params.overlap_rule = overlap_rule;
        params.dt_floor = dt_floor;
        params.initial_fluctuation = initial_fluctuation;
        let (pool, threads) = make_pool(threads)?;
        let inner = match (
            read_pairs("positions", positions)?,
            read_pairs("velocities", velocities)?,
        ) {
            (None, None) => Simulation::new(params),
            (Some((x, y)), Some((u, v))) => {
                let law = Smooth {
                    restitution: params.restitution,
                };
                Simulation::with_state(params, law, DiskState { x, y, u, v }, offset)
            }
            _ => {
                return Err(PyValueError::new_err(
                    "positions and velocities must be given together",
                ))
            }
        }
        .map_err(to_pyerr)?;
        let mut inner = inner;
        if let Some(grid) = spectrum_grid {
            let config = SpectrumConfig {
                grid,
                filter_half_width,
                ic,
                exact: exact_field,
            };
            inner.measure_spectrum(config).map_err(to_pyerr)?;
        }
        Ok(Self {
            inner,
            pool,
            threads,
        })
    }

    /// The spectrum's sums since the last call, as (power_sum (N, N) in FFT order, sigma2_sum,
    /// n_snapshots), or None when the spectrum is not measured.
    #[allow(clippy::type_complexity)]
    fn take_spectrum<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, f64, u64)>> {
        let Some(sums) = self.inner.take_spectrum() else {
            return Ok(None);
        };
        let n = (sums.power_sum.len() as f64).sqrt().round() as usize;
        let power = sums.power_sum.to_pyarray(py).reshape([n, n])?;
        Ok(Some((power, sums.sigma2_sum, sums.n_snapshots)))
    }

    /// The core state as bytes, to continue bit for bit with `from_checkpoint`.
    fn checkpoint_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.checkpoint().to_bytes())
    }

    /// A simulation continued from `checkpoint_bytes()`.
    #[staticmethod]
    #[pyo3(signature = (data, *, threads = None))]
    fn from_checkpoint(data: &[u8], threads: Option<usize>) -> PyResult<Self> {
        let cp = Checkpoint::from_bytes(data).map_err(to_pyerr)?;
        let law = Smooth {
            restitution: cp.params.restitution,
        };
        let inner = Simulation::from_checkpoint(cp, law).map_err(to_pyerr)?;
        let (pool, threads) = make_pool(threads)?;
        Ok(Self {
            inner,
            pool,
            threads,
        })
    }

    /// Step until the current batch holds `collisions` collisions (or `max_steps` steps);
    /// returns True when the target was reached. Ctrl-C is honoured between chunks.
    #[pyo3(signature = (collisions, max_steps = u64::MAX))]
    fn run_collisions(
        &mut self,
        py: Python<'_>,
        collisions: u64,
        max_steps: u64,
    ) -> PyResult<bool> {
        let chunk = (CHUNK_DISK_STEPS / self.inner.state.len() as u64).max(1);
        let mut left = max_steps;
        loop {
            let n = left.min(chunk);
            let (sim, pool) = (&mut self.inner, &self.pool);
            let reached = py
                .detach(|| pool.install(|| sim.run_collisions(collisions, n)))
                .map_err(to_pyerr)?;
            left -= n;
            if reached || left == 0 {
                return Ok(reached);
            }
            py.check_signals()?;
        }
    }

    /// Take `steps` steps.
    fn run_steps(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let chunk = (CHUNK_DISK_STEPS / self.inner.state.len() as u64).max(1);
        let mut left = steps;
        while left > 0 {
            let n = left.min(chunk);
            let (sim, pool) = (&mut self.inner, &self.pool);
            py.detach(|| pool.install(|| sim.run_steps(n)))
                .map_err(to_pyerr)?;
            left -= n;
            py.check_signals()?;
        }
        Ok(())
    }

    /// The raw sums of the batch since the last call (and a fresh batch), as a dict.
    fn take_batch<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        batch_dict(py, &self.inner.take_batch())
    }

    /// (n, 2) array of (time, dt) after each retune since the last call.
    fn take_dt_history<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let h = self.inner.take_dt_history();
        Ok(
            numpy::PyArray2::from_vec2(py, &h.iter().map(|r| r.to_vec()).collect::<Vec<_>>())
                .unwrap_or_else(|_| numpy::PyArray2::zeros(py, [0, 2], false)),
        )
    }

    /// Positions (n_disks, 2), a copy.
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = self.inner.wrapped_state();
        pairs(py, &s.x, &s.y)
    }

    /// Lab-frame velocities (n_disks, 2), a copy.
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = self.inner.wrapped_state();
        pairs(py, &s.u, &s.v)
    }

    fn peculiar_momentum(&self) -> (f64, f64) {
        let p = self.inner.peculiar_momentum();
        (p[0], p[1])
    }

    fn peculiar_energy(&self) -> f64 {
        self.inner.peculiar_energy()
    }

    #[getter]
    fn n_disks(&self) -> usize {
        self.inner.state.len()
    }
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }
    #[getter]
    fn collisions(&self) -> u64 {
        self.inner.total_collisions()
    }
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }
    #[getter]
    fn offset(&self) -> f64 {
        self.inner.cell.offset
    }
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }
    /// Rebuilds of the neighbour list so far.
    #[getter]
    fn rebuilds(&self) -> u64 {
        self.inner.rebuilds()
    }
    /// Retunes of dt so far, and how many the first-contact floor and the speed cap bound.
    #[getter]
    fn controller_counts(&self) -> (u64, u64, u64) {
        let c = self.inner.controller();
        (c.retunes, c.floor_bound, c.cap_bound)
    }
}

/// A rayon pool of `threads` workers (default: every core).
fn make_pool(threads: Option<usize>) -> PyResult<(rayon::ThreadPool, usize)> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 || threads > 1024 {
        return Err(PyValueError::new_err(format!(
            "threads = {threads} is out of range: 1 <= threads <= 1024"
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    Ok((pool, threads))
}

fn pairs<'py>(py: Python<'py>, a: &[f64], b: &[f64]) -> Bound<'py, PyArray2<f64>> {
    let mut flat = Vec::with_capacity(2 * a.len());
    for k in 0..a.len() {
        flat.push(a[k]);
        flat.push(b[k]);
    }
    let arr = flat
        .to_pyarray(py)
        .reshape([a.len(), 2])
        .expect("2n elements reshape to (n, 2)");
    arr
}

fn batch_dict<'py>(py: Python<'py>, b: &BatchStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let c = &b.collisions;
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
    d.set_item("dt_min", if b.steps > 0 { b.dt_min } else { f64::NAN })?;
    d.set_item("dt_max", b.dt_max)?;
    d.set_item("zero_offset_instants", b.zero_offset_instants)?;
    Ok(d)
}

/// Validate a scene without building it: (n_disks, real area fraction, tolerance used).
#[pyfunction]
#[pyo3(signature = (*, area_fraction, restitution, box_length, shear_rate = 1.0, tolerance = None, dt_floor = 0.1))]
fn check_scene(
    area_fraction: f64,
    restitution: f64,
    box_length: f64,
    shear_rate: f64,
    tolerance: Option<f64>,
    dt_floor: f64,
) -> PyResult<(usize, f64, f64)> {
    let mut p = Params::new(area_fraction, restitution, box_length);
    p.shear_rate = shear_rate;
    p.tolerance = tolerance.unwrap_or(p.tolerance);
    p.dt_floor = dt_floor;
    let p = p.validate().map_err(to_pyerr)?;
    Ok((p.n_disks(), p.real_area_fraction(), p.tolerance))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    m.add_function(wrap_pyfunction!(check_scene, m)?)
}

//! `_core.Simulation`: one class over every engine (`engine::build`). Extract while attached,
//! detach for the compute, check signals between chunks, hand out owned arrays.

use super::convert::{diagnostics, pairs, read_state, PyBatch};
use super::errors::{to_pyerr, ParameterError};
use super::scene::PyScene;
use crate::engine::{build, restore, Engine, Start, Stop, Stopped};
use crate::observe::spectrum::SpectrumConfig;
use crate::observe::ObserveSpec;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, ToPyArray};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// Disk-steps per chunk of the overlap method between two checks for Ctrl-C (about 0.05 s),
/// and events per chunk of the event-driven one (about 0.1 s).
const CHUNK_DISK_STEPS: u64 = 2_000_000;
const CHUNK_EVENTS: u64 = 250_000;

#[pyclass(name = "Simulation", module = "granshear._core")]
pub struct PySimulation {
    engine: Box<dyn Engine>,
    pool: rayon::ThreadPool,
    threads: usize,
}

#[pymethods]
impl PySimulation {
    /// The engine of `scene`, from the seed's initial state or a given one (positions,
    /// velocities and, for rough disks, spins) at sliding offset `offset`, measuring what the
    /// keywords ask for: the concentration spectrum (with a grid), the impact speeds, the strip
    /// sums of the profile.
    #[new]
    #[pyo3(signature = (scene, *, threads = None, positions = None, velocities = None,
        spins = None, offset = 0.0, spectrum_grid = None, filter_half_width = 5, ic = 1.0,
        exact_field = false, measure_impacts = false, profile_strips = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scene: &PyScene,
        threads: Option<usize>,
        positions: Option<PyReadonlyArray2<'_, f64>>,
        velocities: Option<PyReadonlyArray2<'_, f64>>,
        spins: Option<Vec<f64>>,
        offset: f64,
        spectrum_grid: Option<usize>,
        filter_half_width: usize,
        ic: f64,
        exact_field: bool,
        measure_impacts: bool,
        profile_strips: Option<usize>,
    ) -> PyResult<Self> {
        let start = Start {
            state: read_state(positions, velocities, spins)?,
            offset,
        };
        let observe = ObserveSpec {
            spectrum: spectrum_grid.map(|grid| SpectrumConfig {
                grid,
                filter_half_width,
                ic,
                exact: exact_field,
            }),
            impacts: measure_impacts,
            profile_strips,
        };
        let (pool, threads) = make_pool(threads)?;
        let engine = build(&scene.inner, start, &observe).map_err(to_pyerr)?;
        Ok(Self {
            engine,
            pool,
            threads,
        })
    }

    /// A simulation continued from `checkpoint_bytes()`.
    #[staticmethod]
    #[pyo3(signature = (data, *, threads = None))]
    fn from_checkpoint(data: &[u8], threads: Option<usize>) -> PyResult<Self> {
        let engine = restore(data).map_err(to_pyerr)?;
        let (pool, threads) = make_pool(threads)?;
        Ok(Self {
            engine,
            pool,
            threads,
        })
    }

    /// The core state as bytes, to continue bit for bit with `from_checkpoint`.
    fn checkpoint_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.engine.checkpoint())
    }

    /// Step until the current batch holds `collisions` collisions (or `max_steps` steps, or,
    /// with `stop_at_zero_offset`, a step that landed on D = 0); returns True when the target
    /// was reached. Ctrl-C is honoured between chunks. A scene in which nothing will ever
    /// happen again raises SimulationError.
    #[pyo3(signature = (collisions, max_steps = u64::MAX, stop_at_zero_offset = false))]
    fn run_collisions(
        &mut self,
        py: Python<'_>,
        collisions: u64,
        max_steps: u64,
        stop_at_zero_offset: bool,
    ) -> PyResult<bool> {
        match self.advance(py, collisions, max_steps, stop_at_zero_offset)? {
            Stopped::Collisions => Ok(true),
            Stopped::Idle => Err(to_pyerr(crate::Error::Stalled(
                "no collision will ever happen: nothing moves and nothing slides (give a shear \
                 rate or moving disks)"
                    .into(),
            ))),
            Stopped::Steps | Stopped::ZeroOffset => Ok(false),
        }
    }

    /// Take `steps` steps (events), fewer if nothing will ever happen again.
    fn run_steps(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        self.advance(py, u64::MAX, steps, false).map(|_| ())
    }

    /// The sums of the batch since the last call (and a fresh batch).
    fn take_batch(&mut self) -> PyBatch {
        PyBatch(self.engine.take_batch())
    }

    /// The strategy's own diagnostics: `OverlapDiagnostics` (its dt history since the last
    /// call), `SoftDiagnostics` or `EventDiagnostics`.
    fn diagnostics(&mut self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        diagnostics(py, self.engine.diagnostics())
    }

    /// The spectrum's sums since the last call, as (power_sum (N, N) in FFT order, sigma2_sum,
    /// n_snapshots), or None when the spectrum is not measured.
    #[allow(clippy::type_complexity)]
    fn take_spectrum<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, f64, u64)>> {
        let Some(sums) = self.engine.take_spectrum() else {
            return Ok(None);
        };
        let n = (sums.power_sum.len() as f64).sqrt().round() as usize;
        let power = sums.power_sum.to_pyarray(py).reshape([n, n])?;
        Ok(Some((power, sums.sigma2_sum, sums.n_snapshots)))
    }

    /// The impact-speed histogram since the last call as (lo, bins per decade, under, counts,
    /// over), or None when impacts are not measured.
    #[allow(clippy::type_complexity)]
    fn take_impacts<'py>(
        &mut self,
        py: Python<'py>,
    ) -> Option<(f64, u32, u64, Bound<'py, PyArray1<u64>>, u64)> {
        let h = self.engine.take_impacts()?;
        Some((h.lo, h.per_decade, h.under, h.counts.to_pyarray(py), h.over))
    }

    /// The strip sums since the last call, (strips, 6) [count, C_x, C_y, C_xC_x, C_xC_y,
    /// C_yC_y] integrated over time (mass-weighted), or None when the profile is not measured.
    fn take_profile<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let Some(p) = self.engine.take_profile() else {
            return Ok(None);
        };
        let flat: Vec<f64> = p.sums.iter().flatten().copied().collect();
        Ok(Some(flat.to_pyarray(py).reshape([p.strips, 6])?))
    }

    /// Positions (n_disks, 2), a copy.
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = self.engine.state();
        pairs(py, &s.x, &s.y)
    }

    /// Lab-frame velocities (n_disks, 2), a copy.
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = self.engine.state();
        pairs(py, &s.u, &s.v)
    }

    /// Diameters (n_disks,), a copy (empty for equal disks of diameter 1).
    fn diameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.engine.state().d.to_pyarray(py)
    }

    /// Angular velocities (n_disks,), a copy (empty unless the disks are rough).
    fn spins<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.engine.state().w.to_pyarray(py)
    }

    /// Total peculiar momentum sum_i m_i C_i (conserved by flight, wraps and collisions).
    fn peculiar_momentum(&self) -> (f64, f64) {
        let [px, py] = self.engine.peculiar_momentum();
        (px, py)
    }

    /// Kinetic energy of the peculiar motion, sum_i m_i |C_i|^2 / 2.
    fn peculiar_energy(&self) -> f64 {
        self.engine.peculiar_energy()
    }

    /// "overlap", "soft" or "event".
    #[getter]
    fn strategy(&self) -> &'static str {
        self.engine.strategy()
    }
    #[getter]
    fn n_disks(&self) -> usize {
        self.engine.n_disks()
    }
    #[getter]
    fn time(&self) -> f64 {
        self.engine.time()
    }
    /// Steps (events, for the event-driven strategy) so far.
    #[getter]
    fn steps(&self) -> u64 {
        self.engine.steps()
    }
    #[getter]
    fn collisions(&self) -> u64 {
        self.engine.collisions()
    }
    #[getter]
    fn offset(&self) -> f64 {
        self.engine.offset()
    }
    /// The threads a step runs on: the pool's, except for the event-driven strategy
    /// (sequential) and below `parallel_min_disks` disks (every pass on one).
    #[getter]
    fn threads(&self) -> usize {
        if self.engine.strategy() == "event" || self.n_disks() < crate::parallel_threshold() {
            1
        } else {
            self.threads
        }
    }
}

impl PySimulation {
    /// Advance to the stop in chunks, detached from Python, checking for Ctrl-C between them.
    fn advance(
        &mut self,
        py: Python<'_>,
        collisions: u64,
        max_steps: u64,
        at_zero_offset: bool,
    ) -> PyResult<Stopped> {
        let chunk = if self.engine.strategy() == "event" {
            CHUNK_EVENTS
        } else {
            (CHUNK_DISK_STEPS / self.engine.n_disks() as u64).max(1)
        };
        let mut left = max_steps;
        loop {
            let stop = Stop {
                collisions,
                max_steps: left.min(chunk),
                at_zero_offset,
            };
            let (engine, pool) = (&mut self.engine, &self.pool);
            let stopped = py
                .detach(|| pool.install(|| engine.advance(stop)))
                .map_err(to_pyerr)?;
            left -= stop.max_steps;
            if stopped != Stopped::Steps || left == 0 {
                return Ok(stopped);
            }
            py.check_signals()?;
        }
    }
}

/// The thread count asked for (default: every core), checked.
fn thread_count(threads: Option<usize>) -> PyResult<usize> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 || threads > 1024 {
        return Err(ParameterError::new_err(format!(
            "threads = {threads} is out of range: 1 <= threads <= 1024"
        )));
    }
    Ok(threads)
}

/// A rayon pool of `threads` workers (default: every core).
fn make_pool(threads: Option<usize>) -> PyResult<(rayon::ThreadPool, usize)> {
    let threads = thread_count(threads)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ParameterError::new_err(format!("threads: {e}")))?;
    Ok((pool, threads))
}

/// Set the number of disks from which on the passes of a step run in parallel (0: always;
/// results do not depend on it); returns the previous value.
#[pyfunction]
fn set_parallel_min_disks(n: usize) -> usize {
    crate::set_parallel_min_disks(n)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    m.add_class::<PyScene>()?;
    m.add_class::<PyBatch>()?;
    m.add_class::<super::convert::PyOverlapDiagnostics>()?;
    m.add_class::<super::convert::PySoftDiagnostics>()?;
    m.add_class::<super::convert::PyEventDiagnostics>()?;
    m.add_function(wrap_pyfunction!(set_parallel_min_disks, m)?)
}

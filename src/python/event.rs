//! `_core.EventSimulation`: the event-driven method behind the face of `_core.Simulation`: the
//! same keywords where they apply (plus `tc`), the same methods, the same batch dict (plus
//! "tc_fired"). It runs on one thread; `threads` is accepted and reported only.

use super::errors::to_pyerr;
use super::simulation::{batch_dict, pairs, read_state, spectrum_config, thread_count};
use crate::engine::event::EventSimulation;
use crate::params::Params;
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, ToPyArray};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Events per chunk between two checks for Ctrl-C (about 0.1 s).
const CHUNK_EVENTS: u64 = 250_000;

#[pyclass(name = "EventSimulation", module = "granshear._core")]
pub struct PyEventSimulation {
    inner: EventSimulation,
    threads: usize,
}

#[pymethods]
impl PyEventSimulation {
    /// `tc` is the time of the TC rule against inelastic collapse (None: 1e-6 / shear_rate);
    /// 0 turns it off. `offset` applies to given positions, and the spectrum keywords are
    /// those of `Simulation`.
    #[new]
    #[pyo3(signature = (*, area_fraction, restitution, box_length, shear_rate = 1.0, seed = 0,
        initial_fluctuation = 0.1, tc = None, threads = None, positions = None,
        velocities = None, offset = 0.0, spectrum_grid = None, filter_half_width = 5, ic = 1.0,
        exact_field = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        area_fraction: f64,
        restitution: f64,
        box_length: f64,
        shear_rate: f64,
        seed: u64,
        initial_fluctuation: f64,
        tc: Option<f64>,
        threads: Option<usize>,
        positions: Option<PyReadonlyArray2<'_, f64>>,
        velocities: Option<PyReadonlyArray2<'_, f64>>,
        offset: f64,
        spectrum_grid: Option<usize>,
        filter_half_width: usize,
        ic: f64,
        exact_field: bool,
    ) -> PyResult<Self> {
        let mut params = Params::new(area_fraction, restitution, box_length);
        params.shear_rate = shear_rate;
        params.seed = seed;
        params.initial_fluctuation = initial_fluctuation;
        let threads = thread_count(threads)?;
        let mut inner = match read_state(positions, velocities)? {
            None => EventSimulation::new(params, tc),
            Some(state) => EventSimulation::with_state(params, tc, state, offset),
        }
        .map_err(to_pyerr)?;
        if let Some(config) = spectrum_config(spectrum_grid, filter_half_width, ic, exact_field) {
            inner.measure_spectrum(config).map_err(to_pyerr)?;
        }
        Ok(Self { inner, threads })
    }

    /// Execute events until the current batch holds `collisions` collisions (or `max_steps`
    /// events); returns True when the target was reached. Ctrl-C is honoured between chunks.
    #[pyo3(signature = (collisions, max_steps = u64::MAX))]
    fn run_collisions(
        &mut self,
        py: Python<'_>,
        collisions: u64,
        max_steps: u64,
    ) -> PyResult<bool> {
        let mut left = max_steps;
        loop {
            let n = left.min(CHUNK_EVENTS);
            let sim = &mut self.inner;
            let before = sim.steps();
            let reached = py
                .detach(|| sim.run_collisions(collisions, n))
                .map_err(to_pyerr)?;
            left -= n;
            // A chunk cut short without reaching the target: no event will ever come.
            if reached || left == 0 || self.inner.steps() - before < n {
                return Ok(reached);
            }
            py.check_signals()?;
        }
    }

    /// Execute `steps` events (fewer if no event can ever happen).
    fn run_steps(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let mut left = steps;
        while left > 0 {
            let n = left.min(CHUNK_EVENTS);
            let sim = &mut self.inner;
            let before = sim.steps();
            py.detach(|| sim.run_steps(n)).map_err(to_pyerr)?;
            left -= n;
            if self.inner.steps() - before < n {
                return Ok(());
            }
            py.check_signals()?;
        }
        Ok(())
    }

    /// The raw sums of the batch since the last call (and a fresh batch), as a dict: the keys
    /// of `Simulation.take_batch` ("steps" counts events) and "tc_fired", the collisions the TC
    /// rule made elastic.
    fn take_batch<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = self.inner.take_batch();
        let d = batch_dict(py, &b.stats)?;
        d.set_item("tc_fired", b.tc_fired)?;
        Ok(d)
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

    /// Always empty, shape (0, 2): there is no time step to retune.
    fn take_dt_history<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        PyArray2::zeros(py, [0, 2], false)
    }

    /// Positions (n_disks, 2) at the present time, a copy.
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = self.inner.synchronised();
        pairs(py, &s.x, &s.y)
    }

    /// Lab-frame velocities (n_disks, 2) at the present time, a copy.
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = self.inner.synchronised();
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
        self.inner.n_disks()
    }
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    /// Events executed so far.
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }
    #[getter]
    fn collisions(&self) -> u64 {
        self.inner.total_collisions()
    }
    /// Mean time between events so far (NaN before the first).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.mean_event_interval()
    }
    #[getter]
    fn offset(&self) -> f64 {
        self.inner.offset()
    }
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }
    /// The TC time in use.
    #[getter]
    fn tc(&self) -> f64 {
        self.inner.tc()
    }
    /// Always (0, 0, 0): there is no step controller.
    #[getter]
    fn controller_counts(&self) -> (u64, u64, u64) {
        (0, 0, 0)
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEventSimulation>()
}

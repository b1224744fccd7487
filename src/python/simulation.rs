//! `_core.Simulation`: the stepwise simulation (overlap method or soft disks). Extract while
//! attached, detach for the compute, check signals between chunks, hand out owned arrays.

use super::errors::to_pyerr;
use crate::engine::overlap::{Checkpoint, Simulation};
use crate::observe::spectrum::SpectrumConfig;
use crate::params::{OverlapRule, Params, Sizes};
use crate::physics::laws::{Rough, Smooth, SpringDashpot};
use crate::physics::sums::BatchStats;
use crate::state::DiskState;
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, ToPyArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

/// Disk-steps per chunk between two checks for Ctrl-C (about 0.05 s).
const CHUNK_DISK_STEPS: u64 = 2_000_000;

/// One simulation per contact law; each is its own compiled instantiation of the stepper.
enum Engine {
    Smooth(Simulation<Smooth>),
    Rough(Simulation<Rough>),
    Soft(Simulation<SpringDashpot>),
}

/// Run `$body` with `$s` bound to the engine's simulation, whatever its law.
macro_rules! on {
    ($engine:expr, $s:ident => $body:expr) => {
        match $engine {
            Engine::Smooth($s) => $body,
            Engine::Rough($s) => $body,
            Engine::Soft($s) => $body,
        }
    };
}

/// Checkpoint tags of the laws.
const TAG_SMOOTH: u8 = 0;
const TAG_SOFT: u8 = 1;
const TAG_ROUGH: u8 = 2;

#[pyclass(name = "Simulation", module = "granshear._core")]
pub struct PySimulation {
    inner: Engine,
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

/// A state given from Python as (n, 2) positions and velocities, or None for the seed's.
pub(crate) fn read_state(
    positions: Option<PyReadonlyArray2<'_, f64>>,
    velocities: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<Option<DiskState>> {
    match (
        read_pairs("positions", positions)?,
        read_pairs("velocities", velocities)?,
    ) {
        (None, None) => Ok(None),
        (Some((x, y)), Some((u, v))) => Ok(Some(DiskState::new(x, y, u, v))),
        _ => Err(PyValueError::new_err(
            "positions and velocities must be given together",
        )),
    }
}

/// The spectrum a constructor's keywords ask for (none without a grid).
pub(crate) fn spectrum_config(
    grid: Option<usize>,
    filter_half_width: usize,
    ic: f64,
    exact: bool,
) -> Option<SpectrumConfig> {
    grid.map(|grid| SpectrumConfig {
        grid,
        filter_half_width,
        ic,
        exact,
    })
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (*, area_fraction, restitution, box_length, shear_rate = 1.0, seed = 0,
        tolerance = None, overlap_rule = "all", dt_floor = 0.1, initial_fluctuation = 0.1,
        threads = None, positions = None, velocities = None, offset = 0.0,
        spectrum_grid = None, filter_half_width = 5, ic = 1.0, exact_field = false,
        strategy = "overlap", contact_time = None, steps_per_contact = 50.0,
        friction = None, tangential_restitution = None, spins = None, measure_impacts = false,
        size_ratio = None, large_fraction = 0.5, size_max = None, profile_strips = None))]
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
        strategy: &str,
        contact_time: Option<f64>,
        steps_per_contact: f64,
        friction: Option<f64>,
        tangential_restitution: Option<f64>,
        spins: Option<Vec<f64>>,
        measure_impacts: bool,
        size_ratio: Option<f64>,
        large_fraction: f64,
        size_max: Option<f64>,
        profile_strips: Option<usize>,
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
        params.sizes = sizes(size_ratio, large_fraction, size_max);
        let (pool, threads) = make_pool(threads)?;
        let state = read_state(positions, velocities)?.map(|mut s| {
            s.d = params.sizes.diameters(s.len());
            s
        });
        let e = params.restitution;
        let rough = match (friction, tangential_restitution) {
            (None, None) => None,
            (Some(mu), Some(beta0)) => Some(Rough::new(e, mu, beta0).map_err(to_pyerr)?),
            _ => {
                return Err(PyValueError::new_err(
                    "rough disks need both friction (mu) and tangential_restitution (beta0)",
                ))
            }
        };
        let mut inner = match (strategy, contact_time) {
            ("overlap", _) if rough.is_some() => {
                let law = rough.expect("checked above");
                Engine::Rough(
                    match state {
                        None => {
                            Simulation::new_rough(params, law.friction, law.tangential_restitution)
                        }
                        Some(mut s) => {
                            s.w = spins.unwrap_or_else(|| vec![-0.5 * params.shear_rate; s.len()]);
                            Simulation::with_state(params, law, s, offset)
                        }
                    }
                    .map_err(to_pyerr)?,
                )
            }
            ("overlap", _) => Engine::Smooth(
                match state {
                    None => Simulation::new(params),
                    Some(s) => Simulation::with_state(params, Smooth { restitution: e }, s, offset),
                }
                .map_err(to_pyerr)?,
            ),
            ("soft", Some(tc)) => Engine::Soft(
                Simulation::soft_with_state(params, tc, steps_per_contact, state, offset)
                    .map_err(to_pyerr)?,
            ),
            ("soft", None) => {
                return Err(PyValueError::new_err(
                    "strategy 'soft' needs a contact_time",
                ))
            }
            (other, _) => {
                return Err(PyValueError::new_err(format!(
                    "strategy = {other:?} is not one of 'overlap', 'soft'"
                )))
            }
        };
        if let Some(config) = spectrum_config(spectrum_grid, filter_half_width, ic, exact_field) {
            on!(&mut inner, s => s.measure_spectrum(config)).map_err(to_pyerr)?;
        }
        if measure_impacts {
            on!(&mut inner, s => s.measure_impacts());
        }
        if let Some(strips) = profile_strips {
            on!(&mut inner, s => s.measure_profile(strips)).map_err(to_pyerr)?;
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
        let Some(sums) = on!(&mut self.inner, s => s.take_spectrum()) else {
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
    ) -> Option<(f64, u32, u64, Bound<'py, numpy::PyArray1<u64>>, u64)> {
        let h = on!(&mut self.inner, s => s.take_impacts())?;
        Some((h.lo, h.per_decade, h.under, h.counts.to_pyarray(py), h.over))
    }

    /// The strip sums since the last call, (strips, 6) [count, C_x, C_y, C_xC_x, C_xC_y,
    /// C_yC_y] integrated over time (mass-weighted), or None when the profile is not measured.
    fn take_profile<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        let Some(p) = on!(&mut self.inner, s => s.take_profile()) else {
            return Ok(None);
        };
        let flat: Vec<f64> = p.sums.iter().flatten().copied().collect();
        Ok(Some(flat.to_pyarray(py).reshape([p.strips, 6])?))
    }

    /// The core state as bytes, to continue bit for bit with `from_checkpoint`.
    fn checkpoint_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        let bytes = match &self.inner {
            Engine::Smooth(s) => s.checkpoint().to_bytes(TAG_SMOOTH),
            Engine::Rough(s) => s.checkpoint().to_bytes(TAG_ROUGH),
            Engine::Soft(s) => s.checkpoint().to_bytes(TAG_SOFT),
        };
        PyBytes::new(py, &bytes)
    }

    /// A simulation continued from `checkpoint_bytes()`.
    #[staticmethod]
    #[pyo3(signature = (data, *, threads = None))]
    fn from_checkpoint(data: &[u8], threads: Option<usize>) -> PyResult<Self> {
        let inner = match Checkpoint::<Smooth>::tag(data).map_err(to_pyerr)? {
            TAG_SMOOTH => Engine::Smooth(
                Checkpoint::from_bytes(data)
                    .and_then(Simulation::from_checkpoint)
                    .map_err(to_pyerr)?,
            ),
            TAG_ROUGH => Engine::Rough(
                Checkpoint::from_bytes(data)
                    .and_then(Simulation::from_checkpoint)
                    .map_err(to_pyerr)?,
            ),
            TAG_SOFT => Engine::Soft(
                Checkpoint::from_bytes(data)
                    .and_then(Simulation::from_checkpoint)
                    .map_err(to_pyerr)?,
            ),
            tag => {
                return Err(to_pyerr(crate::Error::Checkpoint(format!(
                    "unknown law tag {tag}"
                ))))
            }
        };
        let (pool, threads) = make_pool(threads)?;
        Ok(Self {
            inner,
            pool,
            threads,
        })
    }

    /// Step until the current batch holds `collisions` collisions (or `max_steps` steps, or,
    /// with `stop_at_zero_offset`, a step that landed on D = 0); returns True when the target
    /// was reached. Ctrl-C is honoured between chunks.
    #[pyo3(signature = (collisions, max_steps = u64::MAX, stop_at_zero_offset = false))]
    fn run_collisions(
        &mut self,
        py: Python<'_>,
        collisions: u64,
        max_steps: u64,
        stop_at_zero_offset: bool,
    ) -> PyResult<bool> {
        let chunk = (CHUNK_DISK_STEPS / self.n_disks() as u64).max(1);
        let mut left = max_steps;
        loop {
            let n = left.min(chunk);
            let (engine, pool) = (&mut self.inner, &self.pool);
            let (reached, landed) = py
                .detach(|| {
                    pool.install(|| {
                        on!(engine, s => s
                            .run_collisions_until(collisions, n, stop_at_zero_offset)
                            .map(|r| (r, stop_at_zero_offset && s.cell.offset == 0.0)))
                    })
                })
                .map_err(to_pyerr)?;
            left -= n;
            if reached || landed || left == 0 {
                return Ok(reached);
            }
            py.check_signals()?;
        }
    }

    /// Take `steps` steps.
    fn run_steps(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let chunk = (CHUNK_DISK_STEPS / self.n_disks() as u64).max(1);
        let mut left = steps;
        while left > 0 {
            let n = left.min(chunk);
            let (engine, pool) = (&mut self.inner, &self.pool);
            py.detach(|| pool.install(|| on!(engine, s => s.run_steps(n))))
                .map_err(to_pyerr)?;
            left -= n;
            py.check_signals()?;
        }
        Ok(())
    }

    /// The raw sums of the batch since the last call (and a fresh batch), as a dict.
    fn take_batch<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        batch_dict(py, &on!(&mut self.inner, s => s.take_batch()))
    }

    /// (n, 2) array of (time, dt) after each retune since the last call.
    fn take_dt_history<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let h = on!(&mut self.inner, s => s.take_dt_history());
        Ok(
            numpy::PyArray2::from_vec2(py, &h.iter().map(|r| r.to_vec()).collect::<Vec<_>>())
                .unwrap_or_else(|_| numpy::PyArray2::zeros(py, [0, 2], false)),
        )
    }

    /// Positions (n_disks, 2), a copy.
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = on!(&self.inner, s => s.wrapped_state());
        pairs(py, &s.x, &s.y)
    }

    /// Lab-frame velocities (n_disks, 2), a copy.
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = on!(&self.inner, s => s.wrapped_state());
        pairs(py, &s.u, &s.v)
    }

    fn peculiar_momentum(&self) -> (f64, f64) {
        let p = on!(&self.inner, s => s.peculiar_momentum());
        (p[0], p[1])
    }

    /// Diameters (n_disks,), a copy (empty for equal disks of diameter 1).
    fn diameters<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        on!(&self.inner, s => s.wrapped_state()).d.to_pyarray(py)
    }

    /// Angular velocities (n_disks,), a copy (empty unless the disks are rough).
    fn spins<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        on!(&self.inner, s => s.wrapped_state()).w.to_pyarray(py)
    }

    fn peculiar_energy(&self) -> f64 {
        on!(&self.inner, s => s.peculiar_energy())
    }

    #[getter]
    fn n_disks(&self) -> usize {
        on!(&self.inner, s => s.state.len())
    }
    #[getter]
    fn time(&self) -> f64 {
        on!(&self.inner, s => s.time())
    }
    #[getter]
    fn steps(&self) -> u64 {
        on!(&self.inner, s => s.steps())
    }
    #[getter]
    fn collisions(&self) -> u64 {
        on!(&self.inner, s => s.total_collisions())
    }
    #[getter]
    fn dt(&self) -> f64 {
        on!(&self.inner, s => s.dt())
    }
    #[getter]
    fn offset(&self) -> f64 {
        on!(&self.inner, s => s.cell.offset)
    }
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }
    /// Rebuilds of the neighbour list so far.
    #[getter]
    fn rebuilds(&self) -> u64 {
        on!(&self.inner, s => s.rebuilds())
    }
    /// Retunes of dt so far, and how many the first-contact floor and the speed cap bound.
    #[getter]
    fn controller_counts(&self) -> (u64, u64, u64) {
        let c = on!(&self.inner, s => s.controller());
        (c.retunes, c.floor_bound, c.cap_bound)
    }
}

/// Equal disks, two sizes when a size ratio is given, or an even spread up to `size_max`.
fn sizes(size_ratio: Option<f64>, large_fraction: f64, size_max: Option<f64>) -> Sizes {
    match (size_ratio, size_max) {
        (Some(ratio), _) => Sizes::Bidisperse {
            ratio,
            fraction: large_fraction,
        },
        (None, Some(max)) => Sizes::Uniform { max },
        (None, None) => Sizes::Mono,
    }
}

/// The thread count asked for (default: every core), checked.
pub(crate) fn thread_count(threads: Option<usize>) -> PyResult<usize> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 || threads > 1024 {
        return Err(PyValueError::new_err(format!(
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
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    Ok((pool, threads))
}

pub(crate) fn pairs<'py>(py: Python<'py>, a: &[f64], b: &[f64]) -> Bound<'py, PyArray2<f64>> {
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

pub(crate) fn batch_dict<'py>(py: Python<'py>, b: &BatchStats) -> PyResult<Bound<'py, PyDict>> {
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
    d.set_item("spin", b.spin.to_vec())?;
    Ok(d)
}

/// Validate a scene without building it: (n_disks, real area fraction, tolerance used).
#[pyfunction]
#[pyo3(signature = (*, area_fraction, restitution, box_length, shear_rate = 1.0,
    tolerance = None, dt_floor = 0.1, strategy = "overlap", contact_time = None,
    steps_per_contact = 50.0, friction = None, tangential_restitution = None,
    size_ratio = None, large_fraction = 0.5, size_max = None))]
#[allow(clippy::too_many_arguments)]
fn check_scene(
    area_fraction: f64,
    restitution: f64,
    box_length: f64,
    shear_rate: f64,
    tolerance: Option<f64>,
    dt_floor: f64,
    strategy: &str,
    contact_time: Option<f64>,
    steps_per_contact: f64,
    friction: Option<f64>,
    tangential_restitution: Option<f64>,
    size_ratio: Option<f64>,
    large_fraction: f64,
    size_max: Option<f64>,
) -> PyResult<(usize, f64, f64)> {
    let mut p = Params::new(area_fraction, restitution, box_length);
    p.sizes = sizes(size_ratio, large_fraction, size_max);
    p.shear_rate = shear_rate;
    p.tolerance = tolerance.unwrap_or(p.tolerance);
    p.dt_floor = dt_floor;
    let p = p.validate().map_err(to_pyerr)?;
    if strategy == "soft" {
        crate::physics::laws::SpringDashpot::check(restitution, contact_time, steps_per_contact)
            .map_err(to_pyerr)?;
    }
    if let (Some(mu), Some(beta0)) = (friction, tangential_restitution) {
        Rough::new(restitution, mu, beta0).map_err(to_pyerr)?;
    }
    Ok((p.n_disks(), p.real_area_fraction(), p.tolerance))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    m.add_function(wrap_pyfunction!(check_scene, m)?)
}

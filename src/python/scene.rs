//! `_core.Scene`: the core's one scene specification, built from Python's keywords and
//! validated on creation (`Scene::validate`); this file only converts.

use super::errors::{to_pyerr, ParameterError};
use crate::error::Error;
use crate::params::{
    Correction, OverlapRule, Params, Sizes, DEFAULT_DT_FLOOR, DEFAULT_FLUCTUATION,
};
use crate::physics::laws::SpringDashpot;
use crate::scene::{Law, Scene, Strategy};
use pyo3::prelude::*;

#[pyclass(name = "Scene", module = "granshear._core", frozen)]
#[derive(Clone)]
pub struct PyScene {
    pub(crate) inner: Scene,
}

/// The overlap rule unless given (`OverlapRule::All`, by its Python name).
pub(super) const DEFAULT_OVERLAP_RULE: &str = "all";

/// `what = value` is not one of `allowed`.
fn not_one_of(what: &str, value: &str, allowed: &str) -> PyErr {
    ParameterError::new_err(format!("{what} = {value:?} is not one of {allowed}"))
}

/// Each knob given (name, its strategy, set to other than its default) for a strategy that
/// does not read it is refused, rather than ignored: a user who tightened the tolerance of an
/// event-driven run would otherwise believe it more accurate. A knob at its default counts as
/// not given (the tolerance's is the classic one for nu): a scene changed to another strategy
/// (`dataclasses.replace`) carries the defaults its first strategy resolved. (`correction` is
/// checked with the other combinations, in `Scene::validate`; an unknown strategy below.)
fn refuse_other_strategies_knobs(
    strategy: &str,
    given: &[(&'static str, &str, bool)],
) -> PyResult<()> {
    let own = match strategy {
        "overlap" => "its accuracy knob is tolerance",
        "soft" => "its accuracy knob is contact_time",
        "event" => "it is exact, with the TC time tc against inelastic collapse",
        _ => return Ok(()),
    };
    match given
        .iter()
        .find(|&&(_, owner, set)| set && owner != strategy)
    {
        Some(&(name, owner, _)) => Err(to_pyerr(Error::Unsupported {
            name,
            reason: format!(
                "a knob of strategy '{owner}' only; strategy '{strategy}' does not read it \
                 ({own}): leave {name} out (`scene.with_strategy('{strategy}')` resets the \
                 other strategies' knobs)"
            ),
        })),
        None => Ok(()),
    }
}

#[pymethods]
impl PyScene {
    #[new]
    #[pyo3(signature = (*, nu, e, L, gamma = 1.0, seed = 0, initial_fluctuation = None,
        strategy = "overlap", tolerance = None, overlap_rule = DEFAULT_OVERLAP_RULE,
        dt_floor = DEFAULT_DT_FLOOR, correction = None, v0 = None, contact_time = None,
        steps_per_contact = SpringDashpot::DEFAULT_STEPS_PER_CONTACT, tc = None, mu = None,
        beta0 = None, size_ratio = None, large_fraction = 0.5, size_max = None))]
    #[allow(clippy::too_many_arguments, non_snake_case)]
    fn new(
        nu: f64,
        e: f64,
        L: f64,
        gamma: f64,
        seed: u64,
        initial_fluctuation: Option<f64>,
        strategy: &str,
        tolerance: Option<f64>,
        overlap_rule: &str,
        dt_floor: f64,
        correction: Option<&str>,
        v0: Option<f64>,
        contact_time: Option<f64>,
        steps_per_contact: f64,
        tc: Option<f64>,
        mu: Option<f64>,
        beta0: Option<f64>,
        size_ratio: Option<f64>,
        large_fraction: f64,
        size_max: Option<f64>,
    ) -> PyResult<Self> {
        let defaults = Params::new(nu, e, L);
        refuse_other_strategies_knobs(
            strategy,
            &[
                (
                    "tolerance",
                    "overlap",
                    tolerance.is_some_and(|t| t != defaults.tolerance),
                ),
                (
                    "overlap_rule",
                    "overlap",
                    overlap_rule != DEFAULT_OVERLAP_RULE,
                ),
                ("dt_floor", "overlap", dt_floor != DEFAULT_DT_FLOOR),
                ("contact_time", "soft", contact_time.is_some()),
                (
                    "steps_per_contact",
                    "soft",
                    steps_per_contact != SpringDashpot::DEFAULT_STEPS_PER_CONTACT,
                ),
                ("tc", "event", tc.is_some()),
            ],
        )?;
        let mut p = defaults;
        p.shear_rate = gamma;
        p.seed = seed;
        p.initial_fluctuation = initial_fluctuation.unwrap_or(DEFAULT_FLUCTUATION * gamma);
        p.tolerance = tolerance.unwrap_or(p.tolerance);
        p.overlap_rule = match overlap_rule {
            "all" => OverlapRule::All,
            "first" => OverlapRule::First,
            other => return Err(not_one_of("overlap_rule", other, "'all', 'first'")),
        };
        p.dt_floor = dt_floor;
        p.elastic_below = v0.unwrap_or(0.0);
        p.correction = match correction {
            None => Correction::Classic,
            Some("contact_time") => Correction::ContactTime,
            Some(other) => return Err(not_one_of("correction", other, "None, 'contact_time'")),
        };
        p.sizes = match (size_ratio, size_max) {
            (Some(_), Some(_)) => {
                return Err(ParameterError::new_err(
                    "diameters: give two sizes (size_ratio) or an even spread (size_max), \
                     not both",
                ))
            }
            (Some(ratio), None) => Sizes::Bidisperse {
                ratio,
                fraction: large_fraction,
            },
            (None, Some(max)) => Sizes::Uniform { max },
            (None, None) => Sizes::Mono,
        };
        let law = match (mu, beta0) {
            (None, None) => Law::Smooth,
            (Some(friction), Some(tangential_restitution)) => Law::Rough {
                friction,
                tangential_restitution,
            },
            _ => {
                return Err(ParameterError::new_err(
                    "contact: rough disks need both mu (friction) and beta0 (tangential \
                     restitution)",
                ))
            }
        };
        let strategy = match (strategy, contact_time) {
            ("overlap", _) => Strategy::Overlap,
            ("soft", Some(contact_time)) => Strategy::Soft {
                contact_time,
                steps_per_contact,
            },
            ("soft", None) => {
                return Err(ParameterError::new_err(
                    "contact_time: strategy 'soft' needs a contact time (1e-12 to 1e3 / gamma)",
                ))
            }
            ("event", _) => Strategy::Event { tc },
            (other, _) => return Err(not_one_of("strategy", other, "'overlap', 'soft', 'event'")),
        };
        let inner = Scene {
            params: p,
            law,
            strategy,
        }
        .validate()
        .map_err(to_pyerr)?;
        Ok(Self { inner })
    }

    /// J, the number of disks.
    #[getter]
    fn n_disks(&self) -> usize {
        self.inner.params.n_disks()
    }
    /// The area fraction the disks really fill.
    #[getter]
    fn real_nu(&self) -> f64 {
        self.inner.params.real_area_fraction()
    }
    /// The overlap tolerance in use (the classic one for nu unless given).
    #[getter]
    fn tolerance(&self) -> f64 {
        self.inner.params.tolerance
    }
    #[getter]
    fn strategy(&self) -> &'static str {
        self.inner.strategy.name()
    }

    fn __repr__(&self) -> String {
        format!("{:?}", self.inner)
    }
}

//! Measurements the core takes for Python, one set whatever the strategy: the concentration
//! spectrum (fed at the zero-offset instants), the impact-speed histogram (fed by each executed
//! collision) and the strip sums of the velocity profile (fed by each flight). What is not asked
//! for is `None` and costs nothing.

pub mod histogram;
pub mod profile;
pub mod spectrum;

use self::histogram::LogHistogram;
use self::profile::StripSums;
use self::spectrum::{ConcentrationSpectrum, SpectrumConfig, SpectrumSums};
use crate::error::{check_range, Result};

/// The most strips of the velocity profile.
pub const MAX_PROFILE_STRIPS: usize = 1_000_000;

/// What to measure besides the batch sums.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ObserveSpec {
    pub spectrum: Option<SpectrumConfig>,
    pub impacts: bool,
    pub profile_strips: Option<usize>,
}

/// The observers of a run.
#[derive(Debug, Clone, Default)]
pub struct Observers {
    pub spectrum: Option<ConcentrationSpectrum>,
    pub impacts: Option<LogHistogram>,
    pub profile: Option<StripSums>,
}

/// What a checkpoint keeps of the observers: their configuration and open sums.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObserverSums {
    pub spectrum: Option<(SpectrumConfig, SpectrumSums)>,
    pub impacts: Option<LogHistogram>,
    pub profile: Option<StripSums>,
}

impl Observers {
    /// The observers `spec` asks for, in a cell of side `box_length`.
    pub fn new(spec: &ObserveSpec, box_length: f64) -> Result<Self> {
        let spectrum = match spec.spectrum {
            Some(config) => Some(ConcentrationSpectrum::new(config, box_length)?),
            None => None,
        };
        if let Some(strips) = spec.profile_strips {
            check_range(
                "profile_strips",
                strips as f64,
                1.0,
                MAX_PROFILE_STRIPS as f64,
                &format!("1 <= strips <= {MAX_PROFILE_STRIPS}"),
            )?;
        }
        Ok(Self {
            spectrum,
            impacts: spec.impacts.then(LogHistogram::impact_speeds),
            profile: spec.profile_strips.map(StripSums::new),
        })
    }

    /// The open sums, for a checkpoint.
    pub fn sums(&self) -> ObserverSums {
        ObserverSums {
            spectrum: self.spectrum.as_ref().map(|s| (*s.config(), s.sums())),
            impacts: self.impacts.clone(),
            profile: self.profile.clone(),
        }
    }

    /// The observers of a checkpoint, with their open sums.
    pub fn restore(sums: ObserverSums, box_length: f64) -> Result<Self> {
        let spectrum = match sums.spectrum {
            Some((config, s)) => {
                let mut spectrum = ConcentrationSpectrum::new(config, box_length)?;
                spectrum.restore(s)?;
                Some(spectrum)
            }
            None => None,
        };
        Ok(Self {
            spectrum,
            impacts: sums.impacts,
            profile: sums.profile,
        })
    }

    /// The spectrum's sums since the last call (and fresh ones), if it is measured.
    pub fn take_spectrum(&mut self) -> Option<SpectrumSums> {
        self.spectrum.as_mut().map(ConcentrationSpectrum::take_sums)
    }

    /// The impact-speed histogram since the last call (and a fresh one), if it is measured.
    pub fn take_impacts(&mut self) -> Option<LogHistogram> {
        self.impacts
            .as_mut()
            .map(|h| std::mem::replace(h, LogHistogram::impact_speeds()))
    }

    /// The strip sums since the last call (and fresh ones), if the profile is measured.
    pub fn take_profile(&mut self) -> Option<StripSums> {
        self.profile
            .as_mut()
            .map(|p| std::mem::replace(p, StripSums::new(p.strips)))
    }
}

//! The strategies that advance a scene in time, as peers behind one interface: the overlap
//! method (its smooth, rough and soft-disk contact laws are each their own compiled stepper) and
//! the event-driven method. `build` makes the engine a `Scene` asks for, `restore` the one a
//! checkpoint holds; the binding and the Python run protocol see only `dyn Engine`.

pub mod event;
pub mod overlap;

use self::event::EventSimulation;
use self::overlap::{Checkpoint, Simulation};
use crate::error::{Error, Result};
use crate::init::initial_state;
use crate::observe::histogram::LogHistogram;
use crate::observe::profile::StripSums;
use crate::observe::spectrum::SpectrumSums;
use crate::observe::ObserveSpec;
use crate::physics::laws::{ContactLaw, Rough, Smooth, SpringDashpot};
use crate::physics::sums::BatchStats;
use crate::scene::{Law, Scene, Strategy};
use crate::state::DiskState;

/// Where `Engine::advance` stops, whichever comes first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stop {
    /// The open batch holds this many collisions.
    pub collisions: u64,
    /// This many steps (events, for the event-driven method) were taken.
    pub max_steps: u64,
    /// The step (event) just taken brought the sliding offset back to zero.
    pub at_zero_offset: bool,
}

/// Why `Engine::advance` returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stopped {
    Collisions,
    Steps,
    ZeroOffset,
    /// Nothing will ever happen again (nothing moves and nothing slides).
    Idle,
}

/// One step (one event) of a strategy: what the stop loop all strategies share needs.
pub trait Stepper {
    /// Take one step; false when nothing will ever happen again.
    fn step_once(&mut self) -> Result<bool>;
    /// The sums of the open batch (its collisions and zero-offset instants end a stop).
    fn open_batch(&self) -> &BatchStats;
    /// The time the open batch spans, as `take_batch` will count it.
    fn open_duration(&self) -> f64 {
        self.open_batch().duration
    }
}

/// Step until the first of the stops: the loop of every strategy.
pub fn advance<S: Stepper + ?Sized>(s: &mut S, stop: Stop) -> Result<Stopped> {
    // A batch ends only once it spans some time (collisions at one instant, as in a tiny cell
    // where a batch is one collision, would give it no duration to divide by).
    let reached = |s: &S| {
        s.open_batch().collisions.count >= stop.collisions
            && (stop.collisions == 0 || s.open_duration() > 0.0)
    };
    for _ in 0..stop.max_steps {
        if reached(s) {
            return Ok(Stopped::Collisions);
        }
        let zeros = s.open_batch().zero_offset_instants;
        if !s.step_once()? {
            return Ok(Stopped::Idle);
        }
        if stop.at_zero_offset && s.open_batch().zero_offset_instants != zeros {
            return Ok(Stopped::ZeroOffset);
        }
    }
    Ok(if reached(s) {
        Stopped::Collisions
    } else {
        Stopped::Steps
    })
}

/// Step until the open batch holds `collisions` collisions, `max_steps` steps were taken or
/// (with `at_zero_offset`) D came back to zero; whether the collision target was reached.
pub fn run_collisions<S: Stepper + ?Sized>(
    s: &mut S,
    collisions: u64,
    max_steps: u64,
    at_zero_offset: bool,
) -> Result<bool> {
    let stop = Stop {
        collisions,
        max_steps,
        at_zero_offset,
    };
    advance(s, stop)?;
    Ok(s.open_batch().collisions.count >= collisions)
}

/// What only one strategy has to say about its run.
#[derive(Debug, Clone, PartialEq)]
pub enum Diagnostics {
    /// The overlap method's step controller: the present step, the (time, dt) pairs of every
    /// retune since the last call, how many retunes the first-contact floor and the speed cap
    /// bound, and the rebuilds of the neighbour list.
    Overlap {
        dt: f64,
        dt_history: Vec<[f64; 2]>,
        retunes: u64,
        floor_bound: u64,
        cap_bound: u64,
        rebuilds: u64,
    },
    /// Soft disks: the fixed step, and the rebuilds of the neighbour list.
    Soft { dt: f64, rebuilds: u64 },
    /// The event-driven method: the TC time and how many collisions it made elastic, and the
    /// events executed.
    Event { tc: f64, tc_fired: u64, events: u64 },
}

/// One strategy advancing one scene.
pub trait Engine: Send + Sync {
    /// "overlap", "soft" or "event".
    fn strategy(&self) -> &'static str;
    /// Advance to the first of the stops.
    fn advance(&mut self, stop: Stop) -> Result<Stopped>;
    /// The sums gathered since the last call, and a fresh batch.
    fn take_batch(&mut self) -> BatchStats;
    /// The disks at the present time in their own order, wrapped into the cell (lab-frame
    /// velocities; spins for rough disks, diameters for disks of several sizes).
    fn state(&self) -> DiskState;
    fn n_disks(&self) -> usize;
    fn time(&self) -> f64;
    /// Steps (events) taken so far.
    fn steps(&self) -> u64;
    fn collisions(&self) -> u64;
    /// The sliding offset D now.
    fn offset(&self) -> f64;
    /// Total peculiar momentum sum_i m_i C_i, and the kinetic energy of the peculiar motion.
    fn peculiar_momentum(&self) -> [f64; 2];
    fn peculiar_energy(&self) -> f64;
    /// Measure what `spec` asks for from now on (and nothing else).
    fn observe(&mut self, spec: &ObserveSpec) -> Result<()>;
    /// The observers' sums since the last call (and fresh ones), where measured; flights in
    /// progress count up to the present.
    fn take_spectrum(&mut self) -> Option<SpectrumSums>;
    fn take_impacts(&mut self) -> Option<LogHistogram>;
    fn take_profile(&mut self) -> Option<StripSums>;
    /// Everything needed to go on bit for bit (`restore`).
    fn checkpoint(&self) -> Vec<u8>;
    /// The strategy's own diagnostics (histories since the last call).
    fn diagnostics(&mut self) -> Diagnostics;
}

/// Where a run starts: the seed's initial state (None) or a given one, at sliding offset
/// `offset` (given states only).
#[derive(Debug, Clone, Default)]
pub struct Start {
    pub state: Option<DiskState>,
    pub offset: f64,
}

/// The engine of a (validated) scene, measuring what `observe` asks for.
pub fn build(scene: &Scene, start: Start, observe: &ObserveSpec) -> Result<Box<dyn Engine>> {
    let p = scene.params.clone();
    let e = p.restitution;
    let state = match start.state {
        Some(mut s) => {
            s.d = p.sizes.diameters(s.len());
            s
        }
        None => initial_state(&p)?,
    };
    let offset = start.offset;
    let mut engine: Box<dyn Engine> = match (scene.strategy, scene.law) {
        (Strategy::Overlap, Law::Smooth) => {
            let law = Smooth {
                restitution: e,
                elastic_below: p.elastic_below,
            };
            Box::new(Simulation::with_state(p, law, state, offset)?)
        }
        (
            Strategy::Overlap,
            Law::Rough {
                friction,
                tangential_restitution,
            },
        ) => {
            let law = Rough::new(e, friction, tangential_restitution)?;
            let state = with_spins(state, p.shear_rate);
            Box::new(Simulation::with_state(p, law, state, offset)?)
        }
        (
            Strategy::Soft {
                contact_time,
                steps_per_contact,
            },
            Law::Smooth,
        ) => Box::new(Simulation::soft_with_state(
            p,
            contact_time,
            steps_per_contact,
            Some(state),
            offset,
        )?),
        (Strategy::Event { tc }, Law::Smooth) => {
            Box::new(EventSimulation::with_law(p, tc, None, state, offset)?)
        }
        (
            Strategy::Event { tc },
            Law::Rough {
                friction,
                tangential_restitution,
            },
        ) => {
            let law = Rough::new(e, friction, tangential_restitution)?;
            let state = with_spins(state, p.shear_rate);
            Box::new(EventSimulation::with_law(p, tc, Some(law), state, offset)?)
        }
        (strategy, law) => {
            return Err(Error::Unsupported {
                name: "contact",
                reason: format!("{law:?} disks have no {} strategy", strategy.name()),
            })
        }
    };
    engine.observe(observe)?;
    Ok(engine)
}

/// Rough disks start spinning with the mean flow's rotation, -gamma / 2, unless given spins.
fn with_spins(mut state: DiskState, shear_rate: f64) -> DiskState {
    if state.w.is_empty() {
        state.w = vec![-0.5 * shear_rate; state.len()];
    }
    state
}

/// Magics of the layouts earlier versions wrote (the scene gained the contact-time correction
/// and v0 since, the event strategy's records their ids): refused by name rather than misread.
const EARLIER_LAYOUTS: [&[u8; 8]; 3] = [b"GSHRcp02", b"GSHRev01", b"GSHRev02"];

/// The engine a checkpoint holds, going on bit for bit.
pub fn restore(bytes: &[u8]) -> Result<Box<dyn Engine>> {
    if EARLIER_LAYOUTS.iter().any(|m| bytes.starts_with(*m)) {
        return Err(Error::Checkpoint(
            "written by an earlier granshear, whose state layout this version does not read: \
             finish the run with the version that wrote it"
                .into(),
        ));
    }
    fn overlap<L: OverlapLaw>(bytes: &[u8]) -> Result<Box<dyn Engine>> {
        Ok(Box::new(Simulation::<L>::from_checkpoint(
            Checkpoint::from_bytes(bytes)?,
        )?))
    }
    if bytes.starts_with(event::EventCheckpoint::MAGIC) {
        let cp = event::EventCheckpoint::from_bytes(bytes)?;
        return Ok(Box::new(EventSimulation::from_checkpoint(cp)?));
    }
    match Checkpoint::<Smooth>::tag(bytes)? {
        Smooth::TAG => overlap::<Smooth>(bytes),
        Rough::TAG => overlap::<Rough>(bytes),
        SpringDashpot::TAG => overlap::<SpringDashpot>(bytes),
        tag => Err(Error::Checkpoint(format!("unknown contact-law tag {tag}"))),
    }
}

/// A contact law of the overlap stepper: its checkpoint tag and strategy name.
pub trait OverlapLaw:
    ContactLaw + Clone + serde::Serialize + serde::de::DeserializeOwned + 'static
{
    const TAG: u8;
    const STRATEGY: &'static str;
}

impl OverlapLaw for Smooth {
    const TAG: u8 = 0;
    const STRATEGY: &'static str = "overlap";
}
impl OverlapLaw for SpringDashpot {
    const TAG: u8 = 1;
    const STRATEGY: &'static str = "soft";
}
impl OverlapLaw for Rough {
    const TAG: u8 = 2;
    const STRATEGY: &'static str = "overlap";
}

impl<L: ContactLaw> Stepper for Simulation<L> {
    fn step_once(&mut self) -> Result<bool> {
        self.step().map(|()| true)
    }
    fn open_batch(&self) -> &BatchStats {
        self.batch()
    }
}

impl<L: OverlapLaw> Engine for Simulation<L> {
    fn strategy(&self) -> &'static str {
        L::STRATEGY
    }
    fn advance(&mut self, stop: Stop) -> Result<Stopped> {
        self.on_team(|s| advance(s, stop))
    }
    fn take_batch(&mut self) -> BatchStats {
        Simulation::take_batch(self)
    }
    fn state(&self) -> DiskState {
        self.wrapped_state()
    }
    fn n_disks(&self) -> usize {
        self.state.len()
    }
    fn time(&self) -> f64 {
        Simulation::time(self)
    }
    fn steps(&self) -> u64 {
        Simulation::steps(self)
    }
    fn collisions(&self) -> u64 {
        self.total_collisions()
    }
    fn offset(&self) -> f64 {
        self.cell.offset
    }
    fn peculiar_momentum(&self) -> [f64; 2] {
        Simulation::peculiar_momentum(self)
    }
    fn peculiar_energy(&self) -> f64 {
        Simulation::peculiar_energy(self)
    }
    fn observe(&mut self, spec: &ObserveSpec) -> Result<()> {
        Simulation::observe(self, spec)
    }
    fn take_spectrum(&mut self) -> Option<SpectrumSums> {
        self.observers().take_spectrum()
    }
    fn take_impacts(&mut self) -> Option<LogHistogram> {
        self.observers().take_impacts()
    }
    fn take_profile(&mut self) -> Option<StripSums> {
        self.observers().take_profile()
    }
    fn checkpoint(&self) -> Vec<u8> {
        Simulation::checkpoint(self).to_bytes(L::TAG)
    }
    fn diagnostics(&mut self) -> Diagnostics {
        let dt_history = self.take_dt_history();
        let (c, rebuilds) = (self.controller(), self.rebuilds());
        if L::STRATEGY == "soft" {
            return Diagnostics::Soft { dt: c.dt, rebuilds };
        }
        Diagnostics::Overlap {
            dt: c.dt,
            dt_history,
            retunes: c.retunes,
            floor_bound: c.floor_bound,
            cap_bound: c.cap_bound,
            rebuilds,
        }
    }
}

impl Engine for EventSimulation {
    fn strategy(&self) -> &'static str {
        "event"
    }
    fn advance(&mut self, stop: Stop) -> Result<Stopped> {
        advance(self, stop)
    }
    fn take_batch(&mut self) -> BatchStats {
        EventSimulation::take_batch(self)
    }
    fn state(&self) -> DiskState {
        self.wrapped_state()
    }
    fn n_disks(&self) -> usize {
        EventSimulation::n_disks(self)
    }
    fn time(&self) -> f64 {
        EventSimulation::time(self)
    }
    fn steps(&self) -> u64 {
        EventSimulation::steps(self)
    }
    fn collisions(&self) -> u64 {
        self.total_collisions()
    }
    fn offset(&self) -> f64 {
        EventSimulation::offset(self)
    }
    fn peculiar_momentum(&self) -> [f64; 2] {
        EventSimulation::peculiar_momentum(self)
    }
    fn peculiar_energy(&self) -> f64 {
        EventSimulation::peculiar_energy(self)
    }
    fn observe(&mut self, spec: &ObserveSpec) -> Result<()> {
        EventSimulation::observe(self, spec)
    }
    fn take_spectrum(&mut self) -> Option<SpectrumSums> {
        EventSimulation::take_spectrum(self)
    }
    fn take_impacts(&mut self) -> Option<LogHistogram> {
        EventSimulation::take_impacts(self)
    }
    fn take_profile(&mut self) -> Option<StripSums> {
        EventSimulation::take_profile(self)
    }
    fn checkpoint(&self) -> Vec<u8> {
        EventSimulation::checkpoint(self).to_bytes()
    }
    fn diagnostics(&mut self) -> Diagnostics {
        Diagnostics::Event {
            tc: self.tc(),
            tc_fired: self.tc_fired(),
            events: self.steps(),
        }
    }
}

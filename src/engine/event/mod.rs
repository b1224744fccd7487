//! The event-driven ("predictor") method (SPEC section 7): exact hard disks in the sliding cell
//! of SPEC 2, with the collision rules of SPEC 3 (smooth, or rough by Walton's rule; equal
//! disks, or several sizes with masses d^2 and contact distance (d_i + d_j) / 2), from the same
//! initial states and into the same `BatchStats` as the overlap method.
//!
//! Between events every disk flies in a straight line, so every event can be predicted
//! exactly: two disks touching (through an image too; an image also moves in a straight line,
//! since D grows linearly in time), a disk leaving its cell (see `grid`), and the end of the
//! strain period, when D is zero again. Predictions wait in a priority queue (`queue`), each
//! with the event counters its disks had; one whose disk has had an event since is stale. Each
//! disk keeps its state at the time of its own last event and is advanced lazily. Spins do not
//! change in flight; only rough scenes store them, and only scenes of several sizes store
//! diameters.
//!
//! One event ([`EventSimulation::step`]):
//! 1. take the earliest prediction; drop it if stale (the queue drops a later bucket's stale
//!    ones as the bucket comes in);
//! 2. advance its disks to its time, adding their flights to the time integrals, exactly: the
//!    kinetic one (sum m C C), the spin sums (rough disks) and the profile's strips (if
//!    measured; a flight is split where it crosses a strip boundary);
//! 3. execute it: a collision (the impulse of SPEC 3, elastic by the TC rule when either disk
//!    collided less than `tc` ago; its impact speed to the histogram, if measured), or a cell
//!    crossing (through the top or bottom of the cell with the jump of SPEC 2);
//! 4. bump the disks' event counters and predict their next events.
//!
//! When D is zero again, every disk is brought to the present, the clock restarts at 0 and all
//! events are predicted anew: the clock stays small (times keep full precision) and the rows of
//! cells line up again. That is also where the concentration spectrum (SPEC 6) takes its
//! snapshots, when asked to, and where `run_collisions_until` can stop. Reading the state
//! (`wrapped_state`, `take_batch`, `take_profile`, `checkpoint`) moves no disk: it computes the
//! present from the lazy state, so a run does not depend on when it is read. A checkpoint holds
//! the lazy state itself (queue, cell lists, counters), so a restored run goes on bit for bit.
//!
//! The disks' records are kept in cell order: at the start and at each zero of the offset they
//! are sorted by cell, row by row, so that the disks of a stencil lie in a few runs of nearby
//! records (in cache in large cells). `ids` names the disk of each record; every output, and
//! every sum over all disks, goes in the disks' own order, so the sorting shows in no result.
//!
//! Inelastic collapse (infinitely many collisions in finite time, at low e and high nu) is
//! handled by the TC model of Luding & McNamara (1998): a collision of a disk whose previous
//! collision was less than `tc` ago is elastic (for rough disks: e = 1 and no tangential
//! impulse, so spins are kept). `tc_fired()` counts how often.

mod flight;
mod grid;
mod queue;

use self::flight::{add_to_strips, contact_time, kinetic_integral, spin_integral};
use self::grid::{nearest_integer, Cell, Face, SlidingGrid, Stencil, NO_DISK};
use self::queue::{Event, EventQueue, Kind};
use crate::engine::{run_collisions, Stepper};
use crate::error::{Error, Result};
use crate::geometry::boundary::{wrap_coordinate, LeesEdwards};
use crate::geometry::cells::counting_sort;
use crate::geometry::contact::ROUNDING;
use crate::init::initial_state;
use crate::observe::histogram::LogHistogram;
use crate::observe::profile::StripSums;
use crate::observe::spectrum::SpectrumSums;
use crate::observe::{ObserveSpec, ObserverSums, Observers};
use crate::params::{Params, MAX_DISKS};
use crate::physics::laws::{smooth_impulse, Rough};
use crate::physics::sums::BatchStats;
use crate::scene::{Law, Scene, Strategy};
use crate::state::{is_permutation, mass, relative_inertia, DiskState};

/// The TC time when none is given, in units of 1/gamma (without shear: of d over the rms speed
/// of the initial state). At gamma = 1, L = 20.82 the mean free time is about 0.45 at nu = 0.3,
/// e = 0.5 and 0.1 at nu = 0.6, e = 0.5, so this is 2e-6 to 1e-5 of it; the rule then fires for
/// less than 1 collision in 1000. At nu = 0.6, e = 0.2 it fires for about 13% of them whatever
/// tc (1e-10 to 1e-5: chains of collisions at one instant), the stresses stay within their 5%
/// statistics, and only the collision rate grows as tc shrinks (34 to 200 per disk and unit
/// time from tc = 1e-5 to 1e-10; 53 here).
pub const DEFAULT_TC: f64 = 1e-6;

/// Events in a row at one instant beyond which (plus 100 per disk) a run is stopped as stalled.
/// Events at one instant come in handfuls (a crossing and a collision at the same time); an
/// endless series means a contact network the impulses cannot open.
const STALL_EVENTS: u64 = 1000;

/// A rough collision under the TC rule: elastic, without tangential impulse (beta = -1), so it
/// loses no energy and keeps the spins.
const ELASTIC_ROUGH: Rough = Rough {
    restitution: 1.0,
    friction: 0.0,
    tangential_restitution: -1.0,
};

/// A disk as the event loop keeps it: its state at the time of its own last event.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
#[repr(align(64))]
struct Disk {
    x: f64,
    y: f64,
    /// Lab-frame velocity.
    u: f64,
    v: f64,
    /// Time of the stored state.
    t: f64,
    /// When it next leaves its cell: pairs predicted later would be stale by then.
    exit: f64,
    /// Event counter: bumped by each of its events, it makes older predictions stale.
    stamp: u32,
    cell: Cell,
}

/// Everything a run needs to go on bit for bit: the lazy disk states, the queue (its events,
/// earliest first), the cell lists, the clock, the counters, the open batch and the observers.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct EventCheckpoint {
    params: Params,
    tc: f64,
    rough: Option<Rough>,
    grid: SlidingGrid,
    disks: Vec<Disk>,
    ids: Vec<u32>,
    spins: Vec<f64>,
    diameters: Vec<f64>,
    last_collision: Vec<f64>,
    queue: Vec<Event>,
    now: f64,
    /// D now (without shear: the fixed offset).
    offset: f64,
    time_base: f64,
    steps: u64,
    collisions: u64,
    tc_fired: u64,
    batch: BatchStats,
    batch_start: f64,
    taken_flights: [f64; 3],
    taken_spins: [f64; 4],
    observers: ObserverSums,
    taken_strips: Vec<[f64; 6]>,
}

impl EventCheckpoint {
    pub const MAGIC: &'static [u8; 8] = b"GSHRev03";

    /// The bytes of the checkpoint, behind the magic.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Self::MAGIC.to_vec();
        out.extend(postcard::to_stdvec(self).expect("plain data serializes"));
        out
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let Some(body) = bytes.strip_prefix(Self::MAGIC.as_slice()) else {
            return Err(Error::Checkpoint(
                "not a granshear event-driven state (bad magic)".into(),
            ));
        };
        let (cp, rest): (Self, _) =
            postcard::take_from_bytes(body).map_err(|e| Error::Checkpoint(e.to_string()))?;
        if !rest.is_empty() {
            return Err(Error::Checkpoint(format!("{} trailing bytes", rest.len())));
        }
        Ok(cp)
    }

    pub fn params(&self) -> &Params {
        &self.params
    }
}

pub struct EventSimulation {
    params: Params,
    tc: f64,
    /// The rough contact law (None: smooth disks).
    rough: Option<Rough>,
    /// Whether a collision can lose energy (else the TC rule has nothing to do).
    dissipative: bool,
    /// The sliding cell; its offset is D at `now`.
    cell: LeesEdwards,
    grid: SlidingGrid,
    /// The disks' records, in cell order since the last zero of the offset (see the header),
    /// and the disk (its index in the scene's state) of each record. Records are "slots" below.
    disks: Vec<Disk>,
    ids: Vec<u32>,
    /// Spins, constant in flight (rough disks only; empty for smooth ones).
    spins: Vec<f64>,
    /// Diameters (empty: equal disks of diameter 1; masses are d^2).
    diameters: Vec<f64>,
    /// Time of each disk's last collision (TC rule).
    last_collision: Vec<f64>,
    /// Work spaces of `predict_contacts`: the stencil's lists, and the contacts found.
    stencil: Stencil,
    found: Vec<Event>,
    queue: EventQueue,
    /// Time since the offset was last zero: the clock of every stored time.
    now: f64,
    /// When the offset is next zero: 1/gamma (infinite without shear).
    period_end: f64,
    /// The offset at now = 0: zero under shear, the given offset without.
    static_offset: f64,
    /// The run's time at now = 0.
    time_base: f64,
    steps: u64,
    collisions: u64,
    /// Collisions made elastic by the TC rule so far.
    tc_fired: u64,
    /// Events in a row that left the clock where it was (not checkpointed: it only decides
    /// when a run that cannot advance is stopped).
    still: u64,
    batch: BatchStats,
    /// Run time at which the batch began, and the kinetic and spin integrals the flights then
    /// in progress had already given the batch before it.
    batch_start: f64,
    taken_flights: [f64; 3],
    taken_spins: [f64; 4],
    /// What is measured besides the batch sums (nothing unless asked), and what the flights in
    /// progress at the last take had already given the profile's strips.
    observers: Observers,
    taken_strips: Vec<[f64; 6]>,
}

impl EventSimulation {
    /// A smooth-disk scene with its initial state from `params.seed` (the overlap method's,
    /// sizes included); `tc` is the TC time (None: [`DEFAULT_TC`]). Tolerance and controller
    /// fields are unused.
    pub fn new(params: Params, tc: Option<f64>) -> Result<Self> {
        let params = params.validate()?;
        let state = initial_state(&params)?;
        Self::with_state(params, tc, state, 0.0)
    }

    /// A rough-disk scene (Walton's model, SPEC 3): friction `mu`, tangential restitution
    /// `beta0`; the disks start spinning with the mean flow's rotation, -gamma / 2.
    pub fn new_rough(
        params: Params,
        tc: Option<f64>,
        friction: f64,
        tangential_restitution: f64,
    ) -> Result<Self> {
        let params = params.validate()?;
        let law = Rough::new(params.restitution, friction, tangential_restitution)?;
        let mut state = initial_state(&params)?;
        state.w = vec![-0.5 * params.shear_rate; state.len()];
        Self::with_law(params, tc, Some(law), state, 0.0)
    }

    /// A smooth-disk scene from a given state: see `with_law`.
    pub fn with_state(
        params: Params,
        tc: Option<f64>,
        state: DiskState,
        offset: f64,
    ) -> Result<Self> {
        Self::with_law(params, tc, None, state, offset)
    }

    /// A scene from a given state (lab-frame velocities; spins for rough disks, none for
    /// smooth ones; diameters, or none for equal disks), rough if `rough` is given, with the
    /// sliding offset D at `offset`; positions are wrapped into the cell. Pairs that overlap
    /// are resolved by the rule of stable detection: they collide at once if approaching,
    /// never if receding.
    pub fn with_law(
        params: Params,
        tc: Option<f64>,
        rough: Option<Rough>,
        mut state: DiskState,
        offset: f64,
    ) -> Result<Self> {
        let law = rough.map_or(Law::Smooth, |r| Law::Rough {
            friction: r.friction,
            tangential_restitution: r.tangential_restitution,
        });
        let scene = Scene {
            params,
            law,
            strategy: Strategy::Event { tc },
        }
        .validate()?;
        let params = scene.params;
        let rough = rough.map(|r| Rough {
            restitution: params.restitution,
            ..r
        });
        let n = state.len();
        let (l, gamma) = (params.box_length, params.shear_rate);
        let d_max = state.check_start(rough.is_some(), l, offset)?;
        // Cells at least as wide as the largest disk (and as equal disks of diameter 1).
        if !grid::fits(l, d_max) {
            return Err(Error::InvalidParameter {
                name: "diameters",
                value: d_max,
                expected: format!("0 < d <= L / 3 = {} (at least 3 x 3 cells)", l / 3.0),
            });
        }
        let mut cell = LeesEdwards::new(l, gamma);
        cell.offset = offset;
        crate::geometry::boundary::wrap_state(&cell, &mut state)?;
        let tc = tc.unwrap_or_else(|| default_tc(gamma, &state));
        // Under shear the clock starts where D = gamma L t puts the given offset.
        let (now, static_offset, period_end) = if gamma > 0.0 {
            (offset / (gamma * l), 0.0, 1.0 / gamma)
        } else {
            (0.0, offset, f64::INFINITY)
        };
        let disks = (0..n)
            .map(|k| Disk {
                x: state.x[k],
                y: state.y[k],
                u: state.u[k],
                v: state.v[k],
                t: now,
                exit: f64::INFINITY,
                stamp: 0,
                cell: Cell::default(),
            })
            .collect();
        let dissipative = match rough {
            None => params.restitution < 1.0,
            Some(r) => r.restitution < 1.0 || (r.friction > 0.0 && r.tangential_restitution > -1.0),
        };
        let mut sim = Self {
            grid: SlidingGrid::new(l, gamma, static_offset, n, d_max),
            params,
            tc,
            rough,
            dissipative,
            cell,
            disks,
            ids: (0..n as u32).collect(),
            spins: state.w,
            diameters: state.d,
            last_collision: vec![f64::NEG_INFINITY; n],
            stencil: Stencil::default(),
            found: vec![Event::collision(0.0, 0, 0, 0, 0); 64],
            queue: EventQueue::new(period_end, n),
            now,
            period_end,
            static_offset,
            time_base: -now,
            steps: 0,
            collisions: 0,
            tc_fired: 0,
            still: 0,
            batch: BatchStats::default(),
            batch_start: 0.0,
            taken_flights: [0.0; 3],
            taken_spins: [0.0; 4],
            observers: Observers::default(),
            taken_strips: Vec::new(),
        };
        sim.cell.offset = sim.offset_at(now);
        sim.predict_all()?;
        Ok(sim)
    }

    /// The state to continue from later (reading it changes nothing).
    pub fn checkpoint(&self) -> EventCheckpoint {
        EventCheckpoint {
            params: self.params.clone(),
            tc: self.tc,
            rough: self.rough,
            grid: self.grid.clone(),
            disks: self.disks.clone(),
            ids: self.ids.clone(),
            spins: self.spins.clone(),
            diameters: self.diameters.clone(),
            last_collision: self.last_collision.clone(),
            queue: self.queue.to_vec(),
            now: self.now,
            offset: self.cell.offset,
            time_base: self.time_base,
            steps: self.steps,
            collisions: self.collisions,
            tc_fired: self.tc_fired,
            batch: self.batch,
            batch_start: self.batch_start,
            taken_flights: self.taken_flights,
            taken_spins: self.taken_spins,
            observers: self.observers.sums(),
            taken_strips: self.taken_strips.clone(),
        }
    }

    /// Continue from a checkpoint, bit for bit. A checkpoint that does not hold together is an
    /// error.
    pub fn from_checkpoint(cp: EventCheckpoint) -> Result<Self> {
        let bad = |what: &str| Err(Error::Checkpoint(format!("{what} do not fit")));
        let n = cp.disks.len();
        if !(2..=MAX_DISKS).contains(&n) {
            return bad("the disks");
        }
        // A fresh scene of the stored disks checks the rest and gives the derived fields.
        let params = cp.params.validate()?;
        let l = params.box_length;
        let state = DiskState {
            x: cp.disks.iter().map(|d| d.x.rem_euclid(l)).collect(),
            y: cp.disks.iter().map(|d| d.y.max(0.0).min(l)).collect(),
            u: cp.disks.iter().map(|d| d.u).collect(),
            v: cp.disks.iter().map(|d| d.v).collect(),
            w: cp.spins.clone(),
            d: cp.diameters.clone(),
        };
        let offset = cp.offset;
        let mut sim = Self::with_law(params, Some(cp.tc), cp.rough, state, offset)?;
        let nx = sim.grid.rows() as u32;
        let cells_ok = cp.disks.iter().all(|d| d.cell.row < nx && d.cell.col < nx);
        let lists_ok = || cp.grid.lists_hold(|k| cp.disks[k].cell);
        if !cp.grid.is_consistent(&sim.grid, n) || !cells_ok || !lists_ok() {
            return bad("the cell lists");
        }
        if cp.last_collision.len() != n || !(cp.now >= 0.0 && cp.now <= sim.period_end) {
            return bad("the clock and collision times");
        }
        if cp.ids.len() != n || !is_permutation(&cp.ids) {
            return bad("the disks' ids");
        }
        if !cp.queue.iter().all(|e| e.names_disks_below(n)) {
            return bad("the events");
        }
        let Some(queue) = EventQueue::from_vec(cp.queue, sim.period_end, n) else {
            return bad("the events");
        };
        let strips = cp.observers.profile.as_ref().map_or(0, |p| p.strips);
        let sums_fit = cp
            .observers
            .profile
            .as_ref()
            .is_none_or(|p| p.sums.len() == strips);
        if strips > 1_000_000 || !sums_fit || cp.taken_strips.len() != strips {
            return bad("the profile strips");
        }
        sim.grid = cp.grid;
        sim.disks = cp.disks;
        sim.ids = cp.ids;
        sim.spins = cp.spins;
        sim.diameters = cp.diameters;
        sim.last_collision = cp.last_collision;
        sim.queue = queue;
        sim.now = cp.now;
        sim.cell.offset = sim.offset_at(cp.now);
        sim.time_base = cp.time_base;
        sim.steps = cp.steps;
        sim.collisions = cp.collisions;
        sim.tc_fired = cp.tc_fired;
        sim.batch = cp.batch;
        sim.batch_start = cp.batch_start;
        sim.taken_flights = cp.taken_flights;
        sim.taken_spins = cp.taken_spins;
        sim.observers = Observers::restore(cp.observers, l)?;
        sim.taken_strips = cp.taken_strips;
        Ok(sim)
    }

    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The TC time in use.
    pub fn tc(&self) -> f64 {
        self.tc
    }
    pub fn n_disks(&self) -> usize {
        self.disks.len()
    }

    /// Heap bytes of the strategy: (the disks' state and links, the queue of predicted
    /// events, stale ones included, the cell grid's heads); observers are not counted.
    pub fn heap_bytes(&self) -> (usize, usize, usize) {
        let (links, heads) = self.grid.heap_bytes();
        let disks = std::mem::size_of::<Disk>() * self.disks.capacity()
            + 4 * self.ids.capacity()
            + 8 * (self.spins.capacity()
                + self.diameters.capacity()
                + self.last_collision.capacity());
        (disks + links, self.queue.heap_bytes(), heads)
    }

    /// Predicted events pending now, stale ones included.
    pub fn queued_events(&self) -> usize {
        self.queue.len()
    }
    /// Time since the start of the run.
    pub fn time(&self) -> f64 {
        self.time_base + self.now
    }
    /// The offset D of the upper image row now.
    pub fn offset(&self) -> f64 {
        self.cell.offset
    }
    /// Events executed so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    pub fn total_collisions(&self) -> u64 {
        self.collisions
    }
    /// Collisions made elastic by the TC rule so far.
    pub fn tc_fired(&self) -> u64 {
        self.tc_fired
    }
    /// The rough contact law (None: smooth disks).
    pub fn rough(&self) -> Option<Rough> {
        self.rough
    }
    /// Mean time between events so far (NaN before the first).
    pub fn mean_event_interval(&self) -> f64 {
        if self.steps > 0 {
            self.time() / self.steps as f64
        } else {
            f64::NAN
        }
    }

    /// The state at the present time, in the disks' own order: every disk flown on from its
    /// last event and wrapped into the cell, with its spin and diameter (if the scene has
    /// them). Reading it changes nothing.
    pub fn wrapped_state(&self) -> DiskState {
        let slots = self.slots();
        let (mut xs, mut ys, mut us, mut vs) = (vec![], vec![], vec![], vec![]);
        for &slot in &slots {
            let d = &self.disks[slot as usize];
            let h = self.now - d.t;
            let (mut x, mut y, mut u) = (d.x + d.u * h, d.y + d.v * h, d.u);
            self.cell.wrap(&mut x, &mut y, &mut u);
            xs.push(x);
            ys.push(y);
            us.push(u);
            vs.push(d.v);
        }
        let mut s = DiskState::new(xs, ys, us, vs);
        s.w = in_order(&self.spins, &slots);
        s.d = in_order(&self.diameters, &slots);
        s
    }

    /// The slot of each disk, in the disks' own order (the inverse of `ids`).
    fn slots(&self) -> Vec<u32> {
        let mut slots = vec![0; self.ids.len()];
        for (slot, &id) in self.ids.iter().enumerate() {
            slots[id as usize] = slot as u32;
        }
        slots
    }

    /// Total peculiar momentum sum_i m_i C_i (conserved by flight, wraps and collisions).
    pub fn peculiar_momentum(&self) -> [f64; 2] {
        self.wrapped_state().peculiar_momentum(&self.cell)
    }

    /// Kinetic energy of the peculiar motion, sum_i m_i |C_i|^2 / 2 (spins not included).
    pub fn peculiar_energy(&self) -> f64 {
        self.wrapped_state().peculiar_energy(&self.cell)
    }

    /// The sums gathered since the last call, and a fresh batch. Flights in progress count up
    /// to the present in the kinetic and spin sums (the rest goes to the next batch).
    pub fn take_batch(&mut self) -> BatchStats {
        let (open, open_spins) = self.open_flights();
        let mut b = std::mem::take(&mut self.batch);
        for ((k, o), t) in b.kinetic.iter_mut().zip(open).zip(self.taken_flights) {
            *k += o - t;
        }
        self.taken_flights = open;
        if !self.spins.is_empty() {
            for ((k, o), t) in b.spin.iter_mut().zip(open_spins).zip(self.taken_spins) {
                *k += o - t;
            }
            self.taken_spins = open_spins;
        }
        let t = self.time();
        b.duration = t - self.batch_start;
        self.batch_start = t;
        b
    }

    /// Measure what `spec` asks for from now on (and nothing else).
    pub fn observe(&mut self, spec: &ObserveSpec) -> Result<()> {
        self.observers = Observers::new(spec, self.params.box_length)?;
        self.taken_strips = spec
            .profile_strips
            .map_or_else(Vec::new, |strips| self.open_strips(strips));
        Ok(())
    }

    /// The spectrum's sums since the last call (and fresh ones), if it is measured.
    pub fn take_spectrum(&mut self) -> Option<SpectrumSums> {
        self.observers.take_spectrum()
    }

    /// The impact-speed histogram since the last call (and a fresh one), if it is measured.
    pub fn take_impacts(&mut self) -> Option<LogHistogram> {
        self.observers.take_impacts()
    }

    /// The strip sums since the last call (and fresh ones), if the profile is measured: per
    /// strip the exact time integrals of [m, m C_x, m C_y, m C_x C_x, m C_x C_y, m C_y C_y].
    /// Flights in progress count up to the present (the rest goes to the next call).
    pub fn take_profile(&mut self) -> Option<StripSums> {
        let strips = self.observers.profile.as_ref()?.strips;
        let open = self.open_strips(strips);
        let mut out = self.observers.take_profile()?;
        for ((s, o), t) in out.sums.iter_mut().zip(&open).zip(&self.taken_strips) {
            for f in 0..6 {
                s[f] += o[f] - t[f];
            }
        }
        self.taken_strips = open;
        Some(out)
    }

    /// Execute events until the batch holds `collisions` collisions or `max_steps` events were
    /// executed; true when the collision target was reached.
    pub fn run_collisions(&mut self, collisions: u64, max_steps: u64) -> Result<bool> {
        self.run_collisions_until(collisions, max_steps, false)
    }

    /// As `run_collisions`; with `stop_at_zero_offset` it also returns right after the event
    /// that brought D back to zero (for measurements taken there; never without shear).
    pub fn run_collisions_until(
        &mut self,
        collisions: u64,
        max_steps: u64,
        stop_at_zero_offset: bool,
    ) -> Result<bool> {
        run_collisions(self, collisions, max_steps, stop_at_zero_offset)
    }

    /// Execute `steps` events (fewer if no event can ever happen).
    pub fn run_steps(&mut self, steps: u64) -> Result<()> {
        for _ in 0..steps {
            if !self.step()? {
                break;
            }
        }
        Ok(())
    }

    /// Execute the next event; false if none will ever happen (nothing moves, nothing slides).
    pub fn step(&mut self) -> Result<bool> {
        // Smooth equal disks without a profile (the common scene) take a path with no masses,
        // sizes, spins or strips in it; the general path gives the same bits for them.
        if self.diameters.is_empty() && self.spins.is_empty() && self.observers.profile.is_none() {
            self.step_as::<true>()
        } else {
            self.step_as::<false>()
        }
    }

    fn step_as<const PLAIN: bool>(&mut self) -> Result<bool> {
        loop {
            let disks = &self.disks;
            let Some(ev) = self
                .queue
                .pop_kept_before(self.period_end, |e| current(disks, e))
            else {
                if self.period_end == f64::INFINITY {
                    return Ok(false);
                }
                self.set_clock(self.period_end)?;
                self.new_period()?;
                break;
            };
            if !current(&self.disks, &ev) {
                continue;
            }
            self.set_clock(ev.time)?;
            match ev.kind() {
                Kind::Collision(j) => self.collide::<PLAIN>(ev.disk, j)?,
                Kind::Crossing(face) => self.cross::<PLAIN>(ev.disk, face)?,
            }
            break;
        }
        self.steps += 1;
        self.batch.steps += 1;
        Ok(true)
    }

    /// Move the clock to the next event at `t` (the offset with it). An error once more than
    /// [`STALL_EVENTS`] + 100 J events in a row left the clock where it was.
    fn set_clock(&mut self, t: f64) -> Result<()> {
        let dt = t - self.now;
        self.still = if dt > 0.0 { 0 } else { self.still + 1 };
        if self.still > STALL_EVENTS + 100 * self.disks.len() as u64 {
            return Err(Error::Stalled(format!(
                "the event-driven strategy executed {} events at t = {} without time advancing: \
                 the disks form a contact network that the impulses cannot open (disks that \
                 touch, or a collapse that the TC time tc = {} does not break); use \
                 strategy=\"overlap\" or \"soft\", a larger tc, or a larger cell",
                self.still,
                self.time_base + self.now,
                self.tc
            )));
        }
        let b = &mut self.batch;
        b.dt_min = b.dt_min.min(dt);
        b.dt_max = b.dt_max.max(dt);
        self.now = t;
        self.cell.offset = self.offset_at(t);
        Ok(())
    }

    /// D at clock time t, in [0, L).
    fn offset_at(&self, t: f64) -> f64 {
        let d = self.static_offset + self.cell.image_velocity() * t;
        wrap_coordinate(d, self.params.box_length)
    }

    /// Two disks touch: the impulse of SPEC 3 (smooth, or rough by Walton's rule), elastic when
    /// the TC rule applies.
    fn collide<const PLAIN: bool>(&mut self, i: u32, j: u32) -> Result<()> {
        self.advance::<PLAIN>(i)?;
        self.advance::<PLAIN>(j)?;
        let (a, b) = (self.disks[i as usize], self.disks[j as usize]);
        let s = self.cell.separation(a.x, a.y, b.x, b.y);
        let (i, j) = (i as usize, j as usize);
        let d = &self.diameters;
        let sizes = (!PLAIN && !d.is_empty()).then(|| [d[i], d[j]]);
        let (mi, mj) = if PLAIN {
            (1.0, 1.0)
        } else {
            (mass(d, i), mass(d, j))
        };
        // Contact distance: r_ij = -sigma k at contact.
        let sigma = sizes.map_or(1.0, |[di, dj]| 0.5 * (di + dj));
        let last = &mut self.last_collision;
        let tc_rule =
            self.dissipative && (self.now - last[i] < self.tc || self.now - last[j] < self.tc);
        let (r, g) = ([s.dx, s.dy], [a.u - b.u + s.du, a.v - b.v]);
        // The impulse on i (j takes minus it), the spin changes, g . k and r_ij (x) P_i.
        let rough = if PLAIN { None } else { self.rough };
        let (p, dw, gk, moment) = match rough {
            None => {
                let e = if tc_rule {
                    1.0
                } else {
                    self.params.restitution
                };
                let Some(hit) = smooth_impulse(r, g, e, self.params.elastic_below, mi, mj) else {
                    return Ok(()); // only grazing, by rounding: nothing changes
                };
                let p = [-hit.p * hit.kx, -hit.p * hit.ky];
                (p, None, hit.gk, hit.moment(sigma))
            }
            Some(law) => {
                let law = if tc_rule { ELASTIC_ROUGH } else { law };
                let w = [self.spins[i], self.spins[j]];
                let Some(hit) = law.impulse(r, g, w, sizes) else {
                    return Ok(());
                };
                ([hit.px, hit.py], Some(hit.dw), hit.gk, hit.moment(sigma))
            }
        };
        (last[i], last[j]) = (self.now, self.now);
        let da = &mut self.disks[i];
        da.u += p[0] / mi;
        da.v += p[1] / mi;
        let finite = da.u.is_finite() && da.v.is_finite();
        let db = &mut self.disks[j];
        db.u -= p[0] / mj;
        db.v -= p[1] / mj;
        let mut finite = finite && db.u.is_finite() && db.v.is_finite();
        if let Some(dw) = dw {
            self.spins[i] += dw[0];
            self.spins[j] += dw[1];
            finite &= self.spins[i].is_finite() && self.spins[j].is_finite();
        }
        if !finite {
            return Err(Error::NonFinite {
                step: self.steps,
                disk: self.ids[i] as usize,
            });
        }

        let sums = &mut self.batch.collisions;
        for (m, add) in sums.impulse_moment.iter_mut().zip(moment) {
            *m += add;
        }
        sums.count += 1;
        sums.first += 1;
        sums.impact_speed += gk;
        if let Some(h) = self.observers.impacts.as_mut() {
            h.add(gk);
        }
        self.tc_fired += tc_rule as u64;
        self.collisions += 1;

        for k in [i, j] {
            let d = &mut self.disks[k];
            d.stamp = d.stamp.wrapping_add(1);
        }
        self.predict::<PLAIN>(i as u32)?;
        self.predict::<PLAIN>(j as u32)
    }

    /// A disk leaves its cell: into the next cell of its row, or into the row above or below.
    /// Through the top of the cell it comes back at the bottom shifted by -D with u -= gamma L
    /// (through the bottom: +D, +gamma L), its peculiar velocity unchanged.
    fn cross<const PLAIN: bool>(&mut self, i: u32, face: Face) -> Result<()> {
        self.advance::<PLAIN>(i)?;
        let (l, jump, offset, now) = (
            self.params.box_length,
            self.cell.image_velocity(),
            self.cell.offset,
            self.now,
        );
        let nx = self.grid.rows();
        let d = &mut self.disks[i as usize];
        let from = d.cell;
        let row = from.row as usize;
        let to = match face {
            Face::East => self.grid.beside(from, true),
            Face::West => self.grid.beside(from, false),
            Face::North | Face::South => {
                let row = match face {
                    Face::North if row + 1 == nx => {
                        d.y -= l;
                        d.x -= offset;
                        d.u -= jump;
                        0
                    }
                    Face::North => row + 1,
                    _ if row == 0 => {
                        d.y += l;
                        d.x += offset;
                        d.u += jump;
                        nx - 1
                    }
                    _ => row - 1,
                };
                d.x = wrap_coordinate(d.x, l);
                self.grid.in_row(d.x, row, now)
            }
        };
        d.cell = to;
        d.stamp = d.stamp.wrapping_add(1);
        self.grid.remove(from, i);
        self.grid.insert(to, i);
        self.predict::<PLAIN>(i)
    }

    /// D is zero again: bring every disk to the present (a snapshot for the spectrum: the field
    /// is exactly periodic now), restart the clock at 0 and predict every event anew.
    fn new_period(&mut self) -> Result<()> {
        let slots = self.slots();
        for &slot in &slots {
            self.advance::<false>(slot)?;
        }
        if let Some(spectrum) = self.observers.spectrum.as_mut() {
            let x: Vec<f64> = slots.iter().map(|&k| self.disks[k as usize].x).collect();
            let y: Vec<f64> = slots.iter().map(|&k| self.disks[k as usize].y).collect();
            spectrum.add_snapshot(&x, &y, &in_order(&self.diameters, &slots));
        }
        let p = self.period_end;
        for d in &mut self.disks {
            d.t = 0.0;
        }
        for t in &mut self.last_collision {
            *t -= p;
        }
        self.time_base += p;
        self.now = 0.0;
        self.cell.offset = self.offset_at(0.0);
        self.batch.zero_offset_instants += 1;
        self.predict_all()
    }

    /// Fly disk i from its last event to now, adding its flight to the time integrals
    /// (`PLAIN`: a disk of mass 1 without spin, and no profile).
    fn advance<const PLAIN: bool>(&mut self, i: u32) -> Result<()> {
        let (gamma, l) = (self.params.shear_rate, self.params.box_length);
        let d = &mut self.disks[i as usize];
        let h = self.now - d.t;
        if h > 0.0 {
            let m = if PLAIN {
                1.0
            } else {
                mass(&self.diameters, i as usize)
            };
            let c = d.u - self.cell.stream_velocity(d.y);
            let flight = kinetic_integral(c, d.v, gamma, h);
            for (s, f) in self.batch.kinetic.iter_mut().zip(flight) {
                *s += m * f;
            }
            if !PLAIN {
                if let Some(&w) = self.spins.get(i as usize) {
                    let r = relative_inertia(&self.diameters, i as usize);
                    let spin = spin_integral(c, d.v, w, gamma, h);
                    for (s, f) in self.batch.spin.iter_mut().zip(spin) {
                        *s += r * f;
                    }
                }
                if let Some(p) = self.observers.profile.as_mut() {
                    add_to_strips(&mut p.sums, l, d.y, d.v, c, gamma, h, m);
                }
            }
            d.x = wrap_coordinate(d.x + d.u * h, l);
            d.y += d.v * h;
            d.t = self.now;
            if !(d.x.is_finite() && d.y.is_finite()) {
                return Err(Error::NonFinite {
                    step: self.steps,
                    disk: self.ids[i as usize] as usize,
                });
            }
        }
        Ok(())
    }

    /// The kinetic and spin integrals of every flight from its disk's last event to now.
    fn open_flights(&self) -> ([f64; 3], [f64; 4]) {
        let gamma = self.params.shear_rate;
        let (mut sum, mut spin) = ([0.0; 3], [0.0; 4]);
        for k in self.slots().into_iter().map(|k| k as usize) {
            let d = &self.disks[k];
            let c = d.u - self.cell.stream_velocity(d.y);
            let h = self.now - d.t;
            let m = mass(&self.diameters, k);
            for (s, f) in sum.iter_mut().zip(kinetic_integral(c, d.v, gamma, h)) {
                *s += m * f;
            }
            if let Some(&w) = self.spins.get(k) {
                let r = relative_inertia(&self.diameters, k);
                for (s, f) in spin.iter_mut().zip(spin_integral(c, d.v, w, gamma, h)) {
                    *s += r * f;
                }
            }
        }
        (sum, spin)
    }

    /// The profile's strip sums of every flight from its disk's last event to now.
    fn open_strips(&self, strips: usize) -> Vec<[f64; 6]> {
        let (gamma, l) = (self.params.shear_rate, self.params.box_length);
        let mut sums = vec![[0.0; 6]; strips];
        for k in self.slots().into_iter().map(|k| k as usize) {
            let d = &self.disks[k];
            let h = self.now - d.t;
            if h > 0.0 {
                let c = d.u - self.cell.stream_velocity(d.y);
                let m = mass(&self.diameters, k);
                add_to_strips(&mut sums, l, d.y, d.v, c, gamma, h, m);
            }
        }
        sums
    }

    /// Sort the disks (all at now) into cells and predict every event afresh.
    fn predict_all(&mut self) -> Result<()> {
        self.queue.clear();
        self.sort_into_cells();
        self.grid.clear();
        for i in 0..self.disks.len() as u32 {
            self.grid.insert(self.disks[i as usize].cell, i);
        }
        for i in 0..self.disks.len() as u32 {
            self.schedule_exit(i);
        }
        for i in 0..self.disks.len() as u32 {
            self.predict_contacts::<false>(i, true)?;
        }
        Ok(())
    }

    /// Find each disk's cell (all at now) and put the records in cell order, row by row (a
    /// cell's disks in their order before).
    fn sort_into_cells(&mut self) {
        let mut cells = Vec::with_capacity(self.disks.len());
        for d in &mut self.disks {
            d.cell = self.grid.locate(d.x, d.y, self.now);
            cells.push(self.grid.index(d.cell) as u32);
        }
        let (mut start, mut order) = (Vec::new(), Vec::new());
        counting_sort(&cells, self.grid.cells(), &mut start, &mut order);
        self.disks = in_order(&self.disks, &order);
        self.ids = in_order(&self.ids, &order);
        self.last_collision = in_order(&self.last_collision, &order);
        self.spins = in_order(&self.spins, &order);
        self.diameters = in_order(&self.diameters, &order);
    }

    /// The next events of disk i (at now): its exit from its cell, and its contacts.
    fn predict<const PLAIN: bool>(&mut self, i: u32) -> Result<()> {
        self.schedule_exit(i);
        self.predict_contacts::<PLAIN>(i, false)
    }

    fn schedule_exit(&mut self, i: u32) {
        let d = &mut self.disks[i as usize];
        let (s, face) = self.grid.exit(d.cell, d.x, d.y, d.u, d.v, self.now);
        d.exit = self.now + s;
        if d.exit < self.period_end {
            self.queue.push(Event::crossing(d.exit, i, face, d.stamp));
        }
    }

    /// Contacts of disk i (at now) with the disks of its stencil (`half`: the half stencil, for
    /// predicting every pair once). Only contacts before both disks leave their cells and
    /// before the period ends are queued: any later one would be stale by then. A time that
    /// overflows to NaN is an error (the pair would pass through each other).
    fn predict_contacts<const PLAIN: bool>(&mut self, i: u32, half: bool) -> Result<()> {
        let (now, end, l) = (self.now, self.period_end, self.params.box_length);
        let inv_l = 1.0 / l;
        let a = self.disks[i as usize];
        // Equal disks touch at 1; disks of several sizes at (d_i + d_j) / 2.
        let diameters = &self.diameters;
        let sized = !PLAIN && !diameters.is_empty();
        let da = if sized { diameters[i as usize] } else { 1.0 };
        let (grid, disks, queue) = (&self.grid, &self.disks, &mut self.queue);
        let (st, found) = (&mut self.stencil, &mut self.found);
        grid.stencil(st, i, a.cell, now, self.cell.offset, half);
        // The contacts to queue, gathered without a branch (whether a pair is queued is a
        // coin toss) and pushed after the search, in the order found.
        let mut n = 0;
        let mut overflow = false;
        for (first, img) in st.lists() {
            let mut j = first;
            while j != NO_DISK {
                let b = &disks[j as usize];
                if j != i {
                    let h = now - b.t;
                    let mut rx = a.x - (b.x + b.u * h + img.shift_x);
                    rx -= l * nearest_integer((rx - img.expect_dx) * inv_l);
                    let ry = a.y - (b.y + b.v * h + img.shift_y);
                    let ub = b.u + img.shift_u;
                    // Lab-frame speeds (up to gamma L / 2): generous, so that a collision
                    // always changes the velocities.
                    let slow = ROUNDING * (a.u.abs() + a.v.abs() + ub.abs() + b.v.abs());
                    let sigma2 = if sized {
                        (0.5 * (da + diameters[j as usize])).powi(2)
                    } else {
                        1.0
                    };
                    let t = now + contact_time(rx, ry, a.u - ub, a.v - b.v, slow, sigma2);
                    found[n] = Event::collision(t, i, j, a.stamp, b.stamp);
                    n += ((t < end) & (t <= a.exit.min(b.exit))) as usize;
                    if n == found.len() {
                        found.iter().for_each(|&e| queue.push(e));
                        n = 0;
                    }
                    overflow |= t.is_nan();
                }
                j = grid.next(j);
            }
        }
        found[..n].iter().for_each(|&e| queue.push(e));
        if overflow {
            return Err(Error::NonFinite {
                step: self.steps,
                disk: self.ids[i as usize] as usize,
            });
        }
        Ok(())
    }
}

impl Stepper for EventSimulation {
    fn step_once(&mut self) -> Result<bool> {
        self.step()
    }
    fn open_batch(&self) -> &BatchStats {
        &self.batch
    }
    fn open_duration(&self) -> f64 {
        self.time() - self.batch_start
    }
}

/// Whether neither disk of `ev` has had an event since it was predicted.
#[inline(always)]
fn current(disks: &[Disk], ev: &Event) -> bool {
    disks[ev.disk as usize].stamp == ev.stamp
        && match ev.kind() {
            Kind::Collision(j) => disks[j as usize].stamp == ev.other_stamp,
            Kind::Crossing(_) => true,
        }
}

/// `values` taken at `order` (nothing from nothing: a scene without spins or sizes).
fn in_order<T: Copy>(values: &[T], order: &[u32]) -> Vec<T> {
    if values.is_empty() {
        return Vec::new();
    }
    order.iter().map(|&k| values[k as usize]).collect()
}

/// The TC time when none is given: [`DEFAULT_TC`] over gamma, or without shear times d over the
/// rms speed of the state (times 1 when nothing moves).
fn default_tc(gamma: f64, state: &DiskState) -> f64 {
    if gamma > 0.0 {
        return DEFAULT_TC / gamma;
    }
    let n = state.len() as f64;
    let ms = (0..state.len())
        .map(|k| state.u[k] * state.u[k] + state.v[k] * state.v[k])
        .sum::<f64>()
        / n;
    if ms > 0.0 && ms.is_finite() {
        DEFAULT_TC / ms.sqrt()
    } else {
        DEFAULT_TC
    }
}

#[cfg(test)]
mod tests;

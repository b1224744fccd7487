//! The overlap method (SPEC section 4): one `Simulation` owns the state and the scratch, and
//! `step` runs the stages in order.

pub mod controller;
pub mod neighbours;
pub mod resolve;

use crate::engine::overlap::controller::DtController;
use crate::engine::overlap::neighbours::NeighbourList;
use crate::engine::overlap::resolve::{resolve, rest_speed, Instants, Outcome};
use crate::engine::run_collisions;
use crate::error::{Error, Result};
use crate::geometry::boundary::LeesEdwards;
use crate::init::initial_state;
use crate::observe::{ObserveSpec, ObserverSums, Observers};
use crate::params::{Correction, Params};
use crate::physics::laws::{ContactLaw, Rough, Smooth, SpringDashpot};
use crate::physics::sums::{BatchStats, CollisionSums};
use crate::state::{is_permutation, relative_inertia, DiskState};
use crate::{parallel_min_disks, team};

/// Disks per chunk of the free-flight pass; partial sums are added in chunk order, so the
/// result does not depend on the thread count.
const CHUNK: usize = 2048;

/// Verlet skin of the neighbour list at area fraction `nu`, in (largest) diameters: about
/// three listed pairs per disk, (1 + skin)^2 = 1.5 / nu, within [0.5, 3]. Dilute scenes get a
/// wide skin (their fast disks would force a rebuild every other step), dense ones a narrow one
/// (their lists would grow long). Measured with `examples/profile_step.rs` (docs/performance.md).
/// In small cells contact + skin stays below 0.45 L, so that a pair has one image in reach.
pub fn skin(nu: f64, box_length: f64, contact: f64) -> f64 {
    let wanted = ((1.5 / nu).sqrt() - 1.0).clamp(0.5, 3.0);
    wanted.min(0.45 * box_length - contact).max(0.05)
}

/// Per-chunk sums of the free flight: sum C_x^2, C_x C_y, C_y^2 and the largest |C|^2, with C
/// the peculiar velocity at mid-flight.
type FlightSums = [f64; 4];
/// One chunk of the free-flight pass: ((x, y), (u, v)), partial sums.
type FlightChunk<'a> = (
    ((&'a mut [f64], &'a mut [f64]), (&'a [f64], &'a [f64])),
    &'a mut FlightSums,
);

/// Everything a run needs to go on bit for bit: the state, the clock, the controller and the
/// open batch (the cell grid and the flight partials are scratch and are rebuilt).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint<L> {
    pub params: Params,
    pub law: L,
    pub cell: LeesEdwards,
    pub state: DiskState,
    pub ids: Vec<u32>,
    pub neighbours: NeighbourList,
    pub controller: DtController,
    pub time: f64,
    pub steps: u64,
    pub total_collisions: u64,
    pub batch: BatchStats,
    pub observers: ObserverSums,
}

impl<L: serde::Serialize + serde::de::DeserializeOwned> Checkpoint<L> {
    const MAGIC: &'static [u8; 8] = b"GSHRcp03";

    /// The bytes of the checkpoint, behind the magic and a tag naming the contact law.
    pub fn to_bytes(&self, tag: u8) -> Vec<u8> {
        let mut out = Self::MAGIC.to_vec();
        out.push(tag);
        out.extend(postcard::to_stdvec(self).expect("plain data serializes"));
        out
    }

    /// The contact-law tag of checkpoint bytes.
    pub fn tag(bytes: &[u8]) -> Result<u8> {
        match bytes.strip_prefix(Self::MAGIC.as_slice()) {
            Some([tag, ..]) => Ok(*tag),
            _ => Err(Error::Checkpoint(
                "not a granshear core state (bad magic)".into(),
            )),
        }
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        Self::tag(bytes)?;
        let body = &bytes[Self::MAGIC.len() + 1..];
        let (cp, rest): (Self, _) =
            postcard::take_from_bytes(body).map_err(|e| Error::Checkpoint(e.to_string()))?;
        if !rest.is_empty() {
            return Err(Error::Checkpoint(format!("{} trailing bytes", rest.len())));
        }
        Ok(cp)
    }
}

/// Impulse passes of one step, at most, with the contact-time correction. At nu = 0.6, e = 0.5
/// (L = 41.63, 32 seeds, tolerance 1%) 3, 4 and 8 passes gave -1.3%, -0.6% and -0.9% from the
/// event-driven stresses (errors 0.25%), and a pass after the fourth costs 1-2% of a step.
pub const CONTACT_TIME_PASSES: usize = 4;

pub struct Simulation<L: ContactLaw = Smooth> {
    params: Params,
    law: L,
    pub cell: LeesEdwards,
    /// Disks in storage order, not wrapped between rebuilds of the neighbour list: read them
    /// through `wrapped_state`.
    pub state: DiskState,
    /// The disk at each storage slot (the storage is re-sorted by cell now and then).
    ids: Vec<u32>,
    neighbours: NeighbourList,
    partials: Vec<FlightSums>,
    controller: DtController,
    time: f64,
    steps: u64,
    total_collisions: u64,
    batch: BatchStats,
    /// What is measured besides the batch sums (nothing unless asked).
    observers: Observers,
    /// The contact-time correction: when each disk last collided (storage order; empty with
    /// the classic rule). Only the present step's entries are read, so it is not checkpointed.
    last_collision: Vec<f64>,
}

impl Simulation<Smooth> {
    /// A smooth-disk scene with its initial state from `params.seed`.
    pub fn new(params: Params) -> Result<Self> {
        let params = params.validate()?;
        let state = initial_state(&params)?;
        let law = Smooth {
            restitution: params.restitution,
            elastic_below: params.elastic_below,
        };
        Self::with_state(params, law, state, 0.0)
    }
}

impl Simulation<Rough> {
    /// A rough-disk scene (Walton's model): friction `mu`, tangential restitution `beta0`;
    /// the disks start spinning with the mean flow's rotation, -gamma / 2.
    pub fn new_rough(params: Params, friction: f64, tangential_restitution: f64) -> Result<Self> {
        let params = params.validate()?;
        let law = Rough::new(params.restitution, friction, tangential_restitution)?;
        let mut state = initial_state(&params)?;
        state.w = vec![-0.5 * params.shear_rate; state.len()];
        Self::with_state(params, law, state, 0.0)
    }
}

impl Simulation<SpringDashpot> {
    /// A soft-disk scene (SPEC section 7): spring-dashpot contacts of duration `contact_time`,
    /// integrated with the fixed step `contact_time / steps_per_contact`.
    pub fn new_soft(params: Params, contact_time: f64, steps_per_contact: f64) -> Result<Self> {
        Self::soft_with_state(params, contact_time, steps_per_contact, None, 0.0)
    }

    /// As `new_soft`, from a given state (or the seed's when `None`) at offset `offset`.
    pub fn soft_with_state(
        params: Params,
        contact_time: f64,
        steps_per_contact: f64,
        state: Option<DiskState>,
        offset: f64,
    ) -> Result<Self> {
        let params = params.validate()?;
        SpringDashpot::check(params.restitution, Some(contact_time), steps_per_contact)?;
        let state = match state {
            Some(s) => s,
            None => initial_state(&params)?,
        };
        let law = SpringDashpot::new(params.restitution, contact_time, steps_per_contact);
        let mut sim = Self::with_state(params, law, state, offset)?;
        sim.controller = DtController::fixed(law.dt);
        Ok(sim)
    }
}

impl<L: ContactLaw> Simulation<L> {
    /// A scene from a given state, with the sliding offset D at `offset` (positions are wrapped
    /// into the cell).
    pub fn with_state(params: Params, law: L, mut state: DiskState, offset: f64) -> Result<Self> {
        let params = params.validate()?;
        let n = state.len();
        state.check_start(L::SPINS, params.box_length, offset)?;
        let mut cell = LeesEdwards::new(params.box_length, params.shear_rate);
        cell.offset = offset;
        crate::geometry::boundary::wrap_state(&cell, &mut state)?;
        let last_collision = match params.correction {
            Correction::ContactTime => vec![f64::NEG_INFINITY; n],
            Correction::Classic => Vec::new(),
        };
        Ok(Self {
            ids: (0..n as u32).collect(),
            neighbours: NeighbourList::new(
                n,
                params.sizes.max_diameter(),
                skin(
                    params.area_fraction,
                    params.box_length,
                    params.sizes.max_diameter(),
                ),
                offset,
            ),
            partials: vec![[0.0; 4]; n.div_ceil(CHUNK)],
            controller: DtController::new(&params, n),
            params,
            law,
            cell,
            state,
            time: 0.0,
            steps: 0,
            total_collisions: 0,
            batch: BatchStats::default(),
            observers: Observers::default(),
            last_collision,
        })
    }

    /// The state to continue from later.
    pub fn checkpoint(&self) -> Checkpoint<L>
    where
        L: Clone,
    {
        Checkpoint {
            params: self.params.clone(),
            law: self.law.clone(),
            cell: self.cell.clone(),
            state: self.state.clone(),
            ids: self.ids.clone(),
            neighbours: self.neighbours.clone(),
            controller: self.controller.clone(),
            time: self.time,
            steps: self.steps,
            total_collisions: self.total_collisions,
            batch: self.batch,
            observers: self.observers.sums(),
        }
    }

    /// Continue from a checkpoint.
    pub fn from_checkpoint(cp: Checkpoint<L>) -> Result<Self> {
        let law = cp.law;
        let n = cp.state.len();
        let fits = cp.ids.len() == n && cp.neighbours.n_disks() == n;
        if !fits || !is_permutation(&cp.ids) {
            return Err(Error::Checkpoint(
                "state and neighbour list do not fit".into(),
            ));
        }
        // `with_state` validates; the stored state (unwrapped between rebuilds) is kept as is.
        let mut sim = Self::with_state(cp.params, law, cp.state.clone(), cp.cell.offset)?;
        sim.state = cp.state;
        sim.cell = cp.cell;
        sim.ids = cp.ids;
        let mut neighbours = cp.neighbours;
        neighbours.restore_scratch()?;
        sim.neighbours = neighbours;
        sim.controller = cp.controller;
        sim.time = cp.time;
        sim.steps = cp.steps;
        sim.total_collisions = cp.total_collisions;
        sim.batch = cp.batch;
        sim.observers = Observers::restore(cp.observers, sim.params.box_length)?;
        Ok(sim)
    }

    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn steps(&self) -> u64 {
        self.steps
    }
    pub fn total_collisions(&self) -> u64 {
        self.total_collisions
    }
    pub fn dt(&self) -> f64 {
        self.controller.dt
    }
    /// Replace the step controller (for example by a fixed step).
    pub fn set_controller(&mut self, controller: DtController) {
        self.controller = controller;
    }

    pub fn controller(&self) -> &DtController {
        &self.controller
    }
    /// The (time, dt) pairs recorded since the last call.
    pub fn take_dt_history(&mut self) -> Vec<[f64; 2]> {
        std::mem::take(&mut self.controller.history)
    }

    /// The sums gathered since the last call, and a fresh batch.
    pub fn take_batch(&mut self) -> BatchStats {
        std::mem::take(&mut self.batch)
    }
    pub fn batch(&self) -> &BatchStats {
        &self.batch
    }

    /// The disks in their own order (0..n), wrapped into the cell.
    pub fn wrapped_state(&self) -> DiskState {
        let n = self.state.len();
        let s = &self.state;
        let mut out = DiskState::new(vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        out.w = vec![0.0; s.w.len()];
        out.d = vec![0.0; s.d.len()];
        for (slot, &id) in self.ids.iter().enumerate() {
            let (mut x, mut y, mut u) = (s.x[slot], s.y[slot], s.u[slot]);
            self.wrap_unwrapped(&mut x, &mut y, &mut u);
            let k = id as usize;
            (out.x[k], out.y[k], out.u[k], out.v[k]) = (x, y, u, s.v[slot]);
            if !s.w.is_empty() {
                out.w[k] = s.w[slot];
            }
            if !s.d.is_empty() {
                out.d[k] = s.d[slot];
            }
        }
        out
    }

    /// Wrap a disk that may lie outside the cell by less than a cell side, using the unwrapped
    /// offset of the neighbour list.
    fn wrap_unwrapped(&self, x: &mut f64, y: &mut f64, u: &mut f64) {
        let mut le = self.cell.clone();
        le.offset = self.neighbours.offset();
        le.wrap(x, y, u);
    }

    /// Measure what `spec` asks for from now on (and nothing else).
    pub fn observe(&mut self, spec: &ObserveSpec) -> Result<()> {
        self.observers = Observers::new(spec, self.params.box_length)?;
        Ok(())
    }

    /// The observers, to take their sums.
    pub fn observers(&mut self) -> &mut Observers {
        &mut self.observers
    }

    /// Heap bytes of the stepper: (those that grow with the disks, those of the cell grid's
    /// cells); observers (spectrum, profile, histograms) are not counted.
    pub fn heap_bytes(&self) -> (usize, usize) {
        let s = &self.state;
        let state = 8 * [&s.x, &s.y, &s.u, &s.v, &s.w, &s.d]
            .iter()
            .map(|v| v.capacity())
            .sum::<usize>();
        let (list, cells) = self.neighbours.heap_bytes();
        let partials = std::mem::size_of::<FlightSums>() * self.partials.capacity();
        (state + 4 * self.ids.capacity() + partials + list, cells)
    }

    /// How often the neighbour list was rebuilt.
    pub fn rebuilds(&self) -> u64 {
        self.neighbours.rebuilds()
    }

    /// Total peculiar momentum sum_i m_i C_i (conserved by flight, wraps and collisions).
    pub fn peculiar_momentum(&self) -> [f64; 2] {
        self.state.peculiar_momentum(&self.cell)
    }

    /// Kinetic energy of the peculiar motion, sum_i m_i |C_i|^2 / 2.
    pub fn peculiar_energy(&self) -> f64 {
        self.state.peculiar_energy(&self.cell)
    }

    /// Step until the batch holds `collisions` collisions or `max_steps` steps were taken;
    /// true when the collision target was reached.
    pub fn run_collisions(&mut self, collisions: u64, max_steps: u64) -> Result<bool> {
        self.run_collisions_until(collisions, max_steps, false)
    }

    /// As `run_collisions`; with `stop_at_zero_offset` it also returns right after a step that
    /// landed on D = 0 (for measurements taken there).
    pub fn run_collisions_until(
        &mut self,
        collisions: u64,
        max_steps: u64,
        stop_at_zero_offset: bool,
    ) -> Result<bool> {
        self.on_team(|s| run_collisions(s, collisions, max_steps, stop_at_zero_offset))
    }

    pub fn run_steps(&mut self, steps: u64) -> Result<()> {
        self.on_team(|s| (0..steps).try_for_each(|_| s.step()))
    }

    /// `f(self)` with the pool's threads as one team for its steps' parallel passes (from
    /// `parallel_min_disks` on; see `team`). Every run of steps goes through here.
    pub(crate) fn on_team<R>(&mut self, f: impl FnOnce(&mut Self) -> R) -> R {
        let parallel = self.state.len() >= parallel_min_disks();
        team::with_team(parallel, || f(self))
    }

    /// One step of the overlap method:
    /// 1. free flight (landing exactly on the next zero of the offset), kinetic sums;
    /// 2. rebuild the neighbour list if a pair could have closed its skin;
    /// 3. find the listed pairs that overlap and approach;
    /// 4. apply their impulses in the fixed contact order, re-checking each approach (with the
    ///    contact-time correction: at their contact instants, in their order, see
    ///    `resolve_contacts`);
    /// 5. record the sums and retune dt.
    pub fn step(&mut self) -> Result<()> {
        let to_zero = self.cell.time_to_zero_offset();
        let lands = to_zero <= self.controller.dt;
        let dt = if lands { to_zero } else { self.controller.dt };
        if lands {
            self.cell.offset = 0.0;
        } else {
            self.cell.advance(dt);
        }
        self.neighbours.advance(&self.cell, dt, lands);
        // Disks of several sizes weigh their kinetic sums by mass (equal disks pay nothing).
        if let Some(p) = self.observers.profile.as_mut() {
            p.add(&self.state, &self.cell, dt);
        }
        let weighted =
            (!self.state.d.is_empty()).then(|| weighted_kinetic(&self.state, &self.cell, dt));
        let mut flight = self.free_flight(dt)?;
        if let Some(w) = weighted {
            flight[..3].copy_from_slice(&w);
        }

        let shear = self.params.shear_rate;
        self.neighbours.note_flight(flight[3].sqrt(), dt, shear);
        if self.neighbours.is_stale() {
            self.neighbours
                .rebuild(&mut self.state, &mut self.ids, &mut self.cell);
        }
        // A constant per law: each instantiation compiles one branch. The contact-time
        // correction keeps receding overlapping pairs too: a later impulse may turn them.
        let corrected = self.params.correction == Correction::ContactTime;
        if L::IMPULSIVE && !corrected {
            (self.neighbours).find_contacts::<true>(&self.state, &self.cell, dt);
        } else {
            (self.neighbours).find_contacts::<false>(&self.state, &self.cell, dt);
        }
        let (pass, detected) = self.resolve_contacts(dt, flight[3].sqrt(), corrected);
        if let (Some(h), Some(seen)) = (self.observers.impacts.as_mut(), &pass.impacts) {
            h.merge(seen);
        }
        let sums = pass.sums;
        if !pass.strips.is_empty() {
            self.add_to_strips(&pass.strips);
        }

        self.time += dt;
        self.steps += 1;
        self.total_collisions += sums.count;
        let b = &mut self.batch;
        b.duration += dt;
        b.steps += 1;
        for ((k, f), c) in b.kinetic.iter_mut().zip(flight).zip(pass.kinetic) {
            *k += dt * f + c;
        }
        b.collisions.add(&sums);
        b.dt_min = b.dt_min.min(dt);
        b.dt_max = b.dt_max.max(dt);
        b.zero_offset_instants += lands as u64;
        if L::SPINS {
            let spin = spin_sums(&self.state, &self.cell);
            for (b, s) in b.spin.iter_mut().zip(spin) {
                *b += dt * s;
            }
        }
        // The fastest disk after the collisions: the flight's, or one that just collided.
        let speed2 = flight[3].max(pass.speed2);
        self.controller
            .after_step(&detected, speed2.sqrt(), shear, self.time);
        if lands {
            // D = 0: the field is exactly periodic; positions are taken modulo L.
            if let Some(spectrum) = self.observers.spectrum.as_mut() {
                // Storage order: the diameters are permuted with the positions.
                spectrum.add_snapshot(&self.state.x, &self.state.y, &self.state.d);
            }
        }
        Ok(())
    }

    /// Step 4: the impulses of the detected contacts, and the sums the controller reads (each
    /// contact's first execution in the first pass). With the contact-time correction the
    /// disks also move (the rest of the step with their new velocities), in the order of
    /// their contact instants; a disk turned by a collision may then reach a disk it was not
    /// overlapping at detection, within the same step: the contacts are found again and the
    /// pass repeated until one executes nothing or [`CONTACT_TIME_PASSES`] have run.
    /// `fastest`: the fastest peculiar speed of the flight (the neighbour list took in dt
    /// times it).
    fn resolve_contacts(
        &mut self,
        dt: f64,
        fastest: f64,
        corrected: bool,
    ) -> (Outcome, CollisionSums) {
        let impacts = self.observers.impacts.is_some();
        let shear = self.params.shear_rate;
        let mut out = self.pass(dt, impacts, corrected, fastest);
        let detected = out.detected;
        if !corrected {
            return (out, detected);
        }
        let rest = rest_speed(fastest, &self.cell);
        for _ in 1..CONTACT_TIME_PASSES {
            let (last, start) = (&self.last_collision, self.time);
            let (list, state, cell) = (&mut self.neighbours, &self.state, &self.cell);
            if !list.find_contacts_around(state, cell, dt, last, start, rest) {
                break;
            }
            let more = self.pass(dt, impacts, corrected, fastest);
            let executed = more.sums.count;
            out = out.merge(more);
            if executed == 0 {
                break;
            }
        }
        // Every disk has flown the step in legs, each no faster than the fastest disk after a
        // collision or in the flight: it went at most dt times that.
        let faster = out.speed2.sqrt() - fastest;
        self.neighbours.note_shift(dt * faster.max(0.0), shear);
        (out, detected)
    }

    /// The profile's share of the corrected disks' remaining flights (see `Outcome::strips`).
    #[inline(never)]
    fn add_to_strips(&mut self, strips: &[(u32, [f64; 5])]) {
        if let Some(p) = self.observers.profile.as_mut() {
            for &(strip, add) in strips {
                for (s, a) in p.sums[strip as usize][1..].iter_mut().zip(add) {
                    *s += a;
                }
            }
        }
    }

    fn pass(&mut self, dt: f64, impacts: bool, corrected: bool, fastest: f64) -> Outcome {
        let instants = corrected.then(|| Instants {
            last: &mut self.last_collision,
            start: self.time,
            strips: self.observers.profile.as_ref().map(|p| p.strips),
        });
        resolve(
            &self.law,
            &self.neighbours,
            &mut self.state,
            &self.cell,
            dt,
            impacts,
            instants,
            fastest,
        )
    }

    /// Move every disk by dt (not wrapped: the neighbour list wraps at its rebuilds) and return
    /// the sums of its peculiar velocity at mid-flight; a non-finite state is an error naming
    /// the disk.
    fn free_flight(&mut self, dt: f64) -> Result<FlightSums> {
        let le = &self.cell;
        let s = &mut self.state;
        let (gamma, half_l) = (le.shear_rate, 0.5 * le.box_length);
        let parallel = s.len() >= parallel_min_disks();
        let mut chunks: Vec<FlightChunk<'_>> = (s.x.chunks_mut(CHUNK))
            .zip(s.y.chunks_mut(CHUNK))
            .zip(s.u.chunks(CHUNK).zip(s.v.chunks(CHUNK)))
            .zip(self.partials.iter_mut())
            .collect();
        team::for_each(parallel, &mut chunks, |_, (((x, y), (u, v)), part)| {
            **part = fly_chunk(x, y, u, v, dt, gamma, half_l);
        });
        drop(chunks);
        let mut total = [0.0; 4];
        for p in &self.partials {
            total[0] += p[0];
            total[1] += p[1];
            total[2] += p[2];
            total[3] = total[3].max(p[3]);
        }
        if !(total[0] + total[2]).is_finite() {
            let disk = (0..s.len())
                .find(|&k| {
                    ![s.x[k], s.y[k], s.u[k], s.v[k]]
                        .iter()
                        .all(|c| c.is_finite())
                })
                .unwrap_or(0);
            return Err(Error::NonFinite {
                step: self.steps,
                disk,
            });
        }
        Ok(total)
    }
}

/// sum_i m_i C_i C_i ([xx, xy, yy]) at mid-flight, before the flight of `dt`.
fn weighted_kinetic(s: &DiskState, le: &LeesEdwards, dt: f64) -> [f64; 3] {
    let mut acc = [0.0; 3];
    for k in 0..s.len() {
        let m = s.mass(k);
        let cx = s.u[k] - le.stream_velocity(s.y[k] + 0.5 * dt * s.v[k]);
        let cy = s.v[k];
        acc[0] += m * cx * cx;
        acc[1] += m * cx * cy;
        acc[2] += m * cy * cy;
    }
    acc
}

/// Sums over disks of r w, r w^2, r C_x w, r C_y w (rough disks; r the relative inertia),
/// after the step's collisions.
fn spin_sums(s: &DiskState, le: &LeesEdwards) -> [f64; 4] {
    let mut acc = [0.0; 4];
    for k in 0..s.len() {
        let w = s.w[k];
        let cx = s.u[k] - le.stream_velocity(s.y[k]);
        // Disks of several sizes weigh by their inertia relative to a disk of diameter 1.
        let r = relative_inertia(&s.d, k);
        acc[0] += r * w;
        acc[1] += r * w * w;
        acc[2] += r * cx * w;
        acc[3] += r * s.v[k] * w;
    }
    acc
}

/// Free flight of one chunk: see `Simulation::free_flight`. The sums run in `LANES`
/// interleaved lanes (disk k in lane k % LANES) added up at the end, and the maximum is taken
/// by comparison, so the loop vectorises; the order of additions is fixed by the chunk alone.
#[inline]
fn fly_chunk(
    x: &mut [f64],
    y: &mut [f64],
    u: &[f64],
    v: &[f64],
    dt: f64,
    gamma: f64,
    half_l: f64,
) -> FlightSums {
    const LANES: usize = 4;
    let n = x.len();
    assert!(y.len() == n && u.len() == n && v.len() == n);
    let mut acc = [[0.0; LANES]; 4];
    // LANES disks at once (lane l takes disks l, l + LANES, ...): fixed-length groups, which
    // the compiler turns into vector instructions; the rest of the chunk fills lanes 0, 1, ..
    let mut group = |x: &mut [f64], y: &mut [f64], u: &[f64], v: &[f64]| {
        for l in 0..x.len() {
            let cx = u[l] - gamma * (y[l] + 0.5 * dt * v[l] - half_l);
            let cy = v[l];
            acc[0][l] += cx * cx;
            acc[1][l] += cx * cy;
            acc[2][l] += cy * cy;
            let c2 = cx * cx + cy * cy;
            acc[3][l] = if c2 > acc[3][l] { c2 } else { acc[3][l] };
            x[l] += dt * u[l];
            y[l] += dt * v[l];
        }
    };
    let whole = n - n % LANES;
    let (xs, ys) = (
        x[..whole].chunks_exact_mut(LANES),
        y[..whole].chunks_exact_mut(LANES),
    );
    let (us, vs) = (
        u[..whole].chunks_exact(LANES),
        v[..whole].chunks_exact(LANES),
    );
    for (((xg, yg), ug), vg) in xs.zip(ys).zip(us).zip(vs) {
        let (xg, yg): (&mut [f64; LANES], &mut [f64; LANES]) =
            (xg.try_into().unwrap(), yg.try_into().unwrap());
        let (ug, vg): (&[f64; LANES], &[f64; LANES]) =
            (ug.try_into().unwrap(), vg.try_into().unwrap());
        group(xg, yg, ug, vg);
    }
    group(&mut x[whole..], &mut y[whole..], &u[whole..], &v[whole..]);
    let sum = |a: [f64; LANES]| (a[0] + a[1]) + (a[2] + a[3]);
    let max = |a: [f64; LANES]| a[0].max(a[1]).max(a[2].max(a[3]));
    [sum(acc[0]), sum(acc[1]), sum(acc[2]), max(acc[3])]
}

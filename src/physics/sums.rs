//! What a batch of steps adds up to: the raw sums behind the stresses and the run's diagnostics.
//! Python turns them into averages and error bars.

use crate::geometry::contact::Contact;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BatchStats {
    /// Simulated time covered.
    pub duration: f64,
    pub steps: u64,
    /// Time integral of sum_i C_i C_i: [xx, xy, yy].
    pub kinetic: [f64; 3],
    pub collisions: CollisionSums,
    pub dt_min: f64,
    pub dt_max: f64,
    /// Instants with the offset exactly zero that were reached.
    pub zero_offset_instants: u64,
    /// Rough disks: time integrals of sum_i r_i w_i, r_i w_i^2, r_i C_x w_i, r_i C_y w_i, with
    /// r_i = I_i / I(d = 1) = d_i^4 the relative inertia (1 for equal disks).
    #[serde(default)]
    pub spin: [f64; 4],
}

impl std::ops::Add for BatchStats {
    type Output = BatchStats;

    /// The sums of two batches taken one after the other.
    fn add(self, o: BatchStats) -> BatchStats {
        let mut out = self;
        out.duration += o.duration;
        out.steps += o.steps;
        for (a, b) in out.kinetic.iter_mut().zip(o.kinetic) {
            *a += b;
        }
        out.collisions.add(&o.collisions);
        out.dt_min = out.dt_min.min(o.dt_min);
        out.dt_max = out.dt_max.max(o.dt_max);
        out.zero_offset_instants += o.zero_offset_instants;
        for (a, b) in out.spin.iter_mut().zip(o.spin) {
            *a += b;
        }
        out
    }
}

impl Default for BatchStats {
    fn default() -> Self {
        Self {
            duration: 0.0,
            steps: 0,
            kinetic: [0.0; 3],
            collisions: CollisionSums::default(),
            dt_min: f64::INFINITY,
            dt_max: 0.0,
            zero_offset_instants: 0,
            spin: [0.0; 4],
        }
    }
}

/// What the collisions of one step (or of a batch of steps) add up to.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CollisionSums {
    /// Collisions executed.
    pub count: u64,
    /// Of which first contacts.
    pub first: u64,
    /// Sum of r_ij (x) P_i over collisions: [11, 12, 21, 22], pressure-like sign.
    pub impulse_moment: [f64; 4],
    /// Sum of the overlaps d - |r_ij| at detection, over all and over first contacts.
    pub overlap_all: f64,
    pub overlap_first: f64,
    pub overlap_max: f64,
    /// Sum of the normal approach speeds g . k (impact velocities).
    pub impact_speed: f64,
}

impl CollisionSums {
    /// Take in one executed impulsive collision: its moment r_ij (x) P_i ([11, 12, 21, 22]) and
    /// its normal approach speed.
    #[inline]
    pub fn record(&mut self, c: &Contact, moment: [f64; 4], approach: f64) {
        for (m, add) in self.impulse_moment.iter_mut().zip(moment) {
            *m += add;
        }
        self.count += 1;
        self.first += c.first as u64;
        self.overlap_all += c.overlap;
        if c.first {
            self.overlap_first += c.overlap;
        }
        self.overlap_max = self.overlap_max.max(c.overlap);
        self.impact_speed += approach;
    }

    pub fn add(&mut self, o: &CollisionSums) {
        self.count += o.count;
        self.first += o.first;
        for k in 0..4 {
            self.impulse_moment[k] += o.impulse_moment[k];
        }
        self.overlap_all += o.overlap_all;
        self.overlap_first += o.overlap_first;
        self.overlap_max = self.overlap_max.max(o.overlap_max);
        self.impact_speed += o.impact_speed;
    }
}

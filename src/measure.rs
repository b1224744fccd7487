//! What a batch of steps adds up to: the raw sums behind the stresses and the run's diagnostics.
//! Python turns them into averages and error bars.

use crate::collision::CollisionSums;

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
    /// Rough disks: time integrals of sum_i w_i, w_i^2, C_x w_i, C_y w_i.
    #[serde(default)]
    pub spin: [f64; 4],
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

/// Counts in logarithmic bins: bin k holds values in [lo 10^(k/per_decade), lo 10^((k+1)/per_decade)).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LogHistogram {
    pub lo: f64,
    pub per_decade: u32,
    /// Below `lo`, the bins, above the last bin.
    pub under: u64,
    pub counts: Vec<u64>,
    pub over: u64,
}

impl LogHistogram {
    /// Impact speeds in gamma d: 1e-6 to 1e4, 20 bins a decade.
    pub fn impact_speeds() -> Self {
        Self {
            lo: 1e-6,
            per_decade: 20,
            under: 0,
            counts: vec![0; 200],
            over: 0,
        }
    }

    /// Add the counts of another histogram of the same bins.
    pub fn merge(&mut self, o: &LogHistogram) {
        debug_assert!(self.lo == o.lo && self.counts.len() == o.counts.len());
        self.under += o.under;
        self.over += o.over;
        for (c, a) in self.counts.iter_mut().zip(&o.counts) {
            *c += a;
        }
    }

    #[inline]
    pub fn add(&mut self, value: f64) {
        if value.is_nan() || value < self.lo {
            self.under += 1;
            return;
        }
        let k = ((value / self.lo).log10() * self.per_decade as f64) as usize;
        match self.counts.get_mut(k) {
            Some(c) => *c += 1,
            None => self.over += 1,
        }
    }
}

/// Time integrals over strips of the cell (in y) of the disk count and of sums of the peculiar
/// velocity C (against the imposed profile) and its products: per strip
/// [count, C_x, C_y, C_x C_x, C_x C_y, C_y C_y], times dt. They give the measured mean-velocity
/// profile and the kinetic stress against it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StripSums {
    pub strips: usize,
    pub sums: Vec<[f64; 6]>,
}

impl StripSums {
    pub fn new(strips: usize) -> Self {
        Self {
            strips,
            sums: vec![[0.0; 6]; strips],
        }
    }

    /// Add one flight of `dt`: each disk's C at mid-flight, in the strip of its mid-flight y.
    pub fn add(&mut self, s: &crate::state::DiskState, le: &crate::boundary::LeesEdwards, dt: f64) {
        let (l, n) = (le.box_length, self.strips);
        for k in 0..s.len() {
            let y = s.y[k] + 0.5 * dt * s.v[k];
            let cx = s.u[k] - le.stream_velocity(y);
            let cy = s.v[k];
            let strip =
                ((crate::boundary::wrap_coordinate(y, l) / l * n as f64) as usize).min(n - 1);
            let m = s.mass(k);
            let b = &mut self.sums[strip];
            b[0] += dt * m;
            b[1] += dt * m * cx;
            b[2] += dt * m * cy;
            b[3] += dt * m * cx * cx;
            b[4] += dt * m * cx * cy;
            b[5] += dt * m * cy * cy;
        }
    }
}

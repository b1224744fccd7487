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

//! The damped step controller of the overlap method (SPEC section 4): it holds the mean overlap
//! of detected collisions at `tolerance * d`, changing dt by at most a factor 2 per retune.

use crate::params::{OverlapRule, Params};
use crate::physics::sums::CollisionSums;

/// Fastest relative displacement per step, in d, that the safety cap allows.
const MAX_STEP_DISPLACEMENT: f64 = 0.5;

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct DtController {
    /// The present step.
    pub dt: f64,
    tolerance: f64,
    rule: OverlapRule,
    floor: f64,
    min_window: u64,
    window: CollisionSums,
    window_steps: u64,
    /// The last step the first-contact rule asked for (kept through windows without any).
    first_target: Option<f64>,
    /// (time, dt) after every retune.
    pub history: Vec<[f64; 2]>,
    /// Retunes in total, and how many of them the first-contact floor or the speed cap bound.
    pub retunes: u64,
    pub floor_bound: u64,
    pub cap_bound: u64,
    /// A fixed step (soft disks): never retuned.
    fixed: bool,
}

impl DtController {
    pub fn new(params: &Params, n_disks: usize) -> Self {
        let speed = 4.0 * params.initial_fluctuation + params.shear_rate;
        let dt = if speed > 0.0 {
            2.0 * params.tolerance / speed
        } else {
            1.0
        };
        Self {
            dt,
            tolerance: params.tolerance,
            rule: params.overlap_rule,
            floor: params.dt_floor,
            min_window: (n_disks as u64 / 2).max(256),
            window: CollisionSums::default(),
            window_steps: 0,
            first_target: None,
            history: Vec::new(),
            retunes: 0,
            floor_bound: 0,
            cap_bound: 0,
            fixed: false,
        }
    }

    /// A step that stays `dt` (the soft-disk strategy's).
    pub fn fixed(dt: f64) -> Self {
        Self {
            dt,
            min_window: u64::MAX,
            fixed: true,
            ..Self::new(&Params::new(0.5, 0.5, 10.0), 0)
        }
    }

    /// The step that would bring a window's mean overlap to the tolerance (overlaps of first
    /// contacts grow in proportion to dt), not yet damped.
    fn target(&self, overlap_sum: f64, count: u64) -> f64 {
        if count == 0 {
            return self.dt;
        }
        let mean = overlap_sum / count as f64;
        if mean > 0.0 {
            self.dt * self.tolerance / mean
        } else {
            2.0 * self.dt
        }
    }

    /// Take in the collisions of one step; retune when enough have been seen. `speed_max` is the
    /// largest peculiar speed after the step; `shear` the velocity difference gamma d across a
    /// contact.
    pub fn after_step(&mut self, step: &CollisionSums, speed_max: f64, shear: f64, time: f64) {
        if self.fixed {
            return;
        }
        self.window.add(step);
        self.window_steps += 1;
        // The speed cap holds at every step, not only at retunes: a collision can speed a disk
        // up long before the next retune.
        let relative_speed = 2.0 * speed_max + shear;
        if relative_speed > 0.0 && self.dt * relative_speed > MAX_STEP_DISPLACEMENT {
            self.cap_bound += 1;
            self.dt = MAX_STEP_DISPLACEMENT / relative_speed;
        }
        let w = &self.window;
        let due = w.count >= self.min_window
            || (self.window_steps >= 200 && w.count >= 16)
            || self.window_steps >= 2000;
        if !due {
            return;
        }
        let target = if w.count == 0 {
            2.0 * self.dt
        } else {
            let first = if w.first > 0 {
                let t = self.target(w.overlap_first, w.first);
                self.first_target = Some(t);
                t
            } else {
                self.first_target.unwrap_or(self.dt)
            };
            let rule = match self.rule {
                OverlapRule::All => self.target(w.overlap_all, w.count),
                OverlapRule::First => first,
            };
            // Repeat contacts keep their overlap however small dt is: without this floor the
            // literal rule could drive dt to zero.
            if rule < self.floor * first {
                self.floor_bound += 1;
                self.floor * first
            } else {
                rule
            }
        };
        let mut dt = target.clamp(0.5 * self.dt, 2.0 * self.dt);
        let relative_speed = 2.0 * speed_max + shear;
        if relative_speed > 0.0 && dt * relative_speed > MAX_STEP_DISPLACEMENT {
            self.cap_bound += 1;
            dt = MAX_STEP_DISPLACEMENT / relative_speed;
        }
        self.dt = dt;
        self.retunes += 1;
        self.history.push([time, dt]);
        self.window = CollisionSums::default();
        self.window_steps = 0;
    }
}

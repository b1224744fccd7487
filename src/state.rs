//! Disk state as a structure of arrays (f64). Velocities are lab-frame.

#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct DiskState {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Angular velocities: only rough disks have them (empty otherwise).
    #[serde(default)]
    pub w: Vec<f64>,
}

impl DiskState {
    /// Positions and velocities; no spins.
    pub fn new(x: Vec<f64>, y: Vec<f64>, u: Vec<f64>, v: Vec<f64>) -> Self {
        Self {
            x,
            y,
            u,
            v,
            w: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

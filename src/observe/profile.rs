//! Strip sums of the measured velocity profile.

/// Time integrals over strips of the cell (in y) of the disk count and of sums of the peculiar
/// velocity C (against the imposed profile) and its products: per strip
/// [count, C_x, C_y, C_x C_x, C_x C_y, C_y C_y], times dt. They give the measured mean-velocity
/// profile and the kinetic stress against it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StripSums {
    pub strips: usize,
    pub sums: Vec<[f64; 6]>,
}

/// The strip of `strips` equal ones across a cell of side `l` that holds height y (wrapped
/// into the cell).
#[inline]
pub fn strip_of(y: f64, l: f64, strips: usize) -> usize {
    let y = crate::geometry::boundary::wrap_coordinate(y, l);
    ((y / l * strips as f64) as usize).min(strips - 1)
}

impl StripSums {
    pub fn new(strips: usize) -> Self {
        Self {
            strips,
            sums: vec![[0.0; 6]; strips],
        }
    }

    /// Add one flight of `dt`: each disk's C at mid-flight, in the strip of its mid-flight y.
    pub fn add(
        &mut self,
        s: &crate::state::DiskState,
        le: &crate::geometry::boundary::LeesEdwards,
        dt: f64,
    ) {
        let (l, n) = (le.box_length, self.strips);
        for k in 0..s.len() {
            let y = s.y[k] + 0.5 * dt * s.v[k];
            let cx = s.u[k] - le.stream_velocity(y);
            let cy = s.v[k];
            let strip = strip_of(y, l, n);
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

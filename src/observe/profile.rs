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
            let strip = ((crate::geometry::boundary::wrap_coordinate(y, l) / l * n as f64)
                as usize)
                .min(n - 1);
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

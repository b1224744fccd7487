//! Memory of the stepper (issue 7's target): at most 100 bytes a disk plus the cell grid, as
//! counted by `Simulation::heap_bytes` (capacities of its arrays; observers not included).

use granshear::{Params, Simulation};

#[test]
fn the_stepper_needs_at_most_100_bytes_a_disk_plus_the_grid() {
    for nu in [0.1, 0.3, 0.6] {
        let l = (50_000.0 * std::f64::consts::FRAC_PI_4 / nu).sqrt();
        let mut sim = Simulation::new(Params::new(nu, 0.5, l)).unwrap();
        sim.run_steps(200).unwrap();
        let (per_disk, grid) = sim.heap_bytes();
        let j = sim.state.len() as f64;
        assert!(
            per_disk as f64 / j <= 100.0,
            "nu = {nu}: {} B a disk",
            per_disk as f64 / j
        );
        assert!(
            grid as f64 / j <= 4.0 * 8.0 + 1.0,
            "nu = {nu}: grid {grid} B"
        );
    }
}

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

/// The event strategy's memory as docs/performance.md states it ("Memory", J = 1e3 to 1e5:
/// 154-157, 138-144 and 206-213 bytes a disk at nu = 0.1, 0.3, 0.6), with some room: the disks,
/// cell links and ids 80 bytes a disk, the queue of predicted events (stale ones included), the
/// grid.
/// The same over a long run, where the neighbour list's rows would keep the room of their
/// largest count ever (before `RowPairs::trim`: 108 bytes a disk after these 4,000 steps at
/// nu = 0.1, 117 after 20,000; with it 94-96 throughout).
#[test]
fn the_stepper_stays_within_100_bytes_a_disk_over_a_long_run() {
    let (nu, j) = (0.1, 10_000.0);
    let l = (j * std::f64::consts::FRAC_PI_4 / nu).sqrt();
    let mut sim = Simulation::new(Params::new(nu, 0.5, l)).unwrap();
    for _ in 0..4 {
        sim.run_steps(1_000).unwrap();
        let per_disk = sim.heap_bytes().0 as f64 / sim.state.len() as f64;
        assert!(
            per_disk <= 100.0,
            "{} steps: {per_disk} B a disk",
            sim.steps()
        );
    }
}

#[test]
fn the_event_strategy_holds_its_stated_bytes_a_disk() {
    use granshear::engine::event::EventSimulation;
    for (nu, most) in [(0.1, 170.0), (0.3, 155.0), (0.6, 215.0)] {
        let l = (10_000.0 * std::f64::consts::FRAC_PI_4 / nu).sqrt();
        let mut sim = EventSimulation::new(Params::new(nu, 0.5, l), None).unwrap();
        let n = sim.n_disks() as u64;
        sim.run_collisions(10 * n, u64::MAX).unwrap();
        let (disks, queue, grid) = sim.heap_bytes();
        let j = n as f64;
        assert!(disks as f64 / j <= 80.0, "nu = {nu}: disks {disks} B");
        let all = (disks + queue + grid) as f64 / j;
        assert!(all <= most, "nu = {nu}: {all} B a disk");
    }
}

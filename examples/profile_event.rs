//! The event-driven strategy's rate and memory: `cargo run --release --example
//! profile_event -- NU L COLLISIONS_PER_DISK`. Prints collisions per second (after 20
//! collisions per disk of start-up) and the heap bytes a disk: the disks and their cell links,
//! the queue of predicted events (stale ones included; it is emptied at every zero of the
//! offset, so its largest size over the run is given), and the grid's cells.
use granshear::engine::event::EventSimulation;
use granshear::Params;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let nu: f64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.3);
    let l: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(162.4);
    let per_disk: u64 = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(20);
    let mut sim = EventSimulation::new(Params::new(nu, 0.5, l), None).unwrap();
    let n = sim.n_disks() as u64;
    sim.run_collisions(20 * n, u64::MAX).unwrap();
    sim.take_batch();
    let (mut most_queued, mut most_queue_bytes) = (0usize, 0usize);
    let t = std::time::Instant::now();
    let chunk = (per_disk * n / 2 / 100).max(1);
    let mut done = 0;
    while done < per_disk * n / 2 {
        done += chunk; // the batch's count, since the take above
        sim.run_collisions(done, u64::MAX).unwrap();
        most_queued = most_queued.max(sim.queued_events());
        most_queue_bytes = most_queue_bytes.max(sim.heap_bytes().1);
    }
    let rate = done as f64 / t.elapsed().as_secs_f64() / 1e6;
    let (disks, _, cells) = sim.heap_bytes();
    let j = n as f64;
    println!(
        "J = {n}, {rate:.3} M collisions/s; heap a disk: {:.1} B disks, {:.1} B queue (at most \
         {:.1} events a disk pending), {:.1} B grid",
        disks as f64 / j,
        most_queue_bytes as f64 / j,
        most_queued as f64 / j,
        cells as f64 / j
    );
}

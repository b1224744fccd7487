//! Step a scene for profiling: `cargo run --release --example profile_step -- NU L STEPS
//! [RULE [DT [E]]]`: `RULE` is `classic` or `contact_time` (the contact-time correction), `DT` a
//! fixed step (else the controller's), `E` the restitution (0.5).
//! `GS_PARALLEL_MIN_DISKS=N` sets the number of disks from which on the passes run in parallel.
//! Prints disk-steps per second of wall time and of process CPU time (the latter is steadier
//! on a shared machine: time spent descheduled does not count).
use granshear::{Correction, Params, Simulation};

/// User + system CPU time of this process, in seconds (Linux; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are the 14th and 15th.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|s| s.parse().ok())
        .collect();
    f.iter().sum::<f64>() / 100.0
}

/// Resident memory of this process now, in bytes (Linux; 0 elsewhere).
fn resident_bytes() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb * 1024.0)
}

fn main() {
    if let Some(n) = std::env::var("GS_PARALLEL_MIN_DISKS")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        granshear::set_parallel_min_disks(n);
    }
    let a: Vec<String> = std::env::args().collect();
    let nu = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.3);
    let l = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(166.53);
    let steps = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let e = a.get(6).and_then(|s| s.parse().ok()).unwrap_or(0.5);
    let mut params = Params::new(nu, e, l);
    if a.get(4).map(String::as_str) == Some("contact_time") {
        params.correction = Correction::ContactTime;
    }
    let mut sim = Simulation::new(params).expect("valid scene");
    if let Some(dt) = a.get(5).and_then(|s| s.parse().ok()) {
        sim.set_controller(granshear::engine::overlap::controller::DtController::fixed(
            dt,
        ));
    }
    // As the Python binding runs: the whole loop on a worker of the pool
    // (RAYON_NUM_THREADS threads).
    let pool = rayon::ThreadPoolBuilder::new()
        .build()
        .expect("a thread pool");
    pool.install(|| sim.run_steps(steps)).expect("finite state");
    let (t, c) = (std::time::Instant::now(), cpu_seconds());
    pool.install(|| sim.run_steps(steps)).expect("finite state");
    let (w, cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
    let work = (steps * sim.state.len() as u64) as f64 / 1e6;
    println!(
        "J = {}, {:.1} M disk-steps/s wall, {:.1} M per CPU second, {} rebuilds in {} steps, \
         resident {:.1} MB, heap {:.1} B per disk + grid {:.1} B per disk",
        sim.state.len(),
        work / w,
        work / cpu,
        sim.rebuilds(),
        sim.steps(),
        resident_bytes() / 1e6,
        sim.heap_bytes().0 as f64 / sim.state.len() as f64,
        sim.heap_bytes().1 as f64 / sim.state.len() as f64,
    );
    eprintln!(
        "dt {}, {:.3} collisions a disk-step",
        sim.dt(),
        sim.total_collisions() as f64 / (sim.steps() * sim.state.len() as u64) as f64
    );
}

//! Frame-time log of the whole app (`egui_kittest`, wgpu on whatever adapter
//! wgpu picks) while a run animates: the time each frame spends in the
//! app's own code (`logic` and `ui`: applying the worker's updates, the
//! scene, the panels), as [`HexfleetApp::frame_times`] logs it. The worker
//! plans on its own thread meanwhile; egui's tessellation and the GPU are
//! not counted.
//!
//! `cargo bench --bench ui_frames` runs 100k and 1M cells, 16 UAVs, cluster
//! and balanced, animated at the panel's fastest rate (5,000 steps/s), and
//! prints the median, 99th percentile and longest frame, and how many frames
//! went over 8 ms. In test mode (`cargo test --benches`) it runs 10k cells
//! for a few frames, to prove it runs.

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use hexfleet_app::HexfleetApp;
use hexfleet_app::app::Startup;
use hexfleet_core::{Method, Scenario};

/// The animation rate: the fastest the panel's slider allows.
const STEPS_PER_SECOND: f64 = 5000.0;

fn harness() -> Harness<'static, HexfleetApp> {
    Harness::builder()
        .with_size([1280.0, 800.0])
        .wgpu()
        .build_eframe(|cc| HexfleetApp::with_startup(cc, Startup::offline()))
}

/// Logs `frames` frames of an animated run of about `cells` cells.
fn log(cells: usize, method: Method, frames: usize) -> Vec<Duration> {
    let mut h = harness();
    let deadline = Instant::now() + Duration::from_mins(2);
    while !h.state().is_idle() {
        h.step();
        assert!(Instant::now() < deadline, "the opening plan did not finish");
    }
    // A square with `cells` cells at r = 20 m (a cell covers 1.5·√3·r²·(4/3)… ≈ 1039 m²).
    let side = (cells as f64 * 1039.2).sqrt();
    let scenario = Scenario { length_m: side, width_m: side, uavs: 16, method, ..Scenario::default() };
    h.state_mut().plan_scenario(scenario, Some(STEPS_PER_SECOND));
    h.step();
    h.state_mut().clear_frame_times();
    for _ in 0..frames {
        h.step();
    }
    assert!(!h.state().is_idle(), "the run ended within the logged frames");
    h.state().frame_times()
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let runs: &[(usize, Method, usize)] = if bench {
        &[
            (100_000, Method::Cluster, 300),
            (100_000, Method::Balanced, 300),
            (1_000_000, Method::Cluster, 300),
            (1_000_000, Method::Balanced, 300),
        ]
    } else {
        &[(10_000, Method::Cluster, 5)]
    };
    println!(
        "{:>9} {:>9} {:>6} {:>9} {:>9} {:>9} {:>7}",
        "cells", "method", "passes", "median", "p99", "longest", ">8 ms"
    );
    for &(cells, method, frames) in runs {
        let mut times = log(cells, method, frames);
        // egui may run a frame in two passes: each is logged.
        assert!(times.len() >= frames, "{} passes logged for {frames} frames", times.len());
        times.sort_unstable();
        let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
        let over = times.iter().filter(|t| ms(**t) > 8.0).count();
        println!(
            "{cells:>9} {:>9} {:>6} {:>6.2} ms {:>6.2} ms {:>6.2} ms {over:>7}",
            format!("{method:?}").to_lowercase(),
            times.len(),
            ms(at(0.5)),
            ms(at(0.99)),
            ms(at(1.0)),
        );
    }
}

//! Frame time of the map renderer at 1k, 10k, 100k and 1M cells, offscreen
//! on whatever adapter wgpu picks (lavapipe on a machine without a GPU),
//! with the cells drawn both ways: instanced hexagons and the lattice pass.
//! The tours are drawn at the level of detail the view picks (as the app).
//!
//! One iteration is one frame: the view uniform is written and the scene
//! drawn into a 1280 × 800 target at "fit", then the GPU is waited for. The
//! buffers are uploaded once, as in the app.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec2;
use hexfleet_app::render::offscreen::{FORMAT, Offscreen};
use hexfleet_app::render::pipeline::MapRenderer;
use hexfleet_app::render::scene::{CellMode, MapView, Scene, SceneInput};
use hexfleet_core::assign::UavId;
use hexfleet_core::{Grid, GridSpec, Layout};

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 800;
const UAVS: usize = 16;

/// A scene of a square area with about `cells` cells, owned by angular
/// sector around the centre, each UAV's tour sweeping its cells row by row,
/// back and forth (as a real tour, nearly every leg joins neighbours; far
/// views draw those in the lattice pass).
fn scene(cells: usize, mode: CellMode) -> Scene {
    let side = (cells as f64 * 3f64.sqrt() * 20.0 * 30.0).sqrt();
    let grid = Grid::new(&GridSpec { length_m: side, width_m: side, radius_m: 20.0, layout: Layout::Paper })
        .expect("valid benchmark grid");
    let sink = grid.default_sink();
    let centre = grid.centre(sink);
    let owner: Vec<Option<UavId>> = (0..grid.len() as u32)
        .map(|c| {
            (c != sink).then(|| {
                let v = grid.centre(c) - centre;
                let angle = v.y.atan2(v.x) + std::f64::consts::PI;
                ((angle / std::f64::consts::TAU * UAVS as f64) as usize).min(UAVS - 1) as UavId
            })
        })
        .collect();
    let mut tours = vec![vec![sink]; UAVS];
    for k in 0..grid.row_count() as i32 {
        let row = grid.row_cells(grid.first_row() + k);
        let cells: Vec<u32> = if k % 2 == 0 { row.collect() } else { row.rev().collect() };
        for c in cells {
            if let Some(u) = owner[c as usize] {
                tours[u as usize].push(c);
            }
        }
    }
    let starts: Vec<u32> = tours.iter().filter_map(|t| t.get(1).copied()).collect();
    Scene::build_with(
        &SceneInput {
            centres: grid.centres(),
            owner: &owner,
            sink,
            starts: &starts,
            tours: &tours,
            sorties: &[],
            area_m: DVec2::splat(side),
            radius_m: 20.0,
            grid: Some(&grid),
        },
        // Each scene its own version, so the renderer uploads each one.
        cells as u64 + u64::from(mode == CellMode::Lattice),
        mode,
    )
}

fn frame_times(c: &mut Criterion) {
    let gpu = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    eprintln!("adapter: {:?}", gpu.adapter.get_info());
    let mut renderer = MapRenderer::new(&gpu.device, FORMAT, 1);
    let target = Offscreen::new(&gpu.device, WIDTH, HEIGHT);
    let mut group = c.benchmark_group("frame");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(4));
    for cells in [1_000, 10_000, 100_000, 1_000_000] {
        for (name, mode) in [("instanced", CellMode::Instanced), ("lattice", CellMode::Lattice)] {
            let scene = scene(cells, mode);
            let side = f64::from(scene.segments[1].a_m[0]);
            let size = DVec2::new(f64::from(WIDTH), f64::from(HEIGHT));
            let view = MapView::fit(DVec2::ZERO, DVec2::splat(side), size).uniform(size, 1.0, scene.hex_radius_m);
            assert!(renderer.upload_scene(&gpu.device, &gpu.queue, &scene));
            renderer.set_view(&gpu.queue, &view);
            let tour_segments: usize = scene.tours.iter().map(|t| t.levels[0].1 as usize).sum();
            eprintln!(
                "{cells} cells, {name}: {} cell instances, {tour_segments} tour segments, {} drawn at fit{}",
                scene.cells.len(),
                renderer.tour_segments_drawn(),
                if renderer.tour_links() { " (the rest as lattice links)" } else { "" }
            );
            group.bench_with_input(BenchmarkId::new(name, cells), &scene, |b, scene| {
                b.iter(|| {
                    target
                        .render(&gpu.device, &gpu.queue, &mut renderer, black_box(scene), &view)
                        .expect("frame rendered");
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, frame_times);
criterion_main!(benches);

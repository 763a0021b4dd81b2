//! The whole app under `egui_kittest` with the wgpu renderer: edit through the
//! UI, wait for the worker, check the plan, snapshot the window.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

mod common;

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use hexfleet_app::HexfleetApp;

fn harness() -> Harness<'static, HexfleetApp> {
    // The test GPU must exist: build it first so a missing adapter fails loudly.
    let _ = common::gpu();
    Harness::builder().with_size([1280.0, 800.0]).wgpu().build_eframe(|cc| HexfleetApp::new(cc))
}

/// Steps the UI until the worker has delivered the plan of the current scenario.
fn wait_for_plan(h: &mut Harness<'static, HexfleetApp>) {
    let deadline = Instant::now() + Duration::from_mins(1);
    loop {
        h.step();
        if h.state().is_idle() {
            break;
        }
        assert!(Instant::now() < deadline, "the worker did not finish");
        std::thread::sleep(Duration::from_millis(2));
    }
    // A few more frames to settle the layout (fit to area, plots).
    h.run_steps(4);
}

fn assert_complete(app: &HexfleetApp, uavs: usize, sink: u32) {
    let plan = app.plan().expect("a plan");
    assert_eq!(plan.scenario.uavs, uavs);
    assert_eq!(plan.tours.len(), uavs);
    assert_eq!(plan.sink, sink);
    for (cell, owner) in plan.owner.iter().enumerate() {
        assert_eq!(owner.is_none(), cell as u32 == sink, "cell {cell}");
    }
    assert!(plan.check().is_ok());
}

#[test]
fn opens_on_the_papers_300m_scenario_already_planned() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let app = h.state();
    assert_eq!(app.scenario().length_m, 300.0);
    assert_complete(app, 4, 46);
    assert_eq!(app.plan().unwrap().starts, vec![37, 38, 54, 55]);
    // Planning times vary from run to run: keep them out of the image.
    h.state_mut().settings_mut().show_timings = false;
    h.run_steps(2);
    h.snapshot_options("app_300m_cluster", &common::snapshot_options(1280, 800));
}

#[test]
fn changing_the_uav_count_replans() {
    let mut h = harness();
    wait_for_plan(&mut h);
    h.get_by_label("+").click();
    wait_for_plan(&mut h);
    assert_complete(h.state(), 5, 46);
    h.get_by_label("-").click();
    h.get_by_label("-").click();
    wait_for_plan(&mut h);
    assert_complete(h.state(), 3, 46);
}

#[test]
fn clicking_a_cell_moves_the_sink() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let target = 20;
    let pos = h.state().cell_screen_pos(target).unwrap();
    h.hover_at(pos);
    h.drag_at(pos);
    h.drop_at(pos);
    wait_for_plan(&mut h);
    assert_eq!(h.state().scenario().sink, Some(target));
    assert_complete(h.state(), 4, target);
    h.state_mut().settings_mut().show_timings = false;
    h.run_steps(2);
    h.snapshot_options("app_300m_sink_20", &common::snapshot_options(1280, 800));
}

#[test]
fn a_broken_file_shows_the_error_and_keeps_the_plan() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let before = h.state().plan_text().unwrap();
    h.state_mut().load_plan_text("broken.json", "{ \"schema_version\": 1, ");
    h.run_steps(2);
    let (ok, message) = h.state().file_status().unwrap().clone();
    assert!(!ok);
    assert!(message.contains("broken.json") && message.contains("line 1"), "{message}");
    assert_eq!(h.state().plan_text().unwrap(), before);
    // A good file replaces the plan and its scenario.
    let other = common::plan(&hexfleet_core::Scenario::paper(200.0, hexfleet_core::Method::Coalition)).to_json();
    h.state_mut().load_plan_text("other.json", &other);
    h.run_steps(2);
    assert_eq!(h.state().plan_text().unwrap(), other);
    assert_eq!(h.state().scenario().length_m, 200.0);
}

#[test]
fn dragging_the_uav_slider_ends_on_the_last_value() {
    let mut h = harness();
    wait_for_plan(&mut h);
    // Many quick edits without waiting: the UI never blocks and only the last one counts.
    for _ in 0..12 {
        h.get_by_label("+").click();
        h.step();
    }
    wait_for_plan(&mut h);
    assert_complete(h.state(), 16, 46);
}

/// An in-memory stand-in for eframe's settings file.
#[derive(Default)]
struct MemoryStorage(std::collections::BTreeMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn the_last_scenario_and_view_are_restored_on_the_next_start() {
    let mut h = harness();
    wait_for_plan(&mut h);
    h.get_by_label("+").click();
    wait_for_plan(&mut h);
    // Zoom in on the map.
    let centre = h.state().cell_screen_pos(46).unwrap();
    h.hover_at(centre);
    h.event(egui::Event::Zoom(2.0));
    h.run_steps(3);
    let saved = h.state().settings().clone();
    assert_eq!(saved.scenario.uavs, 5);
    let mut storage = MemoryStorage::default();
    eframe::App::save(h.state_mut(), &mut storage);
    drop(h);

    let storage: &'static MemoryStorage = Box::leak(Box::new(storage));
    let mut h = Harness::builder().with_size([1280.0, 800.0]).wgpu().build_eframe(|cc| {
        cc.storage = Some(storage);
        HexfleetApp::new(cc)
    });
    wait_for_plan(&mut h);
    assert_eq!(h.state().settings().scenario, saved.scenario);
    assert_eq!(h.state().settings().view, saved.view);
    assert_complete(h.state(), 5, 46);
}

#[test]
fn comparing_the_methods_is_one_click() {
    let mut h = harness();
    wait_for_plan(&mut h);
    h.get_by_label("Compare methods").click();
    let deadline = Instant::now() + Duration::from_mins(1);
    while h.state().comparison().is_none() {
        h.step();
        assert!(Instant::now() < deadline, "no comparison");
        std::thread::sleep(Duration::from_millis(2));
    }
    h.run_steps(3);
    let rows = h.state().comparison().unwrap();
    let methods: Vec<_> = rows.iter().map(|r| r.method).collect();
    assert_eq!(methods, hexfleet_core::Method::ALL.to_vec());
    // The main plan (cluster formation) and its row agree.
    let plan = h.state().plan().unwrap();
    assert_eq!(rows[0].metrics, plan.metrics);
    let _ = h.get_by_label("balanced");
}

#[test]
fn exporting_writes_the_files_and_reports_them() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let dir = std::env::temp_dir().join(format!("hexfleet-app-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    h.state_mut().export_to(hexfleet_core::export::Format::Qgc, &dir);
    let (ok, message) = h.state().file_status().unwrap().clone();
    assert!(ok, "{message}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 4);
    std::fs::remove_dir_all(&dir).unwrap();
}

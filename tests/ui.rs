//! The whole app under `egui_kittest` with the wgpu renderer: edit through the
//! UI, wait for the worker, check the plan, snapshot the window.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

mod common;

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use hexfleet_app::HexfleetApp;
use hexfleet_app::files::FileStatus;
use hexfleet_core::{Layout, Method, Scenario};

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

/// Turns "Show planning times" off through the View menu (times vary from
/// run to run: keep them out of the image).
fn hide_timings(h: &mut Harness<'static, HexfleetApp>) {
    assert!(h.state().settings().show_timings);
    h.get_by_label("View").click();
    h.run_steps(2);
    h.get_by_label("Show planning times").click();
    h.run_steps(2);
    h.key_press(egui::Key::Escape);
    h.remove_cursor();
    h.run_steps(2);
    assert!(!h.state().settings().show_timings);
}

fn failed_status(app: &HexfleetApp) -> String {
    match app.file_status() {
        Some(FileStatus::Failed(text)) => text.clone(),
        other => panic!("expected a failure, got {other:?}"),
    }
}

#[test]
fn opens_on_the_papers_300m_scenario_already_planned() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let app = h.state();
    assert_eq!(app.scenario().length_m, 300.0);
    assert_complete(app, 4, 46);
    assert_eq!(app.plan().unwrap().starts, vec![37, 38, 54, 55]);
    hide_timings(&mut h);
    h.snapshot_options("app_300m_cluster", &common::snapshot_options());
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
    hide_timings(&mut h);
    h.snapshot_options("app_300m_sink_20", &common::snapshot_options());
}

#[test]
fn a_broken_file_shows_the_error_and_keeps_the_plan() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let before = h.state().plan_text().unwrap();
    h.state_mut().load_plan_text("broken.json", "{ \"schema_version\": 1, ");
    h.run_steps(2);
    let message = failed_status(h.state());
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
fn many_quick_edits_end_on_the_last_value() {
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

#[test]
fn dragging_the_uav_slider_replans_once_for_the_value_it_ends_on() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let rect = h.get_by_role_and_label(egui::accesskit::Role::Slider, "UAVs").rect();
    let y = rect.center().y;
    // Press on the handle's side of the rail, drag right in small moves, release.
    let mut seen = std::collections::BTreeSet::new();
    let start = egui::pos2(rect.left() + 2.0, y);
    h.hover_at(start);
    h.drag_at(start);
    h.step();
    for k in 1..=20 {
        let x = rect.left() + 2.0 + (rect.width() * 0.55 - 2.0) * k as f32 / 20.0;
        h.hover_at(egui::pos2(x, y));
        h.step();
        seen.insert(h.state().scenario().uavs);
    }
    h.drop_at(egui::pos2(rect.left() + rect.width() * 0.55, y));
    h.step();
    let last = h.state().scenario().uavs;
    // The drag went through several values; the plan is the last one's.
    assert!(seen.len() >= 4, "the drag set only {seen:?}");
    assert!(last > 4, "the slider did not move: {last}");
    wait_for_plan(&mut h);
    assert_eq!(h.state().scenario().uavs, last);
    assert_complete(h.state(), last, 46);
}

#[test]
fn a_loaded_plan_is_shown_unchanged_and_saves_byte_identical() {
    // Values the core accepts but the first editor's widgets clamped (UAVs
    // 1–64, sides up to 100 km, r from 0.5 m, altitude from 1 m).
    let long = Scenario {
        length_m: 150_000.0,
        width_m: 2_000.0,
        radius_m: 400.0,
        uavs: 100,
        ..Scenario::paper(300.0, Method::Cluster)
    };
    let mut tiny = Scenario { radius_m: 0.3, layout: Layout::Cover, ..Scenario::paper(6.0, Method::Balanced) };
    tiny.mission.altitude_m = 0.5;
    let mut h = harness();
    wait_for_plan(&mut h);
    // Show the mission inputs too (collapsed by default).
    h.get_by_label("Mission").click();
    h.run_steps(2);
    assert!(h.query_by_label("Altitude").is_some());
    for scenario in [long, tiny] {
        let text = common::plan(&scenario).to_json();
        h.state_mut().load_plan_text("edge.json", &text);
        // Frames go by: the panels show the plan, nothing is clamped or re-planned.
        for _ in 0..20 {
            h.step();
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(h.state().file_status().is_some_and(FileStatus::is_ok));
        assert_eq!(h.state().scenario(), &scenario);
        assert!(h.state().is_idle(), "the loaded plan was re-planned");
        assert_eq!(h.state().plan_text().unwrap(), text, "the loaded plan changed");
    }
}

#[test]
fn opening_a_missing_file_or_a_wrong_plan_says_why_and_keeps_the_plan() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let before = h.state().plan_text().unwrap();
    let missing = std::env::temp_dir().join(format!("hexfleet-no-such-plan-{}.json", std::process::id()));
    h.state_mut().open_path(&missing);
    h.run_steps(2);
    let message = failed_status(h.state());
    assert!(message.contains(&missing.display().to_string()), "{message}");
    assert_eq!(h.state().plan_text().unwrap(), before);
    // A file that parses but whose metrics do not match its tours.
    let mut plan = common::plan(&Scenario::paper(200.0, Method::Cluster));
    plan.metrics.max_distance_m += 1.0;
    h.state_mut().load_plan_text("edited.json", &plan.to_json());
    h.run_steps(2);
    let message = failed_status(h.state());
    assert!(message.contains("edited.json") && message.contains("metrics"), "{message}");
    assert_eq!(h.state().plan_text().unwrap(), before);
    assert_eq!(h.state().scenario().length_m, 300.0);
}

#[test]
fn comparing_after_opening_a_file_during_a_paused_run_finishes() {
    let mut h = harness();
    wait_for_plan(&mut h);
    // Pause, then edit: the new run waits for Step / Run.
    h.get_by_label("Pause").click();
    h.run_steps(2);
    h.get_by_label("+").click();
    h.run_steps(4);
    assert!(!h.state().is_idle());
    let other = common::plan(&Scenario::paper(250.0, Method::Coalition)).to_json();
    h.state_mut().load_plan_text("other.json", &other);
    h.run_steps(2);
    h.get_by_label("Compare methods").click();
    let deadline = Instant::now() + Duration::from_mins(1);
    while h.state().comparison().is_none() {
        h.step();
        assert!(Instant::now() < deadline, "the comparison never came (stuck behind the paused run)");
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(!h.state().is_comparing());
    let rows = h.state().comparison().unwrap();
    assert_eq!(rows.len(), 3);
    // The comparison is of the loaded scenario, whose plan it shows unchanged.
    assert_eq!(rows[1].metrics, h.state().plan().unwrap().metrics);
    assert_eq!(h.state().plan_text().unwrap(), other);
}

#[test]
fn the_desktop_apps_plan_summary_for_the_browser_test() {
    // The browser's end-to-end test (.ci/e2e) compares its summary with this
    // one, which the desktop app computed for the same default scenario.
    let mut h = harness();
    wait_for_plan(&mut h);
    assert_complete(h.state(), 4, 46);
    let summary = hexfleet_app::app::plan_summary(h.state().plan().unwrap());
    assert_eq!(summary["cells"], 85);
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("desktop-summary.json");
    hexfleet_core::io::write_atomic(&path, summary.to_string().as_bytes()).unwrap();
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
    let fitted = h.state().settings().view;
    h.event(egui::Event::Zoom(2.0));
    h.run_steps(3);
    let saved = h.state().settings().clone();
    assert_eq!(saved.scenario.uavs, 5);
    // The zoom took effect (about the cell under the cursor).
    let ratio = saved.view.points_per_m / fitted.points_per_m;
    assert!((ratio - 2.0).abs() < 1e-6, "zoom ratio {ratio}");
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
    assert_ne!(h.state().settings().view, fitted, "the restored view is the fitted one, not the zoomed one");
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
    // And every row equals planning that method on its own.
    for row in rows {
        let alone = common::plan(&Scenario { method: row.method, ..Scenario::default() });
        assert_eq!(row.metrics, alone.metrics, "{:?}", row.method);
    }
    let _ = h.get_by_label("balanced");
}

#[test]
fn exporting_writes_the_files_and_reports_them() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let root = std::env::temp_dir().join(format!("hexfleet-app-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let dir = root.join("mission");
    h.state_mut().export_to(hexfleet_core::export::Format::Qgc, &dir);
    let status = h.state().file_status().unwrap().clone();
    assert!(status.is_ok(), "{status:?}");
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, ["uav-00.plan", "uav-01.plan", "uav-02.plan", "uav-03.plan"]);
    // Exporting again replaces the folder as a whole: a KML export leaves no .plan behind.
    h.state_mut().export_to(hexfleet_core::export::Format::Kml, &dir);
    assert!(h.state().file_status().unwrap().is_ok());
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names, ["plan.kml"]);
    // A folder of the user's own is never replaced.
    std::fs::write(root.join("notes.txt"), "mine").unwrap();
    h.state_mut().export_to(hexfleet_core::export::Format::Csv, &root);
    let message = failed_status(h.state());
    assert!(message.contains("choose a new folder"), "{message}");
    assert_eq!(std::fs::read_to_string(root.join("notes.txt")).unwrap(), "mine");
    std::fs::remove_dir_all(&root).unwrap();
}

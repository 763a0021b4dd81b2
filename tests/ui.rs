//! The whole app under `egui_kittest` with the wgpu renderer: edit through the
//! UI, wait for the worker, check the plan, snapshot the window.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

mod common;

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use hexfleet_app::HexfleetApp;
use hexfleet_app::app::Startup;
use hexfleet_app::files::{FileStatus, OpenKind};
use hexfleet_core::{Layout, Method, Scenario};

fn harness() -> Harness<'static, HexfleetApp> {
    // The test GPU must exist: build it first so a missing adapter fails loudly.
    let _ = common::gpu();
    Harness::builder()
        .with_size([1280.0, 800.0])
        .wgpu()
        .build_eframe(|cc| HexfleetApp::with_startup(cc, Startup::offline()))
}

/// Steps the UI until the worker has delivered the plan of the current scenario.
fn wait_for_plan(h: &mut Harness<'static, HexfleetApp>) {
    let deadline = Instant::now() + Duration::from_mins(3);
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

/// Drags the UAV slider from its left end over `fraction` of its rail in 20
/// moves, one frame each, and releases it; returns the values it went through.
fn drag_uav_slider(h: &mut Harness<'static, HexfleetApp>, fraction: f32) -> std::collections::BTreeSet<usize> {
    let rect = h.get_by_role_and_label(egui::accesskit::Role::Slider, "UAVs").rect();
    let y = rect.center().y;
    let x = |f: f32| rect.left() + 2.0 + (rect.width() - 2.0) * f;
    let mut seen = std::collections::BTreeSet::new();
    h.hover_at(egui::pos2(x(0.0), y));
    h.drag_at(egui::pos2(x(0.0), y));
    h.step();
    for k in 1..=20 {
        h.hover_at(egui::pos2(x(fraction * k as f32 / 20.0), y));
        h.step();
        seen.insert(h.state().scenario().uavs);
    }
    h.drop_at(egui::pos2(x(fraction), y));
    h.step();
    seen
}

/// The app after its first plan, paused, with one UAV more: the new run waits for Step / Run.
fn paused_run_of_one_uav_more() -> Harness<'static, HexfleetApp> {
    let mut h = harness();
    wait_for_plan(&mut h);
    h.get_by_label("Pause").click();
    h.run_steps(2);
    h.get_by_label("+").click();
    h.run_steps(4);
    assert!(!h.state().is_idle());
    h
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
    let seen = drag_uav_slider(&mut h, 0.55);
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
        assert!(!h.state().has_unsaved_changes());
        assert_eq!(h.state().plan_text().unwrap(), text, "the loaded plan changed");
        // Saved again: the same bytes.
        let path = std::env::temp_dir().join(format!("hexfleet-resave-{}.json", std::process::id()));
        h.state_mut().save_to(&path);
        assert!(h.state().file_status().is_some_and(FileStatus::is_ok));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text, "the re-saved file differs");
        std::fs::remove_file(&path).unwrap();
    }
}

#[test]
fn clicking_the_sink_of_a_loaded_plan_changes_nothing() {
    let mut h = harness();
    wait_for_plan(&mut h);
    // A file whose sink is the default (the centre, `null` in the file).
    let text = common::plan(&Scenario::paper(250.0, Method::Cluster)).to_json();
    h.state_mut().load_plan_text("centre.json", &text);
    h.run_steps(4);
    let sink = h.state().plan().unwrap().sink;
    let pos = h.state().cell_screen_pos(sink).unwrap();
    h.hover_at(pos);
    h.drag_at(pos);
    h.drop_at(pos);
    h.run_steps(4);
    assert_eq!(h.state().scenario().sink, None);
    assert!(h.state().is_idle() && !h.state().has_unsaved_changes() && !h.state().can_undo());
    assert_eq!(h.state().plan_text().unwrap(), text);
}

#[test]
fn saving_or_exporting_waits_for_the_current_scenarios_plan() {
    let mut h = paused_run_of_one_uav_more();
    // The plan on screen is the 4-UAV one; the scenario has 5: nothing is written.
    let dir = std::env::temp_dir().join(format!("hexfleet-app-stale-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    h.state_mut().save_to(&dir.join("plan.json"));
    assert!(failed_status(h.state()).contains("not ready"));
    h.state_mut().export_to(hexfleet_core::export::Format::Csv, &dir.join("csv"));
    assert!(failed_status(h.state()).contains("not ready"));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    assert!(h.state().has_unsaved_changes());
    // Once the run is over, saving works and the marker goes.
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Run").click();
    wait_for_plan(&mut h);
    h.state_mut().save_to(&dir.join("plan.json"));
    assert!(h.state().file_status().is_some_and(FileStatus::is_ok));
    assert!(!h.state().has_unsaved_changes());
    std::fs::remove_dir_all(&dir).unwrap();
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
    let mut h = paused_run_of_one_uav_more();
    let other = common::plan(&Scenario::paper(250.0, Method::Coalition)).to_json();
    h.state_mut().load_plan_text("other.json", &other);
    h.run_steps(2);
    h.get_by_label("Compare methods").click();
    let deadline = Instant::now() + Duration::from_mins(3);
    while h.state().comparison().is_none() {
        h.step();
        assert!(Instant::now() < deadline, "the comparison never came (stuck behind the paused run)");
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(!h.state().is_comparing());
    let rows = h.state().comparison().unwrap();
    assert_eq!(rows.len(), Method::ALL.len());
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
    let summary = hexfleet_app::page::plan_summary(h.state().plan().unwrap());
    assert_eq!(summary["cells"], 85);
    let tmp = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    hexfleet_core::io::write_atomic(&tmp.join("desktop-summary.json"), summary.to_string().as_bytes()).unwrap();
    // The same plan's QGroundControl export, as a folder and as File →
    // Export as .zip writes it: the browser's one download must unpack to
    // exactly the folder's files (checked there with Python's zipfile).
    let folder = tmp.join("desktop-export-qgc");
    h.state_mut().export_to(hexfleet_core::export::Format::Qgc, &folder);
    assert!(h.state().file_status().unwrap().is_ok(), "{:?}", h.state().file_status());
    let archive = tmp.join("desktop-export-qgc.zip");
    h.state_mut().export_zip_to(hexfleet_core::export::Format::Qgc, &archive);
    let status = h.state().file_status().unwrap().clone();
    assert!(status.is_ok() && status.text().contains("as "), "{status:?}");
    let bytes = std::fs::read(&archive).unwrap();
    assert_eq!(&bytes[..4], b"PK\x03\x04", "not a zip archive");
    assert_eq!(std::fs::read_dir(&folder).unwrap().count(), 4);
}

#[test]
fn save_writes_again_to_the_file_the_plan_was_saved_to_and_clears_the_mark() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let dir = std::env::temp_dir().join(format!("hexfleet-app-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mission.json");
    h.state_mut().save_to(&path);
    assert_eq!(h.state().window_title(), "mission.json — hexfleet");
    h.get_by_label("+").click();
    wait_for_plan(&mut h);
    assert!(h.state().window_title().starts_with("• "), "{}", h.state().window_title());
    // Ctrl+S: no dialog, the same file, the mark gone.
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::S);
    assert_eq!(h.state().window_title(), "mission.json — hexfleet");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), h.state().plan_text().unwrap());
    assert!(h.state().plan_text().unwrap().contains("\"uavs\": 5"));
    std::fs::remove_dir_all(&dir).unwrap();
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
        HexfleetApp::with_startup(cc, Startup::offline())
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
    let deadline = Instant::now() + Duration::from_mins(3);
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
    // The panel shows the table: a row labelled with each method's name,
    // and each row's Jain index on distance as the table prints it.
    for row in rows {
        let name = row.method.name();
        assert_eq!(h.query_all_by_label(name).count(), 1, "the comparison shows no single row for {name}");
        let jain = format!("{:.3}", row.metrics.jain_distance);
        assert!(h.query_all_by_label(&jain).next().is_some(), "the {name} row does not show J(dist) {jain}");
    }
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

/// Every text egui painted in the last frame, with where it starts.
fn painted_texts(h: &Harness<'static, HexfleetApp>) -> Vec<(egui::Pos2, String)> {
    fn walk(shape: &egui::Shape, out: &mut Vec<(egui::Pos2, String)>) {
        match shape {
            egui::Shape::Text(text) => out.push((text.pos, text.galley.text().to_owned())),
            egui::Shape::Vec(shapes) => shapes.iter().for_each(|s| walk(s, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    for clipped in &h.output().shapes {
        walk(&clipped.shape, &mut out);
    }
    out
}

fn press(h: &mut Harness<'static, HexfleetApp>, modifiers: egui::Modifiers, key: egui::Key) {
    h.key_press_modifiers(modifiers, key);
    h.step();
}

fn shift_command() -> egui::Modifiers {
    egui::Modifiers { shift: true, ..egui::Modifiers::COMMAND }
}

#[test]
fn undo_and_redo_of_a_uav_change_and_a_sink_click_give_back_the_same_plans() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let original = h.state().plan_text().unwrap();
    assert!(!h.state().can_undo());
    h.get_by_label("+").click();
    wait_for_plan(&mut h);
    let five = h.state().plan_text().unwrap();
    // A click on the map: the sink.
    let pos = h.state().cell_screen_pos(20).unwrap();
    h.hover_at(pos);
    h.drag_at(pos);
    h.drop_at(pos);
    wait_for_plan(&mut h);
    assert_eq!(h.state().scenario().sink, Some(20));
    let moved = h.state().plan_text().unwrap();
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    assert_eq!(h.state().scenario().sink, None);
    assert_eq!(h.state().plan_text().unwrap(), five, "undoing the sink click");
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan_text().unwrap(), original, "undoing the UAV change");
    assert!(!h.state().can_undo());
    // Redo, both ways it is bound.
    press(&mut h, shift_command(), egui::Key::Z);
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan_text().unwrap(), five);
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Y);
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan_text().unwrap(), moved);
}

#[test]
fn a_slider_drag_is_undone_in_one_step_from_the_edit_menu() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let original = h.state().plan_text().unwrap();
    drag_uav_slider(&mut h, 0.5);
    wait_for_plan(&mut h);
    assert!(h.state().scenario().uavs > 5);
    // The Edit menu shows Undo with its shortcut; one click undoes the whole drag.
    h.get_by_label("Edit").click();
    h.run_steps(2);
    let undo = h.get_by_label_contains("Undo");
    assert!(undo.value().is_none_or(|v| v.is_empty()));
    assert!(painted_texts(&h).iter().any(|(_, t)| t == "Ctrl+Z"), "no shortcut shown in the menu");
    undo.click();
    wait_for_plan(&mut h);
    assert_eq!(h.state().scenario().uavs, 4);
    assert_eq!(h.state().plan_text().unwrap(), original);
    assert!(!h.state().can_undo(), "the drag took more than one step");
}

#[test]
fn f_fits_the_map_and_not_while_typing() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let fitted = h.state().settings().view;
    let centre = h.state().cell_screen_pos(46).unwrap();
    h.hover_at(centre);
    h.event(egui::Event::Zoom(3.0));
    h.run_steps(2);
    assert_ne!(h.state().settings().view, fitted);
    let zoomed = h.state().settings().view;
    // While a number field has the keyboard, F is typed, not a shortcut.
    h.get_by_label("Sensing radius").click();
    h.run_steps(2);
    press(&mut h, egui::Modifiers::NONE, egui::Key::F);
    h.run_steps(2);
    assert_eq!(h.state().settings().view, zoomed, "F fitted the map while typing");
    h.key_press(egui::Key::Escape);
    h.run_steps(2);
    press(&mut h, egui::Modifiers::NONE, egui::Key::F);
    h.run_steps(2);
    assert_eq!(h.state().settings().view, fitted);
}

#[test]
fn a_paused_animated_run_shows_its_partial_counts_and_dims_the_previous_plan() {
    let mut h = harness();
    wait_for_plan(&mut h);
    h.get_by_label("Animate the assigners").click();
    h.run_steps(2);
    h.get_by_label("Pause").click();
    h.run_steps(2);
    h.get_by_label("+").click();
    h.run_steps(2);
    for _ in 0..6 {
        h.get_by_label("Step").click();
        h.run_steps(3);
        std::thread::sleep(Duration::from_millis(20));
    }
    h.run_steps(3);
    assert!(!h.state().is_idle());
    assert!(h.query_by_label("Running plan").is_some());
    assert!(h.query_by_label_contains("Previous plan").is_some());
    assert!(h.query_by_label("cells so far").is_some());
    // Five rows of partial counts: the new fleet's, not the previous plan's four.
    let texts = painted_texts(&h);
    let status = texts.iter().find(|(_, t)| t.starts_with("assigning cells")).map(|(_, t)| t.clone());
    assert!(status.is_some(), "no progress line in the metrics");
    let heading = h.get_by_label("Running plan").rect();
    let rows: Vec<&String> = texts
        .iter()
        .filter(|(p, t)| {
            p.x > heading.left() && p.y > heading.bottom() && p.y < heading.bottom() + 200.0 && t.len() == 1
        })
        .map(|(_, t)| t)
        .collect();
    for uav in ["0", "1", "2", "3", "4"] {
        assert!(rows.iter().any(|t| t.as_str() == uav), "UAV {uav} missing from the running table: {rows:?}");
    }
}

/// The opening scene of a run comes built from the worker; updates then
/// keep it equal to a scene built whole from the live state, while the run
/// goes and once it is done.
#[test]
fn the_map_scene_stays_what_a_full_rebuild_draws() {
    let mut h = harness();
    wait_for_plan(&mut h);
    assert!(h.state().scene_is_current());
    h.get_by_label("Animate the assigners").click();
    h.run_steps(2);
    h.get_by_label("Pause").click();
    h.run_steps(2);
    h.get_by_label("+").click();
    h.run_steps(3);
    assert!(h.state().scene_is_current(), "after the run started");
    for k in 0..6 {
        h.get_by_label("Step").click();
        h.run_steps(3);
        std::thread::sleep(Duration::from_millis(20));
        assert!(h.state().scene_is_current(), "after step {k}");
    }
    h.get_by_label("Animate the assigners").click();
    h.run_steps(2);
    h.get_by_role_and_label(egui::accesskit::Role::Button, "Run").click();
    wait_for_plan(&mut h);
    assert!(h.state().scene_is_current(), "after the plan");
}

#[test]
fn the_charts_label_every_uav_and_the_legend_lists_them() {
    let mut h = harness();
    wait_for_plan(&mut h);
    h.get_by_label("+").click();
    wait_for_plan(&mut h);
    for (title, unit) in [("Cells per UAV", "cells"), ("Tour length per UAV", "m")] {
        // Bring the chart into view (the metrics panel scrolls).
        h.get_by_label(title).scroll_to_me();
        h.run_steps(3);
        let texts = painted_texts(&h);
        let top = h.get_by_label(title).rect().bottom();
        let in_chart: Vec<&str> =
            texts.iter().filter(|(p, _)| p.y > top && p.y < top + 125.0).map(|(_, t)| t.as_str()).collect();
        for uav in ["0", "1", "2", "3", "4"] {
            assert!(in_chart.contains(&uav), "{title}: no x label {uav} in {in_chart:?}");
        }
        assert!(in_chart.contains(&"UAV") && in_chart.contains(&unit), "{title}: axis names in {in_chart:?}");
    }
    // The legend: every UAV with its cells, the sink and the start cells; it collapses.
    let plan = h.state().plan().unwrap().clone();
    for (uav, u) in plan.metrics.per_uav.iter().enumerate() {
        assert!(h.query_by_label(&format!("UAV {uav} · {} cells", u.cells)).is_some(), "legend row {uav}");
    }
    assert!(h.query_by_label("Sink (cell 46)").is_some());
    h.get_by_label("Legend").click();
    h.run_steps(3);
    assert!(h.query_by_label("Sink (cell 46)").is_none(), "the legend did not collapse");
}

#[test]
fn the_title_marks_unsaved_edits_until_the_plan_is_saved() {
    let mut h = harness();
    wait_for_plan(&mut h);
    assert_eq!(h.state().window_title(), "untitled — hexfleet");
    h.get_by_label("+").click();
    wait_for_plan(&mut h);
    assert!(h.state().has_unsaved_changes());
    assert_eq!(h.state().window_title(), "• untitled — hexfleet");
    // Undone back to where it started: nothing unsaved any more.
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    assert_eq!(h.state().window_title(), "untitled — hexfleet");
    press(&mut h, shift_command(), egui::Key::Z);
    wait_for_plan(&mut h);
    assert_eq!(h.state().window_title(), "• untitled — hexfleet");
    let dir = std::env::temp_dir().join(format!("hexfleet-app-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("five.json");
    h.state_mut().save_to(&path);
    h.run_steps(2);
    assert_eq!(h.state().window_title(), "five.json — hexfleet");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), h.state().plan_text().unwrap());
    assert_eq!(h.state().settings().recent_files.first(), Some(&path.display().to_string()));
    // Opening a plan is not an edit.
    let other = common::plan(&Scenario::paper(200.0, Method::Cluster)).to_json();
    h.state_mut().load_plan_text("other.json", &other);
    h.run_steps(2);
    assert_eq!(h.state().window_title(), "other.json — hexfleet");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Clicks at the local point `(x, y)` (metres) of the map.
fn click_world(h: &mut Harness<'static, HexfleetApp>, x: f64, y: f64) {
    let pos = h.state().world_screen_pos(glam::DVec2::new(x, y)).unwrap();
    h.hover_at(pos);
    h.drag_at(pos);
    h.drop_at(pos);
    h.run_steps(2);
}

#[test]
fn a_polygon_and_a_no_fly_zone_drawn_on_the_map_are_planned() {
    let mut h = harness();
    wait_for_plan(&mut h);
    assert!(h.state().scenario().area.is_none());
    // An L: the 300 m square without its north-east quarter.
    h.get_by_label("Draw boundary").click();
    h.run_steps(2);
    for (x, y) in [(0.0, 0.0), (300.0, 0.0), (300.0, 150.0), (150.0, 150.0), (150.0, 300.0), (0.0, 300.0)] {
        click_world(&mut h, x, y);
    }
    assert!(h.state().scenario().area.is_none(), "nothing changes before the polygon is closed");
    click_world(&mut h, 0.0, 0.0); // the first vertex closes it
    wait_for_plan(&mut h);
    let plan = h.state().plan().unwrap();
    let area = plan.scenario.area.as_ref().expect("a polygon area");
    assert_eq!(area.boundary.len(), 1);
    assert_eq!(area.boundary[0][0].len(), 7, "six vertices and the closing point");
    plan.check().unwrap();
    let cells_l = plan.cells.len();
    assert!(cells_l > 40 && cells_l < 85, "{cells_l} cells");
    // Local frame moved to the L's south-west corner, which was (0, 0) already.
    for c in &plan.cells {
        assert!(!(c.x_m > 151.0 && c.y_m > 151.0), "cell {} in the missing quarter", c.id);
    }

    // A bow tie cannot be finished: the reason is shown and nothing changes.
    h.get_by_label("Draw no-fly zone").click();
    h.run_steps(2);
    for (x, y) in [(20.0, 20.0), (100.0, 100.0), (100.0, 20.0), (20.0, 100.0)] {
        click_world(&mut h, x, y);
    }
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    let problem = h.state().area_problem().unwrap_or_default().to_owned();
    assert!(problem.contains("cannot finish") && problem.contains("crosses itself"), "{problem}");
    assert!(h.state().scenario().area.as_ref().unwrap().no_fly.is_empty());
    h.key_press(egui::Key::Escape);
    h.run_steps(2);

    // A square zone, finished with Enter.
    for (x, y) in [(40.0, 40.0), (110.0, 40.0), (110.0, 110.0), (40.0, 110.0)] {
        click_world(&mut h, x, y);
    }
    h.key_press(egui::Key::Enter);
    wait_for_plan(&mut h);
    let plan = h.state().plan().unwrap();
    assert_eq!(plan.scenario.area.as_ref().unwrap().no_fly.len(), 1);
    plan.check().unwrap();
    assert!(plan.cells.len() < cells_l);
    for c in &plan.cells {
        assert!(!(c.x_m > 40.5 && c.x_m < 109.5 && c.y_m > 40.5 && c.y_m < 109.5), "cell {} in the zone", c.id);
    }

    // Dragging a vertex moves it and re-plans; Ctrl+Z gives the plan back.
    let before = h.state().plan_text().unwrap();
    h.get_by_label("Edit vertices").click();
    h.run_steps(2);
    let from = h.state().world_screen_pos(glam::DVec2::new(300.0, 0.0)).unwrap();
    let to = h.state().world_screen_pos(glam::DVec2::new(360.0, 0.0)).unwrap();
    h.hover_at(from);
    h.drag_at(from);
    h.step();
    for k in 1..=10 {
        h.hover_at(from + (to - from) * (k as f32 / 10.0));
        h.step();
    }
    h.drop_at(to);
    wait_for_plan(&mut h);
    let moved = h.state().plan().unwrap();
    let max_x = moved.cells.iter().map(|c| c.x_m).fold(0.0, f64::max);
    assert!(max_x > 320.0, "the east edge did not move: {max_x}");
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan_text().unwrap(), before, "one undo step for the whole drag");
}

#[test]
fn the_example_area_opens_with_its_zones_and_a_broken_one_keeps_the_plan() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let before = h.state().plan_text().unwrap();
    let field = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/examples/field.geojson")).unwrap();
    let zones =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/examples/no-fly.geojson")).unwrap();
    // No-fly zones need an area first.
    h.state_mut().load_area_text(OpenKind::NoFly, "no-fly.geojson", &zones);
    h.run_steps(2);
    assert!(failed_status(h.state()).contains("open or draw an area first"));
    // A broken area file: the error names the file and the place; the plan stays.
    h.state_mut().load_area_text(
        OpenKind::Area,
        "bad.geojson",
        "{\"type\": \"Polygon\", \"coordinates\": [[[2.35, 48.85], [2.36, 48.85], [2.36, 48.86]]]}",
    );
    h.run_steps(2);
    let message = failed_status(h.state());
    assert!(message.contains("bad.geojson") && message.contains("not closed"), "{message}");
    assert_eq!(h.state().plan_text().unwrap(), before);
    h.state_mut().load_area_text(OpenKind::Area, "field.geojson", &field);
    wait_for_plan(&mut h);
    // The browser's end-to-end test opens the same file and must plan the same.
    let summary = hexfleet_app::page::plan_summary(h.state().plan().unwrap());
    assert!(summary["cells"].as_u64().unwrap() > 500, "{summary}");
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("desktop-area-summary.json");
    hexfleet_core::io::write_atomic(&path, summary.to_string().as_bytes()).unwrap();
    h.state_mut().load_area_text(OpenKind::NoFly, "no-fly.geojson", &zones);
    wait_for_plan(&mut h);
    let plan = h.state().plan().unwrap();
    plan.check().unwrap();
    // The field's hole (a pond) and the file's two zones.
    assert_eq!(plan.area.as_ref().unwrap().no_fly_m.len(), 3);
    assert_eq!(plan.scenario.area.as_ref().unwrap().no_fly.len(), 2);
}

#[test]
fn an_endurance_and_a_mixed_fleet_set_in_the_panel_plan_sorties_shown_on_the_timeline() {
    let mut h = harness();
    wait_for_plan(&mut h);
    assert!(h.query_by_label_contains("makespan").is_some(), "the timeline shows from the start");
    // Endurance on (1500 s: one sortie each here), then 100 s typed in.
    h.get_by_label("Endurance").click();
    wait_for_plan(&mut h);
    assert_eq!(h.state().scenario().fleet.endurance_s, Some(1500.0));
    h.get_by_value("1500 s").click();
    h.run_steps(2);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.event(egui::Event::Text("100".into()));
    h.key_press(egui::Key::Enter);
    wait_for_plan(&mut h);
    let plan = h.state().plan().unwrap();
    assert_eq!(plan.scenario.fleet.endurance_s, Some(100.0));
    assert!(plan.metrics.sorties >= 12, "{} sorties", plan.metrics.sorties);
    assert!(plan.metrics.per_uav.iter().flat_map(|u| &u.sorties).all(|s| s.flight_time_s <= 80.0 + 1e-9));
    let header = format!("makespan {}", hexfleet_core::metrics::clock(plan.metrics.makespan_s));
    assert!(h.query_by_label_contains(&header).is_some(), "the timeline header names {header}");
    // The browser's end-to-end test makes the same edits and compares its plan with this one.
    let summary = hexfleet_app::page::plan_summary(plan);
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("desktop-fleet-summary.json");
    hexfleet_core::io::write_atomic(&path, summary.to_string().as_bytes()).unwrap();
    // A mixed fleet: the table starts as the uniform fleet, a preset adds a fifth UAV.
    h.get_by_label("Mixed").click();
    wait_for_plan(&mut h);
    assert_eq!(h.state().scenario().fleet.uavs.len(), 4);
    h.get_by_label("Add a UAV").click();
    h.run_steps(2);
    h.get_by_label_contains("VTOL fixed-wing").click();
    wait_for_plan(&mut h);
    let plan = h.state().plan().unwrap();
    assert_eq!(plan.scenario.uavs, 5);
    assert_eq!(plan.metrics.per_uav[4].name, "VTOL fixed-wing, 90 min");
    // The fast VTOL UAV takes the most cells of the balanced plan.
    h.get_by_label("Method").click();
    h.run_steps(2);
    h.get_by_label("balanced (min-max)").click();
    wait_for_plan(&mut h);
    let m = &h.state().plan().unwrap().metrics;
    let most = (0..5).max_by_key(|&u| m.per_uav[u].cells).unwrap();
    assert_eq!(most, 4, "cells: {:?}", m.per_uav.iter().map(|u| u.cells).collect::<Vec<_>>());
    assert!(h.state().plan().unwrap().check().is_ok());
}

/// *Only the UAVs needed*: off (and greyed) for cluster formation; with the
/// balanced method and 16 UAVs for the paper's 84 cells, fewer fly and the
/// metrics say how many; back to cluster formation, it is off again.
#[test]
fn only_the_uavs_needed_flies_fewer_and_the_metrics_say_so() {
    let mut h = harness();
    wait_for_plan(&mut h);
    h.get_by_label("Only the UAVs needed").click();
    h.run_steps(2);
    assert!(!h.state().scenario().fleet.only_needed, "cluster formation flies every UAV");
    h.get_by_label("Method").click();
    h.run_steps(2);
    h.get_by_label("balanced (min-max)").click();
    h.run_steps(2);
    for _ in 4..16 {
        h.get_by_label("+").click();
        h.run_steps(1);
    }
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan().unwrap().tours.len(), 16);
    h.get_by_label("Only the UAVs needed").click();
    wait_for_plan(&mut h);
    let plan = h.state().plan().unwrap();
    assert!(plan.scenario.fleet.only_needed);
    let flying = plan.starts.len();
    assert!(flying < 16 && plan.scenario.uavs == 16, "{flying} of {} fly", plan.scenario.uavs);
    assert!(plan.check().is_ok());
    let line = format!("{flying} of 16 ({} stay at the base)", 16 - flying);
    assert!(h.query_by_label(&line).is_some(), "the metrics say {line}");
    h.get_by_label("Method").click();
    h.run_steps(2);
    h.get_by_label("cluster formation").click();
    wait_for_plan(&mut h);
    assert!(!h.state().scenario().fleet.only_needed);
    assert_eq!(h.state().plan().unwrap().tours.len(), 16);
}

fn harness_with_tiles(template: &str, cache: &std::path::Path) -> Harness<'static, HexfleetApp> {
    let _ = common::gpu();
    let startup = Startup {
        background: Some(hexfleet_app::tiles::Background::custom(template, "test tiles")),
        tile_cache_dir: Some(cache.to_owned()),
    };
    Harness::builder().with_size([1280.0, 800.0]).wgpu().build_eframe(move |cc| HexfleetApp::with_startup(cc, startup))
}

/// Steps until `done`, for at most two minutes (a cold, loaded machine).
fn step_until(h: &mut Harness<'static, HexfleetApp>, what: &str, done: impl Fn(&HexfleetApp) -> bool) {
    let deadline = Instant::now() + Duration::from_mins(2);
    while !done(h.state()) {
        assert!(Instant::now() < deadline, "{what} did not happen");
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    h.step();
}

#[test]
fn the_map_draws_the_tiles_of_the_loopback_server_with_their_attribution() {
    let server = common::tiles::TileServer::start();
    let cache = common::tiles::temp_dir("ui-tiles");
    let mut h = harness_with_tiles(&server.template(), &cache);
    wait_for_plan(&mut h);
    step_until(&mut h, "every tile drawn", |app| {
        app.tiles_drawn().is_some_and(|d| d.exact > 0 && d.missing == 0 && d.coarser == 0)
    });
    let drawn = h.state().tiles_drawn().unwrap();
    assert!(server.served() >= drawn.exact, "{} served, {} drawn", server.served(), drawn.exact);
    let texts: Vec<String> = painted_texts(&h).into_iter().map(|(_, t)| t).collect();
    assert!(texts.iter().any(|t| t == "test tiles"), "attribution shown: {texts:?}");
    assert!(!texts.iter().any(|t| t == hexfleet_app::ui::map_view::TILES_UNAVAILABLE));
    // The scale bar and the north arrow are there too.
    assert!(texts.iter().any(|t| t.ends_with(" m")), "{texts:?}");
    assert!(texts.iter().any(|t| t == "N"), "{texts:?}");
}

#[test]
fn with_the_tile_server_down_the_app_plans_and_says_so_once_quietly() {
    let dead = {
        let server = common::tiles::TileServer::start();
        server.template()
    };
    let cache = common::tiles::temp_dir("ui-dead");
    let mut h = harness_with_tiles(&dead, &cache);
    wait_for_plan(&mut h);
    assert_complete(h.state(), 4, h.state().plan().unwrap().sink);
    step_until(&mut h, "the notice", |app| app.tile_store().is_some_and(|s| s.unavailable().is_some()));
    let notices =
        painted_texts(&h).into_iter().filter(|(_, t)| t == hexfleet_app::ui::map_view::TILES_UNAVAILABLE).count();
    assert_eq!(notices, 1, "one quiet notice");
    assert!(h.state().error().is_none(), "no error: {:?}", h.state().error());
    // Frames later, with every visible tile failed, still one notice, given once.
    for _ in 0..20 {
        h.step();
        std::thread::sleep(Duration::from_millis(5));
        let shown =
            painted_texts(&h).iter().filter(|(_, t)| t == hexfleet_app::ui::map_view::TILES_UNAVAILABLE).count();
        assert_eq!(shown, 1);
    }
    let store = h.state().tile_store().unwrap();
    assert!(store.stats().failed >= 2, "{:?}", store.stats());
    assert_eq!(store.notices(), 1);
    // Offline, the cells are drawn opaque, as without tiles.
    assert_eq!(h.state().tiles_drawn().map(|d| d.exact + d.coarser), Some(0));
    // The start-up background is for this run: the saved setting is untouched.
    assert_eq!(h.state().settings().background, hexfleet_app::tiles::Background::default());
    assert_eq!(h.state().background_setting().kind, hexfleet_app::tiles::BackgroundKind::Custom);
}

#[test]
fn export_image_writes_the_map_as_shown_over_its_tiles() {
    let server = common::tiles::TileServer::start();
    let dir = common::tiles::temp_dir("ui-export-image");
    let mut h = harness_with_tiles(&server.template(), &dir.join("cache"));
    wait_for_plan(&mut h);
    let out = dir.join("map.png");
    h.state_mut().export_image_to(&out, [900, 600]);
    step_until(&mut h, "the image", |app| app.file_status().is_some());
    let status = h.state().file_status().unwrap().clone();
    assert!(status.is_ok() && status.text().contains("900×600"), "{status:?}");
    let image = image::open(&out).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (900, 600));
    // The tiles show in their exact colours (in the margins), and every UAV's
    // cells are its colour at 60 % over one of those tiles.
    let zoom = (15..=19u8)
        .max_by_key(|&z| {
            image
                .pixels()
                .filter(|p| (0..8).any(|x| (0..8).any(|y| common::tiles::tile_colour(z, x, y) == [p[0], p[1], p[2]])))
                .count()
        })
        .unwrap();
    let tiles: Vec<[u8; 3]> =
        (0..8).flat_map(|x| (0..8).map(move |y| common::tiles::tile_colour(zoom, x, y))).collect();
    let tile_pixels = image.pixels().filter(|p| tiles.contains(&[p[0], p[1], p[2]])).count();
    assert!(tile_pixels > 5000, "{tile_pixels} pixels of zoom-{zoom} tile colour");
    let alpha = hexfleet_app::ui::map_view::CELL_ALPHA_OVER_TILES;
    for uav in 0..4 {
        let c = hexfleet_app::render::palette::uav_color(uav);
        let blends: Vec<[u8; 3]> = tiles
            .iter()
            .map(|t| std::array::from_fn(|i| (f32::from(c[i]) * alpha + f32::from(t[i]) * (1.0 - alpha)).round() as u8))
            .collect();
        let n = image
            .pixels()
            .step_by(3)
            .filter(|p| blends.iter().any(|b| b.iter().zip(&p.0).all(|(x, y)| x.abs_diff(*y) <= 3)))
            .count();
        assert!(n > 1000, "UAV {uav}: {n} samples of its colour over a tile");
    }
}

/// Replaces the text of the field that has the keyboard with `text`, and
/// waits for the plan.
fn replace_text(h: &mut Harness<'static, HexfleetApp>, text: &str) {
    h.run_steps(2);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    h.event(egui::Event::Text(text.into()));
    h.key_press(egui::Key::Enter);
    wait_for_plan(h);
}

#[test]
fn bases_are_added_moved_renamed_and_removed_on_the_map_and_each_edit_undoes() {
    let _ = common::gpu();
    let mut h = Harness::builder()
        .with_size([1280.0, 800.0])
        .with_step_dt(0.05)
        .wgpu()
        .build_eframe(|cc| HexfleetApp::with_startup(cc, Startup::offline()));
    wait_for_plan(&mut h);
    assert!(h.state().scenario().bases.is_empty());
    // Add: the button, then a click on the map, on cell 20.
    h.get_by_label("Add a base").click();
    h.run_steps(2);
    let pos = h.state().cell_screen_pos(20).unwrap();
    h.hover_at(pos);
    h.drag_at(pos);
    h.drop_at(pos);
    wait_for_plan(&mut h);
    let bases = h.state().scenario().bases.clone();
    assert_eq!(bases.len(), 2, "{bases:?}");
    assert_eq!(bases[0].at, hexfleet_core::base::Place::Cell(46), "the sink becomes the first base");
    assert!(matches!(bases[1].at, hexfleet_core::base::Place::Local { .. }), "{bases:?}");
    let plan = h.state().plan().unwrap();
    assert_eq!(plan.bases.len(), 2);
    assert_eq!(plan.bases[1].cell, Some(20), "a base clicked on a cell occupies it");
    assert_eq!(plan.owner[20], None);
    assert_eq!((plan.bases[0].uavs.len(), plan.bases[1].uavs.len()), (2, 2));
    // Rename the new base.
    let name_field = egui_kittest::kittest::By::new().role(egui::accesskit::Role::TextInput).value("base 2");
    h.get(name_field).click();
    replace_text(&mut h, "west track");
    assert_eq!(h.state().scenario().bases[1].name, "west track");
    assert_eq!(h.state().plan().unwrap().bases[1].name, "west track");
    // Drag it from cell 20 to cell 30.
    let (from, to) = (h.state().cell_screen_pos(20).unwrap(), h.state().cell_screen_pos(30).unwrap());
    h.hover_at(from);
    h.drag_at(from);
    h.run_steps(2);
    h.hover_at(from + (to - from) * 0.5);
    h.run_steps(2);
    h.hover_at(to);
    h.run_steps(2);
    h.drop_at(to);
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan().unwrap().bases[1].cell, Some(30), "{:?}", h.state().scenario().bases[1]);
    // A double-click on it: its name field takes the keyboard.
    // (This harness's frames are 0.05 s apart: a double-click's two clicks
    // come within 0.3 s.)
    for _ in 0..2 {
        h.drag_at(to);
        h.step();
        h.drop_at(to);
        h.step();
    }
    replace_text(&mut h, "north pad");
    assert_eq!(h.state().scenario().bases[1].name, "north pad");
    // Selected on the map, Delete removes it: one base left, at a cell, is the sink again.
    h.drag_at(to);
    h.drop_at(to);
    h.run_steps(2);
    h.key_press(egui::Key::Delete);
    wait_for_plan(&mut h);
    assert!(h.state().scenario().bases.is_empty());
    assert_eq!(h.state().scenario().sink, Some(46));
    assert_eq!(h.state().plan().unwrap().bases.len(), 1);
    // Undo each edit.
    let undo = |h: &mut Harness<'static, HexfleetApp>| {
        press(h, egui::Modifiers::COMMAND, egui::Key::Z);
        wait_for_plan(h);
    };
    undo(&mut h);
    assert_eq!(h.state().scenario().bases[1].name, "north pad", "undoing the removal");
    undo(&mut h);
    assert_eq!(h.state().scenario().bases[1].name, "west track", "undoing the rename on the map");
    assert_eq!(h.state().plan().unwrap().bases[1].cell, Some(30));
    undo(&mut h);
    assert_eq!(h.state().plan().unwrap().bases[1].cell, Some(20), "undoing the move");
    undo(&mut h);
    assert_eq!(h.state().scenario().bases[1].name, "base 2", "undoing the rename in the panel");
    undo(&mut h);
    assert!(h.state().scenario().bases.is_empty(), "undoing the addition");
    assert_eq!(h.state().plan().unwrap().bases.len(), 1);
    assert!(!h.state().can_undo());
}

/// Opening an elevation model flies the plan over it (an undoable edit),
/// shades the map under the cells, and a model that cannot be read or does
/// not cover the area changes nothing but the status.
#[test]
fn an_elevation_model_flies_the_plan_above_the_ground_and_a_bad_one_keeps_the_plan() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let example = |name: &str| format!("{}/assets/examples/{name}", env!("CARGO_MANIFEST_DIR"));
    let field = std::fs::read_to_string(example("field.geojson")).unwrap();
    let hill = std::fs::read(example("hill.tif")).unwrap();
    // Over the paper's area in Paris the example hill does not lie: refused, the plan kept.
    let before = h.state().plan_text().unwrap();
    h.state_mut().load_elevation("hill.tif", &hill);
    h.run_steps(2);
    let message = failed_status(h.state());
    assert!(message.contains("hill.tif") && message.contains("does not cover"), "{message}");
    assert!(h.state().scenario().terrain.is_none());
    h.state_mut().load_elevation("broken.tif", &hill[..hill.len() / 3]);
    h.run_steps(2);
    assert!(failed_status(h.state()).contains("broken.tif"));
    assert_eq!(h.state().plan_text().unwrap(), before);
    // Over the example field it flies: altitudes above the ground, climbs counted.
    h.state_mut().load_area_text(OpenKind::Area, "field.geojson", &field);
    wait_for_plan(&mut h);
    let level = h.state().plan().unwrap().clone();
    h.state_mut().load_elevation("hill.tif", &hill);
    wait_for_plan(&mut h);
    let plan = h.state().plan().unwrap();
    plan.check().unwrap();
    let record = plan.terrain.as_ref().expect("flown over the model");
    assert_eq!(record.dems[0].file, "hill.tif");
    assert_eq!(plan.tours, level.tours, "the same tours, flown over the terrain");
    assert!(plan.metrics.makespan_s > level.metrics.makespan_s, "climbs take time");
    assert!(h.state().plan_is_current(), "a flown plan is the scenario's: it can be saved");
    // The metrics panel reports it, and the map shades it (View → Shade the terrain).
    assert!(h.query_by_label_contains("Lowest clearance").is_some());
    assert!(h.state().settings().show_terrain);
    // Undo takes the model off the scenario: the level plan again.
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    assert!(h.state().plan().unwrap().terrain.is_none());
    assert_eq!(h.state().plan().unwrap().tours, level.tours);
}

/// The Sensor control: a camera preset gives the radius, the metrics count
/// the photos, the plan exports as DJI missions, and undo goes back to the
/// sensing radius.
#[test]
fn a_camera_preset_sizes_the_cells_counts_the_photos_and_exports_dji_missions() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let level = h.state().plan().unwrap().clone();
    assert!(h.query_by_label_contains("Photos").is_none());
    h.get_by_label("Sensor").click();
    h.run_steps(2);
    h.get_by_label("DJI Mavic 3 Enterprise (wide camera)").click();
    h.run_steps(2);
    wait_for_plan(&mut h);
    let s = h.state().scenario().clone();
    let setting = s.camera.as_ref().expect("the camera is the scenario's");
    assert_eq!(setting.camera.name, "m3e");
    assert_eq!(s.radius_m, setting.fit(s.mission.altitude_m).radius_m, "the radius follows the camera");
    let plan = h.state().plan().unwrap().clone();
    assert!(plan.cells.len() > level.cells.len(), "smaller cells than the 20 m sensing range");
    let photos = hexfleet_core::photos::photos(&plan).unwrap();
    assert_eq!(photos.photos, plan.cells.len() - 1, "a photo at every cell but the sink's");
    assert!(h.query_by_label_contains(&format!("{} (", photos.photos)).is_some(), "photo count not shown");
    // The GSD drives the altitude.
    h.get_by_role_and_label(egui::accesskit::Role::RadioButton, "GSD").click();
    h.run_steps(2);
    wait_for_plan(&mut h);
    let s = h.state().scenario().clone();
    let gsd = s.camera.as_ref().unwrap().gsd_cm.expect("a target GSD");
    assert!((s.camera.as_ref().unwrap().camera.gsd_cm(s.mission.altitude_m) - gsd).abs() < 1e-9);
    // File → Export writes one .kmz per UAV.
    let dir = std::env::temp_dir().join(format!("hexfleet-ui-dji-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    h.state_mut().export_to(hexfleet_core::export::Format::Dji, &dir);
    let kmz = std::fs::read(dir.join("uav-00.kmz")).expect("a DJI mission");
    assert!(kmz.starts_with(b"PK\x03\x04"));
    let _ = std::fs::remove_dir_all(&dir);
    // Undo, twice: the sensing radius again, and the paper's plan.
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    assert!(h.state().scenario().camera.is_none());
    assert_eq!(h.state().plan().unwrap().tours, level.tours);
}

/// Clicks the secondary (right) button at `pos`.
fn right_click_at(h: &mut Harness<'static, HexfleetApp>, pos: egui::Pos2) {
    h.hover_at(pos);
    h.step();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Secondary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    }
    h.run_steps(3);
}

/// The mission in time: dragging the clock's slider shows every UAV where
/// it is at that moment; *Lost here* on a UAV's timeline row re-plans from
/// the moment; Undo gives back the plan as it was, Redo the re-plan; *Back
/// now* on a UAV's marker on the map re-plans too.
#[test]
fn the_time_slider_shows_the_uavs_and_a_uav_lost_through_the_ui_is_re_planned_and_undone() {
    use hexfleet_core::motion::{Activity, Motion};
    let mut h = harness();
    wait_for_plan(&mut h);
    let original = h.state().plan_text().unwrap();
    let makespan = h.state().plan().unwrap().metrics.makespan_s;
    assert_eq!(h.state().mission_time(), None, "the map shows the plan until the clock is used");
    // Drag the mission time to half the makespan.
    let rect = h.get_by_role_and_label(egui::accesskit::Role::Slider, "Mission time").rect();
    let (y, x) = (rect.center().y, |f: f32| rect.left() + 2.0 + (rect.width() - 4.0) * f);
    h.hover_at(egui::pos2(x(0.0), y));
    h.drag_at(egui::pos2(x(0.0), y));
    h.step();
    for k in 1..=10 {
        h.hover_at(egui::pos2(x(0.05 * k as f32), y));
        h.step();
    }
    h.drop_at(egui::pos2(x(0.5), y));
    h.run_steps(3);
    let t = h.state().mission_time().expect("the slider shows the moment");
    assert!((t / makespan - 0.5).abs() < 0.05, "the slider at half way shows {t} of {makespan} s");
    // Every UAV's marker is where the plan's tracks put it at t.
    let motion = Motion::new(h.state().plan().unwrap()).unwrap();
    let texts = painted_texts(&h);
    for (u, s) in motion.at(t).uavs.iter().enumerate() {
        let at = h.state().world_screen_pos(s.at).unwrap();
        let drawn = texts.iter().any(|(p, text)| *text == u.to_string() && p.distance(at) < 16.0);
        assert!(drawn, "UAV {u}'s marker is not drawn at {at:?}");
    }
    let flying = (0..4).find(|&u| matches!(motion.uav_at(u, t).activity, Activity::Flying { .. })).unwrap();
    // Lose it through its timeline row's context menu.
    let label = format!("UAV {flying}");
    let row = texts.iter().filter(|(_, text)| *text == label).map(|(p, _)| *p).max_by(|a, b| a.y.total_cmp(&b.y));
    let row = row.expect("the timeline names the UAV");
    right_click_at(&mut h, row + egui::vec2(160.0, 6.0));
    h.get_by_label("Lost here").click();
    h.run_steps(3);
    let replanned = h.state().plan().unwrap().clone();
    let r = replanned.replan.as_ref().expect("a re-plan");
    assert_eq!(r.lost().iter().map(|l| l.0).collect::<Vec<_>>(), vec![flying]);
    assert!((r.at_s - t).abs() < 1e-9, "re-planned at {} not {t}", r.at_s);
    assert!(r.open_cells > 0);
    assert!(replanned.check().is_ok(), "{:?}", replanned.check());
    assert!(replanned.schedule.uavs[flying].iter().all(|s| s.takeoff_s <= t), "no sortie of the lost UAV after t");
    let status = h.state().file_status().map(FileStatus::text).unwrap_or_default();
    assert!(status.contains("lost at") && status.contains("re-planned"), "{status}");
    assert!(h.state().window_title().starts_with("• "), "a re-plan is an unsaved change");
    let replanned_text = h.state().plan_text().unwrap();
    // Undo: the plan as it was, shown at once; Redo: the re-plan again.
    h.get_by_label("Edit").click();
    h.run_steps(2);
    h.get_by_label_contains("Undo").click();
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan_text().unwrap(), original);
    assert!(h.state().plan().unwrap().replan.is_none());
    press(&mut h, shift_command(), egui::Key::Z);
    h.run_steps(3);
    assert_eq!(h.state().plan_text().unwrap(), replanned_text);
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan_text().unwrap(), original);
    // Back now, from a flying UAV's marker on the map.
    let other = (0..4).find(|&u| u != flying && matches!(motion.uav_at(u, t).activity, Activity::Flying { .. }));
    let other = other.expect("a second UAV in the air");
    let at = h.state().world_screen_pos(motion.uav_at(other, t).at).unwrap();
    right_click_at(&mut h, at);
    assert!(h.query_by_label("Lost here").is_some(), "the marker's menu opened");
    h.get_by_label("Back now").click();
    h.run_steps(3);
    let plan = h.state().plan().unwrap();
    let events = &plan.replan.as_ref().expect("a re-plan").events;
    assert!(
        matches!(events.as_slice(), [hexfleet_core::events::Event::Back { uav, .. }] if *uav == other),
        "{events:?}"
    );
    assert!(plan.check().is_ok());
}

/// *Landing pads* and *Batteries* in the fleet panel: one pad makes the
/// UAVs take off one after the other; batteries show once there is an
/// endurance, two of an hour's charge by default.
#[test]
fn landing_pads_and_batteries_set_in_the_panel_reach_the_schedule() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let before = h.state().plan().unwrap().schedule.clone();
    let waits = |s: &hexfleet_core::schedule::Schedule| (0..s.uavs.len()).map(|u| s.wait_s(u)).sum::<f64>();
    assert_eq!(waits(&before), 0.0);
    h.get_by_label("Landing pads").click();
    wait_for_plan(&mut h);
    let pads = hexfleet_core::base::Pads { count: 1, interval_s: 30.0 };
    assert_eq!(h.state().scenario().pads, Some(pads));
    let after = &h.state().plan().unwrap().schedule;
    let mut takeoffs: Vec<f64> = after.uavs.iter().filter_map(|s| s.first()).map(|s| s.takeoff_s).collect();
    takeoffs.sort_by(f64::total_cmp);
    assert_eq!(takeoffs[0], 0.0);
    assert!(takeoffs.windows(2).all(|w| w[1] - w[0] >= 30.0 - 1e-9), "one pad, 30 s apart at least: {takeoffs:?}");
    assert!(waits(after) > 0.0 && after.makespan_s() > before.makespan_s());
    assert!(h.query_by_label("Batteries").is_none(), "no batteries without an endurance");
    h.get_by_label("Endurance").click();
    wait_for_plan(&mut h);
    h.get_by_label("Batteries").click();
    wait_for_plan(&mut h);
    let batteries = hexfleet_core::fleet::Batteries { count: 2, charge_s: 3600.0 };
    assert_eq!(h.state().scenario().fleet.batteries, Some(batteries));
    assert!(h.state().plan().unwrap().check().is_ok());
}

#[test]
fn a_points_file_opened_in_the_app_is_planned_as_a_points_mission_and_undone() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let before = h.state().plan_text().unwrap();
    // A bad file names its row and keeps the plan.
    h.state_mut().load_points("nodes.csv", b"x_m,y_m,name\n0,0,A\n0,0,B\n");
    h.run_steps(2);
    let message = failed_status(h.state());
    assert!(message.contains("point 1 (\"A\") and point 2 (\"B\")"), "{message}");
    assert_eq!(h.state().plan_text().unwrap(), before);
    let rows = (0..30).fold(String::new(), |mut out, i| {
        let _ = std::fmt::Write::write_fmt(&mut out, format_args!("{},{},Node {i}\n", (i * 37) % 400, (i * 53) % 300));
        out
    });
    h.state_mut().load_points("nodes.csv", format!("x_m,y_m,name\n{rows}").as_bytes());
    wait_for_plan(&mut h);
    let plan = h.state().plan().unwrap();
    plan.check().unwrap();
    assert_eq!(plan.scenario.points.as_ref().map(Vec::len), Some(30));
    assert_eq!(plan.cells.len(), 30, "the points are the plan's cells");
    assert!(plan.tours.iter().all(|t| t[0] as usize >= 30), "every UAV flies from its base, not from a point");
    match h.state().file_status() {
        Some(FileStatus::Done(text)) => assert!(text.contains("opened 30 points"), "{text}"),
        other => panic!("expected the points opened, got {other:?}"),
    }
    assert!(h.query_by_label("Points").is_some(), "the fleet panel counts points");
    press(&mut h, egui::Modifiers::COMMAND, egui::Key::Z);
    wait_for_plan(&mut h);
    assert_eq!(h.state().plan_text().unwrap(), before, "one undo step back to the area");
}

#[test]
fn a_wind_set_in_the_panel_slows_the_plan_shows_its_arrow_and_the_dial_turns_it() {
    let mut h = harness();
    wait_for_plan(&mut h);
    let calm = h.state().plan().unwrap().metrics.makespan_s;
    h.get_by_label("Wind").click();
    h.run_steps(2);
    h.get_by_label("Plan in a wind").click();
    wait_for_plan(&mut h);
    let wind = h.state().scenario().mission.wind.expect("a wind");
    assert_eq!((wind.speed_mps, wind.from_deg), (5.0, 270.0));
    let plan = h.state().plan().unwrap();
    plan.check().unwrap();
    let metrics = plan.metrics.wind.as_ref().expect("the wind's metrics");
    assert!(plan.metrics.makespan_s > calm, "{} vs calm {calm}", plan.metrics.makespan_s);
    assert!(metrics.back_to_back_s > metrics.calm_makespan_s + 1.0, "the wind slows the same sorties");
    // The map's arrow says the wind; the timeline runs in wind time.
    let texts = painted_texts(&h);
    assert!(texts.iter().any(|(_, t)| t == "5.0 m/s from 270°"), "no wind label among the painted texts");
    let stamp = hexfleet_core::metrics::clock(plan.metrics.makespan_s);
    assert!(texts.iter().any(|(_, t)| t.contains(&format!("makespan {stamp}"))), "the timeline's makespan {stamp}");
    // A click at the dial's top sets a northerly.
    let dial = h.get_by_label("Wind direction").rect();
    let top = egui::pos2(dial.center().x, dial.top() + 10.0);
    h.hover_at(top);
    h.drag_at(top);
    h.drop_at(top);
    wait_for_plan(&mut h);
    assert_eq!(h.state().scenario().mission.wind.map(|w| w.from_deg), Some(0.0));
    assert!(painted_texts(&h).iter().any(|(_, t)| t == "5.0 m/s from 0°"));
}

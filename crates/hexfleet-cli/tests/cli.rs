//! The `hexfleet` binary end to end.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn hexfleet(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hexfleet")).args(args).output().expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn plan_prints_the_per_uav_table_and_fleet_metrics() {
    let o = hexfleet(&[
        "plan", "--area", "300x300", "--radius", "20", "--uavs", "4", "--sink", "46", "--method", "cluster",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("85 cells, sink 46, 4 UAVs"), "{text}");
    for start in ["37", "38", "54", "55"] {
        assert!(text.lines().any(|l| l.split_whitespace().nth(1) == Some(start)), "start {start} missing:\n{text}");
    }
    for label in
        ["Jain (cells)", "Jain (distance)", "average distance", "lattice lower bound", "assignment time", "tour time"]
    {
        assert!(text.contains(label), "{label} missing:\n{text}");
    }
}

/// `--only-needed`: the CLI's timed planning gives the plan of the core's
/// stepped run (the app's), with fewer UAVs flying; a method it does not
/// apply to is refused, naming the flag's setting.
#[test]
fn only_needed_flies_fewer_uavs_and_plans_as_the_core_does() {
    let args = ["plan", "--area", "300x300", "--uavs", "16", "--method", "balanced", "--only-needed"];
    let o = hexfleet(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("of 16 UAVs fly (only those needed)"), "{text}");
    let o = hexfleet(&[&args[..], &["--json"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let mut scenario =
        hexfleet_core::Scenario { uavs: 16, ..hexfleet_core::Scenario::paper(300.0, hexfleet_core::Method::Balanced) };
    scenario.fleet.only_needed = true;
    let core = hexfleet_core::plan(&scenario).expect("plans");
    assert!(core.starts.len() < 16, "every UAV flies");
    assert_eq!(stdout(&o).trim_end(), core.to_json().trim_end());
    let o = hexfleet(&["plan", "--area", "300x300", "--uavs", "8", "--method", "cluster", "--only-needed"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("only_needed"), "{}", stderr(&o));
}

#[test]
fn json_output_is_the_plan_and_out_writes_the_same_bytes() {
    let dir = std::env::temp_dir().join(format!("hexfleet-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("plan.json");
    let o = hexfleet(&["plan", "--method", "coalition", "--layout", "cover", "--json", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let printed = stdout(&o);
    let plan = hexfleet_core::Plan::from_json(&printed).unwrap();
    assert_eq!(plan.scenario.method, hexfleet_core::Method::Coalition);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), printed);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_arguments_exit_non_zero_naming_the_argument() {
    let cases: [(&[&str], &str); 8] = [
        (&["plan", "--radius", "-1"], "--radius"),
        (&["plan", "--radius", "abc"], "--radius"),
        (&["plan", "--area", "300"], "--area"),
        (&["plan", "--uavs", "0"], "--uavs"),
        (&["plan", "--sink", "9999"], "--sink"),
        (&["plan", "--method", "magic"], "--method"),
        (&["plan", "--firmware", "nope"], "--firmware"),
        (&["export", "--plan", "plan.json", "--format", "nope", "--out", "out"], "--format"),
    ];
    for (args, flag) in cases {
        let o = hexfleet(args);
        assert!(!o.status.success(), "{args:?} succeeded");
        let err = stderr(&o);
        assert!(err.contains(flag), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn paper_prints_both_methods_for_every_config_and_writes_csv() {
    let csv = std::env::temp_dir().join(format!("hexfleet-paper-{}.csv", std::process::id()));
    let o = hexfleet(&["paper", "--csv", csv.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for (side, cells) in [(200, 39), (250, 63), (300, 85), (350, 120), (400, 161)] {
        for method in ["cluster", "coalition", "coalition-all", "balanced"] {
            assert!(
                text.lines().any(|l| {
                    let f: Vec<&str> = l.split_whitespace().collect();
                    f.len() > 3 && f[0] == side.to_string() && f[1] == method && f[2] == cells.to_string()
                }),
                "{side} {method} missing:\n{text}"
            );
        }
    }
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), 21);
    assert!(rows.lines().nth(1).unwrap().starts_with("200,cluster,39,"));
    // The coalition method's reading matches the paper's Table I: every
    // free cell switches once (cells - 4 starts - the sink), as the paper's
    // own column says; coalition-all (every cell plays) switches more.
    for line in rows.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (cells, switches): (usize, usize) = (f[2].parse().unwrap(), f[11].parse().unwrap());
        match f[1] {
            "coalition" => {
                assert_eq!(switches, cells - 5, "{line}");
                assert_eq!(f[15], f[11], "the paper's switches: {line}");
            }
            "coalition-all" => assert!(switches > cells - 5, "{line}"),
            _ => {}
        }
    }
    std::fs::remove_file(&csv).unwrap();
    assert!(text.contains("Tours: paper"), "{text}");
}

#[test]
fn paper_readings_rank_the_readings_of_algorithm_2() {
    let o = hexfleet(&["paper", "--readings"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let rows: Vec<&str> =
        text.lines().filter(|l| l.starts_with("singletons") || l.starts_with("all players")).collect();
    assert_eq!(rows.len(), 18, "{text}");
    // Best first, and the coalition method is the best reading.
    assert!(rows[0].contains("[coalition]") && rows[0].ends_with("<- best"), "{text}");
    let scores: Vec<f64> = rows
        .iter()
        .map(|r| r.trim_end_matches(" <- best").split_whitespace().last().unwrap().parse().unwrap())
        .collect();
    assert!(scores.windows(2).all(|w| w[0] <= w[1]), "{scores:?}");
    // Today's first reading is kept, as coalition-all, with its own figures.
    let all = rows.iter().find(|r| r.contains("[coalition-all]")).unwrap();
    assert!(all.contains("44/75/94/150/206"), "{all}");
}

#[test]
fn paper_figures_are_svg_charts_with_the_papers_values() {
    let dir = std::env::temp_dir().join(format!("hexfleet-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = hexfleet(&["paper", "--figures", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let names = [
        "fig5-cells-per-uav.svg",
        "fig6-jain-cells.svg",
        "fig7-jain-distance.svg",
        "fig8-average-distance.svg",
        "table1-time.svg",
        "table1-switches.svg",
        "table1-iterations.svg",
    ];
    for name in names {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{name}");
        let series: &[&str] = if name.contains("switches") || name.contains("iterations") {
            &["coalition ", "coalition-all "]
        } else {
            &["cluster\n", "coalition\n", "coalition-all\n", "balanced\n"]
        };
        for label in series {
            assert!(svg.contains(&format!("\n{label}")), "{name}: no {label} series");
        }
    }
    // The paper's own values are drawn beside ours where it states them.
    for name in ["fig6-jain-cells.svg", "table1-time.svg", "table1-switches.svg"] {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(svg.contains("(paper"), "{name}: no paper series");
        assert!(svg.contains("<polygon"), "{name}: no paper markers");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn killing_a_save_leaves_the_old_or_the_new_file_whole() {
    let dir = std::env::temp_dir().join(format!("hexfleet-kill-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("plan.json");
    // Plans of ~6,000 cells: about 0.6 MB to write. Before each round the file
    // holds plan A (3 UAVs); each save, killed or not, writes plan B (5 UAVs).
    let plan_args = |uavs: &'static str| ["plan", "--area", "2500x2500", "--uavs", uavs];
    let json = |uavs| {
        let o = hexfleet(&[&plan_args(uavs)[..], &["--json"]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        o.stdout
    };
    let old = json("3");
    let started = Instant::now();
    let new = json("5");
    let save_time = started.elapsed();
    assert_ne!(old, new);
    std::fs::write(&out, &old).unwrap();
    let stamp = |path: &Path| std::fs::metadata(path).ok().map(|m| (m.len(), m.modified().ok()));
    let (mut seen_old, mut seen_new) = (0, 0);
    for round in 0..24u32 {
        let before = stamp(&out);
        let mut child = Command::new(env!("CARGO_BIN_EXE_hexfleet"))
            .args(plan_args("5"))
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let killed = match round % 4 {
            // Kill at a spread of moments, from at once (planning) to past the
            // end of the save (11 steps of a tenth of the time one takes).
            0 | 1 => {
                std::thread::sleep(save_time * (round / 4 * 2 + round % 4) / 10);
                true
            }
            // Kill the moment the file changes: a save that writes the file
            // in place is caught with the file half written (or empty).
            2 => {
                let deadline = Instant::now() + save_time * 10 + Duration::from_secs(2);
                while stamp(&out) == before && child.try_wait().unwrap().is_none() && Instant::now() < deadline {}
                true
            }
            // No kill: the save finishes.
            _ => false,
        };
        if killed {
            let _ = child.kill();
        }
        let status = child.wait().unwrap();
        let now = std::fs::read(&out).expect("the plan file is always there");
        if now == old {
            seen_old += 1;
        } else if now == new {
            seen_new += 1;
            std::fs::write(&out, &old).unwrap();
        } else {
            let parsed = hexfleet_core::Plan::from_json(&String::from_utf8_lossy(&now)).err();
            panic!("round {round} ({status}): torn file of {} bytes, neither A nor B: {parsed:?}", now.len());
        }
        if !killed {
            assert!(status.success(), "round {round}: {status}");
        }
    }
    // Early kills leave the old file; saves that finish leave the new one.
    assert!(seen_old > 0 && seen_new > 0, "old {seen_old} times, new {seen_new} times");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bench_prints_a_row_per_method_with_the_cell_count() {
    let o = hexfleet(&[
        "bench",
        "--cells",
        "300",
        "--uavs",
        "2",
        "--methods",
        "cluster,balanced",
        "--zones",
        "0,3",
        "--polygon-cells",
        "400",
        "--endurances",
        "200",
        "--fleet-cells",
        "400",
        "--points",
        "40",
        "--winds",
        "3,14",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let (grid_rows, rest) = text.split_once("polygon area").expect("a polygon-area table");
    let (polygon_rows, rest) = rest.split_once("fleets").expect("a fleet table");
    let (fleet_rows, points_rows) = rest.split_once("points,").expect("a points table");
    let (fleet_rows, wind_rows) = fleet_rows.split_once("wind from").expect("a wind table");
    // Wind: at 3 m/s a plan within its bound; 14 m/s is refused for 15 m/s UAVs.
    let wind: Vec<Vec<&str>> = wind_rows
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|f| f.len() > 3 && f[0].parse::<usize>().is_ok())
        .collect();
    assert_eq!(wind.len(), 2, "{text}");
    let secs = |clock: &str| clock.split(':').fold(0.0, |t, part| t * 60.0 + part.parse::<f64>().unwrap());
    let w = &wind[0];
    let n = w.len();
    assert!(w[1] == "200" && w[2] == "3", "{text}");
    assert!(secs(w[n - 4]) >= secs(w[n - 3]), "the makespan is never below its bound:\n{text}");
    assert!(wind[1].join(" ").contains("refused: wind: the fleet (15 m/s)"), "{text}");
    // Points: one row of 40 points, its longest tour at or above its bound.
    let points: Vec<Vec<&str>> = points_rows
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|f| f.len() > 8 && f[0].parse::<usize>().is_ok() && f.last().is_some_and(|g| g.ends_with('%')))
        .collect();
    assert_eq!(points.len(), 1, "{text}");
    let n = points[0].len();
    let (longest, bound): (f64, f64) = (points[0][n - 3].parse().unwrap(), points[0][n - 2].parse().unwrap());
    assert!(points[0][0] == "40" && longest >= bound && bound > 0.0, "{text}");
    // Fleets: uniform and mixed, cluster and balanced, about 400 cells, several sorties each.
    let fleet: Vec<Vec<&str>> = fleet_rows
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|f| f.len() > 10 && f[0].parse::<usize>().is_ok())
        .collect();
    let kinds: Vec<&str> = fleet.iter().map(|f| f[2]).collect();
    assert_eq!(kinds, ["cluster", "balanced", "cluster/mix", "balanced/mix"], "{text}");
    for f in &fleet {
        let cells: usize = f[0].parse().unwrap();
        assert!((300..=500).contains(&cells) && f[1] == "200", "{text}");
        // (Durations hold a space: read the last columns from the end.)
        let n = f.len();
        let sorties: usize = f[n - 5].parse().unwrap();
        assert!(sorties > 16, "16 UAVs of 200 s need more than one sortie each:\n{text}");
        let ratio: f64 = f[n - 2].parse().unwrap();
        assert!(ratio >= 1.0, "the makespan is never below its lower bound:\n{text}");
    }
    // Polygon areas: one row per zone count, about 400 cells each.
    let polygon: Vec<Vec<&str>> = polygon_rows
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|f| f.len() > 3 && f[0].parse::<usize>().is_ok())
        .collect();
    assert_eq!(polygon.iter().map(|f| f[1]).collect::<Vec<_>>(), ["0", "3"], "{text}");
    for f in &polygon {
        let cells: usize = f[0].parse().unwrap();
        assert!((300..=500).contains(&cells), "about 400 cells expected:\n{text}");
    }
    let rows: Vec<Vec<&str>> = grid_rows
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|f| f.len() > 3 && f[0].parse::<usize>().is_ok())
        .collect();
    let methods: Vec<&str> = rows.iter().map(|f| f[2]).collect();
    assert_eq!(methods, ["cluster", "balanced"], "{text}");
    for f in &rows {
        let cells: usize = f[0].parse().unwrap();
        assert!((270..=330).contains(&cells), "about 300 cells expected:\n{text}");
        assert_eq!(f[0], rows[0][0], "both methods plan the same area:\n{text}");
        assert_eq!(f[1], "2", "{text}");
    }
}

#[test]
fn bench_json_prints_one_object_per_row_with_the_longest_step() {
    let o = hexfleet(&[
        "bench",
        "--cells",
        "300",
        "--uavs",
        "2",
        "--methods",
        "cluster,coalition",
        "--zones",
        "--endurances",
        "--points",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(rows.len(), 2, "{}", stdout(&o));
    for (row, method) in rows.iter().zip(["cluster", "coalition"]) {
        assert_eq!(row["table"], "scale");
        assert_eq!(row["method"], method);
        assert_eq!(row["uavs"], 2);
        let cells = row["cells"].as_u64().unwrap();
        assert!((270..=330).contains(&cells), "{row}");
        for key in ["assign_s", "tours_s", "longest_step_ms"] {
            assert!(row[key].as_f64().is_some_and(|v| v >= 0.0), "{key} in {row}");
        }
        // Peak memory where the system tells it (Linux), else null.
        assert!(row["peak_mib"].is_null() || row["peak_mib"].as_f64().is_some_and(|v| v > 0.0), "{row}");
        // One step at a time: more steps than cells (one a turn, and the tours').
        assert!(row["steps"].as_u64().unwrap() > cells, "{row}");
        let longest = row["longest_step_ms"].as_f64().unwrap();
        assert!(longest > 0.0, "{row}");
        let by_phase = &row["longest_step_ms_by_phase"];
        let max = ["assign", "tours", "sorties"].iter().map(|k| by_phase[k].as_f64().unwrap()).fold(0.0, f64::max);
        assert!((longest - max).abs() < 1e-9, "{row}");
    }
}

/// The names of the entries of `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    names
}

#[test]
fn export_writes_whole_folders_replaces_only_earlier_exports_and_refuses_a_bad_plan() {
    let dir = std::env::temp_dir().join(format!("hexfleet-export-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let plan_path = dir.join("plan.json");
    let p = plan_path.to_str().unwrap();
    assert!(hexfleet(&["plan", "--area", "200x200", "--out", p]).status.success());
    let export = |format: &str, out: &Path| {
        hexfleet(&["export", "--plan", p, "--format", format, "--out", out.to_str().unwrap()])
    };
    let per_uav = |ext: &str| (0..4).map(|u| format!("uav-{u:02}.{ext}")).collect::<Vec<_>>();
    let one = |name: &str| vec![name.to_owned()];
    for (format, files) in [
        ("qgc", per_uav("plan")),
        ("wpl", per_uav("waypoints")),
        ("kml", one("plan.kml")),
        ("geojson", one("plan.geojson")),
        ("csv", one("waypoints.csv")),
    ] {
        let out = dir.join(format);
        let o = export(format, &out);
        assert!(o.status.success(), "{format}: {}", stderr(&o));
        assert_eq!(names(&out), files, "{format}");
        let printed: Vec<String> = stdout(&o).lines().map(str::to_owned).collect();
        assert_eq!(printed.len(), files.len(), "{format}: {printed:?}");
        for (line, file) in printed.iter().zip(&files) {
            assert!(line.ends_with(&out.join(file).display().to_string()), "{format}: {line}");
        }
    }
    // Exporting into an earlier export replaces it as a whole: nothing of it is left.
    let qgc = dir.join("qgc");
    let o = export("kml", &qgc);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(names(&qgc), ["plan.kml"]);
    // No temporary or set-aside folder is left beside the exports.
    assert_eq!(names(&dir), ["csv", "geojson", "kml", "plan.json", "qgc", "wpl"]);
    // A folder that holds anything else is never replaced nor written into.
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    let o = export("qgc", &mine);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--out"), "{}", stderr(&o));
    assert!(stderr(&o).contains("notes.txt"), "{}", stderr(&o));
    assert_eq!(names(&mine), ["notes.txt"]);
    assert_eq!(std::fs::read_to_string(mine.join("notes.txt")).unwrap(), "keep me");
    // A folder whose parent does not exist (a typo in --out) is refused,
    // naming the parent, and no folder is made.
    let o = export("qgc", &dir.join("typo").join("qgc"));
    assert!(!o.status.success());
    assert!(stderr(&o).contains(&dir.join("typo").display().to_string()), "{}", stderr(&o));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    assert!(!dir.join("typo").exists(), "a folder was made for a typo");
    // A plan that cannot be read is refused, naming --plan, before anything is written.
    std::fs::write(&plan_path, "{ \"schema_version\": 99 }").unwrap();
    let o = export("kml", &dir.join("x"));
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--plan") && stderr(&o).contains("schema_version 99"), "{}", stderr(&o));
    assert!(!dir.join("x").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

fn example(name: &str) -> String {
    format!("{}/../../assets/examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn a_polygon_field_with_no_fly_zones_is_planned_and_exported_with_its_detours() {
    let dir = std::env::temp_dir().join(format!("hexfleet-cli-area-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("field.json");
    let (field, zones) = (example("field.geojson"), example("no-fly.geojson"));
    let o = hexfleet(&[
        "plan",
        "--area-file",
        &field,
        "--no-fly",
        &zones,
        "--no-fly-margin",
        "10",
        "--uavs",
        "4",
        "--method",
        "balanced",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.starts_with("polygon area (3 no-fly zones)"), "{text}");
    let plan = hexfleet_core::Plan::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(plan.scenario.area.as_ref().unwrap().no_fly.len(), 2);
    // The KML field gives the same cells as the GeoJSON one.
    let kml = hexfleet(&["plan", "--area-file", &example("field.kml"), "--json"]);
    let geojson = hexfleet(&["plan", "--area-file", &field, "--json"]);
    assert!(kml.status.success(), "{}", stderr(&kml));
    let cells = |o: &Output| hexfleet_core::Plan::from_json(&stdout(o)).unwrap().cells.len();
    assert_eq!(cells(&kml), cells(&geojson));
    // The CSV export carries turn points around the zones.
    let folder = dir.join("csv");
    let o =
        hexfleet(&["export", "--plan", out.to_str().unwrap(), "--format", "csv", "--out", folder.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(folder.join("waypoints.csv")).unwrap();
    assert!(csv.lines().any(|l| l.ends_with(",detour,")), "no detour waypoints");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sinks_by_position_and_bad_area_files_get_clear_errors() {
    let field = example("field.geojson");
    let zones = example("no-fly.geojson");
    // LAT,LON: the cell containing that point.
    let o = hexfleet(&["plan", "--area-file", &field, "--sink", "48.3115,1.7500", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan = hexfleet_core::Plan::from_json(&stdout(&o)).unwrap();
    assert_eq!(plan.scenario.sink, Some(plan.sink));
    // A point in the road corridor (a no-fly zone).
    let o = hexfleet(&["plan", "--area-file", &field, "--no-fly", &zones, "--sink", "48.3143,1.7550"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--sink") && stderr(&o).contains("no-fly zone"), "{}", stderr(&o));
    // Swapped coordinates in a file.
    let dir = std::env::temp_dir().join(format!("hexfleet-cli-bad-area-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("swapped.geojson");
    std::fs::write(
        &bad,
        r#"{"type":"Polygon","coordinates":[[[48.85,2.35],[48.86,2.35],[48.86,120.0],[48.85,2.35]]]}"#,
    )
    .unwrap();
    let o = hexfleet(&["plan", "--area-file", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("swapped.geojson") && err.contains("latitude 120") && err.contains("swapped"), "{err}");
    let o = hexfleet(&["plan", "--no-fly", &zones]);
    assert!(!o.status.success() && stderr(&o).contains("--area-file"), "{}", stderr(&o));
    let o = hexfleet(&["plan", "--area-file", "/nonexistent/area.kml"]);
    assert!(!o.status.success() && stderr(&o).contains("/nonexistent/area.kml"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn endurance_and_fleet_files_plan_sorties_print_them_and_export_one_mission_each() {
    let dir = std::env::temp_dir().join(format!("hexfleet-fleet-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // The paper's 400 m square, 300 s endurance: the sortie table and the makespan.
    let o = hexfleet(&["plan", "--area", "400x400", "--endurance", "300", "--method", "balanced"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("300 s endurance; 120 s turnaround, 20 % reserve"), "{text}");
    let sorties: Vec<Vec<&str>> = text
        .lines()
        .skip_while(|l| !l.contains("takeoff"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert!(sorties.len() >= 8, "{text}");
    for f in &sorties {
        // UAV, sortie, cells, distance, flight h:mm:ss within 240 s usable.
        let flight: Vec<u64> = f[4].split(':').map(|x| x.parse().unwrap()).collect();
        assert!(flight[0] * 3600 + flight[1] * 60 + flight[2] <= 240, "{f:?}");
    }
    assert!(text.lines().any(|l| l.starts_with("makespan") && l.contains("lower bound")), "{text}");
    // A mixed fleet from a file: names in the table, one sortie or more each.
    let fleet = example("mixed-fleet.json");
    let plan_path = dir.join("mixed.json");
    let o = hexfleet(&[
        "plan",
        "--area",
        "400x400",
        "--fleet",
        &fleet,
        "--method",
        "balanced",
        "--out",
        plan_path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("4 UAVs") && text.contains("Long-range quad A") && text.contains("Small quad D"), "{text}");
    // Exports: one QGroundControl mission per sortie.
    let out = dir.join("qgc");
    let o =
        hexfleet(&["export", "--plan", plan_path.to_str().unwrap(), "--format", "qgc", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan_path).unwrap()).unwrap();
    let mut expected = Vec::new();
    for (u, list) in plan["sorties"].as_array().unwrap().iter().enumerate() {
        for k in 1..=list.as_array().unwrap().len() {
            expected.push(format!("uav-{u:02}-s{k:02}.plan"));
        }
    }
    assert!(expected.len() > 4);
    assert_eq!(names(&out), expected);
    // Bad fleets: one line naming what is wrong, nothing written.
    let bad = dir.join("bad.json");
    let check = |args: &[&str], wants: &[&str]| {
        let o = hexfleet(args);
        assert!(!o.status.success(), "{args:?} accepted");
        let err = stderr(&o);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        for w in wants {
            assert!(err.contains(w), "{args:?}: {err} (wants {w})");
        }
    };
    std::fs::write(&bad, r#"[{"name":"a","speed_mps":10,"hover_s":5,"endurance_s":600,"battery":"x"}]"#).unwrap();
    check(&["plan", "--fleet", bad.to_str().unwrap()], &["--fleet", "bad.json", "unknown field `battery`"]);
    std::fs::write(&bad, "[]").unwrap();
    check(&["plan", "--fleet", bad.to_str().unwrap()], &["--fleet", "empty"]);
    std::fs::write(&bad, r#"[{"name":"a","speed_mps":-2,"hover_s":5}]"#).unwrap();
    check(&["plan", "--fleet", bad.to_str().unwrap()], &["--fleet", "UAV 0", "speed_mps"]);
    check(&["plan", "--fleet", dir.join("missing.json").to_str().unwrap()], &["--fleet", "cannot read"]);
    check(&["plan", "--uavs", "3", "--fleet", &fleet], &["--uavs 3", "lists 4 UAVs"]);
    check(&["plan", "--endurance", "-5"], &["--endurance", "endurance_s"]);
    check(&["plan", "--endurance", "10"], &["--endurance/--fleet", "cannot reach even its start cell"]);
    check(&["plan", "--endurance", "NaN"], &["--endurance", "endurance_s"]);
    check(&["plan", "--endurance", "300", "--reserve", "1.5"], &["--reserve"]);
    check(
        &["plan", "--area", "400x400", "--endurance", "31.25"],
        &["--endurance/--fleet", "cell", "needs an endurance of at least"],
    );
    // (A clash of flags is clap's error, with its usage lines.)
    let o = hexfleet(&["plan", "--endurance", "300", "--fleet", &fleet]);
    assert!(!o.status.success() && stderr(&o).contains("'--endurance <S>' cannot be used with '--fleet"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_closed_output_pipe_stops_the_program_quietly() {
    // As `hexfleet paper | head -0`: the reader is gone before the first line.
    for args in [&["paper"][..], &["bench", "--cells", "1000", "--uavs", "4", "--methods", "cluster", "--points"][..]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_hexfleet"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("the binary ends");
        let err = stderr(&out);
        assert!(out.status.success(), "{args:?}: {:?} {err}", out.status);
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}

/// The same inputs give the same plan file, byte for byte, from two
/// processes (each with its own hash seeds, allocations and thread
/// schedule; the tours are optimised in parallel): every method, a field
/// with no-fly zones, a fleet with an endurance and a mixed fleet. The
/// exports of the two files are compared too.
#[test]
fn two_processes_write_the_same_plan_and_export_bytes() {
    let dir = std::env::temp_dir().join(format!("hexfleet-determinism-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/examples");
    let field = examples.join("field.geojson");
    let zones = examples.join("no-fly.geojson");
    let fleet = examples.join("mixed-fleet.json");
    let (field, zones, fleet) = (field.to_str().unwrap(), zones.to_str().unwrap(), fleet.to_str().unwrap());
    let mut cases: Vec<Vec<&str>> = ["cluster", "coalition", "coalition-all", "balanced"]
        .iter()
        .map(|&m| vec!["--area", "500x400", "--uavs", "6", "--method", m])
        .collect();
    cases.push(vec!["--area-file", field, "--no-fly", zones, "--no-fly-margin", "10", "--method", "balanced"]);
    cases.push(vec!["--area", "400x400", "--endurance", "300", "--method", "balanced"]);
    cases.push(vec!["--area", "400x400", "--fleet", fleet, "--method", "coalition"]);
    for (k, case) in cases.iter().enumerate() {
        let bytes: Vec<(Vec<u8>, Vec<u8>)> = ["a", "b"]
            .iter()
            .map(|run| {
                let file = dir.join(format!("{k}-{run}.json"));
                let o = hexfleet(&[&["plan"], &case[..], &["--out", file.to_str().unwrap()]].concat());
                assert!(o.status.success(), "{case:?}: {}", stderr(&o));
                let out = dir.join(format!("{k}-{run}-csv"));
                let o = hexfleet(&[
                    "export",
                    "--plan",
                    file.to_str().unwrap(),
                    "--format",
                    "csv",
                    "--out",
                    out.to_str().unwrap(),
                ]);
                assert!(o.status.success(), "{case:?}: {}", stderr(&o));
                (std::fs::read(&file).unwrap(), std::fs::read(out.join("waypoints.csv")).unwrap())
            })
            .collect();
        assert!(bytes[0].0 == bytes[1].0, "{case:?}: two runs wrote different plan files");
        assert!(bytes[0].1 == bytes[1].1, "{case:?}: two runs exported different waypoints");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bases_from_flags_and_files_print_a_line_a_base_and_bad_ones_are_named() {
    let dir = std::env::temp_dir().join(format!("hexfleet-cli-bases-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Two named points near the default origin (48.8566, 2.3522), beside the 300 m square.
    let file = dir.join("bases.geojson");
    let points = r#"{"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "north gate"}, "geometry": {"type": "Point", "coordinates": [2.3541, 48.8597]}},
        {"type": "Feature", "properties": {"name": "south gate"}, "geometry": {"type": "Point", "coordinates": [2.3541, 48.8563]}}]}"#;
    std::fs::write(&file, points).unwrap();
    let o = hexfleet(&["plan", "--uavs", "5", "--base", "46@middle", "--bases", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("3 bases"), "{text}");
    for (name, uavs) in [("middle", 2), ("north gate", 2), ("south gate", 1)] {
        let line = text.lines().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("no line for {name}:\n{text}"));
        let after = line[name.len()..].split_whitespace().collect::<Vec<_>>();
        let at = if after[0] == "cell" { 2 } else { 3 };
        assert_eq!(after[at], uavs.to_string(), "{line}");
    }
    let o = hexfleet(&[
        "plan",
        "--uavs",
        "4",
        "--base",
        "xy:-30,150@w",
        "--base",
        "xy:330,150@e",
        "--uavs-per-base",
        "1,3",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan = hexfleet_core::Plan::from_json(&stdout(&o)).unwrap();
    assert_eq!(plan.bases.iter().map(|b| b.uavs.len()).collect::<Vec<_>>(), vec![1, 3]);
    // Bad bases: each error names the flag and the base.
    let empty = dir.join("none.geojson");
    std::fs::write(&empty, r#"{"type": "FeatureCollection", "features": []}"#).unwrap();
    let cases: [(Vec<&str>, &str); 4] = [
        (vec!["--bases", empty.to_str().unwrap()], "no point found"),
        (vec!["--base", "46@a", "--base", "46@b"], "invalid base b"),
        (vec!["--base", "46@a", "--base", "3@b", "--uavs-per-base", "3,3"], "adds up to 6"),
        (vec!["--base", "91,2@far"], "--base 91,2@far"),
    ];
    for (args, expected) in cases {
        let o = hexfleet(&[&["plan"][..], &args].concat());
        assert!(!o.status.success(), "{args:?} planned");
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The example field over the example hill: the report's terrain lines, a
/// plan file that loads without the model and is checked with it, mission
/// files in each altitude frame, and bad terrain input named by its flag.
#[test]
fn the_example_field_over_the_hill_prints_its_terrain_and_exports_absolute_altitudes() {
    let dir = std::env::temp_dir().join(format!("hexfleet-cli-terrain-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("hill.json");
    let (field, zones, hill) = (example("field.geojson"), example("no-fly.geojson"), example("hill.tif"));
    let o = hexfleet(&[
        "plan",
        "--area-file",
        &field,
        "--no-fly",
        &zones,
        "--uavs",
        "4",
        "--method",
        "balanced",
        "--dem",
        &hill,
        "--agl",
        "40",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for line in [
        "DEM hill.tif: GeoTIFF, EPSG:4326, 280 x 180 samples",
        "altitude            40.0 m above the ground (legs keep at least 36.0 m: tolerance 4.0 m)",
        "terrain under cells",
        "climb points",
        "lowest clearance",
    ] {
        assert!(text.contains(line), "{line} missing:\n{text}");
    }
    let plan = hexfleet_core::Plan::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let record = plan.terrain.as_ref().unwrap();
    assert!(record.lowest_clearance_m >= 36.0 - 1e-6, "{}", record.lowest_clearance_m);
    let path = out.to_str().unwrap();
    for (frame, code) in [("amsl", 0), ("relative", 3), ("terrain", 10)] {
        let folder = dir.join(frame);
        let o = hexfleet(&[
            "export",
            "--plan",
            path,
            "--format",
            "qgc",
            "--altitude-frame",
            frame,
            "--dem",
            &hill,
            "--out",
            folder.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(folder.join("uav-00.plan")).unwrap()).unwrap();
        assert!(v["mission"]["items"].as_array().unwrap().iter().all(|i| i["frame"] == code), "{frame}");
        let home = v["mission"]["plannedHomePosition"][2].as_f64().unwrap();
        assert!((home - record.bases_m[0]).abs() < 1e-6, "home at its terrain height");
    }
    // Without the model the plan exports from its stored altitudes; another model is refused.
    let o = hexfleet(&["export", "--plan", path, "--format", "kml", "--out", dir.join("kml").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let flat = dir.join("N48E001.hgt");
    std::fs::write(&flat, vec![0u8; 1201 * 1201 * 2]).unwrap();
    let o = hexfleet(&[
        "export",
        "--plan",
        path,
        "--format",
        "kml",
        "--dem",
        flat.to_str().unwrap(),
        "--out",
        dir.join("kml2").to_str().unwrap(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("--dem") && stderr(&o).contains("SHA-256"), "{}", stderr(&o));
    // Bad terrain input: one line naming the flag.
    let south = dir.join("N47E001.hgt");
    std::fs::write(&south, vec![0u8; 1201 * 1201 * 2]).unwrap();
    let bad = dir.join("bad.hgt");
    std::fs::write(&bad, b"short").unwrap();
    for (args, want) in [
        (vec!["--dem", bad.to_str().unwrap()], "bad.hgt"),
        (vec!["--dem", south.to_str().unwrap()], "does not cover"),
        (vec!["--dem", &hill, "--agl", "0"], "--agl"),
        (vec!["--dem", &hill, "--clearance-tolerance", "50"], "tolerance"),
        (vec!["--altitude-mode", "base"], "--dem"),
    ] {
        let mut all = vec!["plan", "--area-file", &field];
        all.extend(args.iter().copied());
        let o = hexfleet(&all);
        assert!(!o.status.success(), "{args:?} planned");
        let err = stderr(&o);
        assert!(err.contains(want) && err.lines().count() <= 6, "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_example_field_from_a_camera_at_a_gsd_prints_its_photos_and_exports_dji_and_litchi_missions() {
    let dir = std::env::temp_dir().join(format!("hexfleet-cli-camera-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("survey.json");
    let (field, zones, hill) = (example("field.geojson"), example("no-fly.geojson"), example("hill.tif"));
    let base = ["plan", "--area-file", &field, "--no-fly", &zones, "--uavs", "3", "--method", "balanced"];
    let mut args = base.to_vec();
    args.extend(["--camera", "m3e", "--gsd", "4", "--overlap", "0.7,0.8", "--out", out.to_str().unwrap()]);
    let o = hexfleet(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for line in [
        "camera              DJI Mavic 3 Enterprise (wide camera)",
        "GSD                 4.00 cm/px at 149.6 m above the ground",
        "footprint           210.6 m × 158.2 m per photo (image width along y, heading 90.0°, gimbal -90°)",
        "radius              18.27 m (from the camera)",
        "overlap             side 87.0 %, front 80.0 %",
        "photos              ",
        "storage             ",
    ] {
        assert!(text.contains(line), "{line} missing:\n{text}");
    }
    let plan = hexfleet_core::Plan::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let cells = plan.owner.iter().filter(|o| o.is_some()).count();
    assert!(text.contains(&format!("photos              {cells} (")), "{text}");
    for (format, ext) in [("dji", "kmz"), ("litchi", "csv")] {
        let folder = dir.join(format);
        let o = hexfleet(&[
            "export",
            "--plan",
            out.to_str().unwrap(),
            "--format",
            format,
            "--out",
            folder.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let names: Vec<String> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().any(|n| n.starts_with("uav-00") && n.ends_with(ext)), "{format}: {names:?}");
        if format == "dji" {
            assert!(std::fs::read(folder.join("uav-00.kmz")).unwrap().starts_with(b"PK\x03\x04"), "not a zip");
        }
    }
    // A plan without a DJI camera is refused for DJI, naming the presets that have one.
    let plain = dir.join("plain.json");
    let o = hexfleet(&["plan", "--out", plain.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = hexfleet(&[
        "export",
        "--plan",
        plain.to_str().unwrap(),
        "--format",
        "dji",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("m3e, m3t, m3m, p1-35"), "{}", stderr(&o));
    // Over the hill in altitude mode base, the GSD differs from cell to cell.
    let mut args = base.to_vec();
    args.extend([
        "--camera",
        "m3e",
        "--dem",
        &hill,
        "--agl",
        "120",
        "--altitude-mode",
        "base",
        "--clearance-tolerance",
        "40",
    ]);
    let o = hexfleet(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("over the terrain)"), "{}", stdout(&o));
    assert!(stdout(&o).contains("warning             over higher ground the overlap falls below"), "{}", stdout(&o));
    // Bad camera input: one line naming the flag.
    for (extra, want) in [
        (vec!["--camera", "mavic9"], "--camera: unknown camera \"mavic9\"; the presets are: m3e"),
        (vec!["--camera", "m3e", "--gsd", "0.001"], "--gsd: camera: a GSD of 0.001 cm/px needs"),
        (vec!["--camera", "m3e", "--overlap", "0.95,0.5"], "--overlap: camera: side overlap 0.95"),
        (vec!["--camera", "phantom4rtk", "--hover", "1"], "--hover/--fleet: camera: UAV 0 hovers 1 s"),
        (vec!["--camera", "m3e", "--gimbal-pitch", "-120"], "--gimbal-pitch"),
        (vec!["--camera", "m3e", "--radius", "30"], "cannot be used with"),
    ] {
        let mut all = vec!["plan"];
        all.extend(extra.iter().copied());
        let o = hexfleet(&all);
        assert!(!o.status.success(), "{extra:?} planned");
        let err = stderr(&o);
        assert!(err.contains(want) && err.lines().count() <= 6, "{extra:?}: {err}");
    }
    // A camera file with a focal length of 0.
    let file = dir.join("cam.json");
    std::fs::write(&file, br#"{"name":"mine","sensor_width_mm":10,"sensor_height_mm":7,"focal_length_mm":0,"image_width_px":4000,"image_height_px":3000,"min_interval_s":1}"#).unwrap();
    let o = hexfleet(&["plan", "--camera", file.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("focal_length_mm must be a positive number"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The paper's 400 m field with 300 s endurance and one pad: the schedule
/// table, UAV 2 lost at mid-mission, the re-planned plan and its resume
/// missions; bad moments and UAVs are refused by name.
#[test]
fn schedule_and_replan_a_uav_lost_at_mid_mission() {
    let dir = std::env::temp_dir().join(format!("hexfleet-replan-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (p, p2) = (dir.join("p.json"), dir.join("p2.json"));
    let (p_s, p2_s) = (p.to_str().unwrap(), p2.to_str().unwrap());
    let base = ["plan", "--area", "400x400", "--method", "balanced", "--endurance", "300", "--pads", "1:30"];
    let o = hexfleet(&[&base[..], &["--out", p_s]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = hexfleet(&["schedule", "--plan", p_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    let plan = hexfleet_core::Plan::from_json(&std::fs::read_to_string(&p).unwrap()).unwrap();
    let sorties: usize = plan.sorties.iter().map(Vec::len).sum();
    let rows = table.lines().filter(|l| l.trim_start().chars().next().is_some_and(|c| c.is_ascii_digit())).count();
    assert_eq!(rows, sorties, "a row per sortie:\n{table}");
    assert!(table.contains("makespan ") && table.contains("1/1"), "{table}");
    let half = hexfleet_core::metrics::clock(plan.schedule.makespan_s() / 2.0);
    let o = hexfleet(&["replan", "--plan", p_s, "--at", &half, "--lost", "2", "--out", p2_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("open cells:") && text.contains("lower bound"), "{text}");
    let new = hexfleet_core::Plan::from_json(&std::fs::read_to_string(&p2).unwrap()).unwrap();
    let record = new.replan.as_ref().unwrap();
    let resumed: usize = new.sorties.iter().zip(&record.resume).map(|(l, &r)| l.len() - r).sum();
    let out = dir.join("resume");
    let o = hexfleet(&["export", "--plan", p2_s, "--format", "qgc", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let files = names(&out);
    assert_eq!(files.len(), resumed, "{files:?}");
    assert!(files.iter().all(|f| !f.starts_with("uav-02")), "{files:?}");
    for (args, needle) in [
        (vec!["--at", "9:00:00", "--lost", "1"], "outside the mission"),
        (vec!["--at", &half, "--lost", "9"], "UAV 9 does not exist"),
        (vec!["--at", &half, "--lost", "0,1,2,3"], "stay open"),
        (vec!["--at", "soon", "--lost", "1"], "not a time"),
    ] {
        let o = hexfleet(&[&["replan", "--plan", p_s, "--out", p2_s][..], &args[..]].concat());
        assert!(!o.status.success(), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
    // The refused re-plans left the written plan as it was.
    assert_eq!(hexfleet_core::Plan::from_json(&std::fs::read_to_string(&p2).unwrap()).unwrap(), new);
    let o = hexfleet(&["schedule", "--plan", p_s, "--repeat-until", "2:00:00"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("revisit interval: worst"), "{}", stdout(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn points_missions_print_each_uavs_points_and_bad_points_files_are_named() {
    let dir = std::env::temp_dir().join(format!("hexfleet-points-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("nodes.csv");
    std::fs::write(&good, "x_m,y_m,name\n0,0,Pump A\n300,0,Pump B\n300,300,Mast\n0,300,Trap\n150,420,Well\n").unwrap();
    let o = hexfleet(&[
        "plan",
        "--points",
        good.to_str().unwrap(),
        "--base",
        "xy:150,150",
        "--uavs",
        "2",
        "--method",
        "balanced",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("points mission") && text.contains("5 points"), "{text}");
    for name in ["Pump A", "Pump B", "Mast", "Trap", "Well"] {
        assert_eq!(text.matches(name).count(), 1, "{name} once in:\n{text}");
    }
    assert!(text.contains("spanning bound"), "{text}");
    for (body, expected) in [
        ("x_m,y_m,name\n0,0,A\n5,5,B\n0,0,C\n", "point 1 (\"A\") and point 3 (\"C\") are at the same position"),
        ("", "no point found"),
        ("east,north\n1,2\n", "unknown CSV header"),
        ("x_m,y_m\n1,2\nnan,3\n", "line 3: x_m \"nan\" is not a number"),
        ("lat,lon\n48.8,200\n", "longitude 200 is outside -180 to 180"),
    ] {
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, body).unwrap();
        let o = hexfleet(&["plan", "--points", bad.to_str().unwrap()]);
        assert!(!o.status.success(), "{body:?} is refused");
        assert!(stderr(&o).contains("--points") && stderr(&o).contains(expected), "{body:?}: {}", stderr(&o));
    }
    let line = dir.join("road.geojson");
    std::fs::write(&line, r#"{"type":"Feature","properties":{"name":"Road"},"geometry":{"type":"LineString","coordinates":[[2,48],[2.1,48]]}}"#).unwrap();
    let o = hexfleet(&["plan", "--points", line.to_str().unwrap()]);
    assert!(stderr(&o).contains("feature 1 (\"Road\") is a LineString"), "{}", stderr(&o));
    let far = dir.join("far.csv");
    std::fs::write(&far, "x_m,y_m,name\n0,0,Near\n20000,0,Far\n").unwrap();
    let o = hexfleet(&["plan", "--points", far.to_str().unwrap(), "--base", "xy:0,10", "--endurance", "600"]);
    assert!(stderr(&o).contains("point 2 (\"Far\")") && stderr(&o).contains("nearest base"), "{}", stderr(&o));
}

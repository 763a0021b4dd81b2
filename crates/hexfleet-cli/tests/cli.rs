//! The `hexfleet` binary end to end.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use std::process::{Command, Output};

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
    let cases: [(&[&str], &str); 6] = [
        (&["plan", "--radius", "-1"], "--radius"),
        (&["plan", "--radius", "abc"], "--radius"),
        (&["plan", "--area", "300"], "--area"),
        (&["plan", "--uavs", "0"], "--uavs"),
        (&["plan", "--sink", "9999"], "--sink"),
        (&["plan", "--method", "magic"], "--method"),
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
        for method in ["cluster", "coalition", "balanced"] {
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
    assert_eq!(rows.lines().count(), 16);
    assert!(rows.lines().nth(1).unwrap().starts_with("200,cluster,39,"));
    std::fs::remove_file(&csv).unwrap();
}

#[test]
fn killing_a_save_leaves_the_old_or_the_new_file_whole() {
    let dir = std::env::temp_dir().join(format!("hexfleet-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("plan.json");
    let out_arg = out.to_str().unwrap().to_owned();
    // A plan of ~6,000 cells: about 0.6 MB to write.
    let args = |uavs: usize| {
        vec![
            "plan".to_owned(),
            "--area".into(),
            "2500x2500".into(),
            "--uavs".into(),
            uavs.to_string(),
            "--out".into(),
            out_arg.clone(),
        ]
    };
    assert!(hexfleet(&args(4).iter().map(String::as_str).collect::<Vec<_>>()).status.success());
    let mut seen_new = 0;
    for round in 0..24u64 {
        let uavs = 2 + (round % 5) as usize;
        let mut child = Command::new(env!("CARGO_BIN_EXE_hexfleet"))
            .args(args(uavs))
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Kill at a spread of moments: while planning, while writing, after.
        std::thread::sleep(std::time::Duration::from_millis(round * 7 % 97));
        let _ = child.kill();
        let _ = child.wait();
        let text = std::fs::read_to_string(&out).expect("the plan file is always there");
        let plan = hexfleet_core::Plan::from_json(&text).unwrap_or_else(|e| panic!("round {round}: torn file: {e}"));
        if plan.scenario.uavs == uavs {
            seen_new += 1;
        }
    }
    // Some saves finished before the kill: the file is then the new one.
    assert!(seen_new > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_writes_every_format_and_refuses_a_bad_plan() {
    let dir = std::env::temp_dir().join(format!("hexfleet-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan_path = dir.join("plan.json");
    let p = plan_path.to_str().unwrap();
    assert!(hexfleet(&["plan", "--area", "200x200", "--out", p]).status.success());
    for (format, files) in [("qgc", 4), ("wpl", 4), ("kml", 1), ("geojson", 1), ("csv", 1)] {
        let out = dir.join(format);
        let o = hexfleet(&["export", "--plan", p, "--format", format, "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "{format}: {}", stderr(&o));
        assert_eq!(std::fs::read_dir(&out).unwrap().count(), files, "{format}");
    }
    std::fs::write(&plan_path, "{ \"schema_version\": 7 }").unwrap();
    let o = hexfleet(&["export", "--plan", p, "--format", "kml", "--out", dir.join("x").to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("schema_version 7"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}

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

//! The mission in time: schedules under pads and batteries, the state at
//! a moment, re-plans after a UAV is lost, flight logs (CSV and a
//! MAVLink `.tlog` written here with its own encoder), repeated rounds.
//! Plan files are read back as JSON and checked here from the cells'
//! centres and the fleet's figures.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact times

use hexfleet_core::base::Pads;
use hexfleet_core::error::ReplanError;
use hexfleet_core::export::{Format, Waypoints, export, missions};
use hexfleet_core::fleet::{Batteries, Fleet};
use hexfleet_core::motion::{Activity, Motion};
use hexfleet_core::replan::{Request, read_csv_log, read_tlog, replan};
use hexfleet_core::rounds::repeat;
use hexfleet_core::{Method, Plan, Scenario, plan};
use serde_json::Value;

/// The paper's 400 m square, balanced, 4 UAVs of 300 s endurance, one
/// pad (30 s a movement), and with `batteries` each.
fn field(batteries: Option<Batteries>) -> Scenario {
    let mut s = Scenario::paper(400.0, Method::Balanced);
    s.fleet = Fleet { endurance_s: Some(300.0), batteries, ..Fleet::default() };
    s.pads = Some(Pads { count: 1, interval_s: 30.0 });
    s
}

/// The plan file as the JSON a reader sees.
fn json(plan: &Plan) -> Value {
    serde_json::from_str(&plan.to_json()).unwrap()
}

/// Every movement (take-off or landing) of a plan file's schedule: (time, pad, uav).
fn movements(file: &Value) -> Vec<(f64, u64, usize)> {
    let mut out = Vec::new();
    for (u, slots) in file["schedule"]["uavs"].as_array().unwrap().iter().enumerate() {
        for s in slots.as_array().unwrap() {
            out.push((s["takeoff_s"].as_f64().unwrap(), s["takeoff_pad"].as_u64().unwrap(), u));
            if s.get("lost").is_none() {
                out.push((s["landing_s"].as_f64().unwrap(), s["landing_pad"].as_u64().unwrap(), u));
            }
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[test]
fn the_schedule_keeps_the_pad_interval_the_turnarounds_and_the_battery_charging() {
    let batteries = Batteries { count: 2, charge_s: 900.0 };
    let p = plan(&field(Some(batteries))).unwrap();
    let file = json(&p);
    let (interval, charge, turnaround) = (30.0, 900.0, file["scenario"]["fleet"]["turnaround_s"].as_f64().unwrap());
    // A sweep over the events: on the one pad, movements keep 30 s apart
    // (a UAV's own take-off and landing aside).
    let events = movements(&file);
    assert!(events.len() > 8, "several sorties: {}", events.len());
    for pair in events.windows(2) {
        let ((t0, pad0, u0), (t1, pad1, u1)) = (pair[0], pair[1]);
        assert_eq!((pad0, pad1), (0, 0), "one pad");
        assert!(t1 - t0 >= interval - 1e-6 || u0 == u1, "movements at {t0} and {t1} on one pad");
    }
    let mut waited = 0.0;
    for (u, slots) in file["schedule"]["uavs"].as_array().unwrap().iter().enumerate() {
        let slots = slots.as_array().unwrap();
        let sorties = file["metrics"]["per_uav"][u]["sorties"].as_array().unwrap();
        assert_eq!(slots.len(), sorties.len());
        let mut charged = [0.0_f64; 2];
        for (j, s) in slots.iter().enumerate() {
            let (up, down) = (s["takeoff_s"].as_f64().unwrap(), s["landing_s"].as_f64().unwrap());
            let flight = sorties[j]["flight_time_s"].as_f64().unwrap();
            assert!((down - up - flight).abs() < 1e-6, "the landing is the flight time after take-off");
            if j > 0 {
                let before = slots[j - 1]["landing_s"].as_f64().unwrap();
                assert!(up >= before + turnaround - 1e-6, "UAV {u} sortie {j}: turnaround");
            }
            let b = s["battery"].as_u64().unwrap() as usize;
            assert!(
                up >= charged[b] - 1e-6,
                "UAV {u} sortie {j}: battery {b} charged at {}, take-off {up}",
                charged[b]
            );
            charged[b] = down + charge;
            waited += s.get("wait_s").and_then(Value::as_f64).unwrap_or(0.0);
        }
    }
    assert!(waited > 0.0, "one pad and slow charging make UAVs wait");
    let last = events.last().unwrap().0;
    assert!((file["metrics"]["makespan_s"].as_f64().unwrap() - last).abs() < 1e-6, "the makespan is the last landing");
    // Without pads or batteries the sorties fly back to back, as ever.
    let mut free = field(None);
    free.pads = None;
    let p = plan(&free).unwrap();
    for (u, m) in p.metrics.per_uav.iter().enumerate() {
        assert!((p.schedule.end_s(u) - m.mission_time_s).abs() < 1e-6);
        assert_eq!(p.schedule.wait_s(u), 0.0);
    }
}

#[test]
fn one_uav_with_one_battery_waits_exactly_the_charge() {
    let mut s = field(Some(Batteries { count: 1, charge_s: 1000.0 }));
    s.pads = None;
    s.uavs = 1;
    let p = plan(&s).unwrap();
    let slots = &p.schedule.uavs[0];
    assert!(slots.len() >= 3);
    for pair in slots.windows(2) {
        assert!((pair[1].takeoff_s - (pair[0].landing_s + 1000.0)).abs() < 1e-6, "{pair:?}");
    }
}

#[test]
fn the_state_at_a_moment_follows_the_tracks() {
    let p = plan(&field(None)).unwrap();
    let motion = Motion::new(&p).unwrap();
    let sink = p.bases[0].point();
    let start = motion.at(0.0);
    assert_eq!(start.cells_flown, 0);
    let first = &p.schedule.uavs[0][0];
    let track = motion.track(0, 0);
    // On the first cell, hovering, at its arrival.
    let arrive = first.takeoff_s + track[1].arrive_s;
    let s = motion.uav_at(0, arrive + 0.1);
    assert!(s.at.distance(track[1].at) < 1e-9);
    assert!(matches!(s.activity, Activity::Flying { sortie: 0, hovering: Some(_) }), "{:?}", s.activity);
    // Half-way along the first leg.
    let half = motion.uav_at(0, first.takeoff_s + track[1].arrive_s / 2.0);
    assert!((half.at.distance(sink) - track[1].at.distance(sink) / 2.0).abs() < 1e-6);
    assert!(half.battery_used > 0.0 && half.battery_used < 1.0);
    // Flown cells only grow, and all are flown at the end.
    let mut last = 0;
    let end = p.schedule.makespan_s();
    for k in 0..=40 {
        let now = motion.at(end * f64::from(k) / 40.0).cells_flown;
        assert!(now >= last);
        last = now;
    }
    let tasks = p.cells.len() - 1;
    assert_eq!(last, tasks);
    assert!(motion.at(end).uavs.iter().all(|u| u.activity == Activity::Done && u.at.distance(sink) < 1e-9));
}

/// Each sortie's flight time recomputed from the plan file: straight legs
/// between the cell centres at the fleet's speed, the hover at each cell.
fn sortie_time(file: &Value, sortie: &Value) -> f64 {
    let cells = file["cells"].as_array().unwrap();
    let at = |id: u64| (cells[id as usize]["x_m"].as_f64().unwrap(), cells[id as usize]["y_m"].as_f64().unwrap());
    let ids: Vec<u64> = sortie.as_array().unwrap().iter().map(|c| c.as_u64().unwrap()).collect();
    let mut length = 0.0;
    for k in 0..ids.len() {
        let (a, b) = (at(ids[k]), at(ids[(k + 1) % ids.len()]));
        length += ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
    }
    let mission = &file["scenario"]["mission"];
    length / mission["speed_mps"].as_f64().unwrap() + mission["hover_s"].as_f64().unwrap() * (ids.len() - 1) as f64
}

#[test]
fn a_uav_lost_at_mid_mission_leaves_its_cells_to_the_others() {
    let p = plan(&field(None)).unwrap();
    // Mid-mission, a moment UAV 2 is in the air.
    let motion = Motion::new(&p).unwrap();
    let half = p.schedule.makespan_s() / 2.0;
    let at_s = (0..600)
        .map(|k| half + f64::from(k))
        .find(|&t| match motion.uav_at(2, t).activity {
            // Between two cells, with a cell of this sortie flown.
            Activity::Flying { sortie, hovering: None } => {
                let up = p.schedule.uavs[2][sortie].takeoff_s;
                motion.track(2, sortie).iter().any(|q| q.cell.is_some() && up + q.leave_s <= t)
            }
            _ => false,
        })
        .unwrap();
    let new = replan(&p, &Request { at_s, lost: vec![2], ..Request::default() }).unwrap();
    // Read back through the file and its checks.
    let text = new.to_json();
    let loaded = Plan::from_json(&text).unwrap();
    assert_eq!(loaded, new);
    let file: Value = serde_json::from_str(&text).unwrap();
    let record = &file["replan"];
    // Every cell flown exactly once over the flown part and the new sorties.
    let sink = file["sink"].as_u64().unwrap();
    let mut seen = vec![0; file["cells"].as_array().unwrap().len()];
    for list in file["sorties"].as_array().unwrap() {
        for s in list.as_array().unwrap() {
            for c in &s.as_array().unwrap()[1..] {
                seen[c.as_u64().unwrap() as usize] += 1;
            }
        }
    }
    for (c, &n) in seen.iter().enumerate() {
        assert_eq!(n, usize::from(c as u64 != sink), "cell {c}");
    }
    // No sortie of the lost UAV after t; it is lost in the air.
    let lost = file["schedule"]["uavs"][2].as_array().unwrap();
    assert!(lost.iter().all(|s| s["takeoff_s"].as_f64().unwrap() <= at_s));
    assert_eq!(lost.last().unwrap()["lost"], Value::Bool(true));
    assert_eq!(lost.last().unwrap()["landing_s"].as_f64().unwrap(), at_s, "lost at the moment");
    // The lost UAV stays where it was lost.
    let after = Motion::new(&new).unwrap();
    let there = after.uav_at(2, at_s + 100.0);
    assert_eq!(there.activity, Activity::Lost);
    assert!(there.at.distance(motion.uav_at(2, at_s).at) < 1e-9);
    assert_eq!(record["resume"][2].as_u64().unwrap() as usize, lost.len());
    // Every new sortie takes off after t and fits the usable endurance.
    let usable = 300.0 * (1.0 - file["scenario"]["fleet"]["reserve"].as_f64().unwrap());
    let mut new_sorties = 0;
    for (u, list) in file["sorties"].as_array().unwrap().iter().enumerate() {
        let from = record["resume"][u].as_u64().unwrap() as usize;
        for (k, s) in list.as_array().unwrap().iter().enumerate() {
            assert!(sortie_time(&file, s) <= usable + 1e-6, "UAV {u} sortie {k}");
            if k >= from {
                new_sorties += 1;
                assert!(file["schedule"]["uavs"][u][k]["takeoff_s"].as_f64().unwrap() >= at_s - 1e-9);
            }
        }
    }
    assert!(new_sorties > 0);
    assert!(record["open_cells"].as_u64().unwrap() > 0);
    // The makespan from t, recomputed from the schedule, within the stated
    // factor of the lower bound.
    let end = movements(&file).last().unwrap().0;
    let from_t = end - at_s;
    assert!((from_t - record["makespan_from_s"].as_f64().unwrap()).abs() < 1e-6);
    let bound = record["lower_bound_from_s"].as_f64().unwrap();
    assert!(bound > 0.0 && from_t >= bound - 1e-6);
    assert!(from_t <= hexfleet_core::replan::BOUND_FACTOR * bound, "{from_t} vs bound {bound}");
    // The exports hold the resume missions only.
    let files = export(&new, Format::Qgc).unwrap();
    assert_eq!(files.len(), new_sorties);
    assert!(files.iter().all(|f| !f.name.starts_with("uav-02")), "the lost UAV flies no more");
}

#[test]
fn bad_requests_are_refused_by_name_and_the_plan_is_kept() {
    let p = plan(&field(None)).unwrap();
    let before = p.clone();
    let end = p.schedule.makespan_s();
    let at = |at_s: f64, lost: Vec<usize>| replan(&p, &Request { at_s, lost, ..Request::default() });
    assert!(matches!(at(-5.0, vec![0]), Err(ReplanError::TimeOutside { .. })));
    assert!(matches!(at(end + 60.0, vec![0]), Err(ReplanError::TimeOutside { .. })));
    assert!(matches!(at(end / 2.0, vec![7]), Err(ReplanError::NoSuchUav { uav: 7, last: 3 })));
    assert!(matches!(at(end / 2.0, vec![1, 1]), Err(ReplanError::Twice { uav: 1 })));
    match at(end / 3.0, vec![0, 1, 2, 3]) {
        Err(e @ ReplanError::EveryUavLost { open }) => {
            assert!(open > 0);
            assert!(e.to_string().contains(&format!("{open} cells")), "{e}");
        }
        other => panic!("{other:?}"),
    }
    let once = at(end / 3.0, vec![1]).unwrap();
    let again = replan(&once, &Request { at_s: end / 2.0, lost: vec![1], ..Request::default() });
    assert!(matches!(again, Err(ReplanError::AlreadyLost { uav: 1, .. })), "{again:?}");
    let early = replan(&once, &Request { at_s: end / 4.0, lost: vec![0], ..Request::default() });
    assert!(matches!(early, Err(ReplanError::TimeOutside { .. })), "before the earlier re-plan: {early:?}");
    assert_eq!(p, before);
}

#[test]
fn a_second_re_plan_keeps_the_first_ones_flown_part() {
    let p = plan(&field(None)).unwrap();
    let end = p.schedule.makespan_s();
    let once = replan(&p, &Request { at_s: end / 3.0, lost: vec![0], ..Request::default() }).unwrap();
    let twice = replan(&once, &Request { at_s: end / 2.0, back: vec![], lost: vec![3], ..Request::default() });
    let twice = twice.unwrap();
    assert_eq!(Plan::from_json(&twice.to_json()).unwrap(), twice);
    let record = twice.replan.as_ref().unwrap();
    assert_eq!(record.lost().iter().map(|l| l.0).collect::<Vec<_>>(), vec![0, 3]);
    // UAV 0's slots are as the first re-plan left them.
    assert_eq!(twice.schedule.uavs[0], once.schedule.uavs[0]);
}

/// A UAV called back flies from where it is at the moment straight to its
/// base: the state at the moment is unchanged by the re-plan, and it lands
/// when the re-plan's schedule says.
#[test]
fn a_uav_called_back_turns_home_from_where_it_is() {
    let p = plan(&field(None)).unwrap();
    let before = Motion::new(&p).unwrap();
    let end = p.schedule.makespan_s();
    // A moment mid-leg of a flying UAV.
    let (u, at) = (0..4)
        .flat_map(|u| (1..40).map(move |k| (u, end * f64::from(k) / 40.0)))
        .find(|&(u, t)| matches!(before.uav_at(u, t).activity, Activity::Flying { hovering: None, .. }))
        .unwrap();
    let here = before.uav_at(u, at).at;
    let back = replan(&p, &Request { at_s: at, back: vec![u], ..Request::default() }).unwrap();
    let after = Motion::new(&back).unwrap();
    assert!(after.uav_at(u, at).at.distance(here) < 1e-6, "{:?} not {here:?}", after.uav_at(u, at).at);
    let k = back.schedule.uavs[u].iter().position(|s| s.takeoff_s <= at && at <= s.landing_s).unwrap();
    let slot = &back.schedule.uavs[u][k];
    let home = back.bases[0].point();
    let speed = back.scenario.mission.speed_mps;
    assert!((slot.landing_s - at - here.distance(home) / speed).abs() < 1e-6);
    // Half-way home at half the time, and at the base once landed.
    let half = after.uav_at(u, f64::midpoint(at, slot.landing_s)).at;
    assert!(half.distance((here + home) / 2.0) < 1e-6, "{half:?}");
    assert!(after.uav_at(u, slot.landing_s + 1e-3).at.distance(home) < 1e-6);
}

/// A UAV called back on its way to its sortie's first cell (nothing flown
/// yet) lands from where it is before it flies again; every export of the
/// new plan is made.
#[test]
fn a_uav_called_back_before_its_first_cell_lands_before_it_flies_again() {
    let p = plan(&field(None)).unwrap();
    let before = Motion::new(&p).unwrap();
    let (u, k) = (1, 1);
    let slot = &p.schedule.uavs[u][k];
    let at = slot.takeoff_s + before.track(u, k)[1].arrive_s / 2.0;
    assert_eq!(before.uav_at(u, at).activity, Activity::Flying { sortie: k, hovering: None });
    let here = before.uav_at(u, at).at;
    let back = replan(&p, &Request { at_s: at, back: vec![u], ..Request::default() }).unwrap();
    let home = back.bases[0].point();
    let landing = at + here.distance(home) / back.scenario.mission.speed_mps;
    let slots = &back.schedule.uavs[u];
    let turned =
        slots.iter().position(|s| s.takeoff_s <= at && at <= s.landing_s).expect("the sortie it turns back in");
    assert!((slots[turned].landing_s - landing).abs() < 1e-6, "{} not {landing}", slots[turned].landing_s);
    assert!(slots[turned + 1..].iter().all(|s| s.takeoff_s >= landing + back.scenario.fleet.turnaround_s - 1e-6));
    let after = Motion::new(&back).unwrap();
    assert!(after.uav_at(u, at).at.distance(here) < 1e-6);
    assert!(after.uav_at(u, landing + 1e-3).at.distance(home) < 1e-6);
    assert!(back.check().is_ok(), "{:?}", back.check());
    assert_eq!(Plan::from_json(&back.to_json()).unwrap(), back);
    // (DJI WPML needs a camera: not this plan's.)
    for format in Format::ALL.into_iter().filter(|&f| f != Format::Dji) {
        assert!(export(&back, format).is_ok(), "{format:?}: {:?}", export(&back, format).err());
    }
}

/// A MAVLink 2 frame written here (not with the crate the product reads
/// with): CRC-16/MCRF4XX over the header and payload, then the message's
/// `CRC_EXTRA`.
fn frame(seq: u8, system: u8, msgid: u32, crc_extra: u8, payload: &[u8]) -> Vec<u8> {
    let mut f = vec![0xFD, payload.len() as u8, 0, 0, seq, system, 1];
    f.extend_from_slice(&msgid.to_le_bytes()[..3]);
    f.extend_from_slice(payload);
    let mut crc: u16 = 0xFFFF;
    for &b in f[1..].iter().chain(std::iter::once(&crc_extra)) {
        let mut tmp = b ^ (crc & 0xFF) as u8;
        tmp ^= tmp << 4;
        crc = (crc >> 8) ^ (u16::from(tmp) << 8) ^ (u16::from(tmp) << 3) ^ (u16::from(tmp) >> 4);
    }
    f.extend_from_slice(&crc.to_le_bytes());
    f
}

/// One `.tlog` record: the time (µs, big-endian), then the packet.
fn record(t_us: u64, packet: &[u8]) -> Vec<u8> {
    let mut r = t_us.to_be_bytes().to_vec();
    r.extend_from_slice(packet);
    r
}

const MISSION_ITEM_REACHED: (u32, u8) = (46, 11);
const MISSION_CURRENT: (u32, u8) = (42, 28);

#[test]
fn a_tlog_and_the_csv_route_give_the_same_flown_cells() {
    let p = plan(&field(None)).unwrap();
    let motion = Motion::new(&p).unwrap();
    let at_s = p.schedule.makespan_s() * 0.4;
    let expected: Vec<u32> = (0..p.cells.len() as u32).filter(|&c| motion.flown(c, at_s)).collect();
    assert!(!expected.is_empty());
    // The CSV route: the export with `flown` filled in for those cells.
    let csv = export(&p, Format::Csv).unwrap().remove(0).text().to_string();
    let mut filled = String::new();
    for (i, line) in csv.lines().enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        let flown = i > 0 && fields[10] == "cell" && expected.contains(&fields[3].parse().unwrap());
        filled.push_str(line);
        if flown {
            filled.push('1');
        }
        filled.push('\n');
    }
    let by_csv = read_csv_log("waypoints.csv", filled.as_bytes(), &p).unwrap();
    assert_eq!(by_csv.cells, expected);
    // The tlog route: each UAV reports the items of its missions reached.
    let w = Waypoints::new(&p).unwrap();
    let mut log = Vec::new();
    let mut t_us = 1_700_000_000_000_000u64;
    let mut seq = 0u8;
    for m in missions(&w) {
        let done: Vec<u16> =
            m.items.iter().filter(|i| i.cell.is_some_and(|c| expected.contains(&c))).map(|i| i.seq).collect();
        let Some(&last) = done.last() else { continue };
        let system = (m.uav + 1) as u8;
        for s in 1..=last {
            for (id, extra) in [MISSION_CURRENT, MISSION_ITEM_REACHED] {
                seq = seq.wrapping_add(1);
                t_us += 250_000;
                let item = if id == MISSION_CURRENT.0 { s + 1 } else { s };
                log.extend(record(t_us, &frame(seq, system, id, extra, &item.to_le_bytes())));
            }
        }
    }
    let by_tlog = read_tlog("flight.tlog", &log, &p).unwrap();
    assert_eq!(by_tlog.cells, by_csv.cells);
    // Both re-plan to the same plan.
    let with = |flown| replan(&p, &Request { at_s, lost: vec![1], flown: Some(flown), ..Request::default() }).unwrap();
    let (a, b) = (with(by_csv), with(by_tlog));
    assert_eq!(a.sorties, b.sorties);
    // A cut log and a log of another plan are refused, naming the problem.
    let cut = read_tlog("flight.tlog", &log[..log.len() - 3], &p).unwrap_err();
    assert!(cut.to_string().contains("truncated"), "{cut}");
    let stranger = record(1, &frame(1, 9, MISSION_ITEM_REACHED.0, MISSION_ITEM_REACHED.1, &3u16.to_le_bytes()));
    let e = read_tlog("other.tlog", &stranger, &p).unwrap_err();
    assert!(matches!(e, ReplanError::OtherPlan { .. }) && e.to_string().contains("system 9"), "{e}");
    let short = filled.lines().take(20).collect::<Vec<_>>().join("\n") + "\n0,1,5,";
    let e = read_csv_log("waypoints.csv", short.as_bytes(), &p).unwrap_err();
    assert!(e.to_string().contains("line 21"), "{e}");
    // A row naming a cell its sortie does not visit (another UAV's).
    let foreign = p.sorties[1][0][1];
    let wrong: String = filled
        .lines()
        .map(|line| {
            let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
            if f[0] == "0" && f[10] == "cell" {
                f[3] = foreign.to_string();
            }
            f.join(",") + "\n"
        })
        .collect();
    let e = read_csv_log("waypoints.csv", wrong.as_bytes(), &p).unwrap_err();
    assert!(e.to_string().contains(&format!("does not visit cell {foreign}")), "{e}");
}

#[test]
fn rounds_give_each_cell_its_revisit_interval_and_latency() {
    let mut s = field(None);
    s.pads = None;
    let p = plan(&s).unwrap();
    let motion = Motion::new(&p).unwrap();
    let until = 3.0 * p.schedule.makespan_s();
    let rounds = repeat(&p, &motion, until).unwrap();
    assert!(rounds.rounds >= 2, "{}", rounds.rounds);
    let longest_sortie = p.metrics.per_uav.iter().flat_map(|u| &u.sorties).map(|s| s.flight_time_s).fold(0.0, f64::max);
    for c in rounds.cells.iter().flatten() {
        assert!(c.visits >= 2);
        let (max, mean) = (c.max_revisit_s.unwrap(), c.mean_revisit_s.unwrap());
        assert!(max >= mean - 1e-9 && mean > 0.0);
        assert!(c.max_latency_s <= longest_sortie + 1e-6);
    }
    // A UAV's round is its mission time and a turnaround: every cell is
    // revisited within its UAV's round.
    let worst = rounds.worst_revisit_s.unwrap();
    let round = p.metrics.per_uav.iter().map(|u| u.mission_time_s).fold(0.0, f64::max) + s.fleet.turnaround_s;
    assert!(worst <= round + 1e-6, "{worst} vs {round}");
    assert!(repeat(&p, &motion, f64::NAN).is_err());
}

//! Reading a mission's progress from a MAVLink telemetry log (`.tlog`).
//!
//! A `.tlog` holds one record per packet: an 8-byte big-endian time
//! (microseconds since 1970), then the MAVLink 1 or 2 packet as it came
//! over the link. The packets are decoded with the `mavlink` crate (its
//! `common` dialect; messages of other dialects are passed over). System
//! id `k + 1` is UAV `k` (set `MAV_SYS_ID` / `SYSID_THISMAV` so).
//!
//! Each UAV's missions are the plan's MAVLink exports ([`missions`]: the
//! resume missions of a re-planned plan), flown in order. A new mission
//! begins where the log shows one uploaded (`MISSION_COUNT` to the
//! vehicle) or where the vehicle's current item goes back; an uploaded
//! mission must have the plan's item count and positions (within 2 m).
//! `MISSION_ITEM_REACHED` and `MISSION_CURRENT` tell how far each mission
//! came: a cell is flown once its last item is done.

use std::collections::BTreeSet;

use mavlink::dialects::common::MavMessage;

use super::FlownCells;
use crate::cells::CellId;
use crate::error::ReplanError;
use crate::export::{MavMission, Waypoints, missions};
use crate::plan::Plan;

/// How far an uploaded item may lie from the plan's, metres.
const POSITION_TOLERANCE_M: f64 = 2.0;

/// Where one UAV's log has come.
#[derive(Debug, Clone, Copy, Default)]
struct Cursor {
    /// The mission it flies (index into its missions).
    mission: Option<usize>,
    /// The highest item done in that mission.
    done: u16,
    /// The last current item reported.
    current: u16,
}

/// The cells the telemetry log `bytes` (named `name`) shows as flown by
/// `plan`'s UAVs. A log of another plan (an unknown system, item counts,
/// commands or positions that differ) or a cut or garbled file is
/// refused, naming the packet.
pub fn read_tlog(name: &str, bytes: &[u8], plan: &Plan) -> Result<FlownCells, ReplanError> {
    let w = Waypoints::new(plan).map_err(|e| ReplanError::Plan(e.to_string()))?;
    let all = missions(&w);
    let uavs = plan.sorties.len();
    let mut per_uav: Vec<Vec<&MavMission>> = vec![Vec::new(); uavs];
    for m in &all {
        if let Some(list) = per_uav.get_mut(m.uav) {
            list.push(m);
        }
    }
    let mut log = Log {
        name,
        cursors: vec![Cursor::default(); uavs],
        progress: per_uav.iter().map(|l| vec![0; l.len()]).collect(),
        per_uav,
    };
    let mut pos = 0;
    let mut decoded = 0usize;
    while pos < bytes.len() {
        let (at, packet) = next_packet(name, bytes, pos)?;
        pos = at + packet.len();
        let mut reader = mavlink::MavlinkReader::new(packet);
        // Messages of other dialects, or damaged ones, are passed over.
        let Ok((header, message)) = reader.read_any_message::<MavMessage>() else { continue };
        decoded += 1;
        log.handle(at, header.system_id, &message)?;
    }
    if decoded == 0 && !bytes.is_empty() {
        let reason = "no MAVLink message could be read".into();
        return Err(ReplanError::BadLog { source_name: name.into(), reason });
    }
    let mut flown: BTreeSet<CellId> = BTreeSet::new();
    for (list, done) in log.per_uav.iter().zip(&log.progress) {
        for (mission, &upto) in list.iter().zip(done) {
            flown.extend(mission.items.iter().filter(|i| i.seq <= upto).filter_map(|i| i.cell));
        }
    }
    Ok(FlownCells { source: name.into(), cells: flown.into_iter().collect() })
}

/// The record at `pos` of a `.tlog`: where its packet starts, and the packet.
fn next_packet<'b>(name: &str, bytes: &'b [u8], pos: usize) -> Result<(usize, &'b [u8]), ReplanError> {
    let bad = |reason: String| ReplanError::BadLog { source_name: name.into(), reason };
    let at = pos + 8;
    let frame = match (bytes.get(at), bytes.get(at + 1), bytes.get(at + 2)) {
        (Some(0xFE), Some(&len), _) => 8 + usize::from(len),
        (Some(0xFD), Some(&len), Some(&incompat)) => 12 + usize::from(len) + if incompat & 1 == 1 { 13 } else { 0 },
        (None | Some(0xFE | 0xFD), ..) => {
            return Err(bad(format!("truncated at byte {pos}: the last record is cut short")));
        }
        (Some(b), ..) => {
            return Err(bad(format!(
                "byte {at}: {b:#04x} does not start a MAVLink packet (a .tlog record is an 8-byte time, then a packet)"
            )));
        }
    };
    match bytes.get(at..at + frame) {
        Some(packet) => Ok((at, packet)),
        None => Err(bad(format!("truncated at byte {pos}: the last packet is cut short"))),
    }
}

/// A log being read: each UAV's missions, where it has come in them.
struct Log<'a> {
    name: &'a str,
    per_uav: Vec<Vec<&'a MavMission>>,
    cursors: Vec<Cursor>,
    /// Per UAV, per mission, the highest item done.
    progress: Vec<Vec<u16>>,
}

impl Log<'_> {
    fn other(&self, reason: String) -> ReplanError {
        ReplanError::OtherPlan { source_name: self.name.into(), reason }
    }

    /// The UAV of system `id` (a packet at byte `at`).
    fn system(&self, id: u8, at: usize) -> Result<usize, ReplanError> {
        let uavs = self.per_uav.len();
        let u = usize::from(id).wrapping_sub(1);
        if u < uavs {
            return Ok(u);
        }
        let last = uavs.saturating_sub(1);
        Err(self.other(format!(
            "packet at byte {at}: system {id}, but the plan has UAVs 0 to {last} (systems 1 to {uavs})"
        )))
    }

    /// Takes in one message from system `from` (the packet at byte `at`).
    fn handle(&mut self, at: usize, from: u8, message: &MavMessage) -> Result<(), ReplanError> {
        match message {
            MavMessage::MISSION_COUNT(m) if m.target_system != 0 && from != m.target_system => {
                let u = self.system(m.target_system, at)?;
                let next = self.cursors[u].mission.map_or(0, |i| i + 1);
                let Some(mission) = self.per_uav[u].get(next) else {
                    let (n, of) = (next + 1, self.per_uav[u].len());
                    return Err(self.other(format!(
                        "UAV {u} (system {}) is sent mission {n} of {of} in the plan",
                        m.target_system
                    )));
                };
                let want = mission.items.len() + 1;
                if usize::from(m.count) != want {
                    return Err(self.other(format!(
                        "UAV {u} (system {}) is sent {} items for its sortie {}, part {}, which has {want} (home included)",
                        m.target_system, m.count, mission.sortie, mission.part
                    )));
                }
                self.cursors[u] = Cursor { mission: Some(next), done: 0, current: 0 };
            }
            MavMessage::MISSION_ITEM_INT(m) if m.seq > 0 && from != m.target_system => {
                let u = self.system(m.target_system, at)?;
                self.check_item(u, m.seq, m.command as u32, (m.x, m.y))?;
            }
            MavMessage::MISSION_CURRENT(m) => {
                let u = self.system(from, at)?;
                self.advance(u, m.seq)?;
                self.cursors[u].current = m.seq;
                self.note(u, m.seq.saturating_sub(1));
            }
            MavMessage::MISSION_ITEM_REACHED(m) => {
                let u = self.system(from, at)?;
                self.advance(u, m.seq)?;
                self.note(u, m.seq);
            }
            _ => {}
        }
        Ok(())
    }

    /// Checks an uploaded item against UAV `u`'s current mission: its
    /// command and position (`x`, `y`: degrees × 10⁷).
    fn check_item(&self, u: usize, seq: u16, command: u32, (x, y): (i32, i32)) -> Result<(), ReplanError> {
        let Some(mission) = self.cursors[u].mission.and_then(|i| self.per_uav[u].get(i)) else { return Ok(()) };
        let Some(item) = mission.items.get(usize::from(seq) - 1) else {
            let (sortie, n) = (mission.sortie, mission.items.len());
            return Err(self.other(format!("UAV {u}'s sortie {sortie} has no item {seq} (it has {n})")));
        };
        if command != u32::from(item.command) {
            let (sortie, want) = (mission.sortie, item.command);
            return Err(self
                .other(format!("item {seq} of UAV {u}'s sortie {sortie} is command {command}, the plan's is {want}")));
        }
        if let Some((lat, lon)) = item.position {
            let (got_lat, got_lon) = (f64::from(x) * 1e-7, f64::from(y) * 1e-7);
            let off = crate::geo::distance_m(lat, lon, got_lat, got_lon);
            if off > POSITION_TOLERANCE_M {
                return Err(self.other(format!(
                    "item {seq} of UAV {u}'s sortie {} is at {got_lat:.7}, {got_lon:.7}, {off:.0} m from the plan's {lat:.7}, {lon:.7}",
                    mission.sortie
                )));
            }
        }
        Ok(())
    }

    /// Moves UAV `u` to its next mission where its item number goes back
    /// (a new mission started without its upload in the log), and checks
    /// `seq` against the mission's items.
    fn advance(&mut self, u: usize, seq: u16) -> Result<(), ReplanError> {
        let cursor = &mut self.cursors[u];
        match cursor.mission {
            None => *cursor = Cursor { mission: Some(0), done: 0, current: 0 },
            Some(i) if seq < cursor.done || seq < cursor.current.saturating_sub(1) => {
                *cursor = Cursor { mission: Some(i + 1), done: 0, current: 0 };
            }
            Some(_) => {}
        }
        let index = cursor.mission.unwrap_or(0);
        let Some(mission) = self.per_uav[u].get(index) else {
            let of = self.per_uav[u].len();
            return Err(self.other(format!("UAV {u} flies a mission {}, but the plan has {of} for it", index + 1)));
        };
        if usize::from(seq) > mission.items.len() + 1 {
            let (sortie, part, n) = (mission.sortie, mission.part, mission.items.len());
            return Err(self.other(format!(
                "UAV {u} reports item {seq} in its sortie {sortie}, part {part}, which has {n} items"
            )));
        }
        Ok(())
    }

    /// Records that items up to `done` of UAV `u`'s mission are done.
    fn note(&mut self, u: usize, done: u16) {
        let cursor = &mut self.cursors[u];
        cursor.done = cursor.done.max(done);
        if let Some(p) = cursor.mission.and_then(|i| self.progress[u].get_mut(i)) {
            *p = (*p).max(done);
        }
    }
}

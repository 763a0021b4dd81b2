//! The messages between the page and its planning Web Worker: [`Command`]s
//! one way, [`Message`]s (the worker's [`Update`]s) the other, as
//! `MessagePack` bytes (self-describing, so the plan's optional fields survive;
//! floats bit for bit; a fraction of JSON's decoding time).
//!
//! A run's opening state (its grid and the scene of its start cells) does
//! not travel: the page rebuilds it from the scenario it sent, the very grid
//! the worker's run was prepared from (preparing is deterministic), which is
//! cheaper than decoding it. Everything else is sent as it is.

use hexfleet_core::Scenario;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::Update;
use super::engine::{opening_owner, started};

/// What the worker tells the page.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum Message {
    /// The worker is up and takes commands.
    Ready,
    /// A run of the page's latest scenario started ([`Update::Started`],
    /// rebuilt by the page).
    Started {
        /// The scenario's generation.
        generation: u64,
    },
    /// Any other update, as it is.
    Update(Update),
}

impl From<Update> for Message {
    fn from(update: Update) -> Message {
        match update {
            Update::Started { generation, .. } => Message::Started { generation },
            other => Message::Update(other),
        }
    }
}

impl Message {
    /// The update this message stands for; `latest` is the page's latest
    /// planned scenario with its generation. `None` for [`Message::Ready`]
    /// and for the start of a run the page no longer wants (a newer edit).
    pub fn into_update(self, latest: Option<(u64, &Scenario)>) -> Option<Update> {
        match self {
            Message::Ready => None,
            Message::Started { generation } => {
                let (_, scenario) = latest.filter(|(g, _)| *g == generation)?;
                Some(match scenario.prepare() {
                    Ok(prepared) => started(generation, &prepared, opening_owner(&prepared)),
                    // The worker prepared it, so this cannot differ; say so if it does.
                    Err(error) => Update::Failed { generation, error: error.to_string() },
                })
            }
            Message::Update(update) => Some(update),
        }
    }
}

/// `value` as `MessagePack` bytes (maps with field names).
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, String> {
    rmp_serde::to_vec_named(value).map_err(|e| format!("cannot encode a message for the planning worker: {e}"))
}

/// The value of `MessagePack` `bytes`.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    rmp_serde::from_slice(bytes).map_err(|e| format!("a message from the planning worker is not valid: {e}"))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use crate::worker::Command;
    use crate::worker::engine::Engine;
    use web_time::Duration;

    /// Every update of a whole run of `scenario`, through the wire and back.
    fn run_over_the_wire(scenario: &Scenario) -> (Vec<Update>, Vec<Update>) {
        let mut engine = Engine::default();
        let mut sent = Vec::new();
        engine.start(1, scenario, &mut |u| sent.push(u));
        while engine.can_advance() {
            engine.advance(Duration::from_millis(5), &mut |u| sent.push(u));
        }
        let received = sent
            .iter()
            .filter_map(|u| {
                let bytes = encode(&Message::from(u.clone())).unwrap();
                decode::<Message>(&bytes).unwrap().into_update(Some((1, scenario)))
            })
            .collect();
        (sent, received)
    }

    #[test]
    fn a_run_arrives_whole_and_bit_for_bit() {
        // A balanced plan with sorties (an endurance): a plan's optional parts beyond its tours.
        let mut scenario = Scenario { uavs: 5, ..Scenario::paper(600.0, hexfleet_core::Method::Balanced) };
        scenario.fleet.endurance_s = Some(200.0);
        let (sent, received) = run_over_the_wire(&scenario);
        assert_eq!(sent.len(), received.len());
        assert!(sent.len() >= 3, "a run has a start, snapshots and an end: {}", sent.len());
        for (a, b) in sent.iter().zip(&received) {
            match (a, b) {
                (
                    Update::Started { grid, sink, bases, starts, owner, scene, .. },
                    Update::Started { grid: g, sink: s, bases: bs, starts: st, owner: o, scene: sc, .. },
                ) => {
                    assert_eq!((grid, sink, bases, starts, owner), (g, s, bs, st, o));
                    assert!(scene.same_content(sc), "the rebuilt opening scene differs");
                }
                (Update::Snapshot(x), Update::Snapshot(y)) => {
                    assert_eq!(format!("{x:?}"), format!("{y:?}"));
                }
                (Update::Finished { plan, timings, .. }, Update::Finished { plan: p, timings: t, .. }) => {
                    assert_eq!(plan.to_json(), p.to_json());
                    assert_eq!(plan, p);
                    assert_eq!(timings, t);
                }
                _ => panic!("{a:?} came back as {b:?}"),
            }
        }
        assert!(matches!(received.last(), Some(Update::Finished { .. })));
    }

    #[test]
    fn commands_arrive_as_sent_and_a_stale_start_is_dropped() {
        let scenario = Scenario { uavs: 7, ..Scenario::default() };
        let command = Command::Plan { generation: 9, scenario: scenario.clone() };
        let back: Command = decode(&encode(&command).unwrap()).unwrap();
        assert!(matches!(back, Command::Plan { generation: 9, scenario: s } if s == scenario));
        // A start of generation 3 while the page wants 4: nothing to show.
        let stale = Message::Started { generation: 3 }.into_update(Some((4, &scenario)));
        assert!(stale.is_none());
        assert!(decode::<Message>(b"\x01\x02 not a message").unwrap_err().contains("not valid"));
    }
}

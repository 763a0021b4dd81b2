//! A bounded fuzz run of the plan loader: mutated plan files never panic; a
//! file that loads is consistent. (Property-based: proptest generates and
//! shrinks the mutations; the case count bounds the time.)
#![allow(clippy::unwrap_used)] // tests

use std::sync::OnceLock;

use hexfleet_core::{Method, Plan, Scenario, plan};
use proptest::prelude::*;

fn valid() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| plan(&Scenario::paper(200.0, Method::Coalition)).unwrap().to_json())
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the byte at a position.
    Byte(usize, u8),
    /// Cut the file at a position.
    Truncate(usize),
    /// Remove a range.
    Delete(usize, usize),
    /// Insert text at a position.
    Insert(usize, String),
    /// Replace the n-th number with another.
    Number(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Byte(p, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), 1usize..64).prop_map(|(p, n)| Mutation::Delete(p, n)),
        (any::<usize>(), "[\\[\\]{}\",:0-9a-z.eE+-]{1,12}").prop_map(|(p, s)| Mutation::Insert(p, s)),
        (
            any::<usize>(),
            prop_oneof![
                Just("-1".to_string()),
                Just("0".to_string()),
                Just("1e308".to_string()),
                Just("-0.0".to_string()),
                Just("4294967296".to_string()),
                Just("null".to_string()),
                Just("\"x\"".to_string()),
                (-1e6..1e6f64).prop_map(|x| x.to_string()),
            ]
        )
            .prop_map(|(n, v)| Mutation::Number(n, v)),
    ]
}

fn apply(text: &str, mutations: &[Mutation]) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for m in mutations {
        let len = bytes.len().max(1);
        match m {
            Mutation::Byte(p, b) => {
                let i = p % len;
                if i < bytes.len() {
                    bytes[i] = *b;
                }
            }
            Mutation::Truncate(p) => bytes.truncate(p % len),
            Mutation::Delete(p, n) => {
                let i = p % len;
                let j = (i + n).min(bytes.len());
                if i < j {
                    bytes.drain(i..j);
                }
            }
            Mutation::Insert(p, s) => {
                let i = (p % len).min(bytes.len());
                bytes.splice(i..i, s.bytes());
            }
            Mutation::Number(n, v) => {
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let starts: Vec<usize> = s
                    .char_indices()
                    .filter(|&(i, c)| {
                        c.is_ascii_digit()
                            && (i == 0 || !s.as_bytes()[i - 1].is_ascii_alphanumeric() && s.as_bytes()[i - 1] != b'.')
                    })
                    .map(|(i, _)| i)
                    .collect();
                if !starts.is_empty() {
                    let i = starts[n % starts.len()];
                    let j = s[i..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(s.len(), |k| i + k);
                    bytes = format!("{}{}{}", &s[..i], v, &s[j..]).into_bytes();
                }
            }
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_plans_never_panic(mutations in prop::collection::vec(mutation(), 1..4)) {
        let bytes = apply(valid(), &mutations);
        let text = String::from_utf8_lossy(&bytes);
        // Never a panic: either an error naming what is wrong, or a plan that checks.
        if let Ok(plan) = Plan::from_json(&text) {
            prop_assert!(plan.check().is_ok());
        }
    }
}

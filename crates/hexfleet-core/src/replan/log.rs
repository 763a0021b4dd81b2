//! Reading what a real mission flew: the CSV of `export --format csv`
//! with its `flown` column filled in, or a MAVLink telemetry log
//! ([`super::tlog`]).

use super::FlownCells;
use crate::cells::CellId;
use crate::error::ReplanError;
use crate::plan::Plan;

/// Largest log read, bytes.
pub const MAX_LOG_BYTES: usize = 256 * 1024 * 1024;

/// The cells a log of `plan` shows as flown: a `.tlog` (by the name's
/// ending) as a MAVLink telemetry log, anything else as the CSV.
pub fn read_log(name: &str, bytes: &[u8], plan: &Plan) -> Result<FlownCells, ReplanError> {
    if bytes.len() > MAX_LOG_BYTES {
        let reason = format!("{} bytes, more than the limit of {MAX_LOG_BYTES}", bytes.len());
        return Err(ReplanError::BadLog { source_name: name.into(), reason });
    }
    if name.to_ascii_lowercase().ends_with(".tlog") {
        return super::tlog::read_tlog(name, bytes, plan);
    }
    read_csv_log(name, bytes, plan)
}

/// Whether a `flown` entry says yes (`1`, `yes`, `y`, `true`, `x`), no
/// (empty, `0`, `no`, `n`, `false`), or neither.
fn yes(value: &str) -> Option<bool> {
    match value.trim().to_ascii_lowercase().as_str() {
        "1" | "yes" | "y" | "true" | "x" => Some(true),
        "" | "0" | "no" | "n" | "false" => Some(false),
        _ => None,
    }
}

/// The cells the CSV `bytes` (named `name`) marks as flown: rows of kind
/// `cell` whose `flown` says yes. Every such row must name a cell that
/// its UAV's sortie visits in the plan; a row cut short (a truncated
/// file) or a header without the columns is refused, naming the line.
pub fn read_csv_log(name: &str, bytes: &[u8], plan: &Plan) -> Result<FlownCells, ReplanError> {
    let bad = |reason: String| ReplanError::BadLog { source_name: name.into(), reason };
    let other = |reason: String| ReplanError::OtherPlan { source_name: name.into(), reason };
    let mut reader = csv::ReaderBuilder::new().has_headers(true).flexible(false).from_reader(bytes);
    let headers = reader.headers().map_err(|e| bad(format!("the header cannot be read: {e}")))?.clone();
    let column = |want: &str| {
        headers.iter().position(|h| h.trim() == want).ok_or_else(|| {
            bad(format!(
                "no `{want}` column (the header is {:?}): write it with export --format csv",
                headers.as_slice()
            ))
        })
    };
    let (uav_col, sortie_col, cell_col, kind_col, flown_col) =
        (column("uav")?, column("sortie")?, column("cell")?, column("kind")?, column("flown")?);
    let mut cells: Vec<CellId> = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| match e.kind() {
            csv::ErrorKind::UnequalLengths { len, expected_len, .. } => {
                bad(format!("line {line} has {len} fields, the header {expected_len} (a truncated or edited file?)"))
            }
            _ => bad(format!("line {line}: {e}")),
        })?;
        let field = |k: usize| record.get(k).unwrap_or_default();
        if field(kind_col).trim() != "cell" {
            continue;
        }
        let Some(flown) = yes(field(flown_col)) else {
            return Err(bad(format!("line {line}: flown is {:?}; give 1 (flown) or leave it empty", field(flown_col))));
        };
        let number = |k: usize, what: &str| {
            field(k)
                .trim()
                .parse::<usize>()
                .map_err(|_| bad(format!("line {line}: {what} {:?} is not a number", field(k))))
        };
        let (uav, sortie, cell) = (number(uav_col, "uav")?, number(sortie_col, "sortie")?, number(cell_col, "cell")?);
        let Some(list) = plan.sorties.get(uav) else {
            return Err(other(format!("line {line}: UAV {uav}, but the plan has {} UAVs", plan.sorties.len())));
        };
        let Some(tour) = sortie.checked_sub(1).and_then(|k| list.get(k)) else {
            return Err(other(format!("line {line}: sortie {sortie} of UAV {uav}, which has {} sorties", list.len())));
        };
        if !tour[1..].iter().any(|&c| c as usize == cell) {
            return Err(other(format!("line {line}: UAV {uav}'s sortie {sortie} does not visit cell {cell}")));
        }
        if flown {
            cells.push(cell as CellId);
        }
    }
    cells.sort_unstable();
    cells.dedup();
    Ok(FlownCells { source: name.into(), cells })
}

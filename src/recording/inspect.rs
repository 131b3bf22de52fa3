//! Reading a recording back with Rerun's own decoder.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use re_log_encoding::DecoderApp;
use rerun::external::arrow::array::Array;
use rerun::external::re_log_types::LogMsg;
use rerun::log::Chunk;

use super::entities;

/// What a recording holds.
#[derive(Debug, Clone, Default)]
pub struct RecordingContents {
    /// Entity paths of the data store (blueprint entities excluded).
    pub entities: BTreeSet<String>,
    pub messages: usize,
    pub chunks: usize,
    /// Every row of the data store, however it was chunked: per (entity, component),
    /// the (`sim_time` in ns, the row's values as text), in time order. Static rows
    /// have no time and are left out.
    pub rows: BTreeMap<(String, String), Vec<(i64, String)>>,
}

/// Decode every message of an .rrd file.
pub fn read_rrd(path: &Path) -> Result<RecordingContents, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let decoder = DecoderApp::decode_eager(std::io::BufReader::new(file))
        .map_err(|e| format!("{}: not a readable Rerun recording: {e}", path.display()))?;
    let mut out = RecordingContents::default();
    for msg in decoder {
        let msg = msg.map_err(|e| {
            format!("{}: decoding failed after {} messages: {e}", path.display(), out.messages)
        })?;
        out.messages += 1;
        if let LogMsg::ArrowMsg(store, arrow) = &msg {
            if store.kind() != rerun::StoreKind::Recording {
                continue;
            }
            let chunk =
                Chunk::from_arrow_msg(arrow).map_err(|e| format!("{}: bad chunk: {e}", path.display()))?;
            out.chunks += 1;
            let entity = chunk.entity_path().to_string().trim_start_matches('/').to_string();
            collect_rows(&chunk, &entity, &mut out.rows);
            out.entities.insert(entity);
        }
    }
    for rows in out.rows.values_mut() {
        // Rows at one time keep their order of logging.
        rows.sort_by_key(|r| r.0);
    }
    Ok(out)
}

/// Add a chunk's timed rows to `rows`.
fn collect_rows(chunk: &Chunk, entity: &str, rows: &mut BTreeMap<(String, String), Vec<(i64, String)>>) {
    let Some(times) = chunk.timelines().get(&entities::TIMELINE.into()) else { return };
    let times = times.times_raw();
    for (component, column) in chunk.components().iter() {
        let list = &column.list_array;
        let out = rows.entry((entity.to_string(), component.to_string())).or_default();
        for (row, &t) in times.iter().enumerate() {
            if list.is_valid(row) {
                out.push((t, format!("{:?}", list.value(row))));
            }
        }
    }
}

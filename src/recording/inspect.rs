//! Reading a recording back with Rerun's own decoder.

use std::collections::BTreeSet;
use std::path::Path;

use re_log_encoding::DecoderApp;
use rerun::external::re_log_types::LogMsg;
use rerun::log::Chunk;

/// What a recording holds.
#[derive(Debug, Clone, Default)]
pub struct RecordingContents {
    /// Entity paths of the data store (blueprint entities excluded).
    pub entities: BTreeSet<String>,
    pub messages: usize,
    pub chunks: usize,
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
            out.entities.insert(chunk.entity_path().to_string().trim_start_matches('/').to_string());
        }
    }
    Ok(out)
}

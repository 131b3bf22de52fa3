//! Buffered frames sent from a thread of their own.
//!
//! Turning a flush's rows into Arrow columns and handing them to Rerun took about
//! a tenth of a 100-boat run's main thread; the simulation need not wait for it.
//! One worker sends the buffers in the order they were flushed, and holds at most
//! one while the next fills, so memory stays bounded by two flushes' rows.

use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

use rerun::RecordingStream;

use super::columns::ColumnBuffer;

pub struct ColumnSender {
    queue: Option<SyncSender<ColumnBuffer>>,
    worker: Option<JoinHandle<Result<(), String>>>,
}

impl ColumnSender {
    pub fn new(rec: &RecordingStream) -> Result<Self, String> {
        let (queue, buffers) = sync_channel::<ColumnBuffer>(1);
        let rec = rec.clone();
        let worker = std::thread::Builder::new()
            .name("recording-columns".into())
            .spawn(move || {
                for mut buffer in buffers {
                    // The first error ends the worker; the next send reports it.
                    buffer.flush(&rec)?;
                }
                Ok(())
            })
            .map_err(|e| format!("recording: could not start its sending thread: {e}"))?;
        Ok(Self { queue: Some(queue), worker: Some(worker) })
    }

    /// Queue `buffer` to be sent, after those queued before it.
    pub fn send(&mut self, buffer: ColumnBuffer) -> Result<(), String> {
        match &self.queue {
            Some(queue) if queue.send(buffer).is_ok() => Ok(()),
            // The worker stopped: its error.
            Some(_) => self.finish(),
            None => Err("recording: frames sent after the recording was finished".into()),
        }
    }

    /// Send everything queued and stop; the first error the worker met, if any.
    pub fn finish(&mut self) -> Result<(), String> {
        self.queue = None;
        match self.worker.take().map(JoinHandle::join) {
            None | Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(e))) => Err(e),
            Some(Err(_)) => Err("recording: its sending thread panicked".into()),
        }
    }
}

/// A recorder dropped without `finish` (a panic unwinding) still sends what it
/// queued before the stream goes.
impl Drop for ColumnSender {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::columns::Drawing;
    use crate::recording::inspect::read_rrd;
    use rerun::{Radius, RecordingStreamBuilder};

    #[test]
    fn buffers_are_sent_in_order_and_an_error_comes_back() {
        let dir = std::env::temp_dir().join(format!("boundary-fleet-sender-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sent.rrd");
        let rec = RecordingStreamBuilder::new("sender-test").save(&path).expect("file sink");
        let mut sender = ColumnSender::new(&rec).unwrap();
        for k in 0..4 {
            let mut buffer = ColumnBuffer::default();
            buffer.push("x", k as f64, Drawing::Scalar(0.5 * k as f64));
            buffer.push("x", k as f64 + 0.5, Drawing::Scalar(0.5 * k as f64 + 0.25));
            sender.send(buffer).unwrap();
        }
        sender.finish().unwrap();
        assert!(sender.send(ColumnBuffer::default()).is_err(), "nothing is sent once finished");
        rec.flush_blocking().unwrap();
        drop(rec);
        let rows = read_rrd(&path).unwrap().rows;
        let (_, x) = rows.iter().find(|((entity, _), _)| entity == "x").expect("the scalars");
        let times: Vec<i64> = x.iter().map(|r| r.0).collect();
        assert_eq!(times, (0..8).map(|k| k * 500_000_000).collect::<Vec<_>>());

        // A buffer the worker cannot send: radii given in one of its two rows.
        let rec = RecordingStreamBuilder::new("sender-test").buffered().expect("memory sink");
        let mut sender = ColumnSender::new(&rec).unwrap();
        let radii = [Radius::new_ui_points(1.0)];
        let mut bad = ColumnBuffer::default();
        bad.push("s", 0.0, Drawing::Strips { strips: &[], colors: &[], radii: &radii });
        bad.push("s", 1.0, Drawing::Strips { strips: &[], colors: &[], radii: &[] });
        sender.send(bad).unwrap();
        let error = sender.finish().unwrap_err();
        assert!(error.contains("a component given in 1 of 2 rows"), "{error}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

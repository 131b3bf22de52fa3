//! Whether two recordings hold the same rows, however they were chunked.
//!
//! `rerun rrd compare` compares chunk by chunk, so two recordings of one run whose
//! flushes were cut differently (or sent in another order) differ there although the
//! viewer shows the same. This compares every timed row of every component instead.
//!
//! `cargo run --release --example compare_recordings -- A.rrd B.rrd`

use std::path::PathBuf;
use std::process::ExitCode;

use boundary_fleet::recording::inspect::read_rrd;

fn main() -> ExitCode {
    let paths: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let [a, b] = paths.as_slice() else {
        eprintln!("usage: compare_recordings A.rrd B.rrd");
        return ExitCode::from(2);
    };
    let (ra, rb) = match (read_rrd(a), read_rrd(b)) {
        (Ok(ra), Ok(rb)) => (ra, rb),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    println!("{}: {} chunks; {}: {} chunks", a.display(), ra.chunks, b.display(), rb.chunks);
    let mut differing = 0;
    for key in ra.rows.keys().chain(rb.rows.keys().filter(|k| !ra.rows.contains_key(*k))) {
        let (x, y) = (ra.rows.get(key), rb.rows.get(key));
        if x != y {
            differing += 1;
            let count = |r: Option<&Vec<(i64, String)>>| r.map_or(0, Vec::len);
            println!("  differs: {} {} ({} against {} rows)", key.0, key.1, count(x), count(y));
        }
    }
    let rows: usize = ra.rows.values().map(Vec::len).sum();
    if differing == 0 && ra.entities == rb.entities {
        println!("same: {} entities, {} components, {rows} rows", ra.entities.len(), ra.rows.len());
        ExitCode::SUCCESS
    } else {
        println!("{differing} of {} components differ", ra.rows.len().max(rb.rows.len()));
        ExitCode::FAILURE
    }
}

//! `t,s,x,y[,robot]` sample files for `boundary-fleet fit`.

use std::path::Path;

use super::Sample;
use crate::error::{InputError, InputResult, csv_header};
use crate::geometry::DVec2;

const REQUIRED: [&str; 4] = ["t", "s", "x", "y"];

/// Read samples; columns may come in any order, `robot` is optional and ignored.
pub fn read_samples(path: &Path) -> InputResult<Vec<Sample>> {
    let file = std::fs::File::open(path).map_err(|e| InputError::io(path, &e))?;
    parse_samples(file, path)
}

pub fn parse_samples(reader: impl std::io::Read, path: &Path) -> InputResult<Vec<Sample>> {
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).flexible(true).from_reader(reader);
    let headers = csv_header(&mut rdr, path, "a header `t,s,x,y[,robot]` and one sample per line")?;
    let mut index = [usize::MAX; 4];
    for (j, name) in headers.iter().enumerate() {
        match REQUIRED.iter().position(|r| *r == name) {
            Some(k) => index[k] = j,
            None if name == "robot" => {}
            None => {
                return Err(InputError::in_file(
                    path,
                    "line 1",
                    format!("unknown column `{name}`; allowed: t, s, x, y and optionally robot"),
                ));
            }
        }
    }
    if let Some(k) = index.iter().position(|&i| i == usize::MAX) {
        return Err(InputError::in_file(
            path,
            "line 1",
            format!("missing column `{}`; the header needs t, s, x, y", REQUIRED[k]),
        ));
    }
    let mut out = Vec::new();
    for (row, record) in rdr.records().enumerate() {
        let line = row + 2;
        let record = record.map_err(|e| InputError::in_file(path, format!("line {line}"), e.to_string()))?;
        if record.len() != headers.len() {
            return Err(InputError::in_file(
                path,
                format!("line {line}"),
                format!("expected {} columns like the header (got {})", headers.len(), record.len()),
            ));
        }
        let mut v = [0.0; 4];
        for k in 0..4 {
            let cell = &record[index[k]];
            let x: f64 = cell.parse().map_err(|_| {
                InputError::in_file(
                    path,
                    format!("line {line}, column {}", REQUIRED[k]),
                    format!("`{cell}` is not a number"),
                )
            })?;
            if !x.is_finite() {
                return Err(InputError::in_file(
                    path,
                    format!("line {line}, column {}", REQUIRED[k]),
                    format!("must be a finite number (got {cell})"),
                ));
            }
            v[k] = x;
        }
        out.push(Sample { t: v[0], s: v[1], p: DVec2::new(v[2], v[3]) });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_any_column_order_and_ignores_robot() {
        let csv = "robot,x,y,t,s\n0,1.5,2,10,0.25\n1,3,4,11,1.75\n";
        let s = parse_samples(csv.as_bytes(), Path::new("a.csv")).unwrap();
        assert_eq!(s[1], Sample { t: 11.0, s: 1.75, p: DVec2::new(3.0, 4.0) });
    }

    #[test]
    fn bad_rows_name_their_line() {
        let e = parse_samples("t,s,x,y\n0,0,1,1\n1,0.1,abc,2\n".as_bytes(), Path::new("a.csv")).unwrap_err();
        assert_eq!(e.to_string(), "a.csv: line 3, column x: `abc` is not a number");
        let e = parse_samples("t,s,x,y\n1,0.1,nan,2\n".as_bytes(), Path::new("a.csv")).unwrap_err();
        assert_eq!(e.to_string(), "a.csv: line 2, column x: must be a finite number (got nan)");
        let e = parse_samples("t,s,x\n".as_bytes(), Path::new("a.csv")).unwrap_err();
        assert!(e.to_string().contains("missing column `y`"));
        let e = parse_samples("t,s,x,y\n1,2,3\n".as_bytes(), Path::new("a.csv")).unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
    }

    #[test]
    fn a_repeated_column_is_named_not_overwritten() {
        for (header, name) in [("t,s,x,y,x", "x"), ("robot,t,s,x,y,robot", "robot"), ("t,t,s,x,y", "t")] {
            let csv = format!("{header}\n0,0,1,1,2,3\n");
            let e = parse_samples(csv.as_bytes(), Path::new("a.csv")).unwrap_err().to_string();
            assert_eq!(
                e,
                format!("a.csv: line 1: column `{name}` appears twice; each column may appear only once")
            );
        }
    }

    #[test]
    fn an_empty_file_says_so() {
        for text in ["", "\n", "  \n\n"] {
            let e = parse_samples(text.as_bytes(), Path::new("a.csv")).unwrap_err().to_string();
            assert_eq!(
                e, "a.csv: the file is empty; expected a header `t,s,x,y[,robot]` and one sample per line",
                "{text:?}"
            );
        }
    }
}

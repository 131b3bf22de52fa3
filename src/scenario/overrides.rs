//! `--set key=value` overrides: dotted scenario keys written into the file's TOML
//! before it is parsed, so a value set there is checked exactly like one in the file.
//! `run --set`, sweeps and Python's `set=` all go through here.

use std::path::Path;

use super::{Scenario, toml_error, toml_error_unlined};
use crate::error::{InputError, InputResult};

/// A `--set` value: TOML if it parses as a value, else a plain string.
pub fn parse_value(raw: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()))
}

/// Set `key` (dotted, e.g. `estimator.poly`) in `doc`, creating sections as needed.
pub fn set_dotted(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err("use a dotted scenario key such as estimator.poly".into());
    }
    let mut table = doc;
    for p in &parts[..parts.len() - 1] {
        let entry = table.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        table = entry.as_table_mut().ok_or_else(|| format!("`{p}` is not a section"))?;
    }
    table.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

/// Parse scenario text as a TOML table; `path` names it in the error.
pub fn parse_table(text: &str, path: &Path) -> InputResult<toml::Table> {
    toml::from_str(text)
        .map_err(|e| InputError::new(Some(path), None, format!("not valid TOML: {}", e.message())))
}

/// Set every `(key, value)` of `sets` in `doc`; an error names the file and the key.
pub fn apply_sets(doc: &mut toml::Table, path: &Path, sets: &[(String, toml::Value)]) -> InputResult<()> {
    for (key, value) in sets {
        set_dotted(doc, key, value.clone()).map_err(|m| InputError::new(Some(path), Some(key), m))?;
    }
    Ok(())
}

impl Scenario {
    /// [`Scenario::load`] with `sets` written in first. Without any, the file is read
    /// as it is, so that parse errors keep the file's own line numbers.
    pub fn load_with_sets(path: &Path, sets: &[(String, toml::Value)]) -> InputResult<Self> {
        if sets.is_empty() {
            return Self::load(path);
        }
        let text = std::fs::read_to_string(path).map_err(|e| InputError::io(path, &e))?;
        let mut doc = parse_table(&text, path)?;
        apply_sets(&mut doc, path, sets)?;
        let written = toml::to_string(&doc).map_err(|e| InputError::new(Some(path), None, e.to_string()))?;
        match toml::from_str::<Scenario>(&written) {
            Ok(scenario) => scenario.placed_and_checked(path),
            // An error the file has already is told by the file's own lines; one a
            // value set brought, by its key (the rewritten text's lines are no one's).
            Err(e) => Err(match toml::from_str::<Scenario>(&text) {
                Err(in_file) => toml_error(path, &text, &in_file),
                Ok(_) => toml_error_unlined(path, &written, &e),
            }),
        }
    }
}

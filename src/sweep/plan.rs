//! What a sweep runs: the cartesian product of robot counts, seeds and `--set`
//! values, numbered in a fixed order, optionally one shard of it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{InputError, InputResult};
use crate::scenario::{Scenario, overrides};

/// The plan as written into each sweep directory, so `merge` can check shards agree.
pub const PLAN_FILE: &str = "sweep.toml";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub scenario: PathBuf,
    pub robots: Vec<i64>,
    pub seeds: Vec<u64>,
    /// `--set` keys with the values each sweeps over (raw TOML text).
    pub sets: Vec<(String, Vec<String>)>,
    /// `(i, n)`: run only the i-th (1-based) of n slices.
    pub shard: Option<(usize, usize)>,
    #[serde(skip)]
    text: String,
}

/// One run of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    pub id: u64,
    pub robots: i64,
    pub seed: u64,
    pub sets: Vec<(String, String)>,
}

impl Plan {
    pub fn new(
        scenario: &Path,
        robots: Vec<i64>,
        seeds: Vec<u64>,
        sets: Vec<(String, Vec<String>)>,
        shard: Option<(usize, usize)>,
    ) -> InputResult<Self> {
        let text = std::fs::read_to_string(scenario).map_err(|e| InputError::io(scenario, &e))?;
        if robots.is_empty() || seeds.is_empty() {
            return Err(InputError::arg("--robots", "a sweep needs at least one robot count and one seed"));
        }
        // A file that is not even TOML fails the whole sweep; a bad value in one
        // combination only fails that run (it becomes a row with its error).
        overrides::parse_table(&text, scenario)?;
        Ok(Self { scenario: scenario.to_path_buf(), robots, seeds, sets, shard, text })
    }

    pub fn from_file_text(text: &str) -> Result<Self, String> {
        let mut plan: Plan = toml::from_str(text).map_err(|e| format!("{PLAN_FILE}: {e}"))?;
        plan.text = std::fs::read_to_string(&plan.scenario).unwrap_or_default();
        Ok(plan)
    }

    pub fn to_file_text(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    pub fn set_keys(&self) -> Vec<String> {
        self.sets.iter().map(|(k, _)| k.clone()).collect()
    }

    /// Every run, numbered: robots vary slowest, then seeds, then each --set in order.
    pub fn all_specs(&self) -> Vec<RunSpec> {
        let mut combos: Vec<Vec<(String, String)>> = vec![vec![]];
        for (key, values) in &self.sets {
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push((key.clone(), v.clone()));
                        c
                    })
                })
                .collect();
        }
        let mut out = Vec::new();
        let mut id = 0;
        for &robots in &self.robots {
            for &seed in &self.seeds {
                for c in &combos {
                    out.push(RunSpec { id, robots, seed, sets: c.clone() });
                    id += 1;
                }
            }
        }
        out
    }

    /// This shard's runs.
    pub fn specs(&self) -> Vec<RunSpec> {
        let all = self.all_specs();
        match self.shard {
            None => all,
            Some((i, n)) => all.into_iter().filter(|s| (s.id as usize) % n == i - 1).collect(),
        }
    }

    /// The scenario of one run: the file with the run's --set values, robots and seed.
    pub fn scenario_for(&self, spec: &RunSpec) -> InputResult<Scenario> {
        let path = &self.scenario;
        let mut doc = overrides::parse_table(&self.text, path)?;
        let sets: Vec<_> =
            spec.sets.iter().map(|(k, raw)| (k.clone(), overrides::parse_value(raw))).collect();
        overrides::apply_sets(&mut doc, path, &sets)?;
        overrides::set_dotted(&mut doc, "fleet.robots", toml::Value::Integer(spec.robots))
            .map_err(|m| InputError::arg("--robots", m))?;
        overrides::set_dotted(&mut doc, "seed", toml::Value::Integer(spec.seed as i64))
            .map_err(|m| InputError::arg("--seeds", m))?;
        let text = toml::to_string(&doc).map_err(|e| InputError::new(Some(path), None, e.to_string()))?;
        Scenario::from_toml(&text, path)
    }
}

/// `3,5,7,9` → [3, 5, 7, 9].
pub fn parse_list(option: &str, text: &str) -> InputResult<Vec<i64>> {
    text.split(',')
        .map(|x| {
            x.trim().parse::<i64>().map_err(|_| {
                InputError::arg(option, format!("expected a comma list of integers (got `{text}`)"))
            })
        })
        .collect()
}

/// `0..8` (eight seeds, 0 to 7) or a comma list.
pub fn parse_seeds(text: &str) -> InputResult<Vec<u64>> {
    let bad = || {
        InputError::arg("--seeds", format!("expected a range like 0..8 or a list like 1,2,3 (got `{text}`)"))
    };
    if let Some((a, b)) = text.split_once("..") {
        let a: u64 = a.trim().parse().map_err(|_| bad())?;
        let b: u64 = b.trim().parse().map_err(|_| bad())?;
        if b <= a {
            return Err(bad());
        }
        return Ok((a..b).collect());
    }
    text.split(',').map(|x| x.trim().parse().map_err(|_| bad())).collect()
}

/// `key=v1,v2` → (key, [v1, v2]); commas inside brackets belong to the value.
pub fn parse_set(text: &str) -> InputResult<(String, Vec<String>)> {
    let (key, values) = text
        .split_once('=')
        .ok_or_else(|| InputError::arg("--set", format!("expected key=value or key=v1,v2 (got `{text}`)")))?;
    let mut out = Vec::new();
    let (mut depth, mut cur) = (0i32, String::new());
    for c in values.chars() {
        match c {
            '[' | '{' => depth += 1,
            ']' | '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur);
    let out: Vec<String> = out.into_iter().map(|v| v.trim().to_string()).collect();
    if key.trim().is_empty() || out.iter().any(|v| v.is_empty()) {
        return Err(InputError::arg("--set", format!("expected key=value or key=v1,v2 (got `{text}`)")));
    }
    Ok((key.trim().to_string(), out))
}

/// `2/4` → (2, 4), 1 ≤ i ≤ n.
pub fn parse_shard(text: &str) -> InputResult<(usize, usize)> {
    let bad = || InputError::arg("--shard", format!("expected i/N with 1 ≤ i ≤ N (got `{text}`)"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// The plan text without its shard line (shards of one sweep differ only there).
pub fn strip_shard(text: &str) -> String {
    text.lines().filter(|l| !l.trim_start().starts_with("shard")).collect::<Vec<_>>().join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_lists_ranges_sets_and_shards() {
        assert_eq!(parse_list("--robots", "3,5, 7").unwrap(), vec![3, 5, 7]);
        assert_eq!(parse_seeds("0..3").unwrap(), vec![0, 1, 2]);
        assert_eq!(parse_seeds("4,9").unwrap(), vec![4, 9]);
        assert!(parse_seeds("5..2").is_err());
        assert_eq!(
            parse_set("estimator.poly=0,1,2").unwrap(),
            ("estimator.poly".into(), vec!["0".into(), "1".into(), "2".into()])
        );
        assert_eq!(
            parse_set("boundary.offset=[1, 2],[3,4]").unwrap().1,
            vec!["[1, 2]".to_string(), "[3,4]".to_string()]
        );
        // Arrays of inline tables (fault lists) keep their inner commas.
        assert_eq!(
            parse_set("faults.dropout=[],[{robot=1,at=150.0},{robot=3,at=260.0}]").unwrap().1,
            vec!["[]".to_string(), "[{robot=1,at=150.0},{robot=3,at=260.0}]".to_string()]
        );
        assert!(parse_set("nokey").is_err());
        assert_eq!(parse_shard("2/4").unwrap(), (2, 4));
        assert!(parse_shard("0/4").is_err() && parse_shard("5/4").is_err());
    }
}

//! `[network]`: the ring's radio links. The default is today's ideal network:
//! instant, unlimited, and lossless unless `loss` (or the older
//! `[faults] message_loss`) says otherwise, with a lost copy resent at once.

use serde::{Deserialize, Serialize};

use crate::error::{InputError, InputResult, check_count, check_positive, check_range};

/// How the fusion message's numbers go on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WireFormat {
    /// 8-byte floats: the fused pair is exact.
    #[default]
    F64,
    /// 4-byte floats: half the bytes; the running sum is rounded at every hop.
    F32,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkConfig {
    /// One hop's delay after its last bit is sent, s.
    #[serde(default)]
    pub latency: f64,
    /// Each link's rate, bit/s; `inf` = unlimited.
    #[serde(default = "unlimited")]
    pub bandwidth: f64,
    /// Probability that one copy of a message is lost on a hop.
    #[serde(default)]
    pub loss: f64,
    /// Time from the end of a lost copy to its resend, s (the sender's timeout).
    #[serde(default)]
    pub resend_timeout: f64,
    /// Resends after which a message is given up (counted as dropped).
    #[serde(default = "default_max_resends")]
    pub max_resends: i64,
    /// How the fusion pair's numbers are sent: "f64" or "f32".
    #[serde(default)]
    pub wire: WireFormat,
    /// Seconds between two fusion passes; 0 = one per recording tick (the default).
    #[serde(default)]
    pub fusion_period: f64,
    /// Seconds after which a requester gives up on a pass that has not come home and
    /// may set off another; unset = twice a pass's time round the ring with one resend
    /// per hop (0 on the ideal network).
    #[serde(default)]
    pub pass_timeout: Option<f64>,
    /// Scheduled link outages.
    #[serde(default)]
    pub outage: Vec<LinkOutage>,
}

/// Both directions of the link between two robots are down for a while.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkOutage {
    /// The two robots (0-based) whose link goes down; it matters while they are ring neighbours.
    pub between: [i64; 2],
    pub at: f64,
    pub duration: f64,
}

fn unlimited() -> f64 {
    f64::INFINITY
}
fn default_max_resends() -> i64 {
    10_000
}

impl Default for NetworkConfig {
    fn default() -> Self {
        Self {
            latency: 0.0,
            bandwidth: unlimited(),
            loss: 0.0,
            resend_timeout: 0.0,
            max_resends: default_max_resends(),
            wire: WireFormat::F64,
            fusion_period: 0.0,
            pass_timeout: None,
            outage: Vec::new(),
        }
    }
}

impl NetworkConfig {
    /// Range checks for a fleet of `robots`; field names are relative to `[network]`.
    /// `message_loss` is `[faults] message_loss`, the older name of `loss`.
    pub(super) fn validate(&self, robots: i64, message_loss: f64) -> InputResult<()> {
        check_range("latency", self.latency, 0.0, 3600.0)?;
        if self.bandwidth.is_nan() || self.bandwidth <= 0.0 {
            return Err(InputError::arg(
                "bandwidth",
                format!("must be a positive number of bit/s, or inf for unlimited (got {})", self.bandwidth),
            ));
        }
        if !(0.0..1.0).contains(&self.loss) {
            return Err(InputError::arg(
                "loss",
                format!("must be a probability in [0, 1) (got {})", self.loss),
            ));
        }
        if self.loss > 0.0 && message_loss > 0.0 {
            return Err(InputError::arg(
                "loss",
                "is also set as faults.message_loss (its older name): set only one of them",
            ));
        }
        check_range("resend_timeout", self.resend_timeout, 0.0, 3600.0)?;
        check_count("max_resends", self.max_resends, 0, 1_000_000)?;
        check_range("fusion_period", self.fusion_period, 0.0, 3600.0)?;
        if let Some(timeout) = self.pass_timeout {
            check_range("pass_timeout", timeout, 0.0, 86_400.0)?;
        }
        for o in &self.outage {
            for r in o.between {
                check_count("outage.between", r, 0, robots - 1)?;
            }
            if o.between[0] == o.between[1] {
                return Err(InputError::arg(
                    "outage.between",
                    format!("must name two different robots (got {:?})", o.between),
                ));
            }
            check_range("outage.at", o.at, 0.0, 1e9)?;
            check_positive("outage.duration", o.duration)?;
        }
        if !self.outage.is_empty() && self.resend_timeout <= 0.0 {
            return Err(InputError::arg(
                "resend_timeout",
                "must be positive when a link outage is scheduled: with no timeout every resend \
                 would fall within the outage",
            ));
        }
        Ok(())
    }

    /// The loss probability in force: `loss`, or the older `[faults] message_loss`.
    pub fn loss_with(&self, message_loss: f64) -> f64 {
        if self.loss > 0.0 { self.loss } else { message_loss }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::Scenario;
    use std::path::Path;

    const BASE: &str = crate::scenario::tests::MINIMAL;

    fn error(extra: &str) -> String {
        Scenario::from_toml(&format!("{BASE}{extra}"), Path::new("n.toml")).unwrap_err().to_string()
    }

    #[test]
    fn the_default_is_the_ideal_network() {
        let s = Scenario::from_toml(BASE, Path::new("n.toml")).unwrap();
        assert_eq!(crate::comms::LinkModel::from_scenario(&s), crate::comms::LinkModel::ideal(0.0));
        assert_eq!(s.network.loss_with(s.faults.message_loss), 0.0);
    }

    #[test]
    fn impossible_values_name_the_key_and_what_is_allowed() {
        assert_eq!(
            error("[network]\nbandwidth = 0.0\n"),
            "n.toml: network.bandwidth: must be a positive number of bit/s, or inf for unlimited (got 0)"
        );
        assert_eq!(
            error("[network]\nloss = 1.0\n"),
            "n.toml: network.loss: must be a probability in [0, 1) (got 1)"
        );
        assert!(
            error("[network]\nlatency = -1.0\n")
                .starts_with("n.toml: network.latency: must be a number between 0")
        );
        assert!(error("[network]\nwire = \"f16\"\n").contains("network.wire"));
        assert!(
            error("[faults]\nmessage_loss = 0.1\n[network]\nloss = 0.2\n")
                .contains("network.loss: is also set as faults.message_loss")
        );
        let outage = "[[network.outage]]\nbetween = [0, 1]\nat = 5.0\nduration = 2.0\n";
        assert!(error(&format!("[network]\n{outage}")).contains("network.resend_timeout: must be positive"));
        let same = "[network]\nresend_timeout = 0.5\n[[network.outage]]\nbetween = [1, 1]\nat = 5.0\nduration = 2.0\n";
        assert!(error(same).contains("network.outage.between: must name two different robots"));
        let far = "[network]\nresend_timeout = 0.5\n[[network.outage]]\nbetween = [0, 3]\nat = 5.0\nduration = 2.0\n";
        assert!(error(far).contains("network.outage.between: must be an integer between 0 and 2 (got 3)"));
    }
}

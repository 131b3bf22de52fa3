//! `[faults]`: message loss, dropouts, GPS outages, stuck thrusters, current gusts.

use serde::{Deserialize, Serialize};

use super::check_finite2;
use crate::error::{InputError, InputResult, check_count, check_positive, check_range};

#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FaultsConfig {
    /// Probability that one ring message is lost (and sent again).
    #[serde(default)]
    pub message_loss: f64,
    #[serde(default)]
    pub dropout: Vec<DropoutFault>,
    #[serde(default)]
    pub gps_outage: Vec<GpsOutageFault>,
    #[serde(default)]
    pub thruster_stuck: Vec<ThrusterStuckFault>,
    #[serde(default)]
    pub current: Vec<CurrentFault>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropoutFault {
    /// Robot index, 0-based.
    pub robot: i64,
    pub at: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GpsOutageFault {
    pub robot: i64,
    pub at: f64,
    pub duration: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Side {
    Port,
    Starboard,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterStuckFault {
    pub robot: i64,
    pub side: Side,
    pub at: f64,
    /// Seconds; omitted = for the rest of the run.
    #[serde(default)]
    pub duration: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentFault {
    pub at: f64,
    pub duration: f64,
    /// Extra uniform current, m/s.
    pub velocity: [f64; 2],
}

impl FaultsConfig {
    /// Range checks for a fleet of `robots`; field names are relative to `[faults]`.
    pub(super) fn validate(&self, robots: i64) -> InputResult<()> {
        if !(0.0..1.0).contains(&self.message_loss) {
            return Err(InputError::arg(
                "message_loss",
                format!("must be a probability in [0, 1) (got {})", self.message_loss),
            ));
        }
        let robot_ok = |field: &str, r: i64| check_count(field, r, 0, robots - 1).map(|_| ());
        for d in &self.dropout {
            robot_ok("dropout.robot", d.robot)?;
            check_range("dropout.at", d.at, 0.0, 1e9)?;
        }
        if self.dropout.len() as i64 >= robots {
            return Err(InputError::arg("dropout", "at least one robot must stay in the ring"));
        }
        for g in &self.gps_outage {
            robot_ok("gps_outage.robot", g.robot)?;
            check_range("gps_outage.at", g.at, 0.0, 1e9)?;
            check_positive("gps_outage.duration", g.duration)?;
        }
        for t in &self.thruster_stuck {
            robot_ok("thruster_stuck.robot", t.robot)?;
            check_range("thruster_stuck.at", t.at, 0.0, 1e9)?;
            if let Some(d) = t.duration {
                check_positive("thruster_stuck.duration", d)?;
            }
        }
        for c in &self.current {
            check_range("current.at", c.at, 0.0, 1e9)?;
            check_positive("current.duration", c.duration)?;
            check_finite2("current.velocity", &c.velocity)?;
        }
        Ok(())
    }
}

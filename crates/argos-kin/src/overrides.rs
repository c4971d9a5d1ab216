//! What a robot's data file (TOML, beside its URDF) may override in what argos detects from the
//! URDF: which chain is which leg, the foot, the knee's bend, the standing and walking postures.
//!
//! ```toml
//! [stance]
//! joints_deg = [0.0, -45.0, 90.0]   # ab/ad, hip, knee on every leg (or 12 values, FL FR RL RR)
//! # extension = 0.8                  # or: feet below the hips at this fraction of l1 + l2
//!
//! [walking_stance]                   # the nominal posture of a gait (default: the stance)
//! joints_deg = [0.0, -36.0, 72.0]
//!
//! [legs.FL]
//! first_joint = "lf_haa_joint"       # the leg's ab/ad joint (the chain that is FL)
//! foot_link = "lf_foot"              # the link whose origin is the foot centre
//! foot_radius = 0.02                 # [m]
//! knee = "backward"                  # or "forward"
//! ```

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use crate::error::{KinError, Result};
use crate::ids::{JOINTS_PER_LEG, LegId, NUM_JOINTS};
use crate::model::KneeBend;

/// Overrides of one leg's detection.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegOverride {
    /// URDF name of the leg's first (ab/ad) joint: assigns that chain to this leg.
    pub first_joint: Option<String>,
    /// URDF name of the link whose origin is the foot centre.
    pub foot_link: Option<String>,
    /// Foot sphere radius \[m\].
    pub foot_radius: Option<f64>,
    /// Which way the knee bends.
    pub knee: Option<KneeBend>,
}

/// A posture: joint angles, or feet below the hips at an extension.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StanceOverride {
    /// Joint angles in degrees: three (ab/ad, hip, knee, the same on every leg) or twelve.
    pub joints_deg: Option<Vec<f64>>,
    /// Feet below the hips at this fraction of the stretched leg l1 + l2 (0 < e < 1).
    pub extension: Option<f64>,
}

impl StanceOverride {
    /// Whether it sets anything.
    pub fn is_set(&self) -> bool {
        self.joints_deg.is_some() || self.extension.is_some()
    }

    /// The joint angles given, expanded to twelve \[rad\].
    pub fn joints(&self) -> Option<[f64; NUM_JOINTS]> {
        let deg = self.joints_deg.as_ref()?;
        Some(std::array::from_fn(|i| {
            let k = if deg.len() == JOINTS_PER_LEG {
                i % JOINTS_PER_LEG
            } else {
                i
            };
            deg[k].to_radians()
        }))
    }

    /// Why the section `section` of a data file is not a posture, if it is not.
    fn check(&self, section: &str) -> std::result::Result<(), String> {
        if let Some(d) = &self.joints_deg {
            if d.len() != JOINTS_PER_LEG && d.len() != NUM_JOINTS {
                return Err(format!(
                    "{section}.joints_deg has {} values, expected 3 or 12",
                    d.len()
                ));
            }
            if d.iter().any(|v| !v.is_finite()) {
                return Err(format!("{section}.joints_deg contains NaN or infinity"));
            }
        }
        if let Some(e) = self.extension
            && !(e > 0.0 && e < 1.0)
        {
            return Err(format!("{section}.extension = {e} must lie in (0, 1)"));
        }
        if self.joints_deg.is_some() && self.extension.is_some() {
            return Err(format!(
                "give {section}.joints_deg or {section}.extension, not both"
            ));
        }
        Ok(())
    }
}

/// A robot data file: every field optional, unknown keys rejected.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotOverrides {
    /// Per-leg overrides, keyed FL, FR, RL, RR.
    #[serde(default)]
    pub legs: BTreeMap<LegId, LegOverride>,
    /// The standing posture.
    #[serde(default)]
    pub stance: StanceOverride,
    /// The nominal posture of a gait (framework 2's neutral feet and trunk height, the trot
    /// plan's nominal feet); unset: the standing posture.
    #[serde(default)]
    pub walking_stance: StanceOverride,
}

impl RobotOverrides {
    /// The default standing extension: hip-to-foot distance over the stretched leg l1 + l2.
    /// 0.8 is the posture of the thesis's Table 4-3 (hip −36°, knee 72°, cos 36° = 0.81) and
    /// the standing height of the common quadrupeds (Go1 and A1 stand at 0.7–0.8, ANYmal's
    /// and Solo's default postures at 0.7–0.9): knees well bent for torque and range, the trunk
    /// high enough for ground clearance.
    pub const DEFAULT_EXTENSION: f64 = 0.8;

    /// Parses a data file's text.
    pub fn from_toml_str(text: &str) -> Result<RobotOverrides> {
        let o: RobotOverrides = toml::from_str(text)
            .map_err(|e| KinError::InvalidParameter(format!("robot data file: {e}")))?;
        o.validate()?;
        Ok(o)
    }

    /// Reads a data file.
    pub fn from_toml_file(path: &std::path::Path) -> Result<RobotOverrides> {
        let text = std::fs::read_to_string(path).map_err(|e| KinError::UrdfIo {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text).map_err(|e| match e {
            KinError::InvalidParameter(m) => {
                KinError::InvalidParameter(format!("{}: {m}", path.display()))
            }
            other => other,
        })
    }

    /// The override of leg `leg`, if any.
    pub fn leg(&self, leg: LegId) -> Option<&LegOverride> {
        self.legs.get(&leg)
    }

    /// The stance joint angles given, expanded to twelve \[rad\].
    pub fn stance_joints(&self) -> Option<[f64; NUM_JOINTS]> {
        self.stance.joints()
    }

    fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(KinError::InvalidParameter(format!("robot data file: {m}")));
        for (section, posture) in [
            ("stance", &self.stance),
            ("walking_stance", &self.walking_stance),
        ] {
            if let Err(m) = posture.check(section) {
                return bad(m);
            }
        }
        for (leg, o) in &self.legs {
            if let Some(r) = o.foot_radius
                && !(r.is_finite() && r >= 0.0)
            {
                return bad(format!(
                    "legs.{leg}.foot_radius = {r} must be finite and ≥ 0"
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        let o = RobotOverrides::from_toml_str(
            "[stance]\njoints_deg = [0, -45, 90]\n[legs.FR]\nknee = \"forward\"\nfoot_radius = 0.02\n",
        )
        .unwrap();
        assert_eq!(o.leg(LegId::FR).unwrap().knee, Some(KneeBend::Forward));
        assert!((o.stance_joints().unwrap()[11] - 90f64.to_radians()).abs() < 1e-15);
        for bad in [
            "[stance]\njoints_deg = [1, 2]\n",
            "[stance]\nextension = 1.5\n",
            "[walking_stance]\njoints_deg = [0, 1, 2, 3]\n",
            "[legs.XX]\nknee = \"forward\"\n",
            "[legs.FL]\nkneee = \"forward\"\n",
            "colour = 3\n",
            "[legs.FL]\nfoot_radius = -1.0\n",
        ] {
            assert!(
                matches!(
                    RobotOverrides::from_toml_str(bad),
                    Err(KinError::InvalidParameter(_))
                ),
                "{bad}"
            );
        }
    }
}

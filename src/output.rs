//! Machine-readable (JSON) and human-readable renderings of results, shared by the CLI and tests.

use argos_kin::{LegId, LegJoint, StaticsSolution};
use serde_json::{Value, json};

/// The statics solution as JSON: forces in N, torques in N m, lengths in m.
pub fn statics_json(s: &StaticsSolution) -> Value {
    let legs: serde_json::Map<String, Value> = s
        .legs
        .iter()
        .map(|l| {
            (
                l.leg.name().to_string(),
                json!({
                    "in_stance": l.in_stance,
                    "contact_point_m": [l.contact_point.x, l.contact_point.y, l.contact_point.z],
                    "force_N": [l.force.x, l.force.y, l.force.z],
                    "normal_force_N": l.force.z,
                    "torques_Nm": {
                        "abad": l.torques[LegJoint::Abad.index()],
                        "hip": l.torques[LegJoint::Hip.index()],
                        "knee": l.torques[LegJoint::Knee.index()],
                    },
                }),
            )
        })
        .collect();
    json!({
        "weight_N": s.weight,
        "com_body_m": [s.com.x, s.com.y, s.com.z],
        "trunk_height_m": s.trunk_height,
        "com_height_m": s.com_height,
        "legs": legs,
    })
}

/// The statics solution as a table in the layout of thesis Table 2-7.
pub fn statics_table(s: &StaticsSolution) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "weight {:.2} N, trunk height {:.4} m, CoM height {:.4} m, CoM in trunk frame ({:.4}, {:.4}, {:.4}) m\n",
        s.weight, s.trunk_height, s.com_height, s.com.x, s.com.y, s.com.z
    ));
    out.push_str("leg   F_n [N]   abad [N m]   hip [N m]   knee [N m]\n");
    for leg in LegId::ALL {
        let l = &s.legs[leg.index()];
        out.push_str(&format!(
            "{:<4} {:>8.2} {:>12.2} {:>11.2} {:>12.2}\n",
            leg.name(),
            l.force.z,
            l.torques[0],
            l.torques[1],
            l.torques[2]
        ));
    }
    out
}

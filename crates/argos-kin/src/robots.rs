//! Robots by name: `argos --robot NAME`, `argos.RobotModel.named(NAME)`.
//!
//! A name is resolved, in this order, to
//! 1. the default robot of argos (the thesis's Argos, embedded: [`RobotModel::argos`]);
//! 2. `DIR/NAME/NAME.urdf` or `DIR/NAME.urdf` for each `DIR` of the environment variable
//!    `ARGOS_ROBOT_PATH` (directories separated as the platform's `PATH`);
//! 3. the same in the repository's `assets/robots/` (the vendored quadrupeds of
//!    `example-robot-data`, each with its licence).
//!
//! A `NAME.toml` beside the URDF is read as its data file ([`crate::RobotOverrides`]).

use std::path::{Path, PathBuf};

use crate::error::{KinError, Result};
use crate::model::RobotModel;

/// The name of argos's own robot (the thesis's).
pub const DEFAULT_ROBOT: &str = "argos";

/// The directories searched for robots, in order.
pub fn robot_search_path() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::env::var_os("ARGOS_ROBOT_PATH")
        .map(|v| std::env::split_paths(&v).collect())
        .unwrap_or_default();
    dirs.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/robots"));
    dirs
}

fn urdf_in(dir: &Path, name: &str) -> Option<PathBuf> {
    [
        dir.join(name).join(format!("{name}.urdf")),
        dir.join(format!("{name}.urdf")),
    ]
    .into_iter()
    .find(|p| p.is_file())
}

/// The names of the robots found, the default first.
pub fn known_robots() -> Vec<String> {
    let mut names = vec![DEFAULT_ROBOT.to_string()];
    for dir in robot_search_path() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut found: Vec<String> = entries
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let path = e.path();
                let stem = path.file_stem()?.to_string_lossy().to_string();
                let is_robot = if path.is_dir() {
                    urdf_in(&dir, &stem).is_some()
                } else {
                    path.extension().is_some_and(|x| x == "urdf")
                };
                is_robot.then_some(stem)
            })
            .collect();
        found.sort();
        for n in found {
            if !names.contains(&n) {
                names.push(n);
            }
        }
    }
    names
}

/// The URDF file of robot `name` (not for the default robot, which is embedded).
pub fn find_robot(name: &str) -> Result<PathBuf> {
    robot_search_path()
        .iter()
        .find_map(|d| urdf_in(d, name))
        .ok_or_else(|| KinError::UnknownRobot {
            name: name.to_string(),
            known: known_robots().join(", "),
        })
}

impl RobotModel {
    /// The robot called `name` (see the module docs for how names resolve).
    pub fn named(name: &str) -> Result<RobotModel> {
        if name.eq_ignore_ascii_case(DEFAULT_ROBOT) {
            return RobotModel::argos();
        }
        RobotModel::from_urdf_file(find_robot(name)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_resolve_and_unknown_ones_list_the_known() {
        let known = known_robots();
        assert_eq!(known[0], DEFAULT_ROBOT);
        assert!(known.len() >= 7, "{known:?}");
        for name in &known {
            RobotModel::named(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        match RobotModel::named("no_such_robot") {
            Err(KinError::UnknownRobot { known, .. }) => assert!(known.starts_with("argos, ")),
            other => panic!("{other:?}"),
        }
    }
}

//! The MPC controller (convex MPC after Di Carlo et al. on the Riccati QP, framework 2's leg
//! layer) walking Argos in the simulator: trot from 0.2 to 2.0 m/s, turning and side-stepping,
//! every gait, and gait changes while moving. Each run is as short as its claim allows.

use argos::ctrl::{Gait, GaitChange, LegMode, WalkCommand};
use argos::kin::{ARGOS_URDF, NUM_LEGS, RobotModel};
use argos::scenario::Flow;
use argos::walk::{WalkController, WalkResult, WalkSetup, walk, walk_observed};

fn setup(command: WalkCommand, gait: Gait, duration: f64) -> WalkSetup {
    let model = RobotModel::argos().unwrap();
    let mut s = WalkSetup::mpc_for(&model, command, duration).unwrap();
    if let WalkController::Mpc(p) = &mut s.controller {
        p.legs.gait = gait.schedule(p.legs.gait.period).unwrap();
    }
    s
}

fn run(setup: &WalkSetup) -> WalkResult {
    let model = RobotModel::argos().unwrap();
    walk(&model, setup, ARGOS_URDF, None, 50.0, &mut |_| {
        Flow::Continue
    })
    .unwrap()
}

fn assert_walked(r: &WalkResult, max_deg: f64, what: &str) {
    let s = &r.summary;
    assert!(!s.fell, "{what}: fell ({s:?})");
    assert_eq!(s.stop, argos::scenario::StopReason::Completed, "{what}");
    let [roll, pitch] = s.steady_max_roll_pitch.map(f64::to_degrees);
    assert!(
        roll < max_deg && pitch < max_deg,
        "{what}: max |roll| {roll:.2}°, |pitch| {pitch:.2}°"
    );
    let qp = s.qp.as_ref().expect("the MPC ran");
    assert_eq!(qp.failures, 0, "{what}: MPC solves that failed");
    println!(
        "{what}: v = ({:.3}, {:.3}) m/s, yaw rate {:.3} rad/s, max roll {roll:.1}°, pitch {pitch:.1}°, \
         MPC median {:.0} µs, {} iterations at most",
        s.steady_mean_base_velocity[0],
        s.steady_mean_base_velocity[1],
        s.steady_mean_yaw_rate,
        qp.median_us,
        qp.max_iterations
    );
}

#[test]
fn trot_tracks_0_2_to_2_0_metres_per_second_within_5_percent() {
    // Framework 2 reaches 1.4 m/s and falls at 1.5.
    for v in [0.2, 1.0, 2.0] {
        let r = run(&setup(WalkCommand::forward(v), Gait::Trot, 20.0));
        assert_walked(&r, 8.0, &format!("trot {v} m/s"));
        let m = r.summary.steady_mean_base_velocity[0];
        assert!((m - v).abs() < 0.05 * v, "trot {v} m/s: mean {m:.4} m/s");
        assert!(r.summary.steady_mean_base_velocity[1].abs() < 0.02);
    }
}

#[test]
fn trot_turns_at_0_5_radians_per_second_and_steps_sideways_at_0_3_metres_per_second() {
    let turn = WalkCommand {
        vx: 0.5,
        vy: 0.0,
        yaw_rate: 0.5,
    };
    let r = run(&setup(turn, Gait::Trot, 10.0));
    assert_walked(&r, 8.0, "turning");
    let w = r.summary.steady_mean_yaw_rate;
    assert!((w - 0.5).abs() < 0.025, "yaw rate {w:.4} rad/s for 0.5");
    let side = WalkCommand {
        vx: 0.0,
        vy: 0.3,
        yaw_rate: 0.0,
    };
    let r = run(&setup(side, Gait::Trot, 10.0));
    assert_walked(&r, 8.0, "sideways");
    let v = r.summary.steady_mean_base_velocity;
    assert!(
        (v[1] - 0.3).abs() < 0.015,
        "lateral {:.4} m/s for 0.3",
        v[1]
    );
    assert!(v[0].abs() < 0.02, "forward {:.4} m/s", v[0]);
}

#[test]
fn bound_pace_walk_and_pronk() {
    for (gait, v, min, max_deg) in [
        (Gait::Bound, 1.1, 1.0, 8.0),
        (Gait::Pace, 0.5, 0.475, 8.0),
        (Gait::Walk, 0.3, 0.285, 8.0),
        (Gait::Pronk, 0.0, -0.02, 8.0),
    ] {
        let r = run(&setup(WalkCommand::forward(v), gait, 10.0));
        assert_walked(&r, max_deg, &format!("{} {v} m/s", gait.name()));
        let m = r.summary.steady_mean_base_velocity[0];
        assert!(
            m >= min && m <= v.max(0.0) * 1.05 + 0.02,
            "{}: {m:.4} m/s",
            gait.name()
        );
    }
}

#[test]
fn trot_bound_trot_while_moving() {
    // Gait changes at 4 s and 8 s, each taking over at the next stride boundary: the legs
    // swing as a trot, then as a bound, then as a trot again, and the robot keeps its speed.
    let mut s = setup(WalkCommand::forward(0.8), Gait::Trot, 12.0);
    if let WalkController::Mpc(p) = &mut s.controller {
        p.gait_changes = GaitChange::parse_list("bound:4, trot:8").unwrap();
    }
    let model = RobotModel::argos().unwrap();
    // Ticks in each window at which the swinging legs were the trot's or the bound's pairs.
    let mut seen = [[0u32; 2]; 3];
    let r = walk_observed(&model, &s, ARGOS_URDF, None, 50.0, |_, obs, _, c| {
        let tel = c.telemetry().expect("the MPC reports its internals");
        let sw: [bool; NUM_LEGS] = std::array::from_fn(|i| tel.leg_mode[i] == LegMode::Swing);
        let window = match obs.t {
            t if (1.0..3.5).contains(&t) => Some(0),
            t if (5.0..7.5).contains(&t) => Some(1),
            t if (9.0..11.5).contains(&t) => Some(2),
            _ => None,
        };
        if let Some(w) = window {
            let trot = sw[0] && sw[3] && !sw[1] && !sw[2] || sw[1] && sw[2] && !sw[0] && !sw[3];
            let bound = sw[0] && sw[1] && !sw[2] && !sw[3] || sw[2] && sw[3] && !sw[0] && !sw[1];
            seen[w][0] += u32::from(trot);
            seen[w][1] += u32::from(bound);
        }
        Flow::Continue
    })
    .unwrap();
    assert_walked(&r, 10.0, "trot → bound → trot");
    assert!(seen[0][0] > 1500 && seen[0][1] == 0, "{seen:?}");
    assert!(seen[1][1] > 1500 && seen[1][0] == 0, "{seen:?}");
    assert!(seen[2][0] > 1500 && seen[2][1] == 0, "{seen:?}");
    let m = r.summary.steady_mean_base_velocity[0];
    assert!((m - 0.8).abs() < 0.06, "mean {m:.3} m/s over the changes");
}

#[test]
fn other_robots_trot_at_froude_0_25() {
    // Go1 and A1 from their URDFs, MpcParams::for_robot (Argos's by similarity), at
    // v = √(0.25 g h), h the standing trunk height (docs/robots.md); framework 2 is tested at
    // Froude 0.1.
    for name in ["go1", "a1"] {
        let model = RobotModel::named(name).unwrap();
        let feet = model.foot_positions_body(&model.stance);
        let h = (0..NUM_LEGS)
            .map(|i| model.legs[i].foot_radius - feet[i].z)
            .sum::<f64>()
            / NUM_LEGS as f64;
        let v = (0.25 * argos::kin::GRAVITY * h).sqrt();
        let s = WalkSetup::mpc_for(&model, WalkCommand::forward(v), 8.0).unwrap();
        let r = walk(&model, &s, &model.urdf, None, 50.0, &mut |_| Flow::Continue).unwrap();
        assert_walked(&r, 8.0, &format!("{name} trot at Froude 0.25 ({v:.3} m/s)"));
        let m = r.summary.steady_mean_base_velocity[0];
        assert!((m - v).abs() < 0.05 * v, "{name}: {m:.4} m/s for {v:.4}");
    }
}

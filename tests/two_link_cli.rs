//! `argos two-link`: the swing-up of thesis 3.6 from the command line — open-loop solves
//! (collocation, multiple and single shooting) with their JSON, CSV and MCAP, Tables 3-2/3-3
//! (`--table`, argos beside the thesis; CasADi+IPOPT beside argos is
//! benches/reference/two_link_vs_casadi.py, tested by pytest), the closed-loop NMPC of Setup 4
//! (`--mpc`), and bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The largest violation a solution may show: the interior point relaxes every bound by
/// 1e-8 × max(1, |bound|), as IPOPT does, so |u| ≤ 20 N m may end 2e-7 beyond (the
/// collocation defects themselves are below 1e-8).
const RELAXED_BOUNDS: f64 = 2.5e-7;

fn argos(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_argos"))
        .args(args)
        .output()
        .unwrap()
}

fn json_of(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("argos-two-link-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// CSV rows; an empty field (no control at the last closed-loop state) is NaN.
fn csv_rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| {
                    if x.is_empty() {
                        f64::NAN
                    } else {
                        x.parse().unwrap()
                    }
                })
                .collect()
        })
        .collect()
}

fn mcap_states(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .filter(|m| m.as_ref().unwrap().channel.topic == "/two_link")
        .count()
}

const PI: f64 = std::f64::consts::PI;

#[test]
fn two_link_prints_json_and_writes_csv_and_mcap() {
    let dir = temp_dir("open-loop");
    let (csv, mcap) = (dir.join("t.csv"), dir.join("t.mcap"));
    let v = json_of(&argos(&[
        "two-link",
        "--method",
        "hermite-simpson",
        "--segments",
        "20",
        "--final-time",
        "4",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
    ]));
    assert_eq!(v["status"]["kind"], "optimal", "{v}");
    assert_eq!(v["method"], "hermite-simpson");
    assert!(v["max_constraint_violation"].as_f64().unwrap() < RELAXED_BOUNDS);
    assert!(v["final_state_error"].as_f64().unwrap() < 1e-8);
    assert!(v["iterations"].as_u64().unwrap() > 0);
    assert_eq!(v["variables"], 41 * 6);
    // The CSV: 21 nodes, from hanging (q = 0) to upright (q1 = π), |u| ≤ 20 N m.
    let rows = csv_rows(&csv);
    assert_eq!(rows.len(), 21);
    assert_eq!(&rows[0][..5], &[0.0; 5]);
    let last = rows.last().unwrap();
    assert!((last[0] - 4.0).abs() < 1e-12 && (last[1] - PI).abs() < 1e-9);
    assert!(
        rows.iter()
            .all(|r| r[5].abs() <= 20.0 + 1e-8 && r[6].abs() <= 20.0 + 1e-8)
    );
    // The MCAP holds one state message per node.
    assert_eq!(mcap_states(&mcap), 21);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn single_shooting_on_a_short_horizon_reaches_the_goal() {
    // Setup 1, T = 1 s fixed, N = 20: the controls are the only variables, the states are
    // simulated by RK4 from hanging at rest.
    let dir = temp_dir("single-shooting");
    let csv = dir.join("ss.csv");
    let args = [
        "two-link",
        "--setup",
        "1",
        "--final-time",
        "1",
        "--segments",
        "20",
        "--json",
    ];
    let mut ss_args = args.to_vec();
    ss_args.extend([
        "--method",
        "single-shooting",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let ss = json_of(&argos(&ss_args));
    assert_eq!(ss["status"]["kind"], "optimal", "{ss}");
    assert_eq!(ss["method"], "single-shooting");
    assert_eq!(ss["variables"], 20 * 2);
    assert_eq!(ss["final_time"], 1.0);
    assert!(ss["final_state_error"].as_f64().unwrap() < 1e-8, "{ss}");
    assert!(ss["max_constraint_violation"].as_f64().unwrap() < RELAXED_BOUNDS);
    let rows = csv_rows(&csv);
    assert_eq!(rows.len(), 21);
    let last = rows.last().unwrap();
    let goal = [PI, 0.0, 0.0, 0.0];
    for i in 0..4 {
        assert!((last[1 + i] - goal[i]).abs() < 1e-8, "{last:?}");
    }
    assert!(
        rows.iter()
            .all(|r| r[5].abs() <= 20.0 + 1e-8 && r[6].abs() <= 20.0 + 1e-8)
    );
    // From u = 0 it ends at a local optimum of its own, J = 15.07645 (measured); multiple
    // shooting, the same discretisation with the states as variables, solves too.
    let j_ss = ss["objective"].as_f64().unwrap();
    assert!((j_ss - 15.07645).abs() < 1e-4 * 15.07645, "{j_ss}");
    let mut ms_args = args.to_vec();
    ms_args.extend(["--method", "multiple-shooting"]);
    let ms = json_of(&argos(&ms_args));
    assert_eq!(ms["status"]["kind"], "optimal", "{ms}");
    assert!(ms["final_state_error"].as_f64().unwrap() < 1e-8);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_adaptive_barrier_is_an_option() {
    // Single shooting, setup 1, T = 1 s, N = 40 with IPOPT's adaptive barrier strategy: the
    // same goal and feasibility as the monotone default, at one of the problem's two local
    // optima, IPOPT's J = 17.079074 or the lower J = 14.963832. The monotone default ends at
    // the lower one (223 iterations) since argos keeps the filter after a restoration phase,
    // as IPOPT does (2026-12-22; before, the filter was reset to one entry that rejected
    // nothing, and it ended at IPOPT's after 230); the adaptive one too (260 iterations,
    // since the adaptive probe is refined to 1e-8 only; before, 262 to IPOPT's). This row is
    // known to switch between the two with any change of path (docs/solver-performance.md
    // §11). With N = 20 IPOPT's adaptive run exceeds 3000 iterations.
    let args = [
        "two-link",
        "--method",
        "single-shooting",
        "--setup",
        "1",
        "--final-time",
        "1",
        "--json",
    ];
    let monotone = json_of(&argos(&args));
    let mut adaptive_args = args.to_vec();
    adaptive_args.extend(["--barrier", "adaptive"]);
    let adaptive = json_of(&argos(&adaptive_args));
    assert_eq!(monotone["barrier"], "monotone");
    assert_eq!(adaptive["barrier"], "adaptive");
    assert_eq!(adaptive["status"]["kind"], "optimal", "{adaptive}");
    assert!(
        adaptive["final_state_error"].as_f64().unwrap() < 1e-8,
        "{adaptive}"
    );
    assert!(adaptive["max_constraint_violation"].as_f64().unwrap() < RELAXED_BOUNDS);
    let (ja, jm) = (
        adaptive["objective"].as_f64().unwrap(),
        monotone["objective"].as_f64().unwrap(),
    );
    assert!((jm - 14.963832).abs() < 1e-6 * jm, "monotone J {jm}");
    assert!(
        [jm, 14.963832].iter().any(|j| (ja - j).abs() < 1e-6 * j),
        "adaptive J {ja}, monotone J {jm}"
    );
    println!(
        "iterations: adaptive {}, monotone {}",
        adaptive["iterations"], monotone["iterations"]
    );
}

#[test]
fn a_failed_solve_names_its_status_and_exits_non_zero() {
    // One segment: four final-state equalities on two controls, no feasible point.
    let out = argos(&[
        "two-link",
        "--method",
        "single-shooting",
        "--final-time",
        "1",
        "--segments",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("did not converge: status locally_infeasible"),
        "{err}"
    );
    assert!(err.contains("--final-time"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
#[cfg_attr(debug_assertions, ignore = "seconds in release; run with --release")]
fn table_json_has_every_row_with_finite_numbers() {
    let t = json_of(&argos(&["two-link", "--table", "--json"]));
    let rows = t["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 11);
    let count = |table: &str, method: &str| {
        rows.iter()
            .filter(|r| r["table"] == table && r["problem"]["method"] == method)
            .count()
    };
    for m in ["trapezoidal", "hermite-simpson", "multiple-shooting"] {
        assert_eq!(count("3-2", m), 1, "{m}");
        assert_eq!(count("3-3", m), 2, "{m}");
    }
    assert_eq!(count("3-2", "single-shooting"), 1);
    assert_eq!(count("3-3", "single-shooting"), 1);
    for r in rows {
        let a = &r["argos"];
        assert_eq!(a["success"], true, "{r}");
        assert_eq!(a["status"], "optimal", "{r}");
        for k in [
            "solve_time",
            "objective",
            "max_constraint_violation",
            "final_time",
        ] {
            let v = a[k].as_f64().unwrap_or(f64::NAN);
            assert!(v.is_finite(), "{k} of {r}");
        }
        assert!(a["iterations"].as_u64().unwrap() > 0);
        assert!(
            a["max_constraint_violation"].as_f64().unwrap() < RELAXED_BOUNDS,
            "{r}"
        );
        let t_f = a["final_time"].as_f64().unwrap();
        // Within [1, 6] s as the solver relaxes them (1e-8 × max(1, |bound|)).
        assert!((1.0 - 1e-8..=6.0 + 6e-8).contains(&t_f), "{r}");
        let single = r["problem"]["method"] == "single-shooting";
        assert_eq!(r["thesis"].is_null(), single, "{r}");
        if single {
            assert!(r["label"].as_str().unwrap().contains("short horizon"));
        } else {
            let th = &r["thesis"];
            assert!(th["objective"].as_f64().unwrap() > 0.0);
            assert!(th["iterations"].as_u64().unwrap() > 0);
        }
    }
    // Numbers: Table 3-3's trapezoidal optimum lies at T = 6 s, so free and fixed T give the
    // same J (IPOPT: 29.763069); single shooting's setup 2 at T = 1.5 s is 123.7337 (IPOPT too).
    let objective = |method: &str, setup: u64, label: &str| {
        rows.iter()
            .find(|r| {
                r["problem"]["method"] == method
                    && r["problem"]["setup"] == setup
                    && r["label"].as_str().unwrap().starts_with(label)
            })
            .unwrap()["argos"]["objective"]
            .as_f64()
            .unwrap()
    };
    for label in ["T free", "T = 6 s"] {
        let j = objective("trapezoidal", 2, label);
        assert!((j - 29.763069).abs() < 1e-5, "{label}: {j}");
    }
    let j = objective("single-shooting", 2, "T = 1.5 s");
    assert!((j - 123.7337).abs() < 1e-3, "{j}");
    // The agreement with CasADi+IPOPT (objectives within 0.1 %) is tested by pytest
    // (test_two_link_reference.py) through benches/reference/two_link_vs_casadi.py.
    // The text form has argos's and the thesis's column groups and names the script.
    let out = argos(&["two-link", "--table"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(
        text.contains("benches/reference/two_link_vs_casadi.py --cases table"),
        "{text}"
    );
    assert!(
        text.contains("argos (interior point, exact Hessian)"),
        "{text}"
    );
    assert!(text.contains("thesis"), "{text}");
    assert_eq!(text.matches("(short horizon)").count(), 2, "{text}");
}

#[test]
#[cfg_attr(debug_assertions, ignore = "seconds in release; run with --release")]
fn mpc_rti_reaches_the_goal_and_writes_the_closed_loop() {
    let dir = temp_dir("mpc");
    let (csv, mcap) = (dir.join("mpc.csv"), dir.join("mpc.mcap"));
    let v = json_of(&argos(&[
        "two-link",
        "--mpc",
        "--solver",
        "rti",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
        "--out",
        mcap.to_str().unwrap(),
    ]));
    assert_eq!(v["solver"], "rti");
    assert_eq!(v["horizon"], 20);
    assert_eq!(v["dt"], 0.05);
    assert_eq!(v["steps"], 120);
    assert_eq!(v["not_optimal"], 0, "{v}");
    let goal_time = v["goal_time"].as_f64().expect("the goal is reached");
    assert!(goal_time > 0.5 && goal_time <= 2.0, "{v}");
    assert!(v["final_state_error"].as_f64().unwrap() < 0.05, "{v}");
    assert!(v["max_abs_u"].as_f64().unwrap() <= 20.0 + 1e-8);
    let (median, p99) = (
        v["solve_time_median"].as_f64().unwrap(),
        v["solve_time_p99"].as_f64().unwrap(),
    );
    assert!(median > 0.0 && median <= p99 && p99.is_finite(), "{v}");
    // One QP per real-time iteration (the first step is converged by SQP).
    assert!(v["mean_iterations"].as_f64().unwrap() < 1.5, "{v}");
    // The closed loop: 121 states, 120 controls (none at the last state).
    let rows = csv_rows(&csv);
    assert_eq!(rows.len(), 121);
    assert_eq!(&rows[0][..5], &[0.0; 5]);
    assert!((rows[120][0] - 6.0).abs() < 1e-9);
    assert!(rows[120][5].is_nan() && rows[120][6].is_nan());
    assert!(
        rows[..120]
            .iter()
            .all(|r| r[5].is_finite() && r[5].abs() <= 20.0 + 1e-8)
    );
    // From the goal time on, every state stays within the tolerance.
    let k = (goal_time / 0.05).round() as usize;
    let goal = [PI, 0.0, 0.0, 0.0];
    for r in &rows[k..] {
        for i in 0..4 {
            assert!((r[1 + i] - goal[i]).abs() < 0.05, "t = {}: {r:?}", r[0]);
        }
    }
    assert_eq!(mcap_states(&mcap), 121);
    // The text form.
    let out = argos(&["two-link", "--mpc", "--solver", "rti", "--duration", "2"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(
        text.contains("40 steps over 2 s") && text.contains("reached at"),
        "{text}"
    );
    assert!(text.contains("0 steps not optimal"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let check = |args: &[&str], message: &str| {
        let out = argos(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    };
    check(&["two-link", "--segments", "0"], "at least one segment");
    check(
        &["two-link", "--method", "single-shooting", "--segments", "0"],
        "at least one segment",
    );
    check(
        &["two-link", "--final-time", "0"],
        "must be positive and finite",
    );
    check(
        &["two-link", "--final-time", "-1"],
        "must be positive and finite",
    );
    check(
        &["two-link", "--final-time", "nan"],
        "must be positive and finite",
    );
    check(
        &["two-link", "--free-time", "--final-time", "2"],
        "cannot be used with",
    );
    check(
        &["two-link", "--fixed-time", "--free-time"],
        "cannot be used with",
    );
    check(&["two-link", "--method", "rk4"], "invalid value 'rk4'");
    check(&["two-link", "--setup", "3"], "3 is not in 1..=2");
    check(&["two-link", "--barrier", "fast"], "invalid value 'fast'");
    check(
        &["two-link", "--mpc", "--barrier", "adaptive"],
        "cannot be used with",
    );
    check(
        &["two-link", "--table", "--method", "trapezoidal"],
        "cannot be used with",
    );
    check(&["two-link", "--table", "--mpc"], "cannot be used with");
    check(&["two-link", "--solver", "sqp"], "--mpc");
    check(
        &["two-link", "--mpc", "--solver", "newton"],
        "invalid value 'newton'",
    );
    check(
        &["two-link", "--mpc", "--duration", "-1"],
        "must be positive and finite",
    );
    check(
        &["two-link", "--mpc", "--segments", "10"],
        "cannot be used with",
    );
}

#[test]
fn the_setups_final_time_is_the_one_rule() {
    // argos_to::two_link::Setup::final_time, the rule Python's argos.nlp.two_link follows too:
    // by default setup 1's final time is free (Table 3-2), setup 2's fixed at 6 s (Table 3-3);
    // --free-time frees it, --fixed-time fixes setup 2's at 6 s, --final-time T fixes it at T.
    let setting = |args: &[&str]| {
        let mut all = vec!["two-link", "--segments", "10", "--json"];
        all.extend_from_slice(args);
        let v = json_of(&argos(&all));
        assert_eq!(v["status"]["kind"], "optimal", "{args:?}: {v}");
        (
            v["final_time_setting"].clone(),
            v["final_time"].as_f64().unwrap(),
        )
    };
    let free = serde_json::json!({"Free": {"min": 1.0, "max": 6.0, "guess": 4.0}});
    let fixed = |t: f64| serde_json::json!({ "Fixed": t });
    let (s, t) = setting(&[]);
    assert_eq!(s, free);
    assert!((1.0 - 1e-7..=6.0 + 1e-7).contains(&t), "{t}");
    assert_eq!(setting(&["--free-time"]).0, free);
    assert_eq!(setting(&["--final-time", "4"]), (fixed(4.0), 4.0));
    assert_eq!(setting(&["--setup", "2"]), (fixed(6.0), 6.0));
    assert_eq!(
        setting(&["--setup", "2", "--fixed-time"]),
        (fixed(6.0), 6.0)
    );
    assert_eq!(setting(&["--setup", "2", "--free-time"]).0, free);
    // Setup 1 has no fixed final time of its own: exit 2, one line, SetupError's message (the
    // one Python's InvalidInputError carries).
    let out = argos(&["two-link", "--fixed-time"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err,
        format!("error: {}\n", argos::two_link::SetupError::Setup1Fixed)
    );
    assert!(
        err.contains("setup 1 (Table 3-2) has a free final time only"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}

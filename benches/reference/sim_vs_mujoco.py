"""argos's simulator against MuJoCo on the same URDF: standing joint torques, the trunk height
after a 5 cm drop, and steps per second, for every robot argos knows (``argos.known_robots()``).

Run after `bash scripts/test.sh` (which installs argos into .venv), with MuJoCo from PyPI:

    .venv/bin/pip install mujoco
    .venv/bin/python benches/reference/sim_vs_mujoco.py                  # all robots, ~35 s
    .venv/bin/python benches/reference/sim_vs_mujoco.py --robots go1 hyq --steps 5000 --verbose

The MuJoCo model is built here from the robot's URDF (``assets/argos.urdf``,
``assets/robots/NAME/NAME.urdf``), independently of argos's URDF code:

- ``<visual>`` and all ``<collision>`` elements are removed (the collision meshes are not
  vendored, and only the feet touch the ground here); URDF ``<dynamics>`` (joint damping,
  friction) is dropped, as argos does not model it. Every link attached by a fixed joint is
  folded into its parent (mass, centre of mass, inertia about the new centre), as argos folds
  them: MuJoCo checks each URDF link's inertia before its own ``fusestatic`` merge, and the
  URDFs carry massless placeholder links (cameras, IMU frames, Go1's ``base``) whose inertias
  are not positive definite. ``inertiafromgeom`` is off. The masses then equal argos's.
- ``mujoco.MjSpec.from_string``; a free joint on the root link
  (``spec.worldbody.first_body().add_freejoint()``); a ground plane at z = 0; on each calf
  (``leg.link_names[2]``) a sphere at argos's foot point ``leg.foot_offset`` with argos's
  ``leg.foot_radius`` (Solo12's feet are points in argos: MuJoCo gets 1 mm and its heights are
  reported less 1 mm -- on level ground a sphere raises the robot by exactly its radius). The
  start poses are found with MuJoCo's own kinematics; they match argos's to 0.1 mm.
- contacts: only the four explicit foot-floor pairs (contype = conaffinity = 0 everywhere),
  condim 3, elliptic cone, friction 0.9 (argos: mu_s 0.9, mu_k 0.88). argos's foot is a
  spring-damper, k = 1e4 N/m and b = 500 N s/m (``SimConfig()``). MuJoCo's soft constraint is
  made into the same spring: with a constant impedance d (solimp = (d, d, ...)) and a direct
  solref (-S0, -S1), MuJoCo's normal force is f = -(S0 r + S1 v) / ((1 - d) A) + O(d), for
  penetration r, normal speed v and A the row's diagonal approximation (efc_diagA, the foot's
  inverse mass, read from MuJoCo at the stance), so solref = (-(1 - d) k A, -(1 - d) b A)
  with d = 0.01 (``--imp``). Measured on Argos: f / r = 1.000e4 N/m per foot, standing.
  Friction rows: impratio 1e5 (their regulariser R / impratio, as stiff as MuJoCo's defaults
  or stiffer, so the feet stick) and solreffriction with damping 100 1/s (MuJoCo's default
  2 / 0.02 s; the normal rows' S1 / d, ~1e4 1/s, makes stiff friction chatter).
- time step: 1 ms, argos's control period, in both. A penalty damper is explicit on the foot's
  own mass in both simulators: argos takes ``SimConfig::for_robot``'s substeps (b h / lightest
  calf mass <= 1: Argos, ANYmal C, HyQ 1; A1, Go1, Go2 3; Solo12 14; not in Python, the rule
  is reproduced here, ``--argos-substeps default`` runs ``SimConfig()``'s 1 instead), MuJoCo
  the same rule on its A (b h A <= 1: Argos, ANYmal C, HyQ 1; A1, Go1, Go2 2; Solo12 7
  MuJoCo steps per 1 ms, ``timestep = 1 ms / n``). They matter for Solo12: with one step,
  argos's stand turns asymmetric (torques up to 2.8x the statics' largest, 6 mm higher after
  the drop: the chatter docs/robots.md describes) and MuJoCo's
  stand ends 1.6 mm high with hip torques 10x off; Go1 and Go2 land the same at one MuJoCo
  step.
- the joint PD, the same in both simulators: ``argos.JointPdStand`` in argos (implicit
  motor-driver PD), MuJoCo position actuators (``gainprm = kp``, ``biasprm = (0, -kp, -kd)``,
  force range the URDF effort), integrator ``implicitfast`` (the damping implicit). The gains
  (``--gains soft``, default) are JointPdStand's defaults x 3e-3 (kp) and x 6e-3 (kd): Argos
  3000 N m/rad and 60 N m s/rad, the other robots by JointPdStand's similarity scaling.
  JointPdStand's own gains (Table 2-6, 1e6 and 1e4 for Argos, ``--gains argos``) stand alike
  in both, but in MuJoCo the drop saturates the motors (a 1e-4 rad linear band at 1e6 N m/rad):
  Argos, Go1 and Go2 pitch over (only the feet collide, so they end below the floor) and HyQ
  ends 28 cm low, while argos lands them all; MuJoCo's stiffness term is explicit.
- argos has its hard stops and body contacts on (defaults); neither acts in these runs.

Measurements, per robot:

1. Standing: both start at rest in ``model.stance``, lowest foot just touching, and hold it by
   the joint PD for 3 s; the mean joint torques of the last 0.5 s (argos: observation ``tau``;
   MuJoCo: ``actuator_force``; per leg with ``--verbose``) are compared joint by joint, and with
   argos's statics (``model.statics(stance)``: level trunk, four feet, no tangential force) as
   a third column. With four feet the tangential foot forces (and the diagonal split of the
   vertical ones) are statically indeterminate: they come from the compliance, the friction
   model and the settling (the soft PD lets the legs sag and friction holds the feet: up to
   38 N sideways on HyQ), so only the vertical-load part must agree. It is separated per leg: the foot
   force F = J^-T (G - tau) from the mean torques and angles (``leg.jacobian``,
   ``leg.gravity_torques``, level trunk), and tau_v = G - J^T (0, 0, F_z), the torques of the
   vertical load alone. ``|dtau|`` is the largest joint difference of the full torques,
   ``|dtau_v|`` of the vertical part, both also as a share of the largest standing torque.
2. Drop: released at rest in the stance, lowest foot 5 cm above the ground, the same PD hold,
   2 s; the trunk-origin height at the end.
3. Speed: ``--steps`` control periods of each simulator standing, same robot, same process,
   best of 3: argos's ``Sim.run(JointPdStand)`` (loop in Rust) against ``mujoco.rollout``
   (loop in C), each with the substeps above; ``py ratio``: one Python call per period (argos
   ``Sim.step``, which builds its observation dict, against ``mj_step``). ratio = argos /
   MuJoCo steps/s (> 1: argos faster). Both single-threaded; the timings move by up to 2x when
   other work shares the machine.

Checks (exit 0 when all hold; a robot MuJoCo cannot compile is a row with its reason and fails
the run): on every robot |h_argos - h_mujoco| <= ``--drop-tol`` (3 mm; measured up to 1.2 mm,
the contact transients and friction laws differ) and |dtau_v| <= ``--tau-tol`` (3 % of the
largest standing torque; measured up to 1.7 %, HyQ). The full torques are reported, not checked.
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

import argos

ROOT = pathlib.Path(__file__).resolve().parents[2]
DT = 1e-3  # argos's control period [s]
STAND_S = 3.0
AVERAGE_S = 0.5
DROP_CLEARANCE = 0.05
DROP_S = 2.0
CONTACT_K = 1e4  # argos SimConfig() contact stiffness [N/m]
CONTACT_B = 5e2  # and damping [N s/m]
FRICTION = 0.9
IMPRATIO = 1e5  # friction rows' regulariser R / impratio: stiff friction (module docstring)
FRICTION_B = 100.0  # friction rows' reference damping [1/s], MuJoCo's default 2 / 0.02 s
MIN_FOOT_RADIUS = 1e-3
GAIN_SCALE = {"soft": (3e-3, 6e-3), "argos": (1.0, 1.0)}  # (kp, kd) factors on JointPdStand's


def pd_gains(model: argos.RobotModel, gains: str) -> tuple[np.ndarray, np.ndarray]:
    """(kp, kd) per joint (12,): JointPdStand(model)'s defaults times GAIN_SCALE[gains]."""
    c = argos.JointPdStand(model=model)
    fp, fd = GAIN_SCALE[gains]
    return np.tile(c.kp, 4) * fp, np.tile(c.kd, 4) * fd  # MuJoCo's sphere for a point foot [m]


def urdf_path(name: str) -> pathlib.Path:
    if name == "argos":
        return ROOT / "assets" / "argos.urdf"
    return ROOT / "assets" / "robots" / name / f"{name}.urdf"


# ---------------------------------------------------------------- URDF preparation


def _floats(text: str | None, default: str = "0 0 0") -> np.ndarray:
    return np.array([float(v) for v in (text or default).split()])


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    r, p, y = rpy
    cx, sx, cy, sy, cz, sz = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _matrix_rpy(r: np.ndarray) -> np.ndarray:
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    if abs(r[2, 0]) < 1 - 1e-12:
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: put it all in yaw
        roll = 0.0
        yaw = math.atan2(-r[0, 1], r[1, 1])
    return np.array([roll, pitch, yaw])


def _origin(elem: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    o = elem.find("origin")
    if o is None:
        return np.zeros(3), np.eye(3)
    return _floats(o.get("xyz")), _rpy_matrix(_floats(o.get("rpy")))


def _set_origin(elem: ET.Element, p: np.ndarray, r: np.ndarray) -> None:
    o = elem.find("origin")
    if o is None:
        o = ET.SubElement(elem, "origin")
    o.set("xyz", " ".join(f"{v:.17g}" for v in p))
    o.set("rpy", " ".join(f"{v:.17g}" for v in _matrix_rpy(r)))


def _inertial(link: ET.Element) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, centre of mass, inertia about it) in the link frame."""
    i = link.find("inertial")
    if i is None or i.find("mass") is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    m = float(i.find("mass").get("value"))
    c, r = _origin(i)
    t = i.find("inertia")
    g = (lambda k: float(t.get(k, 0.0))) if t is not None else (lambda k: 0.0)
    inertia = np.array(
        [[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")], [g("ixz"), g("iyz"), g("izz")]]
    )
    return m, c, r @ inertia @ r.T


def _set_inertial(link: ET.Element, m: float, c: np.ndarray, inertia: np.ndarray) -> None:
    old = link.find("inertial")
    if old is not None:
        link.remove(old)
    if m <= 0.0:
        return
    i = ET.SubElement(link, "inertial")
    ET.SubElement(i, "origin", xyz=" ".join(f"{v:.17g}" for v in c), rpy="0 0 0")
    ET.SubElement(i, "mass", value=f"{m:.17g}")
    names = {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1), "iyz": (1, 2), "izz": (2, 2)}
    ET.SubElement(i, "inertia", {k: f"{inertia[a, b]:.17g}" for k, (a, b) in names.items()})


def prepare_urdf(text: str) -> str:
    """The URDF for MuJoCo: no visual or collision elements, no <dynamics>, every link attached
    by a fixed joint folded into its parent (mass, centre of mass and inertia combined; the
    grandchildren's joint origins re-expressed in the parent's frame)."""
    robot = ET.fromstring(text)
    links = {l.get("name"): l for l in robot.findall("link")}
    for link in links.values():
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    for j in robot.findall("joint"):
        for dyn in j.findall("dynamics"):
            j.remove(dyn)
    while True:
        fixed = [j for j in robot.findall("joint") if j.get("type") == "fixed"]
        if not fixed:
            break
        # fold a fixed joint whose child has no fixed children left (leaves first)
        parents_of_fixed = {j.find("parent").get("link") for j in fixed}
        j = next((j for j in fixed if j.find("child").get("link") not in parents_of_fixed), fixed[0])
        parent, child = links[j.find("parent").get("link")], links[j.find("child").get("link")]
        p, r = _origin(j)
        m1, c1, i1 = _inertial(parent)
        m2, c2, i2 = _inertial(child)
        c2, i2 = p + r @ c2, r @ i2 @ r.T
        m = m1 + m2
        if m > 0:
            c = (m1 * c1 + m2 * c2) / m
            inertia = np.zeros((3, 3))
            for mk, ck, ik in ((m1, c1, i1), (m2, c2, i2)):
                dv = ck - c
                inertia += ik + mk * (dv @ dv * np.eye(3) - np.outer(dv, dv))
            _set_inertial(parent, m, c, inertia)
        for g in robot.findall("joint"):
            if g.find("parent").get("link") == child.get("name"):
                pg, rg = _origin(g)
                _set_origin(g, p + r @ pg, r @ rg)
                g.find("parent").set("link", parent.get("name"))
        robot.remove(j)
        robot.remove(child)
        del links[child.get("name")]
    return ET.tostring(robot, encoding="unicode")


# ---------------------------------------------------------------- the MuJoCo model


@dataclass
class MjRobot:
    model: object  # mujoco.MjModel
    qadr: np.ndarray  # qpos address of argos's 12 joints (FL FR RL RR x abad hip knee)
    dadr: np.ndarray  # qvel address
    foot_geoms: list[int]
    foot_radius: np.ndarray  # MuJoCo's sphere radii [m]
    radius_excess: float  # MuJoCo radius - argos radius (height offset on level ground) [m]
    kp: np.ndarray
    kd: np.ndarray
    contact_A: np.ndarray  # diagApprox of each foot's normal row [1/kg]
    substeps: int  # MuJoCo steps per 1 ms control period


def build_mujoco(model: argos.RobotModel, urdf_text: str, imp: float = 0.01, gains: str = "soft") -> MjRobot:
    """Compiles the robot for MuJoCo (module docstring). Raises whatever MuJoCo raises."""
    import mujoco

    spec = mujoco.MjSpec.from_string(prepare_urdf(urdf_text))
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = DT
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = IMPRATIO
    spec.option.gravity = [0.0, 0.0, -argos.GRAVITY]
    trunk = spec.worldbody.first_body()
    trunk.add_freejoint()
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[50, 50, 0.1], contype=0, conaffinity=0
    )
    kp, kd = pd_gains(model, gains)
    radii = []
    for leg in model.legs:
        r = max(leg.foot_radius, MIN_FOOT_RADIUS)
        radii.append(r)
        calf = spec.body(leg.link_names[2])
        if calf is None:
            raise RuntimeError(f"no MuJoCo body {leg.link_names[2]!r} (the {leg.name} calf)")
        calf.add_geom(
            name=f"{leg.name}_foot", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[r, 0, 0],
            pos=list(leg.foot_offset), contype=0, conaffinity=0,
        )
        for k, jname in enumerate(leg.joint_names):
            a = spec.add_actuator(name=f"{leg.name}_{argos.JOINTS[k]}", target=jname)
            a.trntype = mujoco.mjtTrn.mjTRN_JOINT
            a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            i = 3 * leg.index + k
            gain = np.zeros(10); gain[0] = kp[i]
            bias = np.zeros(10); bias[1], bias[2] = -kp[i], -kd[i]
            a.gainprm, a.biasprm = gain, bias
            a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            a.forcerange = [-leg.efforts[k], leg.efforts[k]]
        spec.add_pair(
            name=f"{leg.name}_floor", geomname1=f"{leg.name}_foot", geomname2="floor", condim=3,
            friction=[FRICTION, FRICTION, 0.005, 1e-4, 1e-4], solimp=[imp, imp, 0.001, 0.5, 2],
            solref=[-1.0, -1.0],  # placeholder, set below once diagApprox is known
            solreffriction=[-1.0, -FRICTION_B * imp],  # direct: B = -solreffriction[1] / d
        )
    for g in spec.geoms:
        if g.name not in ("floor",) and not g.name.endswith("_foot"):
            g.contype, g.conaffinity = 0, 0
    for j in spec.joints:  # no joint damping, friction or armature (argos has none)
        for attr in ("damping", "frictionloss", "armature"):
            setattr(j, attr, np.zeros_like(np.asarray(getattr(j, attr), dtype=float)))
    m = spec.compile()
    names = [jn for leg in model.legs for jn in leg.joint_names]
    qadr = np.array([m.joint(n).qposadr[0] for n in names])
    dadr = np.array([m.joint(n).dofadr[0] for n in names])
    feet = [m.geom(f"{leg.name}_foot").id for leg in model.legs]
    rob = MjRobot(m, qadr, dadr, feet, np.array(radii),
                  float(max(radii) - max(l.foot_radius for l in model.legs)), kp, kd, np.zeros(4), 1)
    # the foot rows' diagApprox at the stance (1 mm into the ground), then solref from it
    d = mujoco.MjData(m)
    place(rob, d, model.stance, -1e-3)
    mujoco.mj_forward(m, d)
    for c in range(d.ncon):
        con = d.contact[c]
        leg = next(i for i, g in enumerate(feet) if g in (con.geom1, con.geom2))
        diag = d.efc_diagA if hasattr(d, "efc_diagA") else d.efc_diagApprox  # renamed in 4.x
        rob.contact_A[leg] = diag[con.efc_address]
    if np.any(rob.contact_A <= 0):
        raise RuntimeError("a foot did not touch the ground at the stance")
    for i in range(4):
        m.pair_solref[i] = [-(1 - imp) * CONTACT_K * rob.contact_A[i], -(1 - imp) * CONTACT_B * rob.contact_A[i]]
    # the contact damping acts explicitly on the foot's own inverse mass A: b h A <= 1, as
    # SimConfig::for_robot keeps argos's b h / m_calf <= 1
    rob.substeps = max(1, math.ceil(DT * CONTACT_B * float(rob.contact_A.max()) - 1e-9))
    m.opt.timestep = DT / rob.substeps
    return rob


def place(rob: MjRobot, d, q12: np.ndarray, clearance: float) -> None:
    """At rest at joint angles q12, trunk level above the origin, lowest foot sphere
    ``clearance`` above z = 0 (found with MuJoCo's own kinematics)."""
    import mujoco

    m = rob.model
    mujoco.mj_resetData(m, d)
    d.qpos[0:7] = [0, 0, 0, 1, 0, 0, 0]
    d.qpos[rob.qadr] = q12
    mujoco.mj_kinematics(m, d)
    bottom = min(d.geom_xpos[g][2] - rob.foot_radius[i] for i, g in enumerate(rob.foot_geoms))
    d.qpos[2] = clearance - bottom
    d.ctrl[:] = q12
    mujoco.mj_forward(m, d)


def mujoco_hold(rob: MjRobot, q12: np.ndarray, clearance: float, seconds: float, average: float):
    """Holds q12 from rest; returns (mean actuator torques (12,) and joint angles (12,) of the
    last ``average`` s, final trunk height, initial trunk height)."""
    import mujoco

    m = rob.model
    d = mujoco.MjData(m)
    place(rob, d, q12, clearance)
    h0 = float(d.qpos[2])
    n, n_avg = int(round(seconds / DT)), int(round(average / DT))
    acc, acc_q = np.zeros(12), np.zeros(12)
    for k in range(n):
        mujoco.mj_step(m, d, rob.substeps)
        if k >= n - n_avg:
            acc += d.actuator_force
            acc_q += d.qpos[rob.qadr]
    if not np.all(np.isfinite(d.qpos)):
        raise RuntimeError("MuJoCo diverged")
    return acc / n_avg, acc_q / n_avg, float(d.qpos[2]), h0


# ---------------------------------------------------------------- argos


def argos_config(model: argos.RobotModel, urdf_text: str, substeps: str) -> argos.SimConfig:
    """``SimConfig()``, with ``substeps == "robot"`` SimConfig::for_robot's substeps:
    ceil(control period x contact damping / lightest calf mass), the calf with its fixed
    children folded in (from the URDF, as argos folds them)."""
    cfg = argos.SimConfig()
    if substeps == "robot":
        links = {l.get("name"): l for l in ET.fromstring(prepare_urdf(urdf_text)).findall("link")}
        calf = min(_inertial(links[leg.link_names[2]])[0] for leg in model.legs)
        cfg.substeps = max(1, math.ceil(cfg.control_period * cfg.contact_damping / calf - 1e-9))
    return cfg


def argos_hold(model: argos.RobotModel, cfg: argos.SimConfig, q12: np.ndarray, clearance: float,
               seconds: float, average: float, gains: str = "soft"):
    """As ``mujoco_hold`` in argos: JointPdStand through Sim.step."""
    sim = argos.Sim(model=model, config=cfg)
    sim.reset_standing(q12, clearance)
    kp, kd = pd_gains(model, gains)
    ctrl = argos.JointPdStand(q_des=q12, kp=kp[:3], kd=kd[:3], model=model)
    obs = sim.observe()
    h0 = float(obs["base_position"][2])
    ctrl.reset(obs)
    n, n_avg = int(round(seconds / DT)), int(round(average / DT))
    acc, acc_q = np.zeros(12), np.zeros(12)
    for k in range(n):
        obs = sim.step(**ctrl.update(obs["t"], obs))
        if k >= n - n_avg:
            acc += obs["tau"]
            acc_q += obs["q"]
    return acc / n_avg, acc_q / n_avg, float(obs["base_position"][2]), h0


def statics_torques(model: argos.RobotModel, q12: np.ndarray) -> np.ndarray:
    legs = model.statics(q12)["legs"]
    return np.array([legs[leg.name]["torques_Nm"][j] for leg in model.legs for j in argos.JOINTS])


def vertical_part(model: argos.RobotModel, q12: np.ndarray, tau: np.ndarray):
    """Per leg the foot force F = J^-T (G - tau) (trunk level) and the torques of its vertical
    component alone, tau_v = G - J^T (0, 0, F_z). Returns (tau_v (12,), F (4, 3))."""
    tau_v, forces = np.zeros(12), np.zeros((4, 3))
    for leg in model.legs:
        s = slice(3 * leg.index, 3 * leg.index + 3)
        j, g = leg.jacobian(q12[s]), leg.gravity_torques(q12[s])
        f = np.linalg.solve(j.T, g - tau[s])
        forces[leg.index] = f
        tau_v[s] = g - j.T @ np.array([0.0, 0.0, f[2]])
    return tau_v, forces


# ---------------------------------------------------------------- speed


def _best(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def time_argos(model, cfg, steps: int, gains: str = "soft", repeats: int = 3) -> tuple[float, float]:
    """(steps/s of Sim.run(JointPdStand), steps/s of a Python loop of Sim.step)."""
    sim = argos.Sim(model=model, config=cfg)
    kp, kd = pd_gains(model, gains)
    ctrl = argos.JointPdStand(kp=kp[:3], kd=kd[:3], model=model)

    def native():
        sim.reset_standing(model.stance)
        sim.run(ctrl, steps * DT)

    q = np.asarray(model.stance)

    def python():
        sim.reset_standing(model.stance)
        for _ in range(steps):
            sim.step(q, None, kp, kd)

    return steps / _best(native, repeats), steps / _best(python, repeats)


def time_mujoco(rob: MjRobot, q12, steps: int, repeats: int = 3) -> tuple[float, float]:
    """(control periods/s of mujoco.rollout, the same with a Python loop of mj_step), each
    period ``rob.substeps`` MuJoCo steps."""
    import mujoco
    from mujoco import rollout

    m = rob.model
    d = mujoco.MjData(m)
    place(rob, d, q12, 0.0)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state0, spec)
    control = np.tile(np.asarray(q12), (1, steps * rob.substeps, 1))
    out = np.empty((1, steps * rob.substeps, state0.size))

    def native():
        rollout.rollout(m, d, state0[None], control, state=out)

    def python():
        mujoco.mj_setState(m, d, state0, spec)
        for _ in range(steps):
            mujoco.mj_step(m, d, rob.substeps)

    return steps / _best(native, repeats), steps / _best(python, repeats)


# ---------------------------------------------------------------- one robot


def compare_robot(name: str, steps: int, substeps: str = "default", imp: float = 0.01,
                  gains: str = "soft") -> dict:
    """Every measurement for one robot, as a dict (``error`` set if MuJoCo could not build it)."""
    model = argos.RobotModel.named(name)
    urdf_text = urdf_path(name).read_text()
    cfg = argos_config(model, urdf_text, substeps)
    row: dict = {"robot": name, "substeps": cfg.substeps, "mj_substeps": 0, "mass": model.total_mass}
    try:
        rob = build_mujoco(model, urdf_text, imp, gains)
    except Exception as e:  # noqa: BLE001 -- reported in the table
        row["error"] = f"MuJoCo: {type(e).__name__}: {str(e).splitlines()[0]}"
        return row
    q = np.asarray(model.stance)
    row["mj_mass"] = float(sum(rob.model.body_mass))
    row["mj_substeps"] = rob.substeps
    tau_a, q_a, _, h0_a = argos_hold(model, cfg, q, 0.0, STAND_S, AVERAGE_S, gains)
    tau_m, q_m, _, h0_m = mujoco_hold(rob, q, 0.0, STAND_S, AVERAGE_S)
    # the vertical part at each simulator's own mean posture (the PD deflects by tau / kp);
    # the statics at the commanded one (it needs the feet level to 1 mm)
    tau_sa = tau_sm = statics_torques(model, q)
    tv_a, f_a = vertical_part(model, q_a, tau_a)
    tv_m, f_m = vertical_part(model, q_m, tau_m)
    scale = float(np.max(np.abs(np.concatenate([tau_a, tau_m, tau_sa]))))
    row.update(
        tau_argos=tau_a, tau_mujoco=tau_m, tau_statics=tau_sa, f_argos=f_a, f_mujoco=f_m,
        q_argos=q_a, q_mujoco=q_m, tau_scale=scale,
        dtau=float(np.max(np.abs(tau_a - tau_m))),
        dtau_v=float(np.max(np.abs(tv_a - tv_m))),
        dtau_as=float(np.max(np.abs(tau_a - tau_sa))),
        dtau_ms=float(np.max(np.abs(tau_m - tau_sm))),
        dtau_as_v=float(np.max(np.abs(tv_a - tau_sa))),  # the statics has no tangential force
        dtau_ms_v=float(np.max(np.abs(tv_m - tau_sm))),
        dq=float(np.max(np.abs(q_a - q_m))),
        h0_argos=h0_a, h0_mujoco=h0_m - rob.radius_excess,
    )
    _, _, h_a, _ = argos_hold(model, cfg, q, DROP_CLEARANCE, DROP_S, DT, gains)
    _, _, h_m, _ = mujoco_hold(rob, q, DROP_CLEARANCE, DROP_S, DT)
    row.update(drop_argos=h_a, drop_mujoco=h_m - rob.radius_excess)
    row["argos_sps"], row["argos_py_sps"] = time_argos(model, cfg, steps, gains)
    row["mj_sps"], row["mj_py_sps"] = time_mujoco(rob, q, steps)
    return row


def print_table(rows: list[dict], drop_tol: float, tau_tol: float) -> bool:
    head = (f"{'robot':9} {'sub':>5} {'tau max':>7} {'|dtau|':>13} {'|dtau_v|':>13} "
             f"{'argos-stat':>11} {'mj-stat':>11} {'drop h argos':>12} {'mujoco':>7} {'dh mm':>6} "
            f"{'argos st/s':>10} {'mj st/s':>8} {'ratio':>5} {'py ratio':>8}  ok")
    print(head)
    print("-" * len(head))
    ok_all = True
    for r in rows:
        if "error" in r:
            ok_all = False
            print(f"{r['robot']:9} {r['substeps']:>5}  FAILED  {r['error']}")
            continue
        s = r["tau_scale"]
        dh = r["drop_argos"] - r["drop_mujoco"]
        ok = abs(dh) <= drop_tol and r["dtau_v"] <= tau_tol * s
        ok_all &= ok
        print(
            f"{r['robot']:9} {str(r['substeps']) + '/' + str(r['mj_substeps']):>5} {s:7.2f} {r['dtau']:6.2f} ({r['dtau'] / s:4.0%}) "
            f"{r['dtau_v']:6.2f} ({r['dtau_v'] / s:4.1%}) "
            f"{r['dtau_as']:5.2f}/{r['dtau_as_v']:5.2f} {r['dtau_ms']:5.2f}/{r['dtau_ms_v']:5.2f} "
            f"{r['drop_argos']:12.4f} {r['drop_mujoco']:7.4f} {1e3 * dh:6.2f} "
            f"{r['argos_sps']:10.0f} {r['mj_sps']:8.0f} {r['argos_sps'] / r['mj_sps']:5.2f} "
            f"{r['argos_py_sps'] / r['mj_py_sps']:8.2f}  {'yes' if ok else 'NO'}"
        )
    return ok_all


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", nargs="+", default=None, help="robot names (default: all known)")
    ap.add_argument("--steps", type=int, default=2000, help="steps timed per simulator (best of 3)")
    ap.add_argument("--argos-substeps", choices=("default", "robot"), default="robot",
                    help="argos physics substeps: SimConfig::for_robot's rule (default) or SimConfig()'s 1")
    ap.add_argument("--gains", choices=tuple(GAIN_SCALE), default="soft",
                    help="joint PD of both simulators: JointPdStand's gains x (3e-3, 6e-3), or x 1")
    ap.add_argument("--imp", type=float, default=0.01, help="MuJoCo contact impedance d")
    ap.add_argument("--drop-tol", type=float, default=3e-3, help="drop-height tolerance [m]")
    ap.add_argument("--tau-tol", type=float, default=0.03,
                    help="vertical-load torque tolerance, fraction of the largest torque")
    ap.add_argument("--verbose", action="store_true", help="print the torques and foot forces")
    args = ap.parse_args(argv)
    import mujoco

    names = args.robots or argos.known_robots()
    print(f"argos {argos.__version__}, MuJoCo {mujoco.__version__}; 1 ms steps; stand {STAND_S} s "
          f"(mean of the last {AVERAGE_S} s), drop {DROP_CLEARANCE * 100:.0f} cm for {DROP_S} s; "
          f"{args.steps} steps timed; MuJoCo contact d = {args.imp}, k = {CONTACT_K:g} N/m, "
          f"b = {CONTACT_B:g} N s/m per foot")
    rows = []
    for n in names:
        rows.append(compare_robot(n, args.steps, args.argos_substeps, args.imp, args.gains))
        r = rows[-1]
        if args.verbose and "error" not in r:
            np.set_printoptions(precision=3, suppress=True, linewidth=150)
            print(f"{n}: mass argos {r['mass']:.3f} MuJoCo {r['mj_mass']:.3f} kg; start height argos "
                  f"{r['h0_argos']:.4f} MuJoCo {r['h0_mujoco']:.4f} m")
            print("  tau argos  ", r["tau_argos"].reshape(4, 3).tolist())
            print("  tau MuJoCo ", r["tau_mujoco"].reshape(4, 3).tolist())
            print("  tau statics", r["tau_statics"].reshape(4, 3).tolist())
            print("  F argos    ", r["f_argos"].tolist())
            print("  F MuJoCo   ", r["f_mujoco"].tolist())
    print()
    ok = print_table(rows, args.drop_tol, args.tau_tol)
    print()
    print(f"columns: sub = physics steps per 1 ms, argos/MuJoCo; tau max = largest standing torque [N m]; |dtau| = max "
          f"|argos - MuJoCo| over the 12 joints [N m] (share of tau max); |dtau_v| the same for the "
          f"vertical-load part; argos-stat, mj-stat = max |sim - statics| [N m], full/vertical part; drop h = trunk "
          f"height 2 s after a 5 cm drop [m]; st/s = steps per second (Rust / C loops), ratio = "
          f"argos / MuJoCo, py ratio the same with one Python call per step")
    print(f"verdict: {'PASS' if ok else 'FAIL'} (drop |dh| <= {args.drop_tol * 1e3:g} mm, "
          f"|dtau_v| <= {args.tau_tol:.0%} of tau max, every robot compiled)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

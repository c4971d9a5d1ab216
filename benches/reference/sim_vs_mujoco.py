"""Real-time factor of the argos simulator vs MuJoCo on the same robot and machine.

MuJoCo gets an MJCF generated here from assets/argos.urdf (same masses, inertias, joint axes,
knee offset and foot spheres; a free joint on the trunk; a ground plane; soft contacts with
MuJoCo's defaults), 1 ms steps, the `implicitfast` integrator and position actuators holding the
thesis stance. argos runs its default configuration (compliant contact, stick-slip friction,
implicit motor-driver PD) through its Python binding. Both stand for the same simulated time.

    .venv/bin/pip install mujoco
    .venv/bin/python benches/reference/sim_vs_mujoco.py

The Rust-side figure without Python overhead is `cargo bench -p argos-sim --bench sim_step`.
"""

from __future__ import annotations

import pathlib
import time
import xml.etree.ElementTree as ET

import numpy as np

import argos

ROOT = pathlib.Path(__file__).resolve().parents[2]
SECONDS = 5.0
DT = 1e-3


def mjcf_from_urdf(urdf_path: pathlib.Path, stance: np.ndarray, kp: float, kv: float) -> str:
    urdf = ET.parse(urdf_path).getroot()
    links = {l.get("name"): l for l in urdf.findall("link")}
    joints = urdf.findall("joint")
    children: dict[str, list[ET.Element]] = {}
    for j in joints:
        children.setdefault(j.find("parent").get("link"), []).append(j)
    child_links = {j.find("child").get("link") for j in joints}
    root = next(n for n in links if n not in child_links)

    def inertial(link: ET.Element) -> str:
        i = link.find("inertial")
        if i is None:
            return ""
        o = i.find("origin")
        pos = o.get("xyz") if o is not None else "0 0 0"
        m = i.find("mass").get("value")
        t = i.find("inertia")
        f = [t.get(k) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")]
        return f'<inertial pos="{pos}" mass="{m}" fullinertia="{" ".join(f)}"/>'

    def geoms(link: ET.Element) -> str:
        out = []
        for c in link.findall("collision"):
            s = c.find("geometry/sphere")
            if s is not None:
                o = c.find("origin")
                pos = o.get("xyz") if o is not None else "0 0 0"
                out.append(f'<geom type="sphere" size="{s.get("radius")}" pos="{pos}" friction="0.9" mass="0"/>')
        return "".join(out)

    def body(link_name: str) -> str:
        s = ""
        for j in children.get(link_name, []):
            child = j.find("child").get("link")
            o = j.find("origin")
            xyz = o.get("xyz", "0 0 0")
            r, p, y = (float(v) for v in o.get("rpy", "0 0 0").split())
            euler = f'euler="{r} {p} {y}"'
            inner = inertial(links[child]) + geoms(links[child])
            if j.get("type") == "revolute":
                axis = j.find("axis").get("xyz")
                lim = j.find("limit")
                inner += f'<joint name="{j.get("name")}" type="hinge" axis="{axis}" range="{lim.get("lower")} {lim.get("upper")}" limited="false"/>'
            s += f'<body name="{child}" pos="{xyz}" {euler}>{inner}{body(child)}</body>'
        return s

    names = [f"{leg}_{jn}_joint" for leg in argos.LEGS for jn in argos.JOINTS]
    actuators = "".join(
        f'<position joint="{n}" kp="{kp}" kv="{kv}" ctrlrange="-3 3" forcerange="-120 120" forcelimited="true"/>'
        for n in names
    )
    height = 0.8736
    return f"""<mujoco model="argos">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{DT}" integrator="implicitfast" gravity="0 0 -9.81"/>
  <worldbody>
    <geom type="plane" size="20 20 0.1" friction="0.9"/>
    <body name="{root}" pos="0 0 {height}">
      <freejoint/>
      {inertial(links[root])}
      {body(root)}
    </body>
  </worldbody>
  <actuator>{actuators}</actuator>
</mujoco>"""


def main() -> None:
    import mujoco

    q = np.asarray(argos.thesis_stance())
    xml = mjcf_from_urdf(ROOT / "assets" / "argos.urdf", q, kp=3000.0, kv=60.0)
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    names = [f"{leg}_{jn}_joint" for leg in argos.LEGS for jn in argos.JOINTS]
    for i, n in enumerate(names):
        d.qpos[m.joint(n).qposadr[0]] = q[i]
    d.ctrl[:] = q
    mujoco.mj_forward(m, d)
    steps = int(SECONDS / DT)
    print(f"MuJoCo model: nq={m.nq} nv={m.nv} mass={sum(m.body_mass):.2f} kg")
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    t_mj = time.perf_counter() - t0
    print(f"MuJoCo: trunk height after {SECONDS} s: {d.qpos[2]:.4f} m")

    sim = argos.Sim()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(q, kp=3000.0, kd=60.0)
    t_ar = time.perf_counter() - t0
    print(f"argos:  trunk height after {SECONDS} s: {sim.state()['base_position'][2]:.4f} m")

    print(f"MuJoCo {steps / t_mj:9.0f} steps/s, real-time factor {SECONDS / t_mj:6.1f}")
    print(f"argos  {steps / t_ar:9.0f} steps/s, real-time factor {SECONDS / t_ar:6.1f} (from Python)")
    print(f"ratio argos / MuJoCo real-time factor: {t_mj / t_ar:.2f}")


if __name__ == "__main__":
    main()

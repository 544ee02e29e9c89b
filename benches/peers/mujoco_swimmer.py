"""A MuJoCo N-link swimmer in MuJoCo's own fluid model, for `make bench-peers`.

Six capsule links joined by five yaw hinges, neutrally buoyant (gravity off) in water
(density 1000 kg/m³, viscosity 0.0009 Pa·s) with the ellipsoid fluid model on every geom
(`fluidshape="ellipsoid"`, MuJoCo's lift-and-drag model of a body in a fluid). Position
servos drive the hinges with a travelling wave, head to tail. The body is 0.6 m long: a
fish-sized swimmer, like Shoal's default 0.3–0.5 m fishes.

`largest_swimming_dt` sweeps the time step and keeps the largest at which the swimmer still
swims as it does at the smallest (forward speed within 10%, nothing non-finite); `speed`
runs it with `mujoco.rollout` (MuJoCo's own C++ loop, no Python per step) on one thread.
Prints one JSON object.
"""

import argparse
import json
import math
import time

import mujoco
import numpy as np
from mujoco import rollout

LINKS = 6
LINK = 0.1  # m
RADIUS = 0.012  # m
WAVE_HZ = 1.5
AMPLITUDE = 0.5  # rad
PHASE = 2 * math.pi / LINKS  # one wavelength over the body


def xml(dt: float) -> str:
    body = ""
    close = ""
    for i in range(LINKS):
        joint = "" if i == 0 else f'<joint name="j{i}" type="hinge" axis="0 0 1" damping="0.02"/>'
        free = '<freejoint name="root"/>' if i == 0 else ""
        pos = "0 0 0" if i == 0 else f"{-LINK} 0 0"
        body += (
            f'<body name="b{i}" pos="{pos}">{free}{joint}'
            f'<geom type="capsule" fromto="0 0 0 {-LINK} 0 0" size="{RADIUS}" density="1000" '
            f'fluidshape="ellipsoid"/>'
        )
        close += "</body>"
    actuators = "".join(
        f'<position joint="j{i}" kp="2" ctrlrange="-1 1"/>' for i in range(1, LINKS)
    )
    return f"""<mujoco model="swimmer">
  <option timestep="{dt}" gravity="0 0 0" density="1000" viscosity="0.0009" integrator="implicitfast"/>
  <worldbody>{body}{close}</worldbody>
  <actuator>{actuators}</actuator>
</mujoco>"""


def wave(model, t: np.ndarray) -> np.ndarray:
    i = np.arange(1, LINKS)
    return AMPLITUDE * np.sin(2 * math.pi * WAVE_HZ * t[:, None] - PHASE * i[None, :])


def run(dt: float, seconds: float):
    """Rolls the swimmer out for `seconds`: (forward speed over the second half, m/s; wall s)."""
    model = mujoco.MjModel.from_xml_string(xml(dt))
    data = mujoco.MjData(model)
    nstep = int(round(seconds / dt))
    t = np.arange(nstep) * dt
    control = wave(model, t)[None, :, :]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state0, spec)
    start = time.perf_counter()
    states, _ = rollout.rollout(model, data, state0[None, :], control, nstep=nstep)
    wall = time.perf_counter() - start
    # Full-physics state: time, qpos (root xyz first), ...
    xy = states[0, :, 1:3]
    if not np.all(np.isfinite(states)):
        return math.nan, wall
    half = nstep // 2
    speed = float(np.linalg.norm(xy[-1] - xy[half]) / ((nstep - 1 - half) * dt))
    return speed, wall


def largest_swimming_dt(seconds: float):
    dts = [0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.04]
    speeds = {dt: run(dt, seconds)[0] for dt in dts}
    ref = speeds[dts[0]]
    ok = [dt for dt in dts if math.isfinite(speeds[dt]) and abs(speeds[dt] - ref) <= 0.1 * ref]
    return max(ok), speeds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per run")
    ap.add_argument("--dt", type=float, help="skip the sweep: time this step (the sweep's answer)")
    ap.add_argument("--runs", type=int, default=3, help="the best of this many timed runs is reported")
    a = ap.parse_args()
    dt, speeds = (a.dt, {}) if a.dt else largest_swimming_dt(a.seconds)
    best = None
    for _ in range(a.runs):
        speed, wall = run(dt, a.seconds)
        steps_per_s = a.seconds / dt / wall
        if best is None or steps_per_s > best["steps_per_s"]:
            best = {"steps_per_s": steps_per_s, "speed_m_s": speed}
    body_length = LINKS * LINK
    print(
        json.dumps(
            {
                "peer": "mujoco-swimmer",
                "mujoco": mujoco.__version__,
                "links": LINKS,
                "body_length_m": body_length,
                "dt": dt,
                "speed_by_dt_m_s": {str(k): v for k, v in speeds.items()},
                "speed_bl_s": best["speed_m_s"] / body_length,
                "steps_per_s": best["steps_per_s"],
                "realtime_swimmers_per_core": best["steps_per_s"] * dt,
            }
        )
    )


if __name__ == "__main__":
    main()

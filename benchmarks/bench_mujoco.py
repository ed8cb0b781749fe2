"""
Throughput of the package's batched robustness runs against MuJoCo stepping the same URDF.

    python benchmarks/bench_mujoco.py [--scenarios 256] [--seconds 1] [--chunk 256]
        [--repeats 3] [--stepper rollout|loop]

Needs the `mujoco` wheel (benchmarks/requirements.txt; `make bench-mujoco` installs it and
runs this). The scenarios of `bench_robustness` (6-DOF CTC on ur5_like, a step from home,
1 kHz, each its own mass scale, payload and viscous friction; the controller's model the
nominal one), run twice in this process, interleaved, best of `--repeats`:

- the package: `simulate.simulate` of `batches.batch_plant`, `batches.batch_law` and
  `batches.batch_reference`, chunk by chunk (what `robustness.run_chunks` runs), whatever
  batched model the package has;
- MuJoCo: the same `simulate.simulate` loop, the same law object (`batches.batch_law`: the
  package's CTC on its nominal model, evaluated over the batch by the package) and the same
  reference, the plant replaced by B MuJoCo models of the URDF (`MjModel.from_xml_string`),
  one per scenario with its mass scale, payload and viscous friction applied to its copy, each
  stepped by MuJoCo's RK4 over the control period with the saturated command held
  (`qfrc_applied`); the B steps by one `mujoco.rollout.rollout` call a control period, one
  thread (`--stepper rollout`), or by a Python loop of `mj_step` (`--stepper loop`).

So the law, the reference, the loop and its recording are the same on both sides: the ratio
is the package's plant (its batched forward dynamics in RK4) against MuJoCo's. Before timing,
the nominal MjModel is checked against Pinocchio's model of the URDF (masses, inertias, joint
axes, limits, damping; mass matrix `mj_fullM` against CRBA and `qfrc_bias` against RNEA at
random states), and each scenario's MjModel against the package's batched model of it; after
timing, the joint trajectories of the two sides are compared. BLAS at one thread, as MuJoCo
runs here. rclpy is not imported.
"""

import argparse
import os
import time

# numpy and what loads it after the threads are set (E402)
for _name in ('OMP_NUM_THREADS', 'MKL_NUM_THREADS', 'OPENBLAS_NUM_THREADS'):
    os.environ.setdefault(_name, '1')

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402
from mujoco import rollout  # noqa: E402

from arm_control.cli import commands  # noqa: E402
from arm_control.configure import builders, validation  # noqa: E402
from arm_control.control import saturation  # noqa: E402
from arm_control.params import declarations  # noqa: E402
from arm_control import robots  # noqa: E402
from arm_control.sim import simulate  # noqa: E402
from arm_control.studies import batches  # noqa: E402
from bench_robustness import scenarios  # noqa: E402
from bench_simulation import machine  # noqa: E402


def nominal_model(text, arm, dt):
    """Give the URDF as MuJoCo compiles it, set up as the package's plant: RK4, no contact."""
    model = mujoco.MjModel.from_xml_string(text)
    model.opt.timestep = dt
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.gravity[:] = arm.pinocchio.gravity.linear
    # no contacts (the URDF has no geometry anyway) and no limit constraints: the package's
    # plant has no joint stops unless joint_limits, which these scenarios leave off
    model.opt.disableflags |= (mujoco.mjtDisableBit.mjDSBL_CONTACT
                               | mujoco.mjtDisableBit.mjDSBL_LIMIT)
    return model


def _merged(m, c, Ic, R, mass, at):
    """Give (mass, centre, principal inertia, its quaternion) of a body with a point mass."""
    total = m + mass
    com = (m * c + mass * at) / total
    inertia = R @ np.diag(Ic) @ R.T
    for mi, ci in ((m, c), (mass, at)):
        d = ci - com
        inertia = inertia + mi * (d @ d * np.eye(3) - np.outer(d, d))
    principal, axes = np.linalg.eigh(inertia)
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, axes.ravel())
    return total, com, principal, quat


def scenario_model(nominal, arm, plant_p):
    """
    Give a copy of the MjModel with one scenario's plant parameters.

    The mass scale times every body's mass and principal inertia (`UrdfModel.with_mass_scale`),
    the payload a point mass merged into the body of the last link Pinocchio lists, where
    `UrdfModel.with_payload` puts it, and the viscous friction b as MuJoCo's joint damping.
    Coulomb friction (MuJoCo's frictionloss is a constraint, not fc sign(q')) is refused.
    """
    if np.any(plant_p.arm.fc):
        raise ValueError('arm.fc: Coulomb friction is not compared with MuJoCo')
    for name in ('deadzone', 'backlash.gap', 'sensor.resolution', 'sensor.position_noise',
                 'sensor.velocity_noise', 'joint_limits'):
        if np.any(plant_p.to_dict()[name]):
            raise ValueError(f'{name}: not modelled on the MuJoCo side')
    model = nominal.__copy__()
    model.body_mass[1:] *= plant_p.arm.mass_scale
    model.body_inertia[1:] *= plant_p.arm.mass_scale
    frame = [f for f in arm.pinocchio.frames if f.type == pin.FrameType.BODY][-1]
    body = frame.parentJoint        # Pinocchio's joint j moves MuJoCo's body j here (checked)
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, model.body_iquat[body])
    model.body_mass[body], model.body_ipos[body], model.body_inertia[body], \
        model.body_iquat[body] = _merged(model.body_mass[body], model.body_ipos[body].copy(),
                                         model.body_inertia[body].copy(), R.reshape(3, 3),
                                         plant_p.arm.payload, frame.placement.translation)
    model.dof_damping[:] = plant_p.arm.b
    mujoco.mj_setConst(model, mujoco.MjData(model))
    return model


def dynamics(model, q, dq):
    """Give MuJoCo's mass matrix, its bias forces C q' + G and its passive forces at a state."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = q, dq
    mujoco.mj_forward(model, data)
    D = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, D)
    return D, data.qfrc_bias.copy(), data.qfrc_passive.copy()


def check_nominal(model, arm, rng, states=5):
    """Print how far MuJoCo's nominal model is from Pinocchio's; give the largest gap."""
    pm, pd = arm.pinocchio, arm.pinocchio.createData()
    joints = range(1, pm.njoints)
    assert [model.joint(j - 1).name for j in joints] == list(pm.names[1:]), 'joint order'
    mass = max(abs(model.body_mass[j] - pm.inertias[j].mass) for j in joints)
    inertia = 0.0
    for j in joints:
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, model.body_iquat[j])
        R = R.reshape(3, 3)
        inertia = max(inertia, np.abs(R @ np.diag(model.body_inertia[j]) @ R.T
                                      - pm.inertias[j].inertia).max(),
                      np.abs(model.body_ipos[j] - pm.inertias[j].lever).max())
    axes = max(np.abs(model.jnt_axis[j - 1] - pm.joints[j].extract().axis).max()
               if hasattr(pm.joints[j].extract(), 'axis') else
               np.abs(model.jnt_axis[j - 1] - np.eye(3)['XYZ'.index(
                   pm.joints[j].shortname()[-1])]).max() for j in joints)
    limits = max(np.abs(model.jnt_range[:, 0] - pm.lowerPositionLimit).max(),
                 np.abs(model.jnt_range[:, 1] - pm.upperPositionLimit).max())
    damping = np.abs(model.dof_damping - arm.b).max()
    full_m = bias = 0.0
    for _ in range(states):
        q, dq = rng.uniform(-np.pi, np.pi, arm.n), rng.uniform(-2, 2, arm.n)
        D, h, _ = dynamics(model, q, dq)
        full_m = max(full_m, np.abs(D - pin.crba(pm, pd, q)).max())
        bias = max(bias, np.abs(h - pin.rnea(pm, pd, q, dq, np.zeros(arm.n))).max())
    print(f'  MuJoCo against Pinocchio, nominal: masses {mass:.1e} kg, inertias and centres '
          f'{inertia:.1e}, axes {axes:.0e}, limits {limits:.0e} rad, damping {damping:.0e}; '
          f'at {states} random states mj_fullM - CRBA {full_m:.1e} kg m^2, '
          f'qfrc_bias - RNEA {bias:.1e} N m')
    return max(mass, inertia, axes, limits, damping, full_m, bias)


def check_scenarios(models, batched, rng):
    """Print how far each scenario's MjModel is from the package's batched model of it."""
    n = batched.n
    q, dq = rng.uniform(-np.pi, np.pi, (len(models), n)), rng.uniform(-2, 2, (len(models), n))
    D, V = batched.D(q), batched.inverse_dynamics(q, dq, np.zeros_like(q))
    gap_D = gap_V = 0.0
    for i, model in enumerate(models):
        Dm, h, passive = dynamics(model, q[i], dq[i])
        gap_D = max(gap_D, np.abs(Dm - D[i]).max())
        gap_V = max(gap_V, np.abs(h - passive - V[i]).max())
    print(f'  MuJoCo against the package\'s batched model, {len(models)} scenarios (one random '
          f'state each): mass matrix {gap_D:.1e}, C q\' + G + b q\' {gap_V:.1e} N m')
    return max(gap_D, gap_V)


class Timed:
    """The package's plant, the time spent in its steps added up in `stepping`."""

    def __init__(self, plant):
        self.plant, self.stepping = plant, 0.0

    def __getattr__(self, name):
        return getattr(self.plant, name)

    def step(self, command, dt):
        """Step the plant, timed."""
        t = time.perf_counter()
        tau = self.plant.step(command, dt)
        self.stepping += time.perf_counter() - t
        return tau


class MujocoBatch:
    """
    B scenarios as MuJoCo models, with the interface `simulate.simulate` steps a plant by.

    Each step the command is saturated to the arm's torque limits, held as `qfrc_applied`,
    and each model stepped `substeps` times by its RK4; `stepping` adds up the time spent in
    MuJoCo (and in moving the states in and out of it).
    """

    def __init__(self, models, q0, dq0, substeps, tau_max, stepper):
        self.models, self.substeps, self.stepper = list(models), substeps, stepper
        self.model = type('Limits', (), {'tau_max': tau_max})()
        self._bounds = -np.asarray(tau_max, float), np.asarray(tau_max, float)
        self.q, self.dq = np.array(q0, float), np.array(dq0, float)
        self.batch_shape = self.q.shape[:-1]
        self.tau = np.zeros_like(self.q)
        first, nq, B = self.models[0], self.models[0].nq, len(self.models)
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self._size = mujoco.mj_stateSize(first, self._spec)
        self._qpos = slice(1, 1 + nq)               # after the time
        self._qvel = slice(1 + nq, 1 + nq + first.nv)
        self._state = np.zeros((B, self._size))
        self._state[:, self._qpos], self._state[:, self._qvel] = self.q, self.dq
        self._out = np.zeros((B, substeps, self._size))
        self._control = np.zeros((B, 1, first.nv))
        self._data = mujoco.MjData(first)
        self._datas = [mujoco.MjData(m) for m in self.models]
        for d, q, dq in zip(self._datas, self.q, self.dq):
            d.qpos[:], d.qvel[:] = q, dq
        self._check_layout()
        self.stepping = 0.0

    def _check_layout(self):
        """Check that qpos and qvel sit where this class reads them in MuJoCo's state."""
        d = self._datas[0]
        state = np.empty(self._size)
        mujoco.mj_getState(self.models[0], d, state, self._spec)
        assert np.array_equal(state[self._qpos], d.qpos), 'state layout'
        assert np.array_equal(state[self._qvel], d.qvel), 'state layout'

    def measure(self):
        """Give (q, q'), exact (no sensor)."""
        return self.q, self.dq

    def step(self, command, dt):
        """Apply the saturated command for dt seconds (MuJoCo's timestep dt / substeps)."""
        self.tau = u = saturation.clip(command, *self._bounds)
        t = time.perf_counter()
        if self.stepper == 'rollout':
            self._control[:, 0] = u
            rollout.rollout(self.models, self._data, self._state, self._control,
                            control_spec=mujoco.mjtState.mjSTATE_QFRC_APPLIED,
                            skip_checks=True, nstep=self.substeps, state=self._out)
            self._state = self._out[:, -1].copy()
            self.q, self.dq = self._state[:, self._qpos], self._state[:, self._qvel]
        else:
            q, dq = np.empty_like(self.q), np.empty_like(self.dq)
            for i, (m, d) in enumerate(zip(self.models, self._datas)):
                d.qfrc_applied[:] = u[i]
                mujoco.mj_step(m, d, self.substeps)
                q[i], dq[i] = d.qpos, d.qvel
            self.q, self.dq = q, dq
        self.stepping += time.perf_counter() - t
        return u


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--scenarios', type=int, default=256)
    parser.add_argument('--seconds', type=float, default=1.0)
    parser.add_argument('--chunk', type=int, default=256)
    parser.add_argument('--repeats', type=int, default=3, help='timed runs of each side (3)')
    parser.add_argument('--stepper', default='rollout,loop',
                        help='MuJoCo\'s ways of stepping the B models, timed each (rollout,loop)')
    args = parser.parse_args()
    args.stepper = args.stepper.split(',')
    if not set(args.stepper) <= {'rollout', 'loop'}:
        parser.error(f'--stepper: rollout, loop or both, got {",".join(args.stepper)}')
    print(machine())
    print(f'MuJoCo {mujoco.__version__}, Pinocchio {pin.__version__}')
    plant_p, ctrl_p, ref_p = commands.read_all(None, 'ur5_like')
    controller = validation.build(declarations.CONTROLLER, ctrl_p.replace({'type': 'ctc'}))
    reference = validation.build(declarations.REFERENCE, ref_p)
    plants = scenarios(args.scenarios, plant_p)
    arm = builders.build_model(plant_p)
    dt = 1.0 / plant_p.rate_hz
    nominal = nominal_model(robots.urdf(plant_p.robot), arm, dt / plant_p.substeps)
    rng = np.random.default_rng(11)
    print('models:')
    check_nominal(nominal, arm, rng)
    models = [scenario_model(nominal, arm, p) for p in plants]
    chunks = [slice(s, s + args.chunk) for s in range(0, len(plants), args.chunk)]
    check_scenarios(models[chunks[0]], batches.batch_plant(plants[chunks[0]]).model, rng)

    def package(part, seconds):
        runs, stepping = [], 0.0
        for c in part:
            plant = Timed(batches.batch_plant(plants[c]))
            runs.append(simulate.simulate(
                plant, batches.batch_law(controller),
                batches.batch_reference(plants[c], controller.p, reference), seconds,
                plant_p.rate_hz))
            stepping += plant.stepping
        return runs, stepping

    def in_mujoco(stepper):
        def run(part, seconds):
            runs, stepping = [], 0.0
            for c in part:
                first = batches.batch_plant(plants[c])
                plant = MujocoBatch(models[c], first.q0, first.dq0, plant_p.substeps,
                                    first.model.tau_max, stepper)
                runs.append(simulate.simulate(
                    plant, batches.batch_law(controller),
                    batches.batch_reference(plants[c], controller.p, reference), seconds,
                    plant_p.rate_hz))
                stepping += plant.stepping
            return runs, stepping
        return run

    sides = {'package': package, **{f'MuJoCo, {s}': in_mujoco(s) for s in args.stepper}}
    best = {name: (np.inf, 0.0, None) for name in sides}
    for side in sides.values():
        side([slice(0, 2)], 0.05)           # warm up
    for _ in range(args.repeats):
        for name, side in sides.items():
            t = time.perf_counter()
            runs, stepping = side(chunks, args.seconds)
            wall = time.perf_counter() - t
            if wall < best[name][0]:
                best[name] = wall, stepping, runs
    work = args.scenarios * args.seconds
    print(f'6-DOF CTC, {args.scenarios} x {args.seconds:g} s at {plant_p.rate_hz:g} Hz, chunks '
          f'of {args.chunk}, best of {args.repeats} (wall s; the plant: its steps alone, the '
          f'rest the same law, reference and loop):')
    ours = best['package']
    for name, (wall, stepping, runs) in best.items():
        line = (f'  {name + ":":17} {wall:8.2f} s ({work / wall:7.1f} scenario-s per s), the '
                f'plant {stepping:8.2f} s')
        if runs is not ours[2]:
            line += (f'; the package at {wall / ours[0]:.3f}x its throughput, its plant at '
                     f'{stepping / ours[1]:.3f}x')
        print(line)
    q_ours = np.concatenate([r.q for r in ours[2]], 1)
    e_ours = np.abs(np.concatenate([r.e for r in ours[2]], 1)).max(0)
    for name, (_, _, runs) in best.items():
        if runs is not ours[2]:
            q = np.concatenate([r.q for r in runs], 1)
            e = np.abs(np.concatenate([r.e for r in runs], 1)).max(0)
            print(f'  {name}, against the package: max |q - q_package| over every step '
                  f'{np.abs(q - q_ours).max():.1e} rad; max |e| per scenario and joint '
                  f'{e.max():.4f} rad against {e_ours.max():.4f}, largest gap '
                  f'{np.abs(e - e_ours).max():.1e} rad')
    ratio = min(wall for name, (wall, _, _) in best.items() if name != 'package') / ours[0]
    print(f'  ratio: the package\'s batch at {ratio:.3f}x the throughput of MuJoCo\'s faster '
          f'stepper (aim 1x: {"met" if ratio >= 1 else "missed"})')


if __name__ == '__main__':
    main()

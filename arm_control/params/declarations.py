"""
Declare every parameter of every node, once.

Each is a `schema.Param`: name, default on the source's arm, description and check.

The ROS nodes declare their parameters from these tables, the offline command reads params
files against them (`validation.load`), and `docs` writes the parameter reference
(docs/parameters.md, config/arm.yaml's comments, the README's tables) from them.
"""

import numpy as np

from .. import robots
from ..control.integral import ANTIWINDUP
from ..model.closed_form import COULOMB
from .schema import Param

TYPES = ('pd', 'pid', 'pdg', 'ctc')

# The ranges are those of a real arm, wide: a 1 mm to 10 m link, 1 mg to 10 t, up to 1e5 N m.
# They keep every value finite and no product of them overflows; what a combination of them
# does to the integration step is checked as a whole (`step_check`). A per-joint list has one
# value per joint of the arm in use (`per_joint`); its default here is the source's arm's, and
# on another arm the arm's own (`Arm`).
SHARED = (
    Param('robot', robots.SOURCE, 'the arm: a shipped arm (' + ', '.join(robots.ARMS) + '), the '
          'path of a URDF file, or topic (a node takes the URDF from the robot_description topic)',
          read_only=True),
    Param('robot_description', '', 'the arm as URDF text, as robot_state_publisher takes it; '
          'when not empty it is the arm, whatever robot says', read_only=True),
    Param('joints', ['joint1', 'joint2'], 'joint names, in the order of every per-joint list; '
          "a URDF arm's are its URDF's, in Pinocchio's order", read_only=True, per_joint=1),
    Param('arm.L', [0.095, 0.1], 'link lengths L1, L2 (m), source 7.1', low=1e-3, high=10.0,
          length=2, closed_form=True),
    Param('arm.m', [0.095, 0.37], 'link masses m1, m2 (kg), source 7.1', low=1e-6, high=1e4,
          length=2, closed_form=True),
    Param('arm.lc', [0.0475, 0.05], 'centre of mass from its joint (m), L/2', low=1e-9,
          high=10.0, length=2, closed_form=True),
    Param('arm.I', [2.27e-2, 2.27e-2], 'link inertias about the centre of mass (kg m^2), '
          'source 7.1', low=1e-12, high=1e5, length=2, closed_form=True),
    Param('arm.b', [0.24, 0.16], 'viscous friction per joint (N m s/rad), source 7.1; a URDF '
          "arm's <dynamics damping> by default", low=0.0, high=1e4, per_joint=1),
    Param('arm.fc', [0.0, 0.0], 'Coulomb friction torques (N m; N on a prismatic joint), at most '
          'the torque the drive '
          'can give; a URDF arm\'s <dynamics friction> by default', low=0.0, high=1e5,
          per_joint=1),
    Param('arm.coulomb', 'sign', "Coulomb friction near q' = 0: sign, smooth (tanh over "
          'coulomb_band) or stiction (sticks below coulomb_band up to arm.fs)', one_of=COULOMB,
          closed_form=True),
    Param('arm.coulomb_band', 0.01, 'velocity band of smooth and stiction (rad/s)', low=1e-9,
          high=1e3, closed_form=True),
    Param('arm.fs', [0.0, 0.0], 'breakaway torques of stiction (N m); below arm.fc counts as '
          'arm.fc', low=0.0, high=1e5, length=2, closed_form=True),
    Param('arm.g', 9.81, 'gravitational acceleration (m/s^2)', low=0.0, high=100.0),
    Param('arm.tau_max', 1.18, 'actuator torque limit (N m; N on a prismatic joint), source 7.1: '
          'one for every joint of '
          "the source's arm; on a URDF arm one per joint, its <limit effort> by default",
          low=1e-9, high=1e5, per_joint=1),
    Param('arm.payload', 0.0, 'point mass at the tip of the last link (kg); set it in the '
          'plant\'s section only for a load the controller does not know', low=0.0, high=1e4),
    Param('arm.mass_scale', 1.0, "every link's mass and inertia times this; set it in one "
          "node's section only for a model with its masses wrong", low=1e-3, high=1e3),
    Param('command_interface', 'effort', 'what the commands are: effort (joint torques, N m) '
          'or voltage (the DC motors of eqs. 33-34, motor.*; V)', one_of=('effort', 'voltage')),
    Param('motor.Jm', [1e-4, 1e-4], 'rotor inertia J_m per joint (kg m^2), eq. 33', low=0.0,
          high=1.0, per_joint=1),
    Param('motor.Bm', [1e-4, 1e-4], 'rotor viscous friction B_m (N m s/rad), eq. 33', low=0.0,
          high=100.0, per_joint=1),
    Param('motor.Km', [0.05, 0.05], 'torque and back-EMF constant K_m (N m/A = V s/rad), '
          'eq. 33', low=1e-6, high=10.0, per_joint=1),
    Param('motor.Ra', [2.0, 2.0], 'armature resistance R_a (ohm), eq. 33', low=1e-3, high=1e4,
          per_joint=1),
    Param('motor.r', [0.2, 0.2], 'gear ratio r, link angle / motor angle, eq. 33', low=1e-4,
          high=100.0, per_joint=1),
    Param('motor.v_max', 12.0, 'supply voltage limit, every joint (V)', low=1e-9, high=1e4),
)


def _thresholds(check, what, warn, error, high):
    """diagnostics.<check>.warn and .error: /diagnostics reports WARN, ERROR above them."""
    return tuple(Param(f'diagnostics.{check}.{level}', value, f'/diagnostics: {level.upper()} '
                       f'when {what} is above this', low=type(value)(0), high=high)
                 for level, value in (('warn', warn), ('error', error)))


DIAGNOSTICS_PERIOD = Param('diagnostics.period', 1.0, 'time between two reports on /diagnostics '
                           '(s, steady clock: in lockstep under sim time too)', low=0.05,
                           high=60.0, read_only=True)
PLANT_DIAGNOSTICS = (
    DIAGNOSTICS_PERIOD,
    *_thresholds('missed_periods', 'the share of the periods a realtime plant missed (its late '
                 'ticks took their steps)', 0.01, 0.1, 1.0),
    *_thresholds('missed_commands', 'the share of steps taken with zero torque for want of a '
                 'command (lockstep misses; realtime: after command_timeout)', 0.0, 0.5, 1.0),
    *_thresholds('refused_commands', 'the share of the commands received that were refused',
                 0.0, 0.1, 1.0),
)
CONTROLLER_DIAGNOSTICS = (
    DIAGNOSTICS_PERIOD,
    *_thresholds('update_time', 'the mean time the control step takes (s; the law and the '
                 'stream rules, not the messages)', 0.0005, 0.001, 1.0),
    *_thresholds('saturation', 'the share of commands the limit clipped', 0.5, 0.9, 1.0),
    *_thresholds('frozen_integrators', "the share of pid's or ctc's updates in which the "
                 'anti-windup froze a joint\'s integral', 0.5, 0.9, 1.0),
    *_thresholds('refused_states', 'the share of joint_states refused (malformed, or a stamp '
                 'repeated)', 0.0, 0.1, 1.0),
    *_thresholds('refused_trajectories', 'the number of trajectories refused in the window',
                 0, 2, 10**6),
    *_thresholds('state_age', "the states' mean age when handled (s since their publication), "
                 'or the time since the last one', 0.05, 0.5, 3600.0),
)
PLANT = SHARED + (
    Param('mode', 'lockstep', 'lockstep: one step per command, publishes /clock; '
          'realtime: a wall-clock timer (a late tick takes the steps it missed)',
          one_of=('lockstep', 'realtime'), read_only=True),
    Param('rate_hz', 1000.0, 'integration and publication rate (Hz)', low=1.0, high=100000.0,
          read_only=True),
    Param('substeps', 1, 'RK4 steps per control step (torque held over the step); the step must '
          'be stable on the arm (a refusal says how many would do) and, in realtime, take at '
          'most half a period', low=1, high=1000),
    Param('initial_position', [0.0, 0.0], "q at start and on ~/reset (rad); a URDF arm's home "
          'pose by default', low=-1e3, high=1e3, per_joint=1),
    Param('initial_velocity', [0.0, 0.0], "q' at start and on ~/reset (rad/s)", low=-100.0,
          high=100.0, per_joint=1),
    Param('command_timeout', 0.1, 'realtime: a command older than this is replaced by zero '
          'torque (s)', low=1e-6, high=3600.0),
    Param('deadzone', [0.0, 0.0], "actuator dead-zone width per joint, in the commands' unit",
          low=0.0, high=1e5, per_joint=1),
    Param('backlash.gap', [0.0, 0.0], 'total play between actuator and link per joint (rad); '
          '0: a rigid gear', low=0.0, high=np.pi, per_joint=1),
    Param('backlash.stiffness', 100.0, 'stiffness of the gear contact (N m/rad)', low=1e-9,
          high=1e9),
    Param('backlash.damping', 0.3, 'damping of the gear contact (N m s/rad)', low=0.0,
          high=1e6),
    Param('backlash.inertia', 1e-3, 'inertia on the actuator side of the gap, at the joint '
          '(kg m^2); a motor adds J_m / r^2', low=1e-12, high=1e5),
    Param('publish_robot_description', False, 'publish the URDF of the arm simulated on '
          'robot_description (std_msgs/String, transient local, as robot_state_publisher does), '
          'for nodes with robot: topic and RViz, without robot_state_publisher', read_only=True),
    Param('joint_limits', False, "hold each joint within its URDF's <limit lower upper> by a "
          'stiff, damped stop, and log a joint at its limit'),
    Param('sensor.resolution', 0.0, 'encoder resolution: published q rounded to it (rad); 0: '
          'exact', low=1e-9, high=1.0, off=0.0),
    Param('sensor.position_noise', 0.0, 'standard deviation of the noise on published q (rad)',
          low=0.0, high=1.0),
    Param('sensor.velocity_noise', 0.0, "standard deviation of the noise on published q' "
          '(rad/s)', low=0.0, high=100.0),
    Param('sensor.seed', 0, 'seed of the sensor noise (same seed, same noise)', low=0),
    Param('lockstep_listeners', 1, 'lockstep: joint_states subscribers (controller, recorder, '
          'probe) to wait for before the first state, so none misses it (2 with a recorder)',
          low=1, high=1000),
    Param('lockstep_timeout', 0.0, 'lockstep: 0, a state waits for its command however long it '
          'takes (a slow controller changes nothing); above 0 (an opt-in), a state with no '
          'command within this wall time is stepped under zero torque (s)', low=1e-3,
          high=3600.0, off=0.0),
) + PLANT_DIAGNOSTICS
CONTROLLER = SHARED + (
    Param('type', 'pd', 'control law: pd (eq. 35), pid (eq. 39), pdg (eq. 40), ctc (eqs. 42, 47)',
          one_of=TYPES),
    Param('torque_limit', 1.18, 'effort commands are clipped to +-torque_limit (N m; N on a '
          'prismatic joint), at most '
          'arm.tau_max (one per joint on a URDF arm, arm.tau_max by default); voltage commands '
          'to +-motor.v_max', low=1e-9, high=1e5, per_joint=1),
    Param('state_timeout', 0.5, 'no joint_states for this long (wall time): publish zero torque '
          'once and wait; a state stamped this long after the last starts the integrators '
          'again (s)', low=1e-3, high=3600.0),
    Param('max_stamp_jump', 1.0, 'a joint_states stamp further ahead of the last one, or behind '
          'it, is answered provisionally: an outlier unless the next state goes on from it (s)',
          low=1e-6, high=3600.0),
    Param('bumpless', False, 'a new law or new gains take over with the integrator (pid, ctc) '
          'set so that the first command equals the old law\'s; false: integrators at zero'),
    Param('pd.zeta', [1.0, 1.0], 'damping ratio per joint, eq. 38', low=1e-9, high=100.0,
          per_joint=1),
    Param('pd.wn', [12.0, 12.0], 'natural frequency per joint (rad/s), eq. 38', low=1e-9,
          high=1e4, per_joint=1),
    Param('pd.Jp', [0.0263, 0.0236], 'inertia seen by each joint (kg m^2), eq. 34; on a URDF '
          "arm the diagonal of D at its home pose by default", low=1e-12, high=1e5,
          per_joint=1),
    Param('pd.B', 0.0, 'joint model damping B (N m s/rad), eq. 34', low=0.0, high=1e4),
    Param('pd.K', 1.0, 'joint model input gain K, eq. 34 (r Km / Ra with a motor); the source\'s '
          'K = 1, B = 0, zeta = 1, wn = 12 give Kp = (3.7872, 3.3984), Kd = (0.6312, 0.5664)',
          low=1e-12, high=1e6),
    Param('pid.ki', [4.0, 4.0], 'integral gains Ki (N m/(rad s)), eq. 39', low=0.0, high=1e6,
          per_joint=1),
    Param('ctc.poles', [-4.0, -4.0, -9.0, -9.0], 'closed-loop poles of A - B K, eq. 46 '
          '(real, negative); source 7.3: K = [[36, 0, 13, 0], [0, 36, 0, 13]]',
          low=-1e4, per_joint=2),
    Param('ctc.ki', [0.6, 0.6], 'outer-loop integral gains Ki, eq. 47, source 7.3', low=0.0,
          high=1e6, per_joint=1),
    Param('antiwindup', 'conditional_integration', 'integrator anti-windup of pid and ctc',
          one_of=ANTIWINDUP),
    Param('action_monitor_rate', 20.0, 'FollowJointTrajectory feedback rate, in the states\' '
          'time (Hz)', low=1e-3, high=1e6),
    Param('constraints.trajectory', [0.0, 0.0], 'path tolerance on each joint\'s position '
          'error while a goal runs (rad), as joint_trajectory_controller\'s '
          'constraints.<joint>.trajectory; 0: none', low=0.0, high=1e3, per_joint=1),
    Param('constraints.goal', [0.0, 0.0], 'goal tolerance on each joint\'s position error '
          'from the last point on (rad), as constraints.<joint>.goal; 0: none', low=0.0,
          high=1e3, per_joint=1),
    Param('constraints.stopped_velocity_tolerance', 0.01, 'goal tolerance on every joint\'s '
          'velocity error from the last point on (rad/s); 0: none', low=0.0, high=1e3),
    Param('constraints.goal_time', 0.0, 'time after the last point for the goal tolerances to '
          'be met before the goal is aborted (s); 0: no limit', low=0.0, high=1e6),
) + CONTROLLER_DIAGNOSTICS
REFERENCE = SHARED + (
    Param('kind', 'step', 'reference: step, sine, waypoints or trajectory (trajectory.file)',
          one_of=('step', 'sine', 'waypoints', 'trajectory')),
    Param('step.target', [1.0, 1.0], 'step target q_d (rad); on a URDF arm 1 rad (1 m) from its '
          'home pose by default, kept a tenth of each range inside its limits',
          low=-1e3, high=1e3, per_joint=1),
    Param('sine.amplitude', [1.0, 1.0], 'A of q_d = A sin(w t + phi) + offset (rad); on a URDF '
          'arm 1 rad by default, less where home is nearer its limits less a tenth of the range',
          low=-1e3, high=1e3, per_joint=1),
    Param('sine.omega', [1.0, 1.0], 'w (rad/s)', low=0.0, high=1e3, per_joint=1),
    Param('sine.phase', [0.0, 0.0], 'phi (rad)', low=-1e3, high=1e3, per_joint=1),
    Param('sine.offset', [0.0, 0.0], "offset (rad); a URDF arm's home pose by default",
          low=-1e3, high=1e3, per_joint=1),
    Param('sine.duration', 60.0, 'length of the published sine trajectory (s); at most '
          'reference.MAX_POINTS points of sine.dt', low=1e-3),
    Param('sine.dt', 0.01, 'spacing of the published sine points (s); with their velocities and '
          'accelerations the controller interpolates quintically', low=1e-4),
    Param('waypoints.times', [2.0, 4.0], 'time_from_start of each waypoint (s), strictly '
          'increasing, at most reference.MAX_POINTS of them', low=0.0, high=1e6),
    Param('waypoints.positions', [1.0, 1.0, 0.0, 0.0], 'waypoint positions, one row of joint '
          'values per time (rad); on a URDF arm the step target, then home, by default',
          low=-1e3, high=1e3),
    Param('trajectory.file', '', 'a JointTrajectory as YAML, in the form ros2 topic pub takes '
          '(joint_names, points with positions, velocities, accelerations, effort, '
          'time_from_start), published as it is'),
)
RECORDER = (
    Param('topics', ['joint_states', 'effort_controller/commands', 'joint_trajectory',
                     'controller/reference', 'controller/error'], 'topics to record',
          read_only=True),
    Param('output_dir', 'runs', 'directory the bag is written in', read_only=True),
    Param('bag_name', '', 'name of the bag directory; empty: arm_control_<date>_<time>',
          read_only=True),
)
NODES = {'plant': PLANT, 'controller': CONTROLLER, 'reference': REFERENCE, 'recorder': RECORDER}
ROS_OWN = ('use_sim_time', 'start_type_description_service')    # declared by rclpy itself
ALL = {p.name: p for specs in NODES.values() for p in specs}

# Parameters of arm_control, ROS 2 params-file format:
#   ros2 run arm_control plant --ros-args --params-file config/arm.yaml
# Nested maps become dotted parameter names (arm.L, pd.wn). Write floats with a decimal point:
# a YAML 1 is an integer and a double parameter refuses it.
# Every value here is the package's built-in default (a test checks it); the numbers are those
# of the source document, section 7.1 unless stated. Every value is checked, in this file and
# in any file or -p after it: its range is that of a real arm (ros2 param describe shows it),
# and a set of values that would make the plant's step unstable, a reference too long, or a
# controller's gains or limit beyond the arm's is refused, naming the parameter.
#
# Every value is under /**, in blocks headed by the nodes that read them; each node skips the
# values of the parameters it does not declare. So a -p after this file overrides any of them
# (--params-file arm.yaml -p mode:=realtime): rcl keeps a -p under /** too, and merges the
# values of one section in command-line order. A section naming a node in a params file after
# this one (plant:) overrides them for that node, and also wins over -p (the node then warns
# that the -p has no effect).
#
# The arm (arm.*) is shared by the plant and the controllers: an arm.* value set again in a
# node's own section holds for that node only (e.g. plant: arm.payload: 0.1 is a load the
# controllers' model does not know). L, m, lc, I, coulomb, coulomb_band and fs are the source's
# arm's (its closed form): a URDF arm takes them from its URDF and refuses them; b, fc, tau_max,
# g, payload and mass_scale hold for both (b, fc and tau_max default to the URDF's).
# Written below by `make docs` (python -m arm_control.params.docs) from the table of
# arm_control/params/declarations.py: edit descriptions and defaults there, not here.

/**:
  ros__parameters:
    # plant, controller and reference
    robot: source_2dof            # the arm: a shipped arm (source_2dof, planar_3dof, ur5_like),
                                  # the path of a URDF file, or topic (a node takes the URDF from
                                  # the robot_description topic)
    robot_description: ''         # the arm as URDF text, as robot_state_publisher takes it; when
                                  # not empty it is the arm, whatever robot says
    joints: [joint1, joint2]      # joint names, in the order of every per-joint list; a URDF arm's
                                  # are its URDF's, in Pinocchio's order
    arm:
      L: [0.095, 0.1]             # link lengths L1, L2 (m), source 7.1
      m: [0.095, 0.37]            # link masses m1, m2 (kg), source 7.1
      lc: [0.0475, 0.05]          # centre of mass from its joint (m), L/2
      I: [0.0227, 0.0227]         # link inertias about the centre of mass (kg m^2), source 7.1
      b: [0.24, 0.16]             # viscous friction per joint (N m s/rad), source 7.1; a URDF
                                  # arm's <dynamics damping> by default
      fc: [0.0, 0.0]              # Coulomb friction torques (N m; N on a prismatic joint), at most
                                  # the torque the drive can give; a URDF arm's <dynamics friction>
                                  # by default
      coulomb: sign               # Coulomb friction near q' = 0: sign, smooth (tanh over
                                  # coulomb_band) or stiction (sticks below coulomb_band up to
                                  # arm.fs)
      coulomb_band: 0.01          # velocity band of smooth and stiction (rad/s)
      fs: [0.0, 0.0]              # breakaway torques of stiction (N m); below arm.fc counts as
                                  # arm.fc
      g: 9.81                     # gravitational acceleration (m/s^2)
      tau_max: 1.18               # actuator torque limit (N m; N on a prismatic joint), source
                                  # 7.1: one for every joint of the source's arm; on a URDF arm one
                                  # per joint, its <limit effort> by default
      payload: 0.0                # point mass at the tip of the last link (kg); set it in the
                                  # plant's section only for a load the controller does not know
      mass_scale: 1.0             # every link's mass and inertia times this; set it in one node's
                                  # section only for a model with its masses wrong
    command_interface: effort     # what the commands are: effort (joint torques, N m) or voltage
                                  # (the DC motors of eqs. 33-34, motor.*; V)
    motor:
      Jm: [0.0001, 0.0001]        # rotor inertia J_m per joint (kg m^2), eq. 33
      Bm: [0.0001, 0.0001]        # rotor viscous friction B_m (N m s/rad), eq. 33
      Km: [0.05, 0.05]            # torque and back-EMF constant K_m (N m/A = V s/rad), eq. 33
      Ra: [2.0, 2.0]              # armature resistance R_a (ohm), eq. 33
      r: [0.2, 0.2]               # gear ratio r, link angle / motor angle, eq. 33
      v_max: 12.0                 # supply voltage limit, every joint (V)
    # plant
    mode: lockstep                # lockstep: one step per command, publishes /clock; realtime: a
                                  # wall-clock timer (a late tick takes the steps it missed)
    rate_hz: 1000.0               # integration and publication rate (Hz)
    substeps: 1                   # RK4 steps per control step (torque held over the step); the
                                  # step must be stable on the arm (a refusal says how many would
                                  # do) and, in realtime, take at most half a period
    initial_position: [0.0, 0.0]  # q at start and on ~/reset (rad); a URDF arm's home pose by
                                  # default
    initial_velocity: [0.0, 0.0]  # q' at start and on ~/reset (rad/s)
    command_timeout: 0.1          # realtime: a command older than this is replaced by zero torque
                                  # (s)
    deadzone: [0.0, 0.0]          # actuator dead-zone width per joint, in the commands' unit
    backlash:
      gap: [0.0, 0.0]             # total play between actuator and link per joint (rad); 0: a
                                  # rigid gear
      stiffness: 100.0            # stiffness of the gear contact (N m/rad)
      damping: 0.3                # damping of the gear contact (N m s/rad)
      inertia: 0.001              # inertia on the actuator side of the gap, at the joint (kg m^2);
                                  # a motor adds J_m / r^2
    publish_robot_description: false  # publish the URDF of the arm simulated on robot_description
                                  # (std_msgs/String, transient local, as robot_state_publisher
                                  # does), for nodes with robot: topic and RViz, without
                                  # robot_state_publisher
    joint_limits: false           # hold each joint within its URDF's <limit lower upper> by a
                                  # stiff, damped stop, and log a joint at its limit
    sensor:
      resolution: 0.0             # encoder resolution: published q rounded to it (rad); 0: exact
      position_noise: 0.0         # standard deviation of the noise on published q (rad)
      velocity_noise: 0.0         # standard deviation of the noise on published q' (rad/s)
      seed: 0                     # seed of the sensor noise (same seed, same noise)
    lockstep_listeners: 1         # lockstep: joint_states subscribers (controller, recorder,
                                  # probe) to wait for before the first state, so none misses it (2
                                  # with a recorder)
    lockstep_timeout: 0.0         # lockstep: 0, a state waits for its command however long it
                                  # takes (a slow controller changes nothing); above 0 (an opt-in),
                                  # a state with no command within this wall time is stepped under
                                  # zero torque (s)
    # controller
    type: pd                      # control law: pd (eq. 35), pid (eq. 39), pdg (eq. 40), ctc (eqs.
                                  # 42, 47)
    torque_limit: 1.18            # effort commands are clipped to +-torque_limit (N m; N on a
                                  # prismatic joint), at most arm.tau_max (one per joint on a URDF
                                  # arm, arm.tau_max by default); voltage commands to +-motor.v_max
    state_timeout: 0.5            # no joint_states for this long (wall time): publish zero torque
                                  # once and wait; a state stamped this long after the last starts
                                  # the integrators again (s)
    max_stamp_jump: 1.0           # a joint_states stamp further ahead of the last one, or behind
                                  # it, is answered provisionally: an outlier unless the next state
                                  # goes on from it (s)
    bumpless: false               # a new law or new gains take over with the integrator (pid, ctc)
                                  # set so that the first command equals the old law's; false:
                                  # integrators at zero
    pd:
      zeta: [1.0, 1.0]            # damping ratio per joint, eq. 38
      wn: [12.0, 12.0]            # natural frequency per joint (rad/s), eq. 38
      Jp: [0.0263, 0.0236]        # inertia seen by each joint (kg m^2), eq. 34; on a URDF arm the
                                  # diagonal of D at its home pose by default
      B: 0.0                      # joint model damping B (N m s/rad), eq. 34
      K: 1.0                      # joint model input gain K, eq. 34 (r Km / Ra with a motor); the
                                  # source's K = 1, B = 0, zeta = 1, wn = 12 give Kp = (3.7872,
                                  # 3.3984), Kd = (0.6312, 0.5664)
    pid:
      ki: [4.0, 4.0]              # integral gains Ki (N m/(rad s)), eq. 39
    ctc:
      poles: [-4.0, -4.0, -9.0, -9.0]  # closed-loop poles of A - B K, eq. 46 (real, negative);
                                  # source 7.3: K = [[36, 0, 13, 0], [0, 36, 0, 13]]
      ki: [0.6, 0.6]              # outer-loop integral gains Ki, eq. 47, source 7.3
    antiwindup: conditional_integration  # integrator anti-windup of pid and ctc
    action_monitor_rate: 20.0     # FollowJointTrajectory feedback rate, in the states' time (Hz)
    constraints:
      trajectory: [0.0, 0.0]      # path tolerance on each joint's position error while a goal runs
                                  # (rad), as joint_trajectory_controller's
                                  # constraints.<joint>.trajectory; 0: none
      goal: [0.0, 0.0]            # goal tolerance on each joint's position error from the last
                                  # point on (rad), as constraints.<joint>.goal; 0: none
      stopped_velocity_tolerance: 0.01  # goal tolerance on every joint's velocity error from the
                                  # last point on (rad/s); 0: none
      goal_time: 0.0              # time after the last point for the goal tolerances to be met
                                  # before the goal is aborted (s); 0: no limit
    # reference
    kind: step                    # reference: step, sine, waypoints or trajectory
                                  # (trajectory.file)
    step:
      target: [1.0, 1.0]          # step target q_d (rad); on a URDF arm 1 rad (1 m) from its home
                                  # pose by default, kept a tenth of each range inside its limits
    sine:
      amplitude: [1.0, 1.0]       # A of q_d = A sin(w t + phi) + offset (rad); on a URDF arm 1 rad
                                  # by default, less where home is nearer its limits less a tenth
                                  # of the range
      omega: [1.0, 1.0]           # w (rad/s)
      phase: [0.0, 0.0]           # phi (rad)
      offset: [0.0, 0.0]          # offset (rad); a URDF arm's home pose by default
      duration: 60.0              # length of the published sine trajectory (s); at most
                                  # reference.MAX_POINTS points of sine.dt
      dt: 0.01                    # spacing of the published sine points (s); with their velocities
                                  # and accelerations the controller interpolates quintically
    waypoints:
      times: [2.0, 4.0]           # time_from_start of each waypoint (s), strictly increasing, at
                                  # most reference.MAX_POINTS of them
      positions: [1.0, 1.0, 0.0, 0.0]  # waypoint positions, one row of joint values per time
                                  # (rad); on a URDF arm the step target, then home, by default
    trajectory:
      file: ''                    # a JointTrajectory as YAML, in the form ros2 topic pub takes
                                  # (joint_names, points with positions, velocities, accelerations,
                                  # effort, time_from_start), published as it is
    # recorder
    topics: [joint_states, effort_controller/commands, joint_trajectory, controller/reference,
             controller/error]    # topics to record
    output_dir: runs              # directory the bag is written in
    bag_name: ''                  # name of the bag directory; empty: arm_control_<date>_<time>
    # plant and controller
    diagnostics:
      period: 1.0                 # time between two reports on /diagnostics (s, steady clock: in
                                  # lockstep under sim time too)
      missed_periods:
        warn: 0.01                # [plant] /diagnostics: WARN when the share of the periods a
                                  # realtime plant missed (its late ticks took their steps) is
                                  # above this
        error: 0.1                # [plant] /diagnostics: ERROR when the share of the periods a
                                  # realtime plant missed (its late ticks took their steps) is
                                  # above this
      missed_commands:
        warn: 0.0                 # [plant] /diagnostics: WARN when the share of steps taken with
                                  # zero torque for want of a command (lockstep misses; realtime:
                                  # after command_timeout) is above this
        error: 0.5                # [plant] /diagnostics: ERROR when the share of steps taken with
                                  # zero torque for want of a command (lockstep misses; realtime:
                                  # after command_timeout) is above this
      refused_commands:
        warn: 0.0                 # [plant] /diagnostics: WARN when the share of the commands
                                  # received that were refused is above this
        error: 0.1                # [plant] /diagnostics: ERROR when the share of the commands
                                  # received that were refused is above this
      update_time:
        warn: 0.0005              # [controller] /diagnostics: WARN when the mean time the control
                                  # step takes (s; the law and the stream rules, not the messages)
                                  # is above this
        error: 0.001              # [controller] /diagnostics: ERROR when the mean time the control
                                  # step takes (s; the law and the stream rules, not the messages)
                                  # is above this
      saturation:
        warn: 0.5                 # [controller] /diagnostics: WARN when the share of commands the
                                  # limit clipped is above this
        error: 0.9                # [controller] /diagnostics: ERROR when the share of commands the
                                  # limit clipped is above this
      frozen_integrators:
        warn: 0.5                 # [controller] /diagnostics: WARN when the share of pid's or
                                  # ctc's updates in which the anti-windup froze a joint's integral
                                  # is above this
        error: 0.9                # [controller] /diagnostics: ERROR when the share of pid's or
                                  # ctc's updates in which the anti-windup froze a joint's integral
                                  # is above this
      refused_states:
        warn: 0.0                 # [controller] /diagnostics: WARN when the share of joint_states
                                  # refused (malformed, or a stamp repeated) is above this
        error: 0.1                # [controller] /diagnostics: ERROR when the share of joint_states
                                  # refused (malformed, or a stamp repeated) is above this
      refused_trajectories:
        warn: 0                   # [controller] /diagnostics: WARN when the number of trajectories
                                  # refused in the window is above this
        error: 2                  # [controller] /diagnostics: ERROR when the number of
                                  # trajectories refused in the window is above this
      state_age:
        warn: 0.05                # [controller] /diagnostics: WARN when the states' mean age when
                                  # handled (s since their publication), or the time since the last
                                  # one is above this
        error: 0.5                # [controller] /diagnostics: ERROR when the states' mean age when
                                  # handled (s since their publication), or the time since the last
                                  # one is above this

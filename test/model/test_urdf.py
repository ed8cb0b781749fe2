"""
The Pinocchio model of a URDF, with the closed form of the source's arm as its oracle.

On the URDF `ArmModel.urdf()` prints, to 1e-12; URDFs as they come (trees, fixed and mimic
joints, vendor files) load or are refused with one clear line.
"""

import numpy as np
import pytest

from arm_control.sim import arm_plant, simulate
from arm_control.control import independent_joint
from arm_control import robots
from arm_control.model.closed_form import ArmModel
from arm_control.model.motor import Motor
from arm_control.reference.signals import Sine, Step
from arm_control.model.urdf_xml import UrdfError
from arm_control.model.urdf import UrdfModel
from support import GRIPPER, random_model

CLOSED_FORMS = {'source': ArmModel(), 'random1': random_model(1), 'random2': random_model(2),
                'heavy_friction': ArmModel(b=(0.5, 0.3), fc=(0.08, 0.05), I=(1e-3, 4e-3))}


def states(count, n, seed, scale=3.0):
    """`count` random (q, q', tau or q'') rows of n joints."""
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (count, n)), rng.uniform(-scale, scale, (count, n)),
            rng.uniform(-scale, scale, (count, n)))


@pytest.mark.parametrize('name', CLOSED_FORMS)
def test_pinocchio_equals_the_closed_form_on_the_printed_urdf(name):
    """
    Match the closed form with the printed URDF's D, C q', G, F and both dynamics.

    At 200 random states to 1e-12 (relative, absolute near 0; friction from <dynamics>, one
    angle per continuous joint).
    """
    closed = CLOSED_FORMS[name]
    model = UrdfModel(closed.urdf())
    assert model.n == 2 and model.joint_types == ('continuous', 'continuous')
    for q, dq, tau in zip(*states(200, 2, seed=hash(name) % 1000)):
        for what, a, b in (('D', closed.D(q), model.D(q)), ('C', closed.C(q, dq), model.C(q, dq)),
                           ('Cdq', closed.Cdq(q, dq), model.Cdq(q, dq)),
                           ('G', closed.G(q), model.G(q)), ('F', closed.F(dq), model.F(dq)),
                           ('forward', closed.forward_dynamics(q, dq, tau),
                            model.forward_dynamics(q, dq, tau)),
                           ('inverse', closed.inverse_dynamics(q, dq, tau),
                            model.inverse_dynamics(q, dq, tau))):
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12,
                                       err_msg=f'{what} at {q}, {dq}')
    np.testing.assert_array_equal(model.tau_max, [closed.tau_max] * 2)
    np.testing.assert_array_equal(model.position_limits, closed.position_limits)


def test_the_shipped_source_arm_is_the_printed_urdf():
    """Ship as robots' source_2dof.urdf what `ArmModel().urdf()` prints, plus its comment."""
    text = robots.urdf('source_2dof')
    start, end = text.index('<!--'), text.index('-->') + len('-->\n')
    assert text[:start] + text[end:] == ArmModel().urdf()


def test_plant_runs_either_model_alike():
    """
    Run PD+G on a sine with the closed form and with Pinocchio's model of its URDF alike.

    The same plant and law code: the runs agree to 1e-9.
    """
    closed = ArmModel()
    runs = [simulate.simulate(arm_plant.Plant(model, (0.3, -0.2)),
                              independent_joint.PDG([3.7872, 3.3984], [0.6312, 0.5664], model),
                              Sine([1.0, 1.0], [1.0, 1.0]), 2.0)
            for model in (closed, UrdfModel(closed.urdf()))]
    for name in ('q', 'dq', 'tau_command', 'tau'):
        np.testing.assert_allclose(getattr(runs[1], name), getattr(runs[0], name), rtol=0,
                                   atol=1e-9)
    assert np.ptp(runs[0].q) > 1.0    # the arm moved


def add_to(urdf, xml):
    """Add `xml` to the URDF text before </robot>."""
    return urdf.replace('</robot>', xml + '</robot>')


def test_fixed_joints_are_merged_into_their_parent():
    """
    Match the closed form's payload with a point mass on a link fixed at link 2's tip.

    with_payload at the same point gives the same arm.
    """
    mass = 0.25
    payload = ArmModel().with_payload(mass)
    fixed = UrdfModel(add_to(ArmModel().urdf(), f'''
  <link name="tool"><inertial><mass value="{mass}"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="tool_joint" type="fixed"><parent link="link2"/><child link="tool"/>
    <origin xyz="0.1 0 0"/></joint>
'''))
    carried = UrdfModel(ArmModel().urdf()).with_payload(mass, 'link2', (0.1, 0.0, 0.0))
    assert fixed.n == 2
    for q, dq, tau in zip(*states(50, 2, seed=3)):
        for model in (fixed, carried):
            np.testing.assert_allclose(model.D(q), payload.D(q), rtol=0, atol=1e-12)
            np.testing.assert_allclose(model.G(q), payload.G(q), rtol=0, atol=1e-12)
            np.testing.assert_allclose(model.forward_dynamics(q, dq, tau),
                                       payload.forward_dynamics(q, dq, tau), rtol=0, atol=1e-12)


def test_a_continuous_joint_takes_one_angle():
    """
    Take q and q + 2 pi as the same pose of a continuous joint.

    A revolute joint's limits are the URDF's, a continuous joint has none.
    """
    model = UrdfModel(ArmModel().urdf())
    q = np.array([0.4, -1.1])
    np.testing.assert_allclose(model.G(q + 2 * np.pi), model.G(q), atol=1e-12)
    np.testing.assert_allclose(model.D(q + [0, 2 * np.pi]), model.D(q), atol=1e-12)
    planar = robots.load('planar_3dof')
    np.testing.assert_array_equal(planar.position_limits, [[-0.5, -2.5, -2.5],
                                                           [3.6416, 2.5, 2.5]])


def test_variants_of_the_arm():
    """
    Make the variants of a URDF arm as the closed form makes its own.

    with_mass_scale scales D and G; with_friction replaces b and fc; with_torque_limits the
    limits the plant clips to; with_rotor adds Jr to D's diagonal, as Motor.arm does for the
    closed form.
    """
    model = robots.load('planar_3dof')
    q, dq, _ = states(1, 3, seed=4)
    q, dq = q[0], dq[0]
    heavy = model.with_mass_scale(1.1)
    np.testing.assert_allclose(heavy.D(q), 1.1 * model.D(q), rtol=1e-13)
    np.testing.assert_allclose(heavy.G(q), 1.1 * model.G(q), rtol=1e-13)
    np.testing.assert_array_equal(heavy.b, model.b)
    free = model.with_friction(b=np.zeros(3), fc=[0.1, 0.0, 0.2])
    np.testing.assert_allclose(free.F(dq), [0.1, 0.0, 0.2] * np.sign(dq))
    np.testing.assert_allclose(model.F(dq), model.b * dq)
    limited = model.with_torque_limits([2.0, 1.0, 0.5])
    np.testing.assert_array_equal(arm_plant.Plant(limited).step(np.full(3, 9.0), 1e-3),
                                  [2.0, 1.0, 0.5])
    np.testing.assert_array_equal(model.tau_max, [10.0, 4.0, 1.0])    # the arm is unchanged
    motor = Motor()
    geared = motor.arm(model)
    np.testing.assert_allclose(geared.D(q), model.D(q) + motor.Jr * np.eye(3), rtol=1e-13)
    np.testing.assert_allclose(geared.b, model.b + motor.Br + motor.emf)
    closed = motor.arm(ArmModel())
    np.testing.assert_allclose(motor.arm(UrdfModel(ArmModel().urdf())).D(q[:2]),
                               closed.D(q[:2]), atol=1e-12)


def test_a_gripper_branch_runs():
    """
    Simulate an arm with two fingers (a tree).

    Three joints in Pinocchio's order, the fingers' limits and friction as the URDF gives them;
    PD+G holds the arm up and the fingers open.
    """
    model = UrdfModel(GRIPPER.replace('MIMIC', ''))
    assert model.joint_names == ('shoulder', 'left', 'right')
    assert model.joint_types == ('revolute', 'prismatic', 'prismatic')
    np.testing.assert_array_equal(model.tau_max, [20, 5, 5])
    np.testing.assert_array_equal(model.b, [0.1, 0.3, 0.2])
    np.testing.assert_array_equal(model.fc, [0.0, 0.1, 0.05])
    target, Kp = np.array([0.8, 0.02, 0.01]), np.array([50.0, 40.0, 40.0])
    law = independent_joint.PDG(Kp, [5.0, 3.0, 3.0], model)
    run = simulate.simulate(arm_plant.Plant(model), law, Step(target), 3.0)
    # a finger stops where its Coulomb friction holds it: within fc / Kp of its target
    assert np.all(np.abs(run.e[-1]) <= model.fc / Kp + 1e-6)
    assert np.all(np.abs(run.dq[-1]) < 1e-6) and np.all(run.q[-1] > 0.5 * target)


def mimic_model(multiplier, offset):
    """Make the gripper with its right finger following the left one."""
    return UrdfModel(GRIPPER.replace('MIMIC', f'<mimic joint="left" multiplier="{multiplier}" '
                                              f'offset="{offset}"/>'))


@pytest.mark.parametrize('multiplier, offset', [(1.0, 0.0), (-0.5, 0.01)])
def test_a_mimic_joint_is_followed(multiplier, offset):
    """
    Follow a mimic joint through its Jacobian.

    With the right finger mimicking the left, the model has the two other joints, and its
    D, G, C q' are those of the free gripper through the mimic's Jacobian J (q_right =
    k q_left + offset): J^T D J, J^T G, J^T C q'; the mimic's friction acts through k and its
    limits bound the left finger; the forward and inverse dynamics agree.
    """
    model, free = mimic_model(multiplier, offset), UrdfModel(GRIPPER.replace('MIMIC', ''))
    assert model.joint_names == ('shoulder', 'left') and model.n == 2
    assert model.mimic == (('right', 'left', multiplier, offset),)
    k = multiplier
    J = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, k]])
    np.testing.assert_allclose(model.b, [0.1, 0.3 + k * k * 0.2])
    np.testing.assert_allclose(model.fc, [0.0, 0.1 + abs(k) * 0.05])
    bounds = sorted(((0.0 - offset) / k, (0.03 - offset) / k))
    np.testing.assert_allclose(model.position_limits[0], [-2.0, max(0.0, bounds[0])])
    np.testing.assert_allclose(model.position_limits[1], [2.0, min(0.03, bounds[1])])
    for q, dq, tau in zip(*states(20, 2, seed=5, scale=1.0)):
        full, dfull = J @ q + [0, 0, offset], J @ dq
        np.testing.assert_allclose(model.D(q), J.T @ free.D(full) @ J, atol=1e-12)
        np.testing.assert_allclose(model.G(q), J.T @ free.G(full), atol=1e-12)
        np.testing.assert_allclose(model.Cdq(q, dq), J.T @ free.Cdq(full, dfull), atol=1e-12)
        ddq = model.forward_dynamics(q, dq, tau)
        np.testing.assert_allclose(model.inverse_dynamics(q, dq, ddq), tau, atol=1e-10)
    # a diverged state gives NaN, as the models without mimic joints answer it
    assert np.all(np.isnan(model.forward_dynamics(np.full(2, np.nan), dq, tau)))


VENDOR = '''<?xml version="1.0" encoding="utf-8"?>
<!-- =================================================================================== -->
<!-- |    This document was autogenerated by xacro from arm.urdf.xacro                  | -->
<!-- |    EDITING THIS FILE BY HAND IS NOT RECOMMENDED                                 | -->
<!-- =================================================================================== -->
<robot name="vendor_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="world"/>
  <link name="base_link">
    <visual><geometry><mesh filename="package://vendor_description/meshes/base.dae"/>
      </geometry><material name="grey"/></visual>
    <collision><geometry><mesh filename="package://vendor_description/meshes/base.stl"
      scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="base_link"/>
  </joint>
  LINKS
  <transmission name="trans1"><type>transmission_interface/SimpleTransmission</type>
    <joint name="joint1"><hardwareInterface>hardware_interface/EffortJointInterface
    </hardwareInterface></joint>
    <actuator name="motor1"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="link1"><material>Gazebo/Grey</material></gazebo>
  <ros2_control name="vendor" type="system"><hardware><plugin>mock_components/GenericSystem
    </plugin></hardware><joint name="joint1"><command_interface name="effort"/>
    <state_interface name="position"/></joint></ros2_control>
</robot>
'''


def vendor_links():
    """Hang the printed 2-DOF arm's links and joints below `base_link` (the ones of VENDOR)."""
    text = ArmModel().urdf()
    return text[text.index('<link name="link1">'):text.index('</robot>')]


def test_a_vendor_urdf_loads_as_it_is():
    """
    Load xacro output as it is, its dynamics those of its links and joints alone.

    With package:// meshes, materials, transmissions, gazebo and ros2_control tags.
    """
    model = UrdfModel(VENDOR.replace('LINKS', vendor_links()))
    plain = UrdfModel(ArmModel().urdf())
    assert model.joint_names == plain.joint_names
    for q, dq, tau in zip(*states(20, 2, seed=6)):
        np.testing.assert_allclose(model.forward_dynamics(q, dq, tau),
                                   plain.forward_dynamics(q, dq, tau), rtol=0, atol=1e-12)


FLOATING = '''<robot name="mobile"><link name="world"/><link name="body"><inertial>
  <mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="base_free" type="floating"><parent link="world"/><child link="body"/></joint>
</robot>'''


@pytest.mark.parametrize('text, words', [
    (FLOATING, ["'base_free'", 'floating', 'fixed base']),
    (FLOATING.replace('floating', 'planar'), ["'base_free'", 'planar']),
    (ArmModel().urdf().replace('</joint>', '</joint', 1), ['not well-formed XML', 'line 26']),
    ('', ['not well-formed XML']),
    ('<sdf version="1.6"/>', ['<sdf>', '<robot>']),
    (ArmModel().urdf().replace('link="link1"/>\n    <origin', 'link="link9"/>\n    <origin'),
     ['link9', 'not found']),
    (ArmModel().urdf().replace('type="continuous"', 'type="revolute"', 1).replace(
        '<limit effort="1.18" velocity="100.0"/>', '', 1), ['joint1', 'REVOLUTE', 'limits']),
    (ArmModel().urdf().replace('effort="1.18"', 'effort="0"', 1), ["'joint1'", 'effort']),
    (GRIPPER.replace('MIMIC', '<mimic joint="thumb"/>'), ['mimic', 'kinematic tree']),
    ('<robot name="empty"><link name="base_link"/></robot>', ['no moving joint']),
], ids=['floating', 'planar', 'malformed', 'empty', 'not-urdf', 'missing-link',
        'revolute-without-limits', 'effort-0', 'mimic-of-nothing', 'no-joint'])
def test_unusable_urdfs_are_refused_in_one_line(text, words, capfd):
    """
    Refuse a URDF the package cannot simulate with UrdfError (a ValueError) in one line.

    The line names the cause; urdfdom's own log on stderr is not let through.
    """
    with pytest.raises(UrdfError) as err:
        UrdfModel(text, source='robot_description')
    message = str(err.value)
    assert isinstance(err.value, ValueError) and '\n' not in message
    assert message.startswith('robot_description: ')
    for word in words:
        assert word in message
    assert capfd.readouterr().err == ''


def test_files_and_names_of_robots():
    """
    Load a shipped arm's name or a URDF file's path with robots.load.

    Anything else is refused in one line naming the arms.
    """
    assert isinstance(robots.load('source_2dof'), ArmModel)
    assert robots.load('ur5_like').n == 6
    with pytest.raises(UrdfError, match='neither a shipped arm.*ur5_like'):
        robots.load('ur6')
    with pytest.raises(UrdfError, match='not well-formed XML'):
        UrdfModel.from_file(__file__)


def test_states_of_the_wrong_shape_are_refused():
    """The model takes one state of n joints: a batch or a wrong length is a ValueError."""
    model = robots.load('planar_3dof')
    with pytest.raises(ValueError, match=r'shape \(3,\)'):
        model.forward_dynamics(np.zeros((4, 3)), np.zeros((4, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r'shape \(3,\)'):
        model.G(np.zeros(2))
    with pytest.raises(ValueError, match=r'shape \(3,\)'):
        arm_plant.Plant(model, np.zeros((4, 3)))
    plant = arm_plant.Plant(model)      # checked once: its steps call the model unchecked
    with pytest.raises(ValueError):     # a batch of commands, not a Pinocchio ArgumentError
        plant.step(np.zeros((4, 3)), 1e-3)

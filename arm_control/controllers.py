"""
Build the control law from the controller's parameters, and check it.

The law's gains are designed (eqs. 38, 46-47), its closed loop checked stable and linear
within its command limit.
"""

import itertools

import numpy as np

from . import computed_torque, control_laws, ctc_design, design, reference
from .plants import build_model, build_motor
from .param_table import TYPES
from .units import efforts


def command_limit(p):
    """
    Give the controller's bound on its commands.

    Parameters
    ----------
    p : param_schema.Params
        The controller's parameters (command_interface, torque_limit, motor.v_max).

    Returns
    -------
    float or ndarray, shape (n,)
        torque_limit (N m; an array of one per joint on a URDF arm) with effort commands, or
        motor.v_max (V) with voltage commands.

    """
    if p.command_interface == 'voltage':
        return p.motor.v_max
    limit = p.torque_limit
    return np.array(limit, float) if isinstance(limit, list) else limit


def joint_design(p):
    """
    Give (Jp, B, K) of eq. 34 for eq. 38's design of the PD gains.

    Parameters
    ----------
    p : param_schema.Params
        The controller's parameters (command_interface, pd.Jp, pd.B, pd.K, motor.*).

    Returns
    -------
    Jp : ndarray
        Inertia each joint presents (kg m^2): pd.Jp, or with voltage commands the motor's
        (`Motor.joint_model` of pd.Jp and pd.B).
    B : float or ndarray
        Damping (N m s/rad): pd.B, or the motor's.
    K : float or ndarray
        Input gain: pd.K with effort commands; the motor's (N m/V) with voltage commands,
        where pd.K is not used.

    """
    motor = build_motor(p)
    if motor is None:
        return np.asarray(p.pd.Jp, float), p.pd.B, p.pd.K
    return motor.joint_model(p.pd.Jp, p.pd.B)


def controller_model(p, model):
    """
    Give the arm as CTC and PD+G see it, and the joint torque per unit of command.

    Parameters
    ----------
    p : param_schema.Params
        The controller's parameters (command_interface, motor.*).
    model : model.ArmModel or urdf_model.UrdfModel
        The controller's model of the arm (`plants.build_model`).

    Returns
    -------
    model : model.ArmModel or urdf_model.UrdfModel
        The arm itself with effort commands; with voltage commands, with the motor's rotor
        inertia and damping (`Motor.arm`).
    gain : float or ndarray
        1 with effort commands; the motor's joint torque per volt (N m/V) with voltage.

    """
    motor = build_motor(p)
    return (model, 1.0) if motor is None else (motor.arm(model), motor.gain)


# The smallest error (rad) and error rate (rad/s) at which a law's command may reach its limit:
# a design that saturates below it is a relay for every error the source's figures show
# (0.01-0.05 rad), its gains beyond what the limit lets it use.
LINEAR_RANGE = 1e-3
_GAINS = {'ctc': 'ctc.poles'}   # what sets each law's gains; eq. 38's pd.* for the others


def check_controller(p):
    """
    Check the controller's parameters as a whole.

    Its torque limit (with effort commands) must be within the arm's, and every law (so a
    later switch of type cannot fail) designed, stable, and linear over LINEAR_RANGE.

    Parameters
    ----------
    p : param_schema.Params
        The controller's parameters.

    Raises
    ------
    ValueError
        A torque_limit above arm.tau_max, or a law unstable or saturating within LINEAR_RANGE
        (`design.UnstableDesign`), naming the parameters.

    """
    model = build_model(p)
    over = np.asarray(p.torque_limit) > np.asarray(p.arm.tau_max)
    if p.command_interface == 'effort' and over.any():
        at = f' on {p.joints[int(np.argmax(over))]}' if over.ndim else ''
        raise ValueError(f'torque_limit: {efforts(p.torque_limit, model)} is above the arm\'s '
                         f'actuator limit arm.tau_max = {efforts(p.arm.tau_max, model)}{at}')
    for kind in TYPES:
        law = build_law(p.replace({'type': kind}), model)
        _check_linear_range(law, command_limit(p), f'{kind.upper()} ('
                            f'{_GAINS.get(kind, "pd.wn, pd.zeta, pd.Jp, pd.B, pd.K")})')


def _check_linear_range(law, limit, what):
    """
    Refuse a law whose command would saturate within LINEAR_RANGE of the reference.

    The law is refused if its command on a joint moves by more than that joint's `limit` (a
    scalar or one per joint) for an error (or error rate) of LINEAR_RANGE on one joint,
    measured on the law itself at rest at q = 0.
    """
    n = len(np.atleast_1d(law.Kp if hasattr(law, 'Kp') else law.Ki))
    zero, limit = np.zeros(n), np.broadcast_to(limit, (n,))

    def command(e, de):
        law.reset()
        return np.asarray(law.update(0.0, zero, zero, reference.Sample(e, de, zero)))

    rest = command(zero, zero)
    for j, unit in itertools.product(range(n), ('rad', 'rad/s')):
        error = LINEAR_RANGE * np.eye(n)[j]
        moved = np.abs((command(error, zero) if unit == 'rad' else command(zero, error)) - rest)
        worst = int(np.argmax(np.where(moved <= limit, -np.inf, moved / limit)))
        if not moved[worst] <= limit[worst]:
            on = f' on joint {worst + 1}' if worst != j else ''
            raise design.UnstableDesign(
                f'{what}: an error of {LINEAR_RANGE:g} {unit} on joint {j + 1} moves its command'
                f'{on} by {moved[worst]:.4g}, more than the limit {limit[worst]:g}: its gains '
                f'are beyond what the limit lets it use')


def build_law(p, model):
    """
    Build the control law selected by `type`, its gains designed, its closed loop checked.

    PD, PID and PD+G take eq. 38's gains from pd.wn and pd.zeta (`joint_design`); CTC takes
    its state feedback from ctc.poles.

    Parameters
    ----------
    p : param_schema.Params
        The controller's parameters (type, antiwindup, pd.*, pid.ki, ctc.*, the limit's).
    model : model.ArmModel or urdf_model.UrdfModel
        The controller's model of the arm (`plants.build_model`).

    Returns
    -------
    control_laws.PD, control_laws.PID, control_laws.PDG or computed_torque.CTC
        The law.

    Raises
    ------
    design.UnstableDesign
        A closed loop not stable (a ValueError), naming the offending poles.

    """
    kind, limit, aw = p.type, command_limit(p), p.antiwindup
    model, gain = controller_model(p, model)
    if kind == 'ctc':
        K = ctc_design.ctc_state_feedback(p.ctc.poles)
        design.check_stable(ctc_design.ctc_poles(K, p.ctc.ki),
                            'CTC with its integrator (ctc.poles, ctc.ki)')
        return computed_torque.CTC(model, K, p.ctc.ki, limit, aw, gain)
    Jp, B, K = joint_design(p)
    Kp, Kd = design.pd_gains(p.pd.zeta, p.pd.wn, Jp, B, K)
    Ki = p.pid.ki if kind == 'pid' else None
    for i, poles in enumerate(design.independent_joint_poles(Kp, Kd, Jp, B, K, Ki)):
        design.check_stable(poles, f'{kind.upper()} on joint {i + 1} (pd.*, pid.ki)')
    if kind == 'pid':
        return control_laws.PID(Kp, Kd, Ki, limit, aw)
    return control_laws.PDG(Kp, Kd, model, gain) if kind == 'pdg' else control_laws.PD(Kp, Kd)

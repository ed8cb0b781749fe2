"""
The control laws of the source's sections 5 and 6 and their gain design.

Layer 1: imports `model` only. `independent_joint` holds PD, PID and PD + gravity (eqs. 35,
39, 40), `computed_torque` CTC (eqs. 42, 47), `integral` their integrator and its anti-windup,
`saturation` the command limit, `design` and `ctc_design` the gains (eqs. 38, 46-48) and the
stability every design passes, `placement` python-control's pole placement in a process of
its own.
"""

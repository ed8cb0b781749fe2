"""
The simulated arm and the closed loop run offline.

Layer 2: imports `model`, `control` and `reference`. `arm_plant` is the plant (its state, its
command held over a step, its effects), `rk4` its integrator (eq. 30), `effects` the dead-zone,
backlash, joint stops and sensor, `step_check` the check that its RK4 step is stable on the arm
(`linearize` the modes it checks), `simulate` the closed loop of a law and a plant.
"""

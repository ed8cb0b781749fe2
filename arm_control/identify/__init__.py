"""
The arm's dynamic parameters identified from its runs (docs/identification.md).

`regressor` (Pinocchio's joint-torque regressor with a viscous and a Coulomb column per joint),
`base` (the identifiable combinations, found numerically), `derivatives` (q' and q'' from the
recorded positions, by a zero-phase filter), `estimate` (least squares, relative standard
deviations, held-out prediction), `fourier` (the excitation's finite Fourier series) and
`excitation` (its coefficients chosen for a well-conditioned regressor).
"""

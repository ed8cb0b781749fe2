"""
The arm's dynamics: D(q) q'' + C(q, q') q' + F(q') + G(q) = tau, and what drives it.

Layer 0: imports nothing of arm_control's from outside this package. `closed_form` is the
source's two-link arm (and batches of it), `urdf` any fixed-base arm from its URDF through
Pinocchio (`urdf_xml` the checks of its XML), `motor` the DC motor behind a gear (eqs. 33-34),
`stiction` Karnopp's friction, `units` a joint's effort unit, `arrays` the batch rules of every
layer above.
"""

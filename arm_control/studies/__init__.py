"""
Runs and what they show: the source's section 7, tuning, switching, effects, reports.

Layer 7: imports the layers below. `offline` runs the closed loop from the nodes' parameters,
`analysis` measures a run as section 7 does, `plots` draws it, `scenarios` names the runs,
`tune`, `switching` and `report` are the studies and their tables. `identification` runs the
steps of identifying an arm from its bags, `identify_loop` closes the loop on the model found.
"""

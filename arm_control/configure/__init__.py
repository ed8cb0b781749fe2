"""
From a node's parameters to what they describe: the arm, the plant, the law, the reference.

Layer 4: imports the layers below. `arms` finds the arm the parameters name and its defaults,
`builders` builds the plant, the law and the reference, and `validation` completes, checks and
changes a node's values.
"""

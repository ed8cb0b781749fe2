"""
The parameters of every node: what a parameter is, the one table, params files, the docs.

Layer 3: imports `model`, `control` and `robots`, for the names and defaults the table holds.
`schema` declares what a parameter is and holds a node's values (`Params`), `declarations` is
every node's table, `files` reads ROS 2 params files as rcl does, and `docs` (with `markdown`
and `yaml_text`) writes docs/parameters.md and config/arm.yaml from the table (`make docs`).
"""

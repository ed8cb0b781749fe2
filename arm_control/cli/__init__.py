"""
The `arm-control` command line.

Layer 9: imports the layers below. `command_line` parses the command line, `commands` runs the
arm (simulate, compare, analyze, urdf), `study_commands` the studies (demo, tune, switch,
effects), `identify_commands` excite, identify and identify-loop; `progress` shows how far a
long run has got.
"""

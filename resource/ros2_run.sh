#!/usr/bin/env -S --block-signal=INT,TERM /bin/sh
# What `ros2 run arm_control <name>` and `ros2 launch` start, as lib/arm_control/<name>: the
# executable <name> of bin/ in the same prefix, with SIGINT and SIGTERM blocked (by env, GNU
# coreutils 8.31 or later) until it handles them (arm_control.executables), so that a Ctrl-C
# during Python's start-up stops it quietly instead of killing it. The same file for every name.
exec "${0%/*}/../../bin/${0##*/}" "$@"

#!/bin/sh
# Run a command with a /dev/shm of its own: a tmpfs in a private mount namespace. Fast DDS keeps
# its shared-memory ports in /dev/shm; a port file left empty by a process killed while creating
# it makes every later participant that opens that port wait forever in create_node, unkillable
# by SIGINT or SIGTERM (eProsima/Fast-DDS#1144). Under this wrapper no file that another
# process on the machine left behind can reach the command, and the command's own files vanish
# with it. `make test` and `make soak` run under it. Where the kernel refuses the namespace, the
# command runs with the machine's /dev/shm, and a warning says so.
#
#     tools/own_shm.sh COMMAND [ARG...]
for opts in --mount "--mount --map-root-user"; do
    if unshare $opts mount -t tmpfs tmpfs /dev/shm 2>/dev/null; then
        exec unshare $opts sh -c 'mount -t tmpfs -o mode=1777 tmpfs /dev/shm && exec "$@"' \
            own_shm "$@"
    fi
done
echo "own_shm: no mount namespace here (unshare refused); using the machine's /dev/shm" >&2
exec "$@"

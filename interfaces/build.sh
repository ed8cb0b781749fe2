#!/usr/bin/env bash
# Build the partial control_msgs of interfaces/control_msgs into a venv's prefix (make setup).
#
#   bash interfaces/build.sh VENV
#
# No control_msgs wheel exists, so its four interfaces that arm_control uses are generated here
# with the rosidl wheels of requirements.txt, the machine's cmake and its C/C++ compiler, out of
# the source tree in VENV/build/control_msgs, and installed into VENV: `from control_msgs.action
# import FollowJointTrajectory` then works in VENV/bin/python with no environment set.
# Where a complete control_msgs (a ROS install's) is already importable, nothing is built.
# VENV/.control_msgs lists the files installed (cmake's install manifest); they are removed
# before a rebuild, so an interface taken out does not linger.
set -euo pipefail

venv=$(cd "${1:?usage: build.sh VENV}" && pwd)
py=$venv/bin/python
src=$(cd "$(dirname "$0")/control_msgs" && pwd)
build=$venv/build/control_msgs
stamp=$venv/.control_msgs

uninstall() {
    if [ -f "$stamp" ]; then
        xargs -d '\n' rm -f <"$stamp"
        rm -f "$stamp"
    fi
}

# A complete control_msgs has every interface of the real package, GripperCommand among them.
# (A partial copy built before is removed: its libraries could be found before the real ones.)
if where=$("$py" -c 'import control_msgs.action as a; a.GripperCommand
print(a.__file__)' 2>/dev/null); then
    echo "control_msgs: a complete control_msgs is importable ($where): using it, not building" \
         "the partial copy"
    uninstall
    exit 0
fi

need() {
    echo "control_msgs: cannot build the interfaces: $1 (on Debian or Ubuntu: apt-get install" \
         "cmake g++; or install ROS 2 Jazzy's ros-jazzy-control-msgs)" >&2
    exit 1
}
command -v cmake >/dev/null || need 'no cmake on the PATH'
version=$(cmake --version | sed -n '1s/^cmake version \([0-9]*\.[0-9]*\).*/\1/p')
printf '%s\n3.21\n' "$version" | sort -C -V -r || need "cmake $version is older than 3.21"
command -v "${CC:-cc}" >/dev/null || command -v gcc >/dev/null || command -v clang >/dev/null \
    || need 'no C compiler (cc, gcc or clang) on the PATH'
command -v "${CXX:-c++}" >/dev/null || command -v g++ >/dev/null || command -v clang++ \
    >/dev/null || need 'no C++ compiler (c++, g++ or clang++) on the PATH'

uninstall
rm -rf "$build"     # its cache would hold the paths of another venv or an older build
mkdir -p "$build"
log=$build.log
echo "control_msgs: building the interfaces into $venv (a minute or two; log: $log)"
start=$SECONDS
# Only the venv: a sourced ROS install's paths must not leak into this build. (set -e does not
# act inside an if's condition: hence the &&.)
if ! (
    unset PYTHONPATH
    export CMAKE_PREFIX_PATH=$venv AMENT_PREFIX_PATH=$venv
    cmake -S "$src" -B "$build" -DCMAKE_INSTALL_PREFIX="$venv" -DBUILD_TESTING=OFF \
        -DPython3_EXECUTABLE="$py" &&
    cmake --build "$build" --parallel "$(nproc)" &&
    cmake --install "$build"
) >"$log" 2>&1; then
    tail -n 30 "$log" >&2
    echo "control_msgs: the build failed; the whole log is $log" >&2
    exit 1
fi
cp "$build/install_manifest.txt" "$stamp"
rm -rf "$build" "$log"
rmdir --ignore-fail-on-non-empty "$venv/build"
echo "control_msgs: built and installed in $((SECONDS - start)) s"

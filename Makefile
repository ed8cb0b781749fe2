# make demo: set up .venv and run the demo; make test: set up .venv and run the tests;
# make docs: write the parameter reference (docs/parameters.md and config/arm.yaml)
# from arm_control/params/declarations.py. make bench-mujoco: the batch against MuJoCo.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# The partial control_msgs (interfaces/build.sh): rebuilt when its files change, or the pins
# of the rosidl wheels it is generated with; not built where a complete one is importable.
MSGS := interfaces/control_msgs
MSGS_STAMP := $(VENV)/.control_msgs
MSGS_FILES := interfaces/build.sh $(MSGS)/CMakeLists.txt $(MSGS)/package.xml \
	$(wildcard $(MSGS)/msg/*.msg $(MSGS)/action/*.action)
SETUP := $(STAMP) $(MSGS_STAMP)

# DDS stays on loopback and in a domain of its own (tests pick their own domains too).
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= 57
export MPLBACKEND := Agg
# Python keeps its bytecode (__pycache__, ignored by git) whatever the environment says: where
# PYTHONDONTWRITEBYTECODE is set, every test process and every node a test starts compiled the
# package again, and pytest rewrote every test module (collecting took 13.5 s of CPU, not 7.9).
unexport PYTHONDONTWRITEBYTECODE

.PHONY: demo test docs soak setup clean bench-mujoco
SOAK_SECONDS ?= 1800

setup: $(SETUP)

$(STAMP): requirements.txt setup.py setup.cfg package.xml
	test -x $(PY) || python3 -m venv $(VENV)
	# the same pip everywhere, not the venv's own (pip 23 installs -e . by `setup.py develop`)
	$(PY) -m pip install --quiet --disable-pip-version-check pip==26.3
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $(STAMP)

$(MSGS_STAMP): $(MSGS_FILES) requirements.txt | $(STAMP)
	bash interfaces/build.sh $(VENV)

demo: $(SETUP)
	$(VENV)/bin/arm-control demo --out runs

# The tests run with a /dev/shm of their own (tools/own_shm.sh: no stale Fast DDS file of another
# process can stall them), in JOBS processes at once (a process with nothing left takes tests
# queued for another: --dist worksteal), the 15 slowest named; then the ones marked
# realtime, which bound a loop in wall time, alone, each tried up to three times. Both parts
# run; make fails if either does. The second collects only the files that mark a test realtime
# (2 s, where collecting all of them took 9.6 s).
JOBS ?= 3
REALTIME_FILES = $(shell grep -rl --include='test_*.py' 'mark.realtime' test)
test: $(SETUP)
	tools/own_shm.sh $(PY) -m pytest -q -n $(JOBS) --dist worksteal -m 'not realtime' --durations=15; rc=$$?; \
	tools/own_shm.sh $(PY) -m pytest -q -m realtime --reruns 2 $(REALTIME_FILES) && exit $$rc

docs: $(STAMP)
	$(PY) -m arm_control.params.docs

soak: $(SETUP)
	tools/own_shm.sh $(PY) benchmarks/soak.py --seconds $(SOAK_SECONDS)

# MuJoCo is the benchmark's alone (benchmarks/requirements.txt), installed into .venv here and
# never by setup, the tests or CI. BENCH_MUJOCO_ARGS: its options, e.g. --scenarios 8 --seconds 0.1
BENCH_MUJOCO_ARGS ?=
MUJOCO_STAMP := $(VENV)/.mujoco

$(MUJOCO_STAMP): benchmarks/requirements.txt requirements.txt | $(STAMP)
	$(PY) -m pip install --quiet --disable-pip-version-check -r benchmarks/requirements.txt
	touch $(MUJOCO_STAMP)

bench-mujoco: $(STAMP) $(MUJOCO_STAMP)
	$(PY) benchmarks/bench_mujoco.py $(BENCH_MUJOCO_ARGS)

clean:
	rm -rf $(VENV) build install log runs *.egg-info

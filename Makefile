# make demo: set up .venv and run the demo; make test: set up .venv and run the tests;
# make docs: write the parameter reference (docs/parameters.md and config/arm.yaml)
# from arm_control/param_table.py.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

# DDS stays on loopback and in a domain of its own (tests pick their own domains too).
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= 57
export MPLBACKEND := Agg

.PHONY: demo test docs soak setup clean
SOAK_SECONDS ?= 1800

setup: $(STAMP)

$(STAMP): requirements.txt setup.py setup.cfg package.xml
	test -x $(PY) || python3 -m venv $(VENV)
	# the same pip everywhere, not the venv's own (pip 23 installs -e . by `setup.py develop`)
	$(PY) -m pip install --quiet --disable-pip-version-check pip==26.3
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/arm-control demo --out runs

test: $(STAMP)
	$(PY) -m pytest -q

docs: $(STAMP)
	$(PY) -m arm_control.param_docs

soak: $(STAMP)
	$(PY) benchmarks/soak.py --seconds $(SOAK_SECONDS)

clean:
	rm -rf $(VENV) build install log runs *.egg-info

# The README's commands. Each target creates .venv if missing and installs what it needs.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
# torch is pinned through the constraints file (a CPU build); an unpinned torch pulls CUDA.
INSTALL := $(PIP) install -q -c constraints.txt
RESULTS ?= results

.PHONY: demo test test-slow lint bench soak clean

$(VENV)/.installed: pyproject.toml constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(INSTALL) -e ".[train,dev,fast,ray]"
	touch $@

demo: $(VENV)/.installed
	$(PY) -m train.demo --out $(RESULTS)

test: $(VENV)/.installed
	$(PY) -m pytest -m "not slow" -q

# the zoo extra too: tests/test_zoo.py trains with rl-zoo3 (REQUIRE_RL_ZOO3: fail, never skip)
test-slow: $(VENV)/.installed
	$(INSTALL) -e ".[zoo]"
	REQUIRE_RL_ZOO3=1 $(PY) -m pytest -m slow -q

lint: $(VENV)/.installed
	$(VENV)/bin/ruff check rover_env agents train tests

bench: $(VENV)/.installed
	$(PY) -m train.benchmarks.contact_forces
	$(PY) -m train.benchmarks.env_step
	$(PY) -m train.benchmarks.terrain_lookup

# 1,000,000 env steps over slopes, soils, action modes and randomize on/off (~35 min, one core),
# then 1,000,000 sub-env steps of the same matrix through the native vector env (16 sub-envs)
soak: $(VENV)/.installed
	$(PY) -m rover_env.soak --steps 1000000 --out $(RESULTS)/soak.json
	$(PY) -m rover_env.soak --num-envs 16 --steps 1000000 --out $(RESULTS)/soak_vector.json

clean:
	rm -rf $(VENV) $(RESULTS) build *.egg-info

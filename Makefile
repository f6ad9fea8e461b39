# BrickCraft: `make test` and `make run` each work as the first command on a fresh machine.
PY      ?= python3
VENV    ?= .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

.PHONY: install test run bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev,ray]'
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest

run: $(STAMP)
	$(BIN)/brickcraft run recipes/castle.yaml

bench: $(STAMP)
	$(BIN)/brickcraft run recipes/bench_planner.yaml
	$(BIN)/brickcraft run recipes/bench_sim.yaml
	$(BIN)/brickcraft run recipes/bench_perception.yaml
	$(BIN)/brickcraft run recipes/bench_policy.yaml

clean:
	rm -rf $(VENV) outputs .pytest_cache

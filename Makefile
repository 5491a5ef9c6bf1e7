PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test train train-paper clean

install: $(STAMP)

# torch first, pinned to the CPU build: a bare `torch` requirement pulls a multi-GB CUDA build.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip
	$(BIN)/pip install torch==2.13.0
	$(BIN)/pip install -e '.[test]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q

# The navigating policy: the privileged ranges teacher (PPO on inverse-depth ranges with the progress and
# wall-following terms, policy LR 1e-4; ~38 min here), then the depth student (DAgger on the fast backend,
# near-range grayscale, 8 rounds of 40k frames; ~27 min here). Both resume if interrupted (make train again); the
# teacher's best_validation.pt (picked over latest.pt on 60 validation episodes) is distilled.
train: $(STAMP)
	test -f runs/teacher/summary.json && grep -q '"finished": true' runs/teacher/summary.json || \
		{ test -d runs/teacher && $(BIN)/depthnav resume runs/teacher || $(BIN)/depthnav train curricula/teacher-wall.yaml --run-dir runs/teacher; }
	test -f runs/student/summary.json || \
		{ test -f runs/student/config.yaml && $(BIN)/depthnav resume runs/student || \
		  $(BIN)/depthnav distill curricula/student-wall.yaml --run-dir runs/student --teacher runs/teacher/checkpoints/best_validation.pt --force; }

# The paper's method as the paper states it (pure PPO from depth, Table 1 values): hours on 2 cores.
train-paper: $(STAMP)
	$(BIN)/depthnav train curricula/paper.yaml

clean:
	rm -rf $(VENV) runs

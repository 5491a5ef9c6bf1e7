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

# The navigating policy: the privileged ranges teacher (PPO on inverse-depth ranges with the progress term, policy
# LR 1e-4; ~37 min here), then the depth student (DAgger on the fast backend, near-range grayscale, 8 rounds of
# 40k frames; 65 min here with the cores shared three ways). The
# teacher run resumes if interrupted; its final weights (latest.pt, picked over best_validation.pt on 60
# validation episodes) are distilled.
train: $(STAMP)
	test -f runs/teacher/summary.json && grep -q '"finished": true' runs/teacher/summary.json || \
		{ test -d runs/teacher && $(BIN)/depthnav resume runs/teacher || $(BIN)/depthnav train curricula/teacher-inverse.yaml --run-dir runs/teacher; }
	$(BIN)/depthnav distill curricula/student-inverse-log-long.yaml --run-dir runs/student --teacher runs/teacher/checkpoints/latest.pt --force

# The paper's method as the paper states it (pure PPO from depth, Table 1 values): hours on 2 cores.
train-paper: $(STAMP)
	$(BIN)/depthnav train curricula/paper.yaml

clean:
	rm -rf $(VENV) runs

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

# The navigating policy: the privileged ranges teacher (PPO with the progress term, policy LR 1e-4, kept on the
# validation split; ~40 min here), then the depth student (DAgger on the fast backend, ~22 min). The teacher run
# resumes if interrupted; its best_validation.pt is distilled.
train: $(STAMP)
	test -f runs/teacher/summary.json && grep -q '"finished": true' runs/teacher/summary.json || \
		{ test -d runs/teacher && $(BIN)/depthnav resume runs/teacher || $(BIN)/depthnav train curricula/teacher-lr.yaml --run-dir runs/teacher; }
	$(BIN)/depthnav distill curricula/student-progress.yaml --run-dir runs/student --teacher runs/teacher/checkpoints/best_validation.pt --force

# The paper's method as the paper states it (pure PPO from depth, Table 1 values): hours on 2 cores.
train-paper: $(STAMP)
	$(BIN)/depthnav train curricula/paper.yaml

clean:
	rm -rf $(VENV) runs

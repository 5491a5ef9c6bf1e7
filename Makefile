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
# wall-following terms, policy LR 1e-4; 38-60 min here, with the machine's load), then two depth students (DAgger on the fast backend,
# near-range grayscale, the previous command as two input planes with past-motion dropout 0.5, 8 rounds of 40k
# frames, seeds 0 and 1, one after the other; 28-48 min each here), then the one
# that does better on 200 validation episodes (seeds 60-259, the fast backend: depthnav pick, ~4 min each; 60
# episodes flattered every pick by up to 10 points) is runs/student.pt. Every part resumes if interrupted (make
# train again); the teacher's best_validation.pt (picked over latest.pt on 60 validation episodes) is distilled.
# The pick drives both students behind the safety stop (runtime/safety.py, chosen on validation: STOP_M) and the
# picked file keeps it in its config, so eval and export apply it.
SEEDS := 0 1
STOP_M := 0.4
train: $(STAMP)
	if ! grep -qs '"finished": true' runs/teacher/summary.json; then \
		if test -d runs/teacher; then $(BIN)/depthnav resume runs/teacher; \
		else $(BIN)/depthnav train curricula/teacher-wall.yaml --run-dir runs/teacher; fi \
	fi
	for s in $(SEEDS); do \
		if test -f runs/student-seed$$s/summary.json; then continue; fi; \
		if test -f runs/student-seed$$s/config.yaml; then $(BIN)/depthnav resume runs/student-seed$$s || exit 1; \
		else $(BIN)/depthnav distill curricula/student-wall-planes-dropout.yaml --seed $$s --run-dir runs/student-seed$$s \
			--teacher runs/teacher/checkpoints/best_validation.pt || exit 1; fi; \
	done
	test -f runs/student.pt || $(BIN)/depthnav pick $(foreach s,$(SEEDS),runs/student-seed$(s)/student.pt) \
		--out runs/student.pt --episodes 200 --seed 60 --sim fast --workers 2 --set safety.stop_m=$(STOP_M) --json runs/pick.json

# The paper's method as the paper states it (pure PPO from depth, Table 1 values): hours on 2 cores.
train-paper: $(STAMP)
	$(BIN)/depthnav train curricula/paper.yaml

clean:
	rm -rf $(VENV) runs

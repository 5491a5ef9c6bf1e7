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

# The navigating policy: three privileged ranges teachers (PPO on inverse-depth ranges with the progress and
# wall-following terms, policy LR 1e-4; seeds 0, 1 and 2, 27-60 min each here with the machine's load and CPU), the
# one whose best_validation.pt does better on 200 validation episodes (seeds 60-259, fast backend, ~2 min) is
# runs/teacher.pt: of five runs of this teacher, three peaked at 77-83% on their 30-episode checks and two (seeds 0
# and 1 on 2026-12-17's machine, whose float rounding differs) at 57% and 60%, so one run is a gamble and two lost
# once. Then four depth students of it (DAgger on the fast backend, near-range grayscale, the previous command as
# two input planes with past-motion dropout 0.5, the first two rounds of 40k frames: curricula/student-early.yaml,
# seeds 0-3, one after the other, ~3-4 min each here). Then the student that does best on the same 200 validation
# episodes (depthnav pick, ~3.6 min a candidate; 60 episodes flattered every pick by up to 10 points) is
# runs/student.pt. The candidates are both rounds of every seed (rounds/round0.pt, round1.pt): 30-episode checks
# cannot tell rounds apart. Every part resumes if interrupted (make train again). The student pick drives every
# candidate behind the safety stop (runtime/safety.py, chosen on validation: STOP_M) with its arc check (HORIZON_S,
# chosen on other validation episodes, seeds 260-459), and the picked file keeps both in its config, so eval and
# export apply them. The whole target took 119.7 min from scratch here on 2026-12-17 (README, section 0).
TEACHER_SEEDS := 0 1 2
SEEDS := 0 1 2 3
ROUNDS := 0 1
STOP_M := 0.4
HORIZON_S := 2.0
train: $(STAMP)
	for s in $(TEACHER_SEEDS); do \
		if grep -qs '"finished": true' runs/teacher-seed$$s/summary.json; then continue; fi; \
		if test -d runs/teacher-seed$$s; then $(BIN)/depthnav resume runs/teacher-seed$$s || exit 1; \
		else $(BIN)/depthnav train curricula/teacher-wall.yaml --seed $$s --run-dir runs/teacher-seed$$s || exit 1; fi; \
	done
	test -f runs/teacher.pt || $(BIN)/depthnav pick $(foreach s,$(TEACHER_SEEDS),runs/teacher-seed$(s)/checkpoints/best_validation.pt) \
		--out runs/teacher.pt --episodes 200 --seed 60 --sim fast --workers 2 --json runs/pick-teacher.json
	for s in $(SEEDS); do \
		if test -f runs/student-seed$$s/summary.json; then continue; fi; \
		if test -f runs/student-seed$$s/config.yaml; then $(BIN)/depthnav resume runs/student-seed$$s || exit 1; \
		else $(BIN)/depthnav distill curricula/student-early.yaml --seed $$s --run-dir runs/student-seed$$s \
			--teacher runs/teacher.pt || exit 1; fi; \
	done
	test -f runs/student.pt || $(BIN)/depthnav pick $(foreach s,$(SEEDS),$(foreach r,$(ROUNDS),runs/student-seed$(s)/rounds/round$(r).pt)) \
		--out runs/student.pt --episodes 200 --seed 60 --sim fast --workers 2 --set safety.stop_m=$(STOP_M) --set safety.horizon_s=$(HORIZON_S) --json runs/pick.json

train-paper: $(STAMP)
	$(BIN)/depthnav train curricula/paper.yaml

clean:
	rm -rf $(VENV) runs

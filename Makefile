PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test train train-goal train-paper clean

install: $(STAMP)

# torch first, pinned to the CPU build: a bare `torch` requirement pulls a multi-GB CUDA build.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip
	$(BIN)/pip install torch==2.13.0
	$(BIN)/pip install -e '.[test]'
	# ROS 2 from PyPI for depthnav ros2 and its tests; where it cannot install, those tests skip and the rest runs
	$(BIN)/pip install -e '.[test,ros2]' || echo "ROS 2 packages did not install: the ros2 tests will skip"
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q

# The navigating policy (docs/model.md, docs/results.md): three ranges teachers, the best on 200 validation episodes;
# four two-round DAgger students of it; the best of their eight round files on the same episodes behind the safety
# stop and arc check is runs/student.pt. Run it again after an interruption: every part resumes.
# `make train SEED=N` draws another set into runs/seedN/: teachers N..N+2, students N..N+STUDENTS-1 (the recipe's spread)
# The recipe's parts can be varied from the command line (issue 39's candidates are such diffs), e.g.
# `make train TEACHER=curricula/teacher-fast.yaml TEACHER_FILES='best_validation latest' TEACHER_PICK=ensemble
# STUDENT_PICK='--episodes 100 --finalists 2 --confirm-episodes 200'`. TEACHER_PICK=ensemble keeps each teacher
# seed's better file (teacher-seedN.pt) and every student learns from all three: each frame's label is the median of
# their actions (distill's co_teachers); default `best`: every student learns from the best teacher file.
# NEAR_M=0.25 picks the student behind the stop's last resort too (safety.near_m, the shipped student's; default 0: off).
SEED ?= 0
RUNS := $(if $(filter 0,$(SEED)),runs,runs/seed$(SEED))
TEACHER ?= curricula/teacher-wall.yaml
TEACHER_SET ?=
TEACHER_FILES ?= best_validation
STUDENT_PICK ?= --episodes 200
TEACHER_PICK ?= best
TEACHER_SEEDS := $(shell seq $(SEED) $$(($(SEED) + 2)))
STUDENTS ?= 4
SEEDS := $(shell seq $(SEED) $$(($(SEED) + $(STUDENTS) - 1)))
ROUNDS := 0 1
STOP_M := 0.4
HORIZON_S := 2.0
NEAR_M ?= 0
STOP := --set safety.stop_m=$(STOP_M) --set safety.horizon_s=$(HORIZON_S)
SAFETY := $(STOP) --set safety.near_m=$(NEAR_M)
ifeq ($(TEACHER_PICK),ensemble)
STUDENT_TEACHER = --teacher $(RUNS)/teacher-seed$(SEED).pt \
	--set 'co_teachers=[$(RUNS)/teacher-seed$(word 2,$(TEACHER_SEEDS)).pt, $(RUNS)/teacher-seed$(word 3,$(TEACHER_SEEDS)).pt]'
else
STUDENT_TEACHER = --teacher $(RUNS)/teacher.pt
endif
train: $(STAMP)
	for s in $(TEACHER_SEEDS); do \
		if grep -qs '"finished": true' $(RUNS)/teacher-seed$$s/summary.json; then continue; fi; \
		if test -d $(RUNS)/teacher-seed$$s; then $(BIN)/depthnav resume $(RUNS)/teacher-seed$$s || exit 1; \
		else $(BIN)/depthnav train $(TEACHER) $(TEACHER_SET) --seed $$s --run-dir $(RUNS)/teacher-seed$$s || exit 1; fi; \
	done
ifeq ($(TEACHER_PICK),ensemble)
	for s in $(TEACHER_SEEDS); do \
		test -f $(RUNS)/teacher-seed$$s.pt || $(BIN)/depthnav pick $(foreach f,$(TEACHER_FILES),$(RUNS)/teacher-seed$$s/checkpoints/$(f).pt) \
			--out $(RUNS)/teacher-seed$$s.pt --episodes 200 --seed 60 --sim fast --workers 2 --json $(RUNS)/pick-teacher-seed$$s.json || exit 1; \
	done
else
	test -f $(RUNS)/teacher.pt || $(BIN)/depthnav pick $(foreach s,$(TEACHER_SEEDS),$(foreach f,$(TEACHER_FILES),$(RUNS)/teacher-seed$(s)/checkpoints/$(f).pt)) \
		--out $(RUNS)/teacher.pt --episodes 200 --seed 60 --sim fast --workers 2 --json $(RUNS)/pick-teacher.json
endif
	for s in $(SEEDS); do \
		if test -f $(RUNS)/student-seed$$s/summary.json; then continue; fi; \
		if test -f $(RUNS)/student-seed$$s/config.yaml; then $(BIN)/depthnav resume $(RUNS)/student-seed$$s || exit 1; \
		else $(BIN)/depthnav distill curricula/student-early.yaml --seed $$s --run-dir $(RUNS)/student-seed$$s \
			$(STUDENT_TEACHER) || exit 1; fi; \
	done
	test -f $(RUNS)/student.pt || $(BIN)/depthnav pick $(foreach s,$(SEEDS),$(foreach r,$(ROUNDS),$(RUNS)/student-seed$(s)/rounds/round$(r).pt)) \
		--out $(RUNS)/student.pt $(STUDENT_PICK) --seed 60 --sim fast --workers 2 $(SAFETY) --json $(RUNS)/pick.json

# The pointgoal policy (docs/model.md#pointgoal): the goal-map teacher (curricula/teacher-pointgoal.yaml, its last
# checkpoint), its three-round DAgger student (curricula/student-pointgoal.yaml), and the best of the student's
# three rounds on 200 goal-validation episodes behind the safety stop, arc check and last resort, its pose aligned
# on its map, is runs/pointgoal.pt. Every part resumes after an interruption. `make train-goal SEED=N` draws another seed into runs/seedN/.
# GOAL_TEACHERS=3 (a candidate, docs/results.md section 10) trains teachers SEED..SEED+2 and keeps the one whose
# round-0 student (its teacher-driven collection and fit) does best on the pick's episodes: round 0 ranked the three
# draws as their picks did, the teachers' own success did not. GOAL_TEACHER_SET varies the teachers, e.g.
# `--set stages.1.max_steps=1000000` (a 1.0 M-step goals stage: ~20 min a teacher here).
GOAL_PICK := --world procedural:goal-validation --episodes 200 --seed 60 --sim fast --workers 2
# the pointgoal file's deploy settings: the stop and arc check, the last resort on creeps and slow arcs, and its
# pose aligned on its goal map (observation.goal_map_align; docs/model.md)
GOAL_SAFETY := $(STOP) --set safety.near_m=0.25 --set safety.near_creep_m_s=0.1 --set observation.goal_map_align=true
GOAL_TEACHERS ?= 1
GOAL_TEACHER_SET ?=
GOAL_TEACHER_SEEDS := $(shell seq $(SEED) $$(($(SEED) + $(GOAL_TEACHERS) - 1)))
train-goal: $(STAMP)
	for s in $(GOAL_TEACHER_SEEDS); do \
		if grep -qs '"finished": true' $(RUNS)/teacher-pointgoal-seed$$s/summary.json; then continue; fi; \
		if test -d $(RUNS)/teacher-pointgoal-seed$$s; then $(BIN)/depthnav resume $(RUNS)/teacher-pointgoal-seed$$s || exit 1; \
		else $(BIN)/depthnav train curricula/teacher-pointgoal.yaml --seed $$s $(GOAL_TEACHER_SET) \
			--run-dir $(RUNS)/teacher-pointgoal-seed$$s || exit 1; fi; \
	done
ifeq ($(GOAL_TEACHERS),1)
	test -f $(RUNS)/teacher-pointgoal.pt || cp $(RUNS)/teacher-pointgoal-seed$(SEED)/checkpoints/latest.pt $(RUNS)/teacher-pointgoal.pt
else
	for s in $(GOAL_TEACHER_SEEDS); do \
		if test -f $(RUNS)/round0-pointgoal-seed$$s/summary.json; then continue; fi; \
		if test -f $(RUNS)/round0-pointgoal-seed$$s/config.yaml; then $(BIN)/depthnav resume $(RUNS)/round0-pointgoal-seed$$s || exit 1; \
		else $(BIN)/depthnav distill curricula/student-pointgoal.yaml --seed $$s --set rounds=1 --set 'beta=[1.0]' \
			--run-dir $(RUNS)/round0-pointgoal-seed$$s --teacher $(RUNS)/teacher-pointgoal-seed$$s/checkpoints/latest.pt || exit 1; fi; \
	done
	test -f $(RUNS)/pick-teacher-pointgoal.json || $(BIN)/depthnav pick $(foreach s,$(GOAL_TEACHER_SEEDS),$(RUNS)/round0-pointgoal-seed$(s)/rounds/round0.pt) \
		--out $(RUNS)/round0-pointgoal.pt $(GOAL_PICK) $(GOAL_SAFETY) --json $(RUNS)/pick-teacher-pointgoal.json
	test -f $(RUNS)/teacher-pointgoal.pt || cp $$($(BIN)/python -c "import json; print(json.load(open('$(RUNS)/pick-teacher-pointgoal.json'))['picked'])" \
		| sed 's|round0-pointgoal-seed\([0-9]*\)/rounds/round0.pt|teacher-pointgoal-seed\1/checkpoints/latest.pt|') $(RUNS)/teacher-pointgoal.pt
endif
	if ! test -f $(RUNS)/student-pointgoal-seed$(SEED)/summary.json; then \
		if test -f $(RUNS)/student-pointgoal-seed$(SEED)/config.yaml; then $(BIN)/depthnav resume $(RUNS)/student-pointgoal-seed$(SEED) || exit 1; \
		else $(BIN)/depthnav distill curricula/student-pointgoal.yaml --seed $(SEED) --run-dir $(RUNS)/student-pointgoal-seed$(SEED) \
			--teacher $(RUNS)/teacher-pointgoal.pt || exit 1; fi; \
	fi
	test -f $(RUNS)/pointgoal.pt || $(BIN)/depthnav pick $(foreach r,0 1 2,$(RUNS)/student-pointgoal-seed$(SEED)/rounds/round$(r).pt) \
		--out $(RUNS)/pointgoal.pt $(GOAL_PICK) $(GOAL_SAFETY) --json $(RUNS)/pick-pointgoal.json

train-paper: $(STAMP)
	$(BIN)/depthnav train curricula/paper.yaml

clean:
	rm -rf $(VENV) runs

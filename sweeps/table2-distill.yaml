# The paper's Table 2 with the method that ships (issue 12): `depthnav sweep sweeps/table2-distill.yaml`. Each trial
# is a DAgger student of the wall-following teacher (curricula/student-table2.yaml: the shipped schedule's first four
# rounds, one budget for every row), three seeds per row, evaluated on unseen and the generated test split. The rows
# are those of sweeps/table2.yaml (pure PPO), applied to the student's preprocessing and sensor holes; the paper
# reports 52, 60, 66 and 70%. No-resize does not fit (sweeps/table2.yaml says why). Cost here: ~10 min of
# distillation and ~6 min of evaluation a trial with 2 CPUs, so ~3 h for the 12 trials on this machine.
kind: distill
curriculum: ../curricula/student-table2.yaml
rows:
  - name: resize-only
    set: [preprocess.crop=false, preprocess.inpaint=false, preprocess.noise=false, camera.artefacts.range_holes=false,
          camera.artefacts.edge_dropout=false, camera.artefacts.surface_holes=false]
  - name: crop
    set: [preprocess.inpaint=false, preprocess.noise=false, camera.artefacts.range_holes=false,
          camera.artefacts.edge_dropout=false, camera.artefacts.surface_holes=false]
  - name: crop-noise
    set: [preprocess.inpaint=false, camera.artefacts.range_holes=false, camera.artefacts.edge_dropout=false,
          camera.artefacts.surface_holes=false]
  - name: full
    set: []
seeds: [0, 1, 2]
eval: {worlds: [unseen, procedural:test], episodes: 50, time_limit_s: 180}
cpus_per_trial: 2

# The paper's Table 2 (the effect of each preprocessing step) in simulation: `depthnav sweep sweeps/table2.yaml`.
# One fixed budget for every row, three seeds per row, pure PPO from depth (curricula/table2.yaml: fast.yaml, the paper's
# method with its learning rates tuned on maze and corridor, on the fast backend). The paper reports 52, 60, 66
# and 70% for resize only, + crop, + noise and the full pipeline. No-resize (640x360 into the CNN) does not fit
# here: the native render runs at ~14 steps/s and the flatten layer would grow ~100x.
# Each row's sensor holes follow the paper: before the full pipeline the camera has no holes to inpaint.
curriculum: ../curricula/table2.yaml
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
max_steps: 400000
eval: {worlds: [unseen, procedural:test], episodes: 100, time_limit_s: 180, checkpoint: best}
cpus_per_trial: 1

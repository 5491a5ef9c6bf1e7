# student-pointgoal.yaml with its collection driven on clean frames (issue 36): the pipeline's training noise (15
# gray levels, preprocess.noise) made the collecting student another driver than the evaluated one (a probe: the same
# round-5 student behind its stop reached 3 of 3 goal-train goals in evaluation's env and 0 of 3 in collection's; with
# the noise off, collection drove exactly evaluation's episodes), so its rounds labelled a noisy-frame wanderer's
# states. `drive_clean: true`: the student, its stop and its goal map act on the noise-free frame, and the noise goes
# onto the frames stored for the fit. One change; judged on goal-validation 200 (seed 60, fast) per round against
# student-pointgoal.yaml's seed 0 run (69.5/72.5/72.5%) and the shipped run (63.0/73.0/75.5%).
# Result (seed 0): rounds 0-2 64.0/76.0/71.0%, within noise of the recipe's run: not adopted (docs/history.md).
extends: ../student-pointgoal.yaml
drive_clean: true

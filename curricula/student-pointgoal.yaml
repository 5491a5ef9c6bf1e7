# The pointgoal student (issue 36): student-early.yaml's DAgger (log grayscale, the previous command as planes with
# past-motion dropout) in three rounds of 40k frames (teacher share 1.0, 0.5, 0.25) of the pointgoal teacher
# (curricula/teacher-pointgoal.yaml), on the pointgoal worlds, validated on goal-validation. The student takes the
# teacher's memory settings: its own goal map, built from its depth frames as the Navigator builds it on the robot,
# gives the goal's three planes (down the way to the goal) and eight planes of the map round it. Its teacher:
# checkpoints/teacher-pointgoal.pt (make train-goal passes its own with --teacher). The student's own collection
# steps go through its safety stop and arc check (collect_behind_stop), so the rounds label the states it meets
# deployed: goal-validation 200 behind the stop, round 2 75.5% against 69.0% collecting without it (seed 0).
# No past-motion dropout: the shipped student's fit never hid its command planes (a bug then zeroed two map-sector
# planes instead, fixed at 504240c), and hiding them (student-early.yaml's 0.5) gave 56.5/63.5/59.0% for rounds 0-2
# against 63.0/73.0/75.5% (goal-validation 200, seed 0); this fit without it: 69.5/72.5/72.5%.
# Its goal map ignores mixed pixels (goal_map_mixed_step 0.1, docs/model.md "Mixed pixels"): phantom obstacles had
# filled the frames' map (in simulation mostly the far floor, rendered half a row below the modelled rows), on which
# the teacher itself reached 67.0% of goal-validation 200 against 83.5% on its own range map (84.0% with the rule). With it the rounds reached 80.0/89.0/83.5%
# of goal-validation 200 (seed 0, behind the stop) against 69.5/72.5/72.5% without. checkpoints/pointgoal.pt is
# round 1 of seed 2's run (make train-goal SEED=2, teacher seed 2: checkpoints/teacher-pointgoal.pt).
extends: student-early.yaml
teacher: checkpoints/teacher-pointgoal.pt
rounds: 3
beta: [1.0, 0.5, 0.25]
worlds: [procedural:goal-train, procedural:goal-train, maze]
validation_world: procedural:goal-validation
task:
  kind: pointgoal
  goal_geodesic_m: [3.0, 15.0]
  max_episode_steps: 1000
safety: {stop_m: 0.4, horizon_s: 2.0}
collect_behind_stop: true
action_dropout: 0.0
goal_map_mixed_step: 0.1

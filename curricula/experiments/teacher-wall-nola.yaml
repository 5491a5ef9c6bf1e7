# teacher-wall.yaml without the last action in the teacher's input (issue 10): observation.last_action false. The
# camera does not see the last command and the depth student has no such input, yet both wall teachers lean on it.
# With it frozen at zero (a probe on the 60 validation episodes), teacher-wall falls from 83.3% to 61.7% and its
# seed 1 from 78.3% to 20.0% (71.7% collisions); the student of seed 1 could not imitate it (loss 0.015-0.034
# against 0.008-0.011, checks 33-53%). A teacher that sees only what the student sees can be imitated exactly.
# One change to teacher-wall.yaml (the same stages, budget, reward and checkpoint pick).
extends: ../teacher-wall.yaml
ppo: {threads: 1}
observation: {last_action: false}

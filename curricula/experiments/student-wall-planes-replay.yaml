# curricula/student-wall-planes-dropout.yaml (the shipped student) with hard-world replay, as
# curricula/student-wall-replay.yaml does for the plain student: a third of the collection episodes are in generated
# training worlds, and half of those are one of the 23 training worlds where the shipped student failed and its
# teacher succeeded on the same spawn (9 timeouts, 6 bricks, 4 boxes, 3 people, 1 wall). Mined on the train split
# only, 400 episodes each, the same worlds and spawns:
#   depthnav eval --world procedural:train --checkpoint checkpoints/student.pt --episodes 400 --seed 0 --workers 2
#     --sim fast --json results/train400_student_fast.json   (86.0%, collisions 7.5%)
#   depthnav eval --world procedural:train --checkpoint checkpoints/teacher-wall.pt --episodes 400 --seed 0
#     --workers 2 --sim fast --json results/train400_teacher_wall_fast.json   (85.5%, collisions 5.5%)
#   depthnav hard-worlds results/train400_student_fast.json --teacher results/train400_teacher_wall_fast.json
# One change to student-wall-planes-dropout.yaml: the generator block.
extends: ../student-wall-planes-dropout.yaml
generator:
  replay_prob: 0.5
  replay_worlds: [47851946, 50122199, 91270664, 135177642, 227023697, 293443090, 384046027, 583389056, 637098251, 666734762,
    898954364, 913312085, 978575420, 1128468794, 1254193972, 1478068778, 1591207481, 1681053396, 1684042753, 1769618043, 1777256343,
    1913354371, 2099060822]

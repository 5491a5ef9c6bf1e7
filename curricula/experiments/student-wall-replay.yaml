# curricula/student-wall.yaml with hard-world replay (issue 10): a third of the collection episodes are in generated
# training worlds, and half of those are one of the 33 training worlds where the shipped student failed and its
# teacher succeeded on the same spawn (the students' own errors, which DAgger's labels can mend; where the teacher
# fails too its labels cannot). Mined on the train split only, 400 episodes each, the same worlds and spawns:
#   depthnav eval --world procedural:train --checkpoint checkpoints/student-wall-seed1.pt --episodes 400 --seed 0 --workers 2
#     --sim fast --json results/train_student_400_fast.json   (80.0%: 33 failures the teacher drove, 47 it did not)
#   depthnav eval --world procedural:train --checkpoint checkpoints/teacher-wall.pt --episodes 400 --seed 0
#     --workers 2 --json results/train_teacher_wall_400.json   (85.5%)
# One change to student-wall.yaml: the generator block.
extends: ../student-table2.yaml
rounds: 8
generator:
  replay_prob: 0.5
  replay_worlds: [91270664, 132088829, 227023697, 345677980, 373934116, 384046027, 417222229, 666734762, 697899287, 775838206,
    854110135, 898954364, 918968492, 960413184, 991214791, 999801474, 1128468794, 1150248973, 1177726415, 1241272778, 1264954011,
    1348766281, 1371401827, 1397682803, 1405725395, 1415112031, 1473497325, 1681053396, 1750398431, 1907138666, 1924045406,
    1958610149, 2099060822]

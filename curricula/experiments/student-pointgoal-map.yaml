# The pointgoal student of the teacher with a goal map (teacher-pointgoal-map.yaml): student-pointgoal.yaml's DAgger;
# the student's observation takes the teacher's goal-map settings, its map built from its own frames as the
# Navigator builds it on the robot, so only the teacher changes. Its teacher: runs/teacher-pointgoal-map.pt (the
# best_validation.pt of that run).
extends: ../student-pointgoal.yaml
teacher: runs/teacher-pointgoal-map.pt

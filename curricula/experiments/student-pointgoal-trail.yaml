# The pointgoal student of the teacher with memory (teacher-pointgoal-trail.yaml): student-pointgoal.yaml's DAgger;
# the student's observation takes the teacher's trail settings (8 sectors, as 8 planes after the goal's), so only
# the teacher changes. Its teacher: runs/teacher-pointgoal-trail.pt (the best_validation.pt of that run). Not yet run.
extends: ../student-pointgoal.yaml
teacher: runs/teacher-pointgoal-trail.pt

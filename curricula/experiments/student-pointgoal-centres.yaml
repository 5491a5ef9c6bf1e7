# student-pointgoal.yaml on frames rendered at the pixel centres (issue 36): the direct render samples row i at i + 1,
# half a row below the rows the goal map's and the stop's geometry model (and the robot's resized frames have), which
# put the far floor on the frames' map as an obstacle ring 2.3-3.5 m out (docs/model.md "Mixed pixels"). One change;
# judged against checkpoints/pointgoal.pt's run (seed 0, rounds 80.0 / 89.0 / 83.5%) on goal-validation 200 (seed 60,
# fast, behind the stop), the teacher unchanged (it reads range rays, not frames).
# Result: rounds 82.0 / 83.5 / 86.0% against 80.0 / 89.0 / 83.5%: equal on validation, not shipped (docs/history.md).
extends: ../student-pointgoal.yaml
camera:
  pixel_centres: true

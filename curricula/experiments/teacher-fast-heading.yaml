# teacher-fast.yaml with a memory of its own heading (issue 39's timeouts: behind the stop every timeout of the
# students drove on for the whole 180 s, halls most; teacher-goal-memory.yaml's reading of the teachers' hall
# timeouts: U-turns, as a hall's middle looks the same facing either way). `observation.heading_memory_s: [3, 10]`
# appends the heading change over the last 3 s and 10 s, summed from its executed turn rates. One change against
# teacher-fast.yaml; judged as make train judges a teacher seed (its better file of best_validation and latest on
# validation 200, seed 60, fast) against the candidate's nine teachers of draws 2-4.
extends: ../teacher-fast.yaml
observation:
  heading_memory_s: [3.0, 10.0]
# Ran 2026-12-23, seeds 40-42: 74.0%, 71.5%, 69.0% of validation 200 (each seed's better file) against the same
# seeds' 69.5%, 64.5%, 77.5% without it; seed 42's halls 31/50 (17 timeouts) against 44/50. Dropped before its
# students: no gain beyond a seed's noise (docs/history.md).

# Filled in by the planner (issue 3).

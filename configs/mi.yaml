# The paper's experiment with the MI strategy (Fig. 3): default.yaml, strategy changed.
include: default.yaml
planner:
  strategy: mi

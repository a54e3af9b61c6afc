# The paper's experiment with the CMI+MI strategy (Fig. 3): default.yaml, strategy changed.
include: default.yaml
planner:
  strategy: cmi_mi

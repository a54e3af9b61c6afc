# The paper's experiment on the bundled office scene (README: "The default experiment").
# Every key and its default: configs/README.md, or `mmexplore validate`.
scene:
  mesh: ../scenes/office.ply
  heat_sources_file: ../scenes/office.sources.yaml
run:
  seed: 1
  duration: 600

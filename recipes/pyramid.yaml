# Build the pyramid with the robot; everything else as in castle.yaml (same overrides).
defaults:
  - castle
  - _self_

name: pyramid
design: designs/pyramid.yaml

# Build the stairs with the robot; everything else as in castle.yaml (same overrides).
defaults:
  - castle
  - _self_

name: stairs
design: designs/stairs.yaml

# Build the house with the robot; everything else as in castle.yaml (same overrides).
defaults:
  - castle
  - _self_

name: house
design: designs/house.yaml

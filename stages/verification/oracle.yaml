# Ground truth from the simulator's engaged bricks.
_stage_: verification.oracle
mode: post

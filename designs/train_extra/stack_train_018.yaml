name: stack_train_018
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [0, 0, 1], rot: 0, color: yellow}
meta:
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b2
    target:
      id: b3
      type: duplo_2x2
      pos: [0, 0, 2]
      rot: 0
      color: blue

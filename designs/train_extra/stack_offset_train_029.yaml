name: stack_offset_train_029
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [1, 0, 1], rot: 0, color: yellow}
meta:
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b3
      type: duplo_2x2
      pos: [2, 0, 2]
      rot: 0
      color: blue

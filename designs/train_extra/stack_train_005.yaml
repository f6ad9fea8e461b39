name: stack_train_005
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x4, pos: [4, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [4, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [8, 0, 0], rot: 0, color: blue}
meta:
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b2
    target:
      id: b4
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: green

name: stack_offset_train_004
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [7, 0, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [7, 0, 1], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [3, 0, 1], rot: 0, color: green}
meta:
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: orange

name: stack_train_028
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x2, pos: [1, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [2, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [3, 0, 2], rot: 0, color: blue}
  - {id: b4, type: duplo_2x4, pos: [3, 0, 3], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [3, 0, 4], rot: 0, color: orange}
  - {id: b6, type: duplo_2x4, pos: [3, 0, 5], rot: 0, color: azure}
meta:
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [3, 0, 6]
      rot: 0
      color: lime

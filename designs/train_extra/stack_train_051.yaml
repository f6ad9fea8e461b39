name: stack_train_051
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x2, pos: [3, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [3, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [5, 0, 0], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [6, 0, 1], rot: 0, color: green}
meta:
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b5
      type: duplo_2x2
      pos: [3, 0, 2]
      rot: 0
      color: orange

name: stack_train_050
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x2, pos: [4, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [4, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [6, 0, 0], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [7, 0, 1], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [8, 0, 2], rot: 0, color: orange}
meta:
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [8, 0, 3]
      rot: 0
      color: azure

name: beside_train_017
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x2, pos: [4, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [4, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [6, 0, 0], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [5, 0, 2], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [8, 0, 0], rot: 0, color: orange}
meta:
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [10, 0, 0]
      rot: 0
      color: azure

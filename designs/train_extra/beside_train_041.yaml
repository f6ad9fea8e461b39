name: beside_train_041
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [3, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [3, 0, 2], rot: 0, color: blue}
meta:
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b1
    target:
      id: b4
      type: duplo_2x2
      pos: [7, 0, 0]
      rot: 0
      color: green

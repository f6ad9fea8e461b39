name: beside_train_010
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x4, pos: [2, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [2, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [2, 0, 2], rot: 0, color: blue}
  - {id: b4, type: duplo_2x4, pos: [2, 0, 3], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [6, 0, 0], rot: 0, color: orange}
  - {id: b6, type: duplo_2x4, pos: [6, 0, 1], rot: 0, color: azure}
  - {id: b7, type: duplo_2x2, pos: [6, 0, 2], rot: 0, color: lime}
meta:
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b4
    target:
      id: b8
      type: duplo_2x2
      pos: [6, 0, 3]
      rot: 0
      color: white

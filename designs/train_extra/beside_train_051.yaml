name: beside_train_051
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x4, pos: [2, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [2, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [6, 0, 0], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [8, 0, 0], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [10, 0, 0], rot: 0, color: orange}
  - {id: b6, type: duplo_2x2, pos: [12, 0, 0], rot: 0, color: azure}
  - {id: b7, type: duplo_2x2, pos: [12, 0, 1], rot: 0, color: lime}
  - {id: b8, type: duplo_2x2, pos: [6, 0, 1], rot: 0, color: white}
  - {id: b9, type: duplo_2x2, pos: [8, 0, 1], rot: 0, color: red}
meta:
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b10
      type: duplo_2x2
      pos: [14, 0, 0]
      rot: 0
      color: yellow

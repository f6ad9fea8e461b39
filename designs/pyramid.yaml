name: pyramid
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x2, pos: [2, 0, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [4, 0, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x2, pos: [1, 0, 1], rot: 0, color: blue}
  - {id: b5, type: duplo_2x2, pos: [3, 0, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x2, pos: [2, 0, 2], rot: 0, color: red}

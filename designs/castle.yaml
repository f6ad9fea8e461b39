name: castle
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: light_grey}
  - {id: b2, type: duplo_2x2, pos: [2, 0, 0], rot: 0, color: dark_grey}
  - {id: b3, type: duplo_2x2, pos: [4, 0, 0], rot: 0, color: light_grey}
  - {id: b4, type: duplo_2x2, pos: [6, 0, 0], rot: 0, color: dark_grey}
  - {id: b5, type: duplo_2x2, pos: [0, 0, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x2, pos: [3, 0, 1], rot: 0, color: blue}
  - {id: b7, type: duplo_2x2, pos: [6, 0, 1], rot: 0, color: blue}
  - {id: b8, type: duplo_2x2, pos: [1, 0, 2], rot: 0, color: red}
  - {id: b9, type: duplo_2x2, pos: [3, 0, 2], rot: 0, color: red}
  - {id: b10, type: duplo_2x2, pos: [5, 0, 2], rot: 0, color: red}
  - {id: b11, type: duplo_2x2, pos: [3, 0, 3], rot: 0, color: yellow}

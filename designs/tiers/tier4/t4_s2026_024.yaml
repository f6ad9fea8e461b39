name: t4_s2026_024
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [4, 0, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [8, 0, 0], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [0, 0, 1], rot: 0, color: red}
  - {id: b5, type: duplo_2x4, pos: [2, 0, 1], rot: 0, color: green}
  - {id: b6, type: duplo_2x4, pos: [6, 0, 1], rot: 0, color: green}
  - {id: b7, type: duplo_2x4, pos: [0, 0, 2], rot: 0, color: blue}
  - {id: b8, type: duplo_2x4, pos: [4, 0, 2], rot: 0, color: red}
  - {id: b9, type: duplo_2x2, pos: [8, 0, 2], rot: 0, color: blue}
  - {id: b10, type: duplo_2x2, pos: [0, 0, 3], rot: 0, color: yellow}
  - {id: b11, type: duplo_2x4, pos: [2, 0, 3], rot: 0, color: green}
  - {id: b12, type: duplo_2x4, pos: [6, 0, 3], rot: 0, color: yellow}

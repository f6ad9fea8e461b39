name: t4_s2026_012
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [4, 0, 0], rot: 0, color: blue}
  - {id: b3, type: duplo_2x4, pos: [8, 0, 0], rot: 0, color: red}
  - {id: b4, type: duplo_2x2, pos: [0, 0, 1], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x4, pos: [2, 0, 1], rot: 0, color: green}
  - {id: b6, type: duplo_2x4, pos: [6, 0, 1], rot: 0, color: red}
  - {id: b7, type: duplo_2x2, pos: [10, 0, 1], rot: 0, color: green}

name: t4_s2026_010
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 1, color: red}
  - {id: b2, type: duplo_2x4, pos: [0, 4, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [4, 4, 0], rot: 0, color: red}
  - {id: b4, type: duplo_2x4, pos: [2, 0, 0], rot: 0, color: blue}
  - {id: b5, type: duplo_2x4, pos: [1, 0, 1], rot: 0, color: green}
  - {id: b6, type: duplo_2x4, pos: [1, 2, 1], rot: 0, color: green}
  - {id: b7, type: duplo_2x4, pos: [1, 4, 1], rot: 0, color: green}
  - {id: b8, type: duplo_2x4, pos: [2, 1, 2], rot: 1, color: red}

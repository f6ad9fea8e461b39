name: t4_s2026_011
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [1, 1, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x2, pos: [3, 1, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [1, 5, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x2, pos: [3, 5, 0], rot: 0, color: green}
  - {id: b5, type: duplo_2x4, pos: [1, 2, 1], rot: 1, color: red}
  - {id: b6, type: duplo_2x4, pos: [3, 2, 1], rot: 1, color: blue}
  - {id: b7, type: duplo_2x4, pos: [1, 2, 2], rot: 0, color: red}
  - {id: b8, type: duplo_2x2, pos: [2, 2, 3], rot: 0, color: red}

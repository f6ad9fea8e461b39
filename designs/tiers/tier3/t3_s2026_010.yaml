name: t3_s2026_010
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [1, 3, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [7, 1, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [6, 0, 1], rot: 1, color: blue}
  - {id: b4, type: duplo_2x4, pos: [0, 2, 1], rot: 1, color: blue}
  - {id: b5, type: duplo_2x4, pos: [4, 1, 1], rot: 1, color: yellow}

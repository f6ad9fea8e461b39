name: t3_s2026_010
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [4, 6, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [10, 4, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [9, 3, 1], rot: 1, color: blue}
  - {id: b4, type: duplo_2x4, pos: [3, 5, 1], rot: 1, color: blue}
  - {id: b5, type: duplo_2x4, pos: [7, 4, 1], rot: 1, color: yellow}

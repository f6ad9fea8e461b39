name: t3_s2026_013
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [4, 5, 0], rot: 1, color: blue}
  - {id: b2, type: duplo_2x4, pos: [2, 2, 0], rot: 1, color: green}
  - {id: b3, type: duplo_2x2, pos: [5, 3, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [0, 5, 0], rot: 1, color: yellow}
  - {id: b5, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: green}
  - {id: b6, type: duplo_2x2, pos: [0, 7, 1], rot: 0, color: blue}

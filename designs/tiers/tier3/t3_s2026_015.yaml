name: t3_s2026_015
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [4, 1, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x4, pos: [0, 1, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [2, 3, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [0, 0, 1], rot: 0, color: blue}
  - {id: b5, type: duplo_2x2, pos: [4, 0, 1], rot: 0, color: blue}

name: stack_seen_07
baseplate: [24, 24]
bricks:
  - {id: b1, type: duplo_2x2, pos: [4, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [6, 0, 0], rot: 0, color: yellow}
meta:
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b3
      type: duplo_2x2
      pos: [6, 0, 1]
      rot: 0
      color: blue

# A small real recipe for the engine: a map over numbers, a sum, and a loop.
#   brickcraft run recipes/hello.yaml              (second run: every cacheable node is a cache hit)
#   brickcraft run recipes/hello.yaml toy=cube seed=3 executor=process
#   brickcraft run recipes/hello.yaml -m toy=square,cube
defaults:
  - toy: square
  - _self_

name: hello
seed: 0
executor: serial
n: 8

pipeline:
  numbers: {stage: util.range, config: {n: "${n}"}}
  powers:
    map: {over: numbers.values, item: x}
    body:
      pow: {uses: toy, in: {x: x}}
      jitter: {stage: util.noise, in: {x: pow.value}, config: {scale: 0.01}}
    out: {values: jitter.value}
  total: {stage: util.sum, in: {values: powers.values}, config: {metric: total}}
  counter:
    loop: {until: step.done, max_cycles: 100}
    in: {count: {value: 0}}
    carry: {count: step.count}
    body:
      step: {stage: util.count_step, in: {count: count}, config: {target: 5}}
    out: {final: count}

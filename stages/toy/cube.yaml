# x ** 3
_stage_: util.power
exponent: 3.0

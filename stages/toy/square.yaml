# x ** 2
_stage_: util.power
exponent: 2.0

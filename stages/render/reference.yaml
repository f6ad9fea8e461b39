# Expected state before/after a plan step, nominal workspace camera, plain flat-colour style (TinyRenderer).
_stage_: render.reference
width: 96
height: 96
studs: true
baseplate: true
uniform_color: ""

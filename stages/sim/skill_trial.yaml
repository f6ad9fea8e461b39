# One single-step trial (spec from sim.skill_cases) in its own world; map it over the specs.
_stage_: sim.skill_trial

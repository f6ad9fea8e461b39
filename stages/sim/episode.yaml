# One long-horizon episode (spec from sim.episode_cases) in its own world; map it over the specs.
_stage_: sim.episode

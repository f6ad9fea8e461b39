"""The closed loop that drives the simulated world: per plan step pick -> ground -> assemble -> verify -> retry.

Modules: ``step`` (run_step with pre/post-conditions and retries, ExecConfig, StepResult, and the per-phase
functions it chains over a StepRun), ``episode`` (the whole-plan episode, EpisodeResult, EpisodeRun), ``trial`` (the single-step trial, target already held), ``failures``
(ground-truth failure classes), ``cases`` (single-step cases and their seeds), ``jobs`` (picklable jobs and the
one job runner, ``run_job``), ``learned_trials`` and ``rollouts`` (learned-policy trials, training rollouts),
``bench`` (simulator speed under the scripted expert), ``stages`` (engine adapters, also the
``execution.*`` loop nodes of recipes/castle.yaml).
"""

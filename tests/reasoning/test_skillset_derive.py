"""Deriving T_general from a generated corpus (issue 17)."""

from __future__ import annotations

import yaml

from brickcraft.bricks.tau import PAPER_TAUS, Tau
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.skillset_derive import corpus, coverage, derive, option_yaml


def test_the_derived_set_covers_the_corpus_and_grows_from_the_paper_set():
    designs = corpus(6, 11, tiers=(1, 2))
    d = derive(designs, 0.99, start=PAPER_TAUS)
    assert d.buildable == len(designs) == 12
    assert d.curve[-1][1] >= 0.99 and d.k == len(d.rows())
    assert [c for _, c in d.curve] == sorted(c for _, c in d.curve)  # coverage never drops as T grows
    paper = {Tau.from_paper(r).canonical() for r in PAPER_TAUS}
    assert paper <= set(d.ranked)
    # the set alone plans what it claims, and a set without the added taus plans less
    assert coverage(designs, d.ranked, PlannerConfig()) >= 0.99
    if d.k > len(paper):
        assert coverage(designs, d.ranked[: len(paper)], PlannerConfig()) < 0.99


def test_the_option_file_is_a_reasoning_config():
    d = derive(corpus(3, 12, tiers=(1,)), 0.99, start=PAPER_TAUS)
    opt = yaml.safe_load(option_yaml(d, "test"))
    assert opt["_stage_"] == "reasoning.dfs" and opt["skills"] == "t_general" and len(opt["taus"]) == d.k
    cfg = PlannerConfig.from_mapping({k: v for k, v in opt.items() if k not in ("_stage_", "write_files", "pictures")})
    assert len(cfg.skill_set().taus) == d.k and cfg.skill_set().reach > 0

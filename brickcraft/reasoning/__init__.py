"""Skill-oriented assembly reasoning: assembly-by-disassembly planner, removal criteria, stability LP."""

from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.plan import AssemblyPlan, PlanStep
from brickcraft.reasoning.planner import PlanningError, plan_assembly
from brickcraft.reasoning.stability import ContactModel, StabilityResult, analyze_stability, is_stable

__all__ = ["AssemblyPlan", "PlanStep", "PlannerConfig", "PlanningError", "plan_assembly", "ContactModel",
           "StabilityResult", "analyze_stability", "is_stable"]

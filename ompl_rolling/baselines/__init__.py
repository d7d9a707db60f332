"""Baselines the local-local planner is compared with (issue #5): OMPL control planners
and a continuation (Newton) local steering."""

"""Locomotion and filter evolution with NSGA-III (METHOD §4–5).

- ``settings``: the two evolutions' settings (``EvolutionConfig``,
  ``FilterEvolutionConfig``; the config loads its TOML sections into them);
- ``locomotion``: the locomotion task and its evaluation (F1–F4);
- ``problems``: the pymoo problems that hand tasks to an injected runner;
- ``operators``: the algorithm (NSGA-III, two-point crossover, uniform
  integer mutation) and the termination;
- ``driver``: :class:`~coroboree.method.evolution.driver.EvolutionRun`, ask/tell with a
  checkpoint after every generation and a bit-identical resume.

Objectives here are the study's, to be *maximised*; pymoo minimises, so the
problems hand pymoo their negatives, and everything returned is maximised.
"""

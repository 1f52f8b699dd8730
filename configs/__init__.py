"""The experiment configs shipped with coroboree (``coro run quick``; ``coro init DIR`` copies them)."""

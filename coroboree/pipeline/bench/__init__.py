"""The benches (coro bench) and the scale model of the paper's study."""

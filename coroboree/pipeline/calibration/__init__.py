"""The calibration branch: bodies fitted to the study's free runs, and the pair fit."""

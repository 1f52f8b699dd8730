"""The culture family's jobs: transmission chains and societies."""

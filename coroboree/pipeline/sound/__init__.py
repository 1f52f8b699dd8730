"""The sound family's jobs: sounds heard as teachers, their pairs and sweeps."""

"""The social family's jobs: free runs, teacher signals, pairs, traces and sweeps."""

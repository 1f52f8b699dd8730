"""The report's sections per pair sweep: statistics, replication, traces, keeping."""

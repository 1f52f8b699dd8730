"""METHOD §7 and beyond: the sweeps' statistics, their agreement with the study, the decomposition and the intervals with robots as the unit of replication."""

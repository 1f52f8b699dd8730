"""The report's sound section and its plots."""

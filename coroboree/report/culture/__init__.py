"""The report's culture section: chains and societies."""

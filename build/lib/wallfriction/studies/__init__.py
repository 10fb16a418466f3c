"""Numerical studies run as workflow targets: run time against error, and the stability map."""

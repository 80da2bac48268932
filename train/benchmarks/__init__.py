"""Timing harnesses (``make bench``), run from a checkout and not installed with the wheel:
``python -m train.benchmarks.env_step`` (the coupled physics step and an env step against a bare
PyBullet step), ``python -m train.benchmarks.contact_forces`` (the wheel-soil forces) and
``python -m train.benchmarks.terrain_lookup`` (a height map's height and normal lookup against
the plane's)."""

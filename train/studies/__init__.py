"""One-off studies behind the docs' figures and tables (``python -m train.studies.<name>``):
``margin_study``, ``tune_controller``, ``behaviour``, ``residual_saturation``,
``success_union``, ``throughput``, ``sim_checks``."""

"""Package data of rover_env (installed as ``rover_env.assets``): the rover URDF (``rover/``)
and the shipped policies (``policies/``), read through ``importlib.resources``. The figures
(``figures/``) stay in the repository and are not installed."""

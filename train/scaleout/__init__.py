"""Past one machine (the ``ray`` extra): :mod:`train.scaleout.ray_backend` (train.evaluate's and
train.sweep's Ray session and tasks) and :mod:`train.scaleout.rllib_ppo`
(``python -m train.scaleout.rllib_ppo``)."""

"""rover_env: Gymnasium environments for a four-wheel planetary rover on loose soil."""

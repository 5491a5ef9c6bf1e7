"""The task: the Gymnasium env (observation, reward, episode ends) and the worker-process vector env."""

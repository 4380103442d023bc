"""Training on a worker: demonstrations, fits and reinforcement learning.

``rl`` is the contract between an RL trainer (a policy factory's ``train_rl``) and
whatever runs it (the scheduler's training task, ``graspcamp train``, a test);
``sb3`` runs a stable-baselines3 / sb3-contrib algorithm under that contract.
"""

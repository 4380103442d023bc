# Reinforcement learning as campaign work (issue 14): PPO (stable-baselines3) learns
# to grasp a navel orange in ProduceGrasp-v0, swept over two learning rates x three
# training seeds; each of the 6 variants, e.g. ppo[learning_rate=0.0003,seed=1], is one
# training job on Ray (checkpointed into the artifact store, resumable after kill -9),
# then 20 ordinary MuJoCo trials. The report adds learning curves and the final-return
# table (mean +- std and IQM with a stratified-bootstrap CI across seeds); TensorBoard:
#   tensorboard --logdir runs/rl_ppo_grasp/tensorboard
# Budget: 20,000 steps per job is a demonstration, not a trained grasp; measured on the
# shared 2-core machine PPO runs ~1,600 env steps/s with 8 envs (BENCHMARKS.md), so the
# 6 jobs take ~75 s of CPU each. A budget that learns the task is ~1e6 steps per job
# (~10 CPU-minutes each at the same rate): set total_timesteps accordingly.
name: rl_ppo_grasp
description: "PPO on ProduceGrasp-v0: a 2 x 3 sweep of learning rate and training seed."
seed: 14
objects: [navel_orange]

policies:
  ppo:
    type: ppo-grasp-v1
    params: {hidden: [32, 32]}
    train:
      objects: [navel_orange]
      params:
        total_timesteps: 20000
        n_envs: 8            # batched inference: the >= 0.5x random-stepping setting
        checkpoint_every: 4096
        n_steps: 256
        batch_size: 256
        n_epochs: 4
      resources: {cpus: 1}
    sweep:
      train.params.learning_rate: [0.0003, 0.001]
      train.seed: [0, 1, 2]

blocks:
  - name: evaluation
    policies: [ppo]
    trials: 20

success:
  min_prehensile: 3.0

sim:
  duration_s: 5.0

# an RL policy type given demonstrations
# expect: 9:48 policies.trpo.train.demonstrations | policy type 'trpo-hand-v1' learns without demonstrations | remove 'demonstrations'
name: bad
seed: 1
objects: [sphere]
policies:
  trpo:
    type: trpo-hand-v1
    train: {objects: [sphere], demonstrations: 10, params: {total_timesteps: 1000}}
blocks:
  - {name: main, policies: [trpo], trials: 2}
